"""Nonzero-rule fill of a cluster's projected boundary into luxel bit rows (docs/design.md §9).

A cluster's boundary is a set of directed edges (a 1-cycle: every vertex has
as many edges in as out).  Seen from the shaded point ``p`` every vertex at
depth ``0 < d < d_p`` lands on the light plane at ``((a d_p - a_p d) / (d_p - d),
(b d_p - b_p d) / (d_p - d))``.  A luxel is covered iff the winding number of
the projected cycle around it is nonzero.

Per luxel row the winding number is a prefix sum: an edge crossing the row's
centre line at ``x`` upward adds ``+1`` to every luxel right of ``x``,
downward ``-1`` (half-open in ``y``, so an edge chain through a vertex on the
line is counted once).  Each edge adds one entry to a difference array;
one pass over the touched rows turns the sums into masks.  Cost: one
projection per edge end plus the rows an edge spans; edges that cross no
luxel row (most, on a fine mesh) cost one division: the build orders a
cluster's boundary in chains, so an edge's start is the end just projected.
"""

import numpy as np
from numba import njit

from .bits import ONE

#: skip runs of boundary edges whose image crosses no luxel row (speed only)
CHUNK_SKIP = True


@njit(cache=True, nogil=True)
def fill_grid(vert, edges, e0, e1, chunk_box, chunk, pa, pb, dp, lattice, gx, gy, rows, wind):
    """Clear the bits of cell-centre luxels with a nonzero winding number of edges ``e0:e1``.

    Parameters
    ----------
    vert : (V, 3) float64
        Light-local vertices (scene units); every one used has ``0 < d < dp``.
    edges : (E, 2) int32
        Directed edges (vertex indices).
    chunk_box : (C, 6) float32
        Light-local box of each run of ``chunk`` consecutive edges: a run
        whose box's image spans no luxel row centre adds no crossing and is
        skipped (the image of ``(b, d)`` is monotone in ``d``, so the box's
        extreme images are at known corners).
    pa, pb, dp : float
        Light-local point.
    lattice : (4,) float64
        ``(x0, y0, dx, dy)`` of the luxel grid.
    rows : (gy,) uint64
        Visible bits, updated in place.
    wind : (gy, gx + 1) int32
        Scratch, all zero on entry and on return.

    Returns
    -------
    (bool, bool)
        Every luxel is now hidden; some luxel visible before was hidden.
    """
    x0, y0 = lattice[0], lattice[1]
    idx, idy = 1.0 / lattice[2], 1.0 / lattice[3]
    jlo, jhi = gy, -1
    prev, db, ib, yb = -1, 0.0, 0.0, 0.0  # the vertex last projected, its depth, 1 / (dp - d) and row coordinate
    for c in range(e0 // chunk, (e1 - 1) // chunk + 1 if e1 > e0 else e0 // chunk):
        c0, c1 = max(e0, c * chunk), min(e1, (c + 1) * chunk)
        d0, d1 = float(chunk_box[c, 4]), float(chunk_box[c, 5])
        if CHUNK_SKIP and d0 > 0.0 and d1 < dp:
            b0, b1 = float(chunk_box[c, 2]), float(chunk_box[c, 3])
            i_near, i_far = 1.0 / (dp - d0), 1.0 / (dp - d1)
            q0 = (b0 * dp - pb * d0) * i_near if b0 >= pb else (b0 * dp - pb * d1) * i_far
            q1 = (b1 * dp - pb * d1) * i_far if b1 >= pb else (b1 * dp - pb * d0) * i_near
            y_lo = (q0 - y0) * idy - 0.5 - 1e-7
            y_hi = (q1 - y0) * idy - 0.5 + 1e-7
            # no row centre j with y_lo <= j <= y_hi inside the grid: no crossing in this run
            if np.ceil(y_lo) > np.floor(y_hi) or y_hi < 0.0 or y_lo > gy - 1.0:
                continue
            # every crossing at or right of the last luxel column adds to no luxel (the edge loop below skips it)
            a0 = float(chunk_box[c, 0])
            xq = (a0 * dp - pa * d0) * i_near if a0 >= pa else (a0 * dp - pa * d1) * i_far
            if (xq - x0) * idx - 0.5 - 1e-7 >= gx - 1.0:
                continue
        for e in range(c0, c1):
            va, vb = edges[e, 0], edges[e, 1]
            # row-index coordinates (y - y0) / dy - 0.5 of the two projected ends; a chained edge starts where
            # the one before ended (hierarchy._chain), whose end is already projected (the same arithmetic)
            if va == prev:
                da, ia, ya = db, ib, yb
            else:
                da = vert[va, 2]
                ia = 1.0 / (dp - da)
                ya = ((vert[va, 1] * dp - pb * da) * ia - y0) * idy - 0.5
            db = vert[vb, 2]
            ib = 1.0 / (dp - db)
            yb = ((vert[vb, 1] * dp - pb * db) * ib - y0) * idy - 0.5
            prev = vb
            # rows j with lo <= j < hi, that is ceil(lo) <= j < ceil(hi) (none when ya == yb), inside the grid
            lo, hi = np.ceil(min(ya, yb)), np.ceil(max(ya, yb))
            if not (lo != hi and hi > 0.0 and lo <= gy - 1.0):  # (written so that a NaN skips the edge)
                continue
            j0 = 0 if lo < 0.0 else int(lo)
            j1 = gy - 1 if hi > gy else int(hi) - 1
            xa = ((vert[va, 0] * dp - pa * da) * ia - x0) * idx - 0.5
            xb = ((vert[vb, 0] * dp - pa * db) * ib - x0) * idx - 0.5
            sign = 1 if yb > ya else -1
            slope = (xb - xa) / (yb - ya)
            for j in range(j0, j1 + 1):
                x = xa + (j - ya) * slope
                # luxels i > x are right of the crossing
                if x >= gx - 1.0:
                    continue
                k = 0 if x < 0.0 else int(np.floor(x)) + 1
                wind[j, k] += sign
            jlo = min(jlo, j0)
            jhi = max(jhi, j1)
    changed = np.bool_(False)  # typed, not literal (a literal compiles _outcome once more)
    for j in range(jlo, jhi + 1):
        acc = 0
        mask = np.uint64(0)
        for i in range(gx):
            acc += wind[j, i]
            wind[j, i] = 0
            if acc != 0:
                mask |= ONE << np.uint64(i)
        wind[j, gx] = 0
        if rows[j] & mask:
            changed = True
            rows[j] &= ~mask
    return _outcome(rows, changed)


@njit(cache=True, nogil=True)
def fill_samples(vert, edges, e0, e1, pa, pb, dp, samples, lattice, gy, rows, wind):
    """:func:`fill_grid` for arbitrary (jittered) samples ``(gy, gx, 2)``, each inside its cell.

    ``wind`` is (gy, gx + 1) int32 scratch (zero on entry and return): the
    winding number of each sample, accumulated edge by edge over the samples
    of the rows whose cell band the edge spans.
    """
    y0, dy = lattice[1], lattice[3]
    gx = samples.shape[1]
    jlo, jhi = gy, -1
    prev, db, ib, yb = -1, 0.0, 0.0, 0.0  # as in fill_grid: the end of a chained edge is projected once
    for e in range(e0, e1):
        va, vb = edges[e, 0], edges[e, 1]
        if va == prev:
            da, ia, ya = db, ib, yb
        else:
            da = vert[va, 2]
            ia = 1.0 / (dp - da)
            ya = (vert[va, 1] * dp - pb * da) * ia
        db = vert[vb, 2]
        ib = 1.0 / (dp - db)
        yb = (vert[vb, 1] * dp - pb * db) * ib
        prev = vb
        if ya == yb:
            continue
        lo, hi = min(ya, yb), max(ya, yb)
        j0 = max(int(np.floor(min(max((lo - y0) / dy, -2.0), gy + 2.0))) - 1, 0)
        j1 = min(int(np.floor(min(max((hi - y0) / dy, -2.0), gy + 2.0))) + 1, gy - 1)
        if j0 > j1:
            continue
        xa = (vert[va, 0] * dp - pa * da) * ia
        xb = (vert[vb, 0] * dp - pa * db) * ib
        sign = 1 if yb > ya else -1
        slope = (xb - xa) / (yb - ya)
        for j in range(j0, j1 + 1):
            for i in range(gx):
                sy = samples[j, i, 1]
                if (ya <= sy) != (yb <= sy):
                    if xa + (sy - ya) * slope < samples[j, i, 0]:
                        wind[j, i] += sign
        jlo = min(jlo, j0)
        jhi = max(jhi, j1)
    changed = np.bool_(False)  # typed, not literal (a literal compiles _outcome once more)
    for j in range(jlo, jhi + 1):
        mask = np.uint64(0)
        for i in range(gx):
            if wind[j, i] != 0:
                mask |= ONE << np.uint64(i)
            wind[j, i] = 0
        if rows[j] & mask:
            changed = True
            rows[j] &= ~mask
    return _outcome(rows, changed)


@njit(cache=True, nogil=True)
def _outcome(rows, changed):
    """(every luxel now hidden, some luxel was hidden by this fill)."""
    if not changed:
        return False, False
    for j in range(rows.shape[0]):
        if rows[j] != 0:
            return False, True
    return True, True
