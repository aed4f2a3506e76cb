"""Dask: lazy arrays of points in and out, and the long commands on a cluster of worker processes.

Two ways in, one engine:

* **Lazy arrays.**  :func:`lightbuffer_viz.occlusion` and :func:`lightbuffer_viz.visible_luxels` given a
  ``dask.array.Array`` of points return a lazy ``dask.array.Array`` with the points' chunks
  (:func:`lazy_occlusion`, :func:`lazy_visible`).  The prepared light (a :class:`~lightbuffer_viz.api.ShadowSetup`:
  its frame, luxels and acceleration structure) is one node of the graph, so each worker receives it once and every
  block's task only names it; under :func:`scheduler` it is the setup already scattered to every worker.
* **A scheduler for the whole run.**  Inside ``with scheduler("local:2"):`` (or an address, or a
  ``distributed.Client``) every :meth:`ShadowSetup.rows <lightbuffer_viz.api.ShadowSetup.rows>` — what fields,
  sweeps and the plan call — sends its chunks of points to the cluster, and renders send their bands of rows
  (:func:`run_bands`).  ``lbviz field / render --scheduler`` run this way.

Both split the work with :func:`point_chunks`, the function the local threaded path
(:meth:`ShadowSetup.rows <lightbuffer_viz.api.ShadowSetup.rows>`) uses, and each chunk runs the same kernels, so
results are bit-identical to the local call.  Dask recomputes the tasks of a worker that dies; nothing is written
before the whole result is back (the commands write atomically).
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import pickle
from typing import TYPE_CHECKING

import numpy as np

from . import config
from .errors import ClusterError, SceneError

if TYPE_CHECKING:
    from collections.abc import Callable, Iterator

    import dask.array
    import distributed

    from .api import ShadowSetup

#: what ``--scheduler`` accepts, for the command-line help
SCHEDULER_HELP = ("run on Dask: 'local:N' (a cluster of N worker processes on this machine) or the ADDRESS of a "
                  "running scheduler (e.g. tcp://host:8786); the output is identical to the run without it")

_CURRENT: contextvars.ContextVar[Session | None] = contextvars.ContextVar("lightbuffer_viz_cluster", default=None)


def point_chunks(n: int, size: int | None = None) -> tuple[int, ...]:
    """The lengths of the chunks ``n`` points are split into: the one split of the threaded and the cluster path.

    Parameters
    ----------
    n : int
        Number of points, >= 0.
    size : int, optional
        Points per chunk (default ``config.POINT_CHUNK``); the last chunk holds the rest.

    Returns
    -------
    tuple of int
        Chunk lengths summing to ``n`` (empty for ``n = 0``), in dask's ``chunks`` form.
    """
    n = int(n)
    size = config.POINT_CHUNK if size is None else max(1, int(size))
    return tuple(min(size, n - s) for s in range(0, n, size))


def cluster_chunk(n: int, workers: int) -> int:
    """Points per task on a cluster of ``workers`` workers: large enough that the scheduler's cost per task
    stays small (up to ``config.CLUSTER_CHUNK``), small enough that every worker gets
    ``config.CLUSTER_TASKS_PER_WORKER`` tasks while the points allow, never below ``config.POINT_CHUNK``.

    Parameters
    ----------
    n : int
        Number of points.
    workers : int
        Workers of the cluster (at least 1 is assumed).

    Returns
    -------
    int
        The ``size`` to pass to :func:`point_chunks`.
    """
    per_worker = -(-int(n) // (max(1, int(workers)) * config.CLUSTER_TASKS_PER_WORKER))
    return max(config.POINT_CHUNK, min(config.CLUSTER_CHUNK, per_worker))


def chunk_ranges(chunks: tuple[int, ...]) -> list[tuple[int, int]]:
    """``(start, end)`` of each chunk of :func:`point_chunks` (or of a dask array's chunks along one axis).

    Parameters
    ----------
    chunks : tuple of int
        Chunk lengths.

    Returns
    -------
    list of (int, int)
        Contiguous half-open ranges covering ``0 .. sum(chunks)`` in order.
    """
    ends = np.cumsum(chunks, dtype=np.int64)
    return [(int(e - c), int(e)) for c, e in zip(chunks, ends)]


# ---------------------------------------------------------------------------------------------- sessions
class Session:
    """A connection to a Dask cluster for one run: the client, and each light's setup scattered to every worker once.

    Made by :func:`scheduler`; not made directly.

    Parameters
    ----------
    client : distributed.Client
        The connected client.
    cluster : distributed.LocalCluster, optional
        The cluster this session started (closed with it).
    """

    def __init__(self, client: distributed.Client, cluster: object | None = None) -> None:
        self.client = client
        self.cluster = cluster
        self._scattered: dict[int, tuple[object, object]] = {}  # id(obj) -> (obj kept alive, its future)

    def scatter(self, obj: object, source: str = "<arrays>") -> object:
        """``obj`` on every worker, sent once per session: a ``distributed.Future`` naming it.

        Parameters
        ----------
        obj : object
            A picklable object (a :class:`~lightbuffer_viz.api.ShadowSetup`, a render's arrays).
        source : str, default "<arrays>"
            The scene file, for the error.

        Returns
        -------
        distributed.Future
            The future of ``obj``, held on every worker.

        Raises
        ------
        SceneError
            When ``obj`` cannot be pickled.
        """
        key = id(obj)
        if key not in self._scattered:
            require_picklable(obj, source)
            self._scattered[key] = (obj, self.client.scatter(obj, broadcast=True, hash=False))
        return self._scattered[key][1]

    @property
    def n_workers(self) -> int:
        """Workers the scheduler knows now."""
        return len(self.client.scheduler_info()["workers"])

    def gather(self, futures: list, progress: Callable[[int], object] | None = None,
               sizes: list[int] | None = None) -> list:
        """The results of ``futures`` in their order, reporting ``progress(sizes[i])`` as each one finishes.

        Parameters
        ----------
        futures : list of distributed.Future
            The tasks.
        progress : callable, optional
            Called with the size of each finished task, in the order they finish (the progress bar across the
            cluster).
        sizes : list of int, optional
            Each task's size for ``progress`` (default 1 each).

        Returns
        -------
        list
            The results, in the order of ``futures``.

        Raises
        ------
        LbvizError
            The error a task raised (the engine's own message), or a :class:`ClusterError` when the cluster
            lost the task for good.
        """
        from distributed import as_completed

        index = {f.key: i for i, f in enumerate(futures)}
        if progress is not None:
            for f in as_completed(futures):
                progress(1 if sizes is None else sizes[index[f.key]])
        try:
            return self.client.gather(futures)
        except (OSError, TimeoutError) as e:
            raise ClusterError(f"the Dask cluster failed during the run ({type(e).__name__}: {e})") from None
        except Exception as e:
            if type(e).__name__ == "KilledWorker":
                raise ClusterError(f"the Dask cluster lost a task on every worker that tried it ({e}); the "
                                   "workers may be running out of memory: use more or larger workers") from None
            raise


def current() -> Session | None:
    """The :class:`Session` of the enclosing :func:`scheduler` block (None outside one, and on the workers).

    Returns
    -------
    Session or None
        The session.
    """
    return _CURRENT.get()


def parse_scheduler(spec: str) -> tuple[str, int | str]:
    """``"local:N"`` -> ``("local", N)``; anything else -> ``("address", spec)``.

    Parameters
    ----------
    spec : str
        What ``--scheduler`` was given.

    Returns
    -------
    (str, int or str)
        The kind and its value.

    Raises
    ------
    ClusterError
        For ``local:`` without a whole number of workers from 1 to ``config.MAX_LOCAL_WORKERS``, or an empty spec.
    """
    spec = str(spec).strip()
    if not spec:
        raise ClusterError("--scheduler: empty; give local:N (N worker processes here) or a scheduler's ADDRESS")
    if spec.startswith("local"):
        n = spec.partition(":")[2]
        if not n.isdigit() or not 1 <= int(n) <= config.MAX_LOCAL_WORKERS:
            raise ClusterError(f"--scheduler {spec!r}: local:N needs N, the worker processes, a whole number from 1 "
                               f"to {config.MAX_LOCAL_WORKERS}")
        return "local", int(n)
    return "address", spec


@contextlib.contextmanager
def scheduler(spec: str | distributed.Client, warm: bool = True) -> Iterator[Session]:
    """Run the enclosed computations on a Dask cluster: ``local:N``, a scheduler's address, or a client.

    ``local:N`` starts a ``distributed.LocalCluster`` of ``N`` worker processes (one thread each; their Numba
    kernels use ``cpu_count / N`` threads) and closes it at the end.  A script that starts one needs an
    ``if __name__ == "__main__":`` guard (the workers are new processes).

    Parameters
    ----------
    spec : str or distributed.Client
        ``"local:N"``, an address such as ``"tcp://host:8786"``, or a connected client (left open).
    warm : bool, default True
        Load the engine's compiled kernels on every worker first (from Numba's cache), so the first chunks do
        not wait for them.

    Yields
    ------
    Session
        The session; :func:`current` returns it inside the block.

    Raises
    ------
    ClusterError
        For a bad ``local:N``, or a scheduler that does not answer within ``config.SCHEDULER_TIMEOUT_S``.
    """
    import distributed

    cluster = None
    if isinstance(spec, distributed.Client):
        client, own = spec, False
    else:
        kind, value = parse_scheduler(spec)
        own = True
        try:
            if kind == "local":
                threads = max(1, (os.cpu_count() or 1) // value)
                cluster = distributed.LocalCluster(n_workers=value, threads_per_worker=1, processes=True,
                                                   dashboard_address=None,
                                                   env={"NUMBA_NUM_THREADS": str(threads)})
                client = distributed.Client(cluster, timeout=f"{config.SCHEDULER_TIMEOUT_S}s")
            else:
                client = distributed.Client(value, timeout=f"{config.SCHEDULER_TIMEOUT_S}s")
        except (OSError, TimeoutError, ValueError) as e:
            if cluster is not None:
                cluster.close()
            raise ClusterError(f"--scheduler {spec!r}: no Dask scheduler answered within "
                               f"{config.SCHEDULER_TIMEOUT_S} s ({type(e).__name__}: {e}); start one "
                               "(dask scheduler / dask worker), check the address, or use local:N") from None
    session = Session(client, cluster)
    token = _CURRENT.set(session)
    try:
        if warm:
            client.run(warm_worker)
        yield session
    finally:
        _CURRENT.reset(token)
        if own:
            client.close()
            if cluster is not None:
                cluster.close()


def warm_worker() -> float:
    """Load (or compile) the kernels a worker runs: the clusters engine's walk and the render's adaptive strips.

    Returns
    -------
    float
        The seconds it took.
    """
    from .api import warmup
    from .render import warmup_render

    return warmup(engines=("clusters",), reference=False) + warmup_render()


def require_picklable(obj: object, source: str = "<arrays>") -> None:
    """Refuse, with one message, what cannot be sent to Dask workers.

    Parameters
    ----------
    obj : object
        A scene, a setup or any task argument.
    source : str, default "<arrays>"
        The scene file, for the error.

    Raises
    ------
    SceneError
        When ``obj`` cannot be pickled (for example a scene holding a lock, an open file or a live GUI object).
    """
    import cloudpickle

    try:
        cloudpickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception as e:  # pickle raises TypeError, PicklingError, AttributeError, ... for what it cannot send
        raise SceneError(source, "scene", f"cannot be sent to Dask workers: {type(e).__name__}: {e}; a scene sent "
                         "to a cluster must hold only plain data (meshes, lights, materials, camera)") from None


# ------------------------------------------------------------------------------- points on the cluster
def _packed_rows(setup: ShadowSetup, points: np.ndarray) -> np.ndarray:
    """A worker's task: (n, gy + s) uint64 bit rows and counters (as uint64 bits) of validated ``points``."""
    rows, stats = setup._rows_local(points)
    return np.concatenate([rows, stats.view(np.uint64)], axis=1)


def cluster_rows(setup: ShadowSetup, points: np.ndarray, progress: Callable[[int], object] | None,
                 session: Session) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`ShadowSetup.rows <lightbuffer_viz.api.ShadowSetup.rows>` of validated points on ``session``'s cluster.

    The points go in :func:`point_chunks`, one task each, with the setup scattered to every worker once.

    Parameters
    ----------
    setup : ShadowSetup
        The light.
    points : (N, 3) float64 ndarray
        Validated points.
    progress : callable, optional
        ``progress(k)`` as each chunk of ``k`` points comes back.
    session : Session
        The cluster.

    Returns
    -------
    rows, stats : ndarray
        As :meth:`ShadowSetup.rows <lightbuffer_viz.api.ShadowSetup.rows>`: bit for bit the local result.
    """
    gy = len(setup.luxels.rows)
    chunks = point_chunks(len(points), cluster_chunk(len(points), len(session.client.nthreads())))
    if not chunks:
        return setup._rows_local(points)
    remote = session.scatter(setup, setup.scene.source)
    futures = [session.client.submit(_packed_rows, remote, points[s:e], pure=False) for s, e in chunk_ranges(chunks)]
    packed = np.concatenate(session.gather(futures, progress, list(chunks)))
    return np.ascontiguousarray(packed[:, :gy]), np.ascontiguousarray(packed[:, gy:]).view(np.int64)


def _setup_node(setup: ShadowSetup):
    """The setup as one node of a dask graph: the session's scattered future, or a delayed value (one key)."""
    session = current()
    if session is not None:
        return session.scatter(setup, setup.scene.source)
    import dask

    require_picklable(setup.scene, setup.scene.source)
    return dask.delayed(setup, name=f"lightbuffer-setup-{id(setup):x}-{os.urandom(4).hex()}")


def _lazy_points(points: dask.array.Array, source: str) -> dask.array.Array:
    """``points`` checked for shape (N, 3) and a numeric dtype, with each block's rows whole (float64)."""
    if points.ndim != 2 or points.shape[1] != 3 or not (np.issubdtype(points.dtype, np.number)
                                                        or points.dtype == bool):
        raise SceneError(source, "points", f"expected an (N, 3) dask array of numbers, got a dask array of shape "
                         f"{points.shape} and dtype {points.dtype}")
    if len(points.chunks[1]) != 1:
        points = points.rechunk({1: 3})
    return points.astype(np.float64)


def _block_occlusion(block: np.ndarray, setup: ShadowSetup, method: str) -> np.ndarray:
    from .api import _local_occlusion

    return _local_occlusion(setup, block, method)


def _block_visible(block: np.ndarray, setup: ShadowSetup, method: str) -> np.ndarray:
    from .api import _local_visible

    return _local_visible(setup, block, method)


def lazy_occlusion(setup: ShadowSetup, points: dask.array.Array, method: str = "clusters") -> dask.array.Array:
    """Lazy (N,) float64 occlusion of a dask array of points: one task per block of points.

    Parameters
    ----------
    setup : ShadowSetup
        The light (one node of the graph: each worker receives it once).
    points : (N, 3) dask.array.Array
        World points; blocks are validated when computed.
    method : {"clusters", "lightbuffer", "reference"}, default "clusters"
        As in :func:`lightbuffer_viz.occlusion`.

    Returns
    -------
    (N,) dask.array.Array of float64
        Chunked like ``points`` along its first axis; computing it gives the local call's values bit for bit.

    Raises
    ------
    SceneError
        When ``points`` is not (N, 3) of numbers, or the scene cannot be pickled.
    """
    pts = _lazy_points(points, setup.scene.source)
    return pts.map_blocks(_block_occlusion, _setup_node(setup), method, drop_axis=1, dtype=np.float64,
                          meta=np.empty((0,), np.float64))


def lazy_visible(setup: ShadowSetup, points: dask.array.Array, method: str = "clusters") -> dask.array.Array:
    """Lazy (N, L) bool luxel visibility of a dask array of points: one task per block of points.

    Parameters
    ----------
    setup : ShadowSetup
        The light (one node of the graph: each worker receives it once).
    points : (N, 3) dask.array.Array
        World points; blocks are validated when computed.
    method : {"clusters", "lightbuffer", "reference"}, default "clusters"
        As in :func:`lightbuffer_viz.visible_luxels`.

    Returns
    -------
    (N, L) dask.array.Array of bool
        Chunked like ``points`` along its first axis (one chunk of ``L`` luxels).

    Raises
    ------
    SceneError
        When ``points`` is not (N, 3) of numbers, or the scene cannot be pickled.
    """
    pts = _lazy_points(points, setup.scene.source)
    n_lux = setup.light.n_luxels
    return pts.map_blocks(_block_visible, _setup_node(setup), method, chunks=(pts.chunks[0], (n_lux,)), dtype=bool,
                          meta=np.empty((0, n_lux), bool))


# ------------------------------------------------------------------------------------ render bands
def run_bands(task: Callable, shared: object, bands: list[tuple[int, int]], session: Session,
              progress: Callable[[int], object] | None = None, source: str = "<arrays>") -> list:
    """``task(shared, a, b)`` for each band of rows ``(a, b)`` on the cluster, ``shared`` sent to each worker once.

    Parameters
    ----------
    task : callable
        A module-level function (picklable by reference).
    shared : object
        What every band needs (scattered once).
    bands : list of (int, int)
        The bands.
    session : Session
        The cluster.
    progress : callable, optional
        ``progress(i)`` with the index of each band that finishes.
    source : str, default "<arrays>"
        The scene file, for errors.

    Returns
    -------
    list
        The tasks' results, in band order.
    """
    require_picklable(shared, source)
    remote = session.client.scatter(shared, broadcast=True, hash=False)  # this run's arrays: not kept after it
    futures = [session.client.submit(task, remote, a, b, pure=False) for a, b in bands]
    done = iter(range(len(bands)))
    try:
        return session.gather(futures, None if progress is None else (lambda k: progress(next(done))))
    finally:
        del futures, remote
