"""What the GUI computes, without Qt: settings -> scene variant -> render + fields (+ exact comparison).

The window (:mod:`.window`) only edits a :class:`Settings`, hands
:func:`compute` to the worker thread (:mod:`.worker`) and draws the
:class:`Results` with the views of :mod:`lightbuffer_viz.viz`.  Keeping
this part free of Qt lets it be tested and reused on its own.
"""

import dataclasses
import time

import numpy as np

from lightbuffer_viz import config, views
from lightbuffer_viz.api import ShadowSetup, occlusion_state
from lightbuffer_viz.fields import state_area_shares
from lightbuffer_viz.errors import EngineError
from lightbuffer_viz.scene.variants import (light_variant, renamed, scene_with_lights, with_direction, with_frame,
                                            with_size)
from lightbuffer_viz.stages import STAGE_JIT, seconds_after_jit
from lightbuffer_viz.viz.common import count

MODES = ("adaptive", "exact")
#: the receiver fields: refined along the shadows (the default, as ``lbviz field``), uniform, mesh-adaptive
FIELD_MODES = ("refined", "uniform", "adaptive")
#: luxel grids offered for a light (None = the light's own grid, e.g. the paper's 100-luxel mask)
LUXEL_CHOICES = (None, 4, 8, 16, 32, 64)
#: the kinds of light *Add* offers: a disk above the scene, or a distant light (the sun)
LIGHT_KINDS = (("disk", "disk above the scene"), ("distant", "distant (sun)"))
#: a new distant light: the sun's angular diameter (degrees), and where it starts in the sky
SUN_DIAMETER = 0.53
SUN_START = (45.0, 135.0)  # elevation, azimuth (degrees): high in the south-east


def _compass(site):
    """``(east, north, up)`` of a scene's site (:meth:`lightbuffer_viz.scene.site.Site.axes`), else x, y, z."""
    if site is None:
        return np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0])
    return site.axes()


def sky_direction(elevation, azimuth, site=None):
    """(3,) unit vector toward the sky point at ``elevation`` above the horizon and ``azimuth`` clockwise from
    north (degrees), with z up and north +y, east +x, or north where the scene's ``site`` says (the sun study's
    convention, :mod:`lightbuffer_viz.sun`)."""
    el, az = np.radians(float(elevation)), np.radians(float(azimuth))
    east, north, up = _compass(site)
    return np.sin(az) * np.cos(el) * east + np.cos(az) * np.cos(el) * north + np.sin(el) * up


def sky_angles(direction, site=None):
    """``(elevation, azimuth)`` in degrees of a direction (inverse of :func:`sky_direction`; azimuth in
    [0, 360), 0 straight up or down)."""
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    east, north, up = _compass(site)
    x, y, z = float(d @ east), float(d @ north), float(d @ up)
    el = float(np.degrees(np.arcsin(np.clip(z, -1.0, 1.0))))
    az = float(np.degrees(np.arctan2(x, y))) % 360.0 if np.hypot(x, y) > 1e-12 else 0.0
    return el, az


def distant_table(name, elevation=SUN_START[0], azimuth=SUN_START[1], angular_diameter=SUN_DIAMETER, luxels=16,
                  site=None):
    """A ``[[lights]]`` table of a distant light (``shape = "distant"``) named ``name`` (azimuth from the scene's
    ``site`` north, if it has one)."""
    return {"name": name, "shape": "distant",
            "direction": [float(x) for x in sky_direction(elevation, azimuth, site)],
            "angular_diameter": float(angular_diameter), "luxels": int(luxels)}


class Cancelled(Exception):
    """Raised inside a computation whose job was cancelled (by the progress callback)."""


