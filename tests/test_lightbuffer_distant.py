"""The paper's light buffer for a distant light (docs/design.md §14): the orthographic buffer, the cone-footprint
neighbourhood and the translated projection, against rays with no far end, the clusters engine, every
``lb_resolution``, the penumbra of a vertical edge and scaled scenes."""

import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz import AreaLight, Scene, config
from lightbuffer_viz.engine.bits import rows_to_bool
from lightbuffer_viz.engine.occlusion import trace_point
from lightbuffer_viz.engine.project import MAX_POLY
from lightbuffer_viz.engine.reference import reference_ray_visibility
from lightbuffer_viz.scene.mesh import Mesh
from tests import tie_log
from tests.naive import ray_ties
from tests.test_distant import SUN, random_direction, random_scene


def lb_setup(scene, resolution=config.DEFAULT_LB_RESOLUTION):
    return lb.ShadowSetup(scene, engine="lightbuffer", lb_resolution=resolution)


def untied(setup, points, n_idx, l_idx):
    """Which of the (point, luxel) pairs are *not* ties of the rays (docs/design.md §0)."""
    scale = setup.scene.size
    return ~ray_ties(points, setup.light.luxel_directions(), setup.tris_world, n_idx, l_idx,
                     config.TIE_TOLERANCE * scale, 4 * scale)


def check_against_rays(scene, points, name, resolution=config.DEFAULT_LB_RESOLUTION):
    """The light buffer's visible luxels of ``points`` against the ray reference; returns (fast, ref)."""
    setup = lb_setup(scene, resolution)
    fast = setup.visible(points)
    ref = setup.reference_visible(points)
    n_idx, l_idx = np.nonzero(fast != ref)
    real = untied(setup, points, n_idx, l_idx)
    tie_log.record(f"distant light buffer: {name}", fast.size, len(n_idx), int((~real).sum()))
    assert not real.any(), f"{name}: {int(real.sum())} (point, luxel) pairs differ from the rays away from any edge"
    return fast, ref


def scene_points(rng, n=400):
    """Points below, among and above the triangles of :func:`random_scene` (some beyond the frame's plane)."""
    return rng.uniform([-4, -4, -0.5], [4, 4, 3.0], (n, 3))


# ------------------------------------------------------------------ exactness
@pytest.mark.parametrize("pattern", ["grid", "jittered"])
@pytest.mark.parametrize("angle", [SUN, 4.0, 20.0])
def test_every_pair_of_random_scenes_equals_the_rays_and_the_clusters_engine(angle, pattern):
    rng = np.random.default_rng(int(angle * 100) + len(pattern) + 1)
    partial = 0
    for seed in range(3):
        scene = random_scene(seed + 10, random_direction(rng), angle, luxels=8 if seed else 16, pattern=pattern)
        points = scene_points(rng)
        fast, ref = check_against_rays(scene, points, f"{angle} deg {pattern} seed {seed}")
        assert (~ref).any() and ref.any()
        vis = ref.mean(axis=1)
        partial += int(((vis > 0) & (vis < 1)).sum())
        # the two engines agree on every pair but ties
        setup = lb.ShadowSetup(scene)
        clusters = setup.visible(points)
        n_idx, l_idx = np.nonzero(fast != clusters)
        assert not untied(setup, points, n_idx, l_idx).any(), f"seed {seed}: the engines differ away from ties"
        np.testing.assert_array_equal(lb_setup(scene).occlusion(points)[~(fast != clusters).any(axis=1)],
                                      setup.occlusion(points)[~(fast != clusters).any(axis=1)])
    assert partial > 0, "no point in a penumbra: the test would not see a luxel wrong"


def test_identical_bits_at_every_lb_resolution():
    """``B`` only decides which triangles are examined (docs/design.md §3): the bits never change."""
    rng = np.random.default_rng(5)
    for seed, angle in ((1, 4.0), (2, 20.0)):
        scene = random_scene(seed, random_direction(rng), angle, luxels=8, n_tri=80)
        points = scene_points(rng, 500)
        rows = [lb_setup(scene, b).rows(points)[0] for b in (1, 4, 32, 128)]
        for r in rows[1:]:
            np.testing.assert_array_equal(r, rows[0])
        vis = rows_to_bool(rows[0], scene.lights[0].mask)
        assert ((vis.mean(axis=1) > 0) & (vis.mean(axis=1) < 1)).any()
        check_against_rays(scene, points, f"B = 1 seed {seed}", resolution=1)


def test_a_one_luxel_distant_light_is_a_hard_sun():
    rng = np.random.default_rng(3)
    scene = random_scene(4, (0.4, 0.2, 1.0), SUN, luxels=1)
    fast, ref = check_against_rays(scene, scene_points(rng, 300), "one luxel")
    assert ref.any() and (~ref).any()


