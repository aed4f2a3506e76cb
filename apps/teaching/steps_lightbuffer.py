"""Steps 3 and 4: building the light buffer, and a point's neighbourhood in it (the paper's Figure 3).

Step 3 shows the light buffer of the teaching scene as the engine built it
(:func:`lightbuffer_viz.engine.light_buffer.build_light_buffer`, through
:class:`lightbuffer_viz.api.ShadowSetup`): the ``B x B`` lb-regions over the
window with the number of triangles each lists (``buffer.list_lengths``),
one region's pyramid from the light's centre in 3-D with the triangles it
lists, and that list in its stored order — sorted by depth.

Step 4 shows why only a neighbourhood of regions around a point's screen
position can hold its occluders, and why its size depends on depths: every
segment from the point ``p`` (depth ``d_p``) to a luxel lies in the cone from
``p`` to the light; at depth ``d`` that cone, seen from the light's centre,
covers ``s(p) ± h (1/d - 1/d_p)`` on the screen (``h``: the light's
half-extent), widest at the nearest caster depth ``d_h``.  The region range,
the regions walked and the candidate triangles are the engine's own
(:meth:`ShadowSetup.explain`).  The animation raises the point toward the
occluders and the neighbourhood shrinks.
"""

import numpy as np

from lightbuffer_viz.api import ShadowSetup
from lightbuffer_viz.engine.light_space import screen, to_light

from . import common as c

#: lb-regions per side in the pictures (small, so regions can be read one by one)
B_BUILD = 8
B_NEIGHBOURHOOD = 16
MESH_COLOURS = (c.OI["grey"], c.OI["green"], c.OI["vermillion"], c.OI["purple"])



def region_rect(buffer, ix, iy):
    """``(x0, x1, y0, y1)`` of lb-region ``(ix, iy)`` on the screen."""
    x0, y0, rw, rh = (float(t) for t in buffer.window)
    return x0 + ix * rw, x0 + (ix + 1) * rw, y0 + iy * rh, y0 + (iy + 1) * rh


def region_list(setup, ix, iy):
    """The engine's list of region ``(ix, iy)``, in stored order.

    Returns a dict of arrays: ``record`` (triangle record index), ``tri``
    (caster triangle index, into ``setup.tris_world``), ``mesh`` (mesh index),
    ``key`` (the stored depth key), ``dmin`` / ``dmax`` (the triangle's depth range).
    """
    b = setup.buffer
    r = iy * b.resolution + ix
    s, e = int(b.offsets[r]), int(b.offsets[r + 1])
    rec = b.items[s:e].astype(np.int64)
    tri = b.tri_index[rec]
    d = b.tri[rec][:, [2, 5, 8]]
    return dict(record=rec, tri=tri, mesh=setup.tri_mesh[tri].astype(np.int64), key=b.depth[s:e].copy(),
                dmin=d.min(axis=1), dmax=d.max(axis=1))


def pick_region(setup, longest=16):
    """The lb-region listing the most different meshes (then the most triangles, at most ``longest``)."""
    b = setup.buffer
    best, score = (0, 0), (-1, -1)
    for iy in range(b.resolution):
        for ix in range(b.resolution):
            lst = region_list(setup, ix, iy)
            n = len(lst["tri"])
            if n == 0 or n > longest:
                continue
            sc = (len(set(lst["mesh"].tolist())), n)
            if sc > score:
                best, score = (ix, iy), sc
    return best


def screen_triangles(setup):
    """(T, 3, 2) screen positions of every caster triangle's vertices, seen from the light's centre."""
    loc = to_light(setup.tris_world, setup.frame)
    return screen(loc.reshape(-1, 3)).reshape(-1, 3, 2)


