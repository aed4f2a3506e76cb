"""The cluster engine (``engine="clusters"``) against the brute-force reference, and its invariances.

Every comparison asks the same question of every (point, luxel) pair: is the visibility the engine
computes bit-identical to ``ShadowSetup.reference_visible``?  A disagreement is allowed only when it is a
*tie* by the classification of :func:`tests.naive.classify` (the segment passes within ``TIE_TOLERANCE``
of a triangle edge, or starts or ends on a triangle); every pair compared is counted in the tally printed
at the end of the run (rows named ``clusters: ...``).

The point of these scenes is the cluster fill (a node filled by the nonzero winding number of its
boundary instead of triangle by triangle), so each comparison also asserts that fills happened
(``stats[:, STAT_CLUSTERS] > 0``) and, where the scene has a penumbra, that some fill hid a luxel of a
penumbra point (the fill decided part of a soft shadow, not only culled or buried something).  Receivers
are sampled on the ground, on the occluders themselves (self-shadowing; both sides of open sheets), in
the volumes between and under occluders, and half of them in the penumbra (chosen with the light-buffer
engine, an independent implementation, so the choice does not depend on the engine under test).
"""

from typing import NamedTuple

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import lightbuffer_viz as lb
import lightbuffer_viz.engine.hierarchy_occlusion as ho
from lightbuffer_viz import config
from lightbuffer_viz.engine.bits import rows_to_bool
from lightbuffer_viz.engine.hierarchy import LINK, ORDER_MIN, build_hierarchy, build_topology, spatial_order
from lightbuffer_viz.engine.hierarchy_occlusion import (N_STATS, STAT_CLUSTERS, STAT_EDGES, STAT_NODES, STAT_SCANNED,
                                                        STAT_SEGMENTS, hierarchy_visibility)
from lightbuffer_viz.engine.light_space import to_light
from lightbuffer_viz.scene.primitives import arch, box, bump, plane, saddle, sphere, torus
from tests import tie_log
from tests.naive import classify, tie_pairs


# ------------------------------------------------------------------ helpers
class Checked(NamedTuple):
    setup: lb.ShadowSetup
    rows: np.ndarray       # (N, gy) uint64 from the clusters engine
    stats: np.ndarray      # (N, 5) int64
    visible: np.ndarray    # (N, L) bool from the clusters engine
    reference: np.ndarray  # (N, L) bool brute force


def tie_tolerance(scene):
    return config.TIE_TOLERANCE * scene.size


def surface_points(meshes, n, seed, offset, both_sides=False):
    """(n, 3) points uniform by area on ``meshes``, ``offset`` along the face normal (half at ``-offset``)."""
    rng = np.random.default_rng(seed)
    tris = np.concatenate([m.triangles() for m in meshes])
    normals = np.concatenate([m.face_normals() for m in meshes])
    area = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)
    pick = rng.choice(len(tris), size=n, p=area / area.sum())
    s, r2 = np.sqrt(rng.random(n)), rng.random(n)
    bary = np.stack([1 - s, s * (1 - r2), s * r2], 1)
    side = np.where(np.arange(n) % 2 == 1, -1.0, 1.0) if both_sides else np.ones(n)
    return np.einsum("nk,nkc->nc", bary, tris[pick]) + (side * offset)[:, None] * normals[pick]


def ground_points(n, seed, half=5.0, z=1e-3):
    rng = np.random.default_rng(seed)
    return np.c_[rng.uniform(-half, half, (n, 2)), np.full(n, z)]


def box_points(n, seed, lo, hi):
    rng = np.random.default_rng(seed)
    return rng.uniform(lo, hi, (n, 3))


def with_penumbra(scene, candidates, n, seed=0, light=0):
    """``n`` of ``candidates``: half of them in the penumbra (by the light-buffer engine), the rest at random."""
    occ = lb.ShadowSetup(scene, light, engine="lightbuffer").occlusion(candidates)
    rng = np.random.default_rng(seed)
    pen = np.nonzero((occ > 0) & (occ < 1))[0]
    a = rng.choice(pen, min(len(pen), n // 2), replace=False)
    rest = np.setdiff1d(np.arange(len(candidates)), a)
    b = rng.choice(rest, min(len(rest), n - len(a)), replace=False)
    return np.ascontiguousarray(candidates[np.sort(np.r_[a, b])])


def penumbra_fill_hid_a_luxel(setup, points, stats, reference, tries=40):
    """Whether some fill, at a penumbra point (by the reference), hid a luxel still visible then."""
    occ = 1.0 - reference.mean(axis=1)
    for i in np.nonzero((stats[:, STAT_CLUSTERS] > 0) & (occ > 0) & (occ < 1))[0][:tries]:
        if setup.explain(points[i]).cluster_hid.any():
            return True
    return False


def check(scene, points, name, light=0, fills=True, penumbra=True, segments=False):
    """Clusters engine == reference on every (point, luxel) pair except ties; == light-buffer engine except ties.

    ``fills``: assert the cluster fill ran; ``penumbra``: also that some fill hid a luxel of a penumbra point;
    ``segments``: assert that leaf triangles were tested against the last few live segments.
    """
    points = np.ascontiguousarray(points, np.float64)
    setup = lb.ShadowSetup(scene, light, engine="clusters")
    rows, stats = setup.rows(points)
    assert stats.shape == (len(points), N_STATS)
    fast = rows_to_bool(rows, setup.light.mask)
    ref = setup.reference_visible(points)
    lux = setup.light.luxel_positions()
    tol = tie_tolerance(scene)
    disagree, ties, real = classify(points, lux, setup.tris_world, fast, ref, tol)
    tie_log.record(f"clusters: {name}", fast.size, disagree, ties)
    assert real == 0, f"{name}: {real} (point, luxel) pairs disagree with the reference away from any edge"
    # the paper's light-buffer engine computes the same predicate: equal wherever the pair is not a tie
    other = lb.ShadowSetup(scene, light, engine="lightbuffer").visible(points)
    n_idx, l_idx = np.nonzero(other != fast)
    assert tie_pairs(points, lux, setup.tris_world, n_idx, l_idx, tol).all(), \
        f"{name}: clusters and light-buffer engines differ away from any edge"
    occ = setup.occlusion_from_rows(rows)
    assert np.all(np.isfinite(occ)) and occ.min() >= 0 and occ.max() <= 1
    np.testing.assert_allclose(occ, setup.occlusion_from_visible(fast), rtol=0, atol=1e-12)
    if fills:
        assert stats[:, STAT_CLUSTERS].sum() > 0, f"{name}: no cluster was filled; the test tests nothing new"
        assert stats[:, STAT_EDGES].sum() >= 3 * stats[:, STAT_CLUSTERS].sum()  # a boundary has >= 3 edges
    if segments:
        assert stats[:, STAT_SEGMENTS].sum() > 0, f"{name}: no triangle was tested against the last segments"
    if penumbra:
        ref_occ = 1.0 - ref.mean(axis=1)
        assert ((ref_occ > 0) & (ref_occ < 1)).any(), f"{name}: no penumbra point"
        assert penumbra_fill_hid_a_luxel(setup, points, stats, ref), f"{name}: no fill shaped a penumbra"
    return Checked(setup, rows, stats, fast, ref)


def shaped_hierarchy(setup, leaf_size, min_cluster):
    """``build_hierarchy`` of ``setup``'s casters and light with the given tree shape."""
    return build_hierarchy(setup.tris_world, setup.frame, setup.luxels.clip, setup.scale, config.DEGENERATE_AREA,
                           leaf_size=leaf_size, min_cluster=min_cluster)


def rows_with(setup, points, leaf_size, min_cluster):
    """The clusters kernel on ``setup``'s light through a hierarchy of the given shape: (rows, stats)."""
    return kernel_rows(setup, points, shaped_hierarchy(setup, leaf_size, min_cluster))


def kernel_rows(setup, points, hierarchy=None):
    """The kernel ``hierarchy_visibility`` called directly on ``hierarchy`` (default ``setup``'s): (rows, stats)."""
    local = np.ascontiguousarray(to_light(np.asarray(points, np.float64), setup.frame))
    rows = np.empty((len(local), len(setup.luxels.rows)), np.uint64)
    stats = np.empty((len(local), N_STATS), np.int64)
    h = setup.hierarchy if hierarchy is None else hierarchy
    hierarchy_visibility(local, h, setup.luxels, setup.tolerances, rows, stats)
    return rows, stats


def grid_sheet(fn, nu, nv):
    """Vertices ``fn(s, t)`` on an (nu+1) x (nv+1) grid of ``s, t`` in [0, 1] and its faces (two per cell)."""
    s, t = np.meshgrid(np.linspace(0, 1, nu + 1), np.linspace(0, 1, nv + 1), indexing="xy")
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="xy")
    a = (j * (nu + 1) + i).ravel()
    b, c, d = a + 1, a + nu + 1, a + nu + 2
    faces = np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)]).astype(np.int64)
    return fn(s.ravel(), t.ravel()), faces


