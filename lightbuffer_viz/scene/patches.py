"""Bicubic uniform B-spline patches, subdivided to a flatness tolerance (Lane & Carpenter) into triangles.

The paper renders cubic B-spline patches "subdivided until each piece is
nearly planar, then split into two triangles", keeping each triangle's
parametric ``(u, v)`` so that the normal at a shaded point is the surface's
own (Phong shading with exact normals).  This module does that:

* **Surface.**  A control net ``(m, n, 3)`` with ``m, n >= 4`` (rows along u)
  is a uniform bicubic B-spline of ``(m - 3) x (n - 3)`` spans with
  normalised parameters ``u, v`` in ``[0, 1]``; evaluation (position,
  tangents, normal) is :mod:`lightbuffer_viz.engine.bspline` (Numba).

* **Flatness (Lane & Carpenter).**  Each span is converted to its bicubic
  Bézier net and split at parameter 1/2 (de Casteljau) into quadtree cells.
  A cell is flat enough when the bound

      E = 2 e_B + |t| / 4  <=  tolerance x size of the patch

  holds (the size: :func:`net_size`), where ``e_B = max_ij |B_ij - L(i/3, j/3)|`` is the largest distance
  of the cell's 16 Bézier control points from the bilinear interpolant
  ``L`` of its corners (by the convex hull property ``|S - L| <= e_B``
  everywhere on the cell: ``S - L`` is a Bézier patch with those control
  points, a bilinear function having control points ``L(i/3, j/3)``), and
  ``t = P00 - P10 - P01 + P11`` is the corners' twist (``L`` minus any of the
  cell's triangles, interpolated affinely in ``(u, v)``, is ``t`` times
  ``uv - affine(uv)``, at most ``|t| / 4``).  Every triangle vertex lies on
  the surface and within ``e_B`` of ``L``, so ``|S(u, v) - T(u, v)| <= E``
  at every ``(u, v)`` of every triangle, ``T`` being the flat triangle
  mapped affinely from its vertices' ``(u, v)``: the parametric error bounds
  the distance from the triangles to the surface.  Cells are split until
  flat (or :data:`MAX_DEPTH` levels below a span): finer where the surface
  bends, coarser where it is flat.

* **No cracks.**  The cells form a *restricted* quadtree over the whole
  patch (all spans together, in global ``(u, v)``): cells are split further
  until every two cells sharing an edge differ by at most one level (a
  split only refines, so the tolerance still holds).  A leaf with no finer
  neighbour becomes two triangles (the paper's split, along the shorter
  diagonal); a leaf with a finer neighbour on some side becomes a fan around
  its centre, using that side's midpoint — which is the finer neighbours'
  shared corner — as a vertex.  Vertices are keyed by their integer quadtree
  coordinates, so every vertex is computed once and shared: every edge
  inside the patch belongs to exactly two triangles (no T-junctions), every
  edge on the patch border to one.

Triangles are counter-clockwise in ``(u, v)``, so their normals point along
``S_u x S_v``; each keeps its patch id and its vertices' ``(u, v)``
(:class:`~lightbuffer_viz.scene.mesh.Mesh` ``uv`` / ``patch`` / ``patch_nets``).
"""

import numpy as np

from ..errors import SceneError
from .mesh import Mesh
from .validate import real_array

#: Default flatness tolerance, relative to the patch's size (:func:`net_size`).
#: At this value the three patches of ``data/scenes/paper_like.toml`` give about 1,200 triangles,
#: as in the paper.
DEFAULT_TOLERANCE = 1.2e-2

#: Allowed tolerances (relative): below 1e-5 a patch would need millions of triangles.
MIN_TOLERANCE, MAX_TOLERANCE = 1e-5, 1.0

#: Deepest quadtree level below a span (a cell is then 1/1024 of a span across).
MAX_DEPTH = 10

#: Largest control net per side.
MAX_NET_SIDE = 256

#: B-spline -> Bézier control points of one span of a uniform cubic B-spline.
_TO_BEZIER = np.array([[1, 4, 1, 0], [0, 4, 2, 0], [0, 2, 4, 0], [0, 1, 4, 1]], np.float64) / 6.0


