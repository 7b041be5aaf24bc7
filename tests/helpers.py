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
