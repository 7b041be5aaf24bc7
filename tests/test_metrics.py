import numpy as np
import pytest

import mapwidget as mw
from mapwidget import datasets
from mapwidget.metrics import detection_auc, geodesic_distances

from helpers import grid


def test_area_distortion_and_coverage():
    shape = datasets.icosphere(2)
    n = shape.n_vertices
    mu = shape.voronoi_mass
    np.testing.assert_allclose(mw.area_distortion(mu, mu, np.arange(n)), 1.0)
    t = np.arange(n)
    t[: n // 2] = 0
    assert mw.coverage(np.arange(n), shape) == pytest.approx(1.0)
    expected = (mu[0] + mu[n // 2 :].sum()) / mu.sum()
    assert mw.coverage(t, shape) == pytest.approx(expected)


def test_smoothed_distortion_is_smoother_and_keeps_mean():
    shape = datasets.icosphere(3)
    rng = np.random.default_rng(0)
    d = 1 + 0.5 * rng.standard_normal(shape.n_vertices)
    s = mw.smoothed_area_distortion(shape, d)
    assert s.std() < 0.3 * d.std()
    mu = shape.voronoi_mass
    assert (s * mu).sum() == pytest.approx((d * mu).sum(), rel=1e-9)  # heat flow conserves the integral


def test_geodesic_error_on_a_grid_counts_edges():
    v, f = grid(11, 2, (1.0, 0.1))  # a strip: 11 columns of 2 vertices, edge length 0.1 along x
    shape = mw.Shape(v, f)
    truth = np.arange(shape.n_vertices)
    shifted = truth.copy()
    shifted[0] = 2 * 2  # vertex (x=0, y=0) sent to (x=0.2, y=0): two edges along x
    err, idx = mw.geodesic_error(shape, shifted, truth, units="sqrt_area")
    assert err[0] == pytest.approx(0.2 / np.sqrt(0.1))
    assert np.all(err[1:] == 0)
    err_e, _ = mw.geodesic_error(shape, shifted, truth, units="edges")
    assert err_e[0] == pytest.approx(0.2 / shape.mean_edge_length)
    # a mask restricts the evaluation, samples subsample it
    mask = np.zeros(shape.n_vertices, bool)
    mask[:3] = True
    e, i = mw.geodesic_error(shape, shifted, truth, mask=mask)
    np.testing.assert_array_equal(i, [0, 1, 2])
    e, i = mw.geodesic_error(shape, shifted, truth, n_samples=5)
    assert len(i) == 5


def test_geodesic_distances_are_graph_distances():
    v, f = grid(5, 5, (1.0, 1.0))
    shape = mw.Shape(v, f)
    d = geodesic_distances(shape, [0])[0]
    assert d[4] == pytest.approx(1.0)  # straight along y
    assert d[24] == pytest.approx(np.sqrt(2))  # the diagonals are edges of the grid


def test_orthogonality_error():
    assert mw.orthogonality_error(np.eye(5)[:, :3]) == pytest.approx(0.0)
    assert mw.orthogonality_error(2 * np.eye(3)) == pytest.approx(3 * np.sqrt(3) / np.sqrt(3) * np.sqrt(3))


def test_detection_auc_values():
    labels = np.array([0, 0, 1, 1], bool)
    assert detection_auc([0.1, 0.2, 0.3, 0.4], labels) == 1.0
    assert detection_auc([0.4, 0.3, 0.2, 0.1], labels) == 0.0
    assert detection_auc([0.1, 0.3, 0.2, 0.4], labels) == 0.75
    assert detection_auc([1, 1, 1, 1], labels) == 0.5
    with pytest.raises(ValueError, match="both positives and negatives"):
        detection_auc([1, 2], [True, True])


def test_geodesic_error_with_partial_ground_truth_from_vts():
    v, f = grid(5, 5, (1.0, 1.0))
    shape = mw.Shape(v, f)
    truth, mask = mw.map_from_vts([1, 2, 3], [1, 2, 4], shape.n_vertices)
    assert truth[5] == -1
    t = np.arange(shape.n_vertices)
    err, idx = mw.geodesic_error(shape, t, truth, mask=mask)
    np.testing.assert_array_equal(idx, [0, 1, 2])
    np.testing.assert_allclose(err * shape.mean_edge_length, [0.0, 0.0, 0.25])
    with pytest.raises(ValueError, match="negative index -1"):
        mw.geodesic_error(shape, t, truth)  # without the mask, -1 is an error


def test_support_area_of_constant_and_of_a_spike():
    mass = np.full(100, 0.01)
    assert mw.support_area(np.ones(100), mass) == pytest.approx(0.5)
    spike = np.zeros(100)
    spike[7] = 1.0
    assert mw.support_area(spike, mass) == pytest.approx(0.01)
    # half the energy of a two-level function sits on the high part
    w = np.r_[np.full(10, 3.0), np.ones(90)]
    assert mw.support_area(w, mass) == pytest.approx(0.1)
    with pytest.raises(ValueError, match="zero everywhere"):
        mw.support_area(np.zeros(100), mass)
    with pytest.raises(ValueError, match=r"w \(3,\) and mass \(100,\)"):
        mw.support_area(np.ones(3), mass)


def test_data_path_follows_the_environment(monkeypatch, tmp_path):
    from mapwidget import datasets

    (tmp_path / "sumner").mkdir()
    (tmp_path / "sumner" / "cat-00.off").write_text("OFF\n0 0 0\n")
    monkeypatch.setenv("MAPWIDGET_DATA", str(tmp_path))
    assert datasets.data_path("sumner", "cat-00.off") == tmp_path / "sumner" / "cat-00.off"
    assert datasets.data_path("sumner", "missing.off") is None
    monkeypatch.delenv("MAPWIDGET_DATA")
    assert datasets.data_path("sumner", "cat-00.off") is None
