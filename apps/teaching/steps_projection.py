"""Steps 5 and 6: projecting a triangle from the point onto the light's plane (Figures 4 and 5), and a
triangle that crosses the point's depth plane (Figure 6).

Both steps call the engine's projection, :func:`lightbuffer_viz.engine.project.project_from_point`,
on the light buffer's own triangle records (:func:`lightbuffer_viz.engine.light_buffer.triangle_records`
for purpose-made sub-triangles).  A vertex ``t`` seen from ``p`` lands on the light's plane at
``q = p + (t - p) d_p / (d_p - d_t)``; in homogeneous form ``X = a_t d_p - a_p d_t``,
``Y = b_t d_p - b_p d_t``, ``W = d_p - d_t``, ``q = (X / W, Y / W)``.

Step 5 draws the projection of one occluding triangle from a penumbra point (side view, and the
light's plane with its luxels), and Figure 5's parametric non-linearity: the triangle is cut into
slices of equal width along one edge *in 3-D*, the engine projects every slice, and the slices'
images are not of equal width — the measured parameter ``t'`` follows the paper's
``t' = d2 t / (d1 + (d2 - d1) t)`` with ``d1, d2`` the endpoints' distances ``W`` from the point's
depth plane.  The animation moves the point across the penumbra.

Step 6 uses a purpose-made scene — a ground plane and one triangle reaching below it — where a
vertex lies *deeper* than the point: its naive image ``X / W`` has ``W < 0`` and lands on the wrong
side of ``p`` (and at ``W = 0``, at infinity).  The engine clips the triangle against ``W >= 0`` and
the light's rectangle before dividing: a bounded polygon that hides exactly the luxels the
brute-force ray test hides.  The animation lowers the vertex through the point's depth plane.
"""

import numpy as np

from lightbuffer_viz import config
from lightbuffer_viz.api import ShadowSetup
from lightbuffer_viz.engine.light_buffer import triangle_records
from lightbuffer_viz.engine.light_space import to_light
from lightbuffer_viz.engine.project import MAX_POLY, project_from_point
from lightbuffer_viz.scene import AreaLight, Mesh, Scene
from lightbuffer_viz.scene.primitives import plane

from . import common as c
from .steps_lightbuffer import teaching_point



def project_records(records, index, local_point, setup, clip=None, always_clip=False):
    """The engine's projection of triangle record ``index`` from a light-local point: (m, 2) polygon.

    ``clip`` is the light-plane clip rectangle ``(x0, x1, y0, y1)``; default the light's own
    (``setup.luxels.clip``), as in the occlusion kernel.  ``always_clip`` clips a triangle lying
    wholly in front of the point too (which the occlusion kernel divides directly and leaves the
    scan conversion to clamp), so the polygon is exactly the part inside the clip rectangle.
    """
    buf = np.empty((6, MAX_POLY))
    px, py = np.empty(MAX_POLY), np.empty(MAX_POLY)
    pa, pb, dp = (float(x) for x in local_point)
    clip = np.asarray(setup.luxels.clip if clip is None else clip, float)
    m = project_from_point(records, int(index), pa, pb, dp, clip, config.NEAR_PLANE, buf, px, py, bool(always_clip))
    return np.column_stack([px[:m], py[:m]])


def project_local_triangles(tris_local, local_point, setup, clip=None):
    """Project (K, 3, 3) light-local triangles with the engine: list of (m, 2) polygons on the light plane."""
    clip = np.asarray(setup.luxels.clip if clip is None else clip, float)
    rec = triangle_records(np.asarray(tris_local, float).reshape(-1, 3, 3), clip)
    return [project_records(rec, k, local_point, setup, clip) for k in range(len(rec))]


def record_of(setup, tri):
    """Light-buffer record index of caster triangle ``tri`` (an index into ``setup.tris_world``)."""
    return int(np.nonzero(setup.buffer.tri_index == int(tri))[0][0])


