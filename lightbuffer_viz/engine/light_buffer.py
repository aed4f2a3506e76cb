"""The light buffer (Fossum & Fussell §3.2; docs/design.md §3).

A ``B x B`` grid of *lb-regions* over the light's window; each region lists
the triangles whose projection from the light centre touches it, sorted by
depth: the paper sorts by the triangle's minimum depth; we sort by a
per-region lower bound of it (:func:`_region_depth`), never smaller.  Stored as CSR arrays (``offsets``, ``items``,
``depth``) rather than linked lists.  ``B`` changes speed only, never a
result bit: the lists only decide which triangles are examined.

Triangle records (``tri``, (T, 16) float64, light-local coordinates,
scene units) hold what the occlusion kernel needs for one triangle in one
cache line pair:

====== =============================================================
0..8   ``a0 b0 d0 a1 b1 d1 a2 b2 d2``: the three vertices
9..11  unit plane normal ``(na, nb, nd)``
12     plane offset ``n . vertex0``
13, 14 min / max over the luxels' clip rectangle of the signed
       distance of the light plane's corners (for plane-side culling);
       for a distant light, of ``n . (τ_x, τ_y, -1)`` over the ``τ``
       rectangle's corners (the signed distance of the ray's point on
       ``d = 0`` is then ``n . p - o + d_p`` times it)
15     minimum depth ``min(d0, d1, d2)``
====== =============================================================

A **distant light** (docs/design.md §14) gets an *orthographic* buffer
(``build_light_buffer(..., orthographic=True)``): the screen is
``s(x) = (a, b)`` with no divide, the window is the bounding rectangle of the
casters' ``(a, b)``, a triangle is listed in the regions its ``(a, b)``
footprint touches, keyed by its least depth there (:func:`_region_depth_ortho`),
and there is no near window (nothing lies behind a light at infinity).
"""

from typing import NamedTuple

import numpy as np
from numba import njit

from .light_space import screen, window


class LightBuffer(NamedTuple):
    """A built light buffer (all arrays read-only by convention).

    Attributes
    ----------
    tri : (T, 16) float64
        Triangle records (see module doc).
    tri_index : (T,) int64
        Index of each record in the caster array it was built from
        (degenerate triangles are dropped).
    resolution : int
        ``B``.
    window : (4,) float64
        ``(x0, y0, region_width, region_height)`` in screen units: ``(a/d, b/d)``
        (dimensionless) for a finite light; for a distant light (``orthographic``)
        light-plane ``(a, b)``, scene units along the light's ``u, v``, the
        orthographic screen ``s(x) = (a, b)`` of docs/design.md §14.
    offsets : (B*B + 1,) int64
        Region ``r = iy * B + ix`` lists ``items[offsets[r]:offsets[r+1]]``.
    items : (M,) int32
        Triangle record indices, each region's sorted by minimum depth.
    depth : (M,) float64
        Depth key of ``items``: a lower bound of the triangle's depth
        wherever it projects into that region (scene units); see
        :func:`_region_depth`.
    region_dmin : (B*B,) float64
        Smallest key in each region (``inf`` when empty).
    d_min : float
        Smallest depth of any triangle part in the window (``inf`` when none).
    near_offsets, near_items, near_depth : arrays
        The *near window* (CSR like the above): triangle parts closer to the
        light's plane than ``d_split``, bucketed orthographically by their
        light-plane ``(a, b)`` on a ``B x B`` grid, each cell sorted by depth.
        Empty unless geometry comes near the light's plane (a lamp in a room).
    near_grid : (5,) float64
        ``(a0, b0, cell_width, cell_height, B)`` of the near window.
    d_split : float
        Depth below which geometry goes to the near window (0: none does).
    near_dmin : float
        Smallest depth in the near window (``inf`` when empty).
    orthographic : bool
        True for a distant light's buffer (module doc): the screen is ``(a, b)``,
        the records' culling columns are per direction, the near window is empty.
    """

    tri: np.ndarray
    tri_index: np.ndarray
    resolution: int
    window: np.ndarray
    offsets: np.ndarray
    items: np.ndarray
    depth: np.ndarray
    region_dmin: np.ndarray
    d_min: float
    near_offsets: np.ndarray
    near_items: np.ndarray
    near_depth: np.ndarray
    near_grid: np.ndarray
    d_split: float
    near_dmin: float
    orthographic: bool = False

    @property
    def kernel_tuple(self):
        """The tuple the kernels read (``lbuf`` of :func:`.occlusion.point_rows`)."""
        return (self.tri, self.offsets, self.items, self.depth, self.region_dmin, self.window, self.resolution,
                self.d_min, self.near_offsets, self.near_items, self.near_depth, self.near_grid, self.d_split,
                self.near_dmin, self.orthographic)

    @property
    def list_lengths(self):
        """(B, B) int64 number of triangles listed in each region (row = y)."""
        b = self.resolution
        return np.diff(self.offsets).reshape(b, b)


