"""What the study measures: its plan (:class:`StudyPlan`, :data:`FULL`, :data:`QUICK`) and the light sizes.

Also the study's fixed reference numbers: the paper's minutes (Fossum &
Fussell 1987, Fig. 13) and the error bounds its conclusions use.
"""

import dataclasses

from ...scene import AreaLight
from ...scene.variants import given_size, scaled_light, scene_with_lights

#: light sizes: None = a point light at each light's centre, else a factor on each light's size as the scene
#: gives it (the paper-like scene's two disks of radius 0.5 and 1.5 are Fossum & Fussell's medium lights, so
#: there "large" is radii 1.5 and 4.5); any scene, with any number and shape of lights, can be studied
LIGHT_SIZES = {"point": None, "medium": 1.0, "large": 3.0}
#: Fossum & Fussell (1987), Fig. 13, medium lights: minutes on their workstation, (B, S) -> min
PAPER_MINUTES = {(1, 1): 830.0, (1, 8): 90.0, (64, 1): 55.0, (64, 8): 11.7}
DE_BOUND = 1.0  # "hard to see": mean CIEDE2000 below this
RMS_BOUND = 0.01  # occlusion RMS error bound used in the conclusions


@dataclasses.dataclass
class StudyPlan:
    """What one study run measures.

    Not :class:`lightbuffer_viz.plan.Plan` (which plans one render or field):
    this is the study's list of configurations and how to time them.
    """

    width: int = 768
    sizes: tuple = ("point", "medium", "large")
    s_values: tuple = (1, 4, 8, 16)
    b_values: tuple = (1, 16, 64, 128)
    g_values: tuple = (4, 8, 16, 32, 64)
    mc_n: tuple = (1, 2, 4, 8, 16, 32, 64, 256)
    n_points: int = 100_000
    n_ref_points: int = 2_000
    repeats: int = 3
    slow_s: float = 5.0
    candidate_sample: int = 20_000
    fresh_jit: bool = True
    quick: bool = False
    #: when the first B = 1, S = 1 render takes longer than this, B = 1 runs only at S in {1, 8} from then on
    #: (so the full study stays within about 20 minutes on a slow or busy machine)
    b1_limit_s: float = 120.0

    @property
    def figure_b(self) -> int:
        """The light-buffer granularity B the figures and the peers' comparisons use: 64 when planned."""
        return 64 if 64 in self.b_values else max(self.b_values)

    @property
    def runs_after_warmup(self) -> int:
        """Timed runs after the warm-up run (:func:`..occlusion.measure`); 0: the first run alone."""
        return self.repeats if self.repeats > 1 else 0


FULL = StudyPlan()
QUICK = StudyPlan(width=192, s_values=(1, 8), b_values=(1, 64), g_values=(4, 16, 64), mc_n=(1, 4, 16, 64),
                  n_points=20_000, n_ref_points=200, repeats=1, slow_s=0.0, candidate_sample=4_000,
                  fresh_jit=False, quick=True, b1_limit_s=float("inf"))


def sized_scene(scene, size: str, width: int | None = None):
    """``scene`` with its lights at one of the study's light sizes.

    Parameters
    ----------
    scene : Scene
        The base scene.
    size : str
        A key of :data:`LIGHT_SIZES`: ``"point"`` puts a point light at each
        light's centre; the others scale every light (:func:`~lightbuffer_viz.scene.variants.scaled_light`).
    width : int, optional
        When given, the camera renders ``width x width`` pixels.

    Returns
    -------
    Scene
    """
    if LIGHT_SIZES[size] is None:
        lights = [dataclasses.replace(AreaLight.point(x.center, x.center + x.w, name=x.name), color=dict(x.color),
                                      attenuation=x.attenuation, spot_angle=x.spot_angle,
                                      spot_softness=x.spot_softness) for x in scene.lights]
        scene = scene_with_lights(scene, lights)
    else:
        scene = scene_with_lights(scene, [scaled_light(x, LIGHT_SIZES[size]) for x in scene.lights])
    if width is not None and scene.camera is not None:
        scene = dataclasses.replace(scene, camera=dataclasses.replace(scene.camera, width=width, height=width))
    return scene


def lights_phrase(scene) -> str:
    """How the report and figures name the scene's lights together: "the light", "both lights", "all 3 lights"."""
    n = len(scene.lights)
    return "the light" if n == 1 else "both lights" if n == 2 else f"all {n} lights"


def has_mask_lights(scene) -> bool:
    """Whether every light is a mask (the paper's pixelated lights): the luxel study then compares them with
    ``G x G`` disks of the same radius."""
    return all(x.shape == "mask" and x.radius is not None for x in scene.lights)


def lights_description(scene) -> str:
    """The scene's lights in a few words: ``"radii 0.5, 1.5; 100 luxels each"`` (sizes ``w x h`` for lights
    without a radius)."""
    sizes = ", ".join(f"{x.radius:g}" if x.radius is not None else "x".join(f"{v:g}" for v in given_size(x))
                      for x in scene.lights)
    what = "radii" if all(x.radius is not None for x in scene.lights) else "sizes"
    luxels = ", ".join(sorted({str(x.n_luxels) for x in scene.lights}))
    return f"{what} {sizes}; {luxels} luxels each"


def size_label(scene, size: str) -> str:
    """How the report names a light size: its radii and luxels (``scene`` is the sized scene)."""
    if LIGHT_SIZES[size] is None:
        return f"{size} (a point light at each light's centre)"
    return f"{size} ({lights_description(scene)})"
