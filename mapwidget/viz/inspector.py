"""MapInspector: both shapes side by side under one colour scale, with controls.

Selection changes (index, stretch/shrink, k, colour map, global view) only
recompute colours and send the two uint8 colour buffers (3 bytes per vertex)
plus two small PNGs; the geometry is sent once. A measure change re-solves the
bases (cached). Linked cameras follow each other by pose sync through Python
when an interaction ends (a front-end jslink of the poses blanked a view).
"""

from __future__ import annotations

import html
import traceback

import numpy as np

from ..analysis import OPERATORS, CollectionAnalysis, MapAnalysis, analyze_collection, analyze_map
from ..diagnosis import MapDiagnosis, diagnose_map
from ..io import load_map, load_shape
from ..measures import MEASURES
from ..metrics import geodesic_error
from ..nearest import nearest_neighbors
from .colors import DEFAULT_CMAP, REGION_PALETTE, SCORE_CMAP, region_rgb, shared_range, to_rgb, xyz_colors
from .deps import require
from .html import save_html
from .plot import SingularValuePlot, agg_figure, canvas_png, colorbar_png
from .scene import ShapeView
from .static import indicator_panels, plot_analysis, plot_diagnosis, plot_shapes, score_range, sv_title

__all__ = ["MapInspector", "CollectionInspector", "CompareInspector"]

CMAPS = ("RdBu_r", "coolwarm", "viridis", "magma", "PiYG")


def _plot_layout():
    """Layout of a 360 x 260 plot image beside the controls.

    A flex row stretches its items to the row's height by default, which
    stretched the plot vertically next to the taller control column.
    """
    import ipywidgets as w

    return w.Layout(width="360px", height="260px", align_self="flex-start", object_fit="contain")


class _Widgets:
    """What both inspectors share: display, and callbacks that report errors in place."""

    widget = None
    status = None

    #: Resolution of the picture in the display bundle (dots per inch of the static figure).
    snapshot_dpi = 72

    def _repr_mimebundle_(self, include=None, exclude=None):
        # The widget view for a live kernel, and beside it a PNG of the current
        # state, which is what a notebook shows without a kernel (GitHub,
        # nbviewer, a reload before re-running). Made here, at display time only.
        bundle = dict(self.widget._repr_mimebundle_())
        bundle["text/plain"] = repr(self)
        bundle["image/png"] = self.snapshot_png()
        return bundle

    def snapshot_png(self) -> bytes:
        """PNG bytes of the current view as a static figure."""
        plt = require("matplotlib.pyplot", "a snapshot")
        import io

        fig = self._snapshot_figure()
        buf = io.BytesIO()
        try:
            fig.savefig(buf, format="png", dpi=self.snapshot_dpi, bbox_inches="tight")
        finally:
            plt.close(fig)
        return buf.getvalue()

    def _guard(self, fn):
        """Run a callback; show any error in the widget instead of losing it in a log."""

        def run(*args):
            try:
                fn(*args)
                self.status.value = ""
            except Exception as exc:  # shown to the user, widget stays usable
                detail = html.escape("".join(traceback.format_exception_only(type(exc), exc)).strip())
                self.status.value = f"<div style='color:#b00020'><b>error:</b> {detail}</div>"

        return run


