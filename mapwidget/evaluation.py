"""Many maps at once: compare the maps of one pair, evaluate a dataset of pairs (issue #11).

:func:`compare_maps` gives one row per map of one shape pair; :func:`evaluate`
reads a CSV of pairs (``source,target,map`` and optional ``base``,
``truth_source``, ``truth_target``), analyses and diagnoses each row, and
returns the rows with, per row, either the numbers or why it failed. The
command ``mapwidget evaluate`` writes them to ``summary.csv`` and a report.

Row fields (:data:`ROW_FIELDS`): ``s_max`` and ``s_min`` (largest and
smallest singular value at k), ``orthogonality`` (‖CᵀC − I‖_F), ``coverage``
(share of the target's area the map reaches), ``median_score``,
``problem_area``, ``n_regions``, ``orientation``, ``flipped``, ``verdict``,
``turned`` (what a half turn swaps, or None; from :func:`mapwidget.diagnose_map`),
and with ground truth ``mean_error`` (geodesic, in √area) and ``curve_auc``
(:meth:`mapwidget.Correspondence.error_curve`). :func:`rank_rows` ranks the
rows in tiers (:data:`TIERS`): the maps whose orientation is kept, then those
whose orientation is unclear, then those that mirror the shape or turn it half
round, each tier by median score.
"""

from __future__ import annotations

import csv
import os
import re
import warnings
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from .analysis import MapAnalysis
from .config import overriding
from .correspondence import Correspondence
from .diagnosis import MapDiagnosis
from .formats import ShapeLike, as_shape, load_map, load_shape, map_from_vts
from .metrics import ErrorCurve, orthogonality_error
from .parallel import parallel_calls
from .progress import progress_bar
from .spectrum import BasisStore

__all__ = [
    "compare_maps",
    "evaluate",
    "read_pairs",
    "ROW_FIELDS",
    "PAIR_COLUMNS",
    "rank_correlation",
    "rank_rows",
    "RANKING",
    "TIERS",
    "tier_of",
    "warning_kind",
]

#: The tiers of :func:`rank_rows`, best first, by orientation: a map that mirrors the shape or turns it
#: half round (front with back, or head with feet) is certainly globally wrong; one whose orientation is
#: unclear may be right.
TIERS = ("kept", "unclear", "mirrored or turned")
#: How :func:`rank_rows` orders maps, as the report and ``mapwidget evaluate`` say it.
RANKING = (
    "Ranked from the most trustworthy map (rank 1) in three tiers by orientation: first the maps whose "
    "orientation is kept, then those whose orientation is unclear, then those that mirror the shape or turn it "
    "half round (front swapped with back, or head with feet: certainly globally wrong); within a tier by the "
    "median diagnosis score (no ground truth; lower is better). A half turn is judged only between files that "
    "stand on the same axis; between files written in different frames such a map can rank high."
)


def tier_of(row: dict) -> int:
    """A row's tier (:data:`TIERS`), 1 best: mirrored or turned is 3, unclear 2, kept 1."""
    if row.get("verdict") == "mirrored" or row.get("turned"):
        return 3
    return 2 if row.get("verdict") == "unclear" else 1


#: Columns of a pairs CSV: required, then optional.
PAIR_COLUMNS = (("source", "target", "map"), ("base", "truth_source", "truth_target"))
#: Fields of each row of :func:`compare_maps` and :func:`evaluate`.
ROW_FIELDS = (
    "s_max",
    "s_min",
    "orthogonality",
    "coverage",
    "median_score",
    "problem_area",
    "n_regions",
    "orientation",
    "flipped",
    "verdict",
    "turned",
    "mean_error",
    "curve_auc",
)


def _table(rows):
    """A pandas DataFrame when pandas is installed, else the list of dicts itself."""
    try:
        import pandas as pd
    except ImportError:
        return rows
    return pd.DataFrame(rows)


def map_row(
    source: ShapeLike,
    target: ShapeLike,
    t: ArrayLike,
    t_true: ArrayLike | None = None,
    mask: ArrayLike | None = None,
    *,
    k: int = 30,
    store: BasisStore | None = None,
) -> tuple[dict, MapAnalysis, MapDiagnosis, ErrorCurve | None]:
    """The row fields of one map, with the analysis, diagnosis and error curve (or None) they came from.

    ``store`` shares solved bases between the rows of one pair.
    """
    pair = Correspondence(source, target, t, store=store)
    with overriding(progress=False):
        d = pair.diagnosis(k)
    a = d.analysis
    row = {
        "s_max": float(a.singular_values[0]),
        "s_min": float(a.singular_values[-1]),
        "orthogonality": orthogonality_error(a.C),
        "coverage": pair.coverage(),
        "median_score": float(np.median(d.score)),
        "problem_area": d.problem_area,
        "n_regions": len(d.regions),
        "orientation": d.orientation,
        "flipped": d.flipped,
        "verdict": d.verdict,
        "turned": d.swapped or None,
        "mean_error": None,
        "curve_auc": None,
    }
    curve = None
    if t_true is not None:
        curve = pair.error_curve(t_true, mask=mask)
        row["mean_error"] = curve.mean_error
        row["curve_auc"] = curve.auc
    return row, a, d, curve