@dataclasses.dataclass
class LightControls:
    """The GUI's overrides of one light: None keeps the scene's value.

    ``radius`` (disks, round masks), ``width`` / ``height`` (rectangles, masks sized by width) and
    ``scale`` (polygons, of the scene's outline) size it; ``center`` and ``aim`` ((3,) world points) place
    it; a distant light has ``direction`` ((3,) toward it) and ``angular_diameter`` (degrees) instead;
    ``name`` renames it.  Applied by :func:`edited_light` through :mod:`lightbuffer_viz.scene.variants`.
    """

    radius: float | None = None
    luxels: int | None = None
    pattern: str | None = None
    width: float | None = None
    height: float | None = None
    scale: float | None = None
    center: np.ndarray | None = None
    aim: np.ndarray | None = None
    name: str | None = None
    direction: np.ndarray | None = None
    angular_diameter: float | None = None

    def copy(self):
        return dataclasses.replace(self, center=None if self.center is None else np.array(self.center, float),
                                   aim=None if self.aim is None else np.array(self.aim, float),
                                   direction=None if self.direction is None else np.array(self.direction, float))


@dataclasses.dataclass
class Settings:
    """Everything the controls set.

    Attributes
    ----------
    light : int
        The light the per-light views show (and the light controls edit).
    lights : dict
        Light index -> :class:`LightControls`.
    lb_resolution : int
        ``B``, lb-regions per side of every light buffer.
    sampling : int
        ``S``, the adaptive strip height (used in ``"adaptive"`` mode).
    supersample : int
        ``K`` x ``K`` samples per pixel.
    mode : str
        The image: ``"adaptive"`` (adaptive interpolation along strips) or
        ``"exact"`` (every pixel exact).
    field_mode : str
        The receiver fields: ``"refined"`` (the default, exactly the field
        ``lbviz field`` computes with its defaults: refined along the
        shadows, exact at every vertex), ``"uniform"`` (receivers subdivided
        uniformly, see ``field_edge``, exact at every vertex) or
        ``"adaptive"`` (that uniform mesh, exact along state changes and in
        penumbrae, interpolated inside lit and umbra regions).  On meshes of this size
        the exact field is usually the faster (the interpolation's KD-tree
        costs more than the kernel); the status area shows both times.
    compare : bool
        Also compute the adaptive results exactly and report the error.
    field_edge : float
        Uniform and adaptive fields: receivers are subdivided to edges of at
        most ``field_edge`` x the meshes' diagonal, coarser if that would make
        more than ``field_faces`` triangles.  Default ``config.FIELD_UNIFORM_EDGE``
        (1/300), the edge of ``lbviz field --uniform``
        (:func:`lightbuffer_viz.fields.uniform_edge`): the same vertices within the budget.
    field_faces : int
        Budget of receiver triangles of the uniform and adaptive fields: the 3-D views are rendered in
        software on machines without a GPU, where a million triangles take a second per frame.  The
        default (a million) is above the shipped scenes' uniform fields at ``config.FIELD_UNIFORM_EDGE``
        (about 560,000 triangles, as many as their refined fields) except ``lamp_in_room`` (3.4 million),
        so the GUI shows ``lbviz field --uniform``'s vertices wherever that field is drawable.
    """

    light: int = 0
    lights: dict = dataclasses.field(default_factory=dict)
    lb_resolution: int = config.DEFAULT_LB_RESOLUTION
    sampling: int = 8
    supersample: int = 1
    mode: str = "adaptive"
    field_mode: str = "refined"
    compare: bool = False
    field_edge: float = config.FIELD_UNIFORM_EDGE
    field_faces: int = 1_000_000

    def light_controls(self, k):
        """The overrides of light ``k`` (created empty on first use)."""
        return self.lights.setdefault(k, LightControls())

    def copy(self):
        """A deep copy (the worker keeps its own while the controls change)."""
        return dataclasses.replace(self, lights={k: v.copy() for k, v in self.lights.items()})

    def render_settings(self, exact=False):
        """The :class:`lightbuffer_viz.render.RenderSettings` of these settings (or of the exact run)."""
        from lightbuffer_viz.render import RenderSettings

        s = 1 if exact or self.mode == "exact" else self.sampling
        return RenderSettings(sampling=s, lb_resolution=self.lb_resolution, supersample=self.supersample)


