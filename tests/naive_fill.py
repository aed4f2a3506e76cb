"""Slow, obvious fills on the light's plane: winding numbers of edge sets, points inside polygons (for the
tests that check what a view drew against the engine's visible luxels)."""

import numpy as np


def winding_numbers(edges, points):
    """(L,) int: winding number around each of ``points`` (L, 2) of the directed segments ``edges`` (E, 2, 2),
    counted as signed crossings of the ray from each point toward -x (a closed cycle's winding number)."""
    e = np.asarray(edges, float).reshape(-1, 2, 2)
    q = np.asarray(points, float).reshape(-1, 2)
    a, b = e[None, :, 0], e[None, :, 1]                   # (1, E, 2)
    qx, qy = q[:, None, 0], q[:, None, 1]                  # (L, 1)
    crosses = (a[..., 1] <= qy) != (b[..., 1] <= qy)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = a[..., 0] + (qy - a[..., 1]) * (b[..., 0] - a[..., 0]) / (b[..., 1] - a[..., 1])
    sign = np.where(b[..., 1] > a[..., 1], 1, -1)
    return np.sum(np.where(crosses & (x < qx), sign, 0), axis=1)


def polygon_edges(polygon):
    """(m, 2, 2) directed edges of a closed polygon given by its (m, 2) vertices."""
    p = np.asarray(polygon, float).reshape(-1, 2)
    return np.stack([p, np.roll(p, -1, axis=0)], axis=1)


def covered(points, outlines=(), polygons=()):
    """(L,) bool: each point inside some outline (nonzero winding number) or some polygon."""
    q = np.asarray(points, float).reshape(-1, 2)
    out = np.zeros(len(q), bool)
    for o in outlines:
        out |= winding_numbers(o, q) != 0
    for p in polygons:
        if len(p) >= 3:
            out |= winding_numbers(polygon_edges(p), q) != 0
    return out
