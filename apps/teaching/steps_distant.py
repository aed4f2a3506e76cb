"""Step 11: a light at infinity — projection becomes a translation (docs/design.md §14).

A distant light (the sun) is a cone of directions: its luxels are directions ``-w + τ_x u + τ_y v`` of
*tangent coordinates* ``τ``, and the cone of half-angle ``α`` is the disk ``|τ| <= tan α``.  The engine
puts the frame's origin beyond the scene, so every caster has ``d > 0``; the ray from a point ``p =
(a_p, b_p, d_p)`` along ``τ`` reaches the plane ``d = 0`` at ``(a_p, b_p) + d_p τ`` and nothing lies
beyond it.  So each point sees a *finite* light of its own on ``d = 0``: the sun's disk scaled by ``d_p``
and moved under the point (:func:`lightbuffer_viz.engine.hierarchy_occlusion.distant_luxels`), which the
cluster walk handles exactly as a finite light.  Divided by ``d_p`` and moved back by ``(-a_p, -b_p)``, the
image of a vertex ``t`` is ``(a_t - a_p, b_t - b_p) / (d_p - d_t)``: the finite light's central projection
with the point moved to unit depth and the triangles translated — the "translation" of the title.

The picture: the teaching scene under the teaching disk light and under a distant light from the same
direction, about as wide in the sky as the disk seen from the ground.  Top: side views in each light's
frame (projected along ``v``) — the rays from ``p`` converging on the disk, and parallel within ``±α``
toward the distant light, reaching ``d = 0`` on ``p``'s virtual light (and on a second point's, moved).
Bottom: what each walk saw — the disk's luxels from ``p``, the virtual light on ``d = 0`` in scene
units, and the same in tangent coordinates.  Every polygon, luxel and number is the engine's
(:meth:`lightbuffer_viz.api.ShadowSetup.explain`); the visible luxels are checked against rays with no far
end while the picture is made.
"""

import numpy as np

from lightbuffer_viz.api import ShadowSetup
from lightbuffer_viz.engine.light_space import to_light
from lightbuffer_viz.scene import AreaLight
from lightbuffer_viz.viz.common import count

from . import common as c

#: the distant light's angular diameter (degrees): about the angle the teaching disk (radius 1, some 8.7
#: away) subtends from the ground, so the two pictures compare; the real sun (0.53°) would be a hairline
ANGLE = 13.0
LUXELS = 16
#: the second point, on the box's top (the box spans z 0..1 around (-1.4, 0.8)): another depth, another place
SECOND = (-1.4, 0.8, 1.0)
VIRTUAL = c.OI["orange"]
SECOND_COLOUR = c.OI["sky"]
OTHER = "#C8C8C8"


def distant_light():
    """The teaching scene's distant light: from the disk light's direction, :data:`ANGLE` degrees across."""
    direction = np.subtract(c.LIGHT_CENTER, c.LIGHT_AIM)
    return AreaLight.distant(direction, ANGLE, luxels=LUXELS, name="sun")


def distant_point(setup, finite):
    """A ground point in the penumbra of both lights whose distant occlusion is nearest 0.5, among those whose
    walk filled a cluster when there are any (ground points around the plate's shadow along the light's
    direction, scored by the engine)."""
    scene = setup.scene
    s = setup.light.direction
    plate = next(m for m in scene.meshes if m.name == "plate").vertices.mean(axis=0)
    shadow = plate - s * (plate[2] / s[2])
    off = 1e-4 * scene.size
    g = np.linspace(-1.6, 1.6, 65)
    xy = shadow[:2] + np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    pts = np.column_stack([xy, np.full(len(xy), off)])
    rows, stats = setup.rows(pts)
    occ, occ_f = setup.occlusion_from_rows(rows), finite.occlusion(pts)
    both = (occ > 0) & (occ < 1) & (occ_f > 0) & (occ_f < 1)
    # prefer a point whose walk filled a cluster (the picture then shows both ways of hiding luxels)
    score = np.where(both, np.abs(occ - 0.5) + np.where(stats[:, 3] > 0, 0.0, 1.0), np.inf)
    return pts[int(np.argmin(score))].copy()


def _roles(info, n_tri):
    """(n_tri,) int: 2 hid a luxel from the point, 1 examined (leaf or filled cluster), 0 the rest."""
    role = np.zeros(n_tri, np.int64)
    role[np.asarray(info.candidates, np.int64)] = 1
    for tris in info.cluster_triangles:
        role[np.asarray(tris, np.int64)] = 1
    role[np.asarray(info.hiding, np.int64)] = 2
    return role


