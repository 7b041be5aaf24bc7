"""CompareInspector: 2–4 maps of one pair side by side, under one colour scale."""

from __future__ import annotations

import html

import ipywidgets as w
import numpy as np
from traitlets import Float as FloatTrait
from traitlets import Int, Tuple, Unicode, validate

from ..diagnosis import diagnose_map
from .camera import checked_up, up_axis
from .colors import DEFAULT_CMAP, REGION_PALETTE, SCORE_CMAP, region_rgb, shared_range, to_rgb
from .scene import ShapeView
from .static import plot_shapes, score_range
from .widget import ColorBar, Inspector, one_of

__all__ = ["CompareInspector"]


class CompareInspector(Inspector, w.VBox):
    """2–4 maps of one pair side by side, under one colour scale (issue #11).

    Each column is one map: its source on top, the target below. The views:
    ``indicators`` (indicator i of each map's own analysis, w∘T and w),
    ``score`` (each map's diagnosis score on the source; the target shows the
    mean score of the vertices mapped there) and ``regions`` (problem regions
    and their images). One colour range covers every column.

    Parameters
    ----------
    source, target : Shape-like
    maps : mapping of str to (n_source,) int array
        Two to four maps source → target, by name.
    k : int
        Scale of the analyses and diagnoses.
    width, height : int
        Size of each canvas.
    up : str, optional
        The shapes' up axis; default detected from both.

    Notes
    -----
    The state is traits:

    ================ ====================================================
    ``view``         one of :attr:`VIEWS`
    ``index``        1..k: indicator position from the ``end``
    ``end``          ``"stretch"`` or ``"shrink"``
    ``cmap``         colour map of the indicator view
    ``color_range``  None (automatic, shared) or ``(low, high)``
    ================ ====================================================
    """

    VIEWS = ("indicators", "score", "regions")

    view = Unicode("indicators").tag(sync=True)
    index = Int(1).tag(sync=True)
    end = Unicode("stretch").tag(sync=True)
    cmap = Unicode(DEFAULT_CMAP).tag(sync=True)
    color_range = Tuple(FloatTrait(), FloatTrait(), default_value=None, allow_none=True).tag(sync=True)

    _STATE = ("view", "index", "end", "cmap", "color_range")

    def __init__(self, source, target, maps, k=30, width=260, height=220, cmap=DEFAULT_CMAP, *, up=None):
        self._ready = False
        maps = dict(maps)
        if not 2 <= len(maps) <= 4:
            raise ValueError(f"CompareInspector shows 2 to 4 maps side by side, got {len(maps)}")
        self.names = [str(n) for n in maps]
        self.diagnoses = [diagnose_map(source, target, t, k=k, progress=False) for t in maps.values()]
        first = self.diagnoses[0]
        self.k = k
        self.up = up_axis(first.source, first.target) if up is None else checked_up(up)
        self.source_views = [ShapeView(first.source, width, height, up=self.up) for _ in self.names]
        self.target_views = [ShapeView(first.target, width, height, up=self.up) for _ in self.names]
        self.view_buttons = w.ToggleButtons(options=list(self.VIEWS), description="view")
        self.index_slider = w.IntSlider(value=1, min=1, max=k, description="indicator", continuous_update=False)
        self.end_buttons = w.ToggleButtons(options=["stretch", "shrink"], description="end")
        self.colorbar = ColorBar(min(2 * width, 520))
        self.readouts = [w.HTML(layout=w.Layout(width=f"{width}px")) for _ in self.names]
        self.status = w.HTML()
        columns = [
            w.VBox([w.HTML(f"<b>{html.escape(name)}</b>"), sv.renderer, tv.renderer, readout])
            for name, sv, tv, readout in zip(self.names, self.source_views, self.target_views, self.readouts)
        ]
        super().__init__(
            [
                w.HBox(columns),
                self.colorbar,
                w.HBox([self.view_buttons, self.end_buttons]),
                self.index_slider,
                self.status,
            ],
            cmap=cmap,
        )
        self._bind("view", self.view_buttons)
        self._bind("index", self.index_slider)
        self._bind("end", self.end_buttons)
        self._start()

    @validate("view")
    def _valid_view(self, proposal):
        return one_of("view", proposal["value"], self.VIEWS)

    def __repr__(self):
        return f"<CompareInspector {len(self.names)} maps: {', '.join(self.names)}; {self.view}>"

    def _snapshot_figure(self):
        values = self.current_values()
        if self.view == "regions":  # the picture shows the score, on the same scale for every map
            values = [(d.score, None) for d in self.diagnoses]
        panels = []
        for name, d, pair in zip(self.names, self.diagnoses, values):
            panels.append((d.source, pair[0], f"{name}: source"))
            if pair[1] is not None:
                panels.append((d.target, pair[1], f"{name}: target"))
        cmap = self.cmap if self.view == "indicators" else SCORE_CMAP
        color_range = self.color_range if self.view == "indicators" else None
        return plot_shapes(
            panels, ncols=len(panels) // len(self.names), shared=True, cmap=cmap, color_range=color_range, up=self.up
        )

    def _position(self, analysis):
        i = self.index - 1
        return i if self.end == "stretch" else analysis.k - 1 - i

    def current_values(self):
        """Per map, the (source, target) values of the current view (None for regions)."""
        out = []
        for d in self.diagnoses:
            if self.view == "indicators":
                shown = d.analysis.indicators(self._position(d.analysis))
                out.append((shown.source_functions[:, 0], shown.target_functions[:, 0]))
            elif self.view == "score":
                out.append((d.score, d.pushed_score()))
            else:
                out.append(None)
        return out

    def _draw(self, names):
        values = self.current_values()
        view = self.view
        if view == "regions":
            self.colorbar.hide("regions in distinct colours; their images on the target in the same colours")
        else:
            if view == "indicators":
                lo, hi = (
                    shared_range(*[v for pair in values for v in pair])
                    if self.color_range is None
                    else self.color_range
                )
                cmap, label = self.cmap, "indicator values, one scale for every map"
            else:
                lo, hi = score_range(np.concatenate([pair[0] for pair in values]))
                cmap, label = SCORE_CMAP, "diagnosis score, one scale for every map"
            self.colorbar.show(cmap, lo, hi, label)
        for d, pair, sv, tv, readout in zip(
            self.diagnoses, values, self.source_views, self.target_views, self.readouts
        ):
            if view == "regions":
                shown = min(len(d.regions), len(REGION_PALETTE))
                sv.set_colors(region_rgb(d.region_labels, shown))
                tv.set_colors(region_rgb(d.target_labels(shown), shown))
            else:
                sv.set_colors(to_rgb(pair[0], lo, hi, cmap))
                tv.set_colors(to_rgb(pair[1], lo, hi, cmap))
            j = self._position(d.analysis)
            verdict = "FLIPPED" if d.flipped else "orientation kept"
            readout.value = (
                f"s<sub>{j + 1}</sub> = {d.analysis.singular_values[j]:.3f}; median score {np.median(d.score):.2f}<br>"
                f"{len(d.regions)} region(s), {100 * d.problem_area:.1f}% of the source; {verdict}"
            )
