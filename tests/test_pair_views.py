"""Pair-aligned views (#19): the target drawn in its source's frame, turned by the map.

`pair_views(source, target, t)` gives two rotations from world to view
coordinates. The checks: on the shared real maps the target's true up agrees
with the source's on screen; a target written in another file convention, or
turned by any rotation, is drawn the same way; a map of random indices says so
instead of turning anything; points are drawn only where the viewer sees them.
"""

from __future__ import annotations

import base64
import glob
import json
import os
import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import mapwidget as mw
from mapwidget import datasets
from mapwidget.shape import Shape
from mapwidget.viz.camera import FIT_LIMIT, FLOOR_CONE, along_axes, frame, pair_views, rigid_fit, visible
from mapwidget.viz.display import indicator_paint, pair_frames, texture_paint

Z, Y = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])
#: "Agrees": the two true ups within 18° of each other on screen.
AGREE_ON_SCREEN = 0.95
#: Sumner poses lying curled up, whose up the contact rule misreads for the posed shape
#: alone and whose pose leans more than the fit's match angle (26°) against the
#: reference: no rule here tells their up; listed so that a fix shows up as a failure.
MISREAD_POSES = {"cat-04", "cat-07", "lion-07"}
#: Sumner poses rearing on their hind legs: their own up is read right (decisively), and
#: the map lays the other shape of the pair 90° from its own up, which the picture says.
REARING_POSES = {"cat-05", "lion-05"}


def _pose(name):
    """The posed shape of a Sumner identity map's name: "sumner cat-05->00" and "sumner cat-00->05" give "cat-05"."""
    return name.split()[-1].replace("-00->", "-").replace("->00", "")


def _agreement(views, up_source, up_target):
    """Cosine between the source's and the target's true up, both on screen."""
    return float((views[0] @ up_source) @ (views[1] @ up_target))


def _real_pairs(data: Path):
    """(name, source, target, map, up vector, mean error or None) for the shared maps."""
    shapes: dict = {}

    def shape(path):
        if path not in shapes:
            shapes[path] = mw.load_shape(path)
        return shapes[path]

    for folder, method, base in [
        ("tosca5k", "wks_direct", 1),
        ("tosca_noniso", "bim", 0),
        ("tosca_noniso", "bcicp", 1),
    ]:
        for f in sorted(glob.glob(str(data / folder / "maps" / method / "*.map"))):
            stem = os.path.basename(f)[:-4]
            if folder == "tosca_noniso":
                cut = stem.index("_8_", 1)
                a, b = stem[:cut], stem[cut + 1 :]
            else:
                a, b = stem.split("_", 1)
            s, g = shape(str(data / folder / f"{a}.off")), shape(str(data / folder / f"{b}.off"))
            t = mw.load_map(f, base=base)
            truth, mask = mw.map_from_vts(
                str(data / folder / "corres" / f"{a}.vts"), str(data / folder / "corres" / f"{b}.vts"), s.n_vertices
            )
            # straight-line error at the landmarks (≤ the geodesic one, and cheap), in √area
            gap = np.linalg.norm(g.vertices[t[mask]] - g.vertices[truth[mask]], axis=1)
            yield f"{method} {a}->{b}", s, g, t, Z, float(gap.mean() / np.sqrt(g.area))
    for f in sorted(glob.glob(str(data / "camel_gallop" / "maps" / "*"))):
        a, b = os.path.basename(f).split("_to_")
        s = shape(str(data / "camel_gallop" / f"camel-gallop-{int(a):02d}.off"))
        g = shape(str(data / "camel_gallop" / f"camel-gallop-{int(b):02d}.off"))
        yield f"camel {a}->{b}", s, g, np.loadtxt(f, dtype=np.int64), Y, None
    for animal in ("cat", "lion"):
        reference = shape(str(data / "sumner" / f"{animal}-00.off"))
        for i in range(1, 10):
            posed = shape(str(data / "sumner" / "poses" / f"{animal}-0{i}.off"))
            identity = np.arange(posed.n_vertices)
            yield f"sumner {animal}-0{i}->00", posed, reference, identity, Y, 0.0
            yield f"sumner {animal}-00->0{i}", reference, posed, identity, Y, 0.0


