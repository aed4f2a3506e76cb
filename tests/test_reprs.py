"""Short, informative reprs (issue 14, item 5): counts and sizes, never arrays."""

import dataclasses
from pathlib import Path

import lightbuffer_viz as lb
from lightbuffer_viz.render import RenderSettings, render

DATA = Path(__file__).resolve().parent.parent / "data"


def test_scene_mesh_light_and_setup_reprs_are_short_and_say_what_matters():
    scene = lb.load_scene(DATA / "scenes" / "paper_like.toml")
    text = repr(scene)
    assert len(text) < 2000 and len(text.splitlines()) < 20 and "array(" not in text
    assert f"{scene.n_triangles:,} triangles" in text and "paper_like.toml" in text
    for m in scene.meshes:
        assert repr(m)[5:] in text and f"{m.n_faces:,} triangles" in repr(m)
    for light in scene.lights:
        r = repr(light)
        assert r[10:] in text and f"{light.n_luxels} luxels on 16 x 16" in r
        assert f"equal-area radius {light.radius:.4g}" in r
    assert "768 x 768" in text and "materials" in text
    setup = lb.ShadowSetup(scene, 1)
    r = repr(setup)
    assert "light 1 'large'" in r and f"{setup.hierarchy.n_nodes:,} nodes" in r and "caster triangles" in r
    point = lb.Scene(scene.meshes, [lb.AreaLight.point((0, 0, 9), (0, 0, 0))], scene.materials)
    assert "direction grid" in repr(lb.ShadowSetup(point)) and "1 luxel on 1 x 1" in repr(point.lights[0])


def test_render_result_repr_counts_instead_of_printing_arrays():
    scene = lb.load_scene(DATA / "scenes" / "sphere_on_plane.toml")
    scene = dataclasses.replace(scene, camera=dataclasses.replace(scene.camera, width=40, height=30))
    res = render(scene, RenderSettings(sampling=4))
    r = repr(res)
    assert r.startswith("RenderResult: 40 x 30 pixels, 1 light(s)") and f"{res.n_exact:,} exact" in r
    assert len(r) < 200
