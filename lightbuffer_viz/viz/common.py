"""What every view shares: headless set-up, the scene's camera, state colours, lights in 3-D, export.

Views never compute occlusion, fields or renders themselves: they take what their callers computed
(``lightbuffer_viz.fields``, ``lightbuffer_viz.render``, ``ShadowSetup.explain``, gathered per view by
:mod:`lightbuffer_viz.views`) and only draw it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import ViewError
from . import ensure_offscreen

if TYPE_CHECKING:
    import os
    from collections.abc import Sequence

    import pyvista
    from numpy.typing import ArrayLike

    from ..scene.light import AreaLight
    from ..scene.scene import Scene

#: state -> (name, colour): colour-blind-safe (Okabe–Ito) and ordered light to dark
STATES = ((0, "lit", "#F0E442"), (1, "penumbra", "#E69F00"), (2, "umbra", "#0072B2"))
#: perceptually uniform, reversed so lit (0) is light and umbra (1) is dark, like a shadow
OCCLUSION_CMAP = "magma_r"
BACKGROUND = "white"
TEXT = "black"


def new_plotter(off_screen: bool = True, window_size: tuple[int, int] = (1024, 768), shape: tuple[int, int] = (1, 1),
                plotter: pyvista.Plotter | None = None, **kw) -> pyvista.Plotter:
    """A :class:`pyvista.Plotter` ready for headless export (``off_screen``) or an interactive window.

    With ``plotter`` (an existing plotter of the same ``shape``, e.g. a
    ``pyvistaqt.QtInteractor`` in the desktop GUI), that plotter is cleared
    and returned instead, so every view can draw into an embedded widget;
    ``off_screen``, ``window_size`` and ``kw`` are then ignored.

    Parameters
    ----------
    off_screen : bool, default True
        Render headless (:func:`~lightbuffer_viz.viz.ensure_offscreen` is called first).
    window_size : (int, int), default (1024, 768)
        Window size in pixels.
    shape : (int, int), default (1, 1)
        Subplot rows and columns.
    plotter : pyvista.Plotter, optional
        A plotter to clear and reuse.
    **kw
        Passed to :class:`pyvista.Plotter` (e.g. ``col_weights``).

    Returns
    -------
    pyvista.Plotter
        With a white background and subplot (0, 0) active.

    Raises
    ------
    ViewError
        When ``plotter`` has another shape.
    """
    if plotter is not None:
        if tuple(plotter.shape) != tuple(shape):
            raise ViewError(f"this view needs a plotter of shape {tuple(shape)}, got {tuple(plotter.shape)}")
        plotter.clear()
        plotter.enable_lightkit()  # clear() removed the lights
        for r in plotter.renderers:
            r.reset_camera()
        plotter.subplot(0, 0)
        plotter.set_background(BACKGROUND)
        return plotter
    if off_screen:
        ensure_offscreen()
    import pyvista as pv

    p = pv.Plotter(off_screen=off_screen, window_size=list(window_size), shape=shape, border=False, **kw)
    p.set_background(BACKGROUND)
    return p


def attach(plotter: pyvista.Plotter, name: str, value: object) -> None:
    """Keep ``value`` on ``plotter`` as attribute ``name`` (what the view drew, for tests and the GUI), new or not.

    PyVista refuses new attributes unless set through ``set_new_attribute``,
    which in turn cannot set them on a Qt plotter (``pyvistaqt.QtInteractor``);
    there the instance dictionary takes it.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The plotter.
    name : str
        The attribute's name.
    value : object
        What to keep.
    """
    import pyvista as pv

    if hasattr(plotter, name):  # drawn into before: replace it
        setattr(plotter, name, value)
        return
    try:
        pv.set_new_attribute(plotter, name, value)
    except TypeError:
        plotter.__dict__[name] = value


def apply_camera(plotter: pyvista.Plotter, scene: Scene, zoom: float = 1.0) -> None:
    """Use the scene's camera (eye, look-at, up, vertical fov) if it has one, else an isometric view.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The plotter (its active renderer is set).
    scene : Scene
        The scene whose camera is used.
    zoom : float, default 1.0
        Zoom factor applied after.
    """
    cam = scene.camera
    if cam is None:
        plotter.view_isometric()
    else:
        plotter.camera_position = [tuple(cam.eye), tuple(cam.look_at), tuple(cam.up)]
        plotter.camera.view_angle = cam.fov
    if zoom != 1.0:
        plotter.camera.zoom(zoom)


def scene_polydata(scene: Scene, meshes: Sequence[int] | None = None) -> pyvista.PolyData:
    """The scene's meshes (all, or the indices given) as one PolyData with a ``mesh_id`` cell array.

    Parameters
    ----------
    scene : Scene
        The scene.
    meshes : sequence of int, optional
        Indices of the meshes to include (default all; at least one).

    Returns
    -------
    pyvista.PolyData
        The merged triangles; cell array ``mesh_id`` (int32) is each triangle's mesh index.
    """
    import pyvista as pv

    parts = []
    for k in range(len(scene.meshes)) if meshes is None else meshes:
        m = scene.meshes[k]
        pd = pv.PolyData(m.vertices, np.hstack([np.full((m.n_faces, 1), 3), m.faces]).ravel())
        pd.cell_data["mesh_id"] = np.full(m.n_faces, k, np.int32)
        parts.append(pd)
    return pv.merge(parts) if len(parts) > 1 else parts[0]


def light_luxels_polydata(light: AreaLight, visible: ArrayLike | None = None) -> pyvista.PolyData:
    """The light's luxels in 3-D as small squares on its plane (``visible`` -> cell array ``visible``).

    Parameters
    ----------
    light : AreaLight
        The light.
    visible : (L,) array_like of bool, optional
        Luxel visibility in luxel order, stored as cell array ``visible`` (uint8).

    Returns
    -------
    pyvista.PolyData
        One quad per luxel, in luxel order (a small marker for a point light).
    """
    import pyvista as pv

    xy = light.luxel_offsets()
    dx, dy = light.cell_size
    if dx <= 0:  # a point light: draw a small marker
        dx = dy = 0.05 * max(1e-9, float(np.linalg.norm(light.center)))
    hx, hy = 0.45 * dx, 0.45 * dy
    corners = np.array([[-hx, -hy], [hx, -hy], [hx, hy], [-hx, hy]])
    pts2 = (xy[:, None, :] + corners[None]).reshape(-1, 2)
    pts = light.center + pts2[:, :1] * light.u + pts2[:, 1:] * light.v
    n = len(xy)
    faces = np.hstack([np.full((n, 1), 4), np.arange(4 * n).reshape(n, 4)]).ravel()
    pd = pv.PolyData(pts, faces)
    if visible is not None:
        pd.cell_data["visible"] = np.asarray(visible, np.uint8)
    return pd


def light_outline_polydata(light: AreaLight) -> pyvista.PolyData:
    """The light's outline (disk, rectangle or polygon) as a closed line in 3-D.

    Parameters
    ----------
    light : AreaLight
        The light.

    Returns
    -------
    pyvista.PolyData
        A closed polyline (world coordinates).
    """
    import pyvista as pv

    pts = light.outline_world(64)
    return pv.lines_from_points(np.vstack([pts, pts[:1]]))


def save_screenshot(plotter: pyvista.Plotter, path: str | os.PathLike) -> None:
    """Render ``plotter`` to a PNG atomically (temporary file, then rename) and close it.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The plotter (made ``off_screen``).
    path : str or os.PathLike
        The PNG file (its folder is made if needed).
    """
    from ..io import atomic_path

    with atomic_path(path) as tmp:
        plotter.screenshot(str(tmp))
    plotter.close()


def count(n: int, singular: str, plural: str | None = None) -> str:
    """``"1 triangle"``, ``"3 triangles"``: a count with its noun in the right number.

    Parameters
    ----------
    n : int
        The count.
    singular : str
        The noun for one.
    plural : str or None
        The noun for other counts (default ``singular + "s"``).

    Returns
    -------
    str
    """
    return f"{n:,} {singular if n == 1 else (plural or singular + 's')}"