def triangle_records(tri_local, light_clip, distant=False):
    """(T, 3, 3) light-local triangles -> (T, 16) records (see module doc); ``distant``: ``light_clip`` is
    the luxels' ``τ`` rectangle and columns 13, 14 are a distant light's (module doc)."""
    t = np.ascontiguousarray(tri_local, np.float64).reshape(-1, 3, 3)
    rec = np.empty((len(t), 16))
    _records(t, np.asarray(light_clip, np.float64), rec, bool(distant))
    return rec


@njit(cache=True, nogil=True)
def _records(t, clip, rec, distant):
    for i in range(t.shape[0]):
        for v in range(3):
            for k in range(3):
                rec[i, 3 * v + k] = t[i, v, k]
        e10, e11, e12 = t[i, 1, 0] - t[i, 0, 0], t[i, 1, 1] - t[i, 0, 1], t[i, 1, 2] - t[i, 0, 2]
        e20, e21, e22 = t[i, 2, 0] - t[i, 0, 0], t[i, 2, 1] - t[i, 0, 1], t[i, 2, 2] - t[i, 0, 2]
        na = e11 * e22 - e12 * e21
        nb = e12 * e20 - e10 * e22
        nd = e10 * e21 - e11 * e20
        length = np.sqrt(na * na + nb * nb + nd * nd)
        if length > 0.0:
            na, nb, nd = na / length, nb / length, nd / length
        rec[i, 9], rec[i, 10], rec[i, 11] = na, nb, nd
        o = na * t[i, 0, 0] + nb * t[i, 0, 1] + nd * t[i, 0, 2]
        rec[i, 12] = o
        lo, hi = np.inf, -np.inf
        for cx in (clip[0], clip[1]):
            for cy in (clip[2], clip[3]):
                # finite: the signed distance of the light-plane corner (cx, cy, 0); distant: the rate
                # n . (τ, -1) at which it changes along the ray per unit of depth travelled
                sd = na * cx + nb * cy - (nd if distant else o)
                lo, hi = min(lo, sd), max(hi, sd)
        rec[i, 13], rec[i, 14] = lo, hi
        rec[i, 15] = min(t[i, 0, 2], t[i, 1, 2], t[i, 2, 2])


#: Widest screen coordinate ``|a / d|`` the window is allowed (about 76 degrees off the light vector):
#: geometry nearer the light's plane than ``lateral extent / WINDOW_LIMIT`` goes to the near window.
WINDOW_LIMIT = 4.0


def _clip_depth(poly, lo, hi):
    """Clip a convex polygon (K, 3) of light-local points to ``lo <= d <= hi`` (exact, linear in d)."""
    for bound, keep_above in ((lo, True), (hi, False)):
        if bound is None or len(poly) == 0:
            continue
        out = []
        n = len(poly)
        for i in range(n):
            a, b = poly[i], poly[(i + 1) % n]
            fa = a[2] - bound if keep_above else bound - a[2]
            fb = b[2] - bound if keep_above else bound - b[2]
            if fa >= 0:
                out.append(a)
            if (fa >= 0) != (fb >= 0):
                out.append(a + (fa / (fa - fb)) * (b - a))
        poly = np.array(out) if out else np.zeros((0, 3))
    return poly


