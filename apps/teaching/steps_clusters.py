"""Step 10: clusters — one polygon instead of thousands of triangles.

The light buffer (steps 3-7) projects every candidate triangle from the point and scan-converts it
on its own, so its cost grows with the tessellation: a finely tessellated sphere puts thousands of
triangles between a penumbra point and the light.  The library's default engine,
``ShadowSetup(..., engine="clusters")`` (:mod:`lightbuffer_viz.engine.hierarchy_occlusion`), walks a
bounding-volume hierarchy of *facing clusters* instead: a node wholly between the light's plane and
the point's depth plane whose triangles all face the point the same way is filled as ONE polygon —
its boundary edges projected from the point onto the light's plane, filled by the nonzero winding
rule (:mod:`lightbuffer_viz.engine.winding`) — and only the leaves where that cannot be proved
(near the silhouette seen from the point) are projected triangle by triangle.

The step builds a sphere of about 100,000 triangles over a ground plane under a disk light of
radius 1.5 with 16 x 16 luxels, picks one penumbra point on the ground, and draws on the light's
plane, side by side, what each engine projected for it — both from
:meth:`lightbuffer_viz.api.ShadowSetup.explain`, nothing recomputed here: (left) the light
buffer's projected triangles, (middle) the hierarchy's filled cluster outlines and its leaf
triangles, with the luxels each engine left visible (identical, and equal to brute-force rays:
checked while making the picture).  The right panel is the sphere in 3-D, its triangles coloured
by the cluster they were filled with for that point.  The caption's times are the wall time per
point of each engine's bulk kernel (:meth:`~lightbuffer_viz.api.ShadowSetup.rows`) on a few hundred
penumbra points, after a warm-up run.
"""

import statistics
import time

import numpy as np

from lightbuffer_viz import config
from lightbuffer_viz.api import ShadowSetup
from lightbuffer_viz.engine import hierarchy_occlusion as ho
from lightbuffer_viz.scene import AreaLight, Material, Scene
from lightbuffer_viz.scene.primitives import plane, sphere

from . import common as c
from .steps_projection import _luxel_cells

#: the sphere's tessellation: 2 x 320 x 156 = 99,840 triangles
SPHERE_RESOLUTION = (320, 157)
SPHERE_CENTER = (0.0, 0.0, 1.5)
LIGHT_CENTER = (-3.44, -5.96, 11.08)
LIGHT_RADIUS = 1.5
LIGHT_LUXELS = 16
#: penumbra points timed (each engine: one warm-up run, then the median of REPEATS runs)
N_TIMED = 300
REPEATS = 3
#: filled clusters: a categorical palette (one colour per cluster, the same on the light and in 3-D);
#: hues apart from the luxels' yellow / blue and the leaf triangles' vermillion
CLUSTER_PALETTE = ("#CC79A7", "#009E73", "#8C564B", "#56B4E9", "#7F3C8D", "#11A579", "#E68310", "#3969AC",
                   "#A5AA99", "#80BA5A", "#CF1C90", "#4B4B8F", "#66C5CC", "#B07AA1", "#9C755F", "#2F8AC4")
LEAF = c.OI["vermillion"]
#: leaf triangles the walk tested against a few luxels' segments instead of projecting (as in the luxel view)
TESTED = "#4D4D4D"
OTHER = "#D6D6D6"


def clusters_scene():
    """Ground plane (2 triangles) and a sphere of radius 1 tessellated into 99,840 triangles, one disk light."""
    mats = {"ground": Material("ground", diffuse=(0.78, 0.78, 0.76)),
            "object": Material("object", diffuse=(0.80, 0.52, 0.32))}
    meshes = [plane(center=(0.0, 0.0, 0.0), size=(10.0, 10.0), name="ground", material="ground"),
              sphere(center=SPHERE_CENTER, radius=1.0, resolution=SPHERE_RESOLUTION, name="sphere",
                     material="object")]
    light = AreaLight.disk(LIGHT_CENTER, (0.0, 0.0, 1.25), LIGHT_RADIUS, luxels=LIGHT_LUXELS, name="disk")
    return Scene(meshes, [light], materials=mats, name="fine-sphere",
                 description="a sphere of about 100,000 triangles over a ground plane, one disk light")


