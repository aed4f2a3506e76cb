"""Adaptive interpolation of occlusion over an image (Fossum & Fussell §4, Figure 2; docs/design.md §7).

The image is painted in strips ``S`` rows tall.  On each strip's first and
last rows (shared with the neighbouring strips) exact occlusion is computed

* every ``S`` pixels, on both sides of every change of surface (the depth
  buffer's per-scanline runs say where one surface stops and the next
  begins, so surface changes are known exactly without searching) and where
  a surface boundary passes through the pixel just above or below, and
* by binary search between neighbouring samples whose *state* differs
  (lit: occlusion 0, umbra: 1, penumbra: in between), until the change is
  pinned to two adjacent pixels.

A row's *order of transitions* is the sequence of (surface, state) labels of
its samples with repeats removed.  Where the two rows bounding a strip have
different orders, the row halfway between them is scanned the same way (the
paper's lines C, D and E bisect further; here the column search below takes
over after one bisection, which measured as accurate and about a third
cheaper on the shipped scenes).

Every other pixel is interpolated linearly: along a scanned row between its
neighbouring samples (always on one surface), and down its column between
the scanned rows above and below.  Going beyond the paper, a column whose two
scanned ends differ in label, or which crosses another surface in between
(a silhouette), is binary-searched too, so a state boundary crossing a
strip at any angle is located to one pixel instead of being smeared by the
vertical interpolation.  ``S = 1`` scans every row at every pixel: exact
everywhere (the paper's "full saturation").

Each light is treated on its own (its own samples and searches); the pass
that produced each exact value is recorded for the sampling view.
"""

import numpy as np
from numba import njit, prange

from numba import types
from numba.extending import overload

from . import occlusion as lb_engine
from .light_buffer import LightBuffer
from .light_space import light_local
from .hierarchy_occlusion import N_STATS, STAT_TRIANGLES, new_work, no_trace, points_visibility
from .occlusion import light_total, rows_occlusion
from .parallel import for_ranges
from .point_grid import PointGrid, grid_points_visibility


def engine_points(hier, points, n, lux, tol, scratch, stamp, stamp_id, rows, stats, trace):
    """Visible bits of the light-local points ``points[:n]`` by the engine ``hier`` is the structure of
    (Numba overload): ``rows[i]`` and ``stats[i]`` for each; ``stamp_id`` is the first point's id (the
    light buffer's "examined by" marks; point i uses ``stamp_id + i``)."""
    raise NotImplementedError  # only called from compiled code


@overload(engine_points, jit_options={"cache": True, "nogil": True}, inline="always")
def _engine_points(hier, points, n, lux, tol, scratch, stamp, stamp_id, rows, stats, trace):
    if isinstance(hier, types.BaseNamedTuple) and hier.instance_class is LightBuffer:
        def impl(hier, points, n, lux, tol, scratch, stamp, stamp_id, rows, stats, trace):
            lbuf = (hier.tri, hier.offsets, hier.items, hier.depth, hier.region_dmin, hier.window, hier.resolution,
                    hier.d_min, hier.near_offsets, hier.near_items, hier.near_depth, hier.near_grid, hier.d_split,
                    hier.near_dmin, hier.orthographic)
            lx = (lux.rows, lux.samples, lux.lattice, lux.clip, lux.half, lux.grid)
            tl = (tol.scale, tol.slack, tol.near, tol.min_area)
            sc = (scratch.buf, scratch.px, scratch.py, scratch.spans)
            for i in range(n):
                lb_engine.point_rows(points[i, 0], points[i, 1], points[i, 2], lbuf, lx, tl, sc, stamp,
                                     stamp_id + i, rows[i], stats[i], lb_engine.no_trace())
        return impl

    if isinstance(hier, types.BaseNamedTuple) and hier.instance_class is PointGrid:
        def impl(hier, points, n, lux, tol, scratch, stamp, stamp_id, rows, stats, trace):
            # (the empty stamp, engine_stamp's for this engine, doubles as "record nothing")
            grid_points_visibility(np.int64(0), np.int64(n), points, hier, rows, stats, stamp, hier.tri[:0, :3])
        return impl

    def impl(hier, points, n, lux, tol, scratch, stamp, stamp_id, rows, stats, trace):
        # np.int64: a literal 0 would compile a second specialisation of the whole walk
        points_visibility(points, np.int64(0), np.int64(n), hier, lux, tol, scratch, rows, stats, trace)
    return impl


def engine_stamp(hier):
    """Per-thread scratch an engine needs beyond :class:`.hierarchy_occlusion.Work` (Numba overload)."""
    raise NotImplementedError