def control_net(value: "np.typing.ArrayLike", source: str = "<arrays>", field: str = "control_points") -> np.ndarray:
    """Validate ``value`` as an ``(m, n, 3)`` float64 control net with ``4 <= m, n <= MAX_NET_SIDE``.

    Parameters
    ----------
    value : array_like
        The control points: ``m`` rows (along u) of ``n`` points (along v).
    source, field : str
        Where the net comes from, for errors.

    Returns
    -------
    (m, n, 3) float64 ndarray
        The net, C-contiguous.

    Raises
    ------
    SceneError
        For a net of the wrong shape or size, non-finite values, or coinciding points.
    """
    net = real_array(value, source, field, (None, None, 3))
    m, n = net.shape[:2]
    if not (4 <= m <= MAX_NET_SIDE and 4 <= n <= MAX_NET_SIDE):
        raise SceneError(source, field, f"a bicubic patch needs 4..{MAX_NET_SIDE} rows of 4..{MAX_NET_SIDE} "
                         f"points each; got {m} x {n}")
    if not np.linalg.norm(net.max(axis=(0, 1)) - net.min(axis=(0, 1))) > 0:
        raise SceneError(source, field, "all control points coincide")
    return np.ascontiguousarray(net)


def net_size(net: "np.typing.ArrayLike") -> float:
    """The patch's size, which the tolerance is relative to.

    The diagonal of the bounding box of its spans' Bézier control points (which holds the surface and,
    unlike the B-spline net, no phantom points beyond its borders).

    Parameters
    ----------
    net : (m, n, 3) array_like of float
        The control net.

    Returns
    -------
    float
        Scene units.
    """
    b = bezier_spans(net).reshape(-1, 3)
    return float(np.linalg.norm(b.max(axis=0) - b.min(axis=0)))


def bezier_spans(net: "np.typing.ArrayLike") -> np.ndarray:
    """(m - 3, n - 3, 4, 4, 3) Bézier control nets of the spans of a uniform bicubic B-spline net.

    Parameters
    ----------
    net : (m, n, 3) array_like of float
        The control net, ``m, n >= 4``.

    Returns
    -------
    (m - 3, n - 3, 4, 4, 3) float64 ndarray
        One bicubic Bézier net per span.
    """
    net = np.asarray(net, np.float64)
    m, n = net.shape[:2]
    idx_u = np.arange(m - 3)[:, None] + np.arange(4)
    idx_v = np.arange(n - 3)[:, None] + np.arange(4)
    local = net[idx_u[:, None, :, None], idx_v[None, :, None, :]]  # (su, sv, 4, 4, 3)
    return np.einsum("ak,ijklc,bl->ijabc", _TO_BEZIER, local, _TO_BEZIER)


def _split_u(b):
    """de Casteljau at 1/2 along axis 0 of a (4, 4, 3) Bézier net -> two (4, 4, 3) halves."""
    p0, p1, p2, p3 = b[0], b[1], b[2], b[3]
    q0, q1, q2 = 0.5 * (p0 + p1), 0.5 * (p1 + p2), 0.5 * (p2 + p3)
    r0, r1 = 0.5 * (q0 + q1), 0.5 * (q1 + q2)
    s = 0.5 * (r0 + r1)
    return np.stack([p0, q0, r0, s]), np.stack([s, r1, q2, p3])


def _children(b):
    """The four (4, 4, 3) Bézier nets of a cell split at (1/2, 1/2): (lo u, lo v), (hi u, lo v), (lo, hi), (hi, hi)."""
    lo, hi = _split_u(b)
    out = []
    for half in (lo, hi):
        a, c = _split_u(half.transpose(1, 0, 2))
        out.append((a.transpose(1, 0, 2), c.transpose(1, 0, 2)))
    return out[0][0], out[1][0], out[0][1], out[1][1]


_W = np.linspace(0.0, 1.0, 4)


