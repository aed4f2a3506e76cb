"""Render view: the soft-shadow image beside the 3-D scene shaded per vertex.

Left: the rendered sRGB image (:func:`lightbuffer_viz.render.render`), one
flat cell per pixel, exactly its bytes.  Right: the receivers in 3-D, each
vertex coloured by the same Phong shading the renderer uses
(:func:`lightbuffer_viz.engine.shading.shade` through
``lightbuffer_viz.render.shade_surface``) with the vertex's occlusion from an
occlusion field (:func:`lightbuffer_viz.fields.scene_field`), encoded with
:func:`lightbuffer_viz.engine.shading.encode_srgb8`, drawn unlit so the
colours are the computed ones.  The view only draws: the render and the field are the caller's
(:func:`lightbuffer_viz.views.render_field_inputs`).
"""


from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..engine.shading import encode_srgb8
from ..render import default_camera, shade_surface
from .common import add_title, light_outline_polydata, new_plotter, scene_polydata
from .sampling import add_image

#: where the image goes in its panel (normalised viewport coordinates); the 3-D panel is framed alike
IMAGE_BOX = (0.02, 0.02, 0.98, 0.86)

if TYPE_CHECKING:
    import pyvista
    from numpy.typing import ArrayLike

    from ..render import RenderResult
    from ..scene.light import AreaLight
    from ..scene.scene import Scene


def vertex_colours(scene: Scene, field: pyvista.PolyData, eye: ArrayLike | None = None) -> np.ndarray:
    """(N, 3) uint8 sRGB of every vertex of ``field``: the renderer's shading with the field's occlusion.

    Parameters
    ----------
    scene : Scene
        The scene the field was computed for (materials, lights, camera).
    field : pyvista.PolyData
        From :func:`lightbuffer_viz.fields.scene_field` (point arrays
        ``occlusion_<k>`` and ``Normals``, cell array ``mesh_id``).
    eye : (3,) array_like, optional
        Viewer position for the specular term (default: the scene's camera).

    Returns
    -------
    (N, 3) uint8 ndarray
        sRGB colour of each vertex.
    """
    cam = scene.camera or default_camera(scene)
    eye = np.asarray(cam.eye if eye is None else eye, float)
    n = field.n_points
    pts = np.ascontiguousarray(np.asarray(field.points, float)).reshape(1, n, 3)
    normals = np.ascontiguousarray(np.asarray(field.point_data["Normals"], float)).reshape(1, n, 3)
    # each vertex's mesh, from the cells using it (a vertex belongs to one receiver mesh)
    faces = np.asarray(field.regular_faces)
    surface = np.full(n, -1, np.int32)
    surface[faces.ravel()] = np.repeat(np.asarray(field.cell_data["mesh_id"], np.int32), faces.shape[1])
    occ = np.stack([np.asarray(field.point_data[f"occlusion_{k}"], float) for k in range(len(scene.lights))])
    linear = shade_surface(scene, pts, normals, surface.reshape(1, n), eye, occ.reshape(len(scene.lights), 1, n))
    out = np.empty(linear.shape, np.uint8)
    encode_srgb8(linear, out)
    return out.reshape(n, 3)


#: subplot layout of the view (the GUI makes its embedded plotter with it)
LAYOUT = {"shape": (1, 2)}


