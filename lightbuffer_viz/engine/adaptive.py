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

from . import occlusion as lb_engine
from .light_buffer import LightBuffer
from .light_space import light_local
from .hierarchy_occlusion import N_STATS, STAT_TRIANGLES, hierarchy_visibility
from .occlusion import light_total, rows_occlusion
from .point_grid import PointGrid, grid_visibility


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
    c0, c1 = np.int64(0), np.int64(0)  # typed, not literal (a literal compiles _next_label once more)
    lab0, lab1 = np.int64(-2), np.int64(-2)
    while True:
        lab0, c0 = _next_label(r0, c0, lab0, surface, occ, passes)
        lab1, c1 = _next_label(r1, c1, lab1, surface, occ, passes)
        if lab0 != lab1:
            return False
        if lab0 == -3:
            return True


# ------------------------------------------------------------------------------------------- the strips
# Every strip of a band is planned in lockstep, a level at a time: each round lists the pixels of every row or
# strip that need an exact value, one engine call computes them all in parallel (the same kernels as a field's
# points: hierarchy_visibility, grid_visibility, lightbuffer_visibility), and the next round reads
# their labels.  A binary search splits an interval at its middle pixel and looks again at each half whose
# ends differ; which middles are computed depends only on the ends' labels, so searching every open interval
# a level at a time computes the same pixels as searching one interval at a time, and each pixel gets the
# same value.  No compiled function here calls the engine: each that did linked the whole walk into its own
# code, and the render's driver took 15-19 s of a first run's compilation (docs/design.md §9).

#: columns of a list of pixels to compute (``pix``): row, column, the row its evaluation is charged to and
#: the row its candidate triangles are charged to (``evaluations[:, 0]`` and ``[:, 1]``)
PIX_ROW, PIX_COL, PIX_EVAL, PIX_CAND = range(4)
#: columns of a list of intervals (``iv``): its ends ``lo`` and ``hi`` (columns of a row, or rows of a
#: column), the row or column it lies on, and the rows its evaluations and candidates are charged to
IV_LO, IV_HI, IV_LINE, IV_EVAL, IV_CAND = range(5)


@njit(cache=True, nogil=True)
def _row_sample(r, c, surface, step):
    """Pixel (r, c) is one of row r's samples: every ``step`` pixels, the last pixel, both sides of every
    surface change, and where a surface boundary passes just above or below (contact shadows hug
    silhouettes); never background, whose label is free."""
    h, w = surface.shape
    sc = surface[r, c]
    if sc < 0:
        return False
    mark = c % step == 0 or c == w - 1
    if c > 0 and sc != surface[r, c - 1]:
        mark = True
    if c + 1 < w and sc != surface[r, c + 1]:
        mark = True
    if (r > 0 and sc != surface[r - 1, c]) or (r + 1 < h and sc != surface[r + 1, c]):
        mark = True
    return mark


@njit(cache=True, nogil=True)
def _rows_samples(rows, cand, surface, step):
    """The samples of each row ``rows[k]`` (its candidates charged to ``cand[k]``): (n, 4) int64 ``pix``."""
    w = surface.shape[1]
    n = 0
    for k in range(rows.shape[0]):
        for c in range(w):
            n += _row_sample(rows[k], c, surface, step)
    pix = np.empty((n, 4), np.int64)
    n = 0
    for k in range(rows.shape[0]):
        r = rows[k]
        for c in range(w):
            if _row_sample(r, c, surface, step):
                pix[n, PIX_ROW], pix[n, PIX_COL], pix[n, PIX_EVAL], pix[n, PIX_CAND] = r, c, r, cand[k]
                n += 1
    return pix


@njit(cache=True, nogil=True)
def _rows_intervals(rows, cand, surface, occ, passes):
    """Each row's intervals between neighbouring known pixels of different label: (n, 5) int64 ``iv``."""
    w = surface.shape[1]
    iv = np.empty((rows.shape[0] * w, 5), np.int64)
    n = 0
    for k in range(rows.shape[0]):
        r = rows[k]
        a = -1
        for c in range(w):
            if not _known(r, c, surface, passes):
                continue
            if a >= 0 and c - a > 1 and _label(surface[r, a], occ[r, a]) != _label(surface[r, c], occ[r, c]):
                iv[n, IV_LO], iv[n, IV_HI], iv[n, IV_LINE], iv[n, IV_EVAL], iv[n, IV_CAND] = a, c, r, r, cand[k]
                n += 1
            a = c
    return iv[:n].copy()


@njit(cache=True, nogil=True)
def _row_middles(iv):
    """The middle pixel of each row interval longer than one pixel: ``pix``."""
    pix = np.empty((iv.shape[0], 4), np.int64)
    n = 0
    for k in range(iv.shape[0]):
        lo, hi = iv[k, IV_LO], iv[k, IV_HI]
        if hi - lo > 1:
            pix[n, PIX_ROW], pix[n, PIX_COL] = iv[k, IV_LINE], (lo + hi) // 2
            pix[n, PIX_EVAL], pix[n, PIX_CAND] = iv[k, IV_EVAL], iv[k, IV_CAND]
            n += 1
    return pix[:n].copy()


