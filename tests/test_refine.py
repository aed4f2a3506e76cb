"""Fields refined along the shadow (lightbuffer_viz.refine, docs/design.md §13) and the terminator treatment.

Every check compares against something independent: the brute-force reference, the geometry of the base
mesh, a fine uniform subdivision, a finely tessellated copy of the same smooth surface.
"""

from pathlib import Path

import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz.fields import occlusion_field, refinement_edges, scene_field, state_area_shares
from lightbuffer_viz.refine import Base, bisect, close_marks, edge_table, start_surface
from tests.test_fields import smooth_reference

DATA = Path(__file__).resolve().parent.parent / "data"
SCENES = ["paper_like", "sphere_on_plane", "airplane_on_plane", "lamp_in_room"]


@pytest.fixture(scope="module")
def fields():
    """The default refined field of every shipped scene (built once)."""
    out = {}
    for name in SCENES:
        scene = lb.load_scene(DATA / "scenes" / f"{name}.toml")
        out[name] = (scene, scene_field(scene)[0])
    return out


def face_edges(faces):
    """(3F, 2) directed edges of ``faces`` in their orientation."""
    return np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])


def _manifold_and_oriented(faces):
    d = face_edges(faces)
    return len(np.unique(d, axis=0)) == len(d)


def edge_lengths_and_ends(field):
    f = np.asarray(field.regular_faces)
    e = np.unique(np.sort(face_edges(f), axis=1), axis=0)
    p = np.asarray(field.points)
    return e, np.linalg.norm(p[e[:, 0]] - p[e[:, 1]], axis=1)


@pytest.mark.parametrize("name", SCENES)
def test_refined_field_is_the_exact_occlusion_at_its_vertices(fields, name):
    """Against the brute-force reference at a random subset of the vertices (new ones included)."""
    scene, field = fields[name]
    start = int(field.field_data["start_vertices"][0])
    assert field.n_points > start and int(field.field_data["refine_passes"][0]) > 0
    rng = np.random.default_rng(3)
    pick = np.concatenate([rng.choice(start, 150, replace=False),
                           start + rng.choice(field.n_points - start, 250, replace=False)])
    for k in range(len(scene.lights)):
        ref = smooth_reference(scene, field, k, "reference", pick)
        occ = np.asarray(field.point_data[f"occlusion_{k}"])[pick]
        assert np.mean(occ == ref) >= 0.995, (name, k)
        assert np.abs(occ - ref).max() <= 1.0 / scene.lights[k].n_luxels + 1e-12  # a tie at most


@pytest.mark.parametrize("name", SCENES)
def test_refined_mesh_is_conforming_oriented_and_covers_the_receivers(fields, name):
    """No T-junctions: every directed edge appears once, and each edge with one face lies on the boundary of
    a receiving mesh as given; orientation and total area are those of the receivers."""
    scene, field = fields[name]
    f = np.asarray(field.regular_faces)
    mesh_id = np.asarray(field.cell_data["mesh_id"])
    clean = [k for k in scene.receivers() if _manifold_and_oriented(scene.meshes[k].faces)]
    directed = face_edges(f[np.isin(mesh_id, clean)])  # (the airplane has one edge with three faces)
    assert len(np.unique(directed, axis=0)) == len(directed)  # consistently oriented, no edge used twice a way
    und, count = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    assert count.max() <= 2
    boundary = und[count == 1]
    # a T-junction leaves a long edge with one face on one side and two half edges on the other: all three
    # would be single edges inside the surface. On flat receivers, single edges lie on the base boundary.
    p = np.asarray(field.points)
    for k in clean:
        m = scene.meshes[k]
        if m.has_patches:
            continue
        bf = np.concatenate([m.faces[:, [0, 1]], m.faces[:, [1, 2]], m.faces[:, [2, 0]]])
        bu, bc = np.unique(np.sort(bf, axis=1), axis=0, return_counts=True)
        seg = m.vertices[bu[bc == 1]]  # the base's boundary segments (B, 2, 3)
        on_k = np.zeros(len(p), bool)
        on_k[f[mesh_id == k].ravel()] = True
        mine = boundary[on_k[boundary[:, 0]] & on_k[boundary[:, 1]]]
        mid = 0.5 * (p[mine[:, 0]] + p[mine[:, 1]])
        if len(seg) == 0:
            assert len(mine) == 0
            continue
        a, b = seg[:, 0], seg[:, 1]
        t = np.clip(np.einsum("nbk,bk->nb", mid[:, None] - a[None], b - a) / ((b - a) ** 2).sum(1), 0, 1)
        proj = a[None] + t[..., None] * (b - a)[None]                       # (n, B, 3)
        dist = np.linalg.norm(mid[:, None, :] - proj, axis=2).min(axis=1)
        assert dist.max() <= 1e-9 * scene.size, (name, m.name)
        # area and orientation kept: the refined faces of mesh k cover it exactly, normals on the same side
        fk = f[mesh_id == k]
        cross = np.cross(p[fk[:, 1]] - p[fk[:, 0]], p[fk[:, 2]] - p[fk[:, 0]])
        assert 0.5 * np.linalg.norm(cross, axis=1).sum() == pytest.approx(m.face_areas().sum(), rel=1e-9)
        n = np.asarray(field.point_data["Normals"])[fk[:, 0]]
        assert np.all((cross * n).sum(1) > 0)


