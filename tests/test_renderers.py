"""Renderers (issue #21): the widget, the inline page, or the picture, chosen or detected per host."""

import base64
import html
import json
import os
import re
import sys
import types
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pythreejs")

import mapwidget as mw
from mapwidget import datasets
from mapwidget.viz import rendering as module

from helpers import page_colours

WIDGET = "application/vnd.jupyter.widget-view+json"
NAME = "<img src=x onerror=alert(1)>"


@pytest.fixture
def host(monkeypatch):
    """A host with no renderer chosen, no MAPWIDGET_RENDERER, not VS Code, not Colab."""
    monkeypatch.setattr(mw.renderers, "_chosen", None)
    for name in ("MAPWIDGET_RENDERER", "VSCODE_PID"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.delitem(sys.modules, "google.colab", raising=False)
    return monkeypatch


@pytest.fixture(scope="module")
def demo():
    d = datasets.demo_pair(subdivisions=3)
    source = mw.Shape(d.source.vertices, d.source.faces, name=NAME)
    return d, mw.MapInspector(source, d.target, d.map, k=10, k_max=20)


def _page(bundle):
    """The page inside an html bundle's iframe, and its data."""
    match = re.fullmatch(
        r'<iframe srcdoc="(.*)" sandbox="allow-scripts" style="[^"]*"></iframe>', bundle["text/html"], re.S
    )
    assert match, bundle["text/html"][:200]
    text = html.unescape(match.group(1))
    data = json.loads(text.split('<script type="application/json" id="data">')[1].split("</script>")[0])
    return text, data


def test_the_default_is_detected_and_a_choice_wins(host):
    assert mw.renderers.default == "widget"
    host.setenv("VSCODE_PID", "4242")  # VS Code sets it for the kernels it starts
    assert mw.renderers.default == "anywidget"
    host.delenv("VSCODE_PID")
    host.setitem(sys.modules, "google.colab", types.ModuleType("google.colab"))  # what Colab imports
    assert mw.renderers.default == "anywidget"
    host.delitem(sys.modules, "google.colab")
    running = types.ModuleType("marimo")
    running.running_in_notebook = lambda: True  # a marimo notebook's kernel
    host.setitem(sys.modules, "marimo", running)
    assert mw.renderers.default == "anywidget"
    running.running_in_notebook = lambda: False  # marimo imported in a plain kernel
    assert mw.renderers.default == "widget"
    host.setitem(sys.modules, "google.colab", types.ModuleType("google.colab"))
    host.setenv("MAPWIDGET_RENDERER", "png")
    assert mw.renderers.default == "png"  # the environment wins over the detection
    mw.renderers.default = "widget"
    assert mw.renderers.default == "widget"  # and the choice over both
    mw.renderers.default = None
    assert mw.renderers.default == "png"


def test_an_unknown_renderer_is_refused_in_one_line(host):
    with pytest.raises(
        ValueError,
        match=r"^mapwidget.renderers.default must be one of 'widget', 'anywidget', 'html', 'png'; got 'wigdet'$",
    ):
        mw.renderers.default = "wigdet"
    assert mw.renderers.default == "widget"  # nothing changed
    host.setenv("MAPWIDGET_RENDERER", "browser")
    with pytest.raises(
        ValueError,
        match=r"^the environment variable MAPWIDGET_RENDERER must be one of 'widget', 'anywidget', 'html', 'png'; got 'browser'$",
    ):
        _ = mw.renderers.default


def test_a_kernel_started_by_vs_code_detects_the_live_view(host):
    from jupyter_client.manager import start_new_kernel

    km, kc = start_new_kernel(env={**os.environ, "VSCODE_PID": "4242", "MAPWIDGET_PROGRESS": "off"})
    try:
        out = []
        kc.execute_interactive(
            "import mapwidget as mw; print(mw.renderers.default)",
            output_hook=lambda m: out.append(m["content"].get("text", "")) if m["msg_type"] == "stream" else None,
            timeout=120,
        )
        assert "".join(out).strip() == "anywidget"
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)


def test_png_gives_only_the_picture(host, demo):
    _, ins = demo
    mw.renderers.default = "png"
    bundle = ins._repr_mimebundle_()
    assert set(bundle) == {"image/png", "text/plain"} and bundle["image/png"][:8] == b"\x89PNG\r\n\x1a\n"


def test_widget_gives_the_widget_and_the_picture(host, demo):
    _, ins = demo
    bundle = ins._repr_mimebundle_()
    assert WIDGET in bundle and "image/png" in bundle and "text/html" not in bundle


