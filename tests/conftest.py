import os
from pathlib import Path

import numpy as np
import pytest

# Progress bars off and a private cache for the whole test run; tests that
# exercise the cache point MAPWIDGET_CACHE at their own folder.
os.environ.setdefault("MAPWIDGET_PROGRESS", "off")
# Module-scoped fixtures run before function-scoped ones, so the session-wide
# cache folder is set here, at import, never the user's own cache.
import tempfile

os.environ["MAPWIDGET_CACHE"] = tempfile.mkdtemp(prefix="mapwidget-test-cache-")


@pytest.fixture(autouse=True)
def _isolated_cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("MAPWIDGET_CACHE", str(tmp_path_factory.getbasetemp() / "cache"))


def data_dir():
    value = os.environ.get("MAPWIDGET_DATA")
    return Path(value) if value else None


@pytest.fixture(scope="session")
def data():
    """The shared real-data folder; skips with a message when it is not configured."""
    d = data_dir()
    if d is None:
        pytest.skip("MAPWIDGET_DATA is not set: real-mesh tests need the shared data folder (export MAPWIDGET_DATA=../shared/data)")
    if not d.is_dir():
        pytest.skip(f"MAPWIDGET_DATA={d} is not a folder")
    return d


@pytest.fixture(scope="session")
def tiny_lions(data):
    import mapwidget as mw

    m = mw.load_shape(data / "tiny" / "tiny_lion_ref.off")
    n = mw.load_shape(data / "tiny" / "tiny_lion_05.off")
    return m, n


def grid(nx=12, ny=9, size=(1.0, 0.75)):
    """A flat rectangular triangulated grid (a mesh with boundary)."""
    xs = np.linspace(0, size[0], nx)
    ys = np.linspace(0, size[1], ny)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    v = np.stack([X.ravel(), Y.ravel(), np.zeros(X.size)], 1)
    idx = np.arange(nx * ny).reshape(nx, ny)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    f = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return v, f
