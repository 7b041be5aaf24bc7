"""What the inspectors' views share: controls bound to traits, the redraw, the picture.

Each inspector is a model of :mod:`mapwidget.viz.model` (its state, as traits,
and what derives from it) shown by views: the controls, bound both ways to
the traits (:meth:`Inspector._bind`), the 3D scenes, readouts, plots and the
picture in the display bundle. Every change reaches the views once, with the
set of traits it changed (:meth:`mapwidget.viz.model.Model.add_view`), and they
redraw only what those affect. A value a trait cannot take raises a one-line
``TraitError`` naming the allowed values, and nothing changes; the same value
chosen in a control shows that line in the widget and puts the control back.
"""

from __future__ import annotations

import html
import io
import re
import traceback
from collections.abc import Callable
from contextlib import contextmanager
from typing import TYPE_CHECKING

import ipywidgets as w
import numpy as np

from ..axes import UP_CHOICES
from .colors import hex_colour
from .deps import require
from .html import document, iframe, write_page
from .html import figure as page_figure
from .live import LiveView
from .mpl import figure
from .paints import PATTERN_RANGE
from .picture import Bar, Pane, Picture
from .plot import colorbar_png
from .rendering import renderers
from .theme import THEME

__all__ = [
    "Inspector",
    "ColorBar",
    "CMAPS",
    "plot_layout",
    "pattern_slider",
    "up_menu",
    "typeset",
    "notes_html",
    "readout_html",
    "heading_html",
]

#: Colour maps offered by the "colours" menus (any matplotlib name can be set).
CMAPS = ("RdBu_r", "coolwarm", "viridis", "magma", "PiYG")


def plot_layout():
    """Layout of a 360 x 260 plot image beside the controls.

    A flex row stretches its items to the row's height by default, which
    stretched the plot vertically next to the taller control column.
    """
    return w.Layout(width="360px", height="260px", align_self="flex-start", object_fit="contain")


def pattern_slider(value):
    """The "check size" slider of a texture view (:data:`mapwidget.viz.paints.PATTERN_RANGE`).

    On a log scale: the checks read from fine (a few per limb) to coarse (a few per shape).
    """
    return w.FloatLogSlider(
        value=value,
        base=10,
        min=np.log10(PATTERN_RANGE[0]),
        max=np.log10(PATTERN_RANGE[1]),
        step=0.05,
        description="check size",
        readout_format=".2f",
        continuous_update=False,
    )


def up_menu(value):
    """The "up" menu: ``auto`` and the six file axes (and ``custom`` while a direction is set in code)."""
    options = list(UP_CHOICES) + ([] if isinstance(value, str) else ["custom"])
    return w.Dropdown(options=options, value=value if isinstance(value, str) else "custom", description="up")


def typeset(text: str) -> str:
    """A picture's plain text as HTML: escaped, and ``w12``, ``s3``, ``U2`` and ``C_i`` with subscripts."""
    text = re.sub(r"\b([wsU])(\d+)(?![\d.])", r"\1<sub>\2</sub>", html.escape(text))
    return re.sub(r"\b([A-Z])_([a-z0-9]+)\b", r"\1<sub>\2</sub>", text)


def notes_html(notes) -> str:
    """What a picture says about its frames (:attr:`mapwidget.viz.picture.Picture.notes`), one line each."""
    lines = "".join(f"<div>{html.escape(n)}</div>" for n in notes)
    return f"<div style='color:{THEME.note};font-size:12px'>{lines}</div>" if lines else ""


def readout_html(legend, readout, hint: str = "") -> str:
    """A picture's readout and legend (each line after a square in its colour), one line each."""
    rows = [typeset(line) for line in readout]
    rows += [f"<span style='color:{hex_colour(rgb)}'>&#9632;</span> {typeset(text)}" for text, rgb in legend]
    if hint:
        rows.append(f"<i>{html.escape(hint)}</i>")
    return "<br>".join(rows)


def heading_html(pane: Pane) -> str:
    """A pane's heading over its canvas: its role, the shape's name and what it shows."""
    name = f": {html.escape(pane.shape.name)}" if pane.shape.name else ""
    label = f" — {typeset(pane.label)}" if pane.label else ""
    return f"<b>{html.escape(pane.role)}</b>{name}{label}"