@pytest.mark.parametrize("name", SCENES)
def test_no_edge_changing_state_is_longer_than_the_minimum_edge(fields, name):
    """Refinement stopped because it was done: every edge whose ends differ in state (lit to umbra above
    all), or in occlusion by more than the tolerance, is at most the minimum edge of its mesh and light."""
    scene, field = fields[name]
    assert field.field_data["refine_stopped"][0] == "no"
    e, length = edge_lengths_and_ends(field)
    f = np.asarray(field.regular_faces)
    vmesh = np.zeros(field.n_points, np.int64)
    vmesh[f.ravel()] = np.repeat(np.asarray(field.cell_data["mesh_id"]), 3)
    ks = scene.receivers()
    tol = float(field.field_data["tolerance"][0])
    for li in range(len(scene.lights)):
        per_mesh = np.asarray(field.field_data[f"min_edge_{li}"])
        shortest = per_mesh[np.searchsorted(ks, vmesh[e[:, 0]])]
        s = np.asarray(field.point_data[f"state_{li}"])
        o = np.asarray(field.point_data[f"occlusion_{li}"])
        lit_umbra = ((s[e[:, 0]] == 0) & (s[e[:, 1]] == 2)) | ((s[e[:, 0]] == 2) & (s[e[:, 1]] == 0))
        changes = (s[e[:, 0]] != s[e[:, 1]]) | (np.abs(o[e[:, 0]] - o[e[:, 1]]) > tol)
        assert np.all(length[lit_umbra] <= shortest[lit_umbra] * (1 + 1e-12)), (name, li)
        assert np.all(length[changes] <= shortest[changes] * (1 + 1e-12)), (name, li)
        assert lit_umbra.sum() + changes.sum() > 0  # the scenes do have shadows to follow


@pytest.mark.parametrize("name", ["paper_like", "sphere_on_plane"])
def test_refinement_uses_fewer_vertices_and_keeps_the_area_shares(fields, name):
    """Fewer vertices than the uniform default (mesh diagonal / 300), shares of area within 0.3 % of a
    uniform subdivision finer than that default."""
    scene, field = fields[name]
    b = scene.bounds(with_lights=False)
    diag = float(np.linalg.norm(b[1] - b[0]))
    uniform, _ = scene_field(scene, max_edge=diag / 300, refine=False)
    assert field.n_points < 0.5 * uniform.n_points
    fine, _ = scene_field(scene, max_edge=diag / 500, refine=False)
    for k in range(len(scene.lights)):
        a, ref = state_area_shares(field, k), state_area_shares(fine, k)
        assert a.sum() == pytest.approx(1.0)
        assert np.abs(a - ref).max() < 0.003, (k, a, ref)