def _draw_regions(ax, setup, counts=True, cmap="cividis"):
    """The lb-region grid of ``setup.buffer`` coloured by list length (with the counts written in)."""
    from matplotlib.colors import Normalize

    b = setup.buffer
    x0, y0, rw, rh = (float(t) for t in b.window)
    n = b.resolution
    ll = np.asarray(b.list_lengths, float)
    norm = Normalize(0, max(1.0, ll.max()))
    im = ax.imshow(ll, origin="lower", extent=(x0, x0 + n * rw, y0, y0 + n * rh), cmap=cmap, norm=norm,
                   interpolation="nearest", aspect="auto")
    for k in range(n + 1):
        ax.plot([x0 + k * rw] * 2, [y0, y0 + n * rh], color="white", lw=0.6)
        ax.plot([x0, x0 + n * rw], [y0 + k * rh] * 2, color="white", lw=0.6)
    if counts:
        for iy in range(n):
            for ix in range(n):
                v = int(ll[iy, ix])
                ax.text(x0 + (ix + 0.5) * rw, y0 + (iy + 0.5) * rh, str(v), ha="center", va="center",
                        fontsize=10, color="black" if norm(v) > 0.55 else "white", fontweight="bold")
    return im


# ============================================================================ step 3
def _region_index_axes(ax, buffer):
    """Region indices along the grid of ``ax``: columns ``ix`` on top, rows ``iy`` on the right (twin axes)."""
    x0, y0, rw, rh = (float(t) for t in buffer.window)
    n = buffer.resolution
    top, right = ax.twiny(), ax.twinx()
    top.set_xlim(ax.get_xlim())
    top.set_xticks(x0 + (np.arange(n) + 0.5) * rw, [str(k) for k in range(n)])
    top.set_xlabel("region column ix", labelpad=4)
    right.set_ylim(ax.get_ylim())
    right.set_yticks(y0 + (np.arange(n) + 0.5) * rh, [str(k) for k in range(n)])
    right.set_ylabel("region row iy", labelpad=4)
    for t in (top, right):
        t.tick_params(length=0)
        t.grid(False)
    return top, right


def project_to_pixels(points, eye, focal, up, view_angle, size):
    """Pixel positions ``(x right, y down)`` of world points in a perspective view (as VTK's camera draws them).

    ``view_angle`` is the vertical field of view in degrees, ``size`` the image's ``(width, height)``.
    """
    eye, focal, up = (np.asarray(v, float) for v in (eye, focal, up))
    f = (focal - eye) / np.linalg.norm(focal - eye)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    rel = np.asarray(points, float).reshape(-1, 3) - eye
    z = rel @ f
    scale = 0.5 * size[1] / np.tan(np.radians(view_angle) / 2)
    return np.column_stack([0.5 * size[0] + scale * (rel @ r) / z, 0.5 * size[1] - scale * (rel @ u) / z])


def label_columns(ax, anchors, texts, size, colours=None, spacing=34.0, reach=70.0, fontsize=11):
    """Labels in two columns beside a picture's content, each with a thin leader line to its anchor.

    ``anchors`` are pixel positions in the image shown in ``ax`` (image pixel coordinates, y down);
    the left half of the anchors is labelled in a column left of them, the right half right of them,
    each column in the anchors' top-to-bottom order and ``spacing`` pixels apart, so no two labels
    meet however close their anchors lie.
    """
    a = np.asarray(anchors, float).reshape(-1, 2)
    order = np.argsort(a[:, 0])
    half = len(a) // 2 + len(a) % 2
    lo_x, hi_x = a[:, 0].min(), a[:, 0].max()
    out = []
    for side, idx in ((-1, order[:half]), (1, order[half:])):
        if not len(idx):
            continue
        idx = idx[np.argsort(a[idx, 1])]
        x = float(np.clip(lo_x - reach if side < 0 else hi_x + reach, 20, size[0] - 20))
        mid = float(a[idx, 1].mean())
        ys = mid + spacing * (np.arange(len(idx)) - 0.5 * (len(idx) - 1))
        ys += max(0.0, 18 - ys.min()) - max(0.0, ys.max() - (size[1] - 18))
        for k, y in zip(idx, ys):
            col = "#333333" if colours is None else colours[k]
            out.append(ax.annotate(texts[k], a[k], xytext=(x, y), textcoords="data", ha="center", va="center",
                                   fontsize=fontsize, fontweight="bold",
                                   bbox=dict(boxstyle="round,pad=0.25", facecolor="white", edgecolor=col, lw=1.5),
                                   arrowprops=dict(arrowstyle="-", color=col, lw=1.0, shrinkA=0, shrinkB=2)))
    return out


