import numpy as np
import pytest

import mapwidget as mw
from mapwidget import cache, datasets
from mapwidget.solvers import fix_signs, solve_eigenproblem

from helpers import grid


@pytest.fixture(scope="module")
def sphere4():
    return datasets.icosphere(4)


@pytest.fixture(scope="module")
def sphere_basis(sphere4):
    return mw.laplace_basis(sphere4, 25, normalize=False, cache=False)


def test_unit_sphere_spectrum_is_l_l_plus_1(sphere_basis):
    vals = sphere_basis.eigenvalues
    expected = np.concatenate([[d * (d + 1)] * (2 * d + 1) for d in range(5)])
    assert abs(vals[0]) < 1e-8
    np.testing.assert_allclose(vals[1:], expected[1:], rtol=0.02)
    # multiplicity: the gap between shells is far larger than the spread inside one
    for d in range(1, 5):
        shell = vals[d * d : (d + 1) ** 2]
        assert shell.max() - shell.min() < 0.02 * d * (d + 1)


def test_eigenvectors_are_mass_orthonormal(sphere_basis):
    assert sphere_basis.orthonormality_error() < 1e-8


def test_solvers_agree_on_small_mesh():
    shape = datasets.icosphere(2)
    d = mw.laplace_basis(shape, 40, solver="dense", cache=False)
    e = mw.laplace_basis(shape, 40, solver="eigsh", cache=False)
    np.testing.assert_allclose(d.eigenvalues, e.eigenvalues, rtol=1e-8, atol=1e-8)
    # same subspaces: the projection of one basis on the other is orthogonal
    P = d.eigenvectors.T @ (d.mass[:, None] * e.eigenvectors)
    # compare up to a cut that does not split an eigenspace of the sphere (l = 5 ends at 36)
    sv = np.linalg.svd(P[:36, :36], compute_uv=False)
    np.testing.assert_allclose(sv, 1.0, atol=1e-8)
    assert e.orthonormality_error() < 1e-8


def test_two_runs_are_identical():
    shape = datasets.icosphere(3)
    a = mw.laplace_basis(shape, 30, solver="eigsh", cache=False)
    b = mw.laplace_basis(shape, 30, solver="eigsh", cache=False)
    assert np.array_equal(a.eigenvectors, b.eigenvectors)
    # signs: of the entries tied (to 1e-6) for the largest magnitude, the first is positive
    mag = np.abs(a.eigenvectors)
    idx = np.argmax(mag >= (1 - 1e-6) * mag.max(axis=0), axis=0)
    assert np.all(a.eigenvectors[idx, np.arange(30)] > 0)


def test_signs_do_not_follow_round_off_between_tied_entries():
    # a symmetric mesh has eigenvectors with entries v and -v equal up to
    # round-off; which is larger must not decide the sign
    v = np.array([[0.1, 0.5, -0.5, 0.2], [0.3, -0.7, 0.7, 0.0]]).T
    for eps in (1e-13, -1e-13):
        w = v.copy()
        w[2] *= 1 + eps
        np.testing.assert_allclose(fix_signs(w)[1], [0.5, 0.7])
    # a clear maximum decides as before
    np.testing.assert_array_equal(fix_signs(np.array([[0.1], [-0.9], [0.5]]))[:, 0], [-0.1, 0.9, -0.5])


def test_two_components_give_double_zero_eigenvalue():
    s1 = datasets.icosphere(2)
    v = np.concatenate([s1.vertices, s1.vertices + [3, 0, 0]])
    f = np.concatenate([s1.faces, s1.faces + s1.n_vertices])
    shape = mw.Shape(v, f)
    assert shape.n_components == 2
    b = mw.laplace_basis(shape, 6, cache=False)
    assert np.sum(np.abs(b.eigenvalues) < 1e-8) == 2
    assert b.eigenvalues[2] > 1.0


def test_mesh_with_boundary_has_neumann_spectrum():
    # unit square, Neumann: eigenvalues π²(a² + b²)
    v, f = grid(41, 41, (1.0, 1.0))
    b = mw.laplace_basis((v, f), 6, normalize=False, cache=False)
    expected = np.pi**2 * np.array([0, 1, 1, 2, 4, 4])
    np.testing.assert_allclose(b.eigenvalues[1:], expected[1:], rtol=0.01)


def test_k_too_large_names_the_maximum():
    shape = datasets.icosphere(1)  # 42 vertices
    with pytest.raises(ValueError, match="at most k=42"):
        mw.laplace_basis(shape, 50, cache=False)
    with pytest.raises(ValueError, match="at most 41"):
        solve_eigenproblem(shape.stiffness, shape.voronoi_mass, 42, solver="eigsh")


