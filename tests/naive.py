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
