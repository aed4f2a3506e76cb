"""Explanations of distant lights (docs/design.md §14): ``ShadowSetup.explain`` records the walk of the per-point
virtual finite light on ``d = 0``; its visible luxels are the ray reference's, and its projected polygons, in
tangent coordinates, cover exactly the hidden luxels' directions."""

import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz import AreaLight, Scene
from lightbuffer_viz.engine.light_space import to_light
from lightbuffer_viz.scene.mesh import Mesh
from lightbuffer_viz.scene.primitives import plane, sphere


def sun_scene(pattern="jittered", angle=4.0, direction=(0.35, -0.25, 1.0)):
    """A fine sphere (clusters to fill) and a few loose triangles (leaves) over a ground, under a distant light."""
    rng = np.random.default_rng(5)
    centres = rng.uniform([-2.5, -2.5, 0.6], [2.5, 2.5, 1.6], (12, 1, 3))
    tri = centres + rng.normal(0, 0.35, (12, 3, 3))
    loose = Mesh(tri.reshape(-1, 3), np.arange(36).reshape(-1, 3), name="loose")
    ball = sphere(center=(0.0, 0.0, 1.6), radius=0.8, resolution=(48, 24))
    ground = plane(center=(0, 0, 0), size=(8, 8))
    light = AreaLight.distant(direction, angle, luxels=16, pattern=pattern, seed=3, name="sun")
    return Scene(meshes=[ground, ball, loose], lights=[light])


def winding(q, segments):
    """(L,) winding numbers about points ``q`` (L, 2) of directed segments (E, 2, 2) (rightward ray from q)."""
    a, b = segments[:, 0][None], segments[:, 1][None]  # (1, E, 2)
    qx, qy = q[:, None, 0], q[:, None, 1]
    up = (a[..., 1] <= qy) & (b[..., 1] > qy)
    down = (b[..., 1] <= qy) & (a[..., 1] > qy)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = a[..., 0] + (qy - a[..., 1]) * (b[..., 0] - a[..., 0]) / (b[..., 1] - a[..., 1])
    right = x > qx
    return (np.where(up & right, 1, 0) - np.where(down & right, 1, 0)).sum(axis=1)


def ring(poly):
    """(m, 2) polygon -> (m, 2, 2) its closed chain of edges."""
    poly = np.asarray(poly, float)
    return np.stack([poly, np.roll(poly, -1, axis=0)], 1)


def covered(info, tau):
    """(L,) whether each tangent-coordinate sample lies in a projected polygon, a tested triangle's image or a
    filled cluster's outline (nonzero winding), as drawn by the luxel view."""
    hit = np.zeros(len(tau), bool)
    for poly in list(info.polygons) + list(info.tested_polygons):
        if len(poly) >= 3:
            hit |= winding(tau, ring(poly)) != 0
    for outline in info.cluster_outlines:
        hit |= winding(tau, np.asarray(outline, float).reshape(-1, 2, 2)) != 0
    return hit


def pick_points(setup, ref, pts):
    """Three penumbra points (the one with the most fills first), two umbra and two lit points."""
    vis = ref.mean(axis=1)
    pen = np.flatnonzero((vis > 0.15) & (vis < 0.85))
    umbra, lit = np.flatnonzero(vis == 0), np.flatnonzero(vis == 1)
    assert len(pen) >= 3 and len(umbra) >= 2 and len(lit) >= 2
    fills = setup.rows(pts[pen])[1][:, 3]
    pen = pen[np.argsort(-fills, kind="stable")]
    return list(pen[:3]) + list(umbra[:2]) + list(lit[:2])


def ground_points(n=600, seed=1):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-3.5, 3.5, (n, 2)), np.full(n, 1e-4)])


