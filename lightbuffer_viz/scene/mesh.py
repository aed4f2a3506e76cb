"""Triangle meshes as struct-of-arrays: float64 vertices, int64 faces, optional normals."""

from . import reprs
from dataclasses import dataclass, field

import numpy as np

from ..errors import SceneError
from .validate import real_array


@dataclass(eq=False)
class Mesh:
    """A triangle mesh in world coordinates.

    Validated when made: each problem a :class:`~lightbuffer_viz.errors.SceneError` naming the mesh
    and the field.

    Parameters
    ----------
    vertices : (V, 3) array_like of float
        World positions (scene units); kept as (V, 3) float64.
    faces : (F, 3) array_like of int
        Vertex indices of each triangle, 0-based; kept as (F, 3) int64.
    normals : (V, 3) array_like of float, optional
        Unit vertex normals (normalised when given); computed (area weighted) when omitted.
    name : str, default "mesh"
        The mesh's name.
    material : str, default "default"
        Key into the scene's materials.
    casts_shadows, receives_shadows : bool, default True
        Whether the mesh enters the light buffers / is shaded with occlusion.
    source : str, default "<arrays>"
        The file it comes from, for errors.
    uv : (V, 2) array_like of float, optional
        Parameters ``(u, v)`` in [0, 1] of each vertex on its patch (meshes made from
        B-spline patches, :mod:`.patches`); None otherwise.
    patch : (F,) array_like of int, optional
        Patch id of each face: an index into ``patch_nets``.  Given together with ``uv``
        and ``patch_nets``.
    patch_nets : tuple of (m, n, 3) float64, optional
        The control nets of the mesh's patches, transformed with the mesh, so the exact
        normal at any (u, v) of a face can be evaluated (:func:`.patches.patch_normals`).

    Raises
    ------
    SceneError
        For vertices that are not (V, 3) finite numbers, faces that are not (F, 3) integers in range,
        zero normals, or patch data that is incomplete or inconsistent.

    Examples
    --------
    >>> import numpy as np
    >>> m = Mesh(np.eye(3), [[0, 1, 2]], name="tri")
    >>> m.n_faces
    1
    """

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray | None = None
    name: str = "mesh"
    material: str = "default"
    casts_shadows: bool = True
    receives_shadows: bool = True
    source: str = field(default="<arrays>", repr=False)
    uv: np.ndarray | None = field(default=None, repr=False)
    patch: np.ndarray | None = field(default=None, repr=False)
    patch_nets: tuple | None = field(default=None, repr=False)

    def __repr__(self):
        roles = ", ".join(r for r, on in (("casts", self.casts_shadows), ("receives", self.receives_shadows)) if on)
        lo, hi = self.bounds() if self.n_vertices else (np.zeros(3), np.zeros(3))
        extra = ", B-spline patches" if self.patch is not None else ""
        return (f"Mesh {self.name!r}: {self.n_faces:,} triangles, {self.n_vertices:,} vertices, material "
                f"{self.material!r}, {roles or 'neither casts nor receives'}{extra}; {reprs.bounds(lo, hi)}")

    def __post_init__(self):
        where = f"mesh {self.name!r}"
        self.vertices = real_array(self.vertices, self.source, f"{where}.vertices", (None, 3))
        try:
            faces = np.asarray(self.faces)
        except Exception:  # pragma: no cover - numpy raises many kinds
            raise SceneError(self.source, f"{where}.faces", "expected an (F, 3) integer array") from None
        if faces.size == 0:
            faces = faces.reshape(0, 3)
        if faces.ndim != 2 or faces.shape[1] != 3:
            raise SceneError(self.source, f"{where}.faces", f"expected shape (F, 3) of triangles, got {faces.shape}")
        if faces.dtype.kind == "f":
            if not np.all(np.isfinite(faces)) or np.any(faces != np.round(faces)):
                raise SceneError(self.source, f"{where}.faces", "face indices must be integers")
        elif faces.dtype.kind not in "iu":
            raise SceneError(self.source, f"{where}.faces", f"face indices must be integers, got {faces.dtype}")
        faces = faces.astype(np.int64)
        nv = len(self.vertices)
        if faces.size and (faces.min() < 0 or faces.max() >= nv):
            bad = int(np.count_nonzero((faces < 0) | (faces >= nv)))
            raise SceneError(self.source, f"{where}.faces",
                             f"{bad} index(es) out of range; allowed 0..{nv - 1} for {nv} vertices")
        self.faces = faces
        if self.normals is not None:
            n = real_array(self.normals, self.source, f"{where}.normals", (nv, 3))
            length = np.linalg.norm(n, axis=1)
            if np.any(length == 0):
                raise SceneError(self.source, f"{where}.normals", "normals must be non-zero vectors")
            self.normals = n / length[:, None]
        self._check_patches(where, nv)

    def _check_patches(self, where, nv):
        given = [self.uv is not None, self.patch is not None, self.patch_nets is not None]
        if not any(given):
            return
        if not all(given):
            raise SceneError(self.source, f"{where}.uv", "uv, patch and patch_nets go together: give all three or none")
        self.uv = real_array(self.uv, self.source, f"{where}.uv", (nv, 2))
        patch = np.asarray(self.patch)
        if patch.shape != (len(self.faces),) or (patch.size and patch.dtype.kind not in "iu"):
            raise SceneError(self.source, f"{where}.patch", f"expected ({len(self.faces)},) integer patch ids, "
                             f"got shape {patch.shape} of {patch.dtype}")
        self.patch = patch.astype(np.int64)
        nets = tuple(real_array(n, self.source, f"{where}.patch_nets[{k}]", (None, None, 3))
                     for k, n in enumerate(self.patch_nets))
        for k, n in enumerate(nets):
            if n.shape[0] < 4 or n.shape[1] < 4:
                raise SceneError(self.source, f"{where}.patch_nets[{k}]", f"needs at least 4 x 4 points, got {n.shape[:2]}")
        if self.patch.size and (self.patch.min() < 0 or self.patch.max() >= len(nets)):
            raise SceneError(self.source, f"{where}.patch", f"patch ids must be 0..{len(nets) - 1}")
        self.patch_nets = nets

    @property
    def has_patches(self) -> bool:
        """Whether the faces came from B-spline patches (``uv``, ``patch``, ``patch_nets`` set)."""
        return self.patch_nets is not None

    # ------------------------------------------------------------------ queries
    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return len(self.vertices)

    @property
    def n_faces(self) -> int:
        """Number of triangles."""
        return len(self.faces)

    def triangles(self) -> np.ndarray:
        """(F, 3, 3) float64 corner positions of each face.

        Returns
        -------
        (F, 3, 3) float64 ndarray
            World coordinates.
        """
        return self.vertices[self.faces]

    def face_normals(self) -> np.ndarray:
        """(F, 3) float64 unit normals (zero rows for degenerate faces).

        Returns
        -------
        (F, 3) float64 ndarray
            Following the faces' winding (counter-clockwise seen from the side they point to).
        """
        t = self.triangles()
        n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        length = np.linalg.norm(n, axis=1)
        out = np.zeros_like(n)
        ok = length > 0
        out[ok] = n[ok] / length[ok, None]
        return out

    def face_areas(self) -> np.ndarray:
        """(F,) float64 area of each triangle (scene units squared).

        Returns
        -------
        (F,) float64 ndarray
            The areas (0 for degenerate faces).
        """
        t = self.triangles()
        return 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)

    def vertex_normals(self) -> np.ndarray:
        """(V, 3) float64 unit normals: the given ones, else area-weighted face normals.

        Returns
        -------
        (V, 3) float64 ndarray
            Zero rows for vertices of no face with area (when computed).
        """
        if self.normals is not None:
            return self.normals
        t = self.triangles()
        fn = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])  # length = 2 * area: area weighting
        vn = np.zeros_like(self.vertices)
        for k in range(3):
            np.add.at(vn, self.faces[:, k], fn)
        length = np.linalg.norm(vn, axis=1)
        vn[length > 0] /= length[length > 0, None]
        return vn

    def bounds(self) -> np.ndarray:
        """(2, 3) min and max corner.

        Returns
        -------
        (2, 3) float64 ndarray
            The bounding box's min and max corners (zeros for a mesh without vertices).
        """
        if self.n_vertices == 0:
            return np.zeros((2, 3))
        return np.stack([self.vertices.min(axis=0), self.vertices.max(axis=0)])

    def flipped(self) -> "Mesh":
        """The same surface with its orientation reversed (faces wound the other way, normals negated).

        Returns
        -------
        Mesh
            A copy.
        """
        import dataclasses

        return dataclasses.replace(self, faces=self.faces[:, ::-1].copy(),
                                   normals=None if self.normals is None else -self.normals)

    def transformed(self, scale: "float | np.typing.ArrayLike" = 1.0,
                    rotate_deg: "np.typing.ArrayLike" = (0.0, 0.0, 0.0),
                    translate: "np.typing.ArrayLike" = (0.0, 0.0, 0.0)) -> "Mesh":
        """A copy scaled (scalar or per axis), rotated about x, then y, then z (degrees), then translated.

        Normals and B-spline control nets are transformed with the vertices; a scale with a negative
        determinant reverses the faces' winding so they keep facing the same side.

        Parameters
        ----------
        scale : float or (3,) array_like of float, default 1.0
            Scale factor, one or per axis (non-zero).
        rotate_deg : (3,) array_like of float, default (0, 0, 0)
            Rotations about x, y and z (degrees), applied in that order.
        translate : (3,) array_like of float, default (0, 0, 0)
            Offset added last (scene units).

        Returns
        -------
        Mesh
            The transformed copy.
        """
        s = np.broadcast_to(np.asarray(scale, dtype=np.float64), (3,))
        r = _rotation(rotate_deg)
        v = (self.vertices * s) @ r.T + np.asarray(translate, dtype=np.float64)
        n = None
        if self.normals is not None:
            n = (self.normals / s) @ r.T
        flip = np.prod(np.sign(s)) < 0
        faces = self.faces[:, ::-1].copy() if flip else self.faces
        extra = {}
        if self.has_patches:  # a B-spline is affine invariant: transform its control points
            t = np.asarray(translate, dtype=np.float64)
            nets = tuple((net * s) @ r.T + t for net in self.patch_nets)
            uv = self.uv
            if flip:  # swap u and v so S_u x S_v keeps pointing to the side the reversed faces face
                nets = tuple(np.ascontiguousarray(net.transpose(1, 0, 2)) for net in nets)
                uv = uv[:, ::-1].copy()
            extra = {"uv": uv, "patch": self.patch, "patch_nets": nets}
        return Mesh(v, faces, n, self.name, self.material, self.casts_shadows, self.receives_shadows, self.source,
                    **extra)


