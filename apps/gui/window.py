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

The scene is a scene file, or a bare mesh file made into a scene
(:func:`lightbuffer_viz.scene.writer.mesh_document`: a ground, a disk light, a camera); the window keeps
its :class:`~lightbuffer_viz.scene.writer.SceneDocument`, so *File > Add mesh* adds a table to it and
*File > Save scene* writes the scene as edited (lights included) back to TOML.  Lights are moved by
dragging the two balls of the classification tab's overview (the light and its aim point) or by typing
their coordinates; a distant light (the sun) has no position and is set by its elevation, azimuth and angular
diameter instead.  Every edit goes through :mod:`lightbuffer_viz.scene.variants`.
Errors (a bad scene file, a failed run) open a dialog with the loader's
message; the window never closes on them.
"""

import dataclasses
from pathlib import Path

import numpy as np
from PySide6 import QtCore, QtGui, QtWidgets

from lightbuffer_viz import config, views
from lightbuffer_viz.errors import LbvizError

from . import model
from .dialogs import OPEN_FILTER, AddMeshDialog, HelpDialog, Vec3Edit, decimals_for
from .worker import Runner

#: tabs that take a right-click probe (on a 3-D surface, or on a pixel of the rendered / sampling image),
#: and the 3-D subplots that show the probe marker (None: all)
PICKABLE = {"classification": [(0, 0)], "heatmap": None, "render": [(0, 1)], "sampling": []}
PROBE_COLOUR = "#009E73"  # Okabe–Ito bluish green: apart from the lit / penumbra / umbra colours and the materials
#: the handles of the classification overview: the light's centre (orange) and its aim point (sky blue)
HANDLE_COLOURS = {"center": "#E69F00", "aim": "#56B4E9"}
FIELD_FILTER = "VTK PolyData (*.vtp);;NumPy arrays (*.npz);;CSV table (*.csv)"
#: the Light group's note under the position and aim: a finite light is dragged, a distant one is set by angles
DRAG_HINT = ("In the Classification tab's overview (right), drag the orange ball to move the light and the blue one "
             "(on its axis) to aim it; or type the coordinates.")
DISTANT_HINT = ("A distant light (the sun) has no position: its direction is set by elevation and azimuth (z up; "
                "north +y, east +x, or north as the scene's [site] says) and its size by its angular diameter.")


def _longest_edge(field):
    """The longest edge of a field's mesh (scene units): how far a pick may be from its nearest vertex."""
    f = np.asarray(field.regular_faces)
    p = np.asarray(field.points)
    if len(f) == 0:
        return 0.0
    return float(max(np.linalg.norm(p[f[:, k]] - p[f[:, (k + 1) % 3]], axis=1).max() for k in range(3)))



def _overlay_marker(point, size, colour):
    """A square marker of ``size`` pixels drawn at ``point``'s projection over the 3-D scene (a 2-D actor whose
    position follows the camera), so that nothing in front of the point hides it."""
    import pyvista as pv
    from vtkmodules.vtkRenderingCore import vtkActor2D, vtkCoordinate, vtkPolyDataMapper2D

    coord = vtkCoordinate()
    coord.SetCoordinateSystemToWorld()
    mapper = vtkPolyDataMapper2D()
    mapper.SetInputData(pv.PolyData(np.asarray(point, float).reshape(1, 3)))
    mapper.SetTransformCoordinate(coord)
    actor = vtkActor2D()
    actor.SetMapper(mapper)
    actor.GetProperty().SetColor(pv.Color(colour).float_rgb)
    actor.GetProperty().SetPointSize(size)
    return actor

