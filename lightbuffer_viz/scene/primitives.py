"""Built-in primitives (what a scene file's ``primitive = "..."`` names).

All return :class:`Mesh` with outward (or +normal-side) counter-clockwise faces.
Curved sheets (``bump``, ``saddle``, ``arch``) are simple parametric surfaces;
the paper-like scene uses bicubic B-spline patches instead (:mod:`.patches`).
"""

import numpy as np

from .mesh import Mesh


def _grid_faces(nu, nv):
    """Faces of an (nu+1) x (nv+1) vertex grid, two triangles per cell, u fastest."""
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="xy")
    a = (j * (nu + 1) + i).ravel()
    b, c, d = a + 1, a + nu + 1, a + nu + 2
    return np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)]).astype(np.int64)


def _frame(normal):
    n = np.asarray(normal, dtype=np.float64)
    n = n / np.linalg.norm(n)
    helper = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
    e1 = np.cross(helper, n)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(n, e1), n


def plane(center: "np.typing.ArrayLike" = (0, 0, 0), normal: "np.typing.ArrayLike" = (0, 0, 1),
          size: tuple[float, float] = (1.0, 1.0), resolution: tuple[int, int] = (1, 1), **kw) -> Mesh:
    """A rectangle of ``size`` centred at ``center`` facing ``normal``, split into a grid.

    Parameters
    ----------
    center : (3,) array_like of float, default (0, 0, 0)
        The rectangle's centre (world coordinates).
    normal : (3,) array_like of float, default (0, 0, 1)
        The side it faces (normalised); near-horizontal planes have their first edge along x.
    size : (float, float), default (1, 1)
        Its sides (scene units).
    resolution : (int, int), default (1, 1)
        Cells along each side; two triangles per cell.
    **kw
        Passed to :class:`Mesh` (``name``, ``material``, ``casts_shadows``, ``receives_shadows``, ...).

    Returns
    -------
    Mesh
        ``(nu + 1) * (nv + 1)`` vertices with the normal as vertex normals.
    """
    nu, nv = resolution
    e1, e2, n = _frame(normal)
    if abs(np.dot(n, [0, 0, 1.0])) > 0.9:  # near-horizontal: first edge along x projected onto the plane
        e1 = np.array([1.0, 0, 0]) - n[0] * n
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(n, e1)
    s = np.linspace(-0.5, 0.5, nu + 1) * size[0]
    t = np.linspace(-0.5, 0.5, nv + 1) * size[1]
    S, T = np.meshgrid(s, t, indexing="xy")
    v = np.asarray(center, float) + S.ravel()[:, None] * e1 + T.ravel()[:, None] * e2
    normals = np.broadcast_to(n, v.shape).copy()
    return Mesh(v, _grid_faces(nu, nv), normals, **kw)


def sphere(center: "np.typing.ArrayLike" = (0, 0, 0), radius: float = 1.0, resolution: tuple[int, int] = (32, 16), **kw
          ) -> Mesh:
    """A UV sphere with one vertex at each pole (no degenerate faces).

    Parameters
    ----------
    center : (3,) array_like of float, default (0, 0, 0)
        The centre (world coordinates).
    radius : float, default 1.0
        Scene units.
    resolution : (int, int), default (32, 16)
        ``(n_theta, n_phi)``: vertices around each ring, and bands from pole to pole.
    **kw
        Passed to :class:`Mesh`.

    Returns
    -------
    Mesh
        Outward faces, exact unit normals as vertex normals.
    """
    n_theta, n_phi = resolution
    c = np.asarray(center, float)
    theta = np.linspace(0, 2 * np.pi, n_theta, endpoint=False)
    phi = np.linspace(0, np.pi, n_phi + 1)[1:-1]
    P, T = np.meshgrid(phi, theta, indexing="ij")
    ring = np.stack([np.sin(P) * np.cos(T), np.sin(P) * np.sin(T), np.cos(P)], -1).reshape(-1, 3)
    unit = np.vstack([[0, 0, 1.0], ring, [0, 0, -1.0]])
    faces = []
    top, bottom = 0, len(unit) - 1
    for k in range(n_theta):
        k1 = (k + 1) % n_theta
        faces.append([top, 1 + k, 1 + k1])
        for r in range(n_phi - 2):
            a, b = 1 + r * n_theta + k, 1 + r * n_theta + k1
            c_, d = a + n_theta, b + n_theta
            faces += [[a, c_, d], [a, d, b]]
        last = 1 + (n_phi - 2) * n_theta
        faces.append([last + k, bottom, last + k1])
    return Mesh(c + radius * unit, np.array(faces, dtype=np.int64), unit.copy(), **kw)


