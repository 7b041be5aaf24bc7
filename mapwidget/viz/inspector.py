"""MapInspector: both shapes side by side under one colour scale, with controls.

The inspector is an ipywidget whose state is traits (see
:mod:`mapwidget.viz.widget`). Selection changes (index, stretch/shrink, k,
colour map, global view) only recompute colours and send the two uint8 colour
buffers (3 bytes per vertex) plus two small PNGs; the geometry is sent once. A
measure change re-solves the bases (cached). Linked cameras follow each other
by pose sync through Python when an interaction ends (a front-end jslink of the
poses blanked a view).
"""

from __future__ import annotations

import html

import ipywidgets as w
import numpy as np
from traitlets import Bool, Int, List, TraitError, Tuple, Unicode, validate
from traitlets import Float as FloatTrait

from ..analysis import OPERATORS, MapAnalysis, analyze_map
from ..diagnosis import MapDiagnosis, diagnose_map
from ..io import load_map, load_shape
from ..measures import MEASURES
from ..metrics import geodesic_error
from ..nearest import nearest_neighbors
from .camera import checked_up, up_axis
from .colors import (
    DEFAULT_CMAP,
    POINT_PALETTE,
    REGION_PALETTE,
    SCORE_CMAP,
    region_rgb,
    shared_range,
    to_rgb,
    xyz_colors,
)
from .html import save_html
from .plot import SingularValuePlot
from .scene import ShapeView
from .static import indicator_panels, plot_analysis, plot_diagnosis, plot_shapes, score_range, sv_title
from .widget import CMAPS, ColorBar, Inspector, one_of, plot_layout

__all__ = ["MapInspector"]


def _checked_vertex(name, value, n):
    if value is not None and not 0 <= value < n:
        raise TraitError(f"{name} must be a source vertex in 0..{n - 1} (or None); got {value}")
    return value


