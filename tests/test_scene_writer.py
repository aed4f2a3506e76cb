"""Scenes written back to TOML (lightbuffer_viz.scene.writer) and scenes made around a bare mesh file.

Each check compares against something built another way: the TOML text read back by ``tomllib``, the
scene file loaded by ``load_scene`` (lights field for field, meshes array for array), the mesh as PyVista
reads it, a light made by the loader from an edited scene file.
"""

import dataclasses
import tomllib
from pathlib import Path

import numpy as np
import pytest

from lightbuffer_viz import examples
from lightbuffer_viz.errors import SceneError
from lightbuffer_viz.scene.loader import load_scene
from lightbuffer_viz.scene.variants import aim_point, renamed, with_frame, with_luxels, with_radius, with_size
from lightbuffer_viz.scene.writer import (dumps, light_differences, mesh_document, read_document, save_scene,
                                          scene_for_mesh)

DATA = Path(__file__).resolve().parents[1] / "data"


def same_meshes(a, b):
    return len(a.meshes) == len(b.meshes) and all(
        np.array_equal(x.vertices, y.vertices) and np.array_equal(x.faces, y.faces)
        and x.name == y.name and x.casts_shadows == y.casts_shadows and x.receives_shadows == y.receives_shadows
        for x, y in zip(a.meshes, b.meshes))


@pytest.mark.parametrize("name", examples.scene_names())
def test_every_shipped_scene_saves_and_reloads_identically(name, tmp_path):
    doc = read_document(name)
    assert tomllib.loads(dumps(doc.tables)) == doc.tables  # the TOML writer is exact on every value
    scene = load_scene(name)
    out = tmp_path / "elsewhere" / "saved.toml"
    save_scene(out, scene, doc)
    back = load_scene(out)
    assert back.name == scene.name and same_meshes(scene, back)
    assert len(back.lights) == len(scene.lights)
    for a, b in zip(scene.lights, back.lights):
        assert light_differences(a, b) == [], a.name
        assert np.array_equal(aim_point(a), aim_point(b))
    assert back.camera == scene.camera
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")]  # written atomically


def test_edited_lights_save_as_the_loader_would_build_them(tmp_path):
    """Lights moved, resized, regridded, renamed (lightbuffer_viz.scene.variants) load back identically, and equal
    the lights the loader builds from a scene file saying the same."""
    scene = load_scene("paper_like")
    doc = read_document("paper_like")
    small, large = scene.lights
    moved = renamed(with_frame(with_radius(small, 0.8125), center=(-5.5, 6.25, 14.0), aim=(0.1, -0.2, 0.4)),
                    "moved")
    regridded = with_luxels(large, 8)  # a mask light becomes a disk of its equal-area radius
    edited = dataclasses.replace(scene, lights=[moved, regridded])
    out = tmp_path / "edited.toml"
    save_scene(out, edited, doc)
    back = load_scene(out)
    for a, b in zip(edited.lights, back.lights):
        assert light_differences(a, b) == []
    # the same edits written by hand into the scene file
    text = (DATA / "scenes" / "paper_like.toml").read_text()
    tables = tomllib.loads(text)
    t = tables["lights"][0]
    t.update(name="moved", center=[-5.5, 6.25, 14.0], aim=[0.1, -0.2, 0.4], radius=0.8125)
    hand = tmp_path / "hand.toml"
    base = DATA / "scenes"
    for m in tables["meshes"]:
        if "patch" in m:
            m["patch"] = str((base / m["patch"]).resolve())
    t["mask"] = str((base / t["mask"]).resolve())
    tables["lights"] = [t]
    hand.write_text(dumps(tables))
    assert light_differences(moved, load_scene(hand).lights[0]) == []


