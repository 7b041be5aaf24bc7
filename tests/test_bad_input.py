"""Every bad input gets a clear error (or the documented correct behaviour)."""

import warnings

import numpy as np
import pytest

import mapwidget as mw
from mapwidget import datasets

from helpers import grid


@pytest.fixture(scope="module")
def pair():
    s = datasets.icosphere(2)  # 162 vertices
    t = mw.Shape(s.vertices * 1.1, s.faces)
    return s, t


# -- maps ----------------------------------------------------------------------
def test_map_wrong_length_names_counts_and_direction():
    with pytest.raises(ValueError, match=r"map has 4999 entries but the source shape has 5000 vertices"):
        mw.check_map(np.zeros(4999, int), 5000, 6000)
    with pytest.raises(ValueError, match="other direction"):
        mw.check_map(np.zeros(6000, int), 5000, 6000)


def test_map_out_of_range_suggests_base_1():
    t = np.arange(1, 11)  # 1-based identity of 10 vertices
    with pytest.raises(ValueError, match=r"index 10 at source vertex 9.*base=1"):
        mw.check_map(t, 10, 10)
    with pytest.raises(ValueError, match=r"index 50 at source vertex 2") as e:
        mw.check_map([0, 1, 50, 3], 4, 10)
    assert "base=1" not in str(e.value)


@pytest.mark.parametrize(
    "bad, fragment",
    [
        ([0, -1, 2], "negative index -1 at source vertex 1"),
        ([0, 1.5, 2], "non-integer entry 1.5 at position 1"),
        ([0, np.nan, 2], "non-finite entry"),
        ([], "is empty"),
        (["a", "b", "c"], "integer indices"),
        ([True, False, True], "booleans"),
    ],
)
def test_map_bad_entries(bad, fragment):
    with pytest.raises(ValueError, match=fragment):
        mw.check_map(np.array(bad), 3, 5)


def test_map_integral_floats_accepted():
    np.testing.assert_array_equal(mw.check_map(np.array([2.0, 0.0, 1.0]), 3, 3), [2, 0, 1])


def test_map_hitting_few_targets_warns_about_shrink_end(pair):
    s, t = pair
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        a = mw.analyze_map(s, t, np.zeros(s.n_vertices, int), k=5)
    # one problem, one warning: the map is validated once
    assert [str(w.message) for w in caught if issubclass(w.category, mw.MapWarning)] == [
        "map reaches only 1 of the 162 target vertices (0.6%); the shrink end of the spectrum will show the uncovered part of the target"
    ]
    assert a.singular_values[-1] < 1e-6  # a non-surjective map: a singular value near 0
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mw.analyze_collection([s, s], t, [np.zeros(s.n_vertices, int), np.arange(s.n_vertices)], k=5)
    assert len([w for w in caught if issubclass(w.category, mw.MapWarning)]) == 1


