"""The desktop GUI, for real: a window under an X display (Xvfb), driven with pytest-qt.

Each test opens the window, works its controls, clicks, exports, and checks
both the widgets' state and the pixels of a screenshot, and that what the
window shows equals the engine's answer computed independently (the
brute-force reference).  ``make test`` runs the suite under ``xvfb-run``;
without a display these tests are skipped (a Qt window with no display
would abort the whole pytest process).
"""

import os
import time

import numpy as np
import pytest

if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
    pytest.skip("the GUI tests need a display: run them under xvfb-run (make test does)", allow_module_level=True)

pytest.importorskip("pytestqt")
from PySide6 import QtCore, QtGui, QtWidgets  # noqa: E402

import lightbuffer_viz as lb  # noqa: E402
from lightbuffer_viz.api import ShadowSetup, occlusion_state  # noqa: E402
from lightbuffer_viz.viz.common import STATES  # noqa: E402
from tests.test_fields import smooth_reference  # noqa: E402
from tests.text_layout import check_layout  # noqa: E402

from pathlib import Path  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "data"

PAPER = DATA / "scenes" / "paper_like.toml"
SPHERE = DATA / "scenes" / "sphere_on_plane.toml"
RUN_TIMEOUT_MS = 180_000  # the first run in a fresh process may compile kernels


def _hex(c):
    return np.array([int(c[i:i + 2], 16) for i in (1, 3, 5)])


def colour_share(img, colour, tol=40):
    """Share of pixels of ``img`` (H, W, 3|4) within ``tol`` (per channel) of ``colour`` ('#rrggbb')."""
    rgb = np.asarray(img)[..., :3].astype(int)
    return float((np.abs(rgb - _hex(colour)).max(axis=-1) <= tol).mean())


def grab(widget):
    """Screenshot of a widget as an (H, W, 3) uint8 array (what the screen shows, VTK widgets included)."""
    image = widget.grab().toImage().convertToFormat(QtGui.QImage.Format.Format_RGB888)
    h, w = image.height(), image.width()
    buf = np.frombuffer(image.constBits(), np.uint8, count=image.bytesPerLine() * h)
    return buf.reshape(h, image.bytesPerLine())[:, :3 * w].reshape(h, w, 3).copy()


def wait_run(qtbot, win):
    """Wait for the window's current run to be drawn; fail with the dialog's text if it failed."""
    with qtbot.waitSignal(win.computed, timeout=RUN_TIMEOUT_MS, raising=False) as blocker:
        pass
    if not blocker.signal_triggered:
        msg = win.error_box.text() if win.error_box is not None else win.stage.text()
        pytest.fail(f"the run did not finish: {msg}")


def settle(qtbot, ms=150):
    qtbot.wait(ms)
    QtWidgets.QApplication.processEvents()


@pytest.fixture
def window(qtbot):
    from apps.gui.window import Window

    win = Window()
    win.resize(1400, 900)
    qtbot.addWidget(win)
    win.show()
    qtbot.waitExposed(win)
    yield win
    win.close()


def open_and_wait(qtbot, win, path):
    with qtbot.waitSignal(win.computed, timeout=RUN_TIMEOUT_MS):
        assert win.open_scene(path)


def test_opens_a_scene_runs_and_shows_every_view(qtbot, window):
    open_and_wait(qtbot, window, PAPER)
    scene = lb.load_scene(PAPER)
    # widgets show the scene's values
    assert window.light_combo.count() == len(scene.lights) == 2
    assert window.radius.value() == pytest.approx(scene.lights[0].radius, abs=1e-3)
    assert window.lb.value() == 64 and window.mode.currentText() == "adaptive"
    assert not window.cancel_button.isEnabled() and window.progress.value() == window.progress.maximum()
    text = window.status.toPlainText()
    assert "timing (s):" in text and "render: occlusion (adaptive)" in text and "field (receiver vertices)" in text
    # the render shown is the engine's render of that scene and settings
    from lightbuffer_viz.render import RenderSettings, render

    ref = render(scene, RenderSettings(sampling=8, lb_resolution=64))
    assert np.array_equal(window.results.render.image, ref.image)
    # the classification tab on screen shows the three state colours; every tab draws
    settle(qtbot)
    img = grab(window.tabs.currentWidget())
    for _, name, colour in STATES:
        assert colour_share(img, colour, tol=30) > 0.0005, name
    for i in range(window.tabs.count()):
        if not window.tabs.isTabVisible(i):
            continue
        window.tabs.setCurrentIndex(i)
        tab = window.tabs.currentWidget()
        qtbot.waitUntil(lambda: not tab.dirty, timeout=RUN_TIMEOUT_MS)  # the terminator tab computes a second field
        settle(qtbot, 100)
        assert not tab.dirty and not tab.message.isVisible(), tab.message.text()
        shot = grab(tab)
        assert shot.reshape(-1, 3).std(axis=0).max() > 10, f"{tab.key} looks blank"
        # in the window too, with the GUI's own additions (the overview's hint on the light's handles): no text
        # overlaps other text, a colour bar or a legend (tests/text_layout.py measures the drawn pixels)
        check_layout(tab.plotter)