def _region_3d(setup, ix, iy, lst, labels3d=True):
    """The scene, region (ix, iy)'s pyramid from the light's centre and its listed triangles in 3-D.

    Returns ``(build, anchors, camera)``: ``build(plotter)`` draws it (with the list positions as
    3-D labels when ``labels3d``), ``anchors`` (K, 3) is a world point on each listed triangle's
    part inside the pyramid and ``camera`` ``(eye, focal, up, view_angle)`` the view ``build`` sets.
    """
    import pyvista as pv

    from lightbuffer_viz.viz.lightbuffer_view import triangles_polydata

    f, b = setup.frame, setup.buffer
    rx0, rx1, ry0, ry1 = region_rect(b, ix, iy)
    far = float(to_light(setup.tris_world.reshape(-1, 3), f)[:, 2].max()) * 1.02
    corners = np.array([f.center + far * (x * f.u + y * f.v + f.w)
                        for x, y in ((rx0, ry0), (rx1, ry0), (rx1, ry1), (rx0, ry1))])
    listed = np.asarray(lst["tri"], np.int64)
    rest = np.setdiff1d(np.arange(len(setup.tris_world)), listed)
    colours = [MESH_COLOURS[int(m) % len(MESH_COLOURS)] for m in lst["mesh"]]

    # the part of each listed triangle inside the pyramid: what projects into the region
    inside = []
    for t in listed:
        part = triangles_polydata(setup.tris_world, [t])
        for i in range(4):
            n = np.cross(corners[i] - f.center, corners[(i + 1) % 4] - f.center)
            if np.dot(n, corners[(i + 2) % 4] - f.center) < 0:
                n = -n
            part = part.clip(normal=n, origin=f.center, invert=False)
        inside.append(part)
    kept = [q for q in inside if q.n_points]
    box_pts = np.vstack([q.points for q in kept]) if kept else setup.tris_world[listed].reshape(-1, 3)

    def build(p):
        """Draw the scene, the region's pyramid and its listed triangles into plotter ``p``."""
        if len(rest):
            p.add_mesh(triangles_polydata(setup.tris_world, rest), color="#C8C8C8", opacity=0.3, name="others")
        for k, t in enumerate(listed):
            p.add_mesh(triangles_polydata(setup.tris_world, [t]), color=colours[k], opacity=0.25, name=f"listed_{k}")
            if inside[k].n_points:
                p.add_mesh(inside[k], color=colours[k], show_edges=True, edge_color="#222222", line_width=1,
                           name=f"inside_{k}")
        pts = np.vstack([[f.center], corners])
        faces = np.hstack([[3, 0, 1, 2], [3, 0, 2, 3], [3, 0, 3, 4], [3, 0, 4, 1]])
        p.add_mesh(pv.PolyData(pts, faces), color=c.OI["sky"], opacity=0.18, name="pyramid")
        edges = np.vstack([[f.center, q] for q in corners])
        p.add_mesh(pv.PolyData(edges, lines=np.hstack([[2, 2 * i, 2 * i + 1] for i in range(4)])),
                   color=c.OI["blue"], line_width=2.5, name="pyramid_edges")
        if labels3d:
            p.add_point_labels(cen, [str(k) for k in range(len(listed))], font_size=15, text_color="black",
                               shape_color="white", shape_opacity=0.85, show_points=False, always_visible=True,
                               margin=1, name="order")
        p.camera_position = [tuple(eye), tuple(focal), (0.0, 0.0, 1.0)]
        p.camera.view_angle = 40.0
        p.reset_camera_clipping_range()

    cen = np.array([q.points.mean(axis=0) if q.n_points else setup.tris_world[t].mean(axis=0)
                    for q, t in zip(inside, listed)])
    lo, hi = box_pts.min(axis=0), box_pts.max(axis=0)
    focal = 0.5 * (lo + hi)
    eye = np.asarray(setup.scene.camera.eye, float) if setup.scene.camera is not None else focal + [6, -6, 4]
    view = (eye - focal) / np.linalg.norm(eye - focal)
    eye = focal + 2.0 * float(np.linalg.norm(hi - lo)) * view
    return build, cen, (eye, focal, (0.0, 0.0, 1.0), 40.0)