@pytest.mark.parametrize("pattern", ["grid", "jittered"])
def test_explanations_of_a_distant_light_equal_the_ray_reference_and_cover_exactly_the_hidden_luxels(pattern):
    scene = sun_scene(pattern)
    setup = lb.ShadowSetup(scene)
    pts = ground_points()
    ref = setup.reference_visible(pts)
    tau = scene.lights[0].luxel_offsets()
    kinds = set()
    for i in pick_points(setup, ref, pts):
        info = setup.explain(pts[i])
        np.testing.assert_array_equal(info.visible, ref[i], err_msg=f"point {i}: visible luxels")
        assert info.occlusion == pytest.approx(1.0 - ref[i].mean())
        hit = covered(info, tau)
        # every hidden luxel lies under what the walk projected, and no visible one does
        np.testing.assert_array_equal(hit, ~ref[i], err_msg=f"point {i}: polygons against the hidden luxels")
        if len(info.clusters):
            kinds.add("filled")
        if len(info.scanned):
            kinds.add("scanned")
        if len(info.tested):
            kinds.add("tested")
    assert {"filled", "scanned"} <= kinds, f"the points exercise only {kinds}"


def test_a_distant_explanation_gives_the_virtual_luxels_on_the_frame_plane():
    """The virtual luxels are (a_p, b_p) + d_p τ, and the segments to them cross what the rays cross."""
    from lightbuffer_viz.engine.reference import reference_visibility

    scene = sun_scene("grid")
    setup = lb.ShadowSetup(scene)
    pts = ground_points(200, 4)
    ref = setup.reference_visible(pts)
    i = pick_points(setup, ref, pts)[0]
    info = setup.explain(pts[i])
    local = to_light(pts[i], setup.frame)
    tau = scene.lights[0].luxel_offsets()
    np.testing.assert_allclose(info.virtual_luxels, local[:2] + local[2] * tau, rtol=0, atol=1e-12 * scene.size)
    np.testing.assert_allclose(info.screen, local[:2])
    f = setup.frame
    ends = f.center + info.virtual_luxels[:, :1] * f.u + info.virtual_luxels[:, 1:] * f.v
    seg = np.empty((1, len(ends)), bool)
    reference_visibility(pts[i:i + 1], ends, setup.tris_world, f.center, f.w, seg)
    np.testing.assert_array_equal(seg[0], info.visible)
    # the finite light's explanations keep no virtual luxels
    finite = lb.ShadowSetup(Scene(scene.meshes, [AreaLight.disk((0, 0, 6), (0, 0, 0), 0.5, luxels=8)]))
    assert finite.explain(pts[i]).virtual_luxels is None


def test_a_point_beyond_every_caster_is_explained_as_seeing_the_whole_sun():
    scene = sun_scene("grid")
    setup = lb.ShadowSetup(scene)
    beyond = scene.center + 3 * scene.size * scene.lights[0].direction
    info = setup.explain(beyond)
    assert info.visible.all() and info.occlusion == 0.0
    assert len(info.nodes) == 0 and len(info.polygons) == 0


# ------------------------------------------------------------------ the views
def _drawn_xy(ds, light):
    """Drawn world points of a luxel-view actor back to the light's drawing coordinates (u, v; degrees)."""
    q = np.asarray(ds.points).reshape(-1, 3)
    return np.column_stack([q @ light.u, q @ light.v])


