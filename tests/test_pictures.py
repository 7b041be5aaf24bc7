"""One picture per view, drawn by every renderer (issue #38).

Every inspector in every view composes one :class:`~mapwidget.viz.picture.Picture`;
its PNG (matplotlib), its offline page (the viewer's data) and its live widget
(pythreejs, the colour bar and headings) carry that picture's text. On
023d3ac (before pictures) the same comparison failed for 8 of these 12 cases:
the PNG's bar said "w1 and the source panel", the global view's PNG showed w1,
the regions and score PNGs were the diagnosis figure, the error PNG had no
target, and the compare inspector's page and live bar disagreed.
"""

from __future__ import annotations

import html
import json
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

pytest.importorskip("pythreejs")

import mapwidget as mw
from mapwidget import datasets
from mapwidget.viz.display import VIEWS, offered_views
from mapwidget.viz.mpl import SV_SPAN, plain, plot_singular_values
from mapwidget.viz.theme import THEME

VIZ = Path(mw.__file__).parent / "viz"


def _flat(text: str) -> str:
    return " ".join(text.split())


def _png_texts(fig) -> str:
    """Every text of a figure, in drawing order, as one line."""
    texts = []
    for ax in fig.axes:
        texts += [ax.get_title(), ax.get_xlabel(), *(t.get_text() for t in ax.texts)]
    texts += [t.get_text() for t in fig.texts]
    return _flat(" ".join(texts))


def _titles(fig) -> list[str]:
    return [ax.get_title() for ax in fig.axes if ax.name == "3d"]


def _page(ins) -> dict:
    data = json.loads(ins.page().split('<script type="application/json" id="data">')[1].split("</script>")[0])
    return data


def _strip(value: str) -> str:
    return html.unescape(re.sub(r"<[^>]+>", "", value))


@pytest.fixture(scope="module")
def demo():
    return datasets.demo_pair(subdivisions=2)


def _map(d):
    return mw.MapInspector(d.source, d.target, d.map, k=8, k_max=10, t_true=np.arange(d.source.n_vertices))


def _compare(d):
    return mw.CompareInspector(d.source, d.target, {"a": d.map, "b": np.arange(d.source.n_vertices)}, k=8)


def _collection(d):
    return mw.CollectionInspector(
        [d.source, d.source], d.target, [d.map, np.arange(d.source.n_vertices)], k=8, k_source=40
    )


CASES = (
    [("map", v) for v in (*offered_views({"analysis", "diagnosis", "map", "truth"}), "global")]
    + [("compare", v) for v in offered_views({"analysis", "diagnosis", "map"})]
    + [("collection", v) for v in offered_views({"collection", "map"})]
)
MAKE = {"map": _map, "compare": _compare, "collection": _collection}


@pytest.mark.parametrize("kind, view", CASES)
def test_every_path_draws_the_same_picture(demo, kind, view):
    ins = MAKE[kind](demo)
    if view == "global":
        ins.global_view = True
    else:
        ins.view = view
    picture = ins.picture()
    assert picture.view == view and ins.status.value == ""
    # the PNG: each pane's title and label over it, the bar's label, the notes and the readout
    fig = ins._snapshot_figure()
    try:
        titles = _titles(fig)
        for pane in picture.panes:
            assert plain(f"{pane.title}\n{pane.label}" if pane.label else pane.title) in titles, (pane.id, titles)
        shown = _png_texts(fig)
        for text in (picture.bar.label, *picture.notes, *picture.readout):
            assert _flat(plain(text)) in shown, (text, shown)
    finally:
        plt.close(fig)
    # the page: it opens on this picture, with the same words
    data = _page(ins)
    start = data["pictures"][data["start"]]
    assert start["title"] == picture.title and start["view"] == view
    assert start["bar"]["label"] == picture.bar.label
    assert [(p["title"], p["label"]) for p in start["panes"]] == [(p.title, p.label) for p in picture.panes]
    assert start["notes"] == list(picture.notes) and start["readout"] == list(picture.readout)
    # the live widget: the same bar label (typeset), the same colours in its views
    assert _strip(ins.colorbar.label.value) == picture.bar.label
    if kind == "map":
        for heading, pane in zip(ins.headings, picture.panes):
            assert _strip(heading.value).endswith(pane.label)
        views = [ins.source_view, ins.target_view]
    elif kind == "compare":
        views = [v for pair in zip(ins.source_views, ins.target_views) for v in pair]
    else:
        views = [ins.source_view(ins.selected_map), ins.target_view]
    for view_, pane in zip(views, picture.panes):
        if pane.face_rgb is not None:
            np.testing.assert_array_equal(view_.face_colors.array[::3], np.rint(np.clip(pane.face_rgb, 0, 1) * 255))
        else:
            np.testing.assert_array_equal(view_.colors.array, np.rint(np.clip(pane.vertex_rgb, 0, 1) * 255))


