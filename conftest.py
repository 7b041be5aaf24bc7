"""What every test run shares, tests/ and notebooks/ alike: how it treats a missing shared data folder.

Tests that need the real meshes skip with a reason that contains
:data:`DATA_SKIP` when ``$MAPWIDGET_DATA`` is not set, so that a fresh clone's
test command passes, and the run ends with one line saying how many were skipped
and how to run them. CI sets ``MAPWIDGET_REQUIRE_DATA=1`` (``.ci/run``): those
skips are then failures, so that CI never passes by skipping.
"""

import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / "tests"))  # the tests' helpers, for one sentence
from helpers import where_data  # noqa: E402

# A relative $MAPWIDGET_DATA (CONTRIBUTING says `export MAPWIDGET_DATA=../shared/data`) is taken from
# where pytest starts, once, for everything this run starts: notebook kernels run in their own
# folders, and subprocesses and browser kernels in temporary ones.
if os.environ.get("MAPWIDGET_DATA", "").strip():
    os.environ["MAPWIDGET_DATA"] = os.path.abspath(os.path.expanduser(os.environ["MAPWIDGET_DATA"].strip()))

#: The words every skip for want of the shared data says (and only those skips).
DATA_SKIP = "needs the shared data"


#: The variable that turns those skips into failures.
REQUIRE_DATA = "MAPWIDGET_REQUIRE_DATA"


def _reason(report) -> str:
    longrepr = report.longrepr
    return longrepr[2] if isinstance(longrepr, tuple) and len(longrepr) == 3 else str(longrepr)


def _required() -> bool:
    return os.environ.get(REQUIRE_DATA, "").strip().lower() not in ("", "0", "no", "false", "off")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if report.skipped and DATA_SKIP in _reason(report) and _required():
        report.outcome = "failed"
        report.longrepr = f"{_reason(report)}; ${REQUIRE_DATA} is set, so this run must have it"


def pytest_terminal_summary(terminalreporter):
    skipped = [r for r in terminalreporter.stats.get("skipped", []) if DATA_SKIP in _reason(r)]
    if skipped:
        terminalreporter.write_line(f"{len(skipped)} tests were skipped: they need the shared data; {where_data()}")
