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


#: Groups that take longest on the workers (``--durations`` of scripts/test.sh's run; at
#: 64d24f5: the tutorials in the browser about 160 s per front end, a fresh venv with the
#: lowest dependencies 75 s, Binder's 57 s; then the widget and unrun-notebook browser
#: modules), in the order they are handed out. scripts/test.sh passes
#: ``--no-loadscope-reorder``, so the groups go to the workers in collection order, and
#: these come first: handed out last (xdist orders by number of tests otherwise, and these
#: have one or a few), one worker ran them alone for the run's last ~130 s while the other
#: sat idle.
LONGEST_FIRST = (
    "tests/test_browser_notebooks.py:lab",
    "tests/test_browser_notebooks.py:notebook",
    "tests/test_browser.py:notebook",
    "tests/test_browser.py:lab",
    "tests/test_browser_live.py:lab",
    "tests/test_browser_live.py:notebook",
    "tests/test_browser_marimo.py",
    "tests/test_browser_static.py:notebook",
    "tests/test_lower_bounds.py",
    "tests/test_notebooks.py",
    "tests/test_answers.py",
    "tests/test_browser_static.py:lab",
    "tests/test_docs.py",
    "tests/test_binder.py",
    "tests/test_wheel.py",
    "tests/test_real_world.py",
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