def test_bisection_keeps_triangle_shapes_however_deep():
    """Newest-vertex bisection of right isosceles triangles makes only right isosceles triangles, however
    often a region is refined (the quality guarantee), and stays conforming."""
    grid = lb.Mesh(*_plane(4), name="plane")
    base = Base.from_meshes([grid], [0.0])
    s = start_surface(base, [grid])
    target = np.array([0.3, 0.1, 0.0])
    for _ in range(14):
        edges, fe = edge_table(s.faces, s.n_vertices)
        mid = 0.5 * (s.vertices[edges[:, 0]] + s.vertices[edges[:, 1]])
        length = np.linalg.norm(s.vertices[edges[:, 0]] - s.vertices[edges[:, 1]], axis=1)
        marked = np.linalg.norm(mid - target, axis=1) < 2 * length  # toward a point, as at a shadow's corner
        close_marks(fe, marked)
        s = bisect(base, s, edges, fe, marked)
    p = s.vertices[s.faces]
    sides = np.sort(np.stack([np.linalg.norm(p[:, (k + 1) % 3] - p[:, k], axis=1) for k in range(3)], 1), 1)
    np.testing.assert_allclose(sides[:, 0], sides[:, 1], rtol=1e-9)             # two equal legs
    np.testing.assert_allclose(sides[:, 2], np.sqrt(2) * sides[:, 0], rtol=1e-9)  # and the hypotenuse
    assert sides[:, 2].min() < 0.01 * sides[:, 2].max()                           # and it did refine deep
    directed = face_edges(s.faces)
    assert len(np.unique(directed, axis=0)) == len(directed)


def _plane(n):
    """A flat square [-1, 1]^2 of 2 n^2 right isosceles triangles, counter-clockwise (normal +z)."""
    x = np.linspace(-1, 1, n + 1)
    xx, yy = np.meshgrid(x, x)
    v = np.column_stack([xx.ravel(), yy.ravel(), np.zeros(xx.size)])
    idx = np.arange(v.shape[0]).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    return v, np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])


def test_new_vertices_on_patches_lie_on_the_true_surface_with_its_normals():
    from lightbuffer_viz.scene.patches import patch_normals, patch_points

    scene = lb.load_scene(DATA / "scenes" / "paper_like.toml")
    dome = next(m for m in scene.meshes if m.name == "dome")
    base = Base.from_meshes([dome], [0.0])
    s = start_surface(base, [dome])
    for on_surface in (True, False):
        edges, fe = edge_table(s.faces, s.n_vertices)
        marked = np.ones(len(edges), bool)
        t = bisect(base, s, edges, fe, marked, on_surface)
        new = np.arange(s.n_vertices, t.n_vertices)
        patch = np.zeros(len(new), np.int64)
        np.testing.assert_allclose(t.normals[new], patch_normals(dome, t.uv[new], patch), atol=1e-12)
        on = patch_points(dome, t.uv[new], patch)
        if on_surface:
            np.testing.assert_allclose(t.vertices[new], on, atol=1e-12)
        else:  # on the flat triangles: the edge midpoints, off the surface where it bends
            a, b = edges[marked, 0], edges[marked, 1]
            np.testing.assert_allclose(t.vertices[new], 0.5 * (s.vertices[a] + s.vertices[b]), atol=1e-15)
            assert np.abs(t.vertices[new] - on).max() > 1e-4


def test_default_edges_follow_the_light_and_the_receiver_not_the_scene():
    """The minimum edge is a quarter of the typical penumbra width: proportional to the light's size; a far
    object added to the scene changes neither edge of a receiver."""
    import dataclasses

    scene = lb.load_scene(DATA / "scenes" / "paper_like.toml")
    ground = scene.meshes[0].vertices
    start, shortest = refinement_edges(scene, ground)
    radii = np.array([light.radius for light in scene.lights])
    np.testing.assert_allclose(shortest / shortest[0], radii / radii[0], rtol=0.05)  # same distance, same mask
    from lightbuffer_viz.scene.primitives import box

    far = dataclasses.replace(scene, meshes=scene.meshes + [box(center=(1e5, 0, 0), size=(1, 1, 1))])
    assert refinement_edges(far, ground) == (start, pytest.approx(shortest))
    assert start == pytest.approx(np.linalg.norm(np.ptp(ground, axis=0)) / 100)


