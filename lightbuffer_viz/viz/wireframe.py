"""Wireframes of the patch subdivision: flat (the paper's Figure 8) and red/blue anaglyph stereo (Figure 7).

Both draw the triangles the scene's meshes were subdivided into (what the
light buffers and the depth buffer use), nothing computed here: patches in
their own colours, other meshes (the ground) in grey, optionally the
patches' control nets.  The anaglyph uses VTK's stereo rendering
(``plotter.enable_stereo_render()`` with ``SetStereoTypeToAnaglyph``), so it
also renders off-screen.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .common import apply_camera, count, new_plotter

if TYPE_CHECKING:
    import pyvista

    from ..scene.scene import Scene

#: Okabe–Ito colours for the patches, in mesh order (repeating).
PATCH_COLOURS = ("#D55E00", "#0072B2", "#009E73", "#CC79A7", "#E69F00", "#56B4E9")


def _mesh_polydata(mesh):
    import pyvista as pv

    return pv.PolyData(mesh.vertices, np.hstack([np.full((mesh.n_faces, 1), 3), mesh.faces]).ravel())


def _net_polydata(net):
    """The control net (m, n, 3) as a structured grid (its edges are the net's polygon lines)."""
    import pyvista as pv

    grid = pv.StructuredGrid(net[..., 0], net[..., 1], net[..., 2])
    return grid.extract_all_edges()


def _add_wireframe(p, scene, colours, ground, line_width, control_nets, surfaces):
    n_patch = 0
    for m in scene.meshes:
        pd = _mesh_polydata(m)
        if m.has_patches:
            colour = colours[n_patch % len(colours)]
            n_patch += 1
            if surfaces:  # white faces hide the lines behind them; VTK offsets the edges drawn on them
                p.add_mesh(pd, color="white", show_edges=True, edge_color=colour, line_width=line_width,
                           lighting=False)
            else:
                p.add_mesh(pd, style="wireframe", color=colour, line_width=line_width, lighting=False)
            if control_nets:
                for net in m.patch_nets:
                    p.add_mesh(_net_polydata(net), color=colour, opacity=0.35, line_width=1, lighting=False)
        elif ground:
            p.add_mesh(pd, style="wireframe", color=ground, line_width=1, lighting=False)
    return n_patch



def subdivision_wireframe(scene: Scene, off_screen: bool = True, window_size: tuple[int, int] = (1024, 768),
                          control_nets: bool = False, ground: str | None = "#999999", line_width: float = 1.5,
                          zoom: float = 1.0, plotter: pyvista.Plotter | None = None) -> pyvista.Plotter:
    """The triangles of the scene's subdivided patches as a wireframe (the paper's Figure 8).

    Parameters
    ----------
    scene : Scene
        The scene; its meshes with patches are drawn in colour.
    off_screen : bool, default True
        Render headless (export with :func:`~.common.save_screenshot`).
    window_size : (int, int), default (1024, 768)
        Window size in pixels.
    control_nets : bool, default False
        Also draw each patch's control net, faintly.
    ground : str or None, default "#999999"
        Colour of the other meshes' edges (None hides them).
    line_width : float, default 1.5
        Width of the patches' lines (pixels).
    zoom : float, default 1.0
        Zoom factor of the scene's camera.
    plotter : pyvista.Plotter, optional
        Draw into this plotter (cleared first) instead of a new one.

    Returns
    -------
    pyvista.Plotter
        One viewport, with a caption counting each patch's triangles.
    """
    p = new_plotter(off_screen, window_size, plotter=plotter)
    n_patch = _add_wireframe(p, scene, PATCH_COLOURS, ground, line_width, control_nets, surfaces=True)
    n_tri = sum(m.n_faces for m in scene.meshes if m.has_patches)
    caption = (f"{scene.name}: {count(n_patch, 'B-spline patch', 'B-spline patches')} subdivided into "
               f"{n_tri:,} triangles" if n_patch else f"{scene.name}: no B-spline patches; the meshes' triangles")
    p.add_text(caption, font_size=11, color="black")
    k = 0
    for m in scene.meshes:
        if m.has_patches:
            p.add_text(f"{m.name}: {m.n_faces:,} triangles", position=(10, 40 + 22 * k), font_size=10,
                       color=PATCH_COLOURS[k % len(PATCH_COLOURS)])
            k += 1
    apply_camera(p, scene, zoom)
    return p


def anaglyph_wireframe(scene: Scene, off_screen: bool = True, window_size: tuple[int, int] = (1024, 768),
                       ground: str | None = "#777777", line_width: float = 1.5, eye_angle: float = 3.0,
                       zoom: float = 1.0) -> pyvista.Plotter:
    """Red/blue anaglyph stereo of the subdivision wireframe (the paper's Figure 7).

    Lines are drawn dark on white so each eye's image reads through its filter (red-cyan glasses,
    red on the left eye).

    Parameters
    ----------
    scene : Scene
        The scene.
    off_screen : bool, default True
        Render headless.
    window_size : (int, int), default (1024, 768)
        Window size in pixels.
    ground : str or None, default "#777777"
        Colour of the meshes without patches (None hides them).
    line_width : float, default 1.5
        Width of the patches' lines (pixels).
    eye_angle : float, default 3.0
        VTK's camera eye angle (degrees) between the two views.
    zoom : float, default 1.0
        Zoom factor of the scene's camera.

    Returns
    -------
    pyvista.Plotter
        With stereo rendering on (``ren_win.GetStereoRender()``) and the anaglyph stereo type.
    """
    p = new_plotter(off_screen, window_size)
    _add_wireframe(p, scene, ("#202020",), ground, line_width, control_nets=False, surfaces=False)
    apply_camera(p, scene, zoom)
    p.camera.SetEyeAngle(float(eye_angle))
    p.add_text(f"{scene.name}: the subdivision in red/cyan stereo (red filter on the left eye)",
               font_size=11, color="black")
    p.enable_stereo_render()
    p.ren_win.SetStereoTypeToAnaglyph()
    p.ren_win.SetAnaglyphColorMask(4, 3)  # left eye red, right eye green + blue (cyan)
    p.ren_win.SetAnaglyphColorSaturation(0.0)
    return p
