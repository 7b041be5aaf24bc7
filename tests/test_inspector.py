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
    ins.end = "stretch"
    ins.index = 1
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
    ins.index = 2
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
    ins.end = "shrink"
    ins.index = 1
    assert ins.selected_index == ins.analysis.k - 1
    ins.k = 10
    assert ins.analysis.k == 10 and ins.index_slider.max == 10 and ins.k_slider.value == 10
    # the numbers analyze_map gives at that scale: the default source basis for k = 10, cut from the one solved
    direct = mw.analyze_map(d.source, d.target, d.map, k=10)
    assert ins.analysis.k_source == direct.k_source == 100
    np.testing.assert_allclose(ins.analysis.singular_values, direct.singular_values, rtol=1e-8)
    ins.k = 20
    ins.end = "stretch"


def test_rapid_moves_end_in_the_last_state(demo):
    _, ins = demo
    for v in list(range(1, 20)) * 2 + [7]:
        ins.index_slider.value = v  # as the front end would
    assert ins.index == 7
    w_m, w_n = ins.current_values()
    expected = ins.analysis.target_functions[:, 6]
    np.testing.assert_allclose(w_n, expected)


def test_callback_error_is_shown_and_widget_stays_usable(demo, monkeypatch):
    _, ins = demo

    def boom(*args, **kwargs):
        raise RuntimeError("planted failure")

    monkeypatch.setattr(type(ins), "picture", lambda self: boom())  # what every redraw asks
    ins.index = 3
    assert "planted failure" in ins.status.value
    monkeypatch.undo()
    ins.index = 4
    assert ins.status.value == ""


def test_global_view_and_picking(demo):
    d, ins = demo
    ins.global_view = True
    src = ins.source_view.colors.array
    np.testing.assert_allclose(src, ins.target_view.colors.array[d.map])
    ins.global_view = False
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
    assert ins2.analysis.k == 12 and ins2.k_slider.max == 12 and ins2.max_k == 12
    with pytest.raises(TypeError, match="needs the target shape and the map"):
        mw.MapInspector(d.source)


def test_measure_change_resolves_bases(demo):
    d, ins = demo
    before = ins.analysis.singular_values.copy()
    ins.measure_menu.value = "hks"
    assert ins.status.value == "" and ins.measure == "hks"
    assert ins.full.measure == ("hks", "hks") and ins.analysis.spec == mw.SpectralSpec("hks")
    assert not np.allclose(ins.analysis.singular_values, before)
    ins.measure = "area"
    np.testing.assert_allclose(ins.analysis.singular_values, before, atol=1e-10)


def test_cameras_are_linked_and_can_be_unlinked(demo):
    _, ins = demo
    a, b = ins.source_view.camera, ins.target_view.camera
    assert ins.linked and ins.link_box.value
    a.position = (0.0, 0.5, 3.0)  # as the front end reports after a rotation
    assert tuple(b.position) == (0.0, 0.5, 3.0)
    b.quaternion = (0.0, 0.1, 0.0, 0.995)
    assert tuple(a.quaternion) == (0.0, 0.1, 0.0, 0.995)
    ins.link_box.value = False
    assert not ins.linked
    a.position = (1.0, 0.0, 3.0)
    assert tuple(b.position) == (0.0, 0.5, 3.0)
    ins.linked = True  # relinking starts from the source's pose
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
    assert ins.map_index == 2 and ins.selected_map == 2
    assert ins.source_box.children == (ins.source_view(2).renderer,)
    assert ins.colorbar.image.layout.visibility == "visible" and "one scale" in ins.colorbar.label.value
    ins.map_index = None
    assert ins.map_menu.value == -1 and ins.selected_map == 1
    assert ins.status.value == "" and "\n" not in repr(ins)
    assert len(ins.bars.value) > 1000


