"""The cluster hierarchy: a bounding-volume tree of facing clusters in light space (docs/design.md §9).

The scaling engine's data structure, built once per light.  Triangles are
ordered along a Morton (Z-order) curve of their centroids in light-local
coordinates; every node of the tree is a contiguous range of that order,
split where the Morton codes first differ (Karras 2012), so a node is a
spatially compact patch of surface.

Each node stores

* its light-local bounding box (for depth, frustum and coverage culling),
* for nodes of at least ``min_cluster`` triangles whose normals lie in a cone
  narrower than a half-space: the cone (axis, half-angle) and the node's
  **boundary**: the directed edges of its triangles whose twin (the same edge
  traversed the other way by the one neighbouring triangle) lies outside the
  node.  Twins are paired only on clean edges (exactly two triangles, opposite
  directions); every other edge is always boundary.

Why the boundary suffices (exactness, docs/design.md §9): the indicator of a
light-plane point ``q`` inside a triangle's projection is the winding number
of its projected boundary around ``q`` (up to a sign shared by every
triangle that has the shaded point on the same side).  Winding numbers add,
and a twin pair contributes zero, so for a node whose triangles all face the
point the same way and lie between the point's depth plane and the light,
``|w(q)|`` of the node's boundary *is* the number of its triangles a segment
to ``q`` crosses.  Dropping only exact twin pairs keeps this an identity for
any triangle set: open boundaries, non-manifold edges, flipped, duplicate
and coincident triangles merely leave more boundary edges.
"""

from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .light_buffer import triangle_records

#: most triangles in a leaf
LEAF_SIZE = 4

#: smallest node that gets a boundary (smaller ones are cheaper as triangles)
MIN_CLUSTER = 8

#: a node becomes a cluster only if its boundary has at most this many edges per triangle
#: (a triangle soup keeps 3 per triangle and gains nothing from being filled as one)
MAX_EDGES_PER_TRIANGLE = 1.5


class Hierarchy(NamedTuple):
    """A built cluster hierarchy (arrays read-only by convention).  Node 0 is the root.

    Attributes
    ----------
    tri : (T, 16) float64
        Triangle records in leaf order (light-local, see :mod:`.light_buffer`).
    tri_index : (T,) int64
        Index of each record in the caster array it was built from.
    vert : (V, 3) float64
        Light-local vertices the boundary edges refer to (welded by position).
    box : (N, 6) float64
        ``a_min, a_max, b_min, b_max, d_min, d_max`` of each node (scene units).
    child : (N, 2) int32
        Children of each node; ``-1, -1`` for a leaf.
    span : (N, 2) int32
        First and one-past-last record of each node.
    cone : (N, 5) float64
        Unit normal-cone axis ``(na, nb, nd)``, ``cos``, ``sin`` of its
        half-angle; ``cos = -2`` when the node is not a cluster.
    edge_offsets : (N + 1,) int64
        Node ``k``'s boundary edges are ``edges[edge_offsets[k]:edge_offsets[k+1]]``.
    edges : (E, 2) int32
        Directed boundary edges (vertex indices into ``vert``), each in its
        triangle's vertex order.
    """

    tri: np.ndarray
    tri_index: np.ndarray
    vert: np.ndarray
    box: np.ndarray
    child: np.ndarray
    span: np.ndarray
    cone: np.ndarray
    edge_offsets: np.ndarray
    edges: np.ndarray

    @property
    def n_nodes(self):
        return len(self.box)

    @property
    def nbytes(self):
        """Bytes of every array (the memory the hierarchy adds beyond the scene's meshes)."""
        return int(sum(a.nbytes for a in self))


