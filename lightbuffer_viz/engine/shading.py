"""Shading a pixel from its occlusion factors: Phong with attenuation (Fossum & Fussell §4).

The paper paints each pixel, for each light, with "the intensity as the
attenuation factor times (1 - the occlusion factor)", multiplied by "the
standard cosine and cosine-raised-to-a-power terms" (Phong).  Per pixel at
``p`` with unit normal ``n``, eye ``e`` and material ``m``:

* ``N = n`` if ``n . (e - p) >= 0`` else ``-n`` (surfaces are two-sided:
  the side facing the eye is shaded), ``V = (e - p) / |e - p|``.
* For each light ``k`` (centre ``c``, unit light vector ``w``, linear RGB
  ``I_k``, occlusion ``o_k(p)``), with ``L = (c - p) / |c - p|``:

  - no contribution when ``(p - c) . w <= 0`` (``p`` is on or behind the
    light's plane: the emitter is one-sided) or ``N . L <= 0``;
  - otherwise, with ``R = 2 (N . L) N - L``::

        C_k = I_k  a_k(p)  (1 - o_k(p))  [ kd (N . L) + ks max(0, R . V)^s ]

* ``colour(p) = ambient * kd + sum_k C_k`` (linear RGB, not clipped);
  background pixels (material ``-1``) get ``background``.

Attenuation ``a_k(p)`` (the paper's "attenuation factor", free once ``p`` is
known; it models "directional light sources, as well as the effects of
increasing distance"):

* :data:`ATT_NONE`: ``1``.
* :data:`ATT_INVERSE_SQUARE`: ``(d_ref / |c - p|)^2`` with
  ``params = [d_ref, 0, 0]``: 1 at the reference distance, 1/4 at twice it.
* :data:`ATT_SPOT`: with ``params = [cos θ_outer, cos θ_inner, 0]`` and
  ``cos θ = w . (p - c) / |p - c|``: 1 inside the inner cone
  (``cos θ >= cos θ_inner``), 0 outside the outer (``cos θ <= cos θ_outer``),
  between them ``smoothstep(t) = t^2 (3 - 2 t)`` of
  ``t = (cos θ - cos θ_outer) / (cos θ_inner - cos θ_outer)``: monotone in
  the angle, continuous, with zero slope at both cone edges.
* :data:`ATT_DISTANT`: a distant light (docs/design.md §14), parallel light
  of irradiance ``I_k`` on a surface facing it: ``L = -w`` at every point
  (``c`` is not used), no light plane to be behind, no fall-off and no spot
  cone, ``a_k = 1``.  ``L`` is the disk's centre direction: across a disk
  of angular radius ``α`` the cosine ``N . L`` of a luxel differs from the
  centre's by at most ``sin θ sin α + (1 - cos α)`` (``θ`` the angle of
  incidence), below ``0.0047`` for the sun (``α = 0.265°``), and the
  luxels average out the odd part of it, leaving ``≈ α² / 4 ~ 5e-6`` of the
  value: far below one 8-bit step.

All arrays are float64 except the material indices (int32) and attenuation
kinds (int64); colours are linear RGB (encode to sRGB once, at output:
:func:`lightbuffer_viz.colour.encode_srgb`).
"""

import numpy as np
from numba import njit, prange

#: attenuation kinds (``att_kind`` values)
ATT_NONE, ATT_INVERSE_SQUARE, ATT_SPOT, ATT_DISTANT = 0, 1, 2, 3


@njit(cache=True, nogil=True)
def attenuation(kind, params, center, w, p):
    """Attenuation factor of one light at one point (see the module docstring).

    Parameters
    ----------
    kind : int
        :data:`ATT_NONE`, :data:`ATT_INVERSE_SQUARE` or :data:`ATT_SPOT`.
    params : (3,) float64
        ``[d_ref, 0, 0]`` (inverse square; scene units) or
        ``[cos θ_outer, cos θ_inner, 0]`` (spot); ignored for none.
    center, w : (3,) float64
        Light centre (scene units) and unit light vector.
    p : (3,) float64
        The point (scene units), ``p != center``.

    Returns
    -------
    float
        In ``[0, 1]`` for none and spot; ``(d_ref / |c - p|)^2`` (any ``> 0``)
        for inverse square.
    """
    if kind == ATT_INVERSE_SQUARE:
        d2 = (center[0] - p[0]) ** 2 + (center[1] - p[1]) ** 2 + (center[2] - p[2]) ** 2
        return params[0] * params[0] / d2
    if kind == ATT_SPOT:
        dx, dy, dz = p[0] - center[0], p[1] - center[1], p[2] - center[2]
        dist = np.sqrt(dx * dx + dy * dy + dz * dz)
        cos_t = (w[0] * dx + w[1] * dy + w[2] * dz) / dist
        cos_outer, cos_inner = params[0], params[1]
        if cos_t >= cos_inner:
            return 1.0
        if cos_t <= cos_outer:
            return 0.0
        t = (cos_t - cos_outer) / (cos_inner - cos_outer)
        return t * t * (3.0 - 2.0 * t)
    return 1.0