class MapInspector(_Widgets):
    """Interactive inspector of a map ``T: M → N`` (source left, target right).

    Parameters
    ----------
    source : Shape-like or MapAnalysis
        M, or a finished analysis (then ``target`` and ``t`` are not given).
    target : Shape-like, optional
        N.
    t : (n_source,) int array, optional
        The map M → N.
    k : int
        Initial scale.
    k_max : int, optional
        Largest scale offered by the k slider (the target basis is solved once
        at this size); default ``max(k, 60)``.
    measure : str or array or tuple
        As in :func:`mapwidget.analyze_map`.
    operator : {"area", "conformal"}
        What the indicators compare (:data:`mapwidget.analysis.OPERATORS`);
        the "operator" menu switches between them.
    diagnosis : MapDiagnosis, optional
        A finished :func:`mapwidget.diagnose_map` of this map; otherwise it is
        computed the first time the view switches to "regions" or "score".
    t_true, mask : (n_source,) ndarray, optional
        Ground truth (e.g. :func:`mapwidget.map_from_vts`): adds the "error"
        view, the true geodesic error on the source.
    width, height : int
        Size of each 3D canvas in pixels.

    Views (the "view" buttons)

    ============== =====================================================
    ``indicators`` the paper's indicators: w∘T on M, w on N, one scale
    ``regions``    diagnosis regions on M in distinct colours, their
                   images on N in the same colours, a readout per region
    ``score``      the diagnosis score on M; on N the mean score of the
                   source vertices mapped to each vertex
    ``error``      with ``t_true``: the true geodesic error on M (√area),
                   each vertex showing its nearest known vertex's error
    ============== =====================================================

    Attributes
    ----------
    analysis : MapAnalysis
        The analysis at the current scale.
    widget : ipywidgets.VBox
        The layout; displaying the inspector displays it.
    """

    def __init__(
        self,
        source,
        target=None,
        t=None,
        k=30,
        k_max=None,
        measure="area",
        width=400,
        height=360,
        cmap=DEFAULT_CMAP,
        *,
        operator="area",
        diagnosis=None,
        t_true=None,
        mask=None,
        **analysis_kwargs,
    ):
        w = require("ipywidgets", type(self).__name__)
        require("pythreejs", type(self).__name__)

        self._analysis_kwargs = analysis_kwargs
        if diagnosis is not None and not isinstance(diagnosis, MapDiagnosis):
            raise TypeError(
                f"diagnosis must be a MapDiagnosis (from mapwidget.diagnose_map), got {type(diagnosis).__name__}"
            )
        if isinstance(source, MapAnalysis):
            self._full = source
            k = source.k
            ms, mt = source.measure
            # the menu shows the analysis' own measure; an array measure cannot be re-solved from here
            measure = ms if ms == mt else "custom"
        else:
            if target is None or t is None:
                raise TypeError(
                    "MapInspector(source, target, t, ...) needs the target shape and the map, or a MapAnalysis"
                )
            k_max = max(k, 60) if k_max is None else int(k_max)
            self._full = analyze_map(source, target, t, k=k_max, measure=measure, operator=operator, **analysis_kwargs)
        if diagnosis is not None and (
            diagnosis.map.shape != self._full.map.shape or np.any(diagnosis.map != self._full.map)
        ):
            raise ValueError("diagnosis was made for another map than the inspector's")
        self.diagnosis = diagnosis
        self._truth_error = None
        if t_true is not None:
            err, idx = geodesic_error(self._full.target, self._full.map, t_true, mask=mask, units="sqrt_area")
            # unknown vertices show their nearest known vertex's error (a display choice, said in the label)
            src = self._full.source.vertices
            self._truth_error = err[nearest_neighbors(src[idx], src)]
            self._truth_known = idx.size
        self.analysis = self._full.at_scale(min(k, self._full.k))
        self.selected_vertex = None

        self.source_view = ShapeView(self._full.source, width, height, pickable=True)
        self.target_view = ShapeView(self._full.target, width, height)

        kmax = self._full.max_k
        self.index = w.IntSlider(value=1, min=1, max=self.analysis.k, description="indicator", continuous_update=False)
        self.prev_button = w.Button(description="◀", layout=w.Layout(width="36px"), tooltip="previous indicator")
        self.next_button = w.Button(description="▶", layout=w.Layout(width="36px"), tooltip="next indicator")
        self.end = w.ToggleButtons(
            options=[("stretch (largest s)", "stretch"), ("shrink (smallest s)", "shrink")],
            value="stretch",
            description="end",
        )
        self.k_slider = w.IntSlider(
            value=self.analysis.k, min=2, max=kmax, description="scale k", continuous_update=False
        )
        label = measure if isinstance(measure, str) else "custom"
        measures = list(MEASURES) + ([] if label in MEASURES else ["custom"])
        self.measure_menu = w.Dropdown(options=measures, value=label, description="measure")
        # "custom" from a finished analysis: the array is not at hand, so the menu cannot go back to it
        self._custom_measure = None if isinstance(measure, str) else measure
        self.operator_menu = w.Dropdown(options=list(OPERATORS), value=self._full.operator, description="operator")
        views = ["indicators", "regions", "score"] + (["error"] if t_true is not None else [])
        self.view = w.ToggleButtons(options=views, value="indicators", description="view")
        self.cmap_menu = w.Dropdown(options=list(dict.fromkeys((cmap,) + CMAPS)), value=cmap, description="colours")
        # "initial": the description is as wide as its text (the default width cut it off)
        self.global_view = w.Checkbox(
            value=False, description="global view (XYZ colour transfer)", style={"description_width": "initial"}
        )
        self.link_cameras = w.Checkbox(value=True, description="link cameras", style={"description_width": "initial"})
        self.sv_plot = SingularValuePlot()
        self.sv_image = w.Image(format="png", layout=_plot_layout())
        self.colorbar = w.Image(format="png", layout=w.Layout(width=f"{width}px", height="18px"))
        self.colorbar_low = w.HTML(layout=w.Layout(width="90px"))
        self.colorbar_high = w.HTML(layout=w.Layout(width="90px"))
        self.colorbar_label = w.HTML()
        self._colorbar_cmap = None
        self.readout = w.HTML()
        self.status = w.HTML()
        self._links = []
        self._syncing = False

        self.index.observe(self._guard(self._on_selection), names="value")
        self.end.observe(self._guard(self._on_selection), names="value")
        self.cmap_menu.observe(self._guard(self._on_selection), names="value")
        self.global_view.observe(self._guard(self._on_selection), names="value")
        self.k_slider.observe(self._guard(self._on_scale), names="value")
        self.measure_menu.observe(self._guard(self._on_measure), names="value")
        self.operator_menu.observe(self._guard(self._on_measure), names="value")
        self.view.observe(self._guard(self._on_selection), names="value")
        self.link_cameras.observe(self._guard(self._on_link), names="value")
        self.prev_button.on_click(self._guard(lambda _: self._step(-1)))
        self.next_button.on_click(self._guard(lambda _: self._step(+1)))
        self.source_view.picker.observe(self._guard(self._on_pick), names="point")

        titles = w.HBox(
            [
                w.HTML(
                    f"<b>source M</b>: {html.escape(self._full.source.name or '')} — w∘T",
                    layout=w.Layout(width=f"{width}px"),
                ),
                w.HTML(
                    f"<b>target N</b>: {html.escape(self._full.target.name or '')} — w",
                    layout=w.Layout(width=f"{width}px"),
                ),
            ]
        )
        views = w.HBox([self.source_view.renderer, self.target_view.renderer])
        controls = w.VBox(
            [
                self.view,
                w.HBox([self.prev_button, self.index, self.next_button]),
                self.end,
                self.k_slider,
                self.measure_menu,
                self.operator_menu,
                self.cmap_menu,
                self.global_view,
                self.link_cameras,
                self.readout,
            ]
        )
        bar = w.HBox(
            [self.colorbar_low, self.colorbar, self.colorbar_high, self.colorbar_label],
            layout=w.Layout(align_items="center"),
        )
        self.widget = w.VBox([titles, views, bar, w.HBox([controls, self.sv_image]), self.status])
        self._on_link()
        self._redraw()

    # -- construction from files ---------------------------------------------------
    @classmethod
    def from_files(cls, source_path, target_path, map_path, base=0, **kwargs):
        """Inspector for meshes and a map read from files (see :func:`mapwidget.load_map`)."""
        target = load_shape(target_path)
        return cls(load_shape(source_path), target, load_map(map_path, base=base, n_target=target.n_vertices), **kwargs)

    def __repr__(self):
        a = self.analysis
        return f"<MapInspector {a.source.name or 'source'} -> {a.target.name or 'target'}, k={a.k}, {self.end.value} #{self.index.value}>"

    @property
    def cmap(self) -> str:
        """The colour map of the indicator view (the "colours" menu)."""
        return self.cmap_menu.value

    @cmap.setter
    def cmap(self, value):
        if value not in self.cmap_menu.options:
            self.cmap_menu.options = list(self.cmap_menu.options) + [value]
        self.cmap_menu.value = value

    # -- state -----------------------------------------------------------------------
    @property
    def selected_index(self):
        """Position of the shown singular vector in the descending order (0-based)."""
        i = self.index.value - 1
        return i if self.end.value == "stretch" else self.analysis.k - 1 - i

    def _step(self, delta):
        self.index.value = int(np.clip(self.index.value + delta, 1, self.analysis.k))

    def _on_selection(self, change=None):
        self._redraw()

    def _on_scale(self, change):
        self.analysis = self._full.at_scale(int(change["new"]))
        self.index.max = self.analysis.k
        self._redraw()

    def _on_measure(self, change):
        measure = self.measure_menu.value
        if measure == "custom":
            if self._custom_measure is None:
                raise ValueError(
                    "this inspector was made from an analysis with an array measure; pass the array "
                    "(MapInspector(source, target, t, measure=array)) to switch back to it"
                )
            measure = self._custom_measure
        a = self._full
        operator = self.operator_menu.value
        self._full = analyze_map(
            a.source,
            a.target,
            a.map,
            k=a.max_k,
            k_source=a.k_source,
            measure=measure,
            operator=operator,
            **self._analysis_kwargs,
        )
        self.k_slider.max = self._full.max_k
        self.analysis = self._full.at_scale(min(self.k_slider.value, self._full.max_k))
        self._redraw()

    def _on_link(self, change=None):
        a, b = self.source_view.camera, self.target_view.camera
        for cam, handler in self._links:
            cam.unobserve(handler, names=["position", "quaternion"])
        self._links = []
        if not self.link_cameras.value:
            return
        b.position, b.quaternion = a.position, a.quaternion

        # The front end reports a camera's pose when a rotation or zoom ends; the
        # other camera is given the same pose. (A front-end jslink of the poses
        # leaves the second view blank with pythreejs 2.4.2.)
        def follow(src, dst):
            def handler(change):
                if self._syncing:
                    return
                self._syncing = True
                try:
                    with dst.hold_sync():
                        dst.position, dst.quaternion = src.position, src.quaternion
                finally:
                    self._syncing = False

            src.observe(handler, names=["position", "quaternion"])
            self._links.append((src, handler))

        follow(a, b)
        follow(b, a)

    def _on_pick(self, change):
        picker = self.source_view.picker
        if picker.faceIndex is None or picker.faceIndex < 0:
            return
        self.selected_vertex = self.source_view.nearest_vertex(picker.faceIndex, change["new"])
        self._redraw()

    # -- drawing -----------------------------------------------------------------------
    def current_values(self):
        """(values on M, w on N) of the shown indicator: ``w∘T`` on M at the stretch end,
        the smooth counterpart ``Φ_M U`` at the shrink end (see :func:`mapwidget.viz.static.indicator_panels`)."""
        w_m, _, w_n, _ = indicator_panels(self.analysis, self.selected_index)
        return w_m, w_n

    def _diagnosis(self):
        if self.diagnosis is None:
            a = self._full
            self.diagnosis = diagnose_map(a.source, a.target, a.map, progress=False)
        return self.diagnosis

    def _diagnosis_colors(self, view):
        """Colours of a diagnosis view and the colour-bar label (None: no bar)."""
        d = self._diagnosis() if view in ("regions", "score") else None
        if view == "regions":
            shown = min(len(d.regions), len(REGION_PALETTE))
            return region_rgb(d.region_labels, shown), region_rgb(d.target_labels(shown), shown), None
        if view == "score":
            lo, hi = score_range(d.score)
            label = "diagnosis score (high = likely wrong); N: mean over the vertices mapped there"
            return to_rgb(d.score, lo, hi, SCORE_CMAP), to_rgb(d.pushed_score(), lo, hi, SCORE_CMAP), (lo, hi, label)
        err = self._truth_error
        hi = max(0.1, float(np.percentile(err, 95)))
        label = f"true geodesic error / √area ({self._truth_known} known vertices; others show the nearest one's)"
        grey = np.full((self._full.target.n_vertices, 3), 0.85, dtype=np.float32)
        return to_rgb(err, 0.0, hi, SCORE_CMAP), grey, (0.0, hi, label)

    def _set_colorbar(self, cmap, lo, hi, label):
        if cmap != self._colorbar_cmap:
            self.colorbar.value = colorbar_png(cmap)
            self._colorbar_cmap = cmap
        self.colorbar.layout.visibility = "visible"
        self.colorbar_low.value = f"<div style='text-align:right;padding-right:6px'>{lo:.3g}</div>"
        self.colorbar_high.value = f"<div style='padding-left:6px'>{hi:.3g}</div>"
        self.colorbar_label.value = label

    def _hide_colorbar(self, label):
        self.colorbar.layout.visibility = "hidden"
        self.colorbar_low.value = self.colorbar_high.value = ""
        self.colorbar_label.value = label

    def _redraw(self):
        a = self.analysis
        j = self.selected_index
        cmap = self.cmap_menu.value
        if self.view.value != "indicators":
            src_rgb, tgt_rgb, bar = self._diagnosis_colors(self.view.value)
            if bar is None:
                self._hide_colorbar("regions in distinct colours; their images on N in the same colours")
            else:
                self._set_colorbar(SCORE_CMAP, *bar)
            self.source_view.set_colors(src_rgb)
            self.target_view.set_colors(tgt_rgb)
            self.sv_image.value = self.sv_plot.render(a.singular_values, j, title=sv_title(a))
            self._update_diagnosis_readout()
            return
        if self.global_view.value:
            src_rgb, tgt_rgb = xyz_colors(a.target.vertices, a.map)
            self._hide_colorbar("global view: target XYZ as RGB, pulled back to the source")
        else:
            w_m, w_n = self.current_values()
            vmin, vmax = shared_range(w_m, w_n)
            src_rgb = to_rgb(w_m, vmin, vmax, cmap)
            tgt_rgb = to_rgb(w_n, vmin, vmax, cmap)
            source_label = html.escape(indicator_panels(a, j)[1])
            self._set_colorbar(
                cmap,
                vmin,
                vmax,
                f"w<sub>{j + 1}</sub> on N and {source_label} on M, one scale (s<sub>{j + 1}</sub> = "
                f"{a.singular_values[j]:.3f}, k = {a.k}"
                + (", Dirichlet energy ratio" if a.operator == "conformal" else "")
                + ")",
            )
        self.source_view.set_colors(src_rgb)
        self.target_view.set_colors(tgt_rgb)
        self.sv_image.value = self.sv_plot.render(a.singular_values, j, title=sv_title(a))
        self._update_readout(j)

    def _update_readout(self, j):
        a = self.analysis
        x = self.selected_vertex
        head = f"<b>s_{j + 1} = {a.singular_values[j]:.4f}</b> ({'stretch' if a.singular_values[j] >= 1 else 'shrink'})"
        if x is None:
            self.source_view.mark(None)
            self.target_view.mark(None)
            self.readout.value = head + "<br><i>double-click the source to pick a vertex</i>"
            return
        y = int(a.map[x])
        self.source_view.mark(x)
        self.target_view.mark(y)
        w_n = a.indicators(j).target_functions[:, 0]
        ratio = a.source_basis.mass[x] / a.target_basis.mass[y]
        self.readout.value = (
            f"{head}<br>vertex x = {x} on M → T(x) = {y} on N<br>"
            f"w∘T(x) = w(T(x)) = {w_n[y]:.4g}<br>"
            f"local area ratio μ_M(x)/μ_N(T(x)) = {ratio:.3g}"
        )

    def _update_diagnosis_readout(self):
        d = self._diagnosis()
        rows = []
        for i, r in enumerate(d.regions[: len(REGION_PALETTE)]):
            colour = "#" + "".join(f"{int(255 * c):02x}" for c in REGION_PALETTE[i])
            rows.append(
                f"<span style='color:{colour}'>&#9632;</span> region {i + 1}: "
                f"{html.escape(r.describe(d.source.name or 'M', d.target.name or 'N'))}"
            )
        if not rows:
            rows.append("no problem region: no part of M scores above the region level")
        verdict = "<b>FLIPPED</b>: the map mirrors the shape" if d.flipped else "orientation kept"
        rows.append(f"{100 * d.orientation:.0f}% of triangles reversed: {verdict}")
        x = self.selected_vertex
        if x is not None:
            self.source_view.mark(x)
            self.target_view.mark(int(d.map[x]))
            parts = ", ".join(f"{name} {values[x]:.3g}" for name, values in d.components.items())
            rows.append(f"vertex x = {x} → T(x) = {int(d.map[x])}: score {d.score[x]:.2f} ({parts})")
        self.readout.value = "<br>".join(rows)

    # -- output ------------------------------------------------------------------------
    def save_png(self, path, **kwargs):
        """Static figure of the current view (both shapes, shared scale, singular values; or the diagnosis)."""
        if self.view.value != "indicators":
            return plot_diagnosis(self._diagnosis(), path=path, **kwargs)
        return plot_analysis(self.analysis, index=self.selected_index, cmap=self.cmap_menu.value, path=path, **kwargs)

    def save_html(self, path, **kwargs):
        """One self-contained, offline HTML file of the indicator view (see :func:`mapwidget.viz.html.save_html`),
        starting at the indicator shown now, in the current colour map."""
        kwargs.setdefault("index", self.selected_index)
        kwargs.setdefault("cmap", self.cmap)
        save_html(self.analysis, path, **kwargs)

    def _snapshot_figure(self):
        if self.view.value in ("regions", "score"):
            return plot_diagnosis(self._diagnosis())
        if self.view.value == "error":
            d = self._diagnosis()
            return plot_shapes(
                [(d.source, self._truth_error, "true geodesic error / √area on M")], cmap=SCORE_CMAP, colorbar=True
            )
        return plot_analysis(self.analysis, index=self.selected_index, cmap=self.cmap_menu.value)