def compare_maps(
    source: ShapeLike,
    target: ShapeLike,
    maps: Mapping[str, ArrayLike],
    t_true: ArrayLike | None = None,
    *,
    mask: ArrayLike | None = None,
    k: int = 30,
    cache: bool = True,
):
    """One row per map of one pair: indicators, diagnosis and, with truth, the error curve.

    Parameters
    ----------
    source, target : Shape-like
    maps : mapping of str to (n_source,) int array
        The maps source → target, by name.
    t_true, mask : (n_source,) arrays, optional
        Ground truth (e.g. from :func:`mapwidget.map_from_vts`).
    k : int
        Scale of the analysis and of the diagnosis' indicator signal.

    Returns
    -------
    pandas.DataFrame, or a list of dicts without pandas
        One row per map, in the order given: ``name`` and :data:`ROW_FIELDS`.
        ``len()`` is the number of maps either way.
    """
    source = as_shape(source, "source")
    target = as_shape(target, "target")
    maps = dict(maps)
    if not maps:
        raise ValueError("compare_maps needs at least one {name: map} entry")
    rows = []
    store = BasisStore()  # the maps of one pair share its bases
    with overriding(cache=cache):
        for name, t in maps.items():
            try:
                row = map_row(source, target, t, t_true, mask, k=k, store=store)[0]
            except ValueError as exc:
                raise ValueError(f"map {name!r}: {exc}") from None
            rows.append({"name": str(name), **row})
    return _table(rows)


def read_pairs(path: str | os.PathLike) -> list[dict]:
    """Rows of a pairs CSV, with paths resolved against the CSV's folder.

    Raises
    ------
    ValueError
        A missing file, a header without the required columns, an unknown
        column or a bad ``base``: one line naming the file and the line.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such pairs file")
    required, optional = PAIR_COLUMNS
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        header = [h.strip() for h in (reader.fieldnames or [])]
        missing = [c for c in required if c not in header]
        if missing:
            raise ValueError(
                f"{path}, line 1: the header lacks column(s) {', '.join(missing)}; it needs "
                f"{', '.join(required)} (optional: {', '.join(optional)}), got {', '.join(header) or 'nothing'}"
            )
        unknown = [c for c in header if c not in required + optional]
        if unknown:
            raise ValueError(
                f"{path}, line 1: unknown column(s) {', '.join(unknown)}; allowed: {', '.join(required + optional)}"
            )
        rows = []
        for line, raw in enumerate(reader, start=2):
            row = {k.strip(): (v or "").strip() for k, v in raw.items() if k is not None}
            if not any(row.values()):
                continue
            rows.append(_pair_row(path, line, row))
    if not rows:
        raise ValueError(f"{path}: the pairs file has a header but no rows")
    return rows


def _pair_row(path, line, row):
    folder = path.parent
    out = {"line": line, "pairs_file": str(path)}
    for c in PAIR_COLUMNS[0]:
        if not row.get(c):
            return {**out, "error": f"{path}, line {line}: the {c!r} field is empty"}
        out[c] = str(folder / row[c])
    base = row.get("base") or "0"
    if base not in ("0", "1"):
        return {**out, "error": f"{path}, line {line}: base must be 0 or 1, got {base!r}"}
    out["base"] = int(base)
    truth = [row.get("truth_source"), row.get("truth_target")]
    if any(truth) and not all(truth):
        return {**out, "error": f"{path}, line {line}: give both truth_source and truth_target, or neither"}
    out["truth"] = tuple(str(folder / x) for x in truth) if all(truth) else None
    return out


def _evaluate_one(row, k):
    """(summary fields, thumbnail data or None, warnings) for one pair row; failures are reported, not raised.

    The warnings are recorded, not shown: a worker process would print them raw, with
    file and source lines, so the caller shows each one once, its own way.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fields, thumb = _evaluate_row(row, k)
    return fields, thumb, [(w.category, str(w.message)) for w in caught]


def _evaluate_row(row, k):
    label = {
        "line": row["line"],
        "source": row.get("source", ""),
        "target": row.get("target", ""),
        "map": row.get("map", ""),
    }
    if "error" in row:
        return {**label, "status": "failed", "error": row["error"], **dict.fromkeys(ROW_FIELDS)}, None
    try:
        source = load_shape(row["source"])
        target = load_shape(row["target"])
        t = load_map(row["map"], base=row["base"], source=source, target=target)
        truth = mask = None
        if row["truth"] is not None:
            truth, mask = map_from_vts(
                row["truth"][0], row["truth"][1], source.n_vertices, source, target=target, fill=False
            )
        fields, _, d, curve = map_row(source, target, t, truth, mask, k=k)
    except (ValueError, OSError) as exc:
        where = f"{row['pairs_file']}, line {row['line']}: " if "pairs_file" in row else ""
        message = where + str(exc).splitlines()[0]
        return {**label, "status": "failed", "error": message, **dict.fromkeys(ROW_FIELDS)}, None
    drawn = None if curve is None else (curve.thresholds, curve.fraction)
    # the target and the map travel too: the thumbnail stands the source up with their evidence
    thumb = {
        "vertices": d.source.vertices,
        "faces": d.source.faces,
        "score": d.score,
        "curve": drawn,
        "target": d.target,
        "map": d.map,
    }
    return {**label, "status": "ok", "error": "", **fields}, thumb