@pytest.fixture(scope="module")
def real(data):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the maps' own warnings (ties, tears) are not under test here
        return list(_real_pairs(data))


def test_target_up_agrees_with_source_up_on_every_good_real_map(real):
    """Every map with mean error < 0.2 √area (or no truth: camel, identities of poses)."""
    wrong, silent, lying_silent, checked, upright = [], [], [], 0, 0
    disagree = set()
    for name, s, g, t, up, err in real:
        if err is not None and err >= 0.2:
            continue
        checked += 1
        views = pair_views(s, g, t)
        disagree |= {name} if "disagree by" in views.note else set()
        upright += (views[0] @ up)[1] >= AGREE_ON_SCREEN
        if (views[0] @ up)[1] < AGREE_ON_SCREEN and not views.note:
            lying_silent.append(name)
        agreement = _agreement(views, up, up)
        if agreement < AGREE_ON_SCREEN:
            wrong.append(name)
            silent += [name] if not views.note else []
            # never silently upside down: a picture that says nothing leans the target sideways at worst
            assert views.note or agreement > -0.5, (name, agreement)
        if _pose(name) in REARING_POSES:
            # the anchor stands on its own, decisive up, not on evidence pooled from the other shape
            assert (views[0] @ up)[1] > AGREE_ON_SCREEN, name
            assert views.note.startswith("target shown as the map lays it, 90° from its own up axis (+y)"), views.note
    assert checked >= 100, checked
    # the source itself stands upright on screen for 106 of the 117: its own evidence where
    # it is decisive, else pooled in the fit's frame (own evidence alone: 100; always pooled: 104)
    assert upright >= 106, upright
    # a source not upright says so where the target's up, laid on it by the map, is more than
    # 78° from its own (4 of the 8 camel maps whose source lies on its side); the rest lie
    # as their targets do, or are the curled poses (10 said nothing before)
    assert all(n.startswith("camel") or _pose(n) in MISREAD_POSES for n in lying_silent), lying_silent
    assert len(lying_silent) <= 6, lying_silent
    # every TOSCA, non-isometric and camel map agrees; the misses are the listed poses
    assert all(n.startswith("sumner") for n in wrong), wrong
    assert {_pose(n) for n in wrong} <= MISREAD_POSES | REARING_POSES, wrong
    assert len(wrong) <= 10, wrong
    # a disagreement the picture does not state comes only from the curled poses misread alone
    assert {_pose(n) for n in silent} <= {"cat-07", "lion-07"}, silent
    assert len(silent) <= 4, silent
    # the pictures that say the two ups disagree through the map: six whose source's contact is
    # not decisive (more than 78° apart), and four whose source's is and whose target's is not
    # (more than 90°), of good maps: a pose far from the other, or one of the two misread
    not_decisive = {f"camel {m}" for m in ("3->9", "5->7", "8->9", "9->8", "8->10")} | {"wks_direct centaur1->centaur0"}
    decisive = {"camel 1->5", "camel 4->8", "sumner cat-00->06", "sumner lion-00->07"}
    assert disagree == not_decisive | decisive, sorted(disagree ^ (not_decisive | decisive))


def test_a_target_written_in_another_convention_is_drawn_the_same(real):
    """A y-up copy (or any axis rotation that keeps its up among ±y, ±z) of a z-up target: the same picture."""
    rng = np.random.default_rng(0)
    group = Rotation.create_group("O").as_matrix()  # the 24 rotations between file conventions
    for name, s, g, t, up, err in real[::5]:
        if err is None or err >= 0.2 or any(pose in name for pose in MISREAD_POSES):
            continue
        views = pair_views(s, g, t)
        axes = [Q for Q in group if abs((Q @ up)[0]) < 0.5]  # the 16 that write its up as y or z
        Q = axes[rng.integers(len(axes))]
        turned = pair_views(s, Shape(g.vertices @ Q.T, g.faces), t)
        # the same screen coordinates for every target vertex: R_turned @ Q == R
        np.testing.assert_allclose(turned[1] @ Q, views[1], atol=1e-6, err_msg=name)
        np.testing.assert_allclose(turned[0], views[0], atol=1e-12, err_msg=name)


