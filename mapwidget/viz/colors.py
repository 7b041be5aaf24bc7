"""Shared colour scales: one range for both shapes, symmetric for signed functions."""

from __future__ import annotations

import numpy as np

__all__ = ["shared_range", "to_rgb", "xyz_colors", "DEFAULT_CMAP"]

DEFAULT_CMAP = "RdBu_r"


def shared_range(*arrays, symmetric=None):
    """(vmin, vmax) covering every array; symmetric about 0 when values change sign.

    Parameters
    ----------
    *arrays : ndarray
        The values shown on each shape (e.g. ``w`` on N and ``w∘T`` on M).
    symmetric : bool, optional
        Force (or forbid) a range symmetric about 0; default: symmetric when the
        values take both signs.
    """
    values = np.concatenate([np.ravel(a) for a in arrays])
    lo, hi = float(values.min()), float(values.max())
    if symmetric is None:
        symmetric = lo < 0 < hi
    if symmetric:
        m = max(abs(lo), abs(hi)) or 1.0
        return -m, m
    if hi == lo:
        hi = lo + 1.0
    return lo, hi


def to_rgb(values, vmin, vmax, cmap=DEFAULT_CMAP):
    """(n, 3) float32 RGB in [0, 1] for ``values`` under a matplotlib colour map."""
    from matplotlib import colormaps

    x = (np.asarray(values, dtype=np.float64) - vmin) / (vmax - vmin)
    return colormaps[cmap](np.clip(x, 0.0, 1.0))[:, :3].astype(np.float32)


def xyz_colors(target_vertices, t):
    """Classic colour transfer (paper Fig. 2b): XYZ of N as RGB on N, pulled back to M.

    Parameters
    ----------
    target_vertices : (n_target, 3) array_like
    t : (n_source,) int array_like
        The map M → N.

    Returns
    -------
    source_rgb : (n_source, 3) float32
    target_rgb : (n_target, 3) float32
    """
    v = np.asarray(target_vertices, dtype=np.float64)
    lo, hi = v.min(0), v.max(0)
    rgb = ((v - lo) / np.where(hi > lo, hi - lo, 1.0)).astype(np.float32)
    return rgb[np.asarray(t)], rgb
