"""Occlusion fields on meshes: exact, mesh-adaptive, the PyVista accessor, exports."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz import config
from lightbuffer_viz.fields import export_field, occlusion_field
from lightbuffer_viz.fields import receiver_points


def smooth_reference(scene, field, light=0, method="clusters", pick=slice(None)):
    """The occlusion a field with ``terminator="smooth"`` stands for, computed apart from it: the engine's (or
    the brute-force reference's) visible luxels at the field's query points, less every luxel on or behind
    the tangent plane of the vertex normal there (the smooth surface hides what is behind it); at the
    vertices ``pick`` (default all)."""
    q = receiver_points(field)[pick]
    setup = lb.ShadowSetup(scene, light)
    vis = setup.reference_visible(q) if method == "reference" else setup.visible(q)
    if field.field_data["terminator"][0] == "smooth":  # on curved faces, with a normal
        n = np.asarray(field.point_data["Normals"])[pick]
        cut = (np.asarray(field.point_data["curved"])[pick] == 1) & (n != 0).any(axis=1)
        d = scene.lights[light].luxel_positions()[None, :, :] - q[cut, None, :]
        vis[cut] &= (d * n[cut, None, :]).sum(axis=2) > 0
    return setup.occlusion_from_visible(vis)

SCENE = Path(__file__).resolve().parent.parent / "data" / "scenes" / "sphere_on_plane.toml"


@pytest.fixture(scope="module")
def scene():
    return lb.load_scene(SCENE)


@pytest.fixture(scope="module")
def ground():
    import pyvista as pv

    return pv.Plane(i_size=8, j_size=8, i_resolution=120, j_resolution=120)


def test_field_is_the_engines_occlusion_at_the_offset_vertices(scene, ground):
    field = occlusion_field(ground, scene, refine=False)
    diag = float(np.linalg.norm(np.ptp(np.asarray(ground.points), axis=0)))  # the mesh's own size
    pts = np.asarray(ground.points) + config.RECEIVER_OFFSET * diag * np.asarray(field.point_data["Normals"])
    ref = lb.occlusion(scene, pts, method="reference")
    assert np.mean(field.point_data["occlusion"] == ref) > 0.999
    assert np.array_equal(field.point_data["state"], lb.occlusion_state(field.point_data["occlusion"]))
    assert field.field_data["lb_resolution"][0] == 64 and field.field_data["light_0_name"][0] == "key"


def test_adaptive_field_computes_few_vertices_and_matches_the_exact_one(scene, ground):
    exact = occlusion_field(ground, scene, refine=False)
    adaptive = occlusion_field(ground, scene, adaptive=True, compare=True, refine=False)
    n_exact = int(adaptive.field_data["light_0_exact_vertices"][0])
    assert n_exact == int(adaptive.point_data["exact_0"].sum()) and n_exact < 0.35 * adaptive.n_points
    diff = np.abs(adaptive.point_data["occlusion_0"] - exact.point_data["occlusion_0"])
    assert np.mean(adaptive.point_data["state_0"] != exact.point_data["state_0"]) < 0.001
    assert diff.max() == pytest.approx(adaptive.field_data["light_0_max_error"][0])
    assert np.all(diff[adaptive.point_data["exact_0"] == 1] == 0)  # exact where it says so


@pytest.mark.parametrize("suffix", [".vtp", ".npz", ".csv"])
def test_exports_round_trip(scene, ground, tmp_path, suffix):
    import pyvista as pv

    field = occlusion_field(ground, scene)
    path = tmp_path / f"f{suffix}"
    export_field(field, path)
    occ = np.asarray(field.point_data["occlusion_0"])
    if suffix == ".vtp":
        back = pv.read(path)
        assert np.array_equal(back.point_data["occlusion_0"], occ)
        assert np.array_equal(back.point_data["state_0"], field.point_data["state_0"])
    elif suffix == ".npz":
        data = np.load(path)
        assert np.array_equal(data["occlusion_0"], occ) and np.array_equal(data["points"], field.points)
    else:
        data = np.genfromtxt(path, delimiter=",", names=True)
        assert {"x", "y", "z", "occlusion_0", "state_0"} <= set(data.dtype.names)
        np.testing.assert_allclose(data["occlusion_0"], occ, rtol=1e-9, atol=1e-12)


def test_accessor_is_registered_by_entry_point_without_importing_the_package():
    code = ("import pyvista as pv, sys\n"
            "assert 'lightbuffer_viz' not in sys.modules\n"
            "from lightbuffer_viz.scene.loader import load_scene\n"
            f"scene = load_scene({str(SCENE)!r})\n"
            "f = pv.Plane(i_size=8, j_size=8, i_resolution=20, j_resolution=20).lightbuffer.occlusion(scene)\n"
            "print(sorted(k for k in f.point_data.keys() if k.startswith(('occ', 'state'))))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "['occlusion', 'occlusion_0', 'state', 'state_0']" in out.stdout


@pytest.mark.parametrize("path", sorted((Path(__file__).resolve().parent.parent / "data").glob("*/*.toml")),
                         ids=lambda p: p.stem)
def test_receiver_count_equals_the_subdivided_receivers(path):
    """Progress bars count receivers without subdividing: the count equals what subdivision makes."""
    from lightbuffer_viz.fields import receiver_count, receiver_meshes

    scene = lb.load_scene(path)
    b = scene.bounds(with_lights=False)
    for max_edge in (None, float(np.linalg.norm(b[1] - b[0])) / 60):
        assert receiver_count(scene, max_edge) == sum(m.n_vertices for _, m in receiver_meshes(scene, max_edge))


def test_accessor_inplace_adds_the_arrays_to_the_callers_mesh(scene):
    import pyvista as pv

    mesh = pv.Plane(i_size=8, j_size=8, i_resolution=30, j_resolution=30).triangulate()
    before = mesh.points.copy()
    field = mesh.lightbuffer.occlusion(scene, refine=False)
    out = mesh.lightbuffer.occlusion(scene, inplace=True)
    assert out is mesh and np.array_equal(mesh.points, before)
    for name in ("occlusion", "state", "occlusion_0", "state_0", "receiver_offset"):
        assert np.array_equal(mesh.point_data[name], field.point_data[name]), name
    assert mesh.field_data["lb_resolution"][0] == field.field_data["lb_resolution"][0]
    assert 0 < np.mean(mesh.point_data["occlusion"]) < 1
    # a dataset that is not a triangulated surface: refused by name, nothing added
    grid = pv.ImageData(dimensions=(4, 4, 4))
    with pytest.raises(lb.LbvizError, match="inplace: needs a triangulated surface"):
        grid.lightbuffer.occlusion(scene, inplace=True)
    assert "occlusion" not in grid.point_data
    # refinement makes a new surface: refused in place, by name, nothing added
    other = pv.Plane(i_size=8, j_size=8, i_resolution=4, j_resolution=4).triangulate()
    with pytest.raises(lb.LbvizError, match="inplace: refinement makes a new surface"):
        other.lightbuffer.occlusion(scene, inplace=True, refine=True)
    assert "occlusion" not in other.point_data
    refined = other.lightbuffer.occlusion(scene)  # the default: refined along the shadow, a new surface
    assert refined.n_points > other.n_points and refined.field_data["refine"][0] == 1


def test_accessor_casts_equals_building_the_scene_with_the_mesh(scene):
    """A ball held above the ground shadows it, and itself, only with casts=True; then exactly as if it were
    part of the scene (the scene field's values at the same receivers)."""
    import dataclasses

    import pyvista as pv

    ball = pv.Sphere(radius=0.6, center=(2.2, -1.6, 0.9), theta_resolution=24, phi_resolution=12)
    ground = pv.Plane(i_size=8, j_size=8, i_resolution=40, j_resolution=40).triangulate()
    without = ground.lightbuffer.occlusion(scene)
    with_ball = ground.lightbuffer.occlusion(dataclasses.replace(
        scene, meshes=list(scene.meshes) + [lb.Mesh(ball.points, ball.regular_faces, name="ball")]))
    own = ball.lightbuffer.occlusion(scene, casts=True)
    assert own.field_data["casts"][0] and not without.field_data["casts"][0]
    # the ball shadows the ground: more occlusion there than without it
    assert with_ball.point_data["occlusion"].sum() > without.point_data["occlusion"].sum()
    # and itself: on the flat triangles (no smooth surface hiding what is behind its tangent planes), its
    # far side is in umbra only when it is an occluder
    only_receives = ball.lightbuffer.occlusion(scene, terminator="none")
    faceted = ball.lightbuffer.occlusion(scene, casts=True, terminator="none")
    assert (faceted.point_data["state"] == 2).sum() > 0.3 * faceted.n_points
    assert (only_receives.point_data["state"] == 2).sum() == 0
    # casts=True equals the scene built with the ball in it, at the ball's receiver points
    built = dataclasses.replace(scene, meshes=list(scene.meshes) + [lb.Mesh(ball.points, ball.regular_faces,
                                                                           ball.point_normals, name="ball")])
    ref = smooth_reference(built, own)
    assert np.array_equal(own.point_data["occlusion"], ref)


def test_area_shares_sum_to_one_and_agree_across_subdivisions(scene):
    """Shares of area barely move when the receivers are subdivided 2x finer; shares of vertices would."""
    from lightbuffer_viz.fields import scene_field, state_area_shares

    coarse, _ = scene_field(scene, max_edge=0.2)
    fine, _ = scene_field(scene, max_edge=0.1)
    a, b = state_area_shares(coarse), state_area_shares(fine)
    assert np.isclose(a.sum(), 1.0) and np.isclose(b.sum(), 1.0)
    assert 0 < a[1] < 1 and 0 < a[2] < 1
    assert np.abs(a - b).max() < 0.01, (a, b)  # the stated tolerance: 1 % of the area
