"""MapInspector: both shapes side by side under one colour scale, with controls.

The inspector is a :class:`mapwidget.viz.model.MapModel` (the state, as
traits, and the analysis and diagnosis that derive from it) shown by views:
the pair of 3D scenes (:class:`PairScene`), the controls (bound both ways to
the traits), the readout, the singular-value plot and the colour bar. What
each view paints comes from :mod:`mapwidget.viz.display`.

Every change draws the inspector's :meth:`~mapwidget.viz.model.MapModel.picture`
(the one its page and its PNG draw too): a selection change (index,
stretch/shrink, k, colour map, global view) sends only the two uint8 colour
buffers (3 bytes per vertex) and what text changed; the geometry is sent once. A measure change re-solves
the bases (once per measure: the correspondence keeps them). Linked cameras
follow each other by pose sync through Python when an interaction ends (a
front-end jslink of the poses blanked a view).
"""

from __future__ import annotations

import ipywidgets as w
import numpy as np

from ..analysis import OPERATORS
from ..formats import load_map, load_shape
from .colors import DEFAULT_CMAP
from .html import pair_title
from .model import MapModel
from .picture import Picture
from .plot import ChartImage
from .scene import ShapeView
from .widget import (
    CMAPS,
    ColorBar,
    Inspector,
    heading_html,
    notes_html,
    pattern_slider,
    plot_layout,
    readout_html,
    up_menu,
)

__all__ = ["MapInspector", "PairScene"]

#: The traits only the live view draws (the cameras' link and the wireframe): no picture changes.
LIVE = frozenset({"linked", "wireframe"})


class PairScene:
    """The two 3D views of a map: colours, marked points and their images, the picked vertex,
    the wireframe, and cameras that follow each other.

    It draws the two panes of the model's pictures (:meth:`draw`).

    Parameters
    ----------
    model : MapModel
    width, height : int
        Size of each canvas.
    """

    def __init__(self, model: MapModel, width: int, height: int):
        self.model = model
        self.source_view = ShapeView(model.source, width, height, pickable=True, up=model.frames[0])
        self.target_view = ShapeView(model.target, width, height, up=model.frames[1])
        self.widget = w.HBox([self.source_view.renderer, self.target_view.renderer])
        self._links: list = []
        self._syncing = False
        assert self.source_view.picker is not None  # made pickable above
        self.source_view.picker.observe(self._on_pick, names="point")

    def _on_pick(self, change):
        picker = self.source_view.picker
        assert picker is not None
        if picker.faceIndex is None or picker.faceIndex < 0:
            return
        self.model.selected_vertex = self.source_view.nearest_vertex(picker.faceIndex, change["new"])

    def link(self):
        """Make the cameras follow each other (or stop, when the model says ``linked=False``)."""
        a, b = self.source_view.camera, self.target_view.camera
        for cam, handler in self._links:
            cam.unobserve(handler, names=["position", "quaternion"])
        self._links = []
        if not self.model.linked:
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

    def draw(self, picture: Picture) -> None:
        """Show the picture's two panes (source, target): only what changed is sent."""
        for view, pane in zip((self.source_view, self.target_view), picture.panes):
            view.show(pane)

    def show_wireframe(self, on: bool) -> None:
        self.source_view.wireframe.visible = self.target_view.wireframe.visible = bool(on)


