"""The eye depth buffer: what the camera sees at each pixel centre (Fossum & Fussell §3.2; docs/design.md §7–8).

Among the auxiliary structures of §3.2 the paper keeps "a traditional depth
buffer from the observer's point of view, which contains the projected depth
of the nearest intersection of a ray through the center of a pixel with an
object in the scene, a pointer to this visible triangle, and the values of
the parameters u and v at that point", and "a linked list of records to
describe where, along each scanline, one patch stops, and another begins".
The adaptive strips (§4) bisect between exact samples wherever that patch
changes, and shading (§4) rebuilds the visible point and its normal from
``(triangle, u, v)``.  This module computes both structures exactly, one ray
per pixel centre:

* **Camera.**  ``f = normalize(look_at - eye)``, ``r = normalize(f x up)``,
  ``u = r x f``; ``tan_half = tan(fov / 2)`` of the *vertical* field of view,
  ``aspect = W / H``.  Pixel ``(j, i)`` (row 0 at the top) looks along the
  un-normalised direction

      d = f + ((2 (i + 1/2) / W - 1) tan_half aspect) r + ((1 - 2 (j + 1/2) / H) tan_half) u,

  so ``d . f = 1`` and the hit parameter ``t`` of ``eye + t d`` *is* the
  view-axis depth.

* **Ray casting from the eye.**  Every ray starts at the eye, so the
  Möller–Trumbore test needs, per triangle ``(v0, e1 = v1 - v0, e2 = v2 - v0)``
  with ``w = v0 - eye`` and ``n = e1 x e2``, only three dot products with
  ``d`` (``A = e2 x w`` and ``B = w x e1`` precomputed)::

      t  = (w . n) / (d . n)       b1 = (d . A) / (d . n)       b2 = (d . B) / (d . n)

  (algebraically identical to Möller–Trumbore with origin ``eye``).  A hit
  needs ``d . n != 0``, ``b1 >= 0``, ``b2 >= 0``, ``b1 + b2 <= 1`` (closed
  triangle) and ``t > near``; the nearest wins, the smaller triangle index
  on exactly equal ``t``.  Degenerate triangles (area below
  ``(config.DEGENERATE_AREA * extent)**2``, the extent that of the
  triangles and the eye) never hit.

* **Screen tiles.**  Testing every triangle at every pixel would be exact
  but slow, so triangles are binned into ``config.DEPTH_TILE``-pixel square
  tiles by the bounding box of their projection.  Geometry may pass behind
  the eye (a ground plane under the camera): each triangle is first clipped,
  in camera space, to ``z >= near / 2``; the clipped polygon is convex and
  wholly in front, so the box of its projected vertices bounds every pixel
  centre whose ray can hit the triangle with ``t > near`` (``near / 2`` leaves
  a margin far above rounding).  Boxes are padded by :data:`BIN_PAD` pixels.
  A tile's list is sorted by the triangles' smallest clipped depth, and a
  pixel's walk stops once that depth exceeds the nearest hit so far.  The
  tiles, boxes and early stop only choose which triangles are tested; the
  result is that of testing all of them.

* **Scan-line runs.**  Each row is cut into maximal runs of equal surface id
  (background included, id -1), stored CSR-style (``run_offsets``, ``runs``).
"""

from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .. import config
from ..errors import EngineError

#: Padding, in pixels, of every triangle's projected bounding box.  Rounding
#: in the projection and in the hit test is ~1e-12 pixel; half a pixel is far
#: beyond it and costs a few extra (rejected) tests per triangle.
BIN_PAD = 0.5

#: Columns of a triangle record (see :func:`_triangle_records`).
_N, _A, _B, _WN, _ZMIN, _BOX = 0, 3, 6, 9, 10, 11
_REC = 15


