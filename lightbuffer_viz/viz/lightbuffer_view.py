"""Light-buffer view: how the light buffer answers one point (Fossum & Fussell §3.2, §4.1).

Left: the light's window on its projection plane as the ``B x B`` grid of
lb-regions, coloured by how many triangles each region lists; the point's
neighbourhood bound (black rectangle), the regions whose lists were walked
(outlined), the point's screen position (cross).  Right: the scene in 3-D
with the triangles examined for the point (by what became of them), the
point, the shadow frustum from the point to the light's outline and the
light's luxels (visible from the point or hidden).

Every number comes from :meth:`lightbuffer_viz.ShadowSetup.explain` of the
light-buffer engine (``engine="lightbuffer"``: the paper's walk through
lb-regions, whatever the library's default engine is); the view only draws it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import ViewError
from . import common

if TYPE_CHECKING:
    import pyvista
    from numpy.typing import ArrayLike

    from ..api import Explanation, ShadowSetup
    from ..engine.light_buffer import LightBuffer
    from ..scene.scene import Scene

#: what became of an examined triangle -> (role, label, colour): Okabe–Ito
ROLES = ((0, "examined, culled (not projected)", "#56B4E9"),
         (1, "projected, hid no new luxel", "#009E73"),
         (2, "hid a luxel (covering)", "#D55E00"))
CASTER_GREY = "#C8C8C8"
VISITED = "#CC79A7"
NEIGHBOURHOOD = "#000000"
POINT = "#CC0000"
LUXEL_LIT = "#FFD21F"
LUXEL_HIDDEN = "#3A3A3A"
#: the ground (a scene's largest flat mesh) where its triangles were examined: neutral, in no legend
GROUND = "#D8D2C4"
FRUSTUM = "#555555"
#: the left panel's layout (normalised viewport coordinates): the grid framed in GRID_BOX, the legend above
#: it, the colour bar under it
GRID_BOX = (0.14, 0.3, 0.98, 0.78)


def regions_polydata(buffer: LightBuffer, ix: tuple[int, int] | None = None,
                     iy: tuple[int, int] | None = None) -> pyvista.PolyData:
    """lb-regions ``ix[0]..ix[1]`` x ``iy[0]..iy[1]`` (inclusive; default all) on the screen (z = 0).

    Parameters
    ----------
    buffer : LightBuffer
        The light buffer (:attr:`lightbuffer_viz.ShadowSetup.buffer`).
    ix, iy : (int, int), optional
        Inclusive ranges of region columns and rows (default all).

    Returns
    -------
    pyvista.PolyData
        Quads with cell arrays ``list_length`` (from ``buffer.list_lengths``), ``ix``, ``iy``.
    """
    x0, y0, rw, rh = (float(t) for t in buffer.window)
    b = buffer.resolution
    ix = (0, b - 1) if ix is None else ix
    iy = (0, b - 1) if iy is None else iy
    gx, gy = np.meshgrid(np.arange(ix[0], ix[1] + 1), np.arange(iy[0], iy[1] + 1))
    pd = visited_polydata(buffer, np.column_stack([gx.ravel(), gy.ravel()]), z=0.0)
    pd.cell_data["list_length"] = np.asarray(buffer.list_lengths)[gy.ravel(), gx.ravel()].astype(np.float64)
    return pd


def _rect(x0, y0, x1, y1, z=0.0):
    import pyvista as pv

    return pv.lines_from_points(np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z], [x0, y0, z]]))


def visited_polydata(buffer: LightBuffer, regions: ArrayLike, z: float = 1e-6) -> pyvista.PolyData:
    """The walked regions as quads (cell array ``ix``, ``iy``) slightly above the grid.

    Parameters
    ----------
    buffer : LightBuffer
        The light buffer.
    regions : (R, 2) array_like of int
        ``(ix, iy)`` of each region (:attr:`Explanation.regions`).
    z : float, default 1e-6
        Height above the screen plane.

    Returns
    -------
    pyvista.PolyData
        One quad per region (empty for none).
    """
    import pyvista as pv

    x0, y0, rw, rh = (float(t) for t in buffer.window)
    regions = np.asarray(regions, np.int64).reshape(-1, 2)
    n = len(regions)
    if n == 0:
        return pv.PolyData()
    lo = np.stack([x0 + regions[:, 0] * rw, y0 + regions[:, 1] * rh], 1)
    corners = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float) * [rw, rh]
    pts2 = (lo[:, None, :] + corners[None]).reshape(-1, 2)
    pts = np.column_stack([pts2, np.full(len(pts2), z)])
    faces = np.hstack([np.full((n, 1), 4), np.arange(4 * n).reshape(n, 4)]).ravel()
    pd = pv.PolyData(pts, faces)
    pd.cell_data["ix"], pd.cell_data["iy"] = regions[:, 0], regions[:, 1]
    return pd


def triangles_polydata(tris: ArrayLike, ids: ArrayLike) -> pyvista.PolyData:
    """(T, 3, 3) world triangles -> PolyData with cell array ``triangle_id``.

    Parameters
    ----------
    tris : (T, 3, 3) array_like of float
        Triangles (world coordinates).
    ids : array_like of int
        Which of them to include.

    Returns
    -------
    pyvista.PolyData
        One cell per triangle in ``ids`` order (empty for none).
    """
    import pyvista as pv

    ids = np.asarray(ids, np.int64)
    t = np.asarray(tris, float)[ids].reshape(-1, 3)
    n = len(ids)
    if n == 0:
        return pv.PolyData()
    pd = pv.PolyData(t, np.hstack([np.full((n, 1), 3), np.arange(3 * n).reshape(n, 3)]).ravel())
    pd.cell_data["triangle_id"] = ids
    return pd


def zoom_range(buf: LightBuffer, info: Explanation, margin: float = 0.15
               ) -> tuple[tuple[int, int], tuple[int, int]]:
    """Inclusive region ranges ``(ix0, ix1), (iy0, iy1)`` framing the busy regions and the point's neighbourhood.

    The busy regions are those listing a quarter of the longest list or more; the ranges are padded by
    ``margin``; the whole grid if there is nothing to frame.

    Parameters
    ----------
    buf : LightBuffer
        The light buffer.
    info : Explanation
        The point's walk (its ``neighbourhood``).
    margin : float, default 0.15
        Padding, as a share of each range's length.

    Returns
    -------
    ((int, int), (int, int))
        The column and row ranges.
    """
    b = buf.resolution
    ll = np.asarray(buf.list_lengths)
    iy, ix = np.nonzero(ll >= max(1.0, 0.25 * ll.max()))
    if min(info.neighbourhood) >= 0:
        ix = np.concatenate([ix, info.neighbourhood[:2]])
        iy = np.concatenate([iy, info.neighbourhood[2:]])
    if len(ix) == 0:
        return (0, b - 1), (0, b - 1)
    out = []
    for lo, hi in ((ix.min(), ix.max()), (iy.min(), iy.max())):
        pad = int(np.ceil(margin * (hi - lo + 1)))
        lo, hi = int(max(0, lo - pad)), int(min(b - 1, hi + pad))
        step = region_step(hi - lo + 1)  # the ends on multiples of the axis' step: round region indices
        lo, end = step * (lo // step), min(b, step * -(-(hi + 1) // step))
        out.append((lo, end - 1))
    return tuple(out)


def region_step(n: int, most: int = 6) -> int:
    """The step of round region-index ticks (1, 2, 5, 10, 20, ...) giving at most ``most`` intervals over
    ``n`` regions.

    Parameters
    ----------
    n : int
        Regions along the axis.
    most : int, default 6
        The most intervals.

    Returns
    -------
    int
    """
    k = 0
    while True:
        for m in (1, 2, 5):
            step = m * 10 ** k
            if -(-int(n) // step) <= most:
                return step
        k += 1


def _frame_left(p, buf, rx, ry):
    """Fit the shown regions into :data:`GRID_BOX` of the viewport (parallel projection, y up)."""
    x0, y0, rw, rh = (float(t) for t in buf.window)
    lo = np.array([x0 + rx[0] * rw, y0 + ry[0] * rh])
    hi = np.array([x0 + (rx[1] + 1) * rw, y0 + (ry[1] + 1) * rh])
    c = 0.5 * (lo + hi)
    p.camera.focal_point = (c[0], c[1], 0.0)
    p.camera.position = (c[0], c[1], 10.0 * float(np.max(hi - lo)) + 1.0)
    p.camera.up = (0.0, 1.0, 0.0)
    p.reset_camera_clipping_range()
    vx0, vy0, vx1, vy1 = p.renderer.GetViewport()
    ww, wh = p.window_size
    aspect = max(1.0, (vx1 - vx0) * ww) / max(1.0, (vy1 - vy0) * wh)
    bx0, by0, bx1, by1 = GRID_BOX
    p.camera.parallel_scale = max(0.5 * (hi[1] - lo[1]) / (by1 - by0), 0.5 * (hi[0] - lo[0]) / ((bx1 - bx0) * aspect))
    p.camera.SetWindowCenter(1.0 - (bx0 + bx1), 1.0 - (by0 + by1))  # the grid's centre at the box's


def _region_axes(p, buf, rx, ry):
    """Region-index axes along the shown grid's lower and left edges (column ``ix``, row ``iy``)."""
    x0, y0, rw, rh = (float(t) for t in buf.window)
    a, b = x0 + rx[0] * rw, x0 + (rx[1] + 1) * rw
    c, d = y0 + ry[0] * rh, y0 + (ry[1] + 1) * rh
    for key, pa, pb, rng, title in (("ix", (a, c, 0.0), (b, c, 0.0), (rx[0], rx[1] + 1), "lb-region column ix"),
                                    ("iy", (a, d, 0.0), (a, c, 0.0), (ry[1] + 1, ry[0]), "")):
        n = int(rng[1] - rng[0]) if key == "ix" else int(rng[0] - rng[1])
        step = region_step(n)
        whole = n % step == 0 and min(rng) % step == 0  # ends on the step: a label on every multiple of it
        r = p.add_ruler(pa, pb, title=title, number_labels=n // step + 1 if whole else min(n, 6) + 1,
                        label_format="%.0f", font_size_factor=0.7, label_color="black", tick_color="black")
        r.SetRange(*rng)
        r.SetAdjustLabels(not whole)  # else (the grid's far edge cut the range) VTK's own round labels
        r.GetTitleTextProperty().SetColor(0.0, 0.0, 0.0)
        p.remove_actor(r, render=False)
        p.add_actor(r, name=f"axis_{key}", reset_camera=False, pickable=False)  # named (add_ruler names none)


