"""Views: classification, combined heatmap, light buffer — images and the numbers behind them."""

import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz.fields import scene_field
from lightbuffer_viz.scene.mesh import Mesh

pv = pytest.importorskip("pyvista")

from lightbuffer_viz.viz import common  # noqa: E402
from lightbuffer_viz.viz.classification import classification_plotter, state_shares  # noqa: E402
from lightbuffer_viz.viz.heatmap import heatmap_plotter, mean_occlusion  # noqa: E402
from lightbuffer_viz.viz.lightbuffer_view import lightbuffer_plotter  # noqa: E402
from lightbuffer_viz.views import ViewOptions, lightbuffer_inputs, penumbra_point  # noqa: E402

SIZE = (600, 450)


@pytest.fixture(scope="module")
def scene():
    return lb.load_scene("data/scenes/sphere_on_plane.toml")


@pytest.fixture(scope="module")
def field(scene):
    return scene_field(scene, 64, max_edge=0.3)[0]


@pytest.fixture(scope="module")
def two_lights(scene):
    fill = lb.AreaLight.disk((5.0, -2.0, 9.0), (0.0, 0.0, 1.0), 0.5, luxels=8, name="fill")
    s = lb.Scene(scene.meshes, [scene.lights[0], fill], camera=scene.camera, name="sphere-two-lights")
    return s, scene_field(s, 64, max_edge=0.3)[0]


def _actor_data(plotter, name, renderer):
    plotter.subplot(*renderer)
    return plotter.renderer.actors[name].mapper.dataset


# ------------------------------------------------------------------ classification
def test_classification_image(scene, field, verify_image_cache):
    p = classification_plotter(scene, field, window_size=SIZE)
    p.show()


def test_classification_numbers(scene, field):
    p = classification_plotter(scene, field, window_size=SIZE)
    state = np.asarray(field["state_0"])
    # area shares, independently: each triangle's area (PyVista's cell sizes) split among its three vertices
    area = np.asarray(field.compute_cell_sizes(length=False, volume=False).cell_data["Area"])
    faces = np.asarray(field.regular_faces)
    want = [sum(float(np.sum(area * (state[faces[:, c]] == s))) for c in range(3)) / (3 * area.sum())
            for s in (0, 1, 2)]
    assert np.allclose(state_shares(field, 0), want) and np.isclose(sum(want), 1.0)
    assert 0 < want[1] < 1 and 0 < want[2] < 1  # the scene really has a penumbra and an umbra
    p.subplot(0, 1)  # the legend is under the overview, off the main view's shadows
    labels = p.renderer.actors["legend"].lbviz_labels
    for (_, name, _), label, share in zip(common.STATES, labels, want):
        assert label.split()[0] == name
        assert float(label.split()[1]) == pytest.approx(100 * share, abs=0.05)
    drawn = _actor_data(p, "receivers", (0, 0))
    assert np.array_equal(np.asarray(drawn["state"]), state.astype(float))
    # the light is drawn in the overview: all its luxels and its outline
    lux = _actor_data(p, "light_luxels", (0, 1))
    assert lux.n_cells == scene.lights[0].n_luxels
    p.close()


def test_classification_second_light(two_lights):
    s, f = two_lights
    p = classification_plotter(s, f, light="fill", window_size=SIZE)
    drawn = _actor_data(p, "receivers", (0, 0))
    assert np.array_equal(np.asarray(drawn["state"]), np.asarray(f["state_1"]).astype(float))
    p.close()


# ------------------------------------------------------------------ heatmap
def test_heatmap_combined_image(two_lights, verify_image_cache):
    s, f = two_lights
    p = heatmap_plotter(s, f, window_size=(900, 450), combined=True)
    p.show()


def test_heatmap_combined_numbers(two_lights, scene, field):
    s, f = two_lights
    p = heatmap_plotter(s, f, window_size=(900, 450), combined=True)
    drawn = p.renderer.actors["receivers"].mapper.dataset
    want = 0.5 * (np.asarray(f["occlusion_0"]) + np.asarray(f["occlusion_1"]))
    assert np.allclose(drawn["occlusion_mean"], want) and np.allclose(mean_occlusion(s, f), want)
    assert "mean occlusion over the 2 lights" in next(iter(p.scalar_bars.keys()))
    p.close()
    # the per-light view still works (the CLI uses it), and one light "combined" is that light
    heatmap_plotter(scene, field, window_size=SIZE).close()
    p = heatmap_plotter(scene, field, window_size=SIZE, combined=True)
    assert np.array_equal(p.renderer.actors["receivers"].mapper.dataset["occlusion_mean"], field["occlusion_0"])
    p.close()


