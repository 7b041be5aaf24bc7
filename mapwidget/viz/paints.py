"""How each view colours each shape: the paints (values under one scale, or colours).

Every picture of a map (the static figures, the three inspectors, the offline
HTML page, the PLY and polyscope exports) takes its colours from here, through
the views of :mod:`mapwidget.viz.display`, so that they all show the same
values for one analysis and one view:

=============== ======================================== ==========================================
view            source M                                 target N
=============== ======================================== ==========================================
indicator i,    ``w_i ∘ T``, the exact pull-back         ``w_i = Φ_N V_i``
s_i >= 1
indicator i,    ``Φ_M U_i``, the smooth counterpart:      ``w_i``
s_i < 1         ``w_i ∘ T`` is near 0 wherever nothing
                maps, so the source would look empty
global          XYZ of ``T(x)`` as RGB                    XYZ as RGB (paper Fig. 2b)
regions         the diagnosis regions, one colour each    their images, in the same colours
score           the diagnosis score                      the mean score of the vertices mapped there
error           the true geodesic error (√area)          grey
texture         the checks of N carried through T, one   checks on N's coordinates (its view frame),
                colour per face                          one colour per face, tinted by position
=============== ======================================== ==========================================

Both indicator functions are unit-norm, so one colour range serves both
shapes: :func:`mapwidget.viz.colors.shared_range` over both (symmetric about 0
for signed values) unless a ``color_range`` is fixed. Without a point map (an
:func:`mapwidget.analyze_fmap` result) the source shows the projection
``Φ_M C V_i`` at the stretch end.
"""

from __future__ import annotations

import numpy as np

from ..analysis import CollectionAnalysis, MapAnalysis, checked_positions
from ..config import up_setting
from ..correspondence import Correspondence
from ..diagnosis import REGION_LEVEL, MapDiagnosis
from ..shape import Shape
from .camera import PairViews, pair_views, unit_frame
from .colors import (
    DEFAULT_CMAP,
    REGION_PALETTE,
    SCORE_CMAP,
    checked_range,
    region_rgb,
    shared_range,
    xyz_colors,
)
from .picture import Paint
from .theme import THEME

__all__ = [
    "Paint",
    "indicator_paint",
    "indicator_position",
    "joint_paint",
    "global_paint",
    "regions_paint",
    "score_paint",
    "error_paint",
    "score_range",
    "needs_shapes",
    "frames_of",
    "texture_paint",
    "checked_pattern_size",
    "PATTERN_SIZE",
    "PATTERN_RANGE",
]

#: Grey of a shape that a view leaves uncoloured (the target in the error view).
GREY = THEME.neutral


def needs_shapes(analysis: MapAnalysis, what: str) -> tuple[Shape, Shape]:
    """The analysis' ``(source, target)``, or one line when ``what`` needs shapes that a matrix-only analysis lacks."""
    if analysis.source is None or analysis.target is None:
        raise ValueError(
            f"{what} draws functions on the shapes, but this analysis has none (a functional map given as a "
            "matrix): pass source= and target= to analyze_fmap, or plot_singular_values(ax, analysis.singular_values)"
        )
    return analysis.source, analysis.target


def indicator_position(analysis: MapAnalysis, index: int) -> int:
    """``index`` (0 = strongest stretch, -1 = strongest shrink) as a position in 0..k-1, or a ValueError.

    The words of :func:`mapwidget.analysis.checked_positions`, as everywhere an indicator is chosen.
    """
    if isinstance(index, (bool, np.bool_)):
        raise ValueError(
            f"an indicator position is an integer (0 = strongest stretch, -1 = strongest shrink), got {index!r}"
        )
    return int(checked_positions(index, analysis.k)[0])


