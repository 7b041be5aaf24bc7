"""The slicing eigensolver agrees with ARPACK and never loses or repeats a pair."""

import contextlib

import numpy as np
import pytest

import mapwidget as mw
from mapwidget import datasets, parallel, solvers
from mapwidget.factorization import ShiftedFactorization

from helpers import grid


def _problem(shape):
    return shape.stiffness, shape.voronoi_mass / shape.voronoi_mass.sum()


def _two_spheres():
    s = datasets.icosphere(3)
    v = np.concatenate([s.vertices, 0.7 * s.vertices + [3, 0, 0]])
    return mw.Shape(v, np.concatenate([s.faces, s.faces + s.n_vertices]))


def _reference(W, m, k):
    vals, vecs, _ = solvers.solve_eigenproblem(W, m, k, solver="dense")
    return vals, vecs


def _same_subspaces(vals, a, b, m, k_check):
    """Principal angles between span(a[:, :j]) and span(b[:, :j]) at a cut j in a gap."""
    gaps = np.diff(vals[: k_check + 1])
    j = int(np.flatnonzero(gaps > 1e-6 * vals[k_check])[-1]) + 1
    P = a[:, :j].T @ (m[:, None] * b[:, :j])
    return np.linalg.svd(P, compute_uv=False)


@pytest.mark.parametrize(
    "make",
    [
        lambda: datasets.icosphere(4),  # highly degenerate spectrum
        lambda: mw.Shape(*grid(40, 30, (1.0, 0.75))),  # boundary
        _two_spheres,  # two components: eigenvalue 0 twice
        lambda: datasets.creature(3)[0],
    ],
    ids=["sphere", "boundary", "two-components", "creature"],
)
def test_slicing_matches_dense(make):
    shape = make()
    W, m = _problem(shape)
    k = 90
    ref_vals, ref_vecs = _reference(W, m, k)
    vals, vecs = solvers.slicing_eigenpairs(W, m, k, band=12, n_jobs=1)
    np.testing.assert_allclose(vals, ref_vals, rtol=1e-8, atol=1e-8 * ref_vals[-1])
    vecs = solvers.mass_orthonormalize(vecs, m)
    sv = _same_subspaces(ref_vals, ref_vecs, vecs, m, k - 1)
    np.testing.assert_allclose(sv, 1.0, atol=1e-8)


def test_slicing_on_sphere_counts_each_shell_exactly():
    # l(l+1) shells of multiplicity 2l+1: a lost or repeated pair at a band edge
    # changes a shell's size
    shape = datasets.icosphere(4)
    W, m = _problem(shape)
    vals, _ = solvers.slicing_eigenpairs(W, m, 100, band=10, n_jobs=1)
    degree = np.rint(0.5 * (-1 + np.sqrt(1 + 4 * vals / (4 * np.pi)))).astype(int)
    counts = np.bincount(degree)
    np.testing.assert_array_equal(counts[:9], 2 * np.arange(9) + 1)  # shells 0..8 hold 81 pairs
    assert np.all(np.diff(vals) >= -1e-9)


def test_slicing_in_parallel_matches_sequential():
    shape = datasets.creature(3)[0]
    W, m = _problem(shape)
    a, _ = solvers.slicing_eigenpairs(W, m, 80, band=15, n_jobs=1)
    b, _ = solvers.slicing_eigenpairs(W, m, 80, band=15, n_jobs=2)
    # the null eigenvalue is ~1e-13 either way: compare it absolutely
    np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-9 * a.max())


def test_slicing_on_tiny_lion_matches_eigsh(tiny_lions):
    lion = tiny_lions[0]
    W, m = _problem(lion)
    e_vals, e_vecs, _, _ = solvers._eigsh_band(ShiftedFactorization(W, m), 120, -0.01)
    vals, vecs = solvers.slicing_eigenpairs(W, m, 120, band=30, n_jobs=1)
    np.testing.assert_allclose(vals, e_vals, rtol=1e-8, atol=1e-10)
    sv = _same_subspaces(e_vals, solvers.mass_orthonormalize(e_vecs, m), solvers.mass_orthonormalize(vecs, m), m, 119)
    np.testing.assert_allclose(sv, 1.0, atol=1e-8)


def test_residuals_are_small_and_reported():
    shape = datasets.creature(3)[0]
    b = mw.laplace_basis(shape, 60, solver="slicing", cache=False)
    assert b.solver == "slicing"
    assert b.residuals(shape.stiffness).max() < 1e-8
    assert b.orthonormality_error() < 1e-8


