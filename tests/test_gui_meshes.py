"""The GUI on one's own meshes and scenes, for real (an X display, pytest-qt): mesh files made into scenes,
lights dragged and edited, meshes added, scenes saved and reloaded, every view a tab, the Help menu.

Each test compares what the window shows or computes with something made independently: the scene file
loaded by the library (``load_scene`` + ``scene_field``, or ``lbviz field`` itself), the mesh as PyVista
reads it, the README read here, the command line's own parser.  Without a display these tests are
skipped (a Qt window with no display would abort the whole pytest process).
"""

import argparse
import os
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest

if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
    pytest.skip("the GUI tests need a display: run them under xvfb-run (make test does)", allow_module_level=True)

pytest.importorskip("pytestqt")
from PySide6 import QtCore, QtGui, QtWidgets  # noqa: E402

from lightbuffer_viz.fields import scene_field, state_area_shares  # noqa: E402
from lightbuffer_viz.scene.loader import load_scene  # noqa: E402
from lightbuffer_viz.scene.variants import aim_point  # noqa: E402
from lightbuffer_viz.viz.common import STATES  # noqa: E402
from tests.test_gui import (PAPER, RUN_TIMEOUT_MS, SPHERE, colour_share, grab, open_and_wait,  # noqa: E402,F401
                            settle, window)

DATA = Path(__file__).resolve().parents[1] / "data"
#: where the tests leave the screenshots they take (for looking at), if set
SHOTS = os.environ.get("LBVIZ_GUI_SHOTS")


def shoot(widget, name):
    if SHOTS:
        Path(SHOTS).mkdir(parents=True, exist_ok=True)
        widget.grab().save(str(Path(SHOTS) / f"{name}.png"))


def write_meshes(folder):
    """Three offline meshes in three formats (PyVista's own primitives), z up."""
    import pyvista as pv

    folder.mkdir(parents=True, exist_ok=True)
    meshes = {"ball.stl": pv.Sphere(radius=0.5, center=(1.0, 2.0, 3.0), theta_resolution=24, phi_resolution=16),
              "cone.ply": pv.Cone(center=(0.0, 0.0, 0.6), direction=(0.0, 0.0, 1.0), height=1.2, radius=0.4,
                                  resolution=24).triangulate(),
              "torus.vtp": pv.ParametricTorus(ringradius=1.0, crosssectionradius=0.3, u_res=36, v_res=18,
                                              w_res=2).triangulate()}
    for name, mesh in meshes.items():
        mesh.save(folder / name)
    return {name: folder / name for name in meshes}


def fields_equal(a, b, n_lights):
    return (np.array_equal(a.points, b.points) and np.array_equal(a.regular_faces, b.regular_faces)
            and all(np.array_equal(a.point_data[f"occlusion_{k}"], b.point_data[f"occlusion_{k}"])
                    for k in range(n_lights)))


def wait_computed(qtbot, win, action):
    with qtbot.waitSignal(win.computed, timeout=RUN_TIMEOUT_MS):
        action()


# ------------------------------------------------------------------ own meshes
@pytest.mark.parametrize("name", ["ball.stl", "cone.ply", "torus.vtp"])
def test_a_mesh_file_opens_as_a_scene_runs_and_shows(qtbot, window, tmp_path, name):
    import pyvista as pv

    from lightbuffer_viz.scene.writer import scene_for_mesh

    path = write_meshes(tmp_path)[name]
    open_and_wait(qtbot, window, path)
    scene = window.results.scene
    assert window.mesh_path == str(path) and path.name in window.scene_label.text()
    ground, obj = scene.meshes
    # the mesh is the file's surface as PyVista reads it; the ground lies just under it
    surface = pv.read(path).extract_surface(algorithm=None).triangulate()
    assert np.array_equal(obj.vertices, np.asarray(surface.points, float))
    lo, hi = obj.bounds()
    assert ground.bounds()[1][2] < lo[2] and np.all(ground.bounds()[0][:2] < lo[:2])
    assert scene.lights[0].center[2] > hi[2] and scene.camera is not None
    # what the window computed is the library's field of the scene the command line would make of the file
    ref, _ = scene_field(scene_for_mesh(path), window.results.settings.lb_resolution)
    assert fields_equal(window.results.field, ref, 1)
    lit, pen, umb = state_area_shares(window.results.field, 0)
    assert pen > 0.002 and umb > 0.0  # a shadow with a penumbra
    settle(qtbot)
    img = grab(window.tabs.currentWidget())
    shoot(window, f"mesh_{path.suffix[1:]}")
    assert img.reshape(-1, 3).std(axis=0).max() > 10
    for _, state, colour in STATES:
        assert colour_share(img, colour, tol=30) > 0.0005, state


