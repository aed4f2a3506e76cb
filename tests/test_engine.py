"""The light buffer against the brute-force reference, analytic values and properties."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, strategies as st

import lightbuffer_viz as lb
from lightbuffer_viz import config
from lightbuffer_viz.scene.primitives import box, plane, sphere
from tests import tie_log
from tests.naive import classify, ray_ties

B_VALUES = (1, 4, 16, 64, 256)


def compare(scene, points, name, light=0, b_values=B_VALUES):
    """Assert: identical rows for every B, and every light-buffer/reference disagreement is a tie."""
    rows = None
    for b in b_values:
        r, _ = lb.ShadowSetup(scene, light, b).rows(points)
        if rows is None:
            rows = r
        else:
            assert np.array_equal(r, rows), f"B={b} changed a result bit"
    setup = lb.ShadowSetup(scene, light, 64)
    fast = setup.visible(points)
    ref = setup.reference_visible(points)
    tol = config.TIE_TOLERANCE * scene.size
    if setup.light.is_distant:  # rays along the luxels' directions, with no far end
        n_idx, l_idx = np.nonzero(fast != ref)
        tie = ray_ties(points, setup.light.luxel_directions(), setup.tris_world, n_idx, l_idx, tol, 4 * scene.size)
        disagree, ties, real = len(n_idx), int(tie.sum()), int((~tie).sum())
    else:
        disagree, ties, real = classify(points, setup.light.luxel_positions(), setup.tris_world, fast, ref, tol)
    tie_log.record(name, fast.size, disagree, ties)
    assert real == 0, f"{real} (point, luxel) pairs disagree away from any edge"
    occ = setup.occlusion(points)
    assert np.all(np.isfinite(occ)) and occ.min() >= 0 and occ.max() <= 1
    return fast, ref, occ


def scene_with(meshes, light):
    return lb.Scene(meshes, [light])


# ----------------------------------------------------------------- analytic
def test_half_plane_occluder_hides_exactly_the_columns_left_of_its_shadow():
    """Rectangle light 2 wide, 8x8 luxels at z=10; opaque half-plane x < e at z=5; point at origin.

    Seen from the origin, luxel column x is hidden iff x / 2 < e: occlusion = (#columns
    with centre < 2e) / 8, independently of the engine."""
    light = lb.AreaLight.rectangle((0, 0, 10), (0, 0, 0), 2.0, 2.0, luxels=8)
    for e in (-0.9, -0.3, 0.07, 0.4, 0.95):
        occluder = lb.Mesh([[e, -50, 5], [e, 50, 5], [-50, 0, 5]], [[0, 1, 2]])
        scene = scene_with([occluder], light)
        centres = -1 + (np.arange(8) + 0.5) * 0.25
        expected = np.count_nonzero(centres < 2 * e) / 8
        for method in ("lightbuffer", "reference"):
            assert lb.occlusion(scene, [[0, 0, 0]], method=method)[0] == pytest.approx(expected, abs=0)


def test_nothing_in_between_gives_zero_and_a_large_plane_gives_one():
    light = lb.AreaLight.disk((0, 0, 10), (0, 0, 0), 1.5, luxels=16)
    scene = scene_with([plane(center=(0, 0, 5), size=(40, 40), resolution=(3, 3))], light)
    above = np.array([[0, 0, 6.0], [3, -2, 7], [0.5, 0.5, 5.001]])
    below = np.array([[0, 0, 0.0], [3, -2, 1], [-1, 1, 4.999]])
    for method in ("lightbuffer", "reference"):
        assert np.all(lb.occlusion(scene, above, method=method) == 0.0)
        assert np.all(lb.occlusion(scene, below, method=method) == 1.0)


def test_point_light_gives_only_zero_or_one():
    light = lb.AreaLight.point((1, 2, 12), (0, 0, 0))
    scene = scene_with([sphere((0, 0, 2), 1.0, (24, 12)), plane(size=(10, 10))], light)
    rng = np.random.default_rng(3)
    pts = np.c_[rng.uniform(-4, 4, (3000, 2)), np.full(3000, 1e-3)]
    fast, ref, occ = compare(scene, pts, "point light")
    assert set(np.unique(occ)) <= {0.0, 1.0}
    assert 0 < occ.mean() < 1  # the sphere does cast a shadow


def test_weighted_light_matches_weighted_reference_and_weights_matter():
    rng = np.random.default_rng(5)
    inten = rng.uniform(0.1, 2.0, (8, 8))
    light = lb.AreaLight.rectangle((0, 0, 10), (0, 0, 0), 2.0, 2.0, luxels=8, intensity=inten)
    plain = lb.AreaLight.rectangle((0, 0, 10), (0, 0, 0), 2.0, 2.0, luxels=8)
    occl = [lb.Mesh([[0.03, -50, 5], [0.03, 50, 5], [-50, 0, 5]], [[0, 1, 2]])]
    weighted = scene_with(occl, light)
    p = [[0.0, 0, 0]]
    # the half-plane hides the luxels whose world x is < 2 * 0.03 (similar triangles)
    hidden = light.luxel_positions()[:, 0] < 0.06
    assert hidden.sum() == 32
    expected = light.luxel_weights()[hidden].sum() / inten.sum()
    assert lb.occlusion(weighted, p)[0] == pytest.approx(expected, rel=1e-12)
    assert lb.occlusion(weighted, p, method="reference")[0] == pytest.approx(expected, rel=1e-12)
    assert lb.occlusion(scene_with(occl, plain), p)[0] == 0.5


# -------------------------------------------------------------- shipped-like scenes
@pytest.mark.parametrize("pattern", ["grid", "jittered"])
def test_sphere_and_box_over_plane_match_reference(pattern):
    light = lb.AreaLight.disk((2, -3, 10), (0, 0, 0), 1.5, luxels=16, pattern=pattern, seed=7)
    scene = scene_with([plane(size=(10, 10), resolution=(4, 4)), sphere((0, 0, 1.5), 1.0, (24, 12)),
                        box((2, 1, 0.6), (1, 1, 1.2))], light)
    rng = np.random.default_rng(11)
    pts = np.c_[rng.uniform(-5, 5, (2500, 2)), np.full(2500, 1e-3)]
    fast, ref, occ = compare(scene, pts, f"sphere+box over plane ({pattern})")
    st_ = lb.occlusion_state(occ)
    assert {0, 1, 2} <= set(np.unique(st_))  # lit, penumbra and umbra all occur


# ------------------------------------------------------------------ hard cases
def test_triangles_crossing_the_points_depth_plane():
    """Occluders that straddle the depth plane of the receiver (the paper's Figure 6)."""
    light = lb.AreaLight.disk((0, 0, 10), (0, 0, 0), 2.0, luxels=16)
    # steep triangles reaching from depth 2 to depth 14 (receivers at depth ~10)
    tris = lb.Mesh([[-1, -0.3, 8], [1, -0.3, 8], [0, 0.5, -4],
                    [0.5, 1, 9], [1.5, 1, -3], [1.0, 2, 9]], [[0, 1, 2], [3, 4, 5]])
    scene = scene_with([tris], light)
    rng = np.random.default_rng(2)
    pts = np.c_[rng.uniform(-2, 3, (1500, 2)), rng.uniform(-1, 3, 1500)]
    compare(scene, pts, "crossing the depth plane")


def test_vertices_at_the_points_depth_and_edge_on_and_degenerate_triangles():
    light = lb.AreaLight.rectangle((0, 0, 10), (0, 0, 0), 3.0, 1.0, luxels=(32, 8))
    mesh = lb.Mesh(
        [[-1, 0, 5], [1, 0, 5], [0, 1, 0],           # one vertex at the receivers' depth (z = 0)
         [0.5, -1, 3], [0.5, 1, 3], [0.5, 0, 7],      # vertical: edge-on from points on x = 0.5
         [-2, -2, 4], [-1, -1, 4], [0, 0, 4],         # degenerate (collinear)
         [2, 2, 6], [2, 2, 6], [2.5, 2, 6]],          # degenerate (repeated vertex)
        [[0, 1, 2], [3, 4, 5], [6, 7, 8], [9, 10, 11]])
    scene = scene_with([mesh], light)
    rng = np.random.default_rng(4)
    pts = np.c_[rng.uniform(-3, 3, (1500, 2)), np.zeros(1500)]
    pts[:300, 0] = 0.5  # in the plane of the edge-on triangle
    compare(scene, pts, "vertices at depth, edge-on, degenerate")


@pytest.mark.parametrize("scale", [1e-6, 1.0, 1e6])
def test_scaled_scenes_give_the_same_visibility(scale):
    def build(s):
        light = lb.AreaLight.disk(np.array([1, -2, 9.0]) * s, (0, 0, 0), 1.2 * s, luxels=16)
        return scene_with([sphere(np.array([0, 0, 2.0]) * s, 1.0 * s, (20, 10)),
                           box(np.array([1.5, 0.5, 1.0]) * s, np.array([0.8, 0.8, 2.0]) * s)], light)
    rng = np.random.default_rng(9)
    pts = np.c_[rng.uniform(-3, 3, (1500, 2)), np.full(1500, 0.0)]
    fast, _, occ = compare(build(scale), pts * scale, f"scaled x{scale:g}")
    unit = lb.ShadowSetup(build(1.0), 0, 64).visible(pts)
    # the same picture at every scale, up to ties (pairs within the tie band at one scale)
    assert np.count_nonzero(fast != unit) <= 0.001 * fast.size


def test_points_behind_or_on_the_light_plane_see_nothing():
    light = lb.AreaLight.disk((0, 0, 10), (0, 0, 0), 1.0, luxels=8)
    scene = scene_with([plane(center=(0, 0, 5), size=(1, 1))], light)
    pts = [[0, 0, 10.0], [3, 3, 12], [0, 0, 9.0]]
    for method in ("lightbuffer", "reference"):
        assert lb.occlusion(scene, pts, method=method).tolist() == [1.0, 1.0, 0.0]


# ------------------------------------------------------------------ random scenes
coord = st.floats(-3, 3, allow_nan=False, allow_infinity=False)


@st.composite
def random_scene(draw):
    kind = draw(st.sampled_from(["disk", "rectangle", "polygon", "point"]))
    pattern = draw(st.sampled_from(["grid", "jittered"]))
    g = draw(st.integers(1, 64))
    seed = draw(st.integers(0, 2**31))
    rng = np.random.default_rng(seed)
    center = (rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(8, 14))
    aim = (rng.uniform(-1, 1), rng.uniform(-1, 1), 0.0)
    size = rng.uniform(0.05, 3.0)
    if kind == "disk":
        light = lb.AreaLight.disk(center, aim, size, luxels=g, pattern=pattern, seed=seed)
    elif kind == "rectangle":
        light = lb.AreaLight.rectangle(center, aim, size, size * rng.uniform(0.05, 1), luxels=(g, max(1, g // 3)),
                                       pattern=pattern, seed=seed)
    elif kind == "polygon":
        ang = np.sort(rng.uniform(0, 2 * np.pi, 5))
        light = lb.AreaLight.polygon(center, aim, np.c_[np.cos(ang), np.sin(ang)] * size, luxels=max(g, 6),
                                     pattern=pattern, seed=seed)
    else:
        light = lb.AreaLight.point(center, aim)
    n_tri = draw(st.integers(1, 14))
    base = rng.uniform(-2, 2, (n_tri, 1, 3)) + [0, 0, 3]
    verts = (base + rng.normal(0, draw(st.floats(0.05, 1.5)), (n_tri, 3, 3))).reshape(-1, 3)
    verts[:, 2] = np.clip(verts[:, 2], 0.2, 7.5)
    mesh = lb.Mesh(verts, np.arange(3 * n_tri).reshape(-1, 3))
    pts = np.c_[rng.uniform(-3, 3, (80, 2)), rng.uniform(-0.5, 4.0, 80)]
    return lb.Scene([mesh], [light]), pts


@given(random_scene())
def test_random_scenes_match_reference_and_are_independent_of_b(case):
    scene, pts = case
    compare(scene, pts, "random scenes (hypothesis)")


# ------------------------------------------------------------------ explanations
@pytest.mark.parametrize("engine", ["clusters", "lightbuffer"])
def test_explain_reports_the_walk_that_computes_the_result(engine):
    """explain(): same visibility as the kernel; every triangle that can hide a luxel was examined (or lies
    in a filled cluster, or in a node whose footprint held only hidden luxels or that no segment to a
    visible luxel meets); the triangles that hid a luxel alone hide exactly what the whole scene hides."""
    from lightbuffer_viz.engine.hierarchy_occlusion import NODE_BACK, NODE_HIDDEN, NODE_MISSED
    from tests.naive import segment_hits

    scene = lb.load_scene(Path(__file__).resolve().parent.parent / "data" / "scenes" / "sphere_on_plane.toml")
    setup = lb.ShadowSetup(scene, 0, 64, engine=engine)
    lux = setup.light.luxel_positions()
    rng = np.random.default_rng(8)
    pts = np.c_[rng.uniform(-3, 3, (60, 2)), np.full(60, 1e-3)]
    occ = setup.occlusion(pts)
    assert (occ > 0).any() and ((occ > 0) & (occ < 1)).any()
    filled_somewhere = backs_skipped = 0
    for p, o in zip(pts, occ):
        info = setup.explain(p)
        assert info.engine == engine
        assert info.occlusion == o
        assert np.array_equal(info.visible, setup.visible(p[None])[0])
        hits = segment_hits(p, lux, setup.tris_world)                 # (L, T) brute force
        occluders = np.nonzero(hits.any(axis=0))[0]
        examined = set(info.candidates.tolist())
        for tris in info.cluster_triangles:
            examined |= set(tris.tolist())
        if engine == "clusters":
            h = setup.hierarchy
            # a node culled for holding only hidden luxels, or missed by every segment to a visible one,
            # may hold occluders of luxels already hidden
            for node in info.nodes[np.isin(info.nodes[:, 1], (NODE_HIDDEN, NODE_MISSED)), 0]:
                examined |= set(h.tri_index[h.span[node, 0]:h.span[node, 1]].tolist())
            # a closed solid's back faces skipped whole: every luxel they hide, a triangle facing the point
            # hides too (checked naively: the back-face argument)
            tw = setup.tris_world
            facing = np.einsum("ij,ij->i", np.cross(tw[:, 1] - tw[:, 0], tw[:, 2] - tw[:, 0]), p - tw[:, 0]) > 0
            for node in info.nodes[info.nodes[:, 1] == NODE_BACK, 0]:
                back = h.tri_index[h.span[node, 0]:h.span[node, 1]]
                assert not facing[back].any()
                assert (hits[:, facing].any(axis=1) >= hits[:, back].any(axis=1)).all()
                examined |= set(back.tolist())
                backs_skipped += 1
        if o < 1:  # (an umbra point's walk stops once every luxel is hidden)
            assert set(occluders) <= examined                          # the culling is conservative
        assert set(info.covering) <= set(info.scanned) | set(info.tested)
        assert set(info.scanned) | set(info.tested) <= set(info.candidates)
        assert len(info.polygons) == len(info.scanned)
        assert len(info.cluster_outlines) == len(info.clusters) == len(info.cluster_triangles)
        filled_somewhere += len(info.clusters)
        if len(info.hiding):
            only = hits[:, info.hiding].any(axis=1)
            assert np.array_equal(~only, info.visible)                # the hiding set explains the shadow
        assert len(set(map(tuple, info.regions))) == len(info.regions)
        ix0, ix1, iy0, iy1 = info.neighbourhood
        if len(info.regions):
            assert info.regions[:, 0].min() >= ix0 and info.regions[:, 0].max() <= ix1
            assert info.regions[:, 1].min() >= iy0 and info.regions[:, 1].max() <= iy1
    if engine == "clusters":
        assert filled_somewhere > 0  # the sphere's facing clusters were filled as polygons
        assert backs_skipped > 0  # and some of its back faces skipped whole

def test_project_always_clip_keeps_exactly_the_part_inside_the_rectangle():
    """A triangle wholly in front of the point is divided directly (its whole image); with ``always_clip`` the
    engine returns the part of that image inside the clip rectangle: the same points of the rectangle, none
    outside it.  The image is recomputed here from q = p + (t - p) d_p / (d_p - d_t)."""
    from matplotlib.path import Path

    from lightbuffer_viz import config
    from lightbuffer_viz.engine.project import MAX_POLY, project_vertices

    rng = np.random.default_rng(7)
    clip = np.array([-1.0, 1.0, -0.8, 0.8])
    g = np.linspace(-1.5, 1.5, 121)
    q = np.column_stack([np.repeat(g, len(g)), np.tile(g, len(g))])
    in_rect = (q[:, 0] > clip[0]) & (q[:, 0] < clip[1]) & (q[:, 1] > clip[2]) & (q[:, 1] < clip[3])
    for _ in range(20):
        tri = np.column_stack([rng.uniform(-2.0, 2.0, (3, 2)), rng.uniform(2.0, 6.0, 3)])  # (a, b, d), d < d_p
        pa, pb, dp = 0.3, -0.2, 8.0
        image = np.array([pa, pb]) + (tri[:, :2] - [pa, pb]) * (dp / (dp - tri[:, 2]))[:, None]
        out = []
        for always in (False, True):
            buf, px, py = np.empty((6, MAX_POLY)), np.empty(MAX_POLY), np.empty(MAX_POLY)
            m = project_vertices(*tri.ravel(), pa, pb, dp, clip, config.NEAR_PLANE, buf, px, py, always)
            out.append(np.column_stack([px[:m], py[:m]]))
        want = Path(image).contains_points(q) & in_rect
        if len(out[0]) == 0:  # rejected: wholly outside one side of the rectangle
            assert len(out[1]) == 0 and not want.any()
            continue
        assert np.allclose(out[0], image)  # the fast path: the whole image, divided directly
        poly = out[1]
        if len(poly) < 3:
            assert not want.any()
            continue
        assert poly[:, 0].min() >= clip[0] and poly[:, 0].max() <= clip[1]
        assert poly[:, 1].min() >= clip[2] and poly[:, 1].max() <= clip[3]
        near = Path(image).contains_points(q, radius=1e-6) != Path(image).contains_points(q, radius=-1e-6)
        got = Path(poly).contains_points(q, radius=1e-9) | Path(poly).contains_points(q, radius=-1e-9)
        assert np.array_equal(got[~near & in_rect], want[~near & in_rect])
