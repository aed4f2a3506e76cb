"""``lbviz bench occlusion``: the light buffer against brute force and Embree, side by side.

Every method answers the same question on the same receiver points and the
same luxel positions: which luxels each point sees.  Times are medians of
``repeats`` runs after a warm-up run (JIT compilation is timed separately,
before anything else).  Agreement is the share of (point, luxel) pairs on
which a method equals the brute-force reference, over the points the
reference was run on.
"""

from __future__ import annotations

import math
import platform
import statistics
import time
from typing import TYPE_CHECKING

import numba
import numpy as np

from ..api import ShadowSetup, warmup
from ..scene.scene import sample_receivers

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from ..scene.light import AreaLight
    from ..scene.scene import Scene

B_VALUES = (1, 16, 64, 128)


def fresh_compile_seconds(warmup: str = "lightbuffer_viz.api:warmup") -> float:
    """Seconds a warm-up takes in a new process with an empty Numba cache (true compile time).

    Parameters
    ----------
    warmup : str
        ``"module:function"`` of the warm-up to run there; it must return its
        seconds.  The default, :func:`lightbuffer_viz.api.warmup`, compiles
        every occlusion kernel; the study passes
        ``"lightbuffer_viz.render:warmup_render"`` (the renderer's kernels too).

    Returns
    -------
    float
        The seconds the warm-up function reported.
    """
    import os
    import subprocess
    import sys
    import tempfile

    module, function = warmup.split(":")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = subprocess.run([sys.executable, "-c", f"from {module} import {function}; print({function}())"],
                             env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def timed(fn: Callable[[], object]) -> Callable[[], tuple[float, float, object]]:
    """Wrap ``fn() -> out`` as ``run() -> (wall seconds, CPU seconds, out)``, the form :func:`measure` times.

    Parameters
    ----------
    fn : callable
        Called with no arguments.

    Returns
    -------
    callable
        ``run()``: calls ``fn`` once and returns its wall-clock and process
        CPU seconds beside its result.
    """

    def run():
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        return time.perf_counter() - t0, time.process_time() - c0, out

    return run


def measure(run: Callable[[], tuple[float, float, object]], repeats: int, slow_s: float = math.inf
            ) -> tuple[list[float], float, object]:
    """Time ``run() -> (seconds, CPU seconds, out)``: one warm-up run, then ``repeats`` runs.

    The warm-up run is timed as well: it is the only run kept when it took
    longer than ``slow_s`` (a slow configuration runs once) or when
    ``repeats < 1``.  ``run`` reports its own seconds, so a caller can time
    part of what it does (the study sums a render's stages); wrap a plain
    callable with :func:`timed`.

    Parameters
    ----------
    run : callable
        ``run() -> (seconds, cpu_seconds, out)``.
    repeats : int
        Timed runs after the warm-up run; below 1, the warm-up run alone.
    slow_s : float
        A warm-up run slower than this is kept alone.

    Returns
    -------
    times : list of float
        The kept runs' seconds.
    cpu_per_wall : float
        Median CPU seconds over median seconds of the kept runs (NaN for 0 s).
    out
        The last run's result.
    """
    t, c, out = run()
    if repeats < 1 or t > slow_s:
        return [t], (c / t if t > 0 else float("nan")), out
    times, cpus = [], []
    for _ in range(repeats):
        t, c, out = run()
        times.append(t)
        cpus.append(c)
    wall = statistics.median(times)
    return times, (statistics.median(cpus) / wall if wall > 0 else float("nan")), out


def _median_time(fn, repeats):
    """(median wall seconds, median CPU seconds / wall seconds, last result) after one warm-up call."""
    times, cpu, out = measure(timed(fn), repeats)  # warm-up: caches, page faults, thread pool start
    return statistics.median(times), cpu, out


def embree_available() -> bool:
    """Whether the optional Embree peer (``embreex``) can be imported.

    Returns
    -------
    bool
        True when ``import embreex`` works.
    """
    try:
        import embreex  # noqa: F401
    except ImportError:
        return False
    return True


class EmbreeOccluder:
    """One Embree scene of triangles, for occlusion rays (float32, as Embree computes).

    Embree builds the BVH at the first query.

    Parameters
    ----------
    tris : (T, 3, 3) float array
        The casters' triangles in world coordinates.
    """

    def __init__(self, tris: np.ndarray) -> None:
        from embreex import rtcore_scene as rtcs
        from embreex.mesh_construction import TriangleMesh

        self.scene = rtcs.EmbreeScene()
        TriangleMesh(self.scene, tris.astype(np.float32))

    def visible_rays(self, origins: np.ndarray, directions: np.ndarray, tfar: np.ndarray) -> np.ndarray:
        """(n,) bool: True where no triangle lies on ``origins + t directions``, ``0 < t < tfar``.

        Parameters
        ----------
        origins, directions : (n, 3) float32 ndarray
            The rays.
        tfar : (n,) float32 ndarray
            Ray lengths in units of ``directions`` (1 reaches the target).

        Returns
        -------
        (n,) bool ndarray
            True where the ray is unobstructed.
        """
        return np.asarray(self.scene.run(origins, directions, dists=tfar, query="OCCLUDED")) == -1

    def occluded(self, origins: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """(n,) bool: True where a triangle lies between each origin and its target.

        Parameters
        ----------
        origins, targets : (n, 3) float ndarray
            Segment ends (world coordinates; rounded to float32).

        Returns
        -------
        (n,) bool ndarray
            True where the segment is blocked.
        """
        o = origins.astype(np.float32)
        d = (targets - origins).astype(np.float32)
        return ~self.visible_rays(o, d, np.ones(len(o), np.float32))


def embree_visible(tris: np.ndarray, points: np.ndarray, luxels: np.ndarray, threads: int = 1,
                  light: AreaLight | None = None) -> Callable[[], np.ndarray]:
    """``run()`` -> (N, L) bool visibility by Embree occlusion rays (float32, as Embree computes).

    The Embree scene, its BVH (Embree builds it at the first query) and the
    rays are made here, so ``run`` times the queries alone.  ``threads > 1``
    splits the points into that many runs queried at once from a thread pool
    (embreex releases the GIL during a query), so Embree can use as many
    cores as the Numba engines.

    Parameters
    ----------
    tris : (T, 3, 3) float ndarray
        The casters' triangles (world coordinates).
    points : (N, 3) float ndarray
        The receiver points.
    luxels : (L, 3) float ndarray
        The luxels' world positions.
    threads : int, default 1
        Threads querying at once.
    light : AreaLight, optional
        The light the luxels belong to: a point on or behind its plane sees none of them (it shines to its
        front only, as the engines and the reference have it; rays alone would find a ceiling above a lamp
        lit).

    Returns
    -------
    callable
        ``run() -> (N, L) bool ndarray``: True where the point sees the luxel.
    """
    from concurrent.futures import ThreadPoolExecutor

    occluder = EmbreeOccluder(tris)
    n_lux = len(luxels)
    origins = np.repeat(points, n_lux, axis=0).astype(np.float32)
    dirs = (np.tile(luxels, (len(points), 1)) - np.repeat(points, n_lux, axis=0)).astype(np.float32)
    tfar = np.ones(len(origins), np.float32)
    occluder.visible_rays(origins[:1], dirs[:1], tfar[:1])
    cuts = np.linspace(0, len(points), max(1, int(threads)) + 1).astype(np.int64) * n_lux
    parts = [(origins[a:b], dirs[a:b], tfar[a:b]) for a, b in zip(cuts[:-1], cuts[1:])]

    def one(part):
        return occluder.visible_rays(*part)

    front = None if light is None else (np.asarray(points, np.float64) - light.center) @ light.w > 0.0
    if len(parts) == 1:
        def rays():
            return one(parts[0]).reshape(len(points), -1)
    else:
        pool = ThreadPoolExecutor(len(parts))

        def rays():
            return np.concatenate(list(pool.map(one, parts))).reshape(len(points), -1)

    if front is None or front.all():
        return rays
    return lambda: rays() & front[:, None]


def run_bench(scene: Scene, n_points: int = 100_000, ref_points: int | None = None, repeats: int = 5, light: int = 0,
              b_values: Sequence[int] = B_VALUES, with_embree: bool = True, seed: int = 0,
              log: Callable[[str], object] = print) -> dict:
    """Run the occlusion benchmark on one scene; returns a dict with the table rows.

    Parameters
    ----------
    scene : Scene
        The scene; points are sampled on its receivers.
    n_points : int, default 100_000
        Receiver points.
    ref_points : int, optional
        Limits the brute-force reference to the first points (its time is per point, so throughput
        stays comparable); None runs it on all of them.
    repeats : int, default 5
        Timed runs after a warm-up run (at most 3 for the reference).
    light : int, default 0
        Light index.
    b_values : sequence of int, default ``B_VALUES``
        The light buffer's resolutions.
    with_embree : bool, default True
        Also time Embree, when installed.
    seed : int, default 0
        Seed of the receiver points.
    log : callable, default print
        Receives progress lines.

    Returns
    -------
    dict
        ``scene``, ``light``, ``n_points``, ``n_ref``, ``n_luxels``, ``n_triangles``, ``rows`` (one dict
        per method: ``seconds``, ``cpu``, ``candidates``, ``agreement``, ``points_per_s``, ...),
        ``total_s`` and ``machine``.
    """
    t0 = time.perf_counter()
    warmup()  # every kernel compiled or loaded before anything is timed
    pts = sample_receivers(scene, n_points, seed)
    n_ref = n_points if ref_points is None else min(ref_points, n_points)
    setup = ShadowSetup(scene, light, 64)
    lux = setup.light.luxel_positions()
    n_lux = len(lux)
    rows = []

    log(f"brute-force reference on {n_ref:,} points x {n_lux} luxels x {len(setup.tris_world):,} triangles ...")
    ref_t, ref_cpu, ref = _median_time(lambda: setup.reference_visible(pts[:n_ref]), max(1, min(repeats, 3)))
    rows.append(dict(method="brute force (reference)", points=n_ref, seconds=ref_t, cpu=ref_cpu,
                     candidates=len(setup.tris_world), agreement=1.0))

    c = ShadowSetup(scene, light, engine="clusters")
    t, cpu, (r, stats) = _median_time(lambda: c.rows(pts), repeats)
    vis = c.visible(pts[:n_ref])
    rows.append(dict(method="cluster hierarchy", points=n_points, seconds=t, cpu=cpu,
                     candidates=float(stats[:, 1].mean() + stats[:, 3].mean()), scanned=float(stats[:, 2].mean()),
                     agreement=float(np.mean(vis == ref)), build_s=c.build_seconds))
    log(f"  cluster hierarchy: {t:.3f} s")

    for b in b_values:
        s = ShadowSetup(scene, light, b, engine="lightbuffer")
        t, cpu, (r, stats) = _median_time(lambda: s.rows(pts), repeats)
        vis = s.visible(pts[:n_ref])
        rows.append(dict(method=f"light buffer B={b}", points=n_points, seconds=t, cpu=cpu,
                         candidates=float(stats[:, 1].mean()), scanned=float(stats[:, 2].mean()),
                         agreement=float(np.mean(vis == ref)), build_s=s.build_seconds))
        log(f"  light buffer B={b}: {t:.3f} s")

    if with_embree and embree_available():
        for threads in sorted({1, numba.get_num_threads()}):
            run = embree_visible(setup.tris_world, pts, lux, threads, setup.light)
            t, cpu, vis = _median_time(run, repeats)
            rows.append(dict(method=embree_method(threads), points=n_points, seconds=t, cpu=cpu,
                             candidates=float("nan"), agreement=float(np.mean(vis[:n_ref] == ref))))
            log(f"  Embree, {threads} thread(s): {t:.3f} s")

    for row in rows:
        row["points_per_s"] = row["points"] / row["seconds"]
        row["luxel_tests_per_s"] = row["points"] * n_lux / row["seconds"]
    return dict(scene=scene.name, light=light, n_points=n_points, n_ref=n_ref, n_luxels=n_lux,
                n_triangles=len(setup.tris_world), rows=rows,
                total_s=time.perf_counter() - t0, machine=machine_line())


def embree_method(threads: int) -> str:
    """The row name of Embree's occlusion rays queried from ``threads`` threads.

    Parameters
    ----------
    threads : int
        Number of threads.

    Returns
    -------
    str
        The name.
    """
    return f"Embree rays, {threads} thread{'s' if threads > 1 else ''}"


def machine_line() -> str:
    """One line about the machine and the libraries: processor, Numba threads and layer, versions.

    Returns
    -------
    str
        The line.
    """
    return (f"{platform.processor() or platform.machine()}, {numba.config.NUMBA_NUM_THREADS} Numba threads "
            f"({numba.threading_layer() if _layer_ready() else 'layer not yet chosen'}), "
            f"Python {platform.python_version()}, numba {numba.__version__}, numpy {np.__version__}")


def _layer_ready():
    try:
        numba.threading_layer()
    except ValueError:
        return False
    return True


def format_table(result: dict) -> str:
    """Markdown table of one scene's result.

    Parameters
    ----------
    result : dict
        A result of :func:`run_bench`.

    Returns
    -------
    str
        Markdown.
    """
    ref_rate = result["rows"][0]["points_per_s"]
    lines = [f"**{result['scene']}**, light {result.get('light', 0)} — {result['n_points']:,} receiver points, "
             f"{result['n_luxels']} luxels, "
             f"{result['n_triangles']:,} triangles; reference on {result['n_ref']:,} points",
             "",
             "| method | median s | CPU/wall | points/s | luxel tests/s | speed-up vs brute force "
             "| mean candidates / point | agreement with reference |",  # clusters: leaf triangles + clusters
             "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for r in result["rows"]:
        cand = "—" if r["candidates"] != r["candidates"] else f"{r['candidates']:,.1f}"
        lines.append(f"| {r['method']} | {r['seconds']:.3f} | {r['cpu']:.1f} | {r['points_per_s']:,.0f} | "
                     f"{r['luxel_tests_per_s']:,.3g} | {r['points_per_s'] / ref_rate:,.1f}x | {cand} | "
                     f"{100 * r['agreement']:.4f}% |")
    return "\n".join(lines)
