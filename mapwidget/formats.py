"""Reading meshes and maps, keeping vertex order.

OFF and OBJ are parsed here (vertex order exactly as in the file, errors that
name the file and line); PLY, STL and the rest go through trimesh with
``process=False``, which also keeps vertex order.
"""

from __future__ import annotations

import io
import os
import warnings
from pathlib import Path
from typing import Any, Union

import numpy as np
from numpy.typing import ArrayLike
from scipy.sparse.csgraph import dijkstra

from .exceptions import MapWarning, MeshWarning
from .nearest import nearest_neighbors
from .shape import UNMATCHED, Shape, check_indexable, check_map, index_array

#: What every ``source``, ``target`` or ``shape`` argument accepts: a Shape, an
#: object with ``vertices`` and ``faces`` (trimesh, pyFM), a ``(vertices, faces)``
#: pair or a mesh file path (see :func:`as_shape`).
ShapeLike = Union[Shape, "tuple[ArrayLike, ArrayLike]", str, os.PathLike, Any]

__all__ = [
    "base_hint",
    "ShapeLike",
    "as_shape",
    "as_pair",
    "load_shape",
    "load_map",
    "save_map",
    "map_from_vts",
    "load_vts",
    "tear_rate",
    "landmark_distortion",
    "TEAR_EDGES",
]


def _count(n, one, many):
    return f"{n} {one if n == 1 else many}"


def _fail(path, line, msg):
    where = f"{path}, line {line}" if line is not None else str(path)
    return ValueError(f"{where}: {msg}")


def _content_lines(path):
    """(line_number, text) for each line that is not blank or a comment."""
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            raw = fh.read()
    except OSError as exc:
        raise OSError(f"cannot read {path}: {exc.strerror or exc}") from exc
    lines = raw.split("\n")  # as readlines() splits text mode's lines (splitlines() would split at more)
    if "#" in raw:
        lines = [text.split("#", 1)[0] for text in lines]
    return [(no, text) for no, text in enumerate(map(str.strip, lines), start=1) if text]


def _fan(polys):
    """Triangulate polygons given as lists of indices (fan from the first corner)."""
    tris = []
    n_split = 0
    for p in polys:
        if len(p) > 3:
            n_split += 1
        for j in range(1, len(p) - 1):
            tris.append((p[0], p[j], p[j + 1]))
    return np.asarray(tris, dtype=np.int64).reshape(-1, 3), n_split


def _refuse_non_finite(path, verts, lines):
    """The first vertex with a NaN or infinite coordinate, named by its line (``lines[i]`` is
    vertex i's ``(line_number, text)``); checked once for the whole array (a check per line made
    reading a 50k-vertex file several times slower)."""
    bad = np.flatnonzero(~np.isfinite(verts).all(axis=1))
    if bad.size:
        i = int(bad[0])
        no, text = lines[i]
        raise _fail(path, no, f"vertex {i} has NaN or infinite coordinates ({text[:60]!r}); repair them first")


