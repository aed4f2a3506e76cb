"""Sampling view: which pixels the adaptive interpolation computed exactly, and by which pass (Figure 2).

Over the rendered image, dimmed to a pale grey, every pixel whose
occlusion was computed exactly is painted in the colour of the pass that
computed it (:data:`lightbuffer_viz.engine.adaptive.PASS_NAMES`: row
samples, row search, bisected rows, column search); interpolated pixels
keep the dimmed image.  A legend counts the pixels of each pass, the title
gives ``S``, the number of exact evaluations and their share of the shaded
pixels.  The pass codes and counts are the render's own
(:class:`lightbuffer_viz.render.RenderResult`); the view only draws.

Also here: :func:`image_mesh` (an RGB image as a flat grid of pixel cells:
no smoothing, one cell per pixel) and :func:`swatch_legend` (a legend with
coloured swatches and black text), used by the other 2-D views.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..engine.adaptive import PASS_INTERPOLATED, PASS_NAMES
from .common import TEXT, new_plotter

if TYPE_CHECKING:
    from collections.abc import Sequence

    import pyvista
    from numpy.typing import ArrayLike
    from vtkmodules.vtkRenderingAnnotation import vtkLegendBoxActor

    from ..render import RenderResult

#: pass code -> colour (Okabe–Ito, colour-blind safe); code 0 (interpolated) shows the dimmed image
PASS_COLOURS = {1: "#0072B2", 2: "#D55E00", 3: "#009E73", 4: "#CC79A7"}


def hex_rgb(colour: str) -> np.ndarray:
    """``"#RRGGBB"`` -> (3,) uint8.

    Parameters
    ----------
    colour : str
        ``"#RRGGBB"`` (the ``#`` is optional).

    Returns
    -------
    (3,) uint8 ndarray
        Red, green, blue.
    """
    h = colour.lstrip("#")
    return np.array([int(h[i:i + 2], 16) for i in (0, 2, 4)], np.uint8)


def image_mesh(rgb: ArrayLike, origin: tuple[float, float] = (0.0, 0.0)) -> pyvista.ImageData:
    """(H, W, 3) uint8 image -> :class:`pyvista.ImageData` of H x W pixel cells with cell array ``rgb``.

    Row 0 of the image is the top: pixel (r, c) is the cell spanning
    ``x in [c, c + 1]``, ``y in [H - 1 - r, H - r]`` (plus ``origin``), so the
    picture reads upright with the camera looking down -z, y up.  Cells are
    flat-coloured: zooming shows individual pixels, never smoothed.

    Parameters
    ----------
    rgb : (H, W, 3) array_like of uint8
        The image.
    origin : (float, float), default (0, 0)
        Where the image's lower-left corner goes.

    Returns
    -------
    pyvista.ImageData
        The pixel grid.
    """
    import pyvista as pv

    rgb = np.asarray(rgb, np.uint8)
    h, w = rgb.shape[:2]
    grid = pv.ImageData(dimensions=(w + 1, h + 1, 1), origin=(origin[0], origin[1], 0.0))
    grid.cell_data["rgb"] = np.ascontiguousarray(rgb[::-1].reshape(-1, 3))  # VTK cells: x fastest, y up
    return grid


def mesh_image(grid: pyvista.ImageData) -> np.ndarray:
    """Inverse of :func:`image_mesh`: the (H, W, 3) uint8 image a grid shows (top row first).

    Parameters
    ----------
    grid : pyvista.ImageData
        A grid made by :func:`image_mesh`.

    Returns
    -------
    (H, W, 3) uint8 ndarray
        The image.
    """
    nx, ny = grid.dimensions[0] - 1, grid.dimensions[1] - 1
    return np.asarray(grid.cell_data["rgb"]).reshape(ny, nx, 3)[::-1]


def add_image(plotter: pyvista.Plotter, rgb: np.ndarray, name: str = "image",
              box: tuple[float, float, float, float] = (0.02, 0.02, 0.98, 0.88)) -> pyvista.ImageData:
    """Show ``rgb`` as flat pixels, unlit, framed, fitted into ``box`` of the viewport (:func:`fit_image_camera`).

    Parameters
    ----------
    plotter : pyvista.Plotter
        The plotter (its active renderer).
    rgb : (H, W, 3) uint8 ndarray
        The image.
    name : str, default "image"
        The actor's name (the frame's is ``<name>_frame``).
    box : (float, float, float, float), default (0.02, 0.02, 0.98, 0.88)
        ``(x0, y0, x1, y1)`` in normalised viewport coordinates.

    Returns
    -------
    pyvista.ImageData
        The pixel grid drawn.
    """
    grid = image_mesh(rgb)
    plotter.add_mesh(grid, scalars="rgb", rgb=True, lighting=False, show_scalar_bar=False, name=name)
    plotter.add_mesh(image_frame(*rgb.shape[:2]), color="#404040", line_width=1, lighting=False,
                     name=f"{name}_frame")
    fit_image_camera(plotter, rgb.shape[0], rgb.shape[1], box=box)
    return grid


def fit_image_camera(plotter: pyvista.Plotter, h: int, w: int,
                     box: tuple[float, float, float, float] = (0.0, 0.0, 1.0, 1.0), margin: float = 1.0) -> None:
    """Camera looking down -z at an ``h x w`` :func:`image_mesh`, parallel projection, y up.

    The image is fitted (aspect kept, centred) into ``box = (x0, y0, x1, y1)``,
    normalised coordinates of the current viewport, leaving the rest for
    titles and legends; ``margin > 1`` leaves a border.

    Parameters
    ----------
    plotter : pyvista.Plotter
        The plotter (its active renderer's camera is set).
    h, w : int
        The image's height and width in pixels.
    box : (float, float, float, float), default (0, 0, 1, 1)
        Where the image goes, normalised viewport coordinates.
    margin : float, default 1.0
        Scale of the border around the image (1: none).
    """
    ren = plotter.renderer
    vx0, vy0, vx1, vy1 = ren.GetViewport()
    ww, wh = plotter.window_size
    pw, ph = max(1.0, (vx1 - vx0) * ww), max(1.0, (vy1 - vy0) * wh)
    bx0, by0, bx1, by1 = box
    scale = margin * max(w / ((bx1 - bx0) * pw), h / ((by1 - by0) * ph))  # world units per screen pixel
    cx = 0.5 * w - (0.5 * (bx0 + bx1) - 0.5) * pw * scale
    cy = 0.5 * h - (0.5 * (by0 + by1) - 0.5) * ph * scale
    d = 10.0 * max(h, w)
    plotter.camera_position = [(cx, cy, d), (cx, cy, 0.0), (0.0, 1.0, 0.0)]
    plotter.enable_parallel_projection()
    plotter.camera.parallel_scale = 0.5 * ph * scale
    plotter.camera.clipping_range = (0.5 * d, 2.0 * d)


def image_frame(h: int, w: int) -> pyvista.PolyData:
    """A thin rectangle around an ``h x w`` :func:`image_mesh` (its edge against a white window).

    Parameters
    ----------
    h, w : int
        The image's height and width in pixels.

    Returns
    -------
    pyvista.PolyData
        A closed polyline.
    """
    import pyvista as pv

    pts = np.array([[0, 0, 0], [w, 0, 0], [w, h, 0], [0, h, 0], [0, 0, 0]], float)
    return pv.lines_from_points(pts)


def swatch_legend(plotter: pyvista.Plotter, entries: Sequence[tuple[str, str]],
                  position: tuple[float, float] = (0.02, 0.02), size: tuple[float, float] = (0.3, 0.2),
                  name: str = "legend") -> vtkLegendBoxActor:
    """A legend box of (label, "#RRGGBB") entries: coloured squares, black text, white box with a border.

    (PyVista's ``add_legend`` colours each label like its symbol, which makes
    a yellow label unreadable on white.)

    Parameters
    ----------
    plotter : pyvista.Plotter
        The plotter; the legend is added to its active renderer.
    entries : sequence of (str, str)
        Label and ``"#RRGGBB"`` colour of each entry.
    position : (float, float), default (0.02, 0.02)
        The box's lower-left corner, normalised viewport coordinates.
    size : (float, float), default (0.3, 0.2)
        The box's extent, normalised viewport coordinates.
    name : str, default "legend"
        The actor's name.

    Returns
    -------
    vtkLegendBoxActor
        The legend; its entries' strings are the labels (:func:`legend_labels`).
    """
    import pyvista as pv
    from vtkmodules.vtkRenderingAnnotation import vtkLegendBoxActor

    lg = vtkLegendBoxActor()
    lg.SetNumberOfEntries(len(entries))
    sq = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    for i, (label, colour) in enumerate(entries):
        sym = pv.PolyData(sq, np.array([4, 0, 1, 2, 3]))
        sym.cell_data["rgb"] = hex_rgb(colour)[None]
        lg.SetEntry(i, sym, label, (0.0, 0.0, 0.0))
    lg.ScalarVisibilityOn()
    lg.UseBackgroundOn()
    lg.SetBackgroundColor(1.0, 1.0, 1.0)
    lg.BorderOn()
    lg.SetPadding(6)
    lg.GetEntryTextProperty().SetColor(0.0, 0.0, 0.0)
    lg.GetEntryTextProperty().BoldOff()
    lg.GetEntryTextProperty().ShadowOff()
    lg.GetPositionCoordinate().SetCoordinateSystemToNormalizedViewport()
    lg.GetPositionCoordinate().SetValue(*position)
    lg.GetPosition2Coordinate().SetCoordinateSystemToNormalizedViewport()
    lg.GetPosition2Coordinate().SetValue(*size)
    plotter.add_actor(lg, name=name, reset_camera=False, pickable=False)
    return lg


def legend_labels(legend: vtkLegendBoxActor) -> list[str]:
    """The label strings of a :func:`swatch_legend` actor.

    Parameters
    ----------
    legend : vtkLegendBoxActor
        The legend.

    Returns
    -------
    list of str
        The labels, in order.
    """
    return [legend.GetEntryString(i) for i in range(legend.GetNumberOfEntries())]


def pass_image(result: RenderResult, light: int = 0, crop: tuple[int, int, int, int] | None = None,
               dim: float = 0.45) -> np.ndarray:
    """(H', W', 3) uint8: the image dimmed, exactly computed pixels in their pass colour.

    At the passes' (supersampled) resolution.

    Parameters
    ----------
    result : RenderResult
        A render.
    light : int, default 0
        Light index.
    crop : (int, int, int, int), optional
        ``(row0, row1, col0, col1)``: a window (Python slice bounds) of it.
    dim : float, default 0.45
        How much of the image's grey shows through the pale background (0: white).

    Returns
    -------
    (H', W', 3) uint8 ndarray
        The picture.
    """
    passes = np.asarray(result.passes[light])
    h, w = passes.shape
    img = np.asarray(result.image)
    k = h // img.shape[0]
    if k > 1:  # supersampled render: show each output pixel as its K x K samples
        img = np.repeat(np.repeat(img, k, axis=0), k, axis=1)
    grey = img.astype(float) @ np.array([0.2126, 0.7152, 0.0722])
    pale = (1.0 - dim) * 255.0 + dim * grey  # a pale grey copy: the passes' colours stand out
    out = np.repeat(np.rint(pale).astype(np.uint8)[..., None], 3, axis=2)
    for code, colour in PASS_COLOURS.items():
        out[passes == code] = hex_rgb(colour)
    if crop is not None:
        r0, r1, c0, c1 = crop
        out = out[r0:r1, c0:c1]
    return out


def pass_counts(result: RenderResult, light: int = 0, crop: tuple[int, int, int, int] | None = None
                ) -> dict[int, int]:
    """Pixels of each pass code (``code -> count``), over the whole image or the ``crop`` window.

    Parameters
    ----------
    result : RenderResult
        A render.
    light : int, default 0
        Light index.
    crop : (int, int, int, int), optional
        ``(row0, row1, col0, col1)``, Python slice bounds.

    Returns
    -------
    dict of int to int
        Count per pass code of :data:`~lightbuffer_viz.engine.adaptive.PASS_NAMES`.
    """
    passes = np.asarray(result.passes[light])
    if crop is not None:
        r0, r1, c0, c1 = crop
        passes = passes[r0:r1, c0:c1]
    return {code: int(np.count_nonzero(passes == code)) for code in range(len(PASS_NAMES))}


def sampling_plotter(result: RenderResult, light: int = 0, crop: tuple[int, int, int, int] | None = None,
                     off_screen: bool = True, window_size: tuple[int, int] = (1200, 800),
                     plotter: pyvista.Plotter | None = None) -> pyvista.Plotter:
    """The render's image with the exactly computed pixels coloured by adaptive pass (the paper's Figure 2).

    Parameters
    ----------
    result : RenderResult
        From :func:`lightbuffer_viz.render.render`.
    light : int, default 0
        Light index (each light has its own samples).
    crop : (row0, row1, col0, col1), optional
        Show only this window of the (supersampled) pixel grid, one flat
        square per pixel, to see individual samples.  Counts in the legend
        are then those of the window.
    off_screen : bool, default True
        Render headless; False opens a window on ``show()``.
    window_size : (int, int), default (1200, 800)
        Window size in pixels.
    plotter : pyvista.Plotter, optional
        Draw into this one-panel plotter (cleared first), e.g. the GUI's embedded one.

    Returns
    -------
    pyvista.Plotter
        Actors ``image`` (cell array ``rgb``), ``legend`` (a vtkLegendBoxActor)
        and ``title`` (upper-left text).
    """
    passes = np.asarray(result.passes[light])
    img = pass_image(result, light, crop)
    counts = pass_counts(result, light, crop)
    p = new_plotter(off_screen=off_screen, window_size=window_size, plotter=plotter)
    grid = image_mesh(img)
    # a pixel grid where the pixels are drawn big enough (>= 10 screen pixels) to tell apart
    box = (0.01, 0.01, 0.68, 0.88)
    on_screen = min((box[2] - box[0]) * window_size[0] / img.shape[1],
                    (box[3] - box[1]) * window_size[1] / img.shape[0])
    fine = on_screen >= 10
    p.add_mesh(grid, scalars="rgb", rgb=True, lighting=False, show_scalar_bar=False, name="image",
               show_edges=fine, edge_color="#BBBBBB", line_width=1)
    p.add_mesh(image_frame(*img.shape[:2]), color="#404040", line_width=1, lighting=False, name="image_frame")
    fit_image_camera(p, img.shape[0], img.shape[1], box=box, margin=1.02)

    s = result.settings.sampling
    n_exact = int(result.evaluations[light])
    shaded = int(np.count_nonzero(result.surface >= 0))
    share = 100.0 * n_exact / max(1, shaded)
    name = result.light_names[light] if light < len(result.light_names) else str(light)
    where = "" if crop is None else f"   [rows {crop[0]}:{crop[1]}, columns {crop[2]}:{crop[3]}]"
    h, w = passes.shape
    title = (f"{result.scene_name}: adaptive sampling, light {light} '{name}', S = {s}{where}\n"
             f"{n_exact:,} exact occlusion evaluations = {share:.1f}% of the {shaded:,} shaded pixels "
             f"({w} x {h})\n"
             f"coloured: pixels computed exactly, by pass;  pale grey: interpolated, or facing away from the light")
    p.add_text(title, position="upper_left", font_size=12, color=TEXT, name="title")
    entries = [(f"{PASS_NAMES[code]}: {counts[code]:,} px", colour) for code, colour in PASS_COLOURS.items()]
    entries.append((f"{PASS_NAMES[PASS_INTERPOLATED]}, unlit or background: {counts[PASS_INTERPOLATED]:,} px",
                    "#D9D9D9"))
    swatch_legend(p, entries, position=(0.695, 0.55), size=(0.295, 0.3))
    return p