def evaluate(
    pairs: str | os.PathLike | list,
    *,
    k: int = 30,
    n_jobs: int = 1,
    cache: bool = True,
    progress: bool | None = None,
) -> tuple[list[dict], list]:
    """Analyse and diagnose every row of a pairs CSV.

    Parameters
    ----------
    pairs : path or list of dict
        A pairs CSV (see :func:`read_pairs`) or its rows.
    k : int
    n_jobs : int
        Rows evaluated at once with joblib (under whatever backend is
        configured: ``joblib.parallel_config(backend="dask")`` sends them to a
        Dask cluster). 1 runs them here. Either way a progress bar counts the
        finished maps.
    cache, progress
        The basis cache; progress bars.

    Returns
    -------
    rows : list of dict
        One per CSV row, in order: ``line``, ``source``, ``target``, ``map``,
        ``status`` ("ok" or "failed"), ``error`` (why it failed),
        :data:`ROW_FIELDS` (None where failed or without truth) and ``rank``
        (:func:`rank_rows`; None where failed).
    thumbnails : list
        Per row, the source mesh, its score and the error curve (or None), for
        a report.
    """
    rows = read_pairs(pairs) if isinstance(pairs, (str, os.PathLike)) else list(pairs)
    with overriding(cache=cache, progress=progress), progress_bar(len(rows), "maps", unit="map") as bar:
        results = parallel_calls(_evaluate_one, [(row, k) for row in rows], n_jobs, on_result=lambda: bar.update(1))
    # each kind of problem once per run, whether the maps ran here or in workers: named by its row,
    # or by the rows it came from and how many when several rows share it (one truth file for many
    # maps, the same mesh finding in many meshes)
    kinds: dict[tuple, dict[str, list]] = {}
    for row, (_, _, caught) in zip(rows, results):
        for category, message in dict.fromkeys(caught):
            kinds.setdefault((category, warning_kind(message)), {}).setdefault(message, []).append(row)
    for (category, _), messages in kinds.items():
        where = [r for rows_of in messages.values() for r in rows_of]
        first = next(iter(messages))
        lines = list(dict.fromkeys(str(r["line"]) for r in where if "line" in r))
        named = where[0].get("pairs_file")
        if len(where) == 1:
            prefix = f"{named}, line {lines[0]}: " if named and lines else ""
            warnings.warn(prefix + first, category, stacklevel=2)
            continue
        shown = ", ".join(lines[:8]) + (", ..." if len(lines) > 8 else "")
        more = f"; {len(messages) - 1} more like it" if len(messages) > 1 else ""
        rows_said = f" (in {len(lines)} rows{more}" + (f": lines {shown} of {named}" if named and lines else "") + ")"
        warnings.warn(first + rows_said, category, stacklevel=2)
    return rank_rows([r for r, _, _ in results]), [th for _, th, _ in results]


def warning_kind(message: str) -> str:
    """What a warning says with its particulars (names, paths, numbers) left out: its kind."""
    return re.sub(r"('[^']*'|\S*[/\\]\S*|\d+(\.\d+)?)", "_", message)


def rank_rows(rows: list[dict]) -> list[dict]:
    """The rows with a ``rank`` (1 = most trustworthy) and a ``tier`` each (None for a row that failed), in their order.

    The tiers (:data:`TIERS`): orientation "kept", then "unclear", then
    "mirrored or turned" (:func:`tier_of`); within a tier by median score (see :data:`RANKING`).
    """
    ok = [i for i, r in enumerate(rows) if r.get("status") == "ok"]
    tier = {i: tier_of(rows[i]) for i in ok}
    order = sorted(ok, key=lambda i: (tier[i], rows[i]["median_score"], i))
    rank = {i: n for n, i in enumerate(order, start=1)}
    return [
        {**r, "rank": rank.get(i), "tier": None if i not in tier else f"{tier[i]} {TIERS[tier[i] - 1]}"}
        for i, r in enumerate(rows)
    ]


def rank_correlation(
    rows: list[dict], score: str = "median_score", truth: str = "mean_error", *, kept_only: bool = False
) -> float | None:
    """Spearman correlation between a no-truth field and the true error over the rows that have both.

    ``kept_only``: over the maps of the first tier only (orientation kept, no half turn).
    """
    from scipy.stats import spearmanr

    pairs = [
        (r[score], r[truth])
        for r in rows
        if r.get(score) is not None and r.get(truth) is not None and (not kept_only or tier_of(r) == 1)
    ]
    if len(pairs) < 3:
        return None
    x, y = np.array(pairs, dtype=float).T
    if np.ptp(x) == 0 or np.ptp(y) == 0:
        return None
    return float(spearmanr(x, y)[0])
