"""Steps 1 and 2: why area lights give soft shadows, and the light's coordinate system and window.

Step 1 renders the teaching scene twice with :func:`lightbuffer_viz.render.render`
— under a point light and under a disk light at the same place — and shows
the images, the lit / penumbra / umbra classification of every pixel and the
occlusion along one image row; the animation grows the light's radius from 0.

Step 2 draws the light coordinate system of the paper's Figure 1 in 3-D
(PyVista): the light's plane with its axes ``u, v`` and the depth axis ``w``,
the window (at the depth of the scene's nearest vertex, as in the paper) and
one vertex with its light coordinates ``(a, b, d)`` and screen position
``(a/d, b/d)``; beside it the window as the light sees it, every caster
triangle projected by :func:`lightbuffer_viz.engine.light_space.screen`.  The
animation orbits the 3-D view.
"""

import numpy as np

from lightbuffer_viz.api import ShadowSetup
from lightbuffer_viz.engine.light_space import screen, to_light
from lightbuffer_viz.render import RenderSettings, render

from . import common as c

# ============================================================================ step 1
#: disk radius of the still picture and the radii of the animation
RADIUS = c.LIGHT_RADIUS
GROW = np.round(np.linspace(0.0, 1.5, 16), 3)


def _render(radius, size):
    """Exact (S = 1) render of the teaching scene with a light of ``radius`` (0: point) at ``size`` px."""
    light = c.teaching_light(radius=radius, point=radius <= 0)
    sc = c.teaching_scene(light, width=size, height=size)
    return render(sc, RenderSettings(sampling=1, lb_resolution=16))


def _shares(result):
    """Share (%) of the shaded pixels lit / in penumbra / in umbra for light 0, from the render's state."""
    shaded = result.surface >= 0
    st = result.state[0][shaded]
    return {k: 100.0 * float(np.mean(st == k)) for k in (0, 1, 2)}


def state_rgb(result):
    """(H, W, 3) uint8: every shaded pixel in its state colour (:data:`common.STATE_COLOURS`).

    Background pixels are white; pixels where the visible surface changes
    (silhouettes, mesh boundaries) are dark grey, so objects stand out from
    the ground when both are in the same state.
    """
    from lightbuffer_viz.viz.sampling import hex_rgb

    st = result.state[0]
    sf = result.surface
    out = np.full(st.shape + (3,), 255, np.uint8)
    shaded = sf >= 0
    for code, colour in c.STATE_COLOURS.items():
        out[shaded & (st == code)] = hex_rgb(colour)
    edge = np.zeros(sf.shape, bool)
    edge[:, 1:] |= sf[:, 1:] != sf[:, :-1]
    edge[1:, :] |= sf[1:, :] != sf[:-1, :]
    out[edge] = (60, 60, 60)
    return out


def _profile_row(soft_result):
    """The image row with the most ground pixels in penumbra under the area light, among rows that
    also cross some umbra on the ground (so the profile shows lit -> penumbra -> umbra -> penumbra -> lit)."""
    ground = soft_result.surface == 0
    st = soft_result.state[0]
    pen = (ground & (st == 1)).sum(axis=1)
    umb = (ground & (st == 2)).sum(axis=1)
    return int(np.argmax(np.where(umb >= 3, pen, -1)))


def _state_legend(ax, loc="lower right"):
    """A legend of the three state colours (lit, penumbra, umbra)."""
    from matplotlib.patches import Patch

    ax.legend(handles=[Patch(facecolor=c.STATE_COLOURS[k], edgecolor="#555555", label=c.STATE_NAMES[k])
                       for k in (0, 1, 2)], loc=loc, framealpha=0.95)