def field_max_edge(scene, settings):
    """Receiver edge length for uniform and adaptive fields: ``field_edge`` of the meshes' diagonal, as
    ``lbviz field --uniform`` (:func:`lightbuffer_viz.fields.uniform_edge`), doubled until the subdivided
    receivers have at most ``field_faces`` triangles (each subdivision level makes 4)."""
    from lightbuffer_viz.fields import uniform_edge
    from lightbuffer_viz.scene.mesh import levels_for_edge

    max_edge = uniform_edge(scene, settings.field_edge)
    meshes = [scene.meshes[k] for k in scene.receivers()]
    for _ in range(32):
        faces = sum(m.n_faces * 4 ** levels_for_edge(m, max_edge) for m in meshes if m.n_faces)
        if faces <= settings.field_faces:
            break
        max_edge *= 2.0
    return max_edge


def edited_light(light, c):
    """``light`` with the overrides ``c`` (a :class:`LightControls`) applied, each by
    :mod:`lightbuffer_viz.scene.variants`: pattern, luxels and radius, then the other sizes, then the place
    and aim, then the name."""
    if c is None:
        return light
    if not light.is_point:
        light = light_variant(light, radius=c.radius, luxels=c.luxels, pattern=c.pattern)
        sizes = {"width": c.width, "height": c.height, "scale": c.scale}
        if any(v is not None for v in sizes.values()):
            light = with_size(light, **sizes)
    if light.is_distant:
        light = with_direction(light, c.direction, c.angular_diameter)
    if c.center is not None or c.aim is not None:  # (a distant light refuses: it has no position)
        light = with_frame(light, center=c.center, aim=c.aim)
    if c.name is not None and c.name != light.name:
        light = renamed(light, c.name)
    return light


def derived_scene(base, settings):
    """``base`` with each light's overrides applied (a new Scene; ``base`` is not changed)."""
    if not settings.lights:
        return base
    return scene_with_lights(base, [edited_light(light, settings.lights.get(k)) for k, light in enumerate(base.lights)])


