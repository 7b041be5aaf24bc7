"""What each view shows: the one registry of views, each composing its :class:`~mapwidget.viz.picture.Picture`.

A view is one entry of :data:`VIEWS`: its name (the inspectors' ``view``
trait), what it needs (an analysis, a diagnosis, a point map, a ground truth,
a collection) and the one function that composes its picture of a
:class:`Subject` (a map, its analysis and frames) in a :class:`Selection`
(the inspector's state): the paint (:mod:`mapwidget.viz.paints`), the titles,
the colour bar, the readout and the chart all come from there. Every
inspector, page and figure asks this registry, and nothing else branches on a
view's name.

Adding a view is one entry here and its picture function; the inspectors
offer it where its ``needs`` are at hand (:func:`offered_views`), and every
renderer draws its picture.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..analysis import CollectionAnalysis, MapAnalysis
from ..diagnosis import MapDiagnosis
from ..shape import Shape
from .camera import PairViews
from .colors import DEFAULT_CMAP, REGION_PALETTE, shared_range
from .paints import (
    PATTERN_SIZE,
    error_paint,
    global_paint,
    indicator_paint,
    indicator_position,
    joint_paint,
    regions_paint,
    score_paint,
    score_range,
    texture_paint,
)
from .picture import Bar, Chart, Column, Paint, Pane, Picture, mark_colours
from .theme import THEME

__all__ = [
    "Subject",
    "Selection",
    "View",
    "VIEWS",
    "offered_views",
    "side_by_side",
    "sv_title",
    "menu_positions",
    "DEFAULT_FUNCTIONS",
]


@dataclass(frozen=True)
class Subject:
    """What a view pictures: one map, its analysis at the shown scale, its frames and the rest on demand.

    Attributes
    ----------
    source, target : Shape
    map : (n_source,) int ndarray or None
    frames : PairViews
        The view frames of source and target.
    analysis : MapAnalysis or None
        None for a collection's map (its joint functions come from ``collection``).
    diagnosis : callable or None
        Returns the map's :class:`~mapwidget.diagnosis.MapDiagnosis` (made on first use by its owner).
    truth : (errors, known) or None
        The true error per source vertex and how many vertices are known (the ``error`` view).
    collection : CollectionAnalysis or None
    map_index : int
        Which of the collection's maps this is.
    roles : (str, str)
        What the two shapes are called in the picture.
    pattern_frame : (3, 3) ndarray or None
        The target frame the texture's checks lie in (default ``frames[1]``): maps
        compared side by side carry one pattern.
    pickable : bool
        A double click on the source picks a vertex (the MapInspector's).
    """

    source: Shape
    target: Shape
    map: np.ndarray | None
    frames: PairViews
    analysis: MapAnalysis | None = None
    diagnosis: Callable[[], MapDiagnosis] | None = None
    truth: tuple[np.ndarray, int] | None = None
    collection: CollectionAnalysis | None = None
    map_index: int = 0
    roles: tuple[str, str] = ("source M", "target N")
    pattern_frame: np.ndarray | None = None
    pickable: bool = False


@dataclass(frozen=True)
class Selection:
    """The state a picture shows: which function, its colours, and what is marked.

    Attributes
    ----------
    position : int
        0-based indicator (or joint function) position.
    cmap : str
    color_range : (float, float) or None
        A fixed range of the value views that take one (:attr:`View.fixed_range`).
    global_view : bool
        The indicators view shows the XYZ colour transfer instead.
    pattern_size : float
        Edge of a texture check (:data:`mapwidget.viz.paints.PATTERN_SIZE`).
    picked : int or None
        The picked source vertex.
    landmarks : tuple of int
        Marked source vertices.
    lines : bool
        Static figures join the marks to their images.
    """

    position: int = 0
    cmap: str = DEFAULT_CMAP
    color_range: tuple[float, float] | None = None
    global_view: bool = False
    pattern_size: float = PATTERN_SIZE
    picked: int | None = None
    landmarks: tuple[int, ...] = ()
    lines: bool = False


@dataclass(frozen=True)
class View:
    """One view: its name (the ``view`` trait's value), its label, what it needs and how it is pictured.

    ``picture(subject, selection)`` composes the :class:`~mapwidget.viz.picture.Picture`.
    A view is offered where its ``needs`` (of ``"analysis"``, ``"diagnosis"``,
    ``"map"``, ``"truth"``, ``"collection"``) are all at hand. ``measures`` names
    what its colour scale measures, and ``joint_range`` gives the one range of
    several maps' pictures shown side by side (None: categorical colours, or one
    pattern, need none). ``by_position``: the picture shows one function of many
    (``Selection.position``), so a page offers several; ``variants``: other
    selections a page offers, each with what it needs (the indicators' global view).
    """

    name: str
    label: str
    needs: frozenset[str]
    picture: Callable[[Subject, Selection], Picture] = field(repr=False)
    measures: str = ""
    joint_range: Callable[[Sequence[Picture], Selection], tuple[float, float]] | None = field(default=None, repr=False)
    by_position: bool = False
    variants: tuple[tuple[frozenset[str], dict], ...] = ()


def sv_title(analysis: MapAnalysis) -> str:
    """What each k of an analysis is, for the singular-value chart's title."""
    return f"singular values at scale k = {analysis.k}\n(bases: {analysis.k} functions on N, {analysis.k_source} on M)"


def _chart(s: Subject, selected: int | None) -> Chart | None:
    """The subject's chart: a collection's per-map norms of the shown function, else the singular values."""
    if s.collection is not None:
        c, j = s.collection, 0 if selected is None else selected
        return Chart(
            "bars",
            c.block_norms[:, j],
            s.map_index,
            "how much each map distorts this function",
            xlabel="map i",
            ylabel=f"‖C_i V_{j + 1}‖",
        )
    if s.analysis is None:
        return None
    return Chart("singular values", s.analysis.singular_values, selected, sv_title(s.analysis))


def _picture(
    s: Subject,
    sel: Selection,
    paint: Paint,
    *,
    title: str,
    view: str,
    readout: Sequence[str] = (),
    selected: int | None = None,
    computed: Sequence[str] = (),
    group: str = "views",
    legend: Sequence[tuple[str, np.ndarray]] = (),
) -> Picture:
    """A map's picture: the paint on its two panes, with the marks, the frames' notes and the chart."""
    marks = np.asarray(sel.landmarks, dtype=np.int64)
    rgb = mark_colours(marks.size)
    picked = sel.picked
    sides = []
    for n, (side, role, shape) in enumerate((("source", s.roles[0], s.source), ("target", s.roles[1], s.target))):
        on_target = n == 1
        if on_target and s.map is None:  # the images of marked points need the point map
            shown, at = np.zeros(0, dtype=np.int64), None
        elif on_target:
            assert s.map is not None
            shown, at = s.map[marks], None if picked is None else int(s.map[picked])
        else:
            shown, at = marks, picked
        sides.append(
            Pane(
                side,
                role,
                shape,
                s.frames[n],
                **paint.side(side),
                marks=shown,
                mark_rgb=rgb[: shown.size],
                picked=at,
                pickable=s.pickable and not on_target,
                # a target the map laid on its source is seen from the source's side
                camera="source" if on_target and s.frames.turned else None,
            )
        )
    return Picture(
        title,
        view,
        tuple(sides),
        Bar(paint.bar_label, paint.cmap, paint.range),
        notes=tuple(s.frames.notes),
        readout=tuple(readout),
        chart=_chart(s, selected),
        lines=sel.lines,
        computed=frozenset(computed),
        group=group,
        legend=tuple(legend),
    )


def _picked_line(s: Subject, sel: Selection, value: np.ndarray | None = None) -> list[str]:
    """Where the picked vertex goes, the shown function's value there, and the local area ratio."""
    x = sel.picked
    if x is None:
        return []
    if s.map is None:
        return [f"vertex x = {x} on M (no point map: T(x) is not known)"]
    y = int(s.map[x])
    lines = [f"vertex x = {x} on M → T(x) = {y} on N"]
    if value is not None:
        lines.append(f"w∘T(x) = w(T(x)) = {value[y]:.4g}")
    if s.analysis is not None:
        ratio = s.analysis.source_basis.mass[x] / s.analysis.target_basis.mass[y]
        lines.append(f"local area ratio μ_M(x)/μ_N(T(x)) = {ratio:.3g}")
    return lines


def _orientation_line(orientation) -> str:
    return f"{100 * orientation.reversed_fraction:.0f}% of triangles reversed: {THEME.verdicts[orientation.verdict]}"


# -- the views ----------------------------------------------------------------------------------
def _indicators(s: Subject, sel: Selection) -> Picture:
    a = s.analysis
    assert a is not None
    j = sel.position
    if sel.global_view:
        return _picture(
            s,
            sel,
            global_paint(a),
            title="global view (XYZ colour transfer)",
            view="global",
            readout=_picked_line(s, sel),
            selected=j,
            computed=("analysis", "map"),
        )
    j = indicator_position(a, j)
    paint = indicator_paint(a, j, cmap=sel.cmap, color_range=sel.color_range)
    value = float(a.singular_values[j])
    end = "stretch" if value >= 1 else "shrink"
    readout = [f"s{j + 1} = {value:.4f} ({end})", *_picked_line(s, sel, paint.target)]
    return _picture(
        s,
        sel,
        paint,
        title=f"{end}: #{j + 1}, s = {value:.3f}",
        view="indicators",
        readout=readout,
        selected=j,
        computed=("analysis",),
        group="indicators",
    )


def _diagnosed(s: Subject) -> MapDiagnosis:
    assert s.diagnosis is not None
    return s.diagnosis()


def _diagnosis_lines(s: Subject, sel: Selection, d: MapDiagnosis) -> list[str]:
    lines = [f"median score {np.median(d.score):.2f}; {len(d.regions)} region(s), {100 * d.problem_area:.1f}% of M"]
    if not d.regions:
        lines.append("no problem region: no part of M scores above the region level")
    lines.append(f"{100 * d.orientation:.0f}% of triangles reversed: {THEME.verdicts[d.verdict]}")
    x = sel.picked
    if x is not None:
        parts = ", ".join(f"{name} {values[x]:.3g}" for name, values in d.components.items())
        lines.append(f"vertex x = {x} → T(x) = {int(d.map[x])}: score {d.score[x]:.2f} ({parts})")
    return lines


def _region_legend(d: MapDiagnosis) -> list[tuple[str, np.ndarray]]:
    """One line per coloured region, in its colour."""
    names = (d.source.name or "M", d.target.name or "N")
    return [
        (f"region {i + 1}: {r.describe(*names)}", REGION_PALETTE[i])
        for i, r in enumerate(d.regions[: len(REGION_PALETTE)])
    ]


def _diagnosis_view(name: str, paint: Callable[[MapDiagnosis], Paint]) -> Callable[[Subject, Selection], Picture]:
    """The picture of a view of the diagnosis (``"regions"``, ``"score"``): ``paint`` of it, with its
    lines and the regions' legend. The score keeps its own range (0 to twice the region level and
    more): ``color_range`` fixes the indicators'."""

    def picture(s: Subject, sel: Selection) -> Picture:
        d = _diagnosed(s)
        return _picture(
            s,
            sel,
            paint(d),
            title=name,
            view=name,
            readout=_diagnosis_lines(s, sel, d),
            computed=("diagnosis",),
            legend=_region_legend(d),
        )

    return picture


def _texture(s: Subject, sel: Selection) -> Picture:
    pattern = s.frames[1] if s.pattern_frame is None else s.pattern_frame
    paint = texture_paint(s.source, s.target, s.map, pattern, pattern_size=sel.pattern_size)
    orientation = s.frames.orientation
    readout = ([] if orientation is None else [_orientation_line(orientation)]) + _picked_line(s, sel)
    if s.collection is not None:
        return _picture(
            s,
            sel,
            paint,
            title=f"texture: map {s.map_index}",
            view="texture",
            readout=_collection_lines(s, sel)[1:] + readout,
            selected=sel.position,
            computed=("map",),
            group="texture",
        )
    return _picture(s, sel, paint, title="texture", view="texture", readout=readout, computed=("map",))


def _error(s: Subject, sel: Selection) -> Picture:
    assert s.truth is not None
    errors, known = s.truth
    readout = [f"true geodesic error: median {np.median(errors):.3f}, largest {errors.max():.3f} √area"]
    if sel.picked is not None:
        readout.append(f"vertex x = {sel.picked}: error {errors[sel.picked]:.3f} √area")
    return _picture(
        s,
        sel,
        error_paint(errors, s.target.n_vertices, known),
        title="true error",
        view="error",
        readout=readout,
        computed=("truth",),
    )


def _collection_lines(s: Subject, sel: Selection) -> list[str]:
    c, i, j = s.collection, s.map_index, sel.position
    assert c is not None
    return [
        f"joint function w{j + 1}: s = {c.singular_values[j]:.3f}",
        f"shown: map {i} ({c.sources[i].name or 'source'}), ‖C_i V_j‖ = {c.block_norms[i, j]:.3f}",
    ]


def _joint(s: Subject, sel: Selection) -> Picture:
    c, i, j = s.collection, s.map_index, sel.position
    assert c is not None
    return _picture(
        s,
        sel,
        joint_paint(c, j, i, cmap=sel.cmap, color_range=sel.color_range),
        title=f"joint function w{j + 1}: s = {c.singular_values[j]:.3f}, shown on map {i}",
        view="joint",
        readout=_collection_lines(s, sel),
        selected=j,
        computed=("collection",),
        group="joint functions",
    )


def _values(pictures: Sequence[Picture]) -> list[np.ndarray]:
    return [p.values for pic in pictures for p in pic.panes if p.values is not None]


#: Every view, in the order the inspectors offer them.
VIEWS: dict[str, View] = {
    v.name: v
    for v in (
        View(
            "indicators",
            "the paper's indicators: w∘T on M, w on N, one scale",
            frozenset({"analysis"}),
            _indicators,
            measures="indicator values",
            joint_range=lambda pictures, sel: sel.color_range or shared_range(*_values(pictures)),
            by_position=True,
            variants=((frozenset({"map"}), {"global_view": True}),),
        ),
        View(
            "joint",
            "a joint function of the collection on N, its pull-back on a source",
            frozenset({"collection"}),
            _joint,
            measures="joint function values",
            by_position=True,
        ),
        View(
            "regions",
            "diagnosis regions on M, their images on N in the same colours",
            frozenset({"diagnosis"}),
            _diagnosis_view("regions", regions_paint),
        ),
        View(
            "score",
            "the diagnosis score on M; on N the mean score of the vertices mapped there",
            frozenset({"diagnosis"}),
            _diagnosis_view("score", score_paint),
            measures="diagnosis score",
            # every map's score on one scale: the sources' scores decide it
            joint_range=lambda pictures, sel: score_range(
                np.concatenate([pic.panes[0].values for pic in pictures if pic.panes[0].values is not None])
            ),
        ),
        View("texture", "checks on N carried to M through the map, one colour per face", frozenset({"map"}), _texture),
        View(
            "error",
            "the true geodesic error on M (√area)",
            frozenset({"truth"}),
            _error,
            measures="true geodesic error / √area",
        ),
    )
}


#: Indicators an offline page offers from each end of the spectrum (stretch and shrink).
DEFAULT_FUNCTIONS = 5


def menu_positions(k: int, shown: int, n_functions: int = DEFAULT_FUNCTIONS) -> list[int]:
    """The positions of a function a page offers: ``n_functions`` from each end, and the one shown."""
    r = min(int(n_functions), k)
    positions = list(dict.fromkeys([*range(r), *range(k - 1, k - 1 - r, -1)]))
    return positions if shown in positions else [*positions, shown]


def offered_views(has: set[str] | frozenset[str]) -> tuple[str, ...]:
    """The names of the views whose needs are all in ``has``, in :data:`VIEWS` order."""
    return tuple(name for name, v in VIEWS.items() if v.needs <= set(has))


def side_by_side(names: Sequence[str], pictures: Sequence[Picture], view: View, sel: Selection, title: str) -> Picture:
    """Several maps' pictures of one view as one picture: a column per map (its source above its
    target, its notes and readout), every value on one scale (:attr:`View.joint_range`)."""
    lo_hi = None if view.joint_range is None else view.joint_range(pictures, sel)
    panes, columns = [], []
    for i, (name, pic) in enumerate(zip(names, pictures)):
        ids = []
        for pane in pic.panes:
            ids.append(f"{pane.id}-{i}")
            # each shape is seen from one side in every column: the first column's camera
            camera = f"{pane.camera or pane.id}-0"
            scale = pane.range if lo_hi is None else lo_hi
            panes.append(replace(pane, id=ids[-1], role=f"{name}: {pane.id}", camera=camera, range=scale))
        columns.append(Column(name, tuple(ids), pic.notes, pic.readout, pic.legend))
    first = pictures[0]
    bar = first.bar if lo_hi is None else Bar(f"{view.measures}, one scale for every map", first.bar.cmap, lo_hi)
    return Picture(
        title,
        first.view,
        tuple(panes),
        bar,
        columns=tuple(columns),
        computed=frozenset().union(*(p.computed for p in pictures)),
        group=first.group,
    )