def make_shadows():
    """Step 1: point light vs disk light, images, states and an occlusion profile; GIF of a growing radius."""
    size = 288
    hard = _render(0.0, size)
    soft = _render(RADIUS, size)
    row = _profile_row(soft)
    sh_h, sh_s = _shares(hard), _shares(soft)
    occ_h, occ_s = hard.occlusion[0][row], soft.occlusion[0][row]
    on_ground = soft.surface[row] == 0
    pen_px = int(np.count_nonzero(on_ground & (occ_s > 0) & (occ_s < 1)))
    pen_px_h = int(np.count_nonzero((hard.surface[row] == 0) & (occ_h > 0) & (occ_h < 1)))
    sc = c.teaching_scene()
    lt = sc.lights[0]
    dist = float(np.linalg.norm(lt.center - sc.center))

    with c.rc():
        fig = c.new_figure(15.0, 9.6)
        gs = fig.add_gridspec(2, 3, width_ratios=[1, 1, 1.25], left=0.02, right=0.98, top=0.9, bottom=0.06,
                              wspace=0.12, hspace=0.24)
        fig.suptitle("Step 1 — a point light casts hard shadows, an area light casts soft ones (penumbrae)")
        for col, (res, name, short) in enumerate(((hard, "point light (1 luxel)", "point light"),
                                                  (soft, f"disk light, radius {RADIUS:g} ({lt.n_luxels} luxels)",
                                                   f"disk light (r = {RADIUS:g})"))):
            ax = fig.add_subplot(gs[0, col])
            c.image_axes(ax, res.image, f"rendered: {name}")
            ax.axhline(row, color=c.OI["vermillion"], ls="--", lw=1.2)
            ax2 = fig.add_subplot(gs[1, col])
            c.image_axes(ax2, state_rgb(res), f"{short}: each pixel's state")
            ax2.axhline(row, color=c.OI["vermillion"], ls="--", lw=1.2)
            sh = _shares(res)
            ax2.text(0.02, 0.03, f"lit {sh[0]:.1f}%   penumbra {sh[1]:.1f}%   umbra {sh[2]:.1f}%\nof the shaded pixels",
                     transform=ax2.transAxes, fontsize=10, va="bottom",
                     bbox=dict(facecolor="white", edgecolor="#888888", alpha=0.95))
            if col == 1:
                _state_legend(ax2, loc="upper right")
        ax = fig.add_subplot(gs[0, 2])
        x = np.arange(len(occ_h))
        ax.plot(x, np.where(hard.surface[row] >= 0, occ_h, np.nan), color=c.OI["blue"], lw=2.2,
                drawstyle="steps-mid", label="point light")
        ax.plot(x, np.where(soft.surface[row] >= 0, occ_s, np.nan), color=c.OI["orange"], lw=2.2,
                label=f"disk light, r = {RADIUS:g}")
        ax.set_xlabel("image column (pixels) along the dashed row")
        ax.set_ylabel("occlusion (fraction of the light hidden)")
        ax.set_title("occlusion along the dashed row (0 = lit, 1 = umbra)")
        ax.set_ylim(-0.05, 1.08)
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left")
        ax = fig.add_subplot(gs[1, 2])
        from matplotlib.patches import Patch

        xs = np.arange(3)
        for dx, sh, hatch, who in ((-0.2, sh_h, "//", "point"), (0.2, sh_s, "", "disk")):
            ax.bar(xs + dx, [sh[k] for k in (0, 1, 2)], 0.38, color=[c.STATE_COLOURS[k] for k in (0, 1, 2)],
                   edgecolor="#333333", hatch=hatch)
            for k in (0, 1, 2):
                ax.text(k + dx, sh[k] + 1.5, f"{who}\n{sh[k]:.1f}%", ha="center", va="bottom", fontsize=9.5)
        ax.set_xticks(xs, ["lit", "penumbra", "umbra"])
        ax.set_ylim(0, 112)
        ax.set_ylabel("share of the shaded pixels (%)")
        ax.set_title("how much of the picture is in each state")
        ax.legend(handles=[Patch(facecolor="white", edgecolor="#333333", hatch="//", label="point light"),
                           Patch(facecolor="white", edgecolor="#333333", label=f"disk light, r = {RADIUS:g}")],
                  loc="upper right")

    frames = []
    for r in GROW:
        res = _render(float(r), 200)
        frames.append(_grow_frame(res, float(r), _shares(res)))
    values = dict(radius=RADIUS, dist=dist, luxels=lt.n_luxels, pen_h=sh_h[1], umb_h=sh_h[2], pen_s=sh_s[1],
                  umb_s=sh_s[2], pen_px=pen_px, pen_px_h=pen_px_h, rmax=float(GROW[-1]))
    data = dict(hard=hard, soft=soft, row=row)
    return c.Made(fig, frames=frames, fps=4.0, values=values, data=data)