@overload(engine_stamp, jit_options={"cache": True, "nogil": True})
def _engine_stamp(hier):
    if isinstance(hier, types.BaseNamedTuple) and hier.instance_class is LightBuffer:
        def impl(hier):
            return np.full(hier.tri.shape[0], -1, np.int64)  # "last examined by" marks
        return impl

    def impl(hier):
        return np.zeros(0, np.int64)
    return impl


#: pass codes of the ``passes`` output
PASS_INTERPOLATED = 0  #: not computed exactly: interpolated
PASS_ROW = 1           #: a sample every S pixels (or at a surface change) on a strip's first / last row
PASS_SEARCH = 2        #: found by binary search along a scanned row between samples of different state
PASS_BISECT = 3        #: a sample on the middle row of a strip whose bounding rows' orders differ
PASS_COLUMN = 4        #: found by binary search down a column between scanned rows
PASS_NAMES = ("interpolated", "row samples", "row search", "bisected rows", "column search")

STATE_LIT, STATE_PENUMBRA, STATE_UMBRA = 0, 1, 2

#: surface label of a pixel left out because no light of this light can reach it (see surface_labels)
SKIPPED = -3


@njit(cache=True, nogil=True)
def _state(o):
    if o <= 0.0:
        return STATE_LIT
    if o >= 1.0:
        return STATE_UMBRA
    return STATE_PENUMBRA


@njit(cache=True, nogil=True)
def _label(surface, occ):
    """(surface, state) as one integer; background (surface < 0) is -1."""
    if surface < 0:
        return -1
    return surface * 3 + _state(occ)


@njit(cache=True, nogil=True)
def _known(r, c, surface, passes):
    """A pixel's label is known: background (free) or computed exactly."""
    return surface[r, c] < 0 or passes[r, c] != 0


@njit(cache=True, nogil=True)
def _to_local(points, r, c, frame, out, i):
    """Pixel (r, c)'s world point in the light's coordinates, into ``out[i]``."""
    out[i, 0], out[i, 1], out[i, 2] = light_local(points[r, c, 0], points[r, c, 1], points[r, c, 2], frame)


@njit(cache=True, nogil=True, inline="always")
def _exact_run(n, hier, lux, tol, work):
    """Exact visibility of the first ``n`` points of ``work``'s point buffer (already light-local).

    ``work`` = (frame, scratch, counter, local (W, 3), rows (W, gy), stats (W, N_STATS), trace, stamp).
    One engine call walks the whole run: entering the engine costs about as
    much as a lit point's walk (it takes a reference to each of its arrays),
    so the row samples of a scanned row go in one call.
    """
    frame, scratch, counter, local, rows, stats, trace, stamp = work
    engine_points(hier, local, n, lux, tol, scratch, stamp, counter[0] + 1, rows, stats, trace)
    counter[0] += n
    for i in range(n):
        counter[1] += stats[i, STAT_TRIANGLES]  # candidate triangles examined, for the counters


@njit(cache=True, nogil=True, inline="always")
def _exact(points, r, c, hier, lux, tol, weights, weighted, total, work):
    """Exact occlusion of pixel (r, c) (see :func:`_exact_run` for ``work``).

    The pixel's world point is taken to light-local coordinates here, so
    only the pixels evaluated exactly pay for it.
    """
    _to_local(points, r, c, work[0], work[3], 0)
    _exact_run(1, hier, lux, tol, work)
    return rows_occlusion(work[4][0], lux.rows, weights, weighted, total)


@njit(parallel=True, cache=True, nogil=True)
def surface_labels(surface, normal, points, light_center, light_w, skip_unlit, out):
    """Labels the interpolation must not cross, for one light.

    Parameters
    ----------
    surface : (H, W) int32
        Surface id (< 0: nothing to compute).
    normal : (H, W, 3) float64
        Unit normals already turned toward the eye.
    points : (H, W, 3) float64
        Shaded points.
    light_center, light_w : (3,) float64
        The light's centre and light vector.
    skip_unlit : bool
        Mark -3 (not to be computed: unlit whatever the occlusion) the points
        on or behind the light's plane and those whose normal faces away from
        the light's centre — Phong shading gives them nothing from this light.
    out : (H, W) int32
        ``2 * surface + (normal faces the light centre)``; -1 where
        ``surface < 0``; -3 where skipped.
    """
    h, w = surface.shape
    for i in prange(h):
        for j in range(w):
            s = surface[i, j]
            if s < 0:
                out[i, j] = -1
                continue
            f = 0.0
            d = 0.0
            for c in range(3):
                f += normal[i, j, c] * (light_center[c] - points[i, j, c])
                d += light_w[c] * (points[i, j, c] - light_center[c])
            if skip_unlit and (f <= 0.0 or d <= 0.0):
                out[i, j] = SKIPPED
            else:
                out[i, j] = 2 * s + (1 if f > 0.0 else 0)


