"""The inspectors' state: traits and what derives from them, with no widgets in it.

Each inspector is a model of this module and a set of views that observe it
(:mod:`mapwidget.viz.inspector`, :mod:`mapwidget.viz.compare`,
:mod:`mapwidget.viz.collection`). A model can be made and driven without a
front end (the tests do, and so would another renderer): set a trait and the
derived state follows; a value a trait cannot take raises a one-line
``TraitError`` naming the allowed values, and nothing changes.

What the inspectors share lives in the base classes: :class:`ColourState`
(``cmap``, ``color_range``), :class:`SelectionState` (``index``, ``end``, the
position they name), :class:`TextureState` (``pattern_size``) and
:class:`UpState` (``up``). Which views each offers and what their pictures show come
from the one registry, :data:`mapwidget.viz.display.VIEWS`: a model keeps
state, and :meth:`MapModel.picture` asks the registry for the picture of it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from traitlets import Any as AnyTrait
from traitlets import Bool, HasTraits, Int, List, TraitError, Tuple, Unicode, validate
from traitlets import Float as FloatTrait

from ..analysis import OPERATORS, MapAnalysis, decompose, explicit_k_source
from ..axes import checked_up
from ..config import overriding, up_setting
from ..correspondence import Correspondence
from ..diagnosis import MapDiagnosis
from ..measures import MEASURES
from ..metrics import geodesic_error
from ..nearest import nearest_neighbors
from ..spec import SpectralSpec, pair_spec
from .camera import PairViews
from .colors import DEFAULT_CMAP, checked_range
from .display import DEFAULT_FUNCTIONS, VIEWS, Selection, Subject, menu_positions, offered_views
from .paints import PATTERN_SIZE, checked_pattern_size, frames_of, indicator_paint, needs_shapes
from .picture import Picture

__all__ = [
    "Model",
    "ColourState",
    "SelectionState",
    "TextureState",
    "UpState",
    "MapModel",
    "one_of",
    "up_trait_value",
    "up_from_trait",
]


def one_of(name, value, allowed):
    """``value``, or a one-line TraitError naming the allowed values."""
    if value not in allowed:
        raise TraitError(f"{name} must be one of {', '.join(map(repr, allowed))}; got {value!r}")
    return value


class Model(HasTraits):
    """State traits with one path for a change: its consequences, then each view once.

    A subclass lists its state traits in ``STATE`` and implements
    :meth:`_consequences` (what a change implies for the derived state; it may
    set other traits). Views register with :meth:`add_view` a callback that
    receives the set of traits that changed: a change that sets others (a new
    ``k`` clamping ``index``) reaches every view once, with all of them.
    """

    STATE: tuple[str, ...] = ()
    _ready = False

    def _start_state(self) -> None:
        """Open the change path; call once the traits hold their first values."""
        self._dirty: set[str] = set()
        self._busy = False
        self._views: list = []
        self.observe(self._on_state, names=list(self.STATE))
        self._ready = True

    def add_view(self, callback) -> None:
        """Call ``callback(changed_names)`` after every change of the state (and its consequences)."""
        self._views.append(callback)

    def _on_state(self, change) -> None:
        name = change["name"]
        outer = not self._busy
        self._busy = True
        try:
            self._dirty.add(name)
            self._consequences(name)
            if outer:
                dirty, self._dirty = self._dirty, set()
                for view in self._views:
                    view(dirty)
        finally:
            if outer:
                self._busy = False

    def _consequences(self, name: str) -> None:
        """What a change of ``name`` implies for the derived state (nothing by default)."""


class ColourState(Model):
    """``cmap`` and ``color_range``: the colours of the indicator values."""

    cmap = Unicode(DEFAULT_CMAP, help="any matplotlib colour map name").tag(sync=True)
    color_range = Tuple(FloatTrait(), FloatTrait(), default_value=None, allow_none=True).tag(sync=True)

    @validate("cmap")
    def _valid_cmap(self, proposal):
        from matplotlib import colormaps  # noqa: PLC0415  (matplotlib is a core dependency, imported on first use)

        value = proposal["value"]
        if value not in colormaps:
            raise TraitError(f"cmap must be a matplotlib colour map name such as 'RdBu_r' or 'viridis'; got {value!r}")
        return value

    @validate("color_range")
    def _valid_color_range(self, proposal):
        value = proposal["value"]
        if value is None:
            return None
        try:
            return checked_range(value)
        except (TypeError, ValueError) as exc:
            raise TraitError(
                f"color_range must be None (automatic) or (low, high) with low < high; got {value!r}"
            ) from exc


class SelectionState(ColourState):
    """``index`` from an ``end``: which indicator is shown, at a scale :meth:`_scale`."""

    index = Int(1, help="position of the shown indicator from the end, 1..k").tag(sync=True)
    end = Unicode("stretch", help="'stretch' or 'shrink'").tag(sync=True)

    def _scale(self) -> int:
        """The k that bounds ``index``."""
        raise NotImplementedError

    @validate("index")
    def _valid_index(self, proposal):
        v, k = proposal["value"], self._scale()
        if self._ready and not 1 <= v <= k:
            raise TraitError(f"index must be in 1..{k} (the scale k = {k}); got {v}")
        return v

    @validate("end")
    def _valid_end(self, proposal):
        return one_of("end", proposal["value"], ("stretch", "shrink"))

    def position(self, k: int) -> int:
        """The shown indicator's position in the descending singular values (0-based), at scale k."""
        i = self.index - 1
        return i if self.end == "stretch" else k - 1 - i