def _grow_frame(res, radius, shares):
    """One GIF frame: the render and its state map for one light radius."""
    with c.rc():
        fig = c.new_figure(7.6, 4.3, dpi=90)
        name = "point light" if radius <= 0 else f"disk light, radius {radius:.1f}"
        fig.suptitle(f"{name}: penumbra {shares[1]:.1f}%, umbra {shares[2]:.1f}% of shaded pixels", fontsize=13)
        for k, img in enumerate((res.image, state_rgb(res))):
            ax = fig.add_axes([0.01 + 0.5 * k, 0.02, 0.48, 0.82])
            c.image_axes(ax, img)
        _state_legend(fig.axes[1], loc="lower right")
        return c.figure_rgb(fig)



# ============================================================================ step 2
AXIS_LENGTH = 3.0


def window_geometry(setup):
    """The light frame and window of ``setup`` (a :class:`ShadowSetup`) in world space.

    Returns a dict: ``depth`` (the window plane's depth: the nearest caster
    depth ``buffer.d_min``, the paper's projection plane), ``rect`` (the
    window ``x0, x1, y0, y1`` in screen units, from ``buffer.window``),
    ``corners`` (4, 3) world corners of the window on that plane, and
    ``far`` (the deepest caster vertex depth).
    """
    buf, f = setup.buffer, setup.frame
    x0, y0, rw, rh = (float(t) for t in buf.window)
    b = buf.resolution
    rect = (x0, x0 + b * rw, y0, y0 + b * rh)
    depth = float(buf.d_min)
    loc = to_light(setup.tris_world.reshape(-1, 3), f)
    corners = np.array([f.center + depth * (x * f.u + y * f.v + f.w)
                        for x, y in ((rect[0], rect[2]), (rect[1], rect[2]), (rect[1], rect[3]), (rect[0], rect[3]))])
    return dict(depth=depth, rect=rect, corners=corners, far=float(loc[:, 2].max()))


def example_vertex(setup):
    """World, light-local and screen coordinates of the plate's vertex farthest off the light's axis
    (the step's worked example)."""
    scene = setup.scene
    k = next(i for i, m in enumerate(scene.meshes) if m.name == "plate")
    loc = to_light(scene.meshes[k].vertices, setup.frame)
    i = int(np.argmax(np.hypot(loc[:, 0], loc[:, 1]) / loc[:, 2]))
    return scene.meshes[k].vertices[i].copy(), loc[i], screen(loc[i])


