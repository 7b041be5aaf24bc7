"""The quickstart notebook in a real browser: JupyterLab and Notebook 7.

Starts the Jupyter server on 127.0.0.1 (no token), opens the quickstart in
headless Chromium (Debian's /usr/bin/chromium, driven by Playwright), runs all
cells, and checks what a person would see. Screenshots go to
``artifacts/ui/<front end>/`` (git-ignored).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from helpers import (
    KERNEL_IDLE_JS,
    centre_in_view,
    handled,
    launch_chromium,
    png_array,
    require_chromium,
    session_cache,
    start_jupyter,
    stop_jupyter,
    wait_until,
)

pytestmark = pytest.mark.ui

ROOT = Path(__file__).resolve().parent.parent
ARTIFACTS = ROOT / "artifacts" / "ui"
CANVAS = (400, 360)
BAD_TEXT = ("Error displaying widget", "can not be instantiated", "Failed to load model class")


@pytest.fixture(scope="module", params=["lab", "notebook"])
def server(request, tmp_path_factory):
    require_chromium()
    root = tmp_path_factory.mktemp(f"jupyter-{request.param}")
    import nbformat

    # without its committed outputs: the page must show what this run produces
    quickstart = nbformat.read(ROOT / "notebooks" / "01-quickstart.ipynb", as_version=4)
    for cell in quickstart.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
    nbformat.write(quickstart, root / "quickstart.ipynb")

    # a notebook that touches no widget: errors it shows belong to the front end itself
    empty = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("1 + 1")])
    empty.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(empty, root / "baseline.ipynb")
    proc, base = start_jupyter(root, request.param, session_cache(tmp_path_factory))
    collection = nbformat.v4.new_notebook(
        cells=[
            nbformat.v4.new_code_cell(
                "import numpy as np\n"
                "import mapwidget as mw\n"
                "from mapwidget import datasets\n"
                "target, _ = datasets.creature(3)\n"
                "sources = [datasets.demo_pair(subdivisions=3, inflate=f).target for f in (1.3, 1.8)]\n"
                "mw.CollectionInspector(sources, target, [np.arange(target.n_vertices)] * 2, k=20, k_source=100)"
            ),
            # two maps of one pair, the second with half its entries reversed
            nbformat.v4.new_code_cell(
                "d = datasets.demo_pair(subdivisions=3)\n"
                "half = d.source.n_vertices // 2\n"
                "scrambled = d.map.copy()\n"
                "scrambled[:half] = d.map[::-1][:half]\n"
                "mw.CompareInspector(d.source, d.target, {'demo': d.map, 'scrambled': scrambled}, k=10)"
            ),
        ]
    )
    collection.metadata["kernelspec"] = empty.metadata["kernelspec"]
    nbformat.write(collection, root / "collection.ipynb")
    data = os.environ.get("MAPWIDGET_DATA")
    if data and Path(data).is_dir():
        real = nbformat.v4.new_notebook(
            cells=[
                nbformat.v4.new_code_cell(
                    "import mapwidget as mw\n"
                    f"d = {str(Path(data).resolve() / 'tiny')!r}\n"
                    "mw.MapInspector.from_files(d + '/tiny_lion_ref.off', d + '/tiny_cat_ref.off', d + '/tiny_lion2cat.txt', k=20, k_max=30)"
                )
            ]
        )
        real.metadata["kernelspec"] = empty.metadata["kernelspec"]
        nbformat.write(real, root / "real_pair.ipynb")
    if request.param == "lab":
        # separate workspaces, so that neither page restores the other's tabs
        url, baseline_url = (
            f"{base}/lab/workspaces/quickstart/tree/quickstart.ipynb",
            f"{base}/lab/workspaces/baseline/tree/baseline.ipynb",
        )
    else:
        url, baseline_url = f"{base}/notebooks/quickstart.ipynb", f"{base}/notebooks/baseline.ipynb"
    yield request.param, url, baseline_url
    stop_jupyter(proc)


def _shape_mask(shot):
    """Pixels that differ from the background (taken a few pixels in from the corners)."""
    corners = np.array([shot[5, 5], shot[5, -6], shot[-6, 5], shot[-6, -6]])
    background = np.median(corners, axis=0)
    return np.abs(shot - background).sum(axis=2) > 30


def _serious(errors, baseline):
    return [e for e in errors if e not in baseline and "Failed to load resource" not in e]


def _record_errors(pg, errors):
    pg.on("pageerror", lambda exc: errors.append(f"pageerror: {exc}"))
    pg.on("console", lambda msg: errors.append(f"console {msg.type}: {msg.text}") if msg.type == "error" else None)


def _open_notebook(context, url, errors=None, height=1400):
    """Open a notebook, run all cells, wait for two canvases and an idle kernel."""
    pg = context.new_page()
    pg.set_viewport_size({"width": 1400, "height": height})
    if errors is not None:
        _record_errors(pg, errors)
    pg.goto(url)
    pg.wait_for_function(KERNEL_IDLE_JS, timeout=120_000)
    pg.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
    # the inspector's two canvases, then whatever the later cells draw
    pg.wait_for_function("() => document.querySelectorAll('.jupyter-widgets canvas').length >= 2", timeout=180_000)
    pg.wait_for_function(KERNEL_IDLE_JS, timeout=180_000)
    _wait_drawn(pg, 2)  # WebGL draws a canvas a moment after it appears
    return pg


def _wait_drawn(scope, n):
    """Wait until the first ``n`` widget canvases of ``scope`` (a page or a cell) show something."""
    canvases = _canvases(scope)
    page = scope.page if hasattr(scope, "page") else scope
    wait_until(
        lambda: all(png_array(canvases.nth(i).screenshot()).std() > 10 for i in range(n)),
        timeout=60,
        what=f"{n} canvases to be drawn",
        pause=page.wait_for_timeout,
    )


@pytest.fixture(scope="module")
def page(server):
    from playwright.sync_api import sync_playwright

    front_end, url, baseline_url = server
    out = ARTIFACTS / front_end
    out.mkdir(parents=True, exist_ok=True)
    errors = []
    with sync_playwright() as p:
        browser = launch_chromium(p)
        # one context for the module's pages: they share the HTTP cache (scripts fetched once)
        context = browser.new_context()
        # Notebook 7.6 raises "Cannot read properties of undefined (reading
        # 'schema')" on every page, an empty notebook included; what the front end
        # reports on a widget-free notebook is its own and is subtracted below.
        baseline = []
        pg = context.new_page()
        _record_errors(pg, baseline)
        pg.goto(baseline_url)
        pg.wait_for_function(KERNEL_IDLE_JS, timeout=120_000)
        # run its one cell: once its answer shows, the front end has done all its loading
        pg.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
        pg.wait_for_function(
            "() => [...document.querySelectorAll('.jp-OutputArea-output')].some(e => e.innerText.trim() === '2')"
        )
        pg.close()
        errors.append(("baseline", set(baseline)))
        pg = _open_notebook(context, url, errors, height=1600)
        pg.screenshot(path=str(out / "page.png"), full_page=True)
        yield front_end, pg, errors, out, context
        browser.close()


def _canvases(pg):
    return pg.locator(".jupyter-widgets canvas")


def _snap(canvases, names, out):
    """Screenshots of the first ``len(names)`` canvases, each saved as ``out/<name>.png``."""
    shots = []
    for i, name in enumerate(names):
        c = canvases.nth(i)
        centre_in_view(c)
        shots.append(png_array(c.screenshot(path=str(out / f"{name}.png"))))
    return shots


def _shots(pg, out, tag):
    """The page's source and target canvases."""
    return _snap(_canvases(pg), [f"{tag}-source", f"{tag}-target"], out)


