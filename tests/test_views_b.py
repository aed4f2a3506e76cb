"""Luxels, sampling and render views: image regression (pytest-pyvista) and the numbers behind each picture."""

import dataclasses
import re

import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz.engine.adaptive import PASS_NAMES
from lightbuffer_viz.engine.hierarchy_occlusion import STAT_CLUSTERS, STAT_EDGES
from lightbuffer_viz.render import RenderSettings, render
from lightbuffer_viz.scene.variants import scene_with_lights, with_pattern
from lightbuffer_viz.views import ViewOptions, luxels_inputs, penumbra_point
from lightbuffer_viz.viz import luxels_view, render_view, sampling
from tests.naive_fill import covered

pytest.importorskip("pytest_pyvista")

SCENE = "data/scenes/sphere_on_plane.toml"


@pytest.fixture(scope="module")
def scene():
    return lb.load_scene(SCENE)


@pytest.fixture(scope="module")
def small(scene):
    return dataclasses.replace(scene, camera=dataclasses.replace(scene.camera, width=96, height=96))


@pytest.fixture(scope="module")
def result(small):
    return render(small, RenderSettings(sampling=8))


def _title(renderer):
    return renderer.actors["title"].GetText(2)


# ----------------------------------------------------------------------------- luxels view
def test_default_point_is_in_penumbra(scene):
    pt = penumbra_point(scene, 0)
    occ = lb.occlusion(scene, [pt])[0]
    assert 0.0 < occ < 1.0


def test_pattern_twin_keeps_frame_and_grid(scene):
    light = scene.lights[0]
    twin = with_pattern(light, "jittered")
    assert twin.pattern == "jittered" and light.pattern == "grid"
    for a in ("center", "u", "v", "w", "cell_origin", "cell_size", "mask"):
        np.testing.assert_allclose(getattr(twin, a), getattr(light, a), atol=1e-12)
    assert twin.radius == light.radius and twin.name == light.name
    assert not np.allclose(twin.luxel_offsets(), light.luxel_offsets())  # the samples did move
    assert with_pattern(light, "grid") is light


