"""CompareInspector: 2–4 maps of one pair side by side, under one colour scale."""

from __future__ import annotations

import html
from functools import partial

import ipywidgets as w
from traitlets import Unicode, validate

from ..config import overriding
from ..correspondence import Correspondence
from ..formats import as_shape
from ..spectrum import BasisStore
from .colors import DEFAULT_CMAP
from .display import DEFAULT_FUNCTIONS, VIEWS, Selection, Subject, offered_views, side_by_side
from .model import SelectionState, TextureState, UpState, one_of, up_from_trait, up_trait_value
from .paints import frames_of
from .picture import Picture
from .scene import PictureScene
from .widget import ColorBar, Inspector, notes_html, pattern_slider, readout_html, up_menu

__all__ = ["CompareModel", "CompareInspector"]


class CompareModel(SelectionState, TextureState, UpState):
    """The state of a comparison of 2–4 maps of one pair: a view, and the indicator shown in each map's analysis.

    Parameters
    ----------
    source, target : Shape-like
    maps : mapping of str to (n_source,) int array
        Two to four maps source → target, by name.
    k : int
        Scale of the analyses and diagnoses.
    up : str or 3 numbers, optional
        The source's up (:mod:`mapwidget.axes`); default the configured one.
        Each map lays the target beside it its own way
        (:func:`mapwidget.viz.camera.pair_views`).

    Attributes
    ----------
    names : list of str
    diagnoses : list of MapDiagnosis
        One per map; ``diagnoses[i].analysis`` is map i's analysis.
    frames : list of PairViews
        Per map, the view frames of source and target.
    """

    #: The views, from :data:`mapwidget.viz.display.VIEWS`.
    VIEWS = offered_views({"analysis", "diagnosis", "map"})

    view = Unicode("indicators").tag(sync=True)

    STATE: tuple[str, ...] = ("view", "index", "end", "cmap", "color_range", "pattern_size", "up")

    def __init__(self, source, target, maps, k=30, cmap=DEFAULT_CMAP, *, up=None):
        self._ready = False
        maps = dict(maps)
        if not 2 <= len(maps) <= 4:
            raise ValueError(f"CompareInspector shows 2 to 4 maps side by side, got {len(maps)}")
        source, target = as_shape(source, "source"), as_shape(target, "target")
        self.names = [str(n) for n in maps]
        store = BasisStore()  # the maps of one pair share its bases
        pairs = [Correspondence(source, target, t, store=store, name=f"map {n!r}") for n, t in maps.items()]
        with overriding(progress=False):
            self.diagnoses = [pair.diagnosis(k) for pair in pairs]
        self.k = k
        up = up_trait_value(up)
        self._frame_all(up)
        super().__init__(cmap=cmap, up=up)
        self._start_state()

    def _frame_all(self, up) -> None:
        # one source frame for every map (the first map's decides an "auto" up); each map
        # lays the target beside it its own way
        first = self.diagnoses[0]
        lead = frames_of(first.analysis, up=up_from_trait(up))
        self.frames = [lead] + [frames_of(d.analysis, up=lead.up) for d in self.diagnoses[1:]]

    def _consequences(self, name: str) -> None:
        if name == "up":
            self._frame_all(self.up)

    def _scale(self) -> int:
        return self.k

    @validate("view")
    def _valid_view(self, proposal):
        return one_of("view", proposal["value"], self.VIEWS)

    def picture(self, view: str | None = None, end: str | None = None, index: int | None = None) -> Picture:
        """Every map's picture of ``view`` side by side, one column per map, under one scale
        (:func:`mapwidget.viz.display.side_by_side`). ``view``, ``end`` and ``index`` default to the traits'."""
        view = self.view if view is None else one_of("view", view, self.VIEWS)
        end = self.end if end is None else one_of("end", end, ("stretch", "shrink"))
        index = self.index if index is None else int(index)
        lead = self.frames[0]
        pictures = []
        for n, (d, frames) in enumerate(zip(self.diagnoses, self.frames)):
            # one pattern on the target (in the first map's frame of it), carried to the source by each map
            subject = Subject(
                d.source,
                d.target,
                d.map,
                frames,
                d.analysis,
                partial(self.diagnoses.__getitem__, n),
                pattern_frame=lead[1],
            )
            position = index - 1 if end == "stretch" else d.analysis.k - index
            selection = Selection(
                position=position, cmap=self.cmap, color_range=self.color_range, pattern_size=self.pattern_size
            )
            pictures.append(VIEWS[view].picture(subject, selection))
        titles = {p.title for p in pictures}
        # the maps' titles differ where each names its own indicator: name the position they share
        title = titles.pop() if len(titles) == 1 else f"{end}: #{index} of each map"
        return side_by_side(self.names, pictures, VIEWS[view], Selection(color_range=self.color_range), title)

    def menu(self, n_functions: int = DEFAULT_FUNCTIONS) -> list[dict]:
        """The pictures an offline page offers (:meth:`picture` arguments): each view, and a view of a
        function at ``n_functions`` positions from each end."""
        r = min(int(n_functions), self.k)
        entries: list[dict] = []
        for name in self.VIEWS:
            if VIEWS[name].by_position:
                entries += [
                    {"view": name, "end": end, "index": i} for end in ("stretch", "shrink") for i in range(1, r + 1)
                ]
            else:
                entries.append({"view": name})
        return entries

    def current_values(self):
        """Per map, the (source, target) values of the current view (None where it paints colours)."""
        pic = self.picture()
        return [
            None
            if pic.pane(f"source-{i}").values is None
            else (pic.pane(f"source-{i}").values, pic.pane(f"target-{i}").values)
            for i in range(len(self.names))
        ]