def _cell_shots(cell, out, tag):
    """Every canvas of one notebook cell."""
    canvases = _canvases(cell)
    return _snap(canvases, [f"{tag}-{i}" for i in range(canvases.count())], out)


def _recoloured(a, b):
    return np.abs(a - b).mean() > 0.5


def _touched(a, b):
    """Some pixels changed (a marked point is a few pixels, far below a recolouring's mean change)."""
    return (np.abs(a - b).sum(axis=2) > 30).any()


def _click_and_wait(pg, locator, before, out, tag, changed=_recoloured, cell=None):
    """Click, then wait (at most 60 s) until ``changed(after, before)`` holds on both
    canvases (on every canvas of ``cell`` when given)."""
    return _act_and_wait(pg, locator.click, before, out, tag, changed, cell)


def _act_and_wait(pg, act, before, out, tag, changed=_recoloured, cell=None):
    """``act()``, then wait as :func:`_click_and_wait` does (the last screenshots, changed or not,
    after 60 s: the caller's assertion says what did not happen)."""
    act()

    def changed_shots():
        shots = _shots(pg, out, tag) if cell is None else _cell_shots(cell, out, tag)
        return shots if all(changed(a, b) for a, b in zip(shots, before)) else None

    return wait_until(changed_shots, timeout=60, what=f"every canvas to change ({tag})", pause=pg.wait_for_timeout)