def _check_luxels_panel(scene, point, p, col, pattern, engine):
    """One viewport of the luxel view against the engine's own answer, computed independently of the view;
    returns that explanation."""
    twin = with_pattern(scene.lights[0], pattern)
    sub = scene_with_lights(scene, [twin])
    setup = lb.ShadowSetup(sub, 0, 64, engine=engine)
    info = setup.explain(point)
    assert twin.pattern == pattern and info.engine == engine
    ren = p.renderers[col]
    assert p.explanations[col].engine == engine
    # luxel squares: one per luxel, coloured visible / hidden exactly as the engine says
    lux = ren.actors["luxels"].mapper.dataset
    assert lux.n_cells == info.visible.size
    colours = np.asarray(lux.cell_data["colour"])
    vis_rgb = sampling.hex_rgb(luxels_view.VISIBLE_COLOUR)
    hid_rgb = sampling.hex_rgb(luxels_view.HIDDEN_COLOUR)
    np.testing.assert_array_equal(np.all(colours == vis_rgb, axis=1), info.visible)
    np.testing.assert_array_equal(np.all(colours == hid_rgb, axis=1), ~info.visible)
    np.testing.assert_array_equal(np.asarray(lux.cell_data["visible"]).astype(bool), info.visible)
    # ... and they are the brute-force answer
    np.testing.assert_array_equal(info.visible, setup.reference_visible(point[None])[0])
    # the squares sit at the luxels of this pattern, on the light's plane
    centres = np.asarray(lux.points).reshape(-1, 4, 3).mean(axis=1)
    np.testing.assert_allclose(centres, twin.luxel_positions(), atol=1e-9 * scene.size)
    # one drawn polygon per triangle projected one by one, at the engine's projected vertices
    occ = ren.actors["occluders"].mapper.dataset
    assert occ.n_cells == len(info.scanned) == len(info.polygons) > 0
    for k in (0, len(info.polygons) - 1):
        poly = info.polygons[k]
        want = twin.center + poly[:, :1] * twin.u + poly[:, 1:] * twin.v
        np.testing.assert_allclose(np.asarray(occ.get_cell(k).points), want, atol=2e-3 * twin.radius)
    # what the view drew accounts for every hidden luxel and for no visible one: a luxel is hidden iff a drawn
    # cluster outline winds around it (nonzero rule) or a drawn polygon holds it
    drawn_outlines = []
    if "cluster_outlines" in ren.actors:
        lines = ren.actors["cluster_outlines"].mapper.dataset
        seg = np.asarray(lines.points).reshape(-1, 2, 3) - twin.center
        xy = np.stack([seg @ twin.u, seg @ twin.v], axis=-1)  # back to light-plane coordinates
        ids = np.asarray(lines.cell_data["cluster"])
        drawn_outlines = [xy[ids == k] for k in range(len(info.clusters))]
    drawn_polys = []
    for k in range(occ.n_cells):
        q = np.asarray(occ.get_cell(k).points) - twin.center
        drawn_polys.append(np.column_stack([q @ twin.u, q @ twin.v]))
    # triangles tested against a few luxels' segments, drawn by their images on the luxels' rectangle (a tested
    # triangle of a leaf whose footprint holds live luxels may itself have no image there: nothing to draw)
    images = [q for q in info.tested_polygons if len(q) >= 3]
    assert ("tested" in ren.actors) == bool(images)
    if images:
        tested = ren.actors["tested"].mapper.dataset
        assert tested.n_cells == len(images)
        for k in range(tested.n_cells):
            q = np.asarray(tested.get_cell(k).points) - twin.center
            drawn_polys.append(np.column_stack([q @ twin.u, q @ twin.v]))
    hidden = covered(twin.luxel_offsets(), drawn_outlines, drawn_polys)
    np.testing.assert_array_equal(hidden, ~info.visible)
    # the title's numbers: the engine's visible count (by the bulk path too)
    title = _title(ren)
    m = re.search(r"^(\w+) luxels: (\d+) / (\d+) visible, occlusion ([0-9.]+)", title)
    assert m, title
    assert m.group(1) == pattern
    n_vis = int(np.count_nonzero(setup.visible([point])[0]))
    assert int(m.group(2)) == n_vis == int(np.count_nonzero(info.visible))
    assert int(m.group(3)) == twin.n_luxels
    assert float(m.group(4)) == pytest.approx(lb.occlusion(sub, [point])[0], abs=5e-4 + 1e-9)  # (3 decimals shown)
    labels = sampling.legend_labels(ren.actors["legend"])
    assert labels[0] == f"visible luxel ({n_vis})"
    if engine == "clusters":
        n_edges = sum(len(o) for o in info.cluster_outlines)
        assert n_edges == info.stats[STAT_EDGES] and len(info.clusters) == info.stats[STAT_CLUSTERS] > 0
        assert (f"{len(info.clusters)} clusters filled ({n_edges} edges), {len(info.candidates)} leaf triangles:\n"
                f"{len(info.scanned)} projected, {len(info.tested)} tested against a few luxels, "
                f"{len(info.candidates) - len(info.scanned) - len(info.tested)} skipped\n") in title
        assert labels[2] == f"cluster outline (filled by winding number) ({len(info.clusters)})"
        assert labels[3] == f"leaf triangle projected from the point ({len(info.scanned)})"
        if len(info.tested):
            assert labels[4] == f"leaf triangle tested against the few luxels it could hide ({len(info.tested)})"
        # the outlines drawn are the engine's, edge for edge, in world space on the light's plane
        np.testing.assert_allclose(np.vstack(drawn_outlines), np.vstack(info.cluster_outlines), atol=2e-3 * twin.radius)
        assert lines.n_cells == n_edges
    else:
        assert "cluster_outlines" not in ren.actors and not info.clusters.size
        assert f"{len(info.candidates)} candidate triangles, {len(info.scanned)} projected" in title
        assert labels[2] == f"occluder projected from the point ({len(info.scanned)})"
        assert len(labels) == 3
    return info


def test_luxels_view(scene, verify_image_cache):
    """The default engine (clusters): luxels, filled clusters' outlines and leaf triangles."""
    point = penumbra_point(scene, 0)
    inputs = luxels_inputs(scene, ViewOptions(light=0, point=point))  # as lbviz view computes them
    p = luxels_view.luxels_plotter(inputs.lights, inputs.explanations, point, window_size=(1000, 500))
    for col, pattern in enumerate(luxels_view.PATTERNS):
        _check_luxels_panel(scene, point, p, col, pattern, "clusters")
    p.show()