def test_rectangle_and_polygon_sizes(tmp_path):
    scene = load_scene("lamp_in_room")
    rect = scene.lights[0]
    wider = with_size(rect, width=1.3, height=0.25)
    x0, x1, y0, y1 = wider.extent
    assert np.isclose(x1 - x0, 1.3) and np.isclose(y1 - y0, 0.25) and wider.grid == rect.grid
    text = (DATA / "scenes" / "lamp_in_room.toml").read_text()
    assert "width = 0.8" in text and "height = 0.4" in text
    edited_file = tmp_path / "lamp.toml"
    edited_file.write_text(text.replace("width = 0.8", "width = 1.3").replace("height = 0.4", "height = 0.25"))
    assert light_differences(wider, load_scene(edited_file).lights[0]) == []
    poly_file = tmp_path / "poly.toml"
    poly_file.write_text("""
[[meshes]]
primitive = "plane"
size = [4.0, 4.0]
[[meshes]]
primitive = "box"
center = [0.0, 0.0, 0.5]
size = [0.5, 0.5, 0.5]
[[lights]]
shape = "polygon"
center = [0.0, 0.0, 5.0]
vertices = [[-0.5, -0.4], [0.6, -0.3], [0.1, 0.7]]
luxels = 12
""")
    poly = load_scene(poly_file)
    big = with_size(poly.lights[0], scale=1.5)
    assert np.allclose(big.outline, 1.5 * poly.lights[0].outline)
    doc = read_document(poly_file)
    saved = tmp_path / "poly_saved.toml"
    save_scene(saved, dataclasses.replace(poly, lights=[big]), doc)
    assert light_differences(big, load_scene(saved).lights[0]) == []
    with pytest.raises(SceneError, match="has no scale"):
        with_size(rect, scale=2.0)


def _write_meshes(folder):
    import pyvista as pv

    folder.mkdir(parents=True, exist_ok=True)
    files = {"ball.stl": pv.Sphere(radius=0.5, center=(1.0, 2.0, 3.0)),
             "cone.ply": pv.Cone(center=(0.0, 0.0, 0.6), direction=(0.0, 0.0, 1.0), height=1.2, radius=0.4,
                                 resolution=24).triangulate(),
             "torus.vtp": pv.ParametricTorus(ringradius=1.0, crosssectionradius=0.3).triangulate()}
    for name, mesh in files.items():
        mesh.save(folder / name)
    return files


@pytest.mark.parametrize("name", ["ball.stl", "cone.ply", "torus.vtp"])
def test_scene_for_mesh(name, tmp_path):
    import pyvista as pv

    _write_meshes(tmp_path)
    path = tmp_path / name
    scene = scene_for_mesh(path)
    ground, obj = scene.meshes
    read = pv.read(path).extract_surface(algorithm=None).triangulate()
    assert np.array_equal(obj.vertices, np.asarray(read.points, float))  # the file's own surface, untouched
    lo, hi = obj.bounds()
    glo, ghi = ground.bounds()
    diag = np.linalg.norm(hi - lo)
    assert ghi[2] == glo[2] and lo[2] - 2e-3 * diag < ghi[2] < lo[2]  # just below the lowest point
    assert np.all(glo[:2] < lo[:2]) and np.all(ghi[:2] > hi[:2])  # larger than the footprint
    assert ground.receives_shadows and obj.casts_shadows
    light = scene.lights[0]
    assert light.shape == "disk" and light.center[2] > hi[2] + diag  # well above it
    assert np.allclose(aim_point(light), 0.5 * (lo + hi))  # aimed at it
    assert 0.1 * diag < light.radius < 0.5 * diag
    cam = scene.camera
    assert cam is not None and np.linalg.norm(np.asarray(cam.eye) - 0.5 * (lo + hi)) > diag
    # the shadow has a penumbra on the ground
    from lightbuffer_viz.fields import scene_field, state_area_shares

    field, _ = scene_field(scene, 16, refine=False, max_edge=diag / 20)
    lit, pen, umb = state_area_shares(field, 0)
    assert pen > 0.005 and umb > 0.0 and lit > 0.5
    # without a ground: the mesh alone; and the document saves and reloads identically
    assert len(scene_for_mesh(path, ground=False).meshes) == 1
    doc = mesh_document(path)
    out = tmp_path / "saved" / "scene.toml"
    save_scene(out, scene, doc)
    assert f'file = "../{name}"' in out.read_text()
    back = load_scene(out)
    assert same_meshes(scene, back) and light_differences(scene.lights[0], back.lights[0]) == []


def test_bad_mesh_files_give_one_clear_message(tmp_path):
    junk = tmp_path / "junk.stl"
    junk.write_text("this is not a mesh")
    empty = tmp_path / "empty.obj"
    empty.write_text("")
    for path, what in ((junk, "cannot read it as a mesh"), (empty, "cannot read it as a mesh"),
                       (tmp_path / "missing.ply", "file not found"), (tmp_path / "notes.txt", "not a mesh file")):
        with pytest.raises(SceneError) as info:
            scene_for_mesh(path)
        text = str(info.value)
        assert text.startswith(str(path)) and what in text and text.count(path.name) == 1, text