def test_cache_round_trip_and_corrupt_entry(tmp_path, monkeypatch):
    monkeypatch.setenv("MAPWIDGET_CACHE", str(tmp_path))
    shape = datasets.icosphere(2)
    first = mw.laplace_basis(shape, 10)
    assert first.info["cached"] is False
    files = list(tmp_path.glob("*.npz"))
    assert len(files) == 1
    second = mw.laplace_basis(shape, 10)
    assert second.info["cached"] is True
    assert np.array_equal(first.eigenvectors, second.eigenvectors)
    # a different measure is a different entry
    mw.laplace_basis(shape, 10, measure=np.linspace(1, 2, shape.n_vertices))
    assert len(list(tmp_path.glob("*.npz"))) == 2
    # truncate the file: detected, removed, recomputed with a warning
    data = files[0].read_bytes()
    files[0].write_bytes(data[: len(data) // 2])
    with pytest.warns(cache.CacheWarning, match="corrupt"):
        third = mw.laplace_basis(shape, 10)
    assert third.info["cached"] is False
    assert np.array_equal(third.eigenvectors, first.eigenvectors)


def test_a_basis_another_process_is_solving_is_waited_for_and_loaded(tmp_path, monkeypatch):
    """While the family's lock is held (a process solving it), a second request waits,
    then loads the entry that process stored instead of solving it too."""
    import threading

    monkeypatch.setenv("MAPWIDGET_CACHE", str(tmp_path))
    shape = datasets.icosphere(2)
    solved = mw.laplace_basis(shape, 10)
    entry = next(tmp_path.glob("*.npz"))
    family = entry.stem.rsplit("-", 1)[0]
    entry.unlink()
    waiting = threading.Event()
    flock = cache.fcntl.flock
    results = {}
    with cache.lock(family, tmp_path):
        # from here on, a request that reaches the lock says so, then blocks on it
        monkeypatch.setattr(cache.fcntl, "flock", lambda fh, op: (waiting.set(), flock(fh, op)))
        worker = threading.Thread(target=lambda: results.update(basis=mw.laplace_basis(shape, 10)))
        worker.start()
        assert waiting.wait(60), "the second request did not ask for the lock"
        # what the holder stores while the other waits (marked, to tell it from a solve)
        cache.store(
            f"{family}-10",
            {
                "eigenvalues": solved.eigenvalues + 1.0,
                "eigenvectors": solved.eigenvectors,
                "mass": solved.mass,
                "solver": np.array(solved.solver),
            },
            tmp_path,
        )
    worker.join(60)
    basis = results["basis"]
    assert basis.info["cached"] is True
    np.testing.assert_array_equal(basis.eigenvalues, solved.eigenvalues + 1.0)
    assert [p.name for p in tmp_path.glob("*.npz")] == [entry.name]  # no second entry, nothing else listed


def test_cache_checksum_catches_changed_values(tmp_path, monkeypatch):
    monkeypatch.setenv("MAPWIDGET_CACHE", str(tmp_path))
    shape = datasets.icosphere(2)
    ref = mw.laplace_basis(shape, 8)
    path = next(tmp_path.glob("*.npz"))
    with np.load(path) as d:
        arrays = {k: d[k] for k in d.files}
    arrays["eigenvalues"] = arrays["eigenvalues"] * 2  # keeps the old checksum
    np.savez(path, **arrays)
    with pytest.warns(cache.CacheWarning):
        again = mw.laplace_basis(shape, 8)
    np.testing.assert_array_equal(again.eigenvalues, ref.eigenvalues)


def test_cache_off(tmp_path, monkeypatch):
    monkeypatch.setenv("MAPWIDGET_CACHE", "off")
    assert cache.cache_dir() is None
    b = mw.laplace_basis(datasets.icosphere(1), 5)
    assert b.info["cached"] is False


def test_hks_measure_weighs_extremities_more():
    shape, limbs = datasets.creature(3)
    mu_area = mw.vertex_measure(shape, "area")
    mu_hks = mw.vertex_measure(shape, "hks")
    assert mu_hks.sum() == pytest.approx(1.0)
    ratio = mu_hks / mu_area
    tips = np.any([limbs[name] > 0.5 for name in limbs if name != "head"], axis=0)
    torso = np.all([w < 0.01 for w in limbs.values()], axis=0)
    assert tips.sum() >= 10 and torso.sum() > 50
    assert ratio[tips].mean() > 1.5 * ratio[torso].mean()


def test_progress_bar_ends_full(monkeypatch):
    # a bar left at 301/302 shows red (unfinished) in Jupyter although the solve succeeded
    import io

    from tqdm.auto import tqdm

    import mapwidget.spectrum as spectrum

    bars = []

    def recording_bar(total, desc, progress=None, unit="step"):
        bars.append(tqdm(total=total, desc=desc, unit=unit, file=io.StringIO(), leave=True))
        return bars[-1]

    monkeypatch.setattr(spectrum, "progress_bar", recording_bar)
    # 2,562 vertices: slicing in bands of BAND_SIZE, each with its inertia counts (the size of
    # the mesh does not change how many bands 150 pairs take)
    shape = datasets.icosphere(4)
    basis = mw.laplace_basis(shape, 150, cache=False, solver="slicing")
    assert basis.solver == "slicing"
    assert [(b.n, b.total) for b in bars] == [(152, 152)]


def test_a_notebook_progress_bar_shows_a_name_with_markup_as_text(monkeypatch):
    import ipywidgets
    import tqdm.auto
    import tqdm.notebook

    from mapwidget.progress import progress_bar

    shown = []

    class RecordedHTML(ipywidgets.HTML):
        # every value the bar's label widget takes reaches the front end
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            shown.append(self.value)
            self.observe(lambda change: shown.append(change["new"]), names="value")

    monkeypatch.setattr(tqdm.notebook, "HTML", RecordedHTML)
    monkeypatch.setattr(tqdm.auto, "tqdm", tqdm.notebook.tqdm)
    bar = progress_bar(2, "eigenbasis of <img src=x onerror=alert(1)>", progress=True)
    bar.update(1)
    bar.close()
    assert any("&lt;img" in v for v in shown)
    assert not [v for v in shown if "<img" in v]
