import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

import mapwidget as mw
from mapwidget import datasets
from mapwidget.viz.colors import shared_range
from mapwidget.viz.static import plot_diagnosis


def _colorbar_ranges(fig):
    return [tuple(ax.get_xlim()) for ax in fig.axes if ax.name != "3d"]


def test_plot_shapes_shared_and_separate_scales():
    s = datasets.icosphere(2)
    w = s.vertices[:, 0]
    shared = mw.plot_shapes([(s, w, "a"), (s, 3 * w, "b")], shared=True)
    assert sum(ax.name == "3d" for ax in shared.axes) == 2
    assert _colorbar_ranges(shared) == [pytest.approx(shared_range(w, 3 * w))]
    separate = mw.plot_shapes([(s, w, "a"), (s, 3 * w, "b")], shared=False)
    assert _colorbar_ranges(separate) == [pytest.approx(shared_range(w)), pytest.approx(shared_range(3 * w))]
    plt.close("all")


def test_plot_shapes_rejects_values_of_the_wrong_length():
    s = datasets.icosphere(1)
    with pytest.raises(ValueError, match=r"panel 0 \('a'\): values have shape \(5,\) but the shape has 42 vertices"):
        mw.plot_shapes([(s, np.zeros(5), "a")])
    with pytest.raises(ValueError, match="at least one"):
        mw.plot_shapes([])


def test_plot_analysis_writes_a_png(tmp_path):
    d = datasets.sphere_north_pole(subdivisions=2)
    a = mw.analyze_map(d.source, d.target, d.map, k=10)
    mw.plot_analysis(a, index=-1, path=tmp_path / "f.png")
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    plt.close("all")


def test_plot_error_curves_draws_each_map_with_its_auc(tmp_path):
    shape = datasets.icosphere(2)
    truth = np.arange(shape.n_vertices)
    worse = truth.copy()
    worse[:40] = truth[100]
    curves = {"exact": mw.error_curve(shape, truth, truth), "collapsed": mw.error_curve(shape, worse, truth)}
    fig = mw.plot_error_curves(curves, title="icosphere", path=tmp_path / "e.png")
    (ax,) = fig.axes
    labels = [line.get_label() for line in ax.get_lines()]
    assert labels == [f"exact (AUC {curves['exact'].auc:.3f})", f"collapsed (AUC {curves['collapsed'].auc:.3f})"]
    np.testing.assert_allclose(ax.get_lines()[1].get_ydata(), 100 * curves["collapsed"].fraction)
    assert curves["collapsed"].auc < curves["exact"].auc == 1.0
    assert (tmp_path / "e.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(TypeError, match="not an ErrorCurve"):
        mw.plot_error_curves({"raw": curves["exact"].errors})
    with pytest.raises(ValueError, match="at least one"):
        mw.plot_error_curves({})
    plt.close("all")


def test_plot_diagnosis_with_and_without_truth(tmp_path):
    demo = datasets.demo_pair(subdivisions=3)
    d = mw.diagnose_map(demo.source, demo.target, demo.map)
    fig = plot_diagnosis(d, path=tmp_path / "d.png")
    assert (tmp_path / "d.png").stat().st_size > 10_000
    assert sum(ax.name == "3d" for ax in fig.axes) == 3
    assert any(ax.get_xlabel() == "score" for ax in fig.axes)  # the titled colour bar
    truth = np.arange(demo.source.n_vertices)
    fig = plot_diagnosis(d, t_true=truth)
    titles = [ax.get_title() for ax in fig.axes]
    auc_title = next(t for t in titles if "AUC of score" in t)
    assert float(auc_title.rsplit(" ", 1)[1]) > 0.9  # the planted patch is the only error
    with pytest.raises(ValueError, match="color_range must be"):
        plot_diagnosis(d, color_range=(1, 0))
