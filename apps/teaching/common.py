"""What every teaching step shares: the step record, the teaching scene, figures, colours, output.

A step is a :class:`Step`: a number, a slug (file names), a title, a caption
template and a ``make`` function.  ``make()`` returns a :class:`Made`: the
still picture (a matplotlib :class:`~matplotlib.figure.Figure`, 3-D parts
rendered by PyVista and embedded as images), optional animation frames, the
numbers measured while making it (formatted into the caption) and the engine
data behind the picture (kept for the tests, which check it against
independent computations).

Figures are built with :class:`matplotlib.figure.Figure` directly (no
pyplot, no global state, no display needed); :func:`figure_rgb` turns one
into an RGB array.  Output files are written atomically through
:func:`lightbuffer_viz.io.atomic_path`.

The *teaching scene* (:func:`teaching_scene`) is a small purpose-made scene
— a ground plane, a box, a floating tilted plate and a coarse sphere under
one disk light — small enough (about a hundred triangles) that individual
triangles, lb-regions and luxels can be drawn and read.
"""

from contextlib import contextmanager
from dataclasses import dataclass, field

import numpy as np

from lightbuffer_viz.io import atomic_path
from lightbuffer_viz.scene import AreaLight, Camera, Material, Scene
from lightbuffer_viz.scene.primitives import box, plane, sphere
from lightbuffer_viz.viz.common import STATES

# ----------------------------------------------------------------------------- colours (Okabe–Ito)
#: colour-blind-safe palette (Okabe & Ito 2008)
OI = {"black": "#000000", "orange": "#E69F00", "sky": "#56B4E9", "green": "#009E73",
      "yellow": "#F0E442", "blue": "#0072B2", "vermillion": "#D55E00", "purple": "#CC79A7",
      "grey": "#999999"}
#: state code -> colour, from :data:`lightbuffer_viz.viz.common.STATES` (lit, penumbra, umbra)
STATE_COLOURS = {code: colour for code, _, colour in STATES}
STATE_NAMES = {code: name for code, name, _ in STATES}
#: colours of the recurring actors of the diagrams
LIGHT = OI["orange"]          # the area light
POINT = OI["vermillion"]      # the receiver point p
OCCLUDER = OI["blue"]         # occluding triangles / their projections
AXIS_U, AXIS_V, AXIS_W = OI["vermillion"], OI["green"], OI["blue"]
LUXEL_VISIBLE = STATE_COLOURS[0]   # yellow, like "lit"
LUXEL_HIDDEN = STATE_COLOURS[2]    # blue, like "umbra"

#: matplotlib settings of every figure: readable sizes on a 100-dpi picture
RC = {"font.size": 11, "axes.titlesize": 12, "axes.labelsize": 11, "legend.fontsize": 10,
      "xtick.labelsize": 10, "ytick.labelsize": 10, "figure.titlesize": 14, "axes.titleweight": "bold",
      "savefig.facecolor": "white", "figure.facecolor": "white"}
DPI = 100


def rc():
    """A ``matplotlib.rc_context`` with :data:`RC` (the font sizes of every teaching figure)."""
    import matplotlib

    return matplotlib.rc_context(RC)


# ----------------------------------------------------------------------------- the step record
@dataclass
class Made:
    """What a step's ``make()`` produced.

    Attributes
    ----------
    figure : matplotlib.figure.Figure
        The still picture (written as ``NN_slug.png``).
    frames : list of (H, W, 3) uint8, optional
        Animation frames (written as ``NN_slug.gif``), all the same size.
    fps : float
        Frames per second of the animation.
    values : dict
        Numbers measured while making the picture, formatted into the caption.
    data : object
        The engine data behind the picture (for the tests).
    scene3d : callable, optional
        ``scene3d()`` returns an on-screen PyVista plotter of the step's 3-D part
        (shown after the still in interactive mode, to rotate it).
    """

    figure: object
    frames: list | None = None
    fps: float = 6.0
    values: dict = field(default_factory=dict)
    data: object = None
    scene3d: object = None


@dataclass(eq=False)
class Step:
    """One teaching step.

    Attributes
    ----------
    number : int
        1..11, the order of the sequence.
    slug : str
        File-name part: outputs are ``f"{number:02d}_{slug}.png"`` (and ``.gif``).
    title : str
    summary : str
        The caption without measured numbers (shown before the step has run).
    template : str
        The caption with ``{name}`` fields filled from :attr:`Made.values`.
    make : callable
        ``make() -> Made``.
    animated : bool
        Whether the step writes a GIF.
    """

    number: int
    slug: str
    title: str
    summary: str
    template: str
    make: object
    animated: bool = False
    made: Made | None = field(default=None, repr=False)

    @property
    def stem(self):
        """``NN_slug``: the file name of the step's outputs without suffix."""
        return f"{self.number:02d}_{self.slug}"

    @property
    def caption(self):
        """The caption with this run's numbers once the step has been made, else :attr:`summary`."""
        if self.made is None:
            return self.summary
        return self.template.format(**self.made.values)

    @property
    def data(self):
        """The engine data behind the last picture made (None before)."""
        return None if self.made is None else self.made.data


