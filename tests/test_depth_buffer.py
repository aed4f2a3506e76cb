"""The eye depth buffer against a brute-force numpy ray cast, analytic views, and its own invariants."""

from pathlib import Path

import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz import config
from lightbuffer_viz.engine import depth_buffer as dbm
from lightbuffer_viz.engine.depth_buffer import camera_frame, pixel_rays, render_depth_buffer, scene_extent
from tests.naive import nearest_hits, rays_near_edges

SCENES = sorted((Path(__file__).resolve().parent.parent / "data" / "scenes").glob("*.toml"))

#: Relative distance (times the scene extent) within which a pixel's ray
#: passing a triangle edge is a tie: either side of the edge is a right answer.
EDGE_TIE = 1e-9

#: Agreement of depth and position (relative to the scene extent) and of
#: barycentrics / normals (dimensionless) between two float64 ray casts.
AGREE = 1e-9

EDGE_PIXELS = {}  # name -> (pixels compared, pixels excluded as edge ties), printed by the first test


def scene_inputs(scene):
    """(tris, vertex_normals, tri_surface) of a scene; surface id = mesh index."""
    tris = np.concatenate([m.triangles() for m in scene.meshes])
    normals = np.concatenate([m.vertex_normals()[m.faces] for m in scene.meshes])
    surface = np.concatenate([np.full(m.n_faces, k, np.int32) for k, m in enumerate(scene.meshes)])
    return tris, normals, surface


def independent_rays(eye, look_at, up, fov, w, h):
    """The documented camera convention, written out again pixel by pixel (no vectorisation shared)."""
    eye, look_at, up = (np.asarray(x, float) for x in (eye, look_at, up))
    f = (look_at - eye) / np.linalg.norm(look_at - eye)
    r = np.cross(f, up)
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    th = np.tan(np.radians(fov) / 2)
    out = np.empty((h, w, 3))
    for j in range(h):
        for i in range(w):
            out[j, i] = f + ((2 * (i + 0.5) / w - 1) * th * (w / h)) * r + ((1 - 2 * (j + 0.5) / h) * th) * u
    return out


def compare_with_brute_force(name, eye, look_at, up, fov, w, h, tris, normals, surface, max_ties=0.01):
    """Assert the depth buffer equals an every-ray-against-every-triangle cast off the edge-tie pixels.

    At most ``max_ties`` of the pixels may be edge ties; returns the depth buffer.
    """
    db = render_depth_buffer(eye, look_at, up, fov, w, h, tris, normals, surface)
    ext = scene_extent(tris, eye)
    near = config.EYE_NEAR * ext
    rays = independent_rays(eye, look_at, up, fov, w, h).reshape(-1, 3)
    np.testing.assert_allclose(pixel_rays(eye, look_at, up, fov, w, h).reshape(-1, 3), rays, rtol=0, atol=1e-14)
    tri, t, b1, b2 = nearest_hits(eye, rays, tris, near)
    # |d| >= 1, so a segment 2 * ext long reaches past every triangle
    tie = rays_near_edges(eye, rays, tris, 2 * ext, EDGE_TIE * ext)
    ok = ~tie
    got = db.tri.reshape(-1)
    EDGE_PIXELS[name] = (len(rays), int(tie.sum()), int((got[tie] != tri[tie]).sum()))
    assert np.array_equal(got[ok], tri[ok]), f"{int((got[ok] != tri[ok]).sum())} pixels hit another triangle"
    assert tie.sum() <= max_ties * len(rays)
    hit = ok & (tri >= 0)
    assert hit.sum() > 0.3 * len(rays)
    # depth, position, barycentrics against the brute force
    np.testing.assert_allclose(db.depth.reshape(-1)[hit], t[hit], rtol=0, atol=AGREE * ext)
    pos = np.asarray(eye) + t[hit, None] * rays[hit]
    np.testing.assert_allclose(db.position.reshape(-1, 3)[hit], pos, rtol=0, atol=AGREE * ext)
    np.testing.assert_allclose(db.bary.reshape(-1, 2)[hit], np.stack([b1[hit], b2[hit]], 1), rtol=0, atol=AGREE)
    # the hit lies on the triangle's plane at the reported barycentrics
    k = tri[hit]
    w1, w2 = b1[hit, None], b2[hit, None]
    w0 = 1 - w1 - w2
    on = w0 * tris[k, 0] + w1 * tris[k, 1] + w2 * tris[k, 2]
    np.testing.assert_allclose(db.position.reshape(-1, 3)[hit], on, rtol=0, atol=AGREE * ext)
    # normal: the brute force's barycentrics applied to the vertex normals, normalised
    n = w0 * normals[k, 0] + w1 * normals[k, 1] + w2 * normals[k, 2]
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    np.testing.assert_allclose(db.normal.reshape(-1, 3)[hit], n, rtol=0, atol=AGREE)
    np.testing.assert_array_equal(db.surface.reshape(-1)[hit], surface[k])
    # background everywhere the brute force found nothing
    bg = ok & (tri < 0)
    assert np.all(db.depth.reshape(-1)[bg] == np.inf) and np.all(db.surface.reshape(-1)[bg] == -1)
    assert np.all(db.position.reshape(-1, 3)[bg] == 0) and np.all(db.normal.reshape(-1, 3)[bg] == 0)
    assert np.all(db.bary.reshape(-1, 2)[bg] == 0)
    return db


