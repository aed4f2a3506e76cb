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


def plane(center=(0, 0, 0), normal=(0, 0, 1), size=(1.0, 1.0), resolution=(1, 1), **kw):
    """A rectangle of ``size`` centred at ``center`` facing ``normal``, split into a grid."""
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


def sphere(center=(0, 0, 0), radius=1.0, resolution=(32, 16), **kw):
    """A UV sphere with one vertex at each pole (no degenerate faces)."""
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


def box(center=(0, 0, 0), size=(1.0, 1.0, 1.0), resolution=1, **kw):
    """An axis-aligned box, each face split into ``resolution`` x ``resolution`` cells."""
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


def torus(center=(0, 0, 0), radius=1.0, tube=0.3, resolution=(32, 16), **kw):
    """A torus around the z axis."""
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


def bump(center=(0, 0, 0), size=(1.0, 1.0), height=0.4, resolution=(20, 20), rotate_deg=(0, 0, 0), **kw):
    """A square sheet raised into a smooth dome: z = height * cos^2(pi s) cos^2(pi t)."""
    def f(s, t, sz):
        return np.stack([s * sz[0], t * sz[1], height * np.cos(np.pi * s) ** 2 * np.cos(np.pi * t) ** 2], 1)
    return _sheet(f, center, size, resolution, rotate_deg, **kw)


def saddle(center=(0, 0, 0), size=(1.0, 1.0), height=0.3, resolution=(20, 20), rotate_deg=(0, 0, 0), **kw):
    """A hyperbolic-paraboloid sheet: z = 4 * height * s * t."""
    def f(s, t, sz):
        return np.stack([s * sz[0], t * sz[1], 4 * height * s * t], 1)
    return _sheet(f, center, size, resolution, rotate_deg, **kw)


def arch(center=(0, 0, 0), size=(1.0, 1.0), height=0.5, resolution=(24, 12), rotate_deg=(0, 0, 0), **kw):
    """A sheet bent into half a cylinder along y: an arch ``size[0]`` wide, ``height`` tall."""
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
