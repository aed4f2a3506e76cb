"""``lbviz bench sun``: what a sun study costs, against the issue's targets and against a plain disk-light field.

Three measurements on one scene (default the shipped city block), after a warm-up step:

* **a day at 10-minute steps** on about 10^5 receiver vertices (the edge chosen for that count): the whole
  :func:`lightbuffer_viz.sun.sun_study`, median of ``repeats`` runs (target: under 60 s);
* **the per-step cost against the plain field**: one sun at one time (the finite disk and the point sun of
  :func:`lightbuffer_viz.sun.sun_band`) against the same vertices' occlusion by a finite disk light of the same
  luxels placed far along the same direction (:class:`lightbuffer_viz.api.ShadowSetup`), medians;
* **a year at hourly steps** on the scene's default receivers (target: under 10 minutes), once, here or on
  the cluster of an enclosing :func:`lightbuffer_viz.cluster.scheduler`.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .. import config

if TYPE_CHECKING:
    from collections.abc import Callable

    from ..scene.scene import Scene
    from ..scene.site import Site


@dataclass
class SunRun:
    """One sun study as measured: its size and where the time went (seconds)."""

    what: str
    steps: int
    steps_evaluated: int
    vertices: int
    pairs: int
    pairs_possible: int
    seconds: float
    build_s: float
    query_s: float
    runs: int

    @property
    def pairs_per_s(self) -> float:
        return self.pairs / max(self.query_s, 1e-12)


@dataclass
class StepCost:
    """One step's cost (ms) on ``vertices`` vertices: the sun study's finite and point sun, and a disk field."""

    vertices: int
    luxels: int
    sun_ms: float
    point_ms: float
    field_ms: float
    field_build_ms: float
    sun_build_ms: float


def edge_for_vertices(scene: Scene, target: int) -> float:
    """The longest uniform receiver edge that gives at least ``target`` vertices (bisection on the edge; the counts
    move in steps, a mesh's subdivision level at a time, so the count may be well above ``target``).

    Parameters
    ----------
    scene : Scene
        The scene.
    target : int
        Vertices wanted.

    Returns
    -------
    float
        The edge (scene units).
    """
    from ..fields import receiver_count

    lo, hi = scene.geometry_size * 1e-4, scene.geometry_size  # receiver_count(lo) >= target > receiver_count(hi)
    for _ in range(40):
        mid = float(np.sqrt(lo * hi))
        if receiver_count(scene, mid) >= target:
            lo = mid
        else:
            hi = mid
    return lo


def _run(scene, site, start, end, step, edge, what, repeats, log):
    from ..sun import SunSettings, sun_study

    runs = []
    for _ in range(repeats):
        t = time.perf_counter()
        _, _, info = sun_study(scene, site, start, end, step, SunSettings(), max_edge=edge)
        runs.append((time.perf_counter() - t, info))
        log(f"{what}: {runs[-1][0]:.1f} s")
    total, info = sorted(runs, key=lambda r: r[0])[(len(runs) - 1) // 2]  # the median run, its parts with it
    return SunRun(what, info["steps"], info["steps_evaluated"], info["vertices"], info["pairs"], info["pairs_possible"],
                  total, info["build_s"], info["query_s"], repeats)


def step_cost(scene: Scene, site: Site, time_iso: str, edge: float, repeats: int = 5) -> StepCost:
    """The cost of one sun-study step against one disk-light field on the same vertices (medians, ms).

    Parameters
    ----------
    scene : Scene
        The scene.
    site : Site
        Its site.
    time_iso : str
        The time of the step (local).
    edge : float
        The receivers' edge.
    repeats : int, default 5
        Runs of each after a warm-up.

    Returns
    -------
    StepCost
    """
    from ..api import ShadowSetup
    from ..fields import scene_field
    from ..scene.light import AreaLight
    from ..scene.variants import scene_with_lights
    from ..sun import SunSettings, _SunWork, sun_band, sun_light, sun_path

    path = sun_path(site, time_iso, time_iso, "1h")
    s, diam = path.directions[0], float(path.angular_diameter[0])
    bare = scene_with_lights(scene, [])
    geometry, _ = scene_field(bare, max_edge=edge, refine=False)
    q = np.ascontiguousarray(geometry.point_data["query_points"])
    normals = np.ascontiguousarray(geometry.point_data["Normals"])
    lifts = np.ascontiguousarray(geometry.point_data["receiver_offset"])
    work = _SunWork(bare, q, normals, lifts, path.directions[:1], path.angular_diameter[:1], None, 1.0,
                    np.asarray(site.axes()[2]), SunSettings())
    far = 1e3 * scene.geometry_size  # a disk as big as the sun seen from the scene, far along its direction
    disk = AreaLight.disk(scene.center + far * s, scene.center, far * np.tan(np.radians(diam / 2)),
                          luxels=config.SUN_LUXELS)
    finite = scene_with_lights(bare, [disk])

    def sun_once():
        return sun_band(work, 0, 1)

    def field_once():
        t = time.perf_counter()
        setup = ShadowSetup(finite, 0)
        b = time.perf_counter() - t
        setup.occlusion(q)
        return b

    sun_once(), field_once()  # warm-up (JIT, the scene's cluster tree)
    sun_runs = [sun_once() for _ in range(repeats)]
    field_total, field_build = [], []
    for _ in range(repeats):
        t = time.perf_counter()
        field_build.append(field_once())
        field_total.append(time.perf_counter() - t)
    point_ms = []
    point = sun_light(s, diam, SunSettings(luxels=1))
    setup_p = ShadowSetup(scene_with_lights(bare, [point]), 0)
    for _ in range(repeats):
        t = time.perf_counter()
        setup_p.occlusion(q)
        point_ms.append(1e3 * (time.perf_counter() - t))
    sun_total = statistics.median(1e3 * (r.build_s + r.query_s) for r in sun_runs)
    return StepCost(len(q), sun_light(s, diam).n_luxels, sun_total, statistics.median(point_ms),
                    1e3 * statistics.median(field_total), 1e3 * statistics.median(field_build),
                    statistics.median(1e3 * r.build_s for r in sun_runs))


def run_bench(scene: Scene, day_vertices: int = 100_000, repeats: int = 3, year: bool = True,
              log: Callable[[str], object] = lambda s: None) -> tuple[list[SunRun], StepCost, float]:
    """The day, the step and (with ``year``) the year of the module doc.

    Parameters
    ----------
    scene : Scene
        With a ``[site]`` table.
    day_vertices : int, default 100_000
        About how many vertices the day runs on.
    repeats : int, default 3
        Runs of the day (and of the step's parts: ``max(repeats, 5)``).
    year : bool, default True
        Also the year (once).
    log : callable, optional
        Progress lines.

    Returns
    -------
    runs : list of SunRun
        The day (and the year).
    step : StepCost
        The step against the field.
    edge : float
        The day's receiver edge.
    """
    from ..errors import SceneError
    from ..fields import uniform_edge

    if scene.site is None:
        raise SceneError(scene.source, "site", "lbviz bench sun needs a scene with a [site] table")
    site = scene.site
    edge = edge_for_vertices(scene, day_vertices)
    log(f"day: receivers to edge {edge:.3g}")
    _run(scene, site, "2026-06-21T12:00", "2026-06-21T12:00", "10min", edge, "warm-up", 1, log)
    runs = [_run(scene, site, "2026-06-21", "2026-06-21", "10min", edge, "a day, 10-minute steps", repeats, log)]
    step = step_cost(scene, site, "2026-06-21T15:00", edge, max(repeats, 5))
    log(f"step: sun {step.sun_ms:.0f} ms, point {step.point_ms:.0f} ms, field {step.field_ms:.0f} ms")
    if year:
        runs.append(_run(scene, site, "2026-01-01", "2026-12-31", "1h", uniform_edge(scene, config.SUN_UNIFORM_EDGE),
                         "a year, hourly steps", 1, log))
    return runs, step, edge


def format_table(scene: Scene, runs: list[SunRun], step: StepCost, edge: float, where: str = "threads") -> str:
    """The benchmark's markdown tables.

    Parameters
    ----------
    scene : Scene
        The scene.
    runs : list of SunRun
        From :func:`run_bench`.
    step : StepCost
        From :func:`run_bench`.
    edge : float
        The day's edge.
    where : str, default "threads"
        Where the year ran (``"threads"``, ``"local:2"`` ...).

    Returns
    -------
    str
    """
    head = ("| run | steps (sun up) | vertices | (vertex, time) pairs evaluated | of all pairs | time (s) | "
            "suns built (s) | occlusion (s) | pairs/s |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    rows = [f"| {r.what}{' (' + where + ')' if 'year' in r.what else ''} | {r.steps:,} ({r.steps_evaluated:,}) | "
            f"{r.vertices:,} | {r.pairs:,} | {100 * r.pairs / max(r.pairs_possible, 1):.0f}% | {r.seconds:.1f} | "
            f"{r.build_s:.2f} | {r.query_s:.1f} | {r.pairs_per_s:,.0f} |" for r in runs]
    site = scene.site
    text = (f"Scene `{scene.name}` at latitude {site.latitude:g}, longitude {site.longitude:g} ({site.timezone}); "
            f"the sun a disk of {step.luxels} luxels, steps 2026-06-21 (the day) and 2026 (the year). The day's "
            f"receivers are subdivided to edges of {edge:.3g} m, the year's to the default "
            f"({config.SUN_UNIFORM_EDGE:.3g} of the diagonal). Medians of {runs[0].runs} runs (the year once).\n\n"
            + head + "\n" + "\n".join(rows))
    text += ("\n\nOne step (15:00 on 2026-06-21) on the day's "
             f"{step.vertices:,} vertices against a plain disk-light field of the same luxels on the same vertices "
             "(a disk as wide as the sun, 1000 scene sizes away along its direction), medians:\n\n"
             "| | ms per step |\n|---|---:|\n"
             f"| sun-study step: finite sun ({step.luxels} luxels) and the point sun (its centre luxel), suns built "
             f"{step.sun_build_ms:.1f} ms | {step.sun_ms:.0f} |\n"
             f"| a point sun alone, one ray per vertex (what point-sun tools compute) | {step.point_ms:.0f} |\n"
             f"| plain disk-light field (build {step.field_build_ms:.1f} ms + occlusion) | {step.field_ms:.0f} |\n"
             f"| ratio, sun-study step / field | {step.sun_ms / max(step.field_ms, 1e-9):.2f} |")
    return text