class CollectionInspector(_Widgets):
    """The functions a whole collection of maps distorts most (paper §5.1).

    The target (right) shows joint function ``w_j``; the source beside it is the
    map that distorts ``w_j`` most (or any map chosen), showing ``w_j ∘ T_i``;
    a bar chart ranks the maps by ``‖C_i V_j‖``.

    Parameters
    ----------
    sources : sequence of Shape-like, or a CollectionAnalysis
    target : Shape-like, optional
    maps : sequence of int arrays, optional
    k : int
    **analysis_kwargs
        Passed to :func:`mapwidget.analyze_collection`.
    """

    def __init__(
        self, sources, target=None, maps=None, k=30, width=400, height=360, cmap=DEFAULT_CMAP, **analysis_kwargs
    ):
        w = require("ipywidgets", type(self).__name__)
        require("pythreejs", type(self).__name__)

        if isinstance(sources, CollectionAnalysis):
            self.collection = sources
        else:
            if target is None or maps is None:
                raise TypeError(
                    "CollectionInspector(sources, target, maps, ...) needs the target and the maps, or a CollectionAnalysis"
                )
            self.collection = analyze_collection(sources, target, maps, k=k, **analysis_kwargs)
        c = self.collection
        self._size = (width, height)
        self.target_view = ShapeView(c.target, width, height)
        self._source_views = {}
        self.function = w.IntSlider(value=1, min=1, max=c.k, description="function", continuous_update=False)
        names = [(f"{i}: {s.name or 'source'}", i) for i, s in enumerate(c.sources)]
        self.map_menu = w.Dropdown(options=[("most distorting", -1)] + names, value=-1, description="source")
        self.cmap_menu = w.Dropdown(options=list(dict.fromkeys((cmap,) + CMAPS)), value=cmap, description="colours")
        self.source_box = w.Box()
        self.bars = w.Image(format="png", layout=_plot_layout())
        self.readout = w.HTML()
        self.status = w.HTML()
        for control in (self.function, self.map_menu, self.cmap_menu):
            control.observe(self._guard(self._redraw), names="value")
        views = w.HBox([self.source_box, self.target_view.renderer])
        self.widget = w.VBox(
            [
                views,
                w.HBox([w.VBox([self.function, self.map_menu, self.cmap_menu, self.readout]), self.bars]),
                self.status,
            ]
        )
        self._redraw()

    def __repr__(self):
        c = self.collection
        return f"<CollectionInspector {c.n_maps} maps -> {c.target.name or 'target'}, k={c.k}, function #{self.function.value}>"

    def _snapshot_figure(self):
        c = self.collection
        j = self.function.value - 1
        i = self.selected_map
        w_n = c.target_functions[:, j]
        return plot_shapes(
            [
                (c.sources[i], w_n[c.maps[i]], f"map {i}: w{j + 1}∘T"),
                (c.target, w_n, f"target: joint function w{j + 1} (s = {c.singular_values[j]:.3f})"),
            ],
            shared=True,
            cmap=self.cmap_menu.value,
        )

    @property
    def selected_map(self):
        j = self.function.value - 1
        return self.collection.most_distorting(j) if self.map_menu.value == -1 else int(self.map_menu.value)

    def source_view(self, i):
        if i not in self._source_views:
            self._source_views[i] = ShapeView(self.collection.sources[i], *self._size)
        return self._source_views[i]

    def _redraw(self, change=None):
        c = self.collection
        j = self.function.value - 1
        i = self.selected_map
        w_n = c.target_functions[:, j]
        w_m = w_n[c.maps[i]]
        vmin, vmax = shared_range(w_m, w_n)
        view = self.source_view(i)
        view.set_colors(to_rgb(w_m, vmin, vmax, self.cmap_menu.value))
        self.target_view.set_colors(to_rgb(w_n, vmin, vmax, self.cmap_menu.value))
        self.source_box.children = (view.renderer,)
        self.bars.value = _bar_png(c.block_norms[:, j], i, [s.name or str(n) for n, s in enumerate(c.sources)], j)
        self.readout.value = (
            f"joint function w<sub>{j + 1}</sub>: s = {c.singular_values[j]:.3f}<br>"
            f"shown: map {i} ({html.escape(c.sources[i].name or '')}), ‖C<sub>i</sub> V<sub>j</sub>‖ = {c.block_norms[i, j]:.3f}<br>"
            f"colour range [{vmin:.3g}, {vmax:.3g}], shared by both shapes"
        )