def build_hierarchy(tri_local, light_clip, scale, degenerate_area, leaf_size=LEAF_SIZE,
                    min_cluster=MIN_CLUSTER):
    """Build the cluster hierarchy of light-local triangles.

    Parameters
    ----------
    tri_local : (T, 3, 3) float64
        Caster triangles in light-local ``(a, b, d)``.  Triangles wholly
        behind the light's plane (``d <= 0``) cannot cut a segment from a point
        in front to a luxel and are left out, as are degenerate ones.
    light_clip : (4,) float64
        The luxels' clip rectangle (for the records' culling bounds).
    scale : float
        Scene size (scene units).
    degenerate_area : float
        Triangles with area below ``(degenerate_area * scale)**2`` are dropped.
    leaf_size, min_cluster : int
        Tree shape (speed only: results never depend on them).
    """
    t = np.ascontiguousarray(np.asarray(tri_local, np.float64).reshape(-1, 3, 3))
    area2 = np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)
    keep = np.nonzero((area2 > 2 * (degenerate_area * scale) ** 2) & (t[:, :, 2].max(axis=1) > 0))[0]
    t = t[keep]
    n = len(t)
    if n == 0:
        vert = np.zeros((0, 3))
        return Hierarchy(np.zeros((0, 16)), keep.astype(np.int64), vert, np.full((1, 6), np.nan),
                         np.full((1, 2), -1, np.int32), np.zeros((1, 2), np.int32), np.full((1, 5), -2.0),
                         np.zeros(2, np.int64), np.zeros((0, 2), np.int32))
    vert, corner = _weld(t)
    codes = _morton_codes(t)
    order = np.argsort(codes, kind="stable")
    codes, t, corner, keep = codes[order], t[order], corner[order], keep[order]
    twin = _twins(corner, len(vert))
    rec = triangle_records(t, light_clip)
    box, child, span, n_nodes = _build_tree(codes, t, int(max(1, leaf_size)))
    box, child, span = box[:n_nodes], child[:n_nodes], span[:n_nodes]
    cone = np.full((n_nodes, 5), -2.0)
    counts = np.zeros(n_nodes, np.int64)
    _cones_and_counts(span, rec, twin, int(min_cluster), MAX_EDGES_PER_TRIANGLE, cone, counts)
    edge_offsets = np.zeros(n_nodes + 1, np.int64)
    np.cumsum(counts, out=edge_offsets[1:])
    edges = np.empty((edge_offsets[-1], 2), np.int32)
    _fill_edges(span, cone, twin, corner, edge_offsets, edges)
    return Hierarchy(rec, keep.astype(np.int64), vert, box, child, span, cone, edge_offsets, edges)


def _weld(t):
    """Vertices welded by exact position: (V, 3) unique vertices and (T, 3) int32 corner indices."""
    flat = np.ascontiguousarray(t.reshape(-1, 3) + 0.0)  # + 0.0 turns -0.0 into 0.0
    size = 1 << int(np.ceil(np.log2(2 * len(flat) + 2)))
    first, inverse, n_vert = _hash_weld(flat.view(np.uint64), size)
    return np.ascontiguousarray(flat[first[:n_vert]]), inverse.reshape(-1, 3)


@njit(cache=True, nogil=True)
def _hash_weld(bits, size):
    """Open-addressing hash of (M, 3) uint64 bit patterns: first index of each distinct row, row -> id."""
    table = np.full(size, -1, np.int64)
    first = np.empty(bits.shape[0], np.int64)
    inverse = np.empty(bits.shape[0], np.int32)
    n = 0
    mask = np.uint64(size - 1)
    for i in range(bits.shape[0]):
        h = (bits[i, 0] * np.uint64(0x9E3779B97F4A7C15)) ^ (bits[i, 1] * np.uint64(0xC2B2AE3D27D4EB4F)) \
            ^ (bits[i, 2] * np.uint64(0x165667B19E3779F9))
        h ^= h >> np.uint64(29)
        slot = h & mask
        while True:
            k = table[slot]
            if k < 0:
                table[slot] = n
                first[n] = i
                inverse[i] = n
                n += 1
                break
            f = first[k]
            if bits[f, 0] == bits[i, 0] and bits[f, 1] == bits[i, 1] and bits[f, 2] == bits[i, 2]:
                inverse[i] = k
                break
            slot = (slot + np.uint64(1)) & mask
    return first, inverse, n