def _rotation(deg):
    ax, ay, az = np.radians(np.asarray(deg, dtype=np.float64))
    cx, sx, cy, sy, cz, sz = np.cos(ax), np.sin(ax), np.cos(ay), np.sin(ay), np.cos(az), np.sin(az)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rz @ ry @ rx


def subdivide(mesh: Mesh, levels: int) -> Mesh:
    """Split every triangle into 4 (edge midpoints), ``levels`` times; shared edges stay shared.

    Vertex normals are interpolated and renormalised, so a curved mesh keeps
    smooth normals.  The surface itself is unchanged (new points lie on the
    old flat triangles).  A mesh made of B-spline patches keeps them: new
    vertices get the mean ``(u, v)`` of their edge (the affine map of the flat
    triangle), the faces their parent's patch id, and every new vertex the
    exact normal of its patch at its ``(u, v)``.  Where some vertex has no
    normal (it belongs only to zero-area triangles), the result's normals
    are computed from its own triangles instead.

    Parameters
    ----------
    mesh : Mesh
        The mesh to subdivide.
    levels : int
        Number of times (0 returns an equal mesh).

    Returns
    -------
    Mesh
        The subdivided mesh: ``4**levels`` times the faces, in blocks of the parent's (face ``i`` lies
        in parent face ``i mod F``).
    """
    v = mesh.vertices
    f = mesh.faces
    n = mesh.vertex_normals()
    uv, patch = mesh.uv, mesh.patch
    if mesh.has_patches and int(levels) > 0:
        from .patches import patch_normals

        vpatch = np.zeros(len(v), np.int64)
        vpatch[f.ravel()] = np.repeat(patch, 3)
    for _ in range(int(levels)):
        edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
        uniq, inverse = np.unique(edges, axis=0, return_inverse=True)
        mid = len(v) + inverse.reshape(3, -1).T  # (F, 3): midpoints of edges 01, 12, 20
        v = np.vstack([v, 0.5 * (v[uniq[:, 0]] + v[uniq[:, 1]])])
        nm = n[uniq[:, 0]] + n[uniq[:, 1]]
        length = np.linalg.norm(nm, axis=1, keepdims=True)
        nm = nm / np.where(length > 0, length, 1)
        if mesh.has_patches:
            uv_mid = 0.5 * (uv[uniq[:, 0]] + uv[uniq[:, 1]])
            p_mid = vpatch[uniq[:, 0]]
            nm = patch_normals(mesh, uv_mid, p_mid)
            uv = np.vstack([uv, uv_mid])
            vpatch = np.concatenate([vpatch, p_mid])
            patch = np.tile(patch, 4)
        n = np.vstack([n, nm])
        a, b, c = f[:, 0], f[:, 1], f[:, 2]
        m01, m12, m20 = mid[:, 0], mid[:, 1], mid[:, 2]
        f = np.concatenate([np.stack([a, m01, m20], 1), np.stack([m01, b, m12], 1),
                            np.stack([m20, m12, c], 1), np.stack([m01, m12, m20], 1)])
    extra = {"uv": uv, "patch": patch, "patch_nets": mesh.patch_nets} if mesh.has_patches else {}
    if not np.all(np.linalg.norm(n, axis=1) > 0):
        # vertices of zero-area triangles only have no normal to interpolate: let the new mesh
        # compute its own (area-weighted; still zero there, which the Mesh allows when computed)
        n = None
    return Mesh(v, f, n, mesh.name, mesh.material, mesh.casts_shadows, mesh.receives_shadows, mesh.source, **extra)