def test_a_randomly_turned_target_is_stood_up_by_the_map(real):
    """Any rotation: the fit stands the target up as the source stands, within the pose's lean."""
    rng = np.random.default_rng(1)
    agree = []
    for name, s, g, t, up, _ in real:
        if not name.startswith(("wks_direct david", "wks_direct horse", "wks_direct centaur", "camel 1->")):
            continue  # shapes in near-identical poses, where the fit alone says which way is up
        Q = Rotation.random(random_state=rng).as_matrix()
        views = pair_views(s, Shape(g.vertices @ Q.T, g.faces), t)
        agree.append(_agreement(views, up, Q @ up))
    assert len(agree) >= 8 and min(agree) > 0.85, np.round(agree, 3)


def test_the_source_stands_upright_in_every_convention():
    """The source's up from its own evidence (and the map's partner): every file convention reads right."""
    d = datasets.demo_pair(subdivisions=3)
    for up in ("+y", "+z", "-z"):
        to_y = frame(up)
        source = Shape(d.source.vertices @ to_y, d.source.faces)  # written with `up` as its up axis
        views = pair_views(source, d.target, d.map)
        np.testing.assert_allclose(views[0] @ to_y.T, np.eye(3), atol=1e-12)
        assert views.up == up and views.note == ""


def test_a_randomly_turned_source_stands_up_by_its_target_or_says_so(real):
    """A source turned off its file axes: stood up by the target's up through the map, never silently upside down."""
    rng = np.random.default_rng(100)
    upright = upside_down = checked = carried = 0
    silent = []
    for name, s, g, t, up, err in real:
        if (err is not None and err >= 0.2) or (pair_views(s, g, t)[0] @ up)[1] < AGREE_ON_SCREEN:
            continue  # the maps whose unturned source stands upright (106)
        Q = Rotation.random(random_state=rng).as_matrix()
        turned = Shape(s.vertices @ Q.T, s.faces)
        views = pair_views(turned, g, t)
        lean = float((views[0] @ (Q @ up))[1])
        checked += 1
        upright += lean >= AGREE_ON_SCREEN
        upside_down += lean < -0.5
        if not along_axes(turned.vertices, turned.faces):
            carried += 1
            # stood up by the target, or (a map too inconsistent to fit) said to be a guess
            assert "file axes look turned" in views.note, (name, views.note)
        # never silently upside down: a turned source that looks written along its axes by chance
        # is read along them as before, and such a picture may lean, but it is not shown upside down unsaid
        assert lean > -0.5 or views.note, (name, lean)
        silent += [name] if lean < FLOOR_CONE and not views.note else []
    assert checked >= 100, checked
    # leaning more than 37° without a note: only copies that look written along their axes by
    # chance and whose up is within 78° of the target's through the map (90° where their own
    # contact is decisive): 4 of the 106 (cat2 -> cat0, cat2 -> cat1, gorilla_03 -> man_04, camel 6 -> 3)
    assert len(silent) <= 4, silent
    # measured: 63 of the 106 upright within 18° (4 of 117 before the target's up was carried), 3
    # upside down, each with a note; 90 of the 106 turned copies do not look written along their axes
    assert upright >= 58 and upside_down <= 5 and carried >= 85, (upright, upside_down, carried)


