"""Texture transfer: the target's checks carried to the source through the map, in every view."""

import base64
import json
import re

import numpy as np
import pytest

import mapwidget as mw
from mapwidget import datasets
from mapwidget.shape import Shape
from mapwidget.viz.camera import pair_views
from mapwidget.viz.paints import indicator_paint, texture_paint


def test_texture_carries_the_target_checks_through_the_map():
    d = datasets.demo_pair(subdivisions=3)
    views = pair_views(d.source, d.target, d.map)
    paint = texture_paint(d.source, d.target, d.map, views[1])
    assert paint.faceted and paint.target_face_rgb.shape == (d.target.faces.shape[0], 3)
    # the identity carries every check exactly; so does a map that only renumbers vertices
    same = texture_paint(d.target, d.target, np.arange(d.target.n_vertices), views[1])
    np.testing.assert_array_equal(same.source_face_rgb, same.target_face_rgb)
    order = np.random.default_rng(0).permutation(d.target.n_vertices)
    renumbered = Shape(d.target.vertices[order], np.argsort(order)[d.target.faces])
    moved = texture_paint(renumbered, d.target, order, views[1])
    np.testing.assert_array_equal(moved.source_face_rgb, same.target_face_rgb)
    # two tones: the checks alternate (dark and light faces on the target)
    shade = paint.target_face_rgb.max(axis=1) / paint.target_face_rgb.max()
    assert (shade < 0.5).mean() > 0.2 and (shade > 0.6).mean() > 0.2
    # a finer pattern has more check boundaries between neighbouring faces
    fine = texture_paint(d.source, d.target, d.map, views[1], pattern_size=0.05)

    def boundaries(p):
        dark = p.target_face_rgb.max(axis=1) < 0.6 * p.target_face_rgb.max()
        return np.count_nonzero(dark[:-1] != dark[1:])

    assert boundaries(fine) > boundaries(paint)


def test_a_paint_gives_each_side_its_faces_or_its_vertices():
    d = datasets.demo_pair(subdivisions=2)
    views = pair_views(d.source, d.target, d.map)
    faces = texture_paint(d.source, d.target, d.map, views[1])
    rgb, per_face = faces.side_colors("target")
    assert per_face and rgb is faces.target_face_rgb
    a = mw.analyze_map(d.source, d.target, d.map, k=6)
    vertices = indicator_paint(a, 0)
    src, tgt = vertices.colors()
    for side, expected in (("source", src), ("target", tgt)):
        rgb, per_face = vertices.side_colors(side)
        assert not per_face
        np.testing.assert_array_equal(rgb, expected)
    with pytest.raises(ValueError, match="^side must be 'source' or 'target', got 'left'$"):
        vertices.side_colors("left")


@pytest.mark.parametrize("size", [0, -0.1, float("nan"), "big"])
def test_pattern_size_must_be_positive(size):
    d = datasets.demo_pair(subdivisions=2)
    a = mw.analyze_map(d.source, d.target, d.map, k=6)
    with pytest.raises(ValueError, match=r"^pattern_size must be a positive number .* got "):
        mw.plot_texture(a, pattern_size=size)


def test_inspector_texture_view_paints_faces_and_goes_back():
    pytest.importorskip("pythreejs")
    from traitlets import TraitError

    d = datasets.demo_pair(subdivisions=2)
    ins = mw.MapInspector(d.source, d.target, d.map, k=6, k_max=12)
    assert "texture" in ins.views
    ins.view = "texture"
    scene = ins.scene.source_view
    assert scene.faceted.visible and not scene.mesh.visible
    pane = ins.picture().pane("source")
    expected = np.rint(np.clip(np.repeat(pane.face_rgb, 3, axis=0), 0, 1) * 255)
    np.testing.assert_array_equal(scene.face_colors.array, expected)
    ins.pattern_size = 0.1
    assert not np.array_equal(scene.face_colors.array, expected)  # a new pattern was sent
    with pytest.raises(TraitError, match="pattern_size must be a positive number"):
        ins.pattern_size = 0
    assert ins.pattern_size == 0.1
    ins.view = "indicators"
    assert scene.mesh.visible and not scene.faceted.visible
    # the page carries the texture state with one colour per face
    data = json.loads(re.search(r'id="data">(.*?)</script>', ins.page(2)).group(1))
    texture = next(p for p in data["pictures"] if p["title"] == "texture")
    assert (
        texture["panes"][0]["faceted"]
        and len(base64.b64decode(texture["panes"][0]["colors"])) == 3 * d.source.faces.shape[0]
    )