def merged(parts):
    """One Mesh from (vertices, faces) parts."""
    verts, faces, n = [], [], 0
    for v, f in parts:
        verts.append(v)
        faces.append(f + n)
        n += len(v)
    return lb.Mesh(np.vstack(verts), np.vstack(faces))


GROUND = plane(size=(10, 10), resolution=(6, 6))


def disk(luxels=12, pattern="grid", center=(1, -2, 8), radius=1.5, **kw):
    return lb.AreaLight.disk(center, (0, 0, 0), radius, luxels=luxels, pattern=pattern, seed=3, **kw)


# ------------------------------------------------------------------ 1. smooth, finely tessellated occluders
@pytest.mark.parametrize("pattern", ["grid", "jittered"])
def test_sphere_and_torus_over_ground_with_self_shadowing(pattern):
    """7k triangles; receivers on the ground and on the occluders (their own far sides are in their shadow)."""
    sph = sphere((0, 0, 1.5), 1.0, (64, 32))
    tor = torus((2.5, 1.5, 1.0), 1.2, 0.35, (64, 24))
    scene = lb.Scene([GROUND, sph, tor], [lb.AreaLight.disk((2, -3, 10), (0, 0, 0), 1.5, luxels=12, pattern=pattern,
                                                           seed=3)])
    cand = np.vstack([ground_points(3000, 1), surface_points([sph, tor], 3000, 2, 1e-4 * scene.size)])
    pts = with_penumbra(scene, cand, 500)
    res = check(scene, pts, f"sphere+torus, self-shadowing ({pattern})")
    on_occluders = pts[:, 2] > 0.01
    occ = 1 - res.reference.mean(axis=1)
    assert ((occ > 0) & on_occluders).any()  # the occluders do shadow themselves
    assert (res.stats[on_occluders, STAT_CLUSTERS] > 0).any()  # ... and clusters were filled for those points


@pytest.mark.parametrize("pattern", ["grid", "jittered"])
def test_bump_and_saddle_sheets_shadow_themselves_and_each_other(pattern):
    """Open curved sheets, receivers on both of their sides and on the ground."""
    b = bump((-1.5, 0, 2.0), (3, 3), 0.8, (40, 40))
    s = saddle((1.8, 0.5, 2.5), (3, 3), 0.6, (32, 32), rotate_deg=(10, 0, 20))
    scene = lb.Scene([GROUND, b, s], [disk(pattern=pattern)])
    cand = np.vstack([ground_points(3000, 1), surface_points([b, s], 3000, 5, 1e-4 * scene.size, both_sides=True)])
    check(scene, with_penumbra(scene, cand, 500), f"bump+saddle sheets ({pattern})")


def test_weighted_light_over_a_sphere_matches_the_weighted_reference():
    """A non-homogeneous light: the same rows, and occlusion weighted by the luxels' intensities."""
    rng = np.random.default_rng(5)
    inten = rng.uniform(0.1, 2.0, (10, 10))
    light = lb.AreaLight.rectangle((1, -2, 8), (0, 0, 0), 2.5, 2.0, luxels=10, intensity=inten)
    plain = lb.AreaLight.rectangle((1, -2, 8), (0, 0, 0), 2.5, 2.0, luxels=10)
    sph = sphere((0, 0, 2.0), 1.2, (56, 28))
    scene = lb.Scene([GROUND, sph], [light, plain])
    cand = np.vstack([ground_points(3000, 3), surface_points([sph], 1500, 4, 1e-4 * scene.size)])
    pts = with_penumbra(scene, cand, 500)
    res = check(scene, pts, "weighted light")
    occ = res.setup.occlusion(pts)
    np.testing.assert_allclose(occ, res.setup.occlusion_from_visible(res.reference), rtol=0, atol=1e-12)
    flat = lb.ShadowSetup(scene, 1)
    assert np.array_equal(flat.rows(pts)[0], res.rows)  # the weights change no bit ...
    assert np.abs(flat.occlusion(pts) - occ).max() > 0.01  # ... only the occlusion


def test_point_light_and_a_64_by_1_tube_light():
    """Degenerate light grids: one luxel (lattice of a point), and one row of 64 (bit 63 used).

    A point light's single segment is tested against leaf triangles directly (no cluster is filled); the
    tube's last few live segments are too, after fills and scan conversion hid the rest.
    """
    bmp = bump((0, 0, 2.5), (4, 4), 0.9, (32, 32))
    for light, name in ((lb.AreaLight.point((0.7, -1.1, 9), (0, 0, 0)), "point light"),
                        (lb.AreaLight.rectangle((0.7, -1.1, 9), (0, 0, 0), 4.0, 0.1, luxels=(64, 1)), "64x1 tube")):
        scene = lb.Scene([GROUND, bmp], [light])
        cand = np.vstack([ground_points(2000, 6), surface_points([bmp], 1000, 7, 1e-4 * scene.size, both_sides=True)])
        check(scene, with_penumbra(scene, cand, 300), name, fills=not light.is_point, penumbra=not light.is_point,
              segments=True)


# ------------------------------------------------------------------ 2. open boundaries
def test_hemisphere_bowl_and_dome_with_points_inside():
    """Half a sphere (its rim is an open boundary), open upward (a bowl) and downward (a dome)."""
    sph = sphere((0, 0, 2.0), 1.5, (64, 32))
    centre_z = sph.triangles().mean(axis=1)[:, 2]
    inside = box_points(3000, 8, (-1.2, -1.2, 0.6), (1.2, 1.2, 3.4))
    inside = inside[np.linalg.norm(inside - [0, 0, 2.0], axis=1) < 1.45]
    for keep, name in ((centre_z < 2.0, "bowl"), (centre_z > 2.0, "dome")):
        half = lb.Mesh(sph.vertices, sph.faces[keep])
        scene = lb.Scene([GROUND, half], [disk()])
        cand = np.vstack([ground_points(2000, 9), inside,
                          surface_points([half], 2000, 10, 1e-4 * scene.size, both_sides=True)])
        res = check(scene, with_penumbra(scene, cand, 500), f"open hemisphere ({name})")
        assert res.setup.hierarchy.edges.shape[0] > 0