def make_build():
    """Step 3: the light buffer's regions and list lengths, one region's pyramid in 3-D and its sorted list."""
    from matplotlib.patches import Polygon, Rectangle

    scene = c.teaching_scene()
    setup = ShadowSetup(scene, 0, B_BUILD, engine="lightbuffer")  # the paper's light buffer, drawn
    b = setup.buffer
    ix, iy = pick_region(setup)
    lst = region_list(setup, ix, iy)
    scr = screen_triangles(setup)
    build3d, anchors, camera = _region_3d(setup, ix, iy, lst, labels3d=False)
    rgb = c.pyvista_rgb(build3d, (640, 640))
    ll = np.asarray(b.list_lengths)
    colours = [MESH_COLOURS[int(m) % len(MESH_COLOURS)] for m in lst["mesh"]]

    with c.rc():
        fig = c.new_figure(17.0, 7.4)
        fig.suptitle(f"Step 3 — building the light buffer: {len(setup.tris_world)} triangles bucketed into "
                     f"{b.resolution} x {b.resolution} lb-regions, each list sorted by depth")
        ax = fig.add_axes([0.05, 0.13, 0.28, 0.68])
        im = _draw_regions(ax, setup)
        for t, tri in enumerate(scr):
            ax.add_patch(Polygon(tri, closed=True, fill=False, edgecolor="#F0F0F0", lw=0.6, alpha=0.8))
        rx0, rx1, ry0, ry1 = region_rect(b, ix, iy)
        ax.add_patch(Rectangle((rx0, ry0), rx1 - rx0, ry1 - ry0, fill=False, edgecolor=c.OI["vermillion"], lw=3.5))
        ax.set_xlabel("screen x = a / d")
        ax.set_ylabel("screen y = b / d")
        ax.set_title("lb-regions on the window: triangles listed in each", pad=10)
        cb = fig.colorbar(im, ax=ax, fraction=0.045, pad=0.13)
        cb.set_label("triangles listed")
        _region_index_axes(ax, b)
        ax.text(0.0, -0.115, f"region (ix, iy) = (column, row), from (0, 0) at the bottom left;\n"
                f"outlined: region ({ix}, {iy}); thin lines: the triangles seen from the light",
                transform=ax.transAxes, fontsize=10, va="top")

        ax3 = fig.add_axes([0.37, 0.04, 0.28, 0.84])
        c.image_axes(ax3, rgb, f"region ({ix}, {iy}) in 3-D: its pyramid from the light's centre\n"
                               f"and the {len(lst['tri'])} triangles it lists (number = list position;\n"
                               "solid: the part inside the pyramid)")
        label_columns(ax3, project_to_pixels(anchors, *camera, (640, 640)), [str(k) for k in range(len(anchors))],
                      (640, 640), colours=["#333333" if m == 0 else MESH_COLOURS[int(m) % len(MESH_COLOURS)]
                                           for m in lst["mesh"]])

        ax2 = fig.add_axes([0.74, 0.2, 0.24, 0.67])
        n = len(lst["tri"])
        y = np.arange(n)
        for k in range(n):
            ax2.plot([lst["dmin"][k], lst["dmax"][k]], [k, k], color="#999999", lw=6, solid_capstyle="butt",
                     zorder=1)
            ax2.plot(lst["key"][k], k, "D", color=colours[k], mec="black", ms=10, zorder=3)
        labels = [f"{k}: {scene.meshes[int(m)].name} #{int(t)}"
                  for k, (m, t) in enumerate(zip(lst["mesh"], lst["tri"]))]
        ax2.set_yticks(y, labels)
        ax2.invert_yaxis()
        ax2.set_xlabel("depth d from the light's plane", labelpad=1)
        ax2.set_title(f"region ({ix}, {iy})'s list, in stored order")
        ax2.grid(axis="x", alpha=0.3)
        from matplotlib.lines import Line2D

        ax2.legend(handles=[Line2D([], [], color="#999999", lw=6, label="triangle's depth range"),
                            Line2D([], [], marker="D", ls="", color="white", mec="black", ms=8,
                                   label="sort key (its nearest depth inside this region)")]
                   + [Line2D([], [], marker="D", ls="", color=MESH_COLOURS[k], mec="black", ms=8, label=name)
                      for k, name in enumerate(m.name for m in scene.meshes)
                      if k in set(int(x) for x in lst["mesh"])], loc="upper center", ncol=2,
                   bbox_to_anchor=(0.4, -0.08), fontsize=9.5, framealpha=0.95)

    values = dict(n_tri=len(setup.tris_world), B=b.resolution, entries=int(b.offsets[-1]),
                  mean=float(ll.mean()), longest=int(ll.max()), empty=int(np.count_nonzero(ll == 0)),
                  ix=ix, iy=iy, n_list=len(lst["tri"]), key0=float(lst["key"][0]), key1=float(lst["key"][-1]),
                  meshes=", ".join(dict.fromkeys(scene.meshes[int(m)].name for m in lst["mesh"])))

    def scene3d():
        """The 3-D part on screen (interactive mode)."""
        return c.pyvista_window(_region_3d(setup, ix, iy, lst)[0])

    return c.Made(fig, values=values, data=dict(setup=setup, region=(ix, iy), list=lst), scene3d=scene3d)


