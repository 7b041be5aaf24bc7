"""The package as a user gets it from the index: ``python -m build`` makes a wheel and an sdist
that ``twine check --strict`` accepts; the wheel holds the package and its viewer but no data;
installed (not editable) in a fresh virtual environment, it draws the demo and runs the README's
notebook example outside the source tree."""

import re
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

import pytest

from helpers import fresh_venv, run_checked, uv_install

ROOT = Path(__file__).resolve().parent.parent
DIST_NAME = "mapwidget_shapes"  # the distribution "mapwidget-shapes", normalised as in file names
#: mesh, map and array files: none of them belongs in a distribution (the demo data is generated)
DATA_SUFFIXES = (".off", ".obj", ".ply", ".stl", ".vts", ".map", ".npz", ".npy", ".mat")


@pytest.fixture(scope="module")
def dist(tmp_path_factory):
    out = tmp_path_factory.mktemp("dist")
    # uv makes build's isolated environment (hatchling) as pip would, in a fraction of the time
    run_checked([sys.executable, "-m", "build", "--installer", "uv", "--outdir", out, ROOT], cwd=ROOT)
    wheels, sdists = sorted(out.glob("*.whl")), sorted(out.glob("*.tar.gz"))
    assert len(wheels) == 1 and len(sdists) == 1, sorted(p.name for p in out.iterdir())
    return wheels[0], sdists[0]


def test_build_gives_a_wheel_and_an_sdist_that_twine_accepts(dist):
    wheel, sdist = dist
    import mapwidget

    assert wheel.name.startswith(f"{DIST_NAME}-{mapwidget.__version__}-"), wheel.name
    done = subprocess.run(
        [sys.executable, "-m", "twine", "check", "--strict", str(wheel), str(sdist)], capture_output=True, text=True
    )
    assert done.returncode == 0 and done.stdout.count("PASSED") == 2, done.stdout + done.stderr


def test_the_wheel_holds_the_package_and_its_viewer_and_no_data(dist):
    wheel, sdist = dist
    names = zipfile.ZipFile(wheel).namelist()
    assert "mapwidget/__init__.py" in names and "mapwidget/py.typed" in names
    # the offline page's viewer and the vendored three.js with its licence
    for shipped in ("mapwidget/viz/viewer.js", "mapwidget/viz/vendor/three.module.min.js"):
        assert shipped in names, shipped
    assert any(n.endswith("LICENSE-three.txt") for n in names) and any(n.endswith("/LICENSE") for n in names)
    assert not [n for n in names if not n.startswith(("mapwidget/", f"{DIST_NAME}-"))], "files outside the package"
    assert not [n for n in names if n.lower().endswith(DATA_SUFFIXES)], "data files in the wheel"
    with tarfile.open(sdist) as tar:
        members = tar.getnames()
    assert not [n for n in members if n.lower().endswith(DATA_SUFFIXES)], "data files in the sdist"
    assert not [n for n in members if "/docs/_build/" in n or "/docs/_gallery/" in n]
    metadata = zipfile.ZipFile(wheel).read(f"{wheel.name.split('-')[0]}-{wheel.name.split('-')[1]}.dist-info/METADATA")
    assert b"Name: mapwidget-shapes" in metadata


def test_the_installed_wheel_draws_the_demo_and_runs_the_readme_example(dist, tmp_path):
    wheel, _ = dist
    venv = tmp_path / "user"
    python, env = fresh_venv(venv, drop=("MAPWIDGET_DATA", "MAPWIDGET_REQUIRE_DATA"))
    uv_install(python, wheel, env=env)
    work = tmp_path / "elsewhere"  # outside the source tree: nothing can be imported from the checkout
    work.mkdir()
    where = run_checked([python, "-c", "import mapwidget; print(mapwidget.__file__)"], cwd=work, env=env)
    assert where.strip().startswith(str(venv)), where
    run_checked([venv / "bin" / "mapwidget", "demo", "--output", "x.png", "--quiet"], cwd=work, env=env)
    assert (work / "x.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    example = next(b for b in re.findall(r"```python\n(.*?)```", readme, re.S) if "datasets.demo_pair()" in b)
    script = example + "\nimport os\nprint(type(ins).__name__, os.path.getsize('inspector.png'))\n"
    out = run_checked([python, "-c", script], cwd=work, env=env)
    name, size = out.split()[-2:]
    assert name == "MapInspector" and int(size) > 10_000, out


def test_extras_that_name_the_package_name_this_distribution():
    """``test = ["mapwidget-shapes[docs,...]"]``: an extra naming the old distribution name would
    install the other project called mapwidget over this one (it did, once)."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["name"] == "mapwidget-shapes"
    mentions = [
        req for reqs in project["optional-dependencies"].values() for req in reqs if re.match(r"mapwidget\b", req, re.I)
    ]
    assert mentions and all(re.match(r"mapwidget-shapes\[", req) for req in mentions), mentions