def subdivided_counts(mesh: Mesh, levels: int) -> tuple[int, int]:
    """(vertices, faces) of ``subdivide(mesh, levels)``, counted without subdividing.

    Each level adds one vertex per edge and splits every face in four: every
    edge into two and three new edges inside each face.

    Parameters
    ----------
    mesh : Mesh
        The mesh.
    levels : int
        Number of subdivision levels.

    Returns
    -------
    (int, int)
        Numbers of vertices and faces.
    """
    f = mesh.faces
    edges = len(np.unique(np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1), axis=0)) \
        if len(f) else 0
    v, e, n = mesh.n_vertices, edges, len(f)
    for _ in range(int(levels)):
        v, e, n = v + e, 2 * e + 3 * n, 4 * n
    return v, n


def levels_for_edge(mesh: Mesh, max_edge: float) -> int:
    """Smallest number of :func:`subdivide` levels that brings every edge to ``<= max_edge``.

    Parameters
    ----------
    mesh : Mesh
        The mesh (with at least one face).
    max_edge : float
        Longest edge allowed (scene units).

    Returns
    -------
    int
        The number of levels, 0 when no edge is longer.
    """
    t = mesh.triangles()
    longest = max(float(np.linalg.norm(t[:, k] - t[:, (k + 1) % 3], axis=1).max()) for k in range(3))
    if longest <= max_edge:
        return 0
    return int(np.ceil(np.log2(longest / max_edge)))
