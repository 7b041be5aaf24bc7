"""Generalized symmetric eigensolvers for ``W φ = λ F φ`` with diagonal F.

Every solver returns the k smallest pairs, F-orthonormal, with fixed signs.
This is the one table of the values that every ``solver=`` option accepts
(:data:`SOLVERS` holds the same in code):

=============  ===============================================================
``solver``     what it does
=============  ===============================================================
``"auto"``     ``"dense"`` for meshes of at most ``DENSE_MAX`` (1000) vertices or
               when nearly all pairs are asked for; ``"slicing"`` for more than
               ``BAND_SIZE`` (25) pairs where vertices x pairs² reach
               ``SLICING_MIN_WORK`` (250 million); ``"eigsh"`` otherwise
``"dense"``    LAPACK on the full matrix; small meshes only (up to 20,000); no
               factorisation
``"eigsh"``    ARPACK in shift-invert mode about one shift near 0, as in pyFM,
               geomfum and most research code; ``W − σF`` factored once by
               :mod:`mapwidget.factorization` (qdldl's LDLᵀ, SuperLU where
               qdldl is missing)
``"slicing"``  spectrum slicing: the spectrum is cut into bands, each solved by
               ARPACK about its own shift, in parallel, with Sylvester inertia
               counts proving that no pair at a band edge is lost or repeated;
               one factorisation object per mesh: qdldl orders and analyses
               the pattern once per worker, and every band's shift and every
               inertia count is a numeric refactor
=============  ===============================================================

Why slicing pays for large k: ARPACK's cost is dominated by
re-orthogonalising every new Lanczos vector against its whole basis
(memory-bound, quadratic in the basis size), so many small bands are much
cheaper than one large one; the sparse factorisations are cheap by
comparison. See :func:`slicing_eigenpairs`.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from .factorization import ShiftedFactorization
from .parallel import default_jobs, parallel_calls

__all__ = [
    "solve_eigenproblem",
    "slicing_eigenpairs",
    "resolve_solver",
    "SOLVERS",
    "sign_flips",
    "fix_signs",
    "mass_orthonormalize",
]

#: Allowed values of ``solver=`` and what each does (the module docstring has the full table).
SOLVERS = {
    "auto": "dense for small meshes, slicing for many pairs on large meshes, eigsh otherwise",
    "dense": "LAPACK on the full matrix (small meshes)",
    "eigsh": "ARPACK shift-invert about one shift near 0",
    "slicing": "spectrum slicing: bands in parallel, checked by inertia counts",
}
#: ``"auto"`` solves densely up to this many vertices: above, eigsh is faster at
#: every k it is chosen for (``benchmarks/solver_choice.py``).
DENSE_MAX = 1000
#: ``"dense"`` refuses meshes larger than this (an n x n matrix).
DENSE_LIMIT = 20000
#: Pairs asked of ARPACK per band in the slicing solver: with qdldl's cheap
#: refactors, 25 was faster at k = 100 and 300 than 15, 20 or 50 (a band's
#: re-orthogonalisation grows with its size squared; smaller bands pay in
#: overlaps and gaps between them; ``benchmarks/solver_choice.py``).
BAND_SIZE = 25
#: Share of a planned band that overlaps its neighbours: room for the density of
#: the spectrum to differ from the band it was planned from (at 0.15, bands of 25
#: left gaps on three of four meshes; ``benchmarks/solver_choice.py``).
BAND_OVERLAP = 0.2
#: With two workers or more, k <= 2 * BAND_SIZE pairs are solved in one round of
#: two bands of ``k / FIRST_ROUND`` pairs each.
FIRST_ROUND = 1.65
#: ``"auto"`` slices (beyond BAND_SIZE pairs) from this many vertices x pairs² on: one
#: ARPACK run's re-orthogonalisation grows with n k², and below this the bands save less
#: than starting the two workers costs (about 0.9 s). Counted as vertices x pairs (3 M
#: before 0.2.0), 1,000 pairs of a 2,562-vertex mesh went to eigsh: 21 s against slicing's
#: 1.1 s (benchmarks/solver_choice.py, part 2).
SLICING_MIN_WORK = 250_000_000


#: Entries within this relative distance of a column's largest magnitude tie
#: for deciding its sign (a symmetric mesh gives ±v pairs equal up to round-off).
SIGN_TIE_RTOL = 1e-6


def sign_flips(vectors):
    """(m,) array of ±1 that makes each column's largest-magnitude entry positive.

    Entries within ``SIGN_TIE_RTOL`` of the largest magnitude tie, and the one
    with the lowest row index decides, so round-off (which changes with BLAS
    thread counts) cannot flip a sign.
    """
    vectors = np.asarray(vectors)
    mag = np.abs(vectors)
    top = mag.max(axis=0)
    idx = np.argmax(mag >= top * (1 - SIGN_TIE_RTOL), axis=0)
    signs = np.sign(vectors[idx, np.arange(vectors.shape[1])])
    signs[signs == 0] = 1.0
    return signs


def fix_signs(vectors):
    """``vectors`` with each column's largest-magnitude entry made positive."""
    return vectors * sign_flips(vectors)