def test_zero_based_map_read_as_one_based_is_flagged(tmp_path):
    n = 50
    t = np.arange(n)
    t[0] = 1  # 0-based, never uses vertex 0: the range check alone cannot tell
    mw.save_map(tmp_path / "m.txt", t)
    with pytest.warns(
        mw.MapWarning,
        match=r"index 50 \(the last target vertex\) never occurs while 1..49 all do: the file looks 0-based; use base=0",
    ):
        mw.load_map(tmp_path / "m.txt", base=1, n_target=n)
    # a genuine 1-based map that uses vertex n raises nothing
    mw.save_map(tmp_path / "ok.txt", np.arange(n), base=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        np.testing.assert_array_equal(mw.load_map(tmp_path / "ok.txt", base=1, n_target=n), np.arange(n))
        # nor does a 1-based map that misses vertex n but also others (a non-surjective map)
        partial = np.arange(n) + 1
        partial[[3, n - 1]] = 1
        mw.save_map(tmp_path / "partial.txt", partial)
        mw.load_map(tmp_path / "partial.txt", base=1, n_target=n)


def test_duplicate_vts_rows_are_reported_and_resolved_by_the_first(tmp_path):
    (tmp_path / "a.vts").write_text("1\n3\n3\n5\n3\n1\n")
    (tmp_path / "b.vts").write_text("2\n4\n4\n7\n6\n9\n")
    with pytest.warns(
        mw.MapWarning,
        match=r"names 3 vertices more than once \(6 rows, 3 distinct vertices\); the first row of each was kept, and 2 of the 3 later rows named another target vertex",
    ):
        t, mask = mw.map_from_vts(tmp_path / "a.vts", tmp_path / "b.vts", 6)
    np.testing.assert_array_equal(t, [1, -1, 3, -1, 6, -1])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no duplicates, no warning
        mw.map_from_vts([1, 2], [2, 1], 3)


def test_stl_corners_are_merged_with_one_warning(tmp_path):
    shape, _ = datasets.creature(3)
    shape.to_trimesh().export(tmp_path / "c.stl")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        stl = mw.load_shape(tmp_path / "c.stl")
    assert [w.category for w in caught] == [mw.MeshWarning]
    assert f"{3 * shape.n_faces} corners at {shape.n_vertices} distinct positions" in str(caught[0].message)
    assert "give maps with OFF, OBJ or PLY" in str(caught[0].message)
    assert stl.n_vertices == shape.n_vertices and stl.n_components == 1 and stl.merged_corners
    # the same surface: the STL's vertices are the creature's, in another order
    from mapwidget.nearest import nearest_neighbors

    order = nearest_neighbors(shape.vertices, stl.vertices)
    np.testing.assert_allclose(stl.vertices, shape.vertices[order], atol=1e-6)
    # an index map cannot refer to merged corners: refused in one line, on either side, before any solve
    for source, target, t in ((stl, shape, order), (shape, stl, np.argsort(order))):
        with pytest.raises(
            ValueError, match=r"is an STL mesh whose corners were merged.*give the mesh as OFF, OBJ or PLY"
        ):
            mw.analyze_map(source, target, t, k=10, cache=False)
    np.savetxt(tmp_path / "m.txt", order, fmt="%d")
    with pytest.raises(ValueError, match="STL mesh whose corners were merged"):
        mw.load_map(tmp_path / "m.txt", source=stl, target=shape)
    # what needs no index map still works, and a map made for the merged order can be given knowingly
    assert mw.laplace_basis(stl, 10).k == 10
    a = mw.analyze_map(mw.Shape(stl.vertices, stl.faces), shape, order, k=10)
    np.testing.assert_allclose(a.singular_values, 1.0, atol=1e-4)


def test_analyze_map_rejects_bad_map_before_any_solve(pair):
    s, t = pair
    with pytest.raises(ValueError, match="161 entries but the source shape has 162"):
        mw.analyze_map(s, t, np.arange(161), k=5)


# -- meshes --------------------------------------------------------------------
def test_nan_vertices():
    v, f = grid(4, 4)
    v[5, 1] = np.nan
    with pytest.raises(ValueError, match=r"1 vertices have NaN or infinite coordinates \(first at vertex 5\)"):
        mw.Shape(v, f)
    v[5, 1] = np.inf
    with pytest.raises(ValueError, match="NaN or infinite"):
        mw.Shape(v, f)


def test_faces_index_missing_vertices():
    v, f = grid(4, 4)
    f = f.copy()
    f[3, 2] = 16
    with pytest.raises(ValueError, match=r"face 3 indexes vertex 16, but the mesh has 16 vertices"):
        mw.Shape(v, f)
    with pytest.raises(ValueError, match="1-based faces"):
        mw.Shape(v, grid(4, 4)[1] + 1)


def test_bad_array_shapes():
    with pytest.raises(ValueError, match=r"vertices must have shape \(n_vertices, 3\), got \(4, 2\)"):
        mw.Shape(np.zeros((4, 2)), [[0, 1, 2]])
    with pytest.raises(ValueError, match=r"triangles .* or quads .*, got \(1, 5\)"):
        mw.Shape(np.zeros((5, 3)), [[0, 1, 2, 3, 4]])
    with pytest.raises(ValueError, match="at least one face"):
        mw.Shape(np.zeros((5, 3)), np.zeros((0, 3), int))


def test_quads_are_triangulated_with_a_note():
    v, f = grid(3, 3)
    quads = np.array([[0, 3, 4, 1], [1, 4, 5, 2], [3, 6, 7, 4], [4, 7, 8, 5]])
    with pytest.warns(mw.MeshWarning, match="quad faces were split"):
        s = mw.Shape(v, quads)
    assert s.n_faces == 8
    assert s.area == pytest.approx(0.75)


def test_faces_with_repeated_vertex_are_dropped():
    v, f = grid(3, 3)
    f = np.concatenate([f, [[0, 0, 1]]])
    with pytest.warns(mw.MeshWarning, match="dropped 1 faces"):
        s = mw.Shape(v, f)
    assert s.n_faces == len(f) - 1


def test_needle_and_zero_area_triangles_keep_everything_finite():
    s = datasets.icosphere(2)
    v = np.concatenate([s.vertices, [[0, 0, 1.0000001]]])
    a, b = s.faces[0, 0], s.faces[0, 1]
    # a needle: the new vertex sits almost on top of vertex a; and a zero-area sliver
    mid = 0.5 * (s.vertices[a] + s.vertices[b])
    v = np.concatenate([v, [mid]])
    f = np.concatenate([s.faces, [[a, b, len(v) - 1]], [[a, len(v) - 2, b]]])
    with pytest.warns(mw.MeshWarning):
        shape = mw.Shape(v, f)
    # the sliver (the needle's area is above the floor); both sit on edge a-b, which thus has three faces
    assert shape.findings[0] == "1 zero-area or needle faces: kept, their cotangent weights bounded"
    assert shape.findings[1].startswith("1 non-manifold edges")
    basis = mw.laplace_basis(shape, 10, cache=False)
    assert np.all(np.isfinite(basis.eigenvalues)) and np.all(np.isfinite(basis.eigenvectors))
    assert basis.orthonormality_error() < 1e-8


def test_duplicated_vertices_are_glued():
    # a sphere cut along a meridian, with the seam vertices duplicated
    s = datasets.icosphere(3)
    v, f = s.vertices, s.faces.copy()
    seam = np.flatnonzero((np.abs(v[:, 1]) < 1e-9) & (v[:, 0] > 0))
    remap = np.arange(len(v))
    remap[seam] = len(v) + np.arange(seam.size)
    side = v[f].mean(1)[:, 1] > 0
    f[side] = remap[f[side]]
    with pytest.warns(mw.MeshWarning, match=f"{seam.size} duplicated vertices .*glued when bases are solved"):
        cut = mw.Shape(np.concatenate([v, v[seam]]), f)
    b = mw.laplace_basis(cut, 16, normalize=False, cache=False)
    ref = mw.laplace_basis(s, 16, normalize=False, cache=False)
    np.testing.assert_allclose(b.eigenvalues, ref.eigenvalues, rtol=1e-8, atol=1e-8)
    np.testing.assert_array_equal(b.eigenvectors[seam], b.eigenvectors[len(v) :])
    assert b.orthonormality_error() < 1e-8


def test_unreferenced_vertices_are_kept_with_tiny_mass():
    s = datasets.icosphere(2)
    v = np.concatenate([s.vertices, [[5.0, 5.0, 5.0]]])
    with pytest.warns(mw.MeshWarning, match="1 vertices belong to no face"):
        shape = mw.Shape(v, s.faces)
    b = mw.laplace_basis(shape, 8, cache=False)
    assert b.eigenvectors.shape == (163, 8)
    assert b.mass[-1] < 1e-9 * b.mass[:-1].mean()
    assert np.sum(np.abs(b.eigenvalues) < 1e-8) == 1  # still one component
    assert b.orthonormality_error() < 1e-8
    a = mw.analyze_map(shape, shape, np.arange(163), k=8, k_source=40)
    np.testing.assert_allclose(a.singular_values, 1.0, atol=1e-6)


def test_a_finding_is_kept_with_the_shape_and_said_again_when_its_basis_comes_from_the_cache(tmp_path):
    s = datasets.icosphere(2)
    v = np.concatenate([s.vertices, [[5.0, 5.0, 5.0]]])
    with mw.config_context(cache=str(tmp_path)):
        for run in ("solved", "from the cache"):
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                shape = mw.Shape(v, s.faces)  # a new session makes the shape again
                mw.laplace_basis(shape, 8)
            said = [str(w.message) for w in caught if issubclass(w.category, mw.MeshWarning)]
            assert said == [
                "shape: 1 vertices belong to no face: kept, with their nearest vertex's values and a negligible mass"
            ], (run, said)
            assert shape.findings == (said[0][len("shape: ") :],)
    assert len(list(tmp_path.glob("*.npz"))) == 1  # the second basis came from the cache


def test_duplicate_faces_are_dropped_so_the_identity_onto_the_clean_mesh_preserves_everything():
    s = datasets.icosphere(3)
    doubled = np.concatenate([s.faces, s.faces[:60, ::-1]])  # 60 faces twice, one of them wound the other way
    with pytest.warns(mw.MeshWarning, match="dropped 60 duplicate faces"):
        shape = mw.Shape(s.vertices, doubled)
    np.testing.assert_array_equal(shape.faces, s.faces)
    a = mw.analyze_map(shape, s, np.arange(s.n_vertices), k=10, k_source=60)
    np.testing.assert_allclose(a.singular_values, 1.0, atol=1e-8)


def test_non_manifold_edge():
    v = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -1, 0], [0.5, 0, 1]], float)
    f = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])  # edge 0-1 has three faces
    with pytest.warns(mw.MeshWarning, match=r"^shape: 1 non-manifold edges \(three faces or more on one edge\)"):
        shape = mw.Shape(v, f)
    W = shape.stiffness
    assert abs(W - W.T).max() < 1e-12
    b = mw.laplace_basis(shape, 5, cache=False)
    assert np.all(np.isfinite(b.eigenvalues)) and b.eigenvalues.min() > -1e-9