# ============================================================================ step 4
def neighbourhood_numbers(setup, point):
    """The engine's neighbourhood of one world point, and the bound's inputs.

    Returns a dict: ``info`` (:class:`~lightbuffer_viz.api.Explanation`),
    ``local`` ``(a_p, b_p, d_p)``, ``screen`` ``s(p)``, ``d_h`` (the buffer's
    smallest caster depth), ``half`` ``(h_x, h_y)`` (the light's
    half-extents, ``luxels.half``), ``extent`` ``(e_x, e_y) = h (1/d_h - 1/d_p)``
    (the bound's half-widths, screen units) and ``regions`` ``(e_x / region
    width, e_y / region height)``.
    """
    info = setup.explain(point)
    loc = to_light(np.asarray(point, float), setup.frame)
    b = setup.buffer
    d_h = float(b.d_min)
    half = np.asarray(setup.luxels.half, float)
    inv = max(0.0, 1.0 / d_h - 1.0 / loc[2])
    ext = half * inv
    return dict(info=info, local=loc, screen=loc[:2] / loc[2], d_h=d_h, half=half, extent=ext,
                regions=ext / np.asarray(b.window[2:4], float))


def _side_view(ax, setup, nb, title=True):
    """Light-space cross-section (a along u, d downward): the light, the point's cone, d_h, the occluders."""
    from matplotlib.patches import Polygon

    info, (ap, _, dp) = nb["info"], nb["local"]
    hx, d_h = nb["half"][0], nb["d_h"]
    loc = to_light(setup.tris_world, setup.frame)
    for t, tri in enumerate(loc):
        col, alpha, z = _role_colour(info, t)
        ax.add_patch(Polygon(tri[:, [0, 2]], closed=True, facecolor=col, edgecolor=col, alpha=alpha, lw=0.5,
                             zorder=z))
    ax.plot([-hx, hx], [0, 0], color=c.LIGHT, lw=7, solid_capstyle="butt", zorder=5)
    ax.fill([-hx, hx, ap], [0, 0, dp], color=c.OI["yellow"], alpha=0.35, zorder=0)
    for e in (-hx, hx):
        ax.plot([e, ap], [0, dp], color="#8A6D00", lw=1.5, zorder=4)
    # the cone's edges at d_h, and the rays from the light's centre through them (what the screen sees)
    lo, hi = (ap + (e - ap) * (1 - d_h / dp) for e in (-hx, hx))
    ax.set_ylim(dp + 0.9, -0.9)
    ax.set_xlim(min(-hx, ap) - 2.2, max(hx, ap) + 2.2)
    ax.axhline(d_h, color=c.OI["blue"], ls="--", lw=1.3, zorder=4)
    ax.text(ax.get_xlim()[0] + 0.1, d_h - 0.1, f"nearest caster depth d_h = {d_h:.2f}",
            color=c.OI["blue"], fontsize=10, va="bottom")
    for q in (lo, hi):
        ax.plot([0, q * dp / d_h], [0, dp], color=c.OI["blue"], lw=1, ls=":", zorder=4)
    ax.plot([lo, hi], [d_h, d_h], color=c.OI["blue"], lw=4, zorder=5)
    if title:
        from matplotlib.lines import Line2D

        ax.legend(handles=[Line2D([], [], color=c.OI["blue"], lw=4, label="the cone's width at d_h"),
                           Line2D([], [], color=c.OI["blue"], lw=1, ls=":",
                                  label="rays from the light's\ncentre through its ends:\nthe bound on the screen")],
                  loc="upper right", bbox_to_anchor=(1.0, 0.8), fontsize=8.5, framealpha=0.95)
    ax.plot(ap, dp, "o", color=c.POINT, ms=10, mec="black", zorder=6)
    ax.annotate(f"p (depth d_p = {dp:.2f})", (ap, dp), xytext=(12, 8), textcoords="offset points",
                color=c.POINT, fontsize=10.5, fontweight="bold")
    ax.text(hx + 0.1, -0.15, "light (half-extent h)", color="#8A5A00", fontsize=10, va="bottom")
    if title:
        ax.annotate("only what lies in\nthis cone (between p\nand the light) can\nhide a luxel from p",
                    (0.5 * ap - 0.3 * hx, 0.45 * dp), xytext=(min(-hx, ap) - 2.1, 0.2 * dp), fontsize=9.5,
                    color="#6B5500", arrowprops=dict(arrowstyle="->", color="#8A6D00"))
    ax.set_xlabel("a (along u)")
    ax.set_ylabel("depth d (distance from the light's plane)")
    if title:
        ax.set_title("side view in light space (projected along v)")
    ax.grid(alpha=0.2)


