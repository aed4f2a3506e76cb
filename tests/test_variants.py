"""scene/variants.py is the one place that rebuilds a light: what each variant keeps, and what it refuses."""

import dataclasses

import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz.scene import AreaLight
from lightbuffer_viz.scene.variants import light_variant, with_luxels, with_pattern, with_radius

C, AIM = (0.0, 0.0, 5.0), (0.3, 0.1, 0.0)


def _table(g, rng):
    gx, gy = g
    return rng.uniform(0.2, 3.0, (gy, gx))


def _lights():
    """One light of every shape that has luxels to move, each with a per-luxel intensity table and an
    appearance of its own."""
    rng = np.random.default_rng(7)
    mask = np.zeros((6, 9), np.uint8)
    mask[1:5, 2:8] = 1
    made = [
        AreaLight.disk(C, AIM, 0.8, luxels=8, intensity=_table((8, 8), rng)),
        AreaLight.rectangle(C, AIM, 1.2, 0.6, luxels=[6, 4], intensity=_table((6, 4), rng)),
        AreaLight.polygon(C, AIM, [(-0.5, -0.4), (0.6, -0.3), (0.1, 0.5)], luxels=[5, 7],
                          intensity=_table((5, 7), rng)),
        AreaLight.from_mask(C, AIM, mask, radius=0.7, intensity=_table((9, 6), rng)),
        AreaLight.from_mask(C, AIM, mask, width=1.8, height=0.6, intensity=_table((9, 6), rng)),  # cells 0.2 x 0.1
    ]
    return [dataclasses.replace(x, name=f"lamp {k}", color={"temperature": 3000 + 500 * k, "power": 2.0},
                                attenuation="spot", spot_angle=40.0, spot_softness=10.0)
            for k, x in enumerate(made)]


LIGHTS = _lights()
KEPT = ("name", "color", "attenuation", "spot_angle", "spot_softness", "seed", "shape")
FRAME = ("center", "u", "v", "w", "cell_origin", "cell_size", "mask", "intensity")


@pytest.mark.parametrize("light", LIGHTS, ids=lambda x: x.shape)
def test_another_pattern_moves_the_samples_and_keeps_everything_else(light):
    twin = with_pattern(light, "jittered")
    assert twin.pattern == "jittered" and light.pattern == "grid"
    for a in KEPT:
        assert getattr(twin, a) == getattr(light, a), a
    for a in FRAME:
        np.testing.assert_allclose(getattr(twin, a), getattr(light, a), atol=1e-12, err_msg=a)
    assert tuple(twin.grid) == tuple(light.grid)
    assert not np.allclose(twin.luxel_offsets(), light.luxel_offsets())  # the samples did move
    # every jittered sample stays in its own cell
    x0, y0 = light.cell_origin
    dx, dy = light.cell_size
    j, i = np.nonzero(light.mask)
    sx, sy = twin.samples[j, i, 0], twin.samples[j, i, 1]
    assert np.all((sx >= x0 + i * dx - 1e-12) & (sx <= x0 + (i + 1) * dx + 1e-12))
    assert np.all((sy >= y0 + j * dy - 1e-12) & (sy <= y0 + (j + 1) * dy + 1e-12))
    assert with_pattern(light, "grid") is light


@pytest.mark.parametrize("light", [x for x in LIGHTS if x.radius is not None], ids=lambda x: x.shape)
def test_another_radius_keeps_the_intensity_table(light):
    big = with_radius(light, 2.0 * light.radius)
    np.testing.assert_array_equal(big.intensity, light.intensity)
    np.testing.assert_allclose(big.cell_size, 2.0 * light.cell_size, rtol=1e-12)
    for a in KEPT:
        assert getattr(big, a) == getattr(light, a), a


@pytest.mark.parametrize("light", [x for x in LIGHTS if x.shape in ("disk", "rectangle", "polygon")],
                         ids=lambda x: x.shape)
