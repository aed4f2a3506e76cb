"""Exact occlusion through the cluster hierarchy: the engine's default (docs/design.md §9).

For each point ``p`` (light-local ``(a_p, b_p, d_p)``) the hierarchy
(:mod:`.hierarchy`) is walked depth-first from the root, nearer-to-the-point
child first, with the point's visible luxel bits in hand:

1. **Depth.**  A node wholly at ``d >= d_p`` cannot cut a segment from ``p``
   to the light.
2. **Footprint (coverage culling).**  A node wholly in front of ``p``
   projects from ``p`` onto the light plane inside the rectangle spanned by
   its box corners' images (the image of ``(a, d)`` is linear in ``a`` and
   monotone in ``d``).  If no luxel still visible lies in that rectangle the
   node cannot change the result.  A node reaching ``p``'s depth plane is
   tested against the four side planes through ``p`` and the luxels'
   rectangle instead.
3. **Cluster fill.**  A cluster node wholly between the light plane and
   ``p``'s depth plane whose normal cone and bounding sphere prove that ``p``
   is strictly on one side of every triangle is filled as one polygon: its
   boundary's winding number (:mod:`.winding`).
4. Otherwise a node is opened; a leaf's triangles are culled by their plane
   (``p`` and the whole light on one side), projected with homogeneous
   clipping (:mod:`.project`) and scan-converted (:mod:`.scan_convert`),
   as in the light-buffer engine.

The walk ends as soon as every luxel is hidden.  Every test only decides
*what* is examined, with the slack of ``config.BOUND_SLACK``: the result is
the same for every tree shape.
"""

from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .bits import popcount, span_mask
from .project import FRONT, MAX_POLY, project_from_point
from .scan_convert import polygon_area, scan_convert_grid, scan_convert_samples
from .winding import fill_grid, fill_samples

#: points handled by one parallel task (each task owns its scratch arrays)
TASK = 64

#: depth of the traversal stack (the tree's depth is bounded by 64 Morton bits + lopsided splits)
STACK = 512

#: columns of the per-point counters
STAT_NODES, STAT_TRIANGLES, STAT_SCANNED, STAT_CLUSTERS, STAT_EDGES = range(5)
N_STATS = 5

#: what the walk did with a node (``Trace.nodes[:, 1]``)
NODE_BEHIND = 0     #: wholly at or behind the point's depth plane
NODE_OUTSIDE = 1    #: its footprint misses the light (or a side plane separates it)
NODE_HIDDEN = 2     #: its footprint holds only luxels already hidden
NODE_FILLED = 3     #: filled as one cluster by its boundary's winding number
NODE_OPENED = 4     #: split into its children
NODE_LEAF = 5       #: a leaf: its triangles examined one by one
NODE_OUTCOMES = ("behind the point", "outside the light", "only hidden luxels", "filled as a cluster",
                 "opened", "leaf: triangles examined")


class Tolerances(NamedTuple):
    """Scalars the kernels need (scene units or relative, see :mod:`lightbuffer_viz.config`).

    ``min_area`` is ``MIN_PROJECTED_AREA`` already multiplied by the light's clip-rectangle area.
    """

    scale: float
    slack: float
    near: float
    min_area: float


class Work(NamedTuple):
    """Per-thread scratch arrays of one walk (see :func:`new_work`)."""

    buf: np.ndarray      # (6, MAX_POLY) float64: clipping
    px: np.ndarray       # (MAX_POLY,) float64: projected polygon
    py: np.ndarray       # (MAX_POLY,) float64
    spans: np.ndarray    # (2, 64) float64: scan conversion spans
    wind: np.ndarray     # (64, 65) int32: winding numbers, zero between uses
    stack: np.ndarray    # (STACK,) int64: nodes to visit


class Trace(NamedTuple):
    """What one walk did (:meth:`lightbuffer_viz.ShadowSetup.explain`); empty arrays record nothing.

    ``nodes`` (K, 2) int64 node and outcome (``NODE_*``); ``candidates`` /
    ``scanned`` / ``covering`` (C,) int64 record indices of the leaf
    triangles examined / projected and scan-converted / hiding a luxel still
    visible then; ``polygons`` (C, MAX_POLY, 2) and ``sizes`` (C,) the
    projections of ``scanned``; ``clusters`` (K,) int64 nodes filled and
    ``cluster_hid`` (K,) int64 1 where that fill hid a luxel still visible;
    ``counts`` (5,) int64 the numbers recorded in each of ``nodes``,
    ``candidates``, ``scanned``, ``covering``, ``clusters``.
    """

    nodes: np.ndarray
    candidates: np.ndarray
    scanned: np.ndarray
    covering: np.ndarray
    polygons: np.ndarray
    sizes: np.ndarray
    clusters: np.ndarray
    cluster_hid: np.ndarray
    counts: np.ndarray


