"""Slow, obviously correct geometry for the tests (numpy, float64).

Used to decide whether a disagreement between the light buffer and the
brute-force reference is a *tie*: the point–luxel segment passes within the
documented tolerance of a triangle's edge, or starts on a triangle.
"""

import numpy as np


def point_segment_distance(p, a, b):
    """Distance from points p (..., 3) to segments [a, b] (..., 3)."""
    ab = b - a
    denom = np.einsum("...i,...i->...", ab, ab)
    t = np.where(denom > 0, np.einsum("...i,...i->...", p - a, ab) / np.where(denom > 0, denom, 1), 0.0)
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * ab), axis=-1)


def segment_segment_distance(p0, p1, q0, q1):
    """Distance between segments [p0, p1] and [q0, q1] (broadcast over leading axes).

    Closest points by Ericson, *Real-Time Collision Detection* §5.1.9, with the
    degenerate cases handled by point–segment distances.
    """
    d1, d2, r = p1 - p0, q1 - q0, p0 - q0
    a = np.einsum("...i,...i->...", d1, d1)
    e = np.einsum("...i,...i->...", d2, d2)
    f = np.einsum("...i,...i->...", d2, r)
    c = np.einsum("...i,...i->...", d1, r)
    b = np.einsum("...i,...i->...", d1, d2)
    denom = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(denom > 1e-300, np.clip((b * f - c * e) / denom, 0, 1), 0.0)
        t = (b * s + f) / np.where(e > 0, e, 1)
    s = np.where(t < 0, np.clip(-c / np.where(a > 0, a, 1), 0, 1), np.where(t > 1, np.clip((b - c) / np.where(a > 0, a, 1), 0, 1), s))
    t = np.clip(t, 0, 1)
    cp = p0 + s[..., None] * d1
    cq = q0 + t[..., None] * d2
    dist = np.linalg.norm(cp - cq, axis=-1)
    # endpoints against the other segment, which covers every degenerate case
    alt = np.minimum.reduce([point_segment_distance(p0, q0, q1), point_segment_distance(p1, q0, q1),
                             point_segment_distance(q0, p0, p1), point_segment_distance(q1, p0, p1)])
    return np.minimum(dist, alt)


def point_triangle_distance(p, tri):
    """Distance from points p (..., 3) to triangles tri (..., 3, 3)."""
    a, b, c = tri[..., 0, :], tri[..., 1, :], tri[..., 2, :]
    n = np.cross(b - a, c - a)
    nn = np.linalg.norm(n, axis=-1)
    edges = np.minimum.reduce([point_segment_distance(p, a, b), point_segment_distance(p, b, c),
                               point_segment_distance(p, c, a)])
    with np.errstate(divide="ignore", invalid="ignore"):
        un = n / nn[..., None]
        h = np.einsum("...i,...i->...", p - a, un)
        q = p - h[..., None] * un
        inside = np.ones(np.shape(h), bool)
        for u, v in ((a, b), (b, c), (c, a)):
            inside &= np.einsum("...i,...i->...", np.cross(v - u, q - u), n) >= 0
    return np.where((nn > 0) & inside, np.abs(h), edges)


def tie_pairs(points, luxels, tris, n_idx, l_idx, tol):
    """For pairs (n_idx[k], l_idx[k]): True where the segment point→luxel is a tie.

    A tie: the segment passes within ``tol`` of some triangle edge, or the
    point lies within ``tol`` of some triangle, or the luxel does.
    """
    if len(n_idx) == 0:
        return np.zeros(0, bool)
    p = points[n_idx][:, None, :]                  # (K, 1, 3)
    q = luxels[l_idx][:, None, :]
    t = tris[None]                                 # (1, T, 3, 3)
    dist = np.full((len(n_idx), len(tris)), np.inf)
    for e in range(3):
        a, b = t[..., e, :], t[..., (e + 1) % 3, :]
        dist = np.minimum(dist, segment_segment_distance(p, q, a, b))
    dist = np.minimum(dist, point_triangle_distance(p, t))
    dist = np.minimum(dist, point_triangle_distance(q, t))
    return dist.min(axis=1) <= tol


def classify(points, luxels, tris, lightbuffer, reference, tol):
    """Compare two (N, L) visibilities; returns (n_disagree, n_ties, n_real) counts."""
    n_idx, l_idx = np.nonzero(lightbuffer != reference)
    ties = tie_pairs(points, luxels, tris, n_idx, l_idx, tol)
    return len(n_idx), int(ties.sum()), int((~ties).sum())


