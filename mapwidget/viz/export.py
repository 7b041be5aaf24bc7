"""Export to mesh tools: coloured PLY files (MeshLab, trimesh) and polyscope."""

from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np
from numpy.typing import ArrayLike

from ..analysis import MapAnalysis
from ..diagnosis import MapDiagnosis
from ..formats import ShapeLike, as_shape
from .colors import DEFAULT_CMAP, checked_range, shared_range, to_rgb
from .paints import indicator_paint, needs_shapes, regions_paint, score_paint

__all__ = ["save_ply", "to_polyscope"]


def save_ply(
    path: str | os.PathLike,
    shape: ShapeLike | MapAnalysis,
    values: ArrayLike | None = None,
    *,
    cmap: str = DEFAULT_CMAP,
    color_range: tuple[float, float] | None = None,
    index: int = 0,
    role: str = "source",
) -> None:
    """Write a mesh with per-vertex colours and the raw values, in its own vertex order.

    Parameters
    ----------
    path : str or path-like
        A ``.ply`` file (binary little-endian).
    shape : Shape-like or MapAnalysis
        The mesh, with ``values``; or an analysis, whose indicator ``index`` is
        written on the ``role`` shape exactly as every view shows it
        (:func:`mapwidget.viz.paints.indicator_paint`: ``w∘T`` or ``Φ_M U`` on
        the source, ``w`` on the target), coloured under the range shared by
        both shapes, so that the two files of one indicator read on one scale.
    values : (n_vertices,) array_like, optional
        The function to show, e.g. a diagnosis score. It is stored as the vertex
        property ``quality`` (the name MeshLab reads as vertex quality; trimesh
        keeps it in ``mesh.metadata["_ply_raw"]``), and as colours under ``cmap``.
    cmap : str
        A matplotlib colour map.
    color_range : (float, float), optional
        Values mapped to the two ends of ``cmap``; default the range of
        ``values`` (symmetric about 0 when they change sign), or for an
        analysis the range shared by both shapes.
    index : int
        With an analysis: the indicator (0 = strongest stretch, -1 = strongest shrink).
    role : {"source", "target"}
        With an analysis: which shape to write.
    """
    if isinstance(shape, MapAnalysis):
        if values is not None:
            raise ValueError("save_ply(path, analysis) writes the analysis' own indicator: give index=, not values")
        if role not in ("source", "target"):
            raise ValueError(f"role must be 'source' or 'target', got {role!r}")
        needs_shapes(shape, "save_ply")
        paint = indicator_paint(shape, index, cmap=cmap, color_range=color_range)
        values = paint.source if role == "source" else paint.target
        color_range = paint.range
        shape = shape.source if role == "source" else shape.target
    elif values is None:
        raise ValueError("save_ply(path, shape, values): give the per-vertex values to write (or an analysis)")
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
        raise ImportError("to_polyscope needs polyscope: pip install 'mapwidget-shapes[polyscope]'") from None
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
    analysis = result.analysis if isinstance(result, MapDiagnosis) else result
    if not isinstance(analysis, MapAnalysis):
        raise TypeError(f"to_polyscope takes a MapAnalysis or a MapDiagnosis, got {type(result).__name__}")
    source, target = needs_shapes(analysis, "to_polyscope")
    if init:
        ps.init()
    meshes = {
        role: ps.register_surface_mesh(f"{role}: {shape.name or role}", shape.vertices, shape.faces)
        for role, shape in (("source", source), ("target", target))
    }
    r = analysis.checked_rank(r)
    for end, positions in (("stretch", range(r)), ("shrink", range(analysis.k - 1, analysis.k - 1 - r, -1))):
        for n, j in enumerate(positions, start=1):
            paint = indicator_paint(analysis, j)
            label = f"{end} {n} (s = {analysis.singular_values[j]:.3f})"
            meshes["source"].add_scalar_quantity(
                f"{label}: {paint.source_label}", paint.source, vminmax=paint.range, cmap="coolwarm"
            )
            meshes["target"].add_scalar_quantity(
                f"{label}: {paint.target_label}", paint.target, vminmax=paint.range, cmap="coolwarm"
            )
    if diagnosis is not None:
        d = diagnosis
        score = score_paint(d)
        meshes["source"].add_scalar_quantity("diagnosis score", score.source, vminmax=score.range, cmap="reds")
        meshes["target"].add_scalar_quantity(
            "diagnosis score (mean of the vertices mapped here)", score.target, vminmax=score.range, cmap="reds"
        )
        for name, values in d.components.items():
            meshes["source"].add_scalar_quantity(f"component: {name}", values)
        regions = regions_paint(d)
        meshes["source"].add_color_quantity("regions", regions.source_rgb)
        meshes["target"].add_color_quantity("regions (images)", regions.target_rgb)
    return meshes