@dataclasses.dataclass
class Results:
    """One run of :func:`compute`.

    Attributes
    ----------
    scene : Scene
        The scene as computed (with the light overrides).
    settings : Settings
        A copy of the settings it was computed with.
    render : RenderResult or None
        None when the renderer does not draw this scene's lights yet (a distant light); ``render_note`` says why.
    field : pyvista.PolyData or None
        Occlusion fields on the receivers (``occlusion_<k>``, ``state_<k>``); None when no mesh
        receives shadows.
    timings : dict
        Stage -> seconds, in order (render stages prefixed ``render:``).
    exact_render : RenderResult or None
        With ``compare``: the exact render (S = 1).
    image_error : dict or None
        With ``compare``: :func:`lightbuffer_viz.render.compare` of the render against the exact one.
    field_error : dict or None
        With ``compare`` in adaptive mode: per light, max / RMS error and share of vertices whose
        state differs from the all-exact field.
    """

    scene: object
    settings: Settings
    render: object
    field: object
    timings: dict
    exact_render: object = None
    image_error: dict | None = None
    field_error: dict | None = None
    #: the keywords the field was computed with (for :func:`faceted_field`)
    field_args: dict = dataclasses.field(default_factory=dict)
    #: the same field on the flat triangles (``terminator="none"``), for the terminator tab; made on demand
    faceted: object = None
    #: why there is no render (``render`` None): the renderer's own message
    render_note: str | None = None

    def summary(self):
        """The status area's text: timing breakdown, counts and (when compared) errors."""
        r, s = self.render, self.settings
        size = "no render" if r is None else "{1} x {0} px".format(*r.image.shape[:2])
        lines = [f"{self.scene.name}: {size}, {len(self.scene.lights)} light(s), "
                 f"{self.scene.n_triangles:,} triangles; mode {s.mode}"
                 + (f", S = {s.sampling}" if s.mode == "adaptive" else "")
                 + f", B = {s.lb_resolution}, K = {s.supersample}; fields {s.field_mode}"]
        if r is None:
            lines.append(f"no render: {self.render_note}")
        lines.append("timing (s):")
        total = 0.0
        for stage, sec in self.timings.items():
            lines.append(f"  {stage:<30} {sec:8.3f}")
            if stage != f"render: {STAGE_JIT}" and not stage.startswith("exact") and stage != "compare":
                total += sec
        lines.append(f"  {'total (this run, after JIT)':<30} {total:8.3f}")
        if r is not None:
            shaded = int((r.surface >= 0).sum())
            lines.append(f"exact occlusion evaluations: {r.n_exact:,} of {shaded * len(self.scene.lights):,} "
                         f"pixel x light ({100 * r.n_exact / max(1, shaded * len(self.scene.lights)):.1f}%)")
        for k, light in enumerate(self.scene.lights if self.field is not None else []):
            lit, pen, umb = state_area_shares(self.field, k)
            lines.append(f"  light {k} {light.name!r}: {light.n_luxels} luxels; of the receivers' area lit "
                         f"{100 * lit:.1f}%, penumbra {100 * pen:.1f}%, umbra {100 * umb:.1f}% "
                         f"({self.field.n_points:,} vertices)")
        if self.image_error is not None:
            e = self.image_error
            t_exact = seconds_after_jit(self.exact_render.timings)
            lines += ["error against the exact result:",
                      f"  image: occlusion max {e['max_occlusion_error']:.4f}, RMS {e['rms_occlusion_error']:.5f}; "
                      f"state differs {100 * e['state_differs_share']:.3f}% of pixels; "
                      f"lit<->umbra swaps {e['lit_umbra_swaps']}",
                      f"  CIEDE2000 mean {e['de2000_mean']:.3f}, p95 {e['de2000_p95']:.3f}, max {e['de2000_max']:.2f}",
                      f"  the exact render took {t_exact:.3f} s"]
            for k, fe in enumerate(self.field_error or []):
                lines.append(f"  field, light {k}: max {fe['max']:.4f}, RMS {fe['rms']:.5f}, state differs "
                             f"{100 * fe['state_differs']:.3f}% of vertices ({fe['exact_share'] * 100:.1f}% "
                             "computed exactly)")
        return "\n".join(lines)