class DepthBuffer(NamedTuple):
    """What the eye sees at each pixel centre (arrays read-only by convention).

    Attributes
    ----------
    tri : (H, W) int32
        Index of the nearest triangle hit by the pixel centre's ray; -1 = background.
    bary : (H, W, 2) float64
        Barycentric weights ``(b1, b2)`` of vertices 1 and 2 (``b0 = 1 - b1 - b2``); 0 for background.
    position : (H, W, 3) float64
        World position ``eye + t * dir`` of the hit (scene units); 0 for background.
    normal : (H, W, 3) float64
        Unit normal interpolated from the triangle's vertex normals with the
        barycentrics, not flipped toward the eye; 0 for background (and where
        the interpolated normal vanishes).
    depth : (H, W) float64
        Distance along the view axis (scene units); ``inf`` for background.
    surface : (H, W) int32
        Surface id of the hit triangle; -1 for background.
    run_offsets : (H + 1,) int64
        Row ``j``'s runs are ``runs[run_offsets[j]:run_offsets[j + 1]]``.
    runs : (R, 3) int32
        ``[first column, last column + 1, surface id]``: maximal runs of equal
        surface along each row, background runs (id -1) included.
    """

    tri: np.ndarray
    bary: np.ndarray
    position: np.ndarray
    normal: np.ndarray
    depth: np.ndarray
    surface: np.ndarray
    run_offsets: np.ndarray
    runs: np.ndarray


def camera_frame(eye, look_at, up, fov_deg, width, height):
    """Orthonormal camera frame.

    The camera is taken as valid, as :class:`lightbuffer_viz.scene.Camera` checks it when made
    (``look_at`` off the eye, ``up`` not along the view direction, ``fov`` from 1 to 170 degrees,
    sizes of at least one pixel); the renderer passes a Camera's fields.

    Returns
    -------
    eye : (3,) float64
    forward : (3,) float64
        ``normalize(look_at - eye)``.
    right : (3,) float64
        ``normalize(forward x up)``.
    up : (3,) float64
        True up ``right x forward``.
    tan_half : float
        ``tan(fov / 2)``, ``fov_deg`` the vertical field of view in degrees.
    aspect : float
        ``width / height``.

    Examples
    --------
    >>> e, f, r, u, th, a = camera_frame((0, 0, 5), (0, 0, 0), (0, 1, 0), 90, 4, 2)
    >>> (f + 0).tolist(), (r + 0).tolist(), (u + 0).tolist(), round(th, 12), a
    ([0.0, 0.0, -1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 1.0, 2.0)
    """
    eye = np.asarray(eye, np.float64).reshape(3)
    look_at = np.asarray(look_at, np.float64).reshape(3)
    up = np.asarray(up, np.float64).reshape(3)
    view = look_at - eye
    forward = view / np.linalg.norm(view)
    side = np.cross(forward, up)
    right = side / np.linalg.norm(side)
    true_up = np.cross(right, forward)
    tan_half = float(np.tan(np.radians(fov_deg) / 2))
    return eye, forward, right, true_up, tan_half, float(width) / float(height)


def pixel_rays(eye, look_at, up, fov_deg, width, height):
    """(H, W, 3) float64 un-normalised ray directions through the pixel centres.

    ``d = f + sx r + sy u`` with ``sx = (2 (i + 1/2) / W - 1) tan_half aspect``
    and ``sy = (1 - 2 (j + 1/2) / H) tan_half`` (row 0 at the top), so
    ``d . f = 1``: a hit ``eye + t d`` has view-axis depth ``t``.
    """
    _, f, r, u, tan_half, aspect = camera_frame(eye, look_at, up, fov_deg, width, height)
    w, h = int(width), int(height)
    sx = (2.0 * (np.arange(w) + 0.5) / w - 1.0) * tan_half * aspect
    sy = (1.0 - 2.0 * (np.arange(h) + 0.5) / h) * tan_half
    return np.ascontiguousarray(f[None, None, :] + sx[None, :, None] * r[None, None, :]
                                + sy[:, None, None] * u[None, None, :])


def scene_extent(tris, eye):
    """Diagonal of the bounding box of the triangles' vertices and the eye (scene units, > 0)."""
    pts = np.concatenate([np.asarray(tris, np.float64).reshape(-1, 3), np.asarray(eye, np.float64).reshape(1, 3)])
    ext = float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0)))
    return ext if ext > 0 else 1.0