def mass_orthonormalize(vecs, mass):
    """Cholesky-QR in the ``diag(mass)`` inner product (one pass; vecs nearly orthonormal)."""
    G = vecs.T @ (mass[:, None] * vecs)
    L = np.linalg.cholesky(0.5 * (G + G.T))
    return la.solve_triangular(L, vecs.T, lower=True).T


def resolve_solver(n, k, solver="auto"):
    """The concrete solver that ``solver`` names for k pairs of an n x n problem."""
    if solver not in SOLVERS:
        raise ValueError(f"unknown solver {solver!r}; use one of {', '.join(map(repr, SOLVERS))}")
    if solver == "auto":
        if n <= DENSE_MAX or k >= n - 1:
            return "dense"
        # slicing runs two bands at once where there are two bands' worth of pairs and
        # enough work to pay for starting the workers (benchmarks/solver_choice.py)
        return "slicing" if k > BAND_SIZE and n * k * k >= SLICING_MIN_WORK else "eigsh"
    return solver


def max_k(n, solver):
    """The most eigenpairs a solver can return for an n x n problem."""
    return n if solver == "dense" else n - 1


def _start_vector(n):
    # a fixed start vector makes ARPACK deterministic
    return np.ones(n) + 1e-3 * np.cos(np.arange(n))


def residuals(W, mass, vals, vecs):
    """``‖Wφ − λFφ‖ / (‖Fφ‖ max(1, |λ|))`` for each pair, ``(k,)`` ndarray."""
    fphi = mass[:, None] * vecs
    r = W @ vecs - fphi * vals
    return np.linalg.norm(r, axis=0) / (np.linalg.norm(fphi, axis=0) * np.maximum(1.0, np.abs(vals)))


#: Largest residual accepted from one ARPACK band before its shift is moved.
BAND_RESIDUAL = 1e-9
#: How each slicing band asks ARPACK: ``"standard"`` solves ``A y = λ y`` with
#: ``A = F^-½ W F^-½`` (F is diagonal, so ``(A − σI)⁻¹ = F^½ (W − σF)⁻¹ F^½``
#: reuses the same LU, and ARPACK does plain inner products instead of
#: F-weighted ones); ``"generalized"`` is ``eigsh(W, M=F)``, the field's call.
BAND_FORM = "standard"
#: ARPACK's tolerance in a slicing band. ARPACK stops when each Ritz value of the
#: shift-inverted operator is within ``tol`` (relative) of converged; the band's
#: pairs must still pass :data:`BAND_RESIDUAL`, checked here on ``W φ = λ F φ``
#: itself, and a band that does not is solved again at ``tol = 0`` (machine
#: precision) before its shift is moved. 1e-8 passes that check on every mesh of
#: the test data, with eigenvalues within 1e-12 of ``tol = 0``'s
#: (``benchmarks/eigensolver.py``).
BAND_TOL = 1e-8


