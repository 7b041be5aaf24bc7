"""Static matplotlib figures: the layouts of a map's pictures, and grids of shapes.

``plot_analysis``, ``plot_texture`` and ``plot_diagnosis`` build the pictures
of their views (:data:`mapwidget.viz.display.VIEWS`) and draw them with the
matplotlib renderer (:mod:`mapwidget.viz.mpl`), so that they show exactly
what the inspectors show. No browser is needed, so these serve paper figures,
READMEs and CI. Every shape stands as :mod:`mapwidget.viz.camera` says
(``up=``, else the configured up, ``"auto"`` by default; a map's target laid
beside its source by the map) and, unless ``azim=`` is given, turns so that
the strongest values it shows face the viewer.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..analysis import MapAnalysis
from ..diagnosis import MapDiagnosis
from ..metrics import ErrorCurve, detection_auc, geodesic_error
from ..shape import Shape
from .camera import VIEW, frame, standing
from .colors import DEFAULT_CMAP, REGION_PALETTE, SCORE_CMAP, checked_range, hex_colour, shared_range
from .deps import require
from .display import VIEWS, Selection, Subject
from .mpl import (  # noqa: F401  (draw_shape, join_points, visible, plot_singular_values: their old home)
    azimuths,
    draw_pane,
    draw_shape,
    figure,
    join_points,
    plain,
    plot_coordinates,
    plot_singular_values,
    view_direction,
    visible,
)
from .paints import (  # noqa: F401  (score_range: its old home)
    PATTERN_SIZE,
    checked_pattern_size,
    frames_of,
    indicator_paint,
    indicator_position,
    needs_shapes,
    regions_paint,
    score_range,
)
from .picture import Pane
from .theme import THEME

if TYPE_CHECKING:  # matplotlib is imported when a figure is drawn
    from matplotlib.figure import Figure

# draw_shape, join_points, visible, plot_singular_values (mapwidget.viz.mpl) and score_range
# (mapwidget.viz.paints) are importable from here too, and documented where they are defined
__all__ = ["indicator_panels", "plot_analysis", "plot_shapes", "plot_error_curves", "plot_diagnosis", "plot_texture"]


def _save(fig, path, dpi):
    if path is not None:
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
    return fig


def indicator_panels(analysis: MapAnalysis, index: int) -> tuple[np.ndarray, str, np.ndarray, str]:
    """What a view of indicator ``index`` shows: (values on M, their label, w on N, its label).

    The rule is :func:`mapwidget.viz.paints.indicator_paint`'s: ``w∘T`` on M at
    the stretch end (s >= 1), the smooth counterpart ``Φ_M U_i`` at the shrink end.
    """
    p = indicator_paint(analysis, index)
    assert p.source is not None and p.target is not None
    return p.source, p.source_label, p.target, p.target_label


def _subject(analysis: MapAnalysis, up, **more) -> Subject:
    source, target = needs_shapes(analysis, "a picture")
    return Subject(source, target, analysis.map, frames_of(analysis, up=up), analysis=analysis, **more)


def plot_analysis(
    analysis: MapAnalysis,
    index: int = 0,
    cmap: str = DEFAULT_CMAP,
    elev: float = VIEW[0],
    azim: float | None = None,
    figsize: tuple[float, float] | None = None,
    path: str | os.PathLike | None = None,
    dpi: int = 110,
    *,
    color_range: tuple[float, float] | None = None,
    up: str | Sequence[float] | np.ndarray | None = None,
    points: ArrayLike | None = None,
    lines: bool = False,
) -> Figure:
    """Figure of one indicator on both shapes plus the singular-value plot: the picture of the
    ``"indicators"`` view (:data:`mapwidget.viz.display.VIEWS`), as every inspector shows it.

    Parameters
    ----------
    analysis : MapAnalysis
    index : int
        Which singular vector to show (0 = strongest stretch, -1 = strongest
        shrink). At the shrink end the source shows ``Φ_M U_i`` (see
        :func:`indicator_panels`), labelled so.
    color_range : (float, float), optional
        The shared colour range; default symmetric about 0 over both shapes.
    elev, azim : float
        Camera angles (degrees); ``azim`` None turns each shape so that its
        strongest values face the viewer (:func:`mapwidget.viz.camera.facing_azimuth`).
    figsize : (float, float), optional
        Default 12 wide, about 4.4 high.
    up : str, 3 numbers or (3, 3) array, optional
        The source's up (:mod:`mapwidget.axes`); default the configured one
        (``"auto"``). The target is laid beside it by the map
        (:func:`mapwidget.viz.camera.pair_views`); what the frames need said
        (a guessed up, a mirrored map, a map too inconsistent to lay) is
        written above the panels.
    points : (n_points,) int array_like, optional
        Source vertices to mark (landmarks, picked vertices); their images
        ``T(x)`` are marked on N in the same colours.
    lines : bool
        Join each marked point to its image by a line across the panels.
    path : str, optional
        Save the figure there.

    Returns
    -------
    matplotlib.figure.Figure
    """
    require("matplotlib.pyplot", "a static figure")
    index = indicator_position(analysis, index)
    if analysis.source is None or analysis.target is None:
        return _save(_singular_values_only(analysis, index, figsize or (12, 4.2)), path, dpi)
    marked = _checked_points(points, analysis.source.n_vertices)
    if marked is not None and analysis.map is None:
        raise ValueError("points are marked with their images T(x); this analysis has no point map")
    selection = Selection(
        position=index,
        cmap=cmap,
        color_range=color_range,
        landmarks=() if marked is None else tuple(int(x) for x in marked),
        lines=lines,
    )
    picture = VIEWS["indicators"].picture(_subject(analysis, up), selection)
    return _save(figure(picture, elev=elev, azim=azim, figsize=figsize), path, dpi)


def _singular_values_only(analysis, index, figsize):
    """What a figure of a shapeless analysis (a matrix from analyze_fmap) can show: its singular values."""
    plt = require("matplotlib.pyplot", "a static figure")
    fig, ax = plt.subplots(figsize=(figsize[0] / 2.2, figsize[1]))
    plot_singular_values(ax, analysis.singular_values, selected=index)
    ax.set_title(
        f"singular values at scale k = {analysis.k}\n(no shapes: pass source= and target= to analyze_fmap "
        "to see the functions)",
        fontsize=9,
    )
    return fig


def _panel_frames(up, shapes) -> tuple[list[np.ndarray], list[str]]:
    """One view frame per panel: ``up`` (an up setting or a frame) for all, a sequence of
    them one per panel, or each shape on the configured up (its own, by default); and the
    notes a guessed up needs, each once."""
    per_panel = isinstance(up, (list, tuple)) and len(up) == len(shapes) and not isinstance(up[0], (int, float))
    stood = [standing(shape, u) for shape, u in zip(shapes, up if per_panel else [up] * len(shapes))]
    return [frame(u) for u, _ in stood], list(dict.fromkeys(note for _, notes in stood for note in notes))


def plot_shapes(
    panels: Sequence[tuple[Shape, ArrayLike, str]],
    ncols: int | None = None,
    shared: bool | Sequence = False,
    cmap: str = DEFAULT_CMAP,
    elev: float = VIEW[0],
    azim: float | None = None,
    zoom: float = 1.8,
    panel_size: float = 3.0,
    colorbar: bool = True,
    path: str | os.PathLike | None = None,
    dpi: int = 110,
    *,
    color_range: tuple[float, float] | None = None,
    colorbar_label: str | None = None,
    up: str | Sequence[float] | np.ndarray | None = None,
) -> Figure:
    """A row (or grid) of shapes, each coloured by its own function.

    Parameters
    ----------
    panels : sequence of (Shape, (n_vertices,) ndarray, str)
        Shape, per-vertex values and title of each panel.
    ncols : int, optional
        Panels per row; default all in one row.
    shared : bool or sequence of labels
        ``True``: one colour range for all panels (for functions that
        correspond, e.g. w and w∘T). ``False``: each panel its own (symmetric
        when signed). A sequence with one label per panel: panels with the same
        label share a range and one colour bar, titled with the label (e.g. the
        two panels of each column of a grid).
    color_range : (float, float), optional
        One range for every panel instead of the automatic ones.
    colorbar : bool
        Draw the colour bars: one per panel, per group, or one for all.
    colorbar_label : str, optional
        Title of the single bar when ``shared=True`` (default "shared scale").
    elev, azim : float
        Camera angles (degrees); ``azim`` None turns each shape so that its
        strongest values face the viewer, one side per shape for all its panels.
    up : str, 3 numbers, (3, 3) array or sequence, optional
        The up setting (:mod:`mapwidget.axes`) or view frame of every panel,
        or one per panel (as :func:`mapwidget.viz.camera.pair_views` gives for
        shapes a map joins); default each shape on the configured up.
    path : str, optional
        Save the figure there.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = require("matplotlib.pyplot", "a static figure")

    panels = list(panels)
    if not panels:
        raise ValueError("plot_shapes needs at least one (shape, values, title) panel")
    if isinstance(shared, (bool, np.bool_)):
        groups = [0] * len(panels) if shared else list(range(len(panels)))
    else:
        groups = list(shared)
        if len(groups) != len(panels):
            raise ValueError(f"shared has {len(groups)} labels but there are {len(panels)} panels; give one per panel")
    fixed = None if color_range is None else checked_range(color_range)
    frames, notes = _panel_frames(up, [shape for shape, _, _ in panels])
    ncols = len(panels) if ncols is None else int(ncols)
    nrows = -(-len(panels) // ncols)
    fig = plt.figure(figsize=(panel_size * ncols, panel_size * nrows * 1.05))
    # 3D axes come with wide default margins; the shapes should fill their panels
    fig.subplots_adjust(left=0, right=1, top=0.93, bottom=0.1 if colorbar else 0.0, wspace=0.0, hspace=0.2)
    values = []
    for i, (shape, v, title) in enumerate(panels):
        v = np.asarray(v, dtype=float)
        if v.shape != (shape.n_vertices,):
            raise ValueError(
                f"panel {i} ({title!r}): values have shape {v.shape} but the shape has {shape.n_vertices} vertices"
            )
        values.append(v)
    order = list(dict.fromkeys(groups))
    ranges = {g: fixed or shared_range(*[v for v, h in zip(values, groups) if h == g]) for g in order}
    # one camera per shape: the same shape is seen from the same side in every panel (its first panel's)
    first: dict[int, str] = {}
    for i, (shape, _, _) in enumerate(panels):
        first.setdefault(id(shape), str(i))
    panes = [
        Pane(str(i), title, shape, frames[i], values=v, cmap=cmap, range=ranges[g], camera=first[id(shape)])
        for i, ((shape, _, title), v, g) in enumerate(zip(panels, values, groups))
    ]
    turns = azimuths(panes, frames, elev, azim)
    axes: dict = {g: [] for g in order}
    for i, (pane, g) in enumerate(zip(panes, groups)):
        ax = fig.add_subplot(nrows, ncols, i + 1, projection="3d")
        lo, hi = ranges[g]
        draw_shape(ax, pane.shape, pane.values, lo, hi, cmap, elev=elev, azim=turns[i], zoom=zoom, up=frames[i])
        ax.set_title(pane.role, fontsize=10)
        axes[g].append(ax)
    if notes:  # above the panels: a guessed up is said once for the figure
        fig.text(0.5, 1.0, "\n".join(notes), ha="center", va="bottom", fontsize=8, color=THEME.note)
    if colorbar:
        one = len(order) == 1 and len(panels) > 1
        for g in order:
            sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(*ranges[g]))
            if one:
                label = colorbar_label or "shared scale"
            elif isinstance(g, str):
                label = g
            else:
                label = None
            fig.colorbar(
                sm,
                ax=axes[g],
                orientation="horizontal",
                fraction=0.04,
                pad=0.02 if len(axes[g]) > 1 else 0.0,
                shrink=0.5 if one else 0.7,
                label=label,
            )
    return _save(fig, path, dpi)


