"""Reading and writing: meshes, maps and ground truth, analyses and diagnoses.

The one place to read and write anything mapwidget uses or makes:

=================================================  ===================================================
function                                           what
=================================================  ===================================================
:func:`load_shape`                                 a mesh, vertex order kept (OFF, OBJ, PLY, STL, ...)
:func:`as_shape`                                   a Shape from a mesh object, ``(vertices, faces)``
                                                   or a path
:func:`load_map`, :func:`save_map`                 a point map, one index per line (or ``.npy``),
                                                   0- or 1-based
:func:`load_vts`, :func:`map_from_vts`             ``.vts`` ground truth (TOSCA, SHREC)
:func:`save_analysis`, :func:`load_analysis`       a :class:`~mapwidget.MapAnalysis`, exactly, with its
                                                   bases and spec
:func:`save_npz`                                   every per-vertex array of an analysis or a
                                                   diagnosis, for other tools
=================================================  ===================================================

Meshes and maps are parsed in :mod:`mapwidget.formats` (which the engine
below this module uses); this module sits on top of the engine, so that a
loaded analysis comes back with its correspondence.
"""

from __future__ import annotations

import json
import os

import numpy as np

from .analysis import MapAnalysis, explicit_k_source
from .correspondence import Correspondence
from .diagnosis import MapDiagnosis
from .formats import (  # noqa: F401  (the readers' old home: code that imports them from here still works)
    TEAR_EDGES,
    ShapeLike,
    as_pair,
    as_shape,
    landmark_distortion,
    load_map,
    load_shape,
    load_vts,
    map_from_vts,
    save_map,
    tear_rate,
)
from .shape import Shape
from .spec import SpectralSpec
from .spectrum import BasisStore, LaplaceBasis

# the readers and writers of files live in mapwidget.formats (still importable from here)
__all__ = ["save_analysis", "load_analysis", "save_npz"]

#: The format written by :func:`save_analysis` (files written by ``MapAnalysis.save`` before 0.2 read alike).
ANALYSIS_FORMAT = "mapwidget.MapAnalysis/1"


def _checked_folder(path) -> None:
    folder = os.path.dirname(os.path.abspath(os.fspath(path)))
    if not os.path.isdir(folder):
        raise ValueError(f"cannot write {path}: the folder {folder} does not exist")


def save_analysis(path: str | os.PathLike, analysis: MapAnalysis) -> None:
    """Write an analysis to a ``.npz`` file: shapes, map, spec, both bases and the SVD;
    :func:`load_analysis` restores it exactly.

    Parameters
    ----------
    path : str or path-like
        Its folder must exist.
    analysis : MapAnalysis
        Of a point map between two shapes (a matrix-only analysis has no shapes to save).
    """
    if not isinstance(analysis, MapAnalysis):
        raise TypeError(f"save_analysis writes a MapAnalysis, got {type(analysis).__name__}")
    source, target, t = analysis.pair("save_analysis")
    _checked_folder(path)
    meta = {
        "format": ANALYSIS_FORMAT,
        "k": analysis.k,
        "measure": list(analysis.measure),
        "spec": None if analysis.spec is None else analysis.spec.to_dict(),
        "default_source": explicit_k_source(analysis) is None,
        "operator": analysis.operator,
        "source_name": source.name,
        "target_name": target.name,
        "source_solver": analysis.source_basis.solver,
        "target_solver": analysis.target_basis.solver,
    }
    arrays: dict[str, np.ndarray] = {} if analysis.spec is None else analysis.spec.arrays()
    np.savez(
        path,
        meta=np.array(json.dumps(meta)),
        source_vertices=source.vertices,
        source_faces=source.faces,
        target_vertices=target.vertices,
        target_faces=target.faces,
        map=t,
        source_eigenvalues=analysis.source_basis.eigenvalues,
        source_eigenvectors=analysis.source_basis.eigenvectors,
        source_mass=analysis.source_basis.mass,
        target_eigenvalues=analysis.target_basis.eigenvalues,
        target_eigenvectors=analysis.target_basis.eigenvectors,
        target_mass=analysis.target_basis.mass,
        C_full=analysis.C_full,
        U=analysis.U,
        singular_values=analysis.singular_values,
        V=analysis.V,
        **{f"spec_{name}": values for name, values in arrays.items()},  # type: ignore[arg-type]
    )