def test_sheet_with_holes():
    """A tilted plane with three round holes and 3% of its faces missing at random."""
    sheet = plane((0, 0, 2.5), (0.2, -0.1, 1), (4, 4), (40, 40))
    c = sheet.triangles().mean(axis=1)
    keep = np.random.default_rng(11).random(len(c)) > 0.03
    for cx, cy, r in ((-1, -1, 0.5), (0.8, 0.3, 0.7), (0.2, -1.2, 0.3)):
        keep &= np.hypot(c[:, 0] - cx, c[:, 1] - cy) > r
    holes = lb.Mesh(sheet.vertices, sheet.faces[keep])
    scene = lb.Scene([GROUND, holes], [disk()])
    cand = np.vstack([ground_points(3000, 12), surface_points([holes], 1000, 13, 1e-4 * scene.size, both_sides=True)])
    check(scene, with_penumbra(scene, cand, 500), "sheet with holes")


# ------------------------------------------------------------------ 3. non-manifold edges
def test_book_of_pages_sharing_one_edge():
    """Six pages around one spine (an edge of up to 6 triangles); pages 20-35 degrees apart form clusters
    across the spine, which must be filled correctly (its edges are always boundary)."""
    angles = (-20, 0, 15, 35, 150, 200)
    pages = [grid_sheet(lambda s, t, a=np.radians(ang): np.stack([2 * s * np.cos(a), -1.5 + 3 * t,
                                                                  2.0 + 2 * s * np.sin(a)], 1), 16, 24)
             for ang in angles]
    book = merged(pages)
    scene = lb.Scene([GROUND, book], [disk()])
    cand = np.vstack([ground_points(3000, 14), box_points(1000, 15, (-2, -1.5, 0.5), (2, 1.5, 4)),
                      surface_points([book], 2000, 16, 1e-4 * scene.size, both_sides=True)])
    pts = with_penumbra(scene, cand, 500)
    res = check(scene, pts, "book (non-manifold spine)")
    page = np.r_[np.full(GROUND.n_faces, -1), np.repeat(np.arange(len(angles)), len(pages[0][1]))]
    across = 0
    for i in np.nonzero(res.stats[:, STAT_CLUSTERS] > 0)[0][:80]:
        across += sum(len(np.unique(page[t])) > 1 for t in res.setup.explain(pts[i]).cluster_triangles)
    assert across > 0  # some filled cluster held triangles of several pages


def test_t_junctions_along_a_seam():
    """Two halves of a curved sheet meeting along a straight seam, 8 cells along it on one side and 16 on the
    other: every other vertex of the fine side lies on an edge of the coarse side (a T-junction)."""
    def height(x, y):
        return 2.5 + 0.1 * x * x + 0.2 * y

    left = grid_sheet(lambda s, t: np.stack([-2 + 2 * s, -1.5 + 3 * t, height(-2 + 2 * s, -1.5 + 3 * t)], 1), 12, 8)
    right = grid_sheet(lambda s, t: np.stack([2 * s, -1.5 + 3 * t, height(2 * s, -1.5 + 3 * t)], 1), 12, 16)
    sheet = merged([left, right])
    scene = lb.Scene([GROUND, sheet], [disk()])
    cand = np.vstack([ground_points(3000, 17), surface_points([sheet], 1000, 18, 1e-4 * scene.size, both_sides=True)])
    pts = with_penumbra(scene, cand, 500)
    # the halves share the coarse side's 9 seam vertices exactly; the fine side's 8 others are T-junctions
    assert len(np.unique(sheet.vertices, axis=0)) == sheet.n_vertices - 9
    check(scene, pts, "T-junctions")
    # also from points right under the seam, where the two halves' shadows meet
    seam = np.c_[np.random.default_rng(19).uniform(-0.3, 0.3, 300), np.random.default_rng(20).uniform(-1.4, 1.4, 300),
                 np.full(300, 1.0)]
    check(scene, seam, "T-junctions (under the seam)")


# ------------------------------------------------------------------ 4. flipped triangles
@pytest.mark.parametrize("kind", ["sphere", "torus", "bump"])
def test_flipped_faces(kind):
    """A random 20% of the faces reversed, and every face reversed: the same shadows (visibility ignores
    orientation), and exact against the reference."""
    mesh = {"sphere": sphere((0, 0, 2.0), 1.2, (48, 24)), "torus": torus((0, 0, 2.0), 1.5, 0.4, (48, 20)),
            "bump": bump((0, 0, 3.0), (4, 4), 0.8, (32, 32))}[kind]
    faces = mesh.faces.copy()
    some = np.random.default_rng(21).random(len(faces)) < 0.2
    faces[some] = faces[some][:, ::-1]
    variants = {"20% flipped": lb.Mesh(mesh.vertices, faces), "all flipped": mesh.flipped()}
    cand = np.vstack([ground_points(3000, 22), surface_points([mesh], 2000, 23, 1e-3, both_sides=kind == "bump")])
    pts = with_penumbra(lb.Scene([GROUND, mesh], [disk()]), cand, 400)
    original = check(lb.Scene([GROUND, mesh], [disk()]), pts, f"{kind}, as built", penumbra=False)
    for name, m in variants.items():
        res = check(lb.Scene([GROUND, m], [disk()]), pts, f"{kind}, {name}")
        assert np.array_equal(res.rows, original.rows)  # generic points: not a single bit changes


# ------------------------------------------------------------------ 5. duplicates, coincident, unwelded
def test_duplicate_faces_in_one_mesh():
    """30% of a sheet's faces listed twice (their edges stop being clean, the winding number reaches 2)."""
    b = bump((0, 0, 3.0), (4, 4), 0.8, (40, 40))
    dup = np.random.default_rng(24).random(b.n_faces) < 0.3
    twice = lb.Mesh(b.vertices, np.vstack([b.faces, b.faces[dup]]))
    scene = lb.Scene([GROUND, twice], [disk()])
    cand = np.vstack([ground_points(3000, 25), surface_points([b], 2000, 26, 1e-4 * scene.size, both_sides=True)])
    pts = with_penumbra(scene, cand, 500)
    res = check(scene, pts, "duplicate faces")
    once = lb.ShadowSetup(lb.Scene([GROUND, b], [disk()])).rows(pts)[0]
    assert np.array_equal(res.rows, once)


