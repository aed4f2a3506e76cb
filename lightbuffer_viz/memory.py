"""Memory estimates: refuse a request that cannot fit before allocating it (docs/design.md §11, README "Limits").

The work of a query streams (points go through the engine in chunks, so
``lb.occlusion`` needs its input, its output and a bounded workspace), but
some outputs are large by nature: a scene's triangles and their light
structures, a render's per-pixel arrays, a field's vertices.  For those the
request is estimated from measured costs per item and refused, with the
estimate and the setting to change, when it exceeds what this process may
use: the memory the system reports available (``MemAvailable``), the
process's ``RLIMIT_AS`` / ``RLIMIT_DATA`` if set, or ``LBVIZ_MEMORY_LIMIT``
(bytes, or with a K/M/G suffix) if the environment gives one.
"""

import os
import resource

from .errors import EngineError

#: Measured peak bytes per item on this project's machine (2026-12-17, tests/test_reliability.py checks
#: the refusals), with a margin: a caster triangle with its mesh, cluster topology and a light's hierarchy
#: (measured 316); a rendered pixel (depth buffer, normals, points, labels, image: measured 207) and per
#: light of it (occlusion, passes); a field vertex (subdivided mesh, PyVista arrays, rows: measured 568).
BYTES_PER_TRIANGLE = 400
BYTES_PER_PIXEL = 260
BYTES_PER_PIXEL_LIGHT = 24
BYTES_PER_FIELD_VERTEX = 700


def _parse(text):
    text = str(text).strip().upper().rstrip("B")
    scale = {"K": 2 ** 10, "M": 2 ** 20, "G": 2 ** 30, "T": 2 ** 40}.get(text[-1:], 1)
    return int(float(text[:-1] if scale > 1 else text) * scale)


def _status(key):
    """A ``/proc/self/status`` field in bytes (0 where unknown)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith(key + ":"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 0


def budget() -> int:
    """Bytes this process may still allocate: the least of the limits in the module docstring.

    Returns
    -------
    int
        Bytes (0 or more).
    """
    limits = []
    env = os.environ.get("LBVIZ_MEMORY_LIMIT")
    if env:
        limits.append(_parse(env) - _status("VmRSS"))
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    limits.append(int(line.split()[1]) * 1024)
    except OSError:
        pages, size = os.sysconf("SC_PHYS_PAGES"), os.sysconf("SC_PAGE_SIZE")
        limits.append(pages * size)
    for res, used in ((resource.RLIMIT_AS, "VmSize"), (resource.RLIMIT_DATA, "VmData")):
        soft, _ = resource.getrlimit(res)
        if soft != resource.RLIM_INFINITY:
            limits.append(soft - _status(used))
    return max(0, min(limits))


def _gb(n):
    return f"{n / 2 ** 30:.1f} GB" if n >= 2 ** 28 else f"{n / 2 ** 20:.0f} MB"


def require(need: int, what: str, change: str) -> None:
    """Refuse (:class:`EngineError`) when ``need`` bytes exceed :func:`budget`.

    Parameters
    ----------
    need : int
        The estimated bytes.
    what : str
        What was estimated (with its count).
    change : str
        Which setting makes it smaller.

    Raises
    ------
    EngineError
        When ``need`` exceeds :func:`budget`; the message says ``what``, both amounts and ``change``.
    """
    have = budget()
    if need > have:
        raise EngineError(f"{what} needs about {_gb(need)} of memory; {_gb(have)} is available to this process. "
                          f"Refused before allocating: {change}.")