def test_check_size_slider_is_bound_to_pattern_size():
    pytest.importorskip("pythreejs")
    d = datasets.demo_pair(subdivisions=2)
    ins = mw.MapInspector(d.source, d.target, d.map, k=6, k_max=12)
    ins.view = "texture"
    sent = ins.scene.source_view.face_colors.array.copy()
    ins.pattern_slider.value = 0.5  # the user drags the slider
    assert ins.pattern_size == pytest.approx(0.5)
    assert not np.array_equal(ins.scene.source_view.face_colors.array, sent)
    ins.pattern_size = 0.08  # and a value set in code moves the slider
    assert ins.pattern_slider.value == pytest.approx(0.08)


def _faces_shown(view):
    return view.faceted is not None and view.faceted.visible and not view.mesh.visible


def test_compare_inspector_texture_view_carries_the_checks_by_each_map():
    pytest.importorskip("pythreejs")
    d = datasets.demo_pair(subdivisions=2)
    swapped = d.map.copy()
    swapped[: d.source.n_vertices // 2] = d.map[::-1][: d.source.n_vertices // 2]
    comp = mw.CompareInspector(d.source, d.target, {"demo": d.map, "scrambled": swapped}, k=6)
    assert "texture" in comp.VIEWS
    comp.view = "texture"
    picture = comp.picture()
    faces = {p.id: p.face_rgb for p in picture.panes}
    # one pattern on the target, carried to the source by each map: same target, other sources
    np.testing.assert_array_equal(faces["target-0"], faces["target-1"])
    assert not np.array_equal(faces["source-0"], faces["source-1"])
    for i, (sv, tv) in enumerate(zip(comp.source_views, comp.target_views)):
        assert _faces_shown(sv) and _faces_shown(tv)
        expected = np.rint(np.clip(np.repeat(faces[f"source-{i}"], 3, axis=0), 0, 1) * 255)
        np.testing.assert_array_equal(sv.face_colors.array, expected)
    assert comp.current_values() == [None, None]
    comp.pattern_slider.value = 0.5
    assert comp.pattern_size == pytest.approx(0.5)
    assert not np.array_equal(comp.picture().pane("source-0").face_rgb, faces["source-0"])
    assert comp.snapshot_png()[:4] == b"\x89PNG"
    data = json.loads(re.search(r'id="data">(.*?)</script>', comp.page(2)).group(1))
    shown = next(p for p in data["pictures"] if p["title"] == "texture")
    assert data["start"] == data["pictures"].index(shown)  # the page opens on the view shown
    assert len(base64.b64decode(shown["panes"][2]["colors"])) == 3 * d.source.faces.shape[0]  # source-1, per face
    comp.view = "score"
    assert all(not _faces_shown(sv) for sv in comp.source_views)


def test_collection_inspector_texture_view_follows_the_map_shown():
    pytest.importorskip("pythreejs")
    from traitlets import TraitError

    d = datasets.demo_pair(subdivisions=2)
    ident = np.arange(d.target.n_vertices)
    coll = mw.CollectionInspector([d.source, d.target], d.target, [d.map, ident], k=6)
    assert coll.VIEWS == ("joint", "texture")
    with pytest.raises(TraitError, match="view must be one of 'joint', 'texture'"):
        coll.view = "regions"
    coll.view = "texture"
    coll.map_index = 1  # the identity: the source shows the target's own checks
    p = coll.picture()
    np.testing.assert_array_equal(p.pane("source").face_rgb, p.pane("target").face_rgb)
    assert _faces_shown(coll.source_view(1)) and _faces_shown(coll.target_view)
    coll.map_index = 0
    q = coll.picture()
    assert q.pane("source").face_rgb.shape == (d.source.faces.shape[0], 3)
    assert _faces_shown(coll.source_view(0))
    assert coll.snapshot_png()[:4] == b"\x89PNG"
    data = json.loads(re.search(r'id="data">(.*?)</script>', coll.page(2)).group(1))
    labels = [p["title"] for p in data["pictures"]]
    assert data["pictures"][data["start"]]["title"] == "texture: map 0" and "texture: map 0" in labels
    coll.view = "joint"
    assert not _faces_shown(coll.source_view(0)) and not _faces_shown(coll.target_view)
