"""How an inspector shows itself in a notebook: the live widget, an inline page, or a picture.

In the style of ``plotly.io.renderers`` and altair's ``alt.renderers``:

>>> import mapwidget as mw
>>> mw.renderers.default = "html"   # doctest: +SKIP

============= ====================================================================
renderer      what a displayed inspector puts in its output
============= ====================================================================
``widget``    the ipywidget with its 3D panes in pythreejs (JupyterLab, Notebook 7),
              and a PNG of its view beside it for hosts without a kernel (GitHub,
              nbviewer)
``anywidget`` the same ipywidget with its 3D panes in the live view
              (:class:`mapwidget.viz.live.LiveView`, an anywidget: the offline
              page's viewer, live), and the PNG. For hosts that fetch front ends by
              name and cannot load pythreejs' (VS Code, Colab, JupyterLite), and
              marimo, where the inspector shows the live view with controls inside it
``html``      one self-contained page in an ``<iframe srcdoc>`` (``text/html``): the
              shapes in WebGL, a menu over the inspector's views, linked orbit
              cameras, nothing fetched, no kernel needed; and the PNG beside it. For
              hosts with no widget manager (nbconvert, a static site)
``png``       the picture only (``image/png``)
============= ====================================================================

Which one: what was set (``mw.renderers.default = ...``) wins; else the
environment variable ``MAPWIDGET_RENDERER``; else it is detected:
``"anywidget"`` in VS Code (the kernel's environment has ``VSCODE_PID``, which VS
Code sets for the kernels it starts), in Colab (``google.colab`` is imported) and
in marimo (a marimo notebook is running), ``"widget"`` everywhere else. The
renderer when an inspector is made decides how it draws its 3D panes; the one
when it is displayed, what its output holds. A name that is not a renderer is
refused in one line that lists the allowed names.
"""

from __future__ import annotations

import os
import sys

import numpy as np

__all__ = ["RENDERERS", "Renderers", "renderers", "detected", "in_marimo"]

#: The renderers and what each shows.
RENDERERS = {
    "widget": "the live widget, its 3D panes in pythreejs, with a PNG of its view beside it",
    "anywidget": "the live widget, its 3D panes in the live view (an anywidget), with the PNG",
    "html": "one self-contained page in an iframe (WebGL, a menu over the views), with the PNG beside it",
    "png": "the picture only",
}
ENVIRONMENT = "MAPWIDGET_RENDERER"


def _checked(name: object, where: str) -> str:
    if name not in RENDERERS:
        raise ValueError(f"{where} must be one of {', '.join(map(repr, RENDERERS))}; got {name!r}")
    return str(name)


def in_marimo() -> bool:
    """True inside a running marimo notebook (``marimo.running_in_notebook()``)."""
    marimo = sys.modules.get("marimo")
    if marimo is None:
        return False
    try:
        return bool(marimo.running_in_notebook())
    except Exception:  # an old or partial marimo: not a notebook of its
        return False


def detected() -> str:
    """The renderer of this host: ``"anywidget"`` in VS Code, Colab and marimo, ``"widget"`` elsewhere."""
    if "VSCODE_PID" in os.environ or "google.colab" in sys.modules or in_marimo():
        return "anywidget"
    return "widget"


class Renderers:
    """The renderer inspectors display with: :attr:`default` (see :mod:`mapwidget.viz.rendering`)."""

    def __init__(self) -> None:
        self._chosen: str | None = None
        self._offline_page = False

    @property
    def offline_page(self) -> bool:
        """Whether a live inspector's output also holds its offline page, as one figure.

        ``False`` by default. When ``True``, the output of a displayed inspector (renderers
        ``"widget"`` and ``"anywidget"``) carries, beside the widget and its PNG, the
        inspector's page without the viewer (``text/html``, :func:`mapwidget.viz.html.figure`):
        its menu of pictures and both meshes. A docs build that loads the viewer once per
        page (mapwidget's own ``docs/conf.py``) shows it turnable and switchable; elsewhere
        its PNG shows. The meshes are then saved in the notebook, so turn it on only for
        shapes you may publish.
        """
        return self._offline_page

    @offline_page.setter
    def offline_page(self, on: bool) -> None:
        if not isinstance(on, (bool, np.bool_)):
            raise ValueError(f"mapwidget.renderers.offline_page must be True or False; got {on!r}")
        self._offline_page = bool(on)

    @property
    def default(self) -> str:
        """The renderer in use: the one set here, else ``$MAPWIDGET_RENDERER``, else :func:`detected`."""
        if self._chosen is not None:
            return self._chosen
        value = os.environ.get(ENVIRONMENT, "").strip()
        if value:
            return _checked(value, f"the environment variable {ENVIRONMENT}")
        return detected()

    @default.setter
    def default(self, name: str | None) -> None:
        # None goes back to the environment and the detection
        self._chosen = None if name is None else _checked(name, "mapwidget.renderers.default")

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(RENDERERS)

    def __repr__(self) -> str:
        why = "set" if self._chosen else (f"${ENVIRONMENT}" if os.environ.get(ENVIRONMENT, "").strip() else "detected")
        try:
            default = self.default
        except ValueError as exc:
            return f"Renderers: {exc}"
        rows = [f"  {'*' if n == default else ' '} {n:9s} {text}" for n, text in RENDERERS.items()]
        return f"Renderers (default {default!r}, {why}):\n" + "\n".join(rows)


#: The renderers of this session: ``mapwidget.renderers.default = "html"``.
renderers = Renderers()