def test_points_beyond_every_caster_see_the_whole_light_and_method_lightbuffer_runs():
    scene = random_scene(1, (0.2, 0.1, 1.0), 4.0)
    beyond = np.array([[0.0, 0.0, 50.0], [2.0, -1.0, 1e4]])
    setup = lb_setup(scene)
    assert ((beyond - setup.frame.center) @ setup.frame.w <= 0).all()  # beyond the frame's plane d = 0
    assert np.all(lb.occlusion(scene, beyond, method="lightbuffer") == 0.0)
    ground = np.c_[np.random.default_rng(4).uniform(-3, 3, (300, 2)), np.zeros(300)]
    fast = lb.visible_luxels(scene, ground, method="lightbuffer")
    ref = setup.reference_visible(ground)
    n_idx, l_idx = np.nonzero(fast != ref)
    assert not untied(setup, ground, n_idx, l_idx).any()
    assert (~ref).any()


@pytest.mark.parametrize("factor,shift", [(1e-6, 0.0), (1e6, 0.0), (1.0, 1e6)])
def test_scaled_and_moved_scenes_equal_the_rays(factor, shift):
    """The tolerances (the near plane W >= ε, the paddings, the depth keys) follow the scene's size (§11)."""
    rng = np.random.default_rng(9)
    base = random_scene(6, random_direction(rng), 4.0, luxels=8)
    m = base.meshes[0]
    mesh = Mesh(m.vertices * factor + shift, m.faces, name="tris")
    scene = Scene(meshes=[mesh], lights=base.lights)
    points = scene_points(rng) * factor + shift
    fast, ref = check_against_rays(scene, points, f"scaled {factor:g} moved {shift:g}")
    vis = ref.mean(axis=1)
    assert ((vis > 0) & (vis < 1)).any()