def test_ground_toggle_and_the_open_dialog_offers_meshes(qtbot, window, tmp_path, monkeypatch):
    path = write_meshes(tmp_path)["cone.ply"]
    seen = {}

    def ask(parent, caption, folder, filters):
        seen["filters"] = filters
        return str(path), ""
    monkeypatch.setattr(QtWidgets.QFileDialog, "getOpenFileName", ask)
    wait_computed(qtbot, window, window.open_action.trigger)
    first = seen["filters"].split(";;")[0]
    for pattern in ("*.toml", "*.stl", "*.ply", "*.obj", "*.vtp", "*.vtk"):
        assert pattern in first, pattern
    assert len(window.base_scene.meshes) == 2 and window.ground_action.isChecked()
    wait_computed(qtbot, window, lambda: window.ground_action.setChecked(False))
    assert [m.name for m in window.results.scene.meshes] == ["cone"]
    wait_computed(qtbot, window, lambda: window.ground_action.setChecked(True))
    assert [m.name for m in window.results.scene.meshes] == ["ground", "cone"]


def test_a_bad_mesh_file_gives_one_clear_message(qtbot, window, tmp_path):
    open_and_wait(qtbot, window, SPHERE)
    good = window.base_scene
    junk = tmp_path / "junk.stl"
    junk.write_bytes(b"\x00\x01not a mesh at all")
    assert not window.open_scene(junk)
    text = window.error_box.text()
    assert window.error_box.isVisible() and text.startswith(str(junk)) and text.count("junk.stl") == 1
    assert "cannot read it as a mesh" in text and "Traceback" not in text and "UTF-8" not in text
    assert window.base_scene is good


def test_add_mesh_places_it_as_a_scene_file_would(qtbot, window, tmp_path):
    path = write_meshes(tmp_path / "meshes")["cone.ply"]
    open_and_wait(qtbot, window, SPHERE)
    wait_computed(qtbot, window, lambda: window.add_mesh(path, translate=(2.5, -1.0, 0.0), rotate_deg=(0, 0, 30),
                                                         scale=1.5))
    scene = window.results.scene
    assert [m.name for m in scene.meshes] == ["ground", "sphere", "cone"]
    text = SPHERE.read_text() + f"""
[[meshes]]
name = "cone"
file = "{path}"
scale = 1.5
rotate_deg = [0, 0, 30]
translate = [2.5, -1.0, 0.0]
"""
    hand = tmp_path / "by_hand.toml"
    hand.write_text(text)
    ref = load_scene(hand)
    assert np.array_equal(ref.meshes[2].vertices, scene.meshes[2].vertices)
    field, _ = scene_field(ref, window.results.settings.lb_resolution)
    assert fields_equal(window.results.field, field, 1)


# ------------------------------------------------------------------ lights
def _display_xy(plotter, subplot, point):
    from tests.test_gui import _display_xy as xy

    return xy(plotter, subplot, point)


def _drag(qtbot, widget, start, end, steps=12):
    """A left-button drag on a VTK widget from ``start`` to ``end`` (QPoints), as a user's mouse does it."""
    qtbot.mousePress(widget, QtCore.Qt.MouseButton.LeftButton, pos=start)
    for i in range(1, steps + 1):
        f = i / steps
        pt = QtCore.QPointF(start.x() + f * (end.x() - start.x()), start.y() + f * (end.y() - start.y()))
        ev = QtGui.QMouseEvent(QtCore.QEvent.Type.MouseMove, pt, widget.mapToGlobal(pt),
                               QtCore.Qt.MouseButton.NoButton, QtCore.Qt.MouseButton.LeftButton,
                               QtCore.Qt.KeyboardModifier.NoModifier)
        QtWidgets.QApplication.sendEvent(widget, ev)
        QtWidgets.QApplication.processEvents()
    qtbot.mouseRelease(widget, QtCore.Qt.MouseButton.LeftButton, pos=end)


