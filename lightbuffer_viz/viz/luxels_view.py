"""Luxels view: the light seen from one point, grid pattern beside jittered pattern.

Each viewport is the light's plane seen from the point (camera on the
point's side of the light, looking back along the light vector, parallel
projection, ``u`` to the right and ``v`` up): every luxel as a square,
coloured visible / hidden, and what the engine projected from the point onto
the light's plane to hide them:

* ``engine="clusters"`` (the default): the outline of every cluster the
  hierarchy filled as one polygon (its boundary edges, whose nonzero winding
  number was filled) as lines, and every leaf triangle it projected one by
  one as a translucent polygon with an outline;
* ``engine="lightbuffer"``: every caster triangle the light buffer
  scan-converted, as a translucent polygon with an outline.

All numbers, outlines and polygons come from
:meth:`lightbuffer_viz.ShadowSetup.explain` of that engine; the view only draws.

A distant light (docs/design.md §14) is drawn on its tangent plane: its luxels are directions of tangent
coordinates ``τ``, the sun's disk is the disk ``|τ| <= tan α``, and the explanation's polygons are already in
``τ``.  The axes are in degrees from the light's centre, ``(180 / π) τ`` (``tan θ`` read as ``θ``: exact at the
centre, 1e-5 off at the sun's rim, 2 % at a 30° disk's), and the title names the light by its angular diameter.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ViewError
from .common import (add_title, attach, count, light_luxels_polydata, light_outline_polydata, light_size, new_plotter,
                     nice_ticks)
from .sampling import hex_rgb, swatch_legend

if TYPE_CHECKING:
    from collections.abc import Sequence

    import pyvista
    from numpy.typing import ArrayLike

    from ..api import Explanation
    from ..scene.light import AreaLight

#: luxel colours (Okabe–Ito): visible = yellow (lit), hidden = blue (shadow), as in the state colours
VISIBLE_COLOUR = "#F0E442"
HIDDEN_COLOUR = "#0072B2"
#: the occluders' projections: translucent vermillion with a dark outline
OCCLUDER_COLOUR = "#D55E00"

#: leaf triangles the walk tested against a few luxels' segments instead of projecting: dark grey
TESTED_COLOUR = "#4D4D4D"
OCCLUDER_EDGE = "#5A1F00"
OCCLUDER_OPACITY = 0.25
#: the filled clusters' projected boundaries (clusters engine): Okabe–Ito reddish purple, drawn over everything
CLUSTER_COLOUR = "#CC79A7"
CLUSTER_LEGEND = "cluster outline (filled by winding number)"
PATTERNS = ("grid", "jittered")
#: size of a jittered luxel's square relative to the grid's (they would overlap at full size)
JITTER_SQUARE = 0.55


def luxel_colours(visible: ArrayLike) -> np.ndarray:
    """(L, 3) uint8 RGB of each luxel square: :data:`VISIBLE_COLOUR` or :data:`HIDDEN_COLOUR`.

    Parameters
    ----------
    visible : (L,) array_like of bool
        Luxel visibility in luxel order.

    Returns
    -------
    (L, 3) uint8 ndarray
        RGB of each luxel.
    """
    visible = np.asarray(visible, bool)
    return np.where(visible[:, None], hex_rgb(VISIBLE_COLOUR)[None], hex_rgb(HIDDEN_COLOUR)[None]).astype(np.uint8)


def cell_grid_polydata(light: AreaLight) -> pyvista.PolyData:
    """The light's grid cells that hold a luxel, as quads in world space (drawn as a faint wireframe).

    Parameters
    ----------
    light : AreaLight
        The light.

    Returns
    -------
    pyvista.PolyData
        One quad per luxel cell, in luxel order.
    """
    import pyvista as pv

    (x0, y0), (dx, dy) = light.cell_origin, light.cell_size
    jy, ix = np.nonzero(light.mask)
    corners = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    xy = (np.stack([x0 + ix * dx, y0 + jy * dy], 1)[:, None] + corners[None] * np.array([dx, dy])).reshape(-1, 2)
    pts = light.center + xy[:, :1] * light.u + xy[:, 1:] * light.v
    n = len(ix)
    return pv.PolyData(pts, np.hstack([np.full((n, 1), 4), np.arange(4 * n).reshape(n, 4)]).ravel())


def occluder_polydata(light: AreaLight, polygons: Sequence[ArrayLike]) -> pyvista.PolyData:
    """The projected occluders as one PolyData in world space, one cell each.

    Parameters
    ----------
    light : AreaLight
        The light whose plane the polygons lie in.
    polygons : list of (m, 2) array_like of float
        Light-plane polygons (:attr:`Explanation.polygons`); those of fewer than 3 points are left out.

    Returns
    -------
    pyvista.PolyData
        One polygon cell per polygon (empty for none).
    """
    import pyvista as pv

    polygons = [np.asarray(p, float) for p in polygons if len(p) >= 3]
    if not polygons:
        return pv.PolyData()
    xy = np.vstack(polygons)
    pts = light.center + xy[:, :1] * light.u + xy[:, 1:] * light.v
    faces, base = [], 0
    for p in polygons:
        faces.append(np.concatenate([[len(p)], base + np.arange(len(p))]))
        base += len(p)
    return pv.PolyData(pts, np.concatenate(faces).astype(np.int64))


def outline_polydata(light: AreaLight, outlines: Sequence[ArrayLike]) -> pyvista.PolyData:
    """Projected boundary edges as line cells in world space.

    Parameters
    ----------
    light : AreaLight
        The light whose plane the edges lie in.
    outlines : list of (E, 2, 2) array_like of float
        Light-plane segments, one array per cluster (:attr:`Explanation.cluster_outlines`).

    Returns
    -------
    pyvista.PolyData
        One line cell per segment; cell array ``cluster`` holds the index of each segment's cluster in
        ``outlines`` (empty for none).
    """
    import pyvista as pv

    outlines = [np.asarray(o, float).reshape(-1, 2, 2) for o in outlines]
    n = sum(len(o) for o in outlines)
    if n == 0:
        return pv.PolyData()
    xy = np.vstack([o.reshape(-1, 2) for o in outlines])
    pts = light.center + xy[:, :1] * light.u + xy[:, 1:] * light.v
    lines = np.hstack([np.full((n, 1), 2), np.arange(2 * n).reshape(n, 2)]).ravel()
    pd = pv.PolyData(pts, lines=lines)
    pd.cell_data["cluster"] = np.repeat(np.arange(len(outlines)), [len(o) for o in outlines]).astype(np.int64)
    return pd


#: a distant light is drawn in degrees from its centre: tangent coordinates times this (small-angle reading)
DEGREES_PER_TANGENT = 180.0 / np.pi


def drawing_light(light: AreaLight) -> tuple[AreaLight, float]:
    """The light as the view draws it, and the factor from its coordinates to the drawing's.

    A finite light is drawn as it is (factor 1).  A distant light's tangent coordinates are drawn as degrees
    (:data:`DEGREES_PER_TANGENT`): a disk light about the world origin, with the distant light's frame, grid,
    mask and samples scaled by the factor (only for drawing; nothing is computed with it).

    Parameters
    ----------
    light : AreaLight
        The light.

    Returns
    -------
    (AreaLight, float)
        The light to draw and the factor to apply to the explanation's polygons and outlines.
    """
    if not light.is_distant:
        return light, 1.0
    k = DEGREES_PER_TANGENT
    return dataclasses.replace(light, shape="disk", center=np.zeros(3), samples=k * light.samples,
                               cell_origin=k * np.asarray(light.cell_origin), cell_size=k * np.asarray(light.cell_size),
                               radius=k * light.radius, direction=None, angular_diameter=None), k


def _scaled(items, k):
    """Polygons or outlines times ``k`` (the drawing's units)."""
    return [np.asarray(x, float) * k for x in items] if k != 1.0 else list(items)


def _add_polygons(p, light, polygons, colour, lift, name, edge_name):
    """Light-plane polygons as translucent fills behind the luxels (a hidden luxel keeps its colour) and
    outlines over them; nothing when there are none."""
    pd = occluder_polydata(light, polygons)
    if not pd.n_cells:
        return
    fills = pd.copy()
    fills.points = fills.points - lift
    p.add_mesh(fills, color=colour, opacity=OCCLUDER_OPACITY, lighting=False, name=name)
    edges = pd.extract_all_edges()
    edges.points = edges.points + lift
    p.add_mesh(edges, color=OCCLUDER_EDGE, opacity=0.55, line_width=1, lighting=False, name=edge_name)


def title_text(pattern: str, light: AreaLight, point: ArrayLike, info: Explanation) -> str:
    """The viewport's title: visible count and occlusion, the light and point, and what the engine projected.

    Parameters
    ----------
    pattern : str
        The pattern shown (``"grid"`` or ``"jittered"``).
    light : AreaLight
        The light.
    point : (3,) array_like of float
        The world point.
    info : Explanation
        The point's walk.

    Returns
    -------
    str
        Several lines.
    """
    n_vis, n_lux = int(np.count_nonzero(info.visible)), int(info.visible.size)
    name = f"'{light.name}' ({light_size(light)})" if light.is_distant else f"'{light.name}'"
    head = (f"{pattern} luxels: {n_vis} / {n_lux} visible, occlusion {info.occlusion:.3f}\n"
            f"light {name} seen from the point ({point[0]:.2f}, {point[1]:.2f}, {point[2]:.2f})\n")
    if info.engine == "clusters":
        n_edges = sum(len(o) for o in info.cluster_outlines)
        # skipped: culled by their plane or as a closed solid's back face, or projected to nothing
        return (head + f"clusters engine: {len(info.clusters)} clusters filled ({n_edges} edges), "
                f"{len(info.candidates)} leaf triangles:\n"
                f"{len(info.scanned)} projected, {len(info.tested)} tested against a few luxels, "
                f"{len(info.candidates) - len(info.scanned) - len(info.tested)} skipped\n"
                f"hiding luxels: {count(len(info.covering), 'leaf triangle')} and "
                f"{count(int(np.count_nonzero(info.cluster_hid)), 'cluster')}")
    return head + (f"light buffer: {len(info.candidates)} candidate triangles, {len(info.scanned)} projected, "
                   f"{count(len(info.covering), 'triangle')} hiding luxels")


#: subplot layout of the view (the GUI makes its embedded plotter with it)
LAYOUT = {"shape": (1, 2)}
#: the window onto the light's plane: the light's extent padded by at least this share each side, to round edges;
#: the projected occluders (which run on far past the light) are clipped to it when drawn
WINDOW_PAD = 0.25
#: the drawn actors clipped to that window (their data stays the engine's whole polygons)
CLIPPED = ("occluders", "occluder_edges", "tested", "tested_edges", "cluster_outlines")


#: the horizontal axis's title, for a finite light and for a distant one (drawn in degrees, drawing_light)
AXIS_TITLES = ("u to the right, v up: scene units from the light's centre",
               "u to the right, v up: degrees from the light's centre (on its tangent plane)")


def _plane_window(p, light, box, legend_top, n_labels=(5, 5), axis_title=AXIS_TITLES[0]):
    """Draw the window ``box = (x0, x1, y0, y1)`` (light-plane coordinates) as a frame with axes titled
    ``axis_title``, clip the occluders to it, and fit it between the legend (below ``legend_top``) and the title."""
    import pyvista as pv
    from vtkmodules.vtkCommonDataModel import vtkPlane

    x0, x1, y0, y1 = box
    c, u, v = np.asarray(light.center, float), np.asarray(light.u, float), np.asarray(light.v, float)

    def world(x, y):
        return c + x * u + y * v

    corners = [world(x0, y0), world(x1, y0), world(x1, y1), world(x0, y1), world(x0, y0)]
    p.add_mesh(pv.lines_from_points(np.array(corners)), color="#9A9A9A", line_width=1, lighting=False,
               name="window")
    for name in CLIPPED:
        actor = p.renderer.actors.get(name)
        if actor is None:
            continue
        for normal, origin in ((u, world(x0, 0.0)), (-u, world(x1, 0.0)), (v, world(0.0, y0)), (-v, world(0.0, y1))):
            plane = vtkPlane()
            plane.SetOrigin(*origin)
            plane.SetNormal(*normal)
            actor.mapper.AddClippingPlane(plane)  # keeps the side the normal points to: inside the window
    for key, n, pa, pb, rng, title in (("u", n_labels[0], corners[0], corners[1], (x0, x1),
                                     axis_title),
                                       ("v", n_labels[1], corners[3], corners[0], (y1, y0), "")):
        r = p.add_ruler(pa, pb, title=title, number_labels=n, label_format="%.3g", font_size_factor=0.6,
                        label_color="black", tick_color="black")
        r.SetRange(*rng)
        r.AdjustLabelsOff()  # round labels from edge to edge of the window (its edges are round)
        r.GetTitleTextProperty().SetColor(0.0, 0.0, 0.0)
        p.remove_actor(r, render=False)
        p.add_actor(r, name=f"axis_{key}", reset_camera=False, pickable=False)  # named (add_ruler names none)
    # fit the window into the free band (after the rulers: adding them resets the camera)
    bx0, by0, bx1, by1 = 0.1, legend_top + 0.1, 0.97, 0.8
    vx0, vy0, vx1, vy1 = p.renderer.GetViewport()
    ww, wh = p.window_size
    aspect = max(1.0, (vx1 - vx0) * ww) / max(1.0, (vy1 - vy0) * wh)
    mid = world(0.5 * (x0 + x1), 0.5 * (y0 + y1))
    d = 4.0 * max(x1 - x0, y1 - y0)
    p.camera_position = [tuple(mid + d * np.asarray(light.w, float)), tuple(mid), tuple(v)]
    p.enable_parallel_projection()
    p.camera.parallel_scale = max(0.5 * (y1 - y0) / (by1 - by0), 0.5 * (x1 - x0) / ((bx1 - bx0) * aspect))
    p.camera.SetWindowCenter(1.0 - (bx0 + bx1), 1.0 - (by0 + by1))
    p.camera.clipping_range = (1e-3 * d, 10.0 * d)


def luxels_plotter(lights: Sequence[AreaLight], explanations: Sequence[Explanation], point: ArrayLike,
                   off_screen: bool = True, window_size: tuple[int, int] = (1400, 700),
                   plotter: pyvista.Plotter | None = None) -> pyvista.Plotter:
    """Two viewports: the light with ``pattern="grid"`` and with ``pattern="jittered"``, seen from ``point``.

    The view only draws: the two lights (:data:`PATTERNS`) and the point's walk for each are computed by the
    caller (:func:`lightbuffer_viz.views.luxels_inputs`).

    Parameters
    ----------
    lights : sequence of two AreaLight
        The light in each pattern, in viewport order (the same light, only its pattern differing).
    explanations : sequence of two Explanation
        The point's walk for each light (:meth:`lightbuffer_viz.ShadowSetup.explain`, either engine).
    point : (3,) array_like
        The world point explained.
    off_screen : bool, default True
        Render headless; False opens a window on ``show()``.
    window_size : (int, int), default (1400, 700)
        Window size in pixels.
    plotter : pyvista.Plotter, optional
        Draw into this plotter (of the view's ``LAYOUT``; cleared first), e.g. the GUI's embedded one.

    Returns
    -------
    pyvista.Plotter
        Per viewport, actors named ``luxels`` (cell RGB = luxel colours),
        ``occluders`` (one polygon cell per scanned triangle), ``occluder_edges``,
        ``cluster_outlines`` (clusters engine, when a cluster was filled: one line
        cell per projected boundary edge, cell array ``cluster``) and ``outline``;
        the title is the upper-left text.  ``plotter.explanations`` holds the two
        :class:`~lightbuffer_viz.api.Explanation` objects (grid, jittered).

    Raises
    ------
    ViewError
        When ``lights`` and ``explanations`` are not one per viewport.
    """
    if len(lights) != LAYOUT["shape"][1] or len(explanations) != len(lights):
        raise ViewError(f"the luxel view draws {LAYOUT['shape'][1]} lights (patterns {', '.join(PATTERNS)}), each "
                        f"with its explanation; got {len(lights)} lights and {len(explanations)} explanations")
    point = np.asarray(point, float).reshape(3)
    p = new_plotter(off_screen=off_screen, window_size=window_size, plotter=plotter, **LAYOUT)
    explanations = list(explanations)
    attach(p, "explanations", explanations)
    base, k = drawing_light(lights[0])
    x0, x1, y0, y1 = base.extent
    half = 0.5 * max(x1 - x0, y1 - y0)
    for col, (given, info) in enumerate(zip(lights, explanations)):
        pattern = given.pattern
        twin, k = drawing_light(given)  # a distant light: its tangent plane, in degrees
        p.subplot(0, col)
        p.set_background("white", all_renderers=False)

        lift = 1e-3 * half * twin.w  # toward the point (the camera): draw order along the view
        cells = cell_grid_polydata(twin)
        cells.points = cells.points - 2 * lift
        p.add_mesh(cells, style="wireframe", color="#C8C8C8", line_width=1, lighting=False, name="cells")
        lux = light_luxels_polydata(twin, info.visible)
        if pattern == "jittered":  # smaller squares, so each sample reads as a point inside its cell
            c4 = np.repeat(twin.luxel_positions(), 4, axis=0)
            lux.points = c4 + JITTER_SQUARE * (lux.points - c4)
        lux.cell_data["colour"] = luxel_colours(info.visible)
        p.add_mesh(lux, scalars="colour", rgb=True, lighting=False, show_scalar_bar=False, name="luxels")
        outline = light_outline_polydata(twin)
        outline.points = outline.points + lift
        p.add_mesh(outline, color="#555555", line_width=2, lighting=False, name="outline")
        _add_polygons(p, twin, _scaled(info.polygons, k), OCCLUDER_COLOUR, lift, "occluders", "occluder_edges")
        # triangles the walk tested against a few luxels' segments: drawn by their images, as the others
        _add_polygons(p, twin, _scaled(info.tested_polygons, k), TESTED_COLOUR, lift, "tested", "tested_edges")

        if info.engine == "clusters" and len(info.clusters):
            lines = outline_polydata(twin, _scaled(info.cluster_outlines, k))
            lines.points = lines.points + 2 * lift  # over the occluders' outlines
            p.add_mesh(lines, color=CLUSTER_COLOUR, line_width=3, lighting=False, name="cluster_outlines")

        n_vis, n_lux = int(np.count_nonzero(info.visible)), int(info.visible.size)
        add_title(p, title_text(pattern, given, point, info), font_size=11, name="title")
        entries = [(f"visible luxel ({n_vis})", VISIBLE_COLOUR), (f"hidden luxel ({n_lux - n_vis})", HIDDEN_COLOUR)]
        if info.engine == "clusters":
            entries += [(f"{CLUSTER_LEGEND} ({len(info.clusters)})", CLUSTER_COLOUR),
                        (f"leaf triangle projected from the point ({len(info.scanned)})", OCCLUDER_COLOUR)]
            if len(info.tested):
                entries.append((f"leaf triangle tested against the few luxels it could hide ({len(info.tested)})",
                                TESTED_COLOUR))
        else:
            entries.append((f"occluder projected from the point ({len(info.scanned)})", OCCLUDER_COLOUR))
        legend_top = 0.01 + 0.045 * len(entries) + 0.005
        swatch_legend(p, entries, position=(0.01, 0.01), size=(0.62, legend_top - 0.01))

        # 2-D view of the light plane from the point's side, u right, v up: a window a little larger than the
        # light, between the legend and the title, the occluders clipped to it
        ex, ey = (nice_ticks(0.0, (1.0 + WINDOW_PAD) * max(abs(a), abs(b)), n=4) for a, b in ((x0, x1), (y0, y1)))
        _plane_window(p, twin, (-ex[-1], ex[-1], -ey[-1], ey[-1]), legend_top,
                      (int(round(2 * ex[-1] / ex[1])) + 1, int(round(2 * ey[-1] / ey[1])) + 1),
                      AXIS_TITLES[given.is_distant])
    return p
