"""What a picture shows, frozen: the one description that every renderer draws.

A view of an inspector's state (:data:`mapwidget.viz.display.VIEWS`) composes
one :class:`Picture`: its panes (each a shape in its view frame, with its
colours, role and label), the colour bar, the notes the frames need, the
readout, the chart (the singular values, or a collection's per-map norms) and
the marked points. The renderers only draw it: matplotlib
(:mod:`mapwidget.viz.mpl`), pythreejs (:mod:`mapwidget.viz.scene`) and the
offline page (:mod:`mapwidget.viz.html`, whose viewer draws a list of
pictures). What a picture says is therefore said the same way everywhere.

A :class:`Paint` is the part of a picture a view's colouring rule gives:
values on the source and the target under one colour scale, or colours.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..shape import Shape
from .colors import DEFAULT_CMAP, POINT_PALETTE, to_rgb

__all__ = ["Paint", "Pane", "Bar", "Chart", "Column", "Picture", "mark_colours"]


@dataclass(frozen=True)
class Paint:
    """What one view paints: per-vertex values under a colour map, or RGB directly.

    Attributes
    ----------
    source, target : (n,) ndarray or None
        Values on M and on N (None where the view paints RGB).
    source_rgb, target_rgb : (n, 3) float32 ndarray or None
        Colours on M and on N for categorical views (regions, global).
    cmap : str or None
    range : (float, float) or None
        The one colour range of both shapes.
    source_label, target_label : str
        What each shape shows (plain text, names not escaped).
    bar_label : str
        What the colour bar says.
    source_face_rgb, target_face_rgb : (n_faces, 3) ndarray or None
        One colour per face (a pattern whose edges must stay sharp).
    """

    source: np.ndarray | None
    target: np.ndarray | None
    source_rgb: np.ndarray | None = None
    target_rgb: np.ndarray | None = None
    cmap: str | None = None
    range: tuple[float, float] | None = None
    source_label: str = ""
    target_label: str = ""
    bar_label: str = ""
    source_face_rgb: np.ndarray | None = None
    target_face_rgb: np.ndarray | None = None

    def colors(self) -> tuple[np.ndarray, np.ndarray]:
        """``(source_rgb, target_rgb)``, (n, 3) float32 in [0, 1]."""
        return self._vertex_rgb("source"), self._vertex_rgb("target")

    @property
    def faceted(self) -> bool:
        """True when the paint is per face (a pattern whose edges must stay sharp)."""
        return self.source_face_rgb is not None and self.target_face_rgb is not None

    def side_colors(self, side: str) -> tuple[np.ndarray, bool]:
        """``(rgb, per_face)`` of one side, ``"source"`` or ``"target"``.

        ``rgb`` is (n_faces, 3) when the paint is :attr:`faceted` (``per_face``
        True), otherwise (n_vertices, 3), float in [0, 1].
        """
        if side not in ("source", "target"):
            raise ValueError(f"side must be 'source' or 'target', got {side!r}")
        faces = self.source_face_rgb if side == "source" else self.target_face_rgb
        if faces is not None and self.faceted:  # faces is not None: for the type checker
            return faces, True
        return self._vertex_rgb(side), False

    def side(self, side: str) -> dict:
        """One side's fields as :class:`Pane` takes them (``values``, ``rgb``, ``face_rgb``, ``label``)."""
        if side not in ("source", "target"):
            raise ValueError(f"side must be 'source' or 'target', got {side!r}")
        first = side == "source"
        faceted = self.source_face_rgb is not None and self.target_face_rgb is not None
        return {
            "values": self.source if first else self.target,
            "rgb": self.source_rgb if first else self.target_rgb,
            "face_rgb": (self.source_face_rgb if first else self.target_face_rgb) if faceted else None,
            "label": self.source_label if first else self.target_label,
            "cmap": self.cmap,
            "range": self.range,
        }

    def _vertex_rgb(self, side):
        values, rgb = (self.source, self.source_rgb) if side == "source" else (self.target, self.target_rgb)
        if rgb is not None:
            return rgb
        assert values is not None and self.range is not None
        return to_rgb(values, *self.range, self.cmap or DEFAULT_CMAP)


def mark_colours(n: int) -> np.ndarray:
    """``(n, 3)`` colours of ``n`` marked points, in :data:`mapwidget.viz.colors.POINT_PALETTE` order."""
    return POINT_PALETTE[np.arange(int(n)) % len(POINT_PALETTE)]


