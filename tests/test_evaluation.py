"""The field's workflow (#11): functional maps as matrices, pyFM inputs, map directions,
comparing maps, evaluating a dataset from a CSV, exports."""

import csv
import sys
import types

import numpy as np
import pytest
import scipy.sparse as sp

import mapwidget as mw
from mapwidget import datasets
from mapwidget.spectrum import as_basis

from helpers import run_cli


@pytest.fixture(scope="module")
def demo():
    d = datasets.demo_pair(subdivisions=3)
    return d, mw.analyze_map(d.source, d.target, d.map, k=20)


# -- functional maps given as matrices -------------------------------------------------
def test_fmap_route_matches_the_point_route(demo):
    d, a = demo
    b = mw.analyze_fmap(a.C_full, a.source_basis, a.target_basis, source=d.source, target=d.target)
    np.testing.assert_allclose(b.singular_values, a.singular_values, rtol=1e-12)
    np.testing.assert_allclose(b.target_functions, a.target_functions, atol=1e-12)
    # without the point map the source side is the projection of the pull-back
    err = np.abs(b.source_functions - a.source_functions).mean() / np.abs(a.source_functions).mean()
    assert err < 0.05
    np.testing.assert_allclose(b.source_functions, a.source_basis.eigenvectors @ (a.U * a.singular_values), atol=1e-10)
    with pytest.raises(ValueError, match="needs the point-to-point map"):
        b.area_distortion()
    assert "functional map" not in repr(b)
    c = mw.analyze_fmap(a.C_full, a.source_basis, a.target_basis)
    assert "functional map -> functional map" in repr(c)
    with pytest.raises(ValueError, match="save_analysis needs the point-to-point map"):
        mw.save_analysis("x.npz", c)


def test_pyfm_convention_is_the_pullback_of_p2p_21(demo):
    d, a = demo
    # pyFM's FM_12 for (mesh1, mesh2) = (target, source) sends functions on the
    # target to the source: the pull-back of the map source -> target, i.e. C itself
    b = mw.analyze_fmap(a.C_full, a.target_basis, a.source_basis, convention="pyfm", source=d.target, target=d.source)
    np.testing.assert_allclose(b.singular_values, a.singular_values, rtol=1e-12)
    assert b.source is d.source and b.target is d.target  # the analysis is of the point map's direction


def test_fmap_shape_errors_name_the_convention(demo):
    _, a = demo
    with pytest.raises(ValueError, match=r"C has shape \(20, 200\).*'pullback' convention.*transpose fits.*'pyfm'"):
        mw.analyze_fmap(a.C_full.T, a.source_basis, a.target_basis)
    with pytest.raises(ValueError, match=r"\(target_basis.k, source_basis.k\) = \(20, 200\)"):
        mw.analyze_fmap(np.zeros((30, 30)), a.source_basis, a.target_basis, convention="pyfm")
    with pytest.raises(ValueError, match="convention must be one of"):
        mw.analyze_fmap(a.C_full, a.source_basis, a.target_basis, convention="FM_21")
    with pytest.raises(ValueError, match="2-D matrix"):
        mw.analyze_fmap(np.zeros(5), a.source_basis, a.target_basis)


def test_fmap_in_unnormalised_bases_gives_the_same_singular_values(demo):
    # pyFM's bases are orthonormal under the raw vertex areas, not total mass 1
    d, a = demo
    sb, tb = a.source_basis, a.target_basis
    area_m, area_n = 7.0, 3.0
    raw_s = (sb.eigenvalues, sb.eigenvectors / np.sqrt(area_m), sb.mass * area_m)
    raw_t = (tb.eigenvalues, tb.eigenvectors / np.sqrt(area_n), tb.mass * area_n)
    C_raw = as_basis(raw_s).project(as_basis(raw_t).eigenvectors[d.map])
    b = mw.analyze_fmap(C_raw, raw_s, raw_t)
    np.testing.assert_allclose(b.singular_values, a.singular_values, rtol=1e-10)
    raw = mw.analyze_fmap(C_raw, raw_s, raw_t, normalize=False)
    np.testing.assert_allclose(raw.singular_values, a.singular_values * np.sqrt(area_m / area_n), rtol=1e-10)