def _regular_table(texts, dtype=np.float64):
    """The lines of numbers as one ``(n_lines, n_columns)`` array, read by numpy's parser in one
    go; None when they are not a table of that type (a line with more or fewer columns, a word),
    and the caller's loop over lines then reads them or names the first bad one. A loop over
    the lines of a 50k-line file in Python took several times longer than the parse."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # numpy's "empty input" and the like: the loop says it better
            return np.loadtxt(io.StringIO("\n".join(texts)), dtype=dtype, ndmin=2)
    except ValueError:
        return None


def _regular_off_body(body, nv, nf):
    """``(vertices, triangles)`` of an OFF body read in one go by numpy's parser, when every
    vertex line holds the same count (three or more) of numbers and every face line is
    ``3 i j k`` (and the same count of integers after it) with indices in range; None
    otherwise, and the line-by-line reader then reads the polygons or names the first bad
    line. Most files are regular, and the loop over lines made reading a 50k-vertex mesh
    several times slower."""
    if nv == 0 or nf == 0:
        return None
    verts = _regular_table(text for _, text in body[:nv])
    faces = _regular_table((text for _, text in body[nv : nv + nf]), dtype=np.int64)
    if verts is None or faces is None:
        return None
    if verts.shape[0] != nv or verts.shape[1] < 3 or faces.shape[0] != nf or faces.shape[1] < 4:
        return None
    tris = faces[:, 1:4]
    if not (faces[:, 0] == 3).all() or tris.min() < 0 or tris.max() >= nv:
        return None
    return np.ascontiguousarray(verts[:, :3]), np.ascontiguousarray(tris)


def _read_off(path):
    lines = _content_lines(path)
    if not lines:
        raise _fail(path, None, "the file is empty; expected an OFF header")
    no, head = lines[0]
    tokens = head.split()
    if not tokens[0].upper().endswith("OFF"):
        raise _fail(path, no, f"expected the OFF header, found {head[:40]!r}")
    rest = tokens[1:]
    pos = 1
    if not rest:
        if len(lines) < 2:
            raise _fail(path, no, "the file ends after the header; expected 'n_vertices n_faces n_edges'")
        no, counts = lines[1]
        rest = counts.split()
        pos = 2
    try:
        nv, nf = int(rest[0]), int(rest[1])
    except (ValueError, IndexError):
        raise _fail(path, no, f"expected 'n_vertices n_faces n_edges', found {' '.join(rest)[:40]!r}") from None
    body = lines[pos:]
    if len(body) < nv + nf:
        have_v = min(len(body), nv)
        last = lines[-1][0]
        raise _fail(
            path,
            last,
            f"truncated: the header promises {nv} vertices and {nf} faces, but the file "
            f"ends after {have_v} vertices and {max(0, len(body) - nv)} faces",
        )
    regular = _regular_off_body(body, nv, nf)
    if regular is not None:
        _refuse_non_finite(path, regular[0], body)
        return regular
    verts = np.empty((nv, 3))
    for i in range(nv):
        no, text = body[i]
        parts = text.split()
        try:
            verts[i] = [float(parts[0]), float(parts[1]), float(parts[2])]
        except (ValueError, IndexError):
            raise _fail(path, no, f"vertex {i}: expected three numbers, found {text[:60]!r}") from None
    _refuse_non_finite(path, verts, body)  # the vertices' lines come first
    polys = []
    for i in range(nf):
        no, text = body[nv + i]
        parts = text.split()
        try:
            count = int(parts[0])
            idx = [int(x) for x in parts[1 : 1 + count]]
        except (ValueError, IndexError):
            raise _fail(path, no, f"face {i}: expected 'count i j k', found {text[:60]!r}") from None
        if len(idx) != count or count < 3:
            raise _fail(path, no, f"face {i}: expected {count} vertex indices (at least 3), found {text[:60]!r}")
        bad = [x for x in idx if x < 0 or x >= nv]
        if bad:
            raise _fail(path, no, f"face {i} indexes vertex {bad[0]}, but the file has {nv} vertices (0..{nv - 1})")
        polys.append(idx)
    return verts, polys


def _read_obj(path):
    verts = []
    v_lines = []  # each vertex's (line number, text), for the message naming a bad one
    polys = []
    lines = _content_lines(path)
    for no, text in lines:
        parts = text.split()
        tag = parts[0]
        if tag == "v":
            try:
                verts.append((float(parts[1]), float(parts[2]), float(parts[3])))
                v_lines.append((no, text))
            except (ValueError, IndexError):
                raise _fail(path, no, f"expected 'v x y z', found {text[:60]!r}") from None
        elif tag == "f":
            idx = []
            for tok in parts[1:]:
                try:
                    j = int(tok.split("/")[0])
                except ValueError:
                    raise _fail(path, no, f"bad face entry {tok!r}") from None
                # OBJ is 1-based; negative indices count back from the latest vertex
                j = j - 1 if j > 0 else len(verts) + j
                if j < 0 or j >= len(verts):
                    raise _fail(
                        path,
                        no,
                        f"face refers to vertex {tok.split('/')[0]}, but only {len(verts)} vertices are defined so far",
                    )
                idx.append(j)
            if len(idx) < 3:
                raise _fail(path, no, f"a face needs at least 3 vertices, found {text[:60]!r}")
            polys.append(idx)
    if not verts:
        raise _fail(path, None, "no vertices ('v' lines) found; is this an OBJ mesh?")
    if not polys:
        raise _fail(path, None, "no faces ('f' lines) found; mapwidget needs a triangle mesh, not a point cloud")
    points = np.asarray(verts)
    _refuse_non_finite(path, points, v_lines)
    return points, polys


def as_shape(obj: object, role: str = "shape") -> Shape:
    """Coerce a Shape, a mesh object, a ``(vertices, faces)`` pair or a file path.

    Parameters
    ----------
    obj : Shape, mesh object, tuple of (vertices, faces), str or os.PathLike
        A mesh object is anything with ``vertices`` and ``faces`` attributes
        (``trimesh.Trimesh``, pyFM's ``TriMesh``); it is read by those two
        attributes only, so its library is not imported. Paths go through
        :func:`load_shape`.
    role : str
        Used in error messages ("source", "target").

    Returns
    -------
    Shape
    """
    if isinstance(obj, Shape):
        return obj
    if hasattr(obj, "vertices") and hasattr(obj, "faces"):
        name = None
        meta = getattr(obj, "metadata", None)
        if isinstance(meta, dict):
            name = meta.get("file_name") or meta.get("name")
        # pyFM's TriMesh and geomfum's meshes keep it in `name`
        value = getattr(obj, "name", None) if name is None else None
        if isinstance(value, str) and value:
            name = value
        return Shape(np.asarray(obj.vertices), np.asarray(obj.faces), name=name)
    if isinstance(obj, (tuple, list)) and len(obj) == 2:
        return Shape(obj[0], obj[1])
    if isinstance(obj, (str, os.PathLike)):
        return load_shape(obj)
    raise TypeError(
        f"{role} must be a mapwidget.Shape, a trimesh.Trimesh, a (vertices, faces) pair "
        f"or a mesh file path, got {type(obj).__name__}"
    )


def as_pair(source: object, target: object, t: ArrayLike) -> tuple[Shape, Shape, np.ndarray]:
    """``(source, target, t)``: two shapes (as :func:`as_shape` takes them) and a map source → target, checked."""
    source, target = as_shape(source, "source"), as_shape(target, "target")
    return source, target, check_map(t, source.n_vertices, target.n_vertices, warn_coverage=False)


def _as_path(path, what: str) -> Path:
    if path is None:
        # datasets.data_path returns None when $MAPWIDGET_DATA lacks the file
        raise TypeError(
            f"expected a {what} file path, got None (if it came from datasets.data_path, MAPWIDGET_DATA is unset or lacks the file)"
        )
    return Path(path)


def load_shape(path: str | os.PathLike, name: str | None = None) -> Shape:
    """Read a triangle mesh, keeping the vertex order of the file.

    Parameters
    ----------
    path : str or os.PathLike
        OFF and OBJ are parsed directly; PLY, STL and other formats go through
        ``trimesh.load(path, process=False)``. Polygons are fan-triangulated
        with a :class:`MeshWarning`. STL has no shared vertices: corners at one
        position are merged, numbered in order of first appearance, with a
        :class:`MeshWarning`; the shape's ``merged_corners`` is True, and an
        index map with it is refused (:func:`mapwidget.shape.check_indexable`).
    name : str, optional
        Default: the file name without its extension.

    Returns
    -------
    Shape
    """
    path = _as_path(path, "mesh")
    if not path.exists():
        raise FileNotFoundError(f"no mesh file at {path}")
    if path.is_dir():
        raise IsADirectoryError(f"{path} is a folder, not a mesh file")
    name = path.stem if name is None else name
    suffix = path.suffix.lower()
    if path.stat().st_size == 0:
        raise _fail(path, None, "the file is empty")
    split = 0
    if suffix == ".off":
        verts, polys = _read_off(path)
    elif suffix == ".obj":
        verts, polys = _read_obj(path)
    else:
        verts, polys, split = _read_with_trimesh(path)
    merged = False
    if suffix == ".stl":
        n_corners = verts.shape[0]
        verts, polys = _merge_stl_corners(path, verts, polys)
        merged = verts.shape[0] < n_corners
    faces, n_split = _fan(polys) if isinstance(polys, list) else (polys, split)
    if faces.shape[0] == 0:
        raise _fail(path, None, "the mesh has no faces; mapwidget needs a triangle mesh")
    try:
        return Shape(verts, faces, name=name, merged_corners=merged, split_polygons=n_split)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None


def _merge_stl_corners(path, verts, faces):
    """Corners of an STL file at one position become one vertex, in order of first appearance.

    STL stores three corners per triangle and no shared vertices, so without
    this every triangle would be its own component and the spectrum garbage.
    """
    uniq, first, inverse = np.unique(verts, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")
    relabel = np.empty(uniq.shape[0], dtype=np.int64)
    relabel[order] = np.arange(uniq.shape[0])
    merged = verts[np.sort(first)]
    if merged.shape[0] < verts.shape[0]:
        warnings.warn(
            f"{path}: STL stores every triangle's corners separately; {verts.shape[0]} corners at "
            f"{merged.shape[0]} distinct positions were merged into shared vertices, numbered in "
            "order of first appearance. An index map cannot refer to this order, and one given with "
            "this mesh is refused: give maps with OFF, OBJ or PLY files",
            MeshWarning,
            stacklevel=3,
        )
    return merged, relabel[inverse.ravel()][np.asarray(faces)]


def _split_by_trimesh(mesh) -> int:
    """How many polygons of more than 3 corners a PLY file trimesh read held (it splits them silently)."""
    face = getattr(mesh, "metadata", {}).get("_ply_raw", {}).get("face", {})
    data = face.get("data") if isinstance(face, dict) else None
    if isinstance(data, dict):  # an ASCII file: the lists as read
        corners = data.get("vertex_indices")
    elif isinstance(data, np.ndarray) and data.dtype.names and "vertex_indices" in data.dtype.names:
        corners = data["vertex_indices"]  # a binary file: a structured array
    else:
        return 0
    if corners is None:
        return 0
    corners = np.asarray(corners, dtype=object) if not isinstance(corners, np.ndarray) else corners
    if corners.dtype != object and corners.ndim == 2:
        return int(corners.shape[0]) if corners.shape[1] > 3 else 0
    return int(sum(len(c) > 3 for c in corners))


def _read_with_trimesh(path):
    # imported on first use: trimesh takes ~0.5 s to import, and OFF/OBJ need none of it
    import trimesh

    try:
        mesh = trimesh.load(path, process=False, force="mesh")
    except Exception as exc:  # trimesh raises many kinds for bad files
        raise ValueError(f"{path}: could not be read as a mesh ({type(exc).__name__}: {exc})") from None
    v = np.asarray(getattr(mesh, "vertices", np.empty((0, 3))))
    f = np.asarray(getattr(mesh, "faces", np.empty((0, 3))))
    if v.shape[0] == 0:
        raise ValueError(f"{path}: no vertices could be read (empty or truncated file?)")
    if f.ndim != 2 or f.shape[0] == 0:
        raise ValueError(f"{path}: no faces could be read; mapwidget needs a triangle mesh, not a point cloud")
    return v, f, _split_by_trimesh(mesh)


def load_map(
    path: str | os.PathLike,
    base: int = 0,
    *,
    column: int | None = None,
    n_target: int | None = None,
    source: ShapeLike | None = None,
    target: ShapeLike | None = None,
) -> np.ndarray:
    """Read a point-to-point map: text (one index per line, or a column), or ``.npy``.

    Parameters
    ----------
    path : str or os.PathLike
        ``.npy``: a 1-D integer array. ``.vts``: use :func:`map_from_vts`.
        Anything else is text with one integer per line; with several columns,
        ``column`` picks one. Lines starting with ``#`` are comments.
    base : {0, 1}
        Index of the first vertex in the file; 1-based files (Matlab) use 1.
    column : int, optional
        Column to read from a multi-column text file. By default the first,
        with a :class:`MapWarning` when the file has more than one.
    n_target : int, optional
        Vertex count of the target (taken from ``target`` when that is given).
        With ``base=1`` it lets a 0-based file be recognised even when it has
        no 0: if index ``n_target`` never occurs while ``1 .. n_target - 1``
        all do, the data fit base 0 better, and a :class:`MapWarning` says so.
    source, target : Shape-like, optional
        The shapes the map goes between. When the file reads as a valid map in
        both bases, the base that was not given is tried too: a reading off by
        one sends adjacent source vertices to unrelated target vertices, so if
        the other base tears the map clearly less (:func:`tear_rate`), the file
        is refused with a one-line error naming the base that fits.

    Returns
    -------
    (n,) int64 ndarray, 0-based
    """
    path = _as_path(path, "map")
    if base not in (0, 1):
        raise ValueError(f"base must be 0 or 1, got {base!r}")
    if not path.exists():
        raise FileNotFoundError(f"no map file at {path}")
    if path.suffix.lower() == ".vts":
        raise ValueError(
            f"{path} is a .vts correspondence file; use mapwidget.map_from_vts(source_vts, target_vts, n_source)"
        )
    if path.suffix.lower() == ".npy":
        values = np.load(path, allow_pickle=False)
        if values.ndim != 1:
            raise ValueError(f"{path}: expected a 1-D array of indices, got shape {values.shape}")
        values = index_array(values, str(path), "a map file holds one integer index per source vertex")
    else:
        values = _read_map_text(path, column)
    shapes = None
    if source is not None and target is not None:
        shapes = as_shape(source, "source"), as_shape(target, "target")
        check_indexable(shapes[0], "source")
        check_indexable(shapes[1], "target")
        n_target = shapes[1].n_vertices
    if base == 1:
        if values.min() < 0:
            i = int(np.flatnonzero(values < 0)[0])
            raise ValueError(f"{path}: entry {i} (source vertex {i}) is {values[i]}: {UNMATCHED}")
        if values.min() < 1:
            raise ValueError(
                f"{path}: base=1 was given but the file contains index {values.min()}; is it 0-based? use base=0"
            )
        if n_target is not None and n_target >= 2 and values.max() < n_target:
            used = np.zeros(n_target + 1, dtype=bool)
            used[values] = True
            if used[1:n_target].all():
                warnings.warn(
                    f"{path}: read with base=1, but index {n_target} (the last target vertex) never "
                    f"occurs while 1..{n_target - 1} all do: the file looks 0-based; use base=0",
                    MapWarning,
                    stacklevel=2,
                )
    if shapes is not None:
        _check_base(path, values, base, *shapes)
    return values - base


#: Images of two adjacent source vertices farther apart than this many mean target
#: edges (Euclidean) are a tear: a correct map has few, a map read off by one many.
TEAR_EDGES = 5.0
#: The other base fits clearly better when its tear rate is below ``(given - margin) / ratio``.
BASE_RATIO, BASE_MARGIN = 2.0, 0.02


def tear_rate(t: ArrayLike, source: Shape, target: Shape) -> float:
    """Fraction of source edges whose endpoints' images lie more than :data:`TEAR_EDGES` target edges apart.

    On the 56 real algorithm maps of the shared TOSCA data it is at most 0.043
    read with the right base, and at least 0.087 (typically 0.12–0.64) read
    off by one, where the wrong reading is a valid map at all.
    """
    t = np.asarray(t)
    e = source.edges
    gap = np.linalg.norm(target.vertices[t[e[:, 0]]] - target.vertices[t[e[:, 1]]], axis=1)
    return float(np.mean(gap > TEAR_EDGES * target.mean_edge_length))


def landmark_distortion(a: ArrayLike, b: ArrayLike, source: Shape, target: Shape, m: int = 64) -> float:
    """How much corresponding points ``a`` (on the source) and ``b`` (0-based) disagree on distances.

    The mean of ``|d_M(a_i, a_j) / √area_M − d_N(b_i, b_j) / √area_N|`` over m
    evenly spread rows (graph geodesics), divided by the mean source distance:
    0 for an isometry, a few tenths for a non-isometric truth, near 1 for
    points read off by one on meshes whose vertex order is not spatially coherent.
    """
    a, b = np.asarray(a, dtype=np.int64), np.asarray(b, dtype=np.int64)
    rows = np.unique(np.linspace(0, a.size - 1, min(m, a.size)).astype(np.int64))
    dm = dijkstra(source.graph, directed=False, indices=a[rows])[:, a[rows]] / np.sqrt(source.area)
    dn = dijkstra(target.graph, directed=False, indices=b[rows])[:, b[rows]] / np.sqrt(target.area)
    finite = np.isfinite(dm) & np.isfinite(dn)
    scale = dm[finite].mean() if finite.any() else 0.0
    return float(np.abs(dm - dn)[finite].mean() / scale) if scale > 0 else 0.0


def base_hint(t: np.ndarray, source: Shape, target: Shape) -> str:
    """One line when a map (0-based, checked) looks read with the wrong index base, else "".

    It does when its entries shifted by one are a map too and tear clearly less
    (:func:`tear_rate`, the rule of :func:`load_map`'s refusal): read with
    base 0 from a 1-based file, every entry is one too high.
    """
    torn = None
    for shift, base in ((-1, 1), (1, 0)):
        other = t + shift
        if other.min() < 0 or other.max() >= target.n_vertices:
            continue
        torn = tear_rate(t, source, target) if torn is None else torn
        other_torn = tear_rate(other, source, target)
        if other_torn < (torn - BASE_MARGIN) / BASE_RATIO:
            return (
                f"it looks read with the wrong index base: {100 * torn:.0f}% of adjacent source vertices land more "
                f"than {TEAR_EDGES:g} edges apart on the target, but with every entry {shift:+d} only "
                f"{100 * other_torn:.1f}%: read the file with load_map(path, base={base})"
            )
    return ""


def _check_base(path, values, base, source, target):
    """Refuse a map whose other base fits clearly better (both readings valid)."""
    given, other = values - base, values - (1 - base)
    for t in (given, other):
        if t.size != source.n_vertices or t.min() < 0 or t.max() >= target.n_vertices:
            return  # only one reading is a map at all: check_map says what is wrong with the other
    torn, other_torn = tear_rate(given, source, target), tear_rate(other, source, target)
    if other_torn < (torn - BASE_MARGIN) / BASE_RATIO:
        raise ValueError(
            f"{path}: read with base={base}, {100 * torn:.0f}% of adjacent source vertices land more than "
            f"{TEAR_EDGES:g} edges apart on the target, but read with base={1 - base} only "
            f"{100 * other_torn:.1f}%: the file is {1 - base}-based; load it with base={1 - base}"
        )


def _read_map_text(path, column):
    lines = _content_lines(path)
    if not lines:
        raise _fail(path, None, "the map file is empty")
    n_columns = len(lines[0][1].replace(",", " ").split())
    if column is None:
        column = 0
        if n_columns > 1:
            warnings.warn(
                f"{path}: the map file has {n_columns} columns; the first was used (pass column=1 to read another)",
                MapWarning,
                stacklevel=3,
            )
    table = _regular_table(text.replace(",", " ") for _, text in lines)
    if table is not None and table.shape[1] > column:
        values = table[:, column]
        if np.isfinite(values).all() and (values == np.trunc(values)).all():
            return values.astype(np.int64)
    values = np.empty(len(lines), dtype=np.int64)
    for i, (no, text) in enumerate(lines):
        parts = text.replace(",", " ").split()
        try:
            token = parts[column]
        except IndexError:
            raise _fail(path, no, f"expected at least {column + 1} columns, found {text[:60]!r}") from None
        try:
            value = float(token)
        except ValueError:
            hint = " (a header line? remove it)" if i == 0 else ""
            raise _fail(path, no, f"{token[:30]!r} is not a vertex index{hint}") from None
        if not np.isfinite(value) or value != int(value):
            raise _fail(path, no, f"{token!r} is not a whole number")
        values[i] = int(value)
    return values


def save_map(path: str | os.PathLike, t: ArrayLike, base: int = 0) -> None:
    """Write a map as text, one index per line (``base`` added)."""
    np.savetxt(path, np.asarray(t, dtype=np.int64) + int(base), fmt="%d")


def load_vts(path: str | os.PathLike) -> np.ndarray:
    """Read a ``.vts`` file: 1-based vertex indices, first column, one per row.

    Returns
    -------
    (m,) int64 ndarray, still 1-based
    """
    path = _as_path(path, ".vts")
    lines = _content_lines(path)
    if not lines:
        raise _fail(path, None, "the .vts file is empty")
    table = _regular_table((text for _, text in lines), dtype=np.int64)
    if table is not None:
        out = np.ascontiguousarray(table[:, 0])
    else:
        out = np.empty(len(lines), dtype=np.int64)
        for i, (no, text) in enumerate(lines):
            try:
                out[i] = int(text.split()[0])
            except ValueError:
                raise _fail(path, no, f"{text[:30]!r} is not a vertex index") from None
    if out.min() < 1:
        raise _fail(path, None, f"contains index {out.min()}, but .vts files are 1-based")
    return out


def map_from_vts(
    vts_source: str | os.PathLike | ArrayLike,
    vts_target: str | os.PathLike | ArrayLike,
    n_source: int,
    source: ShapeLike | None = None,
    *,
    target: ShapeLike | None = None,
    fill: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Partial ground-truth map from two ``.vts`` correspondence files.

    Row r of both files names the same point on the two shapes (1-based), so
    ``t[vts_source[r] - 1] = vts_target[r] - 1``.

    Parameters
    ----------
    vts_source, vts_target : path or (m,) array_like of int
        1-based vertex indices on the source and the target.
    n_source : int
        Number of source vertices.
    source : Shape, optional
        When given, vertices with no correspondence take the image of the
        nearest (Euclidean) vertex that has one, giving a complete map; ``mask``
        still tells which entries are ground truth.
    target : Shape, optional
        With ``source``: when the files also read as valid 0-based indices,
        that reading is tried too. If it keeps the geodesic distances between
        the corresponding points clearly better (:func:`landmark_distortion`),
        the files are 0-based, and they are refused with a one-line error.
    fill : bool
        With ``source``: fill the vertices without a correspondence (default);
        False leaves them -1 (when ``source`` is given only for the check).

    Returns
    -------
    t : (n_source,) int64 ndarray
        0-based target indices; -1 where unknown (unless ``source`` is given).
    mask : (n_source,) bool ndarray
        True where ``t`` is ground truth.
    """
    a = load_vts(vts_source) if isinstance(vts_source, (str, os.PathLike)) else np.asarray(vts_source, dtype=np.int64)
    b = load_vts(vts_target) if isinstance(vts_target, (str, os.PathLike)) else np.asarray(vts_target, dtype=np.int64)
    if a.shape != b.shape:
        raise ValueError(f"the .vts files have {a.size} and {b.size} rows; row r of each must name the same point")
    if a.min() < 1 or a.max() > n_source:
        raise ValueError(f"source .vts indices must lie in 1..{n_source} (1-based), found {a.min()}..{a.max()}")
    if source is not None and target is not None:
        source, target = as_shape(source, "source"), as_shape(target, "target")
        check_indexable(source, "source")
        check_indexable(target, "target")
        if b.min() < 1 or b.max() > target.n_vertices:
            raise ValueError(
                f"target .vts indices must lie in 1..{target.n_vertices} (1-based), found {b.min()}..{b.max()}"
            )
        if a.max() < n_source and b.max() < target.n_vertices:
            # both readings name vertices: the 1-based one must not keep distances clearly worse
            given, other = landmark_distortion(a - 1, b - 1, source, target), landmark_distortion(a, b, source, target)
            if other < (given - BASE_MARGIN) / BASE_RATIO:
                where = vts_source if isinstance(vts_source, (str, os.PathLike)) else "the source .vts"
                raise ValueError(
                    f"{where}: read as 1-based (as .vts files are), the corresponding points' geodesic distances "
                    f"differ by {100 * given:.0f}% between the shapes, read as 0-based by {100 * other:.0f}%: "
                    "the files are 0-based; add 1 to every index (or make the map with base=0)"
                )
    # a source vertex named in several rows keeps its first row
    _, first = np.unique(a, return_index=True)
    t = np.full(n_source, -1, dtype=np.int64)
    t[a[first] - 1] = b[first] - 1
    if first.size < a.size:
        dropped = np.setdiff1d(np.arange(a.size), first)
        conflicting = int(np.count_nonzero(t[a[dropped] - 1] != b[dropped] - 1))
        warnings.warn(
            f"the source .vts names {_count(dropped.size, 'vertex', 'vertices')} more than once "
            f"({a.size} rows, {first.size} distinct vertices); the first row of each was kept, and "
            f"{conflicting} of the {_count(dropped.size, 'later row', 'later rows')} named another target vertex",
            MapWarning,
            stacklevel=2,
        )
    mask = t >= 0
    if source is not None and fill:
        source = as_shape(source, "source")
        if source.n_vertices != n_source:
            raise ValueError(f"source has {source.n_vertices} vertices but n_source={n_source}")
        known = np.flatnonzero(mask)
        unknown = np.flatnonzero(~mask)
        if unknown.size:
            t[unknown] = t[known[nearest_neighbors(source.vertices[known], source.vertices[unknown])]]
    return t, mask
