"""Which way is up (the setting and the ``auto`` rule), and where the static figures' cameras look."""

import numpy as np
import pytest
import trimesh

import mapwidget as mw
from mapwidget import datasets
from mapwidget.axes import UP_AXES, checked_up
from mapwidget.config import up_setting
from mapwidget.shape import Shape
from mapwidget.viz.camera import DEFAULT_AZIM, GUESSED, auto_up, facing_azimuth, frame, standing, unit_frame, upright
from mapwidget.viz.mpl import plot_coordinates


def figure_on_legs():
    """A four-legged figure written y-up: a round body on four straight legs, a head at the front (+x)."""
    body = trimesh.creation.icosphere(3)
    body.apply_scale([1.0, 0.32, 0.4])
    body.apply_translation([0.0, 1.15, 0.0])
    head = trimesh.creation.icosphere(2, radius=0.25)
    head.apply_translation([1.1, 1.45, 0.0])
    parts = [body, head]
    for x in (-0.7, 0.7):
        for z in (-0.25, 0.25):
            leg = trimesh.creation.cylinder(radius=0.07, height=1.0, sections=16)
            leg.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
            leg.apply_translation([x, 0.5, z])
            parts.append(leg)
    mesh = trimesh.util.concatenate(parts)
    return Shape(mesh.vertices, mesh.faces, name="figure on legs")


def written_with(shape, up):
    """The y-up ``shape`` as a file with ``up`` as its up axis (the inverse of ``upright``)."""
    return Shape(shape.vertices @ frame(up), shape.faces, name=f"{shape.name} ({up} up)")


def test_upright_is_a_rotation_taking_up_to_y():
    for up in UP_AXES:
        r = upright(np.eye(3), up)
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(r) == pytest.approx(1.0)
        axis = np.zeros(3)
        axis["xyz".index(up[1])] = 1.0 if up[0] == "+" else -1.0
        np.testing.assert_allclose(upright(axis[None], up)[0], [0.0, 1.0, 0.0], atol=1e-12)


@pytest.mark.parametrize("make", [figure_on_legs, lambda: datasets.creature(3)[0]], ids=["figure", "creature"])
def test_auto_up_stands_a_figure_on_its_legs_in_every_convention(make):
    shape = make()
    assert auto_up(shape) == ("+y", False)
    for up in ("+z", "-z", "-y"):
        written = written_with(shape, up)
        assert auto_up(written) == (up, False), up
        # drawn upright again: the unit frame of the file is the original's
        np.testing.assert_allclose(unit_frame(written.vertices, up), unit_frame(shape.vertices), atol=1e-5)


def test_auto_up_of_a_sphere_is_a_guess_and_says_so_once():
    sphere = datasets.icosphere(3)
    up, notes = standing(sphere)
    assert up in UP_AXES and notes == [GUESSED]


def test_checked_up_names_the_allowed_values():
    assert checked_up("z") == "+z" and checked_up("-Y") == "-y" and checked_up("AUTO") == "auto"
    with pytest.raises(ValueError, match=r"^up must be 'auto', one of \+x, -x, \+y, -y, \+z, -z, a direction"):
        checked_up("north")
    # a direction (a mesh saved in an arbitrary pose) gives the smallest rotation taking it to +y
    R = checked_up((0.0, 3.0, 4.0))
    np.testing.assert_allclose(R @ [0.0, 0.6, 0.8], [0.0, 1.0, 0.0], atol=1e-12)
    with pytest.raises(ValueError, match=r"^up as a direction must be 3 finite numbers, not all zero"):
        checked_up((0, 0, 0))
    with pytest.raises(
        ValueError, match=r"^up as a direction must be 3 numbers \(or a 3x3 view frame\), got shape \(2,\)"
    ):
        checked_up((1.0, 2.0))
    with pytest.raises(ValueError, match=r"^a view frame must be a 3x3 rotation"):
        checked_up(2 * np.eye(3))
    with pytest.raises(ValueError, match="needs a decided up"):
        frame("auto")


