"""Vertex measures dμ: area, heat-kernel-signature weighted area, or user arrays.

A measure is a positive value per vertex. It enters the analysis as the
diagonal mass matrix F of the generalized eigenproblem ``W φ = λ F φ``
(paper §4.4), so it changes both the basis and the notion of distortion.
"""

from __future__ import annotations

from typing import Union

import numpy as np
from numpy.typing import ArrayLike

from .geometry import mass
from .shape import Shape

#: What every ``measure`` argument accepts: a name from :data:`MEASURES`, one
#: positive value per vertex, or a ``(source_measure, target_measure)`` pair.
MeasureLike = Union[str, ArrayLike, "tuple[str | ArrayLike, str | ArrayLike]"]

__all__ = ["MeasureLike", "resolve_measure", "heat_kernel_signature", "MEASURES", "DEFAULT_HKS_TIME", "HKS_K"]

#: The measure names accepted wherever a ``measure=`` option is, and what each is.
MEASURES = {
    "area": "mixed Voronoi vertex areas (Meyer et al. 2002), as in the paper",
    "barycentric": "a third of the area of each adjacent triangle",
    "hks": "the area measure times the heat kernel signature h_t (extremities weigh more)",
}

#: Diffusion time of the HKS measure, for a shape scaled to unit area.
DEFAULT_HKS_TIME = 0.01
#: Eigenpairs of the area basis summed in the heat kernel signature.
HKS_K = 100


def heat_kernel_signature(
    eigenvalues: ArrayLike, eigenvectors: ArrayLike, time: float = DEFAULT_HKS_TIME
) -> np.ndarray:
    """Heat kernel signature ``h_t(x) = Σ_i exp(-λ_i t) φ_i(x)²`` from an eigenbasis.

    Parameters
    ----------
    eigenvalues : (k,) ndarray
    eigenvectors : (n_vertices, k) ndarray
        An area basis of the shape scaled to unit area (total mass 1), so that
        ``time`` does not depend on the units of the mesh.
    time : float
        Diffusion time. Small times see local curvature, large times the whole
        shape; the default makes limbs, ears and tails weigh more than the torso.

    Returns
    -------
    (n_vertices,) ndarray
        Positive values; larger at protruding extremities.
    """
    if not np.isfinite(time) or time <= 0:
        raise ValueError(f"HKS time must be a positive number, got {time!r}")
    weights = np.exp(-np.asarray(eigenvalues) * time)
    return (np.asarray(eigenvectors) ** 2) @ weights


def resolve_measure(
    shape: Shape, measure: MeasureLike = "area", *, normalize: bool = True, hks: ArrayLike | None = None
) -> np.ndarray:
    """Resolve a measure specification to a positive per-vertex array.

    :func:`mapwidget.vertex_measure` is the same with the heat kernel signature
    computed for you; this one takes it, so that it needs no eigensolver.

    Parameters
    ----------
    shape : Shape
    measure : {"area", "barycentric", "hks"} or (n_vertices,) array_like
        A name from :data:`MEASURES`. ``"hks"`` is ``dμ(x) = a(x) h_t(x)``, the
        area measure times the heat kernel signature (see
        :func:`heat_kernel_signature`). An array gives the measure directly; it
        must be finite and positive with one value per vertex.
    normalize : bool
        Scale the measure to total mass 1 (default), so that an isometry up to
        global scale has all singular values close to 1.
    hks : (n_vertices,) array_like, optional
        The heat kernel signature ``h_t`` of ``shape``, which ``"hks"`` needs.

    Returns
    -------
    (n_vertices,) ndarray of float64
    """
    label = f"measure on shape {shape.name!r}" if shape.name else "measure"
    if isinstance(measure, str):
        if measure == "area":
            mu = shape.voronoi_mass.copy()
        elif measure == "barycentric":
            mu = mass(shape.vertices, shape.faces, kind="barycentric")
        elif measure == "hks":
            if hks is None:
                raise ValueError(
                    "the 'hks' measure needs the shape's heat kernel signature: "
                    "use mapwidget.vertex_measure(shape, 'hks'), which computes it"
                )
            mu = shape.voronoi_mass * np.asarray(hks, dtype=np.float64)
        else:
            raise ValueError(
                f"unknown measure {measure!r}; use one of {', '.join(map(repr, MEASURES))} or an "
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
                f"{label} has shape {mu.shape} but the shape has {shape.n_vertices} vertices; give one value per vertex"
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