def _luxel_cells(ax, setup, visible, alpha=1.0, z=1):
    """The light's luxels as squares on its plane, coloured visible / hidden (``visible`` in luxel order)."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Rectangle

    lt = setup.light
    dx, dy = lt.cell_size
    xy = lt.luxel_offsets()
    cols = np.where(np.asarray(visible, bool), c.LUXEL_VISIBLE, c.LUXEL_HIDDEN)
    rects = [Rectangle((x - 0.45 * dx, y - 0.45 * dy), 0.9 * dx, 0.9 * dy) for x, y in xy]
    ax.add_collection(PatchCollection(rects, facecolors=cols, edgecolors="#666666", linewidths=0.3, alpha=alpha,
                                      zorder=z))
    t = np.linspace(0, 2 * np.pi, 200)
    if lt.radius:
        ax.plot(lt.radius * np.cos(t), lt.radius * np.sin(t), color="#7A4A00", lw=1.5, zorder=z + 1)


# ============================================================================ step 5
def projection_example(setup, point):
    """The worked example of step 5 for one point: the occluding triangle, its projection, Figure 5's slices.

    Returns a dict: ``tri`` (caster index), ``local`` (3, 3) its light-local vertices, ``p`` the
    point's light-local ``(a, b, d)``, ``polygon`` (the engine's projection, (m, 2)), ``edge``
    ``(i, j)`` the vertices of the sliced edge (largest ratio of ``W = d_p - d``), ``t`` the slice
    parameters (equal steps in 3-D), ``images`` (n+1, 2) the engine's images of the slice points,
    ``t_measured`` their parameter along the projected edge and ``t_paper`` the paper's formula.
    """
    info = setup.explain(point)
    p = to_light(np.asarray(point, float), setup.frame)
    tri = int(info.covering[0]) if len(info.covering) else int(info.scanned[0])
    loc = to_light(setup.tris_world[tri], setup.frame)
    polygon = project_records(setup.buffer.tri, record_of(setup, tri), p, setup)
    w = p[2] - loc[:, 2]
    pairs = [(0, 1), (1, 2), (2, 0)]
    i, j = max(pairs, key=lambda e: max(w[e[0]], w[e[1]]) / min(w[e[0]], w[e[1]]))
    k = 3 - i - j
    n = 8
    t = np.linspace(0.0, 1.0, n + 1)
    pts = loc[i] + t[:, None] * (loc[j] - loc[i])
    slices = np.stack([np.stack([pts[s], pts[s + 1], loc[k]]) for s in range(n)])
    # a clip rectangle wide enough that no slice is cut or rejected: the images are the plain map X / W
    wide = np.array([-1.0, 1.0, -1.0, 1.0]) * 1e3 * setup.scene.size
    polys = project_local_triangles(slices, p, setup, clip=wide)
    images = np.vstack([polys[0][0]] + [q[1] for q in polys])
    full = images[-1] - images[0]
    t_meas = (images - images[0]) @ full / (full @ full)
    d1, d2 = w[i], w[j]
    t_paper = d2 * t / (d1 + (d2 - d1) * t)
    return dict(tri=tri, local=loc, p=p, polygon=polygon, edge=(i, j), t=t, images=images, t_measured=t_meas,
                t_paper=t_paper, d1=float(d1), d2=float(d2), info=info, slices=polys)


def _side_projection(ax, setup, ex, title=True):
    """Side view (a along u, d down): p, the triangle's vertices and their rays to the light's plane."""
    p, loc = ex["p"], ex["local"]
    ap, dp = p[0], p[2]
    r = setup.light.radius or float(setup.luxels.half[0])
    ax.plot([-r, r], [0, 0], color=c.LIGHT, lw=7, solid_capstyle="butt", zorder=3)
    ax.fill(loc[:, 0], loc[:, 2], color=c.OCCLUDER, alpha=0.35, zorder=2)
    ax.plot(*np.vstack([loc, loc[:1]])[:, [0, 2]].T, color=c.OCCLUDER, lw=1.5, zorder=2)
    # the engine's images of the vertices (a triangle wholly in front of p keeps its 3 vertices, in order)
    qs = ex["polygon"][:, 0] if len(ex["polygon"]) == 3 else ap + (loc[:, 0] - ap) * dp / (dp - loc[:, 2])
    for v in range(3):
        qa = qs[v]
        ax.plot([ap, qa], [dp, 0], color="#444444", lw=1, ls="--", zorder=1)
        ax.plot(qa, 0, "v", color=c.OCCLUDER, ms=9, mec="black", zorder=4)
        ax.annotate(f"t{v}", (loc[v, 0], loc[v, 2]), xytext=(6, -4), textcoords="offset points", fontsize=10,
                    color=c.OCCLUDER, fontweight="bold")
        ax.annotate(f"q{v}", (qa, 0), xytext=(-4, -16), textcoords="offset points", fontsize=10,
                    color=c.OCCLUDER, fontweight="bold")
    i, j = ex["edge"]
    pts = loc[i] + ex["t"][:, None] * (loc[j] - loc[i])
    ax.plot(pts[:, 0], pts[:, 2], "o", color=c.OI["orange"], ms=4, mec="black", mew=0.5, zorder=5)
    ax.plot(ap, dp, "o", color=c.POINT, ms=11, mec="black", zorder=6)
    ax.annotate(f"p  (d_p = {dp:.2f})", (ap, dp), xytext=(10, -2), textcoords="offset points", color=c.POINT,
                fontsize=10.5, fontweight="bold")
    ax.set_ylim(dp + 0.6, -0.8)
    ax.set_xlim(min(-r, ap, *qs) - 0.6, max(r, ap, *qs) + 0.6)
    ax.set_xlabel("a (along u)")
    ax.set_ylabel("depth d")
    if title:
        ax.set_title("side view: each vertex t projected from p\nonto the light's plane (d = 0)")
    ax.grid(alpha=0.2)


def _light_plane(ax, setup, ex, info, polygons=None, title=True, ticks=True):
    """The light's plane seen from the point: luxels, the projected polygon(s), the slice images."""
    from matplotlib.patches import Polygon

    _luxel_cells(ax, setup, info.visible)
    polys = info.polygons if polygons is None else polygons
    for q in polys:
        if len(q) >= 3:
            ax.add_patch(Polygon(q, closed=True, facecolor=c.OCCLUDER, alpha=0.22, edgecolor=c.OCCLUDER, lw=1.2,
                                 ls="--", zorder=3))
    if ex is not None:
        ax.add_patch(Polygon(ex["polygon"], closed=True, facecolor="none", edgecolor="black", lw=2.2, zorder=4))
        for v, q in enumerate(ex["polygon"]):
            ax.annotate(f"q{v}", q, xytext=(5, 5), textcoords="offset points", fontsize=10.5, fontweight="bold",
                        zorder=6, bbox=dict(facecolor="white", edgecolor="none", alpha=0.7, pad=0.5))
        if ticks:
            ax.plot(*ex["images"].T, "o", color=c.OI["orange"], ms=5, mec="black", mew=0.6, zorder=5)
    h = 1.25 * float(setup.luxels.half[0])
    lo, hi = np.array([-h, -h]), np.array([h, h])
    if ex is not None:  # show the whole projected triangle, however far it reaches past the light
        lo = np.minimum(lo, ex["polygon"].min(axis=0) - 0.3 * h)
        hi = np.maximum(hi, ex["polygon"].max(axis=0) + 0.3 * h)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x on the light (along u)")
    ax.set_ylabel("y on the light (along v)")
    if title:
        ax.set_title("the light's plane seen from p: luxels and the projection")


