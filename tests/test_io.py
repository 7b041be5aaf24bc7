import numpy as np
import pytest

import mapwidget as mw
from mapwidget import datasets


@pytest.fixture
def mesh():
    s, _ = datasets.creature(2)
    # shuffle vertex order so that a loader that re-orders would be caught
    rng = np.random.default_rng(3)
    perm = rng.permutation(s.n_vertices)
    inv = np.argsort(perm)
    return mw.Shape(s.vertices[perm], inv[s.faces])


def write_off(path, v, f):
    with open(path, "w") as fh:
        fh.write(f"OFF\n{len(v)} {len(f)} 0\n")
        for p in v:
            fh.write(" ".join(f"{x:.17g}" for x in p) + "\n")
        for t in f:
            fh.write(f"3 {t[0]} {t[1]} {t[2]}\n")


def test_off_obj_ply_keep_vertex_order(tmp_path, mesh):
    write_off(tmp_path / "m.off", mesh.vertices, mesh.faces)
    with open(tmp_path / "m.obj", "w") as fh:
        fh.write("# obj\n")
        for p in mesh.vertices:
            fh.write("v " + " ".join(f"{x:.17g}" for x in p) + "\n")
        for t in mesh.faces + 1:
            fh.write(f"f {t[0]}/{t[0]} {t[1]}/{t[1]} {t[2]}/{t[2]}\n")
    mesh.to_trimesh().export(tmp_path / "m.ply")
    for name in ("m.off", "m.obj", "m.ply"):
        s = mw.load_shape(tmp_path / name)
        np.testing.assert_allclose(s.vertices, mesh.vertices, err_msg=name)
        np.testing.assert_array_equal(s.faces, mesh.faces, err_msg=name)
        assert s.name == "m"


def test_as_shape_accepts_paths(tmp_path, mesh):
    write_off(tmp_path / "m.off", mesh.vertices, mesh.faces)
    assert mw.as_shape(str(tmp_path / "m.off")).n_vertices == mesh.n_vertices


def test_load_map_text_bases_columns_npy(tmp_path):
    t = np.array([3, 0, 2, 1])
    (tmp_path / "a.txt").write_text("\n".join(map(str, t)) + "\n")
    np.testing.assert_array_equal(mw.load_map(tmp_path / "a.txt"), t)
    (tmp_path / "b.txt").write_text("\n".join(str(x + 1) for x in t))
    np.testing.assert_array_equal(mw.load_map(tmp_path / "b.txt", base=1), t)
    (tmp_path / "c.txt").write_text("\n".join(f"{x} {9 - x}" for x in t))
    with pytest.warns(mw.MapWarning, match="2 columns; the first was used"):
        np.testing.assert_array_equal(mw.load_map(tmp_path / "c.txt"), t)
    np.testing.assert_array_equal(mw.load_map(tmp_path / "c.txt", column=1), 9 - t)
    np.save(tmp_path / "d.npy", t.astype(float))
    np.testing.assert_array_equal(mw.load_map(tmp_path / "d.npy"), t)
    mw.save_map(tmp_path / "e.txt", t, base=1)
    np.testing.assert_array_equal(mw.load_map(tmp_path / "e.txt", base=1), t)


def test_map_from_vts(tmp_path, mesh):
    (tmp_path / "a.vts").write_text("1\n3\n5\n")
    (tmp_path / "b.vts").write_text("2\n2\n7\n")
    t, mask = mw.map_from_vts(tmp_path / "a.vts", tmp_path / "b.vts", 6)
    np.testing.assert_array_equal(t, [1, -1, 1, -1, 6, -1])
    np.testing.assert_array_equal(mask, t >= 0)
    with pytest.raises(ValueError, match="negative index -1"):
        mw.check_map(t, 6, 10)
    # with the source shape the gaps are filled from the nearest known vertex
    n = mesh.n_vertices
    known = np.arange(0, n, 2)
    t2, mask2 = mw.map_from_vts(known + 1, known + 1, n, source=mesh)
    assert mask2.sum() == known.size
    assert np.all(t2 >= 0)
    np.testing.assert_array_equal(t2[known], known)