@njit(parallel=True, cache=True, nogil=True)
def distant_surface_labels(surface, normal, direction, skip_unlit, out):
    """Labels the interpolation must not cross, for one distant light (docs/design.md §14).

    :func:`surface_labels` for a light at infinity: there is no light plane to be behind, and a point
    faces the light when its normal faces the light's centre direction (the direction shading uses).

    Parameters
    ----------
    surface : (H, W) int32
        Surface id (< 0: nothing to compute).
    normal : (H, W, 3) float64
        Unit normals already turned toward the eye.
    direction : (3,) float64
        Unit direction toward the light (``-w``).
    skip_unlit : bool
        Mark -3 (not to be computed) the points whose normal faces away from ``direction`` (``n . s <= 0``):
        Phong shading gives them nothing from this light.
    out : (H, W) int32
        ``2 * surface + (normal faces the light)``; -1 where ``surface < 0``; -3 where skipped.
    """
    h, w = surface.shape
    for i in prange(h):
        for j in range(w):
            s = surface[i, j]
            if s < 0:
                out[i, j] = -1
                continue
            f = normal[i, j, 0] * direction[0] + normal[i, j, 1] * direction[1] + normal[i, j, 2] * direction[2]
            if skip_unlit and f <= 0.0:
                out[i, j] = SKIPPED
            else:
                out[i, j] = 2 * s + (1 if f > 0.0 else 0)


@njit(cache=True, nogil=True, inline="always")
def _scan_row(r, step, sample_pass, points, surface, hier, lux, tol, weights, weighted, total, work,
              occ, passes, stack):
    """Scan row ``r``: samples, binary search, interpolation along the row.  Returns evaluations."""
    w = surface.shape[1]
    n_eval = 0
    cols = np.empty(w, np.int64)  # the sampled columns, in order
    # 1. samples: every `step` pixels, the last pixel, both sides of every surface change, and where
    #    a surface boundary passes just above or below (contact shadows hug silhouettes)
    h = surface.shape[0]
    for c in range(w):
        sc = surface[r, c]
        mark = c % step == 0 or c == w - 1
        if c > 0 and sc != surface[r, c - 1]:
            mark = True
        if c + 1 < w and sc != surface[r, c + 1]:
            mark = True
        if (r > 0 and sc != surface[r - 1, c]) or (r + 1 < h and sc != surface[r + 1, c]):
            mark = True
        if not mark or surface[r, c] < 0:  # background: nothing to compute, its label is free
            continue
        _to_local(points, r, c, work[0], work[3], n_eval)
        cols[n_eval] = c
        n_eval += 1
    _exact_run(n_eval, hier, lux, tol, work)  # the row's samples in one run
    for i in range(n_eval):
        occ[r, cols[i]] = rows_occlusion(work[4][i], lux.rows, weights, weighted, total)
        passes[r, cols[i]] = sample_pass
    # 2. binary search between neighbouring samples of different state (same surface by construction)
    a = -1
    for c in range(w):
        if not _known(r, c, surface, passes):
            continue
        if a >= 0 and c - a > 1 and _label(surface[r, a], occ[r, a]) != _label(surface[r, c], occ[r, c]):
            top = 0
            stack[top, 0], stack[top, 1] = a, c
            top += 1
            while top > 0:
                top -= 1
                lo, hi = stack[top, 0], stack[top, 1]
                if hi - lo <= 1:
                    continue
                m = (lo + hi) // 2
                occ[r, m] = _exact(points, r, m, hier, lux, tol, weights, weighted, total, work)
                passes[r, m] = PASS_SEARCH
                n_eval += 1
                lab = _label(surface[r, m], occ[r, m])
                if lab != _label(surface[r, lo], occ[r, lo]):
                    stack[top, 0], stack[top, 1] = lo, m
                    top += 1
                if lab != _label(surface[r, hi], occ[r, hi]):
                    stack[top, 0], stack[top, 1] = m, hi
                    top += 1
        a = c
    # 3. linear interpolation between neighbouring samples (one surface between them, by construction)
    a = -1
    for c in range(w):
        if not _known(r, c, surface, passes):
            continue
        if a >= 0 and c - a > 1:
            for k in range(a + 1, c):
                f = (k - a) / (c - a)
                occ[r, k] = (1.0 - f) * occ[r, a] + f * occ[r, c]
        a = c
    return n_eval


