"""Occlusion heatmap view: continuous occlusion on the receivers, one panel per light."""

import numpy as np

from . import ensure_offscreen

from .common import OCCLUSION_CMAP as CMAP
from .common import apply_camera as _camera
from .common import save_screenshot  # noqa: F401  (re-exported for the CLI)


def heatmap_plotter(scene, field, window_size=(1600, 800), off_screen=True, title=None):
    """A :class:`pyvista.Plotter` showing ``occlusion_<k>`` of ``field`` for every light of ``scene``.

    Parameters
    ----------
    scene : Scene
    field : pyvista.PolyData
        From :func:`lightbuffer_viz.fields.scene_field`.
    window_size : (int, int)
    off_screen : bool
    title : str, optional
        Overall title (default: the scene's name and light-buffer settings).
    """
    ensure_offscreen()
    import pyvista as pv

    n = max(1, len(scene.lights))
    w, h = window_size
    p = pv.Plotter(shape=(1, n), off_screen=off_screen, window_size=(w if n > 1 else w // 2, h),
                   border=False)
    b = int(field.field_data["lb_resolution"][0]) if "lb_resolution" in field.field_data else None
    for k, light in enumerate(scene.lights):
        p.subplot(0, k)
        p.set_background("white")
        name = f"occlusion_{k}"
        occ = np.asarray(field.point_data[name])
        p.add_mesh(field.copy(), scalars=name, cmap=CMAP, clim=(0.0, 1.0), smooth_shading=True,
                   show_scalar_bar=False)
        p.add_scalar_bar(title=f"occlusion of light {k}   (0 = lit, 1 = umbra)", n_labels=6, fmt="%.1f",
                         color="black", vertical=False, position_x=0.15, position_y=0.04, width=0.7,
                         height=0.06, title_font_size=18, label_font_size=16)
        size = f"radius {light.radius:g}" if light.radius is not None else light.shape
        state = np.asarray(field.point_data[f"state_{k}"])
        shares = [100.0 * np.mean(state == s) for s in (0, 1, 2)]
        head = title or f"{scene.name}: exact occlusion, light buffer" + (f" B = {b}" if b else "")
        text = (f"{head}\nlight {k} '{light.name}': {size}, {light.n_luxels} luxels ({light.pattern})\n"
                f"lit {shares[0]:.0f}%  penumbra {shares[1]:.0f}%  umbra {shares[2]:.0f}% of "
                f"{len(occ):,} vertices")
        p.add_text(text, position="upper_left", font_size=12, color="black")
        _camera(p, scene)
    return p