def test_camera_looks_at_the_shape():
    from scipy.spatial.transform import Rotation

    from mapwidget.viz.camera import camera_position, look_at_quaternion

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
    assert list(ins.view_buttons.options) == ["indicators", "regions", "score", "texture", "error"] == list(ins.views)
    ins.view = "regions"
    assert ins.status.value == ""
    diag = ins.diagnosis
    assert diag is not None and len(diag.regions) >= 1
    colours = ins.source_view.colors.array
    first = diag.regions[0].vertices
    # region 1 vertices carry the first palette colour, outside vertices grey
    expected = (mw.viz.colors.REGION_PALETTE[0] * 255).round()
    assert np.abs(colours[first].astype(float) - expected).max() <= 1
    assert "region 1:" in ins.readout.value and "triangles reversed" in ins.readout.value
    ins.view_buttons.value = "score"
    assert ins.view == "score"
    assert ins.colorbar.image.layout.visibility == "visible" and "score" in ins.colorbar.label.value
    ins.view = "error"
    assert "true geodesic error" in ins.colorbar.label.value
    ins.view = "indicators"
    assert "w<sub>" in ins.colorbar.label.value


def test_operator_menu_switches_to_the_conformal_analysis(demo):
    d, _ = demo
    ins = mw.MapInspector(d.source, d.target, d.map, k=20, k_max=40)
    ins.operator_menu.value = "conformal"
    assert ins.status.value == "" and ins.operator == "conformal"
    assert ins.analysis.operator == "conformal" and ins.analysis.k == 20
    assert ins.k_slider.max == ins.max_k
    ins.operator = "area"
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
    ins.cmap = "cividis"  # any matplotlib colour map; the menu gains it
    assert ins.cmap_menu.value == "cividis" and ins.status.value == ""
    custom = mw.analyze_map(d.source, d.target, d.map, k=15, measure=np.ones(d.source.n_vertices))
    ins = mw.MapInspector(custom)
    assert ins.measure_menu.value == "custom"
    ins.measure_menu.value = "area"
    assert ins.analysis.spec == mw.SpectralSpec("area")
    # the analysis carries its spec, array included: the inspector can go back to it
    ins.measure_menu.value = "custom"
    assert ins.status.value == "" and ins.measure == "custom" and ins.analysis.measure == ("custom", "custom")
    np.testing.assert_allclose(ins.analysis.singular_values, custom.singular_values, rtol=1e-10)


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
        comp.view = view
        assert comp._repr_mimebundle_()["image/png"][:4] == b"\x89PNG"


# -- state is traits -------------------------------------------------------------------


def test_setting_a_trait_from_python_redraws_and_moves_its_control(demo):
    d, ins = demo
    ins.index = 1
    before = ins.source_view.colors.array.copy()
    ins.index = 4
    assert ins.index_slider.value == 4 and ins.selected_index == 3
    assert not np.array_equal(ins.source_view.colors.array, before)
    np.testing.assert_allclose(ins.current_values()[1], ins.analysis.target_functions[:, 3])
    ins.end = "shrink"
    assert ins.end_buttons.value == "shrink" and ins.selected_index == ins.analysis.k - 4
    ins.end = "stretch"
    ins.selected_vertex = 5
    assert "vertex x = 5" in ins.readout.value and ins.target_view.marker.visible
    ins.selected_vertex = None
    assert not ins.source_view.marker.visible


def test_observe_and_link_work(demo):
    import traitlets

    _, ins = demo
    seen = []
    ins.observe(lambda change: seen.append(change["new"]), names="index")
    ins.index_slider.value = 6  # a control change is a trait change
    assert seen[-1] == 6 == ins.index
    slider = ipywidgets.IntSlider(min=1, max=20)
    link = traitlets.link((slider, "value"), (ins, "index"))
    slider.value = 9
    assert ins.index == 9 and ins.index_slider.value == 9
    ins.index = 2
    assert slider.value == 2
    link.unlink()


@pytest.mark.parametrize(
    "name, value, words",
    [
        ("index", 99, "index must be in 1..20"),
        ("index", 0, "index must be in 1..20"),
        ("k", 1, "k must be in 2..40"),
        ("end", "middle", "'stretch', 'shrink'"),
        ("measure", "volume", "'area', 'barycentric', 'hks'"),
        ("operator", "cotan", "'area', 'conformal'"),
        ("cmap", "no-such-map", "matplotlib colour map name"),
        ("color_range", (1.0, 0.0), "low < high"),
        ("view", "error", "'indicators', 'regions', 'score'"),
        ("selected_vertex", 10**6, "source vertex in 0.."),
        ("landmarks", [-1], "landmarks must be source vertices"),
    ],
)
def test_a_bad_trait_value_is_one_line_and_changes_nothing(demo, name, value, words):
    import traitlets

    d, ins = demo
    ins.k = 20
    before = getattr(ins, name)
    colours = ins.source_view.colors.array.copy()
    with pytest.raises(traitlets.TraitError) as info:
        setattr(ins, name, value)
    message = str(info.value)
    assert words in message and "\n" not in message
    assert getattr(ins, name) == before
    np.testing.assert_array_equal(ins.source_view.colors.array, colours)