class ColorBar(w.HBox):
    """A colour bar: gradient image, its low and high ends, and a title."""

    def __init__(self, width=400):
        self.image = w.Image(format="png", layout=w.Layout(width=f"{width}px", height="18px"))
        self.low = w.HTML(layout=w.Layout(width="90px"))
        self.high = w.HTML(layout=w.Layout(width="90px"))
        self.label = w.HTML()
        self._cmap = None
        super().__init__([self.low, self.image, self.high, self.label], layout=w.Layout(align_items="center"))

    def show(self, cmap, lo, hi, label):
        """Show ``cmap`` from ``lo`` to ``hi``; ``label`` is HTML (escape names before)."""
        if cmap != self._cmap:  # the gradient image is sent only when the colour map changes
            self.image.value = colorbar_png(cmap)
            self._cmap = cmap
        self.image.layout.visibility = "visible"
        self.low.value = f"<div style='text-align:right;padding-right:6px'>{lo:.3g}</div>"
        self.high.value = f"<div style='padding-left:6px'>{hi:.3g}</div>"
        self.label.value = label

    def hide(self, label):
        self.image.layout.visibility = "hidden"
        self.low.value = self.high.value = ""
        self.label.value = label

    def show_bar(self, bar: Bar):
        """Show a picture's :class:`~mapwidget.viz.picture.Bar`: its scale, or its label alone."""
        label = typeset(bar.label)
        if bar.scaled:
            assert bar.range is not None
            self.show(bar.cmap, *bar.range, label)
        else:
            self.hide(label)