def indicator_paint(
    analysis: MapAnalysis,
    index: int,
    *,
    cmap: str = DEFAULT_CMAP,
    color_range: tuple[float, float] | None = None,
) -> Paint:
    """Indicator ``index`` of ``analysis`` on both shapes (the table in :mod:`mapwidget.viz.display`).

    Parameters
    ----------
    analysis : MapAnalysis
    index : int
        0 is the strongest stretch, -1 the strongest shrink.
    cmap : str
    color_range : (float, float), optional
        A fixed range; default the shared range of both shapes.
    """
    j = indicator_position(analysis, index)
    shown = analysis.indicators(j)
    s = float(analysis.singular_values[j])
    label = f"w{j + 1}"
    if s >= 1:
        source, source_label = shown.source_functions[:, 0], f"{label}∘T"
        if analysis.map is None:
            source_label = f"Φ_M C V{j + 1} (projection of {label}∘T)"
    else:
        source = analysis.source_basis.eigenvectors @ analysis.U[:, j]
        source_label = f"Φ_M U{j + 1} (smooth counterpart of {label}∘T)"
    target = shown.target_functions[:, 0]
    lo, hi = shared_range(source, target) if color_range is None else checked_range(color_range)
    energy = ", Dirichlet energy ratio" if analysis.operator == "conformal" else ""
    return Paint(
        source,
        target,
        cmap=cmap,
        range=(lo, hi),
        source_label=source_label,
        target_label=label,
        bar_label=f"{label} on N and {source_label} on M, one scale (s{j + 1} = {s:.3f}, k = {analysis.k}{energy}"
        + ("" if color_range is None else ", fixed range")
        + ")",
    )


def joint_paint(
    collection: CollectionAnalysis,
    function: int,
    map_index: int,
    *,
    cmap: str = DEFAULT_CMAP,
    color_range: tuple[float, float] | None = None,
) -> Paint:
    """Joint function ``w_j`` of a collection on the target and ``w_j ∘ T_i`` on map i's source (paper §5.1)."""
    j, i = int(function), int(map_index)
    target = collection.target_functions[:, j]
    source = target[collection.maps[i]]
    lo, hi = shared_range(source, target) if color_range is None else checked_range(color_range)
    return Paint(
        source,
        target,
        cmap=cmap,
        range=(lo, hi),
        source_label=f"w{j + 1}∘T",
        target_label=f"joint function w{j + 1} (s = {collection.singular_values[j]:.3f})",
        bar_label=f"w{j + 1} on the target and w{j + 1}∘T on map {i}'s source, one scale"
        + ("" if color_range is None else " (fixed range)"),
    )


def global_paint(analysis: MapAnalysis) -> Paint:
    """The classic colour transfer (paper Fig. 2b): target XYZ as RGB, pulled back to the source."""
    if analysis.map is None or analysis.target is None:
        raise ValueError("the global view needs the point map and the target shape (an analysis from analyze_map)")
    source_rgb, target_rgb = xyz_colors(analysis.target.vertices, analysis.map)
    return Paint(
        None,
        None,
        source_rgb,
        target_rgb,
        source_label="XYZ of T(x)",
        target_label="XYZ",
        bar_label="global view: target XYZ as RGB, pulled back to the source",
    )


def regions_paint(diagnosis: MapDiagnosis, n_regions: int = len(REGION_PALETTE)) -> Paint:
    """The diagnosis regions on M in distinct colours and their images on N in the same colours.

    At most the palette's 9 regions are coloured; the rest are grey.
    """
    shown = min(len(diagnosis.regions), int(n_regions), len(REGION_PALETTE))
    return Paint(
        None,
        None,
        region_rgb(diagnosis.region_labels, shown),
        region_rgb(diagnosis.target_labels(shown), shown),
        source_label=f"{len(diagnosis.regions)} problem region(s)",
        target_label="where they go (same colours)",
        bar_label="regions in distinct colours; their images on N in the same colours",
    )


def score_range(score: np.ndarray) -> tuple[float, float]:
    """Colour range of a diagnosis score: 0 to at least twice the region level."""
    return 0.0, max(2.0 * REGION_LEVEL, float(np.percentile(score, 99)))


def score_paint(diagnosis: MapDiagnosis, color_range: tuple[float, float] | None = None) -> Paint:
    """The diagnosis score on M; on N the mean score of the source vertices mapped to each vertex."""
    lo, hi = score_range(diagnosis.score) if color_range is None else checked_range(color_range)
    return Paint(
        diagnosis.score,
        diagnosis.pushed_score(),
        cmap=SCORE_CMAP,
        range=(lo, hi),
        source_label="score (high = likely wrong)",
        target_label="mean score of the vertices mapped there",
        bar_label="diagnosis score (high = likely wrong); N: mean over the vertices mapped there",
    )