def ray_ties(points, dirs, tris, n_idx, l_idx, tol, far):
    """Ties of rays: the segment to a point ``far`` along the direction (beyond every triangle) is a tie."""
    ends = points[n_idx] + far * dirs[l_idx] / np.linalg.norm(dirs[l_idx], axis=1)[:, None]
    k = np.arange(len(n_idx))
    return tie_pairs(points[n_idx], ends, tris, k, k, tol)


def nearest_hits(origin, dirs, tris, near, chunk=256):
    """Brute-force nearest ray/triangle hits: every ray against every triangle (Möller–Trumbore).

    ``origin`` (3,), ``dirs`` (P, 3) un-normalised directions, ``tris``
    (T, 3, 3).  A hit needs ``det != 0``, ``u >= 0``, ``v >= 0``,
    ``u + v <= 1`` and ``t > near``; triangles of exactly zero area never
    hit; the nearest wins, the smaller index on equal ``t``.  Returns
    ``(tri (P,) int64 with -1 for none, t (P,) with inf for none, u (P,), v (P,))``.
    """
    origin = np.asarray(origin, np.float64)
    dirs = np.asarray(dirs, np.float64)
    v0, e1, e2 = tris[:, 0], tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]
    ok = np.any(np.cross(e1, e2) != 0, axis=1)
    tvec = origin - v0                                        # (T, 3)
    qvec = np.cross(tvec, e1)                                 # (T, 3)
    n = len(dirs)
    tri = np.full(n, -1, np.int64)
    best_t, best_u, best_v = np.full(n, np.inf), np.zeros(n), np.zeros(n)
    for s in range(0, n, chunk):
        d = dirs[s:s + chunk, None, :]                        # (C, 1, 3)
        pvec = np.cross(d, e2[None])                          # (C, T, 3)
        det = np.einsum("ctk,tk->ct", pvec, e1)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / det
            u = np.einsum("ctk,tk->ct", pvec, tvec) * inv
            v = np.einsum("ck,tk->ct", d[:, 0], qvec) * inv
            t = np.einsum("tk,tk->t", e2, qvec)[None] * inv
        hit = ok[None] & (det != 0) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > near)
        t = np.where(hit, t, np.inf)
        k = np.argmin(t, axis=1)                              # first index among equal minima
        rows = np.arange(len(k))
        found = np.isfinite(t[rows, k])
        tri[s:s + chunk] = np.where(found, k, -1)
        best_t[s:s + chunk] = t[rows, k]
        best_u[s:s + chunk] = np.where(found, u[rows, k], 0.0)
        best_v[s:s + chunk] = np.where(found, v[rows, k], 0.0)
    return tri, best_t, best_u, best_v


def rays_near_edges(origin, dirs, tris, length, tol, chunk=256):
    """(P,) bool: the ray segment ``[origin, origin + length * dir]`` passes within ``tol`` of a triangle edge.

    Exact segment–segment distances (:func:`segment_segment_distance`), taken
    only for the (ray, edge) pairs that the edge's bounding sphere cannot
    rule out (distance to its midpoint minus half its length).
    """
    origin = np.asarray(origin, np.float64)
    a = np.concatenate([tris[:, 0], tris[:, 1], tris[:, 2]])  # every edge, (3T, 3)
    b = np.concatenate([tris[:, 1], tris[:, 2], tris[:, 0]])
    mid, radius = 0.5 * (a + b), 0.5 * np.linalg.norm(b - a, axis=1)
    out = np.zeros(len(dirs), bool)
    for s in range(0, len(dirs), chunk):
        p1 = origin + length * dirs[s:s + chunk]              # (C, 3)
        p0 = np.broadcast_to(origin, p1.shape)
        bound = point_segment_distance(mid[None], p0[:, None], p1[:, None]) - radius[None]
        ray, edge = np.nonzero(bound <= tol)
        if len(ray):
            dist = segment_segment_distance(p0[ray], p1[ray], a[edge], b[edge])
            np.logical_or.at(out, s + ray[dist <= tol], True)
    return out


def segment_hits(point, luxels, tris):
    """(L, T) bool: does the open segment point -> luxel cross triangle t (numpy Möller–Trumbore)?"""
    d = luxels - point                                    # (L, 3)
    v0, e1, e2 = tris[:, 0], tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]
    h = np.cross(d[:, None, :], e2[None])                 # (L, T, 3)
    det = np.einsum("tc,ltc->lt", e1, h)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        s = point - v0                                    # (T, 3)
        u = np.einsum("tc,ltc->lt", s, h) * inv
        q = np.cross(s, e1)                               # (T, 3)
        v = np.einsum("lc,tc->lt", d, q) * inv
        t = np.einsum("tc,tc->t", e2, q)[None] * inv
    return (det != 0) & (u >= 0) & (u <= 1) & (v >= 0) & (u + v <= 1) & (t > 0) & (t < 1)
