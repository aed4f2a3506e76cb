"""Scan conversion of a projected polygon into luxel bit rows (§4.1; DESIGN.md §6).

For each luxel row crossed by the convex polygon, the span where the row's
centre line meets the polygon becomes a bit mask ``m`` and the row's
visibility is updated as ``visible &= ~m`` — the paper's "precomputed boolean
vector ANDed into the scanline".  A luxel exactly on the polygon's boundary
counts as covered (a tie, in the tests' sense).
"""

import math

import numpy as np
from numba import njit

from .bits import ONE, span_mask


@njit(cache=True)
def polygon_area(px, py, n):
    """Signed area of polygon ``px[:n], py[:n]`` (counter-clockwise positive)."""
    a = 0.0
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        a += px[i] * py[j] - px[j] * py[i]
    return 0.5 * a


@njit(cache=True)
def scan_convert_grid(px, py, n, lattice, gx, gy, rows):
    """Clear the bits of cell-centre luxels covered by convex polygon ``px[:n], py[:n]``.

    Parameters
    ----------
    px, py : (>= n,) float64
        Polygon vertices, light-plane coordinates (scene units).
    lattice : (4,) float64
        ``(x0, y0, dx, dy)``: luxel ``(i, j)`` sits at ``(x0 + (i+.5) dx, y0 + (j+.5) dy)``.
    gx, gy : int
        Grid size.
    rows : (gy,) uint64
        Visible bits, updated in place.

    Returns
    -------
    bool
        True when every row is now zero (the light is fully hidden).
    """
    x0, y0, dx, dy = lattice[0], lattice[1], lattice[2], lattice[3]
    ymin, ymax = py[0], py[0]
    for k in range(1, n):
        ymin = min(ymin, py[k])
        ymax = max(ymax, py[k])
    j0 = max(int(math.ceil((ymin - y0) / dy - 0.5)), 0)
    j1 = min(int(math.floor((ymax - y0) / dy - 0.5)), gy - 1)
    for j in range(j0, j1 + 1):
        if rows[j] == 0:
            continue
        yc = y0 + (j + 0.5) * dy
        xl, xr = np.inf, -np.inf
        for i in range(n):
            k = i + 1 if i + 1 < n else 0
            ya, yb = py[i], py[k]
            if (ya <= yc <= yb) or (yb <= yc <= ya):
                if ya == yb:
                    xl = min(xl, px[i], px[k])
                    xr = max(xr, px[i], px[k])
                else:
                    x = px[i] + (yc - ya) * (px[k] - px[i]) / (yb - ya)
                    xl = min(xl, x)
                    xr = max(xr, x)
        if xl > xr:
            continue
        i0 = max(int(math.ceil((xl - x0) / dx - 0.5)), 0)
        i1 = min(int(math.floor((xr - x0) / dx - 0.5)), gx - 1)
        if i0 <= i1:
            rows[j] &= ~span_mask(i0, i1)
    for j in range(gy):
        if rows[j] != 0:
            return False
    return True


@njit(cache=True)
def scan_convert_samples(px, py, n, samples, lattice, gy, rows):
    """Like :func:`scan_convert_grid` for arbitrary (jittered) samples ``(gy, gx, 2)``.

    Rows whose cell band meets the polygon's ``y`` range are visited; each
    still-visible sample is tested against the polygon's edges.
    """
    y0, dy = lattice[1], lattice[3]
    ymin, ymax, xmin, xmax = py[0], py[0], px[0], px[0]
    for k in range(1, n):
        ymin, ymax = min(ymin, py[k]), max(ymax, py[k])
        xmin, xmax = min(xmin, px[k]), max(xmax, px[k])
    orient = 1.0 if polygon_area(px, py, n) >= 0.0 else -1.0
    j0 = max(int(math.floor((ymin - y0) / dy)) - 1, 0)
    j1 = min(int(math.floor((ymax - y0) / dy)) + 1, gy - 1)
    gx = samples.shape[1]
    for j in range(j0, j1 + 1):
        r = rows[j]
        if r == 0:
            continue
        for i in range(gx):
            bit = ONE << np.uint64(i)
            if (r & bit) == 0:
                continue
            sx, sy = samples[j, i, 0], samples[j, i, 1]
            if sx < xmin or sx > xmax or sy < ymin or sy > ymax:
                continue
            inside = True
            for a in range(n):
                b = a + 1 if a + 1 < n else 0
                c = (px[b] - px[a]) * (sy - py[a]) - (py[b] - py[a]) * (sx - px[a])
                if orient * c < 0.0:
                    inside = False
                    break
            if inside:
                r &= ~bit
        rows[j] = r
    for j in range(gy):
        if rows[j] != 0:
            return False
    return True
