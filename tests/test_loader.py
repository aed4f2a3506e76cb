"""Scene files: the shipped scenes load with their documented content; bad files fail clearly."""

import re
import tomllib
from pathlib import Path

import numpy as np
import pytest
import pyvista as pv

from lightbuffer_viz.errors import SceneError
from lightbuffer_viz.scene import load_mask, load_scene

DATA = Path(__file__).resolve().parents[1] / "data"
PAPER_MASK = DATA / "lights" / "paper_disk_16x16_100.txt"
PLANE = '[[meshes]]\nprimitive = "plane"\nsize = [4.0, 4.0]\n'


def _disk_cells(g, radius_cells):
    """Cells of a g x g grid whose centre lies within ``radius_cells`` of the grid centre."""
    c = (g - 1) / 2
    return sum((i - c) ** 2 + (j - c) ** 2 <= radius_cells ** 2 for i in range(g) for j in range(g))


# ------------------------------------------------------------ shipped data
def test_paper_mask_has_100_luxels_in_4_fold_symmetry():
    m = load_mask(PAPER_MASK)
    assert m.shape == (16, 16)
    assert m.sum() == 100
    assert np.array_equal(np.rot90(m), m)
    j, i = np.indices(m.shape)
    r2 = (i - 7.5) ** 2 + (j - 7.5) ** 2
    assert m[r2 <= 30.5].all() and m[r2 <= 30.5].sum() == 96
    assert m[r2 == 32.5].sum() == 4 and not m[r2 > 32.5].any()
    assert m[11, 12]  # offset (4.5, 3.5): column i = 12 (along +u), row j = 11 (along +v)


def test_paper_like_scene():
    s = load_scene(DATA / "scenes" / "paper_like.toml")
    assert s.name == "paper-like" and s.description
    assert [m.name for m in s.meshes] == ["ground", "dome", "saddle", "arch"]
    assert s.meshes[0].n_faces == 2
    # three B-spline patches subdivided at the default tolerance: about 1,200 triangles, as in the paper
    assert 1000 <= sum(m.n_faces for m in s.meshes[1:]) <= 1500
    assert all(m.has_patches for m in s.meshes[1:]) and not s.meshes[0].has_patches
    assert s.meshes[0].bounds()[:, 2].tolist() == [0.0, 0.0]
    sheets = tomllib.loads((DATA / "scenes" / "paper_like.toml").read_text())["meshes"][1:]
    assert [m["patch"] for m in sheets] == ["patches/dome.toml", "patches/saddle.toml", "patches/arch.toml"]
    for m in s.meshes[1:]:  # each patch is about one unit across (its diameter at most 0.9 sqrt 2)
        assert np.linalg.norm(m.vertices[:, None] - m.vertices[None], axis=-1).max() <= 1.28
    arch = s.meshes[3]  # stands on the ground: its feet (u = 0 and u = 1) lie on z = 0, 1.0 apart
    feet = [arch.vertices[arch.uv[:, 0] == u] for u in (0.0, 1.0)]
    np.testing.assert_allclose(np.concatenate(feet)[:, 2], 0.0, atol=1e-12)
    assert np.linalg.norm(feet[1].mean(0) - feet[0].mean(0)) == pytest.approx(1.0, abs=1e-9)
    np.testing.assert_allclose(s.center, [0.0, 0.0, 0.5], atol=1e-12)
    assert [light.radius for light in s.lights] == pytest.approx([0.5, 1.5], rel=1e-12)
    for light, r in zip(s.lights, (0.5, 1.5)):  # lit area = pi r^2: the radius is the equal-area one
        assert light.n_luxels * np.prod(light.cell_size) == pytest.approx(np.pi * r * r, rel=1e-12)
    azimuths = []
    for light in s.lights:
        assert light.shape == "mask" and light.grid == (16, 16) and light.n_luxels == 100
        offset = s.center - light.center
        assert np.linalg.norm(offset) == pytest.approx(17.0, abs=1e-9)
        np.testing.assert_allclose(light.w, offset / 17.0, atol=1e-12)
        assert 55 <= np.degrees(np.arcsin(-light.w[2])) <= 65
        azimuths.append(np.degrees(np.arctan2(light.w[1], light.w[0])))
    assert abs(azimuths[0] - azimuths[1]) > 30
    assert (s.camera.width, s.camera.height) == (768, 768)


