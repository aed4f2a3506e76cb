"""``lbviz bench distributed``: Dask's per-task overhead, throughput on 1 and 2 local workers against the threaded run,
and a model calibrated from them for N machines.

The model (per light, points of one scene):

    T(P, M) = P / (M * R) + ceil(P / c) * o + S

``P`` point evaluations on ``M`` machines each doing ``R`` points/s (the two-worker rate measured here, per
machine), ``c`` points per task, ``o`` the scheduler's serial cost per task (measured with empty tasks, plus the
transfer of a chunk's points and bit rows at the measured rate) and ``S`` the one-off cost of sending the light to
the workers.  The chunk is big enough when a task's work ``c / R_worker`` dwarfs ``o``.
"""

from __future__ import annotations

import math
import statistics
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Callable

    from ..scene.scene import Scene


@dataclass
class DistributedBench:
    """Measured figures of :func:`run_bench` (rates in points per second, times in seconds).

    Parameters
    ----------
    scene : str
        The scene's name.
    points : int
        Points evaluated per run.
    chunk : int
        Points per task of the run on the most workers (:func:`lightbuffer_viz.cluster.cluster_chunk`).
    threaded : float
        Rate of the threaded local run.
    workers : dict of int to float
        Rate on a LocalCluster of that many worker processes.
    task_overhead : float
        Seconds per empty task, one worker.
    scatter : float
        Seconds to send the prepared light to every worker.
    """

    scene: str
    points: int
    chunk: int
    threaded: float
    workers: dict
    task_overhead: float
    scatter: float

    def model_seconds(self, points: float, machines: int, chunk: int | None = None) -> float:
        """The model's seconds for ``points`` evaluations on ``machines`` machines like this one.

        Parameters
        ----------
        points : float
            Point evaluations.
        machines : int
            Machines, each running as many workers as the fastest local run.
        chunk : int, optional
            Points per task (default :attr:`chunk`).

        Returns
        -------
        float
            Predicted seconds.
        """
        chunk = chunk or self.chunk
        rate = max(self.workers.values())
        return points / (machines * rate) + math.ceil(points / chunk) * self.task_overhead + self.scatter

    def machines_for(self, points: float, seconds: float = 60.0) -> tuple[int, int]:
        """Fewest machines, and the chunk, for an answer within ``seconds``.

        The chunk is :attr:`chunk`, or larger where that many tasks would spend over a tenth of ``seconds`` in
        the scheduler's serial per-task cost.

        Parameters
        ----------
        points : float
            Point evaluations.
        seconds : float, default 60
            The time allowed.

        Returns
        -------
        (int, int)
            Machines and points per task.
        """
        chunk = max(self.chunk, math.ceil(points * self.task_overhead / (0.1 * seconds)))
        serial = math.ceil(points / chunk) * self.task_overhead + self.scatter
        m = max(1, math.ceil(points / (max(self.workers.values()) * (seconds - serial))))
        return m, chunk


def _noop(x):
    return x