def test_as_basis_reads_mesh_objects_and_checks_them(demo):
    _, a = demo
    b = a.target_basis
    mesh = types.SimpleNamespace(eigenvalues=b.eigenvalues, eigenvectors=b.eigenvectors, mass=sp.diags(b.mass))
    assert np.array_equal(as_basis(mesh).mass, b.mass)
    mesh = types.SimpleNamespace(eigenvalues=b.eigenvalues, eigenvectors=b.eigenvectors, vertex_areas=b.mass)
    assert as_basis(mesh).k == b.k
    with pytest.raises(ValueError, match="not orthonormal under the given mass"):
        as_basis((b.eigenvalues, b.eigenvectors, 2 * b.mass))
    with pytest.raises(ValueError, match=r"call mesh.process\(k\) first"):
        as_basis(types.SimpleNamespace(eigenvalues=None, eigenvectors=None, vertex_areas=b.mass))
    with pytest.raises(ValueError, match=r"eigenvectors have shape \(642, 20\), eigenvalues \(19,\)"):
        as_basis((b.eigenvalues[:-1], b.eigenvectors, b.mass))
    with pytest.raises(TypeError, match="pyFM's TriMesh after process"):
        as_basis("basis.npz")


# -- directions --------------------------------------------------------------------------
def test_backward_direction_swaps_source_and_target(demo):
    d, a = demo
    b = mw.analyze_map(d.target, d.source, d.map, k=20, direction="backward")
    assert b.source is d.source and b.target is d.target
    np.testing.assert_allclose(b.singular_values, a.singular_values, rtol=1e-12)


def test_map_length_that_fits_neither_direction():
    small = datasets.icosphere(1)  # 42 vertices
    big = datasets.icosphere(2)  # 162
    with pytest.raises(ValueError, match="map has 50 entries but the source shape has 42 vertices and the target 162"):
        mw.analyze_map(small, big, np.zeros(50, int))
    with pytest.raises(ValueError, match="pass direction='backward'"):
        mw.analyze_map(small, big, np.zeros(162, int))
    with pytest.raises(ValueError, match="use direction='forward'"):
        mw.analyze_map(small, big, np.zeros(42, int), direction="backward")
    with pytest.raises(ValueError, match="direction must be one of"):
        mw.analyze_map(small, big, np.zeros(42, int), direction="2->1")


# -- pyFM itself (a test extra) --------------------------------------------------------------
def test_with_pyfm(demo):
    pytest.importorskip("pyFM", reason="the test extra installs pyfmaps")
    from pyFM.functional import FunctionalMapping
    from pyFM.mesh import TriMesh
    from pyFM.spectral import p2p_to_FM

    d, _ = demo
    model = FunctionalMapping(TriMesh(d.source.vertices, d.source.faces), TriMesh(d.target.vertices, d.target.faces))
    model.preprocess(n_descr=20, descr_type="WKS", k_process=60, verbose=False)
    model.fit(K=(30, 30), verbose=False)
    m1, m2 = model.mesh1, model.mesh2
    p2p_21 = model.get_p2p()
    assert p2p_21.shape == (d.target.n_vertices,)
    # a pyFM TriMesh is a shape wherever one is expected
    a = mw.analyze_map(m1, m2, p2p_21, k=20, direction="backward")
    assert a.source.n_vertices == d.target.n_vertices
    # the same map converted by pyFM and by mapwidget gives the same matrix and indicators
    fm_pyfm = p2p_to_FM(p2p_21, m1.eigenvectors[:, :30], m2.eigenvectors[:, :60], A2=m2.A)
    ours = mw.functional_map(as_basis(m2).truncate(60), as_basis(m1).truncate(30), p2p_21)
    np.testing.assert_allclose(fm_pyfm, ours, atol=1e-10)
    via_pyfm = mw.analyze_fmap(fm_pyfm, m1, m2, convention="pyfm")
    via_ours = mw.analyze_fmap(ours, m2, m1)
    np.testing.assert_allclose(via_pyfm.singular_values, via_ours.singular_values, rtol=1e-10)
    np.testing.assert_allclose(via_pyfm.target_functions, via_ours.target_functions, atol=1e-10)
    # and the fitted functional map itself
    fitted = mw.analyze_fmap(model.FM_12, m1, m2, convention="pyfm", source=m1, target=m2)
    assert fitted.k == 30 and fitted.source.n_vertices == d.target.n_vertices