def test_no_widget_errors(page):
    _, pg, errors, _, _ = page
    text = pg.locator("body").inner_text()
    for bad in BAD_TEXT:
        assert bad not in text
    (_, baseline), *seen = errors
    serious = _serious(seen, baseline)
    assert not serious, serious
    with open(page[3] / "console-errors.txt", "w") as fh:
        fh.write(
            "front end's own (also on a widget-free notebook):\n"
            + "\n".join(sorted(baseline))
            + "\nquickstart:\n"
            + "\n".join(seen)
            + "\n"
        )


def test_canvases_are_present_sized_and_not_blank(page):
    _, pg, _, out, _ = page
    canvases = _canvases(pg)
    assert canvases.count() == 2
    for i in range(2):
        box = canvases.nth(i).bounding_box()
        assert abs(box["width"] - CANVAS[0]) <= 2 and abs(box["height"] - CANVAS[1]) <= 2, box
    for shot in _shots(pg, out, "initial"):
        assert shot.std() > 10, "a 3D canvas looks blank"
        # the shape covers a good part of the canvas (framed, not a speck)
        covered = _shape_mask(shot).mean()
        assert 0.08 < covered < 0.9, covered


def test_singular_value_plot_is_shown(page):
    _, pg, _, _, _ = page
    sizes = pg.evaluate(
        "() => Array.from(document.querySelectorAll('.jupyter-widgets img')).map(i => [i.naturalWidth, i.naturalHeight])"
    )
    assert any(w >= 300 and h >= 200 for w, h in sizes), sizes


def test_next_indicator_and_global_view_change_both_canvases(page):
    _, pg, _, out, _ = page
    before = _shots(pg, out, "before")
    after = _click_and_wait(pg, pg.get_by_role("button", name="▶").first, before, out, "next")
    for a, b in zip(after, before):
        assert np.abs(a - b).mean() > 0.5, "colours did not change after ▶"
    glob = _click_and_wait(pg, pg.get_by_text("global view (XYZ colour transfer)").first, after, out, "global")
    for a, b in zip(glob, after):
        assert np.abs(a - b).mean() > 0.5, "colours did not change for the global view"


def test_texture_view_draws_per_face_checks_and_goes_back(page):
    """The texture view adds a mesh with corners of its own per face to each scene (after
    display): it must render, and the indicator view come back when chosen again."""
    _, pg, errors, out, _ = page
    (_, baseline), *seen = errors
    before = _shots(pg, out, "before-texture")
    texture = _click_and_wait(pg, pg.get_by_role("button", name="texture", exact=True).first, before, out, "texture")
    for a, b in zip(texture, before):
        assert np.abs(a - b).mean() > 0.5, "the texture view did not recolour the shapes"
        assert _shape_mask(a).mean() > 0.05, "a texture view is empty"
    back = _click_and_wait(pg, pg.get_by_role("button", name="indicators", exact=True).first, texture, out, "back")
    for a, b in zip(back, before):
        assert np.abs(a - b).mean() < 0.5, "the indicator view did not come back"
    assert not _serious(errors[1:], baseline), _serious(errors[1:], baseline)