# ------------------------------------------------------------------ light buffer
@pytest.fixture(scope="module")
def lbview(scene):
    """The default point and the light-buffer engine's explanation of it (the walk the light-buffer view draws)."""
    point = penumbra_point(scene, 0)
    return point, lb.ShadowSetup(scene, 0, 64, engine="lightbuffer").explain(point)


def _lightbuffer_view(scene, point, **kw):
    """The light-buffer view as ``lbviz view`` draws it: the registry's inputs for ``point``, then the view."""
    inputs = lightbuffer_inputs(scene, ViewOptions(light=0, point=point))
    return lightbuffer_plotter(scene, inputs.setup, inputs.explanation, inputs.point, **kw)


def test_lightbuffer_image(scene, lbview, verify_image_cache):
    p = _lightbuffer_view(scene, lbview[0], window_size=(900, 520))  # two panels: a bit wider
    p.show()


def test_default_point_in_penumbra(scene, lbview):
    point, info = lbview
    occ = lb.occlusion(scene, [point])[0]
    assert 0.0 < occ < 1.0 and info.occlusion == pytest.approx(occ)


def test_lightbuffer_numbers(scene, lbview):
    point, info = lbview
    p = _lightbuffer_view(scene, point, window_size=SIZE)
    setup = p.lbviz_setup
    # the view draws the light buffer's walk, whatever the default engine is
    assert setup.engine == "lightbuffer" and p.lbviz_explanation.engine == "lightbuffer"
    assert len(p.lbviz_explanation.regions) > 0 and min(p.lbviz_explanation.neighbourhood) >= 0
    assert np.array_equal(p.lbviz_explanation.candidates, info.candidates)
    # highlighted triangles + the ground's culled ones (drawn neutral) == info.candidates, and the highlighted
    # ones' roles follow scanned / covering
    cand = _actor_data(p, "candidates", (0, 1))
    ids = np.asarray(cand["triangle_id"])
    p.subplot(0, 1)
    ground = p.renderer.actors["ground"].mapper.dataset if "ground" in p.renderer.actors else pv.PolyData()
    gids = np.asarray(ground["triangle_id"]) if ground.n_cells else np.zeros(0, np.int64)
    assert np.all(setup.tri_mesh[gids] == 0) and not np.isin(gids, info.scanned).any()  # mesh 0: the ground
    assert cand.n_cells + ground.n_cells == len(info.candidates)
    assert np.array_equal(np.sort(np.concatenate([ids, gids])), np.sort(info.candidates))
    role = np.asarray(cand["role"])
    assert np.array_equal(role == 2, np.isin(ids, info.covering))
    assert np.array_equal(role >= 1, np.isin(ids, info.scanned))
    assert set(info.covering) <= set(info.scanned) <= set(info.candidates)
    # the drawn triangles are the engine's triangles
    assert np.allclose(cand.points.reshape(-1, 3, 3), setup.tris_world[ids])
    rest = _actor_data(p, "casters", (0, 1))
    assert rest.n_cells + cand.n_cells + ground.n_cells == len(setup.tris_world)
    # region colours == list lengths (the drawn cells carry their (ix, iy))
    grid = _actor_data(p, "regions", (0, 0))
    ll = setup.buffer.list_lengths
    assert np.array_equal(grid["list_length"], ll[grid["iy"], grid["ix"]])
    ix0, ix1, iy0, iy1 = info.neighbourhood
    assert grid["ix"].min() <= ix0 and grid["ix"].max() >= ix1
    assert grid["iy"].min() <= iy0 and grid["iy"].max() >= iy1
    visited = _actor_data(p, "visited", (0, 0))
    assert np.array_equal(np.column_stack([visited["ix"], visited["iy"]]), info.regions)
    # luxels coloured by the point's visibility
    lux = _actor_data(p, "light_luxels", (0, 1))
    assert np.array_equal(lux["visible"].astype(bool), info.visible)
    p.close()