def build_light_buffer(tri_local, resolution, light_clip, scale, slack, degenerate_area, orthographic=False):
    """Bucket light-local triangles into a ``resolution x resolution`` light buffer (and near window).

    Parameters
    ----------
    tri_local : (T, 3, 3) float64
        Caster triangles in light-local ``(a, b, d)``.  Parts behind the
        light's plane (``d <= 0``) can never cut a segment from a point in
        front to a luxel, and are ignored.
    resolution : int
        ``B``, regions per side.
    light_clip : (4,) float64
        The luxels' clip rectangle (for the records' culling bounds).
    scale : float
        Scene size (scene units).
    slack : float
        Relative padding of window and region tests.
    degenerate_area : float
        Triangles with area below ``(degenerate_area * scale)**2`` are dropped.
    orthographic : bool, default False
        A distant light's buffer (module doc): ``light_clip`` is the luxels'
        ``τ`` rectangle, and every triangle must lie at ``d > 0`` (the frame's
        origin beyond the scene, :class:`lightbuffer_viz.ShadowSetup`).

    Geometry beside the light, near its plane, would make the window (screen
    ``a/d``) unbounded.  The paper proposes the faces of a cube of windows;
    we split by depth instead: parts at ``d >= d_split`` go to the
    perspective window, parts at ``d < d_split`` to an orthographic *near
    window* on the light plane, where a point's candidates lie within the
    luxels' rectangle stretched toward the point (see ``point_rows``).  Both
    windows list the same triangle records, so a triangle in both is still
    examined once per point, and exactness is unchanged.
    """
    t = np.asarray(tri_local, np.float64).reshape(-1, 3, 3)
    area2 = np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)
    keep = np.nonzero((area2 > 2 * (degenerate_area * scale) ** 2) & (t[:, :, 2].max(axis=1) > 0))[0]
    t = t[keep]
    rec = triangle_records(t, light_clip, orthographic)
    b = int(resolution)
    if orthographic:
        return _orthographic_buffer(t, rec, keep, b, slack)
    lateral = float(np.abs(t[:, :, :2]).max()) if len(t) else 0.0
    d_split = lateral / WINDOW_LIMIT if len(t) and t[:, :, 2].min() < lateral / WINDOW_LIMIT else 0.0
    # parts for the perspective window (d >= d_split), fanned into triangles that keep their record index
    far_tris, far_owner, far_dmin, near_parts = [], [], [], []
    for i, tri in enumerate(t):
        dmin = tri[:, 2].min()
        if d_split == 0.0 or dmin >= d_split:
            far_tris.append(tri)
            far_owner.append(i)
            far_dmin.append(dmin)
            continue
        far = _clip_depth(tri, d_split, None)
        for k in range(1, len(far) - 1):
            far_tris.append(np.stack([far[0], far[k], far[k + 1]]))
            far_owner.append(i)
            far_dmin.append(d_split)
        near = _clip_depth(tri, 0.0, d_split)
        if len(near) >= 3:
            near_parts.append((i, near))
    far_tris = np.array(far_tris).reshape(-1, 3, 3)
    far_owner = np.array(far_owner, np.int64)
    far_dmin = np.array(far_dmin, np.float64)
    wx0, wx1, wy0, wy1 = window(far_tris, slack)
    win = np.array([wx0, wy0, (wx1 - wx0) / b, (wy1 - wy0) / b])
    scr = screen(far_tris.reshape(-1, 3)).reshape(-1, 3, 2) if len(far_tris) else np.zeros((0, 3, 2))
    offsets, items, depth, region_dmin = _region_lists(scr, far_owner, far_dmin, rec, b, win, slack, False)
    d_min = float(far_dmin.min()) if len(far_dmin) else np.inf
    near = _near_window(near_parts, b, slack)
    return LightBuffer(rec, keep.astype(np.int64), b, win, offsets, items, depth, region_dmin, d_min, *near,
                       float(d_split), float(min((p[:, 2].min() for _, p in near_parts), default=np.inf)))


