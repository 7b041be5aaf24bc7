"""Python-side checks of MapInspector (the browser test is separate)."""

import numpy as np
import pytest

pytest.importorskip("pythreejs")

import ipywidgets

import mapwidget as mw
from mapwidget import datasets


@pytest.fixture(scope="module")
def demo():
    d = datasets.demo_pair(subdivisions=3)
    return d, mw.MapInspector(d.source, d.target, d.map, k=20, k_max=40)


class Sent:
    """Capture what widgets send to the front end."""

    def __init__(self, monkeypatch):
        self.messages = []
        orig = ipywidgets.Widget._send

        def spy(widget, msg, buffers=None):
            self.messages.append((widget, msg, buffers or []))
            return orig(widget, msg, buffers)

        monkeypatch.setattr(ipywidgets.Widget, "_send", spy)

    def nbytes(self):
        return sum(len(memoryview(b).cast("B")) for _, _, bufs in self.messages for b in bufs)

    def widgets(self):
        return {id(w) for w, _, _ in self.messages}


def test_colours_follow_the_indicator_under_one_scale(demo):
    d, ins = demo
    ins.end.value = "stretch"
    ins.index.value = 1
    w_m, w_n = ins.current_values()
    np.testing.assert_array_equal(w_m, w_n[d.map])  # same value at corresponding points
    src = ins.source_view.colors.array
    tgt = ins.target_view.colors.array
    assert src.dtype == np.uint8 and src.shape == (d.source.n_vertices, 3)
    # same colour where the map sends a source vertex
    np.testing.assert_array_equal(src, tgt[d.map])


def test_selection_change_sends_only_colour_buffers(demo, monkeypatch):
    d, ins = demo
    sent = Sent(monkeypatch)
    ins.index.value = 2
    geometry_widgets = {
        id(a)
        for v in (ins.source_view, ins.target_view)
        for name, a in v.mesh.geometry.attributes.items()
        if name != "color"
    }
    assert not (sent.widgets() & geometry_widgets)
    colour_bytes = sum(
        len(memoryview(b).cast("B"))
        for w, _, bufs in sent.messages
        for b in bufs
        if w in (ins.source_view.colors, ins.target_view.colors)
    )
    n = d.source.n_vertices + d.target.n_vertices
    assert colour_bytes == 3 * n  # normalised uint8 RGB


def test_stretch_shrink_and_scale(demo):
    d, ins = demo
    ins.end.value = "shrink"
    ins.index.value = 1
    assert ins.selected_index == ins.analysis.k - 1
    ins.k_slider.value = 10
    assert ins.analysis.k == 10 and ins.index.max == 10
    np.testing.assert_allclose(ins.analysis.singular_values, ins._full.at_scale(10).singular_values)
    ins.k_slider.value = 20
    ins.end.value = "stretch"


def test_rapid_moves_end_in_the_last_state(demo):
    _, ins = demo
    for v in list(range(1, 20)) * 2 + [7]:
        ins.index.value = v
    assert ins.index.value == 7
    w_m, w_n = ins.current_values()
    expected = ins.analysis.target_functions[:, 6]
    np.testing.assert_allclose(w_n, expected)


def test_callback_error_is_shown_and_widget_stays_usable(demo, monkeypatch):
    _, ins = demo

    def boom(*args, **kwargs):
        raise RuntimeError("planted failure")

    monkeypatch.setattr(ins.analysis, "_indicators", boom, raising=False)
    monkeypatch.setattr(type(ins), "current_values", lambda self: boom())
    ins.index.value = 3
    assert "planted failure" in ins.status.value
    monkeypatch.undo()
    ins.index.value = 4
    assert ins.status.value == ""


def test_global_view_and_picking(demo):
    d, ins = demo
    ins.global_view.value = True
    src = ins.source_view.colors.array
    np.testing.assert_allclose(src, ins.target_view.colors.array[d.map])
    ins.global_view.value = False
    view = ins.source_view
    face = 7
    corner = int(d.source.faces[face, 1])
    view.picker.faceIndex = face
    view.picker.point = tuple(float(x) for x in view.positions[corner])
    assert ins.selected_vertex == corner
    assert f"vertex x = {corner}" in ins.readout.value
    assert ins.target_view.marker.visible