class TextureState(Model):
    """``pattern_size``: the edge of a check of the texture view (:func:`mapwidget.viz.paints.texture_paint`)."""

    pattern_size = FloatTrait(PATTERN_SIZE, help="edge of a texture check (fraction of the radius)").tag(sync=True)

    @validate("pattern_size")
    def _valid_pattern_size(self, proposal):
        try:
            return checked_pattern_size(proposal["value"])
        except ValueError as exc:
            raise TraitError(str(exc)) from None


def up_trait_value(up):
    """An up setting as the ``up`` trait holds it (JSON for the front end): ``"auto"`` or an axis
    name, a direction as 3 floats, a view frame as 9 (row by row); None is the configured default."""
    value = up_setting(None) if up is None else up
    if isinstance(value, str):
        return checked_up(value)
    checked_up(value)  # one line naming what is allowed
    return tuple(float(x) for x in np.asarray(value, dtype=np.float64).ravel())


def up_from_trait(value):
    """The ``up`` trait's value as :func:`mapwidget.viz.camera.pair_views` takes it (9 numbers are a frame)."""
    return np.reshape(value, (3, 3)) if isinstance(value, tuple) and len(value) == 9 else value


class UpState(Model):
    """``up``: how the pictures stand the anchor shape (the table in :mod:`mapwidget.axes`)."""

    up = AnyTrait("auto", help="'auto', an axis '+x'..'-z', or a direction (3 numbers)").tag(sync=True)

    @validate("up")
    def _valid_up(self, proposal):
        try:
            return up_trait_value(proposal["value"])
        except ValueError as exc:
            raise TraitError(str(exc)) from None


def _checked_vertex(name, value, n):
    if value is not None and not 0 <= value < n:
        raise TraitError(f"{name} must be a source vertex in 0..{n - 1} (or None); got {value}")
    return value


