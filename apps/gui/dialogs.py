"""Small widgets and dialogs of the window: x, y, z spin boxes, *File > Add mesh*, the Help texts."""

import math
from pathlib import Path

import numpy as np
from PySide6 import QtCore, QtWidgets

#: File dialog filters: scenes and the mesh files ``lightbuffer_viz.scene.writer.MESH_SUFFIXES`` reads
MESH_PATTERNS = "*.stl *.ply *.obj *.vtp *.vtk"
OPEN_FILTER = (f"Scenes and meshes (*.toml {MESH_PATTERNS});;Scene files (*.toml);;"
               f"Mesh files ({MESH_PATTERNS});;All files (*)")
MESH_FILTER = f"Mesh files ({MESH_PATTERNS});;All files (*)"
#: coordinates the spin boxes take (scene units)
COORDINATE_RANGE = 1e12


def decimals_for(size):
    """Decimals that show a scene of diagonal ``size`` to about 1/10,000 of it (2 to 10)."""
    if not size > 0:
        return 3
    return int(min(10, max(2, 4 - math.floor(math.log10(size)))))


class Vec3Edit(QtWidgets.QWidget):
    """Three spin boxes x, y, z in a row; ``edited(axis, value)`` when the user changes one."""

    edited = QtCore.Signal(int, float)

    def __init__(self, tooltip, parent=None):
        super().__init__(parent)
        row = QtWidgets.QHBoxLayout(self)
        row.setContentsMargins(0, 0, 0, 0)
        row.setSpacing(2)
        self.boxes = []
        for axis, name in enumerate("xyz"):
            box = QtWidgets.QDoubleSpinBox(decimals=3, minimum=-COORDINATE_RANGE, maximum=COORDINATE_RANGE,
                                           singleStep=0.1)
            box.setToolTip(f"{tooltip}: {name} (scene units)")
            box.setKeyboardTracking(False)  # one change per typed number, not per digit
            box.setMinimumWidth(40)
            box.setSizePolicy(QtWidgets.QSizePolicy.Policy.Expanding, QtWidgets.QSizePolicy.Policy.Fixed)
            box.valueChanged.connect(lambda v, a=axis: self.edited.emit(a, float(v)))
            row.addWidget(box)
            self.boxes.append(box)

    def value(self):
        return np.array([b.value() for b in self.boxes])

    def set_value(self, xyz, decimals=None, step=None):
        """Show ``xyz`` (without emitting ``edited``)."""
        for b, x in zip(self.boxes, np.asarray(xyz, float)):
            blocker = QtCore.QSignalBlocker(b)
            if decimals is not None:
                b.setDecimals(decimals)
            if step is not None:
                b.setSingleStep(step)
            b.setValue(float(x))
            del blocker


