"""Can the previous basis make a measure change cheap? (issue #5, warm re-solve)

On one shape, in one process: the default solver for the area measure and,
cold, for the HKS measure; then two warm starts from the area basis for the
HKS problem, with their eigenvalue errors against the cold HKS solve:

1. Rayleigh-Ritz in the span of the k area eigenvectors;
2. one block shift-invert step on them (one factorisation, k sparse solves),
   then Rayleigh-Ritz.

The warm re-solve has to beat the cold one 4x at 1e-6 relative accuracy in
every eigenvalue; this prints how far each start is from that.

    python benchmarks/warm_start.py [--shape david|cat] [--k 300]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as sla

HERE = Path(__file__).resolve().parent


def rayleigh_ritz(W, mass, X, k):
    A = X.T @ (W @ X)
    B = X.T @ (mass[:, None] * X)
    vals, Y = la.eigh(A, B)
    return vals[:k], X @ Y[:, :k]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--shape", choices=("david", "cat"), default="david")
    ap.add_argument("--k", type=int, default=300)
    args = ap.parse_args()
    os.environ.setdefault("MAPWIDGET_PROGRESS", "off")
    os.environ["MAPWIDGET_CACHE"] = "off"
    import mapwidget as mw
    from mapwidget import solvers

    data = Path(os.environ.get("MAPWIDGET_DATA", HERE.parent.parent / "shared" / "data"))
    shape = mw.load_shape(data / "large" / f"{args.shape}0.off")
    W, k = shape.stiffness, args.k
    print(f"# {time.strftime('%Y-%m-%d')} on {os.cpu_count()} cores; {shape.name}, {shape.n_vertices} vertices, k={k}")
    area = mw.vertex_measure(shape, "area")
    t0 = time.perf_counter()
    _, old, _ = solvers.solve_eigenproblem(W, area, k)
    print(f"cold solve, area measure: {time.perf_counter() - t0:6.2f} s")
    hks = mw.vertex_measure(shape, "hks")  # needs 100 area pairs of its own; not timed
    t0 = time.perf_counter()
    ref, _, _ = solvers.solve_eigenproblem(W, hks, k)
    cold = time.perf_counter() - t0
    print(f"cold solve, HKS measure:  {cold:6.2f} s  (the time to beat 4x: {cold / 4:.2f} s)")

    def report(label, seconds, vals):
        rel = np.abs(vals[1:] - ref[1:]) / ref[1:]
        bad = np.flatnonzero(rel > 1e-6)
        first = f"first pair off by > 1e-6: #{bad[0] + 2}" if bad.size else "all within 1e-6"
        print(
            f"{label}: {seconds:6.2f} s, ratio {cold / seconds:4.1f}; relative eigenvalue error median {np.median(rel):.1e}, max {rel.max():.1e}; {first}"
        )

    t0 = time.perf_counter()
    vals, _ = rayleigh_ritz(W, hks, old, k)
    report("warm 1, Rayleigh-Ritz in the area basis     ", time.perf_counter() - t0, vals)
    t0 = time.perf_counter()
    shift = 0.01 / hks.sum()
    lu = sla.splu((W + shift * sp.diags(hks)).tocsc(), permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})
    Y = lu.solve(hks[:, None] * old)
    vals, _ = rayleigh_ritz(W, hks, Y, k)
    report("warm 2, one shift-invert block step + RR    ", time.perf_counter() - t0, vals)


if __name__ == "__main__":
    main()
