"""Widget and figure layer: pythreejs scenes, matplotlib plots, the inspectors.

Depends on the engine; the engine never imports from here.
"""

from .export import save_ply, to_polyscope
from .html import save_html
from .static import plot_analysis, plot_diagnosis, plot_error_curves, plot_shapes

__all__ = [
    "plot_analysis",
    "plot_shapes",
    "plot_error_curves",
    "plot_diagnosis",
    "save_ply",
    "save_html",
    "to_polyscope",
    "CompareInspector",
    "MapInspector",
    "CollectionInspector",
]


def __getattr__(name):
    if name in ("MapInspector", "CollectionInspector", "CompareInspector"):
        from . import inspector

        return getattr(inspector, name)
    raise AttributeError(f"module 'mapwidget.viz' has no attribute {name!r}")
