"""Where ``solver="auto"`` switches: each solver against the others on the same matrices.

Three comparisons, each timed in this one run (best of two) and printed with
the ratios that set the constants of :mod:`mapwidget.solvers`:

1. ``DENSE_MAX``: dense LAPACK against eigsh on flat grids of 500 to 2,500
   vertices, k = 30 and 100.
2. ``SLICING_MIN_WORK``: eigsh against slicing (two workers, already started)
   on real meshes of 5k, 28k and 52k vertices, k = 30, 60 and 100, and on flat
   curved grids of 1.5k to 10k vertices with k = 150 to 1,000 (the default
   k_source of an analysis at k = 15 to 100); the time to start the two workers
   is measured once, first, and printed beside them.
3. ``BAND_SIZE`` and ``BAND_OVERLAP``: slicing at k = 100 and 300 on the 52k
   david with bands of 15 to 50 pairs, and at k = 300 on four meshes with
   overlaps of 0.15 and 0.2; each row says how many bands each round solved
   at once (a round of one is a gap filled while a worker waits).

    python benchmarks/solver_choice.py            # all three
    python benchmarks/solver_choice.py --only 1   # one of them

Parts 2 and 3 need the real meshes: MAPWIDGET_DATA (default ../shared/data).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def _best(fn, repeat=2):
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def _grid(n_target):
    import mapwidget as mw

    nx = int(round(np.sqrt(n_target / 0.85)))
    ny = int(round(0.85 * nx))
    xs, ys = np.meshgrid(np.linspace(0, 1, nx), np.linspace(0, 0.85, ny), indexing="ij")
    # a gentle bump: a curved surface, no exactly repeated eigenvalues
    v = np.stack([xs.ravel(), ys.ravel(), 0.1 * np.sin(3 * xs.ravel()) * np.cos(2 * ys.ravel())], 1)
    idx = np.arange(nx * ny).reshape(nx, ny)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    shape = mw.Shape(v, np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)]))
    return shape.stiffness, shape.voronoi_mass / shape.voronoi_mass.sum()


def dense_against_eigsh():
    from mapwidget import solvers

    print("\n## 1. DENSE_MAX: dense against eigsh (flat curved grids)")
    print("| vertices | k | dense (s) | eigsh (s) | dense / eigsh |")
    print("|---|---|---|---|---|")
    for n_target in (500, 750, 1000, 1500, 2000, 2500):
        W, mass = _grid(n_target)
        for k in (30, 100):
            dense = _best(lambda W=W, mass=mass, k=k: solvers.solve_eigenproblem(W, mass, k, solver="dense"))
            eigsh = _best(lambda W=W, mass=mass, k=k: solvers.solve_eigenproblem(W, mass, k, solver="eigsh"))
            print(f"| {W.shape[0]} | {k} | {dense:.3f} | {eigsh:.3f} | {dense / eigsh:.2f} |", flush=True)


def eigsh_against_slicing():
    from eigensolver import _problem

    from mapwidget import solvers

    print("\n## 2. SLICING_MIN_WORK: eigsh against slicing (two workers)")
    W, mass = _problem("tosca5k/david0")
    start = time.perf_counter()
    solvers.slicing_eigenpairs(W, mass, 60, n_jobs=2)
    cold = time.perf_counter() - start
    warm = _best(lambda: solvers.slicing_eigenpairs(W, mass, 60, n_jobs=2), repeat=1)
    print(f"starting the two workers: {cold - warm:.2f} s (first slicing call {cold:.2f} s, the next {warm:.2f} s)")
    print("| mesh | vertices | k | vertices x k² | auto | eigsh (s) | slicing (s) | eigsh / slicing |")
    print("|---|---|---|---|---|---|---|---|")
    meshes = [(mesh, (30, 60, 100)) for mesh in ("tosca5k/david0", "cat0", "david0")]
    meshes += [(1500, (200, 400, 700)), (2600, (300, 500, 1000)), (5000, (200, 300)), (10000, (150, 250))]
    for mesh, ks in meshes:  # each mesh loaded (or each grid built) once for its rows
        W, mass = _problem(mesh) if isinstance(mesh, str) else _grid(mesh)
        n = W.shape[0]
        name = mesh if isinstance(mesh, str) else "grid"
        for k in ks:
            eigsh = _best(lambda W=W, mass=mass, k=k: solvers.solve_eigenproblem(W, mass, k, solver="eigsh"))
            slicing = _best(lambda W=W, mass=mass, k=k: solvers.solve_eigenproblem(W, mass, k, solver="slicing"))
            print(
                f"| {name} | {n} | {k} | {n * k * k / 1e6:.0f} M | {solvers.resolve_solver(n, k)} | {eigsh:.2f} | {slicing:.2f} | {eigsh / slicing:.2f} |",
                flush=True,
            )


def band_sizes():
    from eigensolver import _problem

    from mapwidget import solvers

    print("\n## 3. BAND_SIZE and BAND_OVERLAP: slicing with two workers (already started)")
    print("| mesh | k | band | overlap | seconds | bands per round |")
    print("|---|---|---|---|---|---|")
    real = solvers._solve_bands
    rounds: list[int] = []

    def counted(problem, size, sigmas, *rest):
        rounds.append(len(sigmas))
        return real(problem, size, sigmas, *rest)

    solvers._solve_bands = counted
    cases = [("david0", k, band, 0.2) for k in (100, 300) for band in (15, 20, 25, 50)]
    cases += [
        (mesh, 300, 25, overlap)
        for mesh in ("david0", "cat0", "tosca5k/cat0", "tosca5k/horse0")
        for overlap in (0.15, 0.2)
    ]
    saved = solvers.BAND_OVERLAP
    try:
        for mesh, k, band, overlap in cases:
            W, mass = _problem(mesh)
            solvers.slicing_eigenpairs(W, mass, 20, n_jobs=2)  # the workers started
            solvers.BAND_OVERLAP = overlap
            rounds.clear()
            seconds = _best(
                lambda W=W, mass=mass, k=k, band=band: solvers.slicing_eigenpairs(W, mass, k, band=band, n_jobs=2)
            )
            per_run = rounds[: len(rounds) // 2]  # the same plan both times
            print(f"| {mesh} | {k} | {band} | {overlap} | {seconds:.2f} | {per_run} |", flush=True)
    finally:
        solvers._solve_bands, solvers.BAND_OVERLAP = real, saved


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", type=int, choices=(1, 2, 3))
    args = ap.parse_args(argv)
    sys.path.insert(0, str(HERE))
    print(f"# {time.strftime('%Y-%m-%d')} on {os.cpu_count()} cores; best of two runs each")
    parts = {1: dense_against_eigsh, 2: eigsh_against_slicing, 3: band_sizes}
    for number, part in parts.items():
        if args.only in (None, number):
            part()


if __name__ == "__main__":
    main()
