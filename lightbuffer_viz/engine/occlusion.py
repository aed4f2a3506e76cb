"""Exact occlusion of a light at many points through its light buffer (§4.1; docs/design.md §4–6).

For each point ``p`` (light-local ``(a_p, b_p, d_p)``):

1. **Neighbourhood.**  A luxel at light-plane offset ``(x, y)`` seen from
   ``p`` crosses depth ``d`` at screen position ``s(p) + (x, y)(1/d - 1/d_p)``.
   Occluders lie at depth ``>= d_h`` (the buffer's smallest depth), so only
   regions within ``(h_x, h_y)(1/d_h - 1/d_p)`` of ``s(p)`` can hold one
   (``h_x, h_y``: the light's half-extents; the paper's radius bound
   ``r p (d_l - d_h) / (d_l d_h tan(θ/2))`` generalised to two axes).
2. **Depth-limited walk.**  A region at screen offset ``(δu, δv)`` from
   ``s(p)`` only holds occluders at depth ``<= 1 / (1/d_p + max(δu/h_x,
   δv/h_y))``; its depth-sorted list is walked to that depth (never past
   ``d_p``) and the walk ends as soon as every luxel is hidden.
3. **Plane-side culling.**  A triangle whose plane has ``p`` and the whole
   light rectangle strictly on one side cannot cut any segment between them.
4. **Projection** from ``p`` with homogeneous clipping (:mod:`.project`) and
   **scan conversion** into bit rows (:mod:`.scan_convert`).

Each triangle is examined at most once per point (a per-thread stamp array).
The bounds are padded by ``config.BOUND_SLACK``: they only choose which
triangles are examined, so the result never depends on ``B``.

**Distant lights** (docs/design.md §14; the buffer is ``orthographic``, the
luxels are directions ``τ``, tangent coordinates).  The same walk, with:

1. The screen position is ``s(p) = (a_p, b_p)``; luxel ``τ`` leaves ``p``
   and crosses depth ``d`` at ``s(p) + (d_p - d) τ``, so only regions within
   ``(t_x, t_y)(d_p - d_h)`` of ``s(p)`` can hold an occluder (``t``: the
   luxels' half-extents in ``τ``; the cone's footprint).
2. A region at offset ``(δu, δv)`` holds occluders only down to depth
   ``d_p - max(δu/t_x, δv/t_y)``.
3. Plane-side culling against the segment from ``p`` to the ray's point on
   ``d = 0`` (beyond which nothing lies): its signed distance is
   ``sp + d_p n . (τ, -1)``, bounded over the ``τ`` rectangle by the records'
   columns 13, 14.
4. Projection is the translation of :mod:`.project` (``distant=True``),
   clipped before the divide with ``W >= NEAR_PLANE * scale``, then the same
   scan conversion, in ``τ``.

A point with ``d_p <= 0`` lies beyond every caster and sees the whole light.
"""

import numpy as np
from numba import njit, prange

from .bits import popcount
from .parallel import for_ranges
from .project import MAX_POLY, project_from_point
from .scan_convert import polygon_area, scan_convert_grid, scan_convert_samples

#: points handled by one parallel task (each task owns its scratch arrays)
TASK = 64


@njit(cache=True, nogil=True)
def no_trace():
    """The empty trace: :func:`point_rows` records nothing (the fast path)."""
    return (np.zeros((0, 2), np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64),
            np.zeros((0, 16, 2)), np.zeros(0, np.int64), np.zeros(0, np.int64))


