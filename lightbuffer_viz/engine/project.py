"""Projection of a triangle from the shaded point onto the light plane (§4.1, Figs. 4–6).

A vertex ``t`` (light-local ``(a_t, b_t, d_t)``) seen from the point ``p``
lands on the light plane at ``q = p + (t - p) d_p / (d_p - d_t)``.  In
homogeneous form this map is *linear* in ``t``::

    X = a_t d_p - a_p d_t,   Y = b_t d_p - b_p d_t,   W = d_p - d_t,
    q = (X / W, Y / W)      (light-plane coordinates, scene units)

(the paper's ``x_l = cf (x_t - x_p) d_t d_p / (d_p - d_t)`` in other units),
so the triangle can be clipped *before* the divide by any plane of 3-D space
with plain linear interpolation along its edges.  We clip against

* ``W >= near * d_p``: keep only what lies in front of the point's depth
  plane (the paper's "infinite planar regions" of Figure 6 never arise);
* ``W <= d_p`` (``d >= 0``), only when a vertex lies behind the light's
  plane: a segment to a luxel never goes there;
* the four planes through ``p`` and the sides of the luxels' clip rectangle
  (``cx0 W <= X <= cx1 W``, ``cy0 W <= Y <= cy1 W``).

What survives is a bounded convex polygon of at most 8 vertices with
``W > 0``: dividing gives finite coordinates, never inf or NaN.  A triangle
lying wholly well in front of the point (``W >= FRONT d_p`` at every
vertex, the common case) needs none of this: its image is a bounded
triangle, divided directly; the scan conversion clamps it to the grid.  The paper's
Figure 5 non-linearity (the image of an edge's midpoint is not the midpoint
of its image) is why interpolation happens in ``(X, Y, W)``, not after the
divide.

A *distant* light (docs/design.md §14, ``distant=True``) has luxels that are
directions ``τ`` (tangent coordinates).  The ray from ``p`` along ``τ``
meets ``t`` iff ``τ = (a_t - a_p, b_t - b_p) / (d_p - d_t)``, so the map is
the translation::

    X = a_t - a_p,   Y = b_t - b_p,   W = d_p - d_t,   τ = (X / W, Y / W)

(the finite map with the point moved to unit depth), clipped by the same
planes before the divide: ``W >= near * scale`` (relative to the scene's
size, since ``d_p`` means nothing at infinity) and the four planes through
the point and the luxels' ``τ`` rectangle.
"""

import numpy as np
from numba import njit

#: polygon buffers hold 3 vertices + one per clip plane, rounded up
MAX_POLY = 16

#: a triangle whose every vertex is at least this fraction of ``d_p`` in front
#: of the point's depth plane is divided directly, without the side clips
FRONT = 1e-3


@njit(cache=True, nogil=True)
def _clip(xs, ys, ws, n, ox, oy, ow, ka, kb, kc, k0):
    """Sutherland–Hodgman: keep ``ka X + kb Y + kc W + k0 >= 0``; returns the new vertex count."""
    m = 0
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        fi = ka * xs[i] + kb * ys[i] + kc * ws[i] + k0
        fj = ka * xs[j] + kb * ys[j] + kc * ws[j] + k0
        if fi >= 0.0:
            ox[m], oy[m], ow[m] = xs[i], ys[i], ws[i]
            m += 1
        if (fi >= 0.0) != (fj >= 0.0):
            s = fi / (fi - fj)
            ox[m] = xs[i] + s * (xs[j] - xs[i])
            oy[m] = ys[i] + s * (ys[j] - ys[i])
            ow[m] = ws[i] + s * (ws[j] - ws[i])
            m += 1
    return m


@njit(cache=True, nogil=True)
def project_from_point(tri, t, pa, pb, dp, clip, near, buf, px, py, always_clip=False, distant=False, scale=1.0):
    """Project triangle record ``t`` (see :func:`project_vertices`, which does the work)."""
    return project_vertices(tri[t, 0], tri[t, 1], tri[t, 2], tri[t, 3], tri[t, 4], tri[t, 5], tri[t, 6], tri[t, 7],
                            tri[t, 8], pa, pb, dp, clip, near, buf, px, py, always_clip, distant, scale)