# ----------------------------------------------------------------------------- figures and files
def new_figure(width, height, dpi=DPI):
    """A matplotlib Figure of ``width x height`` inches on an Agg canvas (no display, no pyplot)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=dpi)
    FigureCanvasAgg(fig)
    return fig


def figure_rgb(fig):
    """(H, W, 3) uint8 pixels of a Figure drawn at its own size and dpi."""
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def write_png(fig, path):
    """Save a Figure as a PNG atomically (temporary file beside ``path``, then rename)."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=fig.dpi, format="png")
    return path


def write_gif(frames, path, fps=6.0):
    """Write (H, W, 3) uint8 frames as a looping GIF atomically (Pillow through imageio)."""
    import imageio.v3 as iio

    frames = [np.asarray(f, np.uint8) for f in frames]
    with atomic_path(path) as tmp:
        iio.imwrite(tmp, np.stack(frames), extension=".gif", duration=int(round(1000.0 / fps)), loop=0)
    return path


#: ``inspect(plotter)`` called on every plotter :func:`pyvista_rgb` screenshots, before it is closed, or None.
#: Set through :func:`inspect_plotters` (the tests measure the 3-D parts' text overlays this way).
_INSPECT = None


@contextmanager
def inspect_plotters(inspect):
    """Within the ``with`` block, call ``inspect(plotter)`` on every plotter :func:`pyvista_rgb` renders.

    Parameters
    ----------
    inspect : callable
        Receives the off-screen PyVista plotter after its screenshot and before it is closed
        (e.g. to measure where its text landed); its return value is ignored.

    Yields
    ------
    None
    """
    global _INSPECT
    before, _INSPECT = _INSPECT, inspect
    try:
        yield
    finally:
        _INSPECT = before


def pyvista_rgb(build, window_size=(800, 600)):
    """Render a PyVista scene headless and return its (H, W, 3) uint8 pixels.

    ``build(plotter)`` adds the actors and sets the camera of a fresh plotter
    from :func:`lightbuffer_viz.viz.common.new_plotter`.  Inside :func:`inspect_plotters`
    the plotter is handed to the inspector after the screenshot.
    """
    from lightbuffer_viz.viz.common import new_plotter

    p = new_plotter(off_screen=True, window_size=window_size)
    try:
        build(p)
        img = p.screenshot(return_img=True)
        if _INSPECT is not None:
            _INSPECT(p)
    finally:
        p.close()
    return np.asarray(img)[..., :3].copy()


def pyvista_window(build, window_size=(1000, 750)):
    """An on-screen PyVista plotter built by ``build(plotter)`` (interactive mode: call ``.show()``)."""
    from lightbuffer_viz.viz.common import new_plotter

    p = new_plotter(off_screen=False, window_size=window_size)
    build(p)
    return p


def image_axes(ax, rgb, title=None):
    """Show an RGB array in ``ax`` pixel for pixel (no axes frame)."""
    ax.imshow(rgb, interpolation="nearest")
    ax.set_axis_off()
    if title:
        ax.set_title(title)


# ----------------------------------------------------------------------------- the teaching scene
#: where the teaching scene's light sits and how big it is
LIGHT_CENTER = (-2.5, 2.5, 8.0)
LIGHT_AIM = (0.0, 0.0, 0.5)
LIGHT_RADIUS = 1.0
LIGHT_LUXELS = 16


def teaching_light(radius=LIGHT_RADIUS, luxels=LIGHT_LUXELS, point=False):
    """The teaching scene's light: a disk of ``radius`` on a ``luxels x luxels`` grid, or a point light."""
    if point or radius <= 0:
        return AreaLight.point(LIGHT_CENTER, LIGHT_AIM, name="point")
    return AreaLight.disk(LIGHT_CENTER, LIGHT_AIM, radius, luxels=luxels, name="disk")


