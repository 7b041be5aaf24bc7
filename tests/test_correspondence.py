"""The core object: Correspondence and what it keeps, SpectralSpec, the run settings, and one set of display rules."""

import json
import re
import sys
import types

import numpy as np
import pytest

import mapwidget as mw
from mapwidget import datasets

from helpers import page_colours


@pytest.fixture(scope="module")
def demo():
    return datasets.demo_pair(subdivisions=3)


@pytest.fixture
def map_checks(monkeypatch):
    """Every call of check_map, from whichever module imported it: (n_source, n_target, name) per call."""
    calls = []
    original = mw.shape.check_map

    def counted(t, n_source, n_target, name="map", warn_coverage=True):
        calls.append((n_source, n_target, name))
        return original(t, n_source, n_target, name=name, warn_coverage=warn_coverage)

    for module in list(sys.modules.values()):
        if getattr(module, "__name__", "").startswith("mapwidget") and getattr(module, "check_map", None) is original:
            monkeypatch.setattr(module, "check_map", counted)
    return calls


def test_one_diagnose_map_checks_its_map_once(demo, map_checks):
    mw.diagnose_map(demo.source, demo.target, demo.map)
    assert len(map_checks) == 1, map_checks


def test_a_correspondence_checks_its_map_once_for_all_it_serves(demo, map_checks):
    pair = mw.Correspondence(demo.source, demo.target, demo.map)
    pair.diagnosis(20)
    pair.analysis(10)
    pair.with_spec(measure="barycentric").analysis(10)
    assert pair.orientation.verdict == "kept"
    assert len(map_checks) == 1, map_checks
    assert not pair.map.flags.writeable
    with pytest.raises(ValueError, match="map has 641 entries but the source shape has 642 vertices"):
        mw.Correspondence(demo.source, demo.target, demo.map[:-1])


def test_a_correspondence_keeps_what_derives_from_it(demo):
    """Like trimesh's cached properties: each analysis, the diagnosis, the orientation and the
    pictures' frames are made once and kept on the pair; another spec shares what does not depend on it."""
    pair = mw.Correspondence(demo.source, demo.target, demo.map)
    a = pair.analysis(15)
    assert pair.analysis(15) is a and pair.analysis(15, k_source=150) is not a
    d = pair.diagnosis(15)
    assert pair.diagnosis(15) is d and d.analysis is a and d.correspondence is pair
    assert pair.orientation is pair.orientation and pair.orientation.verdict == "kept"
    hks = pair.with_spec(measure="hks")
    assert hks.spec == mw.SpectralSpec("hks") and hks.map is pair.map and hks.store is pair.store
    assert hks.orientation is pair.orientation and hks.cache is pair.cache
    assert hks.analysis(15) is not a and pair.with_spec(mw.SpectralSpec()) is pair
    assert a.correspondence is pair and a.spec == mw.SpectralSpec() and hks.analysis(15).measure == ("hks", "hks")


def test_an_analysis_is_a_frozen_result_with_public_fields(demo):
    import dataclasses
    import inspect

    a = mw.Correspondence(demo.source, demo.target, demo.map).analysis(12)
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.k = 3
    assert not [p for p in inspect.signature(mw.MapAnalysis).parameters if p.startswith("_")]
    assert a.C.shape == (a.k_source, 12) and a.C_full.shape[0] == a.k_source


def test_another_scale_or_spec_is_analyze_map_with_the_new_options(demo):
    pair = mw.Correspondence(demo.source, demo.target, demo.map)
    hks = pair.with_spec(measure="hks").analysis(20)
    direct = mw.analyze_map(demo.source, demo.target, demo.map, k=20, measure="hks")
    np.testing.assert_allclose(hks.singular_values, direct.singular_values, rtol=1e-10)
    finer = pair.analysis(40)
    direct = mw.analyze_map(demo.source, demo.target, demo.map, k=40)
    assert finer.k_source == direct.k_source == 400
    np.testing.assert_allclose(finer.singular_values, direct.singular_values, rtol=1e-8)
    conformal = pair.analysis(20, operator="conformal")
    assert conformal.operator == "conformal" and conformal.spec == pair.spec


def test_another_scale_or_spec_solves_only_what_changed(demo, monkeypatch):
    pair = mw.Correspondence(demo.source, demo.target, demo.map)
    a = pair.analysis(20)
    solved = []
    original = mw.spectrum.solve_basis

    def counted(shape, k, spec, role="source"):
        solved.append((shape.name, k, spec.side(role)))
        return original(shape, k, spec, role)

    monkeypatch.setattr(mw.spectrum, "solve_basis", counted)
    pair.analysis(10)  # smaller: cut from the bases at hand
    assert solved == []
    hks = pair.with_spec(measure="hks")
    hks.analysis(20)
    assert {m for *_, m in solved} == {"hks"} and len(solved) == 2
    solved.clear()
    back = hks.with_spec(measure="area").analysis(20)
    assert solved == []
    np.testing.assert_allclose(back.singular_values, a.singular_values, rtol=1e-12)


