"""The live view (issue #39), Python side: one module, state as traits, binary buffers, picks.

The browser checks are tests/test_browser_live.py (JupyterLab without pythreejs, Notebook 7)
and tests/test_browser_marimo.py.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import types

import numpy as np
import pytest

import mapwidget as mw
from mapwidget import datasets
from mapwidget.viz import viewer
from mapwidget.viz.live import LiveView


@pytest.fixture
def live(monkeypatch):
    """Inspectors made here draw through the live view (the "anywidget" renderer)."""
    monkeypatch.setattr(mw.renderers, "_chosen", "anywidget")


@pytest.fixture(scope="module")
def demo():
    return datasets.demo_pair(subdivisions=2)


class Sent:
    """What one widget sends to the front end: state keys and binary bytes per message."""

    def __init__(self, monkeypatch, widget):
        import ipywidgets

        self.messages: list[tuple[dict, list]] = []
        original = ipywidgets.Widget._send

        def spy(w, msg, buffers=None):
            if w is widget:
                self.messages.append((msg, buffers or []))
            return original(w, msg, buffers)

        monkeypatch.setattr(ipywidgets.Widget, "_send", spy)

    def keys(self) -> set[str]:
        return {key for msg, _ in self.messages for key in msg.get("state", {})}

    def nbytes(self) -> int:
        return sum(memoryview(b).nbytes for _, bufs in self.messages for b in bufs)


def test_the_page_and_the_live_view_run_one_module(demo):
    """One viewer: the live widget's _esm is the module every page inlines, viewer.js inside it."""
    module = viewer.module()
    assert LiveView._esm == module and viewer.viewer_source() in module
    a = mw.analyze_map(demo.source, demo.target, demo.map, k=6)
    page = mw.viz.html.page(a, n_functions=1)
    assert module in page  # so a change in one shows in the other
    assert "https://" not in viewer.viewer_source() and "import(" not in viewer.viewer_source()  # no CDN


def test_the_module_is_valid_javascript(tmp_path):
    """``node --check`` on the module as hosts load it (three.js inlined) and on viewer.js alone."""
    node = shutil.which("node")
    if node is None:
        pytest.fail("node is missing: scripts/test.sh installs Debian's nodejs")
    for name, text in (("module.mjs", viewer.module()), ("viewer.mjs", viewer.viewer_source())):
        (tmp_path / name).write_text(text)
        done = subprocess.run([node, "--check", str(tmp_path / name)], capture_output=True, text=True)
        assert done.returncode == 0, (name, done.stderr)


def test_an_index_change_sends_only_the_colours_and_text(live, demo, monkeypatch):
    ins = mw.MapInspector(demo.source, demo.target, demo.map, k=8, k_max=10)
    view = ins.live_view
    assert view is not None and ins.scene is None
    assert [s["id"] for s in view.shapes] == ["source", "target"]
    assert len(view.shapes[0]["positions"]) == 12 * demo.source.n_vertices  # float32 xyz, binary
    sent = Sent(monkeypatch, view)
    ins.index = 2
    # the meshes stay where they are; two colour buffers (a byte a vertex, naming a row of the
    # colour map's table, sent once) and the picture's text travel
    assert sent.keys() == {"colors", "picture"}
    assert sent.nbytes() == demo.source.n_vertices + demo.target.n_vertices
    assert view.picture["title"].startswith("stretch: #2, s = ")
    sent.messages.clear()
    ins.selected_vertex = 3  # a pick: text only, the colours are the same
    assert sent.keys() == {"picture"} and sent.nbytes() == 0
    sent.messages.clear()
    ins.up = "-y"  # a new frame: the meshes are sent again
    assert "shapes" in sent.keys()


def test_picks_and_choices_in_the_view_reach_the_inspector(live, demo):
    ins = mw.MapInspector(demo.source, demo.target, demo.map, k=8, k_max=10)
    view = ins.live_view
    view.picked = 5  # what a double click on the source sends
    assert ins.selected_vertex == 5
    source, target = view.picture["panes"]
    assert source["picked"] == 5 and target["picked"] == int(demo.map[5]) and source["pickable"]
    assert "vertex x = 5 on M" in " ".join(view.picture["readout"])
    ins.selected_vertex = 7  # set in the kernel: marked in the view
    assert view.picture["panes"][0]["picked"] == 7
    view.request = {"name": "view", "value": "texture", "n": 1}  # a control inside the view
    assert ins.view == "texture" and view.picture["panes"][0]["faceted"]
    view.request = {"name": "index", "value": 99, "n": 2}  # refused in one line, nothing changes
    assert "index must be in 1..8" in ins.status.value and ins.index == 1
    view.request = {"name": "no_such_trait", "value": 1, "n": 3}
    assert not hasattr(ins, "no_such_trait")
    ins.linked = False
    ins.wireframe = True
    assert view.linked is False and view.wireframe is True


def test_every_inspector_draws_through_the_live_view(live, demo):
    ident = np.arange(demo.source.n_vertices)
    comp = mw.CompareInspector(demo.source, demo.target, {"a": demo.map, "b": ident}, k=6)
    view = comp.live_view
    assert comp.scene is None and [s["id"] for s in view.shapes] == ["source-0", "target-0", "source-1", "target-1"]
    assert [c["name"] for c in view.picture["columns"]] == ["a", "b"]
    comp.view = "score"
    assert view.picture["title"] == "score" and "magma_r" in view.luts
    coll = mw.CollectionInspector([demo.source, demo.source], demo.target, [demo.map, ident], k=6, k_source=30)
    view = coll.live_view
    assert view.picture["chart"]["kind"] == "bars" and len(view.shapes) == 2
    shown = view.picture["chart"]["selected"]
    coll.map_index = 1 - shown
    assert view.picture["chart"]["selected"] == 1 - shown


def test_the_widget_renderer_keeps_pythreejs(demo):
    ins = mw.MapInspector(demo.source, demo.target, demo.map, k=6, k_max=8)
    assert ins.live_view is None and ins.scene is not None


def test_an_inspector_ending_a_marimo_cell_shows_its_live_view(live, demo, monkeypatch):
    ins = mw.MapInspector(demo.source, demo.target, demo.map, k=6, k_max=8)
    shown = {}
    ui = types.SimpleNamespace(anywidget=lambda widget: shown.setdefault("widget", widget))
    fake = types.ModuleType("marimo")
    fake.ui, fake.image = ui, lambda png: ("image", png)
    monkeypatch.setitem(sys.modules, "marimo", fake)
    assert ins._display_() is ins.live_view and shown["widget"] is ins.live_view
    names = [entry["name"] for entry in ins.live_view.strip]
    assert names == ["view", "end", "index"]  # the controls inside the view, for a host without ipywidgets'
    ins.k = 6
    assert ins.live_view.strip[2]["max"] == 6
    monkeypatch.setattr(mw.renderers, "_chosen", "widget")
    plain = mw.MapInspector(demo.source, demo.target, demo.map, k=6, k_max=8)
    kind, png = plain._display_()  # drawn through pythreejs: marimo shows its picture
    assert kind == "image" and png[:4] == b"\x89PNG"


def test_the_module_is_constant_across_displays(live, demo):
    first = mw.MapInspector(demo.source, demo.target, demo.map, k=6, k_max=8)
    second = mw.MapInspector(demo.source, demo.target, demo.map, k=6, k_max=8)
    assert first.live_view._esm is second.live_view._esm  # data in traits, never a regenerated module