def run_bench(scene: Scene, n_points: int = 100_000, workers: tuple[int, ...] = (1, 2), seed: int = 0,
              log: Callable[[str], object] | None = None, repeats: int = 3) -> DistributedBench:
    """Measure the threaded run and ``lbviz``'s cluster path on LocalClusters of ``workers`` processes.

    Parameters
    ----------
    scene : Scene
        The scene (light 0).
    n_points : int, default 100000
        Receiver points per run (:func:`~lightbuffer_viz.scene.scene.sample_receivers`).
    workers : tuple of int, default (1, 2)
        The worker counts measured.
    seed : int, default 0
        Sampling seed.
    log : callable, optional
        Receives progress lines.
    repeats : int, default 3
        Timed runs of each configuration after its warm-up; the figures are their medians.

    Returns
    -------
    DistributedBench
        The figures; every cluster result is checked equal to the threaded one.

    Raises
    ------
    EngineError
        When a cluster result differs from the threaded one (it never should).
    """
    from .. import config
    from ..api import ShadowSetup
    from ..cluster import cluster_chunk, scheduler
    from ..errors import EngineError
    from ..scene.scene import sample_receivers

    say = log or (lambda s: None)
    repeats = max(1, int(repeats))
    pts = sample_receivers(scene, n_points, seed=seed)
    setup = ShadowSetup(scene, 0)
    setup.rows(pts[:1000])

    def median_seconds(run):
        times = []
        for _ in range(repeats):
            t = time.perf_counter()
            out = run()
            times.append(time.perf_counter() - t)
        return statistics.median(times), out

    seconds, want = median_seconds(lambda: setup.rows(pts)[0])
    threaded = n_points / seconds
    say(f"threaded: {threaded:,.0f} points/s")
    rates, overhead, scatter = {}, 0.0, 0.0
    for w in workers:
        with scheduler(f"local:{w}") as session:
            t = time.perf_counter()
            session.scatter(setup, scene.source)
            session.client.run(lambda: None)
            if w == workers[0]:
                scatter = time.perf_counter() - t
                n = 200
                per, _ = median_seconds(lambda: session.client.gather(session.client.map(_noop, range(n), pure=False)))
                overhead = per / n
            setup.rows(pts[:config.POINT_CHUNK])  # the workers' first task: caches warm
            seconds, got = median_seconds(lambda: setup.rows(pts)[0])
            rates[w] = n_points / seconds
            if not np.array_equal(got, want):
                raise EngineError(f"bench distributed: the result on {w} worker(s) differs from the threaded one")
        say(f"{w} worker(s): {rates[w]:,.0f} points/s")
    chunk = cluster_chunk(n_points, max(workers))
    return DistributedBench(scene.name, n_points, chunk, threaded, rates, overhead, scatter)


def format_table(b: DistributedBench, field_points: float = 1e8, sweep_vertices: float = 1e5) -> str:
    """The benchmark as markdown: measured figures, the model's chunk advice and machines for 1-minute answers.

    Parameters
    ----------
    b : DistributedBench
        The figures.
    field_points : float, default 1e8
        The large field's vertices.
    sweep_vertices : float, default 1e5
        Vertices of the year-long hourly sweep (8,760 steps).

    Returns
    -------
    str
        Markdown.
    """
    rows = [f"| threaded (this process) | {b.threaded:,.0f} | 1.00 |"]
    rows += [f"| LocalCluster, {w} worker(s) | {r:,.0f} | {r / b.threaded:.2f} |" for w, r in b.workers.items()]
    per_worker = b.workers[min(b.workers)] / min(b.workers)
    good_chunk = 20 * b.task_overhead * per_worker  # the overhead at most 5% of a task
    sweep = 8760 * sweep_vertices
    need = [(f"a field of {field_points:.0e} vertices", field_points), (f"an hourly year-long sweep (8,760 steps) "
                                                                        f"of {sweep_vertices:.0e} vertices", sweep)]
    lines = [f"Scene {b.scene!r}, {b.points:,} points per run, {b.chunk:,} points per task.", "",
             "| run | points/s | speed-up |", "|---|---:|---:|", *rows, "",
             f"Per-task overhead (empty tasks, 1 worker): {1e3 * b.task_overhead:.2f} ms; sending the light to "
             f"the workers: {b.scatter:.3f} s.",
             f"Model: T(P, M) = P / (M x {max(b.workers.values()):,.0f}) + ceil(P / {b.chunk:,}) x "
             f"{1e3 * b.task_overhead:.2f} ms + {b.scatter:.2f} s; a chunk of at least {good_chunk:,.0f} points keeps "
             "the overhead under 5% of a task.", ""]
    for what, p in need:
        m, c = b.machines_for(p)
        lines.append(f"- {what}: {m:,} machines like this one for a 1-minute answer, in tasks of {c:,} points "
                     f"(model: {b.model_seconds(p, m, c):.0f} s)")
    return "\n".join(lines)