def _orthographic_buffer(t, rec, keep, b, slack):
    """A distant light's buffer of the kept light-local triangles ``t`` (T, 3, 3) and their records (module doc).

    Every triangle lies at ``d > 0`` and is listed whole: the screen ``(a, b)`` is bounded wherever the
    triangle is, so nothing needs a near window.
    """
    wx0, wx1, wy0, wy1 = window(t, slack, orthographic=True)
    win = np.array([wx0, wy0, (wx1 - wx0) / b, (wy1 - wy0) / b])
    scr = np.ascontiguousarray(t[:, :, :2])
    dmin = t[:, :, 2].min(axis=1) if len(t) else np.zeros(0)
    offsets, items, depth, region_dmin = _region_lists(scr, np.arange(len(t), dtype=np.int64), dmin, rec, b, win,
                                                       slack, True)
    d_min = float(dmin.min()) if len(dmin) else np.inf
    return LightBuffer(rec, keep.astype(np.int64), b, win, offsets, items, depth, region_dmin, d_min,
                       *_near_window([], b, slack), 0.0, np.inf, True)


def _region_lists(scr, owner, part_dmin, rec, b, win, slack, ortho):
    """The regions' CSR lists of screen triangle parts ``scr`` (P, 3, 2), sorted by depth key (:func:`_bucket`).

    Returns ``(offsets (B*B + 1,) int64, items (M,) int32, depth (M,) float64, region_dmin (B*B,) float64)``.
    """
    counts = np.zeros(b * b, np.int64)
    _bucket(scr, owner, part_dmin, rec, b, win, slack, counts, np.zeros(1, np.int64), np.zeros(0, np.int32),
            np.zeros(0), True, ortho)
    offsets = np.zeros(b * b + 1, np.int64)
    np.cumsum(counts, out=offsets[1:])
    items = np.empty(offsets[-1], np.int32)
    depth = np.empty(len(items))
    _bucket(scr, owner, part_dmin, rec, b, win, slack, np.zeros(b * b, np.int64), offsets, items, depth, False,
            ortho)
    region_dmin = np.full(b * b, np.inf)
    _sort_regions(offsets, items, depth, region_dmin)
    return offsets, items, depth, region_dmin


def _near_window(parts, b, slack):
    """CSR of near parts ``[(record, (K, 3) polygon)]`` over an orthographic B x B grid of (a, b)."""
    if not parts:
        return (np.zeros(b * b + 1, np.int64), np.zeros(0, np.int32), np.zeros(0),
                np.array([0.0, 0.0, 1.0, 1.0, float(b)]))
    lo = np.min([p[:, :2].min(axis=0) for _, p in parts], axis=0)
    hi = np.max([p[:, :2].max(axis=0) for _, p in parts], axis=0)
    span = np.maximum(hi - lo, 1e-300)
    lo, hi = lo - slack * span - 1e-300, hi + slack * span + 1e-300
    cw, ch = (hi - lo) / b
    cells = [[] for _ in range(b * b)]
    for rec_index, p in parts:
        jx0, jy0 = np.floor((p[:, :2].min(axis=0) - lo) / (cw, ch) - slack).astype(int)
        jx1, jy1 = np.floor((p[:, :2].max(axis=0) - lo) / (cw, ch) + slack).astype(int)
        key = max(0.0, float(p[:, 2].min()))
        for jy in range(max(jy0, 0), min(jy1, b - 1) + 1):
            for jx in range(max(jx0, 0), min(jx1, b - 1) + 1):
                cells[jy * b + jx].append((key, rec_index))
    offsets = np.zeros(b * b + 1, np.int64)
    offsets[1:] = np.cumsum([len(c) for c in cells])
    items = np.empty(offsets[-1], np.int32)
    depth = np.empty(offsets[-1])
    for r, c in enumerate(cells):
        c.sort()
        for k, (key, i) in enumerate(c):
            items[offsets[r] + k] = i
            depth[offsets[r] + k] = key
    return offsets, items, depth, np.array([lo[0], lo[1], cw, ch, float(b)])