def report(name):
    n, ties, differ = EDGE_PIXELS[name]
    print(f"{name}: {ties} of {n} pixels excluded as edge ties ({differ} of them hit another triangle)")


def random_scene(seed, n=80):
    """Random triangles around a camera: some behind it, some through its eye plane, a ground under it.

    Vertex normals are random unit vectors (the interpolation does not care what they mean).
    """
    rng = np.random.default_rng(seed)
    eye = np.array([0.3, -2.5, 0.4])
    centres = rng.uniform([-1.5, -3.5, -0.8], [1.5, 1.5, 1.5], (n, 3))   # y < -2.5 lies behind the eye
    tris = centres[:, None, :] + rng.normal(scale=0.35, size=(n, 3, 3))
    ground = np.array([[[-6, -8, -1.0], [6, -8, -1.0], [6, 6, -1.0]], [[-6, -8, -1.0], [6, 6, -1.0], [-6, 6, -1.0]]])
    crossing = np.array([[[-1.0, -4.0, 0.1], [1.5, -1.0, 0.2], [0.0, -1.5, 1.2]]])  # passes beside the eye
    degenerate = np.array([[[0, 0, 0], [0.5, 0.5, 0.5], [0, 0, 0]], [[-0.2, 0, 0.1], [-0.2, 0, 0.1], [0.3, 0.1, 0]]])
    tris = np.concatenate([tris, ground, crossing, degenerate])
    normals = rng.normal(size=tris.shape)
    normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
    surface = rng.integers(0, 5, len(tris)).astype(np.int32)
    return eye, np.array([0.0, 0.0, 0.3]), np.array([0.0, 0.0, 1.0]), tris, normals, surface


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_shipped_scene_matches_brute_force(path):
    scene = lb.load_scene(path)
    c = scene.camera
    tris, normals, surface = scene_inputs(scene)
    db = compare_with_brute_force(path.stem, c.eye, c.look_at, c.up, c.fov, 48, 40, tris, normals, surface)
    # not a trivial comparison: several surfaces (and, but for a camera inside a closed room, the background)
    assert len(np.unique(db.surface[db.surface >= 0])) >= min(2, len(scene.meshes))
    report(path.stem)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_triangles_match_brute_force(seed):
    eye, look_at, up, tris, normals, surface = random_scene(seed)
    name = f"random {seed}"
    compare_with_brute_force(name, eye, look_at, up, 70.0, 48, 40, tris, normals, surface)
    report(name)


def test_rays_through_a_shared_edge_are_ties():
    """Straight down on a square plane: the pixels on the image's anti-diagonal look exactly along the shared edge."""
    tris, normals, surface = big_plane(half=4.0)
    eye, look_at, up = (0.0, 0.0, 3.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)
    compare_with_brute_force("shared edge", eye, look_at, up, 40.0, 21, 21, tris, normals, surface, max_ties=0.06)
    report("shared edge")
    _, ties, _ = EDGE_PIXELS["shared edge"]
    assert ties == 21                                      # exactly the anti-diagonal i + j = 20


@pytest.mark.parametrize("tile, pad", [(1, 0.5), (5, 0.5), (16, 0.5), (64, 0.5), (7, 1e9)])
def test_tiles_change_nothing(monkeypatch, tile, pad):
    """Tile size and box padding (1e9 pixels: every triangle in every tile) only change the speed."""
    eye, look_at, up, tris, normals, surface = random_scene(3)
    ref = render_depth_buffer(eye, look_at, up, 70.0, 37, 29, tris, normals, surface)
    monkeypatch.setattr(config, "DEPTH_TILE", tile)
    monkeypatch.setattr(dbm, "BIN_PAD", pad)
    got = render_depth_buffer(eye, look_at, up, 70.0, 37, 29, tris, normals, surface)
    for a, b in zip(got, ref):
        np.testing.assert_array_equal(a, b)