def _band_operators(W, mass, lu, form, deflate, refine=False):
    """ARPACK's ``A``, ``OPinv`` and the map from its vectors to φ, for ``form``.

    ``deflate`` (F-orthonormal φ's) are projected out of the operator's range;
    ``refine`` refines every solve once (:meth:`mapwidget.factorization.Factored.solve`).
    """
    n = W.shape[0]
    if form == "generalized":

        def to_phi(y):
            return np.asarray(y)

        def solve(y):
            return lu.solve(y, refine=refine)

        A, M = W, sp.diags(mass)
        X = None if deflate is None or not deflate.shape[1] else deflate
        FX = None if X is None else mass[:, None] * X
    else:
        root = np.sqrt(mass)

        def to_phi(y):
            return y / (root[:, None] if y.ndim == 2 else root)

        def solve(y):
            r = root[:, None] if y.ndim == 2 else root
            return r * lu.solve(r * y, refine=refine)

        def standard(y, root=root):
            r = root[:, None] if y.ndim == 2 else root
            return (W @ (y / r)) / r

        A = sla.LinearOperator((n, n), matvec=standard, matmat=standard, dtype=np.float64)
        M = None
        # in this form φ's F-orthonormality is plain orthonormality of F^½ φ
        X = None if deflate is None or not deflate.shape[1] else root[:, None] * deflate
        FX = X
    if X is None:
        opinv = sla.LinearOperator((n, n), matvec=solve, matmat=solve, dtype=np.float64)
    else:

        def project(y, X=X, FX=FX, solve=solve):
            z = solve(y)
            return z - X @ (FX.T @ z)

        opinv = sla.LinearOperator((n, n), matvec=project, dtype=np.float64)
    return A, M, opinv, to_phi, X, FX


#: A slicing band whose inaccurate pairs are all at its far edge keeps the pairs
#: nearer σ than the nearest inaccurate one, if that leaves at least this share.
BAND_KEEP = 0.8


def _eigsh_band(problem, k, sigma, tol=None, deflate=None, form=None, trim=False):
    """The k eigenpairs nearest σ, optionally in the F-complement of ``deflate``.

    ``form`` and ``tol`` default to :data:`BAND_FORM` and :data:`BAND_TOL`.
    A shift that falls on an eigenvalue makes the factorisation nearly
    singular and ARPACK's answers unreliable, so the residuals are checked; a
    band that fails is solved again at ``tol = 0`` with refined solves, and
    then with the shift moved off by a fraction of the spacing. With ``trim`` (the slicing bands),
    a band whose only inaccurate pairs are the farthest from σ returns the
    pairs nearer than those instead, at least :data:`BAND_KEEP` of k: ARPACK
    found every eigenvalue within the farthest, so the nearer ones are still
    all the eigenvalues of their interval, and a repeat costs a whole band.
    """
    n = problem.n
    form = BAND_FORM if form is None else form
    tol = BAND_TOL if tol is None else tol
    # first as asked; then at machine precision with refined solves: without
    # pivoting, the factor's round-off can hold a pair's residual above the
    # check however long ARPACK runs (two solves each, so only when needed)
    tries = [(tol, False), (0.0, True)]
    sigma_asked = sigma
    W, mass = problem.stiffness, problem.mass
    for attempt in range(4):
        lu = problem.at(sigma)
        sigma, below = lu.sigma, lu.below
        for this_tol, refine in tries:
            A, M, opinv, to_phi, X, FX = _band_operators(W, mass, lu, form, deflate, refine)
            v0 = _start_vector(n) * (1.0 if form == "generalized" else np.sqrt(mass))
            if X is not None:
                v0 = v0 - X @ (FX.T @ v0)
            try:
                vals, ritz = sla.eigsh(A, k=k, M=M, sigma=sigma, which="LM", OPinv=opinv, v0=v0, tol=this_tol)
            except sla.ArpackNoConvergence as exc:
                raise RuntimeError(
                    f"ARPACK did not converge for {k} pairs near {sigma:.4g} on a problem of size {n}; "
                    "try solver='dense' for small meshes or a smaller k"
                ) from exc
            order = np.argsort(vals)
            vals, vecs = vals[order], to_phi(ritz[:, order])
            bad = residuals(W, mass, vals, vecs) > BAND_RESIDUAL
            if not bad.any():
                return vals, vecs, sigma, below
            if trim:
                distance = np.abs(vals - sigma)
                near = distance < distance[bad].min()
                if near.sum() >= BAND_KEEP * k:
                    return vals[near], vecs[:, near], sigma, below
        tries = [(0.0, True)]  # neither did: the shift may sit on an eigenvalue, so it moves
        spacing = np.ptp(vals) / max(k - 1, 1) or 1e-3 * (abs(sigma_asked) + 1.0)
        sigma = sigma + (0.31 + 0.17 * attempt) * spacing
    raise RuntimeError(f"ARPACK gave inaccurate pairs near {sigma:.4g} even after moving the shift; use solver='eigsh'")


