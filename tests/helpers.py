"""Shared test helpers (a module, not conftest: notebooks/ has a conftest too)."""

import os
from pathlib import Path

import numpy as np


def data_dir():
    value = os.environ.get("MAPWIDGET_DATA")
    return Path(value) if value else None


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


def run_checked(cmd, **kwargs):
    """Run a command; on failure, fail with the tail of its output. Returns stdout."""
    import subprocess

    done = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kwargs)
    assert done.returncode == 0, f"{cmd} failed:\n{done.stdout[-4000:]}\n{done.stderr[-3000:]}"
    return done.stdout


def fresh_venv(path, drop=()):
    """A new virtual environment at ``path``: (its python, an environment for it).

    The environment puts the venv first on PATH and leaves out this process's
    venv and the variables named in ``drop``.
    """
    import sys

    run_checked([sys.executable, "-m", "venv", path])
    bindir = Path(path) / "bin"
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH", *drop)}
    env.update(
        PATH=f"{bindir}{os.pathsep}{env.get('PATH', '')}", PIP_DISABLE_PIP_VERSION_CHECK="1", MAPWIDGET_PROGRESS="off"
    )
    return bindir / "python", env