def test_a_fin_on_a_closed_surface_is_non_manifold():
    s = datasets.icosphere(2)
    a, b = s.faces[0, 0], s.faces[0, 1]
    tip = (s.vertices[a] + s.vertices[b]) * 0.8  # a triangle standing out of the surface on edge a-b
    with pytest.warns(mw.MeshWarning, match="1 non-manifold edges"):
        mw.Shape(np.concatenate([s.vertices, [tip]]), np.concatenate([s.faces, [[a, b, s.n_vertices]]]))


def test_a_clean_mesh_says_nothing():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert datasets.icosphere(3).findings == ()


def test_several_components_stay_correct():
    s = datasets.icosphere(2)
    v = np.concatenate([s.vertices, s.vertices * 0.5 + [4, 0, 0], s.vertices + [0, 4, 0]])
    f = np.concatenate([s.faces, s.faces + 162, s.faces + 324])
    shape = mw.Shape(v, f)
    assert shape.n_components == 3
    b = mw.laplace_basis(shape, 10, cache=False)
    assert np.sum(np.abs(b.eigenvalues) < 1e-8) == 3
    a = mw.analyze_map(shape, shape, np.arange(shape.n_vertices), k=10, k_source=60)
    np.testing.assert_allclose(a.singular_values, 1.0, atol=1e-8)