class AddMeshDialog(QtWidgets.QDialog):
    """*File > Add mesh*: a mesh file, its position (translation), rotation (degrees about x, then y, then z)
    and scale, and whether it casts and receives shadows; the scene's loader does the rest.

    ``scene_bounds`` ((2, 3)) prefill the position: a file picked is set on the scene's floor at its
    centre (its box's bottom centre on the scene box's bottom centre, at the current scale and rotation).
    """

    def __init__(self, parent=None, scene_bounds=None, folder=""):
        super().__init__(parent)
        self.setWindowTitle("Add a mesh to the scene")
        self.scene_bounds = None if scene_bounds is None else np.asarray(scene_bounds, float)
        self.folder = str(folder)
        self._mesh_bounds = None
        form = QtWidgets.QFormLayout(self)
        row = QtWidgets.QHBoxLayout()
        self.file = QtWidgets.QLineEdit()
        self.file.setPlaceholderText("a .stl, .ply, .obj, .vtp or .vtk file")
        browse = QtWidgets.QPushButton("Browse...")
        browse.clicked.connect(self._browse)
        row.addWidget(self.file, 1)
        row.addWidget(browse)
        form.addRow("file", row)
        self.info = QtWidgets.QLabel("")
        self.info.setWordWrap(True)
        form.addRow(self.info)
        size = 1.0 if self.scene_bounds is None else float(np.linalg.norm(np.ptp(self.scene_bounds, axis=0)))
        self.translate = Vec3Edit("position: translation after scaling and rotating")
        self.translate.set_value((0, 0, 0), decimals_for(size), size / 100)
        self.rotate = Vec3Edit("rotation in degrees about the world axis (x first, then y, then z)")
        for b in self.rotate.boxes:
            b.setRange(-360.0, 360.0)
            b.setDecimals(1)
            b.setSingleStep(15.0)
        self.scale = QtWidgets.QDoubleSpinBox(decimals=6, minimum=1e-6, maximum=1e6, value=1.0, singleStep=0.1)
        self.scale.setToolTip("uniform scale about the file's origin, applied first")
        self.casts = QtWidgets.QCheckBox("casts shadows")
        self.casts.setChecked(True)
        self.receives = QtWidgets.QCheckBox("receives shadows")
        self.receives.setChecked(True)
        form.addRow("position", self.translate)
        form.addRow("rotation (deg)", self.rotate)
        form.addRow("scale", self.scale)
        place = QtWidgets.QPushButton("Place on the scene's floor, at its centre")
        place.setToolTip("set the position so the mesh (scaled and rotated as above) stands at the middle of "
                         "the scene, its lowest point on the scene's lowest point")
        place.clicked.connect(self.place)
        form.addRow(place)
        flags = QtWidgets.QHBoxLayout()
        flags.addWidget(self.casts)
        flags.addWidget(self.receives)
        form.addRow(flags)
        buttons = QtWidgets.QDialogButtonBox(QtWidgets.QDialogButtonBox.StandardButton.Ok
                                             | QtWidgets.QDialogButtonBox.StandardButton.Cancel)
        buttons.accepted.connect(self.accept)
        buttons.rejected.connect(self.reject)
        form.addRow(buttons)
        self.file.editingFinished.connect(self._file_changed)

    def _browse(self):
        path, _ = QtWidgets.QFileDialog.getOpenFileName(self, "Add a mesh file", self.folder, MESH_FILTER)
        if path:
            self.file.setText(path)
            self._file_changed()

    def _file_changed(self):
        """Read the file's box (the loader checks it); on success place it on the floor."""
        from lightbuffer_viz.errors import LbvizError
        from lightbuffer_viz.scene.writer import read_mesh

        path = self.file.text().strip()
        self._mesh_bounds = None
        if not path:
            self.info.setText("")
            return
        try:
            mesh = read_mesh(path)
        except LbvizError as e:
            self.info.setText(f"<span style='color:#B00020'>{e}</span>")
            return
        self._mesh_bounds = mesh.bounds()
        ext = np.ptp(self._mesh_bounds, axis=0)
        self.info.setText(f"{mesh.n_faces:,} triangles; in the file {ext[0]:.4g} x {ext[1]:.4g} x {ext[2]:.4g} "
                          "(x, y, z; z is up)")
        self.place()

    def place(self):
        """Set the position so the transformed mesh's bottom centre sits on the scene box's bottom centre."""
        if self._mesh_bounds is None or self.scene_bounds is None:
            return
        from lightbuffer_viz.scene.mesh import Mesh

        lo, hi = self._mesh_bounds
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        box = Mesh(corners, np.zeros((0, 3), np.int64)).transformed(scale=self.scale.value(),
                                                                    rotate_deg=self.rotate.value())
        blo, bhi = box.vertices.min(axis=0), box.vertices.max(axis=0)
        slo, shi = self.scene_bounds
        target = np.array([0.5 * (slo[0] + shi[0]), 0.5 * (slo[1] + shi[1]), slo[2]])
        here = np.array([0.5 * (blo[0] + bhi[0]), 0.5 * (blo[1] + bhi[1]), blo[2]])
        self.translate.set_value(target - here)

    def values(self):
        """``(path, translate, rotate_deg, scale, casts_shadows, receives_shadows)``."""
        return (self.file.text().strip(), self.translate.value(), self.rotate.value(), self.scale.value(),
                self.casts.isChecked(), self.receives.isChecked())


class HelpDialog(QtWidgets.QDialog):
    """A non-modal window showing Markdown (the Help menu's texts)."""

    def __init__(self, title, markdown, folder=None, parent=None):
        super().__init__(parent)
        self.setWindowTitle(title)
        self.resize(820, 700)
        box = QtWidgets.QVBoxLayout(self)
        self.browser = QtWidgets.QTextBrowser()
        self.browser.setOpenExternalLinks(True)
        if folder is not None:
            self.browser.setSearchPaths([str(Path(folder))])
        self.browser.setMarkdown(markdown)
        self._fit_images(760)
        box.addWidget(self.browser)
        close = QtWidgets.QDialogButtonBox(QtWidgets.QDialogButtonBox.StandardButton.Close)
        close.rejected.connect(self.close)
        box.addWidget(close)
        self.markdown = markdown

    def _fit_images(self, width):
        """Show pictures at most ``width`` pixels wide (the README's are screenshots of a whole window)."""
        from PySide6 import QtGui

        doc = self.browser.document()
        block = doc.begin()
        while block.isValid():
            it = block.begin()
            while not it.atEnd():
                frag = it.fragment()
                fmt = frag.charFormat()
                if frag.isValid() and fmt.isImageFormat():
                    image = fmt.toImageFormat()
                    res = doc.resource(QtGui.QTextDocument.ResourceType.ImageResource, QtCore.QUrl(image.name()))
                    natural = res.width() if isinstance(res, QtGui.QImage) else 0
                    if not natural or natural > width:
                        image.setWidth(width)
                        cursor = QtGui.QTextCursor(doc)
                        cursor.setPosition(frag.position())
                        cursor.setPosition(frag.position() + frag.length(), QtGui.QTextCursor.MoveMode.KeepAnchor)
                        cursor.setCharFormat(image)
                it += 1
            block = block.next()