def _bar_png(norms, selected, names, j, width=360, height=260):
    fig, canvas = agg_figure(width, height)
    ax = fig.add_subplot(1, 1, 1)
    colors = ["tab:orange" if n == selected else "0.6" for n in range(len(norms))]
    ax.bar(np.arange(len(norms)), norms, color=colors)
    ax.axhline(1.0, color="0.3", ls="--", lw=1)
    ax.set_xticks(np.arange(len(norms)))
    ax.set_xticklabels([str(n) for n in range(len(norms))], fontsize=7)
    ax.set_xlabel("map i")
    ax.set_ylabel(f"‖C_i V_{j + 1}‖")
    ax.set_title("how much each map distorts this function", fontsize=9)
    fig.tight_layout()
    canvas.draw()
    return canvas_png(canvas)


class CompareInspector(_Widgets):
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
    """

    VIEWS = ("indicators", "score", "regions")

    def __init__(self, source, target, maps, k=30, width=260, height=220, cmap=DEFAULT_CMAP):
        w = require("ipywidgets", type(self).__name__)
        require("pythreejs", type(self).__name__)

        maps = dict(maps)
        if not 2 <= len(maps) <= 4:
            raise ValueError(f"CompareInspector shows 2 to 4 maps side by side, got {len(maps)}")
        self.names = [str(n) for n in maps]
        self.diagnoses = [diagnose_map(source, target, t, k=k, progress=False) for t in maps.values()]
        first = self.diagnoses[0]
        self.cmap = cmap
        self.source_views = [ShapeView(first.source, width, height) for _ in self.names]
        self.target_views = [ShapeView(first.target, width, height) for _ in self.names]
        self.view = w.ToggleButtons(options=list(self.VIEWS), value="indicators", description="view")
        self.index = w.IntSlider(value=1, min=1, max=k, description="indicator", continuous_update=False)
        self.end = w.ToggleButtons(options=["stretch", "shrink"], value="stretch", description="end")
        self.colorbar = w.Image(format="png", layout=w.Layout(width=f"{min(2 * width, 520)}px", height="18px"))
        self.colorbar_label = w.HTML()
        self.readouts = [w.HTML(layout=w.Layout(width=f"{width}px")) for _ in self.names]
        self.status = w.HTML()
        for control in (self.view, self.index, self.end):
            control.observe(self._guard(self._redraw), names="value")
        columns = [
            w.VBox([w.HTML(f"<b>{html.escape(name)}</b>"), sv.renderer, tv.renderer, readout])
            for name, sv, tv, readout in zip(self.names, self.source_views, self.target_views, self.readouts)
        ]
        self.widget = w.VBox(
            [
                w.HBox(columns),
                w.HBox([self.colorbar, self.colorbar_label], layout=w.Layout(align_items="center")),
                w.HBox([self.view, self.end]),
                self.index,
                self.status,
            ]
        )
        self._redraw()

    def __repr__(self):
        return f"<CompareInspector {len(self.names)} maps: {', '.join(self.names)}; {self.view.value}>"

    def _snapshot_figure(self):
        values = self.current_values()
        if self.view.value == "regions":  # the picture shows the score, on the same scale for every map
            values = [(d.score, None) for d in self.diagnoses]
        panels = []
        for name, d, pair in zip(self.names, self.diagnoses, values):
            panels.append((d.source, pair[0], f"{name}: source"))
            if pair[1] is not None:
                panels.append((d.target, pair[1], f"{name}: target"))
        cmap = self.cmap if self.view.value == "indicators" else SCORE_CMAP
        return plot_shapes(panels, ncols=len(panels) // len(self.names), shared=True, cmap=cmap)

    def _position(self, analysis):
        i = self.index.value - 1
        return i if self.end.value == "stretch" else analysis.k - 1 - i

    def current_values(self):
        """Per map, the (source, target) values of the current view (None for regions)."""
        out = []
        for d in self.diagnoses:
            if self.view.value == "indicators":
                shown = d.analysis.indicators(self._position(d.analysis))
                out.append((shown.source_functions[:, 0], shown.target_functions[:, 0]))
            elif self.view.value == "score":
                out.append((d.score, d.pushed_score()))
            else:
                out.append(None)
        return out

    def _redraw(self, change=None):
        values = self.current_values()
        view = self.view.value
        if view == "regions":
            self.colorbar.layout.visibility = "hidden"
            self.colorbar_label.value = "regions in distinct colours; their images on the target in the same colours"
        else:
            if view == "indicators":
                lo, hi = shared_range(*[v for pair in values for v in pair])
                cmap, label = self.cmap, "indicator values, one scale for every map"
            else:
                lo, hi = score_range(np.concatenate([pair[0] for pair in values]))
                cmap, label = SCORE_CMAP, "diagnosis score, one scale for every map"
            self.colorbar.value = colorbar_png(cmap)
            self.colorbar.layout.visibility = "visible"
            self.colorbar_label.value = f"{lo:.3g} … {hi:.3g}: {label}"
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