def test_parallel_bands_run_with_the_cores_shared_out(monkeypatch):
    # with a thread count in the environment each worker would inherit it; two
    # workers with two threads on 2 cores made slicing 2.4-4.7 times slower
    import joblib

    asked = []

    @contextlib.contextmanager
    def record(threads):
        asked.append(threads)
        yield

    monkeypatch.setattr(parallel, "limited_blas", record)
    monkeypatch.setattr(
        solvers,
        "_eigsh_band",
        lambda problem, k, sigma, *options: (np.arange(3.0) + sigma, np.eye(problem.n, 3), sigma, None),
    )
    monkeypatch.setattr(parallel.os, "cpu_count", lambda: 2)
    problem = ShiftedFactorization(*_problem(datasets.icosphere(2)))
    with joblib.parallel_config(backend="threading"):  # in-process, so the patches are seen
        solvers._solve_bands(problem, 3, [1.0, 2.0], 2, 1.0)
    assert asked == [1, 1]  # 2 cores shared by 2 jobs
    asked.clear()
    solvers._solve_bands(problem, 3, [1.0], 2, 1.0)  # one band, in this process: BLAS left as it is
    assert asked == []
    assert parallel.blas_threads_per_job(3) == 1 and parallel.blas_threads_per_job(1) == 2