def flatness(b: np.ndarray) -> float:
    """Bound on ``|S - T|`` over a cell with Bézier net ``b`` (4, 4, 3): ``2 e_B + |twist| / 4`` (module docs).

    Parameters
    ----------
    b : (4, 4, 3) float64 ndarray
        The cell's Bézier control points.

    Returns
    -------
    float
        The bound (scene units).
    """
    p00, p10, p01, p11 = b[0, 0], b[3, 0], b[0, 3], b[3, 3]
    wu, wv = _W[:, None, None], _W[None, :, None]
    bil = (1 - wu) * (1 - wv) * p00 + wu * (1 - wv) * p10 + (1 - wu) * wv * p01 + wu * wv * p11
    e_b = float(np.sqrt(((b - bil) ** 2).sum(axis=-1)).max())
    return 2.0 * e_b + 0.25 * float(np.linalg.norm(p00 - p10 - p01 + p11))


class Tessellation:
    """A patch's triangles and what made them.

    Parameters
    ----------
    vertices, normals : (V, 3) float64 ndarray
        Surface points and their exact unit normals.
    uv : (V, 2) float64 ndarray
        Each vertex's normalised parameters.
    faces : (F, 3) int64 ndarray
        Counter-clockwise in (u, v).
    leaves : (L, 3) int64 ndarray
        The restricted quadtree's leaves: ``(depth, i, j)``, cell ``[i, i + 1] x [j, j + 1]``
        of the ``(m - 3) 2^depth x (n - 3) 2^depth`` grid over the patch.
    tolerance : float
        The absolute tolerance used (scene units).
    """

    def __init__(self, vertices: np.ndarray, normals: np.ndarray, uv: np.ndarray, faces: np.ndarray,
                 leaves: np.ndarray, tolerance: float) -> None:
        self.vertices, self.normals, self.uv, self.faces = vertices, normals, uv, faces
        self.leaves, self.tolerance = leaves, tolerance