class MapModel(SelectionState, TextureState, UpState):
    """The state of an inspector of one map ``T: M → N``, and what derives from it.

    Parameters
    ----------
    source : Shape-like or MapAnalysis
        M, or a finished analysis (then ``target`` and ``t`` are not given).
    target : Shape-like, optional
    t : (n_source,) int array, optional
    k : int
        Initial scale.
    k_max : int, optional
        Largest scale (the bases are solved once for it); default ``max(k, 60)``.
    measure : str, array or tuple, optional
        As in :func:`mapwidget.analyze_map`: the shortcut for ``spec``'s measure.
    spec : SpectralSpec, optional
        What the bases are solved for (default ``SpectralSpec()``).
    k_source : int, optional
        Basis size on M; default the one :func:`mapwidget.analyze_map` takes at each k.
    operator : {"area", "conformal"}
    diagnosis : MapDiagnosis, optional
        A diagnosis of this map; otherwise made the first time a view needs it.
    t_true, mask : (n_source,) ndarray, optional
        Ground truth: adds the ``"error"`` view.
    up : str or 3 numbers, optional
        The source's up (:mod:`mapwidget.axes`); default the configured one
        (``"auto"``). The target is laid beside it by the map
        (:func:`mapwidget.viz.camera.pair_views`).
    landmarks : sequence of int
    cache, progress
        How to run its solves (:mod:`mapwidget.config`).
    normalize, hks_time, solver
        Deprecated (they go in the next release): pass ``spec=``.

    Attributes
    ----------
    analysis : MapAnalysis
        The analysis at the current scale, ``correspondence.analysis(k)``, so its
        numbers are those of ``analyze_map`` at that ``k``.
    full : MapAnalysis
        The analysis at the largest scale, for the current measure and operator.
    correspondence : Correspondence or None
    views, measures : tuple of str
    frames : PairViews
        The view frames of source and target for the current ``up``
        (:func:`mapwidget.viz.camera.pair_views`); ``frames.note`` is what the pictures say.
    """

    k = Int(30, help="the scale").tag(sync=True)
    measure = Unicode("area").tag(sync=True)
    operator = Unicode("area").tag(sync=True)
    global_view = Bool(False).tag(sync=True)
    linked = Bool(True).tag(sync=True)
    selected_vertex = Int(None, allow_none=True).tag(sync=True)
    landmarks = List(Int()).tag(sync=True)
    lines = Bool(False).tag(sync=True)
    wireframe = Bool(False).tag(sync=True)
    view = Unicode("indicators").tag(sync=True)

    #: The state traits, in the order the inspector lists them.
    STATE: tuple[str, ...] = (
        "index",
        "end",
        "k",
        "measure",
        "operator",
        "cmap",
        "color_range",
        "global_view",
        "linked",
        "selected_vertex",
        "landmarks",
        "lines",
        "wireframe",
        "view",
        "pattern_size",
        "up",
    )

    def __init__(
        self,
        source: Any,
        target: Any = None,
        t: Any = None,
        k: int = 30,
        k_max: int | None = None,
        measure: Any = None,
        *,
        spec: SpectralSpec | None = None,
        k_source: int | None = None,
        operator: str = "area",
        diagnosis: MapDiagnosis | None = None,
        t_true: Any = None,
        mask: Any = None,
        up: Any = None,
        landmarks: Any = (),
        cmap: str = DEFAULT_CMAP,
        cache: bool = True,
        progress: bool | None = None,
        normalize: bool | None = None,
        hks_time: float | None = None,
        solver: str | None = None,
    ):
        self._ready = False
        self._run = {"cache": cache, "progress": progress}
        if diagnosis is not None and not isinstance(diagnosis, MapDiagnosis):
            raise TypeError(
                f"diagnosis must be a MapDiagnosis (from mapwidget.diagnose_map), got {type(diagnosis).__name__}"
            )
        if isinstance(source, MapAnalysis):
            needs_shapes(source, "MapInspector")
            full = source
            k = source.k
            self._k_source = explicit_k_source(source)
        else:
            if target is None or t is None:
                raise TypeError(
                    "MapInspector(source, target, t, ...) needs the target shape and the map, or a MapAnalysis"
                )
            spec = pair_spec(spec, measure, where="MapInspector", normalize=normalize, hks_time=hks_time, solver=solver)
            k_max = max(k, 60) if k_max is None else int(k_max)
            self._k_source = k_source
            with overriding(**self._run):
                full = Correspondence(source, target, t, spec=spec).analysis(
                    k_max, k_source=k_source, operator=operator
                )
        spec = full.spec
        if diagnosis is not None and (
            full.map is None or diagnosis.map.shape != full.map.shape or np.any(diagnosis.map != full.map)
        ):
            raise ValueError("diagnosis was made for another map than the inspector's")
        self.full = full
        #: The two shapes (every analysis of the inspector is of these).
        self.source, self.target = needs_shapes(full, "MapInspector")
        self.diagnosis = diagnosis
        self._next_full: MapAnalysis | None = None
        self._truth_error = None
        self._truth_known = 0
        if t_true is not None:
            if full.map is None:
                raise ValueError("the error view needs the point map; this analysis was made from a matrix")
            err, idx = geodesic_error(self.target, full.map, t_true, mask=mask, units="sqrt_area")
            # unknown vertices show their nearest known vertex's error (a display choice, said in the label)
            src = self.source.vertices
            self._truth_error = err[nearest_neighbors(src[idx], src)]
            self._truth_known = idx.size
        # the analysis' own measure: a name, or "custom" for an array or a (source, target) pair
        label = spec.measure if spec is not None and isinstance(spec.measure, str) else "custom"
        self._own_spec = spec
        self.measures = tuple(MEASURES) + (() if label in MEASURES else ("custom",))
        # a functional map given as a matrix has no point map to diagnose or transfer
        has = {"analysis"} | ({"map", "diagnosis"} if full.map is not None else set())
        self._has = frozenset(has | ({"truth"} if t_true is not None else set()))
        self.views: tuple[str, ...] = offered_views(self._has)
        self.analysis = self._at(full, min(k, full.max_k))
        up = up_trait_value(up)
        # the view frames of both shapes: the target laid beside the source by the map
        self.frames = self._frames_for(up)
        super().__init__(
            k=self.analysis.k,
            measure=label,
            operator=full.operator,
            cmap=cmap,
            landmarks=[int(x) for x in landmarks],
            up=up,
        )
        self._start_state()

    def _frames_for(self, up) -> PairViews:
        return frames_of(self.full, up=up_from_trait(up))

    def _at(self, full: MapAnalysis, k: int) -> MapAnalysis:
        """``full``'s correspondence analysed at scale ``k`` (a matrix-only analysis: its matrix, decomposed at k)."""
        if full.correspondence is None:
            return decompose(
                full.C_full,
                full.source_basis,
                full.target_basis,
                k,
                operator=full.operator,
                source=full.source,
                target=full.target,
            )
        with overriding(**self._run):
            return full.correspondence.analysis(k, k_source=self._k_source, operator=full.operator)

    @property
    def correspondence(self) -> Correspondence | None:
        return self.full.correspondence

    @property
    def max_k(self) -> int:
        return self.full.max_k

    @property
    def selected_index(self) -> int:
        """Position of the shown singular vector in the descending order (0-based)."""
        return self.position(self.analysis.k)

    def _scale(self) -> int:
        # the trait's own value, so that inside hold_trait_notifications a new k and index are checked together
        return self.k

    # -- validation: a bad value raises one line and changes nothing -------------------------
    @validate("k")
    def _valid_k(self, proposal):
        v = proposal["value"]
        if self._ready and not 2 <= v <= self.full.max_k:
            raise TraitError(
                f"k must be in 2..{self.full.max_k} (the largest scale solved; make the inspector with a "
                f"larger k_max= for more); got {v}"
            )
        return v

    @validate("measure", "operator")
    def _valid_analysis(self, proposal):
        # The new analysis is made here, so that a failure leaves the old one in place;
        # only a value that really changes re-solves.
        name, v = proposal["trait"].name, proposal["value"]
        if not self._ready or v == getattr(self, name):
            return v
        measure, operator = (v, self.operator) if name == "measure" else (self.measure, v)
        one_of("measure", measure, self.measures)
        one_of("operator", operator, tuple(OPERATORS))
        if self.full.map is None or self.full.spec is None:
            raise TraitError(
                f"{name} cannot change: this analysis has no point map and spectral spec to solve again "
                "(a functional map given as a matrix)"
            )
        spec = self._own_spec if measure == "custom" else self.full.spec.replace(measure=measure)
        pair = self.full.correspondence
        assert pair is not None  # an analysis with a point map and a spec comes from a correspondence
        with overriding(**self._run):
            self._next_full = pair.with_spec(spec).analysis(self.full.max_k, k_source=self._k_source, operator=operator)
        return v

    @validate("global_view")
    def _valid_global(self, proposal):
        if proposal["value"] and self.full.map is None:
            raise TraitError("the global view needs the point map; this analysis was made from a matrix")
        return proposal["value"]

    @validate("selected_vertex")
    def _valid_vertex(self, proposal):
        return _checked_vertex("selected_vertex", proposal["value"], self.source.n_vertices)

    @validate("landmarks")
    def _valid_landmarks(self, proposal):
        n = self.source.n_vertices
        bad = [x for x in proposal["value"] if not 0 <= x < n]
        if bad:
            raise TraitError(f"landmarks must be source vertices in 0..{n - 1}; got {bad[:5]}")
        return list(proposal["value"])

    @validate("view")
    def _valid_view(self, proposal):
        return one_of("view", proposal["value"], self.views)

    # -- what a change implies -----------------------------------------------------------
    def _consequences(self, name: str) -> None:
        if name in ("measure", "operator") and self._next_full is not None:
            self.full, self._next_full = self._next_full, None
            if self.k > self.full.max_k:
                self.k = self.full.max_k  # makes the analysis at the new scale
            else:
                self.analysis = self._at(self.full, self.k)
        elif name == "up":
            self.frames = self._frames_for(self.up)
        elif name == "k":
            if self.analysis.k != self.k:
                self.analysis = self._at(self.full, self.k)
            if self.index > self.analysis.k:
                self.index = self.analysis.k

    # -- derived --------------------------------------------------------------------------
    def diagnosed(self) -> MapDiagnosis:
        """The diagnosis of the map (made once, on first use, from the inspector's correspondence)."""
        if self.diagnosis is None:
            pair = self.full.correspondence
            if pair is None:
                pair = Correspondence(*self.full.pair("a diagnosis"))
            # under the default spec whatever the measure shown: the diagnosis' scales were set for it
            with overriding(cache=self._run["cache"], progress=False):
                self.diagnosis = pair.with_spec(SpectralSpec()).diagnosis()
        return self.diagnosis

    def subject(self) -> Subject:
        """What the views picture (:class:`mapwidget.viz.display.Subject`)."""
        truth = None if self._truth_error is None else (self._truth_error, self._truth_known)
        return Subject(
            self.source,
            self.target,
            self.analysis.map,
            self.frames,
            analysis=self.analysis,
            diagnosis=self.diagnosed,
            truth=truth,
            pickable=True,
        )

    def selection(self, position: int | None = None, global_view: bool | None = None) -> Selection:
        """The state a picture shows (:class:`mapwidget.viz.display.Selection`); ``position``
        (0-based) and ``global_view`` override the traits'."""
        return Selection(
            position=self.selected_index if position is None else int(position),
            cmap=self.cmap,
            color_range=self.color_range,
            global_view=self.global_view if global_view is None else bool(global_view),
            pattern_size=self.pattern_size,
            picked=self.selected_vertex,
            landmarks=tuple(self.landmarks),
            lines=self.lines,
        )

    def picture(self, view: str | None = None, **state) -> Picture:
        """The picture of ``view`` (default the current one) in the current state, as every renderer
        draws it; ``state`` overrides ``position`` or ``global_view`` (:meth:`selection`)."""
        view = self.view if view is None else one_of("view", view, self.views)
        return VIEWS[view].picture(self.subject(), self.selection(**state))

    def menu(self, n_functions: int = DEFAULT_FUNCTIONS) -> list[dict]:
        """The pictures an offline page offers, as :meth:`picture` arguments: every view, the ones
        of an indicator at ``n_functions`` positions from each end (and the one shown)."""
        positions = menu_positions(self.analysis.k, self.selected_index, n_functions)
        entries: list[dict] = []
        for name in self.views:
            view = VIEWS[name]
            entries += [{"view": name, "position": j} for j in positions] if view.by_position else [{"view": name}]
            entries += [{"view": name, **extra} for needs, extra in view.variants if needs <= self._has]
        return entries

    def current_values(self) -> tuple[np.ndarray, np.ndarray]:
        """(values on M, w on N) of the shown indicator (see :func:`mapwidget.viz.paints.indicator_paint`)."""
        p = indicator_paint(self.analysis, self.selected_index)
        assert p.source is not None and p.target is not None
        return p.source, p.target

    def marked(self) -> list[int] | None:
        """The landmarks and the picked vertex, for pictures."""
        marked = list(self.landmarks)
        if self.selected_vertex is not None and self.selected_vertex not in marked:
            marked.append(self.selected_vertex)
        return marked or None

    def image_of(self, vertices) -> np.ndarray | None:
        """The images ``T(x)`` of source vertices (None without a point map)."""
        if self.full.map is None:
            return None
        return self.full.map[np.asarray(vertices, dtype=np.int64)]
