"""The core object: a map between two shapes, :class:`Correspondence`.

A correspondence holds a source shape M, a target shape N, a point map
``T: M → N`` and the spectral spec its bases are solved for. The map is checked
once, and its direction resolved once, when the correspondence is made; every
analysis, diagnosis, error curve and picture of the map then shares it, and
what derives from it is made on first use and kept on it: the bases (per spec,
in a :class:`mapwidget.spectrum.BasisStore`), the analysis at each scale, the
diagnosis, the orientation verdict and the pictures' frames.

>>> import mapwidget as mw
>>> from mapwidget import datasets
>>> demo = datasets.demo_pair()
>>> pair = mw.Correspondence(demo.source, demo.target, demo.map)
>>> a = pair.analysis(30)                              # doctest: +SKIP
>>> hks = pair.with_spec(measure="hks").analysis(30)   # doctest: +SKIP
>>> d = pair.diagnosis()                               # doctest: +SKIP

The functions :func:`analyze_map`, :func:`diagnose_map`,
:func:`analyze_collection` and :func:`reconstruction_error` are thin
wrappers: each makes a correspondence and asks it.
"""

from __future__ import annotations

import copy
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .analysis import OPERATORS, CollectionAnalysis, MapAnalysis, checked_k, decompose, default_k_source
from .config import overriding
from .diagnosis import MapDiagnosis, diagnose
from .exceptions import MapWarning, outside_stacklevel
from .fmap import pullback
from .formats import ShapeLike, as_shape, base_hint
from .measures import MeasureLike
from .metrics import ErrorCurve, coverage, error_curve
from .orientation import MapOrientation, orientation_of
from .parallel import parallel_calls
from .progress import progress_bar
from .shape import Shape, check_indexable, check_map
from .spec import SpectralSpec, as_spec, pair_spec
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
            f"target vertex ({target.n_vertices}): it maps target -> source (like pyFM's p2p_21): give the shapes "
            "the other way round (on the command line, the target mesh first), or pass direction='backward'"
        )
    checked = check_map(t, source.n_vertices, target.n_vertices, name=name)
    hint = base_hint(checked, source, target)
    if hint:  # the CLI refuses such a file (load_map with both shapes); a map read without them says it here
        warnings.warn(f"{name}: {hint}", MapWarning, stacklevel=outside_stacklevel())
    return source, target, checked