def test_repr_is_one_line(demo):
    _, ins = demo
    r = repr(ins)
    assert "\n" not in r and r.startswith("<MapInspector")


def test_save_png(tmp_path, demo):
    _, ins = demo
    ins.save_png(tmp_path / "fig.png")
    assert (tmp_path / "fig.png").stat().st_size > 10_000


def test_from_files_and_from_analysis(tmp_path):
    d = datasets.demo_pair(subdivisions=2)
    for name, shape in (("m.off", d.source), ("n.off", d.target)):
        with open(tmp_path / name, "w") as fh:
            fh.write(f"OFF\n{shape.n_vertices} {shape.n_faces} 0\n")
            fh.writelines(" ".join(f"{x:.17g}" for x in p) + "\n" for p in shape.vertices)
            fh.writelines(f"3 {a} {b} {c}\n" for a, b, c in shape.faces)
    mw.save_map(tmp_path / "t.txt", d.map, base=1)
    ins = mw.MapInspector.from_files(tmp_path / "m.off", tmp_path / "n.off", tmp_path / "t.txt", base=1, k=10, k_max=20)
    np.testing.assert_array_equal(ins.analysis.map, d.map)
    a = mw.analyze_map(d.source, d.target, d.map, k=12)
    ins2 = mw.MapInspector(a)
    assert ins2.analysis.k == 12 and ins2.k_slider.max == 12
    with pytest.raises(TypeError, match="needs the target shape and the map"):
        mw.MapInspector(d.source)


def test_measure_change_resolves_bases(demo):
    d, ins = demo
    before = ins.analysis.singular_values.copy()
    ins.measure_menu.value = "hks"
    assert ins.status.value == ""
    assert ins._full.measure == ("hks", "hks")
    assert not np.allclose(ins.analysis.singular_values, before)
    ins.measure_menu.value = "area"
    np.testing.assert_allclose(ins.analysis.singular_values, before, atol=1e-10)


def test_cameras_are_linked_and_can_be_unlinked(demo):
    _, ins = demo
    a, b = ins.source_view.camera, ins.target_view.camera
    assert ins.link_cameras.value
    a.position = (0.0, 0.5, 3.0)  # as the front end reports after a rotation
    assert tuple(b.position) == (0.0, 0.5, 3.0)
    b.quaternion = (0.0, 0.1, 0.0, 0.995)
    assert tuple(a.quaternion) == (0.0, 0.1, 0.0, 0.995)
    ins.link_cameras.value = False
    a.position = (1.0, 0.0, 3.0)
    assert tuple(b.position) == (0.0, 0.5, 3.0)
    ins.link_cameras.value = True  # relinking starts from the source's pose
    assert tuple(b.position) == (1.0, 0.0, 3.0)


def test_collection_inspector_shows_the_most_distorting_map():
    shape, _ = datasets.creature(2)
    n = shape.n_vertices
    ident = np.arange(n)
    bad, _ = datasets.collapse_patch(
        shape, ident, int(np.argmax(shape.vertices[:, 0])), 0.4, int(np.argmin(shape.vertices[:, 0]))
    )
    ins = mw.CollectionInspector([shape, shape, shape], shape, [ident, bad, ident], k=10, k_source=60)
    assert ins.selected_map == 1 == ins.collection.most_distorting(0)
    view = ins.source_view(1)
    assert ins.source_box.children == (view.renderer,)
    np.testing.assert_array_equal(view.colors.array, ins.target_view.colors.array[bad])
    ins.map_menu.value = 2
    assert ins.selected_map == 2 and ins.source_box.children == (ins.source_view(2).renderer,)
    assert ins.status.value == "" and "\n" not in repr(ins)
    assert len(ins.bars.value) > 1000


def test_camera_looks_at_the_shape():
    from scipy.spatial.transform import Rotation

    from mapwidget.viz.scene import camera_position, look_at_quaternion

    pos = np.array(camera_position())
    q = look_at_quaternion(pos)
    forward = Rotation.from_quat(q).apply([0.0, 0.0, -1.0])
    np.testing.assert_allclose(forward, -pos / np.linalg.norm(pos), atol=1e-12)
    up = Rotation.from_quat(q).apply([0.0, 1.0, 0.0])
    assert up[1] > 0.9  # upright


