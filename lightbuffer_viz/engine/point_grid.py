"""A point light's direction grid: the triangles that can hide the light, found per direction (docs/design.md §9).

A light of one luxel (a point light, or the one-segment variant a render
uses for a light smaller than a pixel) has its sample ``L = (s_a, s_b, 0)``
on the light plane, so a point ``p = (a, b, d)`` in front of the plane
(``d > 0``) is lit iff the segment from ``p`` to ``L`` crosses no triangle.
Every point of that segment projects from ``L`` to the same place of the
plane one unit in front of it, ``q = ((a - s_a) / d, (b - s_b) / d)``, so
only a triangle whose projection contains ``q`` can cross it.  This is the light buffer of Haines and
Greenberg (1986), which Fossum and Fussell generalised to area lights: a
grid over the plane ``d = 1`` lists, per cell, the triangles whose
projection's bounding box meets the cell, and a query tests only its cell's
triangles, with the reference's own segment test (:mod:`.reference`, as
:func:`.hierarchy_occlusion._segments_cross` computes it), so the answer is
the reference's predicate.

Why it is exact:

* A triangle with every vertex at ``d > near`` projects (perspective from
  the origin, one side of it) onto the convex hull of its vertices'
  projections, so a triangle that crosses the segment has ``q`` inside its
  projected box.  Boxes are padded by a relative slack and the cell of
  ``q`` is found by the same floor as the boxes' cells, so rounding can only
  add candidates.
* A triangle with a vertex at ``d <= near`` but one in front (it reaches
  the light plane) is listed in ``always``, tested for every point (as are
  the few triangles whose box covers much of the grid).
  Triangles wholly behind the light plane cannot meet a segment whose
  points all have ``0 < d <= d_p``.
* The grid covers a window of the plane; a ``q`` outside it is clamped to
  the border cell, and every box is clamped the same way, so a box that
  contains ``q`` still meets the clamped cell (clamping is monotone on each
  axis).  The window only decides how fine the cells are, never the answer.
* An ``always`` triangle is skipped for a point on the luxel's side of its
  plane by more than the segment test's rounding margin (:func:`_same_side`):
  then that test cannot find a crossing.
* A triangle of a convex solid wholly in front of the light plane is left out
  when the luxel lies strictly on the solid's side of its plane
  (:func:`convex_back_faces`): a segment that meets the solid leaves it,
  toward the luxel, through a face with the luxel strictly on its other side.

Queries run in the points' order, or along a Morton curve where the first
points test several triangles each (:func:`grid_visibility`); the order
never changes an answer.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .hierarchy import _cross
from .hierarchy_occlusion import TASK, in_order
from .light_space import light_local
from .parallel import for_ranges

#: cells per listed triangle the grid aims at (finer: fewer candidates per query, more entries)
CELLS_PER_TRIANGLE = 2.0
#: the grid's largest side in cells
MAX_CELLS = 4096
#: share of the projected triangles' centres left out of the window at each side (outliers near the horizon)
WINDOW_QUANTILE = 0.002
#: most list entries per triangle: the cells coarsen until the lists fit
ITEMS_PER_TRIANGLE = 24.0
#: a triangle whose box covers more than this share of the cells is tested for every point instead
BIG_SHARE = 1.0 / 16.0
#: at most this many such triangles
MAX_ALWAYS = 32

#: points queried in their own order first; if they test this many triangles each on average, the rest are
#: queried along a Morton curve (see :func:`grid_visibility`)
PROBE_POINTS = 4096
REORDER_TESTED = 3.0

_NO_CELLS = np.zeros(0, np.int64)
_NO_RECORD = np.zeros(0, np.int64)


class PointGrid(NamedTuple):
    """The direction grid of one point light (see the module docstring).

    Attributes
    ----------
    tri : (T, 9) float64
        Light-local ``v0, v1 - v0, v2 - v0`` of each triangle (scene units), in the reference's order of
        operations.
    tri_index : (T,) int64
        Index of each triangle in the caster array it was built from.
    d_min : (T,) float64
        Each triangle's least light-local depth: it cannot hide a point nearer the light plane.
    window : (4,) float64
        ``a0, b0, 1 / cell width, 1 / cell height`` on the plane ``d = 1``.
    shape : (2,) int64
        Cells ``gx, gy``.
    offsets : (gx * gy + 1,) int64
        Start of each cell's run in ``items`` (row-major, ``cell = iy * gx + ix``).
    items : (K,) int32
        Triangles per cell, each run in increasing index order.
    always : (M,) int32
        Triangles tested for every point: those that reach the light plane,
        and the few whose box covers much of the grid (a ground plane).
    always_side : (M, 7) float64
        Per ``always`` triangle: its unit normal (3) and offset, the luxel's
        signed distance from its plane, its condition ``κ = |e1| |e2| / |e1 × e2|``
        (``inf`` for a degenerate one) and the luxel's ``|s_a| + |s_b|``: a
        point on the luxel's side by more than the rounding margin
        (:func:`_same_side`) skips its segment test.
    sample : (2,) float64
        The luxel's light-plane position ``s_a, s_b``.
    luxel : (2,) int64
        Its row ``j`` and bit ``i`` in the luxel bit rows.
    """

    tri: np.ndarray
    tri_index: np.ndarray
    d_min: np.ndarray
    window: np.ndarray
    shape: np.ndarray
    offsets: np.ndarray
    items: np.ndarray
    always: np.ndarray
    always_side: np.ndarray
    sample: np.ndarray
    luxel: np.ndarray

    @property
    def nbytes(self):
        return int(sum(a.nbytes for a in self))


def build_point_grid(tris_local, tri_index, sample, luxel, slack, near, skip=None):
    """The direction grid of the light-local triangles ``tris_local`` (T, 3, 3) float64 for the luxel at
    light-plane position ``sample`` (2,), bit ``luxel = (j, i)`` of the luxel rows; ``skip`` (T,) bool, if
    given, marks triangles no segment needs (:func:`convex_back_faces`).

    ``near`` is the depth (scene units) below which a triangle counts as
    reaching the light plane; ``slack`` the relative padding of the boxes.
    Degenerate triangles may be left in: the segment test never counts them.

    The cells start at ``CELLS_PER_TRIANGLE`` per triangle and coarsen until
    the lists hold at most ``ITEMS_PER_TRIANGLE`` entries per triangle (long
    slivers, such as walls seen from above, cross many small cells).  The few
    triangles whose box covers more than ``BIG_SHARE`` of the grid (a ground
    plane) go to ``always`` instead of into nearly every cell.
    """
    sample = np.array(sample, np.float64).reshape(2)
    t = np.ascontiguousarray(tris_local, np.float64)
    idx = np.asarray(tri_index, np.int64)
    keep = _in_front(t)  # wholly behind the light plane: never in the way
    if skip is not None:
        keep &= ~np.asarray(skip, np.bool_)
    if not keep.all():  # (copies only when some are dropped: a million triangles cost 0.1 s each copy)
        t, idx = np.ascontiguousarray(t[keep]), idx[keep]
    tri, d_min, q, lo, hi = _prepare(t, sample, near, slack)
    reaching = d_min <= near
    far = np.flatnonzero(~reaching).astype(np.int32)
    if len(far) < len(t):
        q, lo, hi = q[far], lo[far], hi[far]
    if len(far):
        centre = 0.5 * (lo + hi)
        w0 = np.quantile(centre, WINDOW_QUANTILE, axis=0)
        w1 = np.quantile(centre, 1.0 - WINDOW_QUANTILE, axis=0)
    else:
        w0, w1 = np.zeros(2), np.ones(2)
    ext = np.maximum(w1 - w0, 1e-12 * (np.abs(w0) + np.abs(w1) + 1.0))
    n_cells = max(1.0, CELLS_PER_TRIANGLE * len(far))
    budget = ITEMS_PER_TRIANGLE * max(1, len(far))
    while True:
        nx = int(np.clip(np.ceil(np.sqrt(n_cells * ext[0] / ext[1])), 1, MAX_CELLS))
        ny = int(np.clip(np.ceil(n_cells / nx), 1, MAX_CELLS))
        window = np.array([w0[0], w0[1], nx / ext[0], ny / ext[1]])
        gx, gy = nx + 2, ny + 2  # and the outer ring
        shape = np.array([gx, gy], np.int64)
        area = _box_areas(lo, hi, window, shape)
        big = area > BIG_SHARE * gx * gy
        if big.sum() > MAX_ALWAYS:  # keep the always-tested list short: only the largest
            big &= area >= np.sort(area)[-MAX_ALWAYS]
            big &= np.cumsum(big) <= MAX_ALWAYS
        per_tri = np.zeros(len(far) + 1, np.int64)  # entries of triangle k at [k + 1], counted in parallel
        take = ~big
        for_ranges(_raster, len(far), (q, lo, hi, slack, window, shape, take, per_tri, _NO_CELLS), min_size=4096)
        total = int(per_tri.sum())
        if total <= budget or nx * ny == 1:
            break
        # entries beyond one per triangle grow like 1 / cell side (slivers cross cells along their length)
        base = float(take.sum())
        n_cells *= float(np.clip(0.9 * (budget - base) / max(1.0, total - base), 0.05, 0.95)) ** 2
    np.cumsum(per_tri, out=per_tri)
    cells = np.empty(total, np.int64)
    if total:  # (an empty ``cells`` would mean "count" to _raster)
        for_ranges(_raster, len(far), (q, lo, hi, slack, window, shape, take, per_tri, cells), min_size=4096)
    offsets, items = _bucket(per_tri, cells, far, gx * gy)
    always = np.sort(np.concatenate([np.flatnonzero(reaching), far[big]])).astype(np.int32)
    return PointGrid(tri, idx, d_min, window, shape, offsets, items, always, _sides(tri, always, sample), sample,
                     np.array(luxel, np.int64).reshape(2))


def convex_back_faces(solids, frame, sample, tol):
    """(F,) bool: the caster faces a point light's segments never need to be tested against.

    ``solids`` is what :func:`.hierarchy.convex_solid_faces` returns for the
    casters.  The faces marked are those of a convex solid wholly in front of
    the light plane (of the light ``frame``, :class:`.light_space.LightFrame`)
    whose plane has the luxel at light-plane position ``sample`` (2,) more than
    ``tol`` (scene units) on the solid's side.  Why: the luxel is outside
    such a solid ``K``; where a segment from any point to the luxel meets
    ``K``, its last point ``x`` in ``K`` lies on a face whose plane has the
    luxel strictly on its outer side (``K`` is the intersection of its faces'
    inner half-spaces, and the segment leaves ``K`` at ``x``), and that face
    is kept; a segment that only grazes ``K`` there is a tie.
    """
    face_solid, vert, corner, hull_offsets, hull_verts = solids
    out = np.zeros(len(face_solid), np.bool_)
    if len(hull_verts):
        sample = np.asarray(sample, np.float64).reshape(2)
        luxel = np.asarray(frame.center + sample[0] * frame.u + sample[1] * frame.v, np.float64)
        _convex_back_faces(vert, corner, face_solid, hull_offsets, hull_verts, luxel,
                           np.asarray(frame.center, np.float64), np.asarray(frame.w, np.float64), float(tol), out)
    return out


@njit(cache=True, nogil=True)
def _convex_back_faces(vert, corner, face_solid, hull_offsets, hull_verts, luxel, center, w, tol, out):
    """Mark in ``out`` the faces of :func:`convex_back_faces` (world ``vert``, ``corner`` (F, 3))."""
    n_solid = hull_offsets.shape[0] - 1
    centroid = np.zeros((n_solid, 3))
    ahead = np.zeros(n_solid, np.bool_)
    for s in range(n_solid):
        k0, k1 = hull_offsets[s], hull_offsets[s + 1]
        if k1 == k0:
            continue
        ahead[s] = True
        for q in range(k0, k1):
            v = hull_verts[q]
            if not ((vert[v, 0] - center[0]) * w[0] + (vert[v, 1] - center[1]) * w[1]
                    + (vert[v, 2] - center[2]) * w[2] > 0.0):
                ahead[s] = False
            for c in range(3):
                centroid[s, c] += vert[v, c] / (k1 - k0)
    for t in range(face_solid.shape[0]):
        s = face_solid[t]
        if s < 0 or not ahead[s]:
            continue
        a = corner[t, 0]
        nx, ny, nz = _cross(vert, corner, t)
        length = np.sqrt(nx * nx + ny * ny + nz * nz)
        if not length > 0.0:
            continue
        inner = (nx * (centroid[s, 0] - vert[a, 0]) + ny * (centroid[s, 1] - vert[a, 1])
                 + nz * (centroid[s, 2] - vert[a, 2]))
        h = (nx * (luxel[0] - vert[a, 0]) + ny * (luxel[1] - vert[a, 1]) + nz * (luxel[2] - vert[a, 2])) / length
        if (inner > 0.0 and h > tol) or (inner < 0.0 and h < -tol):
            out[t] = True


@njit(cache=True, nogil=True)
def _sides(tri, always, sample):
    """(M, 7) float64 ``always_side`` of the records ``tri`` (T, 9) for the luxel at ``(s_a, s_b, 0)``."""
    out = np.empty((always.shape[0], 7))
    for m in range(always.shape[0]):
        t = always[m]
        e1a, e1b, e1d, e2a, e2b, e2d = tri[t, 3], tri[t, 4], tri[t, 5], tri[t, 6], tri[t, 7], tri[t, 8]
        na, nb, nd = e1b * e2d - e1d * e2b, e1d * e2a - e1a * e2d, e1a * e2b - e1b * e2a
        length = np.sqrt(na * na + nb * nb + nd * nd)
        l1 = np.sqrt(e1a * e1a + e1b * e1b + e1d * e1d)
        l2 = np.sqrt(e2a * e2a + e2b * e2b + e2d * e2d)
        if not length > 0.0:
            out[m, :] = 0.0
            out[m, 5] = np.inf  # (a margin of inf: never skipped)
            continue
        na, nb, nd = na / length, nb / length, nd / length
        o = na * tri[t, 0] + nb * tri[t, 1] + nd * tri[t, 2]
        out[m, 0], out[m, 1], out[m, 2], out[m, 3] = na, nb, nd, o
        out[m, 4] = na * sample[0] + nb * sample[1] - o
        out[m, 5] = l1 * l2 / length
        out[m, 6] = abs(sample[0]) + abs(sample[1])
    return out


@njit(cache=True, nogil=True)
def _same_side(side, m, tri, t, pa, pb, dp):
    """Whether the light-local point and the luxel lie on the same side of ``always`` triangle ``m``'s
    (record ``t``'s) plane, each farther from it than the margin within which the segment test's
    rounding could still report a crossing: then that test returns False, and is skipped.

    In exact arithmetic the segment test's parameter is ``s = σ_p / (σ_p - σ_L)`` with ``σ`` the signed
    distances (times ``|e1 × e2|``), outside ``(0, 1)`` when they have one sign.  Its rounding error
    is below a few units of ``2^-52`` of ``κ (|p - v0| + |L - p|)`` in distance units, ``κ`` the
    triangle's condition; the margin is ``1e-12 κ`` times a bound of those lengths, four orders of
    magnitude above it.
    """
    sl = side[m, 4]
    sp = side[m, 0] * pa + side[m, 1] * pb + side[m, 2] * dp - side[m, 3]
    size = 2.0 * (abs(pa) + abs(pb) + abs(dp)) + abs(tri[t, 0]) + abs(tri[t, 1]) + abs(tri[t, 2]) + side[m, 6]
    margin = 1e-12 * side[m, 5] * size
    return (sp > margin and sl > margin) or (sp < -margin and sl < -margin)


@njit(cache=True, nogil=True)
def _in_front(t):
    """(T,) bool: some vertex of triangle k is in front of the light plane (d > 0)."""
    out = np.empty(t.shape[0], np.bool_)
    for k in range(t.shape[0]):
        out[k] = t[k, 0, 2] > 0.0 or t[k, 1, 2] > 0.0 or t[k, 2, 2] > 0.0
    return out


@njit(cache=True, nogil=True)
def _prepare(t, sample, near, slack):
    """Per triangle of (T, 3, 3) ``t``: its record (T, 9), least depth (T,), and where its depth exceeds
    ``near`` its projection from the luxel (T, 3, 2) and padded box ``lo, hi`` (T, 2) each."""
    n = t.shape[0]
    tri = np.empty((n, 9))
    d_min = np.empty(n)
    q = np.zeros((n, 3, 2))
    lo = np.zeros((n, 2))
    hi = np.zeros((n, 2))
    for k in range(n):
        for c in range(3):
            tri[k, c] = t[k, 0, c]
            tri[k, 3 + c] = t[k, 1, c] - t[k, 0, c]
            tri[k, 6 + c] = t[k, 2, c] - t[k, 0, c]
        d_min[k] = min(t[k, 0, 2], t[k, 1, 2], t[k, 2, 2])
        if d_min[k] <= near:
            continue
        for e in range(2):
            a, b = np.inf, -np.inf
            for m in range(3):
                x = (t[k, m, e] - sample[e]) / t[k, m, 2]
                q[k, m, e] = x
                a, b = min(a, x), max(b, x)
            pad = slack * (abs(a) + abs(b) + 1.0)
            lo[k, e], hi[k, e] = a - pad, b + pad
    return tri, d_min, q, lo, hi


@njit(cache=True, nogil=True)
def _box_areas(lo, hi, window, shape):
    """(T,) int64 cells of each padded box (clamped to the grid and its outer ring)."""
    out = np.empty(lo.shape[0], np.int64)
    for k in range(lo.shape[0]):
        nx = _cell(hi[k, 0], window[0], window[2], shape[0]) - _cell(lo[k, 0], window[0], window[2], shape[0]) + 1
        ny = _cell(hi[k, 1], window[1], window[3], shape[1]) - _cell(lo[k, 1], window[1], window[3], shape[1]) + 1
        out[k] = nx * ny
    return out


@njit(cache=True, nogil=True)
def _cell(x, origin, inv, g):
    """Cell index along one axis of plane coordinate ``x``: ``1 .. g - 2`` inside the window, ``0`` and
    ``g - 1`` the outer ring (everything before / after it; NaN counts as before)."""
    c = (x - origin) * inv
    if not c >= 0.0:  # also NaN
        return 0
    if c >= g - 2:
        return g - 1
    return int(c) + 1


@njit(cache=True, nogil=True)
def _raster(k0, k1, q, lo, hi, slack, window, shape, take, offsets, cells):
    """The cells projected triangles ``k0 .. k1 - 1`` (those with ``take[k]``) meet: count them into
    ``offsets[k + 1]`` (``cells`` empty), or write them to ``cells[offsets[k] ..]`` (a parallel range:
    each triangle writes only its own entries).

    Per row of cells in its padded box, the triangle's x-extent over that
    row's strip (its vertices inside the strip and its edges' crossings of
    the strip's two lines, padded like the box), so a long sliver seen
    slantwise lists the cells along it, not its whole box.  Rows of the
    outer ring take the whole box row.

    q : (T, 3, 2) float64 projected vertices; lo, hi : (T, 2) padded boxes.
    """
    gx, gy = shape[0], shape[1]
    listing = cells.shape[0] > 0
    y_cell = 1.0 / window[3]
    for k in range(k0, k1):
        n = 0
        if not take[k]:
            if not listing:
                offsets[k + 1] = 0
            continue
        ix0 = _cell(lo[k, 0], window[0], window[2], gx)
        ix1 = _cell(hi[k, 0], window[0], window[2], gx)
        iy0 = _cell(lo[k, 1], window[1], window[3], gy)
        iy1 = _cell(hi[k, 1], window[1], window[3], gy)
        for iy in range(iy0, iy1 + 1):
            a0, a1 = ix0, ix1
            if iy0 < iy1 and 0 < iy < gy - 1 and 0 < ix0 and ix1 < gx - 1:
                # the strip of this row, padded as the boxes are
                y0 = window[1] + (iy - 1) * y_cell
                y1 = y0 + y_cell
                pad = slack * (abs(y0) + abs(y1) + 1.0)
                y0 -= pad
                y1 += pad
                xmin, xmax = np.inf, -np.inf
                for e in range(3):
                    xa, ya = q[k, e, 0], q[k, e, 1]
                    xb, yb = q[k, (e + 1) % 3, 0], q[k, (e + 1) % 3, 1]
                    if y0 <= ya <= y1:
                        xmin, xmax = min(xmin, xa), max(xmax, xa)
                    for yl in (y0, y1):
                        if (ya - yl) * (yb - yl) < 0.0:
                            x = xa + (xb - xa) * ((yl - ya) / (yb - ya))
                            xmin, xmax = min(xmin, x), max(xmax, x)
                if xmin <= xmax:
                    px = slack * (abs(xmin) + abs(xmax) + 1.0) + 1e-6 / window[2]
                    a0 = max(ix0, _cell(xmin - px, window[0], window[2], gx))
                    a1 = min(ix1, _cell(xmax + px, window[0], window[2], gx))
            if listing:
                for ix in range(a0, a1 + 1):
                    cells[offsets[k] + n] = iy * gx + ix
                    n += 1
            elif a1 >= a0:
                n += a1 - a0 + 1
        if not listing:
            offsets[k + 1] = n


@njit(cache=True, nogil=True)
def _bucket(offsets, cells, which, n_cells):
    """Per cell, the triangles whose entries name it, in increasing triangle order: (cell offsets, items)."""
    starts = np.zeros(n_cells + 1, np.int64)
    for m in range(cells.shape[0]):
        starts[cells[m] + 1] += 1
    for c in range(n_cells):
        starts[c + 1] += starts[c]
    cursor = starts[:-1].copy()
    items = np.empty(cells.shape[0], np.int32)
    for k in range(offsets.shape[0] - 1):
        for m in range(offsets[k], offsets[k + 1]):
            c = cells[m]
            items[cursor[c]] = which[k]
            cursor[c] += 1
    return starts, items


@njit(cache=True, nogil=True)
def _crosses(tri, t, pa, pb, dp, sa_, sb_):
    """The reference's segment test of triangle ``t`` against the segment from ``(pa, pb, dp)`` to the
    luxel ``(sa_, sb_, 0)``: Möller–Trumbore on ``p + s (L - p)``, crossing for ``s`` in (0, 1), the
    closed triangle, no crossing when parallel — operation for operation as
    :func:`.hierarchy_occlusion._segments_cross` computes it."""
    e1a, e1b, e1d = tri[t, 3], tri[t, 4], tri[t, 5]
    e2a, e2b, e2d = tri[t, 6], tri[t, 7], tri[t, 8]
    da, db, dd = sa_ - pa, sb_ - pb, -dp
    ha, hb, hd = db * e2d - dd * e2b, dd * e2a - da * e2d, da * e2b - db * e2a
    det = e1a * ha + e1b * hb + e1d * hd
    if det == 0.0:
        return False
    inv = 1.0 / det
    sa, sb, sd = pa - tri[t, 0], pb - tri[t, 1], dp - tri[t, 2]
    u = (sa * ha + sb * hb + sd * hd) * inv
    if u < 0.0 or u > 1.0:
        return False
    qa, qb, qd = sb * e1d - sd * e1b, sd * e1a - sa * e1d, sa * e1b - sb * e1a
    v = (da * qa + db * qb + dd * qd) * inv
    if v < 0.0 or u + v > 1.0:
        return False
    s = (e2a * qa + e2b * qb + e2d * qd) * inv
    return s > 0.0 and s < 1.0


def grid_visibility(points, g, out_rows, out_stats, frame):
    """:func:`grid_points_visibility` of every point, in parallel (:func:`.parallel.for_ranges`).

    The first ``PROBE_POINTS`` are queried in their own order.  Where they
    test ``REORDER_TESTED`` triangles or more each on average, the rest are
    taken along a Morton curve (:func:`.hierarchy_occlusion.in_order`), so
    that queries one after another read the same cells and triangles: a
    grid whose triangles do not fit in cache and whose points test several
    of them (a terrain receiving its own shadows, a city) is then bound by
    its memory reads, which the order makes few (measured on 100,000
    random points over 3×10^5 triangles, one thread: the terrain 67 → 25 ms,
    the city 84 → 48 ms, for about 4.5 ms of sorting, gathering and
    scattering; the sphere, testing 1.9 triangles a point, 10.9 → 7.8 ms:
    less than the sorting costs).  The order never changes a result.

    Parameters are as :func:`grid_points_visibility`'s (without ``n0, n1`` and ``record``).
    """
    n = points.shape[0]
    probe = min(n, PROBE_POINTS)
    for_ranges(grid_points_visibility, probe, (points, g, out_rows, out_stats, _NO_RECORD, frame), min_size=TASK)
    if probe == n:
        return
    reorder = bool(out_stats[:probe, 1].mean() >= REORDER_TESTED)
    in_order(_grid_range, points[probe:], out_rows[probe:], out_stats[probe:], (g, frame), min_size=TASK,
             reorder=reorder)


def _grid_range(n0, n1, points, g, frame, out_rows, out_stats):
    """:func:`grid_points_visibility` of points ``n0 .. n1 - 1`` (one range of :func:`grid_visibility`)."""
    grid_points_visibility(n0, n1, points, g, out_rows, out_stats, _NO_RECORD, frame)


@njit(cache=True, nogil=True)
def grid_points_visibility(n0, n1, points, g, out_rows, out_stats, record, frame):
    """Visibility of the point light from points ``n0 .. n1 - 1``.

    Parameters
    ----------
    points : (N, 3) float64
        Light-local ``(a, b, d)`` (scene units), or world points when ``frame`` is given.
    g : PointGrid
    out_rows : (N, gy) uint64
        Output: the luxel's bit where the light is visible, 0 where not (and where ``d <= 0``).
    out_stats : (N, 6) int64
        Output, as the hierarchy's counters: column 1 (triangles examined) and 5 (segment tests) are the
        triangles tested; the others 0.
    record : (C,) int64
        With ``C > 0`` (one point only): the triangles tested, in order, then ``-1``; the one that hid
        the light, if any, is the last tested.
    frame : (4, 3) float64
        Empty (0, 3): ``points`` are light-local.  Else the light's centre
        and ``u, v, w`` (rows), and ``points`` are world points, taken to
        light-local coordinates here by :func:`.light_space.light_local`, as
        :func:`.light_space.to_light` does (one pass over the points less).
    """
    tri, d_min, window, shape = g.tri, g.d_min, g.window, g.shape
    offsets, items, always, always_side = g.offsets, g.items, g.always, g.always_side
    gx, gy = shape[0], shape[1]
    s_a, s_b = g.sample[0], g.sample[1]
    lj, bit = g.luxel[0], np.uint64(1) << np.uint64(g.luxel[1])
    recording = record.shape[0] > 0
    world = frame.shape[0] == 4
    for n in range(n0, n1):
        pa, pb, dp = points[n, 0], points[n, 1], points[n, 2]
        if world:
            pa, pb, dp = light_local(pa, pb, dp, frame)
        for k in range(out_stats.shape[1]):
            out_stats[n, k] = 0
        for j in range(out_rows.shape[1]):
            out_rows[n, j] = 0
        if not dp > 0.0:
            continue
        tested = 0
        hidden = False
        # (the two loops below are written out: one helper returning (hidden, tested) measured 2.4x slower)
        for m in range(always.shape[0]):
            t = always[m]
            if _same_side(always_side, m, tri, t, pa, pb, dp):
                continue
            tested += 1
            if recording and tested < record.shape[0]:
                record[tested - 1] = t
            if _crosses(tri, t, pa, pb, dp, s_a, s_b):
                hidden = True
                break
        if not hidden:
            inv = 1.0 / dp
            ix = _cell((pa - s_a) * inv, window[0], window[2], gx)
            iy = _cell((pb - s_b) * inv, window[1], window[3], gy)
            c = iy * gx + ix
            for m in range(offsets[c], offsets[c + 1]):
                t = items[m]
                if d_min[t] > dp:  # wholly deeper than the point: behind it as seen from the light
                    continue
                tested += 1
                if recording and tested < record.shape[0]:
                    record[tested - 1] = t
                if _crosses(tri, t, pa, pb, dp, s_a, s_b):
                    hidden = True
                    break
        if recording:
            record[min(tested, record.shape[0] - 1)] = -1
        if not hidden:
            out_rows[n, lj] = bit
        out_stats[n, 1] = tested
        out_stats[n, 5] = tested
