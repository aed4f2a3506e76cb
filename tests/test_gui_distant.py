"""The desktop GUI with a distant light (docs/design.md §14): the scene loads, its tabs draw or say in one message
why not (the light-buffer tab), the render tabs show the render of the sun, the light list and the Light
group show it, its direction and angular diameter are edited by elevation, azimuth and diameter (not dragged), and
*Add* offers a distant light.  Runs under an X display (xvfb-run), as tests/test_gui.py."""

import os

import numpy as np
import pytest

if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
    pytest.skip("the GUI tests need a display: run them under xvfb-run (make test does)", allow_module_level=True)

pytest.importorskip("pytestqt")

import lightbuffer_viz as lb  # noqa: E402
from tests.test_gui import RUN_TIMEOUT_MS, SPHERE, grab, open_and_wait, settle  # noqa: E402
from tests.text_layout import check_layout  # noqa: E402


@pytest.fixture
def window(qtbot):
    """The window, shown (as tests/test_gui.py's fixture)."""
    from apps.gui.window import Window

    win = Window()
    win.resize(1400, 900)
    qtbot.addWidget(win)
    win.show()
    qtbot.waitExposed(win)
    yield win
    win.close()

SUN = '''[[lights]]
name = "sun"
shape = "distant"
direction = [-0.3, -0.5, 0.8]
angular_diameter = 4.0
luxels = 8
'''


@pytest.fixture
def sun_file(tmp_path):
    """sphere_on_plane with its disk light replaced by a distant one and a small camera."""
    text = SPHERE.read_text()
    head, rest = text.split("[[lights]]", 1)
    camera = rest[rest.index("[camera]"):].replace("width = 768", "width = 256").replace("height = 768", "height = 256")
    path = tmp_path / "sun.toml"
    path.write_text(head + SUN + "\n" + camera)
    return path


def test_a_distant_light_scene_loads_and_its_tabs_draw_or_say_why(qtbot, window, sun_file):
    from apps.gui import model
    from lightbuffer_viz.views import DISTANT_LIGHT_BUFFER

    open_and_wait(qtbot, window, sun_file)
    scene = window.base_scene
    light = scene.lights[0]
    assert light.is_distant
    # the light list and the Light group show it: a direction, no position
    assert window.light_combo.itemText(0) == f"0: sun (distant, {light.n_luxels} luxels)"
    assert "distant (sun), 4° across" in window.shape_label.text()
    form = window.light_form
    assert form.isRowVisible(window.elevation) and form.isRowVisible(window.azimuth) and form.isRowVisible(window.angular)
    assert not form.isRowVisible(window.position) and not form.isRowVisible(window.aim)
    assert not form.isRowVisible(window.radius)
    el, az = model.sky_angles(light.direction)
    assert window.elevation.value() == pytest.approx(el, abs=5e-3) and window.azimuth.value() == pytest.approx(az, abs=5e-3)
    assert window.angular.value() == pytest.approx(4.0)
    assert "no position" in window.drag_hint.text()
    # the probe is the engine's walk, equal to the rays; no light-buffer walk for a distant light
    probe = window.probe
    assert probe is not None and probe.for_view("lightbuffer") is None
    ref = lb.ShadowSetup(scene).reference_visible(probe.point[None])[0]
    np.testing.assert_array_equal(probe.explanation.visible, ref)
    assert "not available for a distant light" in window.probe_label.text()
    # every tab: drawn, or one message saying why
    drawn = []
    for i in range(window.tabs.count()):
        if not window.tabs.isTabVisible(i):
            continue
        window.tabs.setCurrentIndex(i)
        tab = window.tabs.currentWidget()
        qtbot.waitUntil(lambda: not tab.dirty, timeout=RUN_TIMEOUT_MS)
        settle(qtbot, 100)
        if tab.key == "lightbuffer":
            assert tab.message.isVisible() and tab.message.text() == DISTANT_LIGHT_BUFFER[:1].upper() + \
                DISTANT_LIGHT_BUFFER[1:] + "."
            continue
        assert not tab.message.isVisible(), f"{tab.key}: {tab.message.text()}"
        assert "Error" not in tab.message.text()
        shot = grab(tab)
        assert shot.reshape(-1, 3).std(axis=0).max() > 10, f"{tab.key} looks blank"
        check_layout(tab.plotter)
        drawn.append(tab.key)
    assert {"classification", "heatmap", "luxels", "wireframe", "sampling", "render"} <= set(drawn)
    # the luxel tab draws the probe's walk, in degrees on the sun's disk
    inputs = window.view_tabs["luxels"].inputs
    np.testing.assert_array_equal(inputs.explanations[0].visible, ref)
    assert "degrees" in window.view_tabs["luxels"].plotter.renderers[0].actors["axis_u"].GetTitle()
    # the classification overview has no handles to drag, and says how to set the light
    assert window.light_widgets == {}
    assert window.results.render is not None and "no render:" not in window.status.toPlainText()


