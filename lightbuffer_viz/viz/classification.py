"""Classification view: every receiver vertex lit / penumbra / umbra for one light.

Left: the scene through its own camera, receivers coloured by ``state_<k>``
of a field from :func:`lightbuffer_viz.fields.scene_field` (categorical
colours :data:`common.STATES`), a legend with each state's share of the
vertices.  Right: an overview that frames the scene *and* the light (which
is usually far outside the scene camera's view), the light drawn as its
luxels and outline, with a line from the light's centre to where it aims.

The view only draws: the states come from the field (i.e. the engine).
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ViewError
from . import common

if TYPE_CHECKING:
    from collections.abc import Sequence

    import pyvista
    from vtkmodules.vtkRenderingAnnotation import vtkLegendBoxActor

    from ..scene.light import AreaLight
    from ..scene.scene import Scene

#: grey of meshes that do not receive shadows (drawn for context only)
NON_RECEIVER = "#B8B8B8"
#: colour of the luxels and outline of the light
LIGHT_FILL = "#FFD21F"
LIGHT_EDGE = "#7A5C00"


def state_shares(field: pyvista.PolyData, light: int = 0) -> np.ndarray:
    """(3,) float64: shares of the field's surface area lit, in penumbra, in umbra for ``light``.

    See :func:`lightbuffer_viz.fields.state_area_shares`.

    Parameters
    ----------
    field : pyvista.PolyData
        A field with point array ``state_<light>``.
    light : int, default 0
        Light index.

    Returns
    -------
    (3,) float64 ndarray
        In the order of :data:`common.STATES`.
    """
    from ..fields import state_area_shares

    shares = state_area_shares(field, light)
    return np.array([shares[s] for s, _, _ in common.STATES])


def legend_labels(field: pyvista.PolyData, light: int = 0) -> list[tuple[str, str]]:
    """The legend's entries ``[(label, colour), ...]``, one per state, e.g. ``"penumbra   3.5 % of area"``.

    Parameters
    ----------
    field : pyvista.PolyData
        A field with point array ``state_<light>``.
    light : int, default 0
        Light index.

    Returns
    -------
    list of (str, str)
        Label and ``"#RRGGBB"`` colour of each state.
    """
    shares = state_shares(field, light)
    return [(f"{name:<8} {100.0 * s:5.1f} % of area", colour)
            for (_, name, colour), s in zip(common.STATES, shares)]


def legend_actor(entries: Sequence[tuple[str, str]], position: tuple[float, float] = (0.02, 0.03),
                 size: tuple[float, float] = (0.42, 0.15)) -> vtkLegendBoxActor:
    """A ``vtkLegendBoxActor``: black text, each entry's colour as a solid swatch (readable for yellow).

    VTK colours an entry's text with the entry colour, which makes a light yellow unreadable on white;
    the swatch is therefore an icon and the text black.

    Parameters
    ----------
    entries : sequence of (str, str)
        ``[(label, colour), ...]``; colours as PyVista accepts them.
    position : (float, float), default (0.02, 0.03)
        Lower-left corner, normalised viewport coordinates.
    size : (float, float), default (0.42, 0.15)
        Extent, normalised viewport coordinates.

    Returns
    -------
    vtkLegendBoxActor
        The actor (not yet added); attribute ``lbviz_labels`` lists the labels.
    """
    import pyvista as pv
    from vtkmodules.vtkRenderingAnnotation import vtkLegendBoxActor

    leg = vtkLegendBoxActor()
    leg.SetNumberOfEntries(len(entries))
    for i, (label, colour) in enumerate(entries):
        rgb = (np.array(pv.Color(colour).int_rgb) * np.ones((16, 16, 1))).astype(np.uint8)
        icon = pv.ImageData(dimensions=(16, 16, 1))
        icon.point_data["rgb"] = rgb.reshape(-1, 3)
        leg.SetEntry(i, icon, label, (0.0, 0.0, 0.0))
    leg.GetPositionCoordinate().SetCoordinateSystemToNormalizedViewport()
    leg.GetPositionCoordinate().SetValue(*position)
    leg.GetPosition2Coordinate().SetCoordinateSystemToNormalizedViewport()
    leg.GetPosition2Coordinate().SetValue(*size)
    leg.UseBackgroundOn()
    leg.SetBackgroundColor(1.0, 1.0, 1.0)
    leg.SetBackgroundOpacity(0.9)
    leg.BorderOn()
    leg.GetEntryTextProperty().SetFontFamilyToCourier()
    leg.GetEntryTextProperty().SetColor(0.0, 0.0, 0.0)
    leg.lbviz_labels = [label for label, _ in entries]
    return leg


def _state_cmap():
    from matplotlib.colors import ListedColormap

    return ListedColormap([c for _, _, c in common.STATES])


def _light_index(scene, light):
    if isinstance(light, str):
        lt = scene.light(light)
        return next(k for k, x in enumerate(scene.lights) if x is lt)
    scene.light(light)  # validates
    return int(light)


def _draw_scene(p, scene, field, k, lit_style=True, culling=None):
    """Receivers coloured by state, non-receivers grey; returns the receivers' actor.

    ``culling="back"`` (the overview): faces seen from behind are not drawn, so the walls of a room
    seen from outside open like a doll's house and show the light inside."""
    others = [i for i in range(len(scene.meshes)) if i not in scene.receivers() and scene.meshes[i].n_faces]
    if others:
        p.add_mesh(common.scene_polydata(scene, others), color=NON_RECEIVER, smooth_shading=True,
                   culling=culling, name="non_receivers")
    mesh = field.copy()
    mesh.point_data["state"] = np.asarray(field.point_data[f"state_{k}"]).astype(np.float64)
    mesh.set_active_scalars("state")
    return p.add_mesh(mesh, scalars="state", cmap=_state_cmap(), clim=(-0.5, 2.5), n_colors=3,
                      show_scalar_bar=False, smooth_shading=True, interpolate_before_map=True,
                      ambient=0.35 if lit_style else 0.2, diffuse=0.7, culling=culling, name="receivers")