def _shadow_centre(scene):
    """Where the light's centre projects the sphere's centre onto the ground (z = 0)."""
    lc, m = np.asarray(scene.lights[0].center), np.asarray(SPHERE_CENTER)
    return lc + (m - lc) * (lc[2] / (lc[2] - m[2]))


def penumbra_points(setup, n=N_TIMED, seed=10):
    """``(point, timed)``: the ground point whose occlusion (by ``setup``) is nearest 0.5 on a line through
    the shadow, and ``n`` random ground points around the shadow that are in penumbra."""
    scene = setup.scene
    sh = _shadow_centre(scene)
    off = config.RECEIVER_OFFSET * scene.size
    d = np.array([sh[0] - LIGHT_CENTER[0], sh[1] - LIGHT_CENTER[1], 0.0])
    d /= np.linalg.norm(d)
    line = sh + np.linspace(-4.0, 4.0, 801)[:, None] * d
    line[:, 2] = off
    occ = setup.occlusion(line)
    point = line[int(np.argmin(np.abs(occ - 0.5)))].copy()
    rng = np.random.default_rng(seed)
    xy = sh[:2] + rng.uniform(-3.5, 3.5, (25 * n, 2))
    pts = np.column_stack([xy, np.full(len(xy), off)])
    o = setup.occlusion(pts)
    timed = pts[(o > 0.0) & (o < 1.0)][:n]
    return point, np.ascontiguousarray(timed)


def time_per_point(setup, points, repeats=REPEATS):
    """Wall seconds per point of ``setup.rows(points)``: one warm-up run, then the median of ``repeats``.

    Returns ``(seconds per point, rows, stats)`` of the last run.
    """
    setup.rows(points)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        rows, stats = setup.rows(points)
        times.append(time.perf_counter() - t0)
    return statistics.median(times) / len(points), rows, stats


def triangle_roles(info, n_tri):
    """(n_tri,) int: the filled cluster (0..C-1) each caster triangle belongs to for this point, -2 for a leaf
    triangle examined one by one, -1 for the rest (culled inside nodes never opened, or behind the point)."""
    role = np.full(n_tri, -1, np.int64)
    role[np.asarray(info.candidates, np.int64)] = -2
    for k, tris in enumerate(info.cluster_triangles):
        role[np.asarray(tris, np.int64)] = k
    return role


def _cluster_colour(k):
    return CLUSTER_PALETTE[k % len(CLUSTER_PALETTE)]


def _light_axes(ax, setup, visible, title):
    """Luxels (visible / hidden) of the light seen from the point; the light's extent with a margin."""
    _luxel_cells(ax, setup, visible, z=1)
    r = LIGHT_RADIUS * 1.12
    ax.set_xlim(-r, r)
    ax.set_ylim(-r, r)
    ax.set_aspect("equal")
    ax.set_xlabel("x on the light (along u)")
    ax.set_ylabel("y on the light (along v)")
    ax.set_title(title)


def _draw_triangles(ax, polygons, colour, lw, alpha_face, gid):
    """Projected polygons (list of (m, 2)) as one collection: translucent faces, near-opaque edges."""
    from matplotlib.collections import PolyCollection

    pc = PolyCollection([np.asarray(p) for p in polygons], facecolors=[(*_rgb(colour), alpha_face)],
                        edgecolors=[(*_rgb(colour), 0.85)], linewidths=lw, zorder=3)
    pc.set_gid(gid)
    ax.add_collection(pc)
    return pc


def _rgb(colour):
    from matplotlib.colors import to_rgb

    return to_rgb(colour)


def nonzero_path(outline):
    """A matplotlib Path whose nonzero-rule fill is the region where the winding number of ``outline`` (a cycle of
    (E, 2, 2) directed edges, in any order) is not zero: one triangle (O, a, b) per edge a -> b from a common
    point O.  The triangles' winding numbers add up to the cycle's (the sides through O cancel along the cycle),
    and matplotlib fills a compound path by the nonzero rule, as the engine does at the luxels."""
    from matplotlib.path import Path

    e = np.asarray(outline, float).reshape(-1, 2, 2)
    o = e[0, 0]
    verts = np.empty((len(e), 4, 2))
    verts[:, 0], verts[:, 1], verts[:, 2], verts[:, 3] = o, e[:, 0], e[:, 1], o
    codes = np.tile([Path.MOVETO, Path.LINETO, Path.LINETO, Path.CLOSEPOLY], len(e))
    return Path(verts.reshape(-1, 2), codes)