def render_depth_buffer(eye, look_at, up, fov_deg, width, height, tris, vertex_normals, tri_surface, near=None):
    """Cast one ray per pixel centre from the eye; nearest hit, its barycentrics, normal and surface.

    Parameters
    ----------
    eye, look_at, up : (3,) float64
        Camera (world, scene units); see :func:`camera_frame`.
    fov_deg : float
        Vertical field of view in degrees.
    width, height : int
        Image size in pixels (``W``, ``H``).
    tris : (T, 3, 3) float64
        World triangles (scene units).
    vertex_normals : (T, 3, 3) float64
        Unit normals at each triangle's corners.
    tri_surface : (T,) int32
        Surface id of each triangle (e.g. its mesh index).
    near : float, optional
        Only hits with view-axis depth ``t > near`` count (scene units, > 0).
        Default ``config.EYE_NEAR`` (1e-9) times the eye's distance to
        ``look_at``, plus 64 ulps of the eye's largest coordinate: relative to
        the camera, not to the scene's extent, so an object far away changes
        nothing.  Binning clips triangles at ``near / 2``, so ``near`` stays
        well above rounding.

    Returns
    -------
    DepthBuffer

    Examples
    --------
    >>> import numpy as np
    >>> tri = np.array([[[-1., -1, 0], [1, -1, 0], [0, 1, 0]]])
    >>> db = render_depth_buffer((0, 0, 2), (0, 0, 0), (0, 1, 0), 60, 4, 4, tri,
    ...                          np.tile([0., 0, 1], (1, 3, 1)), np.zeros(1, np.int32))
    >>> int(db.tri[2, 2]), float(db.depth[2, 2])
    (0, 2.0)
    """
    eye, f, r, u, tan_half, aspect = camera_frame(eye, look_at, up, fov_deg, width, height)
    w, h = int(width), int(height)
    tris = np.ascontiguousarray(np.asarray(tris, np.float64).reshape(-1, 3, 3))
    normals = np.ascontiguousarray(np.asarray(vertex_normals, np.float64).reshape(-1, 3, 3))
    surf = np.ascontiguousarray(np.asarray(tri_surface).astype(np.int32).reshape(-1))
    if not (len(tris) == len(normals) == len(surf)):
        raise EngineError(f"tris, vertex_normals and tri_surface disagree in length: "
                         f"{len(tris)}, {len(normals)}, {len(surf)}")
    scale = scene_extent(tris, eye)  # for the conservative bounds only
    if near is None:  # the camera's own scale: a far, unrelated object changes nothing here
        near = config.EYE_NEAR * float(np.linalg.norm(np.asarray(look_at, np.float64) - eye)) \
            + 64 * np.finfo(np.float64).eps * float(np.abs(eye).max())
    near = float(near)
    if not near > 0:
        raise EngineError(f"near must be positive, got {near}")
    rays = pixel_rays(eye, look_at, up, fov_deg, w, h)

    rec, orig = _triangle_records(tris, eye, f, r, u, tan_half, aspect, w, h, near, scale)
    tile = int(config.DEPTH_TILE)
    ntx, nty = (w + tile - 1) // tile, (h + tile - 1) // tile
    counts = np.zeros(ntx * nty, np.int64)
    _bin(rec, tile, ntx, counts, np.zeros(1, np.int64), np.zeros(0, np.int32), True)
    offsets = np.zeros(ntx * nty + 1, np.int64)
    np.cumsum(counts, out=offsets[1:])
    items = np.empty(offsets[-1], np.int32)
    _bin(rec, tile, ntx, counts, offsets, items, False)

    tri_out = np.empty((h, w), np.int32)
    bary = np.empty((h, w, 2))
    position = np.empty((h, w, 3))
    normal = np.empty((h, w, 3))
    depth = np.empty((h, w))
    surface = np.empty((h, w), np.int32)
    _cast(rays, eye, rec, orig, normals, surf, offsets, items, _tile_order(ntx * nty), tile, ntx,
          near, config.BOUND_SLACK * scale, tri_out, bary, position, normal, depth, surface)
    run_counts = np.empty(h, np.int64)
    _count_runs(surface, run_counts)
    run_offsets = np.zeros(h + 1, np.int64)
    np.cumsum(run_counts, out=run_offsets[1:])
    runs = np.empty((run_offsets[-1], 3), np.int32)
    _fill_runs(surface, run_offsets, runs)
    return DepthBuffer(tri_out, bary, position, normal, depth, surface, run_offsets, runs)