def test_sphere_on_plane_scene():
    s = load_scene(DATA / "scenes" / "sphere_on_plane.toml")
    n_theta, n_phi = 48, 24
    assert [m.n_faces for m in s.meshes] == [2, 2 * n_theta + 2 * n_theta * (n_phi - 2)]
    assert s.n_triangles == 2210
    (light,) = s.lights
    assert light.shape == "disk" and light.radius == 1.0 and light.grid == (16, 16)
    assert light.n_luxels == _disk_cells(16, 8)  # cell size 2 r / 16: radius = 8 cells
    assert np.linalg.norm(light.center - s.center) == pytest.approx(12.0, abs=1e-9)
    np.testing.assert_allclose(light.w, (s.center - light.center) / 12.0, atol=1e-12)  # default aim
    assert (s.camera.width, s.camera.height) == (768, 768)


def test_airplane_on_plane_scene():
    s = load_scene(DATA / "scenes" / "airplane_on_plane.toml")
    ground, plane = s.meshes
    assert (ground.n_faces, plane.n_faces) == (2, 2452)  # PyVista's airplane.ply: 2452 triangles
    lo, hi = plane.bounds()
    assert hi[0] - lo[0] == pytest.approx(4.0, abs=0.01)
    assert lo[2] == pytest.approx(0.3, abs=1e-3)
    np.testing.assert_allclose(0.5 * (lo[:2] + hi[:2]), 0.0, atol=1e-5)
    (light,) = s.lights
    assert light.radius == 1.0 and light.grid == (16, 16)
    assert np.linalg.norm(light.center - s.center) == pytest.approx(15.0, abs=1e-3)


# -------------------------------------------------------- good small files
def test_defaults_relative_paths_and_colour(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "lights").mkdir()
    (tmp_path / "lights" / "tiny.txt").write_text("# 3 x 2 mask\n111\n010\n")
    pv.Cube().save(tmp_path / "cube.ply")
    path = tmp_path / "sub" / "demo.toml"
    path.write_text("""
[materials.matte]
diffuse = [0.5, 0.5, 0.5]
[[meshes]]
primitive = "plane"
size = [4.0, 4.0]
material = "matte"
[[meshes]]
file = "../cube.ply"
scale = [0.5, 0.5, 0.25]
rotate_deg = [0, 0, 45]
translate = [0, 0, 1]
[[lights]]
shape = "mask"
mask = "../lights/tiny.txt"
center = [0, 0, 6]
width = 1.5
color_temperature = 3200.0
power = 2.0
[[lights]]
shape = "point"
center = [1, 0, 6]
illuminant = "D65"
""")
    s = load_scene(path)
    assert s.name == "demo" and s.source == str(path) and s.camera is None
    assert [m.name for m in s.meshes] == ["mesh0", "mesh1"] and s.meshes[1].n_faces == 12
    np.testing.assert_allclose(s.meshes[1].bounds()[:, 2], [0.875, 1.125])
    assert s.materials["matte"].diffuse == (0.5, 0.5, 0.5)
    mask_light, point = s.lights
    assert mask_light.name == "light0" and mask_light.grid == (3, 2) and mask_light.n_luxels == 4
    assert mask_light.color == {"temperature": 3200.0, "power": 2.0}
    assert point.is_point and point.color == {"illuminant": "D65"}
    np.testing.assert_allclose(mask_light.w, [0, 0, -1])  # aimed at the meshes' centre by default


def test_tilted_plane_faces_its_normal(tmp_path):
    path = tmp_path / "tilted.toml"
    path.write_text(PLANE + "normal = [0.3, 0.0, 0.95]\n")
    (ground,) = load_scene(path).meshes
    n = np.array([0.3, 0.0, 0.95]) / np.linalg.norm([0.3, 0.0, 0.95])
    np.testing.assert_allclose(ground.face_normals(), [n, n], atol=1e-12)
    np.testing.assert_allclose(ground.face_areas().sum(), 16.0)


# ---------------------------------------------------------------- bad files
def disk(extra="", center="[0.0, 0.0, 5.0]"):
    """A disk light table (radius 0.5 above the plane) with ``extra`` lines."""
    return f'[[lights]]\nshape = "disk"\ncenter = {center}\nradius = 0.5\n{extra}\n'