def _sphere_with(tmp_path, center=None, aim=None, name="moved.toml"):
    """The shipped sphere scene with its light's centre (and aim) replaced: the light moved in the file."""
    text = SPHERE.read_text()
    line = "center = [-3.4414586181062754, -5.96078117870585, 11.079824531467901]\n"
    assert line in text
    new = line if center is None else f"center = [{', '.join(repr(float(x)) for x in center)}]\n"
    if aim is not None:
        new += f"aim = [{', '.join(repr(float(x)) for x in aim)}]\n"
    out = tmp_path / name
    out.write_text(text.replace(line, new))
    return out


def test_dragging_the_light_moves_it_as_the_scene_file_would(qtbot, window, tmp_path):
    import vtk

    open_and_wait(qtbot, window, SPHERE)
    settle(qtbot)
    before = window.results
    occ0 = np.asarray(before.field.point_data["occlusion_0"]).copy()
    tab = window.view_tabs["classification"]
    handle = window.light_widgets["center"]
    c0 = np.array(handle.GetCenter())
    assert np.array_equal(c0, before.scene.lights[0].center)
    # a mouse drag of the orange ball in the overview (subplot (0, 1))
    start = _display_xy(tab.plotter, (0, 1), c0)
    end = QtCore.QPoint(start.x() + 45, start.y() + 30)
    with qtbot.waitSignal(window.computed, timeout=RUN_TIMEOUT_MS):
        _drag(qtbot, tab.plotter.interactor, start, end)
    moved = window.results.scene.lights[0]
    c1 = np.array(moved.center)
    assert np.linalg.norm(c1 - c0) > 0.05 * np.linalg.norm(c0)  # the drag moved it
    assert np.array_equal(c1, np.array(handle.GetCenter()))  # to where the ball was dropped, unrounded
    assert np.allclose(window.position.value(), c1, atol=1e-3)  # and the boxes show where
    # the field is the library's for the scene file with that centre (bit for bit) and differs from before
    ref, _ = scene_field(load_scene(_sphere_with(tmp_path, c1)), window.results.settings.lb_resolution)
    assert fields_equal(window.results.field, ref, 1)
    assert not np.array_equal(np.asarray(window.results.field.point_data["occlusion_0"]), occ0)
    # the blue ball aims it: dropped at q (as VTK reports the end of a drag), the light looks at q
    settle(qtbot)
    aim = window.light_widgets["aim"]
    q = np.array(aim.GetCenter()) + np.array([0.75, -0.5, 0.0])
    aim.SetCenter(*q)
    with qtbot.waitSignal(window.computed, timeout=RUN_TIMEOUT_MS):
        aim.InvokeEvent(vtk.vtkCommand.EndInteractionEvent)
    assert np.array_equal(aim_point(window.results.scene.lights[0]), q)
    aimed = load_scene(_sphere_with(tmp_path, c1, q, "aimed.toml"))
    ref, _ = scene_field(aimed, window.results.settings.lb_resolution)
    assert fields_equal(window.results.field, ref, 1)
    # typing a coordinate moves it too (that coordinate only)
    with qtbot.waitSignal(window.computed, timeout=RUN_TIMEOUT_MS):
        window.position.boxes[2].setValue(9.5)
    c2 = window.results.scene.lights[0].center
    assert c2[2] == 9.5 and c2[0] == c1[0] and c2[1] == c1[1]