def _legend_luxels(ax, extra=(), **kw):
    """A legend of the luxel colours (visible / hidden) plus ``extra`` handles; ``kw`` go to ``ax.legend``."""
    from matplotlib.patches import Patch

    kw = dict(dict(loc="lower left", fontsize=9.5, framealpha=0.95), **kw)
    ax.legend(handles=[Patch(facecolor=c.LUXEL_VISIBLE, edgecolor="#666666", label="luxel visible from p"),
                       Patch(facecolor=c.LUXEL_HIDDEN, edgecolor="#666666", label="luxel hidden")] + list(extra),
              **kw)


def _move_points(setup, point, n=16, reach=0.45):
    """Ground points on a line through ``point`` toward the plate's shadow centre (across the penumbra)."""
    scene = setup.scene
    k = next(i for i, m in enumerate(scene.meshes) if m.name == "plate")
    cen = scene.meshes[k].vertices.mean(axis=0)
    lc = setup.light.center
    shadow = lc + (cen - lc) * (lc[2] / (lc[2] - cen[2]))
    d = shadow - point
    d[2] = 0.0
    d /= np.linalg.norm(d)
    out = point + np.linspace(-reach, reach, n)[:, None] * d
    out[:, 2] = point[2]
    return out


def make_projection():
    """Step 5: one triangle projected from p (Figure 4) and the slices of Figure 5; GIF: p crosses the penumbra."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    scene = c.teaching_scene()
    setup = ShadowSetup(scene, 0, 16, engine="lightbuffer")
    point = teaching_point(setup)
    ex = projection_example(setup, point)
    info = ex["info"]
    p, loc = ex["p"], ex["local"]
    v0 = loc[0]
    q0 = ex["polygon"][0]
    i, j = ex["edge"]
    mid = len(ex["t"]) // 2
    with c.rc():
        fig = c.new_figure(17.0, 7.4)
        fig.suptitle("Step 5 — projecting an occluding triangle from the point onto the light's plane (Figure 4), "
                     "and why equal steps do not stay equal (Figure 5)")
        ax = fig.add_axes([0.045, 0.1, 0.25, 0.74])
        _side_projection(ax, setup, ex)
        ax2 = fig.add_axes([0.345, 0.22, 0.29, 0.62])
        _light_plane(ax2, setup, ex, info)
        extra = [Patch(facecolor="none", edgecolor="black", lw=2,
                       label=f"{c.mesh_name_of(scene, setup, ex['tri'])} triangle from p"),
                 Line2D([], [], marker="o", ls="", color=c.OI["orange"], mec="black",
                        label="images of equal 3-D steps")]
        _legend_luxels(ax2, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, extra=extra)
        ax3 = fig.add_axes([0.7, 0.42, 0.28, 0.42])
        tt = np.linspace(0, 1, 101)
        d1, d2 = ex["d1"], ex["d2"]
        ax3.plot(tt, d2 * tt / (d1 + (d2 - d1) * tt), color="black", lw=2,
                 label="paper: t' = d2 t / (d1 + (d2 - d1) t)")
        ax3.plot(ex["t"], ex["t_measured"], "o", color=c.OI["orange"], mec="black", ms=8,
                 label="engine: images of the slice points")
        ax3.plot([0, 1], [0, 1], color="#888888", ls=":", label="t' = t (if projection were linear)")
        ax3.set_xlabel("t: fraction along the edge in 3-D (equal steps)")
        ax3.set_ylabel("t': fraction along its image")
        ax3.set_title(f"Figure 5: edge t{i} -> t{j}, d1 = {d1:.2f}, d2 = {d2:.2f}\n(distances from p's depth plane)")
        ax3.legend(loc="lower right", fontsize=9)
        ax3.grid(alpha=0.3)
        fig.text(0.675, 0.05,
                 f"p  = (a, b, d) = ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f})\n"
                 f"t0 = (a, b, d) = ({v0[0]:.3f}, {v0[1]:.3f}, {v0[2]:.3f})\n"
                 f"q0 = p + (t0 - p) d_p / (d_p - d_t0)\n"
                 f"   = ({q0[0]:.3f}, {q0[1]:.3f}) on the light (engine)\n"
                 f"3-D midpoint of the edge (t = 0.5) -> t' = {ex['t_measured'][mid]:.3f};\n"
                 f"paper's formula: {ex['t_paper'][mid]:.3f}.  So the engine clips and\n"
                 "interpolates in homogeneous (X, Y, W), dividing last.",
                 fontsize=10, va="bottom", family="monospace", bbox=dict(facecolor="white", edgecolor="#888888"))

    frames, moved = [], []
    with c.rc():
        for q in _move_points(setup, point):
            fi = setup.explain(q)
            moved.append((q, fi.occlusion))
            ff = c.new_figure(5.6, 5.4, dpi=85)
            ax = ff.add_axes([0.14, 0.1, 0.82, 0.76])
            _light_plane(ax, setup, None, fi, title=False)
            ax.set_xlabel("x on the light (along u)", fontsize=10)
            ax.set_ylabel("y on the light (along v)", fontsize=10)
            ff.suptitle(f"light seen from a point moving across the penumbra\n"
                        f"{int(fi.visible.sum())} of {fi.visible.size} luxels visible, occlusion {fi.occlusion:.2f}",
                        fontsize=11.5)
            frames.append(c.figure_rgb(ff))
    values = dict(tri=ex["tri"], mesh=c.mesh_name_of(scene, setup, ex["tri"]), a0=float(v0[0]), b0=float(v0[1]),
                  d0=float(v0[2]), dp=float(p[2]), qx=float(q0[0]), qy=float(q0[1]), d1=d1, d2=d2,
                  tmid=float(ex["t_measured"][mid]), tpaper=float(ex["t_paper"][mid]),
                  occ=info.occlusion, vis=int(info.visible.sum()), n_lux=int(info.visible.size),
                  occ_min=min(o for _, o in moved), occ_max=max(o for _, o in moved))
    return c.Made(fig, frames=frames, fps=4.0, values=values, data=dict(setup=setup, point=point, example=ex,
                                                                         moved=moved))


# ============================================================================ step 6
#: the crossing triangle: two vertices above the ground, the third (C) at height ``z`` (below: crossing)
CROSS_A = (-0.3, -0.9, 1.0)
CROSS_B = (-0.3, 0.9, 1.0)
CROSS_C_XY = (1.3, 0.0)
CROSS_Z_STILL = -1.0
CROSS_Z_SWEEP = np.linspace(0.9, -1.2, 22)


def crossing_scene(z_c=CROSS_Z_STILL):
    """A ground plane and one triangle whose vertex C (at height ``z_c``) may reach below the ground.

    The light (disk of radius 1, 16 x 16 luxels) sits straight above at height 8 looking down, with
    ``u = +x``, ``v = -y``, so a point's depth is ``8 - z`` and the ground is a plane of constant depth:
    a point on the ground and a vertex below it are exactly the paper's Figure 6 case.
    """
    light = AreaLight.disk((0.0, 0.0, 8.0), (0.0, 0.0, 0.0), 1.0, luxels=16, up=(0.0, -1.0, 0.0), name="disk")
    tri = Mesh(np.array([CROSS_A, CROSS_B, (*CROSS_C_XY, z_c)], float), [[0, 1, 2]], name="crossing")
    return Scene([plane(size=(8.0, 8.0), name="ground"), tri], [light], name="crossing-depth-plane")


def crossing_point(setup):
    """A ground point under the crossing triangle in penumbra (occlusion nearest 0.5, C behind its depth plane)."""
    xs, ys = np.meshgrid(np.linspace(-0.2, 1.2, 29), np.linspace(-0.8, 0.8, 33))
    pts = np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, 1e-4 * setup.scene.size)])
    occ = setup.occlusion(pts)
    return pts[int(np.argmin(np.abs(occ - 0.5)))].copy()


def crossing_example(z_c, point=None):
    """Step 6's numbers for vertex C at height ``z_c``: naive vertex images vs the engine's clipped polygon.

    Returns a dict: ``setup``, ``point`` (world), ``p`` (light-local), ``local`` (3, 3) triangle,
    ``W`` (3,) ``d_p - d_t`` per vertex, ``naive`` (3, 2) ``(X / W, Y / W)`` per vertex (what dividing
    without clipping gives; inf where ``W = 0``), ``polygon`` (the engine's projection clipped in
    homogeneous coordinates to ``W >= 0`` and the light's rectangle: what can hide a luxel),
    ``info`` (the engine's walk: visible luxels) and ``reference`` (brute-force visibility, (L,) bool).
    """
    setup = ShadowSetup(crossing_scene(z_c), 0, 8, engine="lightbuffer")
    point = crossing_point(setup) if point is None else np.asarray(point, float)
    p = to_light(point, setup.frame)
    t = int(np.nonzero(setup.tri_mesh == 1)[0][0])
    loc = to_light(setup.tris_world[t], setup.frame)
    X = loc[:, 0] * p[2] - p[0] * loc[:, 2]
    Y = loc[:, 1] * p[2] - p[1] * loc[:, 2]
    W = p[2] - loc[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        naive = np.column_stack([X / W, Y / W])
    polygon = project_records(setup.buffer.tri, record_of(setup, t), p, setup, always_clip=True)
    info = setup.explain(point)
    ref = setup.reference_visible(point[None])[0]
    return dict(setup=setup, point=point, p=p, local=loc, W=W, naive=naive, polygon=polygon, info=info,
                reference=ref, z_c=float(z_c), tri=t)


def _crossing_side(ax, ex, title=True):
    """Side view (a along u, d down) of the crossing triangle, p and its depth plane, naive rays."""
    p, loc, W, naive = ex["p"], ex["local"], ex["W"], ex["naive"]
    ap, dp = p[0], p[2]
    ax.plot([-1, 1], [0, 0], color=c.LIGHT, lw=7, solid_capstyle="butt", zorder=3)
    ax.axhline(dp, color=c.POINT, ls="--", lw=1.3)
    ax.text(2.9, dp - 0.06, "p's depth plane\n(W = 0)", color=c.POINT, fontsize=9.5, va="bottom", ha="right")
    ax.text(1.1, 0.0, "light", color="#7A4A00", fontsize=9.5, va="center")
    ax.axhspan(dp, dp + 3, color="#DDDDDD", alpha=0.6, zorder=0)
    ax.text(-2.9, dp + 0.15, "behind p: clipped away\n(W < 0)", fontsize=9, color="#555555", va="top")
    order = [0, 2]  # A and C: B projects onto A along v
    ax.plot(loc[order, 0], loc[order, 2], color=c.OCCLUDER, lw=3, zorder=2)
    for v, name in ((0, "A, B"), (2, "C")):
        ax.annotate(name, (loc[v, 0], loc[v, 2]), xytext=(6, 2), textcoords="offset points", fontsize=10.5,
                    color=c.OCCLUDER, fontweight="bold")
        if W[v] > 0:
            ax.plot([ap, naive[v, 0]], [dp, 0], color="#444444", lw=1, ls="--")
        elif W[v] < 0:  # the naive ray goes from t through p and on, to the wrong side of the light
            ax.plot([loc[v, 0], naive[v, 0]], [loc[v, 2], 0], color=c.OI["vermillion"], lw=1.5, ls="--")
    ax.plot(ap, dp, "o", color=c.POINT, ms=10, mec="black", zorder=5)
    ax.annotate("p", (ap, dp), xytext=(6, -5), textcoords="offset points", color=c.POINT, fontweight="bold",
                ha="left", va="top")
    ax.set_xlim(-3.0, 3.0)
    ax.set_ylim(dp + 1.6, -0.8)
    ax.set_xlabel("a (along u)")
    ax.set_ylabel("depth d")
    if title:
        from matplotlib.lines import Line2D

        ax.set_title("side view (along v)")
        ax.legend(handles=[Line2D([], [], color="#444444", lw=1, ls="--", label="ray from p through A, B\n(W > 0)"),
                           Line2D([], [], color=c.OI["vermillion"], lw=1.5, ls="--",
                                  label="naive ray from C through p\n(W < 0): the wrong side")],
                  loc="upper right", bbox_to_anchor=(1.0, 0.86), fontsize=8.5, framealpha=0.95)
    ax.grid(alpha=0.2)


def _naive_label(ax, q, name, lim):
    """Mark a naive vertex image ``q``: a square inside the view, an arrow at the border with its value outside."""
    if not np.all(np.isfinite(q)):
        ax.text(0.5, 0.03, f"naive {name}: W = 0, at infinity", transform=ax.transAxes, ha="center",
                color=c.OI["vermillion"], fontsize=10, fontweight="bold")
        return
    if np.abs(q).max() <= lim:
        ax.plot(*q, "s", color=c.OI["vermillion"], ms=7, zorder=6)
        ax.annotate(f"{name}'", q, xytext=(5, 5), textcoords="offset points", color=c.OI["vermillion"],
                    fontsize=10.5, fontweight="bold", zorder=6)
    else:
        e = q / np.abs(q).max() * lim * 0.94
        ax.annotate(f"{name}' at ({q[0]:.0f}, {q[1]:.0f})", e, xytext=(-e[0] / lim * 45, -e[1] / lim * 30),
                    textcoords="offset points", ha="center", va="center", color=c.OI["vermillion"], fontsize=9.5,
                    fontweight="bold", zorder=6, arrowprops=dict(arrowstyle="<-", color=c.OI["vermillion"]))


def wide_limit(ex, cap=40.0):
    """Half-size of the wide light-plane view: the naive images that are finite, at most ``cap``."""
    q = ex["naive"][np.all(np.isfinite(ex["naive"]), axis=1)]
    return float(min(cap, max(3.0, 1.15 * np.abs(q).max() if len(q) else 3.0)))


def _crossing_wide(ax, ex, lim, title=True):
    """The light's plane at large: the naive triangle (dashed) vs the true region, clipped only to the view."""
    from matplotlib.patches import Circle, Polygon

    setup, naive = ex["setup"], ex["naive"]
    true = project_records(setup.buffer.tri, record_of(setup, ex["tri"]), ex["p"], setup,
                           clip=(-lim, lim, -lim, lim))
    if len(true) >= 3:
        ax.add_patch(Polygon(true, closed=True, facecolor=c.OCCLUDER, alpha=0.3, edgecolor=c.OCCLUDER, lw=2,
                             zorder=2))
    if np.all(np.isfinite(naive)):
        ax.add_patch(Polygon(naive, closed=True, fill=False, edgecolor=c.OI["vermillion"], lw=2.2, ls="--", zorder=4))
    for v, name in enumerate("ABC"):
        _naive_label(ax, naive[v], name, lim)
    ax.add_patch(Circle((0, 0), setup.light.radius, facecolor=c.LIGHT, edgecolor="#7A4A00", zorder=5))
    if title:
        ax.annotate("the light", (0, 0), xytext=(12, -16), textcoords="offset points", fontsize=9.5,
                    color="#7A4A00")
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("x on the light's plane (along u)")
    ax.set_ylabel("y (along v)")
    ax.grid(alpha=0.2)
    if title:
        ax.set_title("the light's plane, wide: what the triangle\ncovers seen from p")
    return true


def _crossing_plane(ax, ex, title=True):
    """The light's plane near the light: luxels (engine), clip rectangle, the engine's clipped polygon."""
    from matplotlib.patches import Polygon, Rectangle

    setup, info, poly = ex["setup"], ex["info"], ex["polygon"]
    _luxel_cells(ax, setup, info.visible)
    cx0, cx1, cy0, cy1 = setup.luxels.clip
    ax.add_patch(Rectangle((cx0, cy0), cx1 - cx0, cy1 - cy0, fill=False, edgecolor="#555555", ls=":", lw=1.2))
    if len(poly) >= 3:
        ax.add_patch(Polygon(poly, closed=True, facecolor=c.OCCLUDER, alpha=0.3, edgecolor="black", lw=2.2,
                             zorder=4))
    lim = 1.3 * float(setup.luxels.half[0])
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_xlabel("x on the light (along u)")
    ax.set_ylabel("y on the light (along v)")
    if title:
        ax.set_title("near the light: the engine's polygon\n(clipped first, divided last)")


def _sweep_curve(ax, sweep, current=None, here="the still", short=False, **legend):
    """Naive image of C (its x) and the largest |x| of the engine's clipped polygon against C's depth.

    The dashed line marks ``d_C = d_p`` (W = 0), the solid one the depth ``current`` of C in the
    picture shown (labelled ``here``); both are in the legend (``legend``: keywords of ``ax.legend``;
    ``short``: one-word labels, for the small animation frames).
    """
    from matplotlib.lines import Line2D

    d = np.array([s["d_c"] for s in sweep])
    nx = np.array([s["naive_x"] for s in sweep])
    px = np.array([s["poly_max"] for s in sweep])
    dp = sweep[0]["dp"]
    names = (("naive x of C'", "engine, clipped: |x|", "W = 0", here) if short else
             ("naive x of C' = X / W", "engine's polygon (clipped): largest |x|",
              "d_C = d_p: C on p's depth plane (W = 0)", f"C in {here} (d_C = {current or 0:.2f})"))
    ax.plot(d, np.clip(nx, -60, 60), "o-", color=c.OI["vermillion"], ms=4, label=names[0])
    ax.plot(d, px, "s-", color=c.OCCLUDER, ms=4, label=names[1])
    ax.axvline(dp, color=c.POINT, ls="--", lw=1.2)
    handles, _ = ax.get_legend_handles_labels()
    handles.append(Line2D([], [], color=c.POINT, ls="--", lw=1.2, label=names[2]))
    if current is not None:
        ax.axvline(current, color="black", lw=1)
        handles.append(Line2D([], [], color="black", lw=1, label=names[3]))
    ax.set_ylim(-62, 62)
    ax.set_xlabel("depth of vertex C")
    ax.set_ylabel("x on the light's plane")
    ax.legend(handles=handles, **dict(dict(loc="upper left", bbox_to_anchor=(0.0, -0.2), fontsize=8.5,
                                            framealpha=0.95), **legend))
    ax.grid(alpha=0.3)


def make_crossing():
    """Step 6: a triangle crossing p's depth plane — naive division vs homogeneous clipping; GIF: C sinks."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    ex = crossing_example(CROSS_Z_STILL)
    point = ex["point"]
    sweep = []
    for z in CROSS_Z_SWEEP:
        e = crossing_example(z, point)
        sweep.append(dict(z=float(z), d_c=float(e["local"][2, 2]), dp=float(e["p"][2]), naive_x=float(e["naive"][2, 0]),
                          poly_max=float(np.abs(e["polygon"][:, 0]).max()) if len(e["polygon"]) else 0.0, ex=e))
    info, ref = ex["info"], ex["reference"]
    agree = int(np.count_nonzero(info.visible == ref))
    poly = ex["polygon"]
    W = ex["W"]
    nc = ex["naive"][2]
    lim = wide_limit(ex)
    with c.rc():
        fig = c.new_figure(18.0, 7.4)
        fig.suptitle("Step 6 — a triangle that crosses the point's depth plane (Figure 6): dividing each vertex "
                     "by W flips it, clipping in homogeneous coordinates does not")
        ax = fig.add_axes([0.04, 0.1, 0.19, 0.74])
        _crossing_side(ax, ex)
        ax2 = fig.add_axes([0.27, 0.1, 0.25, 0.74])
        _crossing_wide(ax2, ex, lim)
        ax2.legend(handles=[Patch(facecolor=c.OCCLUDER, alpha=0.4, edgecolor=c.OCCLUDER,
                                  label="true region (engine, clipped to this view)"),
                            Line2D([], [], color=c.OI["vermillion"], ls="--", lw=2,
                                   label="naive: A', B', C' = (X / W, Y / W)")],
                   loc="upper left", fontsize=9, framealpha=0.95)
        ax3 = fig.add_axes([0.565, 0.1, 0.2, 0.74])
        _crossing_plane(ax3, ex)
        _legend_luxels(ax3, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2, fontsize=9,
                       extra=[Patch(fill=False, edgecolor="#555555", ls=":", lw=1.2,
                                    label="the light's rectangle (clip)")])
        ax4 = fig.add_axes([0.8, 0.52, 0.185, 0.32])
        _sweep_curve(ax4, sweep, ex["local"][2, 2])
        ax4.set_title("as C sinks, the naive image runs off\nto infinity and comes back flipped;\n"
                      "the engine's clipped polygon stays finite", fontsize=10.5)
        fig.text(0.795, 0.05,
                 f"C: d = {ex['local'][2, 2]:.2f}; p: d_p = {ex['p'][2]:.2f}\n"
                 f"W_C = d_p - d_C = {W[2]:.2f} < 0\n"
                 f"naive C' = X / W = ({nc[0]:.1f}, {nc[1]:.1f}):\n"
                 f"  on the wrong side of p\n"
                 f"engine: clip to W >= 0 and the\n"
                 f"  light's rectangle, then divide:\n"
                 f"  {len(poly)} vertices, |x|, |y| <= {np.abs(poly).max():.3f}\n"
                 f"hidden luxels: engine {int((~info.visible).sum())},\n"
                 f"  brute-force rays {int((~ref).sum())} (agree on\n  {agree} of {ref.size})",
                 fontsize=10, va="bottom", family="monospace", bbox=dict(facecolor="white", edgecolor="#888888"))

    frames = []
    with c.rc():
        for s_ in sweep:
            e = s_["ex"]
            ff = c.new_figure(9.4, 3.9, dpi=84)
            ff.suptitle(f"vertex C at depth {s_['d_c']:.2f} (p at {s_['dp']:.2f}): W_C = {e['W'][2]:+.2f}, "
                        f"occlusion {e['info'].occlusion:.2f}", fontsize=12)
            a1 = ff.add_axes([0.06, 0.13, 0.27, 0.72])
            _crossing_wide(a1, e, 40.0, title=False)
            a1.set_xlabel("light's plane x", fontsize=9.5)
            a1.set_ylabel("y", fontsize=9.5)
            a2 = ff.add_axes([0.37, 0.13, 0.25, 0.72])
            _crossing_plane(a2, e, title=False)
            a2.set_xlabel("near the light: x", fontsize=9.5)
            a2.set_ylabel("")
            a3 = ff.add_axes([0.7, 0.15, 0.28, 0.7])
            _sweep_curve(a3, sweep, s_["d_c"], here="this frame", short=True, loc="upper right", bbox_to_anchor=None,
                         fontsize=7.5, framealpha=0.85)
            frames.append(c.figure_rgb(ff))
    values = dict(dc=float(ex["local"][2, 2]), dp=float(ex["p"][2]), wc=float(W[2]), ncx=float(nc[0]),
                  ncy=float(nc[1]), n_poly=len(poly), pmax=float(np.abs(poly).max()),
                  hidden=int((~info.visible).sum()), hidden_ref=int((~ref).sum()), agree=agree, n_lux=int(ref.size),
                  occ=info.occlusion, n_sweep=len(sweep), sweep_pmax=max(s_["poly_max"] for s_ in sweep),
                  naive_max=max(abs(s_["naive_x"]) for s_ in sweep if np.isfinite(s_["naive_x"])))
    return c.Made(fig, frames=frames, fps=4.0, values=values, data=dict(example=ex, sweep=sweep))