def teaching_scene(light=None, width=256, height=256):
    """A small scene for the diagrams: ground 8 x 8, a box, a floating tilted plate, a coarse sphere.

    Meshes (in order): ``ground`` (8 triangles), ``box`` (12, on the
    ground), ``plate`` (2, tilted, floating at z ~ 1.6), ``sphere`` (80,
    floating at z ~ 1.1).  One light (default :func:`teaching_light`: a disk
    of radius 1, 16 x 16 luxels, 8 above the ground); a camera looking down
    at the shadows, ``width x height`` pixels.
    """
    light = teaching_light() if light is None else light
    mats = {"ground": Material("ground", diffuse=(0.78, 0.78, 0.76)),
            "object": Material("object", diffuse=(0.80, 0.52, 0.32), specular=(0.15, 0.15, 0.15), shininess=20.0)}
    meshes = [
        plane(center=(0.0, 0.0, 0.0), size=(8.0, 8.0), resolution=(2, 2), name="ground", material="ground"),
        box(center=(-1.4, 0.8, 0.5), size=(1.0, 1.0, 1.0), name="box", material="object"),
        plane(center=(0.6, -0.2, 1.6), normal=(0.3, -0.5, 1.0), size=(1.6, 1.1), name="plate", material="object"),
        sphere(center=(1.7, 1.8, 1.1), radius=0.6, resolution=(10, 5), name="sphere", material="object"),
    ]
    cam = Camera(eye=(2.0, -9.0, 6.0), look_at=(0.3, 0.2, 0.6), up=(0.0, 0.0, 1.0), fov=36.0,
                 width=width, height=height)
    return Scene(meshes, [light], materials=mats, camera=cam, name="teaching",
                 description="ground, box, floating plate and sphere under one disk light",
                 ambient=(0.06, 0.06, 0.065), background=(0.55, 0.62, 0.72))


def mesh_name_of(scene, setup, tri):
    """Name of the mesh a caster triangle (index into ``setup.tris_world``) belongs to."""
    return scene.meshes[int(setup.tri_mesh[int(tri)])].name


def ground_point_in_penumbra(setup, mesh_name, target=0.5, n=241):
    """A point just above the ground in the penumbra cast by mesh ``mesh_name``, occlusion nearest ``target``.

    Ground points along the line through the shadow of the mesh's centre
    (projected from the light's centre onto the ground) are scored by the
    engine (:meth:`ShadowSetup.occlusion`); among those whose hiding
    triangles (:attr:`Explanation.hiding` of :meth:`ShadowSetup.explain`, of
    whichever engine ``setup`` runs: steps 3-7 pass ``engine="lightbuffer"``)
    all belong to ``mesh_name``, the one whose occlusion is nearest ``target``
    is returned.
    """
    scene = setup.scene
    k = next(i for i, m in enumerate(scene.meshes) if m.name == mesh_name)
    c = setup.light.center
    m = scene.meshes[k].vertices.mean(axis=0)
    shadow = c + (m - c) * (c[2] / (c[2] - m[2]))  # on z = 0
    off = 1e-4 * scene.size
    direction = np.array([1.0, 0.4, 0.0]) / np.hypot(1.0, 0.4)
    pts = shadow + np.linspace(-2.0, 2.0, n)[:, None] * direction
    pts[:, 2] = off
    occ = setup.occlusion(pts)
    for i in np.argsort(np.abs(occ - target)):
        if not 0.0 < occ[i] < 1.0:
            continue
        info = setup.explain(pts[i])
        if len(info.hiding) and all(mesh_name_of(scene, setup, t) == mesh_name for t in info.hiding):
            return pts[i].copy()
    return pts[int(np.argmin(np.abs(occ - target)))].copy()


# ----------------------------------------------------------------------------- labels that do not collide
#: where :func:`place_labels` tries a label, in order: (dx, dy) in points from the point, ha, va
_LABEL_SPOTS = ((6, 4, "left", "bottom"), (6, -4, "left", "top"), (-6, 4, "right", "bottom"),
                (-6, -4, "right", "top"), (0, 8, "center", "bottom"), (0, -8, "center", "top"),
                (9, 0, "left", "center"), (-9, 0, "right", "center"), (14, 10, "left", "bottom"),
                (-14, 10, "right", "bottom"), (14, -10, "left", "top"), (-14, -10, "right", "top"))


def _overlap_area(a, b):
    """Area (pixels²) that two matplotlib Bboxes share."""
    w = min(a.x1, b.x1) - max(a.x0, b.x0)
    h = min(a.y1, b.y1) - max(a.y0, b.y0)
    return max(0.0, w) * max(0.0, h)


def freeze_limits(ax):
    """Fix ``ax``'s current data limits (after autoscaling and margins), so that positions in pixels are final."""
    ax.autoscale_view()
    ax.set_xlim(ax.get_xlim())
    ax.set_ylim(ax.get_ylim())


