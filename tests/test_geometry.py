import numpy as np
import pytest
import scipy.sparse.linalg as sla

import mapwidget as mw
from mapwidget import datasets, geometry

from helpers import grid


@pytest.fixture(scope="module")
def sphere():
    return datasets.icosphere(3)


def test_stiffness_is_symmetric_psd_with_zero_row_sums(sphere):
    W = geometry.stiffness(sphere.vertices, sphere.faces)
    assert abs(W - W.T).max() < 1e-12
    assert np.abs(np.asarray(W.sum(axis=1))).max() < 1e-10
    smallest = sla.eigsh(W, k=1, sigma=-1e-3, which="LM", return_eigenvectors=False)[0]
    assert smallest > -1e-9


def test_dirichlet_energy_of_linear_function_on_flat_mesh_with_boundary():
    # ∫ |∇x|² = area for f = x on a flat mesh; fails if boundary edges are mishandled
    v, f = grid()
    W = geometry.stiffness(v, f)
    x = v[:, 0]
    assert x @ W @ x == pytest.approx(0.75, rel=1e-12)
    # and a linear function is harmonic in the interior
    shape = mw.Shape(v, f)
    boundary = np.zeros(len(v), bool)
    e, counts = np.unique(
        np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), 1), axis=0, return_counts=True
    )
    boundary[e[counts == 1].ravel()] = True
    assert np.abs((W @ x)[~boundary]).max() < 1e-12
    assert shape.n_components == 1


@pytest.mark.parametrize("kind", ["voronoi", "barycentric"])
def test_masses_sum_to_area(sphere, kind):
    m = geometry.mass(sphere.vertices, sphere.faces, kind=kind)
    assert m.min() > 0
    assert m.sum() == pytest.approx(sphere.area, rel=1e-12)


def test_voronoi_mass_on_regular_grid_is_cell_area():
    v, f = grid(11, 11, (1.0, 1.0))
    m = geometry.mass(v, f, "voronoi")
    h = 0.1
    interior = (v[:, 0] > 0.01) & (v[:, 0] < 0.99) & (v[:, 1] > 0.01) & (v[:, 1] < 0.99)
    np.testing.assert_allclose(m[interior], h * h, rtol=1e-12)


def test_voronoi_differs_from_barycentric_on_obtuse_triangle():
    v = np.array([[0, 0, 0], [4, 0, 0], [2, 0.5, 0]], float)
    f = np.array([[0, 1, 2]])
    vor = geometry.mass(v, f, "voronoi")
    area = 1.0
    np.testing.assert_allclose(vor, [area / 4, area / 4, area / 2])
    np.testing.assert_allclose(geometry.mass(v, f, "barycentric"), [area / 3] * 3)


def test_degenerate_triangle_keeps_weights_finite():
    v = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [2, 0, 0]], float)
    f = np.array([[0, 1, 2], [0, 3, 1]])  # the second face is flat: zero area
    with pytest.warns(mw.MeshWarning, match="needle"):
        W = geometry.stiffness(v, f)
    assert np.all(np.isfinite(W.toarray()))
