"""How long the inspector's paths are: calls and files per change, and what a view switch computes.

For this checkout and, with ``--baseline DIR``, another one (a worktree of an
older commit: ``git worktree add /tmp/old 023d3ac``), each in a fresh process
with a fresh cache, on the generated demo pair:

- the calls into mapwidget (functions of the package, counted by
  ``sys.setprofile``) and the files they run in, for one change of the indicator
  index and for the switch to the texture view;
- the time of the switch to the texture view with a cold cache (median of
  ``--repeats`` fresh inspectors), and of the diagnosis the baseline's switch made;
- the view-name branches outside the registry (``grep -nE 'view (==|!=|in \\()'
  mapwidget/viz/*.py``, display.py left out) and the longest file in ``viz/``.

    python benchmarks/picture_paths.py [--baseline DIR] [--repeats 5]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent

PROBE = r"""
import json, os, sys, time, tempfile
import numpy as np
import mapwidget as mw
from mapwidget import datasets
package = os.path.dirname(mw.__file__)

def traced(act):
    calls, files = [0], set()
    def profile(frame, event, arg):
        if event == "call" and frame.f_code.co_filename.startswith(package):
            calls[0] += 1
            files.add(os.path.relpath(frame.f_code.co_filename, package))
    sys.setprofile(profile)
    try:
        act()
    finally:
        sys.setprofile(None)
    return calls[0], sorted(files)

d = datasets.demo_pair(subdivisions=3)
out = {}
ins = mw.MapInspector(d.source, d.target, d.map, k=20, k_max=30)
ins.index = 1
out["index"] = traced(lambda: setattr(ins, "index", 2))
fresh = mw.MapInspector(d.source, d.target, d.map, k=20, k_max=30)
out["texture"] = traced(lambda: setattr(fresh, "view", "texture"))
times, diagnoses = [], []
for r in range(int(sys.argv[1])):
    os.environ["MAPWIDGET_CACHE"] = tempfile.mkdtemp(prefix="mapwidget-bench-")
    cold = mw.MapInspector(d.source, d.target, d.map, k=20, k_max=30)
    t0 = time.perf_counter()
    cold.view = "texture"
    times.append(time.perf_counter() - t0)
    made = cold.diagnosis is not None
    t0 = time.perf_counter()
    cold.diagnosed()  # what a texture switch computed before pictures, when it was not made yet
    diagnoses.append(None if made else time.perf_counter() - t0)
out["texture_seconds"] = times
out["diagnosis_seconds"] = diagnoses
print(json.dumps(out))
"""


def measure(tree: Path, repeats: int) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree), "MAPWIDGET_PROGRESS": "off"}
    env["MAPWIDGET_CACHE"] = tempfile.mkdtemp(prefix="mapwidget-bench-")
    done = subprocess.run(
        [sys.executable, "-c", PROBE, str(repeats)], env=env, capture_output=True, text=True, check=True, cwd=tree
    )
    result = json.loads(done.stdout.strip().splitlines()[-1])
    viz = tree / "mapwidget" / "viz"
    branch = re.compile(r"view (==|!=|in \()")
    result["branches"] = sum(
        1
        for path in viz.glob("*.py")
        if path.name != "display.py"
        for line in path.read_text().splitlines()
        if branch.search(line)
    )
    result["longest"] = max((len(p.read_text().splitlines()), p.name) for p in viz.glob("*.py"))
    return result


def report(name: str, r: dict) -> None:
    ms = 1000 * statistics.median(r["texture_seconds"])
    made = [x for x in r["diagnosis_seconds"] if x is not None]
    print(f"{name}:")
    print(f"  index change:      {r['index'][0]:5d} calls in {len(r['index'][1]):2d} files")
    print(f"  texture switch:    {r['texture'][0]:5d} calls in {len(r['texture'][1]):2d} files")
    print(
        f"  texture switch, cold cache: median {ms:8.1f} ms ({', '.join(f'{1000 * t:.1f}' for t in r['texture_seconds'])})"
    )
    if made:
        print(f"  the diagnosis it did not make: median {1000 * statistics.median(made):.0f} ms")
    print(
        f"  view-name branches outside display.py: {r['branches']}; longest viz file: {r['longest'][1]} {r['longest'][0]}"
    )


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--baseline", type=Path, help="another checkout to measure the same way")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    here = measure(HERE.parent, args.repeats)
    report(f"this checkout ({HERE.parent})", here)
    if args.baseline is not None:
        base = measure(args.baseline.resolve(), args.repeats)
        report(f"baseline ({args.baseline})", base)
        ratio = statistics.median(base["texture_seconds"]) / statistics.median(here["texture_seconds"])
        print(f"texture switch, cold cache: baseline / this = {ratio:.0f}x")
        print(f"index change calls: baseline / this = {base['index'][0] / here['index'][0]:.2f}x")


if __name__ == "__main__":
    main()