def _window_view(ax, setup, nb, lim=None, depths=(), title=True):
    """The window near s(p): regions, the engine's neighbourhood, regions walked, candidates' outlines."""
    from matplotlib.patches import Polygon, Rectangle

    b = setup.buffer
    info = nb["info"]
    x0, y0, rw, rh = (float(t) for t in b.window)
    n = b.resolution
    sx, sy = nb["screen"]
    ex, ey = nb["extent"]
    ix0, ix1, iy0, iy1 = info.neighbourhood
    if lim is None:
        r = max(ex, ey) * 2.4 + rw
        lim = (sx - r, sx + r, sy - r, sy + r)
    for k in range(n + 1):
        ax.plot([x0 + k * rw] * 2, [y0, y0 + n * rh], color="#BBBBBB", lw=0.7, zorder=1)
        ax.plot([x0, x0 + n * rw], [y0 + k * rh] * 2, color="#BBBBBB", lw=0.7, zorder=1)
    if ix0 >= 0:
        ax.add_patch(Rectangle((x0 + ix0 * rw, y0 + iy0 * rh), (ix1 - ix0 + 1) * rw, (iy1 - iy0 + 1) * rh,
                               facecolor=c.OI["purple"], alpha=0.18, edgecolor=c.OI["purple"], lw=2.5, zorder=2))
    for rix, riy in info.regions:
        ax.add_patch(Rectangle((x0 + rix * rw, y0 + riy * rh), rw, rh, fill=False, hatch="///",
                               edgecolor=c.OI["purple"], lw=1.0, zorder=2))
    scr = screen_triangles(setup)
    for t in info.candidates:
        col, alpha, z = _role_colour(info, int(t))
        ax.add_patch(Polygon(scr[int(t)], closed=True, facecolor=col, alpha=alpha, edgecolor=col, lw=1.2,
                             zorder=z))
    ax.add_patch(Rectangle((sx - ex, sy - ey), 2 * ex, 2 * ey, fill=False, edgecolor="black", lw=2, ls="--", zorder=4))
    for d in depths:
        e = nb["half"] * max(0.0, 1.0 / d - 1.0 / nb["local"][2])
        ax.add_patch(Rectangle((sx - e[0], sy - e[1]), 2 * e[0], 2 * e[1], fill=False, edgecolor="#555555", lw=1,
                               ls=":", zorder=4))
    ax.plot(sx, sy, "P", color=c.POINT, ms=12, mec="black", zorder=6)
    ax.set_xlim(lim[0], lim[1])
    ax.set_ylim(lim[2], lim[3])
    ax.set_aspect("equal")
    ax.set_xlabel("screen x = a / d")
    ax.set_ylabel("screen y = b / d")
    if title:
        ax.set_title(f"the window near s(p): {n} x {n} lb-regions")
    return lim