def _triangles_side(ax, setup, info):
    """Every caster triangle projected along v into the light frame's (a, d), coloured by its role for p."""
    from matplotlib.collections import PolyCollection

    loc = to_light(setup.tris_world, setup.frame)
    role = _roles(info, len(loc))
    ground = np.array([setup.scene.meshes[k].name == "ground" for k in setup.tri_mesh])
    role_drawn = np.where(ground, 0, role)  # the ground p stands on is drawn as the rest (it would cover the view)
    style = {0: (OTHER, 0.45), 1: ("#7FA7C9", 0.7), 2: (c.OCCLUDER, 0.9)}
    for r in (0, 1, 2):
        sel = loc[role_drawn == r][:, :, [0, 2]]
        if len(sel):
            col, alpha = style[r]
            ax.add_collection(PolyCollection(list(sel), facecolors=col, edgecolors=col, alpha=alpha,
                                             linewidths=0.5, zorder=2 + r))
    return role


def _finite_side(ax, setup, info, local):
    """Side view of the finite disk: its rays from p converge on the light's plane d = 0."""
    ap, _, dp = local
    r = setup.light.radius
    _triangles_side(ax, setup, info)
    ax.fill([-r, r, ap], [0, 0, dp], color=c.OI["yellow"], alpha=0.35, zorder=0)
    for e in (-r, r):
        ax.plot([e, ap], [0, dp], color="#8A6D00", lw=1.4, zorder=5)
    ax.plot([-r, r], [0, 0], color=c.LIGHT, lw=7, solid_capstyle="butt", zorder=6)
    ax.plot(ap, dp, "o", color=c.POINT, ms=9, mec="black", zorder=7)
    ax.annotate(f"p (d_p = {dp:.2f})", (ap, dp), xytext=(10, -14), textcoords="offset points", color=c.POINT,
                fontsize=10, fontweight="bold")
    ax.text(r + 0.15, 0.25, "the disk light (d = 0)", color="#8A5A00", fontsize=10, va="top")
    ax.set_xlim(min(ap, -r) - 3.2, max(ap, r) + 3.2)
    ax.set_ylim(dp + 1.6, -1.0)
    ax.set_xlabel("a (along u)")
    ax.set_ylabel("depth d (from the light's plane)")
    ax.set_title("finite disk light: the rays from p converge on it")
    ax.grid(alpha=0.2)


def _virtual_segment(ax, local, tan_a, colour, label, ms=9, dy=-14):
    """A point's cone of rays (half-angle α, drawn projected along v) up to d = 0 and its virtual light there."""
    ap, _, dp = local
    lo, hi = ap - dp * tan_a, ap + dp * tan_a
    ax.fill([lo, hi, ap], [0, 0, dp], color=colour, alpha=0.25, zorder=0)
    for e in (lo, hi):
        ax.plot([e, ap], [0, dp], color=colour, lw=1.3, zorder=5)
    ax.plot([lo, hi], [0, 0], color=colour, lw=7, solid_capstyle="butt", zorder=6)
    ax.plot(ap, dp, "o", color=colour, ms=ms, mec="black", zorder=7)
    ax.annotate(label, (ap, dp), xytext=(10, dy), textcoords="offset points", color="black", fontsize=10)
    return lo, hi


def _distant_side(ax, setup, info, local, local_q, tan_a):
    """Side view in the distant light's frame: p's and q's cones of parallel-sided rays reaching d = 0."""
    _triangles_side(ax, setup, info)
    ap, _, dp = local
    lo, hi = _virtual_segment(ax, local, tan_a, VIRTUAL, f"p (d_p = {dp:.2f})")
    _virtual_segment(ax, local_q, tan_a, SECOND_COLOUR, f"q on the box (d_q = {local_q[2]:.2f})", ms=7, dy=6)
    ax.plot(ap, dp, "o", color=c.POINT, ms=9, mec="black", zorder=8)
    x0 = min(ap, local_q[0]) - 4.0
    ax.axhline(0.0, color="#555555", ls="--", lw=1, zorder=1)
    ax.text(x0 + 0.15, -0.25, "the frame's plane d = 0, beyond every caster", color="#333333", fontsize=9.5,
            va="bottom")
    ax.annotate("p's virtual light:\n(a_p, b_p) + d_p τ", (hi - 0.15, 0.0), xytext=(x0 + 0.2, 2.6), fontsize=9.5,
                color="#8A5A00", arrowprops=dict(arrowstyle="->", color="#8A5A00"))
    ax.set_xlim(x0, max(ap, local_q[0]) + 4.0)
    ax.set_ylim(dp + 1.6, -1.6)
    ax.set_xlabel("a (along u)")
    ax.set_ylabel("depth d (from the frame's plane)")
    ax.set_title(f"distant light, {ANGLE:g}° across: parallel rays within ±α")
    ax.grid(alpha=0.2)