def test_a_bad_value_from_a_control_is_shown_and_the_control_goes_back(demo):
    _, ins = demo
    ins.k = 20
    ins.index = 3
    ins.k_slider.max = 200  # as a stale front end could send
    ins.k_slider.value = 150
    assert "k must be in 2..40" in ins.status.value
    assert ins.k == 20 and ins.k_slider.value == 20
    ins.k_slider.max = ins.max_k
    ins.index = 4
    assert ins.status.value == ""


def test_a_scale_change_clamps_the_index_and_draws_once(demo, monkeypatch):
    _, ins = demo
    ins.k = 20
    ins.index = 18
    draws = []
    original = type(ins).picture
    monkeypatch.setattr(type(ins), "picture", lambda self: (draws.append(1), original(self))[1])
    ins.k = 10
    assert ins.index == 10 and ins.index_slider.value == 10 and ins.index_slider.max == 10
    assert draws == [1]
    ins.k = 20


def test_observers_update_only_what_changed(demo, monkeypatch):
    d, ins = demo
    ins.index = 2
    sent = Sent(monkeypatch)
    ins.selected_vertex = 11  # a pick moves markers and the readout, no colours
    assert not (sent.widgets() & {id(ins.source_view.colors), id(ins.target_view.colors)})
    plot = ins.sv_image.value
    ins.cmap = "viridis"  # a colour map recolours but does not redraw the singular-value plot
    assert ins.sv_image.value is plot
    assert ins.source_view.colors in [w for w, _, _ in sent.messages]
    ins.cmap = "RdBu_r"
    ins.selected_vertex = None


def test_color_range_fixes_the_shared_scale(demo):
    d, ins = demo
    ins.index = 1
    ins.color_range = (-0.5, 0.5)
    w_m, w_n = ins.current_values()
    expected = mw.viz.colors.to_rgb(w_n, -0.5, 0.5, ins.cmap)
    assert np.abs(ins.target_view.colors.array / 255.0 - expected).max() < 0.01
    assert "fixed range" in ins.colorbar.label.value and "-0.5" in ins.colorbar.low.value
    ins.color_range = None
    lo, hi = mw.viz.colors.shared_range(w_m, w_n)
    assert f"{hi:.3g}" in ins.colorbar.high.value and "fixed" not in ins.colorbar.label.value


def test_landmarks_wireframe_and_lines(demo):
    d, ins = demo
    ins.landmarks = [3, 40]
    assert ins.source_view.points.visible and ins.target_view.points.visible
    pos = ins.target_view.points.geometry.attributes["position"].array
    np.testing.assert_allclose(pos, ins.target_view.positions[d.map[[3, 40]]])
    src_col = ins.source_view.points.geometry.attributes["color"].array
    np.testing.assert_array_equal(src_col, ins.target_view.points.geometry.attributes["color"].array)
    assert len({tuple(c) for c in src_col}) == 2  # one colour per pair
    ins.selected_vertex = 7
    ins.add_landmark_button.click()
    assert ins.landmarks == [3, 40, 7]
    ins.clear_landmarks_button.click()
    assert ins.landmarks == [] and not ins.source_view.points.visible
    ins.wireframe_box.value = True
    assert ins.wireframe and ins.source_view.wireframe.visible and ins.target_view.wireframe.visible
    ins.wireframe = False
    assert not ins.target_view.wireframe.visible
    ins.selected_vertex = None


def test_the_picture_shows_the_marked_points_and_lines(demo):
    import io

    from PIL import Image

    d, ins = demo
    ins.landmarks = []
    ins.lines = False
    plain = np.asarray(Image.open(io.BytesIO(ins.snapshot_png())).convert("RGB"), dtype=float)
    ins.landmarks = [3, 40, 200]
    ins.lines = True
    marked = np.asarray(Image.open(io.BytesIO(ins.snapshot_png())).convert("RGB"), dtype=float)
    assert plain.shape == marked.shape
    assert (np.abs(plain - marked).sum(2) > 60).mean() > 0.001
    ins.landmarks = []
    ins.lines = False