def plot_error_curves(
    curves: Mapping[str, ErrorCurve],
    *,
    ax=None,
    title: str | None = None,
    path: str | os.PathLike | None = None,
    dpi: int = 110,
) -> Figure:
    """Cumulative error curves of several maps on one axis, as papers plot them.

    Parameters
    ----------
    curves : mapping of str to ErrorCurve
        One labelled curve per map (:func:`mapwidget.error_curve`); the legend
        gives each map's area under the curve.
    ax : matplotlib Axes, optional
        Draw there; default a new figure.
    title : str, optional
    path : str, optional
        Save the figure there.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = require("matplotlib.pyplot", "a static figure")

    curves = dict(curves)
    if not curves:
        raise ValueError("plot_error_curves needs at least one {name: ErrorCurve} entry")
    for name, curve in curves.items():
        if not isinstance(curve, ErrorCurve):
            raise TypeError(
                f"curve {name!r} is a {type(curve).__name__}, not an ErrorCurve (make it with mapwidget.error_curve)"
            )
    if ax is None:
        fig, ax = plt.subplots(figsize=(5.5, 4.0))
    else:
        fig = ax.figure
    for name, curve in curves.items():
        ax.plot(curve.thresholds, 100 * curve.fraction, lw=1.8, label=f"{name} (AUC {curve.auc:.3f})")
    ax.set_xlabel("geodesic error / √area")
    ax.set_ylabel("% of points within the error")
    ax.set_ylim(0, 100)
    ax.set_xlim(min(c.thresholds[0] for c in curves.values()), max(c.thresholds[-1] for c in curves.values()))
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8, frameon=False)
    if title:
        ax.set_title(title, fontsize=10)
    return _save(fig, path, dpi)


def truth_errors(diagnosis, t_true, mask):
    """Ground-truth error (√area) of the diagnosed map and the vertices it belongs to."""
    return geodesic_error(diagnosis.target, diagnosis.map, t_true, mask=mask, units="sqrt_area")


def plot_texture(
    analysis: MapAnalysis,
    *,
    pattern_size: float = PATTERN_SIZE,
    elev: float = VIEW[0],
    azim: float | None = None,
    up: str | Sequence[float] | np.ndarray | None = None,
    figsize: tuple[float, float] | None = None,
    path: str | os.PathLike | None = None,
    dpi: int = 110,
) -> Figure:
    """Texture transfer: checks on the target carried to the source through the map (the picture
    of the ``"texture"`` view, beside the singular values).

    Stretch shows as long checks, shrink as small ones, tears as broken rows
    and a mirror image as the hue running the wrong way (see
    :func:`mapwidget.viz.paints.texture_paint`). Both shapes are seen from
    one side, the target turned into the source's frame by the map.

    Parameters
    ----------
    analysis : MapAnalysis
        With its shapes and point map (from :func:`mapwidget.analyze_map`).
    pattern_size : float
        Edge of a check, a fraction of the target's radius (> 0).
    elev, azim, up
        The camera, as in :func:`plot_analysis` (``azim`` default: the front).
    path : str, optional
        Save the figure there.
    """
    checked_pattern_size(pattern_size)
    needs_shapes(analysis, "plot_texture")
    if analysis.map is None:
        raise ValueError("plot_texture carries a pattern through the point map; this analysis has none (analyze_map)")
    picture = VIEWS["texture"].picture(_subject(analysis, up), Selection(pattern_size=pattern_size))
    return _save(figure(picture, elev=elev, azim=azim, zoom=1.7, figsize=figsize), path, dpi)


def plot_diagnosis(
    diagnosis: MapDiagnosis,
    *,
    t_true: ArrayLike | None = None,
    mask: ArrayLike | None = None,
    curve: ErrorCurve | None = None,
    error_level: float = 0.05,
    n_regions: int = len(REGION_PALETTE),
    color_range: tuple[float, float] | None = None,
    elev: float = VIEW[0],
    azim: float | None = None,
    up: str | Sequence[float] | np.ndarray | None = None,
    path: str | os.PathLike | None = None,
    dpi: int = 110,
) -> Figure:
    """The diagnosis: the score picture's source, the regions picture's two shapes (the
    ``"score"`` and ``"regions"`` views), and optionally the true error at the known vertices.

    Parameters
    ----------
    diagnosis : MapDiagnosis
    t_true, mask : (n_source,) ndarray, optional
        Ground truth (e.g. from :func:`mapwidget.map_from_vts`); adds a panel
        with the true geodesic error at the known vertices and the ROC AUC of
        the score against ``error > error_level`` there.
    curve : ErrorCurve, optional
        The same truth's :func:`mapwidget.error_curve`, when it is at hand: its
        per-vertex errors are used instead of being computed again.
    n_regions : int
        Regions drawn in colour (at most the palette's 9); the rest are grey.
    color_range : (float, float), optional
        Range of the score's colour bar; default 0 to max(2 × region level,
        99th percentile).
    elev, azim, up
        The camera, as in :func:`plot_analysis`; ``azim`` None turns M so that
        its highest score faces the viewer, and N so that the images of the
        regions do.
    path : str, optional
        Save the figure there.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = require("matplotlib.pyplot", "a static figure")
    d = diagnosis
    subject = _subject(d.analysis, up, diagnosis=lambda: d)
    score = VIEWS["score"].picture(subject, Selection())
    if color_range is not None:  # the figure's own range for its score
        lo_hi = checked_range(color_range)
        score = replace(
            score, panes=tuple(replace(p, range=lo_hi) for p in score.panes), bar=replace(score.bar, range=lo_hi)
        )
    regions = VIEWS["regions"].picture(subject, Selection())
    shown = min(len(d.regions), int(n_regions), len(REGION_PALETTE))
    if shown < len(regions.legend):  # fewer regions in colour: the others grey
        fewer = regions_paint(d, shown)
        rgb = {"source": fewer.source_rgb, "target": fewer.target_rgb}
        regions = replace(regions, panes=tuple(replace(p, rgb=rgb[p.id]) for p in regions.panes))
    # M from the side where its score is highest; N from that side too when the map laid it, else
    # from the side where the score it receives is
    source_azim, target_azim = azimuths(score.panes, [p.frame for p in score.panes], elev, azim)
    panes = [score.pane("source"), *regions.panes]
    n_panels = 3 + (t_true is not None)
    # the summary says a half turn (TURNED: ...): the picture's note of it is not said again
    fit = subject.frames.orientation
    notes = [n for n in score.notes if not (d.turned and fit is not None and n == fit.describe_turn())]
    # the title's lines (the summary, then each note) above the panels' own two-line titles:
    # the figure grows by a line per note, so that no note runs into a panel's title
    base, per_note = 4.4, 0.15  # inches: the figure without notes, and a line of note
    height = base + per_note * len(notes)
    fig = plt.figure(figsize=(3.4 * n_panels, height))
    lines = [(t, None) for t in regions.readout] + [(text, rgb) for text, rgb in regions.legend[:shown]]
    top = 1 - (0.14 * base + per_note * len(notes)) / height
    fig.subplots_adjust(left=0, right=1, top=top, bottom=(0.13 + 0.03 * len(lines)) * base / height, wspace=0.02)
    axes = []
    for i, (pane, side) in enumerate(zip(panes, (source_azim, source_azim, target_azim))):
        axes.append(fig.add_subplot(1, n_panels, i + 1, projection="3d"))
        draw_pane(axes[-1], pane, elev=elev, azim=side, zoom=1.7, fontsize=9)
    bar = score.bar
    assert bar.cmap is not None and bar.range is not None
    sm = plt.cm.ScalarMappable(cmap=bar.cmap, norm=plt.Normalize(*bar.range))
    fig.colorbar(sm, ax=axes[0], orientation="horizontal", fraction=0.05, pad=0.0, shrink=0.8, label="score")
    for i, (text, rgb) in enumerate(reversed(lines)):
        colour = "0.1" if rgb is None else hex_colour(rgb)
        y = i * 0.03 * base / height
        fig.text(0.01, y, plain(("■ " if rgb is not None else "") + text), fontsize=7, color=colour)
    if t_true is not None:
        err, idx = truth_errors(d, t_true, mask) if curve is None else (curve.errors, curve.vertices)
        _truth_panel(
            plt,
            fig,
            fig.add_subplot(1, n_panels, 4, projection="3d"),
            d,
            err,
            idx,
            error_level,
            elev,
            source_azim,
            score.panes[0].frame,
        )
    fig.suptitle(plain("\n".join([d.summary(), *notes])), fontsize=9)
    return _save(fig, path, dpi)