# ------------------------------------------------------------------ the buffer and the neighbourhood
def test_the_orthographic_buffer_lists_each_triangle_where_its_footprint_lies_keyed_below_its_depth():
    """Sample points on every caster: the region over each one's ``(a, b)`` lists the triangle with a key at or
    below its depth there, and the window holds every caster's ``(a, b)``."""
    rng = np.random.default_rng(12)
    scene = random_scene(7, random_direction(rng), 4.0, luxels=8, n_tri=60)
    setup = lb_setup(scene, 16)
    buf = setup.buffer
    assert buf.orthographic and buf.near_items.size == 0 and buf.resolution == 16
    local = ((setup.tris_world - setup.frame.center) @ setup.frame.matrix)[buf.tri_index]
    assert local[..., 2].min() > 0.4 * scene.size  # every caster beyond the frame's plane
    x0, y0, rw, rh = buf.window
    b = buf.resolution
    assert (local[..., 0] > x0).all() and (local[..., 0] < x0 + b * rw).all()
    assert (local[..., 1] > y0).all() and (local[..., 1] < y0 + b * rh).all()
    assert buf.d_min == local[..., 2].min()
    weights = rng.dirichlet((1, 1, 1), (len(local), 40))  # (T, 40, 3) barycentric samples
    samples = np.einsum("tkv,tvc->tkc", weights, local)
    deeper = 0
    for t in range(len(local)):
        for a, bb, d in samples[t]:
            ix, iy = int((a - x0) // rw), int((bb - y0) // rh)
            r = iy * b + ix
            lo, hi = buf.offsets[r], buf.offsets[r + 1]
            where = np.nonzero(buf.items[lo:hi] == t)[0]
            assert len(where) == 1, (t, ix, iy)
            key = buf.depth[lo + where[0]]
            assert key <= d
            deeper += key > local[t, :, 2].min()
    assert deeper > 0, "no key above the triangle's least depth: the per-region key was not exercised"
    # each region's list is sorted by its key and starts at region_dmin
    for r in range(b * b):
        keys = buf.depth[buf.offsets[r]:buf.offsets[r + 1]]
        assert np.all(np.diff(keys) >= 0)
        assert buf.region_dmin[r] == (keys[0] if len(keys) else np.inf)


def _trace(setup, p_local):
    """:func:`.occlusion.trace_point` of one light-local point: (rows, candidates, covering, neighbourhood)."""
    buf = setup.buffer
    n_tri, n_reg = len(buf.tri), buf.resolution ** 2
    trace = (np.zeros((n_reg, 2), np.int64), np.zeros(n_tri, np.int64), np.zeros(n_tri, np.int64),
             np.zeros(n_tri, np.int64), np.zeros((n_tri, MAX_POLY, 2)), np.zeros(n_tri, np.int64),
             np.full(8, -1, np.int64))
    trace[6][:4] = 0
    rows = np.empty(len(setup.luxels.rows), np.uint64)
    trace_point(np.ascontiguousarray(p_local), *setup.kernel_args, rows, np.zeros(3, np.int64), trace)
    counts = trace[6]
    return rows, trace[1][:counts[1]], trace[3][:counts[3]], tuple(int(c) for c in counts[4:8])


def test_the_neighbourhood_holds_every_triangle_that_hides_a_luxel():
    """Property (docs/design.md §14 "Neighbourhood"): for every (point, luxel, triangle) whose ray crosses the
    triangle (brute force, one triangle at a time), the region over the crossing's ``(a, b)`` lies in the point's
    neighbourhood range; a walk that did not end early examined the triangle; and every triangle the walk found
    hiding a luxel hides one by the rays."""
    rng = np.random.default_rng(21)
    checked = examined = 0
    for seed, angle in ((3, 20.0), (8, 4.0)):
        scene = random_scene(seed, random_direction(rng), angle, luxels=8, n_tri=30)
        setup = lb_setup(scene, 8)
        buf, lt, f = setup.buffer, setup.light, setup.frame
        points = scene_points(rng, 150)
        dirs = lt.luxel_directions()
        tau = lt.luxel_offsets()
        tris = setup.tris_world[buf.tri_index]
        hits = np.empty((len(tris), len(points), len(dirs)), bool)
        for t in range(len(tris)):
            reference_ray_visibility(points, dirs, tris[t:t + 1], hits[t])
        hits = ~hits  # hits[t, n, m]: the ray of luxel m from point n crosses triangle t
        local = (points - f.center) @ f.matrix
        x0, y0, rw, rh = buf.window
        for n, p in enumerate(local):
            rows, cand, cover, (ix0, ix1, iy0, iy1) = _trace(setup, p)
            all_hidden = not rows.any()
            hidden = np.nonzero(~rows_to_bool(rows[None], lt.mask)[0])[0]
            tie = ~untied(setup, points, np.full(len(hidden), n), hidden)
            for t in cover:  # a triangle the walk found hiding a luxel hides one by the rays, or there is a tie
                assert hits[t, n].any() or tie.any(), (n, t)
            ts, ms = np.nonzero(hits[:, n])
            real = untied(setup, points, np.full(len(ms), n), ms)
            for t, m in zip(ts[real], ms[real]):
                na, nb, nd, o = buf.tri[t, 9:13]
                r = np.array([tau[m, 0], tau[m, 1], -1.0])  # the ray's direction in light coordinates
                lam = (o - buf.tri[t, 9:12] @ p) / (buf.tri[t, 9:12] @ r)
                a, bb, d = p + lam * r
                assert 0 < d < p[2]
                gx, gy = (a - x0) / rw, (bb - y0) / rh
                if min(abs(gx - round(gx)), abs(gy - round(gy))) < 1e-6:
                    continue  # on a region's edge: either region may be the one
                assert ix0 <= int(gx // 1) <= ix1 and iy0 <= int(gy // 1) <= iy1, (n, t, m)
                checked += 1
                if not all_hidden:
                    assert t in cand, f"point {n}: triangle {t} hides luxel {m} but was not examined"
                    examined += 1
    assert checked > 100 and examined > 50, (checked, examined)


# ------------------------------------------------------------------ penumbra of a vertical edge
@pytest.mark.parametrize("angle,luxels", [(SUN, 16), (4.0, 16)])
def test_vertical_edge_penumbra_width_matches_design_formula(angle, luxels):
    """Design §14: across the shadow of a vertical edge the penumbra on the ground is h tan(2α) / sin(elev)
    wide, h the height of the edge's point that casts there (as tests/test_distant.py for the clusters
    engine), and the two engines give the same occlusion."""
    elev = np.radians(35.0)
    s = np.array([0.0, np.cos(elev), np.sin(elev)])
    H = 10.0
    wall = Mesh(np.array([[0, 0, 0], [8, 0, 0], [8, 0, H], [0, 0, H]], float), np.array([[0, 1, 2], [0, 2, 3]]),
                name="wall")
    scene = Scene(meshes=[wall], lights=[AreaLight.distant(s, angle, luxels=luxels)])
    h = 6.0
    alpha = np.radians(angle / 2)
    expected = h * np.tan(2 * alpha) / np.sin(elev)
    step = expected / 400
    x = np.arange(-1.5 * expected, 1.5 * expected, step)
    pts = np.c_[x, np.full_like(x, -h / np.tan(elev)), np.zeros_like(x)]
    occ = lb_setup(scene).occlusion(pts)
    pen = x[(occ > 0) & (occ < 1)]
    assert occ[0] == 0 and occ[-1] == 1
    width = pen.max() - pen.min()
    luxel = (h / np.sin(elev)) * 2 * np.tan(alpha) / luxels
    assert abs(width - expected) <= luxel + 2 * step, (width, expected, luxel)
    assert abs(0.5 * (pen.max() + pen.min())) <= luxel
    np.testing.assert_array_equal(occ, lb.ShadowSetup(scene).occlusion(pts))