def test_the_global_views_png_is_the_global_view(demo):
    ins = _map(demo)
    ins.global_view = True
    fig = ins._snapshot_figure()
    try:
        assert _titles(fig)[0].endswith("XYZ of T(x)")  # not the indicator w1
        assert not any(ax.name != "3d" and ax.get_xlabel().startswith("w1") for ax in fig.axes)
    finally:
        plt.close(fig)


def test_a_view_computes_only_what_its_picture_needs():
    d = datasets.demo_pair(subdivisions=2)
    ins = mw.MapInspector(d.source, d.target, d.map, k=8, k_max=10)
    for view in ("texture", "indicators"):
        ins.view = view
        assert ins.diagnosis is None, f"the {view} view made a diagnosis"
    assert ins.picture("texture").computed == frozenset({"map"})
    assert ins.picture("indicators").computed == frozenset({"analysis"})
    ins.view = "regions"
    assert ins.diagnosis is not None and ins.picture().computed == frozenset({"diagnosis"})


def test_a_page_lists_pictures_and_carries_the_theme(demo):
    ins = _map(demo)
    data = _page(ins)
    assert data["theme"] == THEME.to_json()
    titles = [p["title"] for p in data["pictures"]]
    assert titles[0] == f"stretch: #1, s = {ins.analysis.singular_values[0]:.3f}"
    assert {"global view (XYZ colour transfer)", "regions", "score", "texture", "true error"} <= set(titles)
    # each shape is sent once, every picture names it
    assert [s["id"] for s in data["shapes"]] == ["source", "target"]
    assert all([p["shape"] for p in pic["panes"]] == ["source", "target"] for pic in data["pictures"])


def test_a_singular_value_axis_of_round_off_has_no_offset_text():
    """An identity map of a sphere: every s is 1 up to round-off; the axis shows 1, not 1e-10+1."""
    fig, ax = plt.subplots()
    s = 1 + 1e-10 * np.random.default_rng(0).standard_normal(10)
    plot_singular_values(ax, s, selected=0)
    fig.canvas.draw()
    lo, hi = ax.get_ylim()
    assert hi - lo == pytest.approx(SV_SPAN) and lo < 1 < hi
    assert ax.yaxis.get_offset_text().get_text() == ""
    plt.close(fig)
    sphere = datasets.icosphere(3)
    fig = mw.plot_analysis(mw.analyze_map(sphere, sphere, np.arange(sphere.n_vertices), k=10))
    fig.canvas.draw()
    assert all(ax.yaxis.get_offset_text().get_text() == "" for ax in fig.axes if ax.name != "3d")
    plt.close(fig)


def test_no_view_name_is_branched_on_outside_the_registry():
    """Only mapwidget.viz.display decides what a view shows (the issue's own grep)."""
    branch = re.compile(r"view (==|!=|in \()")
    found = [
        f"{path.name}:{n}"
        for path in sorted(VIZ.glob("*.py"))
        if path.name != "display.py"
        for n, line in enumerate(path.read_text().splitlines(), 1)
        if branch.search(line)
    ]
    assert found == []


def test_renderers_take_their_constants_from_the_theme():
    """The background, lights and chart colours are written once, in the theme."""
    literals = [THEME.background, THEME.stretch, THEME.shrink, THEME.note, "0xe9ebef", "#1a1a1a", "tab:red"]
    lights = re.compile(r"(Light\([^)]*\d\.\d|intensity=\d)")  # a light with an intensity of its own
    for name in ("viewer.js", "scene.py", "html.py", "mpl.py", "plot.py", "widget.py", "inspector.py", "compare.py"):
        text = (VIZ / name).read_text()
        assert not [x for x in literals if x in text] and not lights.search(text), name


def test_every_registered_view_composes_a_picture(demo):
    """A new view is one entry in VIEWS: each inspector that has what it needs offers it."""
    ins = _map(demo)
    for name, view in VIEWS.items():
        if view.needs <= ins._has:
            assert name in ins.views and ins.picture(name).view == name