class MapInspector(Inspector, w.VBox):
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
    width, height : int
        Size of each 3D canvas in pixels.
    cmap : str
        Colour map of the indicator view.
    operator : {"area", "conformal"}
        What the indicators compare (:data:`mapwidget.analysis.OPERATORS`).
    diagnosis : MapDiagnosis, optional
        A finished :func:`mapwidget.diagnose_map` of this map; otherwise it is
        computed the first time the view switches to "regions" or "score".
    t_true, mask : (n_source,) ndarray, optional
        Ground truth (e.g. :func:`mapwidget.map_from_vts`): adds the "error"
        view, the true geodesic error on the source.
    up : str, optional
        The shapes' up axis (:data:`mapwidget.viz.camera.UP_AXES`); default
        detected from both (:func:`mapwidget.viz.camera.up_axis`).
    landmarks : sequence of int, optional
        Source vertices to mark, with their images on N in the same colours.

    Attributes
    ----------
    analysis : MapAnalysis
        The analysis at the current scale.
    max_k : int
        The largest ``k``.
    views : tuple of str
        The views this inspector offers.
    measures : tuple of str
        The measures the ``measure`` trait takes.
    up : str
        The up axis both shapes are drawn with.

    Notes
    -----
    The state is traits: set them, ``observe`` them or ``link`` them.

    ==================== =========================================================
    ``index``            1..k: position of the shown indicator from the ``end``
    ``end``              ``"stretch"`` (largest s first) or ``"shrink"`` (smallest)
    ``k``                2..max_k: the scale
    ``measure``          a name of :data:`mapwidget.measures.MEASURES`, or
                         ``"custom"`` (an array measure; re-solves the bases)
    ``operator``         ``"area"`` or ``"conformal"`` (re-solves)
    ``cmap``             any matplotlib colour map name
    ``color_range``      None (automatic: symmetric about 0 for signed values) or
                         ``(low, high)``, the indicator view's shared range
    ``global_view``      True: the XYZ colour transfer instead of an indicator
    ``linked``           True: the two cameras follow each other
    ``selected_vertex``  None or a source vertex (double-click picks one)
    ``landmarks``        list of source vertices marked on M, images on N
    ``lines``            True: pictures (PNG, :meth:`save_png`) join marked
                         points to their images by lines
    ``wireframe``        True: the mesh edges over the surfaces
    ``view``             one of :attr:`views` (below)
    ==================== =========================================================

    The views:

    ============== =====================================================
    ``indicators`` the paper's indicators: w∘T on M, w on N, one scale
    ``regions``    diagnosis regions on M in distinct colours, their
                   images on N in the same colours, a readout per region
    ``score``      the diagnosis score on M; on N the mean score of the
                   source vertices mapped to each vertex
    ``error``      with ``t_true``: the true geodesic error on M (√area),
                   each vertex showing its nearest known vertex's error
    ============== =====================================================
    """

    index = Int(1, help="position of the shown indicator from the end, 1..k").tag(sync=True)
    end = Unicode("stretch", help="'stretch' or 'shrink'").tag(sync=True)
    k = Int(30, help="the scale").tag(sync=True)
    measure = Unicode("area").tag(sync=True)
    operator = Unicode("area").tag(sync=True)
    cmap = Unicode(DEFAULT_CMAP).tag(sync=True)
    color_range = Tuple(FloatTrait(), FloatTrait(), default_value=None, allow_none=True).tag(sync=True)
    global_view = Bool(False).tag(sync=True)
    linked = Bool(True).tag(sync=True)
    selected_vertex = Int(None, allow_none=True).tag(sync=True)
    landmarks = List(Int()).tag(sync=True)
    lines = Bool(False).tag(sync=True)
    wireframe = Bool(False).tag(sync=True)
    view = Unicode("indicators").tag(sync=True)

    _STATE = (
        "index",
        "end",
        "k",
        "measure",
        "operator",
        "cmap",
        "color_range",
        "global_view",
        "linked",
        "selected_vertex",
        "landmarks",
        "lines",
        "wireframe",
        "view",
    )
    # what each part of the picture depends on
    _COLOURS = {"index", "end", "k", "measure", "operator", "cmap", "color_range", "global_view", "view"}
    _PLOT = {"index", "end", "k", "measure", "operator", "view"}
    _READOUT = _COLOURS | {"selected_vertex"}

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
        up=None,
        landmarks=(),
        **analysis_kwargs,
    ):
        self._ready = False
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
            measure = ms if ms == mt and isinstance(ms, str) else "custom"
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
        label = measure if isinstance(measure, str) else "custom"
        self.measures = tuple(MEASURES) + (() if label in MEASURES else ("custom",))
        # "custom" from a finished analysis: the array is not at hand, so the menu cannot go back to it
        self._custom_measure = None if isinstance(measure, str) else measure
        self.views = ("indicators", "regions", "score") + (("error",) if t_true is not None else ())
        self.analysis = self._full.at_scale(min(k, self._full.k))
        a = self._full
        self.up = up_axis(a.source, a.target) if up is None else checked_up(up)

        self.source_view = ShapeView(a.source, width, height, pickable=True, up=self.up)
        self.target_view = ShapeView(a.target, width, height, up=self.up)
        self.index_slider = w.IntSlider(
            value=1, min=1, max=self.analysis.k, description="indicator", continuous_update=False
        )
        self.prev_button = w.Button(description="◀", layout=w.Layout(width="36px"), tooltip="previous indicator")
        self.next_button = w.Button(description="▶", layout=w.Layout(width="36px"), tooltip="next indicator")
        self.end_buttons = w.ToggleButtons(
            options=[("stretch (largest s)", "stretch"), ("shrink (smallest s)", "shrink")], description="end"
        )
        self.k_slider = w.IntSlider(
            value=self.analysis.k, min=2, max=a.max_k, description="scale k", continuous_update=False
        )
        self.measure_menu = w.Dropdown(options=list(self.measures), value=label, description="measure")
        self.operator_menu = w.Dropdown(options=list(OPERATORS), value=a.operator, description="operator")
        self.view_buttons = w.ToggleButtons(options=list(self.views), description="view")
        self.cmap_menu = w.Dropdown(options=list(dict.fromkeys((cmap,) + CMAPS)), value=cmap, description="colours")
        # "initial": the description is as wide as its text (the default width cut it off)
        wide = {"description_width": "initial"}
        self.global_view_box = w.Checkbox(description="global view (XYZ colour transfer)", style=wide)
        self.link_box = w.Checkbox(value=True, description="link cameras", style=wide)
        self.wireframe_box = w.Checkbox(description="wireframe", style=wide)
        self.add_landmark_button = w.Button(description="mark vertex", tooltip="add the picked vertex to the landmarks")
        self.clear_landmarks_button = w.Button(description="clear marks", tooltip="remove all landmarks")
        self.sv_plot = SingularValuePlot()
        self.sv_image = w.Image(format="png", layout=plot_layout())
        self.colorbar = ColorBar(width)
        self.readout = w.HTML()
        self.status = w.HTML()
        self._links = []
        self._syncing = False

        titles = w.HBox(
            [
                w.HTML(f"<b>source M</b>: {html.escape(a.source.name or '')}", layout=w.Layout(width=f"{width}px")),
                w.HTML(f"<b>target N</b>: {html.escape(a.target.name or '')}", layout=w.Layout(width=f"{width}px")),
            ]
        )
        controls = w.VBox(
            [
                self.view_buttons,
                w.HBox([self.prev_button, self.index_slider, self.next_button]),
                self.end_buttons,
                self.k_slider,
                self.measure_menu,
                self.operator_menu,
                self.cmap_menu,
                w.HBox([self.global_view_box, self.link_box, self.wireframe_box]),
                w.HBox([self.add_landmark_button, self.clear_landmarks_button]),
                self.readout,
            ]
        )
        super().__init__(
            [
                titles,
                w.HBox([self.source_view.renderer, self.target_view.renderer]),
                self.colorbar,
                w.HBox([controls, self.sv_image]),
                self.status,
            ],
            k=self.analysis.k,
            measure=label,
            operator=a.operator,
            cmap=cmap,
            landmarks=[int(x) for x in landmarks],
        )
        for name, control in (
            ("index", self.index_slider),
            ("end", self.end_buttons),
            ("k", self.k_slider),
            ("measure", self.measure_menu),
            ("operator", self.operator_menu),
            ("view", self.view_buttons),
            ("cmap", self.cmap_menu),
            ("global_view", self.global_view_box),
            ("linked", self.link_box),
            ("wireframe", self.wireframe_box),
        ):
            self._bind(name, control)
        self.prev_button.on_click(lambda _: self._step(-1))
        self.next_button.on_click(lambda _: self._step(+1))
        self.add_landmark_button.on_click(lambda _: self._mark_selected())
        self.clear_landmarks_button.on_click(lambda _: setattr(self, "landmarks", []))
        self.source_view.picker.observe(self._on_pick, names="point")
        self._start()

    # -- validation: a bad value raises one line and changes nothing -------------------------
    @validate("k")
    def _valid_k(self, proposal):
        v = proposal["value"]
        if self._ready and not 2 <= v <= self._full.max_k:
            raise TraitError(
                f"k must be in 2..{self._full.max_k} (the largest scale solved; make the inspector with a "
                f"larger k_max= for more); got {v}"
            )
        return v

    @validate("measure", "operator")
    def _valid_analysis(self, proposal):
        # The new analysis is made here, so that a failure leaves the old one in place.
        name, v = proposal["trait"].name, proposal["value"]
        if not self._ready:
            return v
        measure, operator = (v, self.operator) if name == "measure" else (self.measure, v)
        one_of("measure", measure, self.measures)
        one_of("operator", operator, tuple(OPERATORS))
        if measure == "custom":
            if self._custom_measure is None:
                raise TraitError(
                    "this inspector was made from an analysis with an array measure; pass the array "
                    "(MapInspector(source, target, t, measure=array)) to switch back to it"
                )
            measure = self._custom_measure
        a = self._full
        self._next_full = analyze_map(
            a.source,
            a.target,
            a.map,
            k=a.max_k,
            k_source=a.k_source,
            measure=measure,
            operator=operator,
            **self._analysis_kwargs,
        )
        return v

    @validate("selected_vertex")
    def _valid_vertex(self, proposal):
        return _checked_vertex("selected_vertex", proposal["value"], self._full.source.n_vertices)

    @validate("landmarks")
    def _valid_landmarks(self, proposal):
        n = self._full.source.n_vertices
        bad = [x for x in proposal["value"] if not 0 <= x < n]
        if bad:
            raise TraitError(f"landmarks must be source vertices in 0..{n - 1}; got {bad[:5]}")
        return list(proposal["value"])

    @validate("view")
    def _valid_view(self, proposal):
        return one_of("view", proposal["value"], self.views)

    # -- construction from files ---------------------------------------------------
    @classmethod
    def from_files(cls, source_path, target_path, map_path, base=0, **kwargs):
        """Inspector for meshes and a map read from files (see :func:`mapwidget.load_map`)."""
        target = load_shape(target_path)
        return cls(load_shape(source_path), target, load_map(map_path, base=base, n_target=target.n_vertices), **kwargs)

    def __repr__(self):
        a = self.analysis
        return f"<MapInspector {a.source.name or 'source'} -> {a.target.name or 'target'}, k={a.k}, {self.end} #{self.index}>"

    @property
    def max_k(self) -> int:
        return self._full.max_k

    @property
    def selected_index(self):
        """Position of the shown singular vector in the descending order (0-based)."""
        i = self.index - 1
        return i if self.end == "stretch" else self.analysis.k - 1 - i

    def _step(self, delta):
        self.index = int(np.clip(self.index + delta, 1, self.analysis.k))

    def _mark_selected(self):
        if self.selected_vertex is not None and self.selected_vertex not in self.landmarks:
            self.landmarks = [*self.landmarks, self.selected_vertex]

    def _on_pick(self, change):
        picker = self.source_view.picker
        if picker.faceIndex is None or picker.faceIndex < 0:
            return
        self.selected_vertex = self.source_view.nearest_vertex(picker.faceIndex, change["new"])

    # -- what a change implies -----------------------------------------------------------
    def _consequences(self, name):
        if name in ("measure", "operator"):
            self._full, self._next_full = self._next_full, None
            self.k_slider.max = self._full.max_k
            self.analysis = self._full.at_scale(min(self.k, self._full.max_k))
            if self.k > self._full.max_k:
                self.k = self._full.max_k
        elif name == "k":
            self.analysis = self._full.at_scale(self.k)
            self.index_slider.max = self.analysis.k
            if self.index > self.analysis.k:
                self.index = self.analysis.k
            # under hold_trait_notifications the index may have been shown first,
            # clamped by the slider's old maximum
            self._sync_control("index")
        elif name == "linked":
            self._link_cameras()
        else:
            super()._consequences(name)

    def _link_cameras(self):
        a, b = self.source_view.camera, self.target_view.camera
        for cam, handler in self._links:
            cam.unobserve(handler, names=["position", "quaternion"])
        self._links = []
        if not self.linked:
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

    def _draw(self, names):
        if "linked" in names and not self._links and self.linked:
            self._link_cameras()
        if "wireframe" in names:
            self.source_view.wireframe.visible = self.target_view.wireframe.visible = self.wireframe
        if "landmarks" in names:
            colours = POINT_PALETTE[np.arange(len(self.landmarks)) % len(POINT_PALETTE)]
            self.source_view.set_points(self.landmarks, colours)
            self.target_view.set_points(self._full.map[np.asarray(self.landmarks, dtype=np.int64)], colours)
        if names & self._COLOURS:
            self._draw_colours()
        if names & self._PLOT:
            a = self.analysis
            self.sv_image.value = self.sv_plot.render(a.singular_values, self.selected_index, title=sv_title(a))
        if names & self._READOUT:
            x = self.selected_vertex
            self.source_view.mark(x)
            self.target_view.mark(None if x is None else int(self._full.map[x]))
            if self.view == "indicators":
                self._indicator_readout()
            else:
                self._diagnosis_readout()

    def _draw_colours(self):
        a = self.analysis
        j = self.selected_index
        if self.view != "indicators":
            src_rgb, tgt_rgb = self._diagnosis_colours()
        elif self.global_view:
            src_rgb, tgt_rgb = xyz_colors(a.target.vertices, a.map)
            self.colorbar.hide("global view: target XYZ as RGB, pulled back to the source")
        else:
            w_m, w_n = self.current_values()
            vmin, vmax = shared_range(w_m, w_n) if self.color_range is None else self.color_range
            src_rgb = to_rgb(w_m, vmin, vmax, self.cmap)
            tgt_rgb = to_rgb(w_n, vmin, vmax, self.cmap)
            source_label = html.escape(indicator_panels(a, j)[1])
            self.colorbar.show(
                self.cmap,
                vmin,
                vmax,
                f"w<sub>{j + 1}</sub> on N and {source_label} on M, one scale (s<sub>{j + 1}</sub> = "
                f"{a.singular_values[j]:.3f}, k = {a.k}"
                + (", Dirichlet energy ratio" if a.operator == "conformal" else "")
                + ("" if self.color_range is None else ", fixed range")
                + ")",
            )
        self.source_view.set_colors(src_rgb)
        self.target_view.set_colors(tgt_rgb)

    def _diagnosis_colours(self):
        """Colours of a diagnosis view; sets the colour bar."""
        if self.view == "regions":
            d = self._diagnosis()
            shown = min(len(d.regions), len(REGION_PALETTE))
            self.colorbar.hide("regions in distinct colours; their images on N in the same colours")
            return region_rgb(d.region_labels, shown), region_rgb(d.target_labels(shown), shown)
        if self.view == "score":
            d = self._diagnosis()
            lo, hi = score_range(d.score)
            label = "diagnosis score (high = likely wrong); N: mean over the vertices mapped there"
            self.colorbar.show(SCORE_CMAP, lo, hi, label)
            return to_rgb(d.score, lo, hi, SCORE_CMAP), to_rgb(d.pushed_score(), lo, hi, SCORE_CMAP)
        err = self._truth_error
        hi = max(0.1, float(np.percentile(err, 95)))
        label = f"true geodesic error / √area ({self._truth_known} known vertices; others show the nearest one's)"
        self.colorbar.show(SCORE_CMAP, 0.0, hi, label)
        grey = np.full((self._full.target.n_vertices, 3), 0.85, dtype=np.float32)
        return to_rgb(err, 0.0, hi, SCORE_CMAP), grey

    def _indicator_readout(self):
        a = self.analysis
        j = self.selected_index
        x = self.selected_vertex
        head = f"<b>s_{j + 1} = {a.singular_values[j]:.4f}</b> ({'stretch' if a.singular_values[j] >= 1 else 'shrink'})"
        if x is None:
            self.readout.value = head + "<br><i>double-click the source to pick a vertex</i>"
            return
        y = int(a.map[x])
        w_n = a.indicators(j).target_functions[:, 0]
        ratio = a.source_basis.mass[x] / a.target_basis.mass[y]
        self.readout.value = (
            f"{head}<br>vertex x = {x} on M → T(x) = {y} on N<br>"
            f"w∘T(x) = w(T(x)) = {w_n[y]:.4g}<br>"
            f"local area ratio μ_M(x)/μ_N(T(x)) = {ratio:.3g}"
        )

    def _diagnosis_readout(self):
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
            parts = ", ".join(f"{name} {values[x]:.3g}" for name, values in d.components.items())
            rows.append(f"vertex x = {x} → T(x) = {int(d.map[x])}: score {d.score[x]:.2f} ({parts})")
        self.readout.value = "<br>".join(rows)

    # -- output ------------------------------------------------------------------------
    def _marked(self):
        marked = list(self.landmarks)
        if self.selected_vertex is not None and self.selected_vertex not in marked:
            marked.append(self.selected_vertex)
        return marked or None

    def save_png(self, path, **kwargs):
        """Static figure of the current view (both shapes, shared scale, singular values; or the diagnosis)."""
        fig = self._snapshot_figure(**kwargs)
        fig.savefig(path, dpi=kwargs.get("dpi", 110), bbox_inches="tight")
        return fig

    def save_html(self, path, **kwargs):
        """One self-contained, offline HTML file of the indicator view (see :func:`mapwidget.viz.html.save_html`),
        starting at the indicator shown now, in the current colour map."""
        kwargs.setdefault("index", self.selected_index)
        kwargs.setdefault("cmap", self.cmap)
        kwargs.setdefault("up", self.up)
        save_html(self.analysis, path, **kwargs)

    def _snapshot_figure(self, **kwargs):
        kwargs.pop("dpi", None)
        if self.view in ("regions", "score"):
            return plot_diagnosis(self._diagnosis(), up=self.up, **kwargs)
        if self.view == "error":
            d = self._diagnosis()
            return plot_shapes(
                [(d.source, self._truth_error, "true geodesic error / √area on M")],
                cmap=SCORE_CMAP,
                colorbar=True,
                up=self.up,
                **kwargs,
            )
        return plot_analysis(
            self.analysis,
            index=self.selected_index,
            cmap=self.cmap,
            color_range=self.color_range,
            up=self.up,
            points=self._marked(),
            lines=self.lines,
            **kwargs,
        )