def _draw_outlines(ax, outlines, hid):
    """Each filled cluster: its region of nonzero winding number tinted, its projected boundary edges as line
    segments over it; one colour per cluster, thick lines where the fill hid luxels."""
    from matplotlib.collections import LineCollection
    from matplotlib.patches import PathPatch

    segs, cols, widths = [], [], []
    for k, o in enumerate(outlines):
        if not len(o):
            continue
        ax.add_patch(PathPatch(nonzero_path(o), facecolor=(*_rgb(_cluster_colour(k)), 0.2), edgecolor="none",
                               zorder=2))
        segs += list(np.asarray(o, float).reshape(-1, 2, 2))
        cols += [_cluster_colour(k)] * len(o)
        widths += [2.4 if hid[k] else 1.2] * len(o)
    lc = LineCollection(segs, colors=cols, linewidths=widths, zorder=4)
    lc.set_gid("cluster_outlines")
    ax.add_collection(lc)
    return lc


def _sphere_3d(setup, info, point, role):
    """``build(plotter)``: the casters coloured by role (cluster colour, leaf vermillion, rest grey), the point,
    rays from the point to the light's outline."""
    def build(p):
        import pyvista as pv

        tris = setup.tris_world
        n = len(tris)
        pd = pv.PolyData(tris.reshape(-1, 3), np.hstack([np.full((n, 1), 3), np.arange(3 * n).reshape(n, 3)]).ravel())
        palette = np.array([_rgb(OTHER), _rgb(LEAF)] + [_rgb(_cluster_colour(k)) for k in range(len(info.clusters))])
        idx = np.where(role == -1, 0, np.where(role == -2, 1, role + 2))
        pd.cell_data["rgb"] = (255 * palette[idx]).astype(np.uint8)
        sph = pd.extract_cells(np.nonzero(setup.tri_mesh == 1)[0])
        p.add_mesh(sph, scalars="rgb", rgb=True, show_scalar_bar=False, ambient=0.45, diffuse=0.6)
        ground = setup.scene.meshes[0]
        p.add_mesh(pv.PolyData(ground.vertices, np.hstack([np.full((ground.n_faces, 1), 3), ground.faces]).ravel()),
                   color="#EFEFEF")
        p.add_mesh(pv.Sphere(radius=0.06, center=point), color=c.POINT)
        lt = setup.light
        ring = lt.outline_world(24)
        rays = np.vstack([[point, q] for q in ring])
        p.add_mesh(pv.PolyData(rays, lines=np.hstack([np.full((len(ring), 1), 2),
                                                      np.arange(2 * len(ring)).reshape(-1, 2)]).ravel()),
                   color="#555555", line_width=1, lighting=False)
        # look at the sphere's triangles the walk filled or examined (where the rays from p to the light pierce
        # it), from outside the sphere and beside the bundle of rays, far enough back to see p too
        on_sphere = setup.tri_mesh == 1
        busy = tris[(role != -1) & on_sphere] if np.any((role != -1) & on_sphere) else tris[on_sphere]
        look = busy.reshape(-1, 3).mean(axis=0)
        out = look - np.asarray(SPHERE_CENTER)
        out /= np.linalg.norm(out)
        axis = lt.center - point
        side = np.cross(axis, (0.0, 0.0, 1.0))
        side /= np.linalg.norm(side)
        d = 0.45 * out - 0.9 * side
        d /= np.linalg.norm(d)
        eye = look + 2.4 * d
        eye[2] = max(eye[2], 0.12)  # above the ground, looking up at the sphere's underside
        p.camera_position = [tuple(eye), tuple(0.85 * look + 0.15 * point), (0.0, 0.0, 1.0)]
        p.camera.view_angle = 40.0
        p.reset_camera_clipping_range()
    return build


