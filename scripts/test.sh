#!/usr/bin/env bash
# Install what the tests need, then run them (README's second command; .ci/run runs it too).
#
#   bash scripts/test.sh            everything: tests/ on three workers with BLAS on 1 thread
#                                   each (the tutorials in a browser), then the tutorials under
#                                   nbval on 2 threads
#   bash scripts/test.sh ARGS...    one pytest run with ARGS (e.g. tests/test_io.py -x)
set -euo pipefail
cd "$(dirname "$0")/.."
# The browser tests drive Debian's Chromium (Playwright's own download is not used), and
# the offline page's viewer script is checked by node (tests/test_html.py).
missing=""
[ -x /usr/bin/chromium ] || missing="chromium"
command -v node >/dev/null || missing="$missing nodejs"
if [ -n "$missing" ]; then
    if [ "$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi
    $SUDO apt-get update -qq
    # shellcheck disable=SC2086
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing >/dev/null
fi
# uv installs the same packages as pip (both take the newest that fit) in 20 s
# rather than the 77 s pip takes for JupyterLab and the rest; it comes from PyPI.
# Python keeps the bytecode it compiles (where PYTHONDONTWRITEBYTECODE is set, as on
# this machine, every process compiled every module it imported from this checkout
# again): each module is compiled by the first process that imports it, rather than
# all ~200 packages up front (--compile-bytecode took the install from 3 s to 31 s).
unset PYTHONDONTWRITEBYTECODE
# --excludes: scripts/test-excludes.txt says what it leaves out and why (uv 0.13 has it).
python -m pip install -q "uv>=0.13"
python -m uv pip install -q --excludes scripts/test-excludes.txt --python "$(command -v python)" -e ".[test]"
threads() { OPENBLAS_NUM_THREADS=$1 OMP_NUM_THREADS=$1 MKL_NUM_THREADS=$1 "${@:2}"; }
if [ "$#" -gt 0 ]; then
    python -m pytest "$@"
    exit
fi
# Three workers (pytest-xdist) on the two cores: one test file per group, each browser
# module once per front end, the longest groups handed out first (--no-loadscope-reorder
# keeps the order conftest gives them). Much of a browser test is waiting (a page, a
# kernel, a server, the package index), so a third worker fills the cores: `pytest
# tests` took 12:02 on three workers and 14:57 on two, same commit, same day. (An
# earlier try, when each tutorial still started its own Jupyter server, was no faster.)
# The slowest tests are listed at the end of each run.
# A checked output that depends on the BLAS thread count must fail here, not on
# someone else's machine: the tutorials' checked cells are compared under both
# settings. The workers have one BLAS thread each (two workers with two threads each
# on two cores made every test 2-3 times slower); in their run every tutorial
# runs once, in a browser (tests/test_browser_notebooks.py), which compares its
# checked cells with the committed ones as nbval does. nbval then runs the tutorials
# with two threads, on the bases the first run solved and kept in one cache for both
# (MAPWIDGET_TEST_CACHE), one notebook per worker at a time (--dist loadfile keeps a
# notebook's cells on one kernel): 84 s against 126 s one after another, with the
# cache warm; most of a tutorial's time there is Python, not BLAS. That the bases themselves come out the same under
# one and two threads is tested where they are solved
# (tests/test_solvers.py::test_bases_are_the_same_under_one_and_two_blas_threads).
MAPWIDGET_TEST_CACHE="$(mktemp -d "${TMPDIR:-/tmp}/mapwidget-test-cache-XXXXXX")"
export MAPWIDGET_TEST_CACHE
trap 'rm -rf "$MAPWIDGET_TEST_CACHE"' EXIT
threads 1 python -m pytest tests -n 3 --dist loadgroup --no-loadscope-reorder --durations=25
threads 2 python -m pytest notebooks -n 2 --dist loadfile --durations=10