def test_up_menu_stands_both_shapes_on_another_axis_and_back(page):
    """The "up" menu (#32): choosing -y turns the source upside down and the target with it
    (new positions reach the front end and are drawn); "auto" brings the first picture back."""
    _, pg, _, out, _ = page
    menu = pg.locator(".widget-dropdown", has=pg.locator("label", has_text="up")).locator("select").first
    assert menu.input_value() == "auto"
    before = _shots(pg, out, "before-up")
    flipped = _act_and_wait(pg, lambda: menu.select_option("-y"), before, out, "up-minus-y")
    for side, a, b in zip(("source", "target"), flipped, before):
        assert _recoloured(a, b), f"the {side} was not drawn on its new up"
        assert _shape_mask(a).mean() > 0.05 and not _edges_touched(a), f"the {side} is not framed on its new up"
    back = _act_and_wait(pg, lambda: menu.select_option("auto"), flipped, out, "up-auto")
    for a, b in zip(back, before):
        assert np.abs(a - b).mean() < 0.5, "auto did not bring the first picture back"


def _drag(pg, canvas, dx=90, dy=10):
    """Drag across ``canvas`` and wait until the kernel has passed the new pose on (linked cameras
    follow each other through Python when a drag ends)."""
    box = canvas.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2

    def drag():
        pg.mouse.move(x, y)
        pg.mouse.down()
        pg.mouse.move(x + dx, y + dy, steps=10)
        pg.mouse.up()

    handled(pg, drag)


def _canvas_only(shot):
    """A canvas's screenshot without the page around it: at a fractional offset the screenshot
    takes one more row or column of the page, on either side. Of the first and the last row (or
    column) the one with fewer pixels of the canvas's background goes: a framed shape leaves the
    canvas's edges background, and the page beside it (white in JupyterLab, a grey border in
    Notebook 7) is not."""
    canvas = ~_shape_mask(shot)
    for axis, size in ((0, CANVAS[1]), (1, CANVAS[0])):
        while shot.shape[axis] > size:
            first, last = canvas.take(0, axis=axis).mean(), canvas.take(-1, axis=axis).mean()
            keep = slice(1, None) if first < last else slice(None, -1)
            shot, canvas = (shot[keep], canvas[keep]) if axis == 0 else (shot[:, keep], canvas[:, keep])
    return shot


def _edges_touched(shot, band=2):
    """The canvas edges (top, bottom, left, right) that shape pixels reach."""
    m = _shape_mask(_canvas_only(shot))
    edges = {"top": m[:band], "bottom": m[-band:], "left": m[:, :band], "right": m[:, -band:]}
    return [name for name, strip in edges.items() if strip.any()]


def test_shapes_stay_in_their_canvases_whichever_way_they_are_turned(page):
    """Framing (#19): each shape fits its canvas at every rotation. The source view is
    dragged four ways (the cameras are linked, so both turn); no shape pixel reaches
    an edge of either canvas, and both shapes are still seen."""
    _, pg, _, out, _ = page
    canvases = _canvases(pg)
    centre_in_view(canvases.nth(0))
    shots = _shots(pg, out, "framed-start")
    for i, (dx, dy) in enumerate([(0, 0), (160, 0), (0, 140), (-220, 70), (90, -220)]):
        if dx or dy:
            before = shots
            _drag(pg, canvases.nth(0), dx, dy)
            shots = _shots(pg, out, f"framed-{i}")
            assert all(_recoloured(a, b) for a, b in zip(shots, before)), f"drag {i} did not turn both views"
        for side, shot in zip(("source", "target"), shots):
            assert _shape_mask(shot).mean() > 0.05, f"the {side} view is empty after drag {i}"
            assert not _edges_touched(shot), f"the {side} reaches the {_edges_touched(shot)} edge(s) after drag {i}"


