"""A one-luxel light's direction grid (``engine="clusters"`` with a point light; engine/point_grid.py).

Every comparison is with the brute-force reference on every (point, luxel) pair, ties excepted (as in
tests/test_clusters.py, whose ``check`` this reuses), and each asserts the grid is what answered.  The
grid's resolution and window only decide which triangles a point tests, never the answer, so changing
them must leave every bit alone.
"""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import lightbuffer_viz as lb
from lightbuffer_viz.engine import point_grid
from lightbuffer_viz.plan import make_plan
from lightbuffer_viz.render import RenderSettings, render
from lightbuffer_viz.scene.primitives import bump, sphere, torus
from lightbuffer_viz.scene.scene import sample_receivers
from lightbuffer_viz.scene.variants import scene_with_lights
from tests.naive import segment_hits
from tests.test_clusters import GROUND, box_points, check, ground_points, surface_points

DATA = Path(__file__).resolve().parent.parent / "data"
SCENES = sorted((DATA / "scenes").glob("*.toml")) + sorted((DATA / "hard").glob("*.toml"))


def point_variant(scene, k=0):
    """``scene`` with light ``k`` replaced by a point light at its centre, aimed the same way."""
    lt = scene.lights[k]
    return scene_with_lights(scene, [lb.AreaLight.point(lt.center, lt.center + lt.w, name="point")])


def checked(scene, points, name):
    res = check(scene, points, name, fills=False, penumbra=False, segments=True)
    assert res.setup.grid is not None and res.setup.hierarchy is None, "the direction grid did not answer"
    vis = res.visible[:, 0]
    assert vis.any() and not vis.all(), f"{name}: every point lit, or every point in shadow: nothing tested"
    return res


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_shipped_scenes_and_hard_cases_with_a_point_light(path):
    scene = point_variant(lb.load_scene(path))
    pts = sample_receivers(scene, 1500, seed=2)
    lo, hi = scene.bounds() if callable(getattr(scene, "bounds", None)) else (pts.min(0), pts.max(0))
    pts = np.vstack([pts, box_points(500, 3, lo, hi)])  # and points in the volume, some behind the light
    checked(scene, pts, f"point grid: {path.stem}")


def test_triangles_reaching_the_light_plane_are_tested_for_every_point():
    """A light inside a torus's hole and under a sphere cap: triangles straddle the light's plane."""
    light = lb.AreaLight.point((0.2, 0.1, 2.0), (0.3, -0.2, 0.0))
    occ = [torus((0, 0, 2.0), 1.2, 0.4, (40, 20)), sphere((0, 0, 2.0), 3.0, (40, 20))]
    scene = lb.Scene([GROUND, occ[0]], [light])
    pts = np.vstack([ground_points(800, 1), box_points(800, 2, (-3, -3, 0), (3, 3, 4)),
                     surface_points([occ[0]], 400, 3, 1e-4 * scene.size, both_sides=True)])
    res = checked(scene, pts, "point grid: light in a torus")
    g = res.setup.grid
    assert (g.d_min[g.always] <= lb.config.NEAR_PLANE * scene.size).any(), "no triangle reached the light plane"


def test_a_single_luxel_off_the_light_centre():
    """A one-luxel triangle light beside its centre: the grid projects from the luxel, not the centre."""
    bmp = bump((0, 0, 2.5), (4, 4), 0.9, (24, 24))
    light = lb.AreaLight.polygon((0.7, -1.1, 9), (0, 0, 0), [[0.5, 0.2], [1.5, 0.2], [1.0, 1.2]], luxels=1)
    scene = lb.Scene([GROUND, bmp], [light])
    res = checked(scene, np.vstack([ground_points(1500, 4), surface_points([bmp], 500, 5, 1e-4 * scene.size)]),
                  "point grid: luxel off centre")
    assert np.abs(res.setup.grid.sample).max() > 0.5


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31), kind=st.sampled_from(["sphere", "torus", "bump"]), res=st.integers(8, 24),
       height=st.floats(2.5, 9.0))
def test_random_point_lights_match_the_reference(seed, kind, res, height):
    rng = np.random.default_rng(seed)
    mesh = {"sphere": lambda: sphere((0, 0, 2.0), 1.0, (2 * res, res)),
            "torus": lambda: torus((0, 0, 2.0), 1.2, 0.4, (2 * res, res)),
            "bump": lambda: bump((0, 0, 2.5), (3, 3), 0.8, (res, res))}[kind]()
    centre = (rng.uniform(-2, 2), rng.uniform(-2, 2), height)
    light = lb.AreaLight.point(centre, (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 2)))
    scene = lb.Scene([GROUND, mesh], [light])
    pts = np.vstack([ground_points(300, seed), box_points(150, seed + 1, (-3, -3, 0), (3, 3, 5)),
                     surface_points([mesh], 150, seed + 2, 1e-4 * scene.size, both_sides=True)])
    res_ = check(scene, pts, "point grid: random (hypothesis)", fills=False, penumbra=False)
    assert res_.setup.grid is not None


