"""Answers a user can trust on files from other tools (issue #40).

Each case here was silently wrong on 023d3ac: a half turn passed as a good map, a file's winding
convention faked a mirror, a map read with the wrong index base went through ``Correspondence``,
and the command line's advice named options it does not have.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation
from test_camera import figure_on_legs, written_with

import mapwidget as mw
from mapwidget import datasets
from mapwidget.nearest import nearest_neighbors
from mapwidget.orientation import TURN_LIMIT, map_orientation, rigid_fit, rotation_angle
from mapwidget.shape import Shape
from mapwidget.viz.camera import pair_views

from helpers import data_dir, grid, run_cli, shared_maps


def _turned_map(shape, R):
    """The map that sends each vertex to the vertex nearest to its position turned by ``R``."""
    return nearest_neighbors(shape.vertices, shape.vertices @ R.T)


# -- half turns --------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "axis, swapped",
    [("y", "front and back"), ("z", "head and feet"), ("x", "head and feet")],
)
def test_a_half_turn_is_called_turned_with_what_it_swaps(axis, swapped):
    """A figure with distinct front and back (a head at +x), mapped onto itself turned half round: about
    its up axis (front swapped with back, and left with right), or about a horizontal one (head with feet)."""
    figure = figure_on_legs()
    t = _turned_map(figure, Rotation.from_euler(axis, 180, degrees=True).as_matrix())
    o = map_orientation(figure, figure, t)
    # a half turn keeps orientation: the triangles cannot call it mirrored (a head snapped onto a tail
    # reverses some of them, so the verdict may be unclear)
    assert not o.mirrored and o.verdict != "mirrored"
    assert o.up == "+y" and o.turn > TURN_LIMIT and o.turned and o.swapped == swapped
    d = mw.diagnose_map(figure, figure, t, k=10)
    assert d.turned and d.swapped == swapped and d.globally_wrong and f"TURNED: {swapped} swapped" in d.summary()
    notes = pair_views(figure, figure, t).notes
    assert [n for n in notes if n.startswith("map looks turned")] == [
        f"map looks turned: {swapped} swapped (its fit turns the target {o.turn:.0f}°)"
    ]
    # the identity is no turn
    ident = map_orientation(figure, figure, np.arange(figure.n_vertices))
    assert not ident.turned and ident.turn < 1


def _overlap(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_the_diagnosis_figure_of_a_half_turn_says_it_once_and_clear_of_the_panels():
    import matplotlib.pyplot as plt

    figure = figure_on_legs()
    t = _turned_map(figure, Rotation.from_euler("y", 180, degrees=True).as_matrix())
    d = mw.diagnose_map(figure, figure, t, k=10)
    fig = mw.plot_diagnosis(d)
    try:
        title = fig._suptitle
        assert title.get_text().count("front and back swapped") == 1, title.get_text()
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        box = title.get_window_extent(renderer)
        panels = [ax.title.get_window_extent(renderer) for ax in fig.axes if ax.title.get_text()]
        assert panels and not any(_overlap(box, p) for p in panels)
    finally:
        plt.close(fig)


def test_between_files_written_in_other_frames_no_turn_is_claimed():
    """The same figure written z-up (a correct map turns it 90°), or turned 180° about (0, 1, 1) so that
    its file's up is z (a correct map turns it 180°): the files share no frame, nothing is claimed."""
    figure = figure_on_legs()
    ident = np.arange(figure.n_vertices)
    for other in (
        written_with(figure, "+z"),
        Shape(figure.vertices @ Rotation.from_rotvec(np.pi * np.array([0, 1, 1]) / np.sqrt(2)).as_matrix().T,
              figure.faces),
    ):  # fmt: skip
        o = map_orientation(figure, other, ident)
        assert o.up is None and not o.turned and o.swapped == ""
        assert not any(n.startswith("map looks turned") for n in pair_views(figure, other, ident).notes)
    assert map_orientation(figure, other, ident).turn > 170  # the 180° case: a large turn, and no swap


def test_evaluate_ranks_a_turned_map_with_the_mirrored_ones():
    rows = [
        {"status": "ok", "verdict": "kept", "turned": None, "median_score": 0.9},
        {"status": "ok", "verdict": "kept", "turned": "front and back", "median_score": 0.1},
        {"status": "ok", "verdict": "unclear", "turned": None, "median_score": 0.5},
    ]
    ranked = mw.evaluation.rank_rows(rows)
    assert [r["tier"] for r in ranked] == ["1 kept", "3 mirrored or turned", "2 unclear"]
    assert [r["rank"] for r in ranked] == [1, 3, 2]


def _half_turn_cases():
    """The shared maps with a ground truth, for one test each (one skipped case without the data)."""
    data = data_dir()
    if data is None or not data.is_dir():
        return [pytest.param(None, id="no shared data")]
    return [m.name for m in shared_maps(data) if m.truth is not None]


@pytest.fixture(scope="module")
def maps(data):
    return {m.name: m for m in shared_maps(data) if m.truth is not None}


