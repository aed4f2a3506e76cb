"""Renders of distant lights (docs/design.md §14): the render's occlusion against rays with no far end at the
pixels' points, the analytic sin(elevation) of parallel light, mixed finite and distant lights, the plan's
skips and hard path, the render view, and the refusals that remain."""

import dataclasses

import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz import AreaLight, Scene, config
from lightbuffer_viz.colour import light_rgb
from lightbuffer_viz.engine.adaptive import PASS_INTERPOLATED, PASS_ROW
from lightbuffer_viz.errors import EngineError, SceneError
from lightbuffer_viz.plan import make_plan
from lightbuffer_viz.render import RenderSettings, compare, render, shade_surface
from lightbuffer_viz.scene import load_scene
from lightbuffer_viz.scene.primitives import box, plane, sphere
from lightbuffer_viz.scene.scene import Camera, Material
from tests.naive import tie_pairs

SUN = 0.53  # degrees
TOWARD = np.array([0.5, -0.6, 0.9])  # toward the light: from above, in front of the camera, to the right


def camera(size=64, eye=(0.0, -9.0, 6.0), look_at=(0.0, 0.0, 0.8), fov=40.0):
    return Camera(eye=eye, look_at=look_at, up=(0, 0, 1), fov=fov, width=size, height=size)


def sun_scene(lights=None, size=64, angle=4.0, luxels=8, pattern="jittered"):
    """A sphere and a box on the ground under a distant light (or ``lights``), seen from the front."""
    meshes = [plane(size=(8, 8)), sphere(center=(0, 0, 1.6), radius=0.9, resolution=(16, 8)),
              box(center=(2.0, 1.0, 1.0), size=(0.6, 0.6, 2.0))]
    lights = lights or [AreaLight.distant(TOWARD, angle, luxels=luxels, pattern=pattern, seed=3, name="sun")]
    return Scene(meshes, lights, camera=camera(size), ambient=(0.0, 0.0, 0.0))


def full_plan(scene, settings):
    """The default plan, but every point gets occlusion work (none skipped)."""
    return make_plan(scene, settings, skip_unlit=False)


# ------------------------------------------------------------------ exactness
def test_sampling_1_equals_the_rays_with_no_far_end_at_every_pixel():
    """At S = 1 every pixel's occlusion is the engine's at the pixel's point, and that is the brute-force
    reference (rays along the luxels' directions, no far end) up to ties within the tie tolerance."""
    scene = sun_scene(angle=8.0)
    settings = RenderSettings(sampling=1)
    res = render(scene, settings, plan=full_plan(scene, settings))
    shaded = res.surface >= 0
    assert shaded.mean() > 0.5
    pts = res.points[shaded]
    setup = lb.ShadowSetup(scene)
    assert np.array_equal(res.occlusion[0][shaded], setup.occlusion(pts))
    assert np.all(res.passes[0][shaded] == PASS_ROW) and np.all(res.occlusion[0][~shaded] == 0)
    # against the reference: the luxels' rays from each pixel's point
    ref = setup.reference_visible(pts)
    ref_occ = 1.0 - ref.mean(axis=1)
    got = res.occlusion[0][shaded]
    differ = np.nonzero(np.abs(got - ref_occ) > 1e-12)[0]
    if len(differ):  # only ties may differ: a ray within the tie tolerance of a triangle's edge
        dirs = setup.light.luxel_directions()
        dirs = dirs / np.linalg.norm(dirs, axis=1)[:, None]
        n_idx, l_idx = np.nonzero(setup.visible(pts[differ]) != ref[differ])
        ends = pts[differ][n_idx] + 4 * scene.size * dirs[l_idx]
        k = np.arange(len(n_idx))
        ties = tie_pairs(pts[differ][n_idx], ends, setup.tris_world, k, k, config.TIE_TOLERANCE * scene.size)
        assert ties.all(), f"{int((~ties).sum())} (pixel, luxel) pairs differ from the rays away from any edge"
    assert len(differ) <= 0.002 * len(got)
    # the picture has all three states, on the ground and on the sphere
    assert (got == 0).any() and (got == 1).any() and ((got > 0) & (got < 1)).sum() > 40


