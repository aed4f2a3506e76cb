"""Brute-force reference: every triangle against every point–luxel segment.

The definition of exact visibility (docs/design.md §0): luxel ``L`` is visible from
``p`` iff the open segment ``(p, L)`` crosses no triangle and ``p`` is in
front of the light plane.  Tested with the Möller–Trumbore ray/triangle
intersection in float64, no acceleration structure, no culling: the test
oracle and the "no assistance" baseline of the paper's timing table.
"""

import numpy as np
from numba import njit, prange


@njit(cache=True, nogil=True)
def _edges(tris):
    """Edge vectors ``e1 = t1 - t0``, ``e2 = t2 - t0`` of every triangle, (T, 3) float64 each."""
    n_tri = tris.shape[0]
    e1 = np.empty((n_tri, 3))
    e2 = np.empty((n_tri, 3))
    for t in range(n_tri):
        for c in range(3):
            e1[t, c] = tris[t, 1, c] - tris[t, 0, c]
            e2[t, c] = tris[t, 2, c] - tris[t, 0, c]
    return e1, e2


@njit(cache=True, nogil=True)
def _blocked(p0, p1, p2, d0, d1, d2, s_max, tris, e1, e2):
    """Whether ``p + s d``, ``0 < s < s_max``, crosses a triangle (Möller–Trumbore in float64, every triangle)."""
    for t in range(tris.shape[0]):
        h0 = d1 * e2[t, 2] - d2 * e2[t, 1]
        h1 = d2 * e2[t, 0] - d0 * e2[t, 2]
        h2 = d0 * e2[t, 1] - d1 * e2[t, 0]
        det = e1[t, 0] * h0 + e1[t, 1] * h1 + e1[t, 2] * h2
        if det == 0.0:
            continue
        inv = 1.0 / det
        s0, s1, s2 = p0 - tris[t, 0, 0], p1 - tris[t, 0, 1], p2 - tris[t, 0, 2]
        u = (s0 * h0 + s1 * h1 + s2 * h2) * inv
        if u < 0.0 or u > 1.0:
            continue
        q0 = s1 * e1[t, 2] - s2 * e1[t, 1]
        q1 = s2 * e1[t, 0] - s0 * e1[t, 2]
        q2 = s0 * e1[t, 1] - s1 * e1[t, 0]
        v = (d0 * q0 + d1 * q1 + d2 * q2) * inv
        if v < 0.0 or u + v > 1.0:
            continue
        s = (e2[t, 0] * q0 + e2[t, 1] * q1 + e2[t, 2] * q2) * inv
        if s > 0.0 and s < s_max:
            return True
    return False


@njit(parallel=True, cache=True, nogil=True)
def reference_visibility(points, luxels, tris, light_center, light_w, out):
    """Visibility of every (point, luxel) pair.

    Parameters
    ----------
    points : (N, 3) float64
        World points (scene units).
    luxels : (L, 3) float64
        World luxel positions.
    tris : (T, 3, 3) float64
        World triangles (any order, degenerate ones included: they never hit).
    light_center, light_w : (3,) float64
        Light centre and unit light vector (points with ``(p - c).w <= 0``
        see nothing).
    out : (N, L) bool
        Output: True where the luxel is visible.
    """
    e1, e2 = _edges(tris)
    for n in prange(points.shape[0]):
        p0, p1, p2 = points[n, 0], points[n, 1], points[n, 2]
        dp = (p0 - light_center[0]) * light_w[0] + (p1 - light_center[1]) * light_w[1] \
            + (p2 - light_center[2]) * light_w[2]
        for m in range(luxels.shape[0]):
            # the open segment p + s (L - p), s in (0, 1), from a point in front of the light plane
            out[n, m] = dp > 0.0 and not _blocked(p0, p1, p2, luxels[m, 0] - p0, luxels[m, 1] - p1,
                                                  luxels[m, 2] - p2, 1.0, tris, e1, e2)


@njit(parallel=True, cache=True, nogil=True)
def reference_ray_visibility(points, directions, tris, out):
    """Visibility of every (point, luxel) pair of a distant light: rays with no far end.

    Luxel ``m`` is visible from ``p`` iff the ray ``p + s D_m``, ``s > 0``, crosses no triangle
    (docs/design.md §14).  The same Möller–Trumbore test as :func:`reference_visibility`, with the
    segment's far end removed.

    Parameters
    ----------
    points : (N, 3) float64
        World points (scene units).
    directions : (L, 3) float64
        World directions of the luxels, toward the light (any positive length).
    tris : (T, 3, 3) float64
        World triangles (degenerate ones never hit).
    out : (N, L) bool
        Output: True where the luxel is visible.
    """
    e1, e2 = _edges(tris)
    for n in prange(points.shape[0]):
        p0, p1, p2 = points[n, 0], points[n, 1], points[n, 2]
        for m in range(directions.shape[0]):
            # the ray p + s D, s > 0, with no far end
            out[n, m] = not _blocked(p0, p1, p2, directions[m, 0], directions[m, 1], directions[m, 2], np.inf,
                                     tris, e1, e2)
