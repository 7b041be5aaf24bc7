"""Every tutorial run in a real browser, as a user runs it: half of them in JupyterLab, half in Notebook 7.

Each tutorial runs in one front end (:data:`FRONT_END`, alternating in file
order), and ``tests/test_browser.py`` drives each inspector in both front ends.
Each notebook, without its committed outputs, is opened and run with "Run All"
(progress bars on, as a user has them). Then: every cell ran, no cell shows an
error, no stderr box is empty (a progress bar drawn in a worker process left
those), every 3D canvas shows a shape, and every cell marked
``# NBVAL_CHECK_OUTPUT`` printed what the committed notebook holds, compared as
nbval compares (:func:`checked_outputs`). This run has one BLAS thread
(scripts/test.sh); nbval checks the same cells again under two, so a checked
number that moves with the thread count fails. A notebook whose inspector is named
with markup checks that text from files stays text: in the live widget and in
the exported HTML page, no script runs and the name reads as written.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import nbformat
import pytest

from helpers import (
    CHECK_MARK,
    KERNEL_IDLE_JS,
    checked_outputs,
    close_notebook,
    data_dir,
    lab_page,
    launch_chromium,
    open_notebook,
    png_array,
    require_chromium,
    session_cache,
    shutdown_kernels,
    start_jupyter,
    stop_jupyter,
    wait_for_draw,
    wait_until,
    where_data,
)

pytestmark = pytest.mark.ui

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
#: Which front end runs each tutorial in the browser: the two take turns in file order.
FRONT_END = {path: ("lab", "notebook")[i % 2] for i, path in enumerate(NOTEBOOKS)}
PAYLOAD = "<img src=x onerror=alert(1)>"

XSS_CELL = f"""
import numpy as np
import mapwidget as mw
from mapwidget import datasets
from mapwidget.shape import Shape

