"""Light coordinate system (Fossum & Fussell §3.1; docs/design.md §1).

A light with centre ``c`` and frame ``(u, v, w)`` maps a world point ``x`` to
*light-local* coordinates ``(a, b, d) = ((x-c).u, (x-c).v, (x-c).w)``: ``d``
is the world-space distance from the light plane (not a perspective depth)
and ``(a/d, b/d)`` is the point's position on the light's *screen* (the
projection plane at unit distance; dimensionless).  The *window* is the
smallest screen rectangle holding every shadow-casting vertex.
"""

from typing import NamedTuple

import numpy as np
from numba import njit


class LightFrame(NamedTuple):
    """Light centre and orthonormal frame, each (3,) float64 (scene units)."""

    center: np.ndarray
    u: np.ndarray
    v: np.ndarray
    w: np.ndarray

    @property
    def matrix(self):
        """(3, 3) with columns u, v, w: ``(x - c) @ matrix`` gives ``(a, b, d)``."""
        return np.stack([self.u, self.v, self.w], axis=1)


def to_light(points, frame):
    """World points (..., 3) float64 -> light-local ``(a, b, d)`` (..., 3) float64.

    ``a = (x0 - c0) u0 + (x1 - c1) u1 + (x2 - c2) u2`` (likewise ``b``, ``d``),
    summed in that order (:func:`light_local`): the kernels that transform
    points themselves (:func:`.adaptive._to_local`,
    :func:`.point_grid.grid_points_visibility`) call the same function, so
    their coordinates are bit-identical.  A
    compiled loop rather than a matrix product: OpenBLAS's threads keep
    spinning for a while after a product and took half of the two cores
    from the Numba kernels that follow (a point-light query ran 2.5x
    slower), and numpy's temporaries made a million triangles cost 0.5 s.
    """
    x = np.asarray(points, np.float64)
    flat = np.ascontiguousarray(x.reshape(-1, 3))
    out = np.empty_like(flat)
    f = np.stack([frame.center, frame.u, frame.v, frame.w]).astype(np.float64)
    _to_light(flat, f, out)
    return out.reshape(x.shape)


@njit(cache=True, nogil=True, inline="always")
def light_local(p0, p1, p2, f):
    """World point ``(p0, p1, p2)`` -> light-local ``(a, b, d)``; ``f`` (4, 3) the light's centre and
    ``u, v, w`` (rows).  The one definition every path uses (see :func:`to_light`)."""
    x0, x1, x2 = p0 - f[0, 0], p1 - f[0, 1], p2 - f[0, 2]
    return (x0 * f[1, 0] + x1 * f[1, 1] + x2 * f[1, 2], x0 * f[2, 0] + x1 * f[2, 1] + x2 * f[2, 2],
            x0 * f[3, 0] + x1 * f[3, 1] + x2 * f[3, 2])


@njit(cache=True, nogil=True)
def _to_light(x, f, out):
    for n in range(x.shape[0]):
        out[n, 0], out[n, 1], out[n, 2] = light_local(x[n, 0], x[n, 1], x[n, 2], f)


def screen(local):
    """Light-local (..., 3) with ``d > 0`` -> screen ``(a/d, b/d)`` (..., 2)."""
    return local[..., :2] / local[..., 2:3]


def window(tri_local, slack, orthographic=False):
    """Smallest screen rectangle ``(x0, x1, y0, y1)`` holding every vertex of (T, 3, 3) triangles.

    Padded by ``slack`` times its size (and never of zero width), so every
    vertex is strictly inside.  An empty set gives the unit square.
    ``orthographic``: a distant light's screen ``(a, b)`` (scene units;
    docs/design.md §14) instead of ``(a/d, b/d)``.
    """
    if len(tri_local) == 0:
        return -1.0, 1.0, -1.0, 1.0
    s = tri_local.reshape(-1, 3)[:, :2] if orthographic else screen(tri_local.reshape(-1, 3))
    lo, hi = s.min(axis=0), s.max(axis=0)
    span = np.maximum(hi - lo, np.abs(np.concatenate([lo, hi])).max() * 1e-6 + 1e-300)
    pad = span * slack + 1e-300
    return lo[0] - pad[0], hi[0] + pad[0], lo[1] - pad[1], hi[1] + pad[1]