def _triangle_records(tris, eye, f, r, u, tan_half, aspect, w, h, near, scale):
    """Hit-test and binning records of the non-degenerate triangles, sorted by smallest clipped depth.

    Returns ``rec`` (K, 15) float64 — ``n = e1 x e2`` (0..2), ``A = e2 x w``
    (3..5), ``B = w x e1`` (6..8), ``w . n`` (9), the smallest depth of the
    part in front of ``z = near / 2`` (10), and its padded pixel box
    ``ix0, ix1, iy0, iy1`` (11..14, inclusive pixel indices) — and ``orig``
    (K,) int32, each record's index in ``tris``.  Triangles that reach no
    pixel centre (wholly behind ``near / 2`` or off screen) are left out.
    """
    if len(tris) == 0:
        return np.zeros((0, _REC)), np.zeros(0, np.int32)
    v0 = tris[:, 0]
    e1 = tris[:, 1] - v0
    e2 = tris[:, 2] - v0
    wv = v0 - eye
    n = np.cross(e1, e2)
    area2 = np.linalg.norm(n, axis=1)
    rel = tris - eye
    cam = np.ascontiguousarray(np.stack([rel @ r, rel @ u, rel @ f], axis=-1))  # (T, 3, 3) camera x, y, z
    boxes = np.empty((len(tris), 5))
    _project_boxes(cam, 1.0 / (tan_half * aspect), 1.0 / tan_half, w, h, 0.5 * near, BIN_PAD, boxes)
    keep = (area2 > 2 * (config.DEGENERATE_AREA * scale) ** 2) & (boxes[:, 1] <= boxes[:, 2]) \
        & (boxes[:, 3] <= boxes[:, 4])
    idx = np.nonzero(keep)[0]
    idx = idx[np.argsort(boxes[idx, 0], kind="stable")]
    rec = np.empty((len(idx), _REC))
    rec[:, _N:_N + 3] = n[idx]
    rec[:, _A:_A + 3] = np.cross(e2[idx], wv[idx])
    rec[:, _B:_B + 3] = np.cross(wv[idx], e1[idx])
    rec[:, _WN] = np.einsum("ij,ij->i", wv[idx], n[idx])
    rec[:, _ZMIN] = boxes[idx, 0]
    rec[:, _BOX:_BOX + 4] = boxes[idx, 1:]
    return np.ascontiguousarray(rec), idx.astype(np.int32)


@njit(cache=True, nogil=True)
def _project_boxes(cam, kx, ky, w, h, z_clip, pad, out):
    """Clip each camera-space triangle to ``z >= z_clip`` and bound its projection in pixels.

    Parameters
    ----------
    cam : (T, 3, 3) float64
        Vertices in camera coordinates ``(x . r, y . u, z . f)`` relative to the eye (scene units).
    kx, ky : float
        ``1 / (tan_half aspect)`` and ``1 / tan_half``: camera slope -> normalised screen.
    w, h : int
        Image size in pixels.
    z_clip : float
        Clip depth (scene units, > 0).
    pad : float
        Box padding in pixels.
    out : (T, 5) float64
        Output: smallest depth of the clipped polygon, then the inclusive
        pixel-centre box ``ix0, ix1, iy0, iy1`` clamped to the image (empty
        when ``ix0 > ix1`` or ``iy0 > iy1``; ``inf`` depth and an empty box
        for a triangle wholly behind ``z_clip``).
    """
    poly = np.empty((4, 3))
    for t in range(cam.shape[0]):
        m = 0
        for k in range(3):  # Sutherland–Hodgman against z >= z_clip
            a = cam[t, k]
            b = cam[t, (k + 1) % 3]
            ina = a[2] >= z_clip
            inb = b[2] >= z_clip
            if ina:
                poly[m, 0], poly[m, 1], poly[m, 2] = a[0], a[1], a[2]
                m += 1
            if ina != inb:
                s = (z_clip - a[2]) / (b[2] - a[2])
                poly[m, 0] = a[0] + s * (b[0] - a[0])
                poly[m, 1] = a[1] + s * (b[1] - a[1])
                poly[m, 2] = z_clip
                m += 1
        if m == 0:
            out[t, 0] = np.inf
            out[t, 1], out[t, 2], out[t, 3], out[t, 4] = 0.0, -1.0, 0.0, -1.0
            continue
        zmin = np.inf
        pxmin, pxmax, pymin, pymax = np.inf, -np.inf, np.inf, -np.inf
        for k in range(m):
            z = poly[k, 2]
            zmin = min(zmin, z)
            px = (poly[k, 0] / z * kx + 1.0) * 0.5 * w - 0.5
            py = (1.0 - poly[k, 1] / z * ky) * 0.5 * h - 0.5
            pxmin, pxmax = min(pxmin, px), max(pxmax, px)
            pymin, pymax = min(pymin, py), max(pymax, py)
        out[t, 0] = zmin
        # clamp in floating point before rounding (a vertex near the eye projects far away)
        out[t, 1] = np.ceil(max(pxmin - pad, -1.0))
        out[t, 2] = np.floor(min(pxmax + pad, float(w)))
        out[t, 3] = np.ceil(max(pymin - pad, -1.0))
        out[t, 4] = np.floor(min(pymax + pad, float(h)))
        out[t, 1] = max(out[t, 1], 0.0)
        out[t, 2] = min(out[t, 2], w - 1.0)
        out[t, 3] = max(out[t, 3], 0.0)
        out[t, 4] = min(out[t, 4], h - 1.0)


