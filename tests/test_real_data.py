"""Checks on the shared real meshes (skipped with a message without MAPWIDGET_DATA)."""

import numpy as np
import pytest

import mapwidget as mw
from mapwidget import datasets
from mapwidget.metrics import detection_auc, geodesic_distances


@pytest.fixture(scope="module")
def lion_identity(tiny_lions):
    m, n = tiny_lions
    return mw.analyze_map(m, n, np.arange(m.n_vertices), k=30)


def test_tiny_lion_identity_singular_values(lion_identity):
    s = lion_identity.singular_values
    assert s.min() >= 0.75 and s.max() <= 1.33
    print("tiny lion identity s:", np.round(s, 3))


@pytest.fixture(scope="module")
def lion_collapse(tiny_lions):
    m, n = tiny_lions
    center = 100
    far = int(np.argmax(geodesic_distances(m, [center])[0]))
    t, patch = datasets.collapse_patch(m, np.arange(m.n_vertices), center, 8 * m.mean_edge_length, far)
    assert 30 <= patch.sum() <= 400
    return m, n, t, patch, far, mw.analyze_map(m, n, t, k=30)


def test_tiny_lion_collapse_is_found(lion_collapse):
    m, n, t, patch, far, a = lion_collapse
    s = a.singular_values
    print("tiny lion collapse s:", np.round(s, 3), "patch vertices:", int(patch.sum()))
    top = a.stretch(1).target_functions[:, 0]
    peak = int(np.argmax(top))
    hops = geodesic_distances(n, [far])[0][peak] / n.mean_edge_length
    assert hops <= 3
    # the patch's true image (identity indices) loses its preimage: the shrink end
    low = a.shrink(1).target_functions[:, 0]
    assert detection_auc(low, patch) >= 0.9
    assert s[0] > 1.33 and s[-1] < 0.75


def test_tiny_lion_to_cat_map_loads_and_analyses(data):
    lion = mw.load_shape(data / "tiny" / "tiny_lion_ref.off")
    cat = mw.load_shape(data / "tiny" / "tiny_cat_ref.off")
    t = mw.load_map(data / "tiny" / "tiny_lion2cat.txt")
    a = mw.analyze_map(lion, cat, t, k=20)
    assert np.all(np.isfinite(a.singular_values))
    assert a.singular_values[0] > 1.0 > a.singular_values[-1]


def test_the_sumner_cat_as_stl_is_the_same_surface(data, tmp_path):
    # STL has no shared vertices: read corner by corner it was 43,230 vertices and s_min 0.0003
    cat = mw.load_shape(data / "sumner" / "cat-00.off")
    cat.to_trimesh().export(tmp_path / "cat.stl")
    with pytest.warns(mw.MeshWarning, match=r"43230 corners at 7207 distinct positions"):
        stl = mw.load_shape(tmp_path / "cat.stl")
    assert stl.n_vertices == cat.n_vertices == 7207 and stl.n_components == cat.n_components
    from mapwidget.nearest import nearest_neighbors

    same_point = nearest_neighbors(cat.vertices, stl.vertices)
    np.testing.assert_allclose(stl.vertices, cat.vertices[same_point], atol=1e-5)
    # a map made for the merged order, given knowingly (a plain Shape of the same arrays)
    s = mw.analyze_map(mw.Shape(stl.vertices, stl.faces), cat, same_point, k=30).singular_values
    np.testing.assert_allclose(s, 1.0, atol=1e-3)