def _truth_panel(plt, fig, ax, d, err, idx, error_level, elev, azim, source_frame):
    """The true error at the known source vertices (on this side), and the AUC of the score against it."""
    grey = np.full((d.source.n_vertices, 3), THEME.neutral)
    draw_shape(ax, d.source, None, 0, 1, colors=grey, elev=elev, azim=azim, zoom=1.7, up=source_frame)
    v = plot_coordinates(d.source.vertices, source_frame)
    p = v[idx]
    # only the known points on the side facing the viewer: the others would show through
    seen = visible(p, v, d.source.faces, view_direction(elev, azim))
    hi = max(2 * error_level, float(np.percentile(err, 95)))
    ax.computed_zorder = False
    sc = ax.scatter(
        p[seen, 0], p[seen, 1], p[seen, 2], c=err[seen], cmap=SCORE_CMAP, vmin=0, vmax=hi, s=6, depthshade=False
    )
    labels = err > error_level
    auc = detection_auc(d.score[idx], labels) if 0 < labels.sum() < labels.size else float("nan")
    ax.set_title(
        f"true error at {idx.size} known points ({int(seen.sum())} on this side)\n"
        f"AUC of score vs error > {error_level:g}: {auc:.2f}",
        fontsize=9,
    )
    fig.colorbar(
        sc, ax=ax, orientation="horizontal", fraction=0.05, pad=0.0, shrink=0.8, label="geodesic error / √area"
    )


def _checked_points(points, n_source):
    """Marked source vertices as an int array (None stays None), or a ValueError naming the bad ones."""
    if points is None:
        return None
    p = np.asarray(points).ravel()
    if p.size and not np.issubdtype(p.dtype, np.integer):
        raise ValueError(f"points must be vertex indices (integers), got dtype {p.dtype}")
    p = p.astype(np.int64)
    bad = p[(p < 0) | (p >= n_source)]
    if bad.size:
        raise ValueError(f"points must be source vertices in 0..{n_source - 1}; got {bad[:5].tolist()}")
    return p