def test_every_shape_has_its_sizes(qtbot, window, tmp_path):
    from lightbuffer_viz.scene.writer import light_differences

    lamp = DATA / "scenes" / "lamp_in_room.toml"
    open_and_wait(qtbot, window, lamp)
    form = window.light_form
    assert form.isRowVisible(window.width_box) and form.isRowVisible(window.height_box)
    assert not form.isRowVisible(window.radius) and not form.isRowVisible(window.scale_box)
    assert window.width_box.value() == pytest.approx(0.8) and window.height_box.value() == pytest.approx(0.4)
    with qtbot.waitSignal(window.computed, timeout=RUN_TIMEOUT_MS):
        window.width_box.setValue(1.25)
        window.height_box.setValue(0.3)
    edited = tmp_path / "lamp.toml"
    text = lamp.read_text()
    assert "width = 0.8" in text and "height = 0.4" in text
    edited.write_text(text.replace("width = 0.8", "width = 1.25").replace("height = 0.4", "height = 0.3"))
    assert light_differences(window.results.scene.lights[0], load_scene(edited).lights[0]) == []
    # a polygon light: its scale
    poly = tmp_path / "poly.toml"
    body = """[[meshes]]
name = "ground"
primitive = "plane"
size = [6.0, 6.0]
[[meshes]]
name = "box"
primitive = "box"
center = [0.0, 0.0, 0.6]
size = [0.8, 0.8, 0.8]
[[lights]]
name = "tri"
shape = "polygon"
center = [1.0, -1.5, 6.0]
vertices = VERTICES
luxels = 12
"""
    verts = np.array([[-0.5, -0.4], [0.6, -0.3], [0.1, 0.7]])
    poly.write_text(body.replace("VERTICES", str(verts.tolist())))
    open_and_wait(qtbot, window, poly)
    assert form.isRowVisible(window.scale_box) and not form.isRowVisible(window.width_box)
    with qtbot.waitSignal(window.computed, timeout=RUN_TIMEOUT_MS):
        window.scale_box.setValue(1.5)
    poly2 = tmp_path / "poly2.toml"
    poly2.write_text(body.replace("VERTICES", str((verts * 1.5).tolist())))
    assert light_differences(window.results.scene.lights[0], load_scene(poly2).lights[0]) == []
    # the paper's mask lights: the radius (their equal-area radius)
    open_and_wait(qtbot, window, PAPER)
    assert form.isRowVisible(window.radius) and not form.isRowVisible(window.width_box)
    with qtbot.waitSignal(window.computed, timeout=RUN_TIMEOUT_MS):
        window.radius.setValue(0.75)
    assert window.results.scene.lights[0].radius == pytest.approx(0.75)


def test_add_rename_remove_lights(qtbot, window):
    open_and_wait(qtbot, window, SPHERE)
    wait_computed(qtbot, window, window.add_light_button.click)
    scene = window.results.scene
    assert len(scene.lights) == 2 and window.light_combo.count() == 2 and window.light_combo.currentIndex() == 1
    assert "occlusion_1" in window.results.field.point_data and scene.lights[1].shape == "disk"
    assert window.remove_light_button.isEnabled()
    wait_computed(qtbot, window, lambda: window.rename_light("fill"))
    assert [x.name for x in window.results.scene.lights] == ["key", "fill"]
    assert "fill" in window.light_combo.itemText(1)
    assert not window.rename_light("key") and "unique" in window.statusBar().currentMessage()
    assert window.light_name.text() == "fill"
    window.light_combo.setCurrentIndex(0)
    wait_computed(qtbot, window, window.remove_light_button.click)
    assert [x.name for x in window.results.scene.lights] == ["fill"]
    assert not window.remove_light_button.isEnabled()


# ------------------------------------------------------------------ saving
def test_a_saved_scene_reloads_to_the_same_results(qtbot, window, tmp_path, monkeypatch):
    """Edits of every kind, saved, and the saved file given to ``lbviz field`` and to the renderer: bit for bit
    what the window computed."""
    import pyvista as pv

    from lightbuffer_viz.cli import main
    from lightbuffer_viz.render import RenderSettings, render

    box = tmp_path / "meshes" / "box.stl"
    box.parent.mkdir()
    pv.Cube(center=(0.0, 0.0, 0.0), x_length=0.4, y_length=0.6, z_length=0.3).triangulate().save(box)
    open_and_wait(qtbot, window, PAPER)
    wait_computed(qtbot, window, lambda: window.move_light(center=(-5.75, 6.5, 14.5), aim=(0.125, 0.0, 0.4)))
    window.light_combo.setCurrentIndex(1)
    wait_computed(qtbot, window, lambda: window.radius.setValue(1.2))
    wait_computed(qtbot, window, lambda: window.rename_light("big"))
    wait_computed(qtbot, window, lambda: window.add_mesh(box, translate=(-1.2, 1.0, 0.15), rotate_deg=(0, 0, 25)))
    wait_computed(qtbot, window, window.add_light)
    r = window.results
    assert len(r.scene.lights) == 3 and len(r.scene.meshes) == 5
    saved = tmp_path / "saved" / "edited.toml"
    monkeypatch.setattr(QtWidgets.QFileDialog, "getSaveFileName", lambda *a, **k: (str(saved), ""))
    window.save_action.trigger()
    assert saved.is_file(), window.statusBar().currentMessage()
    tables = tomllib.loads(saved.read_text())
    assert tables["meshes"][-1]["file"] == "../meshes/box.stl"  # relative to the saved file
    assert [x["name"] for x in tables["lights"]] == ["small", "big", r.scene.lights[2].name]
    out = tmp_path / "field.vtp"
    assert main(["field", str(saved), "-o", str(out), "--no-png", "--lb", str(r.settings.lb_resolution)]) == 0
    assert fields_equal(pv.read(out), r.field, 3)
    settings = RenderSettings(sampling=r.settings.sampling, lb_resolution=r.settings.lb_resolution)
    img = render(load_scene(saved), settings)
    assert np.array_equal(img.image, r.render.image) and np.array_equal(img.occlusion, r.render.occlusion)