def _draw_light(p, light):
    lux = p.add_mesh(common.light_luxels_polydata(light), color=LIGHT_FILL, lighting=False,
                     name="light_luxels")
    out = p.add_mesh(common.light_outline_polydata(light), color=LIGHT_EDGE, line_width=3,
                     lighting=False, name="light_outline")
    return lux, out


def overview_camera(p: pyvista.Plotter, scene: Scene, light: AreaLight) -> None:
    """Frame the scene and the light together, looking across the light's direction.

    Parameters
    ----------
    p : pyvista.Plotter
        The plotter (its active renderer's camera is set).
    scene : Scene
        The scene.
    light : AreaLight
        The light to frame with it.
    """
    centre = np.asarray(scene.center, float)
    lc = np.asarray(light.center, float)
    axis = lc - centre
    dist = float(np.linalg.norm(axis)) or 1.0
    up = np.asarray(scene.camera.up if scene.camera is not None else (0.0, 0.0, 1.0), float)
    # look perpendicular to the light's direction (so its distance reads), from the scene camera's side
    side = np.cross(axis, up)
    if np.linalg.norm(side) < 1e-9 * dist:
        side = np.cross(axis, [1.0, 0.0, 0.0])
    side /= np.linalg.norm(side)
    if scene.camera is not None and np.dot(np.asarray(scene.camera.eye) - centre, side) < 0:
        side = -side
    focal = 0.5 * (centre + lc)
    # swing a little past the scene (so the light's emitting face, which faces the scene, is seen
    # obliquely rather than edge-on) and up (so the ground is not seen edge-on)
    ahat = axis / dist
    view_up = up - np.dot(up, side) * side
    view_up /= np.linalg.norm(view_up) or 1.0
    eye = focal + 2.5 * dist * (side - 0.6 * ahat + 0.6 * view_up)
    p.camera_position = [tuple(eye), tuple(focal), tuple(view_up)]
    p.reset_camera()
    if dist > scene.geometry_size:  # a far light: the framing leaves room, fill it; a near one (a room) fits as is
        p.camera.zoom(1.3)


#: the overview's lower part that holds the legend (normalised viewport height): the overview's content
#: is framed above it
OVERVIEW_LEGEND = 0.2


#: subplot layout of the view (the GUI makes its embedded plotter with it)
LAYOUT = {"shape": (1, 2), "col_weights": [2.2, 1]}


