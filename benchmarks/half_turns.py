"""The half turns among the shared maps: what the verdict says, against what the truth says.

For every real map of the shared data (``$MAPWIDGET_DATA``), the map's rigid fit as
``mapwidget.orientation.map_orientation`` reads it (its turn, the file axis both shapes share or
none, what it swaps), and, where there is a ground truth, the turn between the map's images and
the true images on the target (their rigid fit): a half turn by the truth when it exceeds
``TURN_LIMIT``. Prints each half turn, every disagreement, and the counts per folder. A printout,
not a test: tests/test_trust.py checks each map against its truth.

    python benchmarks/half_turns.py
"""

from __future__ import annotations

import os
import sys
import warnings
from collections import Counter
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))

from helpers import shared_maps  # noqa: E402


def main():
    from mapwidget.orientation import TURN_LIMIT, map_orientation, rigid_fit, rotation_angle

    data = Path(os.environ.get("MAPWIDGET_DATA", HERE.parent.parent / "shared" / "data"))
    counts, shared, disagree = Counter(), Counter(), []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for m in shared_maps(data):
            folder = m.name.split()[0]
            o = map_orientation(m.source, m.target, m.map)
            counts[folder] += 1
            shared[folder] += o.up is not None
            truly = None
            if m.truth is not None:
                rows = np.arange(0, m.source.n_vertices, max(1, m.source.n_vertices // 3000))
                R, _ = rigid_fit(m.target.vertices[m.map[rows]], m.target.vertices[m.truth[rows]])
                truly = rotation_angle(R)
            if o.turned:
                counts[f"{folder} turned"] += 1
                print(f"turned  {m.name:40s} {o.swapped:15s} fit turns {o.turn:5.1f}°; truth {truly:5.1f}°")
            if truly is not None and (truly > TURN_LIMIT) != o.turned:
                disagree.append(m.name)
    print(f"\n# limit {TURN_LIMIT:g}°; maps, of them in a frame both files share (same file axis), half turns:")
    for folder in sorted({k for k in counts if " " not in k}):
        print(
            f"{folder:12s} {counts[folder]:4d} maps, {shared[folder]:4d} in a shared frame, {counts[folder + ' turned']:3d} turned"
        )
    print(f"disagreements with the truth: {len(disagree)} {disagree}")


if __name__ == "__main__":
    main()