def test_sampling_4_is_exact_where_computed_and_close_elsewhere():
    scene = sun_scene(size=96)
    exact = render(scene, RenderSettings(sampling=1))
    adaptive = render(scene, RenderSettings(sampling=4))
    done = adaptive.passes[0] != PASS_INTERPOLATED
    assert np.array_equal(adaptive.occlusion[0][done], exact.occlusion[0][done])
    m = compare(adaptive, exact)
    assert m["lit_umbra_swaps"] == 0 and m["state_differs_share"] < 0.01 and m["de2000_mean"] < 1.0
    assert adaptive.n_exact < 0.5 * exact.n_exact


# ------------------------------------------------------------------ shading
@pytest.mark.parametrize("elevation", [5.0, 30.0, 60.0, 90.0])
def test_a_plane_under_a_distant_light_has_radiance_proportional_to_sin_elevation(elevation):
    """Parallel light of irradiance power x colour: a lit diffuse plane's linear radiance is exactly
    ``power colour kd sin(e)`` at every pixel, whatever the pixel's distance (no fall-off)."""
    e, az = np.radians(elevation), np.radians(35.0)
    light = AreaLight.distant((np.cos(e) * np.cos(az), np.cos(e) * np.sin(az), np.sin(e)), SUN, luxels=4)
    light.color.update({"illuminant": "D65", "power": 2.5})
    kd = (0.6, 0.4, 0.2)
    scene = Scene([plane(size=(10, 10), material="m")], [light], materials={"m": Material("m", kd)},
                  camera=camera(48, eye=(0.0, -7.0, 5.0), look_at=(0, 0, 0)), ambient=(0.0, 0.0, 0.0))
    res = render(scene, RenderSettings(sampling=1))
    shaded = res.surface >= 0
    assert shaded.mean() > 0.5 and np.all(res.occlusion[0][shaded] == 0)
    want = light_rgb({"illuminant": "D65"}) * 2.5 * np.array(kd) * np.sin(e)  # D65: white within 3e-4
    np.testing.assert_allclose(res.linear[shaded], np.broadcast_to(want, (int(shaded.sum()), 3)), rtol=1e-12)


def test_shading_of_a_distant_light_is_phong_along_its_direction_with_no_plane_to_be_behind():
    """Diffuse and specular terms along the centre direction, at points on both sides of the placeholder
    centre's "plane" (a distant light has none), against Phong computed here."""
    s = np.array([0.3, 0.2, 0.9])
    s = s / np.linalg.norm(s)
    light = AreaLight.distant(s, 2.0, luxels=4)
    kd, ks, shin = np.array([0.5, 0.5, 0.5]), np.array([0.3, 0.2, 0.1]), 12.0
    scene = Scene([plane(size=(4, 4), material="m")], [light], materials={"m": Material("m", tuple(kd), tuple(ks),
                                                                                        shin)},
                  camera=camera(8, eye=(1.0, -3.0, 2.0), look_at=(0, 0, 0)), ambient=(0.0, 0.0, 0.0))
    pos = np.array([[[0.3, -0.2, 0.0], [1.0, 1.0, -50.0], [-2.0, 0.5, 40.0]]])
    nrm = np.broadcast_to(np.array([0.0, 0.0, 1.0]), pos.shape).copy()
    eye = np.array([1.0, -3.0, 60.0])
    occ = np.array([[[0.0, 0.25, 0.5]]])
    got = shade_surface(scene, pos, nrm, np.zeros((1, 3), np.int32), eye, occ)[0]
    for i, p in enumerate(pos[0]):
        v = (eye - p) / np.linalg.norm(eye - p)
        r = 2 * s[2] * np.array([0, 0, 1.0]) - s
        want = (1 - occ[0, 0, i]) * (kd * s[2] + ks * max(0.0, r @ v) ** shin)
        np.testing.assert_allclose(got[i], want, rtol=1e-12)
    # facing away from the light: nothing of it
    assert np.all(shade_surface(scene, pos, -nrm, np.zeros((1, 3), np.int32), -eye, np.zeros((1, 1, 3))) == 0)