def _frustum_camera(p, scene, light, point, cand_tris):
    """Look at the point and its candidate triangles from the scene camera's side, close enough
    that the highlighted triangles read; the frustum's lines run off toward the light."""
    up = np.asarray(scene.camera.up if scene.camera is not None else (0.0, 0.0, 1.0), float)
    near = point if cand_tris is None else 0.5 * (point + cand_tris.reshape(-1, 3).mean(0))
    reach = 0.0 if cand_tris is None else float(np.linalg.norm(cand_tris.reshape(-1, 3) - near, axis=1).max())
    reach = max(reach, 0.08 * scene.geometry_size)
    if scene.camera is not None:
        d = np.asarray(scene.camera.eye, float) - near
    else:
        d = np.array([1.0, -1.0, 0.8])
    d = d / (np.linalg.norm(d) or 1.0)
    p.camera_position = [tuple(near + 3.2 * reach * d), tuple(near), tuple(up)]
    p.camera.view_angle = 45.0
    p.reset_camera_clipping_range()


def _ground_meshes(scene):
    """Indices of the scene's ground: its largest mesh by area, if that mesh is flat (one plane)."""
    best, area = None, 0.0
    for k, m in enumerate(scene.meshes):
        if not m.n_faces:
            continue
        v = np.asarray(m.vertices, float)
        t = v[np.asarray(m.faces)]
        a = 0.5 * float(np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum())
        if a > area:
            best, area = k, a
    if best is None:
        return []
    v = np.asarray(scene.meshes[best].vertices, float)
    centred = v - v.mean(0)
    flat = np.linalg.svd(centred, compute_uv=False)[-1] <= 1e-9 * max(1.0, float(np.abs(centred).max()))
    return [best] if flat else []


