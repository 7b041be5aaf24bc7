"""Widget and figure layer: pythreejs scenes, matplotlib plots, the inspectors.

Depends on the engine; the engine never imports from here.
"""

from .static import plot_analysis, plot_diagnosis, plot_error_curves, plot_shapes

__all__ = ["plot_analysis", "plot_shapes", "plot_error_curves", "plot_diagnosis", "MapInspector", "CollectionInspector"]


def __getattr__(name):
    if name in ("MapInspector", "CollectionInspector"):
        from . import inspector

        return getattr(inspector, name)
    raise AttributeError(f"module 'mapwidget.viz' has no attribute {name!r}")