def error_paint(errors: np.ndarray, n_target: int, known: int) -> Paint:
    """The true geodesic error on M (each vertex showing its nearest known vertex's), N grey."""
    hi = max(0.1, float(np.percentile(errors, 95)))
    return Paint(
        np.asarray(errors, dtype=np.float64),
        None,
        None,
        np.full((n_target, 3), GREY, dtype=np.float32),
        cmap=SCORE_CMAP,
        range=(0.0, hi),
        source_label="true geodesic error / √area",
        target_label="",
        bar_label=f"true geodesic error / √area ({known} known vertices; others show the nearest one's)",
    )


def frames_of(of: MapAnalysis | Correspondence, *, up=None, anchor: str = "source") -> PairViews:
    """The view frames every picture of a pair uses (:func:`mapwidget.viz.camera.pair_views`).

    ``of`` is a correspondence or an analysis; the frames of a correspondence
    are made once per up setting (default the configured one) and anchor, and
    kept in its :attr:`~mapwidget.Correspondence.cache`. Without a point map
    (an :func:`mapwidget.analyze_fmap` result) each shape stands on its own up.
    """
    pair = of if isinstance(of, Correspondence) else of.correspondence
    if pair is None:
        source, target = needs_shapes(of, "a picture")  # type: ignore[arg-type]
        return pair_views(source, target, of.map, up=up, anchor=anchor)
    setting = up_setting(up)
    key = ("frames", anchor, setting if isinstance(setting, str) else tuple(np.asarray(setting).ravel().tolist()))
    if key not in pair.cache:
        pair.cache[key] = pair_views(
            pair.source, pair.target, pair.map, up=setting, anchor=anchor, orientation=pair.orientation
        )
    return pair.cache[key]


#: Edge of a texture check, as a fraction of the target's bounding radius (about
#: ten checks across a shape: they read on the demo and on 5k-vertex TOSCA meshes).
PATTERN_SIZE = 0.2
#: The range of check sizes the inspectors' sliders offer (any positive size can be set in code).
PATTERN_RANGE = (0.02, 2.0)


def checked_pattern_size(size) -> float:
    """``size`` as a positive float, or one line saying what it must be."""
    try:
        value = float(size)
    except (TypeError, ValueError):
        raise ValueError(
            f"pattern_size must be a positive number (a fraction of the shape's radius), got {size!r}"
        ) from None
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"pattern_size must be a positive number (a fraction of the shape's radius), got {size!r}")
    return value


def _pattern(points, size):
    """Checks of edge ``size`` on points in a unit frame, tinted by position (XYZ as RGB):
    stretch, tears and mirror images show in the checks, which part is which in the hue."""
    cells = np.floor(points / size).astype(np.int64).sum(axis=1) % 2
    tint = 0.25 + 0.75 * (points - points.min(0)) / np.maximum(np.ptp(points, axis=0), 1e-12)
    return (tint * np.where(cells == 1, 1.0, 0.45)[:, None]).astype(np.float32)


def texture_paint(source: Shape, target: Shape, t, target_frame, *, pattern_size: float = PATTERN_SIZE) -> Paint:
    """A checkerboard on the target carried to the source through the map (the texture-transfer view).

    The checks lie on the target's own coordinates in its view frame
    (``target_frame``, from :func:`pair_frames`), so they are upright on
    screen. Each target face takes the check of its centroid; each source face
    the check of the mean of its corners' images ``T(x)``: one colour per face
    keeps the checks sharp where per-vertex colours would blur them.

    Parameters
    ----------
    source, target : Shape
    t : (n_source,) int array
        The map source -> target.
    target_frame : (3, 3) array or str
        The target's view frame (or up axis).
    pattern_size : float
        Edge of a check as a fraction of the target's bounding radius
        (:data:`PATTERN_SIZE`).
    """
    size = checked_pattern_size(pattern_size)
    p = unit_frame(target.vertices, target_frame).astype(np.float64)
    t = np.asarray(t)
    target_faces = _pattern(p[target.faces].mean(axis=1), size)
    source_faces = _pattern(p[t[source.faces]].mean(axis=1), size)
    return Paint(
        None,
        None,
        _pattern(p[t], size),
        _pattern(p, size),
        source_label="the checks carried through T",
        target_label="checks on N",
        bar_label=f"texture transfer: checks of {size:g} × the target's radius on N, pulled back to M",
        source_face_rgb=source_faces,
        target_face_rgb=target_faces,
    )
