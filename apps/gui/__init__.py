"""The desktop analysis GUI: ``lbviz gui [SCENE.toml]`` (Qt through pyvistaqt and PySide6).

- :mod:`.model` — settings, the computation and its results, without Qt;
- :mod:`.worker` — runs computations on a worker thread with progress and cancel;
- :mod:`.window` — the main window: controls, one tab per view, probe, exports, dialogs.

The views are :mod:`lightbuffer_viz.viz`'s own, drawn into embedded plotters.
"""

import os
import sys


def display_available():
    """True where Qt can open windows here: an X display (``DISPLAY``) or Wayland."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def main(scene_path=None):
    """Open the analysis window (optionally on ``scene_path``) and run Qt's event loop; returns the exit code."""
    if not display_available():
        print("lbviz gui: error: no display (DISPLAY is not set). Run it on a desktop, or under a virtual "
              "screen: xvfb-run -a lbviz gui ...", file=sys.stderr)
        return 2
    from PySide6 import QtWidgets

    from .window import Window

    app = QtWidgets.QApplication.instance() or QtWidgets.QApplication(sys.argv[:1])
    app.setApplicationName("lbviz")
    win = Window(scene_path)
    win.show()
    return app.exec()
