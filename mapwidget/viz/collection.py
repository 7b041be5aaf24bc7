"""CollectionInspector: the functions a whole collection of maps distorts most (paper §5.1)."""

from __future__ import annotations

import ipywidgets as w
from traitlets import Int, TraitError, Unicode, validate

from ..analysis import CollectionAnalysis
from ..correspondence import analyze_collection
from .camera import PairViews
from .colors import DEFAULT_CMAP
from .display import VIEWS, Selection, Subject, offered_views
from .model import ColourState, TextureState, UpState, one_of, up_from_trait, up_trait_value
from .paints import frames_of
from .picture import Picture
from .plot import ChartImage
from .scene import PictureScene
from .widget import CMAPS, ColorBar, Inspector, notes_html, pattern_slider, plot_layout, readout_html, up_menu

__all__ = ["CollectionModel", "CollectionInspector"]


class CollectionModel(ColourState, TextureState, UpState):
    """The state of an inspector of a collection: the joint function shown and the map shown with it.

    Parameters
    ----------
    sources : sequence of Shape-like, or a CollectionAnalysis
    target : Shape-like, optional
    maps : sequence of int arrays, optional
    k : int
    up : str or 3 numbers, optional
        The target's up (:mod:`mapwidget.axes`); default the configured one.
        Each source is laid beside it by its map
        (:func:`mapwidget.viz.camera.pair_views` with ``anchor="target"``).
    **analysis_kwargs
        Passed to :func:`mapwidget.analyze_collection`.
    """

    #: ``"joint"``: a joint function and its pull-back; ``"texture"``: checks on
    #: the target carried to the source shown by its map (:data:`mapwidget.viz.display.VIEWS`).
    VIEWS = offered_views({"collection", "map"})

    function = Int(1).tag(sync=True)
    map_index = Int(None, allow_none=True).tag(sync=True)
    view = Unicode("joint").tag(sync=True)

    STATE: tuple[str, ...] = ("function", "map_index", "cmap", "color_range", "view", "pattern_size", "up")

    def frames(self, i: int) -> PairViews:
        """View frames of source ``i`` and the target: the target on ``up``, the source laid
        beside it by map ``i`` (each made once per ``up``)."""
        if i not in self._frames:
            c = self.collection
            self._frames[i] = frames_of(c.analyses[i], up=self._target_up, anchor="target")
        return self._frames[i]

    def __init__(self, sources, target=None, maps=None, k=30, cmap=DEFAULT_CMAP, *, up=None, **analysis_kwargs):
        self._ready = False
        if isinstance(sources, CollectionAnalysis):
            self.collection = sources
        else:
            if target is None or maps is None:
                raise TypeError(
                    "CollectionInspector(sources, target, maps, ...) needs the target and the maps, or a CollectionAnalysis"
                )
            self.collection = analyze_collection(sources, target, maps, k=k, **analysis_kwargs)
        up = up_trait_value(up)
        self._frame_target(up)
        super().__init__(cmap=cmap, up=up)
        self._start_state()

    def _frame_target(self, up) -> None:
        # the target stands on `up`; each source is laid beside it by its map, on first use
        self._frames: dict[int, PairViews] = {}
        self._target_up = up_from_trait(up)

    def _consequences(self, name: str) -> None:
        if name == "up":
            self._frame_target(self.up)

    @validate("function")
    def _valid_function(self, proposal):
        v, k = proposal["value"], self.collection.k
        if not 1 <= v <= k:
            raise TraitError(f"function must be in 1..{k} (the collection's k); got {v}")
        return v

    @validate("view")
    def _valid_view(self, proposal):
        return one_of("view", proposal["value"], self.VIEWS)

    @validate("map_index")
    def _valid_map(self, proposal):
        v, n = proposal["value"], self.collection.n_maps
        if v is not None and not 0 <= v < n:
            raise TraitError(f"map_index must be None (the most distorting map) or in 0..{n - 1}; got {v}")
        return v

    @property
    def selected_map(self) -> int:
        """The map shown: ``map_index``, or the one that distorts the function most."""
        j = self.function - 1
        return self.collection.most_distorting(j) if self.map_index is None else self.map_index

    def picture(self, view: str | None = None, function: int | None = None, map_index: int | None = None) -> Picture:
        """Joint function ``w_j`` on the target and ``w_j ∘ T_i`` on the source shown, or (the
        texture view) the target's checks carried to it; ``view``, ``function`` (1-based) and
        ``map_index`` default to the traits' (a ``map_index`` of None: the most distorting map)."""
        view = self.view if view is None else one_of("view", view, self.VIEWS)
        c = self.collection
        j = self.function - 1 if function is None else int(function) - 1
        chosen = self.map_index if function is None and map_index is None else map_index
        i = c.most_distorting(j) if chosen is None else int(chosen)
        subject = Subject(
            c.sources[i], c.target, c.maps[i], self.frames(i), collection=c, map_index=i, roles=(f"map {i}", "target")
        )
        selection = Selection(position=j, cmap=self.cmap, color_range=self.color_range, pattern_size=self.pattern_size)
        return VIEWS[view].picture(subject, selection)

    def menu(self, n_functions: int = 10) -> list[dict]:
        """The pictures an offline page offers (:meth:`picture` arguments): the first ``n_functions``
        functions, each on the map shown with it, and the other views of each map shown."""
        c = self.collection
        functions = list(dict.fromkeys([*range(1, min(int(n_functions), c.k) + 1), self.function]))
        shown = [self.map_index if self.map_index is not None else c.most_distorting(f - 1) for f in functions]
        entries: list[dict] = []
        for name in self.VIEWS:
            if VIEWS[name].by_position:
                entries += [{"view": name, "function": f, "map_index": self.map_index} for f in functions]
            else:
                entries += [{"view": name, "map_index": i} for i in sorted(set(shown))]
        return entries