def place_labels(ax, points, texts, marker_size=10.0, fontsize=8.5, avoid=(), pad=3.0, **text_kw):
    """Label each point with its text, each at the first spot around it that collides with nothing.

    The spots (right above, right below, left above, ... then a little farther out) are tried in
    order; a spot is taken when the label's box stays inside the axes and meets no label placed
    before and no point's marker (a square of ``marker_size`` points).  When no spot is free the one
    with the least overlap is taken.  Call after the axes' limits are final (:func:`freeze_limits`):
    positions are measured in pixels with the figure's renderer.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    points : (N, 2) array_like
        Data coordinates of the points.
    texts : sequence of str
        One label per point.
    marker_size : float
        The markers' size in points (what a label must not cover).
    fontsize : float
        Label font size (points).
    avoid : (M, 2) array_like, optional
        Data coordinates of more markers no label may cover (e.g. unlabelled points).
    pad : float
        Clear space (pixels) kept around every label.
    **text_kw
        More keywords for :meth:`~matplotlib.axes.Axes.annotate`.

    Returns
    -------
    list of matplotlib.text.Annotation
        The labels placed, in the order of ``points``.
    """
    from matplotlib.transforms import Bbox

    fig = ax.figure
    renderer = fig.canvas.get_renderer()
    pts = np.asarray(points, float).reshape(-1, 2)
    xy = ax.transData.transform(pts)
    half = 0.5 * marker_size * fig.dpi / 72.0
    more = np.asarray(avoid, float).reshape(-1, 2)
    centres = np.vstack([xy, ax.transData.transform(more)]) if len(more) else xy
    markers = [Bbox.from_extents(x - half, y - half, x + half, y + half) for x, y in centres]
    frame = ax.get_window_extent(renderer)
    placed, out = [], []
    for p, text in zip(pts, texts):
        best = None
        for dx, dy, ha, va in _LABEL_SPOTS:
            ann = ax.annotate(text, p, xytext=(dx, dy), textcoords="offset points", ha=ha, va=va,
                              fontsize=fontsize, **text_kw)
            box = ann.get_window_extent(renderer).padded(pad)  # some clear space around each label
            outside = box.width * box.height - _overlap_area(box, frame)
            cost = 10.0 * outside + sum(_overlap_area(box, o) for o in placed + markers)
            if best is None or cost < best[0]:
                if best is not None:
                    best[1].remove()
                best = (cost, ann, box)
            else:
                ann.remove()
            if cost == 0.0:
                break
        placed.append(best[2])
        out.append(best[1])
    return out


def log_ticks(ax, fontsize=10.0, gap=14.0):
    """Label a logarithmic x axis with round values that never run into each other.

    From the finest sequence of leading digits (1-9, then 1 2 3 5 7, 1 2 5, 1 3, 1) the first whose
    labels, measured with the figure's renderer at ``fontsize``, keep ``gap`` pixels between
    neighbours becomes the major ticks (``%g`` labels); the minor ticks stay, unlabelled.  Call after
    the axes' limits are final (:func:`freeze_limits`).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Axes with ``xscale("log")``.
    fontsize : float
        The tick labels' font size (points).
    gap : float
        The least free space between two labels (pixels).

    Returns
    -------
    list of float
        The labelled values.
    """
    from matplotlib.font_manager import FontProperties
    from matplotlib.ticker import FixedLocator, FuncFormatter, LogLocator, NullFormatter

    renderer = ax.figure.canvas.get_renderer()
    prop = FontProperties(size=fontsize)
    lo, hi = sorted(ax.get_xlim())
    decades = range(int(np.floor(np.log10(lo))) - 1, int(np.ceil(np.log10(hi))) + 1)
    chosen = []
    for leads in ((1, 2, 3, 4, 5, 6, 7, 8, 9), (1, 2, 3, 5, 7), (1, 2, 5), (1, 3), (1,)):
        vals = [float(f"{m}e{k}") for k in decades for m in leads if lo <= float(f"{m}e{k}") <= hi]
        x = ax.transData.transform(np.column_stack([vals, np.ones(len(vals))]))[:, 0] if vals else []
        w = [renderer.get_text_width_height_descent(f"{v:g}", prop, ismath=False)[0] for v in vals]
        clear = all(x[i + 1] - x[i] >= 0.5 * (w[i] + w[i + 1]) + gap for i in range(len(vals) - 1))
        if clear and len(vals) >= 2:
            chosen = vals
            break
        chosen = vals
    ax.xaxis.set_major_locator(FixedLocator(chosen))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_locator(LogLocator(subs="all"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    return chosen
