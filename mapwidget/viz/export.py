"""Export to mesh tools: coloured PLY files (MeshLab, trimesh) and polyscope."""

from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike

from ..analysis import MapAnalysis
from ..diagnosis import MapDiagnosis
from ..io import ShapeLike, as_shape
from .colors import DEFAULT_CMAP, checked_range, region_rgb, shared_range, to_rgb

__all__ = ["save_ply", "to_polyscope"]


def save_ply(
    path: str | os.PathLike,
    shape: ShapeLike,
    values: ArrayLike,
    *,
    cmap: str = DEFAULT_CMAP,
    color_range: tuple[float, float] | None = None,
) -> None:
    """Write a mesh with per-vertex colours and the raw values, in its own vertex order.

    Parameters
    ----------
    path : str or path-like
        A ``.ply`` file (binary little-endian).
    shape : Shape-like
    values : (n_vertices,) array_like
        The function to show, e.g. ``analysis.target_functions[:, 0]`` or a
        diagnosis score. It is stored as the vertex property ``quality`` (the
        name MeshLab reads as vertex quality; trimesh keeps it in
        ``mesh.metadata["_ply_raw"]``), and as colours under ``cmap``.
    cmap : str
        A matplotlib colour map.
    color_range : (float, float), optional
        Values mapped to the two ends of ``cmap``; default the range of
        ``values``, symmetric about 0 when they change sign.
    """
    shape = as_shape(shape)
    values = np.asarray(values, dtype=np.float64)
    if values.shape != (shape.n_vertices,):
        raise ValueError(f"values have shape {values.shape} but the shape has {shape.n_vertices} vertices")
    folder = os.path.dirname(os.path.abspath(os.fspath(path)))
    if not os.path.isdir(folder):
        raise ValueError(f"cannot write {path}: the folder {folder} does not exist")
    lo, hi = shared_range(values) if color_range is None else checked_range(color_range)
    rgb = np.rint(to_rgb(values, lo, hi, cmap) * 255).astype(np.uint8)
    vertex = np.empty(
        shape.n_vertices,
        dtype=[
            ("x", "<f4"),
            ("y", "<f4"),
            ("z", "<f4"),
            ("red", "u1"),
            ("green", "u1"),
            ("blue", "u1"),
            ("quality", "<f4"),
        ],
    )
    for i, c in enumerate("xyz"):
        vertex[c] = shape.vertices[:, i]
    vertex["red"], vertex["green"], vertex["blue"] = rgb.T
    vertex["quality"] = values
    face = np.empty(shape.n_faces, dtype=[("n", "u1"), ("v", "<i4", (3,))])
    face["n"] = 3
    face["v"] = shape.faces
    header = (
        "ply\nformat binary_little_endian 1.0\ncomment written by mapwidget\n"
        f"element vertex {shape.n_vertices}\n"
        "property float x\nproperty float y\nproperty float z\n"
        "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float quality\n"
        f"element face {shape.n_faces}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    tmp = f"{os.fspath(path)}.partial"
    with open(tmp, "wb") as fh:
        fh.write(header.encode("ascii"))
        fh.write(vertex.tobytes())
        fh.write(face.tobytes())
    os.replace(tmp, path)


def _polyscope():
    try:
        import polyscope
    except ImportError:
        raise ImportError("to_polyscope needs polyscope: pip install 'mapwidget[polyscope]'") from None
    return polyscope


def to_polyscope(result: MapAnalysis | MapDiagnosis, *, r: int = 3, init: bool = True) -> Mapping[str, object]:
    """Register both shapes and every indicator, diagnosis and region array in polyscope.

    Parameters
    ----------
    result : MapAnalysis or MapDiagnosis
    r : int
        Indicators registered from each end (stretch and shrink).
    init : bool
        Call ``polyscope.init()`` first (skip when the caller has).

    Returns
    -------
    dict
        The registered polyscope meshes, ``{"source": ..., "target": ...}``;
        ``polyscope.show()`` opens the viewer.
    """
    ps = _polyscope()
    diagnosis = result if isinstance(result, MapDiagnosis) else None
    analysis = result.analysis if diagnosis is not None else result
    if not isinstance(analysis, MapAnalysis):
        raise TypeError(f"to_polyscope takes a MapAnalysis or a MapDiagnosis, got {type(result).__name__}")
    if analysis.source is None or analysis.target is None:
        raise ValueError("to_polyscope needs the shapes; pass source= and target= to analyze_fmap")
    if init:
        ps.init()
    names = {"source": analysis.source.name or "source", "target": analysis.target.name or "target"}
    meshes = {
        role: ps.register_surface_mesh(f"{role}: {names[role]}", shape.vertices, shape.faces)
        for role, shape in (("source", analysis.source), ("target", analysis.target))
    }
    r = analysis._check_r(r)
    for end, shown in (("stretch", analysis.stretch(r)), ("shrink", analysis.shrink(r))):
        for j in range(r):
            label = f"{end} {j + 1} (s = {shown.singular_values[j]:.3f})"
            w_m, w_n = shown.source_functions[:, j], shown.target_functions[:, j]
            lo, hi = shared_range(w_m, w_n)
            meshes["source"].add_scalar_quantity(label, w_m, vminmax=(lo, hi), cmap="coolwarm")
            meshes["target"].add_scalar_quantity(label, w_n, vminmax=(lo, hi), cmap="coolwarm")
    if diagnosis is not None:
        d = diagnosis
        meshes["source"].add_scalar_quantity("diagnosis score", d.score, vminmax=(0.0, 3.0), cmap="reds")
        for name, values in d.components.items():
            meshes["source"].add_scalar_quantity(f"component: {name}", values)
        meshes["source"].add_color_quantity("regions", region_rgb(d.region_labels))
        meshes["target"].add_color_quantity("regions (images)", region_rgb(d.target_labels()))
    return meshes
