"""reconstruction_error with sampled vertices against the full-map rebuild it replaced.

Both compute the Figure 7 curve (two bases, 17 ranks, k = 200, 500 sampled
vertices) from one cached analysis in the same run. The baseline rebuilds every
source vertex's image at every rank and then keeps the sampled ones (what
``reconstruction_error`` did before 0.2); mapwidget rebuilds only the sampled
vertices. The two must give identical numbers, which this checks.

    python benchmarks/reconstruction.py                  # lion -> cat (5,000 -> 7,207 vertices)
    python benchmarks/reconstruction.py --pair faust

Needs the real meshes: MAPWIDGET_DATA (default ../shared/data).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

import mapwidget as mw
from mapwidget.metrics import errors_at, truth_vertices

HERE = Path(__file__).resolve().parent
RANKS = [1, 2, 3, 4, 6, 8, 10, 15, 20, 30, 50, 75, 100, 125, 150, 175, 200]


def _pair(name):
    d = Path(os.environ.get("MAPWIDGET_DATA", HERE.parent.parent / "shared" / "data"))
    if name == "faust":
        m, n = mw.load_shape(d / "faust" / "tr_reg_000.off"), mw.load_shape(d / "faust" / "tr_reg_001.off")
        return m, n, np.arange(m.n_vertices)
    return (
        mw.load_shape(d / "sumner" / "lion-00.off"),
        mw.load_shape(d / "sumner" / "cat-00.off"),
        mw.load_map(d / "sumner" / "lion2cat"),
    )


def full_rebuild_curve(analysis, n_samples, seed):
    """The previous algorithm: whole maps rebuilt, then the sample's errors averaged."""
    idx = truth_vertices(analysis.target, analysis.map, analysis.source.n_vertices, None, n_samples, seed)
    maps = [analysis.reconstruct_map(r, basis=b) for b in ("singular", "laplace") for r in RANKS]
    return (
        errors_at(analysis.target, [m[idx] for m in maps], analysis.map[idx]).mean(axis=1)
        / analysis.target.mean_edge_length
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pair", default="lion2cat", choices=("lion2cat", "faust"))
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    source, target, t = _pair(args.pair)
    analysis = mw.analyze_map(source, target, t, k=200, progress=False)  # solved (or cached) once, outside the timing
    print(
        f"# {time.strftime('%Y-%m-%d')} on {os.cpu_count()} cores; {args.pair}, k = 200, k_source = {analysis.k_source}, 500 samples"
    )
    ours, base = [], []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        _, new = mw.reconstruction_error(
            source, target, t, k=200, ranks=RANKS, basis=("singular", "laplace"), n_samples=500, progress=False
        )
        ours.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        old = full_rebuild_curve(analysis, 500, 0)
        base.append(time.perf_counter() - t0)
    same = np.array_equal(new.ravel(), old)
    # reconstruction_error's time includes loading the cached bases and the SVD; the baseline's does not
    print(f"mapwidget (sampled vertices only): median {np.median(ours):.2f} s")
    print(f"baseline (full maps, then sample): median {np.median(base):.2f} s")
    print(f"ratio baseline / mapwidget: {np.median(base) / np.median(ours):.1f}; identical curves: {same}")


if __name__ == "__main__":
    main()