def _luxels(ax, centres, cell, visible, radius):
    """Luxel squares of ``cell`` (dx, dy) at ``centres`` (L, 2), coloured visible / hidden, and the disk's rim."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Rectangle

    dx, dy = cell
    cols = np.where(np.asarray(visible, bool), c.LUXEL_VISIBLE, c.LUXEL_HIDDEN)
    rects = [Rectangle((x - 0.45 * dx, y - 0.45 * dy), 0.9 * dx, 0.9 * dy) for x, y in centres]
    pc = PatchCollection(rects, facecolors=cols, edgecolors="#666666", linewidths=0.3, zorder=1)
    pc.set_gid("luxels")
    ax.add_collection(pc)
    mid = np.asarray(centres, float).mean(axis=0) if len(centres) else np.zeros(2)
    return mid, radius


def _occluders(ax, polygons, outlines, gid):
    """Projected polygons (translucent blue) and filled clusters' boundaries (lines), as the engine gave them."""
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.patches import PathPatch

    from .steps_clusters import nonzero_path

    pc = PolyCollection([np.asarray(p) for p in polygons if len(p) >= 3], facecolors=(0.0, 0.45, 0.7, 0.25),
                        edgecolors=(0.0, 0.3, 0.5, 0.9), linewidths=0.8, zorder=3)
    pc.set_gid(f"{gid}_polygons")
    ax.add_collection(pc)
    for o in outlines:  # each filled cluster's region of nonzero winding number, tinted (as in step 10)
        if len(o):
            ax.add_patch(PathPatch(nonzero_path(o), facecolor=(0.8, 0.47, 0.65, 0.22), edgecolor="none", zorder=2))
    segs = [s for o in outlines for s in np.asarray(o, float).reshape(-1, 2, 2)]
    lc = LineCollection(segs, colors=c.OI["purple"], linewidths=2.0, zorder=4)
    lc.set_gid(f"{gid}_outlines")
    ax.add_collection(lc)


def _disk_axes(ax, centre, radius, title, xlabel, ylabel):
    t = np.linspace(0, 2 * np.pi, 200)
    ax.plot(centre[0] + radius * np.cos(t), centre[1] + radius * np.sin(t), color="#7A4A00", lw=1.5, zorder=2)
    r = 1.3 * radius
    ax.set_xlim(centre[0] - r, centre[0] + r)
    ax.set_ylim(centre[1] - r, centre[1] + r)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=11.5)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)