def test_collection_and_compare_state_is_traits(demo):
    import traitlets

    d, _ = demo
    coll = mw.CollectionInspector([d.source, d.target], d.target, [d.map, np.arange(d.target.n_vertices)], k=10)
    coll.function = 3
    assert coll.function_slider.value == 3 and "w<sub>3</sub>" in coll.readout.value
    with pytest.raises(traitlets.TraitError, match="function must be in 1..10"):
        coll.function = 11
    with pytest.raises(traitlets.TraitError, match="map_index must be None"):
        coll.map_index = 5
    coll.color_range = (-2.0, 2.0)
    assert "fixed range" in coll.colorbar.label.value
    comp = mw.CompareInspector(d.source, d.target, {"a": d.map, "b": np.arange(d.source.n_vertices)}, k=10)
    comp.view_buttons.value = "score"
    assert comp.view == "score"
    comp.index = 4
    assert comp.index_slider.value == 4
    with pytest.raises(traitlets.TraitError, match="'indicators', 'regions', 'score', 'texture'"):
        comp.view = "error"
    assert comp.view == "score"


def test_names_are_text_in_the_widget_and_the_picture(demo):
    import matplotlib.pyplot as plt

    from mapwidget.shape import Shape

    d, _ = demo
    payload = "<img src=x onerror=alert(1)> costs $5 and $x$"
    source = Shape(d.source.vertices, d.source.faces, name=payload)
    ins = mw.MapInspector(source, d.target, d.map, k=10, k_max=20)
    titles = ins.children[0].children[0].value
    assert "&lt;img src=x onerror=alert(1)&gt;" in titles and "<img" not in titles
    fig = ins._snapshot_figure()
    try:
        shown = [ax.title.get_text() for ax in fig.axes]
        # matplotlib draws text, never markup; "$" is escaped so that it is not mathtext
        assert any(t.startswith("source M (<img src=x onerror=alert(1)> costs \\$5 and \\$x\\$)") for t in shown)
        fig.canvas.draw()  # renders without a mathtext error
    finally:
        plt.close(fig)


def test_the_documented_traits_example_runs_as_documented():
    import re
    from pathlib import Path

    import traitlets

    page = (Path(__file__).resolve().parent.parent / "docs" / "getting-started.md").read_text()
    block = next(b for b in re.findall(r"```python\n(.*?)```", page, re.S) if "ins.k = 10" in b)
    demo = datasets.demo_pair(subdivisions=2)
    env = {"mw": mw, "demo": demo}
    seen = []
    env["print"] = seen.append
    for line in block.splitlines():
        code, _, comment = line.partition("#")
        if comment.strip().startswith("TraitError:"):
            with pytest.raises(traitlets.TraitError) as info:
                exec(code, env)
            assert str(info.value) == comment.strip()[len("TraitError:") :].strip()
        elif code.strip():
            exec(code, env)
    ins = env["ins"]
    assert (ins.k, ins.end, ins.index, ins.selected_vertex, ins.landmarks) == (10, "shrink", 1, 3, [3, 40])
    assert ins.color_range == (-2.0, 2.0) and ins.k_slider.value == 10
    assert seen == []  # the refused value changed nothing, so the observer saw nothing


def test_scale_and_index_change_together_under_hold(demo):
    _, ins = demo
    ins.k = 10
    with ins.hold_trait_notifications():
        ins.k = 30
        ins.index = 25  # beyond the old k, within the new one
    assert (ins.k, ins.index, ins.analysis.k, ins.index_slider.value) == (30, 25, 30, 25)
    ins.k = 10
    with ins.hold_trait_notifications():  # the other order: the index is notified first
        ins.index = 10
        ins.index = 28
        ins.k = 30
    assert (ins.index, ins.index_slider.value, ins.index_slider.max) == (28, 28, 30)
    ins.k, ins.index = 20, 1


