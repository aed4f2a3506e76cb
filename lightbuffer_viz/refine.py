"""Receiver surfaces refined where shadows change (docs/design.md §13).

The mesh-space analogue of the paper's adaptive strips: start from the
receivers (or a modest uniform subdivision of them), compute the exact
occlusion at every vertex, and split the edges along which a shadow changes
until each penumbra band is resolved.  Only the splitting and the geometry
live here; the occlusion comes from a callback, so this module knows nothing
of lights or engines (:mod:`lightbuffer_viz.fields` drives it).

Splitting is *newest-vertex bisection* (Mitchell 1991; the vectorised form
of L. Chen's iFEM ``bisect``): every triangle ``(a, b, c)`` has the edge
``b-c`` opposite its "peak" ``a`` as its refinement edge, and is split
through that edge's midpoint ``m`` into ``(m, a, b)`` and ``(m, c, a)``.  A
triangle is only ever split through its refinement edge, and before a pass
the marked edges are *closed* (every triangle with a marked edge has its
refinement edge marked too), so every marked edge is split in every triangle
that has it: the mesh stays conforming (no T-junctions), orientation is kept,
and the triangles fall into finitely many similarity classes, so quality does
not degrade however deep the refinement goes.

Geometry of new vertices:

* on B-spline patches (``Mesh.has_patches``) the vertex is the patch
  evaluated at the mean ``(u, v)`` of its edge, on the true surface (or on the
  flat triangle with ``on_surface=False``), with the patch's exact normal;
* elsewhere it is the edge's midpoint, its normal the barycentric
  interpolation of the original triangle's vertex normals (the smooth
  surface the normals describe, as a renderer shades it).

Shadow-query points (:func:`query_points`) may be moved off the flat
triangles to remove the *shadow terminator* artefact: the shift of Hanika,
*Hacking the Shadow Terminator* (Ray Tracing Gems II, ch. 4, 2021) on meshes
with vertex normals, and, on patches, a lift above the facet where the true
surface dips below it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from numpy.typing import ArrayLike

    from .scene.mesh import Mesh

#: Terminator treatments (:func:`query_points`): ``"smooth"`` moves the query points toward the smooth surface
#: (Hanika's shift; patches on the true surface); ``"none"`` keeps them on the flat triangles.
TERMINATORS = ("smooth", "none")


@dataclass
class Base:
    """The receivers as given: the triangles that also cast, and the meshes they came from.

    Parameters
    ----------
    vertices : (Vb, 3) float64 ndarray
        Vertex positions (world coordinates).
    faces : (Fb, 3) int64 ndarray
        Triangles, indices into ``vertices``.
    normals : (Vb, 3) float64 ndarray
        Unit vertex normals (the smooth surface of Hanika's shift).
    part : (Fb,) int64 ndarray
        Index into ``meshes`` of each face.
    patch : (Fb,) int64 ndarray
        Patch id of each face on its mesh, -1 where the mesh has no patches.
    meshes : list of lightbuffer_viz.Mesh
        The receiving meshes (for their patches).
    lift : (P,) float64 ndarray
        Per mesh: the distance (scene units) query points are lifted along their normal.
    curved : (Fb,) bool ndarray, optional
        Faces on a smooth curved surface: on a patch, or with some vertex normal off the face's normal
        (by more than 1e-9 in cosine).  The terminator treatment touches only points in curved faces, so
        flat geometry is evaluated exactly as given.  Default: computed from the others.
    """

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    part: np.ndarray
    patch: np.ndarray
    meshes: list
    lift: np.ndarray
    curved: np.ndarray = None

    def __post_init__(self):
        if self.curved is None:
            self.curved = (self.patch >= 0) | curved_faces(self.vertices[self.faces], self.normals[self.faces])

    @classmethod
    def from_meshes(cls, meshes: Sequence[Mesh], lift: ArrayLike) -> Base:
        """Merge ``meshes`` (lightbuffer_viz.Mesh) with per-mesh ``lift`` (P,) into one Base.

        Parameters
        ----------
        meshes : sequence of Mesh
            The receiving meshes, ``P`` of them.
        lift : (P,) array_like of float
            Per mesh, the lift of its query points along their normals (scene units).

        Returns
        -------
        Base
            The merged receivers.
        """
        verts, faces, normals, part, patch, off = [], [], [], [], [], 0
        for k, m in enumerate(meshes):
            verts.append(m.vertices)
            normals.append(m.vertex_normals())
            faces.append(m.faces + off)
            part.append(np.full(m.n_faces, k, np.int64))
            patch.append(m.patch if m.has_patches else np.full(m.n_faces, -1, np.int64))
            off += m.n_vertices
        cat = (lambda xs, shape: np.concatenate(xs) if xs else np.zeros(shape))
        return cls(cat(verts, (0, 3)), cat(faces, (0, 3)).astype(np.int64), cat(normals, (0, 3)),
                   cat(part, 0).astype(np.int64), cat(patch, 0).astype(np.int64), list(meshes),
                   np.asarray(lift, np.float64).reshape(len(meshes)))


def curved_faces(tri: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Triangles where a smooth surface differs from the flat triangle: some vertex normal off the face's.

    A triangle is curved when some vertex normal differs from the face's own normal (either side) by
    more than 1e-9 in cosine.  Zero-area triangles are not curved.

    Parameters
    ----------
    tri : (T, 3, 3) float64 ndarray
        The triangles (world coordinates).
    normals : (T, 3, 3) float64 ndarray
        Their unit vertex normals.

    Returns
    -------
    (T,) bool ndarray
        True for the curved triangles.
    """
    if len(tri) == 0:
        return np.zeros(0, bool)
    fn = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    length = np.linalg.norm(fn, axis=1, keepdims=True)
    fn = fn / np.where(length > 0, length, 1.0)
    cos = np.abs(np.einsum("tk,tck->tc", fn, normals)).min(axis=1)
    return (length[:, 0] > 0) & (cos < 1.0 - 1e-9)


@dataclass
class Surface:
    """A receiver surface during refinement.

    Parameters
    ----------
    vertices : (V, 3) float64 ndarray
        Positions (scene units): on the flat base triangles, or on the true surface of patches.
    faces : (F, 3) int64 ndarray
        Counter-clockwise as the base's; column 0 is each face's peak (its refinement edge is 1-2).
    normals : (V, 3) float64 ndarray
        Unit normals (exact on patches, else interpolated from the base's vertex normals).
    uv : (V, 2) float64 ndarray
        Patch parameters, NaN off patches.
    base : (F,) int64 ndarray
        The base face each face lies in.
    """

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    uv: np.ndarray
    base: np.ndarray

    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return len(self.vertices)


def start_surface(base: Base, meshes: Sequence[Mesh], on_surface: bool = True) -> Surface:
    """The Surface of ``meshes``, uniform subdivisions of the base's meshes; refinement edges are the longest edges.

    Parameters
    ----------
    base : Base
        The receivers.
    meshes : sequence of Mesh
        Each a uniform subdivision of ``base.meshes[k]``, made by
        :func:`lightbuffer_viz.scene.mesh.subdivide`, whose faces come in blocks of the parent's: face ``i``
        lies in parent face ``i mod F``.
    on_surface : bool, default True
        Put vertices on patches on the true surface (else on the flat triangles).

    Returns
    -------
    Surface
        The start of refinement.
    """
    verts, faces, normals, uv, bface, voff, foff = [], [], [], [], [], 0, 0
    for k, (m0, m) in enumerate(zip(base.meshes, meshes)):
        verts.append(m.vertices)
        normals.append(m.vertex_normals())
        uv.append(m.uv if m.has_patches else np.full((m.n_vertices, 2), np.nan))
        faces.append(m.faces + voff)
        bface.append(np.arange(m.n_faces, dtype=np.int64) % max(m0.n_faces, 1) + foff)
        voff += m.n_vertices
        foff += m0.n_faces
    cat = (lambda xs, shape: np.concatenate(xs) if xs else np.zeros(shape))
    s = Surface(cat(verts, (0, 3)), cat(faces, (0, 3)).astype(np.int64), cat(normals, (0, 3)), cat(uv, (0, 2)),
                cat(bface, 0).astype(np.int64))
    s.faces = longest_edge_first(s.vertices, s.faces)
    vb = vertex_base(s)
    used = np.nonzero(vb >= 0)[0]
    _place(base, s, used, vb[used], on_surface)
    return s


def longest_edge_first(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """``faces`` rotated (orientation kept) so the edge opposite column 0 is each face's longest.

    Parameters
    ----------
    vertices : (V, 3) float64 ndarray
        Vertex positions.
    faces : (F, 3) int64 ndarray
        Triangles.

    Returns
    -------
    (F, 3) int64 ndarray
        The rotated faces.
    """
    if len(faces) == 0:
        return faces
    p = vertices[faces]
    opposite = np.stack([np.linalg.norm(p[:, (k + 2) % 3] - p[:, (k + 1) % 3], axis=1) for k in range(3)], 1)
    r = np.argmax(opposite, axis=1)
    idx = (r[:, None] + np.arange(3)[None, :]) % 3
    return np.take_along_axis(faces, idx, axis=1)


def edge_table(faces: np.ndarray, n_vertices: int) -> tuple[np.ndarray, np.ndarray]:
    """Unique edges and the edge opposite each face's vertices.

    Parameters
    ----------
    faces : (F, 3) int64 ndarray
        Triangles.
    n_vertices : int
        Number of vertices.

    Returns
    -------
    edges : (E, 2) int64 ndarray
        Unique edges (sorted ends).
    face_edges : (F, 3) int64 ndarray
        The edge opposite each face's vertex 0, 1, 2 (so ``face_edges[:, 0]`` is the refinement edge).
    """
    if len(faces) == 0:
        return np.zeros((0, 2), np.int64), np.zeros((0, 3), np.int64)
    e = np.concatenate([faces[:, [1, 2]], faces[:, [2, 0]], faces[:, [0, 1]]])
    e.sort(axis=1)
    key = e[:, 0] * np.int64(n_vertices) + e[:, 1]
    uniq, inverse = np.unique(key, return_inverse=True)
    edges = np.stack([uniq // n_vertices, uniq % n_vertices], axis=1)
    return edges, inverse.reshape(3, -1).T.copy()


def close_marks(face_edges: np.ndarray, marked: np.ndarray) -> np.ndarray:
    """Mark the refinement edge of every face with a marked edge, until none is missing (in place).

    Terminates: each round marks at least one more edge of a finite set.

    Parameters
    ----------
    face_edges : (F, 3) int64 ndarray
        From :func:`edge_table`.
    marked : (E,) bool ndarray
        The marked edges; updated in place.

    Returns
    -------
    (E,) bool ndarray
        ``marked``.
    """
    while True:
        need = marked[face_edges].any(axis=1) & ~marked[face_edges[:, 0]]
        if not need.any():
            return marked
        marked[face_edges[need, 0]] = True


def bisect(base: Base, s: Surface, edges: np.ndarray, face_edges: np.ndarray, marked: np.ndarray,
           on_surface: bool = True) -> Surface:
    """Split every marked edge (already closed by :func:`close_marks`) at its midpoint.

    Parameters
    ----------
    base : Base
        The receivers (the geometry of the new vertices).
    s : Surface
        The surface to split.
    edges, face_edges : ndarray
        ``s``'s edge table (:func:`edge_table`).
    marked : (E,) bool ndarray
        The edges to split, closed.
    on_surface : bool, default True
        New vertices on patches go on the true surface (else on the flat triangles).

    Returns
    -------
    Surface
        The new Surface; the new vertices are appended after the old ones (indices
        ``s.n_vertices`` onward), in the order of the marked edges.
    """
    n_old = s.n_vertices
    new_id = np.full(len(edges), -1, np.int64)
    which = np.nonzero(marked)[0]
    new_id[which] = n_old + np.arange(len(which))
    edge_face = np.empty(len(edges), np.int64)
    edge_face[face_edges.ravel()] = np.repeat(np.arange(len(face_edges)), 3)
    a, b = edges[which, 0], edges[which, 1]
    vbase = s.base[edge_face[which]]
    out = Surface(np.vstack([s.vertices, 0.5 * (s.vertices[a] + s.vertices[b])]),
                  s.faces, np.vstack([s.normals, np.zeros((len(which), 3))]),
                  np.vstack([s.uv, 0.5 * (s.uv[a] + s.uv[b])]), s.base)
    _place(base, out, np.arange(n_old, n_old + len(which)), vbase, on_surface)

    f, fb = s.faces, s.base
    p1, p2, p3 = f[:, 0], f[:, 1], f[:, 2]
    p4, p5, p6 = new_id[face_edges[:, 0]], new_id[face_edges[:, 1]], new_id[face_edges[:, 2]]
    cut = p4 >= 0
    assert not ((p5 >= 0) | (p6 >= 0))[~cut].any(), "marks not closed"
    keep = ~cut
    first = np.stack([p4, p1, p2], 1)[cut]    # (m, a, b)
    second = np.stack([p4, p3, p1], 1)[cut]   # (m, c, a)
    cb = fb[cut]
    c6, c5 = (p6 >= 0)[cut], (p5 >= 0)[cut]
    q1, q2, q3, q4, q5, q6 = p1[cut], p2[cut], p3[cut], p4[cut], p5[cut], p6[cut]
    # the first child's refinement edge a-b is the old edge opposite c (p6); the second's c-a is opposite b (p5)
    first[c6] = np.stack([q6, q4, q1], 1)[c6]
    extra6 = np.stack([q6, q2, q4], 1)[c6]
    second[c5] = np.stack([q5, q4, q3], 1)[c5]
    extra5 = np.stack([q5, q1, q4], 1)[c5]
    out.faces = np.concatenate([f[keep], first, second, extra6, extra5])
    out.base = np.concatenate([fb[keep], cb, cb, cb[c6], cb[c5]])
    return out


def vertex_base(s: Surface) -> np.ndarray:
    """A base face each vertex lies in.

    Any of its faces' base faces: on a base edge or vertex the choice changes nothing below, every formula
    reducing to that edge's or vertex's data.

    Parameters
    ----------
    s : Surface
        The surface.

    Returns
    -------
    (V,) int64 ndarray
        The base face of each vertex; -1 for a vertex of no face.
    """
    vb = np.full(s.n_vertices, -1, np.int64)
    vb[s.faces.ravel()] = np.repeat(s.base, 3)
    return vb


def barycentric(points: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Barycentric coordinates of ``points`` in triangles ``tri``.

    The coordinates are those of the point's projection onto the triangle's plane, clamped to the
    triangle and renormalised.

    Parameters
    ----------
    points : (N, 3) float64 ndarray
        The points.
    tri : (N, 3, 3) float64 ndarray
        One triangle per point.

    Returns
    -------
    (N, 3) float64 ndarray
        Non-negative coordinates summing to 1 (``(1, 0, 0)`` in a degenerate triangle).
    """
    e1, e2, d = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0], points - tri[:, 0]
    d11, d12, d22 = (e1 * e1).sum(1), (e1 * e2).sum(1), (e2 * e2).sum(1)
    r1, r2 = (d * e1).sum(1), (d * e2).sum(1)
    det = d11 * d22 - d12 * d12
    det = np.where(det > 0, det, np.inf)  # a degenerate triangle: its first vertex
    s, t = (d22 * r1 - d12 * r2) / det, (d11 * r2 - d12 * r1) / det
    bary = np.clip(np.stack([1.0 - s - t, s, t], 1), 0.0, None)
    total = bary.sum(1, keepdims=True)
    return np.where(total > 0, bary / np.where(total > 0, total, 1.0), np.array([1.0, 0.0, 0.0]))


def _place(base, s, idx, vbase, on_surface):
    """Positions and normals of vertices ``idx`` of ``s`` lying in base faces ``vbase``: on patches the
    patch at their ``uv`` (position only with ``on_surface``), elsewhere the barycentric normal."""
    patch = base.patch[vbase]
    flat = patch < 0
    if flat.any():
        i, bf = idx[flat], base.faces[vbase[flat]]
        w = barycentric(s.vertices[i], base.vertices[bf])
        n = (w[:, :, None] * base.normals[bf]).sum(1)
        length = np.linalg.norm(n, axis=1, keepdims=True)
        good = length[:, 0] > 0
        n[good] /= length[good]
        n[~good] = s.normals[i][~good]  # no smooth normal there (zero-area faces): keep what it had
        s.normals[i] = n
    if (~flat).any():
        from .scene.patches import patch_normals, patch_points

        parts = base.part[vbase]
        for k in np.unique(parts[~flat]):
            sel = (~flat) & (parts == k)
            i = idx[sel]
            m = base.meshes[int(k)]
            s.normals[i] = patch_normals(m, s.uv[i], patch[sel])
            if on_surface:
                s.vertices[i] = patch_points(m, s.uv[i], patch[sel])


def query_points(base: Base, s: Surface, terminator: str = "smooth", lift: ArrayLike | None = None,
                 idx: ArrayLike | None = None) -> np.ndarray:
    """(V, 3) float64: the points whose occlusion stands for each vertex of ``s``.

    Each vertex is lifted along its normal by its mesh's ``base.lift`` (so a
    surface does not shadow itself through rounding), after the terminator
    treatment:

    * ``"smooth"``: on meshes with vertex normals, Hanika's shift: with
      ``p_i, n_i`` the base triangle's vertices and normals and ``b_i`` the
      point's barycentric coordinates, ``p' = sum_i b_i (p - min(0, (p - p_i) . n_i) n_i)``,
      the point moved toward the smooth surface the normals describe where
      that surface bulges out of the flat triangle (convex parts), and left
      alone where it dips in; zero at the base's vertices, and not applied
      on flat faces (``base.curved`` False), which stay exactly as given.
      On patches the vertex already lies on the true surface; where that
      dips below the facets (concave parts) it is lifted along its normal
      onto the planes of the facets it lies in (:func:`below_facets`).
    * ``"none"``: the vertex itself (on the flat triangle).

    Parameters
    ----------
    base : Base
        The receivers.
    s : Surface
        The surface whose vertices are queried.
    terminator : {"smooth", "none"}, default "smooth"
        The terminator treatment.
    lift : (V,) array_like of float, optional
        Overrides the per-mesh lifts (scene units).
    idx : array_like of int, optional
        Only these vertices' points.

    Returns
    -------
    (V, 3) or (len(idx), 3) float64 ndarray
        The query points (world coordinates).

    Raises
    ------
    ValueError
        For an unknown ``terminator``.
    """
    if terminator not in TERMINATORS:
        raise ValueError(f"terminator must be one of {TERMINATORS}, got {terminator!r}")
    vb = vertex_base(s)
    lift = vertex_lifts(base, s, vb) if lift is None else np.asarray(lift, np.float64)
    idx = np.arange(s.n_vertices) if idx is None else np.asarray(idx)
    vb, lift = vb[idx], lift[idx]
    p, normals = s.vertices[idx].copy(), s.normals[idx]
    used = vb >= 0
    used[used] = base.curved[vb[used]]  # flat faces are evaluated as they are
    if terminator == "smooth" and used.any():
        flat = used.copy()
        flat[used] = base.patch[vb[used]] < 0
        if flat.any():
            corner = base.faces[vb[flat]]
            t = base.vertices[corner]
            p[flat] = hanika_shift(p[flat], t, base.normals[corner], barycentric(p[flat], t))
        curved = used & ~flat
        if curved.any():  # lifted along the normal above every facet around the vertex (two on a base edge)
            p[curved] += below_facets(base, s)[idx[curved]][:, None] * normals[curved]
    return p + lift[:, None] * normals


def hanika_shift(points: np.ndarray, tri: np.ndarray, normals: np.ndarray, bary: np.ndarray) -> np.ndarray:
    """Points on flat triangles moved toward the smooth surface their vertex normals describe.

    Hanika, *Hacking the Shadow Terminator* (Ray Tracing Gems II, ch. 4,
    2021): ``p' = sum_i b_i (p - min(0, (p - p_i) . n_i) n_i)``, the
    barycentric mean of the point's projections onto the vertices' tangent
    planes, each only where that plane lies above the point (convex parts);
    zero at the vertices and where the three normals are the face normal.

    Parameters
    ----------
    points : (N, 3) float64 ndarray
        The points, on their triangles.
    tri : (N, 3, 3) float64 ndarray
        Each point's triangle (vertex ``i`` is ``tri[:, i]``).
    normals : (N, 3, 3) float64 ndarray
        Its unit vertex normals, on the side to shade.
    bary : (N, 3) float64 ndarray
        The point's barycentric coordinates in it.

    Returns
    -------
    (N, 3) float64 ndarray
        The shifted points.
    """
    below = np.minimum(0.0, ((points[:, None, :] - tri) * normals).sum(2))  # (N, 3): min(0, (p - p_i) . n_i)
    return points - ((bary * below)[:, :, None] * normals).sum(1)


def tangent_cut(points: np.ndarray, normals: np.ndarray, luxels: np.ndarray, where: np.ndarray | None = None,
                directions: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Which points see some luxel below their tangent plane, and which luxels they see above it.

    The smooth surface's own occlusion, the second half of the ``"smooth"``
    terminator: a point on a smooth surface sees nothing behind its tangent
    plane (the surface itself is in the way), which the flat triangles,
    once the point is shifted off them, no longer ensure near the
    terminator.

    Parameters
    ----------
    points, normals : (N, 3) float64 ndarray
        Query points and the smooth unit normals there.
    luxels : (L, 3) float64 ndarray
        World positions of the luxel samples.
    where : (N,) bool ndarray, optional
        Only these points (the others, and points with a zero normal, are never cut).
    directions : bool, default False
        ``luxels`` are a distant light's directions toward its luxels (``AreaLight.luxel_directions``), the
        same from every point.

    Returns
    -------
    cut : (M,) int64 ndarray
        Indices of the points with some luxel on or behind the tangent plane.
    above : (M, L) bool ndarray
        For those points, the luxels strictly in front of it.
    """
    if directions:  # a luxel is behind the tangent plane where its direction is
        some = np.ones(len(points), bool)
    else:
        centre = luxels.mean(axis=0)
        radius = float(np.linalg.norm(luxels - centre, axis=1).max()) if len(luxels) else 0.0
        some = ((centre - points) * normals).sum(1) <= radius  # some luxel may be behind
    some &= (normals != 0).any(axis=1)
    if where is not None:
        some &= where
    near = np.nonzero(some)[0]
    if directions:
        above = normals[near] @ luxels.T > 0
    else:
        above = np.einsum("mlk,mk->ml", luxels[None, :, :] - points[near, None, :], normals[near]) > 0
    keep = ~above.all(axis=1)
    return near[keep], above[keep]


def curved_vertices(base: Base, s: Surface, idx: ArrayLike | None = None) -> np.ndarray:
    """Vertices lying in a curved base face (:attr:`Base.curved`).

    Parameters
    ----------
    base : Base
        The receivers.
    s : Surface
        The surface.
    idx : array_like of int, optional
        Only these vertices.

    Returns
    -------
    (V,) or (len(idx),) bool ndarray
        True for the vertices in curved faces.
    """
    vb = vertex_base(s)
    out = np.zeros(s.n_vertices, bool)
    out[vb >= 0] = base.curved[vb[vb >= 0]]
    return out if idx is None else out[idx]


def below_facets(base: Base, s: Surface) -> np.ndarray:
    """How far each vertex of ``s`` on a patch must rise to be on or above the plane of every base facet it lies in.

    A vertex on the true surface dips below its chord facets where the surface is concave; on a base edge
    it lies in two facets, and taking every facet's plane makes the answer independent of which face is
    asked (for a facet of unit normal ``f`` and a vertex at height ``h`` above its plane, ``-h / (n . f)``).

    Parameters
    ----------
    base : Base
        The receivers.
    s : Surface
        The surface.

    Returns
    -------
    (V,) float64 ndarray
        Scene units, along each vertex's normal (0 where it already is, and off patches).
    """
    out = np.zeros(s.n_vertices)
    on_patch = base.patch[s.base] >= 0
    if not on_patch.any():
        return out
    faces, fb = s.faces[on_patch], s.base[on_patch]
    t = base.vertices[base.faces[fb]]
    fn = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    length = np.linalg.norm(fn, axis=1, keepdims=True)
    fn = fn / np.where(length > 0, length, 1.0)
    for c in range(3):
        v = faces[:, c]
        n = s.normals[v]
        cos = (n * fn).sum(1)
        f = fn * np.where(cos < 0, -1.0, 1.0)[:, None]  # the facet's normal on the normals' side
        h = ((s.vertices[v] - t[:, 0]) * f).sum(1)
        need = np.where(np.abs(cos) > 1e-6, -h / np.maximum(np.abs(cos), 1e-6), 0.0)
        np.maximum.at(out, v, need)
    return out


def vertex_lifts(base: Base, s: Surface, vb: np.ndarray | None = None) -> np.ndarray:
    """Each vertex's lift, its mesh's ``base.lift`` (the first mesh's for a vertex of no face).

    Parameters
    ----------
    base : Base
        The receivers.
    s : Surface
        The surface.
    vb : (V,) int64 ndarray, optional
        :func:`vertex_base` of ``s``, if already known.

    Returns
    -------
    (V,) float64 ndarray
        Scene units.
    """
    vb = vertex_base(s) if vb is None else vb
    if len(base.lift) == 0:
        return np.zeros(s.n_vertices)
    return np.where(vb >= 0, base.lift[base.part[np.maximum(vb, 0)]] if len(base.part) else base.lift[0],
                    base.lift[0])


def split_longer(base: Base, s: Surface, max_edge: ArrayLike, on_surface: bool = True,
                 max_vertices: int | None = None) -> Surface:
    """Bisect (newest-vertex, conformingly) until no edge is longer than ``max_edge``.

    A start for :func:`refine` that leaves a fine enough mesh alone and splits only what is coarse.

    Parameters
    ----------
    base : Base
        The receivers.
    s : Surface
        The surface to split.
    max_edge : (P,) array_like of float
        Per mesh of ``base``, the longest edge left (scene units).
    on_surface : bool, default True
        New vertices on patches go on the true surface.
    max_vertices : int, optional
        The most vertices allowed.

    Returns
    -------
    Surface
        The split surface.

    Raises
    ------
    MemoryError
        Past ``max_vertices``.
    """
    max_edge = np.asarray(max_edge, np.float64).reshape(len(base.meshes))
    while True:
        edges, fe = edge_table(s.faces, s.n_vertices)
        if len(edges) == 0:
            return s
        edge_face = np.empty(len(edges), np.int64)
        edge_face[fe.ravel()] = np.repeat(np.arange(len(fe)), 3)
        length = np.linalg.norm(s.vertices[edges[:, 0]] - s.vertices[edges[:, 1]], axis=1)
        marked = length > max_edge[base.part[s.base[edge_face]]]
        if not marked.any():
            return s
        close_marks(fe, marked)
        if max_vertices is not None and s.n_vertices + int(marked.sum()) > max_vertices:
            raise MemoryError(f"more than {max_vertices:,} vertices")
        s = bisect(base, s, edges, fe, marked, on_surface)


def refine(base: Base, s: Surface, evaluate: Callable[[Surface, np.ndarray], ArrayLike], min_edge: ArrayLike,
           tolerance: float = 0.1, on_surface: bool = True, max_vertices: int | None = None,
           max_passes: int = 64) -> tuple[Surface, np.ndarray, dict]:
    """Refine ``s`` where the occlusion changes; the exact occlusion at every vertex.

    Parameters
    ----------
    base : Base
        The receivers.
    s : Surface
        The start (its vertices are all evaluated).
    evaluate : callable
        ``evaluate(surface, idx) -> (len(idx), L) float64``: the occlusion of each of ``L`` lights at
        vertices ``idx`` of ``surface``.
    min_edge : (P, L) float64 ndarray
        Per mesh of ``base`` and per light, the shortest edge split for that light (scene units).
    tolerance : float, default 0.1
        An edge is split for light ``l`` when it is longer than ``min_edge[l]`` and its ends differ in
        state (lit / penumbra / umbra) or in occlusion by more than ``tolerance``.
    on_surface : bool, default True
        New vertices on patches go on the true surface.
    max_vertices : int, optional
        Stop before a pass that would exceed this many vertices.
    max_passes : int, default 64
        Stop after this many passes.

    Returns
    -------
    surface : Surface
        The refined surface.
    occlusion : (V, L) float64 ndarray
        The exact occlusion of each light at each vertex.
    info : dict
        ``passes``, ``start_vertices``, ``stopped`` ("" or why refinement stopped early).
    """
    from .api import occlusion_state

    min_edge = np.asarray(min_edge, np.float64).reshape(len(base.meshes), -1)
    n_lights = min_edge.shape[1]
    occ = np.asarray(evaluate(s, np.arange(s.n_vertices)), np.float64).reshape(s.n_vertices, n_lights)
    info = {"passes": 0, "start_vertices": s.n_vertices, "stopped": ""}
    for _ in range(max_passes):
        edges, fe = edge_table(s.faces, s.n_vertices)
        if len(edges) == 0:
            break
        length = np.linalg.norm(s.vertices[edges[:, 0]] - s.vertices[edges[:, 1]], axis=1)
        edge_face = np.empty(len(edges), np.int64)
        edge_face[fe.ravel()] = np.repeat(np.arange(len(fe)), 3)
        shortest = min_edge[base.part[s.base[edge_face]]]  # (E, L)
        st = occlusion_state(occ)
        oa, ob, sa, sb = occ[edges[:, 0]], occ[edges[:, 1]], st[edges[:, 0]], st[edges[:, 1]]
        marked = (((sa != sb) | (np.abs(oa - ob) > tolerance)) & (length[:, None] > shortest)).any(1)
        if not marked.any():
            break
        close_marks(fe, marked)
        if max_vertices is not None and s.n_vertices + int(marked.sum()) > max_vertices:
            info["stopped"] = f"the next pass would exceed max_vertices = {max_vertices:,}"
            break
        n_old = s.n_vertices
        s = bisect(base, s, edges, fe, marked, on_surface)
        new = np.arange(n_old, s.n_vertices)
        occ = np.vstack([occ, np.asarray(evaluate(s, new), np.float64).reshape(len(new), n_lights)])
        info["passes"] += 1
    else:
        info["stopped"] = f"max_passes = {max_passes} reached"
    return s, occ, info