def test_single_triangle():
    tri = mw.Shape([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    with pytest.raises(ValueError, match="use k <= 2"):
        mw.analyze_map(tri, tri, [0, 1, 2], k=30)
    a = mw.analyze_map(tri, tri, [0, 1, 2], k=2)
    np.testing.assert_allclose(a.singular_values, 1.0, atol=1e-10)


def test_k_too_large_names_the_maximum(pair):
    s, _ = pair
    with pytest.raises(ValueError, match="at most k=162"):
        mw.laplace_basis(s, 500)


# -- measures ------------------------------------------------------------------
@pytest.mark.parametrize(
    "values, fragment",
    [
        (lambda n: np.r_[0.0, np.ones(n - 1)], "must be positive at every vertex, but 1 values are <= 0"),
        (lambda n: np.r_[-1.0, np.ones(n - 1)], r"first: -1.0 at vertex 0"),
        (lambda n: np.r_[np.nan, np.ones(n - 1)], "non-finite value nan at vertex 0"),
        (lambda n: np.ones(n - 1), r"has shape \(161,\) but the shape has 162 vertices"),
        (lambda n: "volume", "unknown measure 'volume'"),
    ],
)
def test_bad_measures(pair, values, fragment):
    s, t = pair
    with pytest.raises(ValueError, match=fragment):
        mw.analyze_map(s, t, np.arange(162), k=5, measure=values(162))


# -- files ---------------------------------------------------------------------
def test_missing_and_empty_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="no mesh file"):
        mw.load_shape(tmp_path / "nope.off")
    (tmp_path / "empty.off").write_text("")
    with pytest.raises(ValueError, match="empty.off: the file is empty"):
        mw.load_shape(tmp_path / "empty.off")
    (tmp_path / "empty.txt").write_text("# just a comment\n")
    with pytest.raises(ValueError, match="empty.txt: the map file is empty"):
        mw.load_map(tmp_path / "empty.txt")


def test_truncated_off_names_file_and_line(tmp_path):
    p = tmp_path / "cut.off"
    p.write_text("OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 2\n")
    with pytest.raises(ValueError, match=r"cut.off, line 7: truncated: the header promises 4 vertices and 2 faces"):
        mw.load_shape(p)
    p.write_text("OFF\n3 1 0\n0 0 0\n1 0 x\n0 1 0\n3 0 1 2\n")
    with pytest.raises(ValueError, match=r"cut.off, line 4: vertex 1: expected three numbers"):
        mw.load_shape(p)
    p.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    with pytest.raises(ValueError, match=r"line 6: face 0 indexes vertex 7, but the file has 3 vertices"):
        mw.load_shape(p)
    p.write_text("PLY\n")
    with pytest.raises(ValueError, match="line 1: expected the OFF header"):
        mw.load_shape(p)


def test_a_nan_vertex_in_a_file_is_named_by_its_line(tmp_path):
    # the line counts comments and blank lines, so it is not the vertex index plus a constant
    p = tmp_path / "nan.off"
    p.write_text("OFF\n# made by hand\n3 1 0\n0 0 0\n\n1 nan 0\n0 1 0\n3 0 1 2\n")
    with pytest.raises(ValueError, match=r"nan.off, line 6: vertex 1 has NaN or infinite coordinates \('1 nan 0'\)"):
        mw.load_shape(p)
    p = tmp_path / "inf.obj"
    p.write_text("# made by hand\nv 0 0 0\nvn 0 0 1\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n")
    with pytest.raises(ValueError, match=r"inf.obj, line 5: vertex 2 has NaN or infinite coordinates \('v 0 inf 0'\)"):
        mw.load_shape(p)


def test_broken_obj_and_ply(tmp_path):
    p = tmp_path / "bad.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nf 1 2 3\n")
    with pytest.raises(ValueError, match=r"bad.obj, line 3: face refers to vertex 3, but only 2 vertices"):
        mw.load_shape(p)
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    with pytest.raises(ValueError, match="no faces"):
        mw.load_shape(p)
    good = datasets.icosphere(1).to_trimesh()
    full = tmp_path / "good.ply"
    good.export(full)
    data = full.read_bytes()
    cut = tmp_path / "cut.ply"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="cut.ply"):
        mw.load_shape(cut)