def _cut_in_gap(vals, lower, upper, rel=1e-7):
    """The highest point of (lower, upper) that lies in a gap of ``vals``.

    ``vals`` must hold every eigenvalue in (lower, upper). Gaps are taken
    between consecutive eigenvalues and the two ends; only gaps wider than
    ``rel`` times the scale count, so no eigenvalue lies within solver accuracy
    of the cut. Returns None if there is no such gap.
    """
    inside = vals[(vals > lower) & (vals < upper)]
    points = np.concatenate([[lower], inside, [upper]])
    gaps = np.diff(points)
    ok = np.flatnonzero(gaps > rel * max(abs(upper), abs(lower), 1e-300))
    if ok.size == 0:
        return None
    j = ok[-1]
    return 0.5 * (points[j] + points[j + 1])


class _Band:
    """One ARPACK solve about a shift; ``(lo, hi)`` is the interval it has completely."""

    def __init__(self, vals, vecs, sigma, below, scale):
        self.vals, self.vecs, self.sigma, self.below = vals, vecs, sigma, below
        self.radius = np.abs(vals - sigma).max()
        # the farthest value (and anything within round-off of it) may miss a
        # degenerate partner, so the complete interval stops just short of it
        tol = 1e-9 * max(abs(sigma) + self.radius, scale)
        self.lo, self.hi = sigma - self.radius + tol, sigma + self.radius - tol

    @property
    def density(self):
        return (self.vals.size - 1) / max(self.vals[-1] - self.vals[0], 1e-300)


def _solve_bands(problem, band, sigmas, n_jobs, scale, tol=None):
    # each worker analyses the pattern once (ShiftedFactorization keeps it per process)
    calls = [(problem, band, s, tol, None, None, True) for s in sigmas]
    out = parallel_calls(_eigsh_band, calls, 1 if len(sigmas) == 1 else n_jobs)
    return [_Band(v, x, s, b, scale) for v, x, s, b in out]


class _Imprecise(Exception):
    """A band solved to a tolerance left a cluster unresolved: the solve is redone at machine precision."""