class CompareInspector(CompareModel, Inspector, w.VBox):
    """2–4 maps of one pair side by side, under one colour scale (issue #11).

    Each column is one map: its source on top, the target below. The views:
    ``indicators`` (indicator i of each map's own analysis: ``w∘T`` or, at the
    shrink end, ``Φ_M U``, and ``w``, as :mod:`mapwidget.viz.display` says),
    ``score`` (each map's diagnosis score on the source; the target shows the
    mean score of the vertices mapped there) and ``regions`` (problem regions
    and their images), and ``texture`` (checks on the target carried to the
    source by each map, :func:`mapwidget.viz.paints.texture_paint`). One
    colour range covers every column.

    Parameters
    ----------
    source, target : Shape-like
    maps : mapping of str to (n_source,) int array
        Two to four maps source → target, by name.
    k : int
        Scale of the analyses and diagnoses.
    width, height : int
        Size of each canvas.
    up : str or 3 numbers, optional
        The source's up (:mod:`mapwidget.axes`); default the configured one.
        Each map lays the target beside it (:func:`mapwidget.viz.camera.pair_views`).

    Notes
    -----
    The state is traits:

    ================ ====================================================
    ``view``         one of :attr:`VIEWS`
    ``index``        1..k: indicator position from the ``end``
    ``end``          ``"stretch"`` or ``"shrink"``
    ``cmap``         colour map of the indicator view
    ``color_range``  None (automatic, shared) or ``(low, high)``
    ``pattern_size`` > 0: edge of a texture check, a fraction of the target's
                     radius (:data:`mapwidget.viz.paints.PATTERN_SIZE`)
    ``up``           ``"auto"``, ``"+x"`` … ``"-z"`` or a direction: how the source stands
    ================ ====================================================
    """

    def __init__(self, source, target, maps, k=30, width=260, height=220, cmap=DEFAULT_CMAP, *, up=None):
        CompareModel.__init__(self, source, target, maps, k, cmap, up=up)
        # the 3D panes: pythreejs, or the live view where the renderer is "anywidget"
        self.live_view = self._make_live_view(2 * len(self.names), (width, height))
        self.scene = PictureScene(width, height) if self.live_view is None else None
        views = [] if self.scene is None else self.scene.show(self.picture())
        #: Per map, the views of its source and its target (pythreejs).
        self.source_views, self.target_views = views[0::2], views[1::2]
        self.view_buttons = w.ToggleButtons(options=list(self.VIEWS), description="view")
        self.index_slider = w.IntSlider(value=1, min=1, max=k, description="indicator", continuous_update=False)
        self.end_buttons = w.ToggleButtons(options=["stretch", "shrink"], description="end")
        self.pattern_slider = pattern_slider(self.pattern_size)
        self.up_menu = up_menu(self.up)
        self.colorbar = ColorBar(min(2 * width, 520))
        self.readouts = [w.HTML(layout=w.Layout(width=f"{width}px")) for _ in self.names]
        self.notes = [w.HTML(layout=w.Layout(width=f"{width}px")) for _ in self.names]
        self.status = w.HTML()
        columns = [
            w.VBox([w.HTML(f"<b>{html.escape(name)}</b>"), note, sv.renderer, tv.renderer, readout])
            for name, note, sv, tv, readout in zip(
                self.names, self.notes, self.source_views, self.target_views, self.readouts
            )
        ]
        # the live view draws the columns, notes, readouts and bar itself
        shown = [w.HBox(columns), self.colorbar] if self.live_view is None else [self.live_view]
        self.children = [
            *shown,
            w.HBox([self.view_buttons, self.end_buttons]),
            self.index_slider,
            self.pattern_slider,
            self.up_menu,
            self.status,
        ]
        self._bind("view", self.view_buttons)
        self._bind("index", self.index_slider)
        self._bind("end", self.end_buttons)
        self._bind("pattern_size", self.pattern_slider)
        self._bind_up(self.up_menu)
        self._start()

    def __repr__(self):
        return f"<CompareInspector {len(self.names)} maps: {', '.join(self.names)}; {self.view}>"

    def page_title(self) -> str:
        """The title of the inspector's offline page."""
        first = self.diagnoses[0]
        return f"{len(self.names)} maps of {first.source.name or 'source'} -> {first.target.name or 'target'}"

    def controls(self) -> list[dict]:
        """The controls the live view draws inside itself (marimo): the view, the end and the indicator."""
        return [
            {"name": "view", "label": "view", "options": [[v, v] for v in self.VIEWS], "value": self.view},
            {
                "name": "end",
                "label": "end",
                "options": [["stretch", "stretch"], ["shrink", "shrink"]],
                "value": self.end,
            },
            {"name": "index", "label": "indicator", "min": 1, "max": self.k, "value": self.index},
        ]

    def _draw(self, names):
        picture = self.picture()
        if self.scene is None:
            self._draw_live(picture)
            return
        self.scene.show(picture)
        self.colorbar.show_bar(picture.bar)
        for column, note, readout in zip(picture.columns, self.notes, self.readouts):
            note.value = notes_html(column.notes)
            readout.value = readout_html(column.legend, column.readout)