# ------------------------------------------------------------------ the shadow terminator
def _spots(field, on, ref, gap):
    """Vertices of ``on`` in shadow where the fine reference is lit and farther than ``gap`` from any
    vertex the reference shadows: the faceted self-shadow spots (not a shifted terminator)."""
    from scipy.spatial import cKDTree

    p = np.asarray(field.points)[on]
    occ = np.asarray(field.point_data["occlusion_0"])[on]
    bad = (occ > 0) & (ref == 0)
    if not bad.any():
        return 0
    dist = cKDTree(p[ref > 0]).query(p[bad])[0] if (ref > 0).any() else np.full(bad.sum(), np.inf)
    return int((dist > gap).sum())


def _smooth_surface_occlusion(scene, light, points, normals):
    """The occlusion on a smooth surface, from a fine tessellation of it in ``scene``: luxels the engine sees
    from ``points`` (on the true surface, a hair above) that are also in front of the true tangent plane
    (``normals``); nothing behind the tangent plane of a smooth surface is seen."""
    setup = lb.ShadowSetup(scene, light)
    d = scene.lights[light].luxel_positions()[None, :, :] - points[:, None, :]
    return setup.occlusion_from_visible(setup.visible(points) & ((d * normals[:, None, :]).sum(axis=2) > 0))


def test_terminator_treatment_removes_the_domes_spots():
    """The paper-like dome, a B-spline patch: faceted self-shadow spots, farther from the true surface's own
    shadow than the tessellation's deviation from it (its flatness tolerance), with terminator="none"; none
    with "smooth"; and 3x closer to the smooth surface (a 1e-4 tessellation, 85x the triangles)."""
    import dataclasses

    from lightbuffer_viz.scene.patches import DEFAULT_TOLERANCE, net_size, patch_mesh

    scene = lb.load_scene(DATA / "scenes" / "paper_like.toml")
    k = next(i for i, m in enumerate(scene.meshes) if m.name == "dome")
    dome = scene.meshes[k]
    fine_dome = patch_mesh(dome.patch_nets[0], tolerance=1e-4, name="dome")
    assert fine_dome.n_faces > 20 * dome.n_faces
    fine = dataclasses.replace(scene, meshes=[fine_dome if i == k else m for i, m in enumerate(scene.meshes)])
    err, spots = {}, {}
    for term in ("smooth", "none"):
        field = occlusion_field(dome, scene, refine=False, max_edge=0.03, terminator=term)
        if term == "smooth":  # the same (u, v) points for both: the true surface, a hair above
            n = np.asarray(field.point_data["Normals"])  # the patch's exact normals
            ref = _smooth_surface_occlusion(fine, 0, np.asarray(field.points) + 2e-4 * n, n)
        on = np.ones(field.n_points, bool)
        spots[term] = _spots(field, on, ref, DEFAULT_TOLERANCE * net_size(dome.patch_nets[0]))
        err[term] = np.abs(np.asarray(field.point_data["occlusion_0"]) - ref).mean()
    assert spots["none"] >= 10 and spots["smooth"] == 0, spots
    assert err["smooth"] < err["none"] / 3, err