def _frame3d(setup):
    """``build(plotter)`` drawing the light frame, window and example vertex in 3-D."""
    import pyvista as pv

    from lightbuffer_viz.viz.common import light_luxels_polydata, light_outline_polydata, scene_polydata

    scene, lt, f = setup.scene, setup.light, setup.frame
    geo = window_geometry(setup)
    x, loc, s = example_vertex(setup)

    def build(p):
        """Draw the scene, the light's plane, axes and window, and the example vertex into plotter ``p``."""
        p.add_mesh(scene_polydata(scene, [0]), color="#CFCFCF", name="ground")
        p.add_mesh(scene_polydata(scene, [1, 2, 3]), color="#D9A77A", smooth_shading=False, name="objects")
        # the light plane (translucent), its luxels and outline
        half = 2.0
        plane_pts = np.array([f.center + sx * half * f.u + sy * half * f.v
                              for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
        p.add_mesh(pv.PolyData(plane_pts, [4, 0, 1, 2, 3]), color="#F6D28B", opacity=0.6, lighting=False,
                   name="light_plane")
        p.add_mesh(light_luxels_polydata(lt), color=c.OI["orange"], lighting=False, name="luxels")
        p.add_mesh(light_outline_polydata(lt), color="#7A4A00", line_width=3, lighting=False, name="outline")
        labels = dict(font_size=16, shape_opacity=0.85, shape_color="white", show_points=False,
                      always_visible=True, margin=2)
        p.add_point_labels(np.array([f.center - 2.2 * half * f.u + 0.2 * half * f.v]),
                           ["light plane (d = 0), centre c"], text_color="#7A4A00", name="plane_label", **labels)
        # axes u, v, w
        for vec, colour, label in ((f.u, c.AXIS_U, "u"), (f.v, c.AXIS_V, "v"), (f.w, c.AXIS_W, "w (depth axis)")):
            p.add_mesh(pv.Arrow(start=f.center, direction=vec, scale=AXIS_LENGTH, tip_length=0.2,
                                shaft_radius=0.035, tip_radius=0.09), color=colour, name=f"axis_{label[0]}")
            p.add_point_labels(np.array([f.center + 1.12 * AXIS_LENGTH * vec]), [label], text_color=colour,
                               bold=True, name=f"label_{label[0]}", **labels)
        # the window on its plane and the frustum from the light's centre through its corners
        cn = geo["corners"]
        p.add_mesh(pv.PolyData(cn, [4, 0, 1, 2, 3]), color=c.OI["sky"], opacity=0.35, name="window")
        p.add_mesh(pv.lines_from_points(np.vstack([cn, cn[:1]])), color=c.OI["blue"], line_width=4,
                   name="window_edge")
        scale = geo["far"] / geo["depth"]
        rays = np.vstack([[f.center, f.center + scale * (q - f.center)] for q in cn])
        p.add_mesh(pv.PolyData(rays, lines=np.hstack([[2, 2 * i, 2 * i + 1] for i in range(4)])),
                   color=c.OI["blue"], line_width=2, opacity=0.7, name="frustum")
        mid = cn.mean(axis=0)
        p.add_point_labels(np.array([mid + 0.7 * (0.5 * (cn[0] + cn[3]) - mid)]), [f"window (d = {geo['depth']:.2f})"],
                           text_color=c.OI["blue"], name="window_label", **labels)
        # the example vertex, its ray from the light's centre and its screen position on the window plane
        on_window = f.center + geo["depth"] * (s[0] * f.u + s[1] * f.v + f.w)
        p.add_mesh(pv.Line(f.center, x), color=c.OI["vermillion"], line_width=4, name="ray")
        p.add_mesh(pv.Sphere(radius=0.1, center=x), color=c.OI["vermillion"], name="vertex")
        p.add_mesh(pv.Sphere(radius=0.08, center=on_window), color=c.OI["purple"], name="on_window")
        p.add_point_labels(np.array([x]), ["vertex x"],
                           text_color=c.OI["vermillion"], name="vertex_label", **labels)
        # the vertex's depth d, measured along w from the light's plane
        foot = x - loc[2] * f.w
        p.add_mesh(pv.Line(foot, x), color=c.AXIS_W, line_width=2, name="depth_line")
        p.add_mesh(pv.Line(f.center, foot), color="#7A4A00", line_width=2, name="foot_line")
        focal = f.center + 4.4 * f.w
        p.camera_position = [tuple(focal + np.array([3.0, -15.0, 5.5])), tuple(focal), (0.0, 0.0, 1.0)]
        p.camera.view_angle = 46.0
        p.reset_camera_clipping_range()

    return build


def make_frame():
    """Step 2: the light coordinate system (3-D) and the window seen from the light (2-D); GIF orbit."""
    from matplotlib.patches import Polygon, Rectangle

    scene = c.teaching_scene()
    setup = ShadowSetup(scene, 0, 8, engine="lightbuffer")  # the window is the light buffer's
    geo = window_geometry(setup)
    x, loc, s = example_vertex(setup)
    build = _frame3d(setup)
    rgb = c.pyvista_rgb(build, (900, 760))
    loc_tris = to_light(setup.tris_world, setup.frame)
    scr = screen(loc_tris.reshape(-1, 3)).reshape(-1, 3, 2)
    mesh_colours = [c.OI["grey"], c.OI["green"], c.OI["vermillion"], c.OI["purple"]]

    with c.rc():
        fig = c.new_figure(15.5, 8.0)
        fig.suptitle("Step 2 — the light coordinate system and the window (the paper's Figure 1)")
        ax = fig.add_axes([0.0, 0.11, 0.55, 0.8])
        c.image_axes(ax, rgb, "in 3-D: the light's plane, its axes u, v, w and the window")
        ax2 = fig.add_axes([0.61, 0.19, 0.37, 0.7])
        for t, tri in enumerate(scr):
            k = int(setup.tri_mesh[t])
            ax2.add_patch(Polygon(tri, closed=True, facecolor=mesh_colours[k], alpha=0.25 if k else 0.08,
                                  edgecolor=mesh_colours[k], lw=0.8))
        x0, x1, y0, y1 = geo["rect"]
        ax2.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, edgecolor=c.OI["blue"], lw=2.5))
        ax2.plot(*s, "o", color=c.OI["vermillion"], ms=9, zorder=5)
        ax2.annotate(f"the vertex at ({s[0]:.3f}, {s[1]:.3f})\n= (a/d, b/d) = ({loc[0]:.2f}/{loc[2]:.2f}, "
                     f"{loc[1]:.2f}/{loc[2]:.2f})", s, xytext=(x1 - 0.02 * (x1 - x0), y1 - 0.03 * (y1 - y0)), ha="right", va="top",
                     arrowprops=dict(arrowstyle="->", color=c.OI["vermillion"]), fontsize=10,
                     bbox=dict(facecolor="white", edgecolor=c.OI["vermillion"], alpha=0.95))
        ax2.plot(0, 0, "+", color="black", ms=14, mew=2)
        ax2.annotate("light vector w\n(screen origin)", (0, 0), xytext=(8, -30), textcoords="offset points",
                     fontsize=9)
        from matplotlib.patches import Patch

        handles = [Patch(facecolor=col, alpha=0.5, edgecolor=col, label=m.name)
                   for col, m in zip(mesh_colours, scene.meshes)]
        handles.append(Patch(fill=False, edgecolor=c.OI["blue"], lw=2.5, label="window"))
        ax2.legend(handles=handles, loc="upper left", fontsize=9, framealpha=0.95)
        pad = 0.08 * (x1 - x0)
        ax2.set_xlim(x0 - pad, x1 + pad)
        ax2.set_ylim(y0 - pad, y1 + pad)
        ax2.set_aspect("equal")
        ax2.set_xlabel("screen x = a / d   (along u)")
        ax2.set_ylabel("screen y = b / d   (along v)")
        ax2.set_title("the window: every triangle seen from the light's centre")
        ax2.grid(alpha=0.25)
        fig.text(0.5, 0.015, "a point x in light coordinates:  a = (x - c)·u,   b = (x - c)·v,   d = (x - c)·w  "
                 "(d: distance from the light's plane)\n"
                 f"the vertex x marked: (a, b, d) = ({loc[0]:.2f}, {loc[1]:.2f}, {loc[2]:.2f}); its screen position "
                 f"(a / d, b / d) = ({s[0]:.3f}, {s[1]:.3f}) is where the ray from c to x crosses depth 1",
                 fontsize=11.5, va="bottom", ha="center", bbox=dict(facecolor="white", edgecolor="#888888"))

    frames = _orbit_frames(setup)
    values = dict(depth=geo["depth"], x0=geo["rect"][0], x1=geo["rect"][1], y0=geo["rect"][2], y1=geo["rect"][3],
                  a=float(loc[0]), b=float(loc[1]), d=float(loc[2]), sx=float(s[0]), sy=float(s[1]),
                  n_tri=len(setup.tris_world))
    data = dict(setup=setup, geometry=geo, vertex=x, local=loc, screen=s)

    def scene3d():
        """The 3-D part on screen (interactive mode)."""
        return c.pyvista_window(_frame3d(setup))

    return c.Made(fig, frames=frames, fps=8.0, values=values, data=data, scene3d=scene3d)


def _orbit_frames(setup, n=24, size=(560, 440)):
    """GIF frames: the 3-D picture of step 2 seen from ``n`` directions around the light's axis."""
    from lightbuffer_viz.viz.common import new_plotter

    build = _frame3d(setup)
    p = new_plotter(off_screen=True, window_size=size)
    frames = []
    try:
        build(p)
        p.add_text("step 2: light coordinates (u, v, w) and the window", position="upper_left", font_size=10,
                   color="black")
        focal = np.array(p.camera.focal_point)
        pos = np.array(p.camera.position)
        rel = pos - focal
        for k in range(n):
            ang = 2 * np.pi * k / n
            rot = np.array([[np.cos(ang), -np.sin(ang), 0.0], [np.sin(ang), np.cos(ang), 0.0], [0.0, 0.0, 1.0]])
            p.camera.position = tuple(focal + rot @ rel)
            p.camera.focal_point = tuple(focal)
            p.camera.up = (0.0, 0.0, 1.0)
            p.reset_camera_clipping_range()
            p.render()
            frames.append(np.asarray(p.screenshot(return_img=True))[..., :3].copy())
    finally:
        p.close()
    return frames