class ViewTab(QtWidgets.QWidget):
    """One tab: a message until the first draw, then an embedded PyVista plotter of the view's layout."""

    def __init__(self, key, parent=None):
        super().__init__(parent)
        self.key = key
        #: the :class:`lightbuffer_viz.views.ViewInputs` last drawn
        self.inputs = None
        self.plotter = None
        self.layout_kw = None
        self.dirty = True
        self._box = QtWidgets.QVBoxLayout(self)
        self._box.setContentsMargins(0, 0, 0, 0)
        self.message = QtWidgets.QLabel("Open a scene or a mesh file (File > Open scene or mesh...) to see "
                                        "this view.")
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
    scene_loaded : emitted after a scene (or mesh) file is opened, or a mesh or light is added or removed.
    """

    computed = QtCore.Signal()
    probed = QtCore.Signal()
    scene_loaded = QtCore.Signal()

    def __init__(self, scene_path=None, ground=True):
        super().__init__()
        self.setWindowTitle("lbviz — soft shadows with light buffers")
        self.base_scene = None
        self.document = None  # the SceneDocument the scene was made from (what Save scene writes)
        self.scene_path = None
        self.mesh_path = None  # the bare mesh file opened, if the scene was made around one
        self.settings = model.Settings()
        self.results = None
        self.probe = None
        self.error_box = None
        self.help_dialog = None
        self.job = None
        self.light_widgets = {}  # "center" / "aim" -> the classification overview's vtkSphereWidget
        self._faceted_job = None  # (job id, the Results it is for): the terminator tab's flat-triangle field
        self._tree = None
        self.runner = Runner(self)
        self.runner.progress.connect(self._on_progress)
        self.runner.finished.connect(self._on_finished)
        self.runner.failed.connect(self._on_failed)
        self.runner.cancelled.connect(self._on_cancelled)
        self._debounce = QtCore.QTimer(self, singleShot=True, interval=400)
        self._debounce.timeout.connect(self.run)
        self._build_menus(ground)
        self._build_controls()
        self._build_tabs()
        self._build_status()
        self._set_busy(False)
        self._fill_controls()
        self.resize(1500, 950)
        if scene_path is not None:
            self.open_scene(scene_path)

    # ------------------------------------------------------------------ layout
    def _build_menus(self, ground):
        m = self.menuBar().addMenu("&File")
        self.open_action = m.addAction("&Open scene or mesh...", self._ask_open, QtGui.QKeySequence.StandardKey.Open)
        self.ground_action = m.addAction("&Ground under an opened mesh")
        self.ground_action.setCheckable(True)
        self.ground_action.setChecked(bool(ground))
        self.ground_action.setToolTip("a mesh file opened gets a ground plane just below it (to catch its shadow)")
        self.ground_action.toggled.connect(self._ground_toggled)
        self.add_mesh_action = m.addAction("&Add mesh...", self._ask_add_mesh, QtGui.QKeySequence("Ctrl+M"))
        self.save_action = m.addAction("&Save scene as...", self._ask_save, QtGui.QKeySequence.StandardKey.Save)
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
        h = self.menuBar().addMenu("&Help")
        self.guide_action = h.addAction("&Using this window", self.show_guide, QtGui.QKeySequence("F1"))
        self.teach_action = h.addAction("&Teaching steps (lbviz teach)", self.show_teaching)
        self.numbers_action = h.addAction("The &numbers in the status area", self.show_numbers)

    def _build_controls(self):
        w = QtWidgets.QWidget()
        col = QtWidgets.QVBoxLayout(w)
        self.scene_label = QtWidgets.QLabel("no scene: File > Open a scene (.toml) or a mesh (.stl, .ply, .obj, "
                                            ".vtp, .vtk)")
        self.scene_label.setWordWrap(True)
        col.addWidget(self.scene_label)

        g = QtWidgets.QGroupBox("Light")
        f = QtWidgets.QFormLayout(g)
        self.light_form = f
        self.light_combo = QtWidgets.QComboBox()
        self.light_combo.setToolTip("the light the per-light views show and the controls below edit")
        row = QtWidgets.QHBoxLayout()
        self.add_kind = QtWidgets.QComboBox()
        for kind, text in model.LIGHT_KINDS:
            self.add_kind.addItem(text, kind)
        self.add_kind.setToolTip("the kind of light Add adds: a disk above the scene aimed at its centre, or a "
                                 f"distant light (the sun: {model.SUN_DIAMETER:g}° across, its direction set by "
                                 "elevation and azimuth)")
        self.add_light_button = QtWidgets.QPushButton("Add")
        self.add_light_button.setToolTip("add a light of the kind chosen beside (a disk above the scene aimed at its "
                                         "centre, or a distant light: the sun)")
        self.add_light_button.clicked.connect(lambda: self.add_light())
        self.remove_light_button = QtWidgets.QPushButton("Remove")
        self.remove_light_button.setToolTip("remove this light (a scene keeps at least one)")
        self.remove_light_button.clicked.connect(lambda: self.remove_light())
        row.addWidget(self.add_kind)
        row.addWidget(self.add_light_button)
        row.addWidget(self.remove_light_button)
        self.light_name = QtWidgets.QLineEdit()
        self.light_name.setToolTip("the light's name (unique in the scene); Enter renames it")
        self.light_name.editingFinished.connect(lambda: self.rename_light(self.light_name.text()))
        self.shape_label = QtWidgets.QLabel("")
        self.shape_label.setWordWrap(True)
        self.radius = QtWidgets.QDoubleSpinBox(decimals=3, minimum=0.001, maximum=1e6, singleStep=0.1)
        self.radius.setToolTip("radius of a disk or round mask light (scene units)")
        self.width_box = QtWidgets.QDoubleSpinBox(decimals=3, minimum=0.0, maximum=1e6, singleStep=0.1)
        self.width_box.setToolTip("width of a rectangle light, along its u axis (scene units)")
        self.height_box = QtWidgets.QDoubleSpinBox(decimals=3, minimum=0.0, maximum=1e6, singleStep=0.1)
        self.height_box.setToolTip("height of a rectangle light, along its v axis (scene units)")
        self.scale_box = QtWidgets.QDoubleSpinBox(decimals=3, minimum=0.01, maximum=100.0, singleStep=0.1,
                                                  value=1.0)
        self.scale_box.setToolTip("size of a polygon light relative to the scene file's outline (1 = as given)")
        # a distant light: its direction in the sky (z up, north +y, as the sun study) and its angular size
        self.elevation = QtWidgets.QDoubleSpinBox(decimals=2, minimum=-90.0, maximum=90.0, singleStep=1.0)
        self.elevation.setToolTip("a distant light's elevation above the horizon z = 0 (degrees; 90 = overhead)")
        self.azimuth = QtWidgets.QDoubleSpinBox(decimals=2, minimum=0.0, maximum=360.0, singleStep=5.0,
                                                wrapping=True)
        self.azimuth.setToolTip("a distant light's azimuth, degrees clockwise from north (+y; 90 = east, +x), as "
                                "the sun study gives the sun's")
        self.angular = QtWidgets.QDoubleSpinBox(decimals=3, minimum=0.001, maximum=29.999, singleStep=0.1)
        self.angular.setToolTip("a distant light's angular diameter (degrees; the sun is about 0.53)")
        for box in (self.radius, self.width_box, self.height_box, self.scale_box, self.elevation, self.azimuth,
                    self.angular):
            box.setKeyboardTracking(False)
        self.position = Vec3Edit("the light's centre")
        self.position.edited.connect(lambda axis, v: self._vector_edited("center", axis, v))
        self.aim = Vec3Edit("the point the light aims at (its light vector points there)")
        self.aim.edited.connect(lambda axis, v: self._vector_edited("aim", axis, v))
        self.luxels = QtWidgets.QComboBox()
        self.luxels.setToolTip("luxel grid G x G (the light's own: as in the scene file)")
        self.pattern = QtWidgets.QComboBox()
        self.pattern.addItems(["grid", "jittered"])
        self.pattern.setToolTip("luxel at each cell's centre (grid) or at a seeded random point of it")
        self.drag_hint = QtWidgets.QLabel(DRAG_HINT)
        self.drag_hint.setWordWrap(True)
        self.drag_hint.setStyleSheet("color: #555")
        f.addRow("light", self.light_combo)
        f.addRow("", row)
        f.addRow("name", self.light_name)
        f.addRow("shape", self.shape_label)
        f.addRow("radius", self.radius)
        f.addRow("width", self.width_box)
        f.addRow("height", self.height_box)
        f.addRow("scale", self.scale_box)
        f.addRow("elevation", self.elevation)
        f.addRow("azimuth", self.azimuth)
        f.addRow("angular diameter", self.angular)
        f.addRow("position", self.position)
        f.addRow("aim at", self.aim)
        f.addRow(self.drag_hint)
        f.addRow("luxels", self.luxels)
        f.addRow("pattern", self.pattern)
        col.addWidget(g)

        g = QtWidgets.QGroupBox("Method")
        f = QtWidgets.QFormLayout(g)
        self.lb = QtWidgets.QSpinBox(minimum=1, maximum=config.MAX_LB_RESOLUTION)
        self.lb.setToolTip("light-buffer granularity B: lb-regions per side of the light buffer the Lightbuffer "
                           "tab draws (never changes a result; the default engine, clusters, has no B)")
        self.mode = QtWidgets.QComboBox()
        self.mode.addItems(model.MODES)
        self.mode.setToolTip("the image: adaptive (exact only where shadows change) or exact at every pixel")
        self.field_mode = QtWidgets.QComboBox()
        self.field_mode.addItems(model.FIELD_MODES)
        self.field_mode.setToolTip("receiver fields: refined along the shadows and exact at every vertex (as "
                                   "lbviz field), uniform subdivision exact at every vertex (edges of "
                                   f"{config.FIELD_UNIFORM_EDGE:.3g} of the "
                                   "meshes' diagonal, as lbviz field --uniform), or mesh-adaptive "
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

        for widget, sig in ((self.radius, "valueChanged"), (self.width_box, "valueChanged"),
                            (self.height_box, "valueChanged"), (self.scale_box, "valueChanged"),
                            (self.elevation, "valueChanged"), (self.azimuth, "valueChanged"),
                            (self.angular, "valueChanged"),
                            (self.luxels, "currentIndexChanged"),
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
        scroll.setMinimumWidth(330)
        dock.setWidget(scroll)
        self.addDockWidget(QtCore.Qt.DockWidgetArea.LeftDockWidgetArea, dock)

    def _build_tabs(self):
        self.tabs = QtWidgets.QTabWidget()
        self.view_tabs = {}
        for key, spec in views.VIEWS.items():  # the one registry of views, as lbviz view
            title, what = spec.title, spec.description
            tab = ViewTab(key)
            self.view_tabs[key] = tab
            i = self.tabs.addTab(tab, title)
            self.tabs.setTabToolTip(i, f"{what} (lbviz view --view {key}; lbviz gui --view {key})")
        self.tabs.currentChanged.connect(lambda _: self._draw_current())
        self.setCentralWidget(self.tabs)

    def _build_status(self):
        self.status = QtWidgets.QPlainTextEdit(readOnly=True)
        self.status.setFont(QtGui.QFontDatabase.systemFont(QtGui.QFontDatabase.SystemFont.FixedFont))
        self.status.setPlaceholderText("The last run's timing breakdown appears here (Help > The numbers in the "
                                       "status area says what each one means).")
        dock = QtWidgets.QDockWidget("Last run (Help > The numbers in the status area)", self)
        dock.setObjectName("status")
        dock.setFeatures(QtWidgets.QDockWidget.DockWidgetFeature.NoDockWidgetFeatures)
        dock.setWidget(self.status)
        self.addDockWidget(QtCore.Qt.DockWidgetArea.BottomDockWidgetArea, dock)
        self.resizeDocks([dock], [220], QtCore.Qt.Orientation.Vertical)

    # ------------------------------------------------------------------ scene
    def _ask_open(self):
        path, _ = QtWidgets.QFileDialog.getOpenFileName(self, "Open a scene or a mesh", str(self._data_dir()),
                                                        OPEN_FILTER)
        if path:
            self.open_scene(path)

    def _data_dir(self):
        if self.scene_path is not None:
            return Path(self.scene_path).parent
        from lightbuffer_viz.examples import data_dir

        return data_dir() / "scenes"

    @staticmethod
    def is_mesh_file(path):
        from lightbuffer_viz.scene.writer import MESH_SUFFIXES

        return Path(str(path)).suffix.lower() in MESH_SUFFIXES

    def open_scene(self, path):
        """Open a scene file (or a shipped scene's name), or a mesh file made into a scene (a ground when *File >
        Ground under an opened mesh* is on, a disk light, a camera: :func:`~lightbuffer_viz.scene.writer.
        mesh_document`).  A bad file gives a dialog with the loader's message and keeps the current scene."""
        from lightbuffer_viz.scene.loader import load_scene
        from lightbuffer_viz.scene.writer import mesh_document, read_document

        mesh = self.is_mesh_file(path)
        try:
            if mesh:
                document = mesh_document(path, ground=self.ground_action.isChecked())
                scene = document.scene()
            else:
                scene = load_scene(path)
                document = read_document(path)
            if not scene.lights:
                raise LbvizError(f"{path}: lights: the scene has no light; the views need at least one")
        except Exception as e:  # SceneError for anything wrong in the file; anything else is reported too
            message = str(e) if isinstance(e, LbvizError) else f"{path}: {type(e).__name__}: {e}"
            self.show_error("Cannot open the mesh" if mesh else "Cannot open the scene", message)
            return False
        self.mesh_path = str(path) if mesh else None
        self._set_scene(scene, document, str(path))
        return True

    def _ground_toggled(self, on):
        """Re-open the mesh file the scene was made around, with or without its ground."""
        if self.mesh_path is not None:
            self.open_scene(self.mesh_path)

    def _set_scene(self, scene, document, path=None, keep_light=False, keep_edits=False):
        """Show ``scene`` (made from ``document``): reset the results (and the light edits, unless
        ``keep_edits``: its lights are those of the scene before), run."""
        self.cancel()
        light = self.settings.light if keep_light else 0
        edits = self.settings.copy().lights if keep_edits else {}
        self.base_scene, self.document = scene, document
        if path is not None:
            self.scene_path = path
        # a new scene keeps the method settings; the light edits start afresh
        self.settings = model.Settings(lb_resolution=self.lb.value(), sampling=self.sampling.value(),
                                       supersample=self.supersample.value(), mode=self.mode.currentText(),
                                       field_mode=self.field_mode.currentText(), compare=self.compare.isChecked(),
                                       light=min(light, len(scene.lights) - 1), lights=edits)
        self.results, self.probe, self._tree = None, None, None
        self.setWindowTitle(f"lbviz — {scene.name} ({Path(self.scene_path).name})")
        self._update_scene_label()
        self._fill_controls()
        for tab in self.view_tabs.values():
            tab.dirty = True
            tab.show_message("Computing...")
        self.scene_loaded.emit()
        self.run()

    def _update_scene_label(self):
        scene = self.base_scene
        cam = scene.camera
        size = f"{cam.width} x {cam.height} px" if cam else "512 x 512 px (default camera)"
        n_patch = sum(len(m.patch_nets) for m in scene.meshes if m.has_patches)
        made = (f"<br><i>made around the mesh file {Path(self.mesh_path).name}</i>" if self.mesh_path else "")
        self.scene_label.setText(f"<b>{scene.name}</b><br>{scene.n_triangles:,} triangles in {len(scene.meshes)} "
                                 f"mesh(es){f', {n_patch} B-spline patches' if n_patch else ''}; "
                                 f"{len(scene.lights)} light(s); image {size}{made}")

    # ------------------------------------------------------------------ lights
    def current_scene(self):
        """The scene with the controls' light edits applied (what the next run computes; what Save writes)."""
        return model.derived_scene(self.base_scene, self.settings)

    def _derived_light(self, k):
        """Light ``k`` with its edits, or the scene's own if the edits cannot be applied (the run says why)."""
        light = self.base_scene.lights[k]
        try:
            return model.edited_light(light, self.settings.lights.get(k))
        except LbvizError:
            return light

    @staticmethod
    def _shape_text(light):
        gx, gy = light.grid
        if light.is_distant:
            return (f"distant (sun), {light.angular_diameter:g}° across, {light.n_luxels} luxel"
                    f"{'s' if light.n_luxels != 1 else ''} on {gx} x {gy}: no position, only a direction")
        if light.is_point:
            return "point (one luxel: hard shadows)"
        kind = {"mask": "mask (luxels from a bitmap)"}.get(light.shape, light.shape)
        return f"{kind}, {light.n_luxels} luxels on {gx} x {gy}"

    @staticmethod
    def _size_rows(light):
        """Which size controls apply to ``light``: a subset of radius, width, height, scale, or for a distant light
        elevation, azimuth and angular (its diameter)."""
        if light.is_distant:
            return {"elevation", "azimuth", "angular"}
        if light.is_point:  # one luxel, at the centre: its size changes nothing
            return set()
        if light.shape in ("disk", "mask") and light.radius is not None:
            return {"radius"}
        if light.shape in ("rectangle", "mask"):
            return {"width", "height"}
        if light.shape == "polygon":
            return {"scale"}
        return set()

    def _size_boxes(self):
        """The controls of :meth:`_size_rows`, by name."""
        return {"radius": self.radius, "width": self.width_box, "height": self.height_box, "scale": self.scale_box,
                "elevation": self.elevation, "azimuth": self.azimuth, "angular": self.angular}

    def _show_rows(self, light):
        """Show the size rows that apply to ``light``, and its position and aim unless it is distant."""
        rows = self._size_rows(light)
        for name, box in self._size_boxes().items():
            self.light_form.setRowVisible(box, name in rows)
            box.setEnabled(name in rows)
        for box in (self.position, self.aim):
            self.light_form.setRowVisible(box, not light.is_distant)
        self.drag_hint.setText(DISTANT_HINT if light.is_distant else DRAG_HINT)
        return rows

    def _fill_light(self):
        """Show the selected light's values (with its edits) in the Light group, without triggering a run."""
        from lightbuffer_viz.scene.variants import aim_point

        widgets = (self.light_combo, self.radius, self.width_box, self.height_box, self.scale_box, self.luxels,
                   self.pattern, self.light_name, self.elevation, self.azimuth, self.angular)
        blockers = [QtCore.QSignalBlocker(x) for x in widgets]
        scene, s = self.base_scene, self.settings
        k = s.light
        base = scene.lights[k]
        c = s.light_controls(k)
        light = self._derived_light(k)
        self._relabel_lights()
        self.light_combo.setCurrentIndex(k)
        self.light_name.setText(light.name)
        self.shape_label.setText(self._shape_text(light))
        rows = self._size_rows(light)
        step = max(1e-3, float(f"{scene.geometry_size / 100:.1g}"))
        if "radius" in rows:
            self.radius.setValue(light.radius)
            self.radius.setSingleStep(max(0.001, round(light.radius / 10, 3)))
        if rows & {"width", "height"}:
            self.width_box.setValue(-2.0 * float(light.cell_origin[0]))
            self.height_box.setValue(-2.0 * float(light.cell_origin[1]))
            for box in (self.width_box, self.height_box):
                box.setSingleStep(step)
        self.scale_box.setValue(c.scale if c.scale is not None else 1.0)
        if light.is_distant:
            el, az = model.sky_angles(light.direction, scene.site)
            self.elevation.setValue(el)
            self.azimuth.setValue(az)
            self.angular.setValue(light.angular_diameter)
        self._show_rows(light)
        size = float(np.linalg.norm(np.asarray(light.center) - scene.center)) + scene.geometry_size
        self.position.set_value(light.center, decimals_for(size), step)
        self.aim.set_value(aim_point(light), decimals_for(size), step)
        self.luxels.clear()
        gx, gy = base.grid
        self.luxels.addItem(f"the light's own ({gx} x {gy}, {base.n_luxels})", None)
        for g in model.LUXEL_CHOICES[1:]:
            self.luxels.addItem(f"{g} x {g}", g)
        self.luxels.setCurrentIndex(max(0, self.luxels.findData(c.luxels)) if c.luxels else 0)
        self.luxels.setEnabled(not base.is_point)
        self.pattern.setCurrentText(c.pattern or base.pattern)
        self.pattern.setEnabled(not base.is_point)
        self.remove_light_button.setEnabled(len(scene.lights) > 1)
        del blockers

    def _relabel_lights(self):
        """The light menu's entries, with the edits (names, grids) applied; the count follows the scene's."""
        blocker = QtCore.QSignalBlocker(self.light_combo)
        n = len(self.base_scene.lights)
        while self.light_combo.count() > n:
            self.light_combo.removeItem(self.light_combo.count() - 1)
        for k in range(n):
            light = self._derived_light(k)
            text = f"{k}: {light.name} ({light.shape}, {light.n_luxels} luxels)"
            if k < self.light_combo.count():
                self.light_combo.setItemText(k, text)
            else:
                self.light_combo.addItem(text)
        del blocker

    def _fill_controls(self):
        """Show the settings (and the selected light's values) in the controls, without triggering a run."""
        widgets = (self.lb, self.mode, self.field_mode, self.sampling, self.supersample, self.compare)
        blockers = [QtCore.QSignalBlocker(x) for x in widgets]
        s = self.settings
        self.lb.setValue(s.lb_resolution)
        self.mode.setCurrentText(s.mode)
        self.field_mode.setCurrentText(s.field_mode)
        self.sampling.setValue(s.sampling)
        self.supersample.setValue(s.supersample)
        self.compare.setChecked(s.compare)
        enabled = self.base_scene is not None
        for x in widgets + (self.light_combo, self.radius, self.width_box, self.height_box, self.scale_box,
                            self.elevation, self.azimuth, self.angular,
                            self.luxels, self.pattern, self.light_name, self.position, self.aim,
                            self.add_kind, self.add_light_button, self.remove_light_button):
            x.setEnabled(enabled)
        self.sampling.setEnabled(enabled and s.mode == "adaptive")
        for action in (self.add_mesh_action, self.save_action):
            action.setEnabled(enabled)
        if enabled:
            self._fill_light()
        else:
            for box in self._size_boxes().values():
                self.light_form.setRowVisible(box, False)
        del blockers

    def _read_controls(self):
        """Method settings and the selected light's luxels, pattern and sizes from the controls (its place,
        aim and name are set by their own handlers, at full precision)."""
        from lightbuffer_viz.scene.variants import light_variant

        s = self.settings
        s.lb_resolution = self.lb.value()
        s.mode = self.mode.currentText()
        s.field_mode = self.field_mode.currentText()
        s.sampling = self.sampling.value()
        s.supersample = self.supersample.value()
        s.compare = self.compare.isChecked()
        self.sampling.setEnabled(s.mode == "adaptive")
        if self.base_scene is None:
            return
        base = self.base_scene.lights[s.light]
        c = s.light_controls(s.light)
        c.luxels = self.luxels.currentData()
        c.pattern = None if self.pattern.currentText() == base.pattern else self.pattern.currentText()
        # sizes are edits of the light as regridded / re-placed (a mask given luxels is a disk)
        try:
            ref = base if base.is_point else light_variant(base, luxels=c.luxels, pattern=c.pattern)
        except LbvizError:
            ref = base
        rows = self._size_rows(ref)
        c.radius = c.width = c.height = c.scale = None
        c.direction = c.angular_diameter = None
        if "elevation" in rows:  # a distant light: its direction from elevation and azimuth, kept exact if unchanged
            el0, az0 = model.sky_angles(ref.direction, self.base_scene.site)
            el, az = self.elevation.value(), self.azimuth.value()
            same = np.isclose(el, el0, atol=5e-3) and (np.isclose((az - az0 + 180.0) % 360.0 - 180.0, 0.0, atol=5e-3)
                                                       or abs(el0) > 90.0 - 5e-3)
            c.direction = None if same else model.sky_direction(el, az, self.base_scene.site)
            ang = self.angular.value()
            c.angular_diameter = None if np.isclose(ang, ref.angular_diameter, rtol=0, atol=5e-4) else ang
        if "radius" in rows:
            r = self.radius.value()
            c.radius = None if np.isclose(r, ref.radius, rtol=1e-9, atol=5e-4) else r
        if rows & {"width", "height"}:
            wd0, ht0 = -2.0 * float(ref.cell_origin[0]), -2.0 * float(ref.cell_origin[1])
            wd, ht = self.width_box.value(), self.height_box.value()
            c.width = None if np.isclose(wd, wd0, rtol=1e-9, atol=5e-4) else wd
            c.height = None if np.isclose(ht, ht0, rtol=1e-9, atol=5e-4) else ht
        if "scale" in rows:
            sc = self.scale_box.value()
            c.scale = None if np.isclose(sc, 1.0, rtol=1e-12, atol=0) else sc

    def _controls_changed(self, *_):
        if self.base_scene is None:
            return
        self._read_controls()
        self._light_edited()

    def _light_edited(self):
        """After an edit: refresh what the Light group shows of it, and run (or say to)."""
        k = self.settings.light
        light = self._derived_light(k)
        self.shape_label.setText(self._shape_text(light))
        self._show_rows(light)
        self._relabel_lights()
        self._changed()

    def _changed(self):
        if self.auto.isChecked():
            self._debounce.start()
        else:
            self.stage.setText("settings changed: press Run (Ctrl+R) to update")

    def _vector_edited(self, kind, axis, value):
        """One coordinate of the light's position or aim typed: that coordinate changes, the others stay exact."""
        if self.base_scene is None:
            return
        from lightbuffer_viz.scene.variants import aim_point

        light = self._derived_light(self.settings.light)
        now = np.array(light.center if kind == "center" else aim_point(light), float)
        now[axis] = value
        self.move_light(**{kind: now})

    def move_light(self, center=None, aim=None, k=None):
        """Move light ``k`` (default the selected one) to ``center`` and / or aim it at ``aim`` (world points,
        kept at full precision): what dragging the overview's balls and typing coordinates do."""
        if self.base_scene is None:
            return False
        k = self.settings.light if k is None else int(k)
        if self.base_scene.lights[k].is_distant:
            self.statusBar().showMessage("a distant light has no position to move: set its elevation, azimuth and "
                                         "angular diameter in the Light group", 8000)
            return False
        c = self.settings.light_controls(k)
        if center is not None:
            c.center = np.array(center, float).reshape(3)
        if aim is not None:
            c.aim = np.array(aim, float).reshape(3)
        if k == self.settings.light:
            from lightbuffer_viz.scene.variants import aim_point

            light = self._derived_light(k)
            self.position.set_value(light.center)
            self.aim.set_value(aim_point(light))
        self._light_edited()
        return True

    def _widget_moved(self, kind, point):
        """A handle of the classification overview was dropped at ``point`` (VTK's end of interaction)."""
        self.statusBar().showMessage(f"light {'moved' if kind == 'center' else 'aimed'} to "
                                     f"({point[0]:.4g}, {point[1]:.4g}, {point[2]:.4g})", 5000)
        self.move_light(**{kind: np.asarray(point, float)})

    def rename_light(self, name, k=None):
        """Rename light ``k`` (default the selected one); an empty or taken name is refused (a status message)."""
        if self.base_scene is None:
            return False
        k = self.settings.light if k is None else int(k)
        name = str(name).strip()
        others = [self._derived_light(i).name for i in range(len(self.base_scene.lights)) if i != k]
        if not name or name in others:
            why = "a light needs a name" if not name else f"another light is called {name!r}"
            self.statusBar().showMessage(f"not renamed: {why} (names are unique in a scene)", 8000)
            blocker = QtCore.QSignalBlocker(self.light_name)
            self.light_name.setText(self._derived_light(k).name)
            del blocker
            return False
        if name == self._derived_light(k).name:
            return True
        self.settings.light_controls(k).name = name
        self._light_edited()
        return True

    def _commit_edits(self):
        """Make the light edits part of the base scene (before lights are added or removed, which renumber)."""
        self.base_scene = self.current_scene()
        self.settings.lights = {}

    def add_light(self, table=None, kind=None):
        """Add a light (a ``[[lights]]`` table; default one of ``kind``, the kind chosen beside *Add*: ``"disk"``,
        a disk above the scene aimed at its centre (:func:`~lightbuffer_viz.scene.writer.placed_light`), or
        ``"distant"``, the sun (:func:`model.distant_table`)) and select it."""
        from lightbuffer_viz.scene.loader import light_from_table
        from lightbuffer_viz.scene.variants import scene_with_lights
        from lightbuffer_viz.scene.writer import placed_light

        if self.base_scene is None:
            return False
        try:
            self._commit_edits()
            scene = self.base_scene
            names = {x.name for x in scene.lights}
            name = next(f"light{i}" for i in range(len(names), 10 ** 6) if f"light{i}" not in names)
            kind = kind or self.add_kind.currentData()
            if table is None and kind == "distant":
                table = model.distant_table(name, site=self.base_scene.site)
            table = table or placed_light(scene.bounds(with_lights=False), name=name)
            light = light_from_table(table, "<gui>", Path.cwd(), scene.center, len(scene.lights))
            scene = scene_with_lights(scene, scene.lights + [light])
        except LbvizError as e:
            self.show_error("Cannot add the light", str(e))
            return False
        self.settings.light = len(scene.lights) - 1
        self._set_scene(scene, self.document, keep_light=True)
        return True

    def remove_light(self, k=None):
        """Remove light ``k`` (default the selected one); the scene keeps at least one."""
        from lightbuffer_viz.scene.variants import scene_with_lights

        if self.base_scene is None or len(self.base_scene.lights) < 2:
            return False
        k = self.settings.light if k is None else int(k)
        self._commit_edits()
        lights = [x for i, x in enumerate(self.base_scene.lights) if i != k]
        sel = self.settings.light
        self.settings.light = sel - 1 if k < sel else min(sel, len(lights) - 1)
        self._set_scene(scene_with_lights(self.base_scene, lights), self.document, keep_light=True)
        return True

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

    # ------------------------------------------------------------------ meshes, saving
    def _ask_add_mesh(self):
        if self.base_scene is None:
            return
        dialog = AddMeshDialog(self, self.current_scene().bounds(with_lights=False), self._data_dir())
        if dialog.exec() == QtWidgets.QDialog.DialogCode.Accepted:
            path, translate, rotate, scale, casts, receives = dialog.values()
            if path:
                self.add_mesh(path, translate=translate, rotate_deg=rotate, scale=scale, casts_shadows=casts,
                              receives_shadows=receives)

    def add_mesh(self, path, translate=(0.0, 0.0, 0.0), rotate_deg=(0.0, 0.0, 0.0), scale=1.0,
                 casts_shadows=True, receives_shadows=True):
        """Add the mesh file ``path`` to the scene, scaled, rotated (degrees about x, then y, then z) and then
        translated, as a ``[[meshes]]`` table would (the loader reads and checks it); runs again."""
        from lightbuffer_viz.scene.writer import mesh_table, read_mesh

        if self.base_scene is None:
            return False
        scene = self.base_scene
        names = {m.name for m in scene.meshes}
        stem = Path(path).stem or "mesh"
        name = stem if stem not in names else next(f"{stem}_{i}" for i in range(2, 10 ** 6)
                                                   if f"{stem}_{i}" not in names)
        options = {}
        if not casts_shadows:
            options["casts_shadows"] = False
        if not receives_shadows:
            options["receives_shadows"] = False
        table = mesh_table(path, name=name, translate=translate, rotate_deg=rotate_deg, scale=scale, **options)
        try:
            mesh = read_mesh(path, table, scene.materials)
            scene = dataclasses.replace(scene, meshes=scene.meshes + [mesh])
        except LbvizError as e:
            self.show_error("Cannot add the mesh", str(e))
            return False
        self._set_scene(scene, self.document.with_mesh(table), keep_light=True, keep_edits=True)
        return True

    def _ask_save(self):
        if self.base_scene is None:
            return
        from lightbuffer_viz.examples import data_dir

        folder = self._data_dir()
        if data_dir().resolve() in (folder.resolve(), *folder.resolve().parents):
            folder = Path.cwd()  # not into the installed package's shipped scenes
        name = f"{Path(self.scene_path).stem}_edited.toml" if self.scene_path else "scene.toml"
        path, _ = QtWidgets.QFileDialog.getSaveFileName(self, "Save the scene", str(folder / name),
                                                        "Scene files (*.toml)")
        if path:
            self.save_scene(path)

    def save_scene(self, path):
        """Write the scene as edited (lights moved, resized, renamed, added; meshes added) as a scene file that
        ``lbviz field`` / ``lbviz render`` load back to the same scene, bit for bit."""
        from lightbuffer_viz.scene.writer import save_scene

        if self.base_scene is None:
            self.show_error("Nothing to save", "open a scene or a mesh first")
            return False
        try:
            path = Path(path)
            if path.suffix.lower() != ".toml":
                path = path.with_name(path.name + ".toml")
            save_scene(path, self.current_scene(), self.document)
        except Exception as e:
            message = str(e) if isinstance(e, LbvizError) else f"{path}: {type(e).__name__}: {e}"
            self.show_error("Cannot save the scene", message)
            return False
        self.statusBar().showMessage(f"wrote {path} (lbviz field / render {path.name} reproduce this scene)", 10000)
        return True

    # ------------------------------------------------------------------ help
    def _show_help(self, title, markdown, folder=None):
        if self.help_dialog is not None:
            self.help_dialog.close()
        self.help_dialog = HelpDialog(title, markdown, folder, self)
        self.help_dialog.show()
        return self.help_dialog

    def show_guide(self):
        from .help import guide_markdown

        text, folder = guide_markdown()
        return self._show_help("Using the lbviz window", text, folder)

    def show_teaching(self):
        from .help import teaching_markdown

        try:
            text = teaching_markdown()
        except Exception as e:  # apps.teaching missing from this copy
            text = f"The teaching steps cannot be listed here: {type(e).__name__}: {e}"
        return self._show_help("Teaching steps (lbviz teach)", text)

    def show_numbers(self):
        from .help import STATUS_NUMBERS

        return self._show_help("The numbers in the status area", STATUS_NUMBERS)

    # ------------------------------------------------------------------ running
    def run(self):
        """Start a run with the current settings, cancelling the one before (if any)."""
        self._debounce.stop()
        if self.base_scene is None:
            return None
        if self.job is not None:
            self.runner.cancel(self.job)
        self._cancel_faceted()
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
        self._cancel_faceted()

    def _cancel_faceted(self):
        if self._faceted_job is not None:
            self.runner.cancel(self._faceted_job[0])
            self._faceted_job = None

    def _start_faceted(self):
        """Compute the last results' field on the flat triangles (the terminator tab's left panel) on the worker."""
        if self._faceted_job is not None or self.results is None:
            return
        results = self.results
        job = self.runner.submit(lambda progress: model.faceted_field(results, progress))
        self._faceted_job = (job, results)

    def _set_busy(self, busy):
        self.cancel_button.setEnabled(busy)
        self.cancel_action.setEnabled(busy)

    def _on_progress(self, job, fraction, stage):
        if self._faceted_job is not None and job == self._faceted_job[0] and self.job is None:
            self.stage.setText(stage)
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
        if self._faceted_job is not None and job == self._faceted_job[0]:
            self._faceted_job = None
            self.view_tabs["terminator"].show_message(f"The field on the flat triangles failed:\n{message}")
            return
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
        if self._faceted_job is not None and job == self._faceted_job[0]:
            _, for_results = self._faceted_job
            self._faceted_job = None
            if for_results is self.results:
                self.results.faceted = results
                self.view_tabs["terminator"].dirty = True
                self.stage.setText("done")
                self._draw_current()
            return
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
        if render is None:
            return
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
            # and on top of everything, so an object in front cannot hide it: a 2-D marker at its projection
            for name, size, colour in (("probe_on_top_edge", 13, "black"), ("probe_on_top", 9, PROBE_COLOUR)):
                tab.plotter.add_actor(_overlay_marker(self.probe.point, size, colour), name=name,
                                      reset_camera=False, pickable=False)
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

    def view_options(self):
        """The :class:`lightbuffer_viz.views.ViewOptions` of the tabs: the selected light, the probed point and
        the last run's render settings (its ``B``)."""
        r = self.results
        return views.ViewOptions(light=self.settings.light,
                                 point=None if self.probe is None else tuple(self.probe.point),
                                 render=r.settings.render_settings())

    def view_cache(self):
        """What the worker already computed, handed to the registry's ``inputs`` (:data:`lightbuffer_viz.views.PIECES`):
        the field, the render and (once made) the flat-triangle field."""
        r = self.results
        return {"field": r.field, "result": r.render, "faceted": r.faceted}

    def _draw_view(self, tab):
        """Draw one tab's view from the last results through the registry (:data:`lightbuffer_viz.views.VIEWS`):
        the view's ``inputs`` from the worker's results and the probe, then its ``draw`` into the tab's plotter."""
        from lightbuffer_viz.errors import ViewError

        r = self.results
        if r is None:
            if self.job is not None:
                tab.show_message("Computing...")
            return
        scene, k, key = r.scene, self.settings.light, tab.key
        spec = views.VIEWS[key]
        why = views.unavailable(key, scene, k)
        if why is None and key in ("sampling", "render") and r.render is None:
            why = f"this view needs a render of the scene: {r.render_note}"
        if why is not None:  # one message in the tab (a distant light's light buffer, a render not built yet)
            tab.show_message(why[:1].upper() + why[1:] + ".")
            tab.dirty = False
            return
        if r.field is None and spec.needs_field:
            tab.show_message("No mesh of this scene receives shadows (receives_shadows = false on all), so there "
                             "are no fields and no point to probe: see the Sampling tab and the status area.")
            tab.dirty = False
            return
        if key == "terminator":
            try:
                views.require_curved(r.field)
            except ViewError as e:
                text = str(e)
                tab.show_message(text[:1].upper() + text[1:] + ", so there is nothing to compare.")
                tab.dirty = False
                return
            if r.faceted is None:  # computed by the worker, not here
                tab.show_message("Computing the field on the flat triangles (terminator none) to set beside "
                                 "the smooth one...")
                self._start_faceted()
                return
        QtWidgets.QApplication.setOverrideCursor(QtCore.Qt.CursorShape.WaitCursor)
        if tab.plotter is not None:
            tab.plotter.suppress_rendering = True  # one frame at the end, not one per actor added
        try:
            tab.inputs = spec.inputs(scene, self.view_options(), self.view_cache())
            spec.draw(tab.inputs, plotter=tab.plotter_for(spec.layout(scene)))
            if key == "classification":
                self._add_light_handles(tab.plotter, scene, scene.lights[k])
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

    def _add_light_handles(self, plotter, scene, light):
        """Two balls in the classification overview (subplot (0, 1)): the light's centre (orange) and a point on its
        axis (blue, :func:`model.aim_handle`); dropping the orange one moves the light there, the blue one aims the
        light at where it was dropped (:meth:`move_light`), as typing the coordinates does.  A distant light gets
        none (it has no position), only a note on how to set it."""
        from lightbuffer_viz.scene.variants import aim_point
        from lightbuffer_viz.viz.classification import overview_note

        plotter.clear_sphere_widgets()
        plotter.subplot(0, 1)
        self.light_widgets = {}
        if light.is_distant:  # no place to drag: the overview's arrow points to it, the Light group sets it
            overview_note(plotter, "a distant light: set its elevation, azimuth\nand angular diameter in the "
                          "Light group")
            plotter.subplot(0, 0)
            return
        aim = aim_point(light)
        radius = 0.035 * max(float(np.linalg.norm(light.center - aim)), scene.geometry_size)
        self.light_widgets = {}
        for kind, where in (("center", light.center), ("aim", model.aim_handle(scene, light))):
            w = plotter.add_sphere_widget(lambda point, _k=kind: self._widget_moved(_k, point), center=tuple(where),
                                          radius=radius if kind == "center" else 0.7 * radius,
                                          color=HANDLE_COLOURS[kind], selected_color="#CC79A7",
                                          test_callback=False, interaction_event="end")
            w.ScaleOff()  # the right button probes; the ball only moves
            self.light_widgets[kind] = w
        overview_note(plotter, "drag the orange ball to move the light,\nthe blue one to aim it (the light looks at it)")
        plotter.subplot(0, 0)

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