@njit(cache=True, nogil=True)
def point_rows(pa, pb, dp, lbuf, lux, tol, scratch, stamp, stamp_id, rows, stats, trace):
    """Visible luxel bits of one point (the method above, steps 1–4).

    Parameters
    ----------
    pa, pb, dp : float
        Light-local point (scene units).
    lbuf : tuple
        ``(tri, offsets, items, depth, region_dmin, window, b, d_min,
        near_offsets, near_items, near_depth, near_grid, d_split, near_dmin,
        orthographic)``, the light buffer and its near window (see
        :class:`.light_buffer.LightBuffer`); ``orthographic``: a distant
        light's (module doc).
    lux : tuple
        ``(rows_mask, samples, lattice, clip, half, grid)`` (see :class:`.luxels.Luxels`;
        tangent coordinates for a distant light).
    tol : tuple
        ``(scale, slack, near, min_area)``: scene size and the tolerances of
        :mod:`lightbuffer_viz.config` (``min_area`` already multiplied by the
        clip rectangle's area).
    scratch : tuple
        ``(buf (6, MAX_POLY), px (MAX_POLY,), py (MAX_POLY,), spans (2, 64))`` work arrays.
    stamp : (T,) int64
        Per-thread "last examined by" marks; ``stamp_id`` must differ from
        every earlier call's on this array.
    rows : (gy,) uint64
        Output: visible bits.  A point with ``dp <= 0`` (on or behind the
        light plane) sees nothing; for a distant light it sees every luxel.
    stats : (3,) int64
        Output: lb-regions visited, candidate triangles examined (unique),
        triangles scan-converted.
    trace : tuple
        ``(regions (R, 2), candidates (C,), scanned (C,), covering (C,),
        polygons (C, MAX_POLY, 2), polygon_sizes (C,), counts (8,))``, all
        int64 but the polygons (float64): what the walk did, for the views
        (:meth:`lightbuffer_viz.ShadowSetup.explain`); ``counts`` = numbers of
        regions, candidates, scanned, covering recorded, then the
        neighbourhood's region range ``ix0, ix1, iy0, iy1``.  Pass
        :func:`no_trace` (``counts`` of size 0) to record nothing.
    """
    tri, offsets, items, depth, region_dmin, window, b, d_min = lbuf[:8]
    n_offsets, n_items, n_depth, n_grid, d_split, n_dmin, ortho = lbuf[8:]
    rows_mask, samples, lattice, clip, half, grid = lux
    scale, slack, near, min_area = tol
    buf, px, py, spans = scratch
    t_regions, t_cand, t_scan, t_cover, t_poly, t_psize, t_count = trace
    tracing = t_count.shape[0] > 0
    gy = rows_mask.shape[0]
    gx = samples.shape[1]
    hx, hy = half[0], half[1]
    wx0, wy0, rw, rh = window[0], window[1], window[2], window[3]
    cull_tol = slack * scale
    for j in range(gy):
        rows[j] = rows_mask[j]
    stats[0] = 0
    stats[1] = 0
    stats[2] = 0
    if not dp > 0.0:
        if not ortho:  # behind a finite light; beyond every caster of a distant one
            for j in range(gy):
                rows[j] = 0
        return
    if ortho:
        sx, sy = pa, pb
    else:
        sx, sy = pa / dp, pb / dp
    # Two walks share one loop body: phase 0 the perspective window (steps 1-2 above), phase 1 the
    # near window (parts of triangles closer to the light's plane than d_split: a light inside the
    # scene).  On a segment from the point to a luxel, a point at depth d < d_split lies, along u and v,
    # between the luxel and the luxel moved toward the point by tau = d / dp, so only near cells over
    # the luxels' rectangle stretched toward the point by tau_max = min(d_split, dp) / dp can hold one.
    for phase in range(2):
        if phase == 0:
            if not dp > d_min:
                continue
            if ortho:  # the cone's footprint: (t_x, t_y)(d_p - d_h)
                inv = dp - d_min
                ex = hx * inv * (1.0 + slack) + slack * (rw + scale)
                ey = hy * inv * (1.0 + slack) + slack * (rh + scale)
            else:
                inv = 1.0 / d_min - 1.0 / dp
                ex = hx * inv * (1.0 + slack) + slack * rw
                ey = hy * inv * (1.0 + slack) + slack * rh
            cx0 = max(int(np.floor((sx - ex - wx0) / rw)), 0)
            cx1 = min(int(np.floor((sx + ex - wx0) / rw)), b - 1)
            cy0 = max(int(np.floor((sy - ey - wy0) / rh)), 0)
            cy1 = min(int(np.floor((sy + ey - wy0) / rh)), b - 1)
            nb = b
            if tracing:
                t_count[4], t_count[5], t_count[6], t_count[7] = cx0, cx1, cy0, cy1
        else:
            if n_items.shape[0] == 0 or not dp > n_dmin:
                break
            top = min(d_split, dp)
            tau = min(top / dp, 1.0)
            qx0 = min(clip[0], clip[0] + tau * (pa - clip[0]))
            qx1 = max(clip[1], clip[1] + tau * (pa - clip[1]))
            qy0 = min(clip[2], clip[2] + tau * (pb - clip[2]))
            qy1 = max(clip[3], clip[3] + tau * (pb - clip[3]))
            nb = int(n_grid[4])
            cx0 = max(int(np.floor((qx0 - n_grid[0]) / n_grid[2] - slack)), 0)
            cx1 = min(int(np.floor((qx1 - n_grid[0]) / n_grid[2] + slack)), nb - 1)
            cy0 = max(int(np.floor((qy0 - n_grid[1]) / n_grid[3] - slack)), 0)
            cy1 = min(int(np.floor((qy1 - n_grid[1]) / n_grid[3] + slack)), nb - 1)
        for iy in range(cy0, cy1 + 1):
            for ix in range(cx0, cx1 + 1):
                r = iy * nb + ix
                if phase == 0:
                    if region_dmin[r] >= dp:
                        continue
                    ry0 = wy0 + iy * rh
                    rx0 = wx0 + ix * rw
                    dv = max(0.0, ry0 - sy, sy - (ry0 + rh))
                    du = max(0.0, rx0 - sx, sx - (rx0 + rw))
                    q = max(_ratio(du, hx, rw, slack), _ratio(dv, hy, rh, slack))
                    if q == np.inf:
                        continue
                    if ortho:
                        limit = min(dp, dp - q + slack * scale)
                    else:
                        limit = min(dp, (1.0 + slack) / (1.0 / dp + q))
                    if region_dmin[r] > limit:
                        continue
                    stats[0] += 1
                    if tracing and t_count[0] < t_regions.shape[0]:
                        t_regions[t_count[0], 0], t_regions[t_count[0], 1] = ix, iy
                        t_count[0] += 1
                    k0, k1 = offsets[r], offsets[r + 1]
                else:
                    limit = min(d_split, dp) * (1.0 + slack)
                    k0, k1 = n_offsets[r], n_offsets[r + 1]
                for k in range(k0, k1):
                    if (depth[k] if phase == 0 else n_depth[k]) > limit:
                        break
                    t = items[k] if phase == 0 else n_items[k]
                    if stamp[t] == stamp_id:
                        continue
                    stamp[t] = stamp_id
                    stats[1] += 1
                    if tracing and t_count[1] < t_cand.shape[0]:
                        t_cand[t_count[1]] = t
                        t_count[1] += 1
                    # plane-side culling: the point and the whole light rectangle strictly on one side
                    # (distant: the segment from the point to its rays' points on d = 0, see the module doc)
                    sp = tri[t, 9] * pa + tri[t, 10] * pb + tri[t, 11] * dp - tri[t, 12]
                    lo, hi = tri[t, 13], tri[t, 14]
                    if ortho:
                        lo, hi = sp + dp * lo, sp + dp * hi
                    if (sp > cull_tol and lo > cull_tol) or (sp < -cull_tol and hi < -cull_tol):
                        continue
                    m = project_from_point(tri, t, pa, pb, dp, clip, near, buf, px, py, False, ortho, scale)
                    if m < 3 or abs(polygon_area(px, py, m)) <= min_area:
                        continue
                    stats[2] += 1
                    before = 0
                    if tracing:
                        for j in range(gy):
                            before += popcount(rows[j])
                        if t_count[2] < t_scan.shape[0]:
                            t_scan[t_count[2]] = t
                            t_psize[t_count[2]] = m
                            for v in range(m):
                                t_poly[t_count[2], v, 0], t_poly[t_count[2], v, 1] = px[v], py[v]
                            t_count[2] += 1
                    if grid:
                        hidden = scan_convert_grid(px, py, m, lattice, gx, gy, rows, spans)
                    else:
                        hidden = scan_convert_samples(px, py, m, samples, lattice, gy, rows)
                    if tracing:
                        after = 0
                        for j in range(gy):
                            after += popcount(rows[j])
                        if after < before and t_count[3] < t_cover.shape[0]:
                            t_cover[t_count[3]] = t
                            t_count[3] += 1
                    if hidden:
                        return