@pytest.mark.parametrize("flip", [False, True], ids=["same orientation", "opposite orientation"])
def test_coincident_patch_from_a_second_mesh(flip):
    """A second mesh repeats a patch of a sheet's triangles at the very same place (welded to it by position)."""
    b = bump((0, 0, 3.0), (4, 4), 0.8, (40, 40))
    c = b.triangles().mean(axis=1)
    patch = np.nonzero((np.abs(c[:, 0] - 0.4) < 0.45) & (np.abs(c[:, 1] + 0.2) < 0.3))[0]
    copy = lb.Mesh(b.vertices, b.faces[patch][:, ::-1] if flip else b.faces[patch])
    scene = lb.Scene([GROUND, b, copy], [disk()])
    cand = np.vstack([ground_points(3000, 27), surface_points([b], 2000, 28, 1e-4 * scene.size, both_sides=True)])
    pts = with_penumbra(scene, cand, 500)
    res = check(scene, pts, f"coincident patch ({'flipped' if flip else 'same'})")
    alone = lb.ShadowSetup(lb.Scene([GROUND, b], [disk()])).rows(pts)[0]
    assert np.array_equal(res.rows, alone)


def test_unwelded_mesh_is_welded_by_position():
    """Every triangle with its own three vertex copies: the same hierarchy boundary, the same bits."""
    sph = sphere((0, 0, 2.0), 1.2, (48, 24))
    t = sph.triangles().reshape(-1, 3)
    loose = lb.Mesh(t, np.arange(len(t)).reshape(-1, 3))
    scene = lb.Scene([GROUND, sph], [disk()])
    cand = np.vstack([ground_points(3000, 29), surface_points([sph], 1500, 30, 1e-4 * scene.size)])
    pts = with_penumbra(scene, cand, 400)
    res = check(lb.Scene([GROUND, loose], [disk()]), pts, "unwelded sphere")
    welded = lb.ShadowSetup(scene)
    assert len(res.setup.hierarchy.vert) == len(welded.hierarchy.vert)
    assert res.setup.hierarchy.edges.shape == welded.hierarchy.edges.shape
    assert np.array_equal(res.rows, welded.rows(pts)[0])


# ------------------------------------------------------------------ 6. clusters straddling the point's depth plane
def test_points_under_an_arch():
    ar = arch((0, 0, 0), (3, 4), 2.0, (48, 24))
    scene = lb.Scene([GROUND, ar], [disk()])
    under = box_points(2000, 31, (-1.4, -2, 0), (1.4, 2, 1.8))
    cand = np.vstack([under, ground_points(2000, 32), surface_points([ar], 2000, 33, 1e-4 * scene.size,
                                                                   both_sides=True)])
    check(scene, with_penumbra(scene, cand, 500), "under an arch")


def test_points_between_two_wavy_sheets():
    lower, upper = bump((0, 0, 2.0), (5, 5), 0.6, (36, 36)), saddle((0, 0, 3.2), (5, 5), 0.5, (36, 36))
    scene = lb.Scene([GROUND, lower, upper], [disk()])
    between = box_points(3000, 34, (-2.5, -2.5, 2.2), (2.5, 2.5, 2.9))
    cand = np.vstack([between, ground_points(2000, 35),
                      surface_points([lower, upper], 2000, 36, 1e-4 * scene.size, both_sides=True)])
    check(scene, with_penumbra(scene, cand, 500), "between two sheets")


def test_light_close_to_the_geometry():
    """The light 0.8 above a sphere's top: most clusters reach the points' depth planes or sit right under the light."""
    sph = sphere((0.5, 0, 2.2), 1.0, (56, 28))
    b = bump((-1, 1, 1.2), (3, 3), 0.9, (28, 28))
    light = lb.AreaLight.disk((0, 0, 4.0), (0.3, 0.2, 0), 1.0, luxels=12)
    scene = lb.Scene([GROUND, sph, b], [light])
    cand = np.vstack([ground_points(2000, 37, half=3), box_points(1500, 38, (-2, -2, 0), (2, 2, 3.9)),
                      surface_points([sph, b], 2000, 39, 1e-4 * scene.size, both_sides=True)])
    check(scene, with_penumbra(scene, cand, 500), "light close to the geometry")


def test_light_beside_the_scene():
    """A light aimed sideways: the ground crosses its plane (parts behind it, parts at depth ~0)."""
    ar = arch((0, 0, 0), (3, 4), 2.0, (40, 20))
    sph = sphere((0.5, 0, 2.2), 1.0, (48, 24))
    light = lb.AreaLight.rectangle((-4, 0, 1.5), (0, 0, 1), 1.0, 0.6, luxels=(16, 8))
    scene = lb.Scene([GROUND, sph, ar], [light])
    cand = np.vstack([box_points(2000, 40, (-1.4, -2, 0), (1.4, 2, 1.8)), ground_points(2000, 41),
                      surface_points([sph, ar], 2000, 42, 1e-4 * scene.size, both_sides=True)])
    check(scene, with_penumbra(scene, cand, 400), "light beside the scene")


# ------------------------------------------------------------------ 7. invariances
def invariance_scene(pattern):
    sph = sphere((0, 0, 2.0), 1.2, (48, 24))
    bmp = bump((1.5, 1, 3.0), (3, 3), 0.8, (32, 32))
    return lb.Scene([GROUND, sph, bmp], [disk(12, pattern)]), [sph, bmp]


@pytest.mark.parametrize("pattern", ["grid", "jittered"])
def test_rows_do_not_depend_on_the_tree_shape(pattern):
    """leaf_size x min_cluster: 16 hierarchies (from a fill at nearly every node to none at all), one result."""
    scene, occluders = invariance_scene(pattern)
    setup = lb.ShadowSetup(scene)
    pts = np.vstack([ground_points(2000, 43), surface_points(occluders, 2000, 44, 1e-4 * scene.size, both_sides=True)])
    base, _ = setup.rows(pts)
    assert np.array_equal(kernel_rows(setup, pts)[0], base)
    fills = {}
    for leaf_size in (1, 2, 4, 16):
        for min_cluster in (2, 8, 64, 10**9):
            rows, stats = rows_with(setup, pts, leaf_size, min_cluster)
            assert np.array_equal(rows, base), f"leaf_size={leaf_size}, min_cluster={min_cluster} changed a bit"
            fills[leaf_size, min_cluster] = int(stats[:, STAT_CLUSTERS].sum())
    assert all(fills[k, 10**9] == 0 for k in (1, 2, 4, 16))  # the triangle-by-triangle walk was compared ...
    assert all(fills[k, m] > 0 for k in (1, 2, 4, 16) for m in (2, 8, 64))  # ... with walks that fill
    # and the common result is exact (on a subset: the reference is the slow part)
    check(scene, with_penumbra(scene, pts, 300), f"tree-shape invariance scene ({pattern})")


def test_rows_do_not_depend_on_how_the_meshes_are_split_ordered_or_wound():
    sph = sphere((0, 0, 2.0), 1.2, (48, 24))
    bmp = bump((1.5, 1, 3.0), (3, 3), 0.8, (32, 32))
    light = disk(16)
    scene = lb.Scene([GROUND, sph, bmp], [light])
    pts = np.vstack([ground_points(2500, 45), surface_points([sph, bmp], 2500, 46, 1e-4 * scene.size,
                                                           both_sides=True)])
    base, stats = lb.ShadowSetup(scene).rows(pts)
    assert stats[:, STAT_CLUSTERS].sum() > 0
    rng = np.random.default_rng(47)
    everything = merged([(m.vertices, m.faces) for m in (GROUND, sph, bmp)])
    shuffled = lb.Mesh(everything.vertices, everything.faces[rng.permutation(everything.n_faces)])
    rotated = lb.Mesh(everything.vertices, everything.faces[:, [1, 2, 0]])
    rotated_twice = lb.Mesh(everything.vertices, everything.faces[:, [2, 0, 1]])
    cut = np.array_split(rng.permutation(everything.n_faces), 5)
    pieces = [lb.Mesh(everything.vertices, everything.faces[c]) for c in cut]
    for name, meshes in (("merged", [everything]), ("faces shuffled", [shuffled]), ("vertices rotated", [rotated]),
                         ("vertices rotated twice", [rotated_twice]), ("split in 5 random pieces", pieces),
                         ("pieces reversed", pieces[::-1]), ("meshes reordered", [bmp, GROUND, sph])):
        rows, st_ = lb.ShadowSetup(lb.Scene(meshes, [light])).rows(pts)
        assert np.array_equal(rows, base), f"{name}: a bit changed"
        assert st_[:, STAT_CLUSTERS].sum() > 0