def _cmap(colours):
    from matplotlib.colors import ListedColormap

    return ListedColormap(list(colours))


#: subplot layout of the view (the GUI makes its embedded plotter with it)
LAYOUT = {"shape": (1, 2), "col_weights": [1, 1.15]}


def lightbuffer_plotter(scene: Scene, setup: ShadowSetup, info: Explanation, point: ArrayLike,
                        off_screen: bool = True, window_size: tuple[int, int] = (1400, 800),
                        plotter: pyvista.Plotter | None = None) -> pyvista.Plotter:
    """A :class:`pyvista.Plotter` showing the light buffer of ``setup``'s light answering one ``point``.

    The view only draws: the setup and its walk for the point are computed by the caller
    (:func:`lightbuffer_viz.views.lightbuffer_inputs`).

    Parameters
    ----------
    scene : Scene
        The scene.
    setup : ShadowSetup
        The light-buffer engine's setup of the light (``engine="lightbuffer"``): its lb-regions are drawn.
    info : Explanation
        ``setup.explain(point)``.
    point : (3,) array_like
        The world point explained.
    off_screen : bool, default True
        Render headless; False opens a window on ``show()``.
    window_size : (int, int), default (1400, 800)
        Window size in pixels.
    plotter : pyvista.Plotter, optional
        Draw into this plotter (of the view's ``LAYOUT``; cleared first), e.g. the GUI's embedded one.

    Returns
    -------
    pyvista.Plotter
        Viewport (0, 0): the lb-regions; (0, 1): the scene.  ``plotter.lbviz_explanation``
        holds the :class:`~lightbuffer_viz.api.Explanation` drawn (of the light-buffer engine),
        ``plotter.lbviz_setup`` the setup.

    Raises
    ------
    ViewError
        When ``setup`` is not the light-buffer engine's, or ``info`` another engine's walk.
    """
    import pyvista as pv

    from .classification import legend_actor

    if setup.engine != "lightbuffer" or info.engine != "lightbuffer":
        raise ViewError(f"the light-buffer view draws the light buffer's walk: it needs a setup and an explanation "
                        f"of engine 'lightbuffer', got {setup.engine!r} and {info.engine!r}")
    lt = setup.light
    point = np.asarray(point, np.float64).reshape(3)
    buf = setup.buffer
    b = buf.resolution
    x0, y0, rw, rh = (float(t) for t in buf.window)

    p = common.new_plotter(off_screen=off_screen, window_size=window_size, plotter=plotter, **LAYOUT)
    common.attach(p, "lbviz_explanation", info)
    common.attach(p, "lbviz_setup", setup)

    # ------------------------------------------------------------ left: the regions
    p.subplot(0, 0)
    p.set_background(common.BACKGROUND, all_renderers=False)
    rx, ry = zoom_range(buf, info)
    grid = regions_polydata(buf, rx, ry)
    ticks = common.nice_ticks(0.0, max(1.0, float(np.max(buf.list_lengths))), integer=True)
    p.add_mesh(grid, scalars="list_length", cmap="cividis", clim=(0.0, float(ticks[-1])), show_scalar_bar=False,
               lighting=False, name="regions")
    common.add_colour_bar(p, "triangles listed in each lb-region", ticks, fmt="%.0f", position_x=0.1,
                          position_y=0.02, width=0.8, height=0.075, font_size=13)
    z = 2e-6
    p.add_mesh(_rect(x0 + rx[0] * rw, y0 + ry[0] * rh, x0 + (rx[1] + 1) * rw, y0 + (ry[1] + 1) * rh, z),
               color="#666666", line_width=1, lighting=False, name="window")
    ix0, ix1, iy0, iy1 = info.neighbourhood
    if min(info.neighbourhood) >= 0:
        p.add_mesh(visited_polydata(buf, info.regions), style="wireframe", color=VISITED, line_width=3,
                   lighting=False, name="visited")
        p.add_mesh(_rect(x0 + ix0 * rw, y0 + iy0 * rh, x0 + (ix1 + 1) * rw, y0 + (iy1 + 1) * rh, 2 * z),
                   color=NEIGHBOURHOOD, line_width=3, lighting=False, name="neighbourhood")
    if np.all(np.isfinite(info.screen)):
        sx, sy = (float(t) for t in info.screen)
        arm = 0.8 * max(rw, rh)
        cross = pv.PolyData(np.array([[sx - arm, sy, 3 * z], [sx + arm, sy, 3 * z],
                                      [sx, sy - arm, 3 * z], [sx, sy + arm, 3 * z]]), lines=[2, 0, 1, 2, 2, 3])
        p.add_mesh(cross, color=POINT, line_width=3, lighting=False, name="screen_point")
    p.view_xy()
    p.enable_parallel_projection()
    _region_axes(p, buf, rx, ry)
    _frame_left(p, buf, rx, ry)  # after the axes (adding them resets the camera)
    common.add_title(p, f"light buffer of light {setup.light_index} '{lt.name}': {b} x {b} lb-regions on its "
                     f"window\nbusiest columns {rx[0]}..{rx[1]}, rows {ry[0]}..{ry[1]} shown\n(column ix to the right, row iy up)",
                     font_size=10, name="left_title")
    p.add_actor(legend_actor([("neighbourhood bound", NEIGHBOURHOOD), ("regions walked", VISITED),
                              ("the point's position on the window", POINT)], position=(0.02, 0.8),
                             size=(0.5, 0.11)), name="left_legend")

    # ------------------------------------------------------------ right: the scene
    p.subplot(0, 1)
    p.set_background("#F7F7F7", all_renderers=False)
    cand = np.asarray(info.candidates, np.int64)
    rest = np.setdiff1d(np.arange(len(setup.tris_world)), cand)
    if len(rest):
        p.add_mesh(triangles_polydata(setup.tris_world, rest), color=CASTER_GREY, opacity=0.55,
                   name="casters")
    others = [k for k, m in enumerate(scene.meshes) if not m.casts_shadows and m.n_faces]
    if others:
        p.add_mesh(common.scene_polydata(scene, others), color=CASTER_GREY, opacity=0.55, name="non_casters")
    ground = _ground_meshes(scene)
    on_ground = np.isin(np.asarray(setup.tri_mesh)[cand], ground) & ~np.isin(cand, info.scanned)
    if on_ground.any():  # the ground's culled triangles would paint it in the culled colour: neutral instead
        p.add_mesh(triangles_polydata(setup.tris_world, cand[on_ground]), color=GROUND, name="ground")
    cand = cand[~on_ground]
    if len(cand):
        cpd = triangles_polydata(setup.tris_world, cand)
        role = np.zeros(len(cand))
        role[np.isin(cand, info.scanned)] = 1
        role[np.isin(cand, info.covering)] = 2
        cpd.cell_data["role"] = role
        p.add_mesh(cpd, scalars="role", cmap=_cmap(c for _, _, c in ROLES), clim=(-0.5, 2.5), n_colors=3,
                   show_scalar_bar=False, name="candidates")  # examined triangles: exactly info.candidates
    radius = 0.006 * scene.geometry_size  # of the geometry, not of the far lights
    p.add_mesh(pv.Sphere(radius=radius, center=point), color=POINT, name="point")
    outline = lt.outline_world(24)
    rays = np.vstack([[point, q] for q in outline])
    p.add_mesh(pv.PolyData(rays, lines=np.hstack([np.full((len(outline), 1), 2),
                                                  np.arange(2 * len(outline)).reshape(-1, 2)]).ravel()),
               color=FRUSTUM, line_width=1, lighting=False, name="frustum")
    lux = common.light_luxels_polydata(lt, info.visible)
    p.add_mesh(lux, scalars="visible", cmap=_cmap([LUXEL_HIDDEN, LUXEL_LIT]), clim=(-0.5, 1.5), n_colors=2,
               show_scalar_bar=False, lighting=False, name="light_luxels")
    p.add_mesh(common.light_outline_polydata(lt), color="#7A5C00", line_width=3, lighting=False,
               name="light_outline")
    # frame the triangles that were projected (a culled ground plane would dwarf them)
    framed = info.scanned if len(info.scanned) else cand
    _frustum_camera(p, scene, lt, point, setup.tris_world[framed] if len(framed) else None)
    n_vis = int(np.count_nonzero(info.visible))
    cand = np.asarray(info.candidates, np.int64)
    counts = (f"point ({point[0]:.3g}, {point[1]:.3g}, {point[2]:.3g})\n"
              f"its position on the light's window (a/d, b/d)   ({info.screen[0]:.4f}, {info.screen[1]:.4f})\n"
              f"lb-regions walked       {len(info.regions):6d}   (neighbourhood {ix0}..{ix1} x {iy0}..{iy1})\n"
              f"candidate triangles     {len(cand):6d}   of {len(setup.tris_world):,}\n"
              f"scan-converted          {len(info.scanned):6d}\n"
              f"covering a luxel        {len(info.covering):6d}\n"
              f"luxels visible          {n_vis:6d}   of {len(info.visible)}\n"
              f"occlusion               {info.occlusion:8.3f}")
    lines = counts.splitlines()
    width = max(map(len, lines))
    counts = "\n".join(line.ljust(width) for line in lines)  # equal lengths: columns survive right-justifying
    common.add_title(p, counts, position="upper_right", font_size=max(8, round(11 * window_size[0] / 1400)),
                     font="courier", name="counts")
    # the luxels are off this panel (the frustum runs toward them): the counts say how many are visible
    p.add_actor(legend_actor([(label, c) for _, label, c in ROLES]
                             + [("the point", POINT), ("lines to the light's outline", FRUSTUM)],
                             position=(0.02, 0.02), size=(0.45, 0.2)), name="right_legend")
    p.subplot(0, 0)
    return p