def test_map_file_with_header_names_line(tmp_path):
    p = tmp_path / "map.txt"
    p.write_text("target_index\n0\n1\n")
    with pytest.raises(
        ValueError, match=r"map.txt, line 1: 'target_index' is not a vertex index \(a header line\? remove it\)"
    ):
        mw.load_map(p)
    p.write_text("0\n1\n2.5\n")
    with pytest.raises(ValueError, match="line 3: '2.5' is not a whole number"):
        mw.load_map(p)
    p.write_text("1\n2\n0\n")
    with pytest.raises(ValueError, match="base=1 was given but the file contains index 0"):
        mw.load_map(p, base=1)


# -- cache ---------------------------------------------------------------------
def _write_entry(args):
    import os

    folder, seed = args
    os.environ["MAPWIDGET_CACHE"] = folder
    from mapwidget import cache

    arrays = {"x": np.full(200_000, float(seed))}
    for _ in range(20):
        cache.store("same-key", arrays)
    return True


def test_concurrent_writers_never_leave_a_torn_entry(tmp_path):
    from concurrent.futures import ProcessPoolExecutor

    from mapwidget import cache

    with ProcessPoolExecutor(2) as pool:
        assert all(pool.map(_write_entry, [(str(tmp_path), 1), (str(tmp_path), 2)]))
    got = cache.load("same-key", tmp_path)
    assert got is not None
    assert np.unique(got["x"]).size == 1 and got["x"][0] in (1.0, 2.0)
    assert not list(tmp_path.glob("*.tmp"))


@pytest.mark.parametrize("loader", [mw.load_shape, mw.load_map, mw.load_vts])
def test_loaders_explain_a_missing_data_path(loader):
    with pytest.raises(TypeError, match="got None.*MAPWIDGET_DATA"):
        loader(None)
