"""Functional maps: the pull-back of functions by a point-to-point map.

Convention (used everywhere in mapwidget)
-----------------------------------------
A map ``T: M → N`` is an integer array ``t`` with one entry per vertex of the
source M, holding a vertex index of the target N. It pulls functions back
from N to M: ``(w ∘ T)(x) = w(t[x])``. Its functional map is

    C = Φ_Mᵀ F_M Φ_N[t, :]            shape (k_source, k)

which sends the coefficients of a function on N (in the k-function basis Φ_N)
to the coefficients of ``w ∘ T`` on M (in the k_source-function basis Φ_M).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .nearest import nearest_neighbors
from .shape import check_map
from .spectrum import LaplaceBasis

__all__ = ["functional_map", "pullback", "spectral_to_pointwise"]


def pullback(w: ArrayLike, t: ArrayLike) -> np.ndarray:
    """``w ∘ T``: values of target functions at the images of source vertices.

    Parameters
    ----------
    w : (n_target,) or (n_target, m) ndarray
    t : (n_source,) int ndarray

    Returns
    -------
    (n_source,) or (n_source, m) ndarray
    """
    return np.asarray(w)[np.asarray(t)]


def functional_map(source_basis: LaplaceBasis, target_basis: LaplaceBasis, t: ArrayLike) -> np.ndarray:
    """The functional map ``C = Φ_Mᵀ F_M Φ_N[t, :]`` of a point-to-point map.

    Parameters
    ----------
    source_basis : LaplaceBasis
        Basis on M, ``k_source`` functions (the side that receives pulled-back
        functions: take it large so that the projection loses little).
    target_basis : LaplaceBasis
        Basis on N, ``k`` functions (the scale).
    t : (n_source,) array_like of int
        The map M → N.

    Returns
    -------
    C : (k_source, k) ndarray
    """
    # validated, but the coverage warning belongs to the analysis entry points
    t = check_map(t, source_basis.n_vertices, target_basis.n_vertices, warn_coverage=False)
    return source_basis.project(target_basis.eigenvectors[t])


def spectral_to_pointwise(source_embedding: ArrayLike, target_embedding: ArrayLike) -> np.ndarray:
    """Nearest-neighbour map from two spectral embeddings.

    Parameters
    ----------
    source_embedding : (n_source, r) ndarray
    target_embedding : (n_target, r) ndarray

    Returns
    -------
    t : (n_source,) int ndarray
        For each source vertex, the target vertex whose embedding is nearest;
        of several equally near ones (within round-off), the lowest index (see
        :func:`mapwidget.nearest.nearest_neighbors`).
    """
    return nearest_neighbors(target_embedding, source_embedding)
