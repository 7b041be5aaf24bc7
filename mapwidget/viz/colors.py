"""Shared colour scales: one range for both shapes, symmetric for signed functions."""

from __future__ import annotations

import numpy as np

from .deps import require
from .theme import THEME

__all__ = [
    "shared_range",
    "checked_range",
    "to_rgb",
    "xyz_colors",
    "region_rgb",
    "DEFAULT_CMAP",
    "SCORE_CMAP",
    "REGION_PALETTE",
    "POINT_PALETTE",
    "hex_colour",
]

DEFAULT_CMAP = "RdBu_r"
#: Colour map of the diagnosis score (0 = fine, high = likely wrong).
SCORE_CMAP = "magma_r"
#: Region colours, in region order (matplotlib's tab10 without its grey); vertices
#: outside every region are light grey.
REGION_PALETTE = np.array(
    [
        [0.122, 0.467, 0.706],
        [1.000, 0.498, 0.055],
        [0.173, 0.627, 0.173],
        [0.839, 0.153, 0.157],
        [0.580, 0.404, 0.741],
        [0.549, 0.337, 0.294],
        [0.890, 0.467, 0.761],
        [0.737, 0.741, 0.133],
        [0.090, 0.745, 0.812],
    ],
    dtype=np.float32,
)
#: Colours of marked points (landmarks, picked vertices), the same on both shapes
#: so that a point and its image read as one pair (matplotlib's "Set1"; distinct
#: from the region colours they are drawn over).
POINT_PALETTE = np.array(
    [
        [0.894, 0.102, 0.110],
        [0.216, 0.494, 0.722],
        [0.302, 0.686, 0.290],
        [0.596, 0.306, 0.639],
        [1.000, 0.498, 0.000],
        [1.000, 1.000, 0.200],
        [0.651, 0.337, 0.157],
        [0.969, 0.506, 0.749],
    ],
    dtype=np.float32,
)
#: Vertices outside every region: the theme's neutral grey.
NO_REGION = np.full(3, THEME.neutral, dtype=np.float32)


def hex_colour(rgb) -> str:
    """A colour (3 floats in [0, 1]) as CSS and matplotlib take it: ``"#rrggbb"``."""
    return "#" + "".join(f"{int(round(255 * float(c))):02x}" for c in rgb)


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


def checked_range(color_range):
    """``(low, high)`` as floats, or a ValueError naming the bad range."""
    lo, hi = (float(x) for x in color_range)
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ValueError(f"color_range must be (low, high) with low < high, got {tuple(color_range)!r}")
    return lo, hi


def to_rgb(values, vmin, vmax, cmap=DEFAULT_CMAP):
    """(n, 3) float32 RGB in [0, 1] for ``values`` under a matplotlib colour map."""
    colormaps = require("matplotlib", "colouring values").colormaps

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


def region_rgb(labels, n_regions=None):
    """(n, 3) float32 RGB: region i in ``REGION_PALETTE[i]``, the rest (label -1 or >= n_regions) grey.

    Regions past the palette's length are grey too: more colours than that
    cannot be told apart.
    """
    labels = np.asarray(labels)
    n_regions = len(REGION_PALETTE) if n_regions is None else min(int(n_regions), len(REGION_PALETTE))
    rgb = np.tile(NO_REGION, (labels.size, 1))
    shown = (labels >= 0) & (labels < n_regions)
    rgb[shown] = REGION_PALETTE[labels[shown]]
    return rgb
