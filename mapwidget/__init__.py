"""mapwidget: evaluate and visualise maps between 3D shapes.

Implements Ovsjanikov, Ben-Chen, Chazal & Guibas 2013, "Analysis and
Visualization of Maps Between Shapes". A map ``T: M → N`` is an integer array
``t`` with one target vertex index per source vertex; its functional map
``C = Φ_Mᵀ F_M Φ_N[t, :]`` pulls functions back from N to M. The singular
vectors of C are the distortion indicators.

The engine (this package, minus :mod:`mapwidget.viz`) needs only numpy, scipy
and trimesh. The widget layer is imported lazily: ``mapwidget.MapInspector``.
"""

from .analysis import CollectionAnalysis, Indicators, MapAnalysis, analyze_fmap
from .config import config_context, get_config
from .correspondence import Correspondence, analyze_collection, analyze_map, diagnose_map, reconstruction_error
from .diagnosis import MapDiagnosis, Region
from .evaluation import compare_maps, evaluate, save_npz
from .exceptions import MapWarning, MeshWarning
from .fmap import functional_map, pullback
from .io import as_shape, load_map, load_shape, load_vts, map_from_vts, save_map
from .metrics import (
    ErrorCurve,
    area_distortion,
    coverage,
    detection_auc,
    error_curve,
    geodesic_error,
    orthogonality_error,
    smoothed_area_distortion,
    support_area,
)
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


def __getattr__(name):
    # The widget layer needs ipywidgets, pythreejs and matplotlib; importing it
    # only on first use keeps the engine importable without them.
    if name in _VIZ:
        try:
            from . import viz
        except ModuleNotFoundError as exc:
            raise ImportError(
                f"mapwidget.{name} needs {exc.name}, a dependency of mapwidget's widget layer that is missing "
                f"here: pip install {exc.name} (or reinstall mapwidget); the engine works without it"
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
    "area_distortion",
    "smoothed_area_distortion",
    "orthogonality_error",
    "coverage",
    "geodesic_error",
    "reconstruction_error",
    "detection_auc",
    "support_area",
    "error_curve",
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
    "save_npz",
    "save_ply",
    "save_html",
    "to_polyscope",
    "CompareInspector",
    "renderers",
]
