"""The desktop analysis window: controls on the left, one tab per view, a status area below.

Data flow: the controls edit a :class:`~.model.Settings`; a change (after a
short pause, or on *Run*) submits :func:`~.model.compute` to the worker
thread (:class:`~.worker.Runner`), cancelling the job before it; its
:class:`~.model.Results` are drawn by the views of
:mod:`lightbuffer_viz.viz` into one embedded ``pyvistaqt.QtInteractor``
per tab (only the visible tab is drawn; the others when shown).  A
right-click on a surface in the classification, heatmap or render tab
(or on a pixel of the rendered or sampling image) probes that point: the light-buffer tab then shows the
light-buffer engine's walk for it (neighbourhood, regions, candidates), the
luxel tab the default (clusters) engine's (filled clusters, leaf triangles,
luxels), and the probe box both engines' numbers (:data:`~.model.VIEW_ENGINES`).
Errors (a bad scene file, a failed run) open a dialog with the loader's
message; the window never closes on them.
"""

from pathlib import Path

import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets

from lightbuffer_viz import config
from lightbuffer_viz.errors import LbvizError

from . import model
from .worker import Runner

#: tab key -> title; drawn by Window._draw_view
VIEWS = (("classification", "Classification"), ("heatmap", "Heatmap"), ("lightbuffer", "Light buffer"),
         ("luxels", "Luxels"), ("sampling", "Sampling"), ("render", "Render"), ("wireframe", "Patches"))
#: tabs that take a right-click probe (on a 3-D surface, or on a pixel of the rendered / sampling image),
#: and the 3-D subplots that show the probe marker (None: all)
PICKABLE = {"classification": [(0, 0)], "heatmap": None, "render": [(0, 1)], "sampling": []}
PROBE_COLOUR = "#009E73"  # Okabe–Ito bluish green: apart from the lit / penumbra / umbra colours and the materials
FIELD_FILTER = "VTK PolyData (*.vtp);;NumPy arrays (*.npz);;CSV table (*.csv)"


def _longest_edge(field):
    """The longest edge of a field's mesh (scene units): how far a pick may be from its nearest vertex."""
    f = np.asarray(field.regular_faces)
    p = np.asarray(field.points)
    if len(f) == 0:
        return 0.0
    return float(max(np.linalg.norm(p[f[:, k]] - p[f[:, (k + 1) % 3]], axis=1).max() for k in range(3)))


class ViewTab(QtWidgets.QWidget):
    """One tab: a message until the first draw, then an embedded PyVista plotter of the view's layout."""

    def __init__(self, key, parent=None):
        super().__init__(parent)
        self.key = key
        self.plotter = None
        self.layout_kw = None
        self.dirty = True
        self._box = QtWidgets.QVBoxLayout(self)
        self._box.setContentsMargins(0, 0, 0, 0)
        self.message = QtWidgets.QLabel("Open a scene (File > Open scene...) to see this view.")
        self.message.setAlignment(QtCore.Qt.AlignmentFlag.AlignCenter)
        self.message.setWordWrap(True)
        self._box.addWidget(self.message)

    def plotter_for(self, layout_kw):
        """The tab's plotter, (re)made when the view needs another subplot layout."""
        from pyvistaqt import QtInteractor

        layout_kw = dict(layout_kw)
        if self.plotter is None or self.layout_kw != layout_kw:
            self.close_plotter()
            self.plotter = QtInteractor(self, auto_update=False, border=False, **layout_kw)
            self.plotter.suppress_rendering = True  # the caller draws, then renders once
            self.layout_kw = layout_kw
            self._box.addWidget(self.plotter.interactor)
        self.message.hide()
        self.plotter.interactor.show()
        return self.plotter

    def show_message(self, text):
        """Show ``text`` instead of the plotter (nothing to draw, or drawing failed)."""
        self.message.setText(text)
        self.message.show()
        if self.plotter is not None:
            self.plotter.interactor.hide()

    def close_plotter(self):
        if self.plotter is not None:
            self._box.removeWidget(self.plotter.interactor)
            self.plotter.close()
            self.plotter.interactor.deleteLater()
            self.plotter = None