class CollectionInspector(CollectionModel, Inspector, w.VBox):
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
    up : str, optional
        The target's up axis; default detected (with the first map's evidence).
        Each source is turned into the target's frame by its map
        (:func:`mapwidget.viz.camera.pair_views` with ``anchor="target"``).
    **analysis_kwargs
        Passed to :func:`mapwidget.analyze_collection`.

    Notes
    -----
    The state is traits:

    ================ ====================================================
    ``function``     1..k: the joint function shown
    ``map_index``    None (the map that distorts it most) or a map's number
    ``cmap``         any matplotlib colour map name
    ``color_range``  None (automatic, shared) or ``(low, high)``
    ``view``         ``"joint"`` or ``"texture"`` (the target's checks carried
                     to the source shown)
    ``pattern_size`` > 0: edge of a texture check, a fraction of the target's radius
    ================ ====================================================
    """

    def __init__(
        self,
        sources,
        target=None,
        maps=None,
        k=30,
        width=400,
        height=360,
        cmap=DEFAULT_CMAP,
        *,
        up=None,
        **analysis_kwargs,
    ):
        CollectionModel.__init__(self, sources, target, maps, k, cmap, up=up, **analysis_kwargs)
        c = self.collection
        # the 3D panes: pythreejs, or the live view where the renderer is "anywidget"
        self.live_view = self._make_live_view(2, (width, height))
        self.scene = PictureScene(width, height) if self.live_view is None else None
        if self.scene is not None:
            self.target_view = self.scene.view(self.picture().pane("target"))
        self.function_slider = w.IntSlider(value=1, min=1, max=c.k, description="function", continuous_update=False)
        names = [(f"{i}: {s.name or 'source'}", i) for i, s in enumerate(c.sources)]
        self.map_menu = w.Dropdown(options=[("most distorting", -1)] + names, value=-1, description="source")
        self.cmap_menu = w.Dropdown(options=list(dict.fromkeys((cmap,) + CMAPS)), value=cmap, description="colours")
        self.view_buttons = w.ToggleButtons(options=list(self.VIEWS), description="view")
        self.pattern_slider = pattern_slider(self.pattern_size)
        self.up_menu = up_menu(self.up)
        self.note = w.HTML()
        self.source_box = w.Box()
        self.chart = ChartImage()
        self.bars = w.Image(format="png", layout=plot_layout())
        self.colorbar = ColorBar(width)
        self.readout = w.HTML()
        self.status = w.HTML()
        controls = [self.view_buttons, self.function_slider, self.map_menu, self.cmap_menu, self.pattern_slider]
        if self.scene is not None:
            self.children = [
                self.note,
                w.HBox([self.source_box, self.target_view.renderer]),
                self.colorbar,
                w.HBox([w.VBox([*controls, self.up_menu, self.readout]), self.bars]),
                self.status,
            ]
        else:  # the live view draws the notes, bar, readout and chart itself
            self.children = [self.live_view, w.VBox([*controls, self.up_menu]), self.status]
        self._bind("function", self.function_slider)
        self._bind(
            "map_index",
            self.map_menu,
            to_control=lambda v: -1 if v is None else v,
            from_control=lambda v: None if v == -1 else int(v),
        )
        self._bind("cmap", self.cmap_menu)
        self._bind("view", self.view_buttons)
        self._bind("pattern_size", self.pattern_slider)
        self._bind_up(self.up_menu)
        self._start()

    def __repr__(self):
        c = self.collection
        return (
            f"<CollectionInspector {c.n_maps} maps -> {c.target.name or 'target'}, k={c.k}, function #{self.function}>"
        )

    def source_view(self, i):
        """The pythreejs view of source ``i`` (made on first use)."""
        assert self.scene is not None, "the live view draws every source (this inspector has no pythreejs views)"
        return self.scene.view(self.picture(map_index=i, function=self.function).pane("source"))

    def controls(self) -> list[dict]:
        """The controls the live view draws inside itself (marimo): the view, the function and the map shown."""
        c = self.collection
        maps = [[None, "most distorting"]] + [[i, f"{i}: {s.name or 'source'}"] for i, s in enumerate(c.sources)]
        return [
            {"name": "view", "label": "view", "options": [[v, v] for v in self.VIEWS], "value": self.view},
            {"name": "function", "label": "function", "min": 1, "max": c.k, "value": self.function},
            {"name": "map_index", "label": "source", "options": maps, "value": self.map_index},
        ]

    def page_title(self) -> str:
        """The title of the inspector's offline page."""
        c = self.collection
        return f"{c.n_maps} maps -> {c.target.name or 'target'}"

    def _draw(self, names):
        picture = self.picture()
        if self.scene is None:
            self._draw_live(picture)
            return
        source, target = self.scene.show(picture)
        self.target_view = target
        self.source_box.children = (source.renderer,)
        self.note.value = notes_html(picture.notes)
        self.colorbar.show_bar(picture.bar)
        self.readout.value = readout_html(picture.legend, picture.readout)
        if picture.chart is not None:
            png = self.chart.render(picture.chart)
            if png is not getattr(self, "_chart_png", None):  # the same bytes: the chart did not change
                self.bars.value = self._chart_png = png
