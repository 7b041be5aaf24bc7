"""binder/ works: its requirements install in a fresh virtual environment, its
postBuild installs the package, and the quickstart runs there without the real data."""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

RUN_QUICKSTART = """
import sys, nbformat
from nbclient import NotebookClient
nb = nbformat.read(sys.argv[1], as_version=4)
NotebookClient(nb, timeout=600, kernel_name="python3").execute()
errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if o.output_type == "error"]
widgets = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if "application/vnd.jupyter.widget-view+json" in o.get("data", {})]
images = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs if "image/png" in o.get("data", {})]
print(f"errors={len(errors)} widgets={len(widgets)} images={len(images)}")
"""


def _run(cmd, **kwargs):
    done = subprocess.run(cmd, capture_output=True, text=True, **kwargs)
    assert done.returncode == 0, f"{cmd} failed:\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done.stdout


def test_binder_environment_runs_the_quickstart(tmp_path):
    venv = tmp_path / "binder-venv"
    _run([sys.executable, "-m", "venv", str(venv)])
    bindir = venv / "bin"
    env = {k: v for k, v in os.environ.items() if k not in ("MAPWIDGET_DATA", "VIRTUAL_ENV", "PYTHONPATH")}
    env.update(PATH=f"{bindir}{os.pathsep}{env.get('PATH', '')}", MAPWIDGET_PROGRESS="off", PIP_DISABLE_PIP_VERSION_CHECK="1")
    _run([str(bindir / "python"), "-m", "pip", "install", "-q", "-r", str(ROOT / "binder" / "requirements.txt")], env=env)
    _run(["bash", str(ROOT / "binder" / "postBuild")], cwd=ROOT, env=env)
    # the package was installed into the venv, not taken from this checkout
    where = _run([str(bindir / "python"), "-c", "import mapwidget, sys; print(mapwidget.__file__)"], cwd=tmp_path, env=env)
    assert where.strip().startswith(str(venv)), where
    report = _run([str(bindir / "python"), "-c", RUN_QUICKSTART, str(ROOT / "notebooks" / "01-quickstart.ipynb")], cwd=tmp_path, env=env)
    assert "errors=0 widgets=1 images=1" in report, report
