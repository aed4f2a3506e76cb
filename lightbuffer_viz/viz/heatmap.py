"""Occlusion heatmap view: continuous occlusion on the receivers, one panel per light,
or (``combined=True``) one panel of the occlusion averaged over the lights."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..fields import state_area_shares, vertex_areas
from .common import BACKGROUND_3D, add_colour_bar, add_title, light_size, nice_ticks
from .common import OCCLUSION_CMAP as CMAP
from .common import apply_camera as _camera
from .common import save_screenshot  # noqa: F401  (re-exported for the CLI)

if TYPE_CHECKING:
    import pyvista

    from ..scene.scene import Scene


def layout(scene: Scene, combined: bool = False) -> dict:
    """Subplot layout of the view for ``scene`` (one panel per light, or one combined panel).

    Parameters
    ----------
    scene : Scene
        The scene.
    combined : bool, default False
        One panel of the mean occlusion.

    Returns
    -------
    dict
        ``{"shape": (1, n)}``, keyword arguments of :func:`~lightbuffer_viz.viz.common.new_plotter`.
    """
    return {"shape": (1, 1 if combined else max(1, len(scene.lights)))}


def heatmap_plotter(scene: Scene, field: pyvista.PolyData, window_size: tuple[int, int] = (1600, 800),
                    off_screen: bool = True, title: str | None = None, combined: bool = False,
                    plotter: pyvista.Plotter | None = None) -> pyvista.Plotter:
    """A :class:`pyvista.Plotter` showing ``occlusion_<k>`` of ``field`` for every light of ``scene``.

    Parameters
    ----------
    scene : Scene
        The scene the field was computed for.
    field : pyvista.PolyData
        From :func:`lightbuffer_viz.fields.scene_field`.
    window_size : (int, int), default (1600, 800)
        Window size in pixels (half as wide for one light).
    off_screen : bool, default True
        Render headless; False opens a window on ``show()``.
    title : str, optional
        Overall title (default: the scene's name and light-buffer settings).
    combined : bool, default False
        One panel of the mean occlusion over the lights, weighted equally
        (``1 - mean visibility``; point array ``occlusion_mean``) instead of
        one panel per light.
    plotter : pyvista.Plotter, optional
        Draw into this plotter (of shape :func:`layout`; cleared first) instead of a new one.

    Returns
    -------
    pyvista.Plotter
        One viewport per light (or one, combined), each with a colour bar and a caption giving the shares
        of the area lit, in penumbra and in umbra.
    """
    if combined:
        return _combined_plotter(scene, field, window_size, off_screen, title, plotter)
    from .common import new_plotter

    n = max(1, len(scene.lights))
    w, h = window_size
    p = new_plotter(off_screen=off_screen, window_size=(w if n > 1 else w // 2, h), plotter=plotter,
                    **layout(scene))
    for k, light in enumerate(scene.lights):
        p.subplot(0, k)
        p.set_background(BACKGROUND_3D)
        name = f"occlusion_{k}"
        occ = np.asarray(field.point_data[name])
        p.add_mesh(field.copy(), scalars=name, cmap=CMAP, clim=(0.0, 1.0), smooth_shading=True,
                   show_scalar_bar=False, name="receivers")
        add_colour_bar(p, f"occlusion of light {k}   (0 = lit, 1 = umbra)", nice_ticks(0.0, 1.0), fmt="%.1f",
                       position_x=0.15, position_y=0.03, width=0.7, height=0.08, font_size=16)
        size = light_size(light)
        shares = 100.0 * state_area_shares(field, k)
        head = title or f"{scene.name}: exact occlusion at every vertex"
        text = (f"{head}\nlight {k} '{light.name}': {size}, {light.n_luxels} luxels ({light.pattern})\n"
                f"lit {shares[0]:.0f}%  penumbra {shares[1]:.0f}%  umbra {shares[2]:.0f}% of the area; "
                f"{len(occ):,} vertices{_how(field)}")
        add_title(p, text, font_size=12, name="title")
        _camera(p, scene)
    return p


def _how(field):
    """How the field's vertices were made, for a caption: refined along the shadows, or uniform to which edge."""
    fd = field.field_data
    if "refine" in fd and int(fd["refine"][0]):
        return ", refined along the shadows"
    if "max_edge" in fd and np.isfinite(float(fd["max_edge"][0])):
        return f", uniform edges <= {float(fd['max_edge'][0]):.3g}"
    return ""


def mean_occlusion(scene: Scene, field: pyvista.PolyData) -> np.ndarray:
    """(N,) float64: the mean of ``occlusion_<k>`` over the scene's lights, weighted equally.

    Parameters
    ----------
    scene : Scene
        The scene (its number of lights).
    field : pyvista.PolyData
        A field with point arrays ``occlusion_<k>``.

    Returns
    -------
    (N,) float64 ndarray
        The mean occlusion at each vertex.
    """
    n = len(scene.lights)
    return np.mean([np.asarray(field.point_data[f"occlusion_{k}"], np.float64) for k in range(n)], axis=0)


#: the combined panel's caption lists each light up to this many (a sweep's steps get one line)
MAX_LIGHT_LINES = 8


def _combined_plotter(scene, field, window_size, off_screen, title, plotter=None):
    from .common import new_plotter

    w, h = window_size
    p = new_plotter(off_screen=off_screen, window_size=(w // 2 if w > h else w, h), plotter=plotter)
    p.set_background(BACKGROUND_3D)
    n = len(scene.lights)
    mesh = field.copy()
    occ = mean_occlusion(scene, field)
    mesh.point_data["occlusion_mean"] = occ
    mesh.set_active_scalars("occlusion_mean")
    p.add_mesh(mesh, scalars="occlusion_mean", cmap=CMAP, clim=(0.0, 1.0), smooth_shading=True,
               show_scalar_bar=False, name="receivers")
    bar = (f"mean occlusion over the {n} lights (0 lit by all, 1 umbra of all)" if n > 1
           else "occlusion (0 = lit, 1 = umbra)")
    add_colour_bar(p, bar, nice_ticks(0.0, 1.0), fmt="%.1f", position_x=0.12, position_y=0.03, width=0.76, name="colour_bar",
                   height=0.08, font_size=13)
    head = title or f"{scene.name}: combined occlusion of {n} light{'s' if n > 1 else ''}"
    w = vertex_areas(field)
    w = w / w.sum() if w.sum() > 0 else np.full(len(w), 1.0 / max(len(w), 1))  # area weights
    means = [float(np.dot(w, field.point_data[f"occlusion_{k}"])) for k in range(n)]
    if n <= MAX_LIGHT_LINES:
        lights = "\n".join(
            f"light {k} '{lt.name}': "
            + light_size(lt)
            + f", {lt.n_luxels} luxels, mean occlusion {means[k]:.2f}"
            for k, lt in enumerate(scene.lights))
    else:  # a sweep's many steps: one line for all
        lights = (f"{n} lights '{scene.lights[0].name}' .. '{scene.lights[-1].name}'; mean occlusion per light "
                  f"{min(means):.2f} .. {max(means):.2f}")
    fully = 100.0 * w[occ <= 0.0].sum(), 100.0 * w[occ >= 1.0].sum()
    text = (f"{head}\n{lights}\nlit by all {fully[0]:.0f}%   in every umbra {fully[1]:.0f}% of the area; "
            f"{len(occ):,} vertices{_how(field)}")
    add_title(p, text, font_size=11, name="title")
    _camera(p, scene)
    return p


def terminator_plotter(scene: Scene, faceted: pyvista.PolyData, smooth: pyvista.PolyData, light: int = 0,
                       window_size: tuple[int, int] = (1600, 800), off_screen: bool = True,
                       plotter: pyvista.Plotter | None = None) -> pyvista.Plotter:
    """The shadow terminator, side by side: occlusion on the flat triangles and on the smooth surface.

    Light ``light``'s occlusion on the flat triangles (left, ``faceted``: a field computed with
    ``terminator="none"``) and on the smooth surface (right, ``smooth``: ``terminator="smooth"``),
    looking at the curved receivers from the scene's camera direction.

    The difference is drawn from the fields only (point array ``curved`` says where the treatment
    applied); each panel's caption (actor ``title``) gives the share of the curved area in shadow, and
    actor ``receivers`` is the field drawn.

    Parameters
    ----------
    scene : Scene
        The scene both fields were computed for.
    faceted : pyvista.PolyData
        The field with ``terminator="none"``.
    smooth : pyvista.PolyData
        The field with ``terminator="smooth"`` (point array ``curved``).
    light : int, default 0
        Light index.
    window_size : (int, int), default (1600, 800)
        Window size in pixels.
    off_screen : bool, default True
        Render headless; False opens a window on ``show()``.
    plotter : pyvista.Plotter, optional
        Draw into this plotter (of shape (1, 2); cleared first) instead of a new one.

    Returns
    -------
    pyvista.Plotter
        Two linked viewports: (0, 0) faceted, (0, 1) smooth.
    """
    from .common import new_plotter

    w, h = window_size
    p = new_plotter(off_screen=off_screen, window_size=(w, h), plotter=plotter, shape=(1, 2))
    curved = np.asarray(smooth.point_data["curved"]) == 1
    pts = np.asarray(smooth.points)[curved] if curved.any() else np.asarray(smooth.points)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    focus, size = 0.5 * (lo + hi), float(np.linalg.norm(hi - lo))
    cam = scene.camera
    direction = (np.asarray(cam.eye) - np.asarray(cam.look_at)) if cam is not None else np.array([1.0, -1.0, 1.0])
    direction = direction / np.linalg.norm(direction)
    up = tuple(cam.up) if cam is not None else (0.0, 0.0, 1.0)
    light_obj = scene.lights[light]
    for col, (field, label) in enumerate(((faceted, "flat triangles (terminator none): their own spots"),
                                          (smooth, "smooth surface (terminator smooth, the default): only\n"
                                                   "shadows the smooth surface casts, and its soft terminator"))):
        p.subplot(0, col)
        p.set_background(BACKGROUND_3D)
        name = f"occlusion_{light}"
        p.add_mesh(field.copy(), scalars=name, cmap=CMAP, clim=(0.0, 1.0), smooth_shading=True,
                   show_scalar_bar=False, name="receivers")
        w_area = vertex_areas(field) * (np.asarray(field.point_data["curved"]) == 1)
        state = np.asarray(field.point_data[f"state_{light}"])
        shadowed = 100.0 * w_area[state > 0].sum() / max(w_area.sum(), 1e-300)
        add_title(p, f"{scene.name}, light {light} '{light_obj.name}': {label}\n"
                     f"{shadowed:.1f}% of the curved surfaces' area in shadow; {field.n_points:,} vertices",
                  font_size=11, name="title")
        if col == 1:  # one colour bar for both panels, clear of the surfaces
            add_colour_bar(p, "occlusion\n(0 lit, 1 umbra)", nice_ticks(0.0, 1.0), fmt="%.1f", vertical=True,
                           position_x=0.86, position_y=0.2, width=0.12, height=0.5, font_size=14)
        p.camera_position = [tuple(focus + 1.6 * size * direction), tuple(focus), up]
        if cam is not None:
            p.camera.view_angle = cam.fov
    p.link_views()
    return p
