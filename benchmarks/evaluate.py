"""``mapwidget evaluate`` on the 30 camel maps: 2 jobs against 1 (issue #11).

Writes a pairs CSV for the 30 real camel-gallop maps (no ground truth), warms
the basis cache with one run, then times the whole command (CSV to
``summary.csv`` and ``report.html`` with 30 thumbnails) with ``--jobs 1`` (the
baseline: one map after another, as a hand-written loop does) and ``--jobs 2``,
in the same run. The issue's target: under 2 minutes on 2 cores, warm cache.

    python benchmarks/evaluate.py

Needs the real data: MAPWIDGET_DATA (default ../shared/data).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
DATA = Path(os.environ.get("MAPWIDGET_DATA", HERE.parent.parent / "shared" / "data"))


def pairs_csv(folder):
    camel = DATA / "camel_gallop"
    lines = ["source,target,map"]
    for m in sorted((camel / "maps").iterdir()):
        a, b = m.name.split("_to_")
        lines.append(f"{camel}/camel-gallop-{int(a):02d}.off,{camel}/camel-gallop-{int(b):02d}.off,{m}")
    path = Path(folder) / "camel.csv"
    path.write_text("\n".join(lines) + "\n")
    return path, len(lines) - 1


def run(csv, out, jobs, env):
    t0 = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "mapwidget", "evaluate", str(csv), "-o", str(out), "--jobs", str(jobs), "--quiet"],
        capture_output=True,
        text=True,
        env=env,
    )
    if done.returncode != 0:
        sys.exit(f"evaluate failed:\n{done.stdout}\n{done.stderr}")
    return time.perf_counter() - t0


def main():
    folder = tempfile.mkdtemp(prefix="mapwidget-bench-evaluate-")
    env = {**os.environ, "MAPWIDGET_CACHE": os.path.join(folder, "cache"), "MAPWIDGET_PROGRESS": "off"}
    csv, n = pairs_csv(folder)
    cold = run(csv, Path(folder) / "warmup", 2, env)
    print(f"{n} camel maps; first run (fills the cache): {cold:.1f} s")
    serial = run(csv, Path(folder) / "serial", 1, env)
    parallel = run(csv, Path(folder) / "parallel", 2, env)
    print(f"warm cache: --jobs 1 {serial:.1f} s, --jobs 2 {parallel:.1f} s, ratio {serial / parallel:.2f}")
    print(f"target: under 120 s with a warm cache on 2 cores: {'met' if parallel < 120 else 'NOT met'}")


if __name__ == "__main__":
    main()
