"""The slicing solver with its parallel workers' BLAS threads shared out, against leaving them at BLAS's default.

Baseline: the same solve with each worker left at the thread count it
inherits, as before 0.2. joblib caps its workers' BLAS threads itself unless
the environment sets a count, so the difference shows with one set (as on many
clusters, and in this project's CI): on a 2-core machine two workers then run
four busy BLAS threads. Both run in this process, one after the other.

    OPENBLAS_NUM_THREADS=2 python benchmarks/blas_threads.py   # FAUST tr_reg_000 (6,890 vertices) k = 1000, david0 (52,565) k = 300
    python benchmarks/blas_threads.py                          # no count set: joblib's own cap, no difference expected

Needs the real meshes: MAPWIDGET_DATA (default ../shared/data).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_info

import mapwidget as mw
from mapwidget import parallel, solvers

HERE = Path(__file__).resolve().parent
CASES = [("faust/tr_reg_000.off", 1000), ("large/david0.off", 300)]


def _solve(W, mass, k):
    t0 = time.perf_counter()
    vals, _ = solvers.slicing_eigenpairs(W, mass, k, n_jobs=2)
    return time.perf_counter() - t0, vals


def main():
    data = Path(os.environ.get("MAPWIDGET_DATA", HERE.parent.parent / "shared" / "data"))
    blas = sorted({i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"})
    print(f"# {time.strftime('%Y-%m-%d')} on {os.cpu_count()} cores, BLAS default threads {blas}, 2 workers")
    shared_out = parallel.blas_threads_per_job
    for path, k in CASES:
        shape = mw.load_shape(data / path)
        W, mass = shape.stiffness, shape.voronoi_mass / shape.voronoi_mass.sum()
        ours, vals = _solve(W, mass, k)
        parallel.blas_threads_per_job = lambda n_jobs: None  # the baseline: workers at BLAS's default
        try:
            base, base_vals = _solve(W, mass, k)
        finally:
            parallel.blas_threads_per_job = shared_out
        same = np.allclose(vals, base_vals, rtol=1e-10, atol=1e-12 * vals.max())
        print(
            f"{path} k={k}: shared out {ours:.1f} s, BLAS default in workers {base:.1f} s, ratio {base / ours:.2f}; same eigenvalues: {same}",
            flush=True,
        )


if __name__ == "__main__":
    main()
