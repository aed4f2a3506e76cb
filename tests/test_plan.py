"""The effects plan: what it decides, that the renderer follows it, and that skips change nothing."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz.cli import main
from lightbuffer_viz.engine.adaptive import PASS_INTERPOLATED
from lightbuffer_viz.plan import make_plan
from lightbuffer_viz.render import RenderSettings, render
from lightbuffer_viz.scene.primitives import box, plane
from lightbuffer_viz.scene.scene import Camera

SCENE = Path(__file__).resolve().parent.parent / "data" / "scenes" / "sphere_on_plane.toml"
CAM = Camera(eye=(4.0, -6.0, 4.0), look_at=(0.0, 0.0, 0.5), up=(0, 0, 1), fov=40.0, width=64, height=64)


def scene_with(light, **mesh_flags):
    meshes = [plane(size=(8, 8), name="ground"), box(center=(0, 0, 1), size=(1, 1, 1), name="box", **mesh_flags)]
    return lb.Scene(meshes, [light], camera=CAM)


def test_a_light_smaller_than_a_pixel_takes_the_hard_path_and_equals_a_point_light():
    tiny = lb.AreaLight.disk((2, -3, 9), (0, 0, 0), 1e-4, luxels=16, name="tiny")
    point = lb.AreaLight.point((2, -3, 9), (0, 0, 0), name="tiny")
    scene = scene_with(tiny)
    plan = make_plan(scene, RenderSettings())
    assert plan.lights[0].path == "hard" and plan.lights[0].luxels == 1 and "pixel" in plan.lights[0].reasons[0]
    hard = render(scene, RenderSettings(sampling=1))
    ref = render(scene_with(point), RenderSettings(sampling=1))
    assert hard.counters[0]["luxels"] == 1
    assert np.array_equal(hard.image, ref.image) and np.array_equal(hard.occlusion, ref.occlusion)
    assert set(np.unique(hard.occlusion)) <= {0.0, 1.0}
    # a light of radius 1 is soft, with all its luxels
    soft = make_plan(scene_with(lb.AreaLight.disk((2, -3, 9), (0, 0, 0), 1.0, luxels=16)))
    assert soft.lights[0].path == "soft" and soft.lights[0].luxels == 208


def test_counting_weighting_and_the_window_are_planned_and_computed():
    base = lb.AreaLight.rectangle((0, 0, 10), (0, 0, 0), 2, 2, luxels=8)
    window = np.zeros((8, 8))
    window[:, :4] = 1.0
    windowed = base.with_transmission(window)
    p_open = make_plan(scene_with(base)).lights[0]
    p_win = make_plan(scene_with(windowed)).lights[0]
    assert (p_open.counting, p_open.transmission) == ("popcount", False)
    assert (p_win.counting, p_win.transmission) == ("weighted", True)
    assert not lb.ShadowSetup(scene_with(base)).luxels.weighted and lb.ShadowSetup(scene_with(windowed)).luxels.weighted
    # the window's weighting equals brute force with the same weights
    pts = np.c_[np.random.default_rng(1).uniform(-2, 2, (400, 2)), np.full(400, 1e-3)]
    s = scene_with(windowed)
    assert np.max(np.abs(lb.occlusion(s, pts) - lb.occlusion(s, pts, method="reference"))) <= 1.0 / 32


def test_a_mesh_that_casts_no_shadow_is_not_in_the_light_buffer_and_casts_none():
    light = lb.AreaLight.disk((2, -3, 9), (0, 0, 0), 0.5, luxels=8)
    with_box, no_cast = scene_with(light), scene_with(light, casts_shadows=False)
    only_ground = lb.Scene([plane(size=(8, 8))], [light], camera=CAM)
    assert len(lb.ShadowSetup(no_cast).buffer.tri) == 2 < len(lb.ShadowSetup(with_box).buffer.tri)
    plan = make_plan(no_cast)
    assert not plan.meshes[1].casts and "never in a light buffer" in plan.meshes[1].reasons[0]
    pts = np.c_[np.random.default_rng(2).uniform(-4, 4, (500, 2)), np.full(500, 1e-3)]
    assert np.array_equal(lb.occlusion(no_cast, pts), lb.occlusion(only_ground, pts))
    assert lb.occlusion(with_box, pts).max() == 1.0  # the box does shadow when it casts


def test_a_mesh_that_receives_no_shadow_gets_no_occlusion_work():
    light = lb.AreaLight.disk((2, -3, 9), (0, 0, 0), 0.5, luxels=8)
    scene = dataclasses.replace(scene_with(light), meshes=[plane(size=(8, 8), receives_shadows=False),
                                                           box(center=(0, 0, 1), size=(1, 1, 1))])
    res = render(scene, RenderSettings(sampling=1))
    ground = res.surface == 0
    assert ground.any()
    assert np.all(res.passes[0][ground] == PASS_INTERPOLATED) and np.all(res.occlusion[0][ground] == 0)
    full = render(scene_with(light), RenderSettings(sampling=1))
    assert res.counters[0]["evaluations"] < full.counters[0]["evaluations"]
    assert not make_plan(scene).meshes[0].receives


def test_skipping_unlit_points_skips_work_and_changes_no_pixel():
    scene = lb.load_scene(SCENE)
    scene = dataclasses.replace(scene, camera=dataclasses.replace(scene.camera, width=96, height=96))
    settings = RenderSettings(sampling=4)
    skip = render(scene, settings)
    full = render(scene, settings, plan=make_plan(scene, settings, skip_unlit=False))  # the plan decides
    assert skip.plan.skip_unlit and not full.plan.skip_unlit
    assert skip.counters[0]["skipped_unlit"] > 0 and full.counters[0]["skipped_unlit"] == 0
    assert skip.counters[0]["evaluations"] < full.counters[0]["evaluations"]
    assert skip.counters[0]["candidates"] < full.counters[0]["candidates"]
    assert np.array_equal(skip.image, full.image)
    # the earlier keyword still overrides the plan, and the result's plan records it
    legacy = render(scene, settings, skip_unlit=False)
    assert not legacy.plan.skip_unlit and legacy.counters == full.counters
    assert np.array_equal(legacy.occlusion, full.occlusion)


def test_specular_planned_only_where_a_material_has_it():
    plan = make_plan(lb.load_scene(SCENE.parent / "paper_like.toml"))
    spec = {m.name: m.specular for m in plan.meshes}
    assert spec["ground"] is False and all(v for k, v in spec.items() if k != "ground")


def test_lbviz_plan_prints_a_table_and_json(capsys):
    assert main(["plan", str(SCENE)]) == 0
    table = capsys.readouterr().out
    assert "estimated work" in table and "soft" in table and "triangles" in table
    assert main(["plan", str(SCENE), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["lights"][0]["path"] == "soft" and data["meshes"][0]["triangles"] == 2
    assert data["work"] == pytest.approx(data["points"] * data["lights"][0]["candidates"])


def test_the_core_imports_no_benchmark_and_the_plan_not_the_renderer():
    import subprocess
    import sys

    code = ("import sys, lightbuffer_viz.plan; plan_only = 'lightbuffer_viz.render' not in sys.modules; "
            "import lightbuffer_viz.render, lightbuffer_viz.fields; "
            "print(plan_only, any(m.startswith('lightbuffer_viz.bench') for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["True", "False"]


def test_a_render_builds_each_light_structure_once_and_times_it_apart(monkeypatch):
    import lightbuffer_viz.api as api
    from lightbuffer_viz.stages import RENDER_STAGES, STAGE_LIGHT_BUFFERS

    scene = scene_with(lb.AreaLight.disk((2, -3, 9), (0, 0, 0), 1.0, luxels=8))
    render(scene, RenderSettings(sampling=4))  # warm
    built = []
    init = api.ShadowSetup.__init__

    def counted(self, *args, **kwargs):
        built.append(args[1:2])
        init(self, *args, **kwargs)

    monkeypatch.setattr(api.ShadowSetup, "__init__", counted)
    res = render(scene, RenderSettings(sampling=4))
    assert len(built) == len(scene.lights)  # the plan's, used by the render
    assert tuple(res.timings) == RENDER_STAGES and res.timings[STAGE_LIGHT_BUFFERS] > 0
    built.clear()
    render(scene, RenderSettings(sampling=4, engine="lightbuffer"))  # the plan measures with the clusters engine
    assert len(built) == 2 * len(scene.lights)
