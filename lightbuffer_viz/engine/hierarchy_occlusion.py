"""Exact occlusion through the cluster hierarchy: the engine's default (docs/design.md §9).

For each point ``p`` (light-local ``(a_p, b_p, d_p)``) the hierarchy
(:mod:`.hierarchy`) is walked depth-first from the root, nearer-to-the-point
child first, with the point's visible luxel bits in hand:

1. **Depth.**  A node wholly at ``d >= d_p`` cannot cut a segment from ``p``
   to the light.
2. **Frustum and footprint (coverage culling).**  A node whose world box
   lies outside one of the planes through ``p`` and the sides of the
   luxels' rectangle is skipped.  A node wholly in front of ``p`` projects
   from ``p`` onto the light plane inside the rectangle spanned by its box
   corners' images (the image of ``(a, d)`` is linear in ``a`` and monotone
   in ``d``); if no luxel still visible lies there the node cannot change
   the result.  A node reaching ``p``'s depth plane is tested against the
   same side planes in light-local form instead.  Once at most
   ``RAY_TEST`` luxels are visible, their segments against the node's world
   box replace both tests (and clusters are opened rather than filled).
3. **Cluster fill.**  A cluster node wholly between the light plane and
   ``p``'s depth plane whose normal cone and bounding sphere prove that ``p``
   is strictly on one side of every triangle is filled as one polygon: its
   boundary's winding number (:mod:`.winding`).
4. Otherwise a node is opened; a leaf's triangles are culled by their plane
   (``p`` and the whole light on one side; on a closed solid whose box
   ``p`` lies outside, also ``p`` strictly behind the plane: back-face
   culling, exact by the solid's winding number), then projected with homogeneous
   clipping (:mod:`.project`) and scan-converted (:mod:`.scan_convert`), as
   in the light-buffer engine — or, while the segments decide or when the
   leaf's footprint holds at most ``LEAF_RAYS`` visible luxels, tested
   against those luxels' segments as the reference tests them.

The walk ends as soon as every luxel is hidden.  Every test only decides
*what* is examined, with the slack of ``config.BOUND_SLACK``: the result is
the same for every tree shape, except at exact ties (docs/design.md §9).
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .bits import ALL, popcount, span_mask
from .hierarchy import EDGE_CHUNK, HULL_MAX_VERTS, LINK, spatial_order
from .parallel import for_ranges
from .project import FRONT, MAX_POLY, project_vertices
from .scan_convert import polygon_area, scan_convert_grid, scan_convert_samples
from .winding import fill_grid, fill_samples

#: fewest points per parallel range (each range owns its scratch arrays)
TASK = 64

#: fewest triangles of a hierarchy whose walks reorder their points (in_order): below, the tree stays in cache
#: and the reordering only costs (the paper-like scene, 1,266 triangles: 0.27 µs a point in its own order, 0.38 µs
#: reordered)
ORDER_TRIANGLES = 65536

#: ranges per thread when the points are walked in Morton order (in_order): a shadow's expensive points sit
#: together, and with the default eight ranges one thread was left with them (CPU / wall 1.4 of 2)
ORDERED_RANGES = 32

#: depth of the traversal stack (the tree's depth is bounded by 64 Morton bits + lopsided splits)
STACK = 512

#: columns of the per-point counters
STAT_NODES, STAT_TRIANGLES, STAT_SCANNED, STAT_CLUSTERS, STAT_EDGES, STAT_SEGMENTS = range(6)
N_STATS = 6

#: what the walk did with a node (``Trace.nodes[:, 1]``; np.int64, not int: an int passed to _record_node is a
#: literal, and each literal compiles it once more)
NODE_BEHIND = np.int64(0)     #: wholly at or behind the point's depth plane
NODE_OUTSIDE = np.int64(1)    #: its footprint misses the light (or a side plane separates it)
NODE_HIDDEN = np.int64(2)     #: its footprint holds only luxels already hidden
NODE_FILLED = np.int64(3)     #: filled as one cluster by its boundary's winding number
NODE_OPENED = np.int64(4)     #: split into its children
NODE_LEAF = np.int64(5)       #: a leaf, or a convex solid's whole subtree: its triangles examined one by one
NODE_MISSED = np.int64(6)     #: no segment to a luxel still visible meets its box
NODE_BACK = np.int64(7)       #: back faces of a closed solid the point lies outside of
NODE_OUTCOMES = ("behind the point", "outside the light", "only hidden luxels", "filled as a cluster",
                 "opened", "leaf: triangles examined", "missed by every live segment",
                 "back faces of a closed solid")

#: once at most this many luxels are still visible, their segments alone decide whether a node is
#: examined (slab test against its world box), instead of the frustum planes and the footprint
RAY_TEST = 4

#: what is kept of each such segment (see _collect_rays)
RAY_FIELDS = 11

#: convex solids whose hull a walk remembers having scan-converted (a solid's triangles sit in a few leaves
#: next to each other; one met again after this many others is only projected twice)
RECENT_HULLS = 8

#: a leaf whose footprint holds at most this many luxels still visible tests its triangles against their
#: segments instead of projecting them (a segment test costs about a tenth of a projection)
LEAF_RAYS = 8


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
    planes: np.ndarray   # (4, 4) float64: the point's frustum side planes in world coordinates
    rays: np.ndarray     # (RAY_TEST, RAY_FIELDS) float64: the last few visible luxels' segments (_collect_rays)
    leaf_rays: np.ndarray  # (LEAF_RAYS, RAY_FIELDS) float64: a leaf footprint's visible luxels' segments
    rows: np.ndarray     # (64,) uint64: the visible bits of the point being walked
    stats: np.ndarray    # (N_STATS,) int64: its counters
    point: np.ndarray    # (1, 3) float64: a single light-local point (see point_visibility)
    lattice: np.ndarray  # (4,) float64: a distant light's lattice seen from the point (distant_luxels)
    clip: np.ndarray     # (4,) float64: its clip rectangle
    samples: np.ndarray  # (64 * 64 * 2,) float64: its samples
    hull_pts: np.ndarray  # (2, HULL_MAX_VERTS) float64: a convex solid's projected vertices
    hull_idx: np.ndarray  # (3 * HULL_MAX_VERTS + 2,) int64: their order, then the hull's chains
    recent: np.ndarray   # (RECENT_HULLS,) int64: the convex solids the point's walk has scan-converted


class Trace(NamedTuple):
    """What one walk did (:meth:`lightbuffer_viz.ShadowSetup.explain`); empty arrays record nothing.

    ``nodes`` (K, 2) int64 node and outcome (``NODE_*``); ``candidates`` /
    ``scanned`` / ``covering`` (C,) int64 record indices of the leaf
    triangles examined / projected and scan-converted / hiding a luxel still
    visible then; ``polygons`` (C, MAX_POLY, 2) and ``sizes`` (C,) the
    projections of ``scanned`` (for a convex solid's triangle, its solid's
    hull: what was scan-converted, see :func:`_hull_image`); ``clusters`` (K,) int64 nodes filled and
    ``cluster_hid`` (K,) int64 1 where that fill hid a luxel still visible;
    ``tested`` (C,) int64 leaf triangles tested against the segments to a
    few visible luxels instead of being projected; ``counts`` (6,) int64 the numbers
    recorded in each of ``nodes``, ``candidates``, ``scanned``,
    ``covering``, ``clusters``, ``tested``.
    """

    nodes: np.ndarray
    candidates: np.ndarray
    scanned: np.ndarray
    covering: np.ndarray
    polygons: np.ndarray
    sizes: np.ndarray
    clusters: np.ndarray
    cluster_hid: np.ndarray
    tested: np.ndarray
    counts: np.ndarray


@njit(cache=True, nogil=True)
def new_work():
    """Fresh scratch for one thread."""
    return Work(np.empty((6, MAX_POLY)), np.empty(MAX_POLY), np.empty(MAX_POLY), np.empty((2, 64)),
                np.zeros((64, 65), np.int32), np.empty(STACK, np.int64), np.empty((4, 4)),
                np.empty((RAY_TEST, RAY_FIELDS)), np.empty((LEAF_RAYS, RAY_FIELDS)),
                np.empty(64, np.uint64), np.zeros(N_STATS, np.int64), np.empty((1, 3)), np.empty(4), np.empty(4),
                np.empty(64 * 64 * 2), np.empty((2, HULL_MAX_VERTS)), np.empty(3 * HULL_MAX_VERTS + 2, np.int64),
                np.empty(RECENT_HULLS, np.int64))


@njit(cache=True, nogil=True)
def no_trace():
    """The empty trace: :func:`points_visibility` records nothing (the fast path)."""
    z = np.zeros(0, np.int64)
    return Trace(np.zeros((0, 2), np.int64), z, z, z, np.zeros((0, MAX_POLY, 2)), z, z, z, z, z)


def new_trace(n_nodes, n_tri):
    """A trace with room for every node and triangle of a hierarchy."""
    return Trace(np.zeros((n_nodes, 2), np.int64), np.zeros(n_tri, np.int64), np.zeros(n_tri, np.int64),
                 np.zeros(n_tri, np.int64), np.zeros((n_tri, MAX_POLY, 2)), np.zeros(n_tri, np.int64),
                 np.zeros(n_nodes, np.int64), np.zeros(n_nodes, np.int64), np.zeros(n_tri, np.int64),
                 np.zeros(6, np.int64))


@njit(cache=True, nogil=True)
def _record_node(trace, node, outcome):
    c = trace.counts
    if c.shape[0] > 0 and c[0] < trace.nodes.shape[0]:
        trace.nodes[c[0], 0] = node
        trace.nodes[c[0], 1] = outcome
        c[0] += 1


@njit(cache=True, nogil=True)
def _outside(box, k, x, y, z, pad):
    """Whether the world point ``(x, y, z)`` lies outside row ``k`` of the (S, 6) boxes ``box``, grown by ``pad``."""
    return (x < box[k, 0] - pad or x > box[k, 1] + pad or y < box[k, 2] - pad or y > box[k, 3] + pad
            or z < box[k, 4] - pad or z > box[k, 5] + pad)


@njit(cache=True, nogil=True)
def _beyond_a_face(plane, t0, t1, pa, pb, dp, side, tol):
    """Whether the point ``(pa, pb, dp)`` and the whole light lie more than ``tol`` beyond the plane of one of the
    triangles ``t0 .. t1 - 1`` of a convex solid on the ``side`` (-1 or +1) of their planes: then no segment from
    the point to a luxel meets the solid (a plane separates them), nor any of its triangles."""
    for u in range(t0, t1):
        su = plane[u, 0] * pa + plane[u, 1] * pb + plane[u, 2] * dp - plane[u, 3]
        if side > 0.0:
            if su < -tol and plane[u, 5] < -tol:
                return True
        elif side < 0.0:
            if su > tol and plane[u, 4] > tol:
                return True
    return False


@njit(cache=True, nogil=True)
def _hull_image(vert, hull_verts, q0, q1, pa, pb, dp, pts, idx, outx, outy):
    """The image from the light-local point ``(pa, pb, dp)`` of the convex solid with vertices
    ``hull_verts[q0:q1]`` (every one at ``0 < d < dp``): the convex hull of their projections onto the light
    plane (Andrew's monotone chain, collinear points dropped), counter-clockwise into ``outx, outy``;
    returns its number of vertices (below 3: no area).  ``pts`` (2, K) and ``idx`` (3 K + 2,) are scratch."""
    n = q1 - q0
    for q in range(n):
        v = hull_verts[q0 + q]
        a, b, d = vert[v, 0], vert[v, 1], vert[v, 2]
        w = 1.0 / (dp - d)
        pts[0, q] = (a * dp - pa * d) * w
        pts[1, q] = (b * dp - pb * d) * w
        # insertion into the order by (x, y)
        k = q
        while k > 0 and (pts[0, idx[k - 1]] > pts[0, q]
                         or (pts[0, idx[k - 1]] == pts[0, q] and pts[1, idx[k - 1]] > pts[1, q])):
            idx[k] = idx[k - 1]
            k -= 1
        idx[k] = q
    chain = idx[n:]
    m = 0
    for rep in range(2):  # the lower chain left to right, then the upper one back
        base = m
        for r in range(n):
            q = idx[r] if rep == 0 else idx[n - 1 - r]
            while m >= base + 2:
                i, j = chain[m - 2], chain[m - 1]
                cross = ((pts[0, j] - pts[0, i]) * (pts[1, q] - pts[1, i])
                         - (pts[1, j] - pts[1, i]) * (pts[0, q] - pts[0, i]))
                if cross > 0.0:
                    break
                m -= 1
            chain[m] = q
            m += 1
        m -= 1  # each chain's last point starts the other
    for r in range(m):
        outx[r] = pts[0, chain[r]]
        outy[r] = pts[1, chain[r]]
    return m


@njit(cache=True, nogil=True)
def _footprint_cells(lo, hi, origin, inv_step, g, grid, pad):
    """Index range of luxels (cell centres for a grid, whole cells otherwise) meeting ``[lo, hi]``."""
    lo = (lo - pad - origin) * inv_step
    hi = (hi + pad - origin) * inv_step
    if grid:
        i0 = int(np.ceil(min(max(lo - 0.5, -1.0), g + 1.0)))
        i1 = int(np.floor(min(max(hi - 0.5, -1.0), g + 1.0)))
    else:
        i0 = int(np.floor(min(max(lo, -1.0), g + 1.0)))
        i1 = int(np.floor(min(max(hi, -1.0), g + 1.0)))
    return max(i0, 0), min(i1, g - 1)


@njit(cache=True, nogil=True)
def _collect_rays(fr, px, py, pz, pa, pb, dp, rows, j0, j1, mask, samples, rays, world):
    """Record the segments from the point to the luxels still visible in rows ``j0 .. j1`` and columns
    ``mask`` (at most ``rays.shape[0]`` of them).

    Per segment: its light-local ``Δa, Δb, Δd`` (for the triangle tests);
    the luxel's row ``j`` and bit ``i``; with ``world``, also its world
    ``1/Δx, 1/Δy, 1/Δz`` (0 where ``Δ = 0``) and whether each ``Δ`` is 0
    (for the box tests).  ``(px, py, pz)`` is the point in world
    coordinates, ``(pa, pb, dp)`` in light-local ones.  Returns the number
    of segments.
    """
    n = 0
    for j in range(j0, j1 + 1):
        r = rows[j] & mask
        while r:
            i = _lowest_bit(r)
            r &= r - np.uint64(1)
            sx, sy = samples[j, i, 0], samples[j, i, 1]
            if world:
                for k in range(3):
                    start = px if k == 0 else (py if k == 1 else pz)
                    delta = fr[0, k] + sx * fr[1, k] + sy * fr[2, k] - start
                    rays[n, k] = 1.0 / delta if delta != 0.0 else 0.0
                    rays[n, 3 + k] = 1.0 if delta == 0.0 else 0.0
            rays[n, 6], rays[n, 7], rays[n, 8] = sx - pa, sy - pb, -dp
            rays[n, 9], rays[n, 10] = j, i
            n += 1
    return n


@njit(cache=True, nogil=True)
def _segments_cross(vert, v0, v1, v2, pa, pb, dp, rays, n_rays, rows):
    """Test triangle ``(v0, v1, v2)`` (light-local ``vert`` rows) against each recorded segment; hide the
    luxel of every segment it crosses and drop that segment.  Returns the number of segments left.

    The test is the reference's (:mod:`.reference`): Möller–Trumbore on
    ``p + s (L - p)``, crossing for ``s`` in the open interval (0, 1) and
    the closed triangle, no crossing when the segment is parallel to it.
    """
    e1a, e1b, e1d = vert[v1, 0] - vert[v0, 0], vert[v1, 1] - vert[v0, 1], vert[v1, 2] - vert[v0, 2]
    e2a, e2b, e2d = vert[v2, 0] - vert[v0, 0], vert[v2, 1] - vert[v0, 1], vert[v2, 2] - vert[v0, 2]
    sa, sb, sd = pa - vert[v0, 0], pb - vert[v0, 1], dp - vert[v0, 2]
    qa, qb, qd = sb * e1d - sd * e1b, sd * e1a - sa * e1d, sa * e1b - sb * e1a
    r = 0
    while r < n_rays:
        da, db, dd = rays[r, 6], rays[r, 7], rays[r, 8]
        ha, hb, hd = db * e2d - dd * e2b, dd * e2a - da * e2d, da * e2b - db * e2a
        det = e1a * ha + e1b * hb + e1d * hd
        crossed = False
        if det != 0.0:
            inv = 1.0 / det
            u = (sa * ha + sb * hb + sd * hd) * inv
            if u >= 0.0 and u <= 1.0:
                v = (da * qa + db * qb + dd * qd) * inv
                if v >= 0.0 and u + v <= 1.0:
                    t = (e2a * qa + e2b * qb + e2d * qd) * inv
                    crossed = t > 0.0 and t < 1.0
        if not crossed:
            r += 1
            continue
        j, i = int(rays[r, 9]), int(rays[r, 10])
        rows[j] &= ~(np.uint64(1) << np.uint64(i))
        n_rays -= 1
        for f in range(RAY_FIELDS):
            rays[r, f] = rays[n_rays, f]
    return n_rays


@njit(cache=True, nogil=True)
def _rays_meet_box(nodes, node, px, py, pz, rays, n_rays, pad):
    """Whether one of the recorded segments meets the node's world box padded by ``pad`` (slab test on
    ``p + t (L - p)``, ``0 <= t <= 1``)."""
    for r in range(n_rays):
        t0, t1 = 0.0, 1.0
        for k in range(3):
            start = px if k == 0 else (py if k == 1 else pz)
            lo, hi = float(nodes[node, 6 + 2 * k]) - pad, float(nodes[node, 7 + 2 * k]) + pad
            if rays[r, 3 + k] != 0.0:
                if start < lo or start > hi:
                    t0 = 2.0
                    break
                continue
            ta, tb = (lo - start) * rays[r, k], (hi - start) * rays[r, k]
            t0, t1 = max(t0, min(ta, tb)), min(t1, max(ta, tb))
            if t0 > t1:
                break
        if t0 <= t1:
            return True
    return False


@njit(cache=True, nogil=True)
def _live_count(rows):
    c = 0
    for j in range(rows.shape[0]):
        c += popcount(rows[j])
    return c


@njit(cache=True, nogil=True)
def _frustum_planes(fr, wx, wy, wz, clip, planes):
    """(4, 4) world planes ``n . x + o >= 0`` through the point and each side of the luxels' rectangle,
    facing into the frustum; each ``n`` is scaled to unit length."""
    for side in range(4):
        # the side's two corners, counter-clockwise around the rectangle in (u, v)
        if side == 0:
            xa, ya, xb, yb = clip[0], clip[2], clip[1], clip[2]
        elif side == 1:
            xa, ya, xb, yb = clip[1], clip[2], clip[1], clip[3]
        elif side == 2:
            xa, ya, xb, yb = clip[1], clip[3], clip[0], clip[3]
        else:
            xa, ya, xb, yb = clip[0], clip[3], clip[0], clip[2]
        ax = fr[0, 0] + xa * fr[1, 0] + ya * fr[2, 0] - wx
        ay = fr[0, 1] + xa * fr[1, 1] + ya * fr[2, 1] - wy
        az = fr[0, 2] + xa * fr[1, 2] + ya * fr[2, 2] - wz
        bx = fr[0, 0] + xb * fr[1, 0] + yb * fr[2, 0] - wx
        by = fr[0, 1] + xb * fr[1, 1] + yb * fr[2, 1] - wy
        bz = fr[0, 2] + xb * fr[1, 2] + yb * fr[2, 2] - wz
        nx, ny, nz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
        # the rectangle's centre must be inside
        cx = fr[0, 0] + 0.5 * (clip[0] + clip[1]) * fr[1, 0] + 0.5 * (clip[2] + clip[3]) * fr[2, 0] - wx
        cy = fr[0, 1] + 0.5 * (clip[0] + clip[1]) * fr[1, 1] + 0.5 * (clip[2] + clip[3]) * fr[2, 1] - wy
        cz = fr[0, 2] + 0.5 * (clip[0] + clip[1]) * fr[1, 2] + 0.5 * (clip[2] + clip[3]) * fr[2, 2] - wz
        if nx * cx + ny * cy + nz * cz < 0.0:
            nx, ny, nz = -nx, -ny, -nz
        length = np.sqrt(nx * nx + ny * ny + nz * nz)
        if not length > 0.0:
            planes[side, 0], planes[side, 1], planes[side, 2], planes[side, 3] = 0.0, 0.0, 0.0, 1.0
            continue
        nx, ny, nz = nx / length, ny / length, nz / length
        planes[side, 0], planes[side, 1], planes[side, 2] = nx, ny, nz
        planes[side, 3] = -(nx * wx + ny * wy + nz * wz)


@njit(cache=True, nogil=True)
def _outside_planes(nodes, node, planes, pad):
    """True when the node's world box lies wholly outside one of the frustum's side planes (by more than ``pad``)."""
    for k in range(4):
        nx, ny, nz, o = planes[k, 0], planes[k, 1], planes[k, 2], planes[k, 3]
        best = o + (nodes[node, 7] if nx > 0.0 else nodes[node, 6]) * nx \
            + (nodes[node, 9] if ny > 0.0 else nodes[node, 8]) * ny \
            + (nodes[node, 11] if nz > 0.0 else nodes[node, 10]) * nz
        if best < -pad:
            return True
    return False


@njit(cache=True, nogil=True)
def _lowest_bit(r):
    """Index of the lowest set bit of a nonzero uint64."""
    return popcount((r & (~r + np.uint64(1))) - np.uint64(1))


@njit(cache=True, nogil=True)
def _facing(cone, k, wx, wy, wz, tol):
    """+1 (-1) when the world point is provably strictly in front of (behind) every triangle of cluster ``k``,
    else 0.

    With the normal cone (axis ``n``, half-angle ``α``), a centre ``c`` and
    ``δ``, the farthest any triangle's plane passes from ``c``, and ``v = p - c``
    at angle ``θ`` from ``n``: for a point ``x`` of triangle ``t``,
    ``n_t · (p - x) = n_t · v + n_t · (c - x)``, so it is ``>= |v| cos(θ + α) - δ``
    and ``<= |v| cos(θ - α) + δ``.  A point inside the sphere of radius ``r``
    about ``c`` around the node's box is not tested (0): it is near or among
    the cluster's triangles, where the fill's image is ill-conditioned.
    """
    ca, sa = cone[k, 3], cone[k, 4]
    vx, vy, vz = wx - cone[k, 5], wy - cone[k, 6], wz - cone[k, 7]
    far, r = cone[k, 8], cone[k, 9]
    length2 = vx * vx + vy * vy + vz * vz
    if not length2 > r * r:
        return 0
    along = cone[k, 0] * vx + cone[k, 1] * vy + cone[k, 2] * vz
    across = np.sqrt(max(0.0, length2 - along * along))
    margin = far + tol.slack * tol.scale + 1e-12 * np.sqrt(length2)
    if along * ca - across * sa > margin:
        return 1
    if -(along * ca + across * sa) > margin:
        return -1
    return 0


@njit(cache=True, nogil=True)
def distant_luxels(lattice, clip, samples, pa, pb, dp, lattice_p, clip_p, samples_p):
    """A distant light's luxels seen from the light-local point ``(pa, pb, dp)``, ``dp > 0``, as a finite
    light's on the plane ``d = 0`` (docs/design.md §14).

    The ray from ``p`` along the luxel of tangent coordinates ``τ`` (direction ``τ_x u + τ_y v - w``)
    reaches ``d = 0`` at ``(pa, pb) + dp τ`` after ``dp`` along ``-w``.  Every caster lies at ``d > 0``
    (the frame's origin is beyond the scene), so the ray and the segment from ``p`` to that virtual luxel
    cross the same triangles, and the finite walk decides the ray exactly with that lattice: the
    "translation" of the design's plan, with the scaling by ``dp`` that puts the point back at its depth.

    Parameters
    ----------
    lattice, clip : (4,) float64
        The light's ``Luxels.lattice`` and ``Luxels.clip`` in tangent coordinates.
    samples : (gy, gx, 2) float64
        Its samples in tangent coordinates.
    pa, pb, dp : float
        The point (light-local).
    lattice_p, clip_p : (4,) float64
        Output: the lattice and clip rectangle on ``d = 0`` seen from the point (scene units).
    samples_p : (gy, gx, 2) float64
        Output: the samples seen from the point.
    """
    lattice_p[0], lattice_p[1] = pa + dp * lattice[0], pb + dp * lattice[1]
    lattice_p[2], lattice_p[3] = dp * lattice[2], dp * lattice[3]
    clip_p[0], clip_p[1] = pa + dp * clip[0], pa + dp * clip[1]
    clip_p[2], clip_p[3] = pb + dp * clip[2], pb + dp * clip[3]
    for j in range(samples.shape[0]):
        for i in range(samples.shape[1]):
            samples_p[j, i, 0] = pa + dp * samples[j, i, 0]
            samples_p[j, i, 1] = pb + dp * samples[j, i, 1]


@njit(cache=True, nogil=True)
def points_visibility(points, n0, n1, h, lux, tol, work, out_rows, out_stats, trace):
    """Visible luxel bits of points ``n0 .. n1 - 1`` through the hierarchy (the walk above).

    One call walks a run of points: entering a Numba function takes a
    reference to every array it is given (some forty here, shared by all
    threads), which costs more than a whole walk for a point light, so that
    cost is paid once per run rather than once per point.

    Parameters
    ----------
    points : (N, 3) float64
        Light-local points ``(a, b, d)`` (scene units).
    n0, n1 : int
        The run of points to walk.
    h : Hierarchy
        The light's cluster hierarchy (:class:`.hierarchy.Hierarchy`).
    lux : Luxels
        The light's luxels (:class:`.luxels.Luxels`).
    tol : Tolerances
    work : Work
        This thread's scratch (:func:`new_work`).
    out_rows : (N, gy) uint64
        Output: visible bits of each point walked.  A point with ``d <= 0``
        (on or behind the light plane) sees nothing; for a distant light
        (``lux.distant``) it sees every luxel (nothing lies beyond ``d = 0``),
        and every other point walks the finite light of :func:`distant_luxels`.
    out_stats : (N, N_STATS) int64
        Output: nodes visited, leaf triangles examined, triangles
        scan-converted, clusters filled, boundary edges filled.
    trace : Trace
        What the walk did (:func:`no_trace` records nothing; a trace is
        meant for a run of one point).
    """
    rows_mask, lattice, clip = lux.rows, lux.lattice, lux.clip
    gy = rows_mask.shape[0]
    gx = lux.samples.shape[1]
    # typed, not literal: a literal argument (0, True) compiles the function it is passed to once more
    row0, world = np.int64(0), np.bool_(True)
    grid = lux.grid
    plane, corner, vert = h.plane, h.corner, h.vert
    solid, solid_box, cluster_solid = h.solid, h.solid_box, h.cluster_solid
    hull_offsets, hull_verts, hull_side, solid_depth = h.hull_offsets, h.hull_verts, h.hull_side, h.solid_depth
    bx = h.nodes
    links, span = h.links, h.span
    tracing = trace.counts.shape[0] > 0
    slack, scale = tol.slack, tol.scale
    cull_tol = slack * scale
    x0, y0, inv_dx, inv_dy = lattice[0], lattice[1], 1.0 / lattice[2], 1.0 / lattice[3]
    pad_x = slack * (abs(clip[1] - clip[0]) + scale)
    pad_y = slack * (abs(clip[3] - clip[2]) + scale)
    cx0, cx1, cy0, cy1 = clip[0], clip[1], clip[2], clip[3]
    fr = h.frame  # light-local to world: the point and the luxels in world coordinates, for the world boxes
    samples, cone, edge_offsets, edges, chunk_box = lux.samples, h.cone, h.edge_offsets, h.edges, h.chunk_box
    near, min_area = tol.near, tol.min_area
    planes, rays, leaf_rays, stack, wind = work.planes, work.rays, work.leaf_rays, work.stack, work.wind
    buf, wpx, wpy, spans = work.buf, work.px, work.py, work.spans
    hull_pts, hull_idx, recent = work.hull_pts, work.hull_idx, work.recent
    wpad = 4.0 * slack * scale
    rows = work.rows[:gy]
    stats = work.stats
    distant = lux.distant
    lattice_p, clip_p, samples_p = work.lattice, work.clip, work.samples[:gy * gx * 2].reshape((gy, gx, 2))
    for n in range(n0, n1):
        # one point's walk: it ends when the stack is empty or every luxel is hidden (top = -1)
        pa, pb, dp = points[n, 0], points[n, 1], points[n, 2]
        if distant:
            if not dp > 0.0:  # on or beyond d = 0, where nothing lies: the whole light is visible
                for j in range(gy):
                    out_rows[n, j] = rows_mask[j]
                for k in range(N_STATS):
                    out_stats[n, k] = 0
                continue
            # the finite light this point sees (every use of the light's geometry below reads these)
            distant_luxels(lux.lattice, lux.clip, lux.samples, pa, pb, dp, lattice_p, clip_p, samples_p)
            lattice, clip, samples = lattice_p, clip_p, samples_p
            x0, y0, inv_dx, inv_dy = lattice[0], lattice[1], 1.0 / lattice[2], 1.0 / lattice[3]
            pad_x = slack * (abs(clip[1] - clip[0]) + scale)
            pad_y = slack * (abs(clip[3] - clip[2]) + scale)
            cx0, cx1, cy0, cy1 = clip[0], clip[1], clip[2], clip[3]
            min_area = tol.min_area * dp * dp
        for k in range(N_STATS):
            stats[k] = 0
        for k in range(RECENT_HULLS):
            recent[k] = -1
        n_recent = 0
        for j in range(gy):
            rows[j] = rows_mask[j] if dp > 0.0 else np.uint64(0)
        top = 0 if dp > 0.0 and plane.shape[0] > 0 else -1
        front = dp * (1.0 - FRONT)
        plane_tol = slack * scale * dp * 4.0
        wx = fr[0, 0] + pa * fr[1, 0] + pb * fr[2, 0] + dp * fr[3, 0]
        wy = fr[0, 1] + pa * fr[1, 1] + pb * fr[2, 1] + dp * fr[3, 1]
        wz = fr[0, 2] + pa * fr[1, 2] + pb * fr[2, 2] + dp * fr[3, 2]
        # the segments to the luxels still visible, once they are few (-1: more than RAY_TEST); the frustum's
        # planes are needed only while there are more (a point light never needs them)
        n_rays = -1
        if top < 0:
            pass
        elif _live_count(rows) <= RAY_TEST:
            n_rays = _collect_rays(fr, wx, wy, wz, pa, pb, dp, rows, row0, gy - 1, ALL, samples, rays,
                                   world)
        else:
            _frustum_planes(fr, wx, wy, wz, clip, planes)
        stack[0] = 0
        while top >= 0:
            node = stack[top]
            top -= 1
            stats[STAT_NODES] += 1
            a0, a1, b0, b1 = float(bx[node, 0]), float(bx[node, 1]), float(bx[node, 2]), float(bx[node, 3])
            d0, d1 = float(bx[node, 4]), float(bx[node, 5])
            fj0 = -1  # the node's footprint rows fj0 .. fj1 and columns fm, where it was computed
            if d0 >= dp:
                if tracing:
                    _record_node(trace, node, NODE_BEHIND)
                continue
            if n_rays >= 0:
                # few luxels still visible: their segments against the world box decide alone (they are
                # inside the frustum, and only visible luxels have one)
                if not _rays_meet_box(bx, node, wx, wy, wz, rays, n_rays, cull_tol):
                    if tracing:
                        _record_node(trace, node, NODE_MISSED)
                    continue
            elif d1 >= front and _outside_planes(bx, node, planes, wpad):
                # (a box wholly in front of the point's depth plane goes to the footprint test below instead: it
                # is tighter nearly always, and testing both cost the city of boxes 8 % more time for 0.5 % fewer
                # nodes)
                if tracing:
                    _record_node(trace, node, NODE_OUTSIDE)
                continue
            elif d1 < front:
                # footprint of the box's part in front of the light plane
                # the image of (a, d) is linear in a and monotone in d (increasing where a > a_p), so each
                # extreme is at a known corner; two divisions serve all four
                e0 = max(d0, 0.0)
                i_near, i_far = 1.0 / (dp - e0), 1.0 / (dp - d1)
                qa0 = (a0 * dp - pa * e0) * i_near if a0 >= pa else (a0 * dp - pa * d1) * i_far
                qa1 = (a1 * dp - pa * d1) * i_far if a1 >= pa else (a1 * dp - pa * e0) * i_near
                qb0 = (b0 * dp - pb * e0) * i_near if b0 >= pb else (b0 * dp - pb * d1) * i_far
                qb1 = (b1 * dp - pb * d1) * i_far if b1 >= pb else (b1 * dp - pb * e0) * i_near
                i0, i1 = _footprint_cells(qa0, qa1, x0, inv_dx, gx, grid, pad_x)
                j0, j1 = _footprint_cells(qb0, qb1, y0, inv_dy, gy, grid, pad_y)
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
                fj0, fj1, fm = j0, j1, m
            else:
                # side planes through p and the luxels' rectangle: f(a, d) >= 0 inside
                if (max(a1 * dp + d0 * (cx0 - pa), a1 * dp + d1 * (cx0 - pa)) - cx0 * dp < -plane_tol
                        or cx1 * dp - min(a0 * dp + d0 * (cx1 - pa), a0 * dp + d1 * (cx1 - pa)) < -plane_tol
                        or max(b1 * dp + d0 * (cy0 - pb), b1 * dp + d1 * (cy0 - pb)) - cy0 * dp < -plane_tol
                        or cy1 * dp - min(b0 * dp + d0 * (cy1 - pb), b0 * dp + d1 * (cy1 - pb)) < -plane_tol):
                    if tracing:
                        _record_node(trace, node, NODE_OUTSIDE)
                    continue
            left, right = links[node, LINK], links[node, LINK + 1]
            k = links[node, LINK + 2]
            s_n = links[node, LINK + 3]
            if (s_n >= 0 and left >= 0 and n_rays < 0 and hull_offsets[s_n + 1] > hull_offsets[s_n]
                    and solid_depth[s_n, 1] < front and solid_depth[s_n, 0] > 0.0):
                # a subtree of one convex solid wholly between the light and the point's depth plane: walked as one
                # leaf, whose first surviving triangle brings the solid's hull (below) and the rest are skipped
                left, right = -1 - span[node, 0], span[node, 1]
                k = -1
            facing = 0
            if k >= 0 and ((n_rays < 0 and d0 > 0.0 and d1 < front) or cluster_solid[k] >= 0):
                facing = _facing(cone, k, wx, wy, wz, tol)
            # the back faces of a closed solid the point lies outside of: a segment crossing them crosses the
            # solid's front faces too (the leaf's back-face culling, for a whole cluster)
            if facing < 0 and cluster_solid[k] >= 0 and _outside(solid_box, cluster_solid[k], wx, wy, wz, wpad):
                if tracing:
                    _record_node(trace, node, NODE_BACK)
                continue
            # a cluster wholly between the light and the point's depth plane, facing the point one way
            if facing != 0 and n_rays < 0 and d0 > 0.0 and d1 < front:
                e_0, e_1 = edge_offsets[k], edge_offsets[k + 1]
                stats[STAT_CLUSTERS] += 1
                stats[STAT_EDGES] += e_1 - e_0
                if grid:
                    hidden, hid = fill_grid(vert, edges, e_0, e_1, chunk_box, np.int64(EDGE_CHUNK), pa, pb, dp, lattice,
                                            gx, gy, rows, wind)
                else:
                    hidden, hid = fill_samples(vert, edges, e_0, e_1, pa, pb, dp, samples, lattice, gy, rows, wind)
                if hid and not hidden:
                    live_now = _live_count(rows)
                    if live_now <= RAY_TEST:
                        n_rays = _collect_rays(fr, wx, wy, wz, pa, pb, dp, rows, row0, gy - 1, ALL, samples, rays,
                                               world)
                if tracing:
                    _record_node(trace, node, NODE_FILLED)
                    c = trace.counts
                    if c[4] < trace.clusters.shape[0]:
                        trace.clusters[c[4]] = node
                        trace.cluster_hid[c[4]] = 1 if hid else 0
                        c[4] += 1
                if hidden:
                    top = -1
                continue
            if left >= 0:
                if tracing:
                    _record_node(trace, node, NODE_OPENED)
                # the child nearer the point goes on top: its footprint on the light is larger, so what it
                # hides lets the coverage test skip more of the rest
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
            # the segments this leaf's triangles are tested against instead of being projected, if any (n_seg >= 0):
            # the last few live ones, or the live luxels of its footprint when they are few
            seg, n_seg = rays, n_rays
            if n_rays < 0 and fj0 >= 0:
                live_in = 0
                for j in range(fj0, fj1 + 1):
                    live_in += popcount(rows[j] & fm)
                if live_in <= LEAF_RAYS:
                    seg = leaf_rays
                    n_seg = _collect_rays(fr, wx, wy, wz, pa, pb, dp, rows, fj0, fj1, fm, samples, leaf_rays, not world)
            m_hull = False
            for t in range(-1 - left, right):
                stats[STAT_TRIANGLES] += 1
                if tracing and trace.counts[1] < trace.candidates.shape[0]:
                    trace.candidates[trace.counts[1]] = t
                    trace.counts[1] += 1
                # plane-side culling: the point and the whole light rectangle strictly on one side
                sp = plane[t, 0] * pa + plane[t, 1] * pb + plane[t, 2] * dp - plane[t, 3]
                if (sp > cull_tol and plane[t, 4] > cull_tol) or (sp < -cull_tol and plane[t, 5] < -cull_tol):
                    if s_n >= 0 and sp * hull_side[s_n] < 0.0:
                        break  # the point and the light beyond a face of the one convex solid this leaf holds
                    continue
                # back-face culling on a closed surface the point and the luxels lie outside: a segment crossing
                # it crosses it as often from the point's side of a triangle's plane as from the other side
                if sp < -cull_tol and solid[t] >= 0 and _outside(solid_box, solid[t], wx, wy, wz, wpad):
                    continue
                v0, v1, v2 = corner[t, 0], corner[t, 1], corner[t, 2]
                if n_seg >= 0:
                    # the triangle against those segments, as the reference tests it
                    stats[STAT_SEGMENTS] += n_seg
                    left_rays = _segments_cross(vert, v0, v1, v2, pa, pb, dp, seg, n_seg, rows)
                    if tracing:
                        c = trace.counts
                        if c[5] < trace.tested.shape[0]:
                            trace.tested[c[5]] = t
                            c[5] += 1
                        if left_rays < n_seg and c[3] < trace.covering.shape[0]:
                            trace.covering[c[3]] = t
                            c[3] += 1
                    n_seg = left_rays
                    if n_seg == 0:
                        break  # nothing this leaf can reach is visible any more
                    continue
                s_t = solid[t]
                if (s_t >= 0 and hull_offsets[s_t + 1] > hull_offsets[s_t] and solid_depth[s_t, 1] < front
                        and solid_depth[s_t, 0] > 0.0):
                    # a convex solid wholly between the light and the point's depth plane (so the point is outside
                    # it): its image is the convex hull of its vertices' images, the union of its triangles'
                    # images, so the hull is scan-converted once and its other triangles are skipped (design §9)
                    seen = False
                    for r in range(RECENT_HULLS):
                        if recent[r] == s_t:
                            seen = True
                            break
                    if seen:
                        if s_n >= 0:
                            break  # the leaf holds this solid alone
                        continue
                    recent[n_recent % RECENT_HULLS] = s_t
                    n_recent += 1
                    if s_n >= 0 and _beyond_a_face(plane, t + 1, right, pa, pb, dp, hull_side[s_n], cull_tol):
                        break  # (as above, for a face further on: the hull would hide nothing)
                    m_hull = True
                    m = _hull_image(vert, hull_verts, hull_offsets[s_t], hull_offsets[s_t + 1], pa, pb, dp, hull_pts,
                                    hull_idx, wpx, wpy)
                else:
                    m_hull = False
                    m = project_vertices(vert[v0, 0], vert[v0, 1], vert[v0, 2], vert[v1, 0], vert[v1, 1],
                                         vert[v1, 2], vert[v2, 0], vert[v2, 1], vert[v2, 2], pa, pb, dp, clip, near,
                                         buf, wpx, wpy)
                if m < 3 or abs(polygon_area(wpx, wpy, m)) <= min_area:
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
                            trace.polygons[c[2], v, 0] = wpx[v]
                            trace.polygons[c[2], v, 1] = wpy[v]
                        c[2] += 1
                if grid:
                    hidden = scan_convert_grid(wpx, wpy, m, lattice, gx, gy, rows, spans)
                else:
                    hidden = scan_convert_samples(wpx, wpy, m, samples, lattice, gy, rows)
                if not hidden:
                    live_now = _live_count(rows)
                    if live_now <= RAY_TEST and live_now != n_rays:
                        n_rays = _collect_rays(fr, wx, wy, wz, pa, pb, dp, rows, row0, gy - 1, ALL, samples, rays,
                                               world)
                if tracing:
                    after = 0
                    for j in range(gy):
                        after += popcount(rows[j])
                    c = trace.counts
                    if after < before and c[3] < trace.covering.shape[0]:
                        trace.covering[c[3]] = t
                        c[3] += 1
                if hidden:
                    top = -1
                    break
                if s_n >= 0 and m_hull:
                    break  # the hull of the one solid this leaf holds: its other triangles add nothing
            if n_seg >= 0:
                if n_rays >= 0:
                    n_rays = n_seg
                    if n_rays == 0:
                        top = -1
                else:
                    live_now = _live_count(rows)
                    if live_now == 0:
                        top = -1
                    elif live_now <= RAY_TEST:
                        n_rays = _collect_rays(fr, wx, wy, wz, pa, pb, dp, rows, row0, gy - 1, ALL, samples, rays,
                                               world)
        for j in range(gy):
            out_rows[n, j] = rows[j]
        for k in range(N_STATS):
            out_stats[n, k] = stats[k]


@njit(cache=True, nogil=True)
def point_visibility(pa, pb, dp, h, lux, tol, work, rows, stats, trace):
    """Visible bits ``rows`` (gy,) and counters ``stats`` (N_STATS,) of one light-local point: a run of
    :func:`points_visibility` of one (for callers that have a single point, such as the adaptive renders)."""
    work.point[0, 0], work.point[0, 1], work.point[0, 2] = pa, pb, dp
    points_visibility(work.point, np.int64(0), np.int64(1), h, lux, tol, work, rows.reshape((1, rows.shape[0])),
                      stats.reshape((1, stats.shape[0])), trace)


def hierarchy_visibility(points, h, lux, tol, out_rows, out_stats):
    """Visible luxel bit rows of every point, in parallel over runs of points (:mod:`.parallel`).

    Parameters
    ----------
    points : (N, 3) float64
        Light-local ``(a, b, d)`` of the points (scene units).
    h, lux, tol :
        As in :func:`points_visibility`.
    out_rows : (N, gy) uint64
        Output: visible bits per point.
    out_stats : (N, N_STATS) int64
        Output: the counters of :func:`points_visibility` per point.
    """
    in_order(_walk_range, points, out_rows, out_stats, (h, lux, tol), min_size=TASK,
             reorder=h.plane.shape[0] >= ORDER_TRIANGLES)


def in_order(kernel, points, out_rows, out_stats, args, min_size, reorder=True):
    """``kernel(n0, n1, points, *args, out_rows, out_stats)`` in parallel (:func:`.parallel.for_ranges`), over
    the points taken along a Morton curve (:func:`.hierarchy.spatial_order`) when there are many; the outputs
    are written in the points' own order.

    Reordering costs about 0.1 µs a point (sort, gather, scatter: random memory accesses); it pays where
    the tree does not fit in cache (``reorder``: the walk reorders for hierarchies of ``ORDER_TRIANGLES``
    triangles or more) and a query costs microseconds; a point light's grid reorders only where its queries test
    several triangles each (:func:`.point_grid.grid_visibility`).
    """
    order = spatial_order(points) if reorder else None
    if order is None:
        for_ranges(kernel, points.shape[0], (points, *args, out_rows, out_stats), min_size=min_size)
        return
    rows, stats = np.empty_like(out_rows), np.empty_like(out_stats)
    for_ranges(kernel, points.shape[0], (_gather(points, order), *args, rows, stats), min_size=min_size,
               per_thread=ORDERED_RANGES)
    _scatter(rows, stats, order, out_rows, out_stats)


@njit(cache=True, nogil=True)
def _gather(points, order):
    """(N, 3) float64 ``points[order]`` (numpy's fancy indexing of rows is ten times slower)."""
    out = np.empty((order.shape[0], 3))
    for n in range(order.shape[0]):
        for k in range(3):
            out[n, k] = points[order[n], k]
    return out


@njit(cache=True, nogil=True)
def _scatter(rows, stats, order, out_rows, out_stats):
    """``out_rows[order] = rows`` and ``out_stats[order] = stats``."""
    for n in range(order.shape[0]):
        for j in range(rows.shape[1]):
            out_rows[order[n], j] = rows[n, j]
        for k in range(stats.shape[1]):
            out_stats[order[n], k] = stats[n, k]


def _walk_range(n0, n1, points, h, lux, tol, out_rows, out_stats):
    """:func:`points_visibility` of points ``n0 .. n1 - 1`` with scratch of their own (one parallel range)."""
    points_visibility(points, n0, n1, h, lux, tol, new_work(), out_rows, out_stats, no_trace())


@njit(cache=True, nogil=True)
def trace_visibility(point, h, lux, tol, rows, stats, trace):
    """:func:`point_visibility` of one light-local point with a trace, for explanations."""
    point_visibility(point[0], point[1], point[2], h, lux, tol, new_work(), rows, stats, trace)
