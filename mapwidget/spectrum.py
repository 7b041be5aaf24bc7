"""Laplace–Beltrami eigenbases: ``W φ = λ F φ`` for the k smallest pairs.

``W`` is the cotangent stiffness and ``F = diag(μ)`` the measure (paper §4.4).
The eigenvectors are F-orthonormal (``Φᵀ F Φ = I``) and their signs are fixed
(largest-magnitude entry positive), so two runs give identical bases.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from . import cache as _cache
from .measures import vertex_measure
from .progress import progress_bar
from .shape import Shape, as_shape

__all__ = ["LaplaceBasis", "laplace_basis", "solve_eigenproblem", "SOLVERS", "fix_signs", "sign_flips"]

SOLVERS = ("auto", "dense", "eigsh")
#: Bumped whenever a change to the solvers changes cached results.
CACHE_VERSION = 1
#: Mass given to vertices that no face uses, relative to the mean vertex mass.
#: Positive so that F stays invertible; tiny so that they carry no weight.
UNREFERENCED_MASS = 1e-10
_DENSE_MAX = 2500


@dataclass
class LaplaceBasis:
    """The first k eigenpairs of ``W φ = λ F φ`` on one shape.

    Attributes
    ----------
    eigenvalues : (k,) ndarray
        Ascending, non-negative (up to round-off).
    eigenvectors : (n_vertices, k) ndarray
        F-orthonormal: ``eigenvectors.T @ (mass[:, None] * eigenvectors) = I``.
    mass : (n_vertices,) ndarray
        The measure dμ, the diagonal of F.
    solver : str
        Which solver produced the pairs.
    """

    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    mass: np.ndarray
    solver: str = "unknown"
    info: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def k(self) -> int:
        return self.eigenvalues.shape[0]

    @property
    def n_vertices(self) -> int:
        return self.eigenvectors.shape[0]

    def truncate(self, k) -> "LaplaceBasis":
        """The first ``k`` pairs (a view, nothing is re-solved)."""
        if not 1 <= k <= self.k:
            raise ValueError(f"cannot truncate a basis of {self.k} functions to {k}")
        return LaplaceBasis(self.eigenvalues[:k], self.eigenvectors[:, :k], self.mass, self.solver)

    def project(self, f):
        """Coefficients ``Φᵀ F f`` of a function ``(n,)`` or functions ``(n, m)``."""
        f = np.asarray(f, dtype=np.float64)
        weighted = f * self.mass if f.ndim == 1 else f * self.mass[:, None]
        return self.eigenvectors.T @ weighted

    def orthonormality_error(self) -> float:
        """``max |Φᵀ F Φ − I|``."""
        g = self.eigenvectors.T @ (self.mass[:, None] * self.eigenvectors)
        return float(np.abs(g - np.eye(self.k)).max())

    def residuals(self, stiffness):
        """``‖Wφ − λFφ‖ / (‖Fφ‖ max(1, λ))`` for each pair, ``(k,)`` ndarray."""
        phi = self.eigenvectors
        fphi = self.mass[:, None] * phi
        r = stiffness @ phi - fphi * self.eigenvalues
        return np.linalg.norm(r, axis=0) / (np.linalg.norm(fphi, axis=0) * np.maximum(1.0, np.abs(self.eigenvalues)))


def sign_flips(vectors):
    """(m,) array of ±1 that makes each column's largest-magnitude entry positive.

    Ties are broken towards the lowest row index, so the result is
    deterministic for a given input.
    """
    idx = np.argmax(np.abs(vectors), axis=0)
    signs = np.sign(vectors[idx, np.arange(vectors.shape[1])])
    signs[signs == 0] = 1.0
    return signs


def fix_signs(vectors):
    """``vectors`` with each column's largest-magnitude entry made positive."""
    return vectors * sign_flips(vectors)


def _max_k(n, solver):
    return n if solver == "dense" else n - 1


def solve_eigenproblem(W, mass, k, solver="auto", sigma=None):
    """The k smallest pairs of ``W φ = λ diag(mass) φ``.

    Parameters
    ----------
    W : (n, n) sparse matrix
        Symmetric positive semi-definite.
    mass : (n,) ndarray
        Positive.
    k : int
    solver : {"auto", "dense", "eigsh"}
        ``"dense"``: LAPACK on the full matrix (small meshes). ``"eigsh"``: ARPACK
        shift-invert about ``sigma`` (the field's usual choice). ``"auto"`` takes
        dense for small problems.
    sigma : float, optional
        Shift for eigsh; default ``-0.01 / sum(mass)`` (so it scales with the
        eigenvalues, which scale as 1 / area).

    Returns
    -------
    eigenvalues : (k,) ndarray
    eigenvectors : (n, k) ndarray, F-orthonormal, signs fixed
    solver : str, the solver actually used
    """
    n = W.shape[0]
    if solver not in SOLVERS:
        raise ValueError(f"unknown solver {solver!r}; use one of {', '.join(SOLVERS)}")
    if solver == "auto":
        solver = "dense" if n <= _DENSE_MAX or k >= n - 1 else "eigsh"
    if k > _max_k(n, solver):
        raise ValueError(
            f"k={k} eigenpairs were asked for, but a mesh with {n} vertices has at most "
            f"{_max_k(n, solver)} with solver {solver!r}; use k <= {_max_k(n, solver)}"
        )
    if solver == "dense":
        if n > 20000:
            raise ValueError(f"solver 'dense' needs an n x n matrix; n={n} is too large, use 'eigsh'")
        d = 1.0 / np.sqrt(mass)
        A = W.toarray() * d[:, None] * d[None, :]
        A = 0.5 * (A + A.T)
        vals, vecs = la.eigh(A, subset_by_index=[0, k - 1], driver="evr")
        vecs = vecs * d[:, None]
    else:
        if sigma is None:
            sigma = -0.01 / float(mass.sum())
        F = sp.diags(mass).tocsc()
        # A fixed start vector makes ARPACK deterministic.
        v0 = np.ones(n) + 1e-3 * np.cos(np.arange(n))
        try:
            vals, vecs = sla.eigsh(W.tocsc(), k=k, M=F, sigma=sigma, which="LM", v0=v0)
        except sla.ArpackNoConvergence as exc:
            raise RuntimeError(
                f"ARPACK did not converge for k={k} on a mesh with {n} vertices; try "
                "solver='dense' for small meshes or a smaller k"
            ) from exc
        order = np.argsort(vals)
        vals, vecs = vals[order], vecs[:, order]
        # Re-impose F-orthonormality exactly (ARPACK's is good to ~1e-12; clusters less).
        G = vecs.T @ (mass[:, None] * vecs)
        L = np.linalg.cholesky(0.5 * (G + G.T))
        vecs = la.solve_triangular(L, vecs.T, lower=True).T
    return vals, fix_signs(vecs), solver