class MapInspector(MapModel, Inspector, w.VBox):
    """Interactive inspector of a map ``T: M → N`` (source left, target right).

    Parameters
    ----------
    source : Shape-like or MapAnalysis
        M, or a finished analysis (then ``target`` and ``t`` are not given).
        An analysis of a functional map given as a matrix needs its shapes
        (``analyze_fmap(..., source=, target=)``) and shows only its indicators.
    target : Shape-like, optional
        N.
    t : (n_source,) int array, optional
        The map M → N.
    k : int
        Initial scale.
    k_max : int, optional
        Largest scale offered by the k slider (the bases are solved once for
        it); default ``max(k, 60)``. At every scale the inspector shows the
        numbers of ``analyze_map`` at that scale: the source basis is the
        default one for each k, cut from the one solved for ``k_max``.
    measure : str or array or tuple, optional
        As in :func:`mapwidget.analyze_map`: the shortcut for ``spec``'s measure.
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
    up : str or 3 numbers, optional
        The source's up (:mod:`mapwidget.axes`): ``"auto"``, an axis, or a
        direction in its coordinates; default the configured one (``"auto"``).
        The target is laid beside it by the map (:mod:`mapwidget.viz.camera`).
    landmarks : sequence of int, optional
        Source vertices to mark, with their images on N in the same colours.
    spec, k_source, cache, progress
        As in :func:`mapwidget.analyze_map`.
    normalize, hks_time, solver
        Deprecated (they go in the next release): pass ``spec=``.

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
    frames : PairViews
        The view frames of both shapes; ``frames.note`` is shown under the titles.

    Notes
    -----
    The state is traits: set them, ``observe`` them or ``link`` them.

    ==================== =========================================================
    ``index``            1..k: position of the shown indicator from the ``end``
    ``end``              ``"stretch"`` (largest s first) or ``"shrink"`` (smallest)
    ``k``                2..max_k: the scale
    ``measure``          a name of :data:`mapwidget.measures.MEASURES`, or
                         ``"custom"`` (the analysis' own array or pair of
                         measures; re-solves the bases)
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
    ``pattern_size``     > 0: edge of a texture check, a fraction of the target's
                         radius (default 0.2)
    ``up``               ``"auto"``, ``"+x"`` … ``"-z"``, or a direction (3 numbers):
                         how the source stands; the target follows through the map
    ==================== =========================================================

    The views (what each paints: :mod:`mapwidget.viz.display`):

    ============== =====================================================
    ``indicators`` the paper's indicators: w∘T on M, w on N, one scale
    ``regions``    diagnosis regions on M in distinct colours, their
                   images on N in the same colours, a readout per region
    ``score``      the diagnosis score on M; on N the mean score of the
                   source vertices mapped to each vertex
    ``texture``    checks on N (its coordinates, tinted by position)
                   carried to M through the map, one colour per face
    ``error``      with ``t_true``: the true geodesic error on M (√area),
                   each vertex showing its nearest known vertex's error
    ============== =====================================================
    """

    def __init__(
        self,
        source,
        target=None,
        t=None,
        k=30,
        k_max=None,
        measure=None,
        width=400,
        height=360,
        cmap=DEFAULT_CMAP,
        *,
        spec=None,
        k_source=None,
        operator="area",
        diagnosis=None,
        t_true=None,
        mask=None,
        up=None,
        landmarks=(),
        cache=True,
        progress=None,
        normalize=None,
        hks_time=None,
        solver=None,
    ):
        MapModel.__init__(
            self,
            source,
            target,
            t,
            k,
            k_max,
            measure,
            spec=spec,
            k_source=k_source,
            operator=operator,
            diagnosis=diagnosis,
            t_true=t_true,
            mask=mask,
            up=up,
            landmarks=landmarks,
            cmap=cmap,
            cache=cache,
            progress=progress,
            normalize=normalize,
            hks_time=hks_time,
            solver=solver,
        )
        a = self.full
        # the 3D panes: pythreejs, or the live view where the renderer is "anywidget"
        self.live_view = self._make_live_view(2, (width, height))
        self.scene = PairScene(self, width, height) if self.live_view is None else None
        if self.scene is not None:
            self.source_view, self.target_view = self.scene.source_view, self.scene.target_view
        self.index_slider = w.IntSlider(
            value=self.index, min=1, max=self.analysis.k, description="indicator", continuous_update=False
        )
        self.prev_button = w.Button(description="◀", layout=w.Layout(width="36px"), tooltip="previous indicator")
        self.next_button = w.Button(description="▶", layout=w.Layout(width="36px"), tooltip="next indicator")
        self.end_buttons = w.ToggleButtons(
            options=[("stretch (largest s)", "stretch"), ("shrink (smallest s)", "shrink")], description="end"
        )
        self.k_slider = w.IntSlider(
            value=self.analysis.k, min=2, max=a.max_k, description="scale k", continuous_update=False
        )
        self.measure_menu = w.Dropdown(options=list(self.measures), value=self.measure, description="measure")
        self.operator_menu = w.Dropdown(options=list(OPERATORS), value=a.operator, description="operator")
        # four or five views in one row beside the controls
        self.view_buttons = w.ToggleButtons(
            options=list(self.views), description="view", style={"button_width": "84px"}
        )
        self.cmap_menu = w.Dropdown(options=list(dict.fromkeys((cmap,) + CMAPS)), value=cmap, description="colours")
        self.pattern_slider = pattern_slider(self.pattern_size)
        self.up_menu = up_menu(self.up)
        self.note = w.HTML()
        # "initial": the description is as wide as its text (the default width cut it off)
        wide = {"description_width": "initial"}
        self.global_view_box = w.Checkbox(description="global view (XYZ colour transfer)", style=wide)
        self.link_box = w.Checkbox(value=True, description="link cameras", style=wide)
        self.wireframe_box = w.Checkbox(description="wireframe", style=wide)
        self.add_landmark_button = w.Button(description="mark vertex", tooltip="add the picked vertex to the landmarks")
        self.clear_landmarks_button = w.Button(description="clear marks", tooltip="remove all landmarks")
        self.chart = ChartImage()
        self.sv_image = w.Image(format="png", layout=plot_layout())
        self.colorbar = ColorBar(width)
        self.readout = w.HTML()
        self.status = w.HTML()

        self.headings = [w.HTML(layout=w.Layout(width=f"{width}px")) for _ in range(2)]
        titles = w.HBox(self.headings)
        controls = w.VBox(
            [
                self.view_buttons,
                w.HBox([self.prev_button, self.index_slider, self.next_button]),
                self.end_buttons,
                self.k_slider,
                self.measure_menu,
                self.operator_menu,
                self.cmap_menu,
                self.pattern_slider,
                self.up_menu,
                w.HBox([self.global_view_box, self.link_box, self.wireframe_box]),
                w.HBox([self.add_landmark_button, self.clear_landmarks_button]),
                self.readout,
            ]
        )
        if self.scene is not None:
            self.children = [
                titles,
                self.note,
                self.scene.widget,
                self.colorbar,
                w.HBox([controls, self.sv_image]),
                self.status,
            ]
        else:  # the live view draws the headings, notes, bar, readout and chart itself
            controls.children = controls.children[:-1]
            self.children = [self.live_view, controls, self.status]
        for name, control in (
            ("index", self.index_slider),
            ("end", self.end_buttons),
            ("k", self.k_slider),
            ("measure", self.measure_menu),
            ("operator", self.operator_menu),
            ("view", self.view_buttons),
            ("cmap", self.cmap_menu),
            ("pattern_size", self.pattern_slider),
            ("global_view", self.global_view_box),
            ("linked", self.link_box),
            ("wireframe", self.wireframe_box),
        ):
            self._bind(name, control)
        self._bind_up(self.up_menu)
        self.prev_button.on_click(lambda _: self._step(-1))
        self.next_button.on_click(lambda _: self._step(+1))
        self.add_landmark_button.on_click(lambda _: self._mark_selected())
        self.clear_landmarks_button.on_click(lambda _: setattr(self, "landmarks", []))
        self._start()

    # -- construction from files ---------------------------------------------------
    @classmethod
    def from_files(cls, source_path, target_path, map_path, base=0, **kwargs):
        """Inspector for meshes and a map read from files (see :func:`mapwidget.load_map`)."""
        source, target = load_shape(source_path), load_shape(target_path)
        return cls(source, target, load_map(map_path, base=base, source=source, target=target), **kwargs)

    def __repr__(self):
        return f"<MapInspector {self.source.name or 'source'} -> {self.target.name or 'target'}, k={self.analysis.k}, {self.end} #{self.index}>"

    def _step(self, delta):
        self.index = int(np.clip(self.index + delta, 1, self.analysis.k))

    def _mark_selected(self):
        if self.selected_vertex is not None and self.selected_vertex not in self.landmarks:
            self.landmarks = [*self.landmarks, self.selected_vertex]

    # -- drawing -----------------------------------------------------------------------
    def _render(self, names):
        rescaled = bool(names & {"k", "measure", "operator"})
        if rescaled:
            # the sliders' ranges follow the analysis before their values follow the traits
            # (a slider clamps a value beyond its maximum)
            self.k_slider.max = self.full.max_k
            self.index_slider.max = self.analysis.k
        super()._render(names)
        if rescaled:
            # under hold_trait_notifications the index may have been shown first,
            # clamped by the slider's old maximum
            self._sync_control("index")

    def _draw(self, names):
        if self.scene is None:
            assert self.live_view is not None
            self.live_view.linked, self.live_view.wireframe = self.linked, self.wireframe
            if names - LIVE:
                self._draw_live(self.picture())
            return
        if "linked" in names:
            self.scene.link()
        if "wireframe" in names:
            self.scene.show_wireframe(self.wireframe)
        if not names - LIVE:
            return
        picture = self.picture()
        self.scene.draw(picture)
        for heading, pane in zip(self.headings, picture.panes):
            heading.value = heading_html(pane)
        self.note.value = notes_html(picture.notes)
        self.colorbar.show_bar(picture.bar)
        hint = "double-click the source to pick a vertex" if self.selected_vertex is None else ""
        self.readout.value = readout_html(picture.legend, picture.readout, hint)
        if picture.chart is not None:
            png = self.chart.render(picture.chart)
            if png is not getattr(self, "_chart_png", None):  # the same bytes: the chart did not change
                self.sv_image.value = self._chart_png = png

    def controls(self) -> list[dict]:
        """The controls the live view draws inside itself (marimo): the view, the end and the indicator."""
        return [
            {"name": "view", "label": "view", "options": [[v, v] for v in self.views], "value": self.view},
            {
                "name": "end",
                "label": "end",
                "options": [["stretch", "stretch"], ["shrink", "shrink"]],
                "value": self.end,
            },
            {"name": "index", "label": "indicator", "min": 1, "max": self.analysis.k, "value": self.index},
        ]

    # -- output ------------------------------------------------------------------------
    def page_title(self) -> str:
        """The title of the inspector's offline page."""
        return pair_title(self.source, self.target)