d = datasets.demo_pair(subdivisions=3)
name = {PAYLOAD!r}
source = Shape(d.source.vertices, d.source.faces, name=name)
target = Shape(d.target.vertices, d.target.faces, name=name + " (target)")
ins = mw.MapInspector(source, target, d.map, k=10, k_max=20)
ins.view = "regions"
ins.save_html("xss.html")
ins
"""


def _stripped(path, out):
    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    nbformat.write(nb, out)


@pytest.fixture(scope="module", params=["lab", "notebook"])
def server(request, tmp_path_factory):
    require_chromium()
    root = tmp_path_factory.mktemp(f"run-{request.param}")
    for path in NOTEBOOKS:
        _stripped(path, root / path.name)
    for extra in (ROOT / "notebooks").iterdir():  # files the notebooks read beside them
        if extra.is_file() and extra.suffix != ".ipynb":
            shutil.copy(extra, root / extra.name)
    xss = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(XSS_CELL.strip())])
    xss.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(xss, root / "xss.ipynb")
    proc, base = start_jupyter(root, request.param, session_cache(tmp_path_factory), progress=True)
    yield request.param, base, root
    stop_jupyter(proc)


@pytest.fixture(scope="module")
def context():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = launch_chromium(p)
        # one context for the module: its pages share the HTTP cache, so the front end's
        # scripts are fetched and compiled once, not once per notebook
        yield b.new_context(viewport={"width": 1400, "height": 1200})
        b.close()


_CELLS_JS = """() => {
    const nb = window.jupyterapp.shell.currentWidget.content;
    return nb.widgets.filter(c => c.model.type === 'code').map(c => ({
        count: c.model.executionCount,
        outputs: c.model.outputs.toJSON(),
    }));
}"""


@pytest.fixture(scope="module")
def lab(server, context):
    """JupyterLab loaded once for its server, the tutorials opened in it one after
    another (:func:`helpers.lab_page`), with the dialogs it shows; None for Notebook 7."""
    front_end, base, _ = server
    if front_end != "lab":
        yield None
        return
    page = lab_page(context, base, "run")
    page.dialogs = []
    page.on("dialog", lambda dialog: (page.dialogs.append(dialog.message), dialog.dismiss()))
    yield page
    page.close()


def _run_all(context, lab, base, name, dialogs, timeout=600):
    """Open a notebook, Run All, and wait until every code cell has run and the kernel is idle.

    Returns the page, the CSS scope of the notebook on it and its code cells."""
    if lab is not None:
        lab.dialogs = dialogs
    page, scope = open_notebook(
        context, lab, base, name, on_dialog=lambda dialog: (dialogs.append(dialog.message), dialog.dismiss())
    )
    page.wait_for_function(KERNEL_IDLE_JS, timeout=120_000)
    page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")

    def all_run():
        # done when every cell has run, or a cell failed and Run All stopped there (the caller says which)
        cells = page.evaluate(_CELLS_JS)
        failed = any(o.get("output_type") == "error" for c in cells for o in c["outputs"])
        return cells if (failed or all(c["count"] for c in cells)) and page.evaluate(KERNEL_IDLE_JS) else None

    def progress():
        cells = page.evaluate(_CELLS_JS)
        waiting = [i for i, c in enumerate(cells) if not c["count"]]
        errors = [o.get("ename") for c in cells for o in c["outputs"] if o.get("output_type") == "error"]
        idle = page.evaluate(KERNEL_IDLE_JS)
        return f"code cells {waiting} of {len(cells)} have not run, errors {errors}, kernel idle {idle}"

    # the caller checks each cell ran; the canvases are drawn when a test looks at them (_drawn)
    cells = wait_until(
        all_run,
        timeout=timeout,
        what=f"every cell of {name} to run",
        pause=page.wait_for_timeout,
        interval=0.5,
        state=progress,
    )
    return page, scope, cells


def _drawn(page, canvas, timeout=30.0):
    """A screenshot of ``canvas`` scrolled into view once it shows something: WebGL draws a
    canvas shortly after it appears."""
    canvas.scroll_into_view_if_needed()

    def shot():
        picture = png_array(canvas.screenshot())
        return picture if picture.std() > 10 else None

    return wait_until(shot, timeout=timeout, what="a 3D canvas to be drawn", pause=page.wait_for_timeout, interval=0.3)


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
def test_notebook_runs_clean_in_the_browser(server, context, lab, path):
    front_end, base, _ = server
    nb = nbformat.read(path, as_version=4)
    if nb.metadata.get("mapwidget", {}).get("needs_data") and data_dir() is None:
        pytest.skip(f"{path.name} needs the shared data: {where_data()}")
    dialogs = []
    page, scope, cells = _run_all(context, lab, base, path.name, dialogs)
    try:
        # an error first: Run All stops at it, and it says why the cells after it did not run
        errors = [o for c in cells for o in c["outputs"] if o["output_type"] == "error"]
        assert not errors, [f"{path.name} in {front_end}: {o['ename']}: {o['evalue']}" for o in errors]
        assert all(c["count"] for c in cells), f"{path.name}: not every cell ran in {front_end}"
        streams = [o for c in cells for o in c["outputs"] if o["output_type"] == "stream" and o["name"] == "stderr"]
        blank = [o for o in streams if not "".join(o["text"]).strip()]
        assert not blank, f"{path.name}: {len(blank)} empty stderr box(es) in {front_end}"
        committed = [c for c in nb.cells if c.cell_type == "code"]
        assert len(committed) == len(cells), (
            f"{path.name}: {len(cells)} code cells in {front_end}, {len(committed)} saved"
        )
        moved = [
            f"cell {i + 1}: saved {checked_outputs(saved.outputs)}, now {checked_outputs(ran['outputs'])}"
            for i, (saved, ran) in enumerate(zip(committed, cells))
            if saved.source.lstrip().startswith(CHECK_MARK)
            and checked_outputs(saved.outputs) != checked_outputs(ran["outputs"])
        ]
        assert not moved, f"{path.name}: checked output(s) differ from the committed notebook in {front_end}: {moved}"
        boxes = page.locator(f'{scope} [data-mime-type="application/vnd.jupyter.stderr"]').all_inner_texts()
        assert "" not in [b.strip() for b in boxes], f"{path.name}: an empty pink box is on the page in {front_end}"
        text = page.inner_text(scope)
        assert "Error displaying widget" not in text and "Failed to load model class" not in text
        canvases = page.locator(f"{scope} .jupyter-widgets canvas")
        for i in range(canvases.count()):
            assert _drawn(page, canvases.nth(i)).std() > 10, f"{path.name}: 3D canvas {i} is blank in {front_end}"
        assert not dialogs
    finally:
        close_notebook(page, lab)
        shutdown_kernels(base)  # a finished tutorial's kernel need not hold its memory and threads


def test_names_from_files_stay_text(server, context, lab):
    front_end, base, root = server
    dialogs = []
    page, scope, cells = _run_all(context, lab, base, "xss.ipynb", dialogs, timeout=300)
    try:
        assert all(c["count"] for c in cells)
        assert not [o for c in cells for o in c["outputs"] if o["output_type"] == "error"]
        page.wait_for_function(
            "(scope) => document.querySelectorAll(scope + ' .jupyter-widgets canvas').length >= 2", arg=scope
        )
        page.wait_for_function(
            "([scope, payload]) => document.querySelector(scope + ' .jp-OutputArea').innerText.includes(payload)",
            arg=[scope, PAYLOAD],
        )
        text = page.inner_text(f"{scope} .jp-OutputArea")
        assert PAYLOAD in text  # the title reads as written
        assert page.locator(f"{scope} .jp-OutputArea img[src='x']").count() == 0  # and made no element
        assert not dialogs, dialogs
    finally:
        close_notebook(page, lab)
        shutdown_kernels(base)
    # the exported page, offline from file://
    html_file = root / "xss.html"
    assert html_file.exists()
    offline = context.browser.new_context()  # a context of its own, with no network
    offline.route("**/*", lambda route: route.continue_() if route.request.url.startswith("file:") else route.abort())
    page = offline.new_page()
    page.on("dialog", lambda dialog: (dialogs.append(dialog.message), dialog.dismiss()))
    try:
        page.goto(html_file.as_uri())
        wait_for_draw(page)
        assert PAYLOAD in page.inner_text("body") and PAYLOAD in page.title()
        assert page.locator("img[src='x']").count() == 0
        assert not dialogs, dialogs
        shot = png_array(page.locator("#canvas-source").screenshot())
        assert shot.std() > 10
    finally:
        offline.close()