def test_limited_blas_limits_and_restores():
    from threadpoolctl import threadpool_info, threadpool_limits

    def blas_threads():
        return {i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"}

    with threadpool_limits(2, user_api="blas"):
        assert blas_threads() == {2}
        with parallel.limited_blas(1):
            assert blas_threads() == {1}
        assert blas_threads() == {2}
        with parallel.limited_blas(None):
            assert blas_threads() == {2}


def _bars_on(_):
    from mapwidget.progress import progress_enabled

    return progress_enabled(True)


def test_parallel_workers_draw_no_progress_bars():
    # a worker's bar reaches a notebook as raw stderr text; the caller's bar counts instead
    assert parallel.parallel_calls(_bars_on, [(0,), (1,)], n_jobs=1) == [True, True]
    assert parallel.parallel_calls(_bars_on, [(0,), (1,)], n_jobs=2) == [False, False]
    counted = []
    parallel.parallel_calls(_bars_on, [(0,), (1,), (2,)], n_jobs=2, on_result=lambda: counted.append(1))
    assert len(counted) == 3
    assert _bars_on(0)  # the caller's own bars are untouched


def _cache_setting(_):
    from mapwidget.config import get_config

    return get_config().cache


def test_parallel_workers_run_under_the_callers_settings(tmp_path):
    # a worker process has a context of its own: the caller's settings travel with each call
    import mapwidget as mw

    with mw.config_context(cache=False):
        assert parallel.parallel_calls(_cache_setting, [(0,), (1,)], n_jobs=2) == [False, False]
    with mw.config_context(cache=str(tmp_path)):
        assert parallel.parallel_calls(_cache_setting, [(0,)], n_jobs=2) == [str(tmp_path)]
    assert parallel.parallel_calls(_cache_setting, [(0,)], n_jobs=2) == [True]


def _solved(shape, k, solver, threads):
    from threadpoolctl import threadpool_limits

    from mapwidget.spec import SpectralSpec
    from mapwidget.spectrum import solve_basis

    with threadpool_limits(threads, user_api="blas"), mw.config_context(cache=False, progress=False):
        return solve_basis(shape, k, SpectralSpec("area", solver=solver))


@pytest.mark.parametrize(
    "mesh,k,solver",
    [("demo", 60, "dense"), ("cat-00", 60, "eigsh"), ("cat-00", 200, "slicing"), ("lion-00", 300, "slicing")],
)
def test_bases_are_the_same_under_one_and_two_blas_threads(mesh, k, solver, request):
    # scripts/test.sh checks the notebooks under two threads with the bases the one-thread
    # run solved: this is what makes that enough. Eigenvalues agree to round-off, and so does
    # every eigenvector of a separated eigenvalue, sign included; a cluster spans one space.
    if mesh == "demo":
        shape = datasets.demo_pair(subdivisions=4).target
    else:
        shape = mw.load_shape(request.getfixturevalue("data") / "sumner" / f"{mesh}.off")
    one, two = _solved(shape, k, solver, 1), _solved(shape, k, solver, 2)
    lam = one.eigenvalues
    np.testing.assert_allclose(two.eigenvalues, lam, rtol=1e-9, atol=1e-9 * lam[-1])
    gaps = np.diff(lam)
    alone = np.ones(k, dtype=bool)
    close = gaps < 1e-6 * lam[-1]
    alone[:-1] &= ~close
    alone[1:] &= ~close
    assert alone.sum() >= k // 2  # the test has separated pairs to check
    diff = np.abs(one.eigenvectors[:, alone] - two.eigenvectors[:, alone]).max(axis=0)
    scale = np.abs(one.eigenvectors[:, alone]).max(axis=0)
    assert np.all(diff <= 1e-6 * scale), (np.flatnonzero(alone)[diff > 1e-6 * scale], diff.max())


@pytest.mark.parametrize(
    "n, k, expected",
    [
        (solvers.DENSE_MAX, 30, "dense"),  # small mesh
        (5000, 4999, "dense"),  # nearly every pair
        (solvers.DENSE_MAX + 1, 30, "eigsh"),
        (5000, 100, "eigsh"),  # 50 M: starting the workers would cost more than the bands save
        (2562, 1000, "slicing"),  # the demo creature's default k_source at k = 100: eigsh took 21 s
        (2000000, solvers.BAND_SIZE, "eigsh"),  # one band's worth: nothing to run at once
        (2000000, solvers.BAND_SIZE + 1, "slicing"),
        (25000, 100, "slicing"),  # 250 M
        (24999, 100, "eigsh"),
    ],
)
def test_auto_picks_the_solver_by_its_rule(n, k, expected):
    assert solvers.resolve_solver(n, k) == expected
    assert solvers.resolve_solver(n, k, "eigsh") == "eigsh"  # a named solver is kept


def test_unknown_solver_names_the_choices():
    with pytest.raises(ValueError, match="unknown solver 'lobpcg'; use one of 'auto', 'dense'"):
        solvers.resolve_solver(100, 10, "lobpcg")


def _spy_bands(monkeypatch):
    """Record each call of the slicing solver's band rounds: (size, number of shifts)."""
    calls = []
    real = solvers._solve_bands

    def spy(problem, size, sigmas, *rest):
        calls.append((size, len(sigmas)))
        return real(problem, size, sigmas, *rest)

    monkeypatch.setattr(solvers, "_solve_bands", spy)
    return calls


def test_two_workers_solve_up_to_two_bands_of_pairs_in_one_round(monkeypatch):
    import joblib

    calls = _spy_bands(monkeypatch)
    W, m = _problem(datasets.creature(3)[0])
    ref, _ = _reference(W, m, 40)
    with joblib.parallel_config(backend="threading"):  # in-process, so the spy sees the calls
        vals, _ = solvers.slicing_eigenpairs(W, m, 40, band=25, n_jobs=2)
    np.testing.assert_allclose(vals, ref, rtol=1e-8, atol=1e-8 * ref[-1])
    assert calls[0] == (int(np.ceil(40 / solvers.FIRST_ROUND)), 2)  # two bands of 25 would overlap more
    assert all(n == 1 for _, n in calls[1:])  # nothing but, at most, a filler where the guess fell short


def test_bands_that_do_not_meet_are_joined_in_one_round(monkeypatch):
    # a misjudged density spreads the planned bands apart; the gaps are filled all at once
    import joblib

    calls = _spy_bands(monkeypatch)
    real_density = solvers._Band.density
    monkeypatch.setattr(solvers._Band, "density", property(lambda band: 0.6 * real_density.fget(band)))
    W, m = _problem(datasets.creature(3)[0])
    ref, _ = _reference(W, m, 120)
    with joblib.parallel_config(backend="threading"):
        vals, _ = solvers.slicing_eigenpairs(W, m, 120, band=15, n_jobs=2)
    np.testing.assert_allclose(vals, ref, rtol=1e-8, atol=1e-8 * ref[-1])
    rounds = [n for _, n in calls]
    assert max(rounds[2:]) >= 2  # after the first round and its plan, several fillers in one call


def test_a_band_keeps_its_accurate_pairs_when_only_its_farthest_fail(monkeypatch):
    W, m = _problem(datasets.creature(3)[0])
    problem = ShiftedFactorization(W, m)
    sigma = 0.5 * sum(_reference(W, m, 40)[0][[19, 20]])
    real = solvers.residuals

    def farthest_fails(W_, m_, vals, vecs):
        r = real(W_, m_, vals, vecs)
        r[np.argmax(np.abs(vals - sigma))] = 1.0
        return r

    monkeypatch.setattr(solvers, "residuals", farthest_fails)
    vals, _, _, _ = solvers._eigsh_band(problem, 12, sigma, trim=True)
    assert vals.size == 11  # the nearer eleven, still every eigenvalue of their interval
    ref = _reference(W, m, 40)[0]
    np.testing.assert_allclose(vals, np.sort(ref[np.argsort(np.abs(ref - sigma))[:11]]), rtol=1e-9)


def test_a_band_that_fails_is_solved_again_with_refined_solves(monkeypatch):
    W, m = _problem(datasets.creature(3)[0])
    problem = ShiftedFactorization(W, m)
    seen = []
    real_ops, real_res = solvers._band_operators, solvers.residuals

    def ops(*args):
        seen.append(args[-1])  # refine
        return real_ops(*args)

    def first_fails(*args):
        r = real_res(*args)
        return r + (1.0 if len(seen) == 1 else 0.0)

    monkeypatch.setattr(solvers, "_band_operators", ops)
    monkeypatch.setattr(solvers, "residuals", first_fails)
    vals, _, _, _ = solvers._eigsh_band(problem, 12, 50.0)
    assert seen == [False, True]
    assert vals.size == 12