def test_linked_cameras_move_together_and_unlink(page):
    _, pg, _, out, _ = page
    canvases = _canvases(pg)
    centre_in_view(canvases.nth(0))
    before = _shots(pg, out, "before-drag")
    _drag(pg, canvases.nth(0))
    after = _shots(pg, out, "linked-drag")
    assert np.abs(after[0] - before[0]).mean() > 0.5, "dragging did not rotate the source view"
    assert np.abs(after[1] - before[1]).mean() > 0.5, "the linked target view did not follow"
    # both views still show their shape, seen from the same new side
    masks = [_shape_mask(s) for s in after]
    assert all(0.05 < m.mean() < 0.9 for m in masks), [m.mean() for m in masks]
    iou = (masks[0] & masks[1]).sum() / (masks[0] | masks[1]).sum()
    assert iou > 0.4, iou
    handled(pg, pg.get_by_text("link cameras").first.click)
    before = _shots(pg, out, "before-unlinked")
    _drag(pg, canvases.nth(0), dx=-120)
    after = _shots(pg, out, "unlinked-drag")
    assert np.abs(after[0] - before[0]).mean() > 0.5
    assert np.abs(after[1] - before[1]).mean() < 0.05, "the target moved although the cameras are unlinked"
    assert _shape_mask(after[1]).mean() > 0.05, "the target view is empty"


def test_double_click_picks_a_vertex(page):
    _, pg, _, out, _ = page
    canvas = _canvases(pg).nth(0)
    shot = _shots(pg, out, "before-pick")[0]
    # double-click on a pixel of the shape (not the background)
    mask = _shape_mask(shot)
    ys, xs = np.nonzero(mask)
    k = len(xs) // 2
    box = canvas.bounding_box()
    scale = box["width"] / shot.shape[1]
    pg.mouse.dblclick(box["x"] + xs[k] * scale, box["y"] + ys[k] * scale)
    pg.wait_for_function("() => document.body.innerText.includes('vertex x =')", timeout=30_000)
    text = pg.locator("body").inner_text()
    assert "local area ratio" in text
    pg.screenshot(path=str(out / "picked.png"), full_page=True)


def test_marked_vertex_and_wireframe_are_drawn(page):
    """After a pick, "mark vertex" draws a point on each shape (pythreejs Points), and
    the wireframe check box draws the edges over both surfaces."""
    _, pg, _, out, _ = page
    if "vertex x =" not in pg.locator("body").inner_text():
        test_double_click_picks_a_vertex(page)
    before = _shots(pg, out, "before-mark")
    marked = _click_and_wait(
        pg, pg.get_by_role("button", name="mark vertex").first, before, out, "marked", changed=_touched
    )
    changed = [np.abs(a - b).sum(axis=2) > 30 for a, b in zip(marked, before)]
    # a point on each shape: a few pixels change, not the whole picture
    assert all(0 < c.sum() and c.mean() < 0.05 for c in changed), [int(c.sum()) for c in changed]
    wire = _click_and_wait(pg, pg.get_by_text("wireframe").first, marked, out, "wireframe")
    for a, b in zip(wire, marked):
        assert np.abs(a - b).mean() > 0.5, "the wireframe did not appear"
    handled(pg, pg.get_by_text("wireframe").first.click)
    handled(pg, pg.get_by_role("button", name="clear marks").first.click)


@pytest.fixture(scope="module")
def collection_page(server, page):
    """The notebook with a CollectionInspector (cell 1) and a CompareInspector (cell 2), run once."""
    front_end, url, _ = server
    errors = []
    pg = _open_notebook(page[4], url.replace("quickstart", "collection"), errors)
    pg.wait_for_function("() => document.querySelectorAll('.jupyter-widgets canvas').length >= 6", timeout=120_000)
    _wait_drawn(pg, 6)
    yield pg, errors, ARTIFACTS / front_end
    pg.close()


def _cell(pg, i):
    return pg.locator(".jp-CodeCell").nth(i)


def _click_in_cell(cell, name, before, out, tag):
    """Click a cell's button, then wait until every canvas of the cell is recoloured."""
    button = cell.get_by_role("button", name=name, exact=True).first
    return _click_and_wait(cell.page, button, before, out, tag, cell=cell)