class Correspondence:
    """A point map ``T: M → N`` between two shapes: the one object its analyses, diagnoses and views share.

    What derives from the pair is made on first use and kept here, as
    trimesh keeps what derives from a mesh: both bases (per spectral spec, in
    :attr:`store`), the analysis at each scale (:meth:`analysis`), the
    diagnosis (:meth:`diagnosis`), the orientation verdict and rigid fit
    (:attr:`orientation`), and what other layers derive from it, such as the
    pictures' view frames (:attr:`cache`).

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
    spec : SpectralSpec, optional
        What its eigenbases are solved for (measures, normalisation, HKS time,
        solver); default ``SpectralSpec()``, the normalised area measure.
        :meth:`with_spec` gives the same pair under another spec.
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
    spec : SpectralSpec
    store : BasisStore
        The bases solved for this correspondence (and those sharing the store), per spectral spec.
    cache : dict
        What other layers derive from the pair and keep with it (the
        pictures' view frames, keyed by their up setting); it goes with the
        pair, and a pair under another spec shares it.
    """

    def __init__(
        self,
        source: ShapeLike,
        target: ShapeLike,
        t: ArrayLike,
        *,
        spec: SpectralSpec | None = None,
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
        self.spec = as_spec(spec)
        self.store = BasisStore() if store is None else store
        self.cache: dict = {}
        self._shared: dict = {}  # what does not depend on the spec: the orientation
        self._analyses: dict[tuple, MapAnalysis] = {}
        self._diagnoses: dict[int, MapDiagnosis] = {}

    def __repr__(self) -> str:
        s, t = self.source, self.target
        spec = "" if self.spec == SpectralSpec() else f", {self.spec!r}"
        return (
            f"Correspondence({s.name or 'source'} ({s.n_vertices} v) -> {t.name or 'target'} ({t.n_vertices} v){spec})"
        )

    def with_spec(self, spec: SpectralSpec | None = None, **changes: Any) -> Correspondence:
        """The same pair and map under another spectral spec (nothing is checked or solved again).

        ``spec`` replaces this one's; keywords (``measure``, ``normalize``,
        ``hks_time``, ``solver``) change single fields of it. Bases, the view
        frames and the orientation are shared with this correspondence.
        """
        new = as_spec(self.spec if spec is None else spec)
        new = new.replace(**changes) if changes else new
        if new == self.spec:
            return self
        other = copy.copy(self)
        other.spec = new
        other._analyses, other._diagnoses = {}, {}
        return other

    @property
    def orientation(self) -> MapOrientation:
        """How the map orients the shapes: its handedness and rigid fit (:func:`mapwidget.orientation.map_orientation`)."""
        if "orientation" not in self._shared:
            self._shared["orientation"] = orientation_of(self.source, self.target, self.map)
        return self._shared["orientation"]

    def analysis(self, k: int = 30, *, k_source: int | None = None, operator: str = "area") -> MapAnalysis:
        """The SVD analysis of the map at scale ``k`` (paper Algorithm 1), made once per arguments.

        Parameters
        ----------
        k : int
            The scale: basis size on N. Small k gives global regions, large k localised ones.
        k_source : int, optional
            Basis size on M, default :func:`mapwidget.analysis.default_k_source`
            (``max(10 k, 100)`` capped by the mesh size).
        operator : {"area", "conformal"}
            See :data:`mapwidget.analysis.OPERATORS`.

        Returns
        -------
        MapAnalysis
            With ``analysis.correspondence`` this object. Bases come from
            :attr:`store`, solved there (or read from the disk cache) on first
            use; a smaller ``k`` is cut from a larger basis at hand.
        """
        if operator not in OPERATORS:
            raise ValueError(f"operator must be one of {sorted(OPERATORS)}, got {operator!r}")
        k = checked_k(k, self.target, extra=int(operator == "conformal"))
        key = (k, None if k_source is None else int(k_source), operator)
        if key not in self._analyses:
            ks = max(k, default_k_source(k, self.source.n_vertices)) if k_source is None else int(k_source)
            # the larger side first: a mesh shared by both sides under one measure is then solved once
            source_basis = self.store.basis(self.source, ks, self.spec, "source")
            target_basis = self.store.basis(self.target, k + (operator == "conformal"), self.spec, "target")
            # C = Φ_Mᵀ F_M Φ_N[t, :]: the pull-back of each target function, projected on M's basis
            C_full = source_basis.project(pullback(target_basis.eigenvectors, self.map))
            self._analyses[key] = decompose(
                C_full,
                source_basis,
                target_basis,
                k,
                operator=operator,
                source=self.source,
                target=self.target,
                map=self.map,
                spec=self.spec,
                correspondence=self,
            )
        return self._analyses[key]

    def diagnosis(self, k: int = 30, *, reverse: ArrayLike | None = None) -> MapDiagnosis:
        """Where the map is likely wrong, without ground truth (see :mod:`mapwidget.diagnosis`).

        Parameters
        ----------
        k : int
            Scale of the indicator component (default 30): ``self.analysis(k)``.
        reverse : (n_target,) array_like of int, optional
            A map N → M (e.g. the same method run the other way); adds the
            ``round_trip`` component and ``reverse_orientation``. Without it
            the diagnosis is made once per ``k`` and kept.

        Returns
        -------
        MapDiagnosis
        """
        if reverse is not None:
            return diagnose(self.analysis(k), reverse=reverse, correspondence=self)
        k = checked_k(k, self.target)
        if k not in self._diagnoses:
            self._diagnoses[k] = diagnose(self.analysis(k), correspondence=self)
        return self._diagnoses[k]

    def analyze(
        self, k: int = 30, *, k_source: int | None = None, operator: str = "area", **spectral: Any
    ) -> MapAnalysis:
        """Deprecated: :meth:`analysis` (and :meth:`with_spec` for another spec)."""
        _deprecated_method("Correspondence.analyze(...)", "Correspondence.analysis(k, ...)")
        return self._spectral(spectral).analysis(k, k_source=k_source, operator=operator)

    def diagnose(
        self, k: int = 30, *, reverse: ArrayLike | None = None, analysis: MapAnalysis | None = None, **spectral: Any
    ) -> MapDiagnosis:
        """Deprecated: :meth:`diagnosis` (and :meth:`with_spec` for another spec)."""
        _deprecated_method("Correspondence.diagnose(...)", "Correspondence.diagnosis(k, ...)")
        if analysis is not None:
            _same_map(analysis, self)
            return diagnose(analysis, reverse=reverse, correspondence=self)
        return self._spectral(spectral).diagnosis(k, reverse=reverse)

    def _spectral(self, spectral: dict) -> Correspondence:
        spec = spectral.pop("spec", None)
        changes = {name: value for name, value in spectral.items() if value is not None}
        return self.with_spec(spec, **changes) if spec is not None or changes else self

    def error_curve(
        self, t_true: ArrayLike, *, mask: ArrayLike | None = None, thresholds: ArrayLike | None = None
    ) -> ErrorCurve:
        """The map's cumulative geodesic error against a ground truth (see :func:`mapwidget.metrics.error_curve`)."""
        return error_curve(self.target, self.map, t_true, mask=mask, thresholds=thresholds)

    def coverage(self) -> float:
        """Fraction of the target's area the map reaches (see :func:`mapwidget.metrics.coverage`)."""
        return coverage(self.map, self.target)


def _deprecated_method(old: str, new: str) -> None:
    warnings.warn(f"{old} is deprecated and goes in the next release: use {new}", DeprecationWarning, stacklevel=3)


def _same_map(analysis: MapAnalysis, pair: Correspondence) -> None:
    if analysis.map is None or analysis.map.shape != pair.map.shape or np.any(analysis.map != pair.map):
        raise ValueError("analysis was made for another map; pass the analysis of t, or none")


def analyze_map(
    source: ShapeLike,
    target: ShapeLike,
    t: ArrayLike,
    k: int = 30,
    *,
    k_source: int | None = None,
    measure: MeasureLike | None = None,
    spec: SpectralSpec | None = None,
    operator: str = "area",
    direction: str = "forward",
    cache: bool = True,
    progress: bool | None = None,
    normalize: bool | None = None,
    hks_time: float | None = None,
    solver: str | None = None,
) -> MapAnalysis:
    """Analyse a point-to-point map ``T: M → N`` (paper Algorithm 1).

    ``Correspondence(source, target, t, spec=..., direction=...).analysis(k, ...)``.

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
    measure : str, array or tuple, optional
        The one spectral shortcut: a name from :data:`mapwidget.measures.MEASURES`
        (``"area"``, the default, ``"barycentric"``, ``"hks"``), a positive
        per-vertex array, or a tuple ``(source_measure, target_measure)``; it
        replaces ``spec``'s measure.
    spec : SpectralSpec, optional
        Everything the bases are solved for (measures, normalisation, HKS time,
        solver); default ``SpectralSpec()``.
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
    cache, progress
        How to run, for this call (:mod:`mapwidget.config`): ``cache=False``
        skips the disk cache, ``progress`` shows or hides the bars.
    normalize, hks_time, solver
        Deprecated (they go in the next release): pass ``spec=mw.SpectralSpec(...)``.

    Returns
    -------
    MapAnalysis
    """
    spec = pair_spec(spec, measure, where="analyze_map", normalize=normalize, hks_time=hks_time, solver=solver)
    with overriding(cache=cache, progress=progress):
        pair = Correspondence(source, target, t, spec=spec, direction=direction)
        return pair.analysis(k, k_source=k_source, operator=operator)


def diagnose_map(
    source: ShapeLike,
    target: ShapeLike,
    t: ArrayLike,
    *,
    reverse: ArrayLike | None = None,
    k: int = 30,
    measure: MeasureLike | None = None,
    spec: SpectralSpec | None = None,
    analysis: MapAnalysis | None = None,
    cache: bool = True,
    progress: bool | None = None,
    normalize: bool | None = None,
    hks_time: float | None = None,
    solver: str | None = None,
) -> MapDiagnosis:
    """Score where a map ``T: M → N`` is likely wrong, without ground truth.

    ``Correspondence(source, target, t, spec=...).diagnosis(k, reverse=...)``;
    see :mod:`mapwidget.diagnosis`.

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
    measure, spec
        The spectral spec of the indicator component, as in :func:`analyze_map`.
    analysis : MapAnalysis, optional
        Reuse an analysis of this map instead of computing one (its ``k`` and
        spec are then used, and its correspondence when it has one).
    cache, progress
        How to run, for this call (:mod:`mapwidget.config`).
    normalize, hks_time, solver
        Deprecated (they go in the next release): pass ``spec=mw.SpectralSpec(...)``.

    Returns
    -------
    MapDiagnosis
    """
    spec = pair_spec(spec, measure, where="diagnose_map", normalize=normalize, hks_time=hks_time, solver=solver)
    with overriding(cache=cache, progress=progress):
        pair = None if analysis is None else analysis.correspondence
        if not isinstance(pair, Correspondence) or not _same_pair(pair, source, target, t):
            pair = Correspondence(source, target, t, spec=spec if analysis is None else analysis.spec)
        if analysis is not None:
            _same_map(analysis, pair)
            return diagnose(analysis, reverse=reverse, correspondence=pair)
        return pair.diagnosis(k, reverse=reverse)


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
    measure: MeasureLike | None = None,
    spec: SpectralSpec | None = None,
    cache: bool = True,
    progress: bool | None = None,
    n_jobs: int | None = None,
    normalize: bool | None = None,
    hks_time: float | None = None,
    solver: str | None = None,
) -> CollectionAnalysis:
    """Analyse a collection of maps ``T_i: S_i → target`` jointly (paper §5.1).

    Parameters
    ----------
    sources : sequence of Shape-like
    target : Shape-like
    maps : sequence of (n_source_i,) int arrays
    k, k_source, measure, spec, cache, progress
        As in :func:`analyze_map`; one target basis serves every map.
    n_jobs : int, optional
        Source bases are computed in parallel with joblib; ``None`` is one job
        unless a ``joblib.parallel_config`` says otherwise (e.g. a Dask backend).
    normalize, hks_time, solver
        Deprecated (they go in the next release): pass ``spec=mw.SpectralSpec(...)``.

    Returns
    -------
    CollectionAnalysis
    """
    spec = pair_spec(spec, measure, where="analyze_collection", normalize=normalize, hks_time=hks_time, solver=solver)
    with overriding(cache=cache, progress=progress):
        shapes = [as_shape(s, f"source {i}") for i, s in enumerate(sources)]
        common = as_shape(target, "target")
        maps = list(maps)
        if len(maps) != len(shapes):
            raise ValueError(f"{len(shapes)} sources but {len(maps)} maps; give one map per source")
        if not shapes:
            raise ValueError("a collection needs at least one (source, map) pair")
        store = BasisStore()  # one target basis for every map
        pairs = [
            Correspondence(s, common, t, spec=spec, store=store, name=f"map {i}")
            for i, (s, t) in enumerate(zip(shapes, maps))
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
        return CollectionAnalysis([pair.analysis(k, k_source=kk) for pair, kk in zip(pairs, ks)])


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
    measure: MeasureLike | None = None,
    spec: SpectralSpec | None = None,
    cache: bool = True,
    progress: bool | None = None,
    normalize: bool | None = None,
    hks_time: float | None = None,
    solver: str | None = None,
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
    measure, spec, cache, progress
        As in :func:`analyze_map`.
    normalize, hks_time, solver
        Deprecated (they go in the next release): pass ``spec=mw.SpectralSpec(...)``.

    Returns
    -------
    ranks : (m,) int ndarray
    errors : (m,) ndarray, or (len(basis), m) for a sequence of bases
    """
    spec = pair_spec(spec, measure, where="reconstruction_error", normalize=normalize, hks_time=hks_time, solver=solver)
    with overriding(cache=cache, progress=progress):
        analysis = Correspondence(source, target, t, spec=spec).analysis(k, k_source=k_source)
        return analysis.reconstruction_error(ranks, basis=basis, units=units, n_samples=n_samples, seed=seed)