def test_a_turned_source_is_stood_up_by_the_target_and_up_takes_a_direction():
    d = datasets.demo_pair(subdivisions=3)
    Q = Rotation.from_euler("xyz", [40, -25, 60], degrees=True).as_matrix()
    source = Shape(d.source.vertices @ Q.T, d.source.faces)  # its up (+y) is now Q @ +y
    assert along_axes(d.source.vertices, d.source.faces) and not along_axes(source.vertices, source.faces)
    views = pair_views(source, d.target, d.map)
    assert views.note == "source stood up as the map lays the target's up: its own file axes look turned (pass up=)"
    assert (views[0] @ Q @ Y)[1] > 0.99
    assert views.up.shape == (3, 3)  # no file axis: the anchor's frame, which further views take as up=
    np.testing.assert_allclose(pair_views(source, d.target, d.map, up=views.up)[0], views[0], atol=1e-12)
    # the user's own up, as a direction in the file's coordinates
    given = pair_views(source, d.target, d.map, up=Q @ Y)
    np.testing.assert_allclose(given[0] @ Q @ Y, Y, atol=1e-12)
    assert given.note == ""
    # turned sources and targets both: neither says which way is up, and the picture says so
    both = pair_views(source, Shape(d.target.vertices @ Q.T, d.target.faces), d.map)
    assert both.note.startswith("source's up is a guess: neither shape's file axes look upright (pass up=)")


def test_a_figure_puts_each_part_of_a_note_on_its_own_line_over_the_shapes():
    d = datasets.demo_pair(subdivisions=3)
    Q = Rotation.from_euler("xyz", [40, -25, 60], degrees=True).as_matrix()
    source = Shape(d.source.vertices @ Q.T, d.source.faces)
    t = np.random.default_rng(3).integers(0, d.target.n_vertices, d.source.n_vertices)
    note = pair_views(source, d.target, t).note
    parts = note.split("; ")
    assert parts == [
        "map too inconsistent to align: target shown in its own frame",
        "source's up is a guess: its file axes look turned (pass up=)",
    ]
    fig = mw.plot_analysis(mw.analyze_map(source, d.target, t, k=10))
    (shown,) = [text for text in fig.texts if text.get_text().startswith("map too inconsistent")]
    assert shown.get_text().split("\n") == parts
    # centred over the two shape panels (the left two thirds), not over the singular-value plot
    assert shown.get_position()[0] == pytest.approx(1 / 3)
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_a_random_map_says_it_cannot_align_and_keeps_own_frames():
    d = datasets.demo_pair(subdivisions=3)
    t = np.random.default_rng(3).integers(0, d.target.n_vertices, d.source.n_vertices)
    views = pair_views(d.source, d.target, t)
    assert not views.turned and views.fit_error > FIT_LIMIT
    assert views.note == "map too inconsistent to align: target shown in its own frame"
    np.testing.assert_allclose(views[1], frame("+y"))  # the target on its own up axis
    # the good map turns it, and says nothing
    good = pair_views(d.source, d.target, d.map)
    assert good.turned and good.note == "" and good.fit_error < FIT_LIMIT


def test_rigid_fit_finds_a_rotation_and_ignores_a_wrong_part():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(500, 3)) * [3.0, 1.0, 0.5]
    R = Rotation.from_euler("xyz", [30, -50, 110], degrees=True).as_matrix()
    Y = X @ R  # X = Y @ R.T
    Y[:150] = rng.normal(size=(150, 3))  # 30 % of the pairs wrong
    found, rms = rigid_fit(X, Y)
    np.testing.assert_allclose(found, R, atol=1e-6)
    assert rms < 1e-6
    # a mirror image is fitted by a rotation, not a reflection
    mirrored, _ = rigid_fit(X, X * [-1.0, 1.0, 1.0])
    assert np.linalg.det(mirrored) == pytest.approx(1.0)


def test_pair_views_refuses_a_map_of_the_wrong_length():
    d = datasets.demo_pair(subdivisions=3)
    with pytest.raises(ValueError, match=r"^map has 641 entries but the source shape has 642 vertices"):
        pair_views(d.source, d.target, d.map[:-1])


def test_pair_frames_without_a_map_stands_each_shape_on_its_own_axis():
    d = datasets.demo_pair(subdivisions=3)
    target = Shape(d.target.vertices @ frame("+z"), d.target.faces)  # written z-up
    views = pair_frames(d.source, target, None)
    np.testing.assert_allclose(views[0], frame("+y"))
    np.testing.assert_allclose(views[1], frame("+z"))
    assert not views.turned