@dataclass(frozen=True, eq=False)
class Pane:
    """One shape of a picture.

    Attributes
    ----------
    id : str
        Names the pane across the pictures of one inspector (``"source"``, ``"target-1"``).
    role : str
        What the shape is in the picture ("source M", "target N", "a: source").
    shape : Shape
    frame : (3, 3) ndarray
        Its view frame (:func:`mapwidget.viz.camera.pair_views`).
    label : str
        What it shows ("w1∘T"); plain text.
    values : (n_vertices,) ndarray or None
        Per-vertex values, coloured under ``cmap`` over ``range``.
    rgb : (n_vertices, 3) ndarray or None
        Colours, where the view paints them directly.
    face_rgb : (n_faces, 3) ndarray or None
        One colour per face, drawn instead of the vertex colours where a renderer can.
    cmap, range : str, (float, float)
        The pane's colour scale (the picture's bar, where it has one).
    marks : (m,) int ndarray
        Marked vertices (landmarks, or their images), each in ``mark_rgb``.
    mark_rgb : (m, 3) ndarray
    picked : int or None
        The picked vertex (or its image), drawn as a marker.
    pickable : bool
        A double click on it picks a source vertex.
    camera : str or None
        The id of the pane whose camera it takes in a static figure (a target the
        map laid on its source is seen from the source's side); None: its own.
    """

    id: str
    role: str
    shape: Shape
    frame: np.ndarray
    label: str = ""
    values: np.ndarray | None = None
    rgb: np.ndarray | None = None
    face_rgb: np.ndarray | None = None
    cmap: str | None = None
    range: tuple[float, float] | None = None
    marks: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    mark_rgb: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), dtype=np.float32))
    picked: int | None = None
    pickable: bool = False
    camera: str | None = None

    @property
    def title(self) -> str:
        """The role and, when it has one, the shape's name: "source M (cat0)"."""
        return f"{self.role} ({self.shape.name})" if self.shape.name else self.role

    @cached_property
    def vertex_rgb(self) -> np.ndarray:
        """``(n_vertices, 3)`` float32 colours in [0, 1]: ``rgb``, or ``values`` under the scale."""
        if self.rgb is not None:
            return np.asarray(self.rgb, dtype=np.float32)
        if self.values is None or self.range is None:
            raise ValueError(f"pane {self.id!r} has neither colours nor values with a range")
        return to_rgb(self.values, *self.range, self.cmap or DEFAULT_CMAP)


@dataclass(frozen=True)
class Bar:
    """The colour bar: its label, and its colour map and range where the picture has a scale."""

    label: str
    cmap: str | None = None
    range: tuple[float, float] | None = None

    @property
    def scaled(self) -> bool:
        """True when there is a scale to draw (categorical colours have a label only)."""
        return self.cmap is not None and self.range is not None


@dataclass(frozen=True, eq=False)
class Chart:
    """The plot beside the shapes.

    Attributes
    ----------
    kind : {"singular values", "bars"}
        The singular values s_i against i (stretch and shrink in the theme's
        colours, a line at 1), or one bar per map.
    values : (n,) ndarray
    selected : int or None
        0-based: the singular value or the bar marked.
    title : str
    xlabel, ylabel : str
    """

    kind: str
    values: np.ndarray
    selected: int | None = None
    title: str = ""
    xlabel: str = "index i"
    ylabel: str = "singular value s_i"


@dataclass(frozen=True)
class Column:
    """Panes that belong to one map of a side-by-side picture: its name, its notes and its readout."""

    name: str
    panes: tuple[str, ...]
    notes: tuple[str, ...] = ()
    readout: tuple[str, ...] = ()
    legend: tuple[tuple[str, np.ndarray], ...] = ()


@dataclass(frozen=True, eq=False)
class Picture:
    """One view of a state, as every renderer draws it (see :mod:`mapwidget.viz.picture`).

    Attributes
    ----------
    title : str
        What the picture shows, one line ("stretch: #1, s = 1.327"): the offline page lists
        its pictures by title.
    view : str
        The view it is of (a name of :data:`mapwidget.viz.display.VIEWS`, or ``"global"``).
    panes : tuple of Pane
    bar : Bar
    notes : tuple of str
        What the frames need said (a guessed up, a mirrored map; :class:`~mapwidget.viz.camera.PairViews`).
    readout : tuple of str
        Plain-text lines about the shown values (and the picked vertex).
    chart : Chart or None
    columns : tuple of Column
        For side-by-side maps: which panes form each map's column (source above
        target), with its own notes and readout. Empty: the panes stand in one row.
    lines : bool
        Join each marked point to its image across the panes (static figures).
    computed : frozenset of str
        What the picture had to compute (of ``"analysis"``, ``"diagnosis"``,
        ``"map"``, ``"truth"``, ``"collection"``): a view asks for nothing else.
    group : str
        Where the offline page's menu lists it ("indicators", "views", ...).
    legend : tuple of (str, (3,) ndarray)
        Categorical colours and what each means (a region per line, in its colour).
    """

    title: str
    view: str
    panes: tuple[Pane, ...]
    bar: Bar
    notes: tuple[str, ...] = ()
    readout: tuple[str, ...] = ()
    chart: Chart | None = None
    columns: tuple[Column, ...] = ()
    lines: bool = False
    computed: frozenset[str] = frozenset()
    group: str = "views"
    legend: tuple[tuple[str, np.ndarray], ...] = ()

    def pane(self, id: str) -> Pane:
        """The pane called ``id``, or a KeyError naming the panes there are."""
        for p in self.panes:
            if p.id == id:
                return p
        raise KeyError(f"no pane {id!r} in this picture; its panes are {', '.join(p.id for p in self.panes)}")

    @property
    def texts(self) -> tuple[str, ...]:
        """Every text the picture shows: title, pane titles and labels, bar label, notes, readout, chart title."""
        columns = [t for c in self.columns for t in (c.name, *c.notes, *(x for x, _ in c.legend), *c.readout)]
        panes = [t for p in self.panes for t in (p.title, p.label)]
        chart = [self.chart.title] if self.chart is not None else []
        legend = [text for text, _ in self.legend]
        return tuple(
            t for t in (self.title, *panes, self.bar.label, *self.notes, *legend, *self.readout, *columns, *chart) if t
        )
