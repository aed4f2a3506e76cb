"""The cluster hierarchy: a bounding-volume tree of facing clusters in light space (docs/design.md §9).

The scaling engine's data structure: a light-independent :class:`Topology`
built once per scene, and per light a :class:`Hierarchy` adding its
light-local records and boxes (:func:`for_light`).  Triangles are
ordered along a Morton (Z-order) curve of their centroids in world
coordinates; every node of the tree is a contiguous range of that order,
split where the Morton codes first differ (Karras 2012), so a node is a
spatially compact patch of surface.

Each node stores

* its light-local bounding box (for depth, frustum and coverage culling)
  and its world-space box (for testing the segments to the last few
  visible luxels),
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
from numba import njit

from .light_space import to_light
from .parallel import for_ranges

#: most triangles in a leaf
LEAF_SIZE = 4
RUN_SCAN = 32  # how far a middle split of the tree looks for the end of a run of equal codes (_build_tree)

#: smallest node that gets a boundary (smaller ones are cheaper as triangles)
MIN_CLUSTER = 8

#: first column of a node's row read as ``Hierarchy.links`` (after the 12 float32 of its two boxes)
LINK = 12

#: boundary edges per run with a box of its own (the fill skips a run whose image crosses no luxel row)
EDGE_CHUNK = 16

#: a closed solid of at most this many vertices that is convex is projected as one polygon, the convex hull of
#: its vertices' images, instead of triangle by triangle (a building's box: 8); at most the polygon buffers' size
HULL_MAX_VERTS = 16

#: a node becomes a cluster only if its boundary has at most this many edges per triangle
#: (a triangle soup keeps 3 per triangle and gains nothing from being filled as one)
MAX_EDGES_PER_TRIANGLE = 1.5


class Topology(NamedTuple):
    """The light-independent part of a hierarchy: tree, world boxes, normal cones, boundaries.

    Built once per scene (:func:`build_topology`) and shared by its lights.

    Attributes
    ----------
    order : (T,) int64
        Caster triangle of each position in leaf order (degenerate ones left out).
    vert : (V, 3) float64
        World vertices welded by exact position; ``corner`` (T, 3) int32 indexes them.
    corner : (T, 3) int32
    child : (N, 2) int32
        Children of each node; ``-1, -1`` for a leaf.  Node 0 is the root.
    span : (N, 2) int32
        First and one-past-last position of each node.
    wbox : (N, 6) float32
        World box ``x_min, x_max, y_min, y_max, z_min, z_max`` of each node,
        rounded outward.
    cluster : (N,) int32
        Index of the node's cluster record, or -1 when the node is no cluster.
    cone : (C, 10) float64
        Per cluster: unit normal-cone axis (world), ``cos`` and ``sin`` of its
        half-angle, the centre (3) of the node's world box, the largest
        distance ``|n_t . (c - x)|`` of that centre from a triangle's plane,
        and the radius of a sphere about it around the box.
    edge_offsets : (C + 1,) int64
        Cluster ``k``'s boundary edges are ``edges[edge_offsets[k]:edge_offsets[k+1]]``.
    edges : (E, 2) int32
        Directed boundary edges (indices into ``vert``), each in its
        triangle's vertex order.
    solid : (T,) int32
        Per position in leaf order: the closed surface (*solid*) the
        triangle belongs to, or -1.  A solid is an edge-connected set of
        triangles every half-edge of which has a clean twin in it: a closed,
        consistently oriented surface (a building, a watertight scan).
    solid_box : (S, 6) float64
        World box ``x_min, x_max, .. z_max`` of each solid's vertices.
    cluster_solid : (C,) int32
        Per cluster: the solid every one of its triangles belongs to, or -1.
    hull_offsets : (S + 1,) int64
        Solid ``s`` is convex, with at most ``HULL_MAX_VERTS`` vertices, iff
        ``hull_offsets[s] < hull_offsets[s + 1]``: those vertices are
        ``hull_verts[hull_offsets[s]:hull_offsets[s + 1]]`` (indices into
        ``vert``), and every one lies on the inner side of every triangle's
        plane (:func:`_convex_solids`).
    hull_verts : (K,) int32
    """

    order: np.ndarray
    vert: np.ndarray
    corner: np.ndarray
    child: np.ndarray
    span: np.ndarray
    wbox: np.ndarray
    cluster: np.ndarray
    cone: np.ndarray
    edge_offsets: np.ndarray
    edges: np.ndarray
    solid: np.ndarray
    solid_box: np.ndarray
    cluster_solid: np.ndarray
    hull_offsets: np.ndarray
    hull_verts: np.ndarray


class Hierarchy(NamedTuple):
    """A light's cluster hierarchy: the scene's :class:`Topology` plus this light's records and boxes.

    What the walk reads of a node sits in one 64-byte row (one cache line):
    ``nodes[k, :12]`` its boxes and ``links[k, LINK:]`` its children and
    cluster, two views of the same memory.

    Attributes
    ----------
    plane : (T, 6) float64
        Per triangle in leaf order (light-local): unit normal ``(na, nb, nd)``,
        offset ``n . vertex0``, and the min / max over the luxels' clip
        rectangle of the light plane's signed distance (plane-side culling).
    corner : (T, 3) int32
        Its vertices, indices into ``vert``.
    tri_index : (T,) int64
        Index of each triangle in the caster array it was built from.
    vert : (V, 3) float64
        Light-local vertices (welded) of the triangles and boundary edges.
    nodes : (N, 16) float32
        Per node: its light-local box ``a_min, a_max, b_min, b_max, d_min,
        d_max`` (scene units), then its world box ``x_min .. z_max`` (tight where
        the light-local one is not: walls aligned with the world axes), both
        rounded outward; columns ``LINK ..`` belong to ``links``.
    links : (N, 16) int32
        The same memory as ``nodes``, read as integers in columns ``LINK +
        0 .. 3``: ``left, right`` children, or for a leaf ``-1 - first, end``
        (its records); its cluster index (-1: none); the convex solid that
        holds every triangle of the node, or -1 (:func:`_hull_subtrees`).
    frame : (4, 3) float64
        The light's centre and ``u, v, w`` axes (rows): light-local to world.
    span : (N, 2) int32
        First and one-past-last record of each node (for explanations).
    cone, edge_offsets, edges :
        As in :class:`Topology`, indexed by a node's cluster.
    chunk_box : (ceil(E / EDGE_CHUNK), 6) float32
        Light-local box (rounded outward) of each run of ``EDGE_CHUNK``
        consecutive boundary edges: a run whose image crosses no luxel row is
        skipped whole by the fill.
    solid : (T,) int32
        Per record: its solid (:class:`Topology`), or -1 also where the solid
        reaches the light plane (``d <= 0``), so the luxels may lie inside it.
    solid_box : (S, 6) float64
        World box of each solid (:class:`Topology`): a point outside it is
        outside the solid, and the walk skips the solid's triangles that
        face away from the point (docs/design.md §9).
    cluster_solid : (C,) int32
        Per cluster: its solid (:class:`Topology`), or -1 also where that
        solid reaches the light plane; the walk skips such a cluster whole
        when it faces away from a point outside the solid's box.
    hull_offsets, hull_verts :
        As in :class:`Topology`: a convex solid's vertices.
    hull_side : (S,) float64
        Per convex solid, the side of its triangles' light-local planes
        (``plane``) that it lies on, -1 or +1 (0 for the other solids): a
        point and a light all strictly on the other side of one of them see
        past the whole solid.
    solid_depth : (S, 2) float64
        Least and greatest light-local depth of each convex solid's vertices
        (NaN for the other solids): a convex solid wholly between the light
        and a point outside its box is projected as one polygon.
    """

    plane: np.ndarray
    corner: np.ndarray
    tri_index: np.ndarray
    vert: np.ndarray
    nodes: np.ndarray
    links: np.ndarray
    frame: np.ndarray
    span: np.ndarray
    cone: np.ndarray
    edge_offsets: np.ndarray
    edges: np.ndarray
    chunk_box: np.ndarray
    solid: np.ndarray
    solid_box: np.ndarray
    cluster_solid: np.ndarray
    hull_offsets: np.ndarray
    hull_verts: np.ndarray
    hull_side: np.ndarray
    solid_depth: np.ndarray

    @property
    def n_nodes(self):
        return len(self.nodes)

    @property
    def box(self):
        """(N, 6) light-local boxes."""
        return self.nodes[:, :6]

    @property
    def wbox(self):
        """(N, 6) world boxes."""
        return self.nodes[:, 6:LINK]

    @property
    def child(self):
        """(N, 2) children, -1 for a leaf."""
        c = self.links[:, LINK:LINK + 2].copy()
        c[self.links[:, LINK] < 0] = -1
        return c

    @property
    def cluster(self):
        """(N,) cluster index of each node, -1 for none."""
        return self.links[:, LINK + 2]

    @property
    def nbytes(self):
        """Bytes of every array (the memory the hierarchy adds beyond the scene's meshes); ``links`` shares
        the memory of ``nodes``."""
        return int(sum(a.nbytes for name, a in zip(self._fields, self) if name != "links"))


def build_topology(vertices, faces, scale, degenerate_area, leaf_size=LEAF_SIZE, min_cluster=MIN_CLUSTER):
    """The light-independent tree of caster triangles (see :class:`Topology`).

    Parameters
    ----------
    vertices : (V, 3) float64
        World vertices of the caster meshes (scene units).
    faces : (T, 3) int
        Vertex indices of each caster triangle, in caster order.
        Vertices at the same position are welded, so unwelded meshes still
        share their edges.  Degenerate triangles (area below
        ``(degenerate_area * scale)**2``) are left out.
    scale : float
        Scene size (scene units).
    leaf_size, min_cluster : int
        Tree shape (speed only: results depend on them only at exact ties, docs/design.md §9).
    """
    vert, all_corners, keep = _welded(vertices, faces, scale, degenerate_area)
    if len(keep) == 0:
        return Topology(keep.astype(np.int64), np.zeros((0, 3)), np.zeros((0, 3), np.int32),
                        np.full((1, 2), -1, np.int32), np.zeros((1, 2), np.int32), np.full((1, 6), np.nan, np.float32),
                        np.full(1, -1, np.int32), np.zeros((0, 10)), np.zeros(1, np.int64), np.zeros((0, 2), np.int32),
                        np.zeros(0, np.int32), np.zeros((0, 6)), np.zeros(0, np.int32), np.zeros(1, np.int64),
                        np.zeros(0, np.int32))
    codes = _morton_codes(vert, all_corners, keep)
    order = np.argsort(codes, kind="stable")
    codes = codes[order]
    order = keep[order].astype(np.int64)
    corner = np.ascontiguousarray(all_corners[order])
    del all_corners
    vert, corner = _renumber(vert, corner)  # and again in leaf order, for the walk's reads
    twin = _twins(corner, len(vert))
    solid, n_solid = _solids(twin)
    hull_offsets, hull_verts = _convex_solids(solid, n_solid, vert, corner, HULL_MAX_VERTS, 1e-12 * scale)
    # a convex solid's triangles in one run, under the code of its first: the tree then holds each such solid (a
    # building's box) in a subtree of its own, which the walk takes whole (its hull) without opening it
    codes, perm = _solid_runs(codes, solid, hull_offsets)
    if perm is not None:
        order, corner, solid = order[perm], np.ascontiguousarray(corner[perm]), solid[perm]
        twin = _permute_twins(twin, perm)
    child, span, n_nodes = _build_tree(codes, int(max(1, leaf_size)))
    child, span = child[:n_nodes], span[:n_nodes]
    wbox = _outward32(_leaf_boxes(child, span, vert, corner))
    normals = _unit_normals(vert, corner)
    counts = np.empty(n_nodes, np.int64)  # boundary edges of each cluster, -1 for other nodes
    for_ranges(_cluster_counts, n_nodes, (span, normals, twin, int(min_cluster), MAX_EDGES_PER_TRIANGLE, counts),
               min_size=1024)
    is_cluster = counts >= 0
    cluster = np.full(n_nodes, -1, np.int32)
    nodes = np.nonzero(is_cluster)[0]
    cluster[nodes] = np.arange(len(nodes), dtype=np.int32)
    cone = np.empty((len(nodes), 10))
    for_ranges(_cones, len(nodes), (nodes, span, normals, wbox, vert, corner, cone), min_size=256)
    edge_offsets = np.zeros(len(nodes) + 1, np.int64)
    np.cumsum(counts[nodes], out=edge_offsets[1:])
    edges = np.empty((edge_offsets[-1], 2), np.int32)
    for_ranges(_fill_edges, n_nodes, (span, cluster, twin, corner, len(vert), edge_offsets, edges), min_size=1024)
    solid_box = _solid_boxes(solid, n_solid, vert, corner)
    return Topology(order, vert, corner, child, span, wbox, cluster, cone, edge_offsets, edges, solid, solid_box,
                    _cluster_solids(solid, span[nodes]), hull_offsets, hull_verts)


def _solid_runs(codes, solid, hull_offsets):
    """Sorted ``codes`` (T,) uint64 with every triangle of a convex solid (one with a hull) given the code of
    the solid's first triangle, and the stable permutation that sorts them (None when it is the identity)."""
    has_hull = np.zeros(len(hull_offsets), bool)
    has_hull[:-1] = np.diff(hull_offsets) > 0
    inside = (solid >= 0) & has_hull[solid]
    if not inside.any():
        return codes, None
    first = np.full(len(hull_offsets), len(codes), np.int64)
    np.minimum.at(first, solid[inside], np.nonzero(inside)[0])
    new = codes.copy()
    new[inside] = codes[first[solid[inside]]]
    perm = np.argsort(new, kind="stable")
    if np.array_equal(perm, np.arange(len(perm))):
        return new, None
    return new[perm], perm


def _permute_twins(twin, perm):
    """``twin`` (T, 3) (a triangle index per edge, -1: none) for the triangles taken in the order ``perm``."""
    inv = np.empty(len(perm), np.int64)
    inv[perm] = np.arange(len(perm))
    t = twin[perm]
    return np.where(t >= 0, inv[np.maximum(t, 0)], t).astype(twin.dtype)


def _welded(vertices, faces, scale, degenerate_area):
    """Welded vertices (V, 3), every face's corners (F, 3) in them, and the faces kept (not degenerate), for
    :func:`build_topology` and :func:`convex_solid_faces`."""
    vertices = np.ascontiguousarray(np.asarray(vertices, np.float64).reshape(-1, 3) + 0.0)  # -0.0 -> 0.0
    faces = np.ascontiguousarray(np.asarray(faces, np.int64).reshape(-1, 3))
    vert, remap = _weld(vertices)
    # vertices numbered in the order the faces first use them: each pass over the faces below then reads them
    # nearly in order (a refined mesh appends its new vertices far from the faces that use them)
    vert, all_corners = _renumber(vert, _remap_faces(remap, faces))
    keep = np.nonzero(_areas2(vert, all_corners) > 2 * (degenerate_area * scale) ** 2)[0]
    return vert, all_corners, keep


def convex_solid_faces(vertices, faces, scale, degenerate_area):
    """The convex solids of caster meshes, as :func:`build_topology` finds them, without the rest of a Topology
    (a quarter of its time): what a point light's grid needs (:func:`.point_grid.convex_back_faces`).

    Returns
    -------
    face_solid : (F,) int32
        Per face (caster order), its convex solid, or -1 (not in a convex solid, or degenerate).
    vert : (V, 3) float64
        Welded world vertices.
    corner : (F, 3) int64
        Each face's vertices in ``vert``.
    hull_offsets, hull_verts :
        As in :class:`Topology` (solid ``s`` is convex iff ``hull_offsets[s] < hull_offsets[s + 1]``).
    """
    vert, all_corners, keep = _welded(vertices, faces, scale, degenerate_area)
    corner = np.ascontiguousarray(all_corners[keep])
    solid, n_solid = _solids(_twins(corner, len(vert)))
    hull_offsets, hull_verts = _convex_solids(solid, n_solid, vert, corner, HULL_MAX_VERTS, 1e-12 * scale)
    has_hull = np.zeros(n_solid + 1, bool)  # (the last entry for solid -1)
    has_hull[:-1] = np.diff(hull_offsets) > 0
    convex = has_hull[solid]
    face_solid = np.full(len(all_corners), -1, np.int32)
    face_solid[keep[convex]] = solid[convex]
    return face_solid, vert, all_corners, hull_offsets, hull_verts


def _hull_subtrees(solid, spans, hull_offsets):
    """(N,) int32: per node, the convex solid (one with a hull) that holds every triangle of its span ``spans``
    (N, 2) in leaf order, or -1; ``solid`` is a light's (:func:`_solids_for_light`), so a solid reaching the
    light plane holds none."""
    s = _cluster_solids(solid, spans)
    if len(hull_offsets) > 1:
        has_hull = np.diff(hull_offsets) > 0
        s = np.where(s >= 0, np.where(has_hull[np.maximum(s, 0)], s, -1), -1)
    return s.astype(np.int32)


def _cluster_solids(solid, spans):
    """(C,) int32: the solid of each span ``spans`` (C, 2) of leaf-order triangles when one solid holds all
    of them, else -1 (no run of ``solid`` changes value inside the span)."""
    if len(spans) == 0 or len(solid) == 0:
        return np.full(len(spans), -1, np.int32)
    changes = np.concatenate([[0], np.cumsum(solid[1:] != solid[:-1])])
    first = solid[spans[:, 0]]
    one = (first >= 0) & (changes[spans[:, 1] - 1] == changes[spans[:, 0]])
    return np.where(one, first, -1).astype(np.int32)


def for_light(topology, frame, light_clip):
    """The :class:`Hierarchy` of one light from a scene's :class:`Topology`.

    Parameters
    ----------
    topology : Topology
    frame : LightFrame
        The light's centre and axes (:mod:`.light_space`).
    light_clip : (4,) float64
        The luxels' clip rectangle (for the records' culling bounds).
    """
    top = topology
    fr = np.ascontiguousarray(np.stack([frame.center, frame.u, frame.v, frame.w]).astype(np.float64))
    vert = np.ascontiguousarray(to_light(top.vert, frame))
    plane = np.empty((len(top.corner), 6))
    for_ranges(_planes, len(top.corner), (vert, top.corner, np.asarray(light_clip, np.float64), plane),
               min_size=16384)
    nodes = np.empty((len(top.child), 16), np.float32)
    links = nodes.view(np.int32)
    _node_rows(_outward32(_leaf_boxes(top.child, top.span, vert, top.corner)), top.wbox, top.child, top.span,
               top.cluster, nodes, links)
    chunk_box = _outward32(_chunk_boxes(vert, top.edges, EDGE_CHUNK))
    solid = _solids_for_light(top.solid, len(top.solid_box), vert, top.corner)
    # a cluster's solid survives for this light when the solid does (it is dropped whole or kept whole)
    alive = np.zeros(len(top.solid_box) + 1, bool)
    alive[top.solid[solid >= 0]] = True
    cs = top.cluster_solid
    cluster_solid = np.where((cs >= 0) & alive[cs], cs, -1).astype(np.int32)
    links[:, LINK + 3] = _hull_subtrees(solid, top.span, top.hull_offsets)
    return Hierarchy(plane, top.corner, top.order, vert, nodes, links, fr, top.span, top.cone, top.edge_offsets,
                     top.edges, chunk_box, solid, top.solid_box, cluster_solid, top.hull_offsets, top.hull_verts,
                     _hull_sides(plane, top.solid, top.hull_offsets, top.hull_verts, vert),
                     _hull_depths(top.hull_offsets, top.hull_verts, vert))


@njit(cache=True, nogil=True)
def _solids(twin):
    """Closed components of the triangles: (T,) int32 solid of each (-1: its component is not closed), count.

    Triangles are joined across their clean twins (union-find); a component
    is a solid when every half-edge of its triangles has a twin.
    """
    n = twin.shape[0]
    parent = np.arange(n)
    for i in range(n):
        for k in range(3):
            j = twin[i, k]
            if j > i:
                a, b = i, j
                while parent[a] != a:
                    parent[a] = parent[parent[a]]
                    a = parent[a]
                while parent[b] != b:
                    parent[b] = parent[parent[b]]
                    b = parent[b]
                if a != b:
                    parent[max(a, b)] = min(a, b)
    closed = np.ones(n, np.bool_)
    for i in range(n):
        r = i
        while parent[r] != r:
            r = parent[r]
        parent[i] = r
        if twin[i, 0] < 0 or twin[i, 1] < 0 or twin[i, 2] < 0:
            closed[r] = False
    label = np.full(n, -1, np.int32)
    solid = np.full(n, -1, np.int32)
    n_solid = 0
    for i in range(n):
        r = parent[i]
        if closed[r]:
            if label[r] < 0:
                label[r] = n_solid
                n_solid += 1
            solid[i] = label[r]
    return solid, n_solid


@njit(cache=True, nogil=True)
def _convex_solids(solid, n_solid, vert, corner, max_verts, tol):
    """``hull_offsets`` (S + 1,) int64 and ``hull_verts`` (K,) int32 of :class:`Topology`.

    A solid qualifies when it has at most ``max_verts`` distinct vertices
    and every one of them lies within ``tol`` (scene units) of the inner
    side of every one of its triangles' planes, the inner side being the
    same one (outward or inward orientation) for all.  A closed surface
    with that property bounds the convex hull of its vertices, so a
    segment crosses one of its triangles iff it meets that hull (up to
    segments that only graze it: ties).
    """
    count = np.zeros(n_solid + 1, np.int64)  # triangles per solid, then where each solid's run starts
    for i in range(solid.shape[0]):
        if solid[i] >= 0:
            count[solid[i] + 1] += 1
    for s in range(n_solid):
        count[s + 1] += count[s]
    by_solid = np.empty(count[n_solid], np.int64)
    fill = count[:-1].copy()
    for i in range(solid.shape[0]):
        if solid[i] >= 0:
            by_solid[fill[solid[i]]] = i
            fill[solid[i]] += 1
    offsets = np.zeros(n_solid + 1, np.int64)
    verts = np.empty(max_verts * n_solid, np.int32)
    mine = np.empty(max_verts, np.int32)
    k = 0
    for s in range(n_solid):
        t0, t1 = count[s], count[s + 1]
        n = 0
        ok = t1 - t0 <= 3 * max_verts
        for q in range(t0, t1):
            if not ok:
                break
            for c in range(3):
                v = corner[by_solid[q], c]
                known = False
                for m in range(n):
                    if mine[m] == v:
                        known = True
                        break
                if not known:
                    if n == max_verts:
                        ok = False
                        break
                    mine[n] = v
                    n += 1
        side = 0.0  # +1: every vertex behind every plane (outward normals); -1: in front of them (inward)
        for q in range(t0, t1):
            if not ok:
                break
            i = by_solid[q]
            a = corner[i, 0]
            nx, ny, nz = _cross(vert, corner, i)
            length = np.sqrt(nx * nx + ny * ny + nz * nz)
            if not length > 0.0:
                ok = False
                break
            for m in range(n):
                h = (nx * (vert[mine[m], 0] - vert[a, 0]) + ny * (vert[mine[m], 1] - vert[a, 1])
                     + nz * (vert[mine[m], 2] - vert[a, 2])) / length
                if abs(h) <= tol:
                    continue
                sign = -1.0 if h > 0.0 else 1.0
                if side == 0.0:
                    side = sign
                elif sign != side:
                    ok = False
                    break
        if ok and n >= 4 and side != 0.0:
            for m in range(n):
                verts[k] = mine[m]
                k += 1
        offsets[s + 1] = k
    return offsets, verts[:k].copy()


@njit(cache=True, nogil=True)
def _hull_sides(plane, solid, hull_offsets, hull_verts, vert):
    """(S,) float64 ``Hierarchy.hull_side``: the sign of each convex solid's vertex centroid (strictly inside it)
    against the plane of one of its triangles (light-local ``plane`` (T, 6), ``vert``); 0 for the other solids."""
    n_solid = hull_offsets.shape[0] - 1
    out = np.zeros(n_solid)
    for t in range(solid.shape[0]):
        s = solid[t]
        if s < 0 or out[s] != 0.0 or hull_offsets[s + 1] == hull_offsets[s]:
            continue
        ca, cb, cd = 0.0, 0.0, 0.0
        for q in range(hull_offsets[s], hull_offsets[s + 1]):
            v = hull_verts[q]
            ca, cb, cd = ca + vert[v, 0], cb + vert[v, 1], cd + vert[v, 2]
        k = 1.0 / (hull_offsets[s + 1] - hull_offsets[s])
        h = plane[t, 0] * ca * k + plane[t, 1] * cb * k + plane[t, 2] * cd * k - plane[t, 3]
        if h != 0.0:
            out[s] = 1.0 if h > 0.0 else -1.0
    return out


@njit(cache=True, nogil=True)
def _hull_depths(hull_offsets, hull_verts, vert):
    """(S, 2) least and greatest depth (``vert[:, 2]``) of each convex solid's vertices; NaN for the others."""
    n_solid = hull_offsets.shape[0] - 1
    out = np.full((n_solid, 2), np.nan)
    for s in range(n_solid):
        if hull_offsets[s + 1] > hull_offsets[s]:
            lo, hi = np.inf, -np.inf
            for q in range(hull_offsets[s], hull_offsets[s + 1]):
                d = vert[hull_verts[q], 2]
                lo, hi = min(lo, d), max(hi, d)
            out[s, 0], out[s, 1] = lo, hi
    return out


@njit(cache=True, nogil=True)
def _box_empty(box, r):
    """Row ``r`` of (N, 6) boxes ``[lo, hi, lo, hi, lo, hi]`` made empty (every low +inf, every high -inf)."""
    for k in range(3):
        box[r, 2 * k] = np.inf
        box[r, 2 * k + 1] = -np.inf


@njit(cache=True, nogil=True)
def _box_add(box, r, vert, v):
    """Row ``r`` of (N, 6) boxes grown to hold point ``vert[v]``."""
    for k in range(3):
        box[r, 2 * k] = min(box[r, 2 * k], vert[v, k])
        box[r, 2 * k + 1] = max(box[r, 2 * k + 1], vert[v, k])


@njit(cache=True, nogil=True)
def _solid_boxes(solid, n_solid, vert, corner):
    """(S, 6) boxes of the solids' vertices (in ``vert``'s coordinates)."""
    box = np.empty((n_solid, 6))
    for s in range(n_solid):
        _box_empty(box, s)
    for i in range(solid.shape[0]):
        if solid[i] >= 0:
            for c in range(3):
                _box_add(box, solid[i], vert, corner[i, c])
    return box


@njit(cache=True, nogil=True)
def _solids_for_light(solid, n_solid, vert, corner):
    """The solids of :class:`Topology` that lie wholly in front of the light plane (light-local ``vert``,
    every vertex at ``d > 0``; the luxels, at ``d = 0``, are then outside them); -1 for the others."""
    ahead = np.ones(n_solid, np.bool_)
    for i in range(solid.shape[0]):
        s = solid[i]
        if s >= 0:
            for c in range(3):
                if not vert[corner[i, c], 2] > 0.0:
                    ahead[s] = False
    out = solid.copy()
    for i in range(solid.shape[0]):
        if out[i] >= 0 and not ahead[out[i]]:
            out[i] = -1
    return out


@njit(cache=True, nogil=True)
def _node_rows(box, wbox, child, span, cluster, nodes, links):
    """Fill the (N, 16) rows of :class:`Hierarchy` (``nodes`` float32 and ``links``, its int32 view): light-local
    and world boxes, children or a leaf's records, cluster."""
    for k in range(nodes.shape[0]):
        for c in range(6):
            nodes[k, c] = box[k, c]
            nodes[k, 6 + c] = wbox[k, c]
        if child[k, 0] < 0:
            links[k, LINK], links[k, LINK + 1] = -1 - span[k, 0], span[k, 1]
        else:
            links[k, LINK], links[k, LINK + 1] = child[k, 0], child[k, 1]
        links[k, LINK + 2] = cluster[k]
        links[k, LINK + 3] = -1  # (the convex solid of the node: set by for_light)


@njit(cache=True, nogil=True)
def _planes(i0, i1, vert, corner, clip, out):
    """Rows ``i0 .. i1 - 1`` of the (T, 6) light-local planes and culling bounds ``out`` of the triangles (see
    :class:`Hierarchy`)."""
    for i in range(i0, i1):
        v0, v1, v2 = corner[i, 0], corner[i, 1], corner[i, 2]
        e10, e11, e12 = vert[v1, 0] - vert[v0, 0], vert[v1, 1] - vert[v0, 1], vert[v1, 2] - vert[v0, 2]
        e20, e21, e22 = vert[v2, 0] - vert[v0, 0], vert[v2, 1] - vert[v0, 1], vert[v2, 2] - vert[v0, 2]
        na, nb, nd = e11 * e22 - e12 * e21, e12 * e20 - e10 * e22, e10 * e21 - e11 * e20
        length = np.sqrt(na * na + nb * nb + nd * nd)
        if length > 0.0:
            na, nb, nd = na / length, nb / length, nd / length
        o = na * vert[v0, 0] + nb * vert[v0, 1] + nd * vert[v0, 2]
        lo, hi = np.inf, -np.inf
        for cx in (clip[0], clip[1]):
            for cy in (clip[2], clip[3]):
                sd = na * cx + nb * cy - o
                lo, hi = min(lo, sd), max(hi, sd)
        out[i, 0], out[i, 1], out[i, 2], out[i, 3], out[i, 4], out[i, 5] = na, nb, nd, o, lo, hi


@njit(cache=True, nogil=True)
def _leaf_boxes(child, span, vert, corner):
    """(N, 6) boxes of the nodes over triangles (vertex indices ``corner`` into ``vert``), bottom-up."""
    n_nodes = child.shape[0]
    box = np.empty((n_nodes, 6))
    for node in range(n_nodes - 1, -1, -1):
        if child[node, 0] < 0:
            _box_empty(box, node)
            for i in range(span[node, 0], span[node, 1]):
                for c in range(3):
                    _box_add(box, node, vert, corner[i, c])
        else:
            l, r = child[node, 0], child[node, 1]
            for k in range(3):
                box[node, 2 * k] = min(box[l, 2 * k], box[r, 2 * k])
                box[node, 2 * k + 1] = max(box[l, 2 * k + 1], box[r, 2 * k + 1])
    return box


@njit(cache=True, nogil=True)
def _chunk_boxes(vert, edges, chunk):
    """(ceil(E / chunk), 6) float64 boxes of runs of ``chunk`` consecutive edges."""
    n = (edges.shape[0] + chunk - 1) // chunk
    out = np.empty((n, 6))
    for c in range(n):
        _box_empty(out, c)
        for e in range(c * chunk, min((c + 1) * chunk, edges.shape[0])):
            for end in range(2):
                _box_add(out, c, vert, edges[e, end])
    return out


def build_hierarchy(tri_world, frame, light_clip, scale, degenerate_area, leaf_size=LEAF_SIZE,
                    min_cluster=MIN_CLUSTER):
    """:func:`build_topology` then :func:`for_light`: the hierarchy of one light from (T, 3, 3) world triangles."""
    t = np.asarray(tri_world, np.float64).reshape(-1, 3, 3)
    faces = np.arange(3 * len(t)).reshape(-1, 3)
    return for_light(build_topology(t.reshape(-1, 3), faces, scale, degenerate_area, leaf_size, min_cluster),
                     frame, light_clip)


def _outward32(box):
    """(N, 6) float64 [lo, hi, lo, hi, lo, hi] -> float32 rounded outward (still bounds every point)."""
    out = np.empty(box.shape, np.float32)
    for_ranges(_outward32_range, box.shape[0], (box, out), min_size=16384)
    return out


@njit(cache=True, nogil=True)
def _outward32_range(n0, n1, box, out):
    for n in range(n0, n1):
        for k in range(6):
            x = np.float32(box[n, k])
            if k % 2 == 0 and np.float64(x) > box[n, k]:
                x = np.nextafter(x, np.float32(-np.inf))
            elif k % 2 == 1 and np.float64(x) < box[n, k]:
                x = np.nextafter(x, np.float32(np.inf))
            out[n, k] = x


@njit(cache=True, nogil=True)
def _unit_normals(vert, corner):
    """(T, 3) unit normals of the triangles (0 for degenerate ones)."""
    out = np.zeros((corner.shape[0], 3))
    for i in range(corner.shape[0]):
        na, nb, nd = _cross(vert, corner, i)
        length = np.sqrt(na * na + nb * nb + nd * nd)
        if length > 0.0:
            out[i, 0], out[i, 1], out[i, 2] = na / length, nb / length, nd / length
    return out


@njit(cache=True, nogil=True)
def _areas2(vert, corner):
    """(T,) twice the area of each triangle (vertex indices ``corner`` into ``vert``)."""
    out = np.empty(corner.shape[0])
    for i in range(corner.shape[0]):
        na, nb, nd = _cross(vert, corner, i)
        out[i] = np.sqrt(na * na + nb * nb + nd * nd)
    return out


@njit(cache=True, nogil=True)
def _cross(vert, corner, i):
    """``(v1 - v0) x (v2 - v0)`` of triangle ``i``."""
    v0, v1, v2 = corner[i, 0], corner[i, 1], corner[i, 2]
    e10, e11, e12 = vert[v1, 0] - vert[v0, 0], vert[v1, 1] - vert[v0, 1], vert[v1, 2] - vert[v0, 2]
    e20, e21, e22 = vert[v2, 0] - vert[v0, 0], vert[v2, 1] - vert[v0, 1], vert[v2, 2] - vert[v0, 2]
    return e11 * e22 - e12 * e21, e12 * e20 - e10 * e22, e10 * e21 - e11 * e20


@njit(cache=True, nogil=True)
def _remap_faces(remap, faces):
    """(T, 3) int32 ``remap[faces]``."""
    out = np.empty(faces.shape, np.int32)
    for i in range(faces.shape[0]):
        for c in range(3):
            out[i, c] = remap[faces[i, c]]
    return out


@njit(cache=True, nogil=True)
def _renumber(vert, corner):
    """Vertices renumbered by first use in ``corner`` (T, 3) int32 (unused ones dropped): (V', 3) float64
    vertices and (T, 3) int32 corners."""
    new = np.full(vert.shape[0], -1, np.int32)
    out = np.empty(corner.shape, np.int32)
    n = 0
    for i in range(corner.shape[0]):
        for c in range(3):
            v = corner[i, c]
            if new[v] < 0:
                new[v] = n
                n += 1
            out[i, c] = new[v]
    v_out = np.empty((n, 3))
    for v in range(vert.shape[0]):
        if new[v] >= 0:
            for k in range(3):
                v_out[new[v], k] = vert[v, k]
    return v_out, out


def _weld(points):
    """Points welded by exact position: (V, 3) unique points and (M,) int64 index of each point's unique one."""
    flat = np.ascontiguousarray(points.reshape(-1, 3) + 0.0)  # + 0.0 turns -0.0 into 0.0
    size = 1 << int(np.ceil(np.log2(2 * len(flat) + 2)))
    first, inverse, n_vert = _hash_weld(flat.view(np.uint64), size)
    return np.ascontiguousarray(flat[first[:n_vert]]), inverse.astype(np.int64)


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


def _morton_codes(vert, corner, keep):
    """(T,) uint64 size-extended Morton codes of the triangles' centroids in their bounding box.

    Bit 60 is clear for triangles spanning half the scene or more,
    so the few large ones (a ground plane's two) sit in a subtree of their
    own instead of inflating the boxes of every node above the small ones
    near them; the low 60 bits interleave 20 bits per axis.
    """
    parts = -(-len(keep) // BOUNDS_PART)
    part = np.empty((parts, 6))
    for_ranges(_bounds, parts, (vert, corner, keep, part))
    lo, hi = part[:, 0::2].min(axis=0), part[:, 1::2].max(axis=0)
    out = np.empty(len(keep), np.uint64)
    for_ranges(_interleave, len(keep), (vert, corner, keep, lo, np.maximum(hi - lo, 1e-300), out), min_size=16384)
    return out


#: triangles per partial box of _bounds (one per parallel item)
BOUNDS_PART = 65536

#: the code bit that is clear for triangles spanning half the scene or more (see _morton_codes)
_LARGE_BIT = np.uint64(1) << np.uint64(60)


@njit(cache=True, nogil=True)
def _bounds(r0, r1, vert, corner, keep, part):
    """Rows ``r0 .. r1 - 1`` of ``part`` (P, 6): the box of triangles ``keep[r * BOUNDS_PART:(r + 1) * BOUNDS_PART]``."""
    for r in range(r0, r1):
        _box_empty(part, r)
        for n in range(r * BOUNDS_PART, min((r + 1) * BOUNDS_PART, keep.shape[0])):
            for c in range(3):
                _box_add(part, r, vert, corner[keep[n], c])


@njit(cache=True, nogil=True)
def _spread(x):
    """Spread the low 20 bits of x so that two zero bits follow each."""
    x &= np.uint64(0xFFFFF)
    x = (x | (x << np.uint64(32))) & np.uint64(0x1F00000000FFFF)
    x = (x | (x << np.uint64(16))) & np.uint64(0x1F0000FF0000FF)
    x = (x | (x << np.uint64(8))) & np.uint64(0x100F00F00F00F00F)
    x = (x | (x << np.uint64(4))) & np.uint64(0x10C30C30C30C30C3)
    x = (x | (x << np.uint64(2))) & np.uint64(0x1249249249249249)
    return x


@njit(cache=True, nogil=True)
def _interleave(n0, n1, vert, corner, keep, lo, span, out):
    """Items ``n0 .. n1 - 1`` of ``out`` (n,) uint64: the codes (see :func:`_morton_codes`) of triangles ``keep``
    in the box ``lo + [0, span]``."""
    top = float((1 << 20) - 1)
    size = max(span[0], span[1], span[2])
    for n in range(n0, n1):
        i = keep[n]
        code = np.uint64(0)
        extent = 0.0
        for k in range(3):
            x0, x1, x2 = vert[corner[i, 0], k], vert[corner[i, 1], k], vert[corner[i, 2], k]
            c = (x0 + x1 + x2) / 3.0
            q = np.uint64(min(max((c - lo[k]) / span[k], 0.0), 1.0) * top)
            code |= _spread(q) << np.uint64(2 - k)
            extent = max(extent, max(x0, x1, x2) - min(x0, x1, x2))
        # spanning half the scene or more: first, in a subtree of their own
        out[n] = code if extent >= 0.5 * size else _LARGE_BIT | code


#: fewest points a walk reorders along a Morton curve (fewer: the sort costs more than the cache misses it saves)
ORDER_MIN = 2048


def spatial_order(points):
    """(N,) int64 permutation taking (N, 3) float64 points along a Morton curve of their box, or None for
    fewer than ``ORDER_MIN`` points.

    Queries in this order walk the same nodes one after another, so the
    tree's rows stay in cache (1.4x on random points over a 1.3 M-triangle
    city); each point's result does not depend on the order.  The curve is
    cut into about ``N`` cells (at most 2^21) and the points are sorted by
    cell with a counting sort, in linear time.
    """
    n = len(points)
    if n < ORDER_MIN:
        return None
    bits = int(min(7, max(2, np.ceil(np.log2(n) / 3.0))))
    return _morton_order(np.ascontiguousarray(points, np.float64), bits)


@njit(cache=True, nogil=True)
def _morton_order(points, bits):
    """Counting sort of the points by their Morton cell, ``bits`` bits per axis; non-finite coordinates count
    as the box's low side."""
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for n in range(points.shape[0]):
        for k in range(3):
            x = points[n, k]
            if np.isfinite(x):
                lo[k] = min(lo[k], x)
                hi[k] = max(hi[k], x)
    top = float((1 << bits) - 1)
    cell = np.empty(points.shape[0], np.int64)
    start = np.zeros((1 << (3 * bits)) + 1, np.int64)
    for n in range(points.shape[0]):
        code = np.uint64(0)
        for k in range(3):
            x = points[n, k]
            q = 0.0
            if np.isfinite(x) and hi[k] > lo[k]:
                q = min(max((x - lo[k]) / (hi[k] - lo[k]), 0.0), 1.0) * top + 0.5
            code |= _spread(np.uint64(q)) << np.uint64(2 - k)
        cell[n] = np.int64(code)
        start[cell[n] + 1] += 1
    for c in range(start.shape[0] - 1):
        start[c + 1] += start[c]
    out = np.empty(points.shape[0], np.int64)
    for n in range(points.shape[0]):
        out[start[cell[n]]] = n
        start[cell[n]] += 1
    return out


def _twins(corner, n_vert):
    """(T, 3) int32: for half-edge ``k`` of triangle ``i`` (corner k -> k+1) the twin triangle, or -1.

    Twins are paired only where exactly two half-edges share an undirected
    edge and run in opposite directions.  Half-edges are bucketed by their
    smaller vertex (a counting sort, linear time) with their larger vertex and
    direction beside them, so pairing reads each bucket contiguously; each
    bucket is tiny and the buckets are paired in parallel
    (:func:`.parallel.for_ranges`).
    """
    start, bucket, other, forward = _half_edge_buckets(corner, n_vert)
    twin = np.full((corner.shape[0], 3), -1, np.int32)
    for_ranges(_pair_buckets, n_vert, (start, bucket, other, forward, twin), min_size=1024)
    return twin


@njit(cache=True, nogil=True)
def _half_edge_buckets(corner, n_vert):
    """Counting sort of the half-edges ``3 i + k`` by their smaller vertex: bucket ``v`` is
    ``bucket[start[v]:start[v + 1]]``, with each half-edge's larger vertex in ``other`` and whether it runs
    from the smaller to the larger in ``forward``."""
    n = corner.shape[0]
    start = np.zeros(n_vert + 1, np.int64)
    for i in range(n):
        for k in range(3):
            start[min(corner[i, k], corner[i, (k + 1) % 3]) + 1] += 1
    for v in range(n_vert):
        start[v + 1] += start[v]
    fill = start[:-1].copy()
    bucket = np.empty(3 * n, np.int64)
    other = np.empty(3 * n, np.int32)
    forward = np.empty(3 * n, np.bool_)
    for i in range(n):
        for k in range(3):
            a, b = corner[i, k], corner[i, (k + 1) % 3]
            v = min(a, b)
            x = fill[v]
            bucket[x] = 3 * i + k
            other[x] = max(a, b)
            forward[x] = a < b
            fill[v] += 1
    return start, bucket, other, forward


@njit(cache=True, nogil=True)
def _pair_buckets(v0, v1, start, bucket, other, forward, twin):
    """Twins of the half-edges in buckets ``v0 .. v1 - 1`` (see :func:`_twins`)."""
    for v in range(v0, v1):
        s, e = start[v], start[v + 1]
        for x in range(s, e):
            mate, count = -1, 0
            for y in range(s, e):
                if other[y] == other[x]:
                    count += 1
                    if y != x:
                        mate = y
            # exactly two, in opposite directions (a zero-length edge never is: its triangle is degenerate)
            if count == 2 and forward[mate] != forward[x] and bucket[mate] // 3 != bucket[x] // 3:
                h0 = bucket[x]
                twin[h0 // 3, h0 % 3] = bucket[mate] // 3


@njit(cache=True, nogil=True)
def _build_tree(codes, leaf_size):
    """Top-down split of the Morton-sorted range.  Returns (child, span, n_nodes); children follow parents."""
    n = codes.shape[0]
    cap = 2 * n + 1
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
            # keep the tree's depth logarithmic: a very lopsided Morton split becomes a middle one, except
            # the split that puts the scene-spanning triangles in a subtree of their own (it happens once)
            if min(lo - s, e - lo) * 16 >= e - s or bit == _LARGE_BIT:
                split = lo
            elif codes[split - 1] == codes[split]:
                # a middle split keeps a short run of equal codes (a convex solid's, _solid_runs) on one side
                for step in range(1, RUN_SCAN):
                    if split - step > s and codes[split - step - 1] != codes[split - step]:
                        split -= step
                        break
                    if split + step < e and codes[split + step - 1] != codes[split + step]:
                        split += step
                        break
        for side in range(2):
            c = n_nodes
            n_nodes += 1
            child[node, side] = c
            span[c, 0], span[c, 1] = (s, split) if side == 0 else (split, e)
            top += 1
            stack[top] = c
    return child, span, n_nodes


@njit(cache=True, nogil=True)
def _clz(x):
    n = 0
    for b in range(63, -1, -1):
        if x & (np.uint64(1) << np.uint64(b)):
            return n
        n += 1
    return 64


@njit(cache=True, nogil=True)
def _axis_and_spread(normals, s, e):
    """Unit mean normal of triangles ``s:e`` and the smallest cosine between it and their normals."""
    ax, ay, az = 0.0, 0.0, 0.0
    for i in range(s, e):
        ax += normals[i, 0]
        ay += normals[i, 1]
        az += normals[i, 2]
    length = np.sqrt(ax * ax + ay * ay + az * az)
    if not length > 0.0:
        return 0.0, 0.0, 0.0, -1.0
    ax, ay, az = ax / length, ay / length, az / length
    cmin = 1.0
    for i in range(s, e):
        cmin = min(cmin, ax * normals[i, 0] + ay * normals[i, 1] + az * normals[i, 2])
    return ax, ay, az, cmin


@njit(cache=True, nogil=True)
def _cluster_counts(n0, n1, span, normals, twin, min_cluster, max_edges, counts):
    """Boundary-edge count of each node ``n0 .. n1 - 1`` that becomes a cluster, -1 for the others."""
    for node in range(n0, n1):
        counts[node] = -1
        s, e = span[node, 0], span[node, 1]
        if e - s < min_cluster:
            continue
        cmin = _axis_and_spread(normals, s, e)[3]
        if not cmin > 1e-6:
            continue  # normals spread over a half-space or more: no point faces all of them one way
        count = 0
        for i in range(s, e):
            for k in range(3):
                tw = twin[i, k]
                if tw < s or tw >= e:
                    count += 1
        if count <= max_edges * (e - s):
            counts[node] = count


@njit(cache=True, nogil=True)
def _cones(k0, k1, nodes, span, normals, wbox, vert, corner, cone):
    """``cone[k0:k1]`` (C, 10) per cluster node: cone axis, cos and sin of its half-angle, a centre, the
    farthest any of the node's triangles' planes passes from it and a radius around it (see Topology)."""
    for k in range(k0, k1):
        node = nodes[k]
        ax, ay, az, cmin = _axis_and_spread(normals, span[node, 0], span[node, 1])
        # the cone's half-angle, widened a little against rounding of the normals
        c = min(cmin, 1.0) * (1.0 - 1e-9)
        cone[k, 0], cone[k, 1], cone[k, 2] = ax, ay, az
        cone[k, 3] = c
        cone[k, 4] = np.sqrt(max(0.0, 1.0 - c * c))
        # the centre of the node's (outward-rounded) world box
        cx = 0.5 * (float(wbox[node, 0]) + float(wbox[node, 1]))
        cy = 0.5 * (float(wbox[node, 2]) + float(wbox[node, 3]))
        cz = 0.5 * (float(wbox[node, 4]) + float(wbox[node, 5]))
        cone[k, 5], cone[k, 6], cone[k, 7] = cx, cy, cz
        # |n_t . (c - x)| over the triangles t and their corners x: how far the planes pass from the centre
        # (on a smooth patch far less than the box's radius), enlarged against rounding
        far = 0.0
        for t in range(span[node, 0], span[node, 1]):
            for j in range(3):
                v = corner[t, j]
                far = max(far, abs(normals[t, 0] * (cx - vert[v, 0]) + normals[t, 1] * (cy - vert[v, 1])
                                   + normals[t, 2] * (cz - vert[v, 2])))
        cone[k, 8] = far * (1.0 + 1e-9)
        ex, ey, ez = float(wbox[node, 1]) - cx, float(wbox[node, 3]) - cy, float(wbox[node, 5]) - cz
        cone[k, 9] = np.sqrt(ex * ex + ey * ey + ez * ez) * (1.0 + 1e-12)


@njit(cache=True, nogil=True)
def _fill_edges(n0, n1, span, cluster, twin, corner, n_vert, edge_offsets, edges):
    """The boundary edges of the clusters among nodes ``n0 .. n1 - 1`` (each writes its own rows), in chains."""
    longest = 0
    for node in range(n0, n1):
        k = cluster[node]
        if k >= 0:
            longest = max(longest, edge_offsets[k + 1] - edge_offsets[k])
    head = np.full(n_vert, -1, np.int64)
    link = np.empty(longest, np.int64)
    taken = np.empty(longest, np.bool_)
    out = np.empty((longest, 2), np.int32)
    for node in range(n0, n1):
        k = cluster[node]
        if k < 0:
            continue
        s, e = span[node, 0], span[node, 1]
        m = edge_offsets[k]
        for i in range(s, e):
            for j in range(3):
                tw = twin[i, j]
                if tw < s or tw >= e:
                    edges[m, 0] = corner[i, j]
                    edges[m, 1] = corner[i, (j + 1) % 3]
                    m += 1
        _chain(edges, edge_offsets[k], m, head, link, taken, out)


@njit(cache=True, nogil=True)
def _chain(edges, e0, e1, head, link, taken, out):
    """Reorder the directed edges ``e0 .. e1 - 1`` (a 1-cycle) so that each edge starts, where it can, at the
    vertex the one before it ends at: the fill then projects one vertex per edge (:mod:`.winding`).

    Greedy: follow the first edge not yet taken out of the current end; where there is none (back at a
    chain's start), start a new chain at the first edge not taken.  The set of edges is unchanged, so every
    winding number is too.  Scratch: ``head`` (V,) int64, all -1 on entry and on return (per vertex, its
    first edge out not taken); ``link`` (>= n,) int64 (the next edge out of the same vertex); ``taken``
    (>= n,) bool; ``out`` (>= n, 2) int32.
    """
    n = e1 - e0
    for q in range(n - 1, -1, -1):  # each vertex's edges out, in the cluster's own order
        v = edges[e0 + q, 0]
        link[q] = head[v]
        head[v] = q
        taken[q] = False
    cur, first = -1, 0  # the edge just taken; every edge before `first` is taken
    for q in range(n):
        nxt = head[edges[e0 + cur, 1]] if cur >= 0 else -1
        if nxt < 0:
            while taken[first]:
                first += 1
            nxt = first  # the first of its vertex's edges not taken, so the head of that vertex's list
        head[edges[e0 + nxt, 0]] = link[nxt]
        taken[nxt] = True
        out[q, 0], out[q, 1] = edges[e0 + nxt, 0], edges[e0 + nxt, 1]
        cur = nxt
    for q in range(n):
        edges[e0 + q, 0], edges[e0 + q, 1] = out[q, 0], out[q, 1]