@pytest.mark.parametrize("name", _half_turn_cases())
def test_each_shared_map_is_called_turned_exactly_when_its_truth_says_so(maps, name):
    """The answer, from the truth: a map whose images lie half round from the true images (the rigid
    fit of the true images onto the map's, on the target, turns more than the limit). The verdict
    reads only the map."""
    m = maps[name]
    rows = np.arange(0, m.source.n_vertices, max(1, m.source.n_vertices // 3000))
    R, _ = rigid_fit(m.target.vertices[m.map[rows]], m.target.vertices[m.truth[rows]])
    truly = rotation_angle(R) > TURN_LIMIT
    assert map_orientation(m.source, m.target, m.map).turned == truly


# -- winding ---------------------------------------------------------------------------------------
def _rewound(shape):
    return Shape(shape.vertices, shape.faces[:, [0, 2, 1]], name=f"{shape.name} (rewound)")


def _open_scan():
    """A closed creature with holes cut out of it (its outside can still be read)."""
    creature, _ = datasets.creature(3)
    keep = np.ones(creature.n_faces, bool)
    keep[::40] = False  # about 130 holes
    return Shape(creature.vertices, creature.faces[keep], name="scan with holes")


@pytest.mark.parametrize("make", [lambda: datasets.creature(3)[0], _open_scan], ids=["closed", "open scan"])
def test_the_identity_onto_a_rewound_copy_is_kept(make):
    shape = make()
    with pytest.warns(mw.MeshWarning, match="faces wound inward .* reversed, so that the normals point outward"):
        rewound = _rewound(shape)
    assert any("wound inward" in f for f in rewound.findings) and rewound.outside_known
    np.testing.assert_array_equal(rewound.faces, shape.faces)  # wound as the original, vertex order kept
    o = map_orientation(shape, rewound, np.arange(shape.n_vertices))
    assert o.verdict == "kept" and not o.mirrored and o.reversed_fraction < 0.01


def test_faces_wound_against_their_neighbours_are_reoriented():
    creature, _ = datasets.creature(3)
    faces = creature.faces.copy()
    faces[::3] = faces[::3, [0, 2, 1]]  # every third face the other way round
    with pytest.warns(mw.MeshWarning, match=r"faces were wound against their neighbours: reoriented to agree"):
        mixed = Shape(creature.vertices, faces)
    np.testing.assert_array_equal(mixed.faces, creature.faces)
    assert map_orientation(creature, mixed, np.arange(creature.n_vertices)).verdict == "kept"


def test_an_open_sheets_outside_is_undecided_and_its_winding_calls_no_mirror():
    sheet = Shape(*grid())
    flipped = Shape(sheet.vertices, sheet.faces[:, [0, 2, 1]])
    assert not sheet.outside_known and not flipped.outside_known
    assert any("outside cannot be read" in f for f in flipped.findings)
    o = map_orientation(sheet, flipped, np.arange(sheet.n_vertices))
    assert o.reversed_fraction > 0.99  # every triangle reversed, and that alone says nothing here
    assert o.verdict == "unclear" and not o.mirrored
    d = mw.diagnose_map(sheet, flipped, np.arange(sheet.n_vertices), k=8)
    assert d.verdict == "unclear" and not d.flipped


def test_a_good_shared_map_onto_a_rewound_copy_is_kept(data):
    """The BCICP map gorilla_03 -> man_03 onto its target wound the other way (``3 a b c`` -> ``3 a c b``)."""
    folder = data / "tosca_noniso"
    source, target = mw.load_shape(folder / "8_gorilla_03.off"), mw.load_shape(folder / "8_man_03.off")
    t = mw.load_map(folder / "maps" / "bcicp" / "8_gorilla_03_8_man_03.map", base=1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", mw.MeshWarning)
        rewound = _rewound(target)
    before, after = map_orientation(source, target, t), map_orientation(source, rewound, t)
    assert after.verdict == before.verdict == "kept"
    assert after.reversed_fraction == pytest.approx(before.reversed_fraction)


# -- the index base, checked where both shapes are ----------------------------------------------------
def _complete_map():
    """The demo map, kept clear of the target's last vertex (so that every entry + 1 is a vertex)."""
    d = datasets.demo_pair(subdivisions=3)
    t = d.map.copy()
    t[t == d.target.n_vertices - 1] = d.target.n_vertices - 2
    return d, t


def test_a_map_read_with_the_wrong_base_is_said_with_the_fix(tmp_path):
    d, t = _complete_map()
    mw.save_map(tmp_path / "one.txt", t, base=1)
    read = mw.load_map(tmp_path / "one.txt", base=0)  # as the README's ten lines read it: without shapes
    with pytest.warns(mw.MapWarning, match=r"wrong index base: .* read the file with load_map\(path, base=1\)"):
        mw.Correspondence(d.source, d.target, read)
    with pytest.warns(mw.MapWarning, match="wrong index base"):
        mw.analyze_map(d.source, d.target, read, k=6)
    with warnings.catch_warnings():
        warnings.simplefilter("error", mw.MapWarning)  # a right map is silent
        mw.Correspondence(d.source, d.target, mw.load_map(tmp_path / "one.txt", base=1))


# -- advice that works -----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("advice")
    d, t = _complete_map()
    d.source.to_trimesh().export(folder / "m.off")
    trimesh.Trimesh(d.target.vertices, d.target.faces, process=False).export(folder / "n.off")
    return folder, d, t


def test_the_direction_hint_names_what_the_command_line_can_do_and_it_works(files):
    folder, d, _ = files
    coarse, _ = datasets.creature(2)  # fewer vertices than the source: a map's length says its direction
    coarse.to_trimesh().export(folder / "coarse.off")
    back = nearest_neighbors(d.source.vertices, coarse.vertices)  # one source vertex per coarse vertex
    mw.save_map(folder / "back.txt", back)
    done = run_cli("analyze", "m.off", "coarse.off", "back.txt", "--k", "6", "--quiet", cwd=folder)
    assert done.returncode == 2 and "on the command line, the target mesh first" in done.stderr, done.stderr
    assert "--direction" not in done.stderr  # no option the command does not have
    done = run_cli("analyze", "coarse.off", "m.off", "back.txt", "--k", "6", "--quiet", cwd=folder)  # as advised
    assert done.returncode == 0, done.stderr


def test_an_unmatched_entry_is_named_at_the_first_try_and_the_fix_works(files):
    folder, d, t = files
    holes = t.copy()
    holes[[5, 17]] = -1  # a tool's "no match"
    np.savetxt(folder / "holes.txt", holes + 1, fmt="%d")  # a 1-based file, with its -1 entries kept as -1
    (folder / "holes.txt").write_text((folder / "holes.txt").read_text().replace("\n0\n", "\n-1\n"))
    done = run_cli("analyze", "m.off", "n.off", "holes.txt", "--base", "1", "--k", "6", "--quiet", cwd=folder)
    assert done.returncode == 2 and "is -1: an unmatched vertex" in done.stderr, done.stderr
    assert "use --base 0" not in done.stderr and "is it 0-based" not in done.stderr
    # the advice: give each unmatched vertex the image of its nearest matched neighbour
    matched = np.flatnonzero(holes >= 0)
    fixed = holes.copy()
    for i in np.flatnonzero(holes < 0):
        fixed[i] = holes[matched[np.argmin(np.linalg.norm(d.source.vertices[matched] - d.source.vertices[i], axis=1))]]
    mw.save_map(folder / "fixed.txt", fixed, base=1)
    done = run_cli("analyze", "m.off", "n.off", "fixed.txt", "--base", "1", "--k", "6", "--quiet", cwd=folder)
    assert done.returncode == 0, done.stderr
    with pytest.raises(ValueError, match=r"negative index -1 at source vertex 5; .*an unmatched vertex"):
        mw.check_map(holes, d.source.n_vertices, d.target.n_vertices)


# -- evaluate at a glance --------------------------------------------------------------------------
def test_evaluate_says_each_kind_of_warning_once_with_a_count(tmp_path):
    """Three rows whose meshes each have non-manifold edges: one warning of that kind, with its count."""
    base = datasets.icosphere(2)
    rows = []
    for i in range(3):
        fin = np.concatenate([base.vertices, [[0, 0, 1.5 + 0.1 * i]]])
        faces = np.concatenate([base.faces, [[base.faces[0, 0], base.faces[0, 1], len(fin) - 1]]])
        trimesh.Trimesh(fin, faces, process=False).export(tmp_path / f"m{i}.off")
        mw.save_map(tmp_path / f"t{i}.txt", np.arange(len(fin)))
        rows.append(f"m{i}.off,m{i}.off,t{i}.txt")
    (tmp_path / "pairs.csv").write_text("source,target,map\n" + "\n".join(rows) + "\n")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mw.evaluate(tmp_path / "pairs.csv", k=6, cache=False, progress=False)
    manifold = [str(w.message) for w in caught if "non-manifold" in str(w.message)]
    assert len(manifold) == 1 and "(in 3 rows; 2 more like it: lines 2, 3, 4 of" in manifold[0], manifold


def test_the_console_ranking_names_pairs_with_units_and_says_what_the_correlation_means():
    from mapwidget.cli import _correlation_says, _row_name, _row_numbers

    row = {"source": "/d/gorilla_01.off", "target": "/d/woman_01.off", "map": "/d/bim/a.map", "median_score": 0.42,
           "mean_error": 0.0123, "verdict": "kept", "turned": "front and back"}  # fmt: skip
    assert _row_name(row, "/d") == "gorilla_01 -> woman_01 (bim/a.map)"
    assert _row_numbers(row) == "median score 0.42, true mean error 0.0123 √area [turned: front and back swapped]"
    assert _correlation_says(-0.385).startswith("negative, the score ranks these maps against their true error")
    assert _correlation_says(0.7).startswith("positive, the maps the score calls worse are the worse ones")
    assert _correlation_says(0.05).startswith("about 0")