@njit(parallel=True, cache=True, nogil=True)
def lightbuffer_visibility(points, lbuf, lux, tol, out_rows, out_stats):
    """Visible luxel bit rows of every point, in parallel over points.

    Parameters
    ----------
    points : (N, 3) float64
        Light-local ``(a, b, d)`` of the points (scene units).
    lbuf, lux, tol : tuple
        As in :func:`point_rows`.
    out_rows : (N, gy) uint64
        Output: visible bits per point.
    out_stats : (N, 3) int64
        Output: lb-regions visited, candidate triangles examined (unique),
        triangles scan-converted.
    """
    n_pts = points.shape[0]
    n_tri = lbuf[0].shape[0]
    n_tasks = (n_pts + TASK - 1) // TASK
    for task in prange(n_tasks):
        stamp = np.full(n_tri, -1, np.int64)
        scratch = (np.empty((6, MAX_POLY)), np.empty(MAX_POLY), np.empty(MAX_POLY), np.empty((2, 64)))
        trace = no_trace()
        for n in range(task * TASK, min((task + 1) * TASK, n_pts)):
            point_rows(points[n, 0], points[n, 1], points[n, 2], lbuf, lux, tol, scratch, stamp, n,
                       out_rows[n], out_stats[n], trace)


@njit(cache=True, nogil=True)
def trace_point(point, lbuf, lux, tol, rows, stats, trace):
    """:func:`point_rows` of one light-local point with a trace (see there), for explanations."""
    stamp = np.full(lbuf[0].shape[0], -1, np.int64)
    scratch = (np.empty((6, MAX_POLY)), np.empty(MAX_POLY), np.empty(MAX_POLY), np.empty((2, 64)))
    point_rows(point[0], point[1], point[2], lbuf, lux, tol, scratch, stamp, 0, rows, stats, trace)