def _offset_receivers(field):
    from lightbuffer_viz.fields import receiver_points

    return receiver_points(field)


def test_fields_shown_equal_brute_force(qtbot, window):
    open_and_wait(qtbot, window, SPHERE)
    res = window.results
    f = res.field
    pts = _offset_receivers(f)
    rng = np.random.default_rng(3)
    occ = np.asarray(f.point_data["occlusion_0"])
    pick = np.concatenate([rng.choice(len(pts), 150, replace=False), np.nonzero((occ > 0) & (occ < 1))[0][:150]])
    n_lux = res.scene.lights[0].n_luxels
    ref = smooth_reference(res.scene, f, 0, "reference", pick)
    # refined fields (the default, as lbviz field's): every vertex is the brute-force answer (up to a
    # luxel on a tie), and the field is the command line's, vertex for vertex
    assert f.field_data["refine"][0] == 1
    diff = np.abs(occ[pick] - ref)
    assert diff.max() <= 1.0 / n_lux + 1e-12 and (diff > 1e-12).mean() < 0.01
    from lightbuffer_viz.fields import scene_field

    cli, _ = scene_field(res.scene, res.settings.lb_resolution)
    assert np.array_equal(cli.points, f.points) and np.array_equal(cli.point_data["occlusion_0"], occ)
    # mesh-adaptive fields: the exact vertices are the brute-force answer, the states almost everywhere
    with qtbot.waitSignal(window.computed, timeout=RUN_TIMEOUT_MS):
        window.field_mode.setCurrentText("adaptive")
    f = window.results.field
    pts = _offset_receivers(f)
    occ = np.asarray(f.point_data["occlusion_0"])
    pick = np.concatenate([rng.choice(len(pts), 150, replace=False), np.nonzero((occ > 0) & (occ < 1))[0][:150]])
    ref = smooth_reference(res.scene, f, 0, "reference", pick)
    exact = np.asarray(f.point_data["exact_0"]).astype(bool)[pick]
    assert 20 < exact.sum() < len(pick)
    diff = np.abs(occ[pick] - ref)
    assert diff[exact].max() <= 1.0 / n_lux + 1e-12
    assert np.mean(occlusion_state(occ[pick]) == occlusion_state(ref)) > 0.97


def test_changing_controls_recomputes_with_them(qtbot, window):
    open_and_wait(qtbot, window, SPHERE)
    from lightbuffer_viz.fields import state_area_shares

    before = window.results
    pen0 = state_area_shares(before.field)[1]
    r0 = before.scene.lights[0].radius
    # a bigger light: more penumbra (a property, not a stored number)
    with qtbot.waitSignal(window.computed, timeout=RUN_TIMEOUT_MS):
        window.radius.setValue(2.5 * r0)
    after = window.results
    assert after.scene.lights[0].radius == pytest.approx(2.5 * r0, rel=1e-6)
    assert state_area_shares(after.field)[1] > 1.5 * pen0  # of the area
    # luxels, pattern, B, S, K reach the computation
    with qtbot.waitSignal(window.computed, timeout=RUN_TIMEOUT_MS):
        window.luxels.setCurrentIndex(window.luxels.findData(8))
        window.pattern.setCurrentText("jittered")
        window.lb.setValue(16)
        window.sampling.setValue(4)
        window.supersample.setValue(2)
    r = window.results
    light = r.scene.lights[0]
    assert light.grid == (8, 8) and light.pattern == "jittered"
    assert r.settings.lb_resolution == 16 and r.render.settings.sampling == 4 and r.render.settings.supersample == 2
    cam = r.scene.camera
    assert r.render.occlusion.shape[1:] == (2 * cam.height, 2 * cam.width)
    # exact mode: S is disabled and every pixel is exact
    with qtbot.waitSignal(window.computed, timeout=RUN_TIMEOUT_MS):
        window.mode.setCurrentText("exact")
    assert not window.sampling.isEnabled()
    assert window.results.render.settings.sampling == 1
    r = window.results.render
    shaded = int((r.surface >= 0).sum())  # every mesh of this scene receives shadows
    for c in r.counters:  # every shaded pixel the light can reach was computed exactly
        assert c["evaluations"] == shaded - c["skipped_unlit"]