def test_luxels_view_lightbuffer(scene, verify_image_cache):
    """engine="lightbuffer": the light buffer's projected triangles, no cluster drawn."""
    point = penumbra_point(scene, 0)
    inputs = luxels_inputs(scene, ViewOptions(light=0, point=point), engine="lightbuffer")
    p = luxels_view.luxels_plotter(inputs.lights, inputs.explanations, point, window_size=(1000, 500))
    infos = [_check_luxels_panel(scene, point, p, col, pattern, "lightbuffer")
             for col, pattern in enumerate(luxels_view.PATTERNS)]
    # both engines hide the same luxels (the clusters engine's view is checked above)
    for col, info in enumerate(infos):
        twin = with_pattern(scene.lights[0], luxels_view.PATTERNS[col])
        other = lb.ShadowSetup(scene_with_lights(scene, [twin]), 0, 64, engine="clusters").explain(point)
        np.testing.assert_array_equal(info.visible, other.visible)
    p.show()


# ----------------------------------------------------------------------------- sampling view
def test_sampling_view(result, verify_image_cache):
    p = sampling.sampling_plotter(result, 0, window_size=(900, 600))
    passes = result.passes[0]
    labels = sampling.legend_labels(p.renderer.actors["legend"])
    assert len(labels) == len(PASS_NAMES)
    counts = {}
    for label in labels:
        m = re.match(r"^(.+?)(?:, unlit or background)?: ([0-9,]+) px$", label)
        assert m, label
        counts[PASS_NAMES.index(m.group(1))] = int(m.group(2).replace(",", ""))
    for code in range(len(PASS_NAMES)):
        assert counts[code] == np.count_nonzero(passes == code), PASS_NAMES[code]
    assert sum(counts.values()) == passes.size
    # every exactly computed pixel is painted in its pass's colour
    img = sampling.mesh_image(p.renderer.actors["image"].mapper.dataset)
    assert img.shape[:2] == passes.shape
    for code, colour in sampling.PASS_COLOURS.items():
        assert np.all(img[passes == code] == sampling.hex_rgb(colour))
    title = _title(p.renderer)
    assert "S = 8" in title
    assert f"{result.evaluations[0]:,} exact occlusion evaluations" in title
    share = 100 * result.evaluations[0] / np.count_nonzero(result.surface >= 0)
    assert f"{share:.1f}%" in title
    # the exact evaluations are the non-interpolated pixels (each computed once)
    assert result.evaluations[0] == np.count_nonzero(passes != 0)
    p.show()


def test_sampling_view_crop(result, verify_image_cache):
    crop = (30, 54, 40, 64)
    p = sampling.sampling_plotter(result, 0, crop=crop, window_size=(900, 600))
    grid = p.renderer.actors["image"].mapper.dataset
    img = sampling.mesh_image(grid)
    full = sampling.pass_image(result, 0)
    np.testing.assert_array_equal(img, full[30:54, 40:64])  # nearest neighbour: the very pixels
    assert grid.n_cells == 24 * 24
    labels = sampling.legend_labels(p.renderer.actors["legend"])
    want = np.count_nonzero(result.passes[0][30:54, 40:64] == 1)
    assert labels[0] == f"{PASS_NAMES[1]}: {want:,} px"
    p.show()


def test_image_mesh_roundtrip():
    rng = np.random.default_rng(0)
    img = rng.integers(0, 256, (5, 7, 3), dtype=np.uint8)
    grid = sampling.image_mesh(img)
    np.testing.assert_array_equal(sampling.mesh_image(grid), img)
    # top-left pixel is the cell at the top-left (x small, y large)
    c = grid.cell_centers().points
    top_left = np.argmin(c[:, 0] - c[:, 1])
    np.testing.assert_array_equal(np.asarray(grid.cell_data["rgb"])[top_left], img[0, 0])