def tessellate(net: "np.typing.ArrayLike", tolerance: float = DEFAULT_TOLERANCE, max_depth: int = MAX_DEPTH
              ) -> Tessellation:
    """Subdivide a bicubic B-spline patch until flat; triangulate without cracks (module docs).

    Parameters
    ----------
    net : (m, n, 3) array_like
        Control net, ``m, n >= 4``.
    tolerance : float, default ``DEFAULT_TOLERANCE``
        Flatness tolerance relative to :func:`net_size`.
    max_depth : int, default ``MAX_DEPTH``
        Deepest quadtree level below a span.

    Returns
    -------
    Tessellation
        The triangles, their vertices' positions, normals and ``(u, v)``, and the quadtree's leaves.

    Raises
    ------
    SceneError
        For an invalid control net.
    """
    from ..engine.bspline import evaluate_points

    net = control_net(net)
    su, sv = net.shape[0] - 3, net.shape[1] - 3
    tol = float(tolerance) * net_size(net)
    spans = bezier_spans(net)

    # 1. flatness-driven quadtree per span (global cell indices at each depth)
    leaves = set()
    stack = [(0, i, j, spans[i, j]) for i in range(su) for j in range(sv)]
    while stack:
        d, i, j, b = stack.pop()
        if d >= max_depth or flatness(b) <= tol:
            leaves.add((d, i, j))
            continue
        for (di, dj), child in zip(((0, 0), (1, 0), (0, 1), (1, 1)), _children(b)):
            stack.append((d + 1, 2 * i + di, 2 * j + dj, child))

    fine = max_depth + 2  # coordinates at this level resolve neighbours two levels down and cell centres
    nu, nv = su << fine, sv << fine

    def depth_at(fu, fv):
        """Depth of the leaf holding fine cell (fu, fv); -1 outside the patch."""
        if fu < 0 or fv < 0 or fu >= nu or fv >= nv:
            return -1
        for d in range(max_depth + 1):
            if (d, fu >> (fine - d), fv >> (fine - d)) in leaves:
                return d
        raise AssertionError("quadtree leaves do not cover the patch")  # pragma: no cover

    def outside(d, i, j, level):
        """Representative fine cells just outside each side of leaf (d, i, j), one per level-``level`` cell."""
        size, step = 1 << (fine - d), 1 << (fine - level)
        u0, v0 = i * size, j * size
        for k in range(0, size, step):
            yield u0 + k, v0 - 1       # bottom (v = v0)
            yield u0 + size, v0 + k    # right
            yield u0 + k, v0 + size    # top
            yield u0 - 1, v0 + k       # left

    # 2. restrict: split any leaf with a neighbour more than one level finer
    changed = True
    while changed:
        changed = False
        for d, i, j in sorted(leaves):
            if d + 2 > max_depth or (d, i, j) not in leaves:
                continue
            if any(depth_at(fu, fv) > d + 1 for fu, fv in outside(d, i, j, d + 2)):
                leaves.discard((d, i, j))
                leaves.update((d + 1, 2 * i + di, 2 * j + dj) for di in (0, 1) for dj in (0, 1))
                changed = True

    # 3. triangulate: two triangles, or a fan around the centre through finer neighbours' midpoints
    keys, quads, fans = {}, [], []

    def vid(fu, fv):
        return keys.setdefault((fu, fv), len(keys))

    for d, i, j in sorted(leaves):
        size = 1 << (fine - d)
        h = size // 2
        u0, v0 = i * size, j * size
        corners = [(u0, v0), (u0 + size, v0), (u0 + size, v0 + size), (u0, v0 + size)]
        mids = [(u0 + h, v0), (u0 + size, v0 + h), (u0 + h, v0 + size), (u0, v0 + h)]
        probes = [(u0, v0 - 1), (u0 + size, v0), (u0, v0 + size), (u0 - 1, v0)]
        finer = [depth_at(*p) > d for p in probes]
        if not any(finer):
            quads.append([vid(*c) for c in corners])
            continue
        centre = vid(u0 + h, v0 + h)
        for s in range(4):
            a, b = corners[s], corners[(s + 1) % 4]
            if finer[s]:
                m = vid(*mids[s])
                fans.append((vid(*a), m, centre))
                fans.append((m, vid(*b), centre))
            else:
                fans.append((vid(*a), vid(*b), centre))

    key_arr = np.array(list(keys), np.float64).reshape(-1, 2)
    uv = key_arr / np.array([nu, nv], np.float64)
    pos, _, _, normal = evaluate_points(net, uv)
    faces = [np.asarray(fans, np.int64).reshape(-1, 3)]
    if quads:
        q = np.asarray(quads, np.int64)
        d02 = np.linalg.norm(pos[q[:, 0]] - pos[q[:, 2]], axis=1)
        d13 = np.linalg.norm(pos[q[:, 1]] - pos[q[:, 3]], axis=1)
        along02 = (d02 <= d13)[:, None]
        faces += [np.where(along02, q[:, [0, 1, 2]], q[:, [0, 1, 3]]),
                  np.where(along02, q[:, [0, 2, 3]], q[:, [1, 2, 3]])]
    faces = np.concatenate(faces)
    return Tessellation(pos, normal, uv, faces, np.array(sorted(leaves), np.int64).reshape(-1, 3), tol)


def patch_mesh(net: "np.typing.ArrayLike", tolerance: float = DEFAULT_TOLERANCE, max_depth: int = MAX_DEPTH, **kw
              ) -> Mesh:
    """A :class:`Mesh` of one subdivided patch: exact vertex normals, ``uv``, ``patch`` = 0, ``patch_nets``.

    Parameters
    ----------
    net : (m, n, 3) array_like
        Control net, ``m, n >= 4``.
    tolerance : float, default ``DEFAULT_TOLERANCE``
        Flatness tolerance relative to :func:`net_size`.
    max_depth : int, default ``MAX_DEPTH``
        Deepest quadtree level below a span.
    **kw
        Passed to :class:`Mesh` (``name``, ``material``, ``source``, ...).

    Returns
    -------
    Mesh
        The tessellated patch.

    Raises
    ------
    SceneError
        For an invalid control net (named by the mesh's name and source).
    """
    net = control_net(net, kw.get("source", "<arrays>"), f"mesh {kw.get('name', 'mesh')!r}.control_points")
    t = tessellate(net, tolerance, max_depth)
    return Mesh(t.vertices, t.faces, t.normals, uv=t.uv, patch=np.zeros(len(t.faces), np.int64),
                patch_nets=(net,), **kw)