def test_diagnosis_views(demo):
    d, _ = demo
    truth = np.arange(d.source.n_vertices)
    ins = mw.MapInspector(d.source, d.target, d.map, k=20, k_max=40, t_true=truth)
    assert list(ins.view.options) == ["indicators", "regions", "score", "error"]
    ins.view.value = "regions"
    assert ins.status.value == ""
    diag = ins.diagnosis
    assert diag is not None and len(diag.regions) >= 1
    colours = ins.source_view.colors.array
    first = diag.regions[0].vertices
    # region 1 vertices carry the first palette colour, outside vertices grey
    expected = (mw.viz.colors.REGION_PALETTE[0] * 255).round()
    assert np.abs(colours[first].astype(float) - expected).max() <= 1
    assert "region 1:" in ins.readout.value and "triangles reversed" in ins.readout.value
    ins.view.value = "score"
    assert ins.colorbar.layout.visibility == "visible" and "score" in ins.colorbar_label.value
    ins.view.value = "error"
    assert "true geodesic error" in ins.colorbar_label.value
    ins.view.value = "indicators"
    assert "w<sub>" in ins.colorbar_label.value


def test_operator_menu_switches_to_the_conformal_analysis(demo):
    d, _ = demo
    ins = mw.MapInspector(d.source, d.target, d.map, k=20, k_max=40)
    ins.operator_menu.value = "conformal"
    assert ins.status.value == ""
    assert ins.analysis.operator == "conformal" and ins.analysis.k == 20
    assert ins.k_slider.max == ins._full.max_k
    ins.operator_menu.value = "area"
    assert ins.analysis.operator == "area"


def test_inspector_rejects_a_diagnosis_of_another_map(demo):
    d, _ = demo
    other = mw.diagnose_map(d.source, d.target, np.arange(d.source.n_vertices))
    with pytest.raises(ValueError, match="diagnosis was made for another map"):
        mw.MapInspector(d.source, d.target, d.map, k=10, k_max=20, diagnosis=other)


def test_menus_follow_the_analysis_and_the_state(demo):
    d, _ = demo
    hks = mw.analyze_map(d.source, d.target, d.map, k=15, measure="hks")
    ins = mw.MapInspector(hks)
    assert ins.measure_menu.value == "hks" and "barycentric" in ins.measure_menu.options
    ins.measure_menu.value = "barycentric"
    assert ins.status.value == "" and ins.analysis.measure == ("barycentric", "barycentric")
    ins.cmap_menu.value = "viridis"
    assert ins.cmap == "viridis"  # never stale
    ins.cmap = "magma"
    assert ins.cmap_menu.value == "magma"
    custom = mw.analyze_map(d.source, d.target, d.map, k=15, measure=np.ones(d.source.n_vertices))
    ins = mw.MapInspector(custom)
    assert ins.measure_menu.value == "custom"
    ins.measure_menu.value = "area"
    ins.measure_menu.value = "custom"
    assert "pass the array" in ins.status.value


def test_display_bundle_carries_a_picture(demo):
    import matplotlib.pyplot as plt

    d, ins = demo
    open_before = plt.get_fignums()
    bundle = ins._repr_mimebundle_()
    assert bundle["image/png"][:8] == b"\x89PNG\r\n\x1a\n" and len(bundle["image/png"]) > 10_000
    assert "application/vnd.jupyter.widget-view+json" in bundle
    assert bundle["text/plain"].startswith("<MapInspector")
    assert plt.get_fignums() == open_before  # the snapshot's figure is closed, not shown again inline
    coll = mw.CollectionInspector([d.source, d.target], d.target, [d.map, np.arange(d.target.n_vertices)], k=10)
    assert coll._repr_mimebundle_()["image/png"][:4] == b"\x89PNG"
    comp = mw.CompareInspector(d.source, d.target, {"a": d.map, "b": np.arange(d.source.n_vertices)}, k=10)
    for view in comp.VIEWS:
        comp.view.value = view
        assert comp._repr_mimebundle_()["image/png"][:4] == b"\x89PNG"