def test_results_do_not_depend_on_the_order_of_the_points(monkeypatch):
    """Many points over a large tree are walked along a Morton curve (``spatial_order``), few in their own
    order: the rows and counters of each point are the same either way, and come back in the points' order.
    (The tree here is small; the threshold is lowered so that its walks reorder.)"""
    calls = []

    def counted(points):
        calls.append(len(points))
        return spatial_order(points)

    monkeypatch.setattr(ho, "ORDER_TRIANGLES", 0)
    monkeypatch.setattr(ho, "spatial_order", counted)
    sph = sphere((0, 0, 2.0), 1.2, (48, 24))
    boxes = random_boxes(6, 48)
    scene = lb.Scene([GROUND, sph, boxes], [disk(16)])
    pts = np.vstack([ground_points(3000, 49), surface_points([sph, boxes], 2000, 50, 1e-4 * scene.size,
                                                             both_sides=True)])
    assert len(pts) >= 2 * ORDER_MIN
    setup = lb.ShadowSetup(scene)
    rows, stats = kernel_rows(setup, pts)
    assert stats[:, STAT_CLUSTERS].sum() > 0
    pieces = [kernel_rows(setup, p) for p in np.array_split(pts, -(-len(pts) // (ORDER_MIN - 1)))]
    assert np.array_equal(rows, np.vstack([r for r, _ in pieces]))
    assert np.array_equal(stats, np.vstack([s for _, s in pieces]))
    back = np.random.default_rng(51).permutation(len(pts))
    r2, s2 = kernel_rows(setup, pts[back])
    assert np.array_equal(r2, rows[back]) and np.array_equal(s2, stats[back])
    assert calls.count(len(pts)) == 2  # the two walks of every point were reordered


def test_spatial_order_is_a_permutation_along_the_points_box():
    rng = np.random.default_rng(52)
    assert spatial_order(rng.random((ORDER_MIN - 1, 3))) is None
    pts = rng.random((20000, 3))
    pts[:5, 0] = [np.nan, np.inf, -np.inf, 0.5, 0.5]  # non-finite coordinates still get a place
    pts[:, 2] = 1.0  # a flat set of points: one axis without extent
    order = spatial_order(pts)
    assert order.dtype == np.int64 and np.array_equal(np.sort(order), np.arange(len(pts)))
    # along the curve, neighbours are near: the mean step is far below that of the given (random) order
    finite = np.isfinite(pts[order]).all(axis=1)
    step = np.linalg.norm(np.diff(pts[order][finite], axis=0), axis=1).mean()
    assert step < 0.1 * np.linalg.norm(np.diff(pts[np.isfinite(pts).all(axis=1)], axis=0), axis=1).mean()


@pytest.mark.parametrize("pattern", ["grid", "jittered"])
def test_same_as_the_light_buffer_engine_except_ties(pattern):
    """Many points (no reference needed): the two engines agree on every pair that is not a tie."""
    scene, occluders = invariance_scene(pattern)
    pts = np.vstack([ground_points(6000, 48), surface_points(occluders, 6000, 49, 1e-4 * scene.size, both_sides=True),
                     box_points(3000, 50, (-3, -3, 0), (3, 3, 4))])
    clusters = lb.ShadowSetup(scene, engine="clusters")
    rows, stats = clusters.rows(pts)
    assert stats[:, STAT_CLUSTERS].sum() > 0
    other = lb.ShadowSetup(scene, engine="lightbuffer").rows(pts)[0]
    n_idx, l_idx = np.nonzero(rows_to_bool(rows, clusters.light.mask) != rows_to_bool(other, clusters.light.mask))
    assert tie_pairs(pts, clusters.light.luxel_positions(), clusters.tris_world, n_idx, l_idx,
                     tie_tolerance(scene)).all()


# ------------------------------------------------------------------ exact ties (grid-aligned geometry)
def aligned_tie_scene():
    """A 7 x 7-cell sheet at half the light's height whose rim, seen from the origin, projects exactly onto
    the outer luxel centres (binary fractions: nothing is rounded), so every outer luxel is on an edge."""
    light = lb.AreaLight.rectangle((0, 0, 10), (0, 0, 0), 2.0, 2.0, luxels=8)  # centres at +-0.125 ... +-0.875
    sheet = plane(center=(0, 0, 5), size=(0.875, 0.875), resolution=(7, 7))
    return lb.Scene([sheet], [light]), np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1e-3], [0.1, -0.05, 0.0]])


def test_exact_ties_are_only_ties():
    """Where every luxel is on an edge, the engines and the tree shapes may disagree, but only there."""
    scene, pts = aligned_tie_scene()
    res = check(scene, pts, "exact ties (aligned sheet)", penumbra=False)
    tol = tie_tolerance(scene)
    lux = res.setup.light.luxel_positions()
    for leaf_size, min_cluster in ((1, 2), (4, 8), (4, 10**9)):
        rows, _ = rows_with(res.setup, pts, leaf_size, min_cluster)
        n_idx, l_idx = np.nonzero(rows_to_bool(rows, res.setup.light.mask) != res.visible)
        assert tie_pairs(pts, lux, res.setup.tris_world, n_idx, l_idx, tol).all()


@pytest.mark.xfail(strict=True, raises=AssertionError,
                   reason="known, documented (docs/design.md §9): at exact ties the result depends on the tree "
                          "shape (min_cluster): the cluster fill counts a luxel on a cluster's outer boundary "
                          "half-open (one side excluded), the leaf scan conversion closed")
def test_exact_ties_do_not_depend_on_the_tree_shape():
    scene, pts = aligned_tie_scene()
    setup = lb.ShadowSetup(scene)
    filled, stats = setup.rows(pts[:1])
    assert stats[0, STAT_CLUSTERS] > 0
    unfilled, stats = rows_with(setup, pts[:1], 4, 10**9)
    assert stats[0, STAT_CLUSTERS] == 0
    assert np.array_equal(filled, unfilled)


# ------------------------------------------------------------------ 9. closed solids (back-face culling)
def random_boxes(n, seed, flip_every=0):
    """``n`` closed boxes (12 triangles each, outward; every ``flip_every``-th one wound inward) on the ground."""
    rng = np.random.default_rng(seed)
    parts = []
    for k in range(n):
        size = rng.uniform(0.3, 1.2, 3)
        centre = np.r_[rng.uniform(-3, 3, 2), size[2] / 2 + rng.uniform(0, 1.5)]
        b = box(centre, size, resolution=int(rng.integers(1, 3)))
        f = b.faces[:, ::-1] if flip_every and k % flip_every == 0 else b.faces
        parts.append((b.vertices, f))
    return merged(parts)