@njit(cache=True, nogil=True)
def _bucket(scr, owner, part_dmin, rec, b, win, slack, counts, offsets, items, depth, count_only, ortho):
    """Count (``count_only``) or list the regions each screen triangle touches, with depth keys.

    ``scr`` (P, 3, 2) float64 screen vertices of triangle parts, ``owner``
    (P,) the record index of each part, ``part_dmin`` (P,) its smallest depth,
    ``rec`` the (T, 16) records.
    A region is touched when it overlaps the triangle's bounding box and no
    triangle edge separates it (2-D separating axes), both with a tolerance
    of ``slack`` region sizes: conservative, so every touched region is
    listed.  Each listing gets the key :func:`_region_depth` (``ortho``: the
    screen is a distant light's ``(a, b)``, the key :func:`_region_depth_ortho`).
    """
    x0, y0, rw, rh = win[0], win[1], win[2], win[3]
    fill = offsets[:-1].copy() if not count_only else offsets
    for t in range(scr.shape[0]):
        xmin = min(scr[t, 0, 0], scr[t, 1, 0], scr[t, 2, 0])
        xmax = max(scr[t, 0, 0], scr[t, 1, 0], scr[t, 2, 0])
        ymin = min(scr[t, 0, 1], scr[t, 1, 1], scr[t, 2, 1])
        ymax = max(scr[t, 0, 1], scr[t, 1, 1], scr[t, 2, 1])
        ix0 = max(int(np.floor((xmin - x0) / rw - slack)), 0)
        ix1 = min(int(np.floor((xmax - x0) / rw + slack)), b - 1)
        iy0 = max(int(np.floor((ymin - y0) / rh - slack)), 0)
        iy1 = min(int(np.floor((ymax - y0) / rh + slack)), b - 1)
        for iy in range(iy0, iy1 + 1):
            ry0 = y0 + iy * rh
            for ix in range(ix0, ix1 + 1):
                rx0 = x0 + ix * rw
                if _separated(scr, t, rx0, ry0, rw, rh, slack):
                    continue
                r = iy * b + ix
                if count_only:
                    counts[r] += 1
                else:
                    items[fill[r]] = owner[t]
                    if ortho:
                        depth[fill[r]] = _region_depth_ortho(rec, owner[t], part_dmin[t], rx0, ry0, rw, rh, slack)
                    else:
                        depth[fill[r]] = _region_depth(rec, owner[t], part_dmin[t], rx0, ry0, rw, rh, slack)
                    fill[r] += 1


@njit(cache=True, nogil=True)
def _separated(scr, t, rx0, ry0, rw, rh, slack):
    """True when one edge line of screen triangle ``t`` has the whole region box outside."""
    for e in range(3):
        px, py = scr[t, e, 0], scr[t, e, 1]
        qx, qy = scr[t, (e + 1) % 3, 0], scr[t, (e + 1) % 3, 1]
        sx, sy = scr[t, (e + 2) % 3, 0], scr[t, (e + 2) % 3, 1]
        nx, ny = -(qy - py), qx - px
        side = nx * (sx - px) + ny * (sy - py)
        if side == 0.0:
            continue  # degenerate on screen: the bounding box alone decides
        if side < 0.0:
            nx, ny = -nx, -ny
        best = -np.inf
        for cx in (rx0, rx0 + rw):
            for cy in (ry0, ry0 + rh):
                best = max(best, nx * (cx - px) + ny * (cy - py))
        if best < -slack * (abs(nx) * rw + abs(ny) * rh):
            return True
    return False


