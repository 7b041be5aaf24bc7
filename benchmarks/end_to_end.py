"""End-to-end timing of ``analyze_map`` on the large pairs (david 52k, cat 28k).

Three runs in one process, each against a fresh, private cache folder:
cold (nothing cached), a change of measure (area → HKS, as the widget's
measure control does) and a second identical call (bases from the disk cache).

    python benchmarks/end_to_end.py [--pair david|cat] [--k 30] [--k-source 300]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pair", choices=("david", "cat"), default="david")
    ap.add_argument("--k", type=int, default=30)
    ap.add_argument("--k-source", type=int, default=300)
    args = ap.parse_args()
    data = Path(os.environ.get("MAPWIDGET_DATA", HERE.parent.parent / "shared" / "data"))
    os.environ["MAPWIDGET_CACHE"] = tempfile.mkdtemp(prefix="mapwidget-bench-")
    os.environ.setdefault("MAPWIDGET_PROGRESS", "off")
    import mapwidget as mw

    src = mw.load_shape(data / "large" / f"{args.pair}0.off")
    tgt = mw.load_shape(data / "large" / f"{args.pair}6.off")
    t = np.arange(src.n_vertices)
    print(
        f"# {time.strftime('%Y-%m-%d')} on {os.cpu_count()} cores; {args.pair}0 -> {args.pair}6, {src.n_vertices} vertices, k={args.k}, k_source={args.k_source}"
    )
    rows = []
    for label, measure in (("cold (area)", "area"), ("measure change (hks)", "hks"), ("cached (area)", "area")):
        t0 = time.perf_counter()
        a = mw.analyze_map(src, tgt, t, k=args.k, k_source=args.k_source, measure=measure)
        dt = time.perf_counter() - t0
        rows.append(dt)
        assert np.all(np.isfinite(a.singular_values))
        print(f"{label:22s} {dt:8.2f} s   s in [{a.singular_values[-1]:.3f}, {a.singular_values[0]:.3f}]", flush=True)
    print(f"cold / cached ratio: {rows[0] / rows[2]:.1f}")


if __name__ == "__main__":
    main()
