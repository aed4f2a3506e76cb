"""Distant area lights (docs/design.md §14): the cluster engine against rays with no far end, the limit of
far finite disks, the penumbra of a vertical edge, scene files and the refusals of what is not built (the
light-buffer engine: tests/test_lightbuffer_distant.py)."""

import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz import AreaLight, Scene, config
from lightbuffer_viz.engine.bits import rows_to_bool
from lightbuffer_viz.engine.reference import reference_visibility
from lightbuffer_viz.errors import EngineError, SceneError
from lightbuffer_viz.render import RenderSettings, render
from lightbuffer_viz.scene import load_scene
from lightbuffer_viz.scene.mesh import Mesh
from lightbuffer_viz.scene.writer import light_table
from tests import tie_log
from tests.naive import ray_ties

SUN = 0.53  # degrees


def random_scene(seed, direction, angle, luxels=8, pattern="grid", n_tri=40):
    """Random triangles over [-3, 3]^2 x [0.5, 2.5] lit by a distant light."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform([-3, -3, 0.5], [3, 3, 2.5], (n_tri, 1, 3))
    tri = centres + rng.normal(0, 0.6, (n_tri, 3, 3))
    mesh = Mesh(tri.reshape(-1, 3), np.arange(3 * n_tri).reshape(-1, 3), name="tris")
    light = AreaLight.distant(direction, angle, luxels=luxels, pattern=pattern, seed=seed)
    return Scene(meshes=[mesh], lights=[light])


def random_direction(rng):
    d = rng.normal(size=3)
    d[2] = abs(d[2]) + 0.2  # from above, at any azimuth
    return d


def check_exact(scene, points, name):
    setup = lb.ShadowSetup(scene)
    rows, _ = setup.rows(points)
    fast = rows_to_bool(rows, setup.light.mask)
    ref = setup.reference_visible(points)
    n_idx, l_idx = np.nonzero(fast != ref)
    ties = ray_ties(points, setup.light.luxel_directions(), setup.tris_world, n_idx, l_idx,
                    config.TIE_TOLERANCE * scene.size, 4 * scene.size)
    tie_log.record(f"distant: {name}", fast.size, len(n_idx), int(ties.sum()))
    assert ties.all(), f"{name}: {int((~ties).sum())} (point, luxel) pairs differ from the rays away from any edge"
    return fast, ref


# ------------------------------------------------------------------ exactness
@pytest.mark.parametrize("pattern", ["grid", "jittered"])
@pytest.mark.parametrize("angle", [SUN, 4.0, 20.0])
def test_every_pair_of_random_scenes_equals_the_rays(angle, pattern):
    rng = np.random.default_rng(int(angle * 100) + len(pattern))
    partial = 0
    for seed in range(3):
        scene = random_scene(seed, random_direction(rng), angle, luxels=8 if seed else 16, pattern=pattern)
        # points below, among and above the triangles (some beyond the frame's plane d = 0 see everything)
        points = rng.uniform([-4, -4, -0.5], [4, 4, 3.0], (400, 3))
        fast, ref = check_exact(scene, points, f"{angle} deg {pattern} seed {seed}")
        assert (~ref).any() and ref.any()
        vis = ref.mean(axis=1)
        partial += int(((vis > 0) & (vis < 1)).sum())
    assert partial > 0, "no point in a penumbra: the test would not see a luxel wrong"


def test_the_ray_reference_equals_segments_to_the_virtual_luxels_on_the_frame_plane():
    """Design §14: the ray from p along τ and the segment from p to (a_p, b_p) + d_p τ on d = 0 cross the same
    triangles, because nothing lies beyond d = 0."""
    rng = np.random.default_rng(7)
    scene = random_scene(3, random_direction(rng), 6.0, luxels=8, pattern="jittered")
    setup = lb.ShadowSetup(scene)
    points = rng.uniform([-4, -4, -0.5], [4, 4, 2.0], (200, 3))
    ref = setup.reference_visible(points)
    f, lt = setup.frame, setup.light
    assert ((setup.tris_world.reshape(-1, 3) - f.center) @ f.w).min() > 0  # every caster beyond the frame's plane
    tau = lt.luxel_offsets()
    seg = np.empty_like(ref)
    for n, p in enumerate(points):
        d = (p - f.center) @ f.w
        ends = p + d * (tau[:, :1] * f.u + tau[:, 1:] * f.v - f.w)  # on d = 0
        assert np.allclose((ends - f.center) @ f.w, 0.0, atol=1e-9 * scene.size)
        reference_visibility(p[None], ends, setup.tris_world, f.center - 1e-3 * scene.size * f.w, f.w, seg[n:n + 1])
    both = (points - f.center) @ f.w > 0
    assert np.array_equal(seg[both], ref[both])
    assert (~ref[both]).any() and ref[both].any()


def test_points_beyond_every_caster_see_the_whole_light():
    scene = random_scene(1, (0.2, 0.1, 1.0), SUN)
    pts = np.array([[0.0, 0.0, 50.0], [2.0, -1.0, 1e4]])
    assert np.all(lb.ShadowSetup(scene).occlusion(pts) == 0.0)


# ------------------------------------------------------------------ the limit of far finite disks
def test_far_finite_disks_converge_to_the_distant_light():
    rng = np.random.default_rng(11)
    direction = np.array([0.3, -0.4, 1.0])
    s = direction / np.linalg.norm(direction)
    angle = 8.0
    scene = random_scene(5, direction, angle, luxels=8)
    points = rng.uniform([-4, -4, 0.0], [4, 4, 1.5], (500, 3))
    distant = lb.ShadowSetup(scene).visible(points)
    centre, size = scene.center, scene.size
    diffs = []
    for R in (5.0, 50.0, 500.0, 5e4, 5e6):
        disk = AreaLight.disk(centre + R * s, centre, R * np.tan(np.radians(angle / 2)), luxels=8)
        finite = Scene(meshes=scene.meshes, lights=[disk])
        assert np.array_equal(disk.mask, scene.lights[0].mask)
        differ = lb.ShadowSetup(finite).visible(points) != distant
        diffs.append(int(differ.sum()))
    assert diffs[0] > 0, "the nearest disk should differ from the distant light (else the test tests nothing)"
    assert all(a >= b for a, b in zip(diffs, diffs[1:])), diffs
    # what still differs at the farthest disk is a tie: within the finite luxel's direction error
    # (|c - p| / R) times the distance to the occluder (< 4 scene sizes) of an edge
    n_idx, l_idx = np.nonzero(differ)
    tol = 4 * size * size / R
    ties = ray_ties(points, scene.lights[0].luxel_directions(), lb.ShadowSetup(scene).tris_world, n_idx, l_idx,
                    tol, 4 * size)
    assert ties.all(), (diffs, int((~ties).sum()))
    print("differing pairs by R", diffs)


# ------------------------------------------------------------------ penumbra of a vertical edge
@pytest.mark.parametrize("angle,luxels", [(SUN, 16), (4.0, 16)])
def test_vertical_edge_penumbra_width_matches_design_formula(angle, luxels):
    """Design §14: across the shadow of a vertical edge, the penumbra on the ground is h tan(2α) / sin(elev)
    wide, h the height of the edge's point that casts there."""
    elev = np.radians(35.0)
    s = np.array([0.0, np.cos(elev), np.sin(elev)])  # the sun due +y; the shadow falls toward -y
    H = 10.0
    # a wall in the plane y = 0 from x = 0 to 8: its vertical edge x = 0 casts a line along -y
    wall = Mesh(np.array([[0, 0, 0], [8, 0, 0], [8, 0, H], [0, 0, H]], float), np.array([[0, 1, 2], [0, 2, 3]]),
                name="wall")
    scene = Scene(meshes=[wall], lights=[AreaLight.distant(s, angle, luxels=luxels)])
    h = 6.0  # the edge's point at this height casts onto the ground line y = -h / tan(elev)
    alpha = np.radians(angle / 2)
    expected = h * np.tan(2 * alpha) / np.sin(elev)
    step = expected / 400
    x = np.arange(-1.5 * expected, 1.5 * expected, step)
    pts = np.c_[x, np.full_like(x, -h / np.tan(elev)), np.zeros_like(x)]
    occ = lb.ShadowSetup(scene).occlusion(pts)
    pen = x[(occ > 0) & (occ < 1)]
    assert occ[0] == 0 and occ[-1] == 1  # lit left of the edge, umbra behind the wall
    width = pen.max() - pen.min()
    luxel = (h / np.sin(elev)) * 2 * np.tan(alpha) / luxels  # one luxel's footprint on the ground
    assert abs(width - expected) <= luxel + 2 * step, (width, expected, luxel)
    assert abs(0.5 * (pen.max() + pen.min())) <= luxel  # centred on the hard shadow's edge x = 0