def light(shape, lines):
    """A light table of ``shape`` at (0, 0, 5) with ``lines``."""
    return f'[[lights]]\nshape = "{shape}"\ncenter = [0.0, 0.0, 5.0]\n{lines}\n'


CAMERA = "[camera]\n"
MASK = 'mask = "mask.txt"\nwidth = 1.0\n'
BAD = [
    # unknown keys, in every table
    ("colour = 1\n" + PLANE, "colour", "unknown key; allowed keys: camera, lights, materials, meshes, scene"),
    ('[scene]\ntitle = "x"\n' + PLANE, "scene.title", "allowed keys: ambient, background, description, name"),
    ("[materials.m]\nshine = 2.0\n" + PLANE, "materials.m.shine", "allowed keys: diffuse, shininess, specular"),
    (PLANE + "radius = 1.0\n", "meshes[0].radius", "allowed keys: .*resolution, .*size"),
    (PLANE + "rotate_deg = [0, 0, 1]\n", "meshes[0].rotate_deg", "allowed keys: .*normal"),
    (PLANE + disk("radus = 0.5"), "lights[0].radus", "unknown key; allowed keys: .*radius"),
    ('[[meshes]]\nprimtive = "plane"\n', "meshes[0].primtive", "unknown key; allowed keys: .*primitive"),
    (PLANE + '[[lights]]\nshpe = "disk"\n', "lights[0].shpe", "unknown key; allowed keys: .*shape"),
    (PLANE + light("point", "up = [0, 1, 0]"), "lights[0].up", "allowed keys: aim, attenuation, center"),
    (PLANE + CAMERA + "zoom = 2\n", "camera.zoom", "allowed keys: eye, fov, height, look_at, up, width"),
    # wrong types
    (PLANE + disk().replace("0.5", '"big"'), "lights[0].radius", "expected a finite number"),
    (PLANE + disk(center='["a", 0, 5]'), "lights[0].center", r"expected numbers of shape \(3,\), got .*string"),
    (PLANE + disk(center="[true, 0, 5]"), "lights[0].center", "expected numbers .*boolean"),
    (PLANE + disk(center="[0, 5]"), "lights[0].center", r"expected shape \(3,\)"),
    (PLANE + "casts_shadows = 1\n", "meshes[0].casts_shadows", "expected true or false"),
    (PLANE + "name = 3\n", "meshes[0].name", "expected a non-empty string"),
    (PLANE + "resolution = [1.5, 1]\n", "meshes[0].resolution[0]", "expected an integer from 1 to 4096"),
    (PLANE + "resolution = 2\n", "meshes[0].resolution", r"expected 2 integers \(1\.\.4096, 1\.\.4096\)"),
    ('[[meshes]]\nprimitive = "sphere"\nresolution = [8, 1]\n', "meshes[0].resolution[1]", "from 2 to 4096"),
    ('[meshes]\nprimitive = "plane"\n', "meshes", r"expected an array of tables \(\[\[meshes\]\]\)"),
    ('[scene]\ndescription = 3\n' + PLANE, "scene.description", "expected a string"),
    # NaN and infinity (TOML has nan / inf literals)
    (PLANE + disk().replace("0.5", "nan"), "lights[0].radius", "expected a finite number"),
    (PLANE + disk(center="[0, inf, 5]"), "lights[0].center", "NaN or infinite; only finite numbers are allowed"),
    (PLANE + "scale = [1, -inf, 1]\n", "meshes[0].scale", "NaN or infinite"),
    (PLANE + "scale = inf\n", "meshes[0].scale", "expected a finite number"),
    (PLANE + CAMERA + "fov = nan\n", "camera.fov", "expected a finite number from 1 to 170"),
    # out of range
    (PLANE + disk().replace("0.5", "-1.0"), "lights[0].radius", "must be >= 0"),
    (PLANE + CAMERA + "fov = 200\n", "camera.fov", "must be from 1 to 170"),
    (PLANE + CAMERA + "width = 0\n", "camera.width", "must be from 1 to 8192"),
    ("[materials.m]\ndiffuse = [1.5, 0, 0]\n" + PLANE, "materials.m.diffuse", "must be from 0 to 1"),
    ("[materials.m]\nshininess = 0\n" + PLANE, "materials.m.shininess", "must be > 0"),
    (PLANE + disk("color_temperature = 500.0"), "lights[0].color_temperature", "from 1000 to 25000"),
    (PLANE + disk("power = 0.0"), "lights[0].power", "must be > 0"),
    (PLANE.replace("4.0]", "-1.0]"), "meshes[0].size", "each of the 2 values must be > 0"),
    (PLANE + "scale = 0.0\n", "meshes[0].scale", "must be a non-zero number or 3 non-zero numbers"),
    (PLANE + "normal = [0, 0, 0]\n", "meshes[0].normal", "must be a non-zero vector"),
    # luxel grid G outside 1..64
    (PLANE + disk("luxels = 65"), "lights[0].luxels", "must be from 1 to 64"),
    (PLANE + disk("luxels = 0"), "lights[0].luxels", "must be from 1 to 64"),
    (PLANE + disk("luxels = 16.0"), "lights[0].luxels", "expected an integer from 1 to 64"),
    (PLANE + disk("luxels = [16, 16]"), "lights[0].luxels", "expected an integer G, each from 1 to 64"),
    (PLANE + light("rectangle", "width = 1.0\nheight = 1.0\nluxels = [0, 8]"), "lights[0].luxels", "from 1 to 64"),
    (PLANE + light("mask", MASK + "luxels = 16"), "lights[0].luxels", "not allowed with shape = 'mask'"),
    (PLANE + light("point", "luxels = 1"), "lights[0].luxels", "not allowed with shape = 'point'"),
    # no meshes
    ('[scene]\nname = "empty"\n', "meshes", r"add at least one \[\[meshes\]\] table"),
    ("meshes = []\n", "meshes", "the scene has no meshes"),
    # mesh sources and materials
    ("[[meshes]]\nname = 'x'\n", "meshes[0]", "needs exactly one of primitive, file, pyvista_example; got none"),
    (PLANE + 'file = "a.ply"\n', "meshes[0]", "exactly one of .*; got primitive, file"),
    ('[[meshes]]\nprimitive = "cone"\n', "meshes[0].primitive", "must be one of 'plane', 'sphere', 'box'"),
    ('[[meshes]]\nfile = "missing.ply"\n', "meshes[0].file", "mesh file not found: .*missing.ply"),
    ('[[meshes]]\nfile = "garbage.ply"\n', "meshes[0].file", "cannot read mesh file .*garbage.ply"),
    ('[[meshes]]\nfile = "garbage.xyz"\n', "meshes[0].file", "cannot read mesh file .*garbage.xyz"),
    ('[[meshes]]\npyvista_example = "dragon"\n', "meshes[0].pyvista_example", "must be one of 'airplane', 'ant'"),
    (PLANE + 'material = "gold"\n', "meshes[0].material", "unknown material 'gold'; defined: default"),
    (PLANE + PLANE + 'name = "mesh0"\n', "meshes[1].name", "'mesh0' is used twice; names must be unique"),
    # lights
    (PLANE + light("cone", ""), "lights[0].shape", "must be one of 'disk', 'rectangle', 'polygon', 'mask', 'point'"),
    (PLANE + light("disk", ""), "lights[0].radius", "missing; this key is required"),
    (PLANE + '[[lights]]\nshape = "point"\n', "lights[0].center", "missing; this key is required"),
    (PLANE + disk('color_temperature = 5000.0\nilluminant = "D65"'), "lights[0].illuminant",
     "either color_temperature or illuminant, not both"),
    (PLANE + light("mask", MASK.replace("mask.txt", "nomask.txt")), "lights[0].mask", "cannot read mask file"),
    (PLANE + light("mask", MASK.replace("mask.txt", "badmask.txt")), "lights[0].mask", "rows may contain only 0/1"),
    (PLANE + disk("luxels = 4\nintensity = [[1, 1], [1, 1]]"), "lights[0].intensity", r"expected shape \(4, 4\)"),
    (PLANE + disk('pattern = "random"'), "lights[0].pattern", "must be one of grid, jittered"),
    (PLANE + light("polygon", "vertices = [[0, 0], [1, 0]]"), "lights[0].vertices", "at least 3 vertices"),
    (PLANE + disk() + disk('name = "light0"'), "lights[1].name", "used twice"),
    (PLANE + disk("aim = [0.0, 0.0, 5.0]"), "lights[0].aim", "must differ from the light's center"),
    # camera
    (PLANE + CAMERA + "eye = [1, 2, 3]\nlook_at = [1, 2, 3]\n", "camera.look_at", "must differ from the camera's eye"),
    (PLANE + CAMERA + "eye = [0, 0, 5]\nlook_at = [0, 0, 0]\n", "camera.up", "not parallel to the view direction"),
    # the Scene's own checks
    (PLANE + disk("aim = [0.0, 0.0, 10.0]"), "lights[0].aim", "faces away from the scene"),
]