def test_the_luxel_view_draws_a_distant_light_on_its_tangent_plane_in_degrees():
    """Luxels at (180/π) τ, coloured by the ray reference, the drawn occluders covering exactly the hidden ones,
    the title naming the light by its angle and the axes saying degrees; nothing overlaps."""
    pytest.importorskip("pyvista")
    from lightbuffer_viz.views import ViewOptions, draw_view
    from lightbuffer_viz.viz import luxels_view
    from tests.text_layout import check_layout

    scene = sun_scene("grid")
    setup = lb.ShadowSetup(scene)
    pts = ground_points()
    ref = setup.reference_visible(pts)
    point = pts[pick_points(setup, ref, pts)[0]]
    p = draw_view("luxels", scene, ViewOptions(point=point), window_size=(1400, 700))
    try:
        k = luxels_view.DEGREES_PER_TANGENT
        for col, pattern in enumerate(luxels_view.PATTERNS):
            ren = p.renderers[col]
            twin = lb.ShadowSetup(Scene(scene.meshes, [lb.scene.variants.with_pattern(scene.lights[0], pattern)]))
            tau = twin.light.luxel_offsets()
            want = twin.reference_visible(point[None])[0]
            lux = ren.actors["luxels"].mapper.dataset
            centres = _drawn_xy(lux, scene.lights[0]).reshape(-1, 4, 2).mean(axis=1)
            np.testing.assert_allclose(centres, k * tau, atol=1e-9)
            np.testing.assert_array_equal(np.asarray(lux.cell_data["visible"]).astype(bool), want)
            # the disk's outline is the cone |τ| = tan α, in degrees
            ring_xy = _drawn_xy(ren.actors["outline"].mapper.dataset, scene.lights[0])
            np.testing.assert_allclose(np.hypot(*ring_xy.T), k * np.tan(np.radians(2.0)), rtol=1e-9)
            # what the view drew (polygons, tested triangles, cluster outlines) holds exactly the hidden luxels
            info = p.explanations[col]
            drawn = type(info)(**{**info.__dict__})
            drawn.polygons, drawn.tested_polygons, drawn.cluster_outlines = [], [], []
            for name, dest in (("occluders", drawn.polygons), ("tested", drawn.tested_polygons)):
                if name in ren.actors:
                    ds = ren.actors[name].mapper.dataset
                    dest += [_drawn_xy(ds.get_cell(c), scene.lights[0]) / k for c in range(ds.n_cells)]
            if "cluster_outlines" in ren.actors:
                ds = ren.actors["cluster_outlines"].mapper.dataset
                seg = _drawn_xy(ds, scene.lights[0]).reshape(-1, 2, 2) / k
                ids = np.asarray(ds.cell_data["cluster"])
                drawn.cluster_outlines = [seg[ids == c] for c in range(len(info.clusters))]
            assert len(info.clusters) and len(drawn.polygons)
            np.testing.assert_array_equal(covered(drawn, tau), ~want)
            title = ren.actors["title"].GetInput() if hasattr(ren.actors["title"], "GetInput") \
                else ren.actors["title"].GetText(2)
            assert f"{pattern} luxels: {int(want.sum())} / {want.size} visible" in title
            assert "light 'sun' (distant, 4\N{DEGREE SIGN} across)" in title
            axis = ren.actors["axis_u"]
            assert "degrees from the light's centre" in axis.GetTitle()
        check_layout(p)
    finally:
        p.close()


def test_every_view_of_a_distant_light_draws_or_says_in_one_message_why_not():
    """The light-buffer view refuses with one message (the orthographic light buffer is not built); the views that
    need a render draw once renders of distant lights exist and until then say so; the others draw."""
    pytest.importorskip("pyvista")
    from lightbuffer_viz.errors import ViewError
    from lightbuffer_viz.views import DISTANT_LIGHT_BUFFER, ViewOptions, draw_view, unavailable, view_names

    scene = sun_scene("grid")
    cache = {}
    assert unavailable("lightbuffer", scene, 0) == DISTANT_LIGHT_BUFFER
    assert all(unavailable(n, scene, 0) is None for n in view_names() if n != "lightbuffer")
    with pytest.raises(ViewError) as e:
        draw_view("lightbuffer", scene, ViewOptions(), cache)
    assert str(e.value) == DISTANT_LIGHT_BUFFER
    drawn = []
    for name in view_names():
        if name == "lightbuffer":
            continue
        try:
            p = draw_view(name, scene, ViewOptions(), cache, window_size=(800, 500))
        except ViewError as err:
            assert name in ("sampling", "render") and "needs a render" in str(err), f"{name}: {err}"
            continue
        p.close()
        drawn.append(name)
    assert {"classification", "heatmap", "luxels", "wireframe", "anaglyph", "terminator"} <= set(drawn)