def test_compare_with_exact_reports_the_error(qtbot, window):
    open_and_wait(qtbot, window, SPHERE)
    with qtbot.waitSignal(window.computed, timeout=RUN_TIMEOUT_MS):
        window.field_mode.setCurrentText("adaptive")
        window.compare.setChecked(True)
    r = window.results
    from lightbuffer_viz.render import RenderSettings, compare, render

    exact = render(r.scene, RenderSettings(sampling=1, lb_resolution=r.settings.lb_resolution))
    assert np.array_equal(r.exact_render.occlusion, exact.occlusion)
    assert r.image_error == compare(r.render, exact)
    text = window.status.toPlainText()
    assert "error against the exact result" in text
    assert f"lit<->umbra swaps {compare(r.render, exact)['lit_umbra_swaps']}" in text
    assert r.field_error is not None and len(r.field_error) == len(r.scene.lights)


def _display_xy(plotter, subplot, point):
    """Qt widget coordinates of a world point in a plotter's subplot."""
    plotter.subplot(*subplot)
    ren = plotter.renderer
    ren.SetWorldPoint(*point, 1.0)
    ren.WorldToDisplay()
    x, y, _ = ren.GetDisplayPoint()
    ratio = plotter.interactor.devicePixelRatioF()
    h = plotter.interactor.height()
    return QtCore.QPoint(int(round(x / ratio)), int(round(h - y / ratio)))


def test_right_click_probes_a_point(qtbot, window):
    open_and_wait(qtbot, window, SPHERE)
    settle(qtbot)
    res = window.results
    # a receiver vertex in the penumbra, away from the default probe
    f = res.field
    pts = _offset_receivers(f)
    occ = np.asarray(f.point_data["occlusion_0"])
    pen = np.nonzero((occ > 0.2) & (occ < 0.8))[0]
    target = pts[pen[np.argmax(np.linalg.norm(pts[pen] - window.probe.point, axis=1))]]
    tab = window.view_tabs["classification"]
    pos = _display_xy(tab.plotter, (0, 0), target)
    with qtbot.waitSignal(window.probed, timeout=10_000):
        qtbot.mouseClick(tab.plotter.interactor, QtCore.Qt.MouseButton.RightButton, pos=pos)
    probe = window.probe
    b = res.scene.bounds(with_lights=False)
    assert np.linalg.norm(probe.point - target) < 0.01 * np.linalg.norm(b[1] - b[0])
    # what the window reports there is the brute-force answer at the probed point, by both engines
    setup = ShadowSetup(res.scene, 0, res.settings.lb_resolution)
    vis = setup.reference_visible(probe.point[None])[0]
    assert set(probe.explanations) == {"clusters", "lightbuffer"}
    for engine, e in probe.explanations.items():
        assert e.engine == engine and np.array_equal(e.visible, vis), engine
    assert probe.explanation.engine == "clusters"  # the default engine's, shown first
    text = window.probe_label.text()
    assert f"{int(vis.sum())} of {len(vis)} luxels visible" in text
    # each engine's own numbers, recomputed on fresh setups
    ec = ShadowSetup(res.scene, 0, res.settings.lb_resolution, engine="clusters").explain(probe.point)
    el = ShadowSetup(res.scene, 0, res.settings.lb_resolution, engine="lightbuffer").explain(probe.point)
    assert (f"clusters engine (Luxels tab): {len(ec.nodes)} nodes visited, {len(ec.clusters)} clusters filled "
            f"({sum(len(o) for o in ec.cluster_outlines)} edges)") in text
    assert (f"light buffer (Light buffer tab): {len(el.regions)} lb-regions walked, {len(el.candidates)} candidate "
            f"triangles, {len(el.scanned)} projected") in text
    # the luxel tab then shows that point by the default (clusters) engine: its luxels, in the visible / hidden
    # colours on screen, and the filled clusters' outlines, which are the engine's
    window.tabs.setCurrentWidget(window.view_tabs["luxels"])
    settle(qtbot)
    lt = window.view_tabs["luxels"]
    grid_info = lt.plotter.explanations[0]
    assert np.array_equal(grid_info.point, probe.point) and grid_info.engine == "clusters"
    assert np.array_equal(grid_info.visible, vis)
    assert np.array_equal(grid_info.clusters, ec.clusters)
    assert all(np.array_equal(a, b) for a, b in zip(grid_info.cluster_outlines, ec.cluster_outlines))
    lt.plotter.subplot(0, 0)
    if len(ec.clusters):
        lines = lt.plotter.renderer.actors["cluster_outlines"].mapper.dataset
        assert lines.n_cells == sum(len(o) for o in ec.cluster_outlines)
    shot = grab(lt)
    assert colour_share(shot, STATES[0][2]) > 0.001 and colour_share(shot, STATES[2][2]) > 0.001
    # and the light-buffer tab the light buffer's walk (its lb-regions), the probe's light-buffer explanation
    window.tabs.setCurrentWidget(window.view_tabs["lightbuffer"])
    settle(qtbot)
    info = window.view_tabs["lightbuffer"].plotter.lbviz_explanation
    assert info.engine == "lightbuffer" and len(info.regions) > 0
    assert np.array_equal(np.sort(info.candidates), np.sort(probe.for_view("lightbuffer").candidates))
    assert np.array_equal(np.sort(info.candidates), np.sort(el.candidates))
    assert np.array_equal(info.regions, el.regions)