def make_clusters():
    """Step 10: the light buffer's thousands of projected triangles beside the hierarchy's few cluster outlines."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    import numba

    t_start = time.perf_counter()
    scene = clusters_scene()
    clusters = ShadowSetup(scene, 0, config.DEFAULT_LB_RESOLUTION, engine="clusters")
    lbuf = ShadowSetup(scene, 0, config.DEFAULT_LB_RESOLUTION, engine="lightbuffer")
    point, timed = penumbra_points(clusters)
    ic, il = clusters.explain(point), lbuf.explain(point)
    ref = clusters.reference_visible(point[None])[0]
    if not (np.array_equal(ic.visible, il.visible) and np.array_equal(ic.visible, ref)):
        raise AssertionError("step 10: the two engines (or brute force) disagree on the point's visible luxels")
    t_cl, rows_cl, stats_cl = time_per_point(clusters, timed)
    t_lb, rows_lb, stats_lb = time_per_point(lbuf, timed)
    agree = int(np.count_nonzero(np.all(rows_cl == rows_lb, axis=1)))
    n_tri = len(clusters.tris_world)
    role = triangle_roles(ic, n_tri)
    n_edges = sum(len(o) for o in ic.cluster_outlines)
    in_clusters = sum(len(t) for t in ic.cluster_triangles)
    outcome = np.bincount(ic.nodes[:, 1], minlength=len(ho.NODE_OUTCOMES)) if len(ic.nodes) else \
        np.zeros(len(ho.NODE_OUTCOMES), np.int64)
    # every outcome but these three ends the node's branch unopened (depth, footprint, coverage, ... culling)
    culled = int(outcome.sum() - outcome[ho.NODE_OPENED] - outcome[ho.NODE_FILLED] - outcome[ho.NODE_LEAF])
    n_vis, n_lux = int(ic.visible.sum()), int(ic.visible.size)
    rgb3d = c.pyvista_rgb(_sphere_3d(clusters, ic, point, role), (700, 700))

    with c.rc():
        fig = c.new_figure(19.0, 8.4)
        fig.suptitle("Step 10 — clusters: one polygon instead of thousands of triangles (the same penumbra point, "
                     f"a sphere of {n_tri - 2:,} triangles, {n_lux} luxels)")
        ax1 = fig.add_axes([0.035, 0.3, 0.29, 0.58])
        _light_axes(ax1, lbuf, il.visible, f"light buffer: {len(il.scanned):,} triangles projected one by one")
        _draw_triangles(ax1, il.polygons, LEAF, 0.25, 0.04, "lightbuffer_triangles")
        ax2 = fig.add_axes([0.36, 0.3, 0.29, 0.58])
        _light_axes(ax2, clusters, ic.visible, f"cluster hierarchy: {len(ic.clusters)} clusters filled "
                                               f"+ {len(ic.scanned) + len(ic.tested)} leaf triangles")
        _draw_outlines(ax2, ic.cluster_outlines, ic.cluster_hid)
        _draw_triangles(ax2, ic.polygons, LEAF, 1.2, 0.5, "leaf_triangles").set_zorder(5)  # few and thin: on top
        _draw_triangles(ax2, ic.tested_polygons, TESTED, 1.2, 0.5, "tested_triangles").set_zorder(5)
        ax3 = fig.add_axes([0.675, 0.3, 0.31, 0.58])
        c.image_axes(ax3, rgb3d, "the sphere: triangles by the cluster that filled them")

        handles = [Patch(facecolor=c.LUXEL_VISIBLE, edgecolor="#666666", label=f"luxel visible ({n_vis})"),
                   Patch(facecolor=c.LUXEL_HIDDEN, edgecolor="#666666", label=f"luxel hidden ({n_lux - n_vis})"),
                   Line2D([], [], color=LEAF, lw=1.5, label="triangle projected from the point (clipped to the "
                                                            "light's rectangle)")]
        ax1.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.1), fontsize=9.5, ncol=1)
        handles = [Patch(facecolor=(*_rgb(_cluster_colour(0)), 0.2), edgecolor=_cluster_colour(0), lw=2.4,
                         label="cluster outline (filled by winding number): one colour per cluster, as in 3-D"),
                   Line2D([], [], color="#555555", lw=2.4, label="thick outline: its fill hid luxels (thin: none "
                                                                 "still visible)"),
                   Patch(facecolor=(*_rgb(LEAF), 0.25), edgecolor=LEAF, label="leaf triangle projected one by one")]
        if len(ic.tested):
            handles.append(Patch(facecolor=(*_rgb(TESTED), 0.25), edgecolor=TESTED,
                                 label="leaf triangle tested against the few luxels it could hide (its image)"))
        ax2.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.1), fontsize=9.5, ncol=1)
        handles = [Patch(facecolor=_cluster_colour(0), label="in a filled cluster (its colour)"),
                   Patch(facecolor=LEAF, label="leaf triangle examined one by one"),
                   Patch(facecolor=OTHER, label="never examined: culled with its node"),
                   Line2D([], [], marker="o", ls="", color=c.POINT, label="the point p; lines: to the light's rim")]
        ax3.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.02), fontsize=9.5, ncol=2)

        box = dict(facecolor="white", edgecolor="#888888")
        fig.text(0.035, 0.015,
                 f"light buffer (B = {lbuf.lb_resolution}), for this point\n"
                 f"  candidate triangles examined {len(il.candidates):>7,}\n"
                 f"  projected and scan-converted {len(il.scanned):>7,}\n"
                 f"  hid a luxel still visible    {len(il.covering):>7,}\n"
                 f"  time per point ({len(timed)} points) {1e6 * t_lb:>6,.0f} µs",
                 family="monospace", fontsize=10, va="bottom", bbox=box)
        fig.text(0.36, 0.015,
                 f"cluster hierarchy, for this point\n"
                 f"  nodes visited {len(ic.nodes):>5,}: {outcome[ho.NODE_OPENED]} opened, {culled} culled\n"
                 f"  clusters filled {len(ic.clusters):>4} ({n_edges:,} boundary edges, {in_clusters:,} "
                 f"triangles), {int(ic.cluster_hid.sum())} hid\n"
                 f"  leaf triangles  {len(ic.candidates):>4}: {len(ic.scanned)} projected, {len(ic.tested)} tested "
                 f"on segments, {len(ic.covering)} hid\n"
                 f"  time per point ({len(timed)} points) {1e6 * t_cl:>6,.0f} µs",
                 family="monospace", fontsize=10, va="bottom", bbox=box)
        fig.text(0.675, 0.015,
                 f"both engines: {n_vis} of {n_lux} luxels visible, occlusion {ic.occlusion:.3f};\n"
                 f"brute force ({n_lux} rays x {n_tri:,} triangles): {int(ref.sum())} visible, the same luxels\n"
                 f"timed points: same visible luxels at {agree} of {len(timed)};\n"
                 f"{numba.get_num_threads()} Numba threads, wall time after a warm-up",
                 fontsize=10, va="bottom", bbox=box)

    values = dict(n_tri=n_tri, n_sphere=n_tri - 2, n_lux=n_lux, vis=n_vis, occ=ic.occlusion,
                  lb_cand=len(il.candidates), lb_scan=len(il.scanned), lb_cover=len(il.covering),
                  nodes=len(ic.nodes), clusters=len(ic.clusters), edges=n_edges, in_clusters=in_clusters,
                  cl_hid=int(ic.cluster_hid.sum()), culled=culled, leaf=len(ic.candidates), leaf_scan=len(ic.scanned),
                  n_pts=len(timed), t_lb=1e6 * t_lb, t_cl=1e6 * t_cl, speedup=t_lb / t_cl, agree=agree,
                  threads=numba.get_num_threads(), radius=LIGHT_RADIUS,
                  took=time.perf_counter() - t_start)
    data = dict(scene=scene, clusters=clusters, lightbuffer=lbuf, point=point, timed=timed, info_clusters=ic,
                info_lightbuffer=il, reference=ref, role=role, axes=(ax1, ax2, ax3), rows=(rows_cl, rows_lb),
                stats=(stats_cl, stats_lb))
    return c.Made(fig, values=values, data=data)