@njit(cache=True, nogil=True)
def _ratio(delta, h, region, slack):
    """``delta / h`` of the depth-limit formula, conservative; ``inf`` when no luxel reaches."""
    delta = max(0.0, delta - slack * region)
    if delta == 0.0:
        return 0.0
    if h == 0.0:
        return np.inf
    return delta / h


@njit(cache=True, nogil=True)
def rows_occlusion(rows, rows_mask, weights, weighted, total):
    """Occlusion of one point from its visible bits; ``total`` = luxel count or weight sum.

    Sums run in luxel order, so all-visible gives exactly 0 and none visible exactly 1.
    """
    gy = rows_mask.shape[0]
    if weighted:
        s = 0.0
        for j in range(gy):
            for i in range(weights.shape[1]):
                if (rows_mask[j] >> np.uint64(i)) & np.uint64(1):
                    if (rows[j] >> np.uint64(i)) & np.uint64(1):
                        s += weights[j, i]
        return 1.0 - s / total
    c = 0
    for j in range(gy):
        c += popcount(rows[j] & rows_mask[j])
    return 1.0 - c / total


@njit(cache=True, nogil=True)
def light_total(rows_mask, weights, weighted):
    """Luxel count (homogeneous) or intensity sum in luxel order (weighted): the occlusion denominator."""
    if not weighted:
        c = 0
        for j in range(rows_mask.shape[0]):
            c += popcount(rows_mask[j])
        return float(c)
    t = 0.0
    for j in range(rows_mask.shape[0]):
        for i in range(weights.shape[1]):
            if (rows_mask[j] >> np.uint64(i)) & np.uint64(1):
                t += weights[j, i]
    return t


def occlusion_from_rows(rows, rows_mask, weights, weighted, out):
    """Occlusion ``1 - visible / all`` (counts, or intensity-weighted sums), in parallel over runs of points
    (:func:`.parallel.for_ranges`).

    Parameters
    ----------
    rows : (N, gy) uint64
        Visible bits.
    rows_mask : (gy,) uint64
        The light's luxel bits.
    weights : (gy, gx) float64
        Luxel intensities (used when ``weighted``).
    out : (N,) float64
        Output occlusion in [0, 1]; exactly 0 when every luxel is visible,
        exactly 1 when none is.
    """
    total = light_total(rows_mask, weights, weighted)
    for_ranges(_occlusion_range, rows.shape[0], (rows, rows_mask, weights, weighted, total, out), min_size=65536)


@njit(cache=True, nogil=True)
def _occlusion_range(n0, n1, rows, rows_mask, weights, weighted, total, out):
    """:func:`occlusion_from_rows` of points ``n0 .. n1 - 1``, given the light's ``total``."""
    for n in range(n0, n1):
        out[n] = rows_occlusion(rows[n], rows_mask, weights, weighted, total)