@njit(cache=True, nogil=True, inline="always")
def _fill_column(c, ra, rb, points, surface, hier, lux, tol, weights, weighted, total, work, occ, passes, stack):
    """Fill column ``c`` strictly between scanned rows ``ra`` and ``rb``.

    Where the two ends differ in label, or a pixel between them lies on
    another surface, the middle pixel is computed exactly and each half is
    treated again (a binary search down the column); intervals whose ends
    agree and whose pixels all lie on the ends' surface are interpolated
    linearly.  Returns the number of exact evaluations.
    """
    n_eval = 0
    top = 0
    stack[top, 0], stack[top, 1] = ra, rb
    top += 1
    while top > 0:
        top -= 1
        lo, hi = stack[top, 0], stack[top, 1]
        if hi - lo <= 1:
            continue
        s = surface[lo, c]
        split = s != surface[hi, c] or _label(s, occ[lo, c]) != _label(surface[hi, c], occ[hi, c])
        if not split:
            for r in range(lo + 1, hi):
                if surface[r, c] != s:
                    split = True
                    break
        if not split:
            if s >= 0:
                for r in range(lo + 1, hi):
                    f = (r - lo) / (hi - lo)
                    occ[r, c] = (1.0 - f) * occ[lo, c] + f * occ[hi, c]
            continue
        m = (lo + hi) // 2
        if surface[m, c] >= 0:
            occ[m, c] = _exact(points, m, c, hier, lux, tol, weights, weighted, total, work)
            passes[m, c] = PASS_COLUMN
            n_eval += 1
        stack[top, 0], stack[top, 1] = lo, m
        top += 1
        stack[top, 0], stack[top, 1] = m, hi
        top += 1
    return n_eval


@njit(cache=True, nogil=True)
def _next_label(r, c, last, surface, occ, passes):
    """From column ``c`` of scanned row ``r``: the next known label differing from ``last``.

    Returns ``(label, next column)``; label -3 when the row is exhausted.
    """
    w = surface.shape[1]
    while c < w:
        if _known(r, c, surface, passes):
            lab = _label(surface[r, c], occ[r, c])
            c += 1
            if lab != last:
                return lab, c
        else:
            c += 1
    return -3, c


@njit(cache=True, nogil=True)
def _same_order(r0, r1, surface, occ, passes):
    """True when scanned rows r0 and r1 have the same order of (surface, state) transitions."""
    c0, c1 = 0, 0
    lab0, lab1 = -2, -2
    while True:
        lab0, c0 = _next_label(r0, c0, lab0, surface, occ, passes)
        lab1, c1 = _next_label(r1, c1, lab1, surface, occ, passes)
        if lab0 != lab1:
            return False
        if lab0 == -3:
            return True


@njit(cache=True, nogil=True)
def _scatter(k, n):
    """A permutation of 0..n-1 that spreads neighbouring k far apart.

    The parallel ranges (:func:`.parallel.for_ranges`) are contiguous blocks
    of tasks; strips near each other cost alike (a shadow spans several), so
    visiting them in a scattered order balances the threads.
    """
    if n <= 2:
        return k
    p = (n * 5) // 8 + 1
    while True:  # the first stride coprime with n
        a, b = p, n
        while b:
            a, b = b, a % b
        if a == 1:
            break
        p += 1
    return (k * p) % n