def test_camera_frame_convention():
    eye, f, r, u, th, aspect = camera_frame((1, 2, 3), (1, 5, 3), (0, 0, 2), 60, 300, 200)
    np.testing.assert_allclose(f, [0, 1, 0])
    np.testing.assert_allclose(r, [1, 0, 0])   # f x up
    np.testing.assert_allclose(u, [0, 0, 1])
    assert th == pytest.approx(np.tan(np.pi / 6)) and aspect == 1.5
    d = pixel_rays((1, 2, 3), (1, 5, 3), (0, 0, 2), 60, 300, 200)
    assert d.shape == (200, 300, 3)
    np.testing.assert_allclose(d @ f, 1.0)
    # row 0 is the top, column 0 the left; the corner pixels' centres are half a pixel in from the frame
    assert d[0, 0, 2] > 0 > d[-1, 0, 2] and d[0, 0, 0] < 0 < d[0, -1, 0]
    np.testing.assert_allclose(d[0, 0], f + (-1 + 1 / 300) * th * 1.5 * r + (1 - 1 / 200) * th * u)
    # the frame takes the camera as valid: the Camera refuses an up along the view direction when made
    with pytest.raises(lb.SceneError, match="camera.up: must be non-zero and not parallel"):
        lb.Camera(eye=(0, 0, 0), look_at=(0, 0, 1), up=(0, 0, 1), fov=60, width=10, height=10)


def big_plane(z=0.0, half=100.0):
    """Two triangles of the plane z (normals +z), corners at +-half."""
    tris = np.array([[[-half, -half, z], [half, -half, z], [half, half, z]],
                     [[-half, -half, z], [half, half, z], [-half, half, z]]])
    return tris, np.tile([0.0, 0.0, 1.0], (2, 3, 1)), np.array([7, 7], np.int32)


def test_looking_straight_down_sees_the_plane_at_height():
    h = 2.5
    tris, normals, surface = big_plane()
    eye = (0.25, -0.5, h)
    db = render_depth_buffer(eye, (0.25, -0.5, 0.0), (0, 1, 0), 50.0, 33, 21, tris, normals, surface)
    assert np.all(db.tri >= 0) and np.all(db.surface == 7)
    # view-axis depth: h for every pixel, exactly (t = (w . n) / (d . n) with n = (0, 0, nz), d_z = -1)
    assert np.all(db.depth == h)
    assert np.all(db.position[..., 2] == 0.0)
    rays = independent_rays(eye, (0.25, -0.5, 0.0), (0, 1, 0), 50.0, 33, 21)
    np.testing.assert_allclose(db.position[..., :2], np.array(eye[:2]) + h * rays[..., :2], rtol=0, atol=1e-14)
    np.testing.assert_allclose(db.normal, np.broadcast_to([0, 0, 1.0], db.normal.shape))
    # the plane's diagonal edge is shared: every pixel still reports one of the two, with b0 + b1 + b2 = 1 in range
    b = db.bary
    assert np.all(b >= 0) and np.all(b.sum(-1) <= 1)


def test_ground_extending_behind_the_eye():
    """An eye above a ground that runs under and behind it: a pixel hits iff its ray goes down onto the ground."""
    tris, normals, surface = big_plane(z=0.0, half=50.0)
    behind = np.array([[[-3, -4, -1.0], [3, -4, -1.0], [0, -4, 5.0]]])   # a wall behind the eye, facing it
    tris = np.concatenate([tris, behind])
    normals = np.concatenate([normals, np.tile([0.0, 1.0, 0.0], (1, 3, 1))])
    surface = np.concatenate([surface, [9]]).astype(np.int32)
    eye, look_at, up = np.array([0.0, 0.0, 1.0]), np.array([0.0, 10.0, 0.5]), np.array([0.0, 0.0, 1.0])
    w, h = 40, 30
    db = render_depth_buffer(eye, look_at, up, 120.0, w, h, tris, normals, surface)
    d = independent_rays(eye, look_at, up, 120.0, w, h)
    assert not np.any(db.surface == 9)                   # nothing behind the eye is seen
    assert np.all(db.depth[db.tri >= 0] > 0)
    down = d[..., 2] < 0
    t = np.where(down, -eye[2] / np.where(down, d[..., 2], -1), np.inf)
    p = eye + t[..., None] * d
    inside = down & (np.abs(p[..., 0]) < 50) & (np.abs(p[..., 1]) < 50)
    clear = ~down | (np.maximum(np.abs(p[..., 0]), np.abs(p[..., 1])) < 49.9) | (
        np.maximum(np.abs(p[..., 0]), np.abs(p[..., 1])) > 50.1)
    assert inside.any() and (~down).any()
    np.testing.assert_array_equal((db.tri >= 0)[clear], inside[clear])
    np.testing.assert_allclose(db.depth[inside & clear], t[inside & clear], rtol=1e-12)
    np.testing.assert_allclose(db.position[inside & clear], p[inside & clear], rtol=0, atol=1e-12 * 100)
    # the ground plane reaches behind the eye: its triangles span the eye plane, yet hits lie in front
    rel = db.position[db.tri >= 0] - eye
    assert np.all(rel @ ((look_at - eye) / np.linalg.norm(look_at - eye)) > 0)


