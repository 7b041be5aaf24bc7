"""Sources turned at random: how often does ``pair_views`` still stand them upright, and when not, does it say so?

For each shared real map whose mean landmark error is below 0.2 √area (the maps
of ``tests/test_pair_views.py``), the source mesh is turned by a random rotation
(``scipy.spatial.transform.Rotation.random``, one draw per map for each seed) and
drawn against its untouched target. Printed per seed and in all:

- upright: the source's true up within 18° of the screen's up;
- noted: the picture carries a note (it says the up is carried, a guess, or in doubt);
- silent leans: more than 18° and more than 37° from upright with no note, listed.

Then the two facts that limit any rule here: how far a principal axis lies from a
file axis on the shared meshes and on the turned copies that pass
``camera.along_axes`` by chance, and how far the rigid fit of each untouched map
carries the target's up from the source's (pose alone, on the Sumner identity maps).

    python benchmarks/turned_sources.py                 # seeds 100, 101, 102
    python benchmarks/turned_sources.py --seeds 100     # the draws tests/test_pair_views.py uses

Needs the real meshes: MAPWIDGET_DATA (default ../shared/data). About a minute.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))  # the shared maps, walked as the tests walk them

from test_pair_views import _real_pairs  # noqa: E402

from mapwidget.shape import Shape  # noqa: E402
from mapwidget.viz import camera  # noqa: E402


def _data_dir():
    return Path(os.environ.get("MAPWIDGET_DATA", HERE.parent.parent / "shared" / "data"))


def principal_angle(shape) -> float:
    """Degrees from the principal axis nearest a file axis to that axis (what ``along_axes`` reads)."""
    return float(np.degrees(np.arccos(min(1.0, camera.axis_alignment(shape.vertices, shape.faces)))))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, nargs="+", default=[100, 101, 102])
    args = ap.parse_args()
    warnings.simplefilter("ignore")  # the shared maps' own warnings (bases, index checks) are not the subject
    maps = [r for r in _real_pairs(_data_dir()) if r[5] is None or r[5] < 0.2]
    total = {"upright": 0, "noted": 0, "silent18": 0, "silent37": 0, "n": 0}
    silent, chance = [], []
    for seed in args.seeds:
        rng = np.random.default_rng(seed)
        counts = dict.fromkeys(total, 0)
        for name, source, target, t, up, _ in maps:
            turn = Rotation.random(random_state=rng).as_matrix()
            turned = Shape(source.vertices @ turn.T, source.faces)
            views = camera.pair_views(turned, target, t)
            screen_up = float((views[0] @ (turn @ up))[1])
            lean = float(np.degrees(np.arccos(np.clip(screen_up, -1.0, 1.0))))
            counts["n"] += 1
            counts["upright"] += lean <= 18
            counts["noted"] += bool(views.note)
            if not views.note and lean > 18:
                counts["silent18"] += 1
                counts["silent37"] += lean > 37
                silent.append((lean, name, seed))
            if camera.along_axes(turned.vertices, turned.faces):
                chance.append(principal_angle(turned))
        print(
            f"seed {seed}: {counts['n']} turned sources, upright {counts['upright']}, with a note {counts['noted']}, "
            f"silent leans > 18° {counts['silent18']}, > 37° {counts['silent37']}",
            flush=True,
        )
        for key in total:
            total[key] += counts[key]
    print(
        f"all: {total['n']} turned sources, upright {total['upright']}, with a note {total['noted']}, "
        f"silent leans > 18° {total['silent18']}, > 37° {total['silent37']}"
    )
    for lean, name, seed in sorted(silent, reverse=True):
        print(f"  silent lean {lean:5.1f}°  {name} (seed {seed})")
    meshes = {}
    carried = []
    for name, source, target, t, up, _ in maps:
        for shape in (source, target):
            meshes.setdefault(id(shape), principal_angle(shape))
        R, _ = camera.rigid_fit(*camera._fit_pairs(source, target, t))
        carried.append((camera._degrees(R @ up, up), name))
    shared = np.array(sorted(meshes.values()))
    print(
        f"principal axis from a file axis: {shared.size} shared meshes {shared.min():.1f}-{shared.max():.1f}°, "
        f"{len(chance)} turned copies passing along_axes {min(chance):.1f}-{max(chance):.1f}°"
    )
    off = [c for c in carried if c[0] > 37]
    print(f"untouched maps whose fit carries the target's up more than 37° off: {len(off)} of {len(carried)}")
    for degrees, name in sorted(off, reverse=True)[:12]:
        print(f"  {degrees:5.1f}°  {name}")


if __name__ == "__main__":
    main()
