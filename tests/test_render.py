"""Soft-shadow images: exactness at S = 1, the error bounds at S = 8, determinism."""

from pathlib import Path

import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz.engine.adaptive import PASS_INTERPOLATED, PASS_ROW
from lightbuffer_viz.plan import make_plan
from lightbuffer_viz.render import RenderSettings, compare, render
from lightbuffer_viz.scene.variants import scene_with_lights

SCENES = sorted((Path(__file__).resolve().parent.parent / "data" / "scenes").glob("*.toml"))


def small(scene, size=96):
    import dataclasses

    return dataclasses.replace(scene, camera=dataclasses.replace(scene.camera, width=size, height=size))


@pytest.mark.parametrize("engine", ["clusters", "lightbuffer"])
def test_sampling_1_equals_the_engines_exact_occlusion_at_every_pixel(engine):
    scene = small(lb.load_scene(SCENES[0].parent / "paper_like.toml"))
    res = render(scene, RenderSettings(sampling=1, engine=engine))
    shaded = res.surface >= 0
    assert shaded.mean() > 0.5
    settings = RenderSettings(sampling=1, engine=engine)
    full = render(scene, settings, plan=make_plan(scene, settings, skip_unlit=False))
    for k in range(len(scene.lights)):
        exact = lb.ShadowSetup(scene, k, 64, engine=engine).occlusion(res.points[shaded])
        assert np.array_equal(full.occlusion[k][shaded], exact)
        assert np.all(full.passes[k][shaded] == PASS_ROW)
        # skipping the points this light cannot light changes only their occlusion (set to 1) ...
        computed = res.passes[k] == PASS_ROW
        assert np.array_equal(res.occlusion[k][computed], full.occlusion[k][computed])
        assert np.all(res.occlusion[k][shaded & ~computed] == 1.0)
        assert res.counters[k]["skipped_unlit"] == int((shaded & ~computed).sum()) > 0
        assert res.counters[k]["evaluations"] + res.counters[k]["skipped_unlit"] == int(shaded.sum())
        assert np.all(res.occlusion[k][~shaded] == 0)
    assert np.array_equal(res.image, full.image)  # ... and not one pixel of the picture


#: shipped scenes with shadows finer than 8 pixels, and the sampling that finds every one of them: the city
#: block's sun (0.53 degrees) gives the mast and the tree trunks umbrae a few pixels wide whose tips can fall
#: between the scanned rows of an 8-row strip, where nothing is sampled (the adaptive method's limit, design §7;
#: 52 of its 684,000 pixels swap lit and umbra at S = 8, measured)
THIN_SHADOWS = {"city_block": 2}


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_sampling_8_stays_within_the_error_bounds(path):
    scene = lb.load_scene(path)
    adaptive = render(scene, RenderSettings(sampling=8))
    exact = render(scene, RenderSettings(sampling=1))
    m = compare(adaptive, exact)
    if path.stem in THIN_SHADOWS:  # no lit / umbra swap at the sampling that resolves them; the bounds below at 8
        fine = compare(render(scene, RenderSettings(sampling=THIN_SHADOWS[path.stem])), exact)
        assert fine["lit_umbra_swaps"] == 0
    else:
        assert m["lit_umbra_swaps"] == 0
    assert m["state_differs_share"] < 0.005
    assert m["de2000_mean"] < 1.0
    # and it did save work: far fewer exact evaluations than pixels
    assert adaptive.n_exact < 0.25 * exact.n_exact
    # every exact value is the engine's: where S = 8 computed a pixel exactly, it equals S = 1
    for k in range(len(scene.lights)):
        done = adaptive.passes[k] != PASS_INTERPOLATED
        assert np.array_equal(adaptive.occlusion[k][done], exact.occlusion[k][done])


def test_render_is_identical_from_run_to_run_with_jittered_luxels():
    scene = small(lb.load_scene(SCENES[0].parent / "sphere_on_plane.toml"), 80)
    light = scene.lights[0]
    jit = lb.AreaLight.disk(light.center, light.center + light.w, light.radius, luxels=16, pattern="jittered",
                            seed=42)
    scene = scene_with_lights(scene, [jit])
    a = render(scene, RenderSettings(sampling=4))
    b = render(scene, RenderSettings(sampling=4))
    assert np.array_equal(a.image, b.image) and np.array_equal(a.occlusion, b.occlusion)
    assert np.array_equal(a.passes, b.passes)


def test_supersampling_averages_in_linear_light():
    scene = small(lb.load_scene(SCENES[0].parent / "sphere_on_plane.toml"), 40)
    one = render(scene, RenderSettings(sampling=1, supersample=1))
    three = render(scene, RenderSettings(sampling=1, supersample=3))
    assert three.image.shape == one.image.shape and three.occlusion.shape[1:] == (120, 120)
    # mean linear radiance of the two agrees closely (same scene, finer sampling)
    assert abs(three.linear.mean() - one.linear.mean()) < 0.02


@pytest.mark.parametrize("sampling", [1, 3, 8])
def test_bands_of_rows_give_the_same_image_as_one_call(sampling):
    """The renderer runs the adaptive kernel in bands of rows (progress, cancel): same pixels, same work."""
    scene = lb.load_scene(SCENES[[p.stem for p in SCENES].index("paper_like")])
    cam = scene.camera
    import dataclasses

    scene = dataclasses.replace(scene, camera=dataclasses.replace(cam, width=200, height=203))  # odd last band
    whole = render(scene, RenderSettings(sampling=sampling), band_rows=0)
    for rows in (1, 17, 64):
        seen = []
        banded = render(scene, RenderSettings(sampling=sampling), band_rows=rows,
                        progress=lambda f, stage: seen.append(f))
        assert np.array_equal(banded.occlusion, whole.occlusion)
        assert np.array_equal(banded.passes, whole.passes)
        assert banded.evaluations == whole.evaluations and banded.counters == whole.counters
        assert seen == sorted(seen) and seen[-1] == 1.0
        assert len(seen) > 2 * 203 // 64  # progress within each light's occlusion, not only per stage