def test_topology_keeps_every_triangle_exactly_with_its_vertices_renumbered():
    """The build renumbers the welded vertices by first use (twice) and drops unused and degenerate ones: the
    kept triangles are still exactly the input ones (in leaf order), and every vertex left is used."""
    rng = np.random.default_rng(53)
    sph = sphere((0, 0, 2.0), 1.0, (40, 20))
    v = np.vstack([sph.vertices, rng.random((50, 3))])  # unused vertices
    perm = rng.permutation(len(v))
    inv = np.argsort(perm)
    f = inv[sph.faces][rng.permutation(sph.n_faces)]
    v = v[perm]
    f = np.vstack([f, [[f[0, 0], f[0, 0], f[0, 1]]]])  # and a degenerate triangle
    top = build_topology(v, f, 5.0, config.DEGENERATE_AREA)
    assert len(top.order) == len(f) - 1 and len(f) - 1 not in top.order
    assert np.array_equal(top.vert[top.corner], v[f][top.order])
    assert np.array_equal(np.unique(top.corner), np.arange(len(top.vert)))
    assert len(top.solid_box) == 1 and (top.solid == 0).all()  # still one closed surface


def test_cluster_boundaries_are_their_unmatched_edges_in_chains():
    """Each cluster's boundary is exactly the multiset of its triangles' directed edges whose reverse is not also
    one of them (counted naively here, on a closed sphere and a sheet with holes, both manifold), and the build
    orders it in chains: where every boundary vertex has one edge out, the edges break chain (an edge not
    starting where the one before ended) exactly once per boundary loop."""
    sheet = plane((0, 0, 2.5), (0.2, -0.1, 1), (4, 4), (30, 30))
    c = sheet.triangles().mean(axis=1)
    keep = (np.hypot(c[:, 0] + 1, c[:, 1] + 1) > 0.5) & (np.random.default_rng(5).random(len(c)) > 0.03)
    checked = 0
    for mesh in (sphere((0, 0, 2.0), 1.0, (48, 24)), lb.Mesh(sheet.vertices, sheet.faces[keep])):
        top = build_topology(mesh.vertices, mesh.faces, 5.0, config.DEGENERATE_AREA)
        for node in np.nonzero(top.cluster >= 0)[0]:
            k = top.cluster[node]
            tri = top.corner[top.span[node, 0]:top.span[node, 1]]
            half = {}
            for a, b in np.stack([tri, np.roll(tri, -1, axis=1)], axis=2).reshape(-1, 2).tolist():
                if half.get((b, a), 0) > 0:
                    half[(b, a)] -= 1
                else:
                    half[(a, b)] = half.get((a, b), 0) + 1
            naive = sorted(e for e, n in half.items() for _ in range(n))
            got = top.edges[top.edge_offsets[k]:top.edge_offsets[k + 1]]
            assert sorted(map(tuple, got.tolist())) == naive
            if len(got) == 0 or len(set(got[:, 0].tolist())) < len(got):
                continue
            nxt = dict(got.tolist())  # one edge out of every boundary vertex: follow the loops naively
            loops, seen = 0, set()
            for v in nxt:
                if v not in seen:
                    loops += 1
                    while v not in seen:
                        seen.add(v)
                        v = nxt[v]
            breaks = 1 + int(np.sum(got[1:, 0] != got[:-1, 1]))
            assert breaks == loops
            checked += 1
    assert checked > 100


def test_facing_test_is_never_wrong_and_passes_near_the_silhouette():
    """Whenever the facing test says a point is strictly in front of (behind) every triangle of a cluster, it is
    (each triangle's plane checked naively, with its own cross product); and it passes for clusters near a
    point's silhouette, where the bounding sphere's radius (the bound it used before) cannot."""
    rng = np.random.default_rng(17)
    meshes = [sphere((0, 0, 2.0), 1.0, (64, 32)), bump((0, 0, 0.5), (3.0, 3.0), 0.6, (40, 40)),
              torus((2, 0, 1), 0.8, 0.3)]
    for mesh in meshes:
        top = build_topology(mesh.vertices, mesh.faces, 5.0, config.DEGENERATE_AREA)
        tol = ho.Tolerances(5.0, config.BOUND_SLACK, config.NEAR_PLANE, 0.0)
        nodes, cone = np.nonzero(top.cluster >= 0)[0], top.cone
        lo, hi = top.vert.min(axis=0), top.vert.max(axis=0)
        pts = np.vstack([rng.uniform(lo - 1.0, hi + 1.0, (300, 3)), rng.uniform(lo, hi, (100, 3))])
        said = by_radius = 0
        for node in nodes[rng.permutation(len(nodes))[:150]]:
            k = top.cluster[node]
            tri = top.vert[top.corner[top.span[node, 0]:top.span[node, 1]]]  # (m, 3, 3)
            normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
            for p in pts:
                side = ho._facing(cone, k, p[0], p[1], p[2], tol)
                if side == 0:
                    continue
                said += 1
                exact = np.einsum("ij,ij->i", normal, p - tri[:, 0])
                assert (side * exact > 0).all()
                v = p - cone[k, 5:8]
                along = v @ cone[k, :3]
                across = np.sqrt(max(0.0, v @ v - along * along))
                if abs(along * cone[k, 3] - side * across * cone[k, 4]) <= cone[k, 9]:
                    by_radius += 1  # |v| cos(θ ± α) within the radius: the radius bound would not have said
        assert said > 1000 and by_radius > 0


def test_solids_are_the_closed_consistently_wound_components():
    """A box is one solid; a box with a face missing, one triangle flipped, or doubled (every edge shared by four
    triangles) is none; a torus is one; an open bowl none."""
    def solids(mesh):
        setup = lb.ShadowSetup(lb.Scene([mesh], [disk()]), 0, engine="clusters")
        return setup.hierarchy.solid, len(setup.hierarchy.solid_box)

    b = box((0, 0, 1), (1, 2, 1), resolution=2)
    sol, n = solids(b)
    assert n == 1 and (sol == 0).all()
    sol, n = solids(merged([(b.vertices, b.faces), (b.vertices + [3, 0, 0], b.faces[:, ::-1])]))
    assert n == 2 and (sol >= 0).all()  # either winding is a solid
    sol, n = solids(lb.Mesh(b.vertices, b.faces[2:]))
    assert n == 0 and (sol < 0).all()
    f = b.faces.copy()
    f[5] = f[5, ::-1]
    assert solids(lb.Mesh(b.vertices, f))[1] == 0
    assert solids(merged([(b.vertices, b.faces), (b.vertices, b.faces)]))[1] == 0
    assert solids(torus((0, 0, 2), 1.2, 0.4, (24, 12)))[1] == 1
    sph = sphere((0, 0, 2.0), 1.5, (32, 16))
    assert solids(sph)[1] == 1
    assert solids(lb.Mesh(sph.vertices, sph.faces[sph.triangles().mean(axis=1)[:, 2] < 2.0]))[1] == 0