def test_html_gives_the_inspectors_page_in_its_state(host, demo):
    d, ins = demo
    mw.renderers.default = "html"
    ins.view, ins.end, ins.index = "indicators", "stretch", 3
    bundle = ins._repr_mimebundle_()
    assert WIDGET not in bundle and "image/png" in bundle and bundle["text/plain"] == repr(ins)
    text, data = _page(bundle)
    assert "http://" not in text.split('<script type="module">')[0] and "THREE" in text
    labels = [p["title"] for p in data["pictures"]]
    start = data["pictures"][data["start"]]
    assert start["chart"]["selected"] == ins.selected_index == 2  # indicator 3 as set from Python
    assert "global view (XYZ colour transfer)" in labels and "regions" in labels and "score" in labels
    assert [s["id"] for s in data["shapes"]] == ["source", "target"] and data["shapes"][0]["name"] == NAME
    # written to 6 significant digits (what a page shows is 3; the rest would be round-off)
    np.testing.assert_allclose(start["chart"]["values"], ins.analysis.singular_values, rtol=1e-5)
    # the page shows what the inspector paints: the colours of the current state are its colours
    np.testing.assert_array_equal(page_colours(data, start["panes"][0]), ins.source_view.colors.array)
    ins.view = "score"  # displayed again: the new state
    _, data = _page(ins._repr_mimebundle_())
    assert data["pictures"][data["start"]]["title"] == "score"
    ins.view = "indicators"
    # a name with markup is text: escaped in the srcdoc attribute, and data in the page
    assert "<img src=x" not in bundle["text/html"] and "<img src=x" not in text.split("<script")[0]


def test_compare_and_collection_inspectors_render_as_pages(host, demo):
    d, _ = demo
    mw.renderers.default = "html"
    comp = mw.CompareInspector(d.source, d.target, {"demo": d.map, "identity": np.arange(d.source.n_vertices)}, k=10)
    _, data = _page(comp._repr_mimebundle_())
    assert [s["id"] for s in data["shapes"]] == ["source-0", "target-0", "source-1", "target-1"]
    assert {"score", "regions"} <= {p["title"] for p in data["pictures"]}
    ids = [s["id"] for s in data["shapes"]]
    assert all([ids.index(pane["shape"]) for pane in p["panes"]] == [0, 1, 2, 3] for p in data["pictures"])
    coll = mw.CollectionInspector([d.source, d.target], d.target, [d.map, np.arange(d.target.n_vertices)], k=10)
    coll.function = 2
    _, data = _page(coll._repr_mimebundle_())
    start = data["pictures"][data["start"]]
    assert start["title"].startswith("joint function w2: ") and len(start["panes"]) == 2
    assert start["panes"][1]["shape"] == "target"


def test_what_inline_pages_weigh(host, demo):
    """Five inspectors shown as pages: each carries three.js (0.67 MB) and its data once."""
    d, ins = demo
    mw.renderers.default = "html"
    sizes = [len(ins._repr_mimebundle_()["text/html"].encode()) for _ in range(5)]
    three = (Path(module.__file__).parent / "vendor" / "three.module.min.js").stat().st_size
    # the page is three.js plus the shapes and their colours: no more than three times the library
    assert all(s == sizes[0] for s in sizes) and three < sizes[0] < 3 * three, (sizes, three)
    print(f"\none inline page of the demo inspector: {sizes[0] / 1e6:.2f} MB; five: {sum(sizes) / 1e6:.2f} MB")


def _figure(text):
    """The data of a figure (mapwidget.viz.html.figure) and its PNG."""
    match = re.fullmatch(
        r'<div class="mapwidget-figure"><script type="application/json">(.*)</script>'
        r'<img class="mw-fallback" alt="[^"]*" src="data:image/png;base64,([A-Za-z0-9+/=]+)"></div>',
        text,
        re.S,
    )
    assert match, text[:200]
    return json.loads(match.group(1)), base64.b64decode(match.group(2))


@pytest.fixture
def offline_page():
    yield
    mw.renderers.offline_page = False


def test_an_output_saves_the_inspectors_page_as_a_figure_only_when_asked(host, demo, offline_page):
    _, ins = demo
    assert mw.renderers.offline_page is False and "text/html" not in ins._repr_mimebundle_()
    mw.renderers.offline_page = True
    ins.view, ins.end, ins.index = "indicators", "shrink", 2
    for renderer in ("widget", "anywidget"):
        mw.renderers.default = renderer
        bundle = ins._repr_mimebundle_()
        assert WIDGET in bundle, renderer
        data, png = _figure(bundle["text/html"])
        # the figure is the page's data, starting at the state shown, with the output's own PNG
        _, page = _page({"text/html": mw.viz.html.iframe(ins.page())})
        assert data == page and png == bundle["image/png"]
        assert data["pictures"][data["start"]]["chart"]["selected"] == ins.selected_index
        # without the viewer: a page of figures loads it once (figures_script)
        assert "three.js r160" not in bundle["text/html"] and '<script type="module"' not in bundle["text/html"]
        # a name with markup stays data: the script holds it escaped, the alt attribute quoted
        assert "<img src=x" not in bundle["text/html"]
    mw.renderers.default = "html"  # its own page, inline, as before
    assert _page(ins._repr_mimebundle_())[1]["title"].startswith(NAME)
    mw.renderers.default = "png"
    assert "text/html" not in ins._repr_mimebundle_()
    ins.end, ins.index = "stretch", 1


def test_offline_page_is_true_or_false(host, offline_page):
    with pytest.raises(ValueError, match=r"^mapwidget.renderers.offline_page must be True or False; got 'yes'$"):
        mw.renderers.offline_page = "yes"
    assert mw.renderers.offline_page is False


def test_a_page_of_figures_gets_the_viewer_once():
    script = mw.viz.html.figures_script()
    assert script.startswith('<script type="module">') and script.endswith("mountFigures();\n</script>")
    assert script.count("three.js r160") == 1 and mw.viz.viewer.module() in script