# -- comparing maps ----------------------------------------------------------------------
def test_compare_maps_table(demo, monkeypatch):
    d, _ = demo
    ident = np.arange(d.source.n_vertices)
    maps = {"demo": d.map, "identity": ident}
    monkeypatch.setitem(sys.modules, "pandas", None)
    rows = mw.compare_maps(d.source, d.target, maps, t_true=ident)
    assert isinstance(rows, list) and len(rows) == 2
    assert [r["name"] for r in rows] == ["demo", "identity"]
    demo_row, ident_row = rows
    assert ident_row["mean_error"] == 0.0 and ident_row["curve_auc"] == 1.0
    assert demo_row["mean_error"] > 0 and demo_row["curve_auc"] < 1.0
    assert demo_row["s_min"] < ident_row["s_min"]  # the patch's uncovered true image
    assert demo_row["median_score"] >= ident_row["median_score"]
    assert set(mw.evaluation.ROW_FIELDS) <= set(demo_row)
    without_truth = mw.compare_maps(d.source, d.target, {"demo": d.map})
    assert without_truth[0]["mean_error"] is None
    with pytest.raises(ValueError, match="map 'short': map has 641 entries"):
        mw.compare_maps(d.source, d.target, {"short": d.map[:-1]})


def test_compare_maps_gives_a_frame_with_pandas(demo):
    pd = pytest.importorskip("pandas")
    d, _ = demo
    frame = mw.compare_maps(d.source, d.target, {"a": d.map, "b": d.map})
    assert isinstance(frame, pd.DataFrame) and len(frame) == 2 and frame["name"].tolist() == ["a", "b"]


def test_compare_inspector_one_scale(demo):
    pytest.importorskip("pythreejs")
    d, _ = demo
    ins = mw.CompareInspector(d.source, d.target, {"demo": d.map, "identity": np.arange(d.source.n_vertices)}, k=15)
    for view in ("indicators", "score", "regions"):
        ins.view = view
        assert ins.status.value == ""
    ins.view = "score"
    values = ins.current_values()
    lo, hi = mw.viz.paints.score_range(np.concatenate([v[0] for v in values]))
    expected = mw.viz.colors.to_rgb(values[1][0], lo, hi, mw.viz.colors.SCORE_CMAP)
    assert np.abs(ins.source_views[1].colors.array / 255.0 - expected).max() < 0.01
    assert "median score" in ins.readouts[0].value
    with pytest.raises(ValueError, match="2 to 4 maps"):
        mw.CompareInspector(d.source, d.target, {"only": d.map})