def box(center: "np.typing.ArrayLike" = (0, 0, 0), size: "np.typing.ArrayLike" = (1.0, 1.0, 1.0), resolution: int = 1,
        **kw) -> Mesh:
    """An axis-aligned box, each face split into ``resolution`` x ``resolution`` cells.

    Parameters
    ----------
    center : (3,) array_like of float, default (0, 0, 0)
        The centre (world coordinates).
    size : (3,) array_like of float, default (1, 1, 1)
        Its sides along x, y and z (scene units).
    resolution : int, default 1
        Cells along each edge of each face.
    **kw
        Passed to :class:`Mesh`.

    Returns
    -------
    Mesh
        Six separate faces (vertices not shared along the edges), outward, flat normals.
    """
    c = np.asarray(center, float)
    h = np.asarray(size, float) / 2
    verts, faces, normals = [], [], []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            n = np.zeros(3)
            n[axis] = sign
            u_ax, v_ax = [a for a in range(3) if a != axis]
            if sign < 0:
                u_ax, v_ax = v_ax, u_ax
            s = np.linspace(-1, 1, resolution + 1)
            S, T = np.meshgrid(s, s, indexing="xy")
            v = np.zeros((S.size, 3))
            v[:, axis] = sign * h[axis]
            v[:, u_ax] = S.ravel() * h[u_ax]
            v[:, v_ax] = T.ravel() * h[v_ax]
            f = _grid_faces(resolution, resolution)
            # orient outward
            t = v[f[0]]
            if np.dot(np.cross(t[1] - t[0], t[2] - t[0]), n) < 0:
                f = f[:, ::-1]
            faces.append(f + sum(len(x) for x in verts))
            verts.append(v + c)
            normals.append(np.broadcast_to(n, v.shape))
    return Mesh(np.vstack(verts), np.vstack(faces), np.vstack(normals), **kw)


def torus(center: "np.typing.ArrayLike" = (0, 0, 0), radius: float = 1.0, tube: float = 0.3,
          resolution: tuple[int, int] = (32, 16), **kw) -> Mesh:
    """A torus around the z axis.

    Parameters
    ----------
    center : (3,) array_like of float, default (0, 0, 0)
        The centre (world coordinates).
    radius : float, default 1.0
        Distance from the centre to the tube's centre line (scene units).
    tube : float, default 0.3
        The tube's radius (scene units).
    resolution : (int, int), default (32, 16)
        Vertices around the z axis and around the tube.
    **kw
        Passed to :class:`Mesh`.

    Returns
    -------
    Mesh
        Outward faces, exact unit normals as vertex normals.
    """
    nu, nv = resolution
    u = np.linspace(0, 2 * np.pi, nu, endpoint=False)
    v = np.linspace(0, 2 * np.pi, nv, endpoint=False)
    U, V = np.meshgrid(u, v, indexing="xy")
    U, V = U.ravel(), V.ravel()
    ring = radius + tube * np.cos(V)
    pts = np.stack([ring * np.cos(U), ring * np.sin(U), tube * np.sin(V)], 1)
    nrm = np.stack([np.cos(V) * np.cos(U), np.cos(V) * np.sin(U), np.sin(V)], 1)
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="xy")
    a = (j * nu + i).ravel()
    b = (j * nu + (i + 1) % nu).ravel()
    c_ = (((j + 1) % nv) * nu + i).ravel()
    d = (((j + 1) % nv) * nu + (i + 1) % nu).ravel()
    faces = np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c_], 1)])
    return Mesh(pts + np.asarray(center, float), faces, nrm, **kw)


def _sheet(fn, center, size, resolution, rotate_deg, **kw):
    nu, nv = resolution
    s = np.linspace(-0.5, 0.5, nu + 1)
    t = np.linspace(-0.5, 0.5, nv + 1)
    S, T = np.meshgrid(s, t, indexing="xy")
    pts = fn(S.ravel(), T.ravel(), np.asarray(size, float))
    m = Mesh(pts, _grid_faces(nu, nv), **kw)
    return m.transformed(rotate_deg=rotate_deg, translate=center)


