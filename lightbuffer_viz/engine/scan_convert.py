"""Scan conversion of a projected polygon into luxel bit rows (§4.1; docs/design.md §6).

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


@njit(cache=True, nogil=True)
def polygon_area(px, py, n):
    """Signed area of polygon ``px[:n], py[:n]`` (counter-clockwise positive)."""
    a = 0.0
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        a += px[i] * py[j] - px[j] * py[i]
    return 0.5 * a


@njit(cache=True, nogil=True)
def scan_convert_grid(px, py, n, lattice, gx, gy, rows, spans):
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
    spans : (2, >= gy) float64
        Scratch: the polygon's left and right ``x`` on each row's centre line.

    Returns
    -------
    bool
        True when every row is now zero (the light is fully hidden).

    Edges are walked once each (an edge table): every row centre an edge
    crosses widens that row's span; then each row's span becomes one mask.
    """
    x0, y0, dx, dy = lattice[0], lattice[1], lattice[2], lattice[3]
    ymin, ymax, xmin, xmax = py[0], py[0], px[0], px[0]
    for k in range(1, n):
        ymin, ymax = min(ymin, py[k]), max(ymax, py[k])
        xmin, xmax = min(xmin, px[k]), max(xmax, px[k])
    # clamp before converting to int: a directly divided triangle may reach far past the grid
    j0 = max(_first(ymin, y0, dy, gy), 0)
    j1 = min(_last(ymax, y0, dy, gy), gy - 1)
    b0 = max(_first(xmin, x0, dx, gx), 0)
    b1 = min(_last(xmax, x0, dx, gx), gx - 1)
    if j0 > j1 or b0 > b1:
        return False
    # nothing to do when every luxel under the polygon's bounding box is already hidden
    box = span_mask(b0, b1)
    any_visible = False
    for j in range(j0, j1 + 1):
        if rows[j] & box:
            any_visible = True
            break
    if not any_visible:
        return False
    for j in range(j0, j1 + 1):
        spans[0, j] = np.inf
        spans[1, j] = -np.inf
    for i in range(n):
        k = i + 1 if i + 1 < n else 0
        xa, ya, xb, yb = px[i], py[i], px[k], py[k]
        if ya == yb:  # horizontal edge: only a row exactly on it
            ja = _first(ya, y0, dy, gy)
            if ja == _last(ya, y0, dy, gy) and j0 <= ja <= j1:
                spans[0, ja] = min(spans[0, ja], xa, xb)
                spans[1, ja] = max(spans[1, ja], xa, xb)
            continue
        slope = (xb - xa) / (yb - ya)
        ea = max(_first(min(ya, yb), y0, dy, gy), j0)
        eb = min(_last(max(ya, yb), y0, dy, gy), j1)
        for j in range(ea, eb + 1):
            x = xa + (y0 + (j + 0.5) * dy - ya) * slope
            spans[0, j] = min(spans[0, j], x)
            spans[1, j] = max(spans[1, j], x)
    for j in range(j0, j1 + 1):
        if rows[j] & box == 0 or spans[0, j] > spans[1, j]:
            continue
        i0 = max(_first(spans[0, j], x0, dx, gx), 0)
        i1 = min(_last(spans[1, j], x0, dx, gx), gx - 1)
        if i0 <= i1:
            rows[j] &= ~span_mask(i0, i1)
    for j in range(gy):
        if rows[j] != 0:
            return False
    return True


@njit(cache=True, nogil=True)
def _first(v, origin, step, g):
    """Smallest cell index whose centre is >= v (clamped to -1 .. g + 1 before the int conversion)."""
    return int(math.ceil(min(max((v - origin) / step - 0.5, -1.0), g + 1.0)))


@njit(cache=True, nogil=True)
def _last(v, origin, step, g):
    """Largest cell index whose centre is <= v (clamped to -1 .. g + 1 before the int conversion)."""
    return int(math.floor(min(max((v - origin) / step - 0.5, -1.0), g + 1.0)))


@njit(cache=True, nogil=True)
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
    j0 = max(int(math.floor(min(max((ymin - y0) / dy, -2.0), gy + 2.0))) - 1, 0)
    j1 = min(int(math.floor(min(max((ymax - y0) / dy, -2.0), gy + 2.0))) + 1, gy - 1)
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