@njit(cache=True, nogil=True)
def _bin(rec, tile, ntx, counts, offsets, items, count_only):
    """Count (``count_only``) or list the tiles each record's pixel box overlaps.

    ``rec`` (K, 15) float64 records in depth order, so each tile's list
    ``items[offsets[k]:offsets[k+1]]`` (int32 record indices) comes out
    sorted by smallest depth.  Tile ``k = ty * ntx + tx`` covers pixels
    ``[tx * tile, (tx + 1) * tile) x [ty * tile, (ty + 1) * tile)``.
    """
    fill = offsets[:-1].copy() if not count_only else offsets
    for q in range(rec.shape[0]):
        tx0 = int(rec[q, _BOX]) // tile
        tx1 = int(rec[q, _BOX + 1]) // tile
        ty0 = int(rec[q, _BOX + 2]) // tile
        ty1 = int(rec[q, _BOX + 3]) // tile
        for ty in range(ty0, ty1 + 1):
            for tx in range(tx0, tx1 + 1):
                k = ty * ntx + tx
                if count_only:
                    counts[k] += 1
                else:
                    items[fill[k]] = q
                    fill[k] += 1


def _tile_order(n):
    """(n,) int64 permutation of the tiles that spreads neighbours apart.

    ``prange`` hands each thread a contiguous block of iterations; visiting
    tiles in a stride order gives every block a mix of busy and empty parts
    of the image (speed only).
    """
    stride = max(int(n * 0.6180339887), 1)
    while np.gcd(stride, n) != 1:
        stride += 1
    return (np.arange(n, dtype=np.int64) * stride) % max(n, 1)


