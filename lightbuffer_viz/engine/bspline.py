"""Uniform bicubic B-spline surfaces: position, tangents and normal at (u, v) (Numba, float64).

A control net ``P`` of shape ``(m, n, 3)`` (``m, n >= 4``; rows along u,
columns along v) defines ``(m - 3) x (n - 3)`` bicubic spans on the uniform
knots.  The parameters are normalised to the whole surface:
``u, v`` in ``[0, 1]``; ``s = u (m - 3)`` picks span ``i = min(floor(s), m - 4)``
with local parameter ``a = s - i`` (likewise ``v``), and

    S(u, v) = sum_{k,l=0..3} N_k(a) N_l(b) P[i + k, j + l]

with the cubic uniform B-spline basis

    N_0 = (1 - a)^3 / 6,  N_1 = (3a^3 - 6a^2 + 4) / 6,
    N_2 = (-3a^3 + 3a^2 + 3a + 1) / 6,  N_3 = a^3 / 6.

``S_u = (m - 3) dS/da`` and ``S_v = (n - 3) dS/db`` are the tangents with
respect to the normalised parameters; the normal is ``normalize(S_u x S_v)``
(zero where the tangents are parallel, e.g. at a collapsed control row).
Parameters outside ``[0, 1]`` are clamped.
"""

import numpy as np
from numba import njit, prange


@njit(cache=True, nogil=True)
def _basis(a, out, dout):
    a2 = a * a
    a3 = a2 * a
    out[0] = (1.0 - a) ** 3 / 6.0
    out[1] = (3.0 * a3 - 6.0 * a2 + 4.0) / 6.0
    out[2] = (-3.0 * a3 + 3.0 * a2 + 3.0 * a + 1.0) / 6.0
    out[3] = a3 / 6.0
    dout[0] = -0.5 * (1.0 - a) ** 2
    dout[1] = 1.5 * a2 - 2.0 * a
    dout[2] = -1.5 * a2 + a + 0.5
    dout[3] = 0.5 * a2


@njit(cache=True, nogil=True)
def _span(u, spans):
    """Span index and local parameter of the normalised parameter ``u`` (clamped to [0, 1])."""
    if u < 0.0:
        u = 0.0
    elif u > 1.0:
        u = 1.0
    s = u * spans
    i = int(np.floor(s))
    if i > spans - 1:
        i = spans - 1
    return i, s - i


@njit(cache=True, nogil=True)
def _eval_one(pts, start, m, n, u, v, p, su, sv):
    """Position ``p``, tangents ``su``, ``sv`` (each (3,)) at (u, v) of the (m, n) net stored
    row-major in ``pts[start:start + m * n]`` ((K, 3) float64)."""
    i, a = _span(u, m - 3)
    j, b = _span(v, n - 3)
    bu = np.empty(4)
    dbu = np.empty(4)
    bv = np.empty(4)
    dbv = np.empty(4)
    _basis(a, bu, dbu)
    _basis(b, bv, dbv)
    for c in range(3):
        p[c] = 0.0
        su[c] = 0.0
        sv[c] = 0.0
    for k in range(4):
        for l in range(4):
            w = bu[k] * bv[l]
            wu = dbu[k] * bv[l]
            wv = bu[k] * dbv[l]
            for c in range(3):
                q = pts[start + (i + k) * n + j + l, c]
                p[c] += w * q
                su[c] += wu * q
                sv[c] += wv * q
    for c in range(3):
        su[c] *= m - 3
        sv[c] *= n - 3


@njit(cache=True, nogil=True)
def _unit_cross(a, b, out):
    x = a[1] * b[2] - a[2] * b[1]
    y = a[2] * b[0] - a[0] * b[2]
    z = a[0] * b[1] - a[1] * b[0]
    length = np.sqrt(x * x + y * y + z * z)
    if length > 0.0:
        x, y, z = x / length, y / length, z / length
    out[0], out[1], out[2] = x, y, z


def evaluate(net, uv, position, du, dv, normal):
    """Position, tangents and unit normal of one surface at many parameters.

    Parameters
    ----------
    net : (m, n, 3) float64
        Control net, ``m, n >= 4``.
    uv : (N, 2) float64
        Normalised parameters in ``[0, 1]`` (clamped).
    position, du, dv, normal : (N, 3) float64
        Outputs: ``S``, ``S_u``, ``S_v`` and ``normalize(S_u x S_v)`` (zero if degenerate).
    """
    net = np.asarray(net, np.float64)
    m, n = net.shape[0], net.shape[1]
    _evaluate(np.ascontiguousarray(net.reshape(m * n, 3)), m, n, np.ascontiguousarray(uv, np.float64),
              position, du, dv, normal)


def evaluate_points(net, uv):
    """``(position, du, dv, normal)``, each (N, 3) float64, of the net (m, n, 3) at ``uv`` (N, 2)."""
    uv = np.asarray(uv, np.float64).reshape(-1, 2)
    out = [np.empty((len(uv), 3)) for _ in range(4)]
    evaluate(net, uv, *out)
    return tuple(out)


@njit(parallel=True, cache=True, nogil=True)
def _evaluate(pts, m, n, uv, position, du, dv, normal):
    for k in prange(uv.shape[0]):
        _eval_one(pts, np.int64(0), m, n, uv[k, 0], uv[k, 1], position[k], du[k], dv[k])
        _unit_cross(du[k], dv[k], normal[k])


@njit(parallel=True, cache=True, nogil=True)
def normals_of_many(points, starts, shapes, patch, uv, normal):
    """Unit normals at (u, v) on several surfaces (the renderer's per-pixel normals).

    Parameters
    ----------
    points : (K, 3) float64
        All control nets, each flattened row-major (``m * n`` points), one after another.
    starts : (P,) int64
        First row of each net in ``points``.
    shapes : (P, 2) int64
        ``(m, n)`` of each net.
    patch : (N,) int32 or int64
        Net of each query; ``< 0`` leaves ``normal[k]`` untouched.
    uv : (N, 2) float64
    normal : (N, 3) float64
        Output: ``normalize(S_u x S_v)``; left untouched where degenerate.
    """
    for k in prange(uv.shape[0]):
        q = patch[k]
        if q < 0:
            continue
        m, n = shapes[q, 0], shapes[q, 1]
        p = np.empty(3)
        su = np.empty(3)
        sv = np.empty(3)
        nn = np.empty(3)
        _eval_one(points, starts[q], m, n, uv[k, 0], uv[k, 1], p, su, sv)
        _unit_cross(su, sv, nn)
        if nn[0] != 0.0 or nn[1] != 0.0 or nn[2] != 0.0:
            normal[k, 0], normal[k, 1], normal[k, 2] = nn[0], nn[1], nn[2]