def test_right_click_on_a_rendered_pixel_probes_its_surface_point(qtbot, window):
    open_and_wait(qtbot, window, SPHERE)
    window.tabs.setCurrentWidget(window.view_tabs["render"])
    settle(qtbot)
    res = window.results.render
    h, w = res.image.shape[:2]
    # a pixel in the middle of the shaded ground, left of the image centre
    rr, cc = int(0.8 * h), int(0.3 * w)
    assert res.surface[rr, cc] >= 0
    # the image panel shows pixel (r, c) as the cell x in [c, c+1], y in [h-1-r, h-r] (image_mesh)
    tab = window.view_tabs["render"]
    pos = _display_xy(tab.plotter, (0, 0), (cc + 0.5, h - 1 - rr + 0.5, 0.0))
    with qtbot.waitSignal(window.probed, timeout=10_000):
        qtbot.mouseClick(tab.plotter.interactor, QtCore.Qt.MouseButton.RightButton, pos=pos)
    # the probe is the shaded point of a pixel, within two of the one aimed at (the 768-pixel image is
    # shown smaller than that on screen, and the click lands on a whole screen pixel)
    d = np.linalg.norm(res.points - window.probe.point, axis=-1)
    r, c = np.unravel_index(np.argmin(d), d.shape)
    assert d[r, c] == 0.0 and abs(r - rr) <= 2 and abs(c - cc) <= 2
    setup = ShadowSetup(window.results.scene, 0, window.results.settings.lb_resolution)
    assert window.probe.explanation.occlusion == pytest.approx(float(setup.occlusion(window.probe.point[None])[0]))


def test_exports_view_and_fields(qtbot, window, tmp_path, monkeypatch):
    import imageio.v3 as iio
    import pyvista as pv

    open_and_wait(qtbot, window, SPHERE)
    settle(qtbot)
    png = tmp_path / "view.png"
    monkeypatch.setattr(QtWidgets.QFileDialog, "getSaveFileName", lambda *a, **k: (str(png), ""))
    window.export_view_action.trigger()
    img = iio.imread(png)
    tab = window.tabs.currentWidget()
    assert img.shape[0] == tab.plotter.interactor.height() * round(tab.plotter.interactor.devicePixelRatioF())
    for _, name, colour in STATES:
        assert colour_share(img, colour, tol=30) > 0.0005, name
    for suffix in (".vtp", ".npz", ".csv"):
        out = tmp_path / f"field{suffix}"
        monkeypatch.setattr(QtWidgets.QFileDialog, "getSaveFileName", lambda *a, _o=out, **k: (str(_o), ""))
        window.export_fields_action.trigger()
        assert out.is_file(), suffix
    f = window.results.field
    back = pv.read(tmp_path / "field.vtp")
    assert np.array_equal(np.asarray(back.point_data["occlusion_0"]), np.asarray(f.point_data["occlusion_0"]))
    z = np.load(tmp_path / "field.npz")
    assert np.array_equal(z["occlusion_0"], np.asarray(f.point_data["occlusion_0"]))
    assert np.allclose(z["points"], np.asarray(f.points))
    out = tmp_path / "render.png"
    monkeypatch.setattr(QtWidgets.QFileDialog, "getSaveFileName", lambda *a, **k: (str(out), ""))
    window.export_render_action.trigger()
    assert np.array_equal(iio.imread(out), window.results.render.image)
    assert np.array_equal(np.load(tmp_path / "render.npz")["occlusion_0"], window.results.render.occlusion[0])
    # nothing half-written left behind
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]
    # a wrong suffix is a dialog, not a file
    monkeypatch.setattr(QtWidgets.QFileDialog, "getSaveFileName", lambda *a, **k: (str(tmp_path / "f.txt"), ""))
    window.export_fields_action.trigger()
    assert window.error_box.isVisible() and ".vtp, .npz or .csv" in window.error_box.text()
    assert not (tmp_path / "f.txt").exists()