def bump(center: "np.typing.ArrayLike" = (0, 0, 0), size: tuple[float, float] = (1.0, 1.0), height: float = 0.4,
         resolution: tuple[int, int] = (20, 20), rotate_deg: "np.typing.ArrayLike" = (0, 0, 0), **kw) -> Mesh:
    """A square sheet raised into a smooth dome: z = height * cos^2(pi s) cos^2(pi t).

    Parameters
    ----------
    center : (3,) array_like of float, default (0, 0, 0)
        Where the sheet's centre goes (after the rotation).
    size : (float, float), default (1, 1)
        The sheet's extent along x and y (scene units); ``s, t`` run over -1/2..1/2.
    height : float, default 0.4
        The dome's height (scene units).
    resolution : (int, int), default (20, 20)
        Cells along x and y.
    rotate_deg : (3,) array_like of float, default (0, 0, 0)
        Rotations about x, y, z (degrees), as :meth:`Mesh.transformed`.
    **kw
        Passed to :class:`Mesh`.

    Returns
    -------
    Mesh
        The sheet, its normals computed from the faces ("up" before the rotation).
    """
    def f(s, t, sz):
        return np.stack([s * sz[0], t * sz[1], height * np.cos(np.pi * s) ** 2 * np.cos(np.pi * t) ** 2], 1)
    return _sheet(f, center, size, resolution, rotate_deg, **kw)


def saddle(center: "np.typing.ArrayLike" = (0, 0, 0), size: tuple[float, float] = (1.0, 1.0), height: float = 0.3,
           resolution: tuple[int, int] = (20, 20), rotate_deg: "np.typing.ArrayLike" = (0, 0, 0), **kw) -> Mesh:
    """A hyperbolic-paraboloid sheet: z = 4 * height * s * t.

    Parameters
    ----------
    center : (3,) array_like of float, default (0, 0, 0)
        Where the sheet's centre goes (after the rotation).
    size : (float, float), default (1, 1)
        The sheet's extent along x and y (scene units); ``s, t`` run over -1/2..1/2.
    height : float, default 0.3
        Height of the corners (scene units).
    resolution : (int, int), default (20, 20)
        Cells along x and y.
    rotate_deg : (3,) array_like of float, default (0, 0, 0)
        Rotations about x, y, z (degrees), as :meth:`Mesh.transformed`.
    **kw
        Passed to :class:`Mesh`.

    Returns
    -------
    Mesh
        The sheet, its normals computed from the faces.
    """
    def f(s, t, sz):
        return np.stack([s * sz[0], t * sz[1], 4 * height * s * t], 1)
    return _sheet(f, center, size, resolution, rotate_deg, **kw)


def arch(center: "np.typing.ArrayLike" = (0, 0, 0), size: tuple[float, float] = (1.0, 1.0), height: float = 0.5,
         resolution: tuple[int, int] = (24, 12), rotate_deg: "np.typing.ArrayLike" = (0, 0, 0), **kw) -> Mesh:
    """A sheet bent into half a cylinder along y: an arch ``size[0]`` wide, ``height`` tall.

    Parameters
    ----------
    center : (3,) array_like of float, default (0, 0, 0)
        Where the arch's base centre goes (after the rotation).
    size : (float, float), default (1, 1)
        Width across the arch (x) and length along it (y), scene units.
    height : float, default 0.5
        The arch's height (scene units).
    resolution : (int, int), default (24, 12)
        Cells around the arch and along it.
    rotate_deg : (3,) array_like of float, default (0, 0, 0)
        Rotations about x, y, z (degrees), as :meth:`Mesh.transformed`.
    **kw
        Passed to :class:`Mesh`.

    Returns
    -------
    Mesh
        The sheet, its normals computed from the faces.
    """
    def f(s, t, sz):
        ang = np.pi * (s + 0.5)
        return np.stack([-0.5 * sz[0] * np.cos(ang), t * sz[1], height * np.sin(ang)], 1)
    return _sheet(f, center, size, resolution, rotate_deg, **kw)


#: name -> (function, parameters a scene file may give besides the common ones)
PRIMITIVES = {
    "plane": (plane, {"center", "normal", "size", "resolution"}),
    "sphere": (sphere, {"center", "radius", "resolution"}),
    "box": (box, {"center", "size", "resolution"}),
    "torus": (torus, {"center", "radius", "tube", "resolution"}),
    "bump": (bump, {"center", "size", "height", "resolution", "rotate_deg"}),
    "saddle": (saddle, {"center", "size", "height", "resolution", "rotate_deg"}),
    "arch": (arch, {"center", "size", "height", "resolution", "rotate_deg"}),
}