class Inspector:
    """What the inspectors' views share: controls bound to the model's traits, the status line, the picture.

    Mixed into a model of :mod:`mapwidget.viz.model` and an ``ipywidgets.VBox``:
    the model holds the state, and :meth:`_start` registers :meth:`_render`
    as its view, which syncs the controls of the changed traits and calls the
    subclass's ``_draw(names)``. An error while drawing is shown in the status
    line, and the widget stays usable.
    """

    #: Resolution of the picture in the display bundle (dots per inch of the static figure).
    snapshot_dpi = 72

    status: w.HTML

    if TYPE_CHECKING:  # what the model this is mixed with provides (mapwidget.viz.model.Model and a subclass's views)
        STATE: tuple[str, ...]

        def add_view(self, callback) -> None: ...

        def _draw(self, names) -> None: ...

    def _start(self):
        """Draw everything once and follow the model; call after the views are built."""
        self._syncing_control = False
        if not hasattr(self, "_controls"):
            self._controls = {}
        self.add_view(self._render)
        self._render(set(self.STATE))

    def _render(self, names):
        for name in names:
            self._sync_control(name)
        try:
            self._draw(names)
            self.status.value = ""
        except Exception as exc:  # shown to the user, widget stays usable
            self._show_error(exc)

    def _show_error(self, exc):
        detail = html.escape("".join(traceback.format_exception_only(type(exc), exc)).strip())
        self.status.value = f"<div style='color:{THEME.note}'><b>error:</b> {detail}</div>"

    # -- controls as views of traits ----------------------------------------------------
    @contextmanager
    def _quiet_controls(self):
        """Write controls without their writes coming back as user input."""
        self._syncing_control = True
        try:
            yield
        finally:
            self._syncing_control = False

    def _offer(self, menu, value):
        """Add ``value`` to a menu's options (a colour map set from Python)."""
        if value not in menu.options:
            with self._quiet_controls():
                menu.options = [*menu.options, value]

    def _bind(self, name, control, to_control=None, from_control=None):
        """Bind ``control.value`` to trait ``name`` both ways.

        A value the trait refuses is shown in the status line and the control
        goes back to the trait's value.
        """
        to_control = to_control or (lambda v: v)
        from_control = from_control or (lambda v: v)
        if not hasattr(self, "_controls"):
            self._controls = {}
            self._syncing_control = False
        self._controls[name] = (control, to_control)

        def from_ui(change):
            if self._syncing_control:
                return
            try:
                setattr(self, name, from_control(change["new"]))
            except Exception as exc:
                self._show_error(exc)
                self._sync_control(name)

        control.observe(from_ui, names="value")

    def _bind_up(self, menu):
        """Bind an :func:`up_menu` to the ``up`` trait: a direction set in code shows as ``custom``."""

        def to_control(value):
            if isinstance(value, str):
                return value
            self._custom_up = value
            self._offer(menu, "custom")
            return "custom"

        def from_control(choice):
            return getattr(self, "_custom_up", "auto") if choice == "custom" else choice

        self._bind("up", menu, to_control, from_control)

    def _sync_control(self, name):
        if name not in self._controls:
            return
        control, to_control = self._controls[name]
        value = to_control(getattr(self, name))
        if name == "cmap":
            self._offer(control, value)
        if control.value != value:
            with self._quiet_controls():
                control.value = value

    # -- the picture ----------------------------------------------------------------------
    def _repr_mimebundle_(self, **kwargs):
        # What the renderer (mapwidget.viz.rendering) asks for. "widget" and "anywidget":
        # the widget view for a live kernel, and beside it a PNG of the current state,
        # which is what a notebook shows without a kernel (GitHub, nbviewer, a reload
        # before re-running). "html": the inspector's page inline, no widget view (a
        # host without a widget manager would show an error box for it). Made here, at
        # display time only.
        renderer = renderers.default
        live = renderer in ("widget", "anywidget")
        # the ipywidgets view: super() is the widget class this is mixed into
        bundle = dict(super()._repr_mimebundle_(**kwargs) or {}) if live else {}  # type: ignore[misc]
        bundle["text/plain"] = repr(self)
        bundle["image/png"] = self.snapshot_png()
        if renderer == "html":
            bundle["text/html"] = iframe(self.page(), height=self.page_height)
        elif live and renderers.offline_page:
            # the page's data beside the widget, for a docs build that adds the viewer once
            # per page (the meshes are then saved in the notebook: an opt-in)
            bundle["text/html"] = self.figure_html(png=bundle["image/png"])
        return bundle

    #: Height of the inline page of the "html" renderer, in pixels.
    page_height = 720

    def _display_(self):
        """What marimo shows for an inspector that ends a cell: its live view, with the
        controls inside it (marimo renders anywidgets, not ipywidgets' controls); its PNG
        where the inspector draws through pythreejs."""
        import marimo as mo

        if self.live_view is None:
            return mo.image(self.snapshot_png())
        self._strip = True
        self.live_view.strip = self.controls()
        return mo.ui.anywidget(self.live_view)

    # -- the live view (the "anywidget" renderer) ----------------------------------------
    live_view: LiveView | None = None
    _strip = False

    def _make_live_view(self, panes: int, canvas: tuple[int, int]) -> LiveView | None:
        """The live view of the 3D panes when the renderer is ``"anywidget"`` (else None: pythreejs)."""
        if renderers.default != "anywidget":
            return None
        view = LiveView(panes, canvas)
        view.observe(self._on_live_request, names="request")
        view.observe(self._on_live_pick, names="picked")
        return view

    def _on_live_pick(self, change):
        if change["new"] is not None and "selected_vertex" in self.STATE:
            self._from_view("selected_vertex", int(change["new"]))

    def _on_live_request(self, change):
        request = change["new"] or {}
        if request.get("name") in self.STATE:
            self._from_view(request["name"], request.get("value"))

    def _from_view(self, name, value):
        """A value chosen in the live view: set like a control's (an error shows in the status line)."""
        try:
            setattr(self, name, value)
        except Exception as exc:
            self._show_error(exc)

    def _draw_live(self, picture: Picture) -> None:
        view = self.live_view
        assert view is not None
        with view.hold_sync():
            view.show(picture)
            if self._strip:
                view.strip = self.controls()

    def controls(self) -> list[dict]:
        """The controls the live view draws inside itself (marimo): name, label, and options or a range."""
        raise NotImplementedError

    if TYPE_CHECKING:  # what each inspector's model provides: picture(view=None, ...) and menu(n_functions=...)
        picture: Callable[..., Picture]
        menu: Callable[..., list[dict]]

        def page_title(self) -> str: ...

    def _page_pictures(self, n_functions: int | None = None) -> tuple[list[Picture], int]:
        """The pictures of the menu (:meth:`menu`, ``n_functions`` from each end where given) and
        the position of the one shown now (appended when the menu does not hold it)."""
        menu = self.menu() if n_functions is None else self.menu(n_functions)
        pictures = [self.picture(**entry) for entry in menu]
        current = self.picture()
        keys = [(p.view, p.title) for p in pictures]
        if (current.view, current.title) in keys:
            return pictures, keys.index((current.view, current.title))
        return [*pictures, current], len(pictures)

    def page(self, n_functions: int | None = None) -> str:
        """The inspector as one self-contained, offline HTML page: the pictures of its menu
        (:meth:`menu`, with ``n_functions`` from each end where given), starting at the one shown now."""
        pictures, start = self._page_pictures(n_functions)
        return document(self.page_title(), pictures, start=start)

    def figure_html(self, n_functions: int | None = None, *, png: bytes | None = None) -> str:
        """The inspector's page as one figure of a longer page, without the viewer, with its PNG
        (``png``, default :meth:`snapshot_png`; :func:`mapwidget.viz.html.figure`): what
        ``mw.renderers.offline_page`` adds to an output."""
        pictures, start = self._page_pictures(n_functions)
        png = self.snapshot_png() if png is None else png
        return page_figure(self.page_title(), pictures, start=start, png=png)

    def save_html(self, path, n_functions: int | None = None):
        """Write :meth:`page` to one self-contained, offline HTML file (its folder must exist)."""
        write_page(self.page(n_functions), path)

    def _snapshot_figure(self, **kwargs):
        """The current picture as a matplotlib figure (:func:`mapwidget.viz.mpl.figure`)."""
        return figure(self.picture(), **kwargs)

    def save_png(self, path, dpi: int = 110, **kwargs):
        """The current picture as a static figure in a PNG file (``kwargs``: :func:`mapwidget.viz.mpl.figure`'s)."""
        fig = self._snapshot_figure(**kwargs)
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
        return fig

    def snapshot_png(self) -> bytes:
        """PNG bytes of the current view as a static figure."""
        plt = require("matplotlib.pyplot", "a snapshot")
        fig = self._snapshot_figure()
        buf = io.BytesIO()
        try:
            fig.savefig(buf, format="png", dpi=self.snapshot_dpi, bbox_inches="tight")
        finally:
            plt.close(fig)
        return buf.getvalue()