def test_bad_scene_file_gives_a_dialog(qtbot, window, tmp_path):
    open_and_wait(qtbot, window, SPHERE)
    good = window.base_scene
    bad = tmp_path / "bad.toml"
    text = SPHERE.read_text()
    assert "\nluxels = 16\n" in text
    bad.write_text(text.replace("\nluxels = 16\n", "\nluxels = 999\n"))
    assert not window.open_scene(bad)
    settle(qtbot, 50)
    box = window.error_box
    assert box.isVisible() and box.icon() == QtWidgets.QMessageBox.Icon.Critical
    assert "bad.toml" in box.text() and "luxels" in box.text() and "Traceback" not in box.text()
    assert window.base_scene is good and window.isVisible()
    box.close()
    junk = tmp_path / "junk.toml"
    junk.write_text("this is [not toml")
    assert not window.open_scene(junk)
    assert "junk.toml" in window.error_box.text()
    window.error_box.close()
    assert not window.open_scene(tmp_path / "missing.toml")
    assert "missing.toml" in window.error_box.text()


def test_long_run_stays_responsive_and_cancels(qtbot, window):
    open_and_wait(qtbot, window, PAPER)
    before = window.results
    window.auto.setChecked(False)
    window.mode.setCurrentText("exact")
    window.supersample.setValue(2)  # about 20 s of exact occlusion on this machine
    ticks = []
    timer = QtCore.QTimer(interval=20)
    timer.timeout.connect(lambda: ticks.append(time.perf_counter()))
    timer.start()
    window.run()
    assert window.cancel_button.isEnabled()
    qtbot.waitUntil(lambda: window.progress.value() >= 150, timeout=30_000)  # past the depth buffer
    t0 = time.perf_counter()
    qtbot.wait(1000)
    n = sum(1 for t in ticks if t >= t0)
    assert n >= 10, f"the UI thread ran its timer only {n} times in 1 s during a run"
    assert window.job is not None
    job = window.job
    qtbot.mouseClick(window.cancel_button, QtCore.Qt.MouseButton.LeftButton)
    assert window.stage.text() == "cancelled" and not window.cancel_button.isEnabled()
    assert window.progress.value() == 0
    assert window.results is before
    timer.stop()
    qtbot.waitUntil(lambda: not window.runner.busy(), timeout=60_000)
    # the job itself stopped at its next band of rows, well before the end of its work
    assert window.runner.stopped_at[job] < 0.9
    assert window.results is before  # its result was dropped
    # and the next run works
    window.supersample.setValue(1)
    window.mode.setCurrentText("adaptive")
    with qtbot.waitSignal(window.computed, timeout=RUN_TIMEOUT_MS):
        window.run()
    assert window.results is not before and window.results.render.settings.sampling == 8


def test_switching_light_shows_its_values(qtbot, window):
    open_and_wait(qtbot, window, PAPER)
    scene = window.base_scene
    window.light_combo.setCurrentIndex(1)
    settle(qtbot)
    assert window.radius.value() == pytest.approx(scene.lights[1].radius, abs=1e-3)
    assert window.probe.light == 1
    occ1 = np.asarray(window.results.field.point_data["occlusion_1"])
    flat = np.asarray(window.results.field.point_data["curved"]) == 0  # the default probe is on a flat face
    assert window.probe.explanation.occlusion == pytest.approx(occ1[flat][np.argmin(np.abs(occ1[flat] - 0.5))],
                                                                abs=1e-9)
    tab = window.tabs.currentWidget()
    assert not tab.dirty
    # no new run for a change of the light shown
    assert window.job is None