def compute(base, settings, progress=None):
    """Render the scene and its receiver fields under ``settings`` (run on the worker thread).

    Parameters
    ----------
    base : Scene
        The scene as loaded.
    settings : Settings
    progress : callable, optional
        ``progress(fraction, stage)``; it may raise (e.g. :class:`Cancelled`)
        to stop the computation between stages or chunks of points.

    Returns
    -------
    Results
    """
    from lightbuffer_viz.fields import scene_field
    from lightbuffer_viz.render import compare, render

    settings = settings.copy()
    tell = progress or (lambda fraction, stage: None)
    timings = {}
    t0 = time.perf_counter()
    scene = derived_scene(base, settings)
    timings["scene variant"] = time.perf_counter() - t0
    adaptive = settings.mode == "adaptive"
    field_adaptive = settings.field_mode == "adaptive"
    weights = {"render": 1.0, "field": 1.0, "exact": 1.5 if settings.compare else 0.0}
    total = sum(weights.values())
    done = [0.0]

    def stage(name):
        start = done[0]

        def report(fraction, what):
            tell((start + weights[name] * min(1.0, fraction)) / total, f"{name}: {what}")
        done[0] += weights[name]
        return report

    rep = stage("render")
    res, note = None, None
    try:
        res = render(scene, settings.render_settings(), progress=rep)
        timings.update({f"render: {k}": v for k, v in res.timings.items()})
    except EngineError as e:  # what the renderer does not draw yet (a distant light): the fields still run
        note = str(e)

    rep = stage("field")
    refined = settings.field_mode == "refined"
    max_edge = None if refined else field_max_edge(scene, settings)
    n_points = [0]
    from lightbuffer_viz.fields import receiver_count

    # (a refined field's count is known only at its end: its start's, twice, is the estimate)
    expected = max(1, receiver_count(scene, max_edge) * len(scene.lights) * (2 if refined else 1))

    def field_progress(k):
        n_points[0] += k
        rep(n_points[0] / expected, f"{n_points[0]:,} points")

    t0 = time.perf_counter()
    rep(0.0, "receivers")
    field = None
    field_args = {"max_edge": max_edge, "adaptive": field_adaptive, "refine": refined}
    if scene.receivers():
        field, _ = scene_field(scene, settings.lb_resolution, progress=field_progress,
                               compare=settings.compare and field_adaptive, **field_args)
    timings["field (receiver vertices)"] = time.perf_counter() - t0

    out = Results(scene=scene, settings=settings, render=res, field=field, timings=timings, field_args=field_args,
                  render_note=note)
    if settings.compare and res is not None:
        rep = stage("exact")
        t0 = time.perf_counter()
        out.exact_render = res if not adaptive else render(scene, settings.render_settings(exact=True),
                                                           progress=rep)
        timings["exact render"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        out.image_error = compare(res, out.exact_render)
        if field_adaptive and field is not None:
            out.field_error = [{
                "max": float(field.field_data[f"light_{k}_max_error"][0]),
                "rms": float(field.field_data[f"light_{k}_rms_error"][0]),
                "state_differs": float(field.field_data[f"light_{k}_state_differs"][0]),
                "exact_share": float(np.mean(np.asarray(field.point_data[f"exact_{k}"]))),
            } for k in range(len(scene.lights))]
        timings["compare"] = time.perf_counter() - t0
    tell(1.0, "done")
    return out


def aim_handle(scene, light):
    """Where the overview's aim handle sits: on the light's axis, between its aim point and the light, just outside
    the meshes' box (the aim point itself is usually inside a mesh, out of sight); half way to the light when the
    light is inside the box.  Dropping the handle at a point aims the light at that point."""
    from lightbuffer_viz.scene.variants import aim_point

    aim = aim_point(light)
    ray = np.asarray(light.center, float) - aim
    length = float(np.linalg.norm(ray))
    if not length > 0:
        return aim
    d = ray / length
    lo, hi = scene.bounds(with_lights=False)
    with np.errstate(divide="ignore", invalid="ignore"):
        exits = np.where(d > 0, (hi - aim) / d, np.where(d < 0, (lo - aim) / d, np.inf))
    t = max(0.0, float(np.min(exits))) + 0.04 * scene.geometry_size
    return aim + d * min(t, 0.5 * length)


def faceted_field(results, progress=None):
    """The receivers' field of ``results`` computed on the flat triangles (``terminator="none"``), with the
    same settings otherwise: what the terminator tab sets beside the smooth field (as ``lbviz view --view
    terminator``).  ``progress(fraction, stage)`` as for :func:`compute`."""
    from lightbuffer_viz.fields import receiver_count, scene_field

    tell = progress or (lambda fraction, stage: None)
    scene = results.scene
    expected = max(1, receiver_count(scene, results.field_args.get("max_edge")) * len(scene.lights) * 2)
    n = [0]

    def chunk(k):
        n[0] += k
        tell(min(1.0, n[0] / expected), f"flat-triangle field: {n[0]:,} points")
    tell(0.0, "flat-triangle field")
    field, _ = scene_field(scene, results.settings.lb_resolution, progress=chunk, terminator="none",
                           **results.field_args)
    tell(1.0, "done")
    return field


#: the exact engine whose walk each point view draws (:class:`ShadowSetup`'s ``engine``): the registry's
#: (:data:`lightbuffer_viz.views.VIEW_ENGINES`; the light-buffer tab the light buffer's, the luxel tab the default's)
VIEW_ENGINES = views.VIEW_ENGINES


@dataclasses.dataclass
class Probe:
    """One probed point: where, and what each engine did there (:meth:`ShadowSetup.explain`).

    Attributes
    ----------
    point : (3,) float64
    light : int
    explanations : dict
        Engine name -> :class:`~lightbuffer_viz.api.Explanation` of that engine's walk for the point, one
        per engine of :data:`VIEW_ENGINES` (the two tabs that draw the point each show their own engine's);
        a distant light has no light-buffer walk (:data:`lightbuffer_viz.views.DISTANT_LIGHT_BUFFER`).
    """

    point: np.ndarray
    light: int
    explanations: dict

    @property
    def explanation(self):
        """The default engine's (clusters) explanation: the luxel tab's, and the numbers shown first."""
        return self.explanations[VIEW_ENGINES["luxels"]]

    def for_view(self, key):
        """The explanation behind view ``key`` (``"lightbuffer"`` or ``"luxels"``); None where that engine
        does not run the light (the light buffer of a distant light)."""
        return self.explanations.get(VIEW_ENGINES[key])

    @property
    def state(self):
        return ("lit", "penumbra", "umbra")[int(occlusion_state(np.array([self.explanation.occlusion]))[0])]

    def text(self, scene):
        e = self.explanation
        p = self.point
        lt = scene.lights[self.light]
        lines = [f"point ({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}), light {self.light} {lt.name!r}",
                 f"occlusion {e.occlusion:.3f} ({self.state}): {int(e.visible.sum())} of {len(e.visible)} "
                 "luxels visible"]
        for key in ("luxels", "lightbuffer"):
            x = self.for_view(key)
            if x is None:
                lines.append("light buffer (Light buffer tab): not available for a distant light yet (its view "
                             "is not built)")
            elif x.engine == "clusters":
                n_edges = sum(len(o) for o in x.cluster_outlines)
                lines.append(f"clusters engine (Luxels tab): {len(x.nodes)} nodes visited, {len(x.clusters)} "
                             f"clusters filled ({n_edges} edges), {len(x.candidates)} leaf triangles, "
                             f"{len(x.scanned)} projected, {len(x.tested)} tested against a few luxels' "
                             f"segments; {count(len(x.covering), 'triangle')} and "
                             f"{count(int(np.count_nonzero(x.cluster_hid)), 'cluster')} hide luxels")
            else:
                lines.append(f"light buffer (Light buffer tab): {len(x.regions)} lb-regions walked, "
                             f"{len(x.candidates)} candidate triangles, {len(x.scanned)} projected, "
                             f"{count(len(x.covering), 'triangle')} hide luxels")
        return "\n".join(lines)


def probe(scene, settings, point):
    """:class:`Probe` of ``point`` for the selected light: one walk of each engine of :data:`VIEW_ENGINES`
    (cheap: one light buffer, one hierarchy)."""
    point = np.asarray(point, float).reshape(3)
    explanations = {}
    for engine in dict.fromkeys(VIEW_ENGINES.values()):
        if engine == "lightbuffer" and scene.light(settings.light).is_distant:
            continue  # (views.DISTANT_LIGHT_BUFFER)
        setup = ShadowSetup(scene, settings.light, settings.lb_resolution, engine=engine)
        explanations[engine] = setup.explain(point)
    return Probe(point=point, light=settings.light, explanations=explanations)


def surface_point(position, normal, eye, offset):
    """A picked surface position made a receiver point: lifted by ``offset`` along the normal, toward the eye.

    ``offset`` is the receiver offset of the surface picked (the fields' and
    the renderer's: :func:`lightbuffer_viz.scene.scene.receiver_offset`), on
    the side of the surface that was seen.
    """
    position, n = np.asarray(position, float), np.asarray(normal, float)
    nn = np.linalg.norm(n)
    if nn == 0:
        return position
    n = n / nn
    if np.dot(n, np.asarray(eye, float) - position) < 0:
        n = -n
    return position + float(offset) * n
