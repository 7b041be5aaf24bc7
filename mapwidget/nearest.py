"""Nearest neighbours with ties broken the same way on every machine.

Every conversion from a point set to vertex indices in mapwidget (spectral
embeddings to a point-to-point map, unmatched vertices to their nearest matched
one) goes through :func:`nearest_neighbors`. A k-d tree alone returns whichever
of several equally near points its traversal meets first, and which one that is
depends on rounding noise in the coordinates, which changes with BLAS thread
counts. Here every point within a small tolerance of the nearest distance
counts as tied, and the lowest index wins.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import cKDTree

__all__ = ["nearest_neighbors", "TIE_RTOL"]

#: Points whose distance exceeds the nearest one by less than ``TIE_RTOL`` times
#: the coordinate scale (the largest absolute coordinate) are tied.
TIE_RTOL = 1e-8


def nearest_neighbors(points: ArrayLike, queries: ArrayLike, *, rtol: float = TIE_RTOL) -> np.ndarray:
    """Index of the nearest point for each query; ties go to the lowest index.

    Parameters
    ----------
    points : (n_points, d) array_like
    queries : (n_queries, d) array_like
    rtol : float
        Distances within ``rtol * scale`` of the nearest one count as tied,
        where ``scale`` is the largest absolute coordinate of both sets.

    Returns
    -------
    (n_queries,) int64 ndarray
    """
    points = np.ascontiguousarray(points, dtype=np.float64)
    queries = np.ascontiguousarray(queries, dtype=np.float64)
    if points.ndim == 1:
        points = points[:, None]
    if queries.ndim == 1:
        queries = queries[:, None]
    if points.shape[0] == 0:
        raise ValueError("nearest_neighbors needs at least one point")
    if points.shape[1] != queries.shape[1]:
        raise ValueError(f"points have {points.shape[1]} coordinates but queries have {queries.shape[1]}")
    tree = cKDTree(points)
    if points.shape[0] == 1:
        return np.zeros(queries.shape[0], dtype=np.int64)
    dist, idx = tree.query(queries, k=2, workers=-1)
    scale = max(float(np.abs(points).max(initial=0.0)), float(np.abs(queries).max(initial=0.0)), 1e-300)
    tol = rtol * scale
    best = idx[:, 0].astype(np.int64)
    tied = np.flatnonzero(dist[:, 1] - dist[:, 0] <= tol)
    if tied.size:
        # every point within the tolerance of the nearest distance, lowest index first
        balls = tree.query_ball_point(queries[tied], dist[tied, 0] + tol, workers=-1)
        best[tied] = [min(b) for b in balls]
    return best