def test_the_grid_resolution_and_window_never_change_the_answer(monkeypatch):
    bmp = bump((0, 0, 2.5), (4, 4), 0.9, (32, 32))
    scene = lb.Scene([GROUND, bmp, sphere((1.5, 1.0, 1.0), 0.7, (30, 15))],
                     [lb.AreaLight.point((0.7, -1.1, 9), (0, 0, 0))])
    pts = np.vstack([ground_points(3000, 8, half=6), surface_points([bmp], 1000, 9, 1e-4 * scene.size)])
    base = lb.ShadowSetup(scene)
    rows, stats = base.rows(pts)
    shapes, tested = set(), set()
    for cells, biggest, quantile, big, items in ((0.01, 4096, 0.0, 2.0, 1e9), (50.0, 4096, 0.002, 1e-3, 1e9),
                                                 (2.0, 1, 0.0, 0.5, 1e9), (2.0, 7, 0.3, 2.0, 1e9),
                                                 (2.0, 4096, 0.49, 0.1, 1e9), (50.0, 4096, 0.002, 1 / 16, 1.5)):
        monkeypatch.setattr(point_grid, "CELLS_PER_TRIANGLE", cells)
        monkeypatch.setattr(point_grid, "ITEMS_PER_TRIANGLE", items)  # 1e9: the resolution as asked
        monkeypatch.setattr(point_grid, "MAX_CELLS", biggest)
        monkeypatch.setattr(point_grid, "WINDOW_QUANTILE", quantile)
        monkeypatch.setattr(point_grid, "BIG_SHARE", big)
        setup = lb.ShadowSetup(scene)
        r, s = setup.rows(pts)
        assert np.array_equal(r, rows), (cells, biggest, quantile, big, items)
        g = setup.grid
        if items < 1e9:  # coarsened until the lists fit their budget
            assert len(g.items) <= items * len(g.tri) and (g.shape[0] - 2) * (g.shape[1] - 2) < 50 * len(g.tri)
        shapes.add(tuple(g.shape))
        tested.add(int(s[:, 1].sum()))
    assert len(shapes) == 6 and len(tested) == 6  # the grids, and the work they did, really differed
    assert 0 < rows[:, 0].astype(bool).mean() < 1


def test_explain_names_the_triangle_that_hides_a_point_light():
    bmp = bump((0, 0, 2.5), (4, 4), 0.9, (24, 24))
    scene = lb.Scene([GROUND, bmp], [lb.AreaLight.point((0.7, -1.1, 9), (0, 0, 0))])
    setup = lb.ShadowSetup(scene)
    pts = ground_points(400, 11)
    lit = setup.visible(pts)[:, 0]
    assert lit.any() and not lit.all()
    lux = setup.light.luxel_positions()
    for p, v in zip(pts[:60], lit[:60]):
        info = setup.explain(p)
        assert info.visible[0] == v and info.occlusion == (0.0 if v else 1.0)
        hits = segment_hits(p, lux, setup.tris_world)[0]
        assert set(info.tested) == set(info.candidates) and len(info.tested) == info.stats[1]
        if v:
            assert len(info.covering) == 0 and not hits[info.tested].any()
        else:
            assert len(info.covering) == 1 and hits[info.covering[0]]  # it crosses the segment (brute force)
            assert info.covering[0] == info.tested[-1]
        assert len(info.tested_polygons) == len(info.tested)


def test_a_point_light_render_is_exact_at_sampling_1():
    scene = point_variant(lb.load_scene(DATA / "scenes" / "sphere_on_plane.toml"))
    import dataclasses

    scene = dataclasses.replace(scene, camera=dataclasses.replace(scene.camera, width=80, height=60))
    res = render(scene, RenderSettings(sampling=1), plan=make_plan(scene, skip_unlit=False))
    shaded = res.surface >= 0
    exact = lb.ShadowSetup(scene).occlusion(res.points[shaded])
    assert np.array_equal(res.occlusion[0][shaded], exact)
    ref = lb.ShadowSetup(scene).reference_visible(res.points[shaded])[:, 0]
    assert np.mean((exact == 0) == ref) > 0.999  # (ties on the receiver's own surface aside)
    assert 0 < exact.mean() < 1


def test_the_plane_side_skip_of_always_tested_triangles_never_skips_a_crossing():
    """``_same_side`` lets a point skip an ``always`` triangle's segment test only where that test, with its
    own rounding, would find no crossing: random triangles (some long slivers), points at every distance
    from their planes down to rounding level, on both sides, compared with ``_crosses`` itself."""
    rng = np.random.default_rng(11)
    n_tri, n_pts = 300, 400
    skipped = crossing = 0
    for k in range(n_tri):
        v0 = rng.uniform(-5, 5, 3) + np.array([0, 0, 8.0])
        e1 = rng.normal(size=3) * rng.uniform(0.01, 3)
        e2 = e1 * rng.uniform(-2, 2) + rng.normal(size=3) * 10.0 ** rng.uniform(-7, 0)  # down to slivers
        tri = np.concatenate([v0, e1, e2])[None]
        sample = rng.uniform(-1, 1, 2)
        side = point_grid._sides(tri, np.zeros(1, np.int32), sample)
        n = np.cross(e1, e2) / np.linalg.norm(np.cross(e1, e2))
        # points near the triangle, each moved off its plane by a signed distance of 1e-16 .. 10
        u, v = rng.uniform(-0.5, 1.5, (2, n_pts))
        dist = rng.choice([-1, 1], n_pts) * 10.0 ** rng.uniform(-16, 1, n_pts)
        pts = v0 + u[:, None] * e1 + v[:, None] * e2 + dist[:, None] * n
        for p in pts[pts[:, 2] > 0]:
            same = point_grid._same_side(side, 0, tri, 0, p[0], p[1], p[2])
            hit = point_grid._crosses(tri, 0, p[0], p[1], p[2], sample[0], sample[1])
            assert not (same and hit), (k, p, sample)
            skipped += same
            crossing += hit
    # not vacuous: most points well off the plane on the luxel's side skip, and many segments do cross
    assert skipped > 0.15 * n_tri * n_pts and crossing > 0.02 * n_tri * n_pts