def _morton_codes(t):
    """(T,) uint64 Morton codes of the triangles' centroids in their bounding box."""
    lo = t.reshape(-1, 3).min(axis=0)
    hi = t.reshape(-1, 3).max(axis=0)
    return _interleave(t, lo, np.maximum(hi - lo, 1e-300))


@njit(cache=True, nogil=True)
def _spread(x):
    """Spread the low 21 bits of x so that two zero bits follow each."""
    x &= np.uint64(0x1FFFFF)
    x = (x | (x << np.uint64(32))) & np.uint64(0x1F00000000FFFF)
    x = (x | (x << np.uint64(16))) & np.uint64(0x1F0000FF0000FF)
    x = (x | (x << np.uint64(8))) & np.uint64(0x100F00F00F00F00F)
    x = (x | (x << np.uint64(4))) & np.uint64(0x10C30C30C30C30C3)
    x = (x | (x << np.uint64(2))) & np.uint64(0x1249249249249249)
    return x


@njit(parallel=True, cache=True, nogil=True)
def _interleave(t, lo, span):
    """(T,) uint64 63-bit Morton codes of the centroids of (T, 3, 3) triangles in the box ``lo + [0, span]``."""
    out = np.empty(t.shape[0], np.uint64)
    top = float((1 << 21) - 1)
    for i in prange(t.shape[0]):
        code = np.uint64(0)
        for k in range(3):
            c = (t[i, 0, k] + t[i, 1, k] + t[i, 2, k]) / 3.0
            q = np.uint64(min(max((c - lo[k]) / span[k], 0.0), 1.0) * top)
            code |= _spread(q) << np.uint64(2 - k)
        out[i] = code
    return out


@njit(cache=True, nogil=True)
def _twins(corner, n_vert):
    """(T, 3) int32: for half-edge ``k`` of triangle ``i`` (corner k -> k+1) the twin triangle, or -1.

    Twins are paired only where exactly two half-edges share an undirected
    edge and run in opposite directions.  Half-edges are bucketed by their
    smaller vertex (a counting sort, linear time); each bucket is tiny.
    """
    n = corner.shape[0]
    start = np.zeros(n_vert + 1, np.int64)
    for i in range(n):
        for k in range(3):
            start[min(corner[i, k], corner[i, (k + 1) % 3]) + 1] += 1
    for v in range(n_vert):
        start[v + 1] += start[v]
    fill = start[:-1].copy()
    bucket = np.empty(3 * n, np.int64)
    for i in range(n):
        for k in range(3):
            v = min(corner[i, k], corner[i, (k + 1) % 3])
            bucket[fill[v]] = 3 * i + k
            fill[v] += 1
    twin = np.full((n, 3), -1, np.int32)
    for v in range(n_vert):
        s, e = start[v], start[v + 1]
        for x in range(s, e):
            h0 = bucket[x]
            i0, k0 = h0 // 3, h0 % 3
            a0, b0 = corner[i0, k0], corner[i0, (k0 + 1) % 3]
            other = max(a0, b0)
            mate, count = -1, 0
            for y in range(s, e):
                h1 = bucket[y]
                i1, k1 = h1 // 3, h1 % 3
                if max(corner[i1, k1], corner[i1, (k1 + 1) % 3]) == other:
                    count += 1
                    if h1 != h0:
                        mate = h1
            if count == 2:
                i1, k1 = mate // 3, mate % 3
                if corner[i1, (k1 + 1) % 3] == a0 and i1 != i0:
                    twin[i0, k0] = i1
    return twin