def classification_plotter(scene: Scene, field: pyvista.PolyData, light: int | str = 0, off_screen: bool = True,
                           window_size: tuple[int, int] = (1200, 900),
                           plotter: pyvista.Plotter | None = None) -> pyvista.Plotter:
    """A :class:`pyvista.Plotter`: receivers lit / penumbra / umbra for one light of ``scene``.

    Parameters
    ----------
    scene : Scene
        The scene the field was computed for.
    field : pyvista.PolyData
        From :func:`lightbuffer_viz.fields.scene_field` (arrays ``state_<k>``).
    light : int or str, default 0
        Light index or name.
    off_screen : bool, default True
        True renders headless (export / tests); False opens a window on ``show()``.
    window_size : (int, int), default (1200, 900)
        Window size in pixels.
    plotter : pyvista.Plotter, optional
        Draw into this plotter (of the view's ``LAYOUT``; cleared first), e.g. the GUI's embedded one.

    Returns
    -------
    pyvista.Plotter
        Two viewports: (0, 0) the scene camera, (0, 1) an overview with the light.

    Raises
    ------
    ViewError
        When the field has no ``state_<k>`` for the light.
    SceneError
        For an unknown light.
    """
    k = _light_index(scene, light)
    lt = scene.lights[k]
    if f"state_{k}" not in field.point_data:
        raise ViewError(f"the field has no state_{k}: was it computed for this scene?")
    p = common.new_plotter(off_screen=off_screen, window_size=window_size, plotter=plotter, **LAYOUT)
    b = int(field.field_data["lb_resolution"][0]) if "lb_resolution" in field.field_data else None

    # ---- main view: the scene camera
    p.subplot(0, 0)
    p.set_background(common.BACKGROUND_3D, all_renderers=False)
    _draw_scene(p, scene, field, k)
    common.apply_camera(p, scene)
    title = (f"{scene.name}: shadow classification of light {k} '{lt.name}'\n"
             f"{common.light_size(lt)}, {lt.n_luxels} luxels ({lt.pattern})"
             + (f", light buffer B = {b}" if b else "") + f", {field.n_points:,} receiver vertices")
    common.add_title(p, title, font_size=11, name="title")

    # ---- overview: scene and light together
    p.subplot(0, 1)
    p.set_background("#EEF1F4", all_renderers=False)
    _draw_scene(p, scene, field, k, culling="back")
    pv = __import__("pyvista")
    if lt.is_distant:
        # a light at infinity: an arrow from the scene centre toward it (its luxels are directions)
        toward = np.asarray(lt.direction, float) / np.linalg.norm(lt.direction)
        tip = np.asarray(scene.center, float) + 0.8 * scene.geometry_size * toward
        p.add_mesh(pv.Line(scene.center, tip), color=LIGHT_EDGE, line_width=2, lighting=False, name="light_axis")
        p.add_mesh(pv.Sphere(radius=0.04 * scene.geometry_size, center=tip), color=LIGHT_FILL, lighting=False,
                   name="light_luxels")
        overview_camera(p, scene, SimpleNamespace(center=tip))  # framed as a light at the arrow's tip
        where = f"distant, toward ({toward[0]:.2f}, {toward[1]:.2f}, {toward[2]:.2f})"
    else:
        _draw_light(p, lt)
        aim = np.asarray(lt.center) + lt.w * float(np.dot(np.asarray(scene.center) - lt.center, lt.w))
        p.add_mesh(pv.Line(lt.center, aim), color=LIGHT_EDGE, line_width=1.5, lighting=False, name="light_axis")
        overview_camera(p, scene, lt)
        where = f"{float(np.linalg.norm(np.asarray(lt.center) - scene.center)):.3g} units from the scene centre"
    p.camera.SetWindowCenter(0.0, -OVERVIEW_LEGEND)  # the content above the legend
    common.add_title(p, f"overview: light '{lt.name}' ({lt.n_luxels} luxels)\n{where}", font_size=9,
                     name="overview_title")
    # the legend (of both panels) here, under the overview's content: it covers no shadow of the main view
    p.add_actor(legend_actor(legend_labels(field, k), position=(0.03, 0.02),
                             size=(0.94, OVERVIEW_LEGEND - 0.04)), name="legend")
    p.subplot(0, 0)
    return p


#: the share of the overview's height a note (:func:`overview_note`) takes under its legend
NOTE_HEIGHT = 0.07


def overview_note(plotter: pyvista.Plotter, text: str) -> None:
    """Put a short note (two lines at most) at the foot of the overview panel, the legend moved up to make
    room, e.g. the GUI's hint on dragging the light's handles.

    Parameters
    ----------
    plotter : pyvista.Plotter
        A plotter drawn by :func:`classification_plotter`.
    text : str
        The note.
    """
    plotter.subplot(0, 1)
    legend = plotter.renderer.actors.get("legend")
    if legend is not None:
        x, y = legend.GetPosition()
        w, h = legend.GetPosition2()
        legend.SetPosition(x, y + NOTE_HEIGHT)
        legend.SetPosition2(w, max(0.05, h - NOTE_HEIGHT))
    plotter.add_text(text, position="lower_left", font_size=8, color=common.TEXT, name="overview_note")
    plotter.subplot(0, 0)