@njit(parallel=True, cache=True, nogil=True)
def shade(position, normal, material, eye, kd, ks, shininess, light_center, light_w, light_rgb,
          att_kind, att_params, occlusion, ambient, background, out):
    """Phong shading of every pixel with per-light attenuation and occlusion, in parallel over rows.

    Parameters
    ----------
    position : (H, W, 3) float64
        World position of the surface seen through each pixel (scene units).
    normal : (H, W, 3) float64
        Unit surface normal there; may face away from the eye (it is flipped).
    material : (H, W) int32
        Index into ``kd``, ``ks``, ``shininess``; ``-1`` = background pixel.
    eye : (3,) float64
        Camera position (scene units).
    kd, ks : (M, 3) float64
        Diffuse and specular reflectance, linear RGB.
    shininess : (M,) float64
        Phong exponent (> 0).
    light_center : (K, 3) float64
        Light centres (scene units); not used for a distant light (:data:`ATT_DISTANT`).
    light_w : (K, 3) float64
        Unit light vectors (the lit side is ``(p - c) . w > 0``; a distant light's ``w`` points from it
        toward the scene, ``L = -w``).
    light_rgb : (K, 3) float64
        Light colour times power, linear RGB.
    att_kind : (K,) int64
        Attenuation kind of each light (:data:`ATT_NONE` ...; :data:`ATT_DISTANT` for a distant light).
    att_params : (K, 3) float64
        Attenuation parameters (see :func:`attenuation`).
    occlusion : (K, H, W) float64
        Occlusion factor of each light at each pixel, in ``[0, 1]`` (0 lit).
    ambient : (3,) float64
        Ambient light, linear RGB (multiplied by ``kd``).
    background : (3,) float64
        Colour of background pixels, linear RGB.
    out : (H, W, 3) float64
        Output: linear RGB, not clipped.
    """
    h, wd = material.shape
    n_lights = light_center.shape[0]
    for i in prange(h):
        for j in range(wd):
            m = material[i, j]
            if m < 0:
                for ch in range(3):
                    out[i, j, ch] = background[ch]
                continue
            p0, p1, p2 = position[i, j, 0], position[i, j, 1], position[i, j, 2]
            vx, vy, vz = eye[0] - p0, eye[1] - p1, eye[2] - p2
            vl = np.sqrt(vx * vx + vy * vy + vz * vz)
            if vl > 0.0:
                vx, vy, vz = vx / vl, vy / vl, vz / vl
            nx, ny, nz = normal[i, j, 0], normal[i, j, 1], normal[i, j, 2]
            if nx * vx + ny * vy + nz * vz < 0.0:
                nx, ny, nz = -nx, -ny, -nz
            r, g, b = ambient[0] * kd[m, 0], ambient[1] * kd[m, 1], ambient[2] * kd[m, 2]
            for k in range(n_lights):
                kind = att_kind[k]
                if kind == ATT_DISTANT:  # parallel light: toward the light everywhere, nothing behind it
                    if occlusion[k, i, j] >= 1.0:
                        continue
                    lx, ly, lz = -light_w[k, 0], -light_w[k, 1], -light_w[k, 2]
                else:
                    c0, c1, c2 = light_center[k, 0], light_center[k, 1], light_center[k, 2]
                    if (p0 - c0) * light_w[k, 0] + (p1 - c1) * light_w[k, 1] + (p2 - c2) * light_w[k, 2] <= 0.0:
                        continue  # on or behind the light's plane: a one-sided emitter sends nothing
                    if occlusion[k, i, j] >= 1.0:
                        continue  # umbra: nothing of this light arrives
                    lx, ly, lz = c0 - p0, c1 - p1, c2 - p2
                    ll = np.sqrt(lx * lx + ly * ly + lz * lz)
                    lx, ly, lz = lx / ll, ly / ll, lz / ll
                n_dot_l = nx * lx + ny * ly + nz * lz
                if n_dot_l <= 0.0:
                    continue
                scale = 1.0 - occlusion[k, i, j]
                if kind != ATT_NONE and kind != ATT_DISTANT:
                    scale *= attenuation(att_kind[k], att_params[k], light_center[k], light_w[k], position[i, j])
                if scale == 0.0:
                    continue
                rx = 2.0 * n_dot_l * nx - lx
                ry = 2.0 * n_dot_l * ny - ly
                rz = 2.0 * n_dot_l * nz - lz
                r_dot_v = rx * vx + ry * vy + rz * vz
                spec = 0.0
                if r_dot_v > 0.0 and (ks[m, 0] > 0.0 or ks[m, 1] > 0.0 or ks[m, 2] > 0.0):
                    spec = r_dot_v ** shininess[m]  # only materials with a specular term pay for it
                r += light_rgb[k, 0] * scale * (kd[m, 0] * n_dot_l + ks[m, 0] * spec)
                g += light_rgb[k, 1] * scale * (kd[m, 1] * n_dot_l + ks[m, 1] * spec)
                b += light_rgb[k, 2] * scale * (kd[m, 2] * n_dot_l + ks[m, 2] * spec)
            out[i, j, 0] = r
            out[i, j, 1] = g
            out[i, j, 2] = b


@njit(parallel=True, cache=True, nogil=True)
def encode_srgb8(linear, out):
    """8-bit sRGB of a linear-RGB image: clip to [0, 1], IEC 61966-2-1 encoding, round.

    Parameters
    ----------
    linear : (H, W, 3) float64
        Linear RGB.
    out : (H, W, 3) uint8
        Output: ``round(255 * f(x))`` with ``f(x) = 12.92 x`` up to 0.0031308,
        ``1.055 x^(1/2.4) - 0.055`` above — the same numbers as colour-science's
        ``cctf_encoding(function="sRGB")`` (``lightbuffer_viz.colour.encode_srgb``,
        against which it is tested), at a tenth of its cost.
    """
    h, w = linear.shape[0], linear.shape[1]
    for i in prange(h):
        for j in range(w):
            for c in range(3):
                x = min(max(linear[i, j, c], 0.0), 1.0)
                if x <= 0.0031308:
                    v = 12.92 * x
                else:
                    v = 1.055 * x ** (1.0 / 2.4) - 0.055
                out[i, j, c] = np.uint8(np.rint(v * 255.0))