@pytest.mark.parametrize("toml, field, allowed", BAD, ids=[f"{f}:{a[:30]}" for _, f, a in BAD])
def test_bad_scene_names_file_field_and_allowed(tmp_path, toml, field, allowed):
    (tmp_path / "garbage.ply").write_text("garbage\n")
    (tmp_path / "garbage.xyz").write_text("garbage\n")
    (tmp_path / "mask.txt").write_text("0110\n1111\n0110\n")
    (tmp_path / "badmask.txt").write_text("01x0\n")
    path = tmp_path / "bad_scene.toml"
    path.write_text(toml)
    with pytest.raises(SceneError, match=f"{re.escape(path.name)}: {re.escape(field)}: .*{allowed}") as err:
        load_scene(path)
    assert type(err.value) is SceneError
    assert (err.value.source, err.value.field) == (str(path), field)


@pytest.mark.parametrize("fields, field, problem", [
    (dict(eye=(1, 2, 3), look_at=(1, 2, 3)), "camera.look_at", "must differ from the camera's eye"),
    (dict(eye=(0, 0, 5), look_at=(0, 0, 0)), "camera.up", "not parallel to the view direction"),
    (dict(up=(0, 0, 0)), "camera.up", "must be non-zero"),
    (dict(eye=(0, float("nan"), 1)), "camera.eye", "NaN or infinite"),
    (dict(look_at=(0, 1)), "camera.look_at", r"expected shape \(3,\)"),
    (dict(fov=0.5), "camera.fov", "must be from 1 to 170"),
    (dict(fov=True), "camera.fov", "expected a finite number from 1 to 170"),
    (dict(width=0), "camera.width", "must be from 1 to 8192"),
    (dict(height=64.0), "camera.height", "expected an integer from 1 to 8192"),
])
def test_a_camera_is_validated_where_it_is_made(fields, field, problem):
    from lightbuffer_viz.scene import Camera

    with pytest.raises(SceneError, match=f"<arrays>: {re.escape(field)}: .*{problem}") as err:
        Camera(**fields)
    assert err.value.field == field
    cam = Camera(eye=(0, -3, 3), look_at=(0, 0, 0), fov=40, width=8, height=6)  # ints in, floats kept
    assert cam.eye == (0.0, -3.0, 3.0) and all(type(x) is float for x in cam.eye + (cam.fov,))
    assert (cam.width, cam.height) == (8, 6)