def slicing_eigenpairs(W, mass, k, band=BAND_SIZE, n_jobs=None, progress=None):
    """The k smallest pairs of ``W φ = λ diag(mass) φ``, band by band.

    Each band asks ARPACK for the ``band`` eigenvalues nearest a shift σ. Those
    returned are exactly the eigenvalues within distance r of σ (r = the
    farthest one returned), so the open interval ``(σ − r, σ + r)`` is complete;
    the farthest value and anything within round-off of it are left out,
    since a degenerate partner may be missing. Consecutive bands overlap; the
    boundary between two bands is placed in a gap of the spectrum wider than
    the solver's accuracy, inside both bands' complete intervals, and each band
    contributes only the eigenvalues on its side of the boundary, so no pair
    is lost or counted twice. Where two planned bands fail to overlap (the
    density of the spectrum was misjudged), a band is inserted between them.

    The first band sits at the bottom of the spectrum; its density (Weyl's law
    makes it nearly constant) places the others, which are solved in parallel
    with joblib.

    Parameters
    ----------
    W : (n, n) sparse matrix, symmetric positive semi-definite
    mass : (n,) ndarray, positive
    k : int
    band : int
        Pairs per ARPACK call.
    n_jobs : int, optional
        Bands solved at once; default ``min(2, cpu_count)``.
    progress : tqdm-like, optional
        Its total is raised by k and updated as pairs are accepted.

    Returns
    -------
    eigenvalues : (k,) ndarray
    eigenvectors : (n, k) ndarray

    Notes
    -----
    Bands are solved to :data:`BAND_TOL`. A band's guarantee (every eigenvalue
    within its radius) needs ARPACK to have found every copy of a repeated
    eigenvalue, which it does only at machine precision, from round-off; when
    a cluster fills the overlap of two bands, or the inertia counts find a pair
    missing, the whole solve is redone with ``tol = 0`` (exactly symmetric
    meshes such as a sphere; the real meshes of the test data never need it).
    """
    n_jobs = default_jobs() if n_jobs is None else int(n_jobs)
    counted_before = 0
    if progress is not None:
        # the caller's bar may have counted steps of its own already
        counted_before = progress.n
        progress.total = (progress.total or 0) + k
        progress.refresh()
    try:
        vals, vecs = _slicing(ShiftedFactorization(W, mass), k, band, n_jobs, progress, BAND_TOL)
    except _Imprecise:
        if progress is not None:
            progress.n = counted_before
            progress.refresh()
        vals, vecs = _slicing(ShiftedFactorization(W, mass), k, band, n_jobs, progress, 0.0)
    if progress is not None:
        progress.update(counted_before + k - progress.n)
    return vals, vecs