def laplace_basis(shape, k, measure="area", normalize=True, solver="auto", cache=True, progress=None, hks_time=None):
    """Laplace–Beltrami eigenbasis of a shape under a measure.

    Parameters
    ----------
    shape : Shape, trimesh.Trimesh or (vertices, faces)
    k : int
        Number of eigenpairs (the smallest).
    measure : {"area", "barycentric", "hks"} or (n_vertices,) array_like
        See :func:`mapwidget.measures.vertex_measure`.
    normalize : bool
        Scale the measure to total mass 1 (default).
    solver : {"auto", "dense", "eigsh"}
    cache : bool
        Read and write the on-disk cache (see :mod:`mapwidget.cache`).
    progress : bool, optional
        Show a ``tqdm`` bar; default from ``MAPWIDGET_PROGRESS``.

    Returns
    -------
    LaplaceBasis
        ``eigenvalues (k,)``, ``eigenvectors (n, k)``, ``mass (n,)``.

    Notes
    -----
    A mesh with c connected components has eigenvalue 0 with multiplicity c.
    Vertices that no face uses are left out of the solve; they get the values
    of their nearest used vertex and a negligible mass (``UNREFERENCED_MASS``
    times the mean), so indices stay valid and ``Φᵀ F Φ = I`` still holds to
    round-off.
    """
    shape = as_shape(shape)
    k = int(k)
    if k < 1:
        raise ValueError(f"k must be a positive number of eigenpairs, got {k}")
    extra = {} if hks_time is None else {"hks_time": hks_time}
    mu = vertex_measure(shape, measure, normalize=normalize, solver=solver, cache=cache, **extra)
    active = shape.referenced
    n_active = int(active.sum())
    limit = n_active if solver in ("dense", "auto") else n_active - 1
    if k > limit:
        raise ValueError(
            f"k={k} eigenpairs were asked for, but {shape!r} has only {n_active} "
            f"vertices in faces, so at most k={limit} (solver {solver!r})"
        )

    key = _cache.make_key("basis", CACHE_VERSION, shape.fingerprint, mu, k, solver)
    if cache:
        hit = _cache.load(key)
        if hit is not None:
            return LaplaceBasis(hit["eigenvalues"], hit["eigenvectors"], hit["mass"], str(hit["solver"]), {"cached": True})

    label = shape.name or "shape"
    with progress_bar(3, f"eigenbasis {label} (k={k})", progress) as bar:
        W = shape.stiffness
        bar.update(1)
        if n_active < shape.n_vertices:
            idx = np.flatnonzero(active)
            W_active = W[idx][:, idx]
            mu_active = mu[idx]
        else:
            W_active, mu_active = W, mu
        bar.update(1)
        vals, vecs_active, used = solve_eigenproblem(W_active, mu_active, k, solver=solver)
        bar.update(1)

    if n_active < shape.n_vertices:
        vecs, mu = _extend_to_unreferenced(shape, vecs_active, mu, idx)
    else:
        vecs = vecs_active
    basis = LaplaceBasis(vals, np.ascontiguousarray(vecs), mu, used, {"cached": False})
    if cache:
        _cache.store(key, {"eigenvalues": vals, "eigenvectors": basis.eigenvectors, "mass": mu, "solver": np.array(used)})
    return basis


def _extend_to_unreferenced(shape, vecs_active, mu, idx):
    from scipy.spatial import cKDTree

    n = shape.n_vertices
    missing = np.setdiff1d(np.arange(n), idx)
    nearest = idx[cKDTree(shape.vertices[idx]).query(shape.vertices[missing])[1]]
    vecs = np.empty((n, vecs_active.shape[1]))
    vecs[idx] = vecs_active
    vecs[missing] = vecs[nearest]
    mu = mu.copy()
    mu[missing] = UNREFERENCED_MASS * mu[idx].mean()
    warnings.warn(
        f"{missing.size} vertices of {shape!r} belong to no face; they were kept with "
        "the values of their nearest vertex and a negligible mass",
        UserWarning,
        stacklevel=3,
    )
    return vecs, mu
