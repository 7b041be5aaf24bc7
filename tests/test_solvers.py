"""The slicing eigensolver agrees with ARPACK and never loses or repeats a pair."""

import contextlib

import numpy as np
import pytest

import mapwidget as mw
from mapwidget import datasets, parallel, solvers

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
    e_vals, e_vecs, _, _ = solvers._eigsh_band(W, m, 120, -0.01)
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


def test_inertia_count_of_factorisation():
    shape = datasets.icosphere(3)
    W, m = _problem(shape)
    vals, _ = _reference(W, m, 40)
    gaps = np.flatnonzero(np.diff(vals) > 1e-3 * vals[-1])
    assert gaps.size >= 3
    for j in gaps[[1, -1]]:
        sigma = 0.5 * (vals[j] + vals[j + 1])
        _, _, below = solvers._factor(W, m, sigma)
        assert below == int(np.sum(vals < sigma))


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
        lambda W, mass, k, sigma, tol=None: (np.arange(3.0) + sigma, np.eye(W.shape[0], 3), sigma, None),
    )
    monkeypatch.setattr(parallel.os, "cpu_count", lambda: 2)
    W, m = _problem(datasets.icosphere(2))
    with joblib.parallel_config(backend="threading"):  # in-process, so the patches are seen
        solvers._solve_bands(W, m, 3, [1.0, 2.0], 2, 1.0)
    assert asked == [1, 1]  # 2 cores shared by 2 jobs
    asked.clear()
    solvers._solve_bands(W, m, 3, [1.0], 2, 1.0)  # one band, in this process: BLAS left as it is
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
