"""mapwidget: evaluate and visualise maps between 3D shapes.

Implements Ovsjanikov, Ben-Chen, Chazal & Guibas 2013, "Analysis and
Visualization of Maps Between Shapes". A map ``T: M → N`` is an integer array
``t`` with one target vertex index per source vertex; its functional map
``C = Φ_Mᵀ F_M Φ_N[t, :]`` pulls functions back from N to M. The singular
vectors of C are the distortion indicators.

The engine (this package, minus :mod:`mapwidget.viz`) needs only numpy, scipy
and trimesh. The widget layer is imported lazily: ``mapwidget.MapInspector``.
"""

import warnings as _warnings

from . import metrics as _metrics
from .analysis import CollectionAnalysis, Indicators, MapAnalysis, analyze_fmap
from .config import config_context, get_config
from .correspondence import Correspondence, analyze_collection, analyze_map, diagnose_map, reconstruction_error
from .diagnosis import MapDiagnosis, Region
from .evaluation import compare_maps, evaluate
from .exceptions import MapWarning, MeshWarning
from .fmap import functional_map, pullback
from .formats import as_shape, load_map, load_shape, load_vts, map_from_vts, save_map
from .io import load_analysis, save_analysis, save_npz
from .metrics import ErrorCurve, detection_auc, geodesic_error, smoothed_area_distortion, support_area
from .shape import Shape, check_map
from .spec import SpectralSpec
from .spectrum import LaplaceBasis, hks, laplace_basis, vertex_measure

__version__ = "0.2.0.dev0"

_VIZ = {
    "MapInspector",
    "CollectionInspector",
    "CompareInspector",
    "plot_analysis",
    "plot_shapes",
    "plot_error_curves",
    "plot_diagnosis",
    "plot_texture",
    "save_ply",
    "save_html",
    "to_polyscope",
    "renderers",
}


#: Names that moved to the object they belong to (one way to do each thing); the old
#: names work for one release, with a DeprecationWarning that says where they went.
_MOVED = {
    "error_curve": "Correspondence(...).error_curve(t_true) (or mapwidget.metrics.error_curve for arrays)",
    "coverage": "Correspondence(...).coverage() (or mapwidget.metrics.coverage for arrays)",
    "area_distortion": "analysis.area_distortion() (or mapwidget.metrics.area_distortion for arrays)",
    "orthogonality_error": "analysis.orthogonality_error() (or mapwidget.metrics.orthogonality_error for arrays)",
}


def __getattr__(name):
    if name in _MOVED:
        _warnings.warn(
            f"mapwidget.{name} is deprecated and goes in the next release: use {_MOVED[name]}",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(_metrics, name)
    # The widget layer needs ipywidgets, pythreejs and matplotlib; importing it
    # only on first use keeps the engine importable without them.
    if name in _VIZ:
        try:
            from . import viz
        except ModuleNotFoundError as exc:
            raise ImportError(
                f"mapwidget.{name} needs {exc.name}, a dependency of mapwidget's widget layer that is missing "
                f"here: pip install {exc.name} (or reinstall mapwidget-shapes); the engine works without it"
            ) from None
        return getattr(viz, name)
    raise AttributeError(f"module 'mapwidget' has no attribute {name!r}")


__all__ = [
    "Correspondence",
    "SpectralSpec",
    "config_context",
    "get_config",
    "Shape",
    "as_shape",
    "check_map",
    "MeshWarning",
    "MapWarning",
    "load_shape",
    "load_map",
    "save_map",
    "load_vts",
    "map_from_vts",
    "save_analysis",
    "load_analysis",
    "save_npz",
    "laplace_basis",
    "LaplaceBasis",
    "vertex_measure",
    "hks",
    "functional_map",
    "pullback",
    "analyze_map",
    "analyze_fmap",
    "MapAnalysis",
    "Indicators",
    "analyze_collection",
    "CollectionAnalysis",
    "smoothed_area_distortion",
    "geodesic_error",
    "reconstruction_error",
    "detection_auc",
    "support_area",
    "ErrorCurve",
    "diagnose_map",
    "MapDiagnosis",
    "Region",
    "MapInspector",
    "CollectionInspector",
    "plot_analysis",
    "plot_shapes",
    "plot_error_curves",
    "plot_diagnosis",
    "plot_texture",
    "compare_maps",
    "evaluate",
    "save_ply",
    "save_html",
    "to_polyscope",
    "CompareInspector",
    "renderers",
]
