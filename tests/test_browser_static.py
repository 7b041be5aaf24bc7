"""Every committed notebook opened without running it and with no kernel (as GitHub,
nbviewer or a host without Python shows it), each in one front end (JupyterLab or
Notebook 7, taking turns): a picture where each inspector is (the PNG in its display
bundle), no widget error."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from helpers import (
    close_notebook,
    lab_page,
    launch_chromium,
    open_notebook,
    require_chromium,
    session_cache,
    start_jupyter,
    stop_jupyter,
    wait_until,
)

pytestmark = pytest.mark.ui

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
#: Which front end opens each committed notebook: the two take turns, the other way round from
#: tests/test_browser_notebooks.py's, so that each front end opens every notebook run or unrun.
FRONT_END = {path: ("notebook", "lab")[i % 2] for i, path in enumerate(NOTEBOOKS)}
WIDGET = "application/vnd.jupyter.widget-view+json"


def _pictures(path):
    """(outputs with a PNG, of which widget outputs) in a committed notebook."""
    cells = json.loads(path.read_text())["cells"]
    outputs = [o for c in cells if c["cell_type"] == "code" for o in c["outputs"]]
    png = [o for o in outputs if "image/png" in o.get("data", {})]
    return len(png), sum(WIDGET in o["data"] for o in png)


@pytest.fixture(scope="module", params=["lab", "notebook"])
def server(request, tmp_path_factory):
    require_chromium()
    root = tmp_path_factory.mktemp(f"static-{request.param}")
    for path in NOTEBOOKS:
        shutil.copy(path, root / path.name)
    # no kernel starts when a notebook opens: what a host without one shows
    proc, base = start_jupyter(root, request.param, session_cache(tmp_path_factory), kernels=False)
    yield request.param, base
    stop_jupyter(proc)


@pytest.fixture(scope="module")
def context():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = launch_chromium(p)
        # one context for the module: its pages share the HTTP cache, so the front end's
        # scripts are fetched and compiled once, not once per notebook
        context = b.new_context(viewport={"width": 1300, "height": 1000})
        yield context
        b.close()


@pytest.fixture(scope="module")
def lab(server, context):
    """JupyterLab loaded once for its server (:func:`helpers.lab_page`); None for Notebook 7."""
    front_end, base = server
    if front_end != "lab":
        yield None
        return
    page = lab_page(context, base, "static")
    yield page
    page.close()


@pytest.mark.parametrize(
    "server, path",
    [(FRONT_END[p], p) for p in NOTEBOOKS],
    indirect=["server"],
    ids=lambda x: getattr(x, "stem", x),
    # module scope: one server (and one JupyterLab page) per front end for all the notebooks;
    # a parametrization with one indirect name of two is function-scoped by default, and then
    # each notebook started and stopped its own server (10-18 s each)
    scope="module",
)
def test_committed_notebook_shows_its_pictures_unrun(server, context, lab, path):
    front_end, base = server
    expected, widgets = _pictures(path)
    page, scope = open_notebook(context, lab, base, path.name)
    try:
        images = page.locator(f"{scope} .jp-OutputArea-output img")
        wait_until(
            lambda: images.count() >= expected, timeout=60, what=f"{expected} pictures", pause=page.wait_for_timeout
        )
        # a sleep on purpose: this checks that something does NOT happen (the widget renderer, given
        # a moment, does not replace a picture by an error box for a model no kernel made)
        page.wait_for_timeout(1000)
        text = page.inner_text(scope)
        assert "Error displaying widget" not in text and "model not found" not in text
        # every picture is there, the inspectors' ones included (no kernel has made their models)
        assert images.count() == expected, (front_end, path.name, images.count(), expected, widgets)
        assert not _kernels(base), "opening the notebook started a kernel"
    finally:
        close_notebook(page, lab)


def _kernels(base):
    import urllib.request

    with urllib.request.urlopen(f"{base}/api/kernels", timeout=10) as reply:
        return json.load(reply)