def make_distant():
    """Step 11: a distant light's per-point virtual light on d = 0 beside the finite disk light."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    scene = c.teaching_scene(light=distant_light())
    finite_scene = c.teaching_scene()
    sun = ShadowSetup(scene, 0)
    disk = ShadowSetup(finite_scene, 0)
    point = distant_point(sun, disk)
    second = np.array(SECOND, float) + np.array([0.0, 0.0, 1e-4 * scene.size])
    info, info_q, info_f = sun.explain(point), sun.explain(second), disk.explain(point)
    ref = sun.reference_visible(point[None])[0]
    if not np.array_equal(info.visible, ref):
        raise AssertionError("step 11: the engine and the rays disagree on the point's visible luxels")
    local, local_q = to_light(point, sun.frame), to_light(second, sun.frame)
    local_f = to_light(point, disk.frame)
    lt = sun.light
    tan_a = float(lt.radius)
    tau = lt.luxel_offsets()
    n_lux = int(info.visible.size)

    with c.rc():
        fig = c.new_figure(18.0, 11.6)
        fig.suptitle("Step 11 — a light at infinity: projection becomes a translation (each point sees its own "
                     "finite light on d = 0)")
        ax1 = fig.add_axes([0.05, 0.56, 0.27, 0.36])
        _finite_side(ax1, disk, info_f, local_f)
        ax2 = fig.add_axes([0.39, 0.56, 0.27, 0.36])
        _distant_side(ax2, sun, info, local, local_q, tan_a)
        fig.legend(handles=[Patch(color=c.OCCLUDER, label="triangles that hide luxels from p"),
                            Patch(color="#7FA7C9", label="examined by p's walk (leaves, filled clusters)"),
                            Patch(color=OTHER, label="other triangles, and the ground"),
                            Patch(color=c.OI["yellow"], alpha=0.5, label="p's rays to the disk light"),
                            Patch(color=VIRTUAL, alpha=0.5, label="p's rays toward the distant light"),
                            Patch(color=SECOND_COLOUR, alpha=0.5, label="q's rays: the same cone, moved")],
                   loc="upper left", bbox_to_anchor=(0.69, 0.92), fontsize=9.5, framealpha=0.95)
        n_edges = sum(len(o) for o in info.cluster_outlines)
        fig.text(0.69, 0.56,
                 "the engine's numbers (distant light)\n"
                 f"p = (a_p, b_p, d_p)\n  = ({local[0]:.3f}, {local[1]:.3f}, {local[2]:.3f})\n"
                 f"virtual light: centre (a_p, b_p),\n  radius d_p tan α = {local[2] * tan_a:.3f}\n"
                 f"q: centre ({local_q[0]:.3f}, {local_q[1]:.3f}),\n  radius {local_q[2] * tan_a:.3f}\n"
                 f"p's walk: {len(info.nodes)} nodes, {len(info.clusters)} clusters\n"
                 f"  filled ({n_edges} edges), {len(info.candidates)} leaf triangles\n"
                 f"visible {int(info.visible.sum())} of {n_lux} (rays: {int(ref.sum())})\n"
                 f"occlusion {info.occlusion:.3f}",
                 fontsize=9.5, va="bottom", family="monospace", bbox=dict(facecolor="white", edgecolor="#888888"))

        # bottom: what each walk saw
        ax3 = fig.add_axes([0.045, 0.07, 0.27, 0.36])
        fl = disk.light
        _luxels(ax3, fl.luxel_offsets(), fl.cell_size, info_f.visible, fl.radius)
        _occluders(ax3, info_f.polygons + info_f.tested_polygons, info_f.cluster_outlines, "finite")
        _disk_axes(ax3, (0.0, 0.0), fl.radius, f"the disk seen from p: {int(info_f.visible.sum())} of "
                   f"{info_f.visible.size} luxels visible", "x on the light (along u)", "y on the light (along v)")
        ax4 = fig.add_axes([0.375, 0.07, 0.27, 0.36])
        dp = local[2]
        on_plane = [local[:2] + dp * np.asarray(q) for q in info.polygons + info.tested_polygons]
        outlines = [local[:2] + dp * np.asarray(o) for o in info.cluster_outlines]
        _luxels(ax4, info.virtual_luxels, dp * np.asarray(lt.cell_size), info.visible, dp * tan_a)
        _occluders(ax4, on_plane, outlines, "virtual")
        _disk_axes(ax4, local[:2], dp * tan_a, f"p's virtual light on d = 0: {int(info.visible.sum())} of {n_lux} "
                   "visible", "a on d = 0 (scene units)", "b on d = 0")
        ax5 = fig.add_axes([0.705, 0.07, 0.27, 0.36])
        _luxels(ax5, tau, lt.cell_size, info.visible, tan_a)
        _occluders(ax5, info.polygons + info.tested_polygons, info.cluster_outlines, "tangent")
        _disk_axes(ax5, (0.0, 0.0), tan_a, "÷ d_p, moved by (−a_p, −b_p): the disk |τ| ≤ tan α",
                   "τ_x = tan θ_x", "τ_y = tan θ_y")
        ax5.legend(handles=[Patch(color=c.LUXEL_VISIBLE, label="visible luxel"),
                            Patch(color=c.LUXEL_HIDDEN, label="hidden luxel"),
                            Patch(facecolor=(0.0, 0.45, 0.7, 0.25), edgecolor=(0.0, 0.3, 0.5),
                                  label="triangle projected from p"),
                            Line2D([], [], color=c.OI["purple"], lw=2, label="filled cluster's boundary")],
                   loc="upper right", fontsize=8.5, framealpha=0.95)

    values = dict(angle=ANGLE, n_lux=n_lux, ap=float(local[0]), bp=float(local[1]), dp=float(dp),
                  rp=float(dp * tan_a), aq=float(local_q[0]), bq=float(local_q[1]), dq=float(local_q[2]),
                  rq=float(local_q[2] * tan_a), nodes=len(info.nodes), clusters=len(info.clusters),
                  filled=count(len(info.clusters), "cluster"),
                  leaf=len(info.candidates), vis=int(info.visible.sum()), ref=int(ref.sum()), occ=info.occlusion,
                  vis_f=int(info_f.visible.sum()), n_lux_f=int(info_f.visible.size))
    data = dict(scene=scene, finite_scene=finite_scene, setup=sun, finite=disk, point=point, second=second,
                info=info, info_q=info_q, info_f=info_f, local=local, local_q=local_q,
                axes=(ax1, ax2, ax3, ax4, ax5))
    return c.Made(fig, values=values, data=data)