def test_the_default_up_comes_from_the_context_then_the_environment(monkeypatch):
    figure = figure_on_legs()
    monkeypatch.delenv("MAPWIDGET_UP", raising=False)
    assert up_setting() == "auto" and standing(figure) == ("+y", [])
    monkeypatch.setenv("MAPWIDGET_UP", "z")
    assert up_setting() == "+z" and standing(figure)[0] == "+z"
    monkeypatch.setenv("MAPWIDGET_UP", "0, 0, 1")  # a direction in the environment: three numbers
    np.testing.assert_allclose(up_setting() @ [0.0, 0.0, 1.0], [0.0, 1.0, 0.0], atol=1e-12)
    with mw.config_context(up="-y"):  # the context wins over the environment, an explicit up over both
        assert standing(figure)[0] == "-y" and standing(figure, "+x")[0] == "+x"
    monkeypatch.setenv("MAPWIDGET_UP", "sideways")
    with pytest.raises(ValueError, match=r"^\$MAPWIDGET_UP='sideways': up must be 'auto'"):
        up_setting()
    with pytest.raises(ValueError, match="up must be 'auto'"), mw.config_context(up="north"):
        pass


def test_real_meshes_stand_on_their_file_up_or_say_it_is_a_guess(data):
    """Every shared mesh, alone: its file's up (+z for TOSCA, +y for the others), or a guess said.
    The three it reads wrongly and confidently are listed, so that a fix shows as a failure."""
    misread = {"camel-gallop-05", "cat-04", "lion-07"}
    meshes = [
        (p, "+z") for p in sorted((data / "tosca5k").glob("*.off")) + sorted((data / "tosca_noniso").glob("*.off"))
    ]
    meshes += [
        (p, "+y") for p in sorted((data / "camel_gallop").glob("*.off")) + sorted((data / "sumner").glob("**/*.off"))
    ]
    meshes += [(data / "faust" / "tr_reg_000.off", "+y"), (data / "sumner" / "horse_ref.obj", "+y")]
    wrong = []
    for path, true_up in meshes:
        up, weak = auto_up(mw.load_shape(path))
        if up != true_up and not weak:
            wrong.append(path.stem)
    assert set(wrong) == misread, sorted(wrong)


def test_a_figure_turns_each_shape_to_its_hot_spot():
    sphere = datasets.icosphere(3)
    x = sphere.vertices[:, 0]
    p = plot_coordinates(sphere.vertices)
    azim = facing_azimuth(p, np.where(x > 0.8, 1.0, 0.0), sphere.faces)  # a spot at +x
    assert min(abs(azim % 360), 360 - azim % 360) <= 20  # the camera looks from +x
    hot_front = np.where(sphere.vertices[:, 2] > 0.8, 1.0, 0.0)  # +z of the file is -y in plot coordinates
    assert abs(((facing_azimuth(p, hot_front, sphere.faces) + 90) + 180) % 360 - 180) <= 20
    # nothing to face, or a spot on top that every side sees alike: the usual view
    assert facing_azimuth(p, np.ones(sphere.n_vertices), sphere.faces) == DEFAULT_AZIM
    top = facing_azimuth(p, np.where(sphere.vertices[:, 1] > 0.8, 1.0, 0.0), sphere.faces)
    assert top == pytest.approx(DEFAULT_AZIM % 360)


def test_plot_analysis_marks_points_and_rejects_bad_ones():
    d = datasets.demo_pair(subdivisions=2)
    a = mw.analyze_map(d.source, d.target, d.map, k=10)
    fig = mw.plot_analysis(a, points=[1, 2], lines=True, up="y")
    assert len(fig.artists) == 2  # one line per point, across the panels
    with pytest.raises(ValueError, match=r"points must be source vertices in 0\.\."):
        mw.plot_analysis(a, points=[d.source.n_vertices])
    with pytest.raises(ValueError, match="up must be 'auto'"):
        mw.plot_analysis(a, up="sideways")
