"""Step 7: scan conversion of the projected polygons into luxel bit rows, and counting.

The light is a bitmap: row ``j`` of its ``gx x gy`` grid is one ``uint64`` whose bit ``i`` is set
where cell ``(i, j)`` is a luxel (``setup.luxels.rows``).  For each polygon the light buffer
projected from the point (:meth:`lightbuffer_viz.api.ShadowSetup.explain`), the engine's
:func:`lightbuffer_viz.engine.scan_convert.scan_convert_grid` intersects every luxel row's centre
line with the polygon, turns the span into a bit mask and clears it: ``visible &= ~mask`` (the
paper's "precomputed boolean vector ANDed into the scanline").  The visible luxels are counted
with a population count per row (:func:`lightbuffer_viz.engine.bits.popcount`).

The picture shows the grid, the polygons, every row's span (read from the engine's own edge table,
the ``spans`` scratch array), the bit rows before and after, the popcounts, and the visible
fraction — compared with the brute-force ray test
(:meth:`lightbuffer_viz.api.ShadowSetup.reference_visible`).  The animation scans row by row.
"""

import numpy as np

from lightbuffer_viz.api import ShadowSetup
from lightbuffer_viz.engine.bits import popcount, rows_to_bool
from lightbuffer_viz.engine.scan_convert import scan_convert_grid

from . import common as c

POLY_COLOURS = (c.OI["vermillion"], c.OI["purple"], c.OI["green"], c.OI["sky"], c.OI["black"])



def scan_point(setup, min_polygons=2):
    """A ground point in the plate's penumbra where at least ``min_polygons`` projected triangles hide luxels.

    Ground points on a grid around the plate's shadow are explained by the engine; the one with
    enough covering triangles and occlusion nearest 0.5 wins (the step-4 point if none has enough).
    """
    scene = setup.scene
    k = next(i for i, m in enumerate(scene.meshes) if m.name == "plate")
    lc = setup.light.center
    cen = scene.meshes[k].vertices.mean(axis=0)
    shadow = lc + (cen - lc) * (lc[2] / (lc[2] - cen[2]))
    g = np.linspace(-1.2, 1.2, 13)
    best, score = None, np.inf
    for dx in g:
        for dy in g:
            q = np.array([shadow[0] + dx, shadow[1] + dy, 1e-4 * scene.size])
            info = setup.explain(q)
            if len(info.covering) >= min_polygons and 0 < info.occlusion < 1 and abs(info.occlusion - 0.5) < score:
                best, score = q, abs(info.occlusion - 0.5)
    if best is None:
        from .steps_lightbuffer import teaching_point

        best = teaching_point(setup)
    return best


def bits_string(row, gx):
    """A bit row as text, column 0 first (left to right, like the picture): ``'1'`` set, ``'.'`` clear."""
    row = int(row)
    return "".join("1" if (row >> i) & 1 else "." for i in range(gx))


def scan_rows(setup, info):
    """Scan-convert the point's projected polygons with the engine, polygon by polygon.

    Returns a dict: ``light`` (gy,) uint64 the light's rows; ``masks`` (K, gy) uint64 each
    polygon's span masks over the whole grid (all bits set, then cleared where the polygon covers
    a cell centre: the boolean vectors); ``spans`` (K, gy, 2) the engine's left / right ``x`` of
    each polygon on each row centre line (NaN where the row is not crossed); ``after`` (K+1, gy)
    the visible rows before and after each polygon; ``popcount`` (gy,) visible luxels per row;
    ``visible`` (L,) bool in luxel order; ``n_visible``, ``n_luxels``.
    """
    lx = setup.luxels
    gy, gx = len(lx.rows), lx.samples.shape[1]
    full = np.uint64((1 << gx) - 1) if gx < 64 else np.uint64(0xFFFFFFFFFFFFFFFF)
    masks, spans = [], []
    rows = lx.rows.copy()
    after = [rows.copy()]
    for poly in info.polygons:
        px, py = np.ascontiguousarray(poly[:, 0]), np.ascontiguousarray(poly[:, 1])
        sp = np.empty((2, 64))
        sp[0], sp[1] = np.inf, -np.inf
        cover = np.full(gy, full, np.uint64)
        scan_convert_grid(px, py, len(px), lx.lattice, gx, gy, cover, sp)
        masks.append(~cover & full)
        s = np.where((sp[0, :gy] <= sp[1, :gy])[:, None], sp[:, :gy].T, np.nan)
        spans.append(s)
        scan_convert_grid(px, py, len(px), lx.lattice, gx, gy, rows, np.empty((2, 64)))
        after.append(rows.copy())
    pc = np.array([popcount(r) for r in rows], np.int64)
    visible = rows_to_bool(rows[None], setup.light.mask)[0]
    return dict(light=lx.rows.copy(), masks=np.array(masks, np.uint64).reshape(-1, gy),
                spans=np.array(spans).reshape(-1, gy, 2), after=np.array(after, np.uint64), popcount=pc,
                visible=visible, n_visible=int(pc.sum()), n_luxels=lx.n_luxels, gx=gx, gy=gy)