def adaptive_occlusion(points, frame, surface, step, hier, lux, tol, weights, weighted, occ, passes, evaluations,
                       row_first, row_last, first_row_done):
    """Occlusion of one light at the pixels of rows ``row_first .. row_last`` by adaptive strips of ``step`` rows.

    The whole image is one call with rows ``0 .. H-1``.  It may also be done
    in bands of whole strips, one call per band (``row_first`` a multiple of
    ``step``; ``row_last`` too, or ``H - 1``), with the same result: a band
    after the first shares its first row with the band before, computed
    there, and passes ``first_row_done=True`` to keep it.  (Row sampling
    looks at the rows above and below for surface changes, so the arrays are
    always the whole image.)

    Parameters
    ----------
    points : (H, W, 3) float64
        World position of each pixel's shaded point (scene units).
    frame : (4, 3) float64
        The light's centre and ``u, v, w`` axes (rows).
    surface : (H, W) int32
        Surface id of each pixel; < 0 where nothing is to be computed
        (background, or a surface that receives no shadows): occlusion 0.
    step : int
        ``S`` >= 1, the strip height and sample spacing in pixels.
    hier, lux, tol : Hierarchy or LightBuffer, Luxels, Tolerances
        The light, as for :func:`.hierarchy_occlusion.points_visibility`; with a
        :class:`.light_buffer.LightBuffer` as ``hier`` the paper's light buffer
        computes each exact value instead (a second specialisation, compiled
        when used).
    weights : (gy, gx) float64
    weighted : bool
    occ : (H, W) float64
        Output occlusion in [0, 1].
    passes : (H, W) int8
        Output: ``PASS_*`` code of each pixel computed exactly (0 =
        interpolated, and every pixel of ``surface < 0``).
    evaluations : (H, 2) int64
        Output per row: exact occlusion evaluations charged to it, and the
        candidate triangles those evaluations examined.
    row_first, row_last : int
        The band's first and last rows (inclusive).
    first_row_done : bool
        Row ``row_first`` is already computed (by the band before): keep it.

    One serial kernel (:func:`_adaptive_tasks`) runs in parallel over its
    independent tasks (:mod:`.parallel`), twice: first for the strips'
    bounding rows, then for their interiors.
    """
    first = row_first + 1 if first_row_done else row_first
    evaluations[first:row_last + 1] = 0
    passes[first:row_last + 1] = PASS_INTERPOLATED
    occ[first:row_last + 1] = 0.0
    n_bound = (row_last - row_first + step - 1) // step + 1  # rows first, first + S, ... and the last row
    for phase in (1, 2):
        for_ranges(_adaptive_tasks, n_bound if phase == 1 else n_bound - 1,
                   (phase, points, frame, surface, step, hier, lux, tol, weights, weighted, occ, passes, evaluations,
                    row_first, row_last, first_row_done))


@njit(cache=True, nogil=True)
def _adaptive_tasks(k0, k1, phase, points, frame, surface, step, hier, lux, tol, weights, weighted, occ, passes,
                    evaluations, row_first, row_last, first_row_done):
    """Tasks ``k0 .. k1 - 1`` of phase 1 (the strips' first and last rows, one task each) or 2 (each strip's
    interior) of :func:`adaptive_occlusion`.  Tasks are independent: each writes only its own rows."""
    h, w = surface.shape
    gy = lux.rows.shape[0]
    total = light_total(lux.rows, weights, weighted)
    n_bound = (row_last - row_first + step - 1) // step + 1  # rows first, first + S, ... and the last row
    # (each task's work tuple for _exact is built inline: built by a helper function it measured 25% slower)
    for kk in range(k0, k1):
        work = (frame, new_work(), np.zeros(2, np.int64), np.empty((w, 3)), np.empty((w, gy), np.uint64),
                np.empty((w, N_STATS), np.int64), no_trace(), engine_stamp(hier))
        stack = np.empty((64, 2), np.int64)
        if phase == 1:
            # the strips' first and last rows, independent of each other
            r = min(row_first + _scatter(np.int64(kk), n_bound) * step, row_last)
            if first_row_done and r == row_first:
                continue
            evaluations[r, 0] = _scan_row(r, step, PASS_ROW, points, surface, hier, lux, tol, weights, weighted,
                                          total, work, occ, passes, stack)
            evaluations[r, 1] = work[2][1]
            continue
        # each strip's interior, independent of the other strips
        r0 = row_first + _scatter(np.int64(kk), n_bound - 1) * step
        r1 = min(r0 + step, row_last)
        if r1 - r0 <= 1:
            continue
        scanned = np.zeros(r1 - r0 + 1, np.bool_)
        scanned[0] = True
        scanned[r1 - r0] = True
        # where the bounding rows' orders of transitions differ, scan the row halfway between
        if r1 - r0 > 2 and not _same_order(r0, r1, surface, occ, passes):
            m = (r0 + r1) // 2
            evaluations[m, 0] += _scan_row(m, step, PASS_BISECT, points, surface, hier, lux, tol, weights,
                                        weighted, total, work, occ, passes, stack)
            scanned[m - r0] = True
        # the remaining rows, column by column between the scanned rows around them
        above = r0
        for r in range(r0 + 1, r1 + 1):
            if not scanned[r - r0]:
                continue
            if r - above > 1:
                for c in range(w):
                    evaluations[above + 1, 0] += _fill_column(c, above, r, points, surface, hier, lux, tol,
                                                              weights, weighted, total, work, occ, passes, stack)
            above = r
        evaluations[r0 + 1, 1] += work[2][1]
