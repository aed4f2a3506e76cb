"""Which effects a scene calls for, and so which stages run — and why.

A :class:`Plan` is made from a scene and the render settings before any
work, and the renderer follows it (``render.render`` applies
:meth:`Plan.apply` and the per-pixel skips).  It decides, per light:

* **hard or soft**: a point light (one luxel), or an area light whose disk
  spans less than one pixel from every point of the scene (the paper's
  Figure 9 lights, "radii approximately one screen pixel in size"), takes the
  hard-shadow path: one segment per point, no penumbra work;
* **counting or weighting**: homogeneous, open lights count visible luxels
  (popcount); a non-homogeneous intensity or a window transmission map makes
  the kernel sum weights instead;
* **attenuation**: evaluated only where the light sets one;
* **unlit points**: points on or behind the light's plane, or whose normal
  faces away from it, get no light whatever the occlusion, so no occlusion
  work is done for them (a distant light has no plane: the points whose
  normal faces away from its direction);

and per mesh: whether it enters the light buffers (``casts_shadows``),
whether its points get occlusion at all (``receives_shadows``), and whether
its material has a specular term (the shading kernel skips the power
otherwise).  The estimated work is points x lights x candidate triangles
per point, the last measured on a small sample of receiver points.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .api import ShadowSetup
from .scene.scene import default_camera, sample_receivers
from .settings import RenderSettings
from .stages import STAGE_LIGHT_BUFFERS, untimed

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    from .scene.light import AreaLight
    from .scene.scene import Scene
    from .stages import Stages


@dataclass
class LightPlan:
    """The plan for one light.

    Parameters
    ----------
    index : int
        The light's index in the scene.
    name : str
        The light's name.
    path : {"hard", "soft"}
        ``"hard"`` (one segment per point) or ``"soft"`` (luxels).
    luxels : int
        Luxels the kernels will test (1 on the hard path).
    counting : {"popcount", "weighted"}
        Whether visible luxels are counted or their weights summed.
    transmission : bool
        A window transmission map is applied.
    attenuation : {"none", "inverse_square", "spot"}
        The light's attenuation.
    candidates : float
        Mean candidate triangles per point, measured on a sample.
    reasons : list of str
        Why each choice was made, in words.
    """

    index: int
    name: str
    path: str                # "hard" (one segment per point) or "soft" (luxels)
    luxels: int              # luxels the kernels will test (1 on the hard path)
    counting: str            # "popcount" or "weighted"
    transmission: bool       # a window transmission map is applied
    attenuation: str         # "none", "inverse_square" or "spot"
    candidates: float        # mean candidate triangles per point, measured on a sample
    reasons: list = field(default_factory=list)


@dataclass
class MeshPlan:
    """The plan for one mesh.

    Parameters
    ----------
    index : int
        The mesh's index in the scene.
    name : str
        The mesh's name.
    triangles : int
        Its number of triangles.
    casts : bool
        Enters the light buffers.
    receives : bool
        Gets occlusion (False: shaded as if lit).
    specular : bool
        Its material has a specular term.
    reasons : list of str
        Why, in words.
    """

    index: int
    name: str
    triangles: int
    casts: bool              # enters the light buffers
    receives: bool           # gets occlusion (False: shaded as if lit)
    specular: bool           # its material has a specular term
    reasons: list = field(default_factory=list)


@dataclass
class Plan:
    """What a render of ``scene`` will compute.

    Parameters
    ----------
    scene_name : str
        The scene's name.
    lights, meshes : list
        :class:`LightPlan` and :class:`MeshPlan` entries.
    points : int
        Points to shade (pixels x supersamples).
    skip_unlit : bool, default True
        Points unlit by a light (behind it, facing away) get no occlusion work.
    work : float, default 0.0
        Estimated candidate-triangle tests: points x lights x candidates.
    """

    scene_name: str
    lights: list
    meshes: list
    points: int
    skip_unlit: bool = True
    work: float = 0.0

    def apply(self, scene: Scene) -> Scene:
        """``scene`` as the kernels should see it: hard-path lights reduced to one luxel.

        Parameters
        ----------
        scene : Scene
            The scene this plan was made for.

        Returns
        -------
        Scene
            ``scene`` itself when no light changes, else a copy with the hard-path lights replaced.
        """
        from .scene.variants import scene_with_lights

        lights = list(scene.lights)
        changed = False
        for lp in self.lights:
            if lp.path == "hard" and scene.lights[lp.index].n_luxels > 1:
                lights[lp.index] = _one_luxel(scene.lights[lp.index])
                changed = True
        return scene_with_lights(scene, lights) if changed else scene

    def to_dict(self) -> dict:
        """The plan as plain data (nested dicts and lists, :func:`dataclasses.asdict`).

        Returns
        -------
        dict
            Every field, the light and mesh plans as dicts.
        """
        return asdict(self)

    def to_json(self) -> str:
        """The plan as indented JSON text (:meth:`to_dict`).

        Returns
        -------
        str
            The JSON document.
        """
        return json.dumps(self.to_dict(), indent=2)

    def to_table(self) -> str:
        """A readable multi-line table.

        Returns
        -------
        str
            One line per light and per mesh, with the reasons.
        """
        lines = [f"plan for scene {self.scene_name!r}: {self.points:,} points to shade, "
                 f"estimated work {self.work:,.0f} candidate-triangle tests"]
        lines.append("")
        lines.append(f"{'light':<18} {'path':<5} {'luxels':>6} {'counting':<9} {'window':<6} "
                     f"{'attenuation':<14} {'cand./pt':>8}  why")
        for lp in self.lights:
            lines.append(f"{str(lp.index) + ' ' + lp.name:<18} {lp.path:<5} {lp.luxels:>6} {lp.counting:<9} "
                         f"{'yes' if lp.transmission else 'no':<6} {lp.attenuation:<14} {lp.candidates:>8.1f}  "
                         + "; ".join(lp.reasons))
        lines.append("")
        lines.append(f"{'mesh':<18} {'triangles':>9} {'casts':<6} {'receives':<9} {'specular':<9} why")
        for mp in self.meshes:
            lines.append(f"{str(mp.index) + ' ' + mp.name:<18} {mp.triangles:>9,} {'yes' if mp.casts else 'no':<6} "
                         f"{'yes' if mp.receives else 'no':<9} {'yes' if mp.specular else 'no':<9} "
                         + "; ".join(mp.reasons))
        lines.append("")
        lines.append("points on or behind a light's plane, or facing away from it, get no occlusion work"
                     if self.skip_unlit else "every point gets occlusion work")
        return "\n".join(lines)


def _one_luxel(light):
    """``light`` reduced to one luxel at its centre (the hard-shadow path); a distant light to its centre
    direction (one luxel at ``τ = 0``, still a distant light of its angular diameter)."""
    import dataclasses

    from .scene.light import AreaLight

    if light.is_distant:
        one = AreaLight.distant(light.direction, light.angular_diameter, luxels=1, up=light.v, name=light.name)
        return dataclasses.replace(light, cell_origin=one.cell_origin, cell_size=one.cell_size, mask=one.mask,
                                   samples=one.samples, intensity=None, transmission=None, pattern="grid")
    point = AreaLight.point(light.center, light.center + light.w, name=light.name)
    return dataclasses.replace(light, shape="disk", cell_origin=point.cell_origin, cell_size=point.cell_size,
                               mask=point.mask, samples=point.samples, intensity=None, transmission=None,
                               radius=0.0, outline=None)


def light_angular_size(light: AreaLight, points: ArrayLike) -> float:
    """Largest angle the light's bounding rectangle subtends from any of ``points``.

    Parameters
    ----------
    light : AreaLight
        The light.
    points : (N, 3) array_like of float
        World points.

    Returns
    -------
    float
        Radians (0.0 for a point light or no points).  A distant light's rectangle is in tangent
        coordinates: it subtends the same angle from every point.
    """
    x0, x1, y0, y1 = light.extent
    half = float(np.hypot(max(abs(x0), abs(x1)), max(abs(y0), abs(y1))))
    if half == 0.0 or len(points) == 0:
        return 0.0
    if light.is_distant:
        return float(2.0 * np.arctan(half))
    dist = np.linalg.norm(np.asarray(points) - light.center, axis=1)
    return float(2.0 * np.arctan(half / max(dist.min(), 1e-300)))


def make_plan(scene: Scene, settings: RenderSettings | None = None, sample: int = 2000, seed: int = 0,
              skip_unlit: bool = True, setups: dict[int, ShadowSetup] | None = None,
              stages: Stages | None = None) -> Plan:
    """Decide what a render of ``scene`` with ``settings`` (RenderSettings) computes.

    Parameters
    ----------
    scene : Scene
        The scene to render.
    settings : RenderSettings, optional
        The render's settings (default ``RenderSettings()``).
    sample : int, default 2000
        Receiver points sampled to measure candidate triangles per point.
    seed : int, default 0
        Seed of the sample of receiver points.
    skip_unlit : bool, default True
        The plan's :attr:`Plan.skip_unlit`: no occlusion work for points a light cannot light.
    setups : dict, optional
        Filled with the :class:`~lightbuffer_viz.api.ShadowSetup` each light was measured with (light
        index -> setup; the cluster engine, ``settings.lb_resolution``, on the scene as
        :meth:`Plan.apply` makes it), for a render to use instead of building them again.
    stages : callable, optional
        A :class:`~lightbuffer_viz.stages.Stages` timer: building the setups is timed as
        :data:`~lightbuffer_viz.stages.STAGE_LIGHT_BUFFERS`.

    Returns
    -------
    Plan
        The plan, with the measured candidates and the estimated work.
    """
    settings = settings or RenderSettings()
    stages = stages or untimed
    cam = scene.camera or default_camera(scene)
    k = settings.supersample
    n_points = cam.width * cam.height * k * k
    pixel_angle = np.radians(cam.fov) / (cam.height * k)
    verts = np.vstack([m.vertices for m in scene.meshes if m.n_vertices])
    pts = sample_receivers(scene, sample, seed) if scene.receivers() else np.zeros((0, 3))
    lights = []
    for i, light in enumerate(scene.lights):
        reasons = []
        if light.is_distant:
            reasons.append(f"distant ({light.angular_diameter:g} deg across): parallel light, no fall-off")
        size = light_angular_size(light, verts)
        if light.n_luxels == 1:
            path, luxels = "hard", 1
            reasons.append("one luxel: one ray along its direction" if light.is_distant
                           else "a point light (one luxel)")
        elif size < pixel_angle:
            path, luxels = "hard", 1
            reasons.append(f"spans {np.degrees(size) * 3600:.0f}\" < one pixel ({np.degrees(pixel_angle) * 3600:.0f}\") "
                           "from every point: hard shadows, one segment per point")
        else:
            path, luxels = "soft", light.n_luxels
            reasons.append(f"spans up to {size / pixel_angle:.0f} pixels: penumbrae")
        weighted = path == "soft" and light.weight_grid() is not None
        counting = "weighted" if weighted else "popcount"
        reasons.append("non-homogeneous or windowed: weighted sums" if weighted else "homogeneous: luxels counted")
        transmission = path == "soft" and light.transmission is not None
        if light.attenuation != "none":
            reasons.append(f"attenuation {light.attenuation}")
        lights.append(LightPlan(i, light.name, path, luxels, counting, transmission, light.attenuation, 0.0,
                                reasons))
    meshes = []
    for i, m in enumerate(scene.meshes):
        mat = scene.materials[m.material]
        specular = bool(np.any(np.asarray(mat.specular) > 0))
        reasons = []
        if not m.casts_shadows:
            reasons.append("casts_shadows = false: never in a light buffer")
        if not m.receives_shadows:
            reasons.append("receives_shadows = false: shaded without occlusion")
        if not specular:
            reasons.append("no specular term: diffuse only")
        meshes.append(MeshPlan(i, m.name, m.n_faces, m.casts_shadows, m.receives_shadows, specular, reasons))
    plan = Plan(scene.name, lights, meshes, n_points, skip_unlit)
    if len(pts):  # candidates per point, measured with the lights as the kernels will see them
        applied = plan.apply(scene)
        for lp in lights:
            with stages(STAGE_LIGHT_BUFFERS):
                setup = ShadowSetup(applied, lp.index, settings.lb_resolution)
            if setups is not None:
                setups[lp.index] = setup
            lp.candidates = float(setup.rows(pts)[1][:, 1].mean())
    plan.work = float(n_points * sum(lp.candidates for lp in lights))
    return plan


__all__ = ["LightPlan", "MeshPlan", "Plan", "light_angular_size", "make_plan"]
