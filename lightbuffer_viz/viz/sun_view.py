"""Sun-study views: the hours of direct sun on the receivers from a finite and from a point sun, their
difference (where point-sun tools are wrong), and the sun's path over the site.

They draw what :func:`lightbuffer_viz.sun.sun_study` computed and compute nothing themselves.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..fields import vertex_areas
from .common import BACKGROUND_3D, add_colour_bar, add_title, apply_camera, new_plotter, nice_ticks, scene_polydata

if TYPE_CHECKING:
    import matplotlib.figure
    import pandas
    import pyvista

    from ..scene.scene import Scene
    from ..scene.site import Site

#: sun hours: dark where the sun never comes, bright where it always does
HOURS_CMAP = "inferno"
#: finite minus point sun: blue where the point sun says more sun than there is, red where less
DIFFERENCE_CMAP = "RdBu_r"
#: casters that carry no result (a mast, trees), drawn for context in a colour no colour map uses
CASTER_COLOUR = (0.55, 0.62, 0.52)


def _range_text(field: pyvista.PolyData) -> str:
    """``"2026-06-21, every 10min"`` (one day) or ``"2026-01-01 .. 2026-12-31, every 1h"``."""
    fd = field.field_data
    start, end = str(fd["start"][0]), str(fd["end"][0])
    span = start[:10] if start[:10] == end[:10] else f"{start[:16]} .. {end[:16]}".replace(" 00:00", "")
    return f"{span}, every {fd['step'][0]}"


def difference_limit(field: pyvista.PolyData) -> float:
    """The symmetric colour range of the difference panel (hours): a round number at or above 99.5 % of the
    differences (the few largest saturate; the caption gives the largest).

    Parameters
    ----------
    field : pyvista.PolyData
        A sun study's field (point array ``sun_hours_difference``).

    Returns
    -------
    float
        ``> 0``.
    """
    d = np.abs(np.asarray(field.point_data["sun_hours_difference"], np.float64))
    big = float(np.percentile(d, 99.5)) if len(d) else 0.0
    return float(nice_ticks(0.0, max(big, 1e-3), n=4)[-1])


def sun_hours_plotter(scene: Scene, field: pyvista.PolyData, title: str | None = None,
                      window_size: tuple[int, int] = (1950, 760), off_screen: bool = True,
                      plotter: pyvista.Plotter | None = None) -> pyvista.Plotter:
    """Three panels: ``sun_hours`` (the finite sun), ``sun_hours_point`` (a point sun) and their difference.

    Parameters
    ----------
    scene : Scene
        The scene (its camera frames each panel).
    field : pyvista.PolyData
        From :func:`lightbuffer_viz.sun.sun_study`.
    title : str, optional
        The first lines of the first panel's caption (default: the scene's name and the time range).
    window_size : (int, int), default (1950, 760)
        Pixels.
    off_screen : bool, default True
        Render headless.
    plotter : pyvista.Plotter, optional
        A (1, 3) plotter to draw into.

    Returns
    -------
    pyvista.Plotter
    """
    fd = field.field_data
    hours = np.asarray(field.point_data["sun_hours"], np.float64)
    point = np.asarray(field.point_data["sun_hours_point"], np.float64)
    diff = np.asarray(field.point_data["sun_hours_difference"], np.float64)
    ticks = nice_ticks(0.0, max(float(hours.max(initial=0.0)), float(point.max(initial=0.0)), 1e-3))
    lim = 60.0 * difference_limit(field)  # the difference panel is in minutes
    dticks = nice_ticks(-lim, lim, n=5)
    w = vertex_areas(field)
    w = w / w.sum() if w.sum() > 0 else np.full(len(w), 1.0 / max(len(w), 1))
    p = new_plotter(off_screen=off_screen, window_size=window_size, shape=(1, 3), plotter=plotter)
    rest = [k for k, m in enumerate(scene.meshes) if m.casts_shadows and not m.receives_shadows and m.n_faces]
    others = scene_polydata(scene, rest) if rest else None
    diam = float(np.mean(fd["angular_diameter_deg"])) if "angular_diameter_deg" in fd else 0.53
    limb = ", limb-darkened" if int(fd["limb_darkening"][0]) else ""
    head = title or f"{scene.name}: hours of direct sun\n{_range_text(field)}"
    fmt = "%.0f" if ticks[-1] >= 5 else "%.1f"
    step_h = float(fd["step_hours"][0])
    on = 100 * float(w[np.abs(diff) > step_h * (1 + 1e-9)].sum())
    where = str(fd["site"][0])
    panels = (
        ("sun_hours", hours, HOURS_CMAP, (ticks[0], ticks[-1]), ticks, fmt, "hours of direct sun (finite sun)",
         f"{head}\n{where}\nfinite sun: a {diam:.2f}\N{DEGREE SIGN} disk of {int(fd['sun_luxels'][0])} luxels{limb}"
         f"{chr(10) if limb else '; '}mean {float(w @ hours):.2f} h"),  # (a short caption: it sits over the scene)
        ("sun_hours_point", point, HOURS_CMAP, (ticks[0], ticks[-1]), ticks, fmt, "hours of direct sun (point sun)",
         "point sun: one ray to the disk's centre, 0 or 1 per step\n(what most sun-hour tools compute)\n"
         f"mean {float(w @ point):.2f} h"),
        ("sun_hours_difference", 60.0 * diff, DIFFERENCE_CMAP, (-lim, lim), dticks, "%.3g",
         "finite minus point sun (minutes)",
         "finite minus point sun: where point-sun tools err\n"
         f"off by more than one step ({fd['step'][0]}) on {on:.1f}% of the area\n"
         f"at most {60 * float(np.abs(diff).max(initial=0.0)):.0f} min; net over the area "
         f"{60 * float(w @ diff):+.2f} min"),
    )
    for k, (name, values, cmap, clim, tk, tfmt, bar, caption) in enumerate(panels):
        p.subplot(0, k)
        p.set_background(BACKGROUND_3D)
        mesh = field.copy()
        mesh.point_data[name] = values
        mesh.set_active_scalars(name)
        if others is not None:  # casters that carry no result (trees, masts), for where the shadows come from
            p.add_mesh(others, color=CASTER_COLOUR, smooth_shading=True, name=f"casters_{k}")
        p.add_mesh(mesh, scalars=name, cmap=cmap, clim=clim, ambient=0.5, diffuse=0.55, specular=0.0,
                   show_scalar_bar=False, name=f"receivers_{k}")  # (last: the colour bar is its mapper's)
        add_colour_bar(p, bar, tk, fmt=tfmt, position_x=0.12, position_y=0.03, width=0.76, height=0.07,
                       font_size=13, name=f"colour_bar_{k}")
        text = add_title(p, caption, position=(0.012, 0.985), viewport=True, font_size=12, name=f"title_{k}")
        text.GetTextProperty().SetVerticalJustificationToTop()
        apply_camera(p, scene)
    p.link_views()
    return p


def sun_path_figure(steps: pandas.DataFrame, site: Site, title: str | None = None) -> matplotlib.figure.Figure:
    """The sun's path over the site: a polar plot, north up, east right, elevation from 90 (centre) to 0 (rim).

    Each step's sun position is a dot, filled where the study evaluated it (some of the disk above the
    horizon); the scene's north is geographic north, so the plot is the sky as the site sees it.

    Parameters
    ----------
    steps : pandas.DataFrame
        :func:`lightbuffer_viz.sun.sun_study`'s steps (``time``, ``elevation_deg``, ``azimuth_deg``,
        ``evaluated``).
    site : Site
        The site (named in the title).
    title : str, optional
        The title (default: the site and the time range).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    el = steps["elevation_deg"].to_numpy(np.float64)
    az = np.radians(steps["azimuth_deg"].to_numpy(np.float64))
    up = el > 0.0
    fig = Figure(figsize=(6.4, 6.8), dpi=110)
    ax = fig.add_subplot(projection="polar")
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)  # clockwise: east to the right of north
    ax.set_rlim(0.0, 90.0)
    ax.set_rticks([30, 60, 90], labels=["60°", "30°", ""])
    gap = _emptiest_azimuth(az[el > 0.0])
    ax.set_rlabel_position(45.0 * np.floor(gap / 45.0) + 22.5)  # between two compass labels
    ax.set_thetagrids([0, 45, 90, 135, 180, 225, 270, 315], labels=["N", "NE", "E", "SE", "S", "SW", "W", "NW"])
    hours = steps["time"].dt.hour.to_numpy() + steps["time"].dt.minute.to_numpy() / 60.0
    dots = ax.scatter(az[up], 90.0 - el[up], c=hours[up], cmap="twilight_shifted", vmin=0, vmax=24, s=9,
                      label="sun above the horizon")
    cb = fig.colorbar(dots, ax=ax, orientation="horizontal", pad=0.08, fraction=0.05, shrink=0.8)
    cb.set_label(f"local time ({site.timezone}), hours")
    cb.set_ticks([0, 6, 12, 18, 24])
    t = steps["time"]
    head = title or (f"sun path over latitude {site.latitude:g}, longitude {site.longitude:g}\n"
                     f"{str(t.iloc[0])[:16]} .. {str(t.iloc[-1])[:16]} ({len(t):,} steps, "
                     f"{int(up.sum()):,} with the sun up)\nelevation: 90° at the centre, 0° at the rim")
    ax.set_title(head, fontsize=10, pad=18)
    fig.subplots_adjust(top=0.84, bottom=0.08)
    return fig


def _emptiest_azimuth(az: np.ndarray) -> float:
    """The compass bearing (degrees) in the middle of the widest gap between the azimuths ``az`` (radians):
    where the elevation labels go clear of the path."""
    if len(az) == 0:
        return 180.0
    a = np.sort(np.degrees(az) % 360.0)
    gaps = np.diff(np.concatenate([a, [a[0] + 360.0]]))
    k = int(np.argmax(gaps))
    return float((a[k] + 0.5 * gaps[k]) % 360.0)