def test_terminator_treatment_on_a_coarse_mesh_with_vertex_normals():
    """A 12 x 6 sphere with smooth normals (Hanika's shift): spots with "none", none with "smooth", and 5x
    closer to the true sphere's occlusion (a 600 x 300 tessellation, points on the true sphere)."""
    import pyvista as pv

    scene = lb.load_scene(DATA / "scenes" / "sphere_on_plane.toml")
    centre = np.array([0.0, 0.0, 1.5])
    coarse = pv.Sphere(radius=1.0, center=centre, theta_resolution=12, phi_resolution=7)
    ball = lb.Mesh(coarse.points, coarse.regular_faces, coarse.point_normals, name="sphere")
    fine_pv = pv.Sphere(radius=1.0, center=centre, theta_resolution=600, phi_resolution=300)
    fine = lb.Mesh(fine_pv.points, fine_pv.regular_faces, name="sphere")
    import dataclasses

    k = next(i for i, m in enumerate(scene.meshes) if m.name == "sphere")
    with_coarse = dataclasses.replace(scene, meshes=[ball if i == k else m for i, m in enumerate(scene.meshes)])
    with_fine = dataclasses.replace(scene, meshes=[fine if i == k else m for i, m in enumerate(scene.meshes)])
    err, spots = {}, {}
    for term in ("smooth", "none"):
        field = occlusion_field(ball, with_coarse, refine=False, max_edge=0.05, terminator=term)
        if term == "smooth":
            d = np.asarray(field.points) - centre
            n = d / np.linalg.norm(d, axis=1)[:, None]  # the true sphere's normals
            ref = _smooth_surface_occlusion(with_fine, 0, centre + n * (1 + 3e-5), n)
        spots[term] = _spots(field, np.ones(field.n_points, bool), ref, 0.1)
        err[term] = np.abs(np.asarray(field.point_data["occlusion_0"]) - ref).mean()
    assert spots["none"] >= 50 and 5 * spots["smooth"] <= spots["none"], spots
    assert err["smooth"] < 0.2 * err["none"], err


@pytest.mark.parametrize("refine", [False, True])
def test_terminator_treatment_changes_nothing_on_flat_geometry(refine):
    """The shipped sphere-on-plane ground and the lamp's room: flat faces are evaluated as given."""
    for name in ("sphere_on_plane", "lamp_in_room"):
        scene = lb.load_scene(DATA / "scenes" / f"{name}.toml")
        flat = [m for m in scene.meshes if m.receives_shadows and m.name in ("ground", "floor", "walls", "room")]
        assert flat, name
        for m in flat:
            a = occlusion_field(m, scene, refine=refine, terminator="smooth")
            b = occlusion_field(m, scene, refine=refine, terminator="none")
            assert not np.asarray(a.point_data["curved"]).any()
            assert np.array_equal(a.points, b.points)
            assert np.array_equal(a.point_data["query_points"], b.point_data["query_points"])
            for k in range(len(scene.lights)):
                assert np.array_equal(a.point_data[f"occlusion_{k}"], b.point_data[f"occlusion_{k}"])


def test_render_terminator_treatment_removes_self_shadow_spots_on_a_coarse_sphere():
    """Rendered pixels of a 12 x 6 sphere whose true normal faces every luxel (by a margin) can only be
    shadowed by the flat triangles themselves (nothing else is above them): many with terminator="none",
    a fifth of them at most with Hanika's shift (the default; what remains lies along the silhouette, where
    the interpolated normal is flipped toward the eye, docs/design.md §13); every pixel off the sphere is
    unchanged."""
    import dataclasses

    from lightbuffer_viz.render import RenderSettings, render

    scene = lb.load_scene(DATA / "scenes" / "sphere_on_plane.toml")
    k = next(i for i, m in enumerate(scene.meshes) if m.name == "sphere")
    from lightbuffer_viz.scene.primitives import sphere

    coarse = sphere(center=(0.0, 0.0, 1.5), radius=1.0, resolution=(12, 6), name="sphere")
    scene = dataclasses.replace(scene, meshes=[coarse if i == k else m for i, m in enumerate(scene.meshes)],
                                camera=dataclasses.replace(scene.camera, width=256, height=256))
    lux = scene.lights[0].luxel_positions()
    spots, results = {}, {}
    for term in ("none", "smooth"):
        r = render(scene, RenderSettings(sampling=1, terminator=term))
        on = r.surface == k
        p = r.points[on]
        n = (p - [0.0, 0.0, 1.5]) / np.linalg.norm(p - [0.0, 0.0, 1.5], axis=1)[:, None]
        d = lux[None] - p[:, None]
        facing = ((d * n[:, None]).sum(2) > 0.02 * np.linalg.norm(d, axis=2)).all(axis=1)
        spots[term] = int((facing & (r.occlusion[0][on] > 0)).sum())
        results[term] = r
    assert spots["none"] >= 50 and 5 * spots["smooth"] <= spots["none"], spots
    off = results["none"].surface != k
    assert np.array_equal(results["none"].occlusion[0][off], results["smooth"].occlusion[0][off])