def test_near_distance_cuts_hits():
    tris, normals, surface = big_plane()
    args = ((0, 0, 2.0), (0, 0, 0), (0, 1, 0), 40.0, 8, 6, tris, normals, surface)
    assert np.all(render_depth_buffer(*args, near=1.9).tri >= 0)
    far = render_depth_buffer(*args, near=2.1)
    assert np.all(far.tri == -1) and np.all(far.depth == np.inf)
    with pytest.raises(ValueError):
        render_depth_buffer(*args, near=0.0)


def test_no_triangles_is_all_background():
    db = render_depth_buffer((0, 0, 1), (0, 0, 0), (0, 1, 0), 40.0, 5, 4, np.zeros((0, 3, 3)),
                             np.zeros((0, 3, 3)), np.zeros(0, np.int32))
    assert np.all(db.tri == -1) and np.all(db.depth == np.inf)
    np.testing.assert_array_equal(db.runs, [[0, 5, -1]] * 4)


def check_runs(db):
    h, w = db.surface.shape
    assert db.run_offsets.shape == (h + 1,) and db.run_offsets[0] == 0 and db.run_offsets[-1] == len(db.runs)
    assert db.runs.dtype == np.int32 and db.run_offsets.dtype == np.int64
    for j in range(h):
        row = db.runs[db.run_offsets[j]:db.run_offsets[j + 1]]
        assert len(row) >= 1 and row[0, 0] == 0 and row[-1, 1] == w
        np.testing.assert_array_equal(row[1:, 0], row[:-1, 1])        # contiguous
        assert np.all(row[:, 1] > row[:, 0])                          # non-empty
        assert np.all(row[1:, 2] != row[:-1, 2])                      # maximal
        rebuilt = np.repeat(row[:, 2], row[:, 1] - row[:, 0])
        np.testing.assert_array_equal(rebuilt, db.surface[j])


def test_runs_rebuild_the_surface_ids():
    scene = lb.load_scene(SCENES[0])
    c = scene.camera
    tris, normals, surface = scene_inputs(scene)
    db = render_depth_buffer(c.eye, c.look_at, c.up, c.fov, 96, 80, tris, normals, surface)
    check_runs(db)
    assert len(db.runs) > db.surface.shape[0]   # some rows cross several surfaces
    eye, look_at, up, tris, normals, surface = random_scene(4)
    check_runs(render_depth_buffer(eye, look_at, up, 70.0, 41, 23, tris, normals, surface))


def test_deterministic():
    eye, look_at, up, tris, normals, surface = random_scene(5)
    a = render_depth_buffer(eye, look_at, up, 70.0, 64, 48, tris, normals, surface)
    b = render_depth_buffer(eye, look_at, up, 70.0, 64, 48, tris, normals, surface)
    for name, x, y in zip(a._fields, a, b):
        assert x.dtype == y.dtype, name
        np.testing.assert_array_equal(x, y, err_msg=name)
    assert a.tri.dtype == np.int32 and a.surface.dtype == np.int32 and a.bary.shape == (48, 64, 2)


def test_exact_ties_go_to_the_smaller_index():
    """Two copies of one triangle: every pixel it covers reports the first copy."""
    tris, normals, surface = big_plane()
    tris = np.concatenate([tris[::-1], tris])            # indices 0,1 and 2,3 are the same triangles
    normals = np.concatenate([normals, normals])
    surface = np.array([1, 1, 2, 2], np.int32)
    db = render_depth_buffer((0.1, 0.2, 2.0), (0.1, 0.2, 0), (0, 1, 0), 40.0, 12, 10, tris, normals, surface)
    assert np.all(db.tri <= 1) and np.all(db.tri >= 0)