# ------------------------------------------------------------------ variants (what the GUI edits through)
def test_variants_rebuild_a_distant_light_and_refuse_to_move_it():
    from lightbuffer_viz.errors import SceneError
    from lightbuffer_viz.scene.variants import light_variant, with_direction, with_frame, with_pattern

    sun = AreaLight.distant((0.2, -0.4, 1.0), 0.53, luxels=8, name="sun")
    turned = with_direction(sun, (-0.5, 0.1, 0.6), 2.0)
    want = AreaLight.distant((-0.5, 0.1, 0.6), 2.0, luxels=8)
    np.testing.assert_allclose(turned.luxel_directions(), want.luxel_directions(), atol=1e-12)
    assert turned.name == "sun" and turned.angular_diameter == 2.0 and with_direction(sun) is sun
    finer = light_variant(sun, luxels=16, pattern="jittered")
    assert finer.grid == (16, 16) and finer.pattern == "jittered" and finer.is_distant
    np.testing.assert_array_equal(finer.mask, AreaLight.distant(sun.direction, 0.53, luxels=16).mask)
    np.testing.assert_allclose(finer.direction, sun.direction)
    moved = with_pattern(sun, "jittered")
    assert not np.allclose(moved.luxel_offsets(), sun.luxel_offsets())
    assert np.all(np.hypot(*moved.luxel_offsets().T) <= sun.radius * np.sqrt(2))  # within the disk's cells
    with pytest.raises(SceneError, match="no position"):
        with_frame(sun, center=(0, 0, 5))
    with pytest.raises(SceneError, match="only a distant light has a direction"):
        with_direction(AreaLight.disk((0, 0, 5), (0, 0, 0), 1.0), (0, 0, 1))
    with pytest.raises(SceneError, match="angular_diameter"):
        with_direction(sun, angular_diameter=45.0)


def test_the_gui_sky_angles_follow_the_sun_study_convention():
    """Elevation above z = 0, azimuth clockwise from north (+y), east +x (lightbuffer_viz.sun), and back."""
    from apps.gui.model import sky_angles, sky_direction

    np.testing.assert_allclose(sky_direction(0, 0), (0, 1, 0), atol=1e-15)
    np.testing.assert_allclose(sky_direction(0, 90), (1, 0, 0), atol=1e-15)
    np.testing.assert_allclose(sky_direction(90, 37), (0, 0, 1), atol=1e-15)
    rng = np.random.default_rng(0)
    for el, az in zip(rng.uniform(-80, 80, 20), rng.uniform(0, 360, 20)):
        assert sky_angles(sky_direction(el, az)) == pytest.approx((el, az), abs=1e-9)


def test_the_gui_sky_angles_of_a_scene_with_a_site_are_pvlibs():
    """The shipped city block's sun is the sun at 17:00 on 21 June 2026 in Paris, its street grid turned 25 degrees
    from north ([site] north): the GUI's angles are pvlib's own elevation and azimuth there, not those about +y."""
    pvlib = pytest.importorskip("pvlib")
    import pandas as pd

    from apps.gui.model import sky_angles, sky_direction

    scene = lb.load_scene("city_block")
    site = scene.site
    t = pd.DatetimeIndex([pd.Timestamp("2026-06-21T17:00", tz=site.timezone)])
    pos = pvlib.solarposition.get_solarposition(t, site.latitude, site.longitude, altitude=site.altitude)
    el, az = sky_angles(scene.lights[0].direction, site)
    assert el == pytest.approx(float(pos["apparent_elevation"].iloc[0]), abs=1e-4)
    assert az == pytest.approx(float(pos["azimuth"].iloc[0]), abs=1e-4)
    assert abs(sky_angles(scene.lights[0].direction)[1] - az) > 20.0  # about +y it would be 25 degrees off
    np.testing.assert_allclose(sky_direction(el, az, site), scene.lights[0].direction / np.linalg.norm(
        scene.lights[0].direction), atol=1e-6)


def test_lbviz_view_says_in_one_line_why_the_light_buffer_view_cannot_show_a_distant_light(tmp_path, capsys):
    pytest.importorskip("pyvista")
    from lightbuffer_viz.cli import main
    from lightbuffer_viz.views import DISTANT_LIGHT_BUFFER

    f = tmp_path / "sun.toml"
    f.write_text('''
[[meshes]]
primitive = "plane"
size = [6.0, 6.0]

[[meshes]]
primitive = "sphere"
radius = 0.8
translate = [0, 0, 1.5]

[[lights]]
shape = "distant"
direction = [0.3, -0.4, 1.0]
angular_diameter = 3.0
luxels = 8
''')
    out = tmp_path / "lb.png"
    assert main(["view", str(f), "--view", "lightbuffer", "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert DISTANT_LIGHT_BUFFER in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
    assert main(["view", str(f), "--view", "luxels", "-o", str(tmp_path / "lux.png")]) == 0
    assert (tmp_path / "lux.png").stat().st_size > 10_000