def test_another_grid_refuses_to_guess_the_intensity_table(light):
    gx, gy = light.grid
    if gx == gy:  # the same grid: kept as it is
        same = with_luxels(light, gx)
        np.testing.assert_array_equal(same.intensity, light.intensity)
    with pytest.raises(lb.SceneError, match=r"intensity.*cannot be moved to 12 x 12"):
        with_luxels(light, 12)
    plain = dataclasses.replace(light, intensity=None)
    assert tuple(with_luxels(plain, 12).grid) == (12, 12)


def test_the_weighted_occlusion_follows_the_table_after_a_pattern_change():
    """An independent check that the table arrived where it belongs: a table that weighs only the luxels
    of the light's +u half makes a point that sees only that half unshadowed, before and after."""
    base = AreaLight.rectangle((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), 2.0, 1.0, luxels=[8, 4])
    xs = base.samples[..., 0]
    table = np.where(xs > 0, 1.0, 0.0)  # (gy, gx)
    light = dataclasses.replace(base, intensity=table)
    # a wall that hides the -u half of the light from the origin: x in [-1, 0], at height 2
    wall = lb.Mesh(np.array([[-1.0, -1.0, 2.0], [0.0, -1.0, 2.0], [0.0, 1.0, 2.0], [-1.0, 1.0, 2.0]]),
                   np.array([[0, 1, 2], [0, 2, 3]]), name="wall")
    u = base.u
    if u[0] < 0:  # the frame's u may point along -x: mirror the wall
        wall = lb.Mesh(wall.vertices * np.array([-1.0, 1.0, 1.0]), wall.faces[:, ::-1], name="wall")
    for lt in (light, with_pattern(light, "jittered"), light_variant(light, pattern="jittered")):
        scene = lb.Scene(meshes=[wall], lights=[lt])
        occ = lb.occlusion(scene, [[0.0, 0.0, 0.0]])[0]
        assert occ == pytest.approx(0.0, abs=1e-12)
        flat = lb.Scene(meshes=[wall], lights=[dataclasses.replace(lt, intensity=None)])
        assert lb.occlusion(flat, [[0.0, 0.0, 0.0]])[0] == pytest.approx(0.5, abs=1e-12)


@pytest.mark.parametrize("light", LIGHTS, ids=lambda x: x.shape)
def test_a_scaled_light_has_its_luxels_scaled_about_the_centre(light):
    """Every shape: the luxel offsets from the centre scale by the factor; count, frame and the rest stay."""
    from lightbuffer_viz.scene.variants import scaled_light

    big = scaled_light(light, 2.5)
    assert big.n_luxels == light.n_luxels
    np.testing.assert_allclose(big.luxel_positions() - big.center, 2.5 * (light.luxel_positions() - light.center),
                               atol=1e-12)
    for name in KEPT:
        assert getattr(big, name) == getattr(light, name), name
    for name in ("center", "u", "v", "w", "intensity"):
        np.testing.assert_array_equal(getattr(big, name), getattr(light, name))
    point = AreaLight.point(C, AIM)
    assert scaled_light(point, 3.0) is point  # a point stays a point


@pytest.mark.parametrize("name", ["paper_like", "sphere_on_plane", "lamp_in_room"])
def test_the_study_sizes_any_scene(name):
    """The study's light sizes apply to any scene (any number and shape of lights); on the paper-like scene
    they are the paper's medium radii 0.5 and 1.5 and three times those."""
    from lightbuffer_viz.bench.study import size_label, sized_scene

    scene = lb.load_scene(name)
    for size, factor in (("medium", 1.0), ("large", 3.0)):
        sized = sized_scene(scene, size, 64)
        assert len(sized.lights) == len(scene.lights) and sized.camera.width == 64
        for a, b in zip(scene.lights, sized.lights):
            np.testing.assert_allclose(b.luxel_positions() - b.center, factor * (a.luxel_positions() - a.center),
                                       atol=1e-12)
        assert size in size_label(sized, size)
    point = sized_scene(scene, "point")
    assert all(x.n_luxels == 1 for x in point.lights)
    if name == "paper_like":
        radii = [x.radius for x in sized_scene(scene, "large").lights]
        np.testing.assert_allclose(radii, [1.5, 4.5])
        assert "radii 1.5, 4.5" in size_label(sized_scene(scene, "large"), "large")
