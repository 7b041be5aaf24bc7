"""The core object: a map between two shapes, :class:`Correspondence`.

A correspondence holds a source shape M, a target shape N and a point map
``T: M → N``. The map is checked once, and its direction resolved once, when
the correspondence is made; every analysis, diagnosis, error curve and view of
the map then shares it. Eigenbases are solved per :class:`mapwidget.SpectralSpec`
on first use and kept (:class:`mapwidget.spectrum.BasisStore`), so a second
analysis at another scale or measure solves only what it lacks.

>>> import mapwidget as mw
>>> from mapwidget import datasets
>>> demo = datasets.demo_pair()
>>> pair = mw.Correspondence(demo.source, demo.target, demo.map)
>>> a = pair.analyze(30)                     # doctest: +SKIP
>>> hks = a.with_options(measure="hks")      # doctest: +SKIP
>>> d = pair.diagnose()                      # doctest: +SKIP

The functions :func:`analyze_map`, :func:`diagnose_map`,
:func:`analyze_collection` and :func:`reconstruction_error` are thin
wrappers: each makes a correspondence and asks it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from .analysis import CollectionAnalysis, MapAnalysis, checked_k, default_k_source
from .config import overriding
from .diagnosis import MapDiagnosis, diagnose
from .io import ShapeLike, as_shape
from .measures import DEFAULT_HKS_TIME, MeasureLike
from .metrics import ErrorCurve, coverage, error_curve
from .parallel import parallel_calls
from .progress import progress_bar
from .shape import Shape, check_indexable, check_map
from .spec import SpectralSpec, as_spec
from .spectrum import BasisStore, solve_basis

__all__ = [
    "Correspondence",
    "DIRECTIONS",
    "oriented",
    "analyze_map",
    "diagnose_map",
    "analyze_collection",
    "reconstruction_error",
]

#: The ``direction`` values of :class:`Correspondence` and :func:`analyze_map`.
DIRECTIONS = {
    "forward": "t has one entry per source vertex, a target vertex: T maps source -> target (mapwidget's convention)",
    "backward": "t has one entry per target vertex, a source vertex: T maps target -> source (pyFM's p2p_21); "
    "the analysis is of that map, with source and target swapped",
}


def oriented(
    source: Shape, target: Shape, t: ArrayLike, direction: str, name: str = "map"
) -> tuple[Shape, Shape, np.ndarray]:
    """``(source, target, t)`` of the map in the direction it pulls functions back, validated.

    A map whose length fits neither shape gets one error naming both counts;
    one that fits only the other direction is told to pass ``direction``.
    """
    if direction not in DIRECTIONS:
        raise ValueError(f"direction must be one of {sorted(DIRECTIONS)}, got {direction!r}")
    check_indexable(source, "source")
    check_indexable(target, "target")
    n = np.asarray(t).size
    if n not in (source.n_vertices, target.n_vertices):
        raise ValueError(
            f"{name} has {n} entries but the source shape has {source.n_vertices} vertices and the target "
            f"{target.n_vertices}: it fits neither direction (a map has one entry per vertex of the shape it starts on)"
        )
    if direction == "backward":
        if n != target.n_vertices:
            raise ValueError(
                f"direction='backward' needs one entry per target vertex ({target.n_vertices}), but the {name} has "
                f"{n}, as many as the source has vertices: it goes source -> target; use direction='forward'"
            )
        return target, source, check_map(t, target.n_vertices, source.n_vertices, name=f"{name} (target -> source)")
    if n != source.n_vertices:
        raise ValueError(
            f"{name} has {n} entries but the source shape has {source.n_vertices} vertices; it has one entry per "
            f"target vertex ({target.n_vertices}): if it maps target -> source (like pyFM's p2p_21), "
            "pass direction='backward'"
        )
    return source, target, check_map(t, source.n_vertices, target.n_vertices, name=name)


class Correspondence:
    """A point map ``T: M → N`` between two shapes: the object its analyses, diagnoses and views share.

    Parameters
    ----------
    source, target : Shape, mesh object, (vertices, faces) or path
        M and N.
    t : array_like of int
        The map: one target vertex per source vertex (``direction="forward"``),
        or one source vertex per target vertex (``"backward"``, pyFM's
        ``p2p_21``; the correspondence is then of that map, with the shapes
        swapped). Checked here, once, with the one-line errors of
        :func:`mapwidget.check_map`.
    direction : {"forward", "backward"}
        See :data:`DIRECTIONS`.
    store : BasisStore, optional
        Share solved bases with other correspondences (the maps of one pair,
        a collection's target); default a store of its own.
    name : str
        What error messages call the map.

    Attributes
    ----------
    source, target : Shape
        M and N, in the direction the map pulls functions back.
    map : (n_source,) int64 ndarray, read-only
        ``map[x]`` is the vertex of N that vertex x of M goes to.
    store : BasisStore
        The bases solved for this correspondence, per spectral spec.
    """

    def __init__(
        self,
        source: ShapeLike,
        target: ShapeLike,
        t: ArrayLike,
        *,
        direction: str = "forward",
        store: BasisStore | None = None,
        name: str = "map",
    ):
        source = as_shape(source, "source")
        target = as_shape(target, "target")
        self.source, self.target, checked = oriented(source, target, t, direction, name)
        checked = np.array(checked, dtype=np.int64, copy=True)
        checked.setflags(write=False)
        self.map = checked
        self.store = BasisStore() if store is None else store

    def __repr__(self) -> str:
        s, t = self.source, self.target
        return f"Correspondence({s.name or 'source'} ({s.n_vertices} v) -> {t.name or 'target'} ({t.n_vertices} v))"

    def analyze(
        self,
        k: int = 30,
        *,
        k_source: int | None = None,
        operator: str = "area",
        spec: SpectralSpec | None = None,
        measure: MeasureLike | None = None,
        normalize: bool | None = None,
        hks_time: float | None = None,
        solver: str | None = None,
    ) -> MapAnalysis:
        """The SVD analysis of the map at scale ``k`` (paper Algorithm 1).

        Parameters
        ----------
        k : int
            The scale: basis size on N. Small k gives global regions, large k localised ones.
        k_source : int, optional
            Basis size on M, default :func:`mapwidget.analysis.default_k_source`
            (``max(10 k, 100)`` capped by the mesh size).
        operator : {"area", "conformal"}
            See :data:`mapwidget.analysis.OPERATORS`.
        spec : SpectralSpec, optional
            Measures, normalisation, HKS time and solver; default ``SpectralSpec()``
            (area measure). ``measure``, ``normalize``, ``hks_time`` and
            ``solver`` change single fields of it.

        Returns
        -------
        MapAnalysis
            With ``analysis.correspondence`` this object and ``analysis.spec`` the spec.
        """
        spec = as_spec(spec, measure=measure, normalize=normalize, hks_time=hks_time, solver=solver)
        return MapAnalysis.from_pair(
            self.source,
            self.target,
            self.map,
            k,
            k_source=k_source,
            operator=operator,
            spec=spec,
            store=self.store,
            correspondence=self,
        )

    def diagnose(
        self,
        k: int = 30,
        *,
        reverse: ArrayLike | None = None,
        analysis: MapAnalysis | None = None,
        spec: SpectralSpec | None = None,
        measure: MeasureLike | None = None,
        normalize: bool | None = None,
        hks_time: float | None = None,
        solver: str | None = None,
    ) -> MapDiagnosis:
        """Where the map is likely wrong, without ground truth (see :mod:`mapwidget.diagnosis`).

        Parameters
        ----------
        k : int
            Scale of the indicator component (default 30).
        reverse : (n_target,) array_like of int, optional
            A map N → M (e.g. the same method run the other way); adds the
            ``round_trip`` component and ``reverse_orientation``.
        analysis : MapAnalysis, optional
            An analysis of this map to take the indicators from (its ``k`` and
            spec are then used); default ``self.analyze(k, spec=...)``.
        spec, measure, normalize, hks_time, solver
            For the indicator analysis, as in :meth:`analyze`.

        Returns
        -------
        MapDiagnosis
        """
        if analysis is None:
            analysis = self.analyze(
                k, spec=spec, measure=measure, normalize=normalize, hks_time=hks_time, solver=solver
            )
        elif analysis.map is None or analysis.map.shape != self.map.shape or np.any(analysis.map != self.map):
            raise ValueError("analysis was made for another map; pass the analysis of t, or none")
        return diagnose(analysis, reverse=reverse, correspondence=self)

    def error_curve(
        self, t_true: ArrayLike, *, mask: ArrayLike | None = None, thresholds: ArrayLike | None = None
    ) -> ErrorCurve:
        """The map's cumulative geodesic error against a ground truth (see :func:`mapwidget.error_curve`)."""
        return error_curve(self.target, self.map, t_true, mask=mask, thresholds=thresholds)

    def coverage(self) -> float:
        """Fraction of the target's area the map reaches (see :func:`mapwidget.coverage`)."""
        return coverage(self.map, self.target)


def _spec(measure, normalize, hks_time, solver) -> SpectralSpec:
    return SpectralSpec(measure, normalize=normalize, hks_time=hks_time, solver=solver)


def analyze_map(
    source: ShapeLike,
    target: ShapeLike,
    t: ArrayLike,
    k: int = 30,
    *,
    k_source: int | None = None,
    measure: MeasureLike = "area",
    operator: str = "area",
    direction: str = "forward",
    normalize: bool = True,
    hks_time: float = DEFAULT_HKS_TIME,
    solver: str = "auto",
    cache: bool = True,
    progress: bool | None = None,
) -> MapAnalysis:
    """Analyse a point-to-point map ``T: M → N`` (paper Algorithm 1).

    ``Correspondence(source, target, t, direction=direction).analyze(k, ...)``.

    Parameters
    ----------
    source, target : Shape, mesh object, (vertices, faces) or path
        M and N.
    t : (n_source,) array_like of int
        ``t[x]`` is the vertex of N that vertex x of M maps to.
    k : int
        The scale: basis size on N (default 30). Small k gives global regions,
        large k localised ones.
    k_source : int, optional
        Basis size on M, default :func:`mapwidget.analysis.default_k_source`:
        ``max(10 k, 100)`` capped by the mesh size.
    measure : str, array or tuple
        A name from :data:`mapwidget.measures.MEASURES` (``"area"``, the
        default, ``"barycentric"``, ``"hks"``) or a positive per-vertex array;
        a tuple ``(source_measure, target_measure)`` gives different measures
        on the two shapes.
    operator : {"area", "conformal"}
        ``"area"`` (default): the paper's analysis of ``C``, singular values
        compare L² norms under the measure. ``"conformal"``: the conformal shape
        difference of Rustamov et al. 2013, singular values compare Dirichlet
        energies, so its leading functions mark where the map distorts angles
        (a conformal map scores 1 everywhere however it changes area). See
        :data:`mapwidget.analysis.OPERATORS`.
    direction : {"forward", "backward"}
        Which way ``t`` goes; see :data:`DIRECTIONS`. ``"backward"``: ``t`` has
        one entry per *target* vertex holding a source vertex (pyFM's
        ``p2p_21`` for ``FunctionalMapping(source, target)``). The analysis is
        then of that map, so ``analysis.source`` is the given target: the
        method analyses a map in the direction it pulls functions back.
    normalize, hks_time, solver
        The spectral options (:class:`mapwidget.SpectralSpec`): measures scaled
        to total mass 1 (default), the diffusion time of the ``"hks"``
        measure, the eigensolver (table in :mod:`mapwidget.solvers`).
    cache, progress
        How to run, for this call (:mod:`mapwidget.config`): ``cache=False``
        skips the disk cache, ``progress`` shows or hides the bars.

    Returns
    -------
    MapAnalysis
    """
    with overriding(cache=cache, progress=progress):
        spec = _spec(measure, normalize, hks_time, solver)
        pair = Correspondence(source, target, t, direction=direction)
        return pair.analyze(k, k_source=k_source, operator=operator, spec=spec)


def diagnose_map(
    source: ShapeLike,
    target: ShapeLike,
    t: ArrayLike,
    *,
    reverse: ArrayLike | None = None,
    k: int = 30,
    measure: MeasureLike = "area",
    normalize: bool = True,
    hks_time: float = DEFAULT_HKS_TIME,
    solver: str = "auto",
    analysis: MapAnalysis | None = None,
    cache: bool = True,
    progress: bool | None = None,
) -> MapDiagnosis:
    """Score where a map ``T: M → N`` is likely wrong, without ground truth.

    ``Correspondence(source, target, t).diagnose(...)``; see :mod:`mapwidget.diagnosis`.

    Parameters
    ----------
    source, target : Shape, mesh object, (vertices, faces) or path
        M and N.
    t : (n_source,) array_like of int
        The map M → N.
    reverse : (n_target,) array_like of int, optional
        A map N → M (e.g. the same method run the other way); adds the
        ``round_trip`` component and ``reverse_orientation``.
    k : int
        Scale of the indicator component (default 30).
    measure, normalize, hks_time, solver
        The spectral options of the indicator component, as in :func:`analyze_map`.
    analysis : MapAnalysis, optional
        Reuse an analysis of this map instead of computing one (its ``k`` and
        spec are then used, and its correspondence when it has one).
    cache, progress
        How to run, for this call (:mod:`mapwidget.config`).

    Returns
    -------
    MapDiagnosis
    """
    with overriding(cache=cache, progress=progress):
        pair = analysis.correspondence if analysis is not None else None
        if not isinstance(pair, Correspondence) or not _same_pair(pair, source, target, t):
            pair = Correspondence(source, target, t)
        spec = _spec(measure, normalize, hks_time, solver)
        return pair.diagnose(k, reverse=reverse, analysis=analysis, spec=spec)


def _same_pair(pair: Correspondence, source, target, t) -> bool:
    """Whether ``pair`` is already the correspondence of these inputs (its map need not be checked again)."""
    if not (isinstance(source, Shape) and isinstance(target, Shape)):
        return False
    if pair.source.fingerprint != source.fingerprint or pair.target.fingerprint != target.fingerprint:
        return False
    t = np.asarray(t)
    return t.shape == pair.map.shape and bool(np.all(t == pair.map))


def analyze_collection(
    sources: Sequence[ShapeLike],
    target: ShapeLike,
    maps: Sequence[ArrayLike],
    k: int = 30,
    *,
    k_source: int | None = None,
    measure: MeasureLike = "area",
    normalize: bool = True,
    hks_time: float = DEFAULT_HKS_TIME,
    solver: str = "auto",
    cache: bool = True,
    progress: bool | None = None,
    n_jobs: int | None = None,
) -> CollectionAnalysis:
    """Analyse a collection of maps ``T_i: S_i → target`` jointly (paper §5.1).

    Parameters
    ----------
    sources : sequence of Shape-like
    target : Shape-like
    maps : sequence of (n_source_i,) int arrays
    k, k_source, measure, normalize, hks_time, solver, cache, progress
        As in :func:`analyze_map`; one target basis serves every map.
    n_jobs : int, optional
        Source bases are computed in parallel with joblib; ``None`` is one job
        unless a ``joblib.parallel_config`` says otherwise (e.g. a Dask backend).

    Returns
    -------
    CollectionAnalysis
    """
    with overriding(cache=cache, progress=progress):
        shapes = [as_shape(s, f"source {i}") for i, s in enumerate(sources)]
        common = as_shape(target, "target")
        maps = list(maps)
        if len(maps) != len(shapes):
            raise ValueError(f"{len(shapes)} sources but {len(maps)} maps; give one map per source")
        if not shapes:
            raise ValueError("a collection needs at least one (source, map) pair")
        spec = _spec(measure, normalize, hks_time, solver)
        store = BasisStore()  # one target basis for every map
        pairs = [
            Correspondence(s, common, t, store=store, name=f"map {i}") for i, (s, t) in enumerate(zip(shapes, maps))
        ]
        k = checked_k(k, common)
        store.basis(common, k, spec, "target")
        ks = [max(k, default_k_source(k, s.n_vertices)) if k_source is None else int(k_source) for s in shapes]
        calls = [(s, kk, spec, "source") for s, kk in zip(shapes, ks)]
        # parallel workers draw no bars of their own (see parallel_calls): this one counts the shapes
        with progress_bar(len(calls), "eigenbases of the sources", unit="shape") as bar:
            bases = parallel_calls(solve_basis, calls, n_jobs, on_result=lambda: bar.update(1))
        for s, b in zip(shapes, bases):
            store.add(s, spec, b, "source")
        return CollectionAnalysis([pair.analyze(k, k_source=kk, spec=spec) for pair, kk in zip(pairs, ks)])


def reconstruction_error(
    source: ShapeLike,
    target: ShapeLike,
    t: ArrayLike,
    k: int = 200,
    *,
    ranks: Sequence[int] | None = None,
    k_source: int | None = None,
    basis: str | Sequence[str] = "singular",
    units: str = "edges",
    n_samples: int | None = 2000,
    seed: int = 0,
    measure: MeasureLike = "area",
    normalize: bool = True,
    hks_time: float = DEFAULT_HKS_TIME,
    solver: str = "auto",
    cache: bool = True,
    progress: bool | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Mean geodesic error of the map rebuilt from its rank-r summary (paper §4.5, Fig. 7).

    ``analyze_map(source, target, t, k, ...).reconstruction_error(ranks, ...)``;
    see :meth:`mapwidget.MapAnalysis.reconstruction_error`.

    Parameters
    ----------
    source, target : Shape-like
    t : (n_source,) int ndarray
    k : int
        Scale of the functional map (paper: 200).
    ranks : sequence of int, optional
        Ranks r to evaluate; default those of :data:`mapwidget.analysis.DEFAULT_RANKS` up to k, and k.
    k_source : int, optional
        Basis size on the source, default as in :func:`analyze_map`
        (``max(10 k, 100)`` capped by the mesh size). With ``k_source = k``
        (the paper's square setting) every function of M's first k that N's
        first k cannot represent enters the rebuild, and the error grows near
        ``r = k``.
    basis : {"singular", "laplace"} or sequence of them
        Which r functions rebuild the map (see :meth:`mapwidget.MapAnalysis.reconstruct_map`).
    units : {"edges", "sqrt_area"}
        Default: in units of the target's mean edge length.
    n_samples : int, optional
        Source vertices at which the error is measured (all when fewer, or ``None``).
    seed : int
        Seed of the sample.
    measure, normalize, hks_time, solver, cache, progress
        As in :func:`analyze_map`.

    Returns
    -------
    ranks : (m,) int ndarray
    errors : (m,) ndarray, or (len(basis), m) for a sequence of bases
    """
    analysis = analyze_map(
        source,
        target,
        t,
        k=k,
        k_source=k_source,
        measure=measure,
        normalize=normalize,
        hks_time=hks_time,
        solver=solver,
        cache=cache,
        progress=progress,
    )
    return analysis.reconstruction_error(ranks, basis=basis, units=units, n_samples=n_samples, seed=seed)
