"""Widget and figure layer: pythreejs scenes, matplotlib plots, the inspectors.

Depends on the engine; the engine never imports from here.
"""

import importlib

from .deps import require
from .export import save_ply, to_polyscope
from .html import save_html
from .rendering import renderers
from .static import plot_analysis, plot_diagnosis, plot_error_curves, plot_shapes, plot_texture

__all__ = [
    "plot_analysis",
    "plot_shapes",
    "plot_error_curves",
    "plot_diagnosis",
    "plot_texture",
    "save_ply",
    "save_html",
    "renderers",
    "to_polyscope",
    "CompareInspector",
    "MapInspector",
    "CollectionInspector",
]


#: Where each widget lives (imported on first use: the engine needs none of them).
_WIDGETS = {"MapInspector": "inspector", "CollectionInspector": "collection", "CompareInspector": "compare"}


def __getattr__(name):
    if name in _WIDGETS:
        # a missing widget dependency: one line naming the fix, before the import fails deep inside
        require("ipywidgets", name)
        require("pythreejs", name)
        return getattr(importlib.import_module(f".{_WIDGETS[name]}", __name__), name)
    raise AttributeError(f"module 'mapwidget.viz' has no attribute {name!r}")
