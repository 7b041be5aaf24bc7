"""How the cost of an eigenbasis grows with the mesh: mapwidget against scipy's eigsh.

For meshes of the TOSCA david from 5k to 210k vertices (the 5k remesh and the
52k original, each midpoint-subdivided), times ``laplace_basis(shape, k=300)``
(solver "auto", which is spectrum slicing at k = 300) and the field's baseline
``eigsh(W, k, M=F, sigma=-0.01)`` on the same problem, with the peak memory of
each, and fits ``seconds ∝ n^p`` to both.

    python benchmarks/scaling.py                      # k = 300, all five sizes (about 10 minutes on 2 cores)
    python benchmarks/scaling.py --k 100 --max-n 60000

Each solve runs in its own subprocess, so its peak memory is its own; "peak MB"
is that process's peak RSS plus its largest child (the slicing workers, shut
down before it is read). Needs the real meshes: MAPWIDGET_DATA (default
../shared/data).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent

#: (label, file under MAPWIDGET_DATA, midpoint subdivisions)
MESHES = [
    ("david 5k", "tosca5k/david0.off", 0),
    ("david 5k x4", "tosca5k/david0.off", 1),
    ("david 52k", "large/david0.off", 0),
    ("david 5k x16", "tosca5k/david0.off", 2),
    ("david 52k x4", "large/david0.off", 1),
]


def _data_dir():
    return Path(os.environ.get("MAPWIDGET_DATA", HERE.parent.parent / "shared" / "data"))


def _shape(path, levels):
    import trimesh

    import mapwidget as mw

    shape = mw.load_shape(_data_dir() / path)
    v, f = shape.vertices, shape.faces
    for _ in range(levels):
        v, f = trimesh.remesh.subdivide(v, f)
    return mw.Shape(v, f, name=f"{Path(path).stem}-{levels}")


def _peak_mb():
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return (own + kids) / 1024.0  # KiB on Linux


def run_one(which, path, levels, k):
    import scipy.sparse as sp
    import scipy.sparse.linalg as sla
    from joblib.externals.loky import get_reusable_executor

    import mapwidget as mw

    shape = _shape(path, levels)
    W = shape.stiffness
    mass = shape.voronoi_mass / shape.voronoi_mass.sum()
    t0 = time.perf_counter()
    if which == "baseline":
        vals, _ = sla.eigsh(W, k=k, M=sp.diags(mass), sigma=-0.01)
        vals = np.sort(vals)
    else:
        basis = mw.laplace_basis(shape, k, cache=False, progress=False)
        vals = basis.eigenvalues
    seconds = time.perf_counter() - t0
    get_reusable_executor().shutdown(wait=True)  # so that the workers' memory is counted
    print(json.dumps({"n": shape.n_vertices, "seconds": seconds, "peak_mb": _peak_mb(), "lambda_k": float(vals[-1])}))


def measure(which, path, levels, k):
    cmd = [sys.executable, __file__, "--one", which, "--path", path, "--levels", str(levels), "--k", str(k)]
    line = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip().splitlines()[-1]
    return json.loads(line)


def fit_exponent(n, seconds):
    """Least-squares slope of log(seconds) against log(n)."""
    return float(np.polyfit(np.log(n), np.log(seconds), 1)[0])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--k", type=int, default=300)
    ap.add_argument("--max-n", type=int, default=250_000, help="skip meshes larger than this")
    ap.add_argument("--one", help=argparse.SUPPRESS)
    ap.add_argument("--path", help=argparse.SUPPRESS)
    ap.add_argument("--levels", type=int, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        run_one(args.one, args.path, args.levels, args.k)
        return
    print(
        f"# {time.strftime('%Y-%m-%d')} on {os.cpu_count()} cores, k = {args.k}; ratio = eigsh seconds / mapwidget seconds"
    )
    print("| mesh | vertices | mapwidget (s) | eigsh (s) | ratio | peak MB mapwidget / eigsh | λ_k agree |")
    print("|---|---|---|---|---|---|---|")
    rows = []
    for label, path, levels in MESHES:
        estimate = 5000 * 4**levels if path.startswith("tosca5k") else 52565 * 4**levels
        if estimate > args.max_n:
            continue
        ours = measure("mapwidget", path, levels, args.k)
        base = measure("baseline", path, levels, args.k)
        agree = abs(ours["lambda_k"] - base["lambda_k"]) / base["lambda_k"] < 1e-8
        rows.append((ours["n"], ours["seconds"], base["seconds"]))
        print(
            f"| {label} | {ours['n']:,} | {ours['seconds']:.2f} | {base['seconds']:.2f} | {base['seconds'] / ours['seconds']:.2f} "
            f"| {ours['peak_mb']:.0f} / {base['peak_mb']:.0f} | {agree} |",
            flush=True,
        )
    if len(rows) >= 2:
        n, ours, base = (np.array(c, dtype=float) for c in zip(*rows))
        print(
            f"\nfitted exponent p in seconds ∝ n^p: mapwidget {fit_exponent(n, ours):.2f}, eigsh {fit_exponent(n, base):.2f}"
        )


if __name__ == "__main__":
    main()
