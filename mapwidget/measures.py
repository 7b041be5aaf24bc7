"""Vertex measures dμ: area, heat-kernel-signature weighted area, or user arrays.

A measure is a positive value per vertex. It enters the analysis as the
diagonal mass matrix F of the generalized eigenproblem ``W φ = λ F φ``
(paper §4.4), so it changes both the basis and the notion of distortion.
"""

from __future__ import annotations

import numpy as np

from .shape import Shape

__all__ = ["vertex_measure", "hks", "MEASURES", "DEFAULT_HKS_TIME"]

MEASURES = ("area", "barycentric", "hks")

#: Diffusion time of the HKS measure, for a shape scaled to unit area.
DEFAULT_HKS_TIME = 0.01


def hks(shape: Shape, time=DEFAULT_HKS_TIME, k=100, **basis_kwargs):
    """Heat kernel signature ``h_t(x) = Σ_i exp(-λ_i t) φ_i(x)²``.

    Computed from the area eigenbasis of the shape rescaled to unit area, so
    ``time`` does not depend on the units of the mesh.

    Parameters
    ----------
    shape : Shape
    time : float
        Diffusion time for the unit-area shape. Small times see local curvature,
        large times see the whole shape; the default makes limbs, ears and tails
        weigh more than the torso.
    k : int
        Number of eigenpairs in the sum (capped by the mesh size).

    Returns
    -------
    (n_vertices,) ndarray
        Positive values; larger at protruding extremities.
    """
    from .spectrum import laplace_basis

    if not np.isfinite(time) or time <= 0:
        raise ValueError(f"HKS time must be a positive number, got {time!r}")
    k = min(int(k), shape.n_vertices - 1)
    basis = laplace_basis(shape, k, measure="area", normalize=True, **basis_kwargs)
    weights = np.exp(-basis.eigenvalues * time)
    return (basis.eigenvectors**2) @ weights


def vertex_measure(shape: Shape, measure="area", normalize=True, hks_time=DEFAULT_HKS_TIME, **basis_kwargs):
    """Resolve a measure specification to a positive per-vertex array.

    Parameters
    ----------
    shape : Shape
    measure : {"area", "barycentric", "hks"} or (n_vertices,) array_like
        ``"area"``: mixed Voronoi areas (Meyer et al. 2002). ``"barycentric"``: a
        third of each adjacent face area. ``"hks"``: the area measure multiplied
        by the heat kernel signature, ``dμ(x) = a(x) h_t(x)`` (see :func:`hks`), so
        extremities weigh more. An array gives the measure directly; it must be
        finite and positive with one value per vertex.
    normalize : bool
        Scale the measure to total mass 1 (default), so that an isometry up to
        global scale has all singular values close to 1.
    hks_time : float
        Diffusion time for ``"hks"``, relative to the unit-area shape.

    Returns
    -------
    (n_vertices,) ndarray of float64
    """
    label = f"measure on shape {shape.name!r}" if shape.name else "measure"
    if isinstance(measure, str):
        if measure == "area":
            mu = shape.voronoi_mass.copy()
        elif measure == "barycentric":
            from .geometry import mass

            mu = mass(shape.vertices, shape.faces, kind="barycentric")
        elif measure == "hks":
            mu = shape.voronoi_mass * hks(shape, hks_time, **basis_kwargs)
        else:
            raise ValueError(
                f"unknown measure {measure!r}; use one of {', '.join(MEASURES)} or an "
                "array with one positive value per vertex"
            )
        # Vertices no face uses have zero area; the spectrum solves without them.
        mu[~shape.referenced] = 0.0
    else:
        mu = np.asarray(measure)
        if mu.dtype == object or mu.dtype.kind not in "iuf":
            raise ValueError(f"{label} must be numeric, got dtype {mu.dtype}")
        mu = mu.astype(np.float64).ravel() if mu.ndim == 2 and 1 in mu.shape else mu.astype(np.float64)
        if mu.ndim != 1 or mu.shape[0] != shape.n_vertices:
            raise ValueError(
                f"{label} has shape {mu.shape} but the shape has {shape.n_vertices} "
                "vertices; give one value per vertex"
            )
        if not np.all(np.isfinite(mu)):
            i = int(np.flatnonzero(~np.isfinite(mu))[0])
            raise ValueError(f"{label} has a non-finite value {mu[i]} at vertex {i}")
        if np.any(mu <= 0):
            i = int(np.flatnonzero(mu <= 0)[0])
            count = int(np.sum(mu <= 0))
            raise ValueError(
                f"{label} must be positive at every vertex, but {count} values are <= 0 "
                f"(first: {mu[i]} at vertex {i}); add a small floor, e.g. "
                "np.maximum(mu, 1e-6 * mu.max())"
            )
    total = mu.sum()
    if not total > 0:
        raise ValueError(f"{label} has zero total mass: does the mesh have any area?")
    if normalize:
        mu = mu / total
    return mu
