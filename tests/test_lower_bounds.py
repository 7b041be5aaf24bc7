"""The engine's declared lower bounds are real: pyproject's minimum versions of
dependencies (numpy, scipy, trimesh, qdldl, the widget layer's and the rest) install together
in a fresh virtual environment, and the engine tests on synthetic shapes pass there."""

from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from helpers import fresh_venv, run_checked, uv_install

ROOT = Path(__file__).resolve().parent.parent
ENGINE_TESTS = [
    "test_geometry.py",
    "test_spectrum.py",
    "test_solvers.py",
    "test_analysis.py",
    "test_metrics.py",
    "test_io.py",
    "test_bad_input.py",
    "test_diagnosis.py",
]


def lowest_versions():
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    pins = []
    for dep in deps:
        name, _, version = dep.partition(">=")
        assert version, f"dependency {dep!r} has no lower bound"
        pins.append(f"{name.strip()}=={version.strip()}.*")
    return pins


def test_engine_passes_its_tests_with_the_lowest_dependencies(tmp_path):
    # the synthetic engine tests: the real-data ones run in the main run, with the current
    # versions; here they would repeat the longest solves for what the small cases already show
    py, env = fresh_venv(tmp_path / "lowest", drop=("MAPWIDGET_DATA", "MAPWIDGET_REQUIRE_DATA"))
    pins = lowest_versions()
    uv_install(py, *pins, "pytest", env=env)
    # the package itself must accept them (no upgrade happens: --no-deps would hide a conflict)
    uv_install(py, ROOT, env=env)
    versions = run_checked(
        [py, "-c", "import numpy, scipy, trimesh; print(numpy.__version__, scipy.__version__, trimesh.__version__)"],
        env=env,
        cwd=tmp_path,
    ).split()
    assert [v.split(".")[:2] for v in versions] == [p.split("==")[1].rstrip(".*").split(".")[:2] for p in pins[:3]]
    out = run_checked(
        [
            py,
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "-o",
            "addopts=",
            "-W",
            "error::RuntimeWarning",
            *[str(ROOT / "tests" / t) for t in ENGINE_TESTS],
        ],
        env=env,
        cwd=tmp_path,
    )
    assert " passed" in out and "failed" not in out, out[-2000:]