@pytest.mark.parametrize("pattern", ["grid", "jittered"])
def test_boxes_skip_their_back_faces_and_match_the_reference(pattern):
    """Closed boxes, some wound inward, receivers on the ground, on the boxes, between them and inside their
    bounding boxes: the same as the reference, and the same bits as with back-face culling switched off, with
    fewer triangles projected."""
    boxes = random_boxes(14, 21, flip_every=3)
    scene = lb.Scene([GROUND, boxes], [disk(pattern=pattern)])
    cand = np.vstack([ground_points(2000, 22, half=4), box_points(1000, 23, (-3.5, -3.5, 0), (3.5, 3.5, 3)),
                      surface_points([boxes], 2000, 24, 1e-4 * scene.size, both_sides=True)])
    pts = with_penumbra(scene, cand, 600)
    res = check(scene, pts, f"closed boxes, some wound inward ({pattern})", fills=False, penumbra=False)
    h = res.setup.hierarchy
    assert (h.solid[h.tri_index >= len(GROUND.faces)] >= 0).all()  # every box (the casters after the ground)
    rows, stats = kernel_rows(res.setup, pts, h._replace(solid=np.full_like(h.solid, -1),
                                                          cluster_solid=np.full_like(h.cluster_solid, -1)))
    assert np.array_equal(rows, res.rows)
    assert res.stats[:, STAT_SCANNED].sum() < 0.8 * stats[:, STAT_SCANNED].sum()


@pytest.mark.parametrize("pattern", ["grid", "jittered"])
def test_back_facing_clusters_of_closed_solids_are_skipped_whole(pattern):
    """Two spheres and a torus (closed and smooth): the walk skips whole the clusters that face away from a
    point outside their solid's box; the answer is the reference's, bit for bit the walk's without that skip,
    with fewer clusters filled, and the skip is in a point's explanation."""
    meshes = [sphere((0, 0, 2.0), 1.0, (48, 24)), torus((2.5, 0, 1.5), 0.8, 0.3, (48, 24)),
              sphere((-2.2, 1.0, 1.2), 0.7, (32, 16))]
    scene = lb.Scene([GROUND, *meshes], [disk(pattern=pattern)])
    cand = np.vstack([ground_points(3000, 31, half=4), surface_points(meshes, 1500, 32, 1e-4 * scene.size,
                                                                      both_sides=True)])
    pts = with_penumbra(scene, cand, 800)
    res = check(scene, pts, f"closed smooth solids ({pattern})")
    h = res.setup.hierarchy
    assert (h.cluster_solid >= 0).sum() > 100
    rows, stats = kernel_rows(res.setup, pts, h._replace(cluster_solid=np.full_like(h.cluster_solid, -1)))
    assert np.array_equal(rows, res.rows)
    assert res.stats[:, STAT_CLUSTERS].sum() < 0.8 * stats[:, STAT_CLUSTERS].sum()
    busiest = pts[np.argmax(res.stats[:, STAT_CLUSTERS])]
    assert (res.setup.explain(busiest).nodes[:, 1] == ho.NODE_BACK).any()


def _convex_and_concave_solids(seed):
    """Boxes, rotated tetrahedra and octahedra (convex), a cube with one corner pushed in and an L-shaped
    prism (closed but not convex), and one inward-oriented box (convex, faces reversed)."""
    rng = np.random.default_rng(seed)
    meshes, convex = [], []
    for k in range(12):
        c = (rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(0.6, 3.0))
        size = rng.uniform(0.3, 1.0, 3)
        meshes.append(box(c, tuple(size)))
        convex.append(True)
    for k in range(6):  # tetrahedra and octahedra, randomly rotated
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        if k % 2:
            v = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float)
            f = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
        else:
            v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
            f = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
        c = np.array([rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(1.0, 3.0)])
        v = v @ q.T * rng.uniform(0.3, 0.6) + c
        if np.dot(np.cross(v[f[0, 1]] - v[f[0, 0]], v[f[0, 2]] - v[f[0, 0]]), v[f[0]].mean(0) - c) < 0:
            f = f[:, ::-1]  # outward, whatever the rotation's handedness
        meshes.append(lb.Mesh(v, f))
        convex.append(True)
    dent = box((1.5, -1.5, 1.2), (1, 1, 1))
    v = dent.vertices.copy()
    corner = (v == v[np.argmax(v.sum(1))]).all(1)  # (every copy of it: the box's faces have their own)
    v[corner] -= 0.35 * (v[corner] - v.mean(0))  # one corner pushed in: a closed surface, not convex
    meshes.append(lb.Mesh(v, dent.faces))
    convex.append(False)
    a_, b_ = box((-1.5, 1.5, 1.0), (1.2, 0.4, 0.6)), box((-1.1, 1.1, 1.0), (0.4, 0.4, 0.6))
    ell = lb.Mesh(np.vstack([a_.vertices, b_.vertices]), np.vstack([a_.faces, b_.faces + len(a_.vertices)]))
    meshes.append(ell)  # two boxes sharing no vertex: two convex solids, not one L
    convex += [True]
    inward = box((0.0, 0.0, 2.2), (0.8, 0.5, 0.4))
    meshes.append(lb.Mesh(inward.vertices, inward.faces[:, ::-1]))
    convex.append(True)
    return meshes, convex


def test_convex_solids_are_projected_as_their_hull():
    """A convex closed solid seen from a point outside it is scan-converted as one polygon, the hull of its
    vertices' images, unless the point and the light lie beyond one of its faces: the answer is the
    reference's, bit for bit the walk's without the hulls, with fewer polygons scan-converted; closed solids
    that are not convex keep their triangles."""
    meshes, convex = _convex_and_concave_solids(41)
    scene = lb.Scene([GROUND, *meshes], [disk(center=(1, -2, 9), radius=2.0)])
    cand = np.vstack([ground_points(3000, 42, half=4), box_points(1500, 43, (-4, -4, 0.05), (4, 4, 4)),
                      surface_points(meshes, 1000, 44, 1e-4 * scene.size, both_sides=True)])
    pts = with_penumbra(scene, cand, 1200)
    res = check(scene, pts, "convex solids' hulls", fills=False, penumbra=False)
    h = res.setup.hierarchy
    is_convex = np.diff(h.hull_offsets) > 0
    # every mesh here is one solid or two (the "L"): convex exactly where expected
    first = np.cumsum([0] + [len(GROUND.faces)] + [len(m.faces) for m in meshes])
    for k, expect in enumerate(convex):
        mine = h.solid[(h.tri_index >= first[k + 1]) & (h.tri_index < first[k + 2])]
        assert (mine >= 0).all() and is_convex[np.unique(mine)].all() == expect, k
    # each convex solid lies on its hull_side of every one of its triangles' planes (the walk's separating test)
    for t in np.nonzero(h.solid >= 0)[0]:
        k = h.solid[t]
        if is_convex[k]:
            v = h.vert[h.hull_verts[h.hull_offsets[k]:h.hull_offsets[k + 1]]]
            assert h.hull_side[k] != 0 and (h.hull_side[k] * (v @ h.plane[t, :3] - h.plane[t, 3]) > -1e-9).all()
    no_hulls = h._replace(hull_offsets=np.zeros_like(h.hull_offsets))
    rows, stats = kernel_rows(res.setup, pts, no_hulls)
    assert np.array_equal(rows, res.rows)
    assert res.stats[:, STAT_SCANNED].sum() < 0.75 * stats[:, STAT_SCANNED].sum()
    # each convex solid sits in a subtree of its own, which the walk takes whole: without that the bits are the
    # same and more nodes are visited
    nodes = h.nodes.copy()
    opened = h._replace(nodes=nodes, links=nodes.view(np.int32))
    opened.links[:, LINK + 3] = -1
    rows, stats = kernel_rows(res.setup, pts, opened)
    assert np.array_equal(rows, res.rows)
    assert res.stats[:, STAT_NODES].sum() < 0.9 * stats[:, STAT_NODES].sum()