# ------------------------------------------------------------------ scene files
SCENE = '''
[[meshes]]
primitive = "plane"
size = [4.0, 4.0]

[[meshes]]
primitive = "box"
size = [1.0, 1.0, 1.0]
translate = [0, 0, 1]

[[lights]]
name = "sun"
shape = "distant"
direction = [0.3, -0.5, 0.8]
angular_diameter = 0.53
luxels = 12
pattern = "jittered"
seed = 3
'''


def test_scene_file_distant_light_and_round_trip(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text(SCENE)
    light = load_scene(f).lights[0]
    d = np.array([0.3, -0.5, 0.8])
    assert light.is_distant and light.shape == "distant" and light.name == "sun"
    np.testing.assert_allclose(light.direction, d / np.linalg.norm(d), rtol=0, atol=1e-15)
    np.testing.assert_allclose(light.w, -light.direction, rtol=0, atol=1e-15)
    assert light.angular_diameter == 0.53 and light.grid == (12, 12) and light.pattern == "jittered"
    r = np.tan(np.radians(0.265))
    assert np.isclose(light.radius, r) and np.all(np.hypot(*light.luxel_offsets().T) <= r * (1 + 1e-12))
    same = AreaLight.distant(d, 0.53, luxels=12, pattern="jittered", seed=3, name="sun")
    assert np.array_equal(same.samples, light.samples) and np.array_equal(same.mask, light.mask)
    t = light_table(light)
    assert t["shape"] == "distant" and "center" not in t and t["angular_diameter"] == 0.53
    # the table loads back into the very light (light_table checks it field by field); and again
    g = tmp_path / "t.toml"
    g.write_text(SCENE.split("[[lights]]")[0] + "[[lights]]\n" + "\n".join(
        f"{k} = {v!r}".replace("'", '"') for k, v in t.items()) + "\n")
    again = load_scene(g).lights[0]
    assert np.array_equal(again.samples, light.samples) and np.array_equal(again.direction, light.direction)


@pytest.mark.parametrize("lines,field,words", [
    ('direction = [0, 0, 0]\nangular_diameter = 0.53', "direction", "nonzero"),
    ('direction = [0, 0, 1]\nangular_diameter = 0', "angular_diameter", "> 0 and < 30"),
    ('direction = [0, 0, 1]\nangular_diameter = 30', "angular_diameter", "> 0 and < 30"),
    ('direction = [0, 0, 1]\nangular_diameter = -1', "angular_diameter", "> 0 and < 30"),
    ('direction = [0, 0, 1]\nangular_diameter = "big"', "angular_diameter", "finite number"),
    ('direction = [0, 1]\nangular_diameter = 0.53', "direction", ""),
    ('angular_diameter = 0.53', "direction", "missing"),
    ('direction = [0, 0, 1]', "angular_diameter", "missing"),
    ('direction = [0, 0, 1]\nangular_diameter = 0.53\ncenter = [0, 0, 9]', "center", "unknown key"),
    ('direction = [0, 0, 1]\nangular_diameter = 0.53\nattenuation = "spot"', "attenuation", "unknown key"),
])
def test_scene_file_bad_distant_light_is_named(tmp_path, lines, field, words):
    f = tmp_path / "bad.toml"
    f.write_text(SCENE.split("[[lights]]")[0] + '[[lights]]\nshape = "distant"\n' + lines + "\n")
    with pytest.raises(SceneError) as e:
        load_scene(f)
    msg = str(e.value)
    assert f"lights[0].{field}" in msg and words in msg and str(f) in msg


# ------------------------------------------------------------------ what is not built refuses clearly
def test_light_buffer_renders_and_positions_refuse_a_distant_light():
    """(The light-buffer engine runs it for points and fields: tests/test_lightbuffer_distant.py; renders of it
    run on the clusters engine: tests/test_render_distant.py.)"""
    scene = random_scene(0, (0, 0, 1), SUN)
    with pytest.raises(EngineError, match="light 0 'light' is distant: renders of distant lights run on the clusters "
                       "engine"):
        render(scene, RenderSettings(engine="lightbuffer"))
    with pytest.raises(SceneError, match="directions"):
        scene.lights[0].luxel_positions()


def test_a_one_luxel_distant_light_is_a_hard_sun():
    """One luxel (G = 1): the direction itself, through the hierarchy (not the finite point light's grid)."""
    rng = np.random.default_rng(2)
    scene = random_scene(4, (0.4, 0.2, 1.0), SUN, luxels=1)
    points = rng.uniform([-4, -4, -0.5], [4, 4, 2.0], (300, 3))
    fast, ref = check_exact(scene, points, "one luxel")
    assert ref.any() and (~ref).any()


def test_a_field_of_a_distant_light_is_its_occlusion_at_the_vertices(tmp_path):
    """Fields need only occlusion: a sphere's shadow on the ground under the sun, vertex by vertex the engine's
    answer at the field's points, lit far from the sphere and in umbra right under it along the sun."""
    from lightbuffer_viz.fields import receiver_points, scene_field

    f = tmp_path / "s.toml"
    f.write_text('''
[[meshes]]
primitive = "plane"
size = [8.0, 8.0]
resolution = [16, 16]

[[meshes]]
primitive = "sphere"
radius = 1.0
resolution = [24, 12]
translate = [0, 0, 2.5]

[[lights]]
shape = "distant"
direction = [0, 0, 1]
angular_diameter = 4.0
luxels = 8
''')
    scene = load_scene(f)
    field, _ = scene_field(scene, max_edge=0.25, refine=False)
    occ = np.asarray(field.point_data["occlusion_0"])
    pts = receiver_points(field)
    ground = pts[:, 2] < 0.5
    r = np.hypot(pts[:, 0], pts[:, 1])
    assert np.all(occ[ground & (r > 1.5)] == 0)  # the sun at the zenith: the shadow is a disk under the sphere
    assert np.all(occ[ground & (r < 0.8)] == 1)
    assert ((occ[ground] > 0) & (occ[ground] < 1)).any()


def test_captions_name_a_distant_light_by_its_angle():
    from lightbuffer_viz.viz.common import light_size

    assert light_size(AreaLight.distant((0, 0, 1), 0.53)) == "distant, 0.53\N{DEGREE SIGN} across"
    assert "distant, 0.53 degrees across" in repr(AreaLight.distant((0, 0, 1), 0.53, name="sun"))


def test_the_classification_overview_points_toward_a_distant_light():
    """The overview draws an arrow from the scene toward the light (not an outline at its placeholder centre)
    and says its direction; the layout reads (no overlaps)."""
    pytest.importorskip("pyvista")
    from lightbuffer_viz.views import ViewOptions, draw_view
    from tests.text_layout import check_layout

    scene = load_scene("sphere_on_plane")
    from lightbuffer_viz.scene.variants import scene_with_lights

    scene = scene_with_lights(scene, [AreaLight.distant((-0.3, -0.5, 0.8), SUN, luxels=8, name="sun")])
    p = draw_view("classification", scene, ViewOptions())
    try:
        ren = p.renderers[1]
        assert "light_outline" not in ren.actors
        a, b = np.asarray(ren.actors["light_axis"].mapper.dataset.points)[[0, -1]]
        toward = (b - a) / np.linalg.norm(b - a)
        np.testing.assert_allclose(toward, np.array([-0.3, -0.5, 0.8]) / np.linalg.norm([-0.3, -0.5, 0.8]),
                                   atol=1e-6)
        title = ren.actors["overview_title"]
        text = title.GetInput() if hasattr(title, "GetInput") else title.GetText(2)
        assert "distant, toward (-0.30, -0.51, 0.81)" in text
        check_layout(p)
    finally:
        p.close()