@pytest.mark.parametrize("content, problem", [
    (None, "file not found"),
    (b"[[meshes]]\nprimitive = \n", r"invalid TOML: .*line 2, column 13"),
    (b'[scene]\nname = "caf\xe9"\n', "not UTF-8 text"),
], ids=["missing", "invalid-toml", "not-utf8"])
def test_unreadable_scene_file(tmp_path, content, problem):
    path = tmp_path / "broken.toml"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(SceneError, match=f"{re.escape(path.name)}: {problem}") as err:
        load_scene(str(path))
    assert type(err.value) is SceneError
    assert (err.value.source, err.value.field) == (str(path), "")


# ------------------------------------------- appearance: lights, ambient, background
def test_attenuation_spot_ambient_and_background(tmp_path):
    path = tmp_path / "looks.toml"
    path.write_text('[scene]\nambient = [0.1, 0.2, 0.3]\nbackground = [0.0, 0.0, 0.5]\n' + PLANE
                    + disk('attenuation = "spot"\nspot_angle = 40.0\nspot_softness = 10.0')
                    + disk('name = "b"\nattenuation = "inverse_square"\nilluminant = "F2"')
                    + disk('name = "c"\nattenuation = "spot"\nspot_angle = 3.0')
                    + light("point", 'name = "d"'))
    s = load_scene(path)
    assert s.ambient == (0.1, 0.2, 0.3) and s.background == (0.0, 0.0, 0.5)
    spot, inverse, narrow, point = s.lights
    assert (spot.attenuation, spot.spot_angle, spot.spot_softness) == ("spot", 40.0, 10.0)
    assert spot.spot_cosines() == pytest.approx((np.cos(np.radians(40)), np.cos(np.radians(30))))
    assert inverse.attenuation == "inverse_square" and inverse.color == {"illuminant": "F2"}
    assert (narrow.spot_angle, narrow.spot_softness) == (3.0, 3.0)  # default softness 5 capped at the angle
    assert point.attenuation == "none"