# ------------------------------------------------------------------ mixed lights
def test_a_finite_and_a_distant_light_render_together_as_the_sum_of_each():
    disk = AreaLight.disk((-3, -2, 6), (0, 0, 0), 0.6, luxels=8, name="lamp")
    disk.color["power"] = 0.7
    sun = AreaLight.distant(TOWARD, 3.0, luxels=8, name="sun")
    both = sun_scene([disk, sun])
    settings = RenderSettings(sampling=4)
    res = render(both, settings)
    assert [lp.path for lp in res.plan.lights] == ["soft", "soft"]
    alone = [render(sun_scene([x]), settings) for x in (disk, sun)]
    for k in range(2):  # each light's occlusion is its own render's, bit for bit
        assert np.array_equal(res.occlusion[k], alone[k].occlusion[0])
        assert res.counters[k] == alone[k].counters[0]
    # shading adds the lights up (no ambient here)
    shaded = res.surface >= 0
    assert shaded.mean() > 0.5 and np.array_equal(res.linear[~shaded], alone[0].linear[~shaded])
    np.testing.assert_allclose(res.linear[shaded], (alone[0].linear + alone[1].linear)[shaded], rtol=1e-12,
                               atol=1e-15)
    assert res.light_names == ["lamp", "sun"]


def test_finite_lights_render_as_before_beside_a_distant_one():
    """The finite light's pixels are those of the scene without the distant light where the distant light
    sends nothing (its umbra and the points facing away from it)."""
    disk = AreaLight.disk((-3, -2, 6), (0, 0, 0), 0.6, luxels=8, name="lamp")
    sun = AreaLight.distant(TOWARD, 3.0, luxels=8, name="sun")
    res = render(sun_scene([disk, sun]), RenderSettings(sampling=1))
    only = render(sun_scene([disk]), RenderSettings(sampling=1))
    dark = (res.surface >= 0) & (res.occlusion[1] == 1.0)
    assert dark.sum() > 100
    assert np.array_equal(res.image[dark], only.image[dark])


# ------------------------------------------------------------------ the plan
def test_the_plan_skips_the_points_facing_away_from_a_distant_light():
    """Skipped points are exactly those whose normal (turned to the eye) faces away from the light's
    direction; skipping changes no pixel of the picture."""
    side = np.array([1.0, 0.3, 0.25])  # low in the sky: about a third of the sphere seen faces away
    scene = sun_scene([AreaLight.distant(side, 4.0, luxels=8, name="sun")], size=64)
    settings = RenderSettings(sampling=1)
    res = render(scene, settings)
    full = render(scene, settings, plan=full_plan(scene, settings))
    shaded = res.surface >= 0
    skipped = shaded & (res.passes[0] != PASS_ROW)
    assert res.counters[0]["skipped_unlit"] == int(skipped.sum()) > 20
    assert np.all(res.occlusion[0][skipped] == 1.0)
    assert np.array_equal(res.image, full.image)
    # on the sphere, against its analytic normal (the mesh's is faceted: away from the terminator)
    on_sphere = shaded & (res.surface == 1)
    n = res.points[on_sphere] - np.array([0, 0, 1.6])
    n /= np.linalg.norm(n, axis=1)[:, None]
    cos = n @ (side / np.linalg.norm(side))
    assert np.all(skipped[on_sphere][cos < -0.15]) and not np.any(skipped[on_sphere][cos > 0.15])
    assert not skipped[shaded & (res.surface == 0)].any()  # the ground faces the sun everywhere


