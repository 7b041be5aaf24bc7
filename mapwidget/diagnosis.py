"""Where is a map wrong? A per-vertex error score without ground truth (issue #13).

The paper's indicators say *how much* a map distorts measure, and where; they
do not say which points are mapped to the wrong place, and they cannot see a
mirror (paper §5.2). :func:`diagnose_map` combines signals the engine can
compute without ground truth into one per-vertex ``score``, splits the
high-scoring part of the source into connected ``regions`` (each with its image
on the target), and measures the map's ``orientation``.

The signals (``MapDiagnosis.components``), each ``(n_source,)``, with the
weight and scale of each scored one in :data:`SCORE_TERMS`:

``distortion`` (weight 4, scale 0.03)
    Local metric distortion: the mean of ``|d_N(T(x), T(a)) − d_M(x, a)|`` over
    anchor points a near x (Gaussian window of 0.2 √area on M), in units of
    √area; anchors whose own distortion is high count less (one reweighting
    pass). See :func:`anchor_distortion`.
``indicators`` (weight 1, scale 0.45)
    The paper's indicators weighted by how far their singular value is from 1:
    ``Σ_i (log s_i)² (w_i ∘ T)(x)²`` at k = 30.
``descriptor`` (weight 1, scale 0.2)
    Heat kernel signature mismatch: ``|z(log h_M)(x) − z(log h_N)(T(x))|``
    averaged over three diffusion times, z the standardisation over the shape,
    smoothed over 5 rings. See :func:`descriptor_mismatch`.
``round_trip`` (weight 1, scale 0.1; only with ``reverse``)
    ``‖x − T_rev(T(x))‖ / √area(M)``, Euclidean (a geodesic per vertex would
    need a Dijkstra from every vertex).
``flips`` (not scored)
    The fraction of the triangles around x whose image is reversed, smoothed
    over 5 rings. Shown, not scored: it is noisy on every real map.

``score = Σ weight · component / scale / Σ weight`` over the components that
were computed, so 1 is the level of a typical real algorithm map and 0 a
perfect isometry. The weights and scales were chosen once, by measurement on
the real maps of the shared TOSCA data (``benchmarks/diagnosis.py``; the scales
are typical values of each signal there), and are the same for every map.

Regions: the score is averaged over 5 rings, the vertices where it is at
least :data:`REGION_LEVEL` form a subgraph of the source mesh, and each
connected component covering at least :data:`REGION_MIN_AREA` of the source
area is a region.

Orientation: the fraction of source triangles with a non-degenerate image
whose image winds against the target's surface normals, and its verdict
(:mod:`mapwidget.orientation`, which every picture reads too): on the 40
benchmark pairs' mirrored TOSCA truths (``.sym.vts``) 0.75–0.97 are reversed,
the 56 real algorithm maps stay at or below 0.43 and the true maps at or below
0.23. At most 35 % reversed is "kept", more than 65 % "mirrored"
(``flipped``), between "unclear".

A half turn: a swap of front/back *and* left/right (or of head/feet and
left/right) keeps orientation, so ``flipped`` cannot see it; the map's rigid
fit can (:mod:`mapwidget.orientation`): ``turned`` is True where it turns the
target more than :data:`mapwidget.orientation.TURN_LIMIT` in the frame both
files share, and ``swapped`` says what it swaps. On the shared data 6 of the 38
non-isometric TOSCA maps are such half turns, and no other map is called one.
Between files written in different frames nothing is claimed. Where the files
do not share a frame, or the half turn is close to an isometry of the shape,
only the parts where front and back differ (a head against a tail) score high.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.sparse.csgraph import connected_components, dijkstra

from . import cache as _cache
from .analysis import MapAnalysis
from .config import config_context
from .formats import ShapeLike, as_pair
from .nearest import nearest_neighbors
from .orientation import VERDICTS, _triangle_orientation, orientation_of, orientation_verdict, winding_decides
from .shape import Shape, check_map
from .spec import SpectralSpec
from .spectrum import hks_of

__all__ = [
    "diagnose",
    "MapDiagnosis",
    "Region",
    "region_summary",
    "SCORE_TERMS",
    "REGION_LEVEL",
    "REGION_MIN_AREA",
    "anchor_distortion",
    "descriptor_mismatch",
]

#: Each scored component: (weight, scale). See the module docstring.
SCORE_TERMS: dict[str, tuple[float, float]] = {
    "distortion": (4.0, 0.03),
    "indicators": (1.0, 0.45),
    "descriptor": (1.0, 0.2),
    "round_trip": (1.0, 0.1),
}
#: Smoothed score at or above which a vertex belongs to a problem region.
REGION_LEVEL = 1.5
#: Smallest region kept, as a fraction of the source area.
REGION_MIN_AREA = 0.005
#: Number of anchor points for the metric distortion (capped by the mesh).
N_ANCHORS = 300
#: Width of the anchor window, in units of √area of the source.
ANCHOR_WINDOW = 0.2
#: Diffusion times of the descriptor component (shape scaled to unit area).
DESCRIPTOR_TIMES = (0.005, 0.02, 0.1)
SMOOTHING_RINGS = 5
_ANCHOR_VERSION = 1


def _neighbour_average(shape: Shape, f: np.ndarray, rings: int = SMOOTHING_RINGS) -> np.ndarray:
    """``f`` averaged ``rings`` times over each vertex and its edge neighbours."""
    a = shape.closed_adjacency  # built once per shape, reused by every call and map
    degree = np.asarray(a.sum(axis=1)).ravel()
    for _ in range(rings):
        f = (a @ f) / degree
    return f


def _farthest_points(shape: Shape, m: int) -> np.ndarray:
    """m vertices by farthest-point sampling in the graph metric, from vertex 0."""
    chosen = [0]
    d = dijkstra(shape.graph, directed=False, indices=0)
    d[~np.isfinite(d)] = 0.0  # other components: unreachable, never chosen after their first
    for _ in range(m - 1):
        nxt = int(np.argmax(d))
        if d[nxt] <= 0:
            break
        chosen.append(nxt)
        row = dijkstra(shape.graph, directed=False, indices=nxt)
        row[~np.isfinite(row)] = 0.0
        d = np.minimum(d, row)
    return np.array(chosen, dtype=np.int64)


def _anchors(shape: Shape, m: int):
    """Anchor vertices and their distance rows ``(m, n_vertices)`` in √area units (cached on disk)."""
    key = _cache.make_key("anchors", _ANCHOR_VERSION, shape.fingerprint, m)
    stored = _cache.load(key)
    if stored is not None:
        return stored["anchors"], stored["distances"]
    anchors = _farthest_points(shape, m)
    distances = dijkstra(shape.graph, directed=False, indices=anchors) / np.sqrt(shape.area)
    _cache.store(key, {"anchors": anchors, "distances": distances})
    return anchors, distances


def anchor_distortion(
    source: ShapeLike,
    target: ShapeLike,
    t: ArrayLike,
    *,
    n_anchors: int = N_ANCHORS,
    window: float = ANCHOR_WINDOW,
) -> np.ndarray:
    """Local metric distortion of a map, per source vertex.

    For anchors a (farthest-point samples of M), compares the geodesic distance
    d_M(x, a) with d_N(T(x), T(a)), both in units of √area of their shape, and
    averages the absolute difference with Gaussian weights
    ``exp(-(d_M(x, a) / window)²)``.
    Anchors that are themselves badly mapped would spoil their neighbourhood,
    so a second pass down-weights each anchor by ``exp(-(e_a / median e)²)``,
    e_a being its own first-pass value.

    Only graph Dijkstra from the anchors and their images is run: ``2 n_anchors``
    single-source solves, no dense distance matrix. The source side is cached on disk.

    Returns
    -------
    (n_source,) ndarray
        In units of √area; 0 for an isometry.
    """
    return _anchor_distortion(*as_pair(source, target, t), n_anchors, window)


def _anchor_distortion(source, target, t, n_anchors=N_ANCHORS, window=ANCHOR_WINDOW):
    m = int(min(n_anchors, source.n_vertices))
    anchors, dm = _anchors(source, m)
    images, inverse = np.unique(t[anchors], return_inverse=True)
    dn = (dijkstra(target.graph, directed=False, indices=images) / np.sqrt(target.area))[inverse][:, t]
    with np.errstate(invalid="ignore"):  # inf - inf: both sides unreachable (parts of several pieces)
        gap = np.abs(dn - dm)
    # a vertex in another component than an anchor (or its image) has no distance to it
    reachable = np.isfinite(gap)
    gap[~reachable] = 0.0
    window_weight = np.where(reachable, np.exp(-((np.where(reachable, dm, 0) / window) ** 2)), 0.0)
    weights = window_weight
    for _ in range(2):
        total = weights.sum(axis=0)
        value = (weights * gap).sum(axis=0) / np.where(total > 0, total, 1.0)
        own = value[anchors]
        typical = np.median(own)
        reliability = np.exp(-((own / typical) ** 2)) if typical > 0 else np.ones(m)
        weights = window_weight * reliability[:, None]
    return value


def descriptor_mismatch(
    source: ShapeLike, target: ShapeLike, t: ArrayLike, *, times=DESCRIPTOR_TIMES, spec: SpectralSpec | None = None
) -> np.ndarray:
    """``|z(log h_M)(x) − z(log h_N)(T(x))|`` averaged over ``times``, per source vertex (unsmoothed).

    h is the heat kernel signature at each time (from the area basis of
    ``spec``'s solver, default ``"auto"``), z its standardisation over the
    shape (mean 0, standard deviation 1), which makes shapes of different size
    and proportions comparable.
    """
    return _descriptor_mismatch(*as_pair(source, target, t), times, spec)


def _descriptor_mismatch(source, target, t, times=DESCRIPTOR_TIMES, spec=None):
    area = SpectralSpec() if spec is None else spec.area()

    def z(shape, time):
        with config_context(progress=False):
            h = np.log(np.maximum(hks_of(shape, time, area), 1e-300))
        sd = h.std()
        return (h - h.mean()) / (sd if sd > 0 else 1.0)

    return np.mean([np.abs(z(source, s) - z(target, s)[t]) for s in times], axis=0)


@dataclass(frozen=True)
class Region:
    """A connected problem region on the source and where it goes.

    Attributes
    ----------
    vertices : (m,) int ndarray
        Source vertex ids.
    image : (p,) int ndarray
        The distinct target vertices they map to.
    area_fraction : float
        Share of the source area (vertex measure) it covers.
    mean_score : float
    dominant : str
        The component contributing most to its score.
    indicator : int
        The indicator (position in the descending singular values) with the
        largest weighted energy ``(log s)² (w∘T)²`` in the region.
    singular_value : float
        That indicator's singular value: above 1 the region's image receives
        too much measure, below 1 too little.
    source_center, image_center : int
        The source vertex nearest the region's mean position, and the target
        vertex nearest its image's: a place to look at (or to pick in the inspector).
    """

    vertices: np.ndarray
    image: np.ndarray
    area_fraction: float
    mean_score: float
    dominant: str
    indicator: int
    singular_value: float
    source_center: int = -1
    image_center: int = -1

    def to_dict(self) -> dict:
        return {
            "n_vertices": int(self.vertices.size),
            "n_image_vertices": int(self.image.size),
            "area_fraction": float(self.area_fraction),
            "mean_score": float(self.mean_score),
            "dominant": self.dominant,
            "indicator": int(self.indicator),
            "singular_value": float(self.singular_value),
            "source_center": int(self.source_center),
            "image_center": int(self.image_center),
        }

    def describe(self, source_name: str = "source", target_name: str = "target") -> str:
        kind = "stretch" if self.singular_value > 1 else "shrink"
        return (
            f"{100 * self.area_fraction:.1f}% of {source_name} ({self.vertices.size} vertices around vertex "
            f"{self.source_center}, mean score {self.mean_score:.2f}, mostly {self.dominant}) -> "
            f"{self.image.size} vertices of {target_name} around vertex {self.image_center}; "
            f"indicator #{self.indicator + 1} ({kind}, s = {self.singular_value:.2f})"
        )


@dataclass(frozen=True)
class MapDiagnosis:
    """Result of :func:`mapwidget.diagnose_map` and :meth:`mapwidget.Correspondence.diagnose`.

    Attributes
    ----------
    source, target : Shape
    map : (n_source,) int ndarray
    score : (n_source,) ndarray
        Higher where the map is more likely wrong; ~1 on a typical real map,
        0 on an isometry.
    components : dict of str to (n_source,) ndarray
        Each signal in its own units (see :mod:`mapwidget.diagnosis`).
    regions : list of Region
        Sorted by area fraction × mean score, the most important first (not
        necessarily the largest: :attr:`summary` names the largest area). A
        summary of where the score is high, in connected pieces with their
        images: on the shared real maps they hold no more wrong points than
        as many top-scored vertices (``benchmarks/diagnosis.py``); to pick the
        points most likely wrong, rank by :attr:`score`.
    orientation : float
        Fraction of source triangles whose image is reversed.
    flipped : bool
        ``orientation > mapwidget.orientation.FLIP_LEVEL``: the map mirrors the shape (verdict "mirrored").
    verdict : {"kept", "unclear", "mirrored"}
        The orientation verdict, with the margin :data:`mapwidget.orientation.ORIENTATION_BAND`
        (of the mean with the reverse map's, when one was given).
    reverse_orientation : float or None
        The same fraction for the reverse map, when one was given.
    swapped : str
        What the map's half turn swaps ("front and back", "head and feet"), or "" (see
        :attr:`turned`; :attr:`mapwidget.orientation.MapOrientation.turned`).
    analysis : MapAnalysis
        The indicator analysis the ``indicators`` component came from.
    region_labels : (n_source,) int ndarray
        The region of each source vertex, -1 outside every region.
    correspondence : Correspondence or None
        The correspondence the diagnosis is of (as its analysis').
    """

    source: Shape
    target: Shape
    map: np.ndarray
    score: np.ndarray
    components: dict
    regions: list
    orientation: float
    flipped: bool
    analysis: MapAnalysis
    reverse_orientation: float | None = None
    region_labels: np.ndarray | None = field(default=None, repr=False)
    correspondence: Any = field(default=None, repr=False, compare=False)
    verdict: str = "kept"
    swapped: str = ""

    @property
    def turned(self) -> bool:
        """The map is a half turn: its fit turns the target by more than the turn limit."""
        return bool(self.swapped)

    @property
    def globally_wrong(self) -> bool:
        """The map mirrors the shape, or turns it half round: wrong as a whole, whatever its score."""
        return self.verdict == "mirrored" or self.turned

    @property
    def spec(self) -> SpectralSpec | None:
        """The spectral spec of the indicator analysis."""
        return self.analysis.spec

    def summary(self) -> str:
        """One line: score, regions, orientation verdict."""
        largest = max((r.area_fraction for r in self.regions), default=0.0)
        return (
            f"{self.source.name or 'source'} -> {self.target.name or 'target'}: median score "
            f"{np.median(self.score):.2f}, {len(self.regions)} problem region(s) covering "
            f"{100 * self.problem_area:.1f}% (largest {100 * largest:.1f}%), "
            f"{100 * self.orientation:.0f}% of triangles reversed: {VERDICTS[self.verdict]}"
            + (f"; TURNED: {self.swapped} swapped" if self.turned else "")
        )

    def target_labels(self, n_regions: int | None = None) -> np.ndarray:
        """(n_target,) int ndarray: the region whose image each target vertex is in, -1 for none.

        Where the images of several regions overlap, the earlier (larger) region wins.
        Only the first ``n_regions`` regions are labelled (default all).
        """
        shown = len(self.regions) if n_regions is None else min(int(n_regions), len(self.regions))
        labels = np.full(self.target.n_vertices, -1, dtype=np.int64)
        for i in range(shown - 1, -1, -1):
            labels[self.regions[i].image] = i
        return labels

    def pushed_score(self) -> np.ndarray:
        """(n_target,) ndarray: at each target vertex, the mean score of the source vertices mapped to it (0 if none)."""
        hits = np.bincount(self.map, minlength=self.target.n_vertices)
        return np.bincount(self.map, self.score, minlength=self.target.n_vertices) / np.maximum(hits, 1)

    @property
    def problem_area(self) -> float:
        """Fraction of the source area inside a region."""
        return float(sum(r.area_fraction for r in self.regions))

    def to_dict(self) -> dict:
        """Scalars for a table row (no per-vertex arrays)."""
        out = {
            "source": self.source.name,
            "target": self.target.name,
            "median_score": float(np.median(self.score)),
            "mean_score": float(self.score.mean()),
            "n_regions": len(self.regions),
            "problem_area": self.problem_area,
            "orientation": float(self.orientation),
            "flipped": bool(self.flipped),
            "verdict": self.verdict,
            "turned": self.turned,
        }
        if self.reverse_orientation is not None:
            out["reverse_orientation"] = float(self.reverse_orientation)
        for name, values in self.components.items():
            out[f"median_{name}"] = float(np.median(values))
        return out

    def to_frame(self):
        """One row per region, as a pandas DataFrame (needs pandas)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("to_frame needs pandas: pip install pandas (or use to_dict / regions)") from None
        return pd.DataFrame([r.to_dict() for r in self.regions])

    def arrays(self) -> dict:
        """Every per-vertex array, by name (for ``np.savez``)."""
        out = {"score": self.score, "map": self.map, "region_labels": self.region_labels}
        out.update({f"component_{k}": v for k, v in self.components.items()})
        return out

    def metadata(self) -> str:
        return json.dumps({**self.to_dict(), "regions": [r.to_dict() for r in self.regions]})


def _check_reverse(reverse, source, target):
    if reverse is None:
        return None
    r = np.asarray(reverse)
    if r.ndim != 1:
        raise ValueError(f"reverse must be a 1-D map N -> M, got shape {r.shape}")
    if r.size != target.n_vertices:
        hint = (
            " (that is the source's vertex count: it looks like a map M -> N; reverse needs one entry per target vertex)"
            if r.size == source.n_vertices
            else ""
        )
        raise ValueError(f"reverse has {r.size} entries but the target shape has {target.n_vertices} vertices{hint}")
    return check_map(r, target.n_vertices, source.n_vertices, name="reverse map", warn_coverage=False)


def _central(shape, vertices):
    """The vertex of ``vertices`` nearest their mean position (lowest index on ties)."""
    points = shape.vertices[vertices]
    return int(vertices[nearest_neighbors(points, points.mean(axis=0, keepdims=True))[0]])


def _regions(source, target, t, score, components, analysis, mass):
    smooth = _neighbour_average(source, score)
    hot = smooth >= REGION_LEVEL
    labels = np.full(source.n_vertices, -1, dtype=np.int64)
    if not hot.any():
        return [], labels
    idx = np.flatnonzero(hot)
    sub = source.graph[idx][:, idx]
    _, comp = connected_components(sub, directed=False)
    total = mass.sum()
    ls2 = np.log(np.maximum(analysis.singular_values, 1e-12)) ** 2
    energy = (analysis.source_functions**2) * ls2
    found = []
    for c in np.unique(comp):
        verts = idx[comp == c]
        frac = float(mass[verts].sum() / total)
        if frac < REGION_MIN_AREA:
            continue
        contrib = {
            name: SCORE_TERMS[name][0] * components[name][verts].mean() / SCORE_TERMS[name][1]
            for name in components
            if name in SCORE_TERMS
        }
        ind = int(np.argmax(energy[verts].mean(axis=0)))
        image = np.unique(t[verts])
        found.append(
            Region(
                vertices=verts,
                image=image,
                area_fraction=frac,
                mean_score=float(score[verts].mean()),
                dominant=max(contrib, key=lambda name: contrib[name]),
                indicator=ind,
                singular_value=float(analysis.singular_values[ind]),
                source_center=_central(source, verts),
                image_center=_central(target, image),
            )
        )
    found.sort(key=lambda r: -r.area_fraction * r.mean_score)
    for i, r in enumerate(found):
        labels[r.vertices] = i
    return found, labels


def diagnose(analysis: MapAnalysis, *, reverse: ArrayLike | None = None, correspondence: Any = None) -> MapDiagnosis:
    """Score where the map of ``analysis`` is likely wrong, without ground truth.

    :func:`mapwidget.diagnose_map` and :meth:`mapwidget.Correspondence.diagnose`
    call this; the map is the analysis' own, already checked.

    Parameters
    ----------
    analysis : MapAnalysis
        An analysis of a point map between two shapes; its indicators make the
        ``indicators`` component, and its spec's solver the HKS of the
        ``descriptor`` component.
    reverse : (n_target,) array_like of int, optional
        A map N → M (e.g. the same method run the other way); adds the
        ``round_trip`` component and ``reverse_orientation``.
    correspondence : Correspondence, optional
        Kept in the result (default the analysis' own).

    Returns
    -------
    MapDiagnosis
    """
    if analysis.map is None or analysis.source is None or analysis.target is None:
        raise ValueError("a diagnosis needs the shapes and the point map (an analysis from analyze_map)")
    source, target, t = analysis.source, analysis.target, analysis.map
    rev = _check_reverse(reverse, source, target)
    ls2 = np.log(np.maximum(analysis.singular_values, 1e-12)) ** 2
    components = {
        "distortion": _anchor_distortion(source, target, t),
        "indicators": (analysis.source_functions**2) @ ls2,
        "descriptor": _neighbour_average(source, _descriptor_mismatch(source, target, t, spec=analysis.spec)),
    }
    reversed_, valid = _triangle_orientation(source, target, t)
    per_vertex = np.bincount(source.faces.ravel(), np.repeat(reversed_, 3), source.n_vertices)
    counted = np.bincount(source.faces.ravel(), np.repeat(valid, 3), source.n_vertices)
    components["flips"] = _neighbour_average(source, per_vertex / np.maximum(counted, 1))
    orientation = float(reversed_.sum() / max(valid.sum(), 1))
    reverse_orientation = None
    if rev is not None:
        back = rev[t]
        components["round_trip"] = np.linalg.norm(source.vertices - source.vertices[back], axis=1) / np.sqrt(
            source.area
        )
        r_rev, v_rev = _triangle_orientation(target, source, rev)
        reverse_orientation = float(r_rev.sum() / max(v_rev.sum(), 1))
    pair = analysis.correspondence if correspondence is None else correspondence
    fit = pair.orientation if pair is not None else orientation_of(source, target, t)
    verdict = orientation_verdict(
        orientation if reverse_orientation is None else 0.5 * (orientation + reverse_orientation)
    )
    if verdict == "mirrored" and not winding_decides(source, target):
        verdict = fit.verdict  # the winding of an open surface alone calls no map mirrored
    scored = [name for name in SCORE_TERMS if name in components]
    weight = sum(SCORE_TERMS[n][0] for n in scored)
    score = sum(SCORE_TERMS[n][0] * components[n] / SCORE_TERMS[n][1] for n in scored) / weight
    mass = source.voronoi_mass
    regions, labels = _regions(source, target, t, score, components, analysis, mass)
    return MapDiagnosis(
        source=source,
        target=target,
        map=t,
        score=score,
        components=components,
        regions=regions,
        orientation=orientation,
        flipped=verdict == "mirrored",
        verdict=verdict,
        analysis=analysis,
        reverse_orientation=reverse_orientation,
        region_labels=labels,
        correspondence=pair,
        swapped=fit.swapped,
    )


def region_summary(diagnosis: MapDiagnosis, n: int = 5) -> list[str]:
    """The first ``n`` regions as readable lines."""
    s, tg = diagnosis.source.name or "source", diagnosis.target.name or "target"
    return [f"region {i + 1}: {r.describe(s, tg)}" for i, r in enumerate(diagnosis.regions[:n])]