def test_appearance_defaults(tmp_path):
    path = tmp_path / "plain.toml"
    path.write_text(PLANE + disk())
    s = load_scene(path)
    assert s.ambient == (0.03, 0.03, 0.03) and s.background == (1.0, 1.0, 1.0)
    (d,) = s.lights
    assert (d.attenuation, d.spot_angle, d.spot_softness, d.color) == ("none", 30.0, 5.0, {})


BAD_APPEARANCE = [
    ('[scene]\nambient = [0.1, 0.1]\n' + PLANE, "scene.ambient", r"expected shape \(3,\)"),
    ('[scene]\nbackground = [0, 0, 2]\n' + PLANE, "scene.background", "each of the 3 values must be from 0 to 1"),
    ('[scene]\nambient = [-0.1, 0, 0]\n' + PLANE, "scene.ambient", "must be from 0 to 1"),
    (PLANE + disk('attenuation = "linear"'), "lights[0].attenuation",
     "must be one of 'none', 'inverse_square', 'spot'; got 'linear'"),
    (PLANE + disk("spot_angle = 20.0"), "lights[0].spot_angle", "only allowed with attenuation = 'spot'"),
    (PLANE + disk('attenuation = "inverse_square"\nspot_softness = 2.0'), "lights[0].spot_softness",
     "only allowed with attenuation = 'spot'"),
    (PLANE + disk('attenuation = "spot"\nspot_angle = 90.0'), "lights[0].spot_angle", "must be > 0 and < 90"),
    (PLANE + disk('attenuation = "spot"\nspot_angle = 0.0'), "lights[0].spot_angle", "must be > 0 and < 90"),
    (PLANE + disk('attenuation = "spot"\nspot_angle = "wide"'), "lights[0].spot_angle", "expected a finite number"),
    (PLANE + disk('attenuation = "spot"\nspot_angle = 20.0\nspot_softness = 25.0'), "lights[0].spot_softness",
     "must be from 0 to spot_angle = 20.0"),
    (PLANE + disk('attenuation = "spot"\nspot_softness = -1.0'), "lights[0].spot_softness", "must be from 0"),
    (PLANE + disk('illuminant = "D66"'), "lights[0].illuminant", "unknown illuminant 'D66'; allowed: A, .*D65"),
    (PLANE + light("point", 'illuminant = "sunlight"'), "lights[0].illuminant", "unknown illuminant .*FL2"),
    (PLANE + disk("illuminant = 65"), "lights[0].illuminant", "expected a non-empty string"),
]


@pytest.mark.parametrize("toml, field, allowed", BAD_APPEARANCE, ids=[f"{f}:{a[:30]}" for _, f, a in BAD_APPEARANCE])
def test_bad_appearance_names_file_field_and_allowed(tmp_path, toml, field, allowed):
    path = tmp_path / "bad_looks.toml"
    path.write_text(toml)
    with pytest.raises(SceneError, match=f"{re.escape(path.name)}: {re.escape(field)}: .*{allowed}") as err:
        load_scene(path)
    assert type(err.value) is SceneError
    assert (err.value.source, err.value.field) == (str(path), field)


def test_window_transmission_from_a_file(tmp_path):
    rows = "[" + ", ".join("[" + ", ".join("1.0" if i < 2 else "0.5" for i in range(4)) + "]" for _ in range(4)) + "]"
    f = tmp_path / "win.toml"
    f.write_text("[[meshes]]\nprimitive = 'plane'\n[[lights]]\nshape = 'rectangle'\nwidth = 1.0\nheight = 1.0\n"
                 f"luxels = 4\ncenter = [0, 0, 5]\naim = [0, 0, 0]\ntransmission = {rows}\n")
    light = load_scene(f).lights[0]
    assert light.transmission.shape == (4, 4) and light.luxel_weights().sum() == 12.0
    f.write_text(f.read_text().replace("0.5", "1.5"))
    with pytest.raises(SceneError, match=r"win.toml: lights\[0\].transmission: transmission values must be in \[0, 1\]"):
        load_scene(f)