def _patch_evaluate(mesh, uv, patch, which):
    """Output ``which`` of ``engine.bspline.evaluate_points`` (0 position, 3 normal) per (uv, patch)."""
    from ..engine.bspline import evaluate_points

    uv = np.asarray(uv, np.float64).reshape(-1, 2)
    patch = np.asarray(patch).reshape(-1)
    out = np.empty((len(uv), 3))
    for q in np.unique(patch):
        sel = patch == q
        out[sel] = evaluate_points(mesh.patch_nets[int(q)], uv[sel])[which]
    return out


def patch_points(mesh: Mesh, uv: "np.typing.ArrayLike", patch: "np.typing.ArrayLike") -> np.ndarray:
    """Surface positions (N, 3) of ``mesh``'s patches at ``uv`` (N, 2) on patch ids ``patch`` (N,).

    Parameters
    ----------
    mesh : Mesh
        A mesh with patches (:attr:`Mesh.has_patches`).
    uv : (N, 2) array_like of float
        Normalised patch parameters.
    patch : (N,) array_like of int
        Patch id of each point (index into ``mesh.patch_nets``).

    Returns
    -------
    (N, 3) float64 ndarray
        World coordinates.
    """
    return _patch_evaluate(mesh, uv, patch, 0)


def patch_normals(mesh: Mesh, uv: "np.typing.ArrayLike", patch: "np.typing.ArrayLike") -> np.ndarray:
    """Exact unit normals (N, 3) of ``mesh``'s patches at ``uv`` (N, 2) on patch ids ``patch`` (N,).

    Parameters
    ----------
    mesh : Mesh
        A mesh with patches (:attr:`Mesh.has_patches`).
    uv : (N, 2) array_like of float
        Normalised patch parameters.
    patch : (N,) array_like of int
        Patch id of each point (index into ``mesh.patch_nets``).

    Returns
    -------
    (N, 3) float64 ndarray
        Unit normals along ``S_u x S_v``.
    """
    return _patch_evaluate(mesh, uv, patch, 3)


def read_patch_file(path: str, source: str, field: str) -> tuple[np.ndarray, float | None]:
    """``(control net, tolerance or None)`` of a patch file.

    The file is TOML: ``control_points``, optional ``tolerance`` and ``description``.

    Parameters
    ----------
    path : str or os.PathLike
        The patch file.
    source, field : str
        The scene file and field that name it, for errors.

    Returns
    -------
    net : (m, n, 3) float64 ndarray
        The control net.
    tolerance : float or None
        The file's relative tolerance, if it gives one.

    Raises
    ------
    SceneError
        When the file is missing or not TOML, has an unknown key, lacks ``control_points``, or holds an
        invalid net or tolerance.
    """
    import tomllib
    from pathlib import Path

    path = Path(path)
    if not path.is_file():
        raise SceneError(source, field, f"patch file not found: {path}")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as e:
        raise SceneError(str(path), "", f"invalid patch file (TOML expected): {e}") from None
    for key in data:
        if key not in ("control_points", "tolerance", "description"):
            raise SceneError(str(path), key, "unknown key; allowed keys: control_points, description, tolerance")
    if "control_points" not in data:
        raise SceneError(str(path), "control_points", "missing; this key is required here")
    net = control_net(data["control_points"], str(path), "control_points")
    tol = check_tolerance(data["tolerance"], str(path), "tolerance") if "tolerance" in data else None
    return net, tol


def check_tolerance(value: object, source: str, field: str) -> float:
    """A relative flatness tolerance in [MIN_TOLERANCE, MAX_TOLERANCE].

    Parameters
    ----------
    value : object
        The value to check.
    source, field : str
        Where it comes from, for errors.

    Returns
    -------
    float
        The tolerance.

    Raises
    ------
    SceneError
        For a non-number or one out of range.
    """
    from .validate import number

    return number(value, source, field, MIN_TOLERANCE, MAX_TOLERANCE)