@njit(cache=True, nogil=True)
def new_work():
    """Fresh scratch for one thread."""
    return Work(np.empty((6, MAX_POLY)), np.empty(MAX_POLY), np.empty(MAX_POLY), np.empty((2, 64)),
                np.zeros((64, 65), np.int32), np.empty(STACK, np.int64))


@njit(cache=True, nogil=True)
def no_trace():
    """The empty trace: :func:`point_visibility` records nothing (the fast path)."""
    z = np.zeros(0, np.int64)
    return Trace(np.zeros((0, 2), np.int64), z, z, z, np.zeros((0, MAX_POLY, 2)), z, z, z, z)


def new_trace(n_nodes, n_tri):
    """A trace with room for every node and triangle of a hierarchy."""
    return Trace(np.zeros((n_nodes, 2), np.int64), np.zeros(n_tri, np.int64), np.zeros(n_tri, np.int64),
                 np.zeros(n_tri, np.int64), np.zeros((n_tri, MAX_POLY, 2)), np.zeros(n_tri, np.int64),
                 np.zeros(n_nodes, np.int64), np.zeros(n_nodes, np.int64), np.zeros(5, np.int64))


@njit(cache=True, nogil=True)
def _record_node(trace, node, outcome):
    c = trace.counts
    if c.shape[0] > 0 and c[0] < trace.nodes.shape[0]:
        trace.nodes[c[0], 0] = node
        trace.nodes[c[0], 1] = outcome
        c[0] += 1


@njit(cache=True, nogil=True)
def _image(a, d, pa, dp):
    """Light-plane coordinate of light-local ``(a, d)`` seen from the point (``d < dp``)."""
    return (a * dp - pa * d) / (dp - d)


@njit(cache=True, nogil=True)
def _footprint_cells(lo, hi, origin, step, g, grid, pad):
    """Index range of luxels (cell centres for a grid, whole cells otherwise) meeting ``[lo, hi]``."""
    lo -= pad
    hi += pad
    if grid:
        i0 = int(np.ceil(min(max((lo - origin) / step - 0.5, -1.0), g + 1.0)))
        i1 = int(np.floor(min(max((hi - origin) / step - 0.5, -1.0), g + 1.0)))
    else:
        i0 = int(np.floor(min(max((lo - origin) / step, -1.0), g + 1.0)))
        i1 = int(np.floor(min(max((hi - origin) / step, -1.0), g + 1.0)))
    return max(i0, 0), min(i1, g - 1)


@njit(cache=True, nogil=True)
def _facing(h, node, pa, pb, dp, tol):
    """+1 (-1) when the point is provably strictly in front of (behind) every triangle of ``node``, else 0.

    With the normal cone (axis ``n``, half-angle ``α``) and the sphere around
    the node's box (centre ``c``, radius ``r``), ``v = p - c`` at angle ``θ``
    from ``n``: every triangle's ``n_t · (p - x) >= |v| cos(θ + α) - r`` and
    ``<= |v| cos(θ - α) + r``.
    """
    bx = h.box
    ca, sa = h.cone[node, 3], h.cone[node, 4]
    cx = 0.5 * (bx[node, 0] + bx[node, 1])
    cy = 0.5 * (bx[node, 2] + bx[node, 3])
    cz = 0.5 * (bx[node, 4] + bx[node, 5])
    ex, ey, ez = bx[node, 1] - cx, bx[node, 3] - cy, bx[node, 5] - cz
    r = np.sqrt(ex * ex + ey * ey + ez * ez)
    vx, vy, vz = pa - cx, pb - cy, dp - cz
    length = np.sqrt(vx * vx + vy * vy + vz * vz)
    if not length > r:
        return 0
    ct = (h.cone[node, 0] * vx + h.cone[node, 1] * vy + h.cone[node, 2] * vz) / length
    ct = min(max(ct, -1.0), 1.0)
    st = np.sqrt(max(0.0, 1.0 - ct * ct))
    margin = (r + tol.slack * tol.scale) / length + 1e-12
    if ct * ca - st * sa > margin:
        return 1
    if -(ct * ca + st * sa) > margin:
        return -1
    return 0