def test_the_old_ways_still_work_for_one_release_and_say_what_replaces_them(demo):
    pair = mw.Correspondence(demo.source, demo.target, demo.map)
    a = pair.analysis(20)
    with pytest.deprecated_call(
        match=r"analyze_map\(solver='dense'\) is deprecated .* spec=mw.SpectralSpec\(solver='dense'\)"
    ):
        dense = mw.analyze_map(demo.source, demo.target, demo.map, k=20, solver="dense")
    assert dense.spec == mw.SpectralSpec(solver="dense")
    with pytest.deprecated_call(match=r"MapAnalysis.with_options\(...\) is deprecated"):
        hks = a.with_options(measure="hks", k=10)
    np.testing.assert_array_equal(hks.singular_values, pair.with_spec(measure="hks").analysis(10).singular_values)
    with pytest.deprecated_call(match=r"MapAnalysis.at_scale\(k\) is deprecated"):
        small = a.at_scale(10)
    np.testing.assert_array_equal(small.singular_values, pair.analysis(10, k_source=200).singular_values)
    with pytest.deprecated_call(match=r"Correspondence.analyze\(...\) is deprecated"):
        assert pair.analyze(20) is a
    with pytest.deprecated_call(match=r"Correspondence.diagnose\(...\) is deprecated"):
        assert pair.diagnose(20) is pair.diagnosis(20)
    with pytest.deprecated_call(match=r"mapwidget.coverage is deprecated .* Correspondence\(...\).coverage\(\)"):
        assert mw.coverage(demo.map, demo.target) == pair.coverage()
    with pytest.raises(ValueError, match="with_options takes .*got scale"), pytest.deprecated_call():
        a.with_options(scale=3)


def test_spectral_spec_is_immutable_hashable_and_checked_once():
    spec = mw.SpectralSpec("hks", hks_time=0.02)
    assert spec == mw.SpectralSpec("hks", hks_time=0.02) and hash(spec) == hash(mw.SpectralSpec("hks", hks_time=0.02))
    assert spec != mw.SpectralSpec("hks") and spec.replace(hks_time=0.01) == mw.SpectralSpec("hks")
    with pytest.raises(AttributeError, match="immutable"):
        spec.solver = "dense"
    mu = np.linspace(1.0, 2.0, 10)
    assert mw.SpectralSpec(mu) == mw.SpectralSpec(mu.copy())  # arrays compare by content
    assert mw.SpectralSpec((mu, "area")).labels == ("custom", "area")
    assert {mw.SpectralSpec("area"), mw.SpectralSpec()} == {mw.SpectralSpec()}
    for bad, words in [
        (dict(measure="volume"), "unknown measure 'volume'"),
        (dict(solver="magic"), "unknown solver 'magic'"),
        (dict(hks_time=-1.0), "HKS time must be a positive number"),
        (dict(measure=("area", "hks", "area")), r"must be \(source_measure, target_measure\)"),
    ]:
        with pytest.raises(ValueError, match=words):
            mw.SpectralSpec(**bad)
    with pytest.raises(ValueError, match="unknown spectral option"):
        spec.replace(k=3)


def test_save_and_load_keep_the_spec_and_the_correspondence(demo, tmp_path):
    mu = np.linspace(1.0, 2.0, demo.source.n_vertices)
    spec = mw.SpectralSpec((mu, "hks"), hks_time=0.02)
    a = mw.analyze_map(demo.source, demo.target, demo.map, k=12, spec=spec)
    mw.save_analysis(tmp_path / "a.npz", a)
    b = mw.load_analysis(tmp_path / "a.npz")
    assert b.spec == a.spec and b.measure == ("custom", "hks")
    np.testing.assert_array_equal(b.spec.measures[0].values, mu)
    np.testing.assert_array_equal(b.singular_values, a.singular_values)
    # the loaded analysis re-derives like the original, from the saved bases
    np.testing.assert_allclose(
        b.correspondence.analysis(8).singular_values, a.correspondence.analysis(8).singular_values, rtol=1e-10
    )