# -- up: a setting with a control (#32) ----------------------------------------------------------
def test_up_is_a_trait_with_a_menu_that_restands_both_shapes(monkeypatch):
    d = datasets.demo_pair(subdivisions=3)
    ins = mw.MapInspector(d.source, d.target, d.map, k=6, k_max=10)
    assert ins.up == "auto" and ins.up_menu.value == "auto" and ins.frames.up == "+y"
    assert list(ins.up_menu.options) == ["auto", "+x", "-x", "+y", "-y", "+z", "-z"]
    before = ins.source_view.positions.copy(), ins.target_view.positions.copy()
    changes = []
    ins.observe(lambda change: changes.append(change["new"]), names="up")
    sent = Sent(monkeypatch)
    ins.up_menu.value = "-y"  # the user turns the source upside down in the menu
    assert ins.up == "-y" and changes == ["-y"] and ins.frames.up == "-y"
    from mapwidget.viz.camera import unit_frame

    # the positions are sent again, and the target follows the source through the map
    np.testing.assert_allclose(ins.source_view._position.array, unit_frame(d.source.vertices, "-y"))
    np.testing.assert_allclose(ins.source_view.positions[:, 1], -before[0][:, 1], atol=1e-6)
    np.testing.assert_allclose(ins.target_view.positions[:, 1], -before[1][:, 1], atol=1e-6)
    assert id(ins.source_view._position) in sent.widgets() and id(ins.target_view._position) in sent.widgets()
    ins.up = "auto"  # set in code: the menu follows
    assert ins.up_menu.value == "auto"
    np.testing.assert_allclose(ins.source_view.positions, before[0])


def test_up_takes_a_direction_which_the_menu_shows_as_custom():
    from scipy.spatial.transform import Rotation
    from traitlets import TraitError

    d = datasets.demo_pair(subdivisions=3)
    Q = Rotation.from_euler("xyz", [40, -25, 60], degrees=True).as_matrix()
    turned = mw.Shape(d.source.vertices @ Q.T, d.source.faces)  # a scan saved in another pose
    up = tuple(Q @ [0.0, 1.0, 0.0])
    ins = mw.MapInspector(turned, d.target, d.map, k=6, k_max=10, up=up)
    assert ins.up == pytest.approx(up) and ins.up_menu.value == "custom"
    np.testing.assert_allclose(ins.frames[0] @ up, [0.0, 1.0, 0.0], atol=1e-12)
    assert ins.frames.notes == ()
    ins.up_menu.value = "+z"
    ins.up_menu.value = "custom"  # back to the direction set in code
    assert ins.up == pytest.approx(up)
    with pytest.raises(TraitError, match="up must be 'auto', one of"):
        ins.up = "north"
    assert ins.up == pytest.approx(up)


def test_the_inspector_shows_what_the_frames_need_said():
    sphere = datasets.icosphere(3)
    ins = mw.MapInspector(sphere, sphere, np.arange(sphere.n_vertices), k=6, k_max=10)
    assert "up guessed from the file&#x27;s axes; set up=" in ins.note.value
    ins.up = "+y"  # set: no longer a guess
    assert ins.note.value == ""


def test_the_default_up_comes_from_the_configuration(monkeypatch):
    d = datasets.demo_pair(subdivisions=3)
    monkeypatch.setenv("MAPWIDGET_UP", "+z")
    assert mw.MapInspector(d.source, d.target, d.map, k=6, k_max=10).up == "+z"
    with mw.config_context(up="-y"):
        ins = mw.MapInspector(d.source, d.target, d.map, k=6, k_max=10)
    assert ins.up == "-y" and ins.frames.up == "-y"


def test_compare_and_collection_inspectors_have_up_too():
    d = datasets.demo_pair(subdivisions=2)
    comp = mw.CompareInspector(d.source, d.target, {"a": d.map, "b": d.map}, k=6)
    before = comp.source_views[1].positions.copy()
    comp.up_menu.value = "-y"
    assert comp.up == "-y" and all(f.up == "-y" for f in comp.frames)
    np.testing.assert_allclose(comp.source_views[1].positions[:, 1], -before[:, 1], atol=1e-6)
    ident = np.arange(d.target.n_vertices)
    coll = mw.CollectionInspector([d.source, d.target], d.target, [d.map, ident], k=6)
    before = coll.target_view.positions.copy()
    coll.up = "-y"  # the collection's target is the anchor
    assert coll.up_menu.value == "-y" and coll.frames(0).up == "-y"
    np.testing.assert_allclose(coll.target_view.positions[:, 1], -before[:, 1], atol=1e-6)
