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


def test_an_off_file_reads_the_same_in_one_go_and_line_by_line(tmp_path, mesh, monkeypatch):
    """A regular OFF body is read by numpy in one go; any other falls back to the reader's loop.
    Both give the same shape, bit for bit, comments, colours and a quad included."""
    from mapwidget import formats

    regular = tmp_path / "regular.off"
    write_off(regular, mesh.vertices, mesh.faces)
    # colours after each vertex and face, a comment and a blank line: still regular
    text = regular.read_text().splitlines()
    nv = mesh.n_vertices
    coloured = ["COFF", "# a comment", text[1], ""]
    coloured += [f"{line} 0.5 0.5 0.5 1" for line in text[2 : 2 + nv]]
    coloured += [f"{line} 255 0 0" for line in text[2 + nv :]]
    (tmp_path / "coloured.off").write_text("\n".join(coloured) + "\n")
    # a quad in place of the first triangle: the loop fans it
    a, d = mesh.faces[0], mesh.faces[1][0]
    quad = text[: 2 + nv] + [f"4 {a[0]} {a[1]} {a[2]} {d}"] + text[3 + nv :]
    (tmp_path / "quad.off").write_text("\n".join(quad) + "\n")

    read = {}
    for name in ("regular", "coloured", "quad"):
        path = tmp_path / f"{name}.off"
        fast = formats._read_off(path)
        read[name] = fast
        with monkeypatch.context() as m:
            m.setattr(formats, "_regular_off_body", lambda *args: None)
            looped = formats._read_off(path)
        np.testing.assert_array_equal(fast[0], looped[0], err_msg=name)
        assert fast[0].dtype == looped[0].dtype == np.float64
        faces = fast[1] if isinstance(fast[1], np.ndarray) else formats._fan(fast[1])[0]
        np.testing.assert_array_equal(faces, formats._fan(looped[1])[0], err_msg=name)
    # the regular files went through numpy, the quad through the loop
    assert isinstance(read["regular"][1], np.ndarray) and isinstance(read["coloured"][1], np.ndarray)
    assert isinstance(read["quad"][1], list) and [len(p) for p in read["quad"][1]].count(4) == 1
    np.testing.assert_array_equal(read["regular"][0], mesh.vertices)
    np.testing.assert_array_equal(read["regular"][1], mesh.faces)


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
