"""Make the README's pictures again: run it whenever the views change.

    python scripts/readme_pictures.py

- ``docs/demo.png``: ``mapwidget demo --output docs/demo.png`` (the static figure).
- ``docs/inspector.png``: the quickstart notebook run in JupyterLab in headless
  Chromium (``/usr/bin/chromium``, as in the browser tests), and the first
  ``MapInspector`` output photographed as a person sees it: every control of
  the current views included.

Needs what the browser tests need (``pip install -e ".[test]"`` and Debian's
chromium; ``scripts/test.sh`` installs both).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from helpers import KERNEL_IDLE_JS, launch_chromium, start_jupyter, stop_jupyter  # noqa: E402


def demo_figure(path: Path) -> None:
    subprocess.run([sys.executable, "-m", "mapwidget", "demo", "--output", str(path), "--quiet"], check=True, cwd=ROOT)
    print(f"wrote {path.relative_to(ROOT)}")


def inspector_screenshot(path: Path) -> None:
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory(prefix="mapwidget-pictures-") as tmp:
        root = Path(tmp)
        nb = nbformat.read(ROOT / "notebooks" / "01-quickstart.ipynb", as_version=4)
        for cell in nb.cells:
            if cell.cell_type == "code":
                cell.outputs, cell.execution_count = [], None
        nbformat.write(nb, root / "quickstart.ipynb")
        # JupyterLab would ask, in a toast over the picture, whether to fetch its news
        settings = root / "lab-settings" / "@jupyterlab" / "apputils-extension"
        settings.mkdir(parents=True)
        (settings / "notification.jupyterlab-settings").write_text('{"fetchNews": "false"}')
        os.environ["JUPYTERLAB_SETTINGS_DIR"] = str(root / "lab-settings")
        proc, base = start_jupyter(root, "lab", root / "cache")
        try:
            with sync_playwright() as p:
                browser = launch_chromium(p)
                page = browser.new_page(viewport={"width": 1300, "height": 1400})
                page.goto(f"{base}/lab/workspaces/pictures/tree/quickstart.ipynb")
                page.wait_for_function(KERNEL_IDLE_JS, timeout=120_000)
                page.evaluate("() => window.jupyterapp.commands.execute('notebook:run-all-cells')")
                page.wait_for_function(
                    "() => document.querySelectorAll('.jupyter-widgets canvas').length >= 2", timeout=300_000
                )
                page.wait_for_function(KERNEL_IDLE_JS, timeout=300_000)
                page.wait_for_timeout(3000)  # let WebGL draw
                widget = page.locator(".jp-OutputArea-output").filter(has=page.locator("canvas")).first
                widget.scroll_into_view_if_needed()
                widget.screenshot(path=str(path))
                browser.close()
        finally:
            stop_jupyter(proc)
    print(f"wrote {path.relative_to(ROOT)}")


if __name__ == "__main__":
    demo_figure(ROOT / "docs" / "demo.png")
    inspector_screenshot(ROOT / "docs" / "inspector.png")