def test_points_behind_the_surface_are_not_visible():
    import trimesh

    m = trimesh.creation.icosphere(3)
    sphere = Shape(m.vertices, m.faces)
    v = sphere.vertices
    seen = visible(v, v, sphere.faces, [0.0, 0.0, 1.0])
    front, back = v[:, 2] > 0.2, v[:, 2] < -0.2
    assert seen[front].all() and not seen[back].any()


def test_static_figure_draws_only_the_visible_landmarks(monkeypatch):
    """plot_analysis marks points on the side facing the viewer and counts the others in the title."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = datasets.demo_pair(subdivisions=3)
    a = mw.analyze_map(d.source, d.target, d.map, k=10)
    scattered = []

    def spy(self, xs, ys, zs=0, *args, **kwargs):
        scattered.append(len(np.atleast_1d(xs)))
        return original(self, xs, ys, zs, *args, **kwargs)

    from mpl_toolkits.mplot3d import Axes3D

    original = Axes3D.scatter
    monkeypatch.setattr(Axes3D, "scatter", spy)
    points = np.arange(0, d.source.n_vertices, 20)  # all round the shape
    fig = mw.plot_analysis(a, points=points, azim=0.0)
    notes = [t.get_text() for t in fig.axes[0].texts]
    assert 0 < scattered[0] < points.size  # some hidden
    assert f"{points.size - scattered[0]} of {points.size} marked points on the far side" in notes
    plt.close(fig)


# -- texture transfer --------------------------------------------------------------------
def test_texture_carries_the_target_checks_through_the_map():
    d = datasets.demo_pair(subdivisions=3)
    views = pair_frames(d.source, d.target, d.map)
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
    views = pair_frames(d.source, d.target, d.map)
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
    paint = ins.paint()
    expected = np.rint(np.clip(np.repeat(paint.source_face_rgb, 3, axis=0), 0, 1) * 255)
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
    texture = next(s for s in data["states"] if s["label"] == "texture")
    assert len(base64.b64decode(texture["face_colors"]["source"])) == 3 * d.source.faces.shape[0]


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
    paints = comp.paints()
    # one pattern on the target, carried to the source by each map: same target, other sources
    np.testing.assert_array_equal(paints[0].target_face_rgb, paints[1].target_face_rgb)
    assert not np.array_equal(paints[0].source_face_rgb, paints[1].source_face_rgb)
    for p, sv, tv in zip(paints, comp.source_views, comp.target_views):
        assert _faces_shown(sv) and _faces_shown(tv)
        expected = np.rint(np.clip(np.repeat(p.source_face_rgb, 3, axis=0), 0, 1) * 255)
        np.testing.assert_array_equal(sv.face_colors.array, expected)
    assert comp.current_values() == [None, None]
    comp.pattern_slider.value = 0.5
    assert comp.pattern_size == pytest.approx(0.5)
    assert not np.array_equal(comp.paints()[0].source_face_rgb, paints[0].source_face_rgb)
    assert comp.snapshot_png()[:4] == b"\x89PNG"
    data = json.loads(re.search(r'id="data">(.*?)</script>', comp.page(2)).group(1))
    state = next(s for s in data["states"] if s["label"] == "texture")
    assert data["start"] == data["states"].index(state)  # the page opens on the view shown
    assert len(base64.b64decode(state["face_colors"]["source-1"])) == 3 * d.source.faces.shape[0]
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
    p = coll.paint()
    np.testing.assert_array_equal(p.source_face_rgb, p.target_face_rgb)
    assert _faces_shown(coll.source_view(1)) and _faces_shown(coll.target_view)
    coll.map_index = 0
    q = coll.paint()
    assert q.source_face_rgb.shape == (d.source.faces.shape[0], 3)
    assert _faces_shown(coll.source_view(0))
    assert coll.snapshot_png()[:4] == b"\x89PNG"
    data = json.loads(re.search(r'id="data">(.*?)</script>', coll.page(2)).group(1))
    labels = [s["label"] for s in data["states"]]
    assert data["states"][data["start"]]["label"] == "texture: map 0" and "texture: map 0" in labels
    coll.view = "joint"
    assert not _faces_shown(coll.source_view(0)) and not _faces_shown(coll.target_view)
