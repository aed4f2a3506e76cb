"""The desktop analysis GUI: ``lbviz gui [SCENE.toml | MESH.stl|.ply|.obj|.vtp|.vtk]`` (Qt through pyvistaqt
and PySide6).

- :mod:`.model` — settings, the computation and its results, without Qt;
- :mod:`.worker` — runs computations on a worker thread with progress and cancel;
- :mod:`.window` — the main window: controls, one tab per view, probe, exports, dialogs;
- :mod:`.dialogs` — coordinate boxes, *Add mesh*, the Help windows; :mod:`.help` — the Help texts.

The views are the registry's (:data:`lightbuffer_viz.views.VIEWS`, as ``lbviz view``), drawn into embedded plotters.
"""

import os
import sys


def display_available():
    """True where Qt can open windows here: an X display (``DISPLAY``) or Wayland."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def main(scene_path=None, screenshot=None, view=None, ground=True):
    """Open the analysis window (optionally on ``scene_path``: a scene file, or a mesh file made into a scene,
    with a ground under it unless ``ground`` is False) and run Qt's event loop; returns the exit code.

    With ``screenshot`` (a .png path), the window shows tab ``view`` (a view name
    as ``lbviz view --view``; default the first) once the first run is drawn (and
    that tab with it), saves a picture of the whole window there and quits: for
    documentation and for checking a set-up.
    """
    if not display_available():
        print("lbviz gui: error: no display (DISPLAY is not set). Run it on a desktop, or under a virtual "
              "screen: xvfb-run -a lbviz gui ...", file=sys.stderr)
        return 2
    from PySide6 import QtWidgets

    from .window import Window

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication(sys.argv[:1])
    app.setApplicationName("lbviz")
    win = Window(scene_path, ground=ground)
    win.show()
    if screenshot is not None:
        from PySide6 import QtCore

        status = {"code": 1, "waited": 0}

        def shoot():
            from lightbuffer_viz.io import atomic_path

            if view is not None:
                win.tabs.setCurrentWidget(win.view_tabs[view])
            tab = win.tabs.currentWidget()
            if tab.dirty and status["waited"] < 600:  # a tab drawn after more work (the terminator's second field)
                status["waited"] += 1
                QtCore.QTimer.singleShot(200, shoot)
                return
            for _ in range(5):
                app.processEvents()
            with atomic_path(screenshot) as tmp:
                if not win.grab().save(str(tmp)):
                    raise OSError(f"{screenshot}: could not write the screenshot")
            status["code"] = 0
            print(f"wrote {screenshot}")
            win.close()

        def failed(*_):
            msg = win.error_box.text() if win.error_box is not None else "the run failed"
            print(f"lbviz gui: error: {msg}", file=sys.stderr)
            win.close()

        win.computed.connect(lambda: QtCore.QTimer.singleShot(200, shoot))
        win.runner.failed.connect(lambda *_: QtCore.QTimer.singleShot(0, failed))
        if win.base_scene is None:
            QtCore.QTimer.singleShot(0, failed)
        app.exec()
        return status["code"]
    return app.exec()
