"""PyVista views and image export.  Views only draw: occlusion, fields and renders are computed by their callers
(:mod:`lightbuffer_viz.views` computes each view's inputs).

Import :func:`ensure_offscreen` (or any view) before creating a render
window: on a machine without a display it selects VTK's EGL window, which
renders headless (Debian ``libegl1 libgl1-mesa-dri``).
"""

import os


def ensure_offscreen() -> None:
    """Pick a headless VTK render window when there is no X display (call before pyvista renders).

    Without ``DISPLAY`` and with no ``VTK_DEFAULT_OPENGL_WINDOW`` already set, it sets that variable to
    ``vtkEGLRenderWindow``; otherwise it changes nothing.
    """
    if not os.environ.get("DISPLAY") and "VTK_DEFAULT_OPENGL_WINDOW" not in os.environ:
        os.environ["VTK_DEFAULT_OPENGL_WINDOW"] = "vtkEGLRenderWindow"
