"""Pair views (issue #32): how the pictures of a map stand its two shapes.

The rules (:mod:`mapwidget.viz.camera`): the source stands on its up setting
(``auto`` reads the file); the target is laid on it by the map's trimmed rigid
fit, un-mirrored when the map is mirrored, and stood on its own file axis
nearest the source's up; a map too inconsistent to fit leaves the target on
its own up. Each is specified here on a case with a known answer: synthetic
shapes with a known up, pose and mirror, and each shared map with its truth.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from test_camera import figure_on_legs

import mapwidget as mw
from mapwidget import datasets
from mapwidget.nearest import nearest_neighbors
from mapwidget.orientation import map_orientation, rigid_fit
from mapwidget.shape import Shape
from mapwidget.viz.camera import GUESSED, auto_up, frame, pair_views
from mapwidget.viz.static import visible

from helpers import data_dir, picture_checks, shared_maps

Y = np.array([0.0, 1.0, 0.0])


def _angle(R1, R2) -> float:
    """Degrees between two rotations."""
    return float(np.degrees(np.arccos(np.clip((np.trace(R1.T @ R2) - 1) / 2, -1.0, 1.0))))


def _mirror(shape) -> np.ndarray:
    """The map that sends each vertex of a left-right symmetric shape (z lateral) to its mirror twin."""
    return nearest_neighbors(shape.vertices, shape.vertices * [1.0, 1.0, -1.0])


# -- synthetic shapes with a known up, pose and mirror ---------------------------------------
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_turned_copy_with_up_given_stands_upright_and_faces_the_same_way(seed):
    figure = figure_on_legs()
    Q = Rotation.random(random_state=seed).as_matrix()
    turned = Shape(figure.vertices @ Q.T, figure.faces)  # a scan saved in another pose: its up is Q @ +y
    views = pair_views(turned, figure, np.arange(figure.n_vertices), up=Q @ Y)
    np.testing.assert_allclose(views[0] @ Q @ Y, Y, atol=1e-12)
    # the untouched target is drawn exactly as its turned copy: each vertex at the same place on screen
    np.testing.assert_allclose(views[1], views[0] @ Q, atol=1e-9)
    assert views.notes == () and views.turned and not views.mirrored


def test_a_turned_copy_without_up_stands_as_its_file_says_and_the_target_follows():
    """No turned-mesh detection: ``auto`` reads the turned file's axes, and the map lays the
    target on the file axis nearest that up; one setting (``up=``) fixes both."""
    figure = figure_on_legs()
    Q = Rotation.from_euler("xyz", [40, -25, 60], degrees=True).as_matrix()
    turned = Shape(figure.vertices @ Q.T, figure.faces)
    views = pair_views(turned, figure, np.arange(figure.n_vertices))
    assert isinstance(views.up, str)  # a file axis of the turned copy
    shown_up = views[1].T @ Y  # the target's direction shown as screen up: one of its file axes
    assert np.isclose(np.abs(shown_up).max(), 1.0)
    fixed = pair_views(turned, figure, np.arange(figure.n_vertices), up=Q @ Y)
    assert (fixed[0] @ Q @ Y)[1] == pytest.approx(1.0) and (fixed[1] @ Y)[1] == pytest.approx(1.0)


def test_a_target_in_another_file_convention_is_drawn_the_same():
    """Any of the 24 rotations between file conventions: the same screen position for every target vertex."""
    figure = figure_on_legs()
    d = datasets.demo_pair(subdivisions=3)
    for source, target, t in ((figure, figure, np.arange(figure.n_vertices)), (d.source, d.target, d.map)):
        views = pair_views(source, target, t)
        for Q in Rotation.create_group("O").as_matrix():
            turned = pair_views(source, Shape(target.vertices @ Q.T, target.faces), t)
            np.testing.assert_allclose(turned[1] @ Q, views[1], atol=1e-6)
            np.testing.assert_allclose(turned[0], views[0], atol=1e-12)


def test_the_source_stands_upright_in_every_file_convention():
    d = datasets.demo_pair(subdivisions=3)
    for up in ("+y", "+z", "-z", "-y"):
        source = Shape(d.source.vertices @ frame(up), d.source.faces)  # written with `up` as its up axis
        views = pair_views(source, d.target, d.map)
        np.testing.assert_allclose(views[0] @ frame(up).T, np.eye(3), atol=1e-12)
        assert views.up == up and views.notes == ()


def test_a_mirrored_map_is_called_mirrored_and_drawn_facing_the_source():
    """Each vertex of the symmetric creature sent to its mirror twin: the proper fit is a half turn
    (the picture would hide the mirror); the view removes the reflection and says so."""
    creature, _ = datasets.creature(3)
    t = _mirror(creature)
    o = map_orientation(creature, creature, t)
    assert o.verdict == "mirrored" and o.mirrored and o.reversed_fraction > 0.9
    np.testing.assert_allclose(np.abs(o.mirror_axis), [0.0, 0.0, 1.0], atol=1e-6)  # the lateral axis it reverses
    points, partners = creature.vertices, creature.vertices[t]
    assert _angle(rigid_fit(points, partners)[0], np.eye(3)) > 150  # what a rotation alone would draw
    views = pair_views(creature, creature, t)
    assert views.mirrored and views.notes == ("map looks mirrored: 100 % of its triangles are reversed",)
    np.testing.assert_allclose(views[1], views[0], atol=1e-6)  # facing the way the source faces
    # posed: the demo's target, with the mirror composed into its map
    d = datasets.demo_pair(subdivisions=3)
    posed = pair_views(d.source, d.target, d.map[_mirror(d.source)])
    assert posed.mirrored and "map looks mirrored" in posed.note
    assert _angle(posed[1], pair_views(d.source, d.target, d.map)[1]) < 5


def test_a_map_that_may_be_mirrored_is_decided_by_the_better_fit():
    """Half the triangles reversed (unclear): the fit that lays the pairs better decides, and says so."""
    creature, _ = datasets.creature(3)
    t = _mirror(creature)
    keep = creature.vertices[:, 0] < np.quantile(creature.vertices[:, 0], 0.45)  # the back 45 % mapped straight
    t[keep] = np.flatnonzero(keep)
    o = map_orientation(creature, creature, t)
    assert o.verdict == "unclear" and o.mirrored
    assert pair_views(creature, creature, t).notes[0].startswith("map may be mirrored: ")


def test_the_pictures_say_the_map_looks_mirrored():
    """The static figure, the inspector and its HTML page carry the same note."""
    pytest.importorskip("pythreejs")
    creature, _ = datasets.creature(3)
    t = _mirror(creature)
    a = mw.analyze_map(creature, creature, t, k=8)
    fig = mw.plot_analysis(a)
    assert any("map looks mirrored" in text.get_text() for text in fig.texts)
    ins = mw.MapInspector(creature, creature, t, k=8, k_max=10)
    assert "map looks mirrored" in ins.note.value and "map looks mirrored" in ins.page()
    import matplotlib.pyplot as plt

    plt.close("all")


def test_an_identity_map_on_a_sphere_says_once_that_up_is_a_guess():
    sphere = datasets.icosphere(3)
    views = pair_views(sphere, sphere, np.arange(sphere.n_vertices))
    assert views.notes == (GUESSED,)
    np.testing.assert_allclose(views[1], views[0], atol=1e-9)
    # a figure of sphere panels says it once, above them; a creature's says nothing
    fig = mw.plot_shapes([(sphere, sphere.vertices[:, 0], "x"), (sphere, sphere.vertices[:, 1], "y")])
    assert [t.get_text() for t in fig.texts] == [GUESSED]
    creature, _ = datasets.creature(3)
    assert mw.plot_shapes([(creature, creature.vertices[:, 0], "x")]).texts == []
    import matplotlib.pyplot as plt

    plt.close("all")


def test_a_random_map_says_it_cannot_align_and_keeps_own_frames():
    d = datasets.demo_pair(subdivisions=3)
    t = np.random.default_rng(3).integers(0, d.target.n_vertices, d.source.n_vertices)
    views = pair_views(d.source, d.target, t)
    assert not views.turned and not views.orientation.aligned
    assert views.notes == ("map too inconsistent to align: target on its own up",)
    np.testing.assert_allclose(views[1], frame("+y"))  # the target on its own up axis
    good = pair_views(d.source, d.target, d.map)
    assert good.turned and good.notes == () and good.orientation.aligned


def test_a_collection_target_is_the_anchor_its_sources_are_laid_beside():
    figure = figure_on_legs()
    Q = frame("+z").T @ Rotation.from_euler("y", 70, degrees=True).as_matrix()  # another heading, written z-up
    source = Shape(figure.vertices @ Q.T, figure.faces)
    views = pair_views(source, figure, np.arange(figure.n_vertices), anchor="target", up="-y")
    np.testing.assert_allclose(views[1], frame("-y"), atol=1e-12)  # the target on the up it is given
    np.testing.assert_allclose(views[0] @ Q, views[1], atol=1e-9)  # the source laid on it by the map
    with pytest.raises(ValueError, match="^anchor must be 'source' or 'target'"):
        pair_views(source, figure, np.arange(figure.n_vertices), anchor="left")


def test_a_figure_puts_each_note_on_its_own_line_over_the_shapes():
    sphere = datasets.icosphere(3)
    t = _mirror(sphere)
    views = pair_views(sphere, sphere, t)
    assert views.notes == (GUESSED, "map looks mirrored: 100 % of its triangles are reversed")
    fig = mw.plot_analysis(mw.analyze_map(sphere, sphere, t, k=8))
    (shown,) = [text for text in fig.texts if text.get_text().startswith(GUESSED)]
    assert shown.get_text().split("\n") == list(views.notes)
    # centred over the two shape panels (the left two thirds), not over the singular-value plot
    assert shown.get_position()[0] == pytest.approx(1 / 3)
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_pair_views_refuses_a_map_of_the_wrong_length():
    d = datasets.demo_pair(subdivisions=3)
    with pytest.raises(ValueError, match=r"^map has 641 entries but the source shape has 642 vertices"):
        pair_views(d.source, d.target, d.map[:-1])


def test_without_a_map_each_shape_stands_on_its_own_up():
    d = datasets.demo_pair(subdivisions=3)
    target = Shape(d.target.vertices @ frame("+z"), d.target.faces)  # written z-up
    views = pair_views(d.source, target, None)
    np.testing.assert_allclose(views[0], frame("+y"))
    np.testing.assert_allclose(views[1], frame("+z"))
    assert not views.turned and views.orientation is None


def test_points_behind_the_surface_are_not_visible():
    sphere = datasets.icosphere(3)
    v = sphere.vertices
    seen = visible(v, v, sphere.faces, [0.0, 0.0, 1.0])
    front, back = v[:, 2] > 0.2, v[:, 2] < -0.2
    assert seen[front].all() and not seen[back].any()


def test_static_figure_draws_only_the_visible_landmarks(monkeypatch):
    """plot_analysis marks points on the side facing the viewer and counts the others in the title."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d import Axes3D

    d = datasets.demo_pair(subdivisions=3)
    a = mw.analyze_map(d.source, d.target, d.map, k=10)
    scattered = []
    original = Axes3D.scatter

    def spy(self, xs, ys, zs=0, *args, **kwargs):
        scattered.append(len(np.atleast_1d(xs)))
        return original(self, xs, ys, zs, *args, **kwargs)

    monkeypatch.setattr(Axes3D, "scatter", spy)
    points = np.arange(0, d.source.n_vertices, 20)  # all round the shape
    fig = mw.plot_analysis(a, points=points, azim=0.0)
    notes = [t.get_text() for t in fig.axes[0].texts]
    assert 0 < scattered[0] < points.size  # some hidden
    assert f"{points.size - scattered[0]} of {points.size} marked points on the far side" in notes
    plt.close(fig)