@njit(parallel=True, cache=True, nogil=True)
def _cast(rays, eye, rec, orig, normals, tri_surface, offsets, items, order, tile, ntx, near, slack,
          out_tri, out_bary, out_pos, out_normal, out_depth, out_surface):
    """Nearest hit of every pixel centre's ray among its tile's triangles.

    Parameters
    ----------
    rays : (H, W, 3) float64
        Un-normalised directions with ``d . forward = 1`` (see :func:`pixel_rays`).
    eye : (3,) float64
        Ray origin (scene units).
    rec : (K, 15) float64, orig : (K,) int32
        Triangle records in depth order and their input indices (:func:`_triangle_records`).
    normals : (T, 3, 3) float64
        Unit vertex normals of the input triangles.
    tri_surface : (T,) int32
        Surface id of the input triangles.
    offsets : (ntiles + 1,) int64, items : (M,) int32
        Each tile's record list, sorted by smallest depth (:func:`_bin`).
    order : (ntiles,) int64
        Order in which the tiles are handed to the threads (speed only).
    tile, ntx : int
        Tile side in pixels and tiles per row.
    near : float
        Only hits with ``t > near`` count (scene units).
    slack : float
        Margin (scene units) on the early stop by smallest depth.
    out_tri, out_bary, out_pos, out_normal, out_depth, out_surface
        Outputs, see :class:`DepthBuffer`.
    """
    h, w = rays.shape[0], rays.shape[1]
    for kk in prange(order.shape[0]):
        k = order[kk]
        ty, tx = k // ntx, k % ntx
        s, e = offsets[k], offsets[k + 1]
        for j in range(ty * tile, min(h, (ty + 1) * tile)):
            fj = float(j)
            for i in range(tx * tile, min(w, (tx + 1) * tile)):
                fi = float(i)
                dx, dy, dz = rays[j, i, 0], rays[j, i, 1], rays[j, i, 2]
                best_t = np.inf
                best = -1
                best_orig = -1
                bb1 = 0.0
                bb2 = 0.0
                for m in range(s, e):
                    q = items[m]
                    if rec[q, _ZMIN] > best_t + slack:
                        break
                    if fi < rec[q, _BOX] or fi > rec[q, _BOX + 1] or fj < rec[q, _BOX + 2] or fj > rec[q, _BOX + 3]:
                        continue
                    den = dx * rec[q, 0] + dy * rec[q, 1] + dz * rec[q, 2]
                    if den == 0.0:
                        continue
                    inv = 1.0 / den
                    t = rec[q, _WN] * inv
                    if not (t > near) or t > best_t:
                        continue
                    b1 = (dx * rec[q, 3] + dy * rec[q, 4] + dz * rec[q, 5]) * inv
                    if b1 < 0.0:
                        continue
                    b2 = (dx * rec[q, 6] + dy * rec[q, 7] + dz * rec[q, 8]) * inv
                    if b2 < 0.0 or b1 + b2 > 1.0:
                        continue
                    if t == best_t and orig[q] > best_orig:
                        continue  # exact tie: the smaller input index wins
                    best_t, best, best_orig, bb1, bb2 = t, q, orig[q], b1, b2
                if best < 0:
                    out_tri[j, i] = -1
                    out_surface[j, i] = -1
                    out_depth[j, i] = np.inf
                    for c in range(3):
                        out_pos[j, i, c] = 0.0
                        out_normal[j, i, c] = 0.0
                    out_bary[j, i, 0] = 0.0
                    out_bary[j, i, 1] = 0.0
                    continue
                o = best_orig
                out_tri[j, i] = o
                out_surface[j, i] = tri_surface[o]
                out_depth[j, i] = best_t
                out_bary[j, i, 0] = bb1
                out_bary[j, i, 1] = bb2
                out_pos[j, i, 0] = eye[0] + best_t * dx
                out_pos[j, i, 1] = eye[1] + best_t * dy
                out_pos[j, i, 2] = eye[2] + best_t * dz
                b0 = 1.0 - bb1 - bb2
                nx = b0 * normals[o, 0, 0] + bb1 * normals[o, 1, 0] + bb2 * normals[o, 2, 0]
                ny = b0 * normals[o, 0, 1] + bb1 * normals[o, 1, 1] + bb2 * normals[o, 2, 1]
                nz = b0 * normals[o, 0, 2] + bb1 * normals[o, 1, 2] + bb2 * normals[o, 2, 2]
                length = np.sqrt(nx * nx + ny * ny + nz * nz)
                if length > 0.0:
                    nx, ny, nz = nx / length, ny / length, nz / length
                out_normal[j, i, 0] = nx
                out_normal[j, i, 1] = ny
                out_normal[j, i, 2] = nz


@njit(parallel=True, cache=True, nogil=True)
def _count_runs(surface, counts):
    """``counts`` (H,) int64: number of maximal equal-surface runs in each row of ``surface`` (H, W) int32."""
    h, w = surface.shape
    for j in prange(h):
        c = 1 if w > 0 else 0
        for i in range(1, w):
            if surface[j, i] != surface[j, i - 1]:
                c += 1
        counts[j] = c


@njit(parallel=True, cache=True, nogil=True)
def _fill_runs(surface, offsets, runs):
    """Fill ``runs`` (R, 3) int32 ``[start, stop, surface]`` row by row at ``offsets`` (H + 1,) int64."""
    h, w = surface.shape
    for j in prange(h):
        k = offsets[j]
        start = 0
        for i in range(1, w + 1):
            if i == w or surface[j, i] != surface[j, start]:
                runs[k, 0] = start
                runs[k, 1] = i
                runs[k, 2] = surface[j, start]
                k += 1
                start = i
