"""The shipped hard cases (data/hard/): light buffer == reference except documented ties, for every B,
finite and in [0, 1], also scaled to 1e-6 / 1e6, moved 1e6 from the origin, and randomly perturbed."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import lightbuffer_viz as lb
from lightbuffer_viz.fields import receiver_points
from lightbuffer_viz.scene.scene import sample_receivers
from lightbuffer_viz.scene.variants import scaled_scene
from tests.test_engine import compare
from tests.test_fields import smooth_reference

HARD = Path(__file__).resolve().parent.parent / "data" / "hard"
CASES = sorted(HARD.glob("*.toml"))


def special_points(name, scene):
    """Receivers placed where the case is hardest (on edges, at vertex depths, on row lines)."""
    rng = np.random.default_rng(0)
    y = rng.uniform(-1, 1, 60)
    if name == "vertices_at_point_depth":     # on the ground itself, and at the occluders' own ground vertices
        return np.vstack([np.c_[rng.uniform(-2, 2, (60, 2)), np.zeros(60)], [[0, 1, 0.0], [-1.5, -2, 0.0]]])
    if name == "receivers_on_occluder_edge":  # exactly on the raised square's edge and on its surface
        return np.vstack([np.c_[np.full(60, 0.4), y, np.ones(60)], np.c_[rng.uniform(-1, 0.4, 60), y, np.ones(60)]])
    if name == "row_boundary":                # the occluder edge's shadow passes exactly through luxel rows
        light = scene.lights[0]
        rows = np.unique(light.luxel_positions()[:, 1])
        return np.c_[np.linspace(-1, 1, len(rows)), -rows / 7.0, np.zeros(len(rows))]
    return np.zeros((0, 3))


def points_for(path, scene):
    pts = np.vstack([sample_receivers(scene, 700, seed=3), special_points(path.stem, scene)])
    return pts


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_hard_case_matches_reference_for_every_b(path):
    scene = lb.load_scene(path)
    assert scene.description  # each case says what it is
    pts = points_for(path, scene)
    results = [compare(scene, pts, f"hard: {path.stem}", light=k)[2] for k in range(len(scene.lights))]
    if path.stem == "coincident_lights":
        assert np.array_equal(results[0], results[1])


@pytest.mark.parametrize("path", [HARD / "crossing_depth_plane.toml", HARD / "long_thin_light.toml",
                                  HARD / "intersecting_occluders.toml"], ids=lambda p: p.stem)
@pytest.mark.parametrize("scale, shift", [(1e-6, 0.0), (1e6, 0.0), (1.0, 1e6)], ids=["1e-6", "1e6", "far"])
def test_hard_case_scaled_and_moved(path, scale, shift):
    scene = lb.load_scene(path)
    pts = points_for(path, scene)
    unit = lb.ShadowSetup(scene, 0, 64).visible(pts)
    moved = scaled_scene(scene, scale, (shift, -shift, shift))
    fast, _, _ = compare(moved, pts * scale + np.array([shift, -shift, shift]), f"hard: {path.stem} x{scale:g} +{shift:g}")
    assert np.count_nonzero(fast != unit) <= 0.001 * fast.size  # the same answers, up to ties


@settings(max_examples=25, deadline=None)
@given(case=st.sampled_from(CASES), seed=st.integers(0, 2**31), amount=st.floats(1e-9, 0.2))
def test_hard_cases_randomly_perturbed(case, seed, amount):
    """Random variations of each hard case: occluder vertices moved by up to ``amount``."""
    import dataclasses

    scene = lb.load_scene(case)
    rng = np.random.default_rng(seed)
    meshes = list(scene.meshes)
    occ = meshes[1]
    meshes[1] = dataclasses.replace(occ, vertices=occ.vertices + rng.uniform(-amount, amount, occ.vertices.shape),
                                    normals=None)
    varied = dataclasses.replace(scene, meshes=meshes)
    compare(varied, points_for(case, scene)[::3], "hard cases, perturbed (hypothesis)", b_values=(1, 16, 64))


def test_a_lamp_inside_a_room_uses_the_near_window_and_stays_exact():
    """Walls beside and a ceiling behind the light: one perspective window cannot hold them."""
    scene = lb.load_scene(HARD.parent / "scenes" / "lamp_in_room.toml")
    setup = lb.ShadowSetup(scene, 0, 64)
    assert setup.buffer.d_split > 0 and len(setup.buffer.near_items) > 0
    pts = sample_receivers(scene, 1500, seed=5)
    _, _, occ = compare(scene, pts, "lamp in a room")
    assert (occ == 0).any() and ((occ > 0) & (occ < 1)).any() and (occ == 1).any()
    # a light far from its scene needs no near window
    far = lb.ShadowSetup(lb.load_scene(HARD.parent / "scenes" / "paper_like.toml"), 0, 64).buffer
    assert far.d_split == 0 and len(far.near_items) == 0


def test_a_light_level_with_a_ground_plane_is_exact():
    """The ground crosses the light's plane: its part behind the light is ignored, the rest near it
    goes to the near window."""
    from lightbuffer_viz.scene.primitives import box, plane

    light = lb.AreaLight.disk((9, 0, 0.5), (0, 0, 0), 0.5, luxels=12)
    scene = lb.Scene([plane(size=(20, 20), resolution=(6, 6)), box((2, 0, 0.5), (1, 3, 1))], [light])
    pts = np.c_[np.random.default_rng(4).uniform(-9, 9, (1500, 2)), np.full(1500, 1e-3)]
    compare(scene, pts, "light level with the ground")


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_fields_and_renders_of_every_hard_case(path):
    """What the CLI and the GUI do with a scene works on every hard case: subdivided receiver fields
    (vertices of zero-area triangles have no normal) equal the reference, and an S = 4 render is finite."""
    from lightbuffer_viz.fields import scene_field
    from lightbuffer_viz.render import RenderSettings, render

    scene = lb.load_scene(path)
    b = scene.bounds(with_lights=False)
    field, _ = scene_field(scene, 16, max_edge=float(np.linalg.norm(b[1] - b[0])) / 40)
    pts = receiver_points(field)
    pick = np.random.default_rng(1).choice(len(pts), min(300, len(pts)), replace=False)
    for k in range(len(scene.lights)):
        occ = np.asarray(field.point_data[f"occlusion_{k}"])[pick]
        ref = smooth_reference(scene, field, k, "reference", pick)
        n = scene.lights[k].n_luxels
        assert np.abs(occ - ref).max() <= 1.0 / n + 1e-12  # a luxel at most, on a tie
        assert np.mean(np.abs(occ - ref) > 1e-12) < 0.02
    res = render(scene, RenderSettings(sampling=4, lb_resolution=16))
    assert np.isfinite(res.linear).all() and ((res.occlusion >= 0) & (res.occlusion <= 1)).all()