@njit(cache=True, nogil=True)
def _region_depth(rec, t, dmin, rx0, ry0, rw, rh, slack):
    """A lower bound of the depth of triangle ``t`` wherever it projects into a region.

    The paper keys every list by the triangle's smallest depth.  Within one
    region a large triangle (a ground plane) is usually much deeper than its
    nearest corner: on the screen ray ``x = d (s_x, s_y, 1)`` its plane
    ``n . x = o`` lies at ``d = o / (n_a s_x + n_b s_y + n_d)``, which over the
    region's rectangle is smallest at a corner (when the denominator keeps
    one sign there).  The key is the larger of that and the triangle's own
    minimum, less ``slack``: still a lower bound, so walks stay exact, but
    lists stop sooner and far regions are skipped.
    """
    dmax = max(rec[t, 2], rec[t, 5], rec[t, 8])
    na, nb, nd, o = rec[t, 9], rec[t, 10], rec[t, 11], rec[t, 12]
    best = np.inf
    sign = 0.0
    for cx in (rx0, rx0 + rw):
        for cy in (ry0, ry0 + rh):
            den = na * cx + nb * cy + nd
            if den == 0.0 or (sign != 0.0 and (den > 0.0) != (sign > 0.0)):
                return dmin
            sign = den
            d = o / den
            if not d > 0.0:
                return dmin
            best = min(best, d)
    key = max(dmin, min(best, dmax))
    return key - slack * key


#: Smallest ``|n_d|`` of a unit plane normal for which :func:`_region_depth_ortho` reads the plane's depth at
#: the region's corners: the rounding of ``(o - n_a a - n_b b) / n_d`` then stays below 1e-11 of the scene's
#: size, far under the key's slack (every depth is at least half the scene's size, ShadowSetup's frame).
#: Steeper triangles (whose footprints are slivers anyway) are keyed by their least depth.
ORTHO_MIN_ND = 1e-3


@njit(cache=True, nogil=True)
def _region_depth_ortho(rec, t, dmin, rx0, ry0, rw, rh, slack):
    """A lower bound of the depth of triangle ``t`` wherever its ``(a, b)`` footprint lies in a region
    (a distant light's orthographic buffer).

    Over the screen point ``(a, b)`` the plane ``n . x = o`` lies at depth
    ``d = (o - n_a a - n_b b) / n_d``, linear in ``(a, b)``, so its least value
    over the region's rectangle is at a corner.  The key is the larger of that
    and the triangle's own minimum (capped at its maximum), less ``slack``:
    a lower bound, so walks stay exact (as :func:`_region_depth`).
    """
    dmax = max(rec[t, 2], rec[t, 5], rec[t, 8])
    na, nb, nd, o = rec[t, 9], rec[t, 10], rec[t, 11], rec[t, 12]
    if abs(nd) < ORTHO_MIN_ND:
        return dmin
    best = np.inf
    for cx in (rx0, rx0 + rw):
        for cy in (ry0, ry0 + rh):
            best = min(best, (o - na * cx - nb * cy) / nd)
    key = max(dmin, min(best, dmax))
    return key - slack * key


@njit(cache=True, nogil=True)
def _sort_regions(offsets, items, depth, region_dmin):
    """Sort each region's items by their depth key (stable); record each region's smallest key."""
    for r in range(offsets.shape[0] - 1):
        s, e = offsets[r], offsets[r + 1]
        if e == s:
            continue
        d = depth[s:e].copy()
        order = np.argsort(d, kind="mergesort")
        seg = items[s:e].copy()
        for k in range(e - s):
            items[s + k] = seg[order[k]]
            depth[s + k] = d[order[k]]
        region_dmin[r] = depth[s]
