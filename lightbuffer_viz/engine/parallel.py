"""Independent ranges of work on every Numba thread, driven from a Python thread pool.

The engine's two heavy drivers — the points' walk (:mod:`.hierarchy_occlusion`)
and the adaptive strips (:mod:`.adaptive`) — are serial ``nogil`` kernels
that take a range of independent items; :func:`for_ranges` calls them on
``numba.get_num_threads()`` Python threads at once.  A ``prange`` driver does
the same work, but Numba compiles its body as a new function that links and
optimises again everything it calls — the whole exact engine, measured at
4.5 s of a first run's compilation for the walk alone — while a pool only
calls the kernel already compiled.  The pool also hands out ranges as
threads free up, so expensive items (penumbra points, strips full of
shadow edges) that sit together do not leave one thread idle, as a
``prange``'s static split does.
"""

import threading
from concurrent.futures import ThreadPoolExecutor

import numba

#: ranges per thread: enough for threads that free up early to take more
RANGES_PER_THREAD = 8

_pools = {}
_lock = threading.Lock()


def _pool(n):
    with _lock:
        if n not in _pools:
            _pools[n] = ThreadPoolExecutor(n, thread_name_prefix="lightbuffer_viz")
        return _pools[n]


def for_ranges(kernel, n, args, min_size=1, threads=None, per_thread=RANGES_PER_THREAD):
    """Call ``kernel(start, end, *args)`` over ``0 .. n`` split into contiguous ranges, in parallel.

    Parameters
    ----------
    kernel : callable
        A ``nogil`` Numba dispatcher (or any callable that releases the GIL)
        whose ranges are independent: each writes only its own items of the
        outputs in ``args``.
    n : int
        Number of items.
    args : tuple
        The kernel's remaining arguments.
    min_size : int
        Fewest items per range (where one call costs more than an item).
    threads : int, optional
        Threads to use; default ``numba.get_num_threads()`` of the calling thread.
    per_thread : int, default RANGES_PER_THREAD
        Ranges per thread (more where the cost of items varies along the range, as it does for points
        sorted in space: a shadow's points sit together).

    The ranges cover ``0 .. n`` exactly once, so the result is the one a
    single call ``kernel(0, n, *args)`` gives.  An exception in a range is
    raised here after every range has finished.
    """
    n = int(n)
    threads = numba.get_num_threads() if threads is None else max(1, int(threads))
    if n <= 0:
        return
    size = max(int(min_size), -(-n // (threads * max(1, int(per_thread)))))
    if threads == 1 or size >= n:
        kernel(0, n, *args)
        return
    starts = range(0, n, size)
    futures = [_pool(threads).submit(kernel, s, min(s + size, n), *args) for s in starts]
    errors = [f.exception() for f in futures]
    for e in errors:
        if e is not None:
            raise e