def render_plotter(scene: Scene, result: RenderResult, field: pyvista.PolyData, off_screen: bool = True,
                   window_size: tuple[int, int] = (1400, 700), plotter: pyvista.Plotter | None = None) -> pyvista.Plotter:
    """Two viewports: the rendered soft-shadow image (left) and the scene in 3-D, shaded per vertex (right).

    Parameters
    ----------
    scene : Scene
        The scene.
    result : RenderResult
        The render of ``scene`` (:func:`lightbuffer_viz.render.render`).
    field : pyvista.PolyData
        Occlusion field of its receivers (:func:`lightbuffer_viz.fields.scene_field`; ``lbviz view`` uses the
        one refined along the shadows, as ``lbviz field``).
    off_screen : bool, default True
        Render headless; False opens a window on ``show()``.
    window_size : (int, int), default (1400, 700)
        Window size in pixels.
    plotter : pyvista.Plotter, optional
        Draw into this plotter (of the view's ``LAYOUT``; cleared first), e.g. the GUI's embedded one.

    Returns
    -------
    pyvista.Plotter
        Left viewport: actor ``image`` (cell array ``rgb`` = ``result.image``).
        Right viewport: actor ``receivers`` (point array ``rgb``), ``casters``
        (meshes that do not receive shadows, if any) and ``light_<k>`` outlines (an arrow toward a distant light).
    """
    p = new_plotter(off_screen=off_screen, window_size=window_size, plotter=plotter, **LAYOUT)

    p.subplot(0, 0)
    p.set_background("white", all_renderers=False)
    add_image(p, result.image, name="image", box=IMAGE_BOX)
    h, w = result.image.shape[:2]
    s = result.settings
    add_title(p, f"{result.scene_name}: rendered soft shadows ({w} x {h} pixels, S = {s.sampling}, "
              f"B = {s.lb_resolution}" + (f", {s.supersample}x{s.supersample} supersampled" if s.supersample > 1
                                          else "") + ")\n"
              f"{result.n_exact:,} exact occlusion evaluations", font_size=11, name="title")

    p.subplot(0, 1)
    bg = np.empty((1, 1, 3), np.uint8)
    encode_srgb8(np.asarray(scene.background, float).reshape(1, 1, 3), bg)
    p.set_background(tuple(int(x) for x in bg[0, 0]), all_renderers=False)
    mesh = field.copy()
    mesh.point_data["rgb"] = vertex_colours(scene, field)
    p.add_mesh(mesh, scalars="rgb", rgb=True, lighting=False, show_scalar_bar=False, name="receivers")
    others = [k for k in range(len(scene.meshes)) if not scene.meshes[k].receives_shadows]
    if others:
        p.add_mesh(scene_polydata(scene, others), color="#B0B0B0", smooth_shading=True, name="casters")
    for k, light in enumerate(scene.lights):
        shape = distant_arrow_polydata(scene, light) if light.is_distant else light_outline_polydata(light)
        p.add_mesh(shape, color="#FFD000", line_width=3, lighting=False, name=f"light_{k}")
    n_lux = ", ".join(f"'{x.name}' {x.n_luxels} luxels" + (f" (distant, {x.angular_diameter:g}\N{DEGREE SIGN})"
                                                          if x.is_distant else "") for x in scene.lights)
    drawn = ("outlined in yellow" if not any(x.is_distant for x in scene.lights) else
             "a distant one as a yellow arrow toward it" if all(x.is_distant for x in scene.lights) else
             "outlined in yellow, a distant one as an arrow toward it")
    add_title(p, f"3-D: the same shading per vertex ({field.n_points:,} receiver vertices)\n"
              f"lights: {n_lux} ({drawn}; rotate to see)", font_size=11, name="title")
    _frame_like_image(p, scene, h, w)
    return p


def distant_arrow_polydata(scene: Scene, light: AreaLight) -> pyvista.PolyData:
    """A distant light drawn as an arrow toward it, from above the scene's centre (its luxels are directions).

    Parameters
    ----------
    scene : Scene
        The scene (its centre and size place the arrow).
    light : AreaLight
        A distant light (:meth:`~lightbuffer_viz.scene.light.AreaLight.distant`).

    Returns
    -------
    pyvista.PolyData
        An arrow from ``centre + 0.25 size s`` to ``centre + 0.45 size s`` (``s`` the unit direction toward the
        light, ``size`` the scene's geometry size), pointing toward the light.
    """
    import pyvista as pv

    toward = np.asarray(light.direction, float) / np.linalg.norm(light.direction)
    size = float(scene.geometry_size)
    start = np.asarray(scene.center, float) + 0.25 * size * toward
    return pv.Arrow(start=start, direction=toward, scale=0.2 * size, tip_length=0.3, tip_radius=0.08,
                    shaft_radius=0.025)


def _frame_like_image(p, scene, h, w):
    """The render's camera, its field of view widened so the 3-D panel shows what the image beside it shows,
    at the same size and place (the image fitted into :data:`IMAGE_BOX` of an equal panel)."""
    cam = scene.camera or default_camera(scene)
    p.camera_position = [tuple(cam.eye), tuple(cam.look_at), tuple(cam.up)]
    vx0, vy0, vx1, vy1 = p.renderer.GetViewport()
    ww, wh = p.window_size
    pw, ph = max(1.0, (vx1 - vx0) * ww), max(1.0, (vy1 - vy0) * wh)
    bx0, by0, bx1, by1 = IMAGE_BOX
    drawn = h / max(w / ((bx1 - bx0) * pw), h / ((by1 - by0) * ph))  # the image's height on screen, pixels
    half = np.tan(np.radians(0.5 * cam.fov)) * ph / drawn
    p.camera.view_angle = float(np.degrees(2.0 * np.arctan(half)))
    p.camera.SetWindowCenter(0.0, 1.0 - (by0 + by1))  # the image's centre, lower than the panel's
    p.reset_camera_clipping_range()