def _slicing(problem, k, band, n_jobs, progress, tol):
    W, mass = problem.stiffness, problem.mass
    n = W.shape[0]
    scale = 1.0 / float(mass.sum())  # eigenvalues scale as 1 / area
    band = int(min(max(band, 10), n - 1))
    if k <= band:
        vals, vecs, _, _ = _eigsh_band(problem, k, -0.01 * scale, tol=tol)
        if progress is not None:
            progress.update(k)
        return vals, vecs

    # The bottom band, and beside it (for the second worker) a band placed by
    # Weyl's law, λ_i ≈ 4π i / area; a misplaced guess is repaired below.
    # The bottom band's shift sits inside it rather than below 0: a shift next
    # to the eigenvalue 0 slows ARPACK down, and the band still reaches below 0.
    # Up to two bands' worth of pairs, the two of the first round are sized to
    # hold all k (a third band would leave one worker idle): the second,
    # centred at 1.3 sizes, reaches 1.8 sizes, 9 % beyond k.
    first_size = band
    if n_jobs > 1 and k <= 2 * band:
        first_size = min(max(10, int(np.ceil(k / FIRST_ROUND))), n - 1)
    first = [4.0 * np.pi * 0.25 * first_size * scale]
    if n_jobs > 1:
        first.append(4.0 * np.pi * 1.3 * first_size * scale)
    bands = _solve_bands(problem, first_size, first, n_jobs, scale, tol)
    found = _Accepted()
    boundary = -np.inf  # every eigenvalue below it has been accepted
    checkpoints = []  # (σ, number of eigenvalues below σ, band) from each factorisation
    i = 0
    final = None
    for _ in range(4 * (k // band) + 40):  # bounded: each pass accepts pairs or adds a band
        cur = bands[i]
        if cur.below is not None and np.abs(cur.vals - cur.sigma).min() > 1e-6 * max(abs(cur.sigma), scale):
            # a count taken right at an eigenvalue is ambiguous; only clear ones are checks
            checkpoints.append((cur.sigma, cur.below, cur))
        inside = (cur.vals > boundary) & (cur.vals < cur.hi)
        if found.count + inside.sum() >= k:
            take = np.flatnonzero(inside)[: k - found.count]
            found.add(cur.vals[take], cur.vecs[:, take])
            final = cur
            break
        if i + 1 == len(bands):
            # plan the remaining bands from this one's density, overlapping by BAND_OVERLAP
            remaining = k - found.count - int(inside.sum())
            step = 1.0 - BAND_OVERLAP
            n_new = max(1, int(np.ceil(remaining / (step * band))))
            if n_new > n_jobs:
                # whole rounds of n_jobs bands, each band a little larger
                n_new = n_jobs * (n_new // n_jobs)
            size = min(max(band, int(np.ceil(remaining / (step * n_new)))), n - 1)
            radius = 0.5 * size / cur.density
            start = cur.hi + step * radius
            sigmas = [start + 2 * step * radius * j for j in range(n_new)]
            planned = _solve_bands(problem, size, sigmas, n_jobs, scale, tol)
            # where the density drifted and two neighbours do not meet, one band
            # between each such pair, all at once (one at a time leaves a worker idle)
            edges = [cur, *planned]
            gaps = [0.5 * (a.hi + b.lo) for a, b in zip(edges, edges[1:]) if b.lo >= a.hi]
            if gaps:
                planned = sorted(planned + _solve_bands(problem, size, gaps, n_jobs, scale, tol), key=lambda b: b.sigma)
            bands += planned
        nxt = bands[i + 1]
        cut = _cut_in_gap(cur.vals, max(boundary, nxt.lo), cur.hi) if nxt.lo < cur.hi else None
        if cut is None:
            if nxt.lo < cur.hi:
                if tol != 0:
                    raise _Imprecise  # a cluster: its copies may be missing, so its radius is not to be trusted
                # they overlap but a cluster fills the overlap: a wider band across it
                wide = min(2 * max(cur.vals.size, nxt.vals.size), n - 1)
                bands.insert(i + 1, _solve_bands(problem, wide, [cur.hi + 0.13 * cur.radius], 1, scale, tol)[0])
            else:
                # a gap between the bands: one more band where they should meet
                bands.insert(i + 1, _solve_bands(problem, band, [0.5 * (cur.hi + nxt.lo)], 1, scale, tol)[0])
            continue
        take = np.flatnonzero((cur.vals > boundary) & (cur.vals < cut))
        found.add(cur.vals[take], cur.vecs[:, take])
        if progress is not None:
            progress.update(take.size)
        boundary = cut
        _verify(problem, found, [c for c in checkpoints if c[0] < boundary], band, strict=tol == 0)
        checkpoints = [c for c in checkpoints if c[0] >= boundary]
        bands[i] = None  # free the band's vectors
        i += 1
    else:
        raise RuntimeError("spectrum slicing did not cover the requested eigenpairs; use solver='eigsh'")
    # the last eigenvalues: count below a point just above λ_k
    last = found.vals().max()
    above = final.vals[final.vals > last]
    stop = 0.5 * (last + above[0]) if above.size and above[0] < final.hi else None
    if stop is not None and above[0] - last > 1e-7 * abs(last):
        below = problem.at(stop).below
        if below is not None:
            _verify(problem, found, [(stop, below, final)], band, extra=above[above < stop], strict=tol == 0)
    checkpoints = [c for c in checkpoints if c[0] < last]
    _verify(problem, found, checkpoints, band, strict=tol == 0)
    vals, vecs = found.sorted()
    return vals[:k], vecs[:, :k]


class _Accepted:
    """Eigenpairs accepted so far, in the order found."""

    def __init__(self):
        self._vals, self._vecs = [], []

    def add(self, vals, vecs):
        self._vals.append(vals)
        self._vecs.append(vecs)

    @property
    def count(self):
        return sum(v.size for v in self._vals)

    def vals(self):
        return np.concatenate(self._vals)

    def sorted(self):
        vals = np.concatenate(self._vals)
        vecs = np.concatenate(self._vecs, axis=1)
        order = np.argsort(vals, kind="stable")
        return vals[order], vecs[:, order]


def _verify(problem, found, checkpoints, band, extra=(), strict=True):
    """Check the inertia counts; recover pairs that ARPACK missed.

    A single-vector Krylov method can miss copies of an exactly repeated
    eigenvalue (a symmetric mesh). If fewer pairs than the count lie below a
    checkpoint σ, the band about σ is solved again in the F-complement of the
    pairs it already has, which brings the missing copies forward. Not
    ``strict`` (bands solved to a tolerance), a missing pair raises
    :class:`_Imprecise` instead: the solve is redone at machine precision.
    """
    extra = np.asarray(extra)

    def count_below(sigma):
        return int(np.count_nonzero(found.vals() < sigma)) + int(np.count_nonzero(extra < sigma))

    for sigma, below, bnd in checkpoints:
        for _ in range(4):
            have = count_below(sigma)
            if have == below:
                break
            if have > below:
                raise RuntimeError(
                    f"spectrum slicing found {have} eigenvalues below {sigma:.6g} but the inertia count is {below}"
                )
            if not strict:
                raise _Imprecise
            vals, vecs = found.sorted()
            near = (vals > bnd.lo) & (vals < bnd.hi)
            # missing copies of a repeated eigenvalue emerge from round-off only: machine precision here
            new_vals, new_vecs, _, _ = _eigsh_band(
                problem, min(band, problem.n - 1 - int(near.sum())), sigma, tol=0.0, deflate=vecs[:, near]
            )
            # up to the largest accepted value, copies of it included (a missing copy ties with it)
            top = vals.max() + 1e-9 * max(abs(vals.max()), 1e-300)
            keep = (new_vals > bnd.lo) & (new_vals < min(bnd.hi, top))
            if not keep.any():
                break
            found.add(new_vals[keep], new_vecs[:, keep])
        have = count_below(sigma)
        if have != below:
            raise RuntimeError(
                f"spectrum slicing could not account for all eigenvalues below {sigma:.6g} "
                f"({have} found, {below} by inertia); use solver='eigsh' or 'dense'"
            )


def solve_eigenproblem(W, mass, k, solver="auto", sigma=None, progress=None):
    """The k smallest pairs of ``W φ = λ diag(mass) φ``.

    Parameters
    ----------
    W : (n, n) sparse matrix
        Symmetric positive semi-definite.
    mass : (n,) ndarray
        Positive.
    k : int
    solver : {"auto", "dense", "eigsh", "slicing"}
        See the table in the module docstring.
    sigma : float, optional
        Shift for eigsh; default ``-0.01 / sum(mass)`` (it scales with the
        eigenvalues, which scale as 1 / area).
    progress : tqdm-like, optional

    Returns
    -------
    eigenvalues : (k,) ndarray
    eigenvectors : (n, k) ndarray, F-orthonormal, signs fixed
    solver : str, the solver actually used
    """
    n = W.shape[0]
    solver = resolve_solver(n, k, solver)
    if k > max_k(n, solver):
        raise ValueError(
            f"k={k} eigenpairs were asked for, but a mesh with {n} vertices has at most "
            f"{max_k(n, solver)} with solver {solver!r}; use k <= {max_k(n, solver)}"
        )
    if solver == "dense":
        if n > DENSE_LIMIT:
            raise ValueError(
                f"solver 'dense' needs an n x n matrix; n={n} is more than {DENSE_LIMIT}, use 'eigsh' or 'slicing'"
            )
        d = 1.0 / np.sqrt(mass)
        A = W.toarray() * d[:, None] * d[None, :]
        A = 0.5 * (A + A.T)
        vals, vecs = la.eigh(A, subset_by_index=[0, k - 1], driver="evr")
        vecs = vecs * d[:, None]
    elif solver == "eigsh":
        # ARPACK about one shift near 0 at machine precision, as pyFM and geomfum call it, in the
        # standard form (1.1-1.2x faster, eigenvalues within 1e-14). Not to a tolerance: without
        # an inertia check, only machine precision finds every copy of a repeated eigenvalue.
        shift = -0.01 / float(mass.sum()) if sigma is None else sigma
        vals, vecs, _, _ = _eigsh_band(ShiftedFactorization(W, mass), k, shift, tol=0.0, form="standard")
        vecs = mass_orthonormalize(vecs, mass)
    else:
        vals, vecs = slicing_eigenpairs(W, mass, k, progress=progress)
        vecs = mass_orthonormalize(vecs, mass)
    return vals, fix_signs(vecs), solver