@njit(cache=True, nogil=True)
def _build_tree(codes, t, leaf_size):
    """Top-down split of the Morton-sorted range; boxes bottom-up.  Returns (box, child, span, n_nodes)."""
    n = codes.shape[0]
    cap = 2 * n + 1
    box = np.empty((cap, 6))
    child = np.full((cap, 2), -1, np.int32)
    span = np.empty((cap, 2), np.int32)
    stack = np.empty(256, np.int64)
    span[0, 0], span[0, 1] = 0, n
    n_nodes = 1
    top = 0
    stack[0] = 0
    while top >= 0:
        node = stack[top]
        top -= 1
        s, e = span[node, 0], span[node, 1]
        if e - s <= leaf_size:
            continue
        split = (s + e) // 2
        diff = codes[s] ^ codes[e - 1]
        if diff != 0:
            bit = np.uint64(1) << np.uint64(63 - _clz(diff))
            lo, hi = s + 1, e - 1  # first index with the bit set
            while lo < hi:
                mid = (lo + hi) // 2
                if codes[mid] & bit:
                    hi = mid
                else:
                    lo = mid + 1
            # keep the tree's depth logarithmic: a very lopsided Morton split becomes a middle one
            if min(lo - s, e - lo) * 16 >= e - s:
                split = lo
        for side in range(2):
            c = n_nodes
            n_nodes += 1
            child[node, side] = c
            span[c, 0], span[c, 1] = (s, split) if side == 0 else (split, e)
            top += 1
            stack[top] = c
    for node in range(n_nodes - 1, -1, -1):  # children have larger indices than their parent
        if child[node, 0] < 0:
            for k in range(3):
                box[node, 2 * k] = np.inf
                box[node, 2 * k + 1] = -np.inf
            for i in range(span[node, 0], span[node, 1]):
                for v in range(3):
                    for k in range(3):
                        box[node, 2 * k] = min(box[node, 2 * k], t[i, v, k])
                        box[node, 2 * k + 1] = max(box[node, 2 * k + 1], t[i, v, k])
        else:
            l, r = child[node, 0], child[node, 1]
            for k in range(3):
                box[node, 2 * k] = min(box[l, 2 * k], box[r, 2 * k])
                box[node, 2 * k + 1] = max(box[l, 2 * k + 1], box[r, 2 * k + 1])
    return box, child, span, n_nodes


@njit(cache=True, nogil=True)
def _clz(x):
    n = 0
    for b in range(63, -1, -1):
        if x & (np.uint64(1) << np.uint64(b)):
            return n
        n += 1
    return 64


@njit(parallel=True, cache=True, nogil=True)
def _cones_and_counts(span, rec, twin, min_cluster, max_edges, cone, counts):
    """Normal cones and boundary-edge counts of the nodes that become clusters (others keep cos = -2)."""
    for node in prange(span.shape[0]):
        s, e = span[node, 0], span[node, 1]
        if e - s < min_cluster:
            continue
        ax, ay, az = 0.0, 0.0, 0.0
        for i in range(s, e):
            ax += rec[i, 9]
            ay += rec[i, 10]
            az += rec[i, 11]
        length = np.sqrt(ax * ax + ay * ay + az * az)
        if not length > 0.0:
            continue
        ax, ay, az = ax / length, ay / length, az / length
        cmin = 1.0
        for i in range(s, e):
            cmin = min(cmin, ax * rec[i, 9] + ay * rec[i, 10] + az * rec[i, 11])
        if not cmin > 1e-6:
            continue  # normals spread over a half-space or more: no point faces all of them one way
        count = 0
        for i in range(s, e):
            for k in range(3):
                tw = twin[i, k]
                if tw < s or tw >= e:
                    count += 1
        if count > max_edges * (e - s):
            continue
        # the cone's half-angle, widened a little against rounding of the normals
        c = min(cmin, 1.0) * (1.0 - 1e-9)
        cone[node, 0], cone[node, 1], cone[node, 2] = ax, ay, az
        cone[node, 3] = c
        cone[node, 4] = np.sqrt(max(0.0, 1.0 - c * c))
        counts[node] = count


@njit(parallel=True, cache=True, nogil=True)
def _fill_edges(span, cone, twin, corner, edge_offsets, edges):
    for node in prange(span.shape[0]):
        if cone[node, 3] < -1.0:
            continue
        s, e = span[node, 0], span[node, 1]
        m = edge_offsets[node]
        for i in range(s, e):
            for k in range(3):
                tw = twin[i, k]
                if tw < s or tw >= e:
                    edges[m, 0] = corner[i, k]
                    edges[m, 1] = corner[i, (k + 1) % 3]
                    m += 1
