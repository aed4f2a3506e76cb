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
        1..10, the order of the sequence.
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


def pyvista_rgb(build, window_size=(800, 600)):
    """Render a PyVista scene headless and return its (H, W, 3) uint8 pixels.

    ``build(plotter)`` adds the actors and sets the camera of a fresh plotter
    from :func:`lightbuffer_viz.viz.common.new_plotter`.
    """
    from lightbuffer_viz.viz.common import new_plotter

    p = new_plotter(off_screen=True, window_size=window_size)
    try:
        build(p)
        img = p.screenshot(return_img=True)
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
