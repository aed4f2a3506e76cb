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


#: background of the 3-D panels: a pale blue-grey, so where a scene's ground ends reads as sky, not as a hole
BACKGROUND_3D = "#E4E9EF"
#: the backing behind titles and captions (white, nearly opaque): text reads on a dark ceiling as on white
TEXT_BACKING = ((1.0, 1.0, 1.0), 0.85)


def back_text(actor: object) -> object:
    """Give a text actor (``vtkTextActor`` or ``vtkCornerAnnotation``) a nearly opaque white backing.

    Parameters
    ----------
    actor : vtkTextActor or vtkCornerAnnotation
        What ``plotter.add_text`` returned.

    Returns
    -------
    object
        The same actor.
    """
    tp = actor.GetTextProperty()
    colour, opacity = TEXT_BACKING
    tp.SetBackgroundColor(*colour)
    tp.SetBackgroundOpacity(opacity)
    return actor


def add_title(plotter: pyvista.Plotter, text: str, position: str | tuple = "upper_left", font_size: int = 11,
              name: str = "title", **kw) -> object:
    """``plotter.add_text`` in :data:`TEXT` colour on a white backing (:func:`back_text`).

    Parameters
    ----------
    plotter : pyvista.Plotter
        The plotter (its active renderer).
    text : str
        The text.
    position : str or (float, float), default "upper_left"
        As ``add_text``'s ``position``.
    font_size : int, default 11
        Font size.
    name : str, default "title"
        The actor's name.
    **kw
        More ``add_text`` keywords (e.g. ``font="courier"``).

    Returns
    -------
    vtkTextActor or vtkCornerAnnotation
        The text actor.
    """
    kw.setdefault("color", TEXT)
    return back_text(plotter.add_text(text, position=position, font_size=font_size, name=name, **kw))


def light_size(light: AreaLight) -> str:
    """The light's shape and size for a caption: ``"disk of radius 0.5"``, ``"round mask of radius 0.5"``,
    ``"rectangle 1 x 0.5"``, ``"point"``.

    Parameters
    ----------
    light : AreaLight
        The light.

    Returns
    -------
    str
    """
    x0, x1, y0, y1 = light.extent
    if light.is_distant:
        return f"distant, {light.angular_diameter:g}\N{DEGREE SIGN} across"
    if light.is_point and not x1 > x0:
        return "point"
    if light.shape == "disk" and light.radius is not None:
        return f"disk of radius {light.radius:g}"
    if light.shape == "mask" and light.radius is not None:
        return f"round mask of radius {light.radius:g}"
    return f"{light.shape} {x1 - x0:.3g} x {y1 - y0:.3g}"


def nice_ticks(lo: float, hi: float, integer: bool = False, n: int = 6) -> np.ndarray:
    """Round tick values from ``lo`` to about ``hi``: 0, 0.2, ... 1 for [0, 1]; whole numbers for counts.

    The last tick is at or above ``hi`` (so a colour range ending there ends on a labelled tick).

    Parameters
    ----------
    lo, hi : float
        The range.
    integer : bool, default False
        Whole-number steps only.
    n : int, default 6
        About how many ticks.

    Returns
    -------
    (K,) float64 ndarray
        Increasing ticks, ``ticks[0] == lo`` when ``lo`` is a multiple of the step.
    """
    from matplotlib.ticker import MaxNLocator

    hi = max(float(hi), float(lo) + (1.0 if integer else 1e-12))
    t = MaxNLocator(nbins=max(1, n - 1), integer=integer, steps=[1, 2, 2.5, 5, 10]).tick_values(lo, hi)
    t = t[t >= lo - 1e-9 * (hi - lo)]
    keep = np.flatnonzero(t >= hi - 1e-9 * (hi - lo))
    return np.asarray(t[: keep[0] + 1] if len(keep) else t, np.float64)


def add_colour_bar(plotter: pyvista.Plotter, title: str, ticks: ArrayLike, fmt: str = "%.1f",
                   vertical: bool = False, font_size: int = 14, position_x: float = 0.15, position_y: float = 0.03,
                   width: float = 0.7, height: float = 0.08, name: str = "colour_bar") -> object:
    """A colour bar with labels at exactly ``ticks``, its title clear of them.

    The title is its own text actor (``<name>_title``) centred over the bar's box: VTK's own title touches
    the tick labels.  Horizontal: the tick labels under the colour strip; vertical: beside it.  The colour
    range should be ``(ticks[0], ticks[-1])``.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The plotter; the bar is for the mapper added last, in the active renderer.
    title : str
        The bar's title.
    ticks : array_like of float
        Where its labels go (e.g. :func:`nice_ticks`).
    fmt : str, default "%.1f"
        The labels' format.
    vertical : bool, default False
        Orientation.
    font_size : int, default 14
        Title and label font size (pixels).
    position_x, position_y : float, default 0.15, 0.03
        The bar's lower-left corner (strip and labels), normalised viewport coordinates.
    width, height : float, default 0.7, 0.08
        Its extent, normalised viewport coordinates (the title goes above it when horizontal).
    name : str, default "colour_bar"
        The name of the title's actor is ``<name>_title``.

    Returns
    -------
    vtkScalarBarActor
        The bar.
    """
    from vtkmodules.vtkCommonCore import vtkDoubleArray

    bar = plotter.add_scalar_bar(title=title, n_labels=len(ticks), fmt=fmt, color=TEXT, vertical=vertical,
                                 title_font_size=font_size, label_font_size=font_size,
                                 unconstrained_font_size=True, position_x=position_x, position_y=position_y,
                                 width=width, height=height)
    arr = vtkDoubleArray()
    for t in np.asarray(ticks, float):
        arr.InsertNextValue(float(t))
    bar.SetCustomLabels(arr)
    bar.SetUseCustomLabels(True)
    if not vertical:
        bar.SetTextPositionToPrecedeScalarBar()  # the labels under the strip
    bar.SetTitle("")  # (PyVista keeps the bar under its title; VTK draws none, the text actor below does)
    lift = 0.006 if not vertical else 0.006 + 0.75 * font_size / max(1, plotter.window_size[1])  # over the top label
    t = plotter.add_text(title, position=(position_x + 0.5 * width, position_y + height + lift), viewport=True,
                         font_size=font_size, color=TEXT, name=f"{name}_title")
    tp = t.GetTextProperty()
    tp.SetFontSize(font_size)
    tp.SetJustificationToCentered()
    tp.SetVerticalJustificationToBottom()
    return bar
