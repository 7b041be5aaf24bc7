"""Which way is up, and where the static figures' cameras look."""

from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

import mapwidget as mw
from mapwidget import datasets
from mapwidget.shape import Shape
from mapwidget.viz.camera import UP_AXES, axis_alignment, checked_up, unit_frame, up_axis, upright
from mapwidget.viz.static import DEFAULT_AZIM, _plot_coordinates, facing_azimuth


def _turned(shape, up):
    """The y-up shape written with ``up`` as its up axis (the inverse of ``upright``)."""
    to_y = upright(np.eye(3), up).T  # the rotation taking up to +y
    return Shape(shape.vertices @ to_y, shape.faces, name=f"{shape.name} ({up} up)")


def test_upright_is_a_rotation_taking_up_to_y():
    for up in UP_AXES:
        r = upright(np.eye(3), up)
        np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(r) == pytest.approx(1.0)
        axis = np.zeros(3)
        axis["xyz".index(up[1])] = 1.0 if up[0] == "+" else -1.0
        np.testing.assert_allclose(upright(axis[None], up)[0], [0.0, 1.0, 0.0], atol=1e-12)


def test_up_axis_of_a_standing_creature_in_every_convention():
    creature, _ = datasets.creature(3)
    assert up_axis(creature) == "+y"
    for up in ("+z", "-z", "-y"):
        turned = _turned(creature, up)
        assert up_axis(turned) == up, up
        # drawn upright again: the unit frame of the turned shape is the original's
        np.testing.assert_allclose(unit_frame(turned.vertices, up), unit_frame(creature.vertices), atol=1e-5)


def test_checked_up_names_the_allowed_values():
    assert checked_up("z") == "+z" and checked_up("-Y") == "-y"
    with pytest.raises(ValueError, match=r"up must be one of \+x, -x, \+y, -y, \+z, -z"):
        checked_up("north")
    # a direction (a mesh turned off its axes) gives the smallest rotation taking it to +y
    R = checked_up((0.0, 3.0, 4.0))
    np.testing.assert_allclose(R @ [0.0, 0.6, 0.8], [0.0, 1.0, 0.0], atol=1e-12)
    with pytest.raises(ValueError, match=r"^up as a direction must be 3 finite numbers, not all zero"):
        checked_up((0, 0, 0))
    with pytest.raises(ValueError, match=r"^up as a direction must be 3 numbers, got shape \(2,\)"):
        checked_up((1.0, 2.0))
    with pytest.raises(ValueError, match=r"^a view frame must be a 3x3 rotation"):
        checked_up(2 * np.eye(3))


def _pairs(data):
    for path in sorted((data / "tosca5k" / "maps" / "wks_direct").glob("*.map")):
        a, b = path.stem.split("_")
        yield data / "tosca5k" / f"{a}.off", data / "tosca5k" / f"{b}.off"
    for path in sorted((data / "tosca_noniso" / "maps").glob("*/*.map")):
        parts = path.stem.split("_")
        yield (
            data / "tosca_noniso" / ("_".join(parts[:3]) + ".off"),
            data / "tosca_noniso" / ("_".join(parts[3:]) + ".off"),
        )


def test_real_z_up_pairs_and_y_up_meshes(data: Path):
    """TOSCA (z-up) stands upright for both shapes of every real map; y-up files stay y-up."""
    shapes = {}

    def load(p):
        if p not in shapes:
            shapes[p] = mw.load_shape(p)
        return shapes[p]

    pairs = list(_pairs(data))
    assert len(pairs) == 56
    wrong = [(a.name, b.name, up) for a, b in pairs if (up := up_axis(load(a), load(b))) != "+z"]
    assert not wrong, wrong
    for rel in ("sumner/cat-00.off", "sumner/lion-00.off", "sumner/horse_ref.obj", "faust/tr_reg_000.off"):
        assert up_axis(mw.load_shape(data / rel)) == "+y", rel


def test_a_figure_turns_each_shape_to_its_hot_spot():
    sphere = datasets.icosphere(3)
    x = sphere.vertices[:, 0]
    hot_x = np.where(x > 0.8, 1.0, 0.0)  # a spot at +x
    p = _plot_coordinates(sphere.vertices)
    azim = facing_azimuth(p, hot_x, sphere.faces)
    assert min(abs(azim % 360), 360 - azim % 360) <= 20  # the camera looks from +x
    hot_front = np.where(sphere.vertices[:, 2] > 0.8, 1.0, 0.0)  # +z of the file is -y in plot coordinates
    azim = facing_azimuth(p, hot_front, sphere.faces)
    assert abs(((azim + 90) + 180) % 360 - 180) <= 20
    # nothing to face, or a spot on top that every side sees alike: the usual front view
    assert facing_azimuth(p, np.ones(sphere.n_vertices), sphere.faces) == DEFAULT_AZIM
    top = np.where(sphere.vertices[:, 1] > 0.8, 1.0, 0.0)
    assert facing_azimuth(p, top, sphere.faces) == pytest.approx(DEFAULT_AZIM % 360)


def test_plot_analysis_marks_points_and_rejects_bad_ones(tmp_path):
    d = datasets.demo_pair(subdivisions=2)
    a = mw.analyze_map(d.source, d.target, d.map, k=10)
    fig = mw.plot_analysis(a, points=[1, 2], lines=True, up="y")
    assert len(fig.artists) == 2  # one line per point, across the panels
    with pytest.raises(ValueError, match=r"points must be source vertices in 0\.\."):
        mw.plot_analysis(a, points=[d.source.n_vertices])
    with pytest.raises(ValueError, match="up must be one of"):
        mw.plot_analysis(a, up="sideways")


def test_axis_alignment_is_the_cosine_of_the_nearest_principal_axis():
    """An ellipsoid with three distinct semi-axes, turned: its principal axes are the
    rotation's columns, so the alignment is the largest |entry| of the rotation."""
    sphere = trimesh.creation.icosphere(subdivisions=4)
    ellipsoid = sphere.vertices * [3.0, 1.5, 0.6]
    assert axis_alignment(ellipsoid, sphere.faces) == pytest.approx(1.0, abs=1e-9)
    for seed in range(3):
        turn = Rotation.random(random_state=seed).as_matrix()
        got = axis_alignment(ellipsoid @ turn.T, sphere.faces)
        assert got == pytest.approx(np.abs(turn).max(), abs=1e-6)
        assert got < 0.999  # turned off its axes