def test_a_distant_light_is_edited_by_elevation_azimuth_and_diameter_not_dragged(qtbot, window, sun_file):
    from apps.gui import model

    open_and_wait(qtbot, window, sun_file)
    assert window.move_light(center=(1.0, 2.0, 3.0)) is False
    assert "no position" in window.statusBar().currentMessage()
    with qtbot.waitSignal(window.computed, timeout=RUN_TIMEOUT_MS):
        window.elevation.setValue(70.0)
    with qtbot.waitSignal(window.computed, timeout=RUN_TIMEOUT_MS):
        window.angular.setValue(8.0)
    light = window.results.scene.lights[0]
    assert light.is_distant and light.angular_diameter == pytest.approx(8.0)
    az = window.azimuth.value()
    np.testing.assert_allclose(light.direction, model.sky_direction(70.0, az), atol=1e-12)
    el_now, az_now = model.sky_angles(light.direction)
    assert el_now == pytest.approx(70.0) and az_now == pytest.approx(az, abs=5e-3)
    # the field shown is the engine's occlusion of the edited light, equal to the rays at a few ground vertices
    from lightbuffer_viz.fields import receiver_points

    field = window.results.field
    pts = receiver_points(field)
    occ = np.asarray(field.point_data["occlusion_0"])
    flat = np.asarray(field.point_data["curved"]) == 0  # (on the sphere the smooth terminator also cuts luxels)
    pick = np.flatnonzero((occ > 0) & (occ < 1) & flat)[:20]
    assert len(pick) > 0
    setup = lb.ShadowSetup(window.results.scene)
    ref = setup.occlusion_from_visible(setup.reference_visible(pts[pick]))
    np.testing.assert_allclose(occ[pick], ref, atol=1e-12)
    # the shape says the new diameter
    assert "8° across" in window.shape_label.text()


def test_add_offers_a_distant_light(qtbot, window, tmp_path):
    from apps.gui import model

    open_and_wait(qtbot, window, SPHERE)
    assert [window.add_kind.itemData(i) for i in range(window.add_kind.count())] == ["disk", "distant"]
    window.add_kind.setCurrentIndex(1)
    with qtbot.waitSignal(window.computed, timeout=RUN_TIMEOUT_MS):
        window.add_light_button.click()
    scene = window.base_scene
    assert len(scene.lights) == 2 and window.settings.light == 1
    sun = scene.lights[1]
    assert sun.is_distant and sun.angular_diameter == pytest.approx(model.SUN_DIAMETER)
    np.testing.assert_allclose(sun.direction, model.sky_direction(*model.SUN_START), atol=1e-12)
    assert window.light_combo.itemText(1).startswith("1: light1 (distant,")
    assert window.elevation.value() == pytest.approx(model.SUN_START[0])
    # saved and loaded back: the same distant light
    path = tmp_path / "with_sun.toml"
    assert window.save_scene(path)
    back = lb.load_scene(path).lights[1]
    assert back.is_distant and back.angular_diameter == pytest.approx(sun.angular_diameter)
    np.testing.assert_allclose(back.direction, sun.direction, atol=1e-12)