def load_analysis(path: str | os.PathLike) -> MapAnalysis:
    """Read an analysis written by :func:`save_analysis`, with its correspondence.

    The saved bases fill the correspondence's store, so that another scale or
    another analysis of the pair under the same spec solves only what they lack.
    """
    with np.load(path, allow_pickle=False) as d:
        if "meta" not in d.files:
            raise ValueError(f"{path} is not a saved MapAnalysis (no 'meta' entry)")
        meta = json.loads(str(d["meta"]))
        if meta.get("format") != ANALYSIS_FORMAT:
            raise ValueError(f"{path} has format {meta.get('format')!r}, expected {ANALYSIS_FORMAT!r}")
        a = {name: d[name] for name in d.files}
    source = Shape(a["source_vertices"], a["source_faces"], name=meta["source_name"])
    target = Shape(a["target_vertices"], a["target_faces"], name=meta["target_name"])
    sb = LaplaceBasis(a["source_eigenvalues"], a["source_eigenvectors"], a["source_mass"], meta["source_solver"])
    tb = LaplaceBasis(a["target_eigenvalues"], a["target_eigenvectors"], a["target_mass"], meta["target_solver"])
    arrays = {name[len("spec_") :]: a[name] for name in a if name.startswith("spec_")}
    spec = None if meta.get("spec") is None else SpectralSpec.from_dict(meta["spec"], arrays)
    store = BasisStore()
    pair = Correspondence(source, target, a["map"], spec=spec, store=store)
    # the saved bases serve the correspondence as if just solved
    store.add(source, pair.spec, sb, "source")
    store.add(target, pair.spec, tb, "target")
    return MapAnalysis(
        sb,
        tb,
        a["C_full"],
        int(meta["k"]),
        meta.get("operator", "area"),
        a["U"],
        a["singular_values"],
        a["V"],
        source=source,
        target=target,
        map=pair.map,
        spec=spec,
        correspondence=pair,
    )


def save_npz(path: str | os.PathLike, result: MapAnalysis | MapDiagnosis, r: int | None = None) -> None:
    """Write every per-vertex array of an analysis or a diagnosis to one ``.npz``.

    Parameters
    ----------
    path : str or path-like
    result : MapAnalysis or MapDiagnosis
        For a diagnosis: ``score``, ``map``, ``region_labels``, each
        ``component_*``, ``region_<i>_vertices`` and ``region_<i>_image``, its
        analysis' arrays, and ``metadata`` (JSON of the summary and regions).
    r : int, optional
        Indicators written from each end (``target_functions``,
        ``source_functions`` and their singular values); default all k.

    The arrays are in the vertex order of the shapes.
    """
    _checked_folder(path)
    out: dict[str, np.ndarray] = {}
    if isinstance(result, MapDiagnosis):
        out.update(result.arrays())
        for i, region in enumerate(result.regions):
            out[f"region_{i}_vertices"] = region.vertices
            out[f"region_{i}_image"] = region.image
        out["metadata"] = np.array(result.metadata())
        analysis = result.analysis
    elif isinstance(result, MapAnalysis):
        analysis = result
    else:
        raise TypeError(f"save_npz writes a MapAnalysis or a MapDiagnosis, got {type(result).__name__}")
    kk = analysis.k if r is None else analysis.checked_rank(r)
    idx = np.unique(np.r_[np.arange(kk), np.arange(analysis.k - kk, analysis.k)])
    shown = analysis.indicators(idx)
    out["indicator_positions"] = shown.indices
    out["singular_values"] = analysis.singular_values
    out["target_functions"] = shown.target_functions
    out["source_functions"] = shown.source_functions
    if analysis.map is not None:
        out["map"] = analysis.map
    np.savez(path, **out)  # type: ignore[arg-type]  # (numpy's stub reads any key as allow_pickle)