# ------------------------------------------------------------------ views, help
def _cli_view_names():
    """The names ``lbviz view --view`` accepts, read off the command line's own parser."""
    from lightbuffer_viz.cli import build_parser

    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    view = sub.choices["view"]
    return [*next(a for a in view._actions if "--view" in a.option_strings).choices]


def test_every_view_is_a_tab_and_gui_view_accepts_it(qtbot, window):
    from lightbuffer_viz.cli import build_parser

    names = _cli_view_names()
    assert {"anaglyph", "terminator", "wireframe"} <= set(names)
    titles = {window.tabs.widget(i).key: window.tabs.tabText(i) for i in range(window.tabs.count())}
    assert sorted(titles) == sorted(names)
    for name in names:
        assert build_parser().parse_args(["gui", "--view", name]).view == name
        assert titles[name].lower() == name  # the tab is called by the view's name
    open_and_wait(qtbot, window, SPHERE)
    for key in ("anaglyph", "terminator", "wireframe"):
        tab = window.view_tabs[key]
        window.tabs.setCurrentWidget(tab)
        qtbot.waitUntil(lambda: not tab.dirty, timeout=RUN_TIMEOUT_MS)
        settle(qtbot)
        assert not tab.message.isVisible(), tab.message.text()
        img = grab(tab)
        shoot(window, f"view_{key}")
        assert img.reshape(-1, 3).std(axis=0).max() > 10, key
    rw = window.view_tabs["anaglyph"].plotter.ren_win
    assert rw.GetStereoRender() and rw.GetStereoTypeAsString() == "Anaglyph"
    window.tabs.setCurrentWidget(window.view_tabs["anaglyph"])
    settle(qtbot)
    img = grab(window.view_tabs["anaglyph"]).astype(int)
    red = (img[..., 0] - img[..., 1:].max(axis=-1)) > 60
    cyan = (img[..., 1:].min(axis=-1) - img[..., 0]) > 60
    assert red.mean() > 1e-4 and cyan.mean() > 1e-4  # both eyes' images on screen
    faceted = window.results.faceted
    ref, _ = scene_field(window.results.scene, window.results.settings.lb_resolution, terminator="none")
    assert fields_equal(faceted, ref, 1)


def test_help_menu(qtbot, window):
    from apps.teaching import STEPS

    open_and_wait(qtbot, window, SPHERE)
    window.guide_action.trigger()
    dialog = window.help_dialog
    qtbot.waitExposed(dialog)
    guide = (Path(__file__).resolve().parents[1] / "apps" / "gui" / "guide.md").read_text()
    assert dialog.markdown == guide and guide.startswith("# The desktop window")
    assert "File" in dialog.browser.toPlainText()
    shoot(dialog, "help_guide")
    window.teach_action.trigger()
    text = window.help_dialog.markdown
    assert len(re.findall(r"^### \d+\. ", text, flags=re.M)) == len(STEPS)
    for s in STEPS:
        assert f"### {s.number}. {s.title}" in text and f"lbviz teach {s.number}" in text
    window.numbers_action.trigger()
    numbers = window.help_dialog.markdown
    status = window.status.toPlainText()
    stages = re.findall(r"^  (\S.*?)\s{2,}[\d.]+$", status, flags=re.M)
    assert len(stages) > 5
    for stage in stages:  # every timing line of the status area is explained
        name = stage.split(": ", 1)[-1].split(" (")[0]
        assert name in numbers, stage
    for word in ("px", "luxels", "penumbra", "ΔE00", "seconds", "percent"):
        assert word in numbers
    shoot(window.help_dialog, "help_numbers")