def test_each_convex_solid_is_a_subtree_of_its_own():
    """Random boxes given as one mesh with shuffled triangles: every box's triangles are one run of the leaf
    order and the span of one node, and a node is marked with a solid exactly when all its triangles are that
    solid's."""
    rng = np.random.default_rng(5)
    boxes = [box(rng.uniform(-5, 5, 3), rng.uniform(0.1, 0.8, 3)) for _ in range(300)]
    v = np.vstack([b.vertices for b in boxes])
    f = np.vstack([b.faces + len(b.vertices) * i for i, b in enumerate(boxes)])
    f = f[rng.permutation(len(f))]
    scene = lb.Scene([lb.Mesh(v, f)], [disk(center=(0, 0, 12), radius=1.0)])
    h = lb.ShadowSetup(scene, 0).hierarchy
    assert (np.diff(h.hull_offsets) > 0).sum() == 300
    spans = {(int(a), int(b)) for a, b in h.span}
    for s in range(300):
        at = np.nonzero(h.solid == s)[0]
        assert len(at) == 12 and at[-1] - at[0] == 11 and (int(at[0]), int(at[-1]) + 1) in spans, s
    marked = h.links[:, LINK + 3]
    for k in range(h.n_nodes):
        mine = np.unique(h.solid[h.span[k, 0]:h.span[k, 1]])
        assert marked[k] == (mine[0] if len(mine) == 1 else -1), k


def test_convex_solid_detection():
    """``_convex_solids`` on single meshes: a box and a tetrahedron qualify (their vertices listed once), a
    cube with a dent, a torus and a box of more vertices than ``HULL_MAX_VERTS`` do not."""
    from lightbuffer_viz.engine.hierarchy import HULL_MAX_VERTS

    def verdict(mesh):
        top = build_topology(mesh.vertices, mesh.faces, 10.0, 1e-9)
        assert (top.solid >= 0).all() and len(top.hull_offsets) == 2
        return sorted(top.hull_verts.tolist())

    assert verdict(box((0, 0, 0), (1, 2, 3))) == list(range(8))
    meshes, convex = _convex_and_concave_solids(7)
    assert len(verdict(meshes[13])) in (4, 6) and verdict(meshes[18]) == []
    assert verdict(torus((0, 0, 0), 1.0, 0.3, (8, 6))) == []
    n = HULL_MAX_VERTS // 2 + 1  # a prism over a regular n-gon: 2 n vertices, convex
    ang = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = np.c_[np.cos(ang), np.sin(ang)]
    v = np.vstack([np.c_[ring, np.zeros(n)], np.c_[ring, np.ones(n)], [[0, 0, 0], [0, 0, 1]]])
    f = [[i, (i + 1) % n, n + i] for i in range(n)] + [[(i + 1) % n, n + (i + 1) % n, n + i] for i in range(n)]
    f += [[2 * n, (i + 1) % n, i] for i in range(n)] + [[2 * n + 1, n + i, n + (i + 1) % n] for i in range(n)]
    assert verdict(lb.Mesh(v, np.array(f))) == []


def test_solid_reaching_the_light_plane_is_not_culled():
    """A closed room around the light: the luxels are inside the solid, so its back faces must be kept (the
    walls hide the light from points outside the room)."""
    room = box((0, 0, 3), (4, 4, 6))
    light = lb.AreaLight.disk((0.3, -0.2, 4.5), (0, 0, 0), 0.6, luxels=8)
    block = box((0.5, 0.5, 1.0), (1, 1, 1))
    scene = lb.Scene([lb.Mesh(room.vertices, room.faces[:, ::-1]), block], [light])
    pts = np.vstack([box_points(1500, 25, (-1.9, -1.9, 0.05), (1.9, 1.9, 5.9)),
                     box_points(500, 26, (-6, -6, -3), (6, 6, -0.5))])
    res = check(scene, pts, "solid around the light", fills=False, penumbra=False)
    h = res.setup.hierarchy
    assert (h.solid[np.isin(h.tri_index, np.arange(len(room.faces)))] < 0).all()
    assert (h.solid >= 0).any()  # the block inside is a solid the light is outside of
    outside = pts[:, 2] < 0
    assert not res.reference[outside].any()  # below the floor the light is hidden by the room itself


# ------------------------------------------------------------------ 8. random perturbations (hypothesis)
@st.composite
def perturbed_scene(draw):
    kind = draw(st.sampled_from(["sphere", "torus", "bump", "saddle", "arch"]))
    res = draw(st.integers(10, 20))
    seed = draw(st.integers(0, 2**31))
    jitter = draw(st.floats(0.0, 0.3))        # vertex displacement, in units of the typical edge length
    region = draw(st.booleans())              # reverse every face in a random half-space
    sparse = draw(st.floats(0.0, 0.03))       # ... and this fraction of faces at random
    pattern = draw(st.sampled_from(["grid", "jittered"]))
    g = draw(st.integers(4, 12))
    rng = np.random.default_rng(seed)
    mesh = {"sphere": lambda: sphere((0, 0, 2.0), 1.0, (2 * res, res)),
            "torus": lambda: torus((0, 0, 2.0), 1.2, 0.4, (2 * res, res)),
            "bump": lambda: bump((0, 0, 2.5), (3, 3), 0.8, (res, res)),
            "saddle": lambda: saddle((0, 0, 2.5), (3, 3), 0.6, (res, res)),
            "arch": lambda: arch((0, 0, 0.5), (3, 3), 1.5, (res, res))}[kind]()
    edge = 3.0 / res
    verts = mesh.vertices + rng.uniform(-1, 1, mesh.vertices.shape) * jitter * edge / 2
    faces = mesh.faces.copy()
    flip = rng.random(len(faces)) < sparse
    if region:
        n = rng.normal(size=3)
        flip |= (mesh.triangles().mean(axis=1) - [0, 0, 2]) @ n > rng.uniform(-0.5, 0.5)
    faces[flip] = faces[flip][:, ::-1]
    occluder = lb.Mesh(verts, faces)
    center = (rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(6, 9))
    light = lb.AreaLight.disk(center, (rng.uniform(-1, 1), rng.uniform(-1, 1), 0), rng.uniform(0.5, 2.0), luxels=g,
                              pattern=pattern, seed=seed)
    scene = lb.Scene([GROUND, occluder], [light])
    pts = np.vstack([ground_points(100, seed, half=4), box_points(40, seed + 1, (-2, -2, 0), (2, 2, 4)),
                     surface_points([occluder], 60, seed + 2, 1e-4 * scene.size, both_sides=True)])
    return scene, pts


@settings(max_examples=15, deadline=None)
@given(case=perturbed_scene())
def test_randomly_perturbed_tessellations_match_the_reference(case):
    scene, pts = case
    check(scene, pts, "perturbed tessellations (hypothesis)", penumbra=False)
