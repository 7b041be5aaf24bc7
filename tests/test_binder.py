"""binder/ works: its requirements install in a fresh virtual environment, its
postBuild installs the package, and the quickstart runs there without the real data."""

from pathlib import Path

from helpers import fresh_venv, run_checked, uv_install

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


def test_binder_environment_runs_the_quickstart(tmp_path):
    venv = tmp_path / "binder-venv"
    python, env = fresh_venv(venv, drop=("MAPWIDGET_DATA",))
    # repo2docker installs requirements.txt with pip; uv installs the same packages in
    # seconds, and with them the package's own dependencies as pyproject.toml
    # declares them (the main install resolves the same list), so that postBuild, which runs
    # as written with its own pip, has only the package itself to build and install: pip
    # resolving, downloading and compiling numpy, SciPy, matplotlib and the rest made postBuild
    # take 39 s here, against 6 s with them in place. (That a plain install gives the command
    # line with figures is tests/test_wheel.py's.)
    uv_install(python, "-r", ROOT / "binder" / "requirements.txt", "-r", ROOT / "pyproject.toml", env=env)
    run_checked(["bash", ROOT / "binder" / "postBuild"], cwd=ROOT, env=env)
    # the package was installed into the venv, not taken from this checkout
    where = run_checked([python, "-c", "import mapwidget, sys; print(mapwidget.__file__)"], cwd=tmp_path, env=env)
    assert where.strip().startswith(str(venv)), where
    report = run_checked(
        [python, "-c", RUN_QUICKSTART, ROOT / "notebooks" / "01-quickstart.ipynb"], cwd=tmp_path, env=env
    )
    # the inspector's output carries its picture beside the widget view, next to the static figure
    assert "errors=0 widgets=1 images=2" in report, report
