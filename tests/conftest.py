import os

import pytest

from helpers import data_dir, session_cache, where_data

# Progress bars off and a private cache for the whole test run; tests that
# exercise the cache point MAPWIDGET_CACHE at their own folder.
os.environ.setdefault("MAPWIDGET_PROGRESS", "off")
# Module-scoped fixtures run before function-scoped ones, so the session-wide
# cache folder is set here, at import, never the user's own cache.
import tempfile

os.environ["MAPWIDGET_CACHE"] = tempfile.mkdtemp(prefix="mapwidget-test-cache-")


#: The groups, longest first, in the order they are handed out (the longest-processing-time
#: rule: a long group handed out last keeps one worker busy while the others sit idle).
#: scripts/test.sh passes ``--no-loadscope-reorder``, so the groups go to the workers in
#: collection order, and these come first; the rest follow in file order (each under 20 s).
#: Seconds of one run from a clean clone on three workers (`pytest tests` 12:28 in all): the
#: tutorials in the browser 356 and 321, the widget tests 205 and 159, the lowest dependencies
#: 112, the tutorials without data 97, the answers 93, the docs 73, the unrun notebooks in
#: Notebook 7 73, Binder 61, the wheel 56, the command line 55, pair views 52, evaluation 47,
#: the real pairs 36, the solvers 32, marimo 30, the html renderer 27, the house rules 26, the
#: unrun notebooks in JupyterLab 26, the inspector 25, the live view 25 and 24.
LONGEST_FIRST = (
    "tests/test_browser_notebooks.py:notebook",
    "tests/test_browser_notebooks.py:lab",
    "tests/test_browser.py:lab",
    "tests/test_browser.py:notebook",
    "tests/test_lower_bounds.py",
    "tests/test_notebooks.py",
    "tests/test_answers.py",
    "tests/test_docs.py",
    "tests/test_browser_static.py:notebook",
    "tests/test_binder.py",
    "tests/test_wheel.py",
    "tests/test_cli.py",
    "tests/test_pair_views.py",
    "tests/test_evaluation.py",
    "tests/test_real_world.py",
    "tests/test_solvers.py",
    "tests/test_browser_marimo.py",
    "tests/test_browser_renderer.py",
    "tests/test_house.py",
    "tests/test_browser_static.py:lab",
    "tests/test_inspector.py",
    "tests/test_browser_live.py:notebook",
    "tests/test_browser_live.py:lab",
)


def pytest_collection_modifyitems(config, items):
    """One pytest-xdist group per test file, and per front end in the browser modules.

    ``scripts/test.sh`` runs the suite with ``--dist loadgroup``: a notebook's
    cells share one kernel, and a browser module's tests share one Jupyter
    server per front end, so each such group must run on one worker. The
    browser modules split by front end, so that JupyterLab and Notebook 7 run
    on different workers at once. The groups of :data:`LONGEST_FIRST` are
    collected first, in its order.
    """
    groups = {}
    for item in items:
        group = item.nodeid.split("::")[0]
        callspec = getattr(item, "callspec", None)
        if item.get_closest_marker("ui") is not None and callspec is not None and "server" in callspec.params:
            group += f":{callspec.params['server']}"  # no brackets: xdist reads a "]" after the "@" as a test parameter
        item.add_marker(pytest.mark.xdist_group(group))
        groups[item.nodeid] = group
    rank = {group: i for i, group in enumerate(LONGEST_FIRST)}
    # a stable sort: within a group, and among the other groups, collection order stays
    items.sort(key=lambda item: rank.get(groups[item.nodeid], len(rank)))


@pytest.fixture(autouse=True)
def _isolated_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("MAPWIDGET_CACHE", str(session_cache(tmp_path_factory)))


@pytest.fixture(scope="session")
def data():
    """The shared real-data folder; skips with a message when it is not configured."""
    d = data_dir()
    if d is None:
        pytest.skip(f"needs the shared data: MAPWIDGET_DATA is not set ({where_data()})")
    if not d.is_dir():
        pytest.skip(f"needs the shared data: MAPWIDGET_DATA={d} is not a folder")
    return d


@pytest.fixture(scope="session")
def tiny_lions(data):
    import mapwidget as mw

    m = mw.load_shape(data / "tiny" / "tiny_lion_ref.off")
    n = mw.load_shape(data / "tiny" / "tiny_lion_05.off")
    return m, n