def test_points_queried_along_a_morton_curve_give_the_same_bits(monkeypatch):
    """Where the probe points test many triangles the rest are queried in Morton order: that path matches
    the reference, and every bit equals the path in the points' own order."""
    bmp = bump((0, 0, 2.5), (4, 4), 0.9, (32, 32))
    scene = lb.Scene([GROUND, bmp], [lb.AreaLight.point((0.7, -1.1, 9), (0, 0, 0))])
    pts = np.vstack([ground_points(2500, 12, half=6), surface_points([bmp], 1500, 13, 1e-4 * scene.size)])
    seen = []
    real = point_grid.in_order

    def spy(*args, **kw):
        seen.append(kw["reorder"])
        return real(*args, **kw)

    monkeypatch.setattr(point_grid, "in_order", spy)
    monkeypatch.setattr(point_grid, "PROBE_POINTS", 300)
    out = {}
    for threshold in (0.0, np.inf):  # always reorder, never reorder
        monkeypatch.setattr(point_grid, "REORDER_TESTED", threshold)
        out[threshold] = checked(scene, pts, f"point grid: Morton order (threshold {threshold})").setup.rows(pts)
    assert seen[0] is True and seen[-1] is False
    assert np.array_equal(out[0.0][0], out[np.inf][0]) and np.array_equal(out[0.0][1], out[np.inf][1])


def test_convex_solids_faces_turned_from_the_light_are_left_out():
    """Boxes, tetrahedra, octahedra and an inward box (convex), a dented cube and an L (not convex), and a box
    the light plane cuts, under a point light: the grid leaves out exactly the convex solids' faces whose plane
    has the light on the solid's side (checked here against the normals), and the answer stays the
    reference's for points on the ground, in the volume (inside solids too) and on both sides of surfaces."""
    from tests.test_clusters import _convex_and_concave_solids

    meshes, convex = _convex_and_concave_solids(17)
    light_at = np.array([0.4, -0.3, 5.0])
    cut = lb.scene.primitives.box((3.5, 3.5, 5.0), (0.8, 0.8, 1.2))  # the light plane passes through it
    scene = lb.Scene([GROUND, *meshes, cut], [lb.AreaLight.point(light_at, (0.0, 0.0, 0.0))])
    pts = np.vstack([ground_points(2000, 18, half=4), box_points(1500, 19, (-4, -4, 0.05), (4, 4, 6)),
                     surface_points(meshes + [cut], 1000, 20, 1e-4 * scene.size, both_sides=True)])
    res = checked(scene, pts, "point grid: convex solids' far faces")
    setup = res.setup
    tris = setup.tris_world
    kept = np.zeros(len(tris), bool)
    kept[setup.grid.tri_index] = True
    # each solid's run of caster triangles (the "L" of two boxes is two solids of 12) and whether it is convex
    first = np.cumsum([0, len(GROUND.faces)] + [len(m.faces) for m in meshes] + [len(cut.faces)])
    runs = [(first[0], first[1], False)]
    for k, m in enumerate(meshes):
        lo, hi = first[k + 1], first[k + 2]
        if k == len(meshes) - 2:  # the "L"
            runs += [(lo, lo + 12, True), (lo + 12, hi, True)]
        else:
            runs.append((lo, hi, convex[k]))
    runs.append((first[-2], first[-1], True))
    w = setup.frame.w
    for lo, hi, is_convex in runs:
        t = tris[lo:hi]
        n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        centre = np.unique(t.reshape(-1, 3), axis=0).mean(0)
        solid_side = np.sign(np.einsum("ij,ij->i", n, centre - t[:, 0]))
        light_side = np.sign(np.einsum("ij,ij->i", n, light_at - t[:, 0]))
        depth = (t - setup.frame.center) @ w  # (n, 3)
        behind = (depth <= 0).all(axis=1)  # never listed: wholly behind the light plane
        expect_out = (solid_side == light_side) if (is_convex and (depth > 0).all()) else np.zeros(len(t), bool)
        assert np.array_equal(~kept[lo:hi], expect_out | behind), (lo, hi)
    assert (~kept).sum() > 0.3 * sum(len(m.faces) for m, c in zip(meshes, convex) if c)