def test_collection_inspector_switches_maps_and_shows_the_texture(page, collection_page):
    """CollectionInspector on a generated collection: both views render, the bar
    chart is there, choosing another map shows that map's shape, and the texture
    view carries the target's checks to the source shown and comes back."""
    (_, baseline), *_ = page[2]
    pg, errors, out = collection_page
    cell = _cell(pg, 0)
    first = _cell_shots(cell, out, "collection")
    assert len(first) == 2
    for shot in first:
        covered = _shape_mask(shot).mean()
        assert shot.std() > 10 and 0.05 < covered < 0.9, covered
    assert cell.locator(".jupyter-widgets img").count() >= 1  # the per-map bars
    menu = cell.locator(".jupyter-widgets select").first
    views = {}
    for option in ("0: creature (posed, inflated)", "1: creature (posed, inflated)"):
        i = option[0]
        handled(pg, lambda option=option: menu.select_option(label=option))
        pg.wait_for_function(f"() => document.body.innerText.includes('shown: map {i}')", timeout=30_000)
        _wait_drawn(cell, 2)
        views[i] = _cell_shots(cell, out, f"collection-map{i}")
    # the two sources have heads inflated 1.3x and 1.8x: their pictures differ
    assert np.abs(views["0"][0] - views["1"][0]).mean() > 0.5
    texture = _click_in_cell(cell, "texture", views["1"], out, "collection-texture")
    for a, b in zip(texture, views["1"]):
        assert _recoloured(a, b), "the texture view did not recolour the collection's shapes"
        assert _shape_mask(a).mean() > 0.05, "a texture view is empty"
    back = _click_in_cell(cell, "joint", texture, out, "collection-joint")
    for a, b in zip(back, views["1"]):
        assert np.abs(a - b).mean() < 0.5, "the joint view did not come back"
    text = pg.locator("body").inner_text()
    for bad in BAD_TEXT:
        assert bad not in text
    assert not _serious(errors, baseline), errors


def test_compare_inspector_texture_view_carries_one_pattern_by_each_map(page, collection_page):
    """CompareInspector's texture view in the browser: all four canvases take the
    per-face checks, the scrambled map's source shows other checks than the good
    map's, and the score view comes back."""
    (_, baseline), *_ = page[2]
    pg, errors, out = collection_page
    cell = _cell(pg, 1)
    before = _cell_shots(cell, out, "compare")
    assert len(before) == 4  # per column: source, target
    for shot in before:
        assert shot.std() > 10 and _shape_mask(shot).mean() > 0.05
    start = cell.locator(".widget-toggle-buttons .mod-active").first.inner_text()
    texture = _click_in_cell(cell, "texture", before, out, "compare-texture")
    for a, b in zip(texture, before):
        assert _recoloured(a, b), "the texture view did not recolour every compare canvas"
        assert _shape_mask(a).mean() > 0.05, "a texture view is empty"
    # the same target pattern carried by two maps: the sources' checks differ
    assert np.abs(texture[0] - texture[2]).mean() > 0.5
    back = _click_in_cell(cell, start, texture, out, "compare-back")
    for a, b in zip(back, before):
        assert np.abs(a - b).mean() < 0.5, f"the {start} view did not come back"
    assert not _serious(errors, baseline), errors


def test_real_pair_renders(server, page, data):
    """The tiny lion -> cat pair from MAPWIDGET_DATA, read from files, in the same front end."""
    front_end, url, _ = server
    context = page[4]
    out = ARTIFACTS / front_end
    pg = _open_notebook(context, url.replace("quickstart", "real_pair"))
    shots = _shots(pg, out, "real-pair")
    text = pg.locator("body").inner_text()
    pg.close()
    for bad in BAD_TEXT:
        assert bad not in text
    for shot in shots:
        covered = _shape_mask(shot).mean()
        assert shot.std() > 10 and 0.05 < covered < 0.9, covered
    assert "tiny_lion_ref" in text and "tiny_cat_ref" in text
