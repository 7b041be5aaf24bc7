"""The live view in marimo (issue #39): ``marimo run``, headless, in Chromium.

An inspector that ends a marimo cell shows its live view (marimo renders anywidgets, not
ipywidgets), with a strip of controls inside it: both shapes draw, a double click on the source
reaches Python (which sends the picked vertex's readout back), and a control in the strip drives
the inspector. Screenshots go to ``artifacts/ui/live-marimo/``.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from test_browser_live import CANVASES, _drawn, _ours

from helpers import launch_chromium, png_array, require_chromium, session_cache, wait_until

pytestmark = pytest.mark.ui

ARTIFACTS = Path(__file__).resolve().parent.parent / "artifacts" / "ui"
APP = """import marimo

app = marimo.App()


@app.cell
def _():
    import mapwidget as mw
    from mapwidget import datasets

    d = datasets.demo_pair(subdivisions=3)
    w = mw.MapInspector(d.source, d.target, d.map, k=20, k_max=30)
    w
    return (w,)


if __name__ == "__main__":
    app.run()
"""


def test_marimo_draws_both_shapes_live_and_a_pick_reaches_python(tmp_path_factory):
    """``marimo run``: the inspector that ends a cell is its live view, with controls inside it."""
    require_chromium()
    pytest.importorskip("marimo")
    from playwright.sync_api import sync_playwright

    root = tmp_path_factory.mktemp("marimo")
    (root / "app.py").write_text(APP)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = dict(os.environ, MAPWIDGET_PROGRESS="off", MAPWIDGET_CACHE=str(session_cache(tmp_path_factory)))
    log = open(root / "marimo.log", "w")
    proc = subprocess.Popen(
        [sys.executable, "-m", "marimo", "run", str(root / "app.py"), "--headless", "--port", str(port),
         "--host", "127.0.0.1", "--no-token"],
        env=env, stdout=log, stderr=subprocess.STDOUT,
    )  # fmt: skip
    base = f"http://127.0.0.1:{port}"
    out = ARTIFACTS / "live-marimo"
    out.mkdir(parents=True, exist_ok=True)
    try:
        import urllib.request

        def answering():
            try:
                urllib.request.urlopen(base, timeout=2).close()
                return True
            except OSError:
                return False

        wait_until(answering, timeout=90, what=f"marimo to answer ({root / 'marimo.log'})", interval=0.5)
        errors, outside = [], []
        with sync_playwright() as p:
            browser = launch_chromium(p)
            page = browser.new_page(viewport={"width": 1300, "height": 1200})
            page.on("pageerror", lambda e: errors.append(f"pageerror: {e}") if _ours(str(e)) else None)
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" and _ours(m) else None)
            page.route(
                "**/*",
                lambda r: (
                    r.continue_() if r.request.url.startswith(base) else (outside.append(r.request.url), r.abort())
                ),
            )
            page.goto(base)
            canvases = page.locator(CANVASES)  # Playwright's locators reach into marimo's shadow roots
            canvases.nth(1).wait_for(timeout=180_000)

            def shots(tag):
                return [png_array(canvases.nth(i).screenshot(path=str(out / f"{tag}-{i}.png"))) for i in range(2)]

            wait_until(lambda: all(_drawn(s) > 0.05 for s in shots("initial")), timeout=60, what="both shapes drawn")
            page.screenshot(path=str(out / "page.png"), full_page=True)
            strip = page.locator(".mw-strip select, .mw-strip input")
            assert strip.count() == 3  # view, end and indicator, inside the view
            # a pick: Python computes the readout of the picked vertex and sends it back
            box = canvases.first.bounding_box()
            canvases.first.dblclick(position={"x": box["width"] * 0.45, "y": box["height"] * 0.5})
            page.locator(".mw-readout", has_text="vertex x = ").first.wait_for(timeout=60_000)
            # a control inside the view drives the inspector in Python: the shrink end
            before = shots("before-shrink")
            page.locator(".mw-strip select[data-name='end']").select_option(label="shrink")
            page.locator(".mw-readout", has_text="(shrink)").first.wait_for(timeout=60_000)
            after = shots("shrink")
            # a canvas shown smaller than it is drawn may screenshot a pixel narrower: compare the common part
            common = [
                tuple(slice(0, min(x, y)) for x, y in zip(a.shape[:2], b.shape[:2])) for a, b in zip(after, before)
            ]
            assert all(np.abs(a[c] - b[c]).mean() > 0.5 for a, b, c in zip(after, before, common))
            page.screenshot(path=str(out / "picked.png"), full_page=True)
            browser.close()
        assert errors == [] and outside == [], (errors, outside)
    finally:
        proc.terminate()
        proc.wait(10)
        log.close()