#: what became of a triangle for the point: (colour, opacity), as in lightbuffer_viz.viz.lightbuffer_view
ROLE_STYLE = {"other": ("#D0D0D0", 0.6), "culled": (c.OI["sky"], 0.3), "projected": (c.OI["green"], 0.45),
              "covering": (c.OI["vermillion"], 0.6)}


def _role_colour(info, t):
    """``(colour, alpha, zorder)`` of caster triangle ``t`` by its role in the point's walk."""
    if t in set(int(x) for x in info.covering):
        role, z = "covering", 4
    elif t in set(int(x) for x in info.scanned):
        role, z = "projected", 3
    elif t in set(int(x) for x in info.candidates):
        role, z = "culled", 2
    else:
        role, z = "other", 1
    return ROLE_STYLE[role] + (z,)


def _window_legend(ax, depths=()):
    """The legend of :func:`_window_view`, to the right of ``ax`` (``depths``: those of its dotted boxes)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    dotted = [Line2D([], [], color="#555555", ls=":", lw=1, label=f"the bound for occluders at depth d = {d:.2f}\n"
                                                                   "(deeper than d_h: narrower)") for d in depths]
    ax.legend(handles=[Line2D([], [], marker="P", ls="", color=c.POINT, mec="black", ms=10,
                              label="s(p): the point's screen position"),
                       Line2D([], [], color="black", ls="--", lw=2, label="bound s(p) ± h (1/d_h - 1/d_p)"),
                       *dotted,
                       Patch(facecolor=c.OI["purple"], alpha=0.3, edgecolor=c.OI["purple"],
                             label="neighbourhood (regions)"),
                       Patch(fill=False, hatch="///", edgecolor=c.OI["purple"], label="regions walked"),
                       Patch(facecolor=c.OI["vermillion"], alpha=0.6, label="candidate triangle: hid luxels"),
                       Patch(facecolor=c.OI["green"], alpha=0.45, label="candidate: projected, hid none new"),
                       Patch(facecolor=c.OI["sky"], alpha=0.3, label="candidate: culled or misses the light"),
                       Patch(facecolor="#D0D0D0", alpha=0.6, label="not examined")],
              loc="upper left", bbox_to_anchor=(1.03, 1.0), fontsize=9.5, framealpha=0.95)


def teaching_point(setup):
    """The receiver point of steps 4, 5 and 7: on the ground, in the floating plate's penumbra."""
    return c.ground_point_in_penumbra(setup, "plate")


RISE = np.linspace(0.0, 1.05, 16)