# ----------------------------------------------------------------------------- render view
def test_render_view(small, result, verify_image_cache):
    from lightbuffer_viz.fields import scene_field

    field, _ = scene_field(small, max_edge=small.size / 32)
    p = render_view.render_plotter(small, result, field, window_size=(1000, 500))
    left = p.renderers[0].actors["image"].mapper.dataset
    np.testing.assert_array_equal(sampling.mesh_image(left), result.image)
    right = p.renderers[1].actors["receivers"].mapper.dataset
    rgb = np.asarray(right.point_data["rgb"])
    assert rgb.dtype == np.uint8 and rgb.shape == (field.n_points, 3)
    np.testing.assert_array_equal(rgb, render_view.vertex_colours(small, field))
    # shadows: on the ground, umbra vertices are darker than lit ones facing the light the same way
    state = np.asarray(field.point_data["state_0"])
    ground = np.zeros(field.n_points, bool)
    faces = np.asarray(field.regular_faces)
    ground[faces[np.asarray(field.cell_data["mesh_id"]) == 0].ravel()] = True
    lum = rgb.astype(float).mean(axis=1)
    assert (ground & (state == 2)).any() and (ground & (state == 0)).any()
    assert lum[ground & (state == 2)].max() < lum[ground & (state == 0)].min()
    p.show()


def test_vertex_colours_match_the_renderer(small):
    """Per-vertex shading with zero occlusion equals the renderer's shading function on the same points."""
    import pyvista as pv

    from lightbuffer_viz.engine.shading import encode_srgb8
    from lightbuffer_viz.render import shade_surface

    pts = np.array([[1.0, 2.0, 0.0], [-2.0, -1.0, 0.0], [0.0, 0.0, 2.5]])
    normals = np.array([[0, 0, 1.0], [0, 0, 1.0], [0, 0, 1.0]])
    pd = pv.PolyData(pts, np.array([3, 0, 1, 2]))
    pd.point_data["Normals"] = normals
    pd.cell_data["mesh_id"] = np.array([1], np.int32)
    pd.point_data["occlusion_0"] = np.array([0.0, 0.5, 1.0])
    got = render_view.vertex_colours(small, pd)
    lin = shade_surface(small, pts[None], normals[None], np.ones((1, 3), np.int32), np.asarray(small.camera.eye, float),
                        np.array([[[0.0, 0.5, 1.0]]]))
    want = np.empty(lin.shape, np.uint8)
    encode_srgb8(lin, want)
    np.testing.assert_array_equal(got, want[0])
    assert got[0].sum() > got[1].sum() > got[2].sum()


# ----------------------------------------------------------------------------- terminator view
def test_terminator_view_draws_both_fields_and_their_shadowed_curved_area():
    """The two panels draw the given fields' occlusion as they are; each caption's share of the curved
    area in shadow is computed here from the triangles' areas."""
    from lightbuffer_viz.fields import occlusion_field
    from lightbuffer_viz.viz.heatmap import terminator_plotter

    scene = lb.load_scene("data/scenes/sphere_on_plane.toml")
    sphere = next(m for m in scene.meshes if m.name == "sphere")
    smooth = occlusion_field(sphere, scene, refine=False)
    faceted = occlusion_field(sphere, scene, refine=False, terminator="none")
    p = terminator_plotter(scene, faceted, smooth, window_size=(800, 400))
    for col, field in enumerate((faceted, smooth)):
        drawn = p.renderers[col].actors["receivers"].mapper.dataset
        np.testing.assert_array_equal(drawn["occlusion_0"], field["occlusion_0"])
        f = np.asarray(field.regular_faces)
        pts = np.asarray(field.points)
        area = 0.5 * np.linalg.norm(np.cross(pts[f[:, 1]] - pts[f[:, 0]], pts[f[:, 2]] - pts[f[:, 0]]), axis=1)
        shadowed = np.asarray(field["state_0"])[f] > 0  # (F, 3): a third of each triangle per corner
        want = 100 * (area[:, None] * shadowed).sum() / (3 * area.sum())
        text = p.renderers[col].actors["title"].GetText(2)
        assert f"{want:.1f}% of the curved surfaces' area in shadow" in text, text
    # the faceted terminator shadows more of the sphere's lit side than the smooth one: not the same field
    assert not np.array_equal(faceted["occlusion_0"], smooth["occlusion_0"])