@njit(cache=True, nogil=True)
def _row_halves(iv, surface, occ):
    """Once the middles of the row intervals ``iv`` are known: the halves whose ends differ in label."""
    nxt = np.empty((2 * iv.shape[0], 5), np.int64)
    n = 0
    for k in range(iv.shape[0]):
        lo, hi, r = iv[k, IV_LO], iv[k, IV_HI], iv[k, IV_LINE]
        if hi - lo <= 1:
            continue
        m = (lo + hi) // 2
        lab = _label(surface[r, m], occ[r, m])
        if lab != _label(surface[r, lo], occ[r, lo]):
            nxt[n] = iv[k]
            nxt[n, IV_HI] = m
            n += 1
        if lab != _label(surface[r, hi], occ[r, hi]):
            nxt[n] = iv[k]
            nxt[n, IV_LO] = m
            n += 1
    return nxt[:n].copy()


@njit(cache=True, nogil=True)
def _interpolate_rows(rows, surface, occ, passes):
    """Linear interpolation along each row between neighbouring known pixels (one surface between them)."""
    w = surface.shape[1]
    for k in range(rows.shape[0]):
        r = rows[k]
        a = -1
        for c in range(w):
            if not _known(r, c, surface, passes):
                continue
            if a >= 0 and c - a > 1:
                for j in range(a + 1, c):
                    f = (j - a) / (c - a)
                    occ[r, j] = (1.0 - f) * occ[r, a] + f * occ[r, c]
            a = c


@njit(cache=True, nogil=True)
def _bisecting_rows(r0s, r1s, surface, occ, passes):
    """Per strip ``r0s[k] .. r1s[k]``: the row halfway between, where the bounding rows' orders of transitions
    differ (and the strip has a row between them and its ends), else -1."""
    ms = np.full(r0s.shape[0], -1, np.int64)
    for k in range(r0s.shape[0]):
        r0, r1 = r0s[k], r1s[k]
        if r1 - r0 > 2 and not _same_order(r0, r1, surface, occ, passes):
            ms[k] = (r0 + r1) // 2
    return ms


@njit(cache=True, nogil=True)
def _column_intervals(r0s, r1s, ms, w):
    """Every column's intervals between consecutive scanned rows of each strip (its ends and, where
    bisected, its middle row), charged to the row below the upper one; candidates to the strip's second row."""
    iv = np.empty((2 * w * r0s.shape[0], 5), np.int64)
    n = 0
    for k in range(r0s.shape[0]):
        r0, r1, m = r0s[k], r1s[k], ms[k]
        bounds = (r0, m, r1) if m >= 0 else (r0, r1, r1)
        for j in range(2):
            lo, hi = bounds[j], bounds[j + 1]
            if hi - lo > 1:
                for c in range(w):
                    iv[n, IV_LO], iv[n, IV_HI], iv[n, IV_LINE], iv[n, IV_EVAL], iv[n, IV_CAND] = \
                        lo, hi, c, lo + 1, r0 + 1
                    n += 1
    return iv[:n].copy()


@njit(cache=True, nogil=True)
def _column_round(iv, surface, occ):
    """One level of the column search over the intervals ``iv``: ``(pix, next intervals)``.

    An interval whose ends agree in label and whose pixels all lie on the ends' surface is interpolated
    linearly; any other is split at its middle row, which is listed to be computed (unless it is background),
    and both halves go to the next level.
    """
    pix = np.empty((iv.shape[0], 4), np.int64)
    nxt = np.empty((2 * iv.shape[0], 5), np.int64)
    n_pix = 0
    n_nxt = 0
    for k in range(iv.shape[0]):
        lo, hi, c = iv[k, IV_LO], iv[k, IV_HI], iv[k, IV_LINE]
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
            pix[n_pix, PIX_ROW], pix[n_pix, PIX_COL] = m, c
            pix[n_pix, PIX_EVAL], pix[n_pix, PIX_CAND] = iv[k, IV_EVAL], iv[k, IV_CAND]
            n_pix += 1
        nxt[n_nxt] = iv[k]
        nxt[n_nxt, IV_HI] = m
        nxt[n_nxt + 1] = iv[k]
        nxt[n_nxt + 1, IV_LO] = m
        n_nxt += 2
    return pix[:n_pix].copy(), nxt[:n_nxt].copy()


@njit(cache=True, nogil=True)
def _gather_local(points, pix, frame):
    """(n, 3) float64: the world points of the pixels ``pix`` in the light's coordinates."""
    out = np.empty((pix.shape[0], 3))
    for i in range(pix.shape[0]):
        _to_local(points, pix[i, PIX_ROW], pix[i, PIX_COL], frame, out, i)
    return out