def _only(scene, keep):
    """A scene whose only mesh is the caster triangles ``keep`` (indices into ``tris_world``)."""
    tris, _ = scene.caster_triangles()
    t = tris[np.asarray(keep, np.int64)].reshape(-1, 3)
    mesh = Mesh(t, np.arange(len(t)).reshape(-1, 3), name="casters")
    return lb.Scene([mesh], scene.lights, camera=scene.camera, name="subset")


def test_explain_against_brute_force(scene, lbview):
    """Brute force (reference, every triangle x every luxel) on scenes with triangles removed."""
    point, info = lbview
    n = len(lb.ShadowSetup(scene, 0, 64).tris_world)
    full = lb.visible_luxels(scene, [point], method="reference")[0]
    assert np.array_equal(full, info.visible)
    # the covering triangles alone hide exactly what the whole scene hides (so do the candidates)
    for keep in (info.covering, info.candidates):
        vis = lb.visible_luxels(_only(scene, keep), [point], method="reference")[0]
        assert np.array_equal(vis, full)
    # every triangle whose removal changes the point's visibility is in ``covering``: probe
    # covering ones, examined non-covering ones and never-examined ones, in the full scene
    # (where the sphere's two layers usually hide the same luxels) and among the covering ones alone
    rng = np.random.default_rng(1)
    others = np.setdiff1d(np.arange(n), info.candidates)
    probe = np.concatenate([info.covering[:5], np.setdiff1d(info.candidates, info.covering)[:3],
                            rng.choice(others, 3, replace=False)])
    for t in probe:
        vis = lb.visible_luxels(_only(scene, np.delete(np.arange(n), t)), [point], method="reference")[0]
        if not np.array_equal(vis, full):
            assert t in info.covering, f"removing triangle {t} changes the point's visibility"
    changed = 0
    for j in range(min(6, len(info.covering))):
        vis = lb.visible_luxels(_only(scene, np.delete(info.covering, j)), [point], method="reference")[0]
        changed += not np.array_equal(vis, full)
    assert changed > 0  # some covering triangle is the only one hiding a luxel: the probe is not vacuous


def test_explain_clusters_against_brute_force(scene, lbview):
    """The clusters engine's explanation of the same point: the same luxels, and its ``hiding`` triangles (filled
    clusters that hid a luxel, leaf triangles that did) alone hide what the whole scene hides (brute force)."""
    point, lb_info = lbview
    info = lb.ShadowSetup(scene, 0, 64, engine="clusters").explain(point)
    full = lb.visible_luxels(scene, [point], method="reference")[0]
    assert info.engine == "clusters" and np.array_equal(info.visible, full) and np.array_equal(full, lb_info.visible)
    assert len(info.clusters) > 0 and len(info.regions) == 0 and info.neighbourhood == (-1, -1, -1, -1)
    vis = lb.visible_luxels(_only(scene, info.hiding), [point], method="reference")[0]
    assert np.array_equal(vis, full)
    # the leaf triangles handled one by one are not in any filled cluster
    assert not set(np.concatenate(info.cluster_triangles).tolist()) & set(info.candidates.tolist())


def test_region_axes_get_round_steps():
    """The light-buffer panel's region-index ticks: a 1-2-5 step giving at most 6 intervals, the smallest such."""
    from lightbuffer_viz.viz.lightbuffer_view import region_step

    for n in range(1, 300):
        step = region_step(n)
        mant = step / 10 ** int(np.floor(np.log10(step)))
        assert mant in (1, 2, 5) and -(-n // step) <= 6, (n, step)
        smaller = [m * 10 ** k for k in range(4) for m in (1, 2, 5) if m * 10 ** k < step]
        assert all(-(-n // s) > 6 for s in smaller), (n, step)


def test_the_zoomed_regions_start_and_end_on_the_step(scene, lbview):
    """The panel's shown regions end on multiples of the tick step (or the grid's edge) and hold the point's
    neighbourhood."""
    from lightbuffer_viz.viz.lightbuffer_view import region_step, zoom_range

    setup, info = lb.ShadowSetup(scene, 0, 64, engine="lightbuffer"), lbview[1]
    b = setup.buffer.resolution
    ranges = zoom_range(setup.buffer, info)
    for axis, (lo, hi) in enumerate(ranges):
        step = region_step(hi - lo + 1)
        assert lo % step == 0 and ((hi + 1) % step == 0 or hi == b - 1)
        assert 0 <= lo <= hi < b
        n_lo, n_hi = info.neighbourhood[2 * axis:2 * axis + 2]
        assert lo <= n_lo <= n_hi <= hi