def test_a_plane_seen_from_below_a_distant_light_above_is_all_skipped():
    light = AreaLight.distant((0.2, 0.1, 1.0), 4.0, luxels=8)
    scene = Scene([plane(size=(10, 10))], [light], camera=camera(32, eye=(0.0, -4.0, -5.0), look_at=(0, 0, 0)),
                  ambient=(0.05, 0.05, 0.05))
    res = render(scene, RenderSettings(sampling=2))
    shaded = res.surface >= 0
    assert shaded.mean() > 0.5
    assert res.counters[0]["skipped_unlit"] == int(shaded.sum()) and res.counters[0]["evaluations"] == 0
    np.testing.assert_allclose(res.linear[shaded], 0.05 * 0.8, rtol=1e-12)  # ambient x the default diffuse


def test_a_one_luxel_or_sub_pixel_distant_light_takes_the_hard_path_along_its_direction():
    """One luxel, or a sun smaller than a pixel: one ray along the centre direction per point (occlusion
    0 or 1), the reference's ray; a larger image sees the same sun soft."""
    for light, size in ((AreaLight.distant(TOWARD, 4.0, luxels=1, name="sun"), 64),
                        (AreaLight.distant(TOWARD, SUN, luxels=8, name="sun"), 24)):
        scene = sun_scene([light], size=size)
        settings = RenderSettings(sampling=1)
        plan = full_plan(scene, settings)
        assert plan.lights[0].path == "hard" and plan.lights[0].luxels == 1
        res = render(scene, settings, plan=plan)
        shaded = res.surface >= 0
        assert res.counters[0]["luxels"] == 1
        ray = lb.ShadowSetup(sun_scene([AreaLight.distant(TOWARD, SUN, luxels=1)], size=size))
        want = 1.0 - ray.reference_visible(res.points[shaded])[:, 0]
        got = res.occlusion[0][shaded]
        assert set(np.unique(got)) == {0.0, 1.0}
        assert np.mean(got != want) < 0.002
    big = sun_scene([AreaLight.distant(TOWARD, SUN, luxels=8)], size=400)
    assert make_plan(big, RenderSettings(), sample=50).lights[0].path == "soft"


def test_a_luxels_override_regrids_a_distant_light():
    res = render(sun_scene(), RenderSettings(sampling=4, luxels=4))
    assert res.counters[0]["luxels"] == AreaLight.distant(TOWARD, 4.0, luxels=4).n_luxels == 12


# ------------------------------------------------------------------ scene files and the CLI
SCENE = '''
[scene]
name = "sun"
ambient = [0.0, 0.0, 0.0]

[camera]
eye = [0, -9, 6]
look_at = [0, 0, 0.8]
up = [0, 0, 1]
fov = 40
width = 48
height = 48

[[meshes]]
primitive = "plane"
size = [8.0, 8.0]

[[meshes]]
primitive = "sphere"
radius = 0.9
resolution = [16, 8]
translate = [0, 0, 1.6]

[[lights]]
name = "sun"
shape = "distant"
direction = [0.5, -0.6, 0.9]
angular_diameter = 4.0
luxels = 8
color_temperature = 5800
power = 1.5
'''


def test_lbviz_render_of_a_distant_light_scene(tmp_path):
    from lightbuffer_viz.cli import main

    f = tmp_path / "sun.toml"
    f.write_text(SCENE)
    out = tmp_path / "sun.png"
    assert main(["render", str(f), "-o", str(out), "--sampling", "4"]) == 0
    data = np.load(tmp_path / "sun.npz")
    res = render(load_scene(f), RenderSettings(sampling=4))
    assert np.array_equal(data["image"], res.image) and np.array_equal(data["occlusion_0"], res.occlusion[0])
    assert out.stat().st_size > 0