def test_lbviz_gui_command_starts_and_stays_up(tmp_path):
    """``lbviz gui SCENE`` in its own process: the window comes up, computes, and keeps running until closed."""
    import signal
    import subprocess
    import sys

    log = tmp_path / "gui.log"
    with open(log, "wb") as fh:
        proc = subprocess.Popen([sys.executable, "-m", "lightbuffer_viz.cli", "gui", str(SPHERE)], stdout=fh,
                                stderr=subprocess.STDOUT)
        try:
            time.sleep(15)
            assert proc.poll() is None, f"lbviz gui exited with {proc.returncode}: {log.read_text()[-2000:]}"
        finally:
            proc.send_signal(signal.SIGTERM)
            proc.wait(timeout=30)
    assert "Traceback" not in log.read_text()


def test_a_scene_without_receivers_says_so_in_its_tabs(qtbot, window, tmp_path):
    text = SPHERE.read_text()
    scene_file = tmp_path / "no_receivers.toml"
    scene_file.write_text(text.replace('resolution = [1, 1]\n', 'resolution = [1, 1]\nreceives_shadows = false\n')
                          .replace('resolution = [48, 24]\n', 'resolution = [48, 24]\nreceives_shadows = false\n'))
    open_and_wait(qtbot, window, scene_file)
    assert window.results.field is None and window.probe is None
    assert "nothing to probe" in window.probe_label.text()
    tab = window.view_tabs["classification"]
    assert tab.message.isVisible() and "receives shadows" in tab.message.text()
    # the render still shows, without shadows: no exact work was done
    assert window.results.render.n_exact == 0
    window.tabs.setCurrentWidget(window.view_tabs["sampling"])
    settle(qtbot)
    assert not window.view_tabs["sampling"].message.isVisible()


def test_tabs_are_the_view_registry_and_draw_what_lbviz_view_draws(qtbot, window, tmp_path, monkeypatch, capsys):
    """One registry: the tabs are :data:`lightbuffer_viz.views.VIEWS` in order (titles, tool tips), and the
    light-buffer and luxel tabs draw the very inputs ``lbviz view`` computes for the same scene, light, point
    and B (the walks are equal, field for field)."""
    import dataclasses

    from lightbuffer_viz import views
    from lightbuffer_viz.cli import main

    keys = [window.tabs.widget(i).key for i in range(window.tabs.count())]
    assert keys == list(views.VIEWS)
    for i, (key, spec) in enumerate(views.VIEWS.items()):
        assert window.tabs.tabText(i) == spec.title and spec.description in window.tabs.tabToolTip(i)
    open_and_wait(qtbot, window, SPHERE)
    point = window.probe.point
    seen = {}

    def spy(name):
        inputs = views.VIEWS[name].inputs

        def wrapped(scene, options, cache):
            seen[name] = inputs(scene, options, cache)
            return seen[name]
        monkeypatch.setitem(views.VIEWS, name, dataclasses.replace(views.VIEWS[name], inputs=wrapped))

    b = window.results.settings.lb_resolution
    fields = ("visible", "candidates", "scanned", "covering", "polygons", "clusters")
    for name in ("lightbuffer", "luxels"):
        tab = window.view_tabs[name]
        window.tabs.setCurrentWidget(tab)
        qtbot.waitUntil(lambda: not tab.dirty, timeout=RUN_TIMEOUT_MS)
        gui = tab.inputs
        assert np.array_equal(gui.point, point) and not tab.message.isVisible()
        spy(name)
        assert main(["view", str(SPHERE), "--view", name, "--lb", str(b), "--point",
                     *(repr(float(x)) for x in point), "-o", str(tmp_path / f"{name}.png")]) == 0
        cli = seen[name]
        assert np.array_equal(cli.point, gui.point)
        pairs = ([(cli.explanation, gui.explanation)] if name == "lightbuffer"
                 else list(zip(cli.explanations, gui.explanations)))
        assert len(pairs) == (1 if name == "lightbuffer" else 2)
        for a, b_ in pairs:
            assert a.engine == b_.engine == views.VIEW_ENGINES[name]
            assert a.occlusion == b_.occlusion
            for f in fields:
                x, y = getattr(a, f), getattr(b_, f)
                if isinstance(x, list):
                    assert len(x) == len(y) and all(np.array_equal(u, v) for u, v in zip(x, y)), f
                else:
                    assert np.array_equal(x, y), f
        if name == "lightbuffer":
            assert np.array_equal(cli.explanation.regions, gui.explanation.regions)
            assert cli.setup.lb_resolution == gui.setup.lb_resolution == b
    capsys.readouterr()