# -- evaluating a dataset ----------------------------------------------------------------
@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    folder = tmp_path_factory.mktemp("evaluate")
    demo = datasets.demo_pair(subdivisions=3)
    demo.source.to_trimesh().export(folder / "m.off")
    demo.target.to_trimesh().export(folder / "n<img src=x onerror=alert(1)>.off")
    mw.save_map(folder / "t.txt", demo.map)
    mw.save_map(folder / "t1.txt", demo.map, base=1)
    rows = np.arange(1, demo.source.n_vertices + 1)
    np.savetxt(folder / "m.vts", rows, fmt="%d")
    np.savetxt(folder / "n.vts", rows, fmt="%d")
    (folder / "pairs.csv").write_text(
        "source,target,map,base,truth_source,truth_target\n"
        "m.off,n<img src=x onerror=alert(1)>.off,t.txt,0,m.vts,n.vts\n"
        "m.off,n<img src=x onerror=alert(1)>.off,t1.txt,1,,\n"
        "m.off,n<img src=x onerror=alert(1)>.off,missing.txt,0,,\n"
        "m.off,n<img src=x onerror=alert(1)>.off,t.txt,2,,\n"
    )
    return folder


_cli = run_cli


def test_evaluate_writes_summary_and_report(dataset):
    done = _cli("evaluate", "pairs.csv", "--output", "out", "--quiet", cwd=dataset)
    assert done.returncode == 1, done.stderr  # two rows failed, and the exit status says so
    assert "2 of 4 maps evaluated; 2 failed" in done.stdout
    with open(dataset / "out" / "summary.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["status"] for r in rows] == ["ok", "ok", "failed", "failed"]
    assert rows[0]["curve_auc"] and float(rows[0]["mean_error"]) > 0 and rows[1]["mean_error"] == ""
    # the file as the user named it, and the line
    assert rows[2]["error"] == "pairs.csv, line 4: no map file at missing.txt"
    assert rows[3]["error"] == "pairs.csv, line 5: base must be 0 or 1, got '2'"
    assert rows[0]["median_score"] == rows[1]["median_score"]  # the same map, 0- and 1-based
    page = (dataset / "out" / "report.html").read_text()
    # the curves, the thumbnails' one colour bar and 2 thumbnails
    assert "Error curves" in page and page.count("data:image/png;base64,") == 4
    assert "n&lt;img src=x onerror=alert(1)&gt;" in page and "<img src=x" not in page  # the pair, by name
    assert not list((dataset / "out").glob("*.partial"))


@pytest.fixture(scope="module")
def long_named(tmp_path_factory):
    """Five rows of one pair under long file names, with a truth whose files repeat a row."""
    folder = tmp_path_factory.mktemp("long")
    demo = datasets.demo_pair(subdivisions=2)
    long = "a_shape_from_a_dataset_whose_files_have_very_long_descriptive_names_v2_remeshed"
    demo.source.to_trimesh().export(folder / f"{long}_source.off")
    demo.target.to_trimesh().export(folder / f"{long}_target.off")
    mw.save_map(folder / f"{long}_map.txt", demo.map)
    rows = np.arange(1, demo.source.n_vertices + 1)
    np.savetxt(folder / "m.vts", np.r_[rows, 5], fmt="%d")  # vertex 5 named twice
    np.savetxt(folder / "n.vts", np.r_[rows, 5], fmt="%d")
    line = f"{long}_source.off,{long}_target.off,{long}_map.txt,0,m.vts,n.vts\n"
    (folder / "pairs.csv").write_text("source,target,map,base,truth_source,truth_target\n" + line * 5)
    return folder


def test_a_warning_that_rows_share_is_said_once_with_its_count(long_named):
    done = _cli("evaluate", "pairs.csv", "--output", "out", "--quiet", "--no-report", cwd=long_named)
    assert done.returncode == 0, done.stderr
    said = [line for line in done.stderr.splitlines() if "more than once" in line]
    assert len(said) == 1, done.stderr
    assert said[0].endswith("(in 5 rows: lines 2, 3, 4, 5, 6 of pairs.csv)"), said[0]


@pytest.mark.ui
def test_the_report_table_fits_a_1200_px_window_with_the_rank_and_verdict_in_sight(long_named):
    from playwright.sync_api import sync_playwright

    from helpers import launch_chromium, require_chromium

    require_chromium()
    done = _cli("evaluate", "pairs.csv", "--output", "report", "--quiet", cwd=long_named)
    assert done.returncode == 0, done.stderr
    with sync_playwright() as p:
        browser = launch_chromium(p)
        page = browser.new_page(viewport={"width": 1200, "height": 800})
        page.goto((long_named / "report" / "report.html").as_uri())
        page.wait_for_selector("table tr th")
        width = page.evaluate("() => document.documentElement.scrollWidth")
        headers = page.eval_on_selector_all(
            "table tr th", "els => els.map(e => [e.textContent, e.getBoundingClientRect().right])"
        )
        page.screenshot(path=str(long_named / "report.png"), full_page=False)
        browser.close()
    assert width <= 1200, width  # no sideways scroll of the page: the table scrolls in its own box
    right = dict(headers)
    # what the ranking reads and the ground truth, in sight without scrolling
    for name in ("rank", "tier", "verdict", "median score", "true mean error (√area)", "error-curve AUC"):
        assert right[name] <= 1200, (name, right[name])


def test_evaluate_refuses_a_bad_pairs_file_before_writing(dataset, tmp_path):
    (tmp_path / "bad.csv").write_text("source,map\nm.off,t.txt\n")
    done = _cli("evaluate", tmp_path / "bad.csv", "--output", tmp_path / "out", "--quiet", cwd=dataset)
    assert done.returncode == 2
    assert "bad.csv, line 1: the header lacks column(s) target; it needs source, target, map" in done.stderr
    assert not (tmp_path / "out").exists()
    done = _cli("evaluate", tmp_path / "nope.csv", "--output", tmp_path / "out", "--quiet", cwd=dataset)
    assert done.returncode == 2 and "nope.csv: no such pairs file" in done.stderr
    (tmp_path / "extra.csv").write_text("source,target,map,weight\n")
    done = _cli("evaluate", tmp_path / "extra.csv", "--output", tmp_path / "out", "--quiet", cwd=dataset)
    assert "unknown column(s) weight" in done.stderr


def test_evaluate_in_parallel_and_on_dask_gives_the_same_rows(dataset):
    distributed = pytest.importorskip("distributed", reason="the test extra installs distributed")
    local, _ = mw.evaluate(dataset / "pairs.csv", k=15)
    jobs, _ = mw.evaluate(dataset / "pairs.csv", k=15, n_jobs=2)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as c:
        from mapwidget import cli

        out = dataset / "dask"
        code = cli.main(
            [
                "evaluate",
                str(dataset / "pairs.csv"),
                "-o",
                str(out),
                "--k",
                "15",
                "--quiet",
                "--no-report",
                "--scheduler",
                c.scheduler_address,
            ]
        )
    assert code == 1
    with open(out / "summary.csv") as fh:
        remote = list(csv.DictReader(fh))
    for a, b, r in zip(local, jobs, remote):
        assert a["status"] == b["status"] == r["status"]
        if a["status"] == "ok":
            assert a["median_score"] == pytest.approx(b["median_score"], rel=1e-9)
            assert float(r["median_score"]) == pytest.approx(a["median_score"], rel=1e-9)


# -- exports ---------------------------------------------------------------------------------
def test_save_ply_round_trip(demo, tmp_path):
    trimesh = pytest.importorskip("trimesh")
    d, a = demo
    w = a.target_functions[:, 0]
    mw.save_ply(tmp_path / "w.ply", d.target, w, cmap="viridis", color_range=(-1, 1))
    m = trimesh.load(tmp_path / "w.ply", process=False)
    np.testing.assert_allclose(m.vertices, d.target.vertices, atol=1e-6)
    assert np.array_equal(m.faces, d.target.faces)
    quality = m.metadata["_ply_raw"]["vertex"]["data"]["quality"]
    np.testing.assert_allclose(quality, w, rtol=1e-6)
    expected = np.rint(mw.viz.colors.to_rgb(w, -1, 1, "viridis") * 255)
    assert np.abs(m.visual.vertex_colors[:, :3] - expected).max() <= 1
    with pytest.raises(ValueError, match="values have shape"):
        mw.save_ply(tmp_path / "x.ply", d.target, w[:-1])
    with pytest.raises(ValueError, match="color_range must be"):
        mw.save_ply(tmp_path / "x.ply", d.target, w, color_range=(1, 1))
    with pytest.raises(ValueError, match="does not exist"):
        mw.save_ply(tmp_path / "no" / "x.ply", d.target, w)


def test_save_npz_holds_every_array(demo, tmp_path):
    d, _ = demo
    diag = mw.diagnose_map(d.source, d.target, d.map)
    mw.save_npz(tmp_path / "d.npz", diag)
    with np.load(tmp_path / "d.npz") as z:
        assert np.array_equal(z["score"], diag.score) and np.array_equal(z["region_labels"], diag.region_labels)
        for i, region in enumerate(diag.regions):
            assert np.array_equal(z[f"region_{i}_image"], region.image)
        assert z["target_functions"].shape == (d.target.n_vertices, diag.analysis.k)
        assert "component_distortion" in z.files and '"flipped": false' in str(z["metadata"])
    mw.save_npz(tmp_path / "a.npz", diag.analysis, r=2)
    with np.load(tmp_path / "a.npz") as z:
        assert z["indicator_positions"].tolist() == [0, 1, diag.analysis.k - 2, diag.analysis.k - 1]


def test_to_polyscope(demo, monkeypatch):
    d, _ = demo
    diag = mw.diagnose_map(d.source, d.target, d.map)
    monkeypatch.setitem(sys.modules, "polyscope", None)
    with pytest.raises(ImportError, match=r"pip install 'mapwidget-shapes\[polyscope\]'"):
        mw.to_polyscope(diag)
    registered = []

    class Mesh:
        def __init__(self, name):
            self.name = name

        def add_scalar_quantity(self, label, values, **kw):
            registered.append((self.name, "scalar", label, np.asarray(values).shape))

        def add_color_quantity(self, label, values, **kw):
            registered.append((self.name, "color", label, np.asarray(values).shape))

    fake = types.SimpleNamespace(init=lambda: None, register_surface_mesh=lambda name, v, f: Mesh(name))
    monkeypatch.setitem(sys.modules, "polyscope", fake)
    meshes = mw.to_polyscope(diag, r=2)
    assert set(meshes) == {"source", "target"}
    labels = [label for _, _, label, _ in registered]
    assert sum(label.startswith("stretch") for label in labels) == 4  # 2 functions x 2 shapes
    assert "diagnosis score" in labels and "regions" in labels and "regions (images)" in labels
    assert all(shape[0] in (d.source.n_vertices, d.target.n_vertices) for *_, shape in registered)


def test_parallel_calls_reports_each_result_in_order():
    from mapwidget.parallel import parallel_calls

    seen = []
    out = parallel_calls(pow, [(2, i) for i in range(6)], 2, on_result=lambda: seen.append(1))
    assert out == [2**i for i in range(6)] and len(seen) == 6
    seen.clear()
    assert parallel_calls(pow, [(3, 2)], 1, on_result=lambda: seen.append(1)) == [9] and seen == [1]


def test_mesh_objects_of_other_libraries_are_shapes(demo):
    # geomfum's and pyFM's meshes: read by vertices, faces and name, never imported
    d, _ = demo
    mesh = types.SimpleNamespace(vertices=d.source.vertices, faces=d.source.faces, name="gorilla")
    shape = mw.as_shape(mesh)
    assert shape.name == "gorilla" and shape.n_vertices == d.source.n_vertices
    a = mw.analyze_map(mesh, d.target, d.map, k=10)
    assert a.source.name == "gorilla"