@pytest.mark.parametrize("key,words", [
    ('attenuation = "inverse_square"', "no distance to fall off over"),
    ('spot_angle = 20', "no spot cone"),
    ('center = [0, 0, 9]', "a direction instead of a center"),
    ('aim = [0, 0, 0]', "a direction instead of a center"),
])
def test_scene_file_keys_a_distant_light_cannot_have_are_refused_with_why(tmp_path, key, words):
    f = tmp_path / "bad.toml"
    f.write_text(SCENE + key + "\n")
    with pytest.raises(SceneError) as e:
        load_scene(f)
    field = key.split(" ")[0]
    msg = str(e.value)
    assert f"lights[0].{field}" in msg and "shape = 'distant'" in msg and words in msg and str(f) in msg


def test_what_a_render_of_a_distant_light_still_refuses_is_named():
    scene = sun_scene()
    with pytest.raises(EngineError, match="light 0 'sun' is distant: renders of distant lights run on the clusters engine"):
        render(scene, RenderSettings(engine="lightbuffer"))
    spot = dataclasses.replace(scene.lights[0], attenuation="spot")
    with pytest.raises(SceneError, match=r"lights\[0\].attenuation.*must be 'none' for a distant light"):
        render(dataclasses.replace(scene, lights=[spot]))


# ------------------------------------------------------------------ the render view
def test_the_render_view_of_a_distant_light_draws_an_arrow_toward_it():
    pytest.importorskip("pyvista")
    from lightbuffer_viz.fields import scene_field
    from lightbuffer_viz.viz import render_view
    from lightbuffer_viz.viz.sampling import mesh_image
    from tests.text_layout import check_layout

    scene = sun_scene(size=48)
    res = render(scene, RenderSettings(sampling=4))
    field, _ = scene_field(scene, max_edge=scene.size / 24, refine=False)
    p = render_view.render_plotter(scene, res, field, window_size=(1000, 500))
    try:
        np.testing.assert_array_equal(mesh_image(p.renderers[0].actors["image"].mapper.dataset), res.image)
        pts = np.asarray(p.renderers[1].actors["light_0"].mapper.dataset.points)
        s = TOWARD / np.linalg.norm(TOWARD)
        along = (pts - scene.center) @ s
        across = np.linalg.norm((pts - scene.center) - along[:, None] * s, axis=1)
        # an arrow on the line from the scene's centre toward the light, beyond the scene's middle
        assert along.min() > 0.2 * scene.geometry_size and across.max() < 0.05 * scene.geometry_size
        title = p.renderers[1].actors["title"].GetText(2)
        assert "'sun' 52 luxels (distant, 4\N{DEGREE SIGN})" in title and "arrow toward it" in title
        # shadows on the ground are darker in the per-vertex shading too
        rgb = np.asarray(p.renderers[1].actors["receivers"].mapper.dataset.point_data["rgb"]).mean(axis=1)
        occ = np.asarray(field.point_data["occlusion_0"])
        ground = np.zeros(field.n_points, bool)
        faces = np.asarray(field.regular_faces)
        ground[faces[np.asarray(field.cell_data["mesh_id"]) == 0].ravel()] = True
        assert (ground & (occ == 1)).any() and (ground & (occ == 0)).any()
        assert rgb[ground & (occ == 1)].max() < rgb[ground & (occ == 0)].min()
        check_layout(p)
    finally:
        p.close()


def test_a_scaled_and_moved_scene_renders_the_same_shadows_of_a_distant_light():
    """A distant light's luxels are directions: scaling and moving the scene leaves it as it is, and the
    render's occlusion is the same picture (up to the odd tie)."""
    from lightbuffer_viz.scene.variants import scaled_scene

    scene = sun_scene(size=48)
    res = render(scene, RenderSettings(sampling=4))
    big = scaled_scene(scene, 1e3, (5e3, -2e3, 1e3))
    assert np.array_equal(big.lights[0].samples, scene.lights[0].samples)
    moved = render(big, RenderSettings(sampling=4))
    assert np.array_equal(moved.surface, res.surface)
    assert np.mean(moved.occlusion[0] != res.occlusion[0]) < 0.002
    assert (res.occlusion[0] == 1).any() and (res.occlusion[0] == 0).any()
