"""A fresh clone without the shared data passes, and says what it skipped; CI cannot pass by skipping."""

import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: What a run without the data ends with: how to give it the data (the folder beside the clone, or one's own)
SUMMARY = re.compile(
    r"^(\d+) tests were skipped: they need the shared data; (export MAPWIDGET_DATA=\.\./shared/data|the data are "
    r"not in this clone: point MAPWIDGET_DATA at a folder of meshes and maps laid out as CONTRIBUTING.md's 'The "
    r"real data' says)$",
    re.M,
)


def _pytest(**env):
    clean = {k: v for k, v in os.environ.items() if k not in ("MAPWIDGET_DATA", "MAPWIDGET_REQUIRE_DATA")}
    clean = {k: v for k, v in clean.items() if not k.startswith(("PYTEST_", "MAPWIDGET_TEST"))}
    clean.update(env)
    return subprocess.run(
        [sys.executable, "-m", "pytest", "tests/test_real_data.py", "-q", "-p", "no:cacheprovider", "-p", "no:xdist"],
        cwd=ROOT,
        env=clean,
        capture_output=True,
        text=True,
    )


def test_without_the_data_its_tests_skip_and_the_run_says_how_to_run_them():
    done = _pytest()
    assert done.returncode == 0, done.stdout[-2000:]
    found = SUMMARY.search(done.stdout)
    assert found and int(found.group(1)) > 3, done.stdout[-2000:]
    assert " passed" not in done.stdout.splitlines()[-1]  # every test of the file needs the data


def test_with_require_data_set_those_skips_fail():
    done = _pytest(MAPWIDGET_REQUIRE_DATA="1")
    assert done.returncode == 1, done.stdout[-2000:]
    assert "MAPWIDGET_REQUIRE_DATA is set, so this run must have it" in done.stdout
    assert "skipped" not in done.stdout.splitlines()[-1] and not SUMMARY.search(done.stdout)