def make_neighbourhood():
    """Step 4: the neighbourhood bound from depths (side view, window, half-width curve); GIF: the point rises."""
    scene = c.teaching_scene()
    setup = ShadowSetup(scene, 0, B_NEIGHBOURHOOD, engine="lightbuffer")  # its walk is drawn
    p = teaching_point(setup)
    nb = neighbourhood_numbers(setup, p)
    info = nb["info"]
    dp = nb["local"][2]
    d_h = nb["d_h"]
    depths = (0.5 * (d_h + dp),)
    with c.rc():
        fig = c.new_figure(17.0, 7.6)
        fig.suptitle("Step 4 — a point's neighbourhood: only lb-regions near s(p) can hold its occluders, "
                     "and how near depends on depths (Figure 3)")
        ax = fig.add_axes([0.04, 0.1, 0.25, 0.78])
        _side_view(ax, setup, nb)
        ax2 = fig.add_axes([0.34, 0.1, 0.3, 0.78])
        lim = _window_view(ax2, setup, nb, depths=depths)
        _window_legend(ax2, depths)
        ax3 = fig.add_axes([0.855, 0.12, 0.135, 0.36])
        d = np.linspace(d_h * 0.97, dp, 200)
        rw = float(setup.buffer.window[2])
        ax3.plot(d, nb["half"][0] * (1 / d - 1 / dp) / rw, color="black", lw=2)
        ax3.axvline(d_h, color=c.OI["blue"], ls="--")
        ax3.plot([d_h], [nb["regions"][0]], "o", color=c.OI["blue"])
        ax3.set_xlabel("occluder depth d")
        ax3.set_ylabel("region widths")
        ax3.set_title("bound's half-width\nh (1/d - 1/d_p)", fontsize=10.5)
        ax3.grid(alpha=0.3)
        ix0, ix1, iy0, iy1 = info.neighbourhood
        fig.text(0.655, 0.1,
                 f"the engine's numbers for this point\n"
                 f"d_p = {dp:.3f},  d_h = {d_h:.3f}\n"
                 f"h = ({nb['half'][0]:.3f}, {nb['half'][1]:.3f})\n"
                 f"h (1/d_h - 1/d_p)\n   = ({nb['extent'][0]:.4f}, {nb['extent'][1]:.4f})\n"
                 f"   = ({nb['regions'][0]:.2f}, {nb['regions'][1]:.2f}) regions\n"
                 f"neighbourhood: regions\n   {ix0}..{ix1} x {iy0}..{iy1}\n"
                 f"regions walked {len(info.regions)}\n"
                 f"candidates {len(info.candidates)} of {len(setup.tris_world)}\n"
                 f"  {len(info.covering)} of them hid luxels\n"
                 f"occlusion {info.occlusion:.3f}",
                 fontsize=10, va="bottom", family="monospace",
                 bbox=dict(facecolor="white", edgecolor="#888888"))

    frames, points = [], []
    with c.rc():
        for z in RISE:
            q = p.copy()
            q[2] = p[2] + z
            points.append(q)
            fnb = neighbourhood_numbers(setup, q)
            fig_f = c.new_figure(8.8, 4.6, dpi=85)
            fi = fnb["info"]
            fig_f.suptitle(f"point {z:.2f} above the ground: d_p = {fnb['local'][2]:.2f}, bound ± "
                           f"{fnb['regions'][0]:.2f} regions\nregions walked: {len(fi.regions)}, "
                           f"candidate triangles: {len(fi.candidates)}, occlusion {fi.occlusion:.2f}", fontsize=11.5)
            a1 = fig_f.add_axes([0.08, 0.11, 0.38, 0.7])
            _side_view(a1, setup, fnb, title=False)
            a1.set_xlabel("a (along u)", fontsize=10)
            a1.set_ylabel("depth d", fontsize=10)
            a2 = fig_f.add_axes([0.56, 0.11, 0.42, 0.7])
            _window_view(a2, setup, fnb, lim=lim, title=False)
            a2.set_xlabel("screen x", fontsize=10)
            a2.set_ylabel("screen y", fontsize=10)
            frames.append(c.figure_rgb(fig_f))

    values = dict(dp=dp, d_h=d_h, h=float(nb["half"][0]), ex=float(nb["extent"][0]), rx=float(nb["regions"][0]),
                  walked=len(info.regions), cand=len(info.candidates), n_tri=len(setup.tris_world),
                  B=setup.buffer.resolution, cover=len(info.covering), occ=info.occlusion)
    data = dict(setup=setup, point=p, numbers=nb, frame_points=points)
    return c.Made(fig, frames=frames, fps=4.0, values=values, data=data)