@njit(cache=True, nogil=True)
def project_vertices(a0, b0, d0, a1, b1, d1, a2, b2, d2, pa, pb, dp, clip, near, buf, px, py, always_clip=False,
                     distant=False, scale=1.0):
    """Project the light-local triangle ``(a_k, b_k, d_k)`` from point ``(pa, pb, dp)`` onto the light plane.

    Parameters
    ----------
    a0, b0, d0, a1, b1, d1, a2, b2, d2 : float
        The triangle's light-local vertices (scene units).
    pa, pb, dp : float
        Light-local point; ``dp > 0``.
    clip : (4,) float64
        ``(cx0, cx1, cy0, cy1)`` light-plane clip rectangle (scene units).
    near : float
        Relative near-plane margin (``config.NEAR_PLANE``).
    buf : (6, MAX_POLY) float64
        Scratch space.
    px, py : (MAX_POLY,) float64
        Output polygon vertices, light-plane coordinates (scene units).
    always_clip : bool, optional
        Clip against the side planes even when the triangle lies wholly in front of the point
        (the occlusion kernels leave it False: there the scan conversion clamps instead).  True
        gives exactly the part of the image inside the clip rectangle, as the teaching steps draw it.
    distant : bool, optional
        A distant light (module doc): ``clip``, ``px`` and ``py`` are tangent coordinates ``τ``
        (dimensionless), the map is the translation ``(a_t - a_p, b_t - b_p, d_p - d_t)`` and the
        near plane is ``W >= near * scale``.
    scale : float, optional
        The scene's size (scene units); read only when ``distant``.

    Returns
    -------
    int
        Number of polygon vertices (0 when nothing of the triangle projects
        inside the clip rectangle from in front of the point).
    """
    xs, ys, ws = buf[0], buf[1], buf[2]
    ox, oy, ow = buf[3], buf[4], buf[5]
    unit = scale if distant else dp  # the depth the near plane and FRONT are relative to
    wmin = near * unit
    behind = 0
    beyond = 0  # vertices behind the light's own plane (d < 0): a lamp inside the scene
    for k in range(3):
        if k == 0:
            ta, tb, td = a0, b0, d0
        elif k == 1:
            ta, tb, td = a1, b1, d1
        else:
            ta, tb, td = a2, b2, d2
        if distant:
            xs[k] = ta - pa
            ys[k] = tb - pb
        else:
            xs[k] = ta * dp - pa * td
            ys[k] = tb * dp - pb * td
        ws[k] = dp - td
        if ws[k] < wmin:
            behind += 1
        if td < 0.0:
            beyond += 1
    if behind == 3 or beyond == 3:
        return 0
    cx0, cx1, cy0, cy1 = clip[0], clip[1], clip[2], clip[3]
    # quick reject: all three vertices outside one side plane
    for side in range(4):
        out = 0
        for k in range(3):
            if side == 0:
                f = xs[k] - cx0 * ws[k]
            elif side == 1:
                f = cx1 * ws[k] - xs[k]
            elif side == 2:
                f = ys[k] - cy0 * ws[k]
            else:
                f = cy1 * ws[k] - ys[k]
            if f < 0.0:
                out += 1
        if out == 3:
            return 0
    if behind == 0 and beyond == 0 and not always_clip:
        # the common case: the whole triangle is clearly in front of the point's depth plane, so
        # the divide is safe (|X/W| stays within (scene size / FRONT) of the clip rectangle; a distant
        # light's within 1 / FRONT) and
        # the side planes would only trim what the scan conversion clamps away anyway
        front = True
        for k in range(3):
            if ws[k] < FRONT * unit:
                front = False
        if front:
            for k in range(3):
                px[k] = xs[k] / ws[k]
                py[k] = ys[k] / ws[k]
            return 3
    n = np.int64(3)  # typed, not literal (a literal 3 compiles _clip once more)
    if behind:
        n = _clip(xs, ys, ws, n, ox, oy, ow, 0.0, 0.0, 1.0, -wmin)
        xs, ys, ws, ox, oy, ow = ox, oy, ow, xs, ys, ws
    if beyond:  # keep d >= 0, i.e. W <= d_p: the segment to a luxel never goes behind the light
        n = _clip(xs, ys, ws, n, ox, oy, ow, 0.0, 0.0, -1.0, dp)
        xs, ys, ws, ox, oy, ow = ox, oy, ow, xs, ys, ws
    n = _clip(xs, ys, ws, n, ox, oy, ow, 1.0, 0.0, -cx0, 0.0)
    n = _clip(ox, oy, ow, n, xs, ys, ws, -1.0, 0.0, cx1, 0.0)
    n = _clip(xs, ys, ws, n, ox, oy, ow, 0.0, 1.0, -cy0, 0.0)
    n = _clip(ox, oy, ow, n, xs, ys, ws, 0.0, -1.0, cy1, 0.0)
    for k in range(n):
        w = ws[k]
        if w < wmin:  # only rounding can get here: the side planes imply W >= 0
            w = wmin
        x, y = xs[k] / w, ys[k] / w
        # clamp rounding excursions back onto the clip rectangle
        px[k] = min(max(x, cx0), cx1)
        py[k] = min(max(y, cy0), cy1)
    return n
