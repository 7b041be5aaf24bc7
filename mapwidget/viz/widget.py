"""What the inspectors share: traits bound to controls, one redraw path, the picture.

Each inspector is an ``ipywidgets.VBox`` whose state is traits. The controls
are views of those traits, bound both ways (:meth:`Inspector._bind`), and every
change goes through one path (:meth:`Inspector._on_state`), which redraws only
what the changed traits affect. A value a trait cannot take raises a one-line
``TraitError`` naming the allowed values, and nothing changes; the same value
chosen in a control shows that line in the widget and puts the control back.
"""

from __future__ import annotations

import html
import io
import traceback

import ipywidgets as w
from traitlets import TraitError, validate

from .colors import checked_range
from .deps import require
from .plot import colorbar_png

__all__ = ["Inspector", "ColorBar", "CMAPS", "plot_layout", "one_of"]

#: Colour maps offered by the "colours" menus (any matplotlib name can be set).
CMAPS = ("RdBu_r", "coolwarm", "viridis", "magma", "PiYG")


def plot_layout():
    """Layout of a 360 x 260 plot image beside the controls.

    A flex row stretches its items to the row's height by default, which
    stretched the plot vertically next to the taller control column.
    """
    return w.Layout(width="360px", height="260px", align_self="flex-start", object_fit="contain")


def one_of(name, value, allowed):
    if value not in allowed:
        raise TraitError(f"{name} must be one of {', '.join(map(repr, allowed))}; got {value!r}")
    return value


def _checked_cmap(value):
    from matplotlib import colormaps

    if value not in colormaps:
        raise TraitError(f"cmap must be a matplotlib colour map name such as 'RdBu_r' or 'viridis'; got {value!r}")
    return value


def _checked_color_range(value):
    if value is None:
        return None
    try:
        return checked_range(value)
    except (TypeError, ValueError) as exc:
        raise TraitError(f"color_range must be None (automatic) or (low, high) with low < high; got {value!r}") from exc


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


class Inspector:
    """What the inspectors share: traits bound to controls, one redraw path, the picture.

    A subclass lists its state traits in ``_STATE`` and implements
    ``_consequences(name)`` (model updates a change implies, which may set
    other traits) and ``_draw(names)`` (the picture, for the set of changed
    traits).
    """

    _STATE = ()

    #: Resolution of the picture in the display bundle (dots per inch of the static figure).
    snapshot_dpi = 72

    # -- validation shared by the inspectors that have these traits -------------------------
    @validate("index")
    def _valid_index(self, proposal):
        v, k = proposal["value"], self._scale()
        if self._ready and not 1 <= v <= k:
            raise TraitError(f"index must be in 1..{k} (the scale k = {k}); got {v}")
        return v

    @validate("end")
    def _valid_end(self, proposal):
        return one_of("end", proposal["value"], ("stretch", "shrink"))

    @validate("cmap")
    def _valid_cmap(self, proposal):
        return _checked_cmap(proposal["value"])

    @validate("color_range")
    def _valid_color_range(self, proposal):
        return _checked_color_range(proposal["value"])

    def _scale(self):
        """The k that bounds ``index``: the trait's own value, so that inside
        ``hold_trait_notifications`` a new ``k`` and ``index`` are checked together."""
        return self.k

    def _start(self):
        """Set up the redraw path; call after the traits hold their first values."""
        self._dirty = set()
        self._busy = False
        self._ready = True
        self.observe(self._on_state, names=list(self._STATE))
        self._redraw(set(self._STATE))

    def _on_state(self, change):
        name = change["name"]
        outer = not self._busy
        self._busy = True
        try:
            self._dirty.add(name)
            self._consequences(name)
            self._sync_control(name)
            if outer:
                dirty, self._dirty = self._dirty, set()
                self._redraw(dirty)
        finally:
            if outer:
                self._busy = False

    def _redraw(self, names):
        try:
            self._draw(names)
            self.status.value = ""
        except Exception as exc:  # shown to the user, widget stays usable
            self._show_error(exc)

    def _consequences(self, name):
        if name == "cmap" and getattr(self, "cmap_menu", None) is not None:
            self._offer(self.cmap_menu, self.cmap)

    def _offer(self, menu, value):
        """Add ``value`` to a menu's options (a colour map set from Python)."""
        if value not in menu.options:
            self._syncing_control = True
            try:
                menu.options = [*menu.options, value]
            finally:
                self._syncing_control = False

    def _show_error(self, exc):
        detail = html.escape("".join(traceback.format_exception_only(type(exc), exc)).strip())
        self.status.value = f"<div style='color:#b00020'><b>error:</b> {detail}</div>"

    # -- controls as views of traits ----------------------------------------------------
    def _bind(self, name, control, to_control=None, from_control=None):
        """Bind ``control.value`` to trait ``name`` both ways.

        A value the trait refuses is shown in the status line and the control
        goes back to the trait's value.
        """
        to_control = to_control or (lambda v: v)
        from_control = from_control or (lambda v: v)
        self._controls = getattr(self, "_controls", {})
        self._controls[name] = (control, to_control)

        def from_ui(change):
            if getattr(self, "_syncing_control", False):
                return
            try:
                setattr(self, name, from_control(change["new"]))
            except Exception as exc:
                self._show_error(exc)
                self._sync_control(name)

        control.observe(from_ui, names="value")

    def _sync_control(self, name):
        if name not in getattr(self, "_controls", {}):
            return
        control, to_control = self._controls[name]
        value = to_control(getattr(self, name))
        if control.value != value:
            self._syncing_control = True
            try:
                control.value = value
            finally:
                self._syncing_control = False

    # -- the picture ----------------------------------------------------------------------
    def _repr_mimebundle_(self, **kwargs):
        # The widget view for a live kernel, and beside it a PNG of the current
        # state, which is what a notebook shows without a kernel (GitHub,
        # nbviewer, a reload before re-running). Made here, at display time only.
        bundle = dict(super()._repr_mimebundle_(**kwargs) or {})
        bundle["text/plain"] = repr(self)
        bundle["image/png"] = self.snapshot_png()
        return bundle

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
