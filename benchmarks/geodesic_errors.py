"""errors_at (Dijkstra with distance limits) against whole Dijkstra rows, the call it replaced.

Both measure the graph distance from each true image to each map's image, for
real algorithm maps with their landmarks' ground truth and for every vertex of a
target against a random map (the worst case: most pairs lie beyond the first
limit). The baseline is ``scipy.sparse.csgraph.dijkstra(graph, indices=truths)``
then a lookup, what ``errors_at`` did before; the two must give identical
distances, which this checks.

    python benchmarks/geodesic_errors.py

Needs the real meshes: MAPWIDGET_DATA (default ../shared/data).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np

import mapwidget as mw
from mapwidget.metrics import errors_at, geodesic_distances

HERE = Path(__file__).resolve().parent
PAIRS = [("cat0", "cat1"), ("dog0", "dog1"), ("david0", "david1")]


def whole_rows(target, images, truth):
    out = np.empty((len(images), truth.size))
    uniq, inverse = np.unique(truth, return_inverse=True)
    chunk = max(1, int(2e7 // target.n_vertices))
    for start in range(0, uniq.size, chunk):
        rows = geodesic_distances(target, uniq[start : start + chunk])
        sel = (inverse >= start) & (inverse < start + chunk)
        for m, image in enumerate(images):
            out[m, sel] = rows[inverse[sel] - start, np.asarray(image)[sel]]
    return out


def timed(f, *args):
    t = time.perf_counter()
    out = f(*args)
    return time.perf_counter() - t, out


def main():
    d = Path(os.environ.get("MAPWIDGET_DATA", HERE.parent.parent / "shared" / "data")) / "tosca5k"
    print(f"# {time.strftime('%Y-%m-%d')}; ratio = whole rows seconds / errors_at seconds")
    print("| case | target vertices | pairs | whole rows (s) | errors_at (s) | ratio | identical |")
    print("|---|---|---|---|---|---|---|")
    for a, b in PAIRS:
        target = mw.load_shape(d / f"{b}.off")
        t = mw.load_map(d / "maps" / "wks_direct" / f"{a}_{b}.map", base=1, n_target=target.n_vertices)
        rng = np.random.default_rng(0)
        cases = {
            f"{a}->{b} WKS map, every vertex's own index as truth": ([t], np.arange(t.size) % target.n_vertices),
            f"{a}->{b} random map": (
                [rng.integers(0, target.n_vertices, t.size)],
                np.arange(t.size) % target.n_vertices,
            ),
        }
        for name, (images, truth) in cases.items():
            base_s, base = timed(whole_rows, target, images, truth)
            ours_s, ours = timed(errors_at, target, images, truth)
            print(
                f"| {name} | {target.n_vertices:,} | {truth.size:,} | {base_s:.2f} | {ours_s:.2f} | "
                f"{base_s / ours_s:.2f} | {np.array_equal(base, ours)} |"
            )


if __name__ == "__main__":
    main()