def _grid(ax, setup, sc, upto=None, current=None, polygons=None):
    """The luxel grid: cells (luxel or not), row centre lines, polygons, spans; rows below ``upto`` done."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Polygon, Rectangle

    lx = setup.luxels
    x0, y0, dx, dy = lx.lattice
    gx, gy = sc["gx"], sc["gy"]
    mask = setup.light.mask
    final = sc["after"][-1]
    rects, cols = [], []
    for j in range(gy):
        row = final[j] if (upto is None or j < upto) else sc["light"][j]
        for i in range(gx):
            rects.append(Rectangle((x0 + i * dx, y0 + j * dy), dx, dy))
            if not mask[j, i]:
                cols.append("white")
            else:
                cols.append(c.LUXEL_VISIBLE if (int(row) >> i) & 1 else c.LUXEL_HIDDEN)
    ax.add_collection(PatchCollection(rects, facecolors=cols, edgecolors="#9A9A9A", linewidths=0.5, zorder=1))
    for j in range(gy):
        yc = y0 + (j + 0.5) * dy
        ax.plot([x0, x0 + gx * dx], [yc, yc], color="#777777", lw=0.4, ls=":", zorder=2)
    polys = [np.asarray(q) for q in (polygons or [])]
    for k, poly in enumerate(polys):
        col = POLY_COLOURS[k % len(POLY_COLOURS)]
        ax.add_patch(Polygon(poly, closed=True, fill=False, edgecolor=col, lw=2.2, zorder=4))
        for j in range(gy):
            if upto is not None and j > (current if current is not None else upto - 1):
                continue
            l, r = sc["spans"][k, j]
            if np.isfinite(l):
                yc = y0 + (j + 0.5) * dy + (k - 0.5 * (len(polys) - 1)) * 0.18 * dy
                lo, hi = max(l, x0 - 0.3 * dx), min(r, x0 + (gx + 0.3) * dx)
                if lo < hi:
                    ax.plot([lo, hi], [yc, yc], color=col, lw=3.2, solid_capstyle="butt", zorder=5)
    if current is not None:
        ax.add_patch(Rectangle((x0, y0 + current * dy), gx * dx, dy, fill=False, edgecolor="black", lw=2.5, zorder=6))
    ax.set_xlim(x0 - 0.4 * dx, x0 + (gx + 0.4) * dx)
    ax.set_ylim(y0 - 0.4 * dy, y0 + (gy + 0.4) * dy)
    ax.set_aspect("equal")
    ax.set_xlabel("x on the light (along u)")
    ax.set_ylabel("y on the light (along v)")


def make_scan():
    """Step 7: the luxel grid, projected polygons, row spans, bit rows and popcounts vs brute force; GIF by row."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    scene = c.teaching_scene()
    setup = ShadowSetup(scene, 0, 16, engine="lightbuffer")
    point = scan_point(setup)
    info = setup.explain(point)
    sc = scan_rows(setup, info)
    ref = setup.reference_visible(point[None])[0]
    n_ref = int(ref.sum())
    differ = int(np.count_nonzero(ref != info.visible))
    gx, gy = sc["gx"], sc["gy"]
    lx = setup.luxels
    y0, dy = lx.lattice[1], lx.lattice[3]
    names = [f"{c.mesh_name_of(scene, setup, t)} #{int(t)}" for t in info.scanned]
    K = len(info.polygons)
    frac = sc["n_visible"] / sc["n_luxels"]

    with c.rc():
        fig = c.new_figure(17.5, 8.6)
        fig.suptitle("Step 7 — scan conversion: each projected polygon becomes one bit mask per luxel row, "
                     "ANDed out of the light's bits; popcount counts what is left")
        ax = fig.add_axes([0.05, 0.17, 0.35, 0.71])
        _grid(ax, setup, sc, polygons=info.polygons)
        ax.set_title(f"the light's {gx} x {gy} grid ({sc['n_luxels']} luxels) seen from p")
        handles = [Patch(facecolor=c.LUXEL_VISIBLE, edgecolor="#999999", label="luxel, still visible"),
                   Patch(facecolor=c.LUXEL_HIDDEN, edgecolor="#999999", label="luxel, hidden"),
                   Patch(facecolor="white", edgecolor="#999999", label="cell outside the light")]
        handles += [Line2D([], [], color=POLY_COLOURS[k % 5], lw=3, label=f"polygon {k + 1} ({names[k]}) and its "
                           f"span on each row") for k in range(K)]
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=2, fontsize=9.5)
        tx = fig.add_axes([0.42, 0.17, 0.57, 0.71], sharey=ax)
        tx.set_axis_off()
        # header cells padded to the widths of the row cells below
        head = "row  " + "light row".ljust(gx) + "".join("     " + f"polygon {k + 1}".ljust(gx) for k in range(K)) \
            + "    " + "visible".ljust(gx) + "  popcount"
        tx.text(0.0, y0 + (gy + 0.25) * dy, head, family="monospace", fontsize=10.5, fontweight="bold", va="bottom")
        for j in range(gy):
            parts = [f"{j:>3}  {bits_string(sc['light'][j], gx)}"]
            parts += [f"& ~{bits_string(m, gx)}" for m in sc["masks"][:, j]]
            parts.append(f"= {bits_string(sc['after'][-1][j], gx)}   {sc['popcount'][j]:>3}")
            tx.text(0.0, y0 + (j + 0.5) * dy, "  ".join(parts), family="monospace", fontsize=10.5, va="center")
        tx.set_xlim(0, 1)
        tx.text(0.0, y0 - 1.2 * dy,
                f"bits are written column 0 -> {gx - 1}, left to right as in the picture ('1' set, '.' clear); "
                "row 0 is the bottom row\n"
                f"sum of the popcounts: {sc['n_visible']} visible of {sc['n_luxels']} luxels -> visible fraction "
                f"{frac:.4f}, occlusion {1 - frac:.4f} (engine: {info.occlusion:.4f})\n"
                f"brute force ({sc['n_luxels']} rays x {len(setup.tris_world)} triangles): {n_ref} visible; "
                f"the two differ on {differ} luxels",
                fontsize=10.5, va="top", bbox=dict(facecolor="white", edgecolor="#888888"))

    frames = []
    lim = None
    with c.rc():
        for j in list(range(gy)) + [gy, gy]:
            ff = c.new_figure(9.0, 5.2, dpi=86)
            a = ff.add_axes([0.03, 0.2, 0.5, 0.68])
            cur = j if j < gy else None
            _grid(a, setup, sc, upto=j + 1 if j < gy else gy, current=cur, polygons=info.polygons)
            a.set_xlabel("")
            a.set_ylabel("")
            a.tick_params(labelsize=8)
            if lim is None:
                lim = a.get_xlim()
            done = int(sc["popcount"][:min(j + 1, gy)].sum())
            if j < gy:
                lines = [f"row {j}:", f"  light     {bits_string(sc['light'][j], gx)}"]
                lines += [f"  & ~poly {k + 1} {bits_string(sc['masks'][k, j], gx)}" for k in range(K)]
                lines += [f"  = visible {bits_string(sc['after'][-1][j], gx)}",
                          f"  popcount  {sc['popcount'][j]}", "", f"visible so far: {done}"]
                title = f"scan conversion, row {j} of {gy}"
            else:
                lines = ["all rows done:", f"  {sc['n_visible']} of {sc['n_luxels']} luxels visible",
                         f"  visible fraction {frac:.3f}", f"  occlusion {1 - frac:.3f}", "",
                         f"brute force: {n_ref} visible"]
                title = "scan conversion finished"
            ff.text(0.57, 0.86, "\n".join(lines), family="monospace", fontsize=10.5, va="top")
            ff.suptitle(title, fontsize=13)
            frames.append(c.figure_rgb(ff))

    values = dict(gx=gx, gy=gy, n_lux=sc["n_luxels"], K=K, names=", ".join(names), vis=sc["n_visible"], frac=frac,
                  occ=info.occlusion, ref=n_ref, differ=differ, n_tri=len(setup.tris_world))
    data = dict(setup=setup, point=point, info=info, scan=sc, reference=ref)
    return c.Made(fig, frames=frames, fps=3.0, values=values, data=data)