def test_config_context_sets_how_to_run(demo, tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    with mw.config_context(cache=str(folder)):
        mw.laplace_basis(demo.source, 10)
    assert len(list(folder.glob("*.npz"))) == 1
    with mw.config_context(cache=False):
        assert mw.cache.cache_dir() is None
        mw.laplace_basis(demo.target, 10)
    assert mw.get_config().cache is True
    monkeypatch.setenv("MAPWIDGET_PROGRESS", "on")
    with mw.config_context(progress=False):
        assert not mw.progress.progress_enabled()
        assert mw.progress.progress_enabled(True)  # an explicit keyword wins
    with pytest.raises(ValueError, match="n_jobs must be an integer"):
        with mw.config_context(n_jobs="two"):
            pass


# -- a functional map given as a matrix, without shapes ------------------------------------
@pytest.fixture(scope="module")
def matrix_only(demo):
    a = mw.analyze_map(demo.source, demo.target, demo.map, k=12, k_source=40)
    return mw.analyze_fmap(a.C, a.source_basis, a.target_basis.truncate(12))


def test_views_of_a_matrix_only_analysis(matrix_only, tmp_path):
    import matplotlib.pyplot as plt

    fig = mw.plot_analysis(matrix_only)  # what it can: the singular values
    try:
        assert len(fig.axes) == 1 and "pass source= and target=" in fig.axes[0].get_title()
    finally:
        plt.close(fig)
    for call in (
        lambda: mw.MapInspector(matrix_only),
        lambda: mw.save_html(matrix_only, tmp_path / "x.html"),
        lambda: mw.save_ply(tmp_path / "x.ply", matrix_only),
    ):
        with pytest.raises(
            ValueError,
            match=r"^\S+ draws functions on the shapes, but this analysis has none .*pass source= and target=",
        ):
            call()
    with pytest.raises(ValueError, match="given as a matrix"), pytest.deprecated_call():
        matrix_only.with_options(measure="hks")


def test_a_matrix_analysis_with_shapes_shows_its_indicators(demo, matrix_only):
    a = mw.analyze_fmap(
        matrix_only.C, matrix_only.source_basis, matrix_only.target_basis, source=demo.source, target=demo.target
    )
    ins = mw.MapInspector(a)
    assert ins.views == ("indicators",) and ins.status.value == ""
    ins.index = 3
    assert ins.status.value == ""
    with pytest.raises(Exception, match="global view needs the point map"):
        ins.global_view = True


# -- one set of display rules -------------------------------------------------------------
def test_every_view_paints_the_same_values_at_both_ends(demo, tmp_path, monkeypatch):
    """Static figure, MapInspector, CompareInspector, PLY and polyscope show one function per end, the HTML page its colours."""
    import matplotlib.pyplot as plt
    import trimesh

    a = mw.analyze_map(demo.source, demo.target, demo.map, k=20)
    ends = {"stretch": 0, "shrink": a.k - 1}
    assert a.singular_values[0] > 1 > a.singular_values[-1]
    drawn = []
    original = mw.viz.mpl.draw_shape

    def spy(ax, shape, values, *args, **kwargs):
        drawn.append(np.array(values))
        return original(ax, shape, values, *args, **kwargs)

    monkeypatch.setattr(mw.viz.mpl, "draw_shape", spy)
    ins = mw.MapInspector(a)
    comp = mw.CompareInspector(demo.source, demo.target, {"demo": demo.map, "again": demo.map}, k=20)
    page = mw.viz.html.page(a, n_functions=2)
    data = json.loads(re.search(r'id="data">(.*?)</script>', page).group(1))
    states = {pic["chart"]["selected"]: pic for pic in data["pictures"] if pic["group"] == "indicators"}
    registered = {}

    class Mesh:
        def __init__(self, name):
            self.role = name.split(":")[0]

        def add_scalar_quantity(self, label, values, **kw):
            registered[(self.role, label.split(":")[0])] = np.asarray(values)

        def add_color_quantity(self, label, values, **kw):
            pass

    monkeypatch.setitem(sys.modules, "polyscope", types.SimpleNamespace(register_surface_mesh=lambda n, v, f: Mesh(n)))
    mw.to_polyscope(a, r=1, init=False)
    for end, j in ends.items():
        rule = mw.viz.paints.indicator_paint(a, j)
        expected = (rule.source, rule.target)
        drawn.clear()
        plt.close(mw.plot_analysis(a, index=j))
        figure = tuple(drawn)
        ins.end, ins.index = end, 1
        comp.end, comp.index = end, 1
        # the page carries colours (RGB bytes): the same values through the same colour map and range
        for n, rgb in enumerate(rule.colors()):  # source, target
            page_rgb = page_colours(data, states[j]["panes"][n])
            np.testing.assert_array_equal(page_rgb, np.rint(np.clip(rgb, 0, 1) * 255), err_msg=f"HTML page, {end}")
        ply = []
        for role in ("source", "target"):
            mw.save_ply(tmp_path / f"{role}.ply", a, index=j, role=role)
            raw = trimesh.load(tmp_path / f"{role}.ply", process=False).metadata["_ply_raw"]["vertex"]["data"]
            ply.append(np.asarray(raw["quality"], dtype=np.float64))
        poly = (
            registered[("source", f"{end} 1 (s = {a.singular_values[j]:.3f})")],
            registered[("target", f"{end} 1 (s = {a.singular_values[j]:.3f})")],
        )
        shown = {
            "static figure": figure,
            "MapInspector": ins.current_values(),
            "CompareInspector": comp.current_values()[0],
            "PLY": tuple(ply),
            "polyscope": poly,
        }
        for name, (m, n) in shown.items():
            np.testing.assert_allclose(m, expected[0], rtol=1e-5, atol=1e-6, err_msg=f"{name}, {end}: source")
            np.testing.assert_allclose(n, expected[1], rtol=1e-5, atol=1e-6, err_msg=f"{name}, {end}: target")
    # the shrink end shows the smooth counterpart, not the pull-back
    j = ends["shrink"]
    smooth = a.source_basis.eigenvectors @ a.U[:, j]
    np.testing.assert_allclose(mw.viz.paints.indicator_paint(a, j).source, smooth)
    assert not np.allclose(smooth, a.indicators(j).source_functions[:, 0])
