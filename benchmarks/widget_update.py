"""Cost of one selection change in MapInspector, against rebuilding the meshes.

On the 52,565-vertex david pair (``large/david0`` → ``large/david6``): the
Python-side time of moving the indicator index, and the bytes the widgets send
for it (buffers and JSON), against the naive way of rebuilding both pythreejs
mesh views with the new colours. No browser: messages are captured where
ipywidgets hands them to the comm.

    python benchmarks/widget_update.py [--repeats 20]
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


class Capture:
    def __init__(self):
        import ipywidgets

        self.bytes = 0
        self._orig = ipywidgets.Widget._send
        cap = self

        def spy(widget, msg, buffers=None):
            cap.bytes += len(json.dumps(msg, default=str))
            cap.bytes += sum(memoryview(b).nbytes for b in (buffers or []))
            return cap._orig(widget, msg, buffers)

        ipywidgets.Widget._send = spy

    def reset(self):
        self.bytes = 0


def _open_bytes(widgets):
    """Bytes of the state that creating these widgets sends (geometry included)."""
    from ipywidgets.widgets.widget import _remove_buffers

    total = 0
    for w in widgets:
        state, _, buffers = _remove_buffers(w.get_state())
        total += len(json.dumps(state, default=str)) + sum(memoryview(b).nbytes for b in buffers)
    return total


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args()
    data = Path(os.environ.get("MAPWIDGET_DATA", HERE.parent.parent / "shared" / "data"))
    os.environ.setdefault("MAPWIDGET_CACHE", tempfile.mkdtemp(prefix="mapwidget-bench-"))
    os.environ.setdefault("MAPWIDGET_PROGRESS", "off")
    import ipywidgets

    import mapwidget as mw
    from mapwidget.viz.colors import shared_range, to_rgb
    from mapwidget.viz.scene import ShapeView

    src = mw.load_shape(data / "large" / "david0.off")
    tgt = mw.load_shape(data / "large" / "david6.off")
    ins = mw.MapInspector(src, tgt, np.arange(src.n_vertices), k=30, k_max=30, k_source=300)
    cap = Capture()
    n = src.n_vertices + tgt.n_vertices

    times, sent = [], []
    for r in range(args.repeats):
        cap.reset()
        t0 = time.perf_counter()
        ins.index = 1 + (r + 1) % 30
        times.append(time.perf_counter() - t0)
        sent.append(cap.bytes)

    naive_t, naive_b = [], []
    import warnings

    warnings.simplefilter("ignore", DeprecationWarning)  # Widget.widgets, to list new widgets
    for _ in range(max(3, args.repeats // 5)):
        before = set(ipywidgets.Widget.widgets)
        t0 = time.perf_counter()
        w_m, w_n = ins.current_values()
        vmin, vmax = shared_range(w_m, w_n)
        a = ShapeView(src)
        b = ShapeView(tgt)
        a.set_colors(to_rgb(w_m, vmin, vmax))
        b.set_colors(to_rgb(w_n, vmin, vmax))
        naive_t.append(time.perf_counter() - t0)
        created = [ipywidgets.Widget.widgets[k] for k in set(ipywidgets.Widget.widgets) - before]
        naive_b.append(_open_bytes(created))
        for w in created:
            w.close()

    ms, naive_ms = 1000 * np.median(times), 1000 * np.median(naive_t)
    print(
        f"# {time.strftime('%Y-%m-%d')} on {os.cpu_count()} cores; david0 -> david6, {src.n_vertices} + {tgt.n_vertices} vertices"
    )
    print(
        f"selection change (MapInspector): median {ms:7.1f} ms, {np.median(sent) / 1e6:7.2f} MB sent = {np.median(sent) / n:5.2f} bytes per vertex per shape"
    )
    print(
        f"naive (rebuild both meshes):     median {naive_ms:7.1f} ms, {np.median(naive_b) / 1e6:7.2f} MB sent = {np.median(naive_b) / n:5.2f} bytes per vertex per shape"
    )
    print(f"ratio naive / inspector: time {naive_ms / ms:.1f}x, bytes {np.median(naive_b) / np.median(sent):.1f}x")


if __name__ == "__main__":
    main()