@njit(cache=True, nogil=True)
def point_visibility(pa, pb, dp, h, lux, tol, work, rows, stats, trace):
    """Visible luxel bits of one point through the hierarchy (the walk above).

    Parameters
    ----------
    pa, pb, dp : float
        Light-local point (scene units).
    h : Hierarchy
        The light's cluster hierarchy (:class:`.hierarchy.Hierarchy`).
    lux : Luxels
        The light's luxels (:class:`.luxels.Luxels`).
    tol : Tolerances
    work : Work
        This thread's scratch (:func:`new_work`).
    rows : (gy,) uint64
        Output: visible bits.  A point with ``dp <= 0`` (on or behind the
        light plane) sees nothing.
    stats : (N_STATS,) int64
        Output: nodes visited, leaf triangles examined, triangles
        scan-converted, clusters filled, boundary edges filled.
    trace : Trace
        What the walk did (:func:`no_trace` records nothing).
    """
    rows_mask, lattice, clip = lux.rows, lux.lattice, lux.clip
    gy = rows_mask.shape[0]
    gx = lux.samples.shape[1]
    grid = lux.grid
    tri = h.tri
    bx = h.box
    tracing = trace.counts.shape[0] > 0
    for s in range(stats.shape[0]):
        stats[s] = 0
    if not dp > 0.0:
        for j in range(gy):
            rows[j] = 0
        return
    for j in range(gy):
        rows[j] = rows_mask[j]
    if tri.shape[0] == 0:
        return
    slack, scale = tol.slack, tol.scale
    cull_tol = slack * scale
    front = dp * (1.0 - FRONT)
    x0, y0, dx, dy = lattice[0], lattice[1], lattice[2], lattice[3]
    pad_x = slack * (abs(clip[1] - clip[0]) + scale)
    pad_y = slack * (abs(clip[3] - clip[2]) + scale)
    cx0, cx1, cy0, cy1 = clip[0], clip[1], clip[2], clip[3]
    plane_tol = slack * scale * dp * 4.0
    stack = work.stack
    top = 0
    stack[0] = 0
    while top >= 0:
        node = stack[top]
        top -= 1
        stats[STAT_NODES] += 1
        a0, a1, b0, b1, d0, d1 = bx[node, 0], bx[node, 1], bx[node, 2], bx[node, 3], bx[node, 4], bx[node, 5]
        if d0 >= dp:
            if tracing:
                _record_node(trace, node, NODE_BEHIND)
            continue
        if d1 < front:
            # footprint of the box's part in front of the light plane
            e0 = max(d0, 0.0)
            qa0 = min(_image(a0, e0, pa, dp), _image(a0, d1, pa, dp))
            qa1 = max(_image(a1, e0, pa, dp), _image(a1, d1, pa, dp))
            qb0 = min(_image(b0, e0, pb, dp), _image(b0, d1, pb, dp))
            qb1 = max(_image(b1, e0, pb, dp), _image(b1, d1, pb, dp))
            i0, i1 = _footprint_cells(qa0, qa1, x0, dx, gx, grid, pad_x)
            j0, j1 = _footprint_cells(qb0, qb1, y0, dy, gy, grid, pad_y)
            if i0 > i1 or j0 > j1:
                if tracing:
                    _record_node(trace, node, NODE_OUTSIDE)
                continue
            m = span_mask(i0, i1)
            live = False
            for j in range(j0, j1 + 1):
                if rows[j] & m:
                    live = True
                    break
            if not live:
                if tracing:
                    _record_node(trace, node, NODE_HIDDEN)
                continue
        else:
            # side planes through p and the luxels' rectangle: f(a, d) >= 0 inside
            if (max(a1 * dp + d0 * (cx0 - pa), a1 * dp + d1 * (cx0 - pa)) - cx0 * dp < -plane_tol
                    or cx1 * dp - min(a0 * dp + d0 * (cx1 - pa), a0 * dp + d1 * (cx1 - pa)) < -plane_tol
                    or max(b1 * dp + d0 * (cy0 - pb), b1 * dp + d1 * (cy0 - pb)) - cy0 * dp < -plane_tol
                    or cy1 * dp - min(b0 * dp + d0 * (cy1 - pb), b0 * dp + d1 * (cy1 - pb)) < -plane_tol):
                if tracing:
                    _record_node(trace, node, NODE_OUTSIDE)
                continue
        # a cluster wholly between the light and the point's depth plane, facing the point one way
        if h.cone[node, 3] >= -1.0 and d0 > 0.0 and d1 < front and _facing(h, node, pa, pb, dp, tol) != 0:
            e_0, e_1 = h.edge_offsets[node], h.edge_offsets[node + 1]
            stats[STAT_CLUSTERS] += 1
            stats[STAT_EDGES] += e_1 - e_0
            if grid:
                hidden, hid = fill_grid(h.vert, h.edges, e_0, e_1, pa, pb, dp, lattice, gx, gy, rows, work.wind)
            else:
                hidden, hid = fill_samples(h.vert, h.edges, e_0, e_1, pa, pb, dp, lux.samples, lattice, gy, rows,
                                           work.wind)
            if tracing:
                _record_node(trace, node, NODE_FILLED)
                c = trace.counts
                if c[4] < trace.clusters.shape[0]:
                    trace.clusters[c[4]] = node
                    trace.cluster_hid[c[4]] = 1 if hid else 0
                    c[4] += 1
            if hidden:
                return
            continue
        left, right = h.child[node, 0], h.child[node, 1]
        if left >= 0:
            if tracing:
                _record_node(trace, node, NODE_OPENED)
            # the child reaching nearer the point goes on top: its footprint is larger
            if bx[left, 5] >= bx[right, 5]:
                left, right = right, left
            if top + 2 >= STACK:
                raise RuntimeError("cluster hierarchy deeper than the traversal stack")
            stack[top + 1] = left
            stack[top + 2] = right
            top += 2
            continue
        if tracing:
            _record_node(trace, node, NODE_LEAF)
        for t in range(h.span[node, 0], h.span[node, 1]):
            stats[STAT_TRIANGLES] += 1
            if tracing and trace.counts[1] < trace.candidates.shape[0]:
                trace.candidates[trace.counts[1]] = t
                trace.counts[1] += 1
            # plane-side culling: the point and the whole light rectangle strictly on one side
            sp = tri[t, 9] * pa + tri[t, 10] * pb + tri[t, 11] * dp - tri[t, 12]
            if (sp > cull_tol and tri[t, 13] > cull_tol) or (sp < -cull_tol and tri[t, 14] < -cull_tol):
                continue
            m = project_from_point(tri, t, pa, pb, dp, clip, tol.near, work.buf, work.px, work.py)
            if m < 3 or abs(polygon_area(work.px, work.py, m)) <= tol.min_area:
                continue
            stats[STAT_SCANNED] += 1
            before = 0
            if tracing:
                for j in range(gy):
                    before += popcount(rows[j])
                c = trace.counts
                if c[2] < trace.scanned.shape[0]:
                    trace.scanned[c[2]] = t
                    trace.sizes[c[2]] = m
                    for v in range(m):
                        trace.polygons[c[2], v, 0] = work.px[v]
                        trace.polygons[c[2], v, 1] = work.py[v]
                    c[2] += 1
            if grid:
                hidden = scan_convert_grid(work.px, work.py, m, lattice, gx, gy, rows, work.spans)
            else:
                hidden = scan_convert_samples(work.px, work.py, m, lux.samples, lattice, gy, rows)
            if tracing:
                after = 0
                for j in range(gy):
                    after += popcount(rows[j])
                c = trace.counts
                if after < before and c[3] < trace.covering.shape[0]:
                    trace.covering[c[3]] = t
                    c[3] += 1
            if hidden:
                return


@njit(parallel=True, cache=True, nogil=True)
def hierarchy_visibility(points, h, lux, tol, out_rows, out_stats):
    """Visible luxel bit rows of every point, in parallel over points.

    Parameters
    ----------
    points : (N, 3) float64
        Light-local ``(a, b, d)`` of the points (scene units).
    h, lux, tol :
        As in :func:`point_visibility`.
    out_rows : (N, gy) uint64
        Output: visible bits per point.
    out_stats : (N, N_STATS) int64
        Output: the counters of :func:`point_visibility` per point.
    """
    n_pts = points.shape[0]
    n_tasks = (n_pts + TASK - 1) // TASK
    for task in prange(n_tasks):
        work = new_work()
        trace = no_trace()
        for n in range(task * TASK, min((task + 1) * TASK, n_pts)):
            point_visibility(points[n, 0], points[n, 1], points[n, 2], h, lux, tol, work, out_rows[n],
                             out_stats[n], trace)


@njit(cache=True, nogil=True)
def trace_visibility(point, h, lux, tol, rows, stats, trace):
    """:func:`point_visibility` of one light-local point with a trace, for explanations."""
    point_visibility(point[0], point[1], point[2], h, lux, tol, new_work(), rows, stats, trace)