# -- every shared map, one test each -----------------------------------------------------------
#: Pictures of good shared maps that are wrong without a note, each with the reason; strict, so
#: that a rule that fixes one shows up here.
SILENT_MISSES = {
    "camel 5->3": "the source file is read lying on its side, clearly",
    "camel 5->7": "the source file is read lying on its side, clearly",
    "camel 7->5": "the target file is read lying on its side, clearly, and the map lays the source's up near it",
    "bcicp 8_woman_04->8_gorilla_04": "the fit is loose (error 0.46 of the radius) and lays the gorilla 42° off "
    "the heading its truth gives; 'up guessed' was said over it until the note kept to weak evidence (#40)",
    "sumner cat-00->07": "the map leans the curled cat 45°+ by pose, and its own up is a guess",
}


def _shared(kind, misses=None):
    """Names of the shared maps of one kind, for parametrizing (one skipped case without the data);
    ``misses`` (name: reason) are expected to fail."""
    misses = misses or {}
    data = data_dir()
    if data is None or not data.is_dir():
        return [pytest.param(None, id="no shared data")]  # the maps fixture skips (needs the shared data)
    maps = shared_maps(data, mirrored=kind == "mirrored")
    names = [m.name for m in maps if m.error is None or m.error < 0.2]
    return [
        pytest.param(n, marks=pytest.mark.xfail(strict=True, reason=misses[n])) if n in misses else n for n in names
    ]