class Window(QtWidgets.QMainWindow):
    """The lbviz analysis window.

    Signals
    -------
    computed : emitted after a run's results are drawn.
    probed : emitted after a probe point's views are drawn.
    scene_loaded : emitted after a scene file is opened.
    """

    computed = QtCore.Signal()
    probed = QtCore.Signal()
    scene_loaded = QtCore.Signal()

    def __init__(self, scene_path=None):
        super().__init__()
        self.setWindowTitle("lbviz — soft shadows with light buffers")
        self.base_scene = None
        self.scene_path = None
        self.settings = model.Settings()
        self.results = None
        self.probe = None
        self.error_box = None
        self.job = None
        self._tree = None
        self.runner = Runner(self)
        self.runner.progress.connect(self._on_progress)
        self.runner.finished.connect(self._on_finished)
        self.runner.failed.connect(self._on_failed)
        self.runner.cancelled.connect(self._on_cancelled)
        self._debounce = QtCore.QTimer(self, singleShot=True, interval=400)
        self._debounce.timeout.connect(self.run)
        self._build_menus()
        self._build_controls()
        self._build_tabs()
        self._build_status()
        self._set_busy(False)
        self._fill_controls()
        self.resize(1500, 950)
        if scene_path is not None:
            self.open_scene(scene_path)

    # ------------------------------------------------------------------ layout
    def _build_menus(self):
        m = self.menuBar().addMenu("&File")
        self.open_action = m.addAction("&Open scene...", self._ask_open, QtGui.QKeySequence.StandardKey.Open)
        m.addSeparator()
        self.export_view_action = m.addAction("Export current &view (PNG)...", self._ask_export_view,
                                              QtGui.QKeySequence("Ctrl+E"))
        self.export_fields_action = m.addAction("Export &fields (.vtp, .npz, .csv)...", self._ask_export_fields,
                                                QtGui.QKeySequence("Ctrl+Shift+E"))
        self.export_render_action = m.addAction("Export &render (PNG + .npz)...", self._ask_export_render)
        m.addSeparator()
        m.addAction("&Quit", self.close, QtGui.QKeySequence.StandardKey.Quit)
        r = self.menuBar().addMenu("&Run")
        self.run_action = r.addAction("&Run now", self.run, QtGui.QKeySequence("Ctrl+R"))
        self.cancel_action = r.addAction("&Cancel", self.cancel, QtGui.QKeySequence("Esc"))

    def _build_controls(self):
        w = QtWidgets.QWidget()
        col = QtWidgets.QVBoxLayout(w)
        self.scene_label = QtWidgets.QLabel("no scene")
        self.scene_label.setWordWrap(True)
        col.addWidget(self.scene_label)

        g = QtWidgets.QGroupBox("Light")
        f = QtWidgets.QFormLayout(g)
        self.light_combo = QtWidgets.QComboBox()
        self.light_combo.setToolTip("the light the per-light views show and the controls below edit")
        self.radius = QtWidgets.QDoubleSpinBox(decimals=3, minimum=0.001, maximum=1e6, singleStep=0.1)
        self.radius.setToolTip("radius of a disk or round mask light (scene units)")
        self.luxels = QtWidgets.QComboBox()
        self.luxels.setToolTip("luxel grid G x G (the light's own: as in the scene file)")
        self.pattern = QtWidgets.QComboBox()
        self.pattern.addItems(["grid", "jittered"])
        self.pattern.setToolTip("luxel at each cell's centre (grid) or at a seeded random point of it")
        f.addRow("light", self.light_combo)
        f.addRow("radius", self.radius)
        f.addRow("luxels", self.luxels)
        f.addRow("pattern", self.pattern)
        col.addWidget(g)

        g = QtWidgets.QGroupBox("Method")
        f = QtWidgets.QFormLayout(g)
        self.lb = QtWidgets.QSpinBox(minimum=1, maximum=config.MAX_LB_RESOLUTION)
        self.lb.setToolTip("light-buffer granularity B: lb-regions per side of the light buffer the Light buffer "
                           "tab draws (never changes a result; the default engine, clusters, has no B)")
        self.mode = QtWidgets.QComboBox()
        self.mode.addItems(model.MODES)
        self.mode.setToolTip("the image: adaptive (exact only where shadows change) or exact at every pixel")
        self.field_mode = QtWidgets.QComboBox()
        self.field_mode.addItems(model.FIELD_MODES)
        self.field_mode.setToolTip("receiver fields: refined along the shadows and exact at every vertex (as "
                                   "lbviz field), uniform subdivision exact at every vertex, or mesh-adaptive "
                                   "(uniform, exact along state changes and in penumbrae, interpolated inside "
                                   "lit and umbra regions)")
        self.sampling = QtWidgets.QSpinBox(minimum=1, maximum=64)
        self.sampling.setToolTip("sampling density: the adaptive strip height S in pixels (1 = exact)")
        self.supersample = QtWidgets.QSpinBox(minimum=1, maximum=4)
        self.supersample.setToolTip("supersampling K: K x K samples per pixel")
        self.compare = QtWidgets.QCheckBox("report the error against the exact result")
        f.addRow("granularity B", self.lb)
        f.addRow("image", self.mode)
        f.addRow("fields", self.field_mode)
        f.addRow("sampling S", self.sampling)
        f.addRow("supersample K", self.supersample)
        f.addRow(self.compare)
        col.addWidget(g)

        row = QtWidgets.QHBoxLayout()
        self.run_button = QtWidgets.QPushButton("Run")
        self.run_button.clicked.connect(self.run)
        self.cancel_button = QtWidgets.QPushButton("Cancel")
        self.cancel_button.clicked.connect(self.cancel)
        row.addWidget(self.run_button)
        row.addWidget(self.cancel_button)
        col.addLayout(row)
        self.auto = QtWidgets.QCheckBox("update on every change")
        self.auto.setChecked(True)
        col.addWidget(self.auto)
        self.progress = QtWidgets.QProgressBar(minimum=0, maximum=1000)
        self.stage = QtWidgets.QLabel("")
        self.stage.setWordWrap(True)
        col.addWidget(self.progress)
        col.addWidget(self.stage)

        g = QtWidgets.QGroupBox("Probe point")
        v = QtWidgets.QVBoxLayout(g)
        self.probe_label = QtWidgets.QLabel("Right-click a surface in the Classification, Heatmap or Render tab, "
                                            "or a pixel of the rendered or sampling image.")
        self.probe_label.setWordWrap(True)
        v.addWidget(self.probe_label)
        col.addWidget(g)
        col.addStretch(1)

        for widget, sig in ((self.radius, "valueChanged"), (self.luxels, "currentIndexChanged"),
                            (self.pattern, "currentIndexChanged"), (self.lb, "valueChanged"),
                            (self.mode, "currentIndexChanged"), (self.field_mode, "currentIndexChanged"),
                            (self.sampling, "valueChanged"),
                            (self.supersample, "valueChanged"), (self.compare, "toggled")):
            getattr(widget, sig).connect(self._controls_changed)
        self.light_combo.currentIndexChanged.connect(self._light_changed)

        dock = QtWidgets.QDockWidget("Controls", self)
        dock.setObjectName("controls")
        dock.setFeatures(QtWidgets.QDockWidget.DockWidgetFeature.NoDockWidgetFeatures)
        scroll = QtWidgets.QScrollArea()
        scroll.setWidget(w)
        scroll.setWidgetResizable(True)
        scroll.setMinimumWidth(300)
        dock.setWidget(scroll)
        self.addDockWidget(QtCore.Qt.DockWidgetArea.LeftDockWidgetArea, dock)

    def _build_tabs(self):
        self.tabs = QtWidgets.QTabWidget()
        self.view_tabs = {}
        for key, title in VIEWS:
            tab = ViewTab(key)
            self.view_tabs[key] = tab
            self.tabs.addTab(tab, title)
        self.tabs.currentChanged.connect(lambda _: self._draw_current())
        self.setCentralWidget(self.tabs)

    def _build_status(self):
        self.status = QtWidgets.QPlainTextEdit(readOnly=True)
        self.status.setFont(QtGui.QFontDatabase.systemFont(QtGui.QFontDatabase.SystemFont.FixedFont))
        self.status.setPlaceholderText("The last run's timing breakdown appears here.")
        dock = QtWidgets.QDockWidget("Last run", self)
        dock.setObjectName("status")
        dock.setFeatures(QtWidgets.QDockWidget.DockWidgetFeature.NoDockWidgetFeatures)
        dock.setWidget(self.status)
        self.addDockWidget(QtCore.Qt.DockWidgetArea.BottomDockWidgetArea, dock)
        self.resizeDocks([dock], [220], QtCore.Qt.Orientation.Vertical)

    # ------------------------------------------------------------------ scene
    def _ask_open(self):
        path, _ = QtWidgets.QFileDialog.getOpenFileName(self, "Open scene", str(self._data_dir()),
                                                        "Scene files (*.toml)")
        if path:
            self.open_scene(path)

    def _data_dir(self):
        if self.scene_path is not None:
            return Path(self.scene_path).parent
        from lightbuffer_viz.examples import data_dir

        return data_dir() / "scenes"

    def open_scene(self, path):
        """Load a scene file; a bad one gives a dialog with the loader's message and keeps the current scene."""
        from lightbuffer_viz.scene.loader import load_scene

        try:
            scene = load_scene(path)
            if not scene.lights:
                raise LbvizError(f"{path}: lights: the scene has no light; the views need at least one")
        except Exception as e:  # SceneError for anything wrong in the file; anything else is reported too
            message = str(e) if isinstance(e, LbvizError) else f"{path}: {type(e).__name__}: {e}"
            self.show_error("Cannot open the scene", message)
            return False
        self.cancel()
        self.base_scene, self.scene_path = scene, str(path)
        # a new scene keeps the method settings; the light overrides start afresh
        self.settings = model.Settings(lb_resolution=self.lb.value(), sampling=self.sampling.value(),
                                       supersample=self.supersample.value(), mode=self.mode.currentText(),
                                       field_mode=self.field_mode.currentText(), compare=self.compare.isChecked())
        self.results, self.probe, self._tree = None, None, None
        self.setWindowTitle(f"lbviz — {scene.name} ({Path(path).name})")
        cam = scene.camera
        size = f"{cam.width} x {cam.height} px" if cam else "512 x 512 px (default camera)"
        n_patch = sum(len(m.patch_nets) for m in scene.meshes if m.has_patches)
        self.scene_label.setText(f"<b>{scene.name}</b><br>{scene.n_triangles:,} triangles in {len(scene.meshes)} "
                                 f"mesh(es){f', {n_patch} B-spline patches' if n_patch else ''}; "
                                 f"{len(scene.lights)} light(s); image {size}")
        self._fill_controls()
        for tab in self.view_tabs.values():
            tab.dirty = True
            tab.show_message("Computing...")
        has_patches = n_patch > 0
        self.tabs.setTabVisible(self.tabs.indexOf(self.view_tabs["wireframe"]), has_patches)
        self.scene_loaded.emit()
        self.run()
        return True

    def _fill_controls(self):
        """Show the settings (and the selected light's values) in the controls, without triggering a run."""
        widgets = (self.light_combo, self.radius, self.luxels, self.pattern, self.lb, self.mode, self.field_mode,
                   self.sampling, self.supersample, self.compare)
        blockers = [QtCore.QSignalBlocker(x) for x in widgets]
        s = self.settings
        self.lb.setValue(s.lb_resolution)
        self.mode.setCurrentText(s.mode)
        self.field_mode.setCurrentText(s.field_mode)
        self.sampling.setValue(s.sampling)
        self.sampling.setEnabled(s.mode == "adaptive")
        self.supersample.setValue(s.supersample)
        self.compare.setChecked(s.compare)
        scene = self.base_scene
        enabled = scene is not None
        for x in widgets:
            x.setEnabled(enabled and (x is not self.sampling or s.mode == "adaptive"))
        if scene is not None:
            self.light_combo.clear()
            for k, light in enumerate(scene.lights):
                self.light_combo.addItem(f"{k}: {light.name} ({light.shape}, {light.n_luxels} luxels)")
            self.light_combo.setCurrentIndex(s.light)
            light = scene.lights[s.light]
            c = s.light_controls(s.light)
            radius = c.radius if c.radius is not None else light.radius
            self.radius.setEnabled(radius is not None and not light.is_point)
            self.radius.setValue(radius if radius is not None else 0.0)
            self.radius.setSingleStep(max(0.001, round((radius or 1.0) / 10, 3)))
            self.luxels.clear()
            gx, gy = light.grid
            self.luxels.addItem(f"the light's own ({gx} x {gy}, {light.n_luxels})", None)
            for g in model.LUXEL_CHOICES[1:]:
                self.luxels.addItem(f"{g} x {g}", g)
            self.luxels.setCurrentIndex(max(0, self.luxels.findData(c.luxels)) if c.luxels else 0)
            self.luxels.setEnabled(not light.is_point)
            self.pattern.setCurrentText(c.pattern or light.pattern)
            self.pattern.setEnabled(not light.is_point)
        del blockers

    def _read_controls(self):
        s = self.settings
        s.lb_resolution = self.lb.value()
        s.mode = self.mode.currentText()
        s.field_mode = self.field_mode.currentText()
        s.sampling = self.sampling.value()
        s.supersample = self.supersample.value()
        s.compare = self.compare.isChecked()
        self.sampling.setEnabled(s.mode == "adaptive")
        if self.base_scene is not None:
            light = self.base_scene.lights[s.light]
            c = s.light_controls(s.light)
            if self.radius.isEnabled() and light.radius is not None:
                r = self.radius.value()
                c.radius = None if np.isclose(r, light.radius, rtol=1e-9, atol=5e-4) else r
            c.luxels = self.luxels.currentData()
            c.pattern = None if self.pattern.currentText() == light.pattern else self.pattern.currentText()

    def _controls_changed(self, *_):
        if self.base_scene is None:
            return
        self._read_controls()
        if self.auto.isChecked():
            self._debounce.start()
        else:
            self.stage.setText("settings changed: press Run (Ctrl+R) to update")

    def _light_changed(self, index):
        if self.base_scene is None or index < 0:
            return
        self.settings.light = int(index)
        self._fill_controls()
        self.probe = None
        if self.results is not None:
            self._default_probe()
        self._mark_dirty()
        self._draw_current()

    # ------------------------------------------------------------------ running
    def run(self):
        """Start a run with the current settings, cancelling the one before (if any)."""
        self._debounce.stop()
        if self.base_scene is None:
            return None
        if self.job is not None:
            self.runner.cancel(self.job)
        base, settings = self.base_scene, self.settings.copy()
        self.job = self.runner.submit(lambda progress: model.compute(base, settings, progress))
        self._set_busy(True)
        self.progress.setValue(0)
        self.stage.setText("queued")
        return self.job

    def cancel(self):
        """Cancel the running computation; the window is ready again at once."""
        self._debounce.stop()
        if self.job is not None:
            self.runner.cancel(self.job)

    def _set_busy(self, busy):
        self.cancel_button.setEnabled(busy)
        self.cancel_action.setEnabled(busy)

    def _on_progress(self, job, fraction, stage):
        if job == self.job:
            self.progress.setValue(int(1000 * fraction))
            self.stage.setText(stage)

    def _on_cancelled(self, job):
        if job == self.job:
            self.job = None
            self._set_busy(False)
            self.progress.setValue(0)
            self.stage.setText("cancelled")
            self.statusBar().showMessage("run cancelled", 5000)

    def _on_failed(self, job, message, details):
        if job != self.job:
            return
        self.job = None
        self._set_busy(False)
        self.progress.setValue(0)
        self.stage.setText("failed")
        for tab in self.view_tabs.values():
            if self.results is None:
                tab.show_message(f"The run failed:\n{message}")
        self.show_error("The run failed", message, details)

    def _on_finished(self, job, results):
        if job != self.job:
            return
        self.job = None
        self._set_busy(False)
        self.results = results
        self._tree = None
        self.progress.setValue(self.progress.maximum())
        self.stage.setText("done")
        if self.probe is None or self.probe.light != self.settings.light:
            self._default_probe()
        else:
            self.set_probe(self.probe.point, draw=False)
        self.status.setPlainText(results.summary() + ("\n\nprobe: " + self.probe.text(results.scene)
                                                      if self.probe else ""))
        self._mark_dirty()
        self._draw_current()
        self.computed.emit()

    # ------------------------------------------------------------------ probing
    def _receiver_points(self):
        """(points offset like the receivers, KD-tree) of the last field."""
        if self._tree is None:
            from scipy.spatial import cKDTree

            from lightbuffer_viz.fields import receiver_points

            pts = receiver_points(self.results.field)
            self._tree = (pts, cKDTree(pts))
        return self._tree

    def _default_probe(self):
        """Probe the receiver vertex whose occlusion of the selected light is nearest 0.5 (a penumbra point),
        on a flat face where there is one: there the field's value is the engine's walk the probe draws (on
        curved faces the smooth terminator treatment also hides the luxels behind the tangent plane)."""
        if self.results.field is None or self.results.field.n_points == 0:
            self.probe = None
            self.probe_label.setText("No mesh receives shadows in this scene: nothing to probe.")
            return
        pts, _ = self._receiver_points()
        field = self.results.field
        occ = np.asarray(field.point_data[f"occlusion_{self.settings.light}"])
        curved = np.asarray(field.point_data["curved"]) == 1
        score = np.abs(occ - 0.5) + (2.0 * curved if not curved.all() else 0.0)  # flat faces first
        self.set_probe(pts[int(np.argmin(score))], draw=False)

    def set_probe(self, point, draw=True):
        """Probe ``point`` (world, a receiver point): the engine's walk, then the point views."""
        if self.results is None:
            return
        scene = self.results.scene
        s = self.settings.copy()
        s.lb_resolution = self.results.settings.lb_resolution
        self.probe = model.probe(scene, s, point)
        self.probe_label.setText(self.probe.text(scene) + "\n(right-click a surface or a rendered pixel to "
                                 "probe another point)")
        if draw:
            for key in ("lightbuffer", "luxels"):
                self.view_tabs[key].dirty = True
            for key in PICKABLE:
                self._draw_marker(self.view_tabs[key])
            self._draw_current()
            self.probed.emit()

    def _on_right_click(self, tab):
        """Probe the receiving surface under the mouse in ``tab``'s plotter."""
        import vtk

        if self.results is None or tab.plotter is None:
            return
        p = tab.plotter
        x, y = p.iren.get_event_position()
        ren = p.iren.interactor.FindPokedRenderer(x, y)
        picker = vtk.vtkCellPicker()
        picker.SetTolerance(1e-4)
        if not picker.Pick(x, y, 0, ren) or picker.GetCellId() < 0:
            self.statusBar().showMessage("no surface under the mouse", 4000)
            return
        data = picker.GetDataSet()
        if isinstance(data, vtk.vtkImageData) and data.GetCellData().GetArray("rgb") is not None:
            self._probe_pixel(data, picker.GetCellId())
            return
        pos = np.array(picker.GetPickPosition())
        pts, tree = self._receiver_points()
        _, near = tree.query(pos)  # the receiver vertex nearest the pick: its surface's offset
        offset = float(self.results.field.point_data["receiver_offset"][near])
        point = model.surface_point(pos, picker.GetPickNormal(), ren.GetActiveCamera().GetPosition(), offset)
        dist, _ = tree.query(point)
        if dist > 2.0 * _longest_edge(self.results.field):
            self.statusBar().showMessage("not a receiving surface (a light or a mesh that receives no shadows)", 4000)
            return
        self.set_probe(point)

    def _probe_pixel(self, grid, cell):
        """Probe the surface point seen at a pixel of an image view (the render, or the sampling passes)."""
        nx, ny = grid.GetDimensions()[0] - 1, grid.GetDimensions()[1] - 1
        render = self.results.render
        h, w = render.points.shape[:2]  # supersampled resolution
        if h % ny or w % nx or h // ny != w // nx:
            self.statusBar().showMessage("this image is not the render's", 4000)
            return
        k = h // ny
        row, col = ny - 1 - cell // nx, cell % nx  # image_mesh: cells x fastest, y up
        r, c = row * k + k // 2, col * k + k // 2
        if render.surface[r, c] < 0:
            self.statusBar().showMessage("background: no surface at this pixel", 4000)
            return
        if not self.results.scene.meshes[render.surface[r, c]].receives_shadows:
            self.statusBar().showMessage("this surface receives no shadows", 4000)
            return
        self.set_probe(render.points[r, c])

    def _draw_marker(self, tab):
        if tab.plotter is None or self.probe is None or tab.dirty:
            return
        import pyvista as pv

        r = 0.005 * self.results.scene.geometry_size
        subplots = PICKABLE[tab.key]
        if subplots is None:
            subplots = [(0, k) for k in range(tab.plotter.shape[1])]
        for sp in subplots:
            tab.plotter.subplot(*sp)
            tab.plotter.add_mesh(pv.Sphere(radius=r, center=self.probe.point), color=PROBE_COLOUR,
                                 name="probe", pickable=False, reset_camera=False)
        tab.plotter.render()

    # ------------------------------------------------------------------ drawing
    def _mark_dirty(self):
        for tab in self.view_tabs.values():
            tab.dirty = True

    def current_view(self):
        """Key of the tab shown."""
        return self.tabs.currentWidget().key

    def _draw_current(self):
        tab = self.tabs.currentWidget()
        if tab is not None and tab.dirty:
            self._draw_view(tab)

    def _draw_view(self, tab):
        """Draw one tab's view from the last results with the library's view functions."""
        from lightbuffer_viz.viz import classification, heatmap, lightbuffer_view, luxels_view, render_view
        from lightbuffer_viz.viz import sampling, wireframe

        r = self.results
        if r is None:
            if self.job is not None:
                tab.show_message("Computing...")
            return
        scene, k, key = r.scene, self.settings.light, tab.key
        point = None if self.probe is None else self.probe.point
        if r.field is None and key in ("classification", "heatmap", "render", "lightbuffer", "luxels"):
            tab.show_message("No mesh of this scene receives shadows (receives_shadows = false on all), so there "
                             "are no fields and no point to probe: see the Sampling tab and the status area.")
            tab.dirty = False
            return
        b = r.settings.lb_resolution
        QtWidgets.QApplication.setOverrideCursor(QtCore.Qt.CursorShape.WaitCursor)
        if tab.plotter is not None:
            tab.plotter.suppress_rendering = True  # one frame at the end, not one per actor added
        try:
            if key == "classification":
                classification.classification_plotter(scene, r.field, light=k,
                                                       plotter=tab.plotter_for(classification.LAYOUT))
            elif key == "heatmap":
                heatmap.heatmap_plotter(scene, r.field, plotter=tab.plotter_for(heatmap.layout(scene)))
            elif key == "lightbuffer":
                # always the light-buffer engine's walk (model.VIEW_ENGINES["lightbuffer"])
                lightbuffer_view.lightbuffer_plotter(scene, light=k, point=point, lb_resolution=b,
                                                     plotter=tab.plotter_for(lightbuffer_view.LAYOUT))
            elif key == "luxels":
                luxels_view.luxels_plotter(scene, light=k, point=point, lb_resolution=b,
                                           plotter=tab.plotter_for(luxels_view.LAYOUT),
                                           engine=model.VIEW_ENGINES["luxels"])
            elif key == "sampling":
                sampling.sampling_plotter(r.render, light=k, plotter=tab.plotter_for({"shape": (1, 1)}))
            elif key == "render":
                render_view.render_plotter(scene, result=r.render, field=r.field,
                                           plotter=tab.plotter_for(render_view.LAYOUT))
            elif key == "wireframe":
                wireframe.subdivision_wireframe(scene, plotter=tab.plotter_for({"shape": (1, 1)}))
            tab.dirty = False
            tab.plotter.suppress_rendering = False
            if key in PICKABLE:
                if not getattr(tab.plotter, "_lbviz_picking", False):
                    tab.plotter.iren.add_observer("RightButtonPressEvent", lambda *_: self._on_right_click(tab))
                    tab.plotter.__dict__["_lbviz_picking"] = True
                self._draw_marker(tab)
            tab.plotter.render()
        except Exception as e:  # a view that cannot draw says why in its tab; the window stays
            tab.show_message(f"This view cannot be drawn for this scene:\n{type(e).__name__}: {e}")
        finally:
            if tab.plotter is not None:
                tab.plotter.suppress_rendering = False
            QtWidgets.QApplication.restoreOverrideCursor()

    # ------------------------------------------------------------------ export
    def _ask_export_view(self):
        name = f"{Path(self.scene_path).stem if self.scene_path else 'view'}_{self.current_view()}.png"
        path, _ = QtWidgets.QFileDialog.getSaveFileName(self, "Export the current view", name, "PNG image (*.png)")
        if path:
            self.export_view(path)

    def _ask_export_fields(self):
        name = f"{Path(self.scene_path).stem if self.scene_path else 'field'}_field.vtp"
        path, _ = QtWidgets.QFileDialog.getSaveFileName(self, "Export the occlusion fields", name, FIELD_FILTER)
        if path:
            self.export_fields(path)

    def _ask_export_render(self):
        name = f"{Path(self.scene_path).stem if self.scene_path else 'render'}_render.png"
        path, _ = QtWidgets.QFileDialog.getSaveFileName(self, "Export the render", name, "PNG image (*.png)")
        if path:
            self.export_render(path)

    def _export(self, what, path, write):
        try:
            write(Path(path))
        except Exception as e:
            self.show_error(f"Cannot export the {what}", f"{path}: {type(e).__name__}: {e}")
            return False
        self.statusBar().showMessage(f"wrote {path}", 8000)
        return True

    def export_view(self, path):
        """Write the current tab's picture to ``path`` (PNG, atomically)."""
        from lightbuffer_viz.io import atomic_path

        tab = self.tabs.currentWidget()
        if tab.plotter is None or tab.dirty:
            self.show_error("Nothing to export", "this view has not been drawn yet")
            return False

        def write(p):
            if p.suffix.lower() != ".png":
                raise ValueError("the view is exported as a .png file")
            with atomic_path(p) as tmp:
                tab.plotter.screenshot(str(tmp))
        return self._export("view", path, write)

    def export_fields(self, path):
        """Write the last run's receiver fields to ``path`` (.vtp, .npz or .csv, atomically)."""
        from lightbuffer_viz.fields import export_field

        if self.results is None:
            self.show_error("Nothing to export", "no fields yet: open a scene and let it run")
            return False

        def write(p):
            if p.suffix.lower() not in (".vtp", ".npz", ".csv"):
                raise ValueError("fields are exported as .vtp, .npz or .csv")
            export_field(self.results.field, p)
        return self._export("fields", path, write)

    def export_render(self, path):
        """Write the last render to ``path`` (PNG) and its per-pixel arrays beside it (.npz)."""
        import imageio.v3 as iio

        from lightbuffer_viz.io import atomic_path, save_npz

        if self.results is None:
            self.show_error("Nothing to export", "no render yet: open a scene and let it run")
            return False

        def write(p):
            if p.suffix.lower() != ".png":
                raise ValueError("the render is exported as a .png file (its arrays go to a .npz beside it)")
            with atomic_path(p) as tmp:
                iio.imwrite(tmp, self.results.render.image, extension=".png")
            save_npz(p.with_suffix(".npz"), **self.results.render.arrays())
        return self._export("render", path, write)

    # ------------------------------------------------------------------ errors, closing
    def show_error(self, title, message, details=None):
        """A (non-blocking, window-modal) error dialog; kept in ``self.error_box``."""
        if self.error_box is not None:
            self.error_box.close()
        box = QtWidgets.QMessageBox(QtWidgets.QMessageBox.Icon.Critical, title, message,
                                    QtWidgets.QMessageBox.StandardButton.Ok, self)
        if details:
            box.setDetailedText(details)
        box.setWindowModality(QtCore.Qt.WindowModality.WindowModal)
        box.open()
        self.error_box = box
        self.statusBar().showMessage(message, 10000)

    def closeEvent(self, event):
        self.runner.shutdown(wait=False)
        for tab in self.view_tabs.values():
            tab.close_plotter()
        super().closeEvent(event)