@njit(cache=True, nogil=True)
def _store(pix, rows, stats, code, lux_rows, weights, weighted, total, occ, passes, evaluations):
    """The pixels' occlusion from their visible bits, their pass ``code``, and their counters."""
    for i in range(pix.shape[0]):
        r, c = pix[i, PIX_ROW], pix[i, PIX_COL]
        occ[r, c] = rows_occlusion(rows[i], lux_rows, weights, weighted, total)
        passes[r, c] = code
        evaluations[pix[i, PIX_EVAL], 0] += 1
        evaluations[pix[i, PIX_CAND], 1] += stats[i, STAT_TRIANGLES]


def _engine_rows(hier, local, lux, tol):
    """Visible bits and counters of light-local points by the engine ``hier`` is the structure of, in parallel.

    Returns ``(rows (n, gy) uint64, stats (n, k) int64)``; column ``STAT_TRIANGLES`` of ``stats`` counts the
    candidate triangles each point examined, for every engine.
    """
    n = local.shape[0]
    rows = np.empty((n, lux.rows.shape[0]), np.uint64)
    if isinstance(hier, LightBuffer):
        stats = np.empty((n, 3), np.int64)
        lb_engine.lightbuffer_visibility(local, hier.kernel_tuple,
                                         (lux.rows, lux.samples, lux.lattice, lux.clip, lux.half, lux.grid),
                                         tuple(tol), rows, stats)
        return rows, stats
    stats = np.empty((n, N_STATS), np.int64)
    if isinstance(hier, PointGrid):
        grid_visibility(local, hier, rows, stats, np.zeros((0, 3)))
    else:
        hierarchy_visibility(local, hier, lux, tol, rows, stats)
    return rows, stats


#: pixels per engine call of a round (a round of an S = 1 render holds every pixel: in pieces, its points, bits
#: and counters stay a few MB)
ROUND_CHUNK = 65_536


def _evaluate(pix, code, points, frame, hier, lux, tol, weights, weighted, total, occ, passes, evaluations):
    """Exact occlusion of the pixels ``pix`` (see ``PIX_*``) through the engine, with pass ``code``."""
    for s in range(0, len(pix), ROUND_CHUNK):
        part = pix[s:s + ROUND_CHUNK]
        rows, stats = _engine_rows(hier, _gather_local(points, part, frame), lux, tol)
        _store(part, rows, stats, code, lux.rows, weights, weighted, total, occ, passes, evaluations)


def _scan_rows(rows, cand, code, points, frame, surface, step, hier, lux, tol, weights, weighted, total, occ, passes,
               evaluations):
    """Scan the rows ``rows`` (candidates charged to ``cand``): samples, binary searches, interpolation."""
    if len(rows) == 0:
        return
    args = (points, frame, hier, lux, tol, weights, weighted, total, occ, passes, evaluations)
    _evaluate(_rows_samples(rows, cand, surface, step), code, *args)
    iv = _rows_intervals(rows, cand, surface, occ, passes)
    while len(iv):
        _evaluate(_row_middles(iv), PASS_SEARCH, *args)
        iv = _row_halves(iv, surface, occ)
    _interpolate_rows(rows, surface, occ, passes)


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
    hier, lux, tol : Hierarchy, PointGrid or LightBuffer, Luxels, Tolerances
        The light, as for :func:`.hierarchy_occlusion.points_visibility`; a
        :class:`.point_grid.PointGrid` (a one-luxel light) or a
        :class:`.light_buffer.LightBuffer` (the paper's light buffer) as
        ``hier`` computes each exact value by that engine instead.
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

    First the strips' bounding rows, then (reading them) every strip's bisecting row where its bounding rows'
    orders of transitions differ, then every strip's column searches; each a level at a time (see above).
    """
    first = row_first + 1 if first_row_done else row_first
    evaluations[first:row_last + 1] = 0
    passes[first:row_last + 1] = PASS_INTERPOLATED
    occ[first:row_last + 1] = 0.0
    w = surface.shape[1]
    total = light_total(lux.rows, weights, weighted)
    scan = (points, frame, surface, step, hier, lux, tol, weights, weighted, total, occ, passes, evaluations)
    # 1. the strips' first and last rows: rows first, first + S, ... and the last row
    bound = np.minimum(np.arange(row_first, row_last + step, step, dtype=np.int64), row_last)
    bound = np.unique(bound)
    todo = bound[bound != row_first] if first_row_done else bound
    _scan_rows(todo, todo, PASS_ROW, *scan)
    # 2. each strip's interior, reading its bounding rows
    r0s, r1s = bound[:-1], bound[1:]
    keep = r1s - r0s > 1
    r0s, r1s = np.ascontiguousarray(r0s[keep]), np.ascontiguousarray(r1s[keep])
    ms = _bisecting_rows(r0s, r1s, surface, occ, passes)
    bis = ms >= 0
    _scan_rows(np.ascontiguousarray(ms[bis]), np.ascontiguousarray(r0s[bis] + 1), PASS_BISECT, *scan)
    iv = _column_intervals(r0s, r1s, ms, w)
    args = (points, frame, hier, lux, tol, weights, weighted, total, occ, passes, evaluations)
    while len(iv):
        pix, iv = _column_round(iv, surface, occ)
        _evaluate(pix, PASS_COLUMN, *args)