@pytest.fixture(scope="module")
def maps(data):
    return {m.name: m for kind in (False, True) for m in shared_maps(data, mirrored=kind)}


@pytest.mark.parametrize("name", _shared("good", SILENT_MISSES))
def test_each_good_shared_map_stands_upright_and_faces_the_same_way_or_says_so(maps, name):
    m = maps[name]
    views = pair_views(m.source, m.target, m.map)
    checks = picture_checks(views, m)
    assert all(v is not False for v in checks.values()) or views.note, (checks, views.note)
    assert not views.mirrored  # none of the good maps mirrors


@pytest.mark.parametrize("name", _shared("mirrored"))
def test_each_mirrored_truth_is_called_mirrored_and_its_source_stands_upright(maps, name):
    m = maps[name]
    views = pair_views(m.source, m.target, m.map)
    assert views.mirrored and "map looks mirrored" in views.note
    checks = picture_checks(views, m)
    assert checks["source_upright"]


@pytest.mark.parametrize("name", _shared("good"))
def test_each_shared_source_turned_at_random_stands_upright_with_up_given(maps, name):
    m = maps[name]
    Q = Rotation.random(random_state=sum(map(ord, name))).as_matrix()
    turned = Shape(m.source.vertices @ Q.T, m.source.faces)
    views = pair_views(turned, m.target, m.map, up=Q @ m.up)
    np.testing.assert_allclose(views[0] @ Q @ m.up, Y, atol=1e-9)
    # the target lies against the source as beside the untouched source: the turn changes nothing else
    untouched = pair_views(m.source, m.target, m.map, up=m.up)
    if untouched.turned:
        np.testing.assert_allclose(views[0].T @ views[1], Q @ untouched[0].T @ untouched[1], atol=1e-6)
    else:  # too inconsistent to lay: the target on its own up, either way
        np.testing.assert_allclose(views[1], untouched[1], atol=1e-12)
        assert "map too inconsistent to align" in views.note


def test_a_target_whose_own_up_reads_clearly_otherwise_is_laid_by_the_map_and_says_so(maps):
    """The curled Sumner cat reads clearly as standing on -z; the map from the standing cat lays the
    source's up in the other hemisphere, so the map decides, and the picture says so."""
    m = maps["sumner cat-00->04"]
    assert auto_up(m.target) == ("-z", False)
    views = pair_views(m.source, m.target, m.map)
    assert views.notes == ("target as the map lays it, 180° from its own up (-z)",)
    assert (views[1].T @ Y) @ [0.0, 0.0, 1.0] == pytest.approx(1.0)  # on its +z, the file axis the map lays up
