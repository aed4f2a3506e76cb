"""lightbuffer_viz.sun.sun_study and ``lbviz sun``: hours of direct sun checked against what does not come from
the sun study itself — pvlib's solar elevation and plane-of-array beam irradiance, the brute-force ray reference,
the analytic penumbra of a vertical edge (docs/design.md §14), the projected shadow area of a box, the linear
limb-darkening law, the same study on a Dask cluster, and the files and refusals of the command line.

Scenes are built in code and small; every study names its ``max_edge`` (the default subdivides finely)."""

import dataclasses
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pvlib = pytest.importorskip("pvlib")

from lightbuffer_viz import AreaLight, Scene, config  # noqa: E402
from lightbuffer_viz.api import ShadowSetup  # noqa: E402
from lightbuffer_viz.errors import SceneError  # noqa: E402
from lightbuffer_viz.fields import vertex_areas  # noqa: E402
from lightbuffer_viz.scene import primitives as prim  # noqa: E402
from lightbuffer_viz.scene.mesh import Mesh  # noqa: E402
from lightbuffer_viz.scene.variants import scene_with_lights  # noqa: E402
from lightbuffer_viz.sun import Site, SunSettings, limb_darkening, sun_light, sun_path, sun_study  # noqa: E402

PARIS = Site(48.8566, 2.3522, "Europe/Paris", altitude=35.0)
UP = np.array([0.0, 0.0, 1.0])


def pvlib_elevation(site, times):
    """pvlib's apparent solar elevation (degrees) at ``times``, straight from pvlib."""
    pos = pvlib.solarposition.get_solarposition(times, site.latitude, site.longitude, altitude=site.altitude)
    return pos["apparent_elevation"].to_numpy(np.float64)


def day_times(site, date, step):
    """Every ``step`` of the local day ``date`` (built here, not by sun_path)."""
    start = pd.Timestamp(date).tz_localize(site.timezone)
    return pd.date_range(start, start + pd.Timedelta(days=1), freq=step, inclusive="left")


def hours(field, name="sun_hours"):
    return np.asarray(field.point_data[name], np.float64)


# ------------------------------------------------------------------------------------------------ 1. open ground
@pytest.mark.parametrize("site,date", [
    (PARIS, "2026-06-21"),                                         # northern summer: about 16 h
    (Site(-33.87, 151.21, "Australia/Sydney"), "2026-06-21"),      # southern winter: about 10 h
    (Site(78.22, 15.65, "Arctic/Longyearbyen"), "2026-06-21"),     # polar day: 24 h
    (Site(78.22, 15.65, "Arctic/Longyearbyen"), "2026-12-21"),     # polar night: 0 h
])
def test_open_ground_gets_the_daylight_hours_of_pvlib(site, date):
    """A plane alone: every vertex gets the hours when pvlib puts the sun's centre above the horizon — the
    point sun exactly, the finite sun within one step (its disk is cut by the horizon at sunrise and sunset)."""
    ground = prim.plane(size=(10.0, 10.0), resolution=(2, 2), name="ground")
    step, step_h = "10min", 1.0 / 6.0
    field, steps, info = sun_study(Scene(meshes=[ground], lights=[]), site, date, date, step, SunSettings(luxels=6),
                                   max_edge=5.0)
    times = day_times(site, date, step)
    el = pvlib_elevation(site, times)
    expected = np.count_nonzero(el > 0.0) * step_h
    assert field.n_points >= 9 and info["steps"] == len(times) == 144
    np.testing.assert_allclose(hours(field, "sun_hours_point"), expected, rtol=1e-12, atol=1e-12)
    assert np.all(np.abs(hours(field) - expected) <= step_h), (hours(field), expected)
    # per step, away from the horizon (the disk wholly above or below it), the finite sun is all there or gone
    half = 0.5 * steps["angular_diameter_deg"].to_numpy()
    mean = steps["mean_visible"].to_numpy()
    assert np.all(mean[el > half + 0.01] == 1.0) and np.all(mean[el < -half - 0.01] == 0.0)
    assert np.array_equal(steps["evaluated_point"].to_numpy(), np.where(el > 0.0, field.n_points, 0))
    if 0 < expected < 24:
        rim = np.abs(el) <= half + 0.01
        assert rim.any() and np.all((mean[rim] > 0.0) & (mean[rim] < 1.0) | (mean[rim] == (el[rim] > 0)))


# ------------------------------------------------------------------------------------------------ 2. closed box
def test_a_vertex_inside_a_closed_box_never_sees_the_sun():
    inner = prim.plane(center=(0.0, 0.0, 1.0), size=(1.2, 1.2), resolution=(3, 3), name="inside")
    shell = prim.box(center=(0.0, 0.0, 1.0), size=(2.0, 2.0, 2.0), name="shell", receives_shadows=False)
    field, _, info = sun_study(Scene(meshes=[inner, shell], lights=[]), PARIS, "2026-06-21", "2026-06-21", "1h",
                               SunSettings(luxels=6), max_edge=1.0)
    assert info["pairs"] > 0  # the sun was up and the vertices faced it: evaluated, and hidden
    assert np.all(np.abs(np.asarray(field.points))[:, :2] < 0.61)  # only the inner plane's vertices
    assert np.all(hours(field) == 0.0) and np.all(hours(field, "sun_hours_point") == 0.0)
    # the same plane without the box sees the sun all day: the zeros are the box's
    open_, _, _ = sun_study(Scene(meshes=[inner], lights=[]), PARIS, "2026-06-21", "2026-06-21", "1h", SunSettings(luxels=6),
                            max_edge=1.0)
    assert np.all(hours(open_, "sun_hours_point") > 15.0)


# ------------------------------------------------------------------------------------------------ 3. shadow edges
EDGE_TIME = "2026-06-21T17:00"  # Paris: the sun about 40 degrees up, in the west


def sun_due_north_of_the_scene_y(site, when):
    """``site`` with its north turned so that pvlib's sun at ``when`` lies due +y of the scene, and the sun's
    elevation there (degrees, pvlib's): north = (-sin az, cos az, 0) maps azimuth az onto +y."""
    t = pd.DatetimeIndex([pd.Timestamp(when).tz_localize(site.timezone)])
    pos = pvlib.solarposition.get_solarposition(t, site.latitude, site.longitude, altitude=site.altitude)
    az = np.radians(float(pos["azimuth"].iloc[0]))
    return dataclasses.replace(site, north=(-np.sin(az), np.cos(az), 0.0)), float(pos["apparent_elevation"].iloc[0])


def edge_study(settings, h=6.0, n=400, span=1.5, when=EDGE_TIME):
    """One step of a wall in the plane y = 0 (x from 0 to 8, 10 high) with the sun due +y: its vertical edge
    x = 0 casts the line x = 0 toward -y.  The receiver is a thin ground strip across that line, where the edge's
    point at height ``h`` casts (y = -h / tan(elevation)).  Returns the strip's x, the finite and point shares,
    the expected penumbra width ``h tan(angular diameter) / sin(elevation)`` and the elevation (radians)."""
    site, el_deg = sun_due_north_of_the_scene_y(PARIS, when)
    el = np.radians(el_deg)
    path = sun_path(site, when, when, "1h")
    np.testing.assert_allclose(path.directions[0], [0.0, np.cos(el), np.sin(el)], atol=1e-12)  # north turned
    diameter = path.angular_diameter[0] if settings.angular_diameter is None else settings.angular_diameter
    expected = h * np.tan(np.radians(diameter)) / np.sin(el)
    length = 2 * span * expected
    wall = Mesh(np.array([[0, 0, 0], [8, 0, 0], [8, 0, 10], [0, 0, 10]], float), np.array([[0, 1, 2], [0, 2, 3]]),
                name="wall", receives_shadows=False)
    strip = prim.plane(center=(0.0, -h / np.tan(el), 0.0), size=(length, 1e-6), resolution=(n, 1), name="strip")
    field, steps, info = sun_study(Scene(meshes=[wall, strip], lights=[]), site, when, when, "1h", settings,
                                   max_edge=length)
    assert info["steps"] == 1 and field.n_points == 2 * (n + 1)
    x = np.asarray(field.points)[:, 0]
    order = np.argsort(x, kind="stable")
    return (x[order], hours(field)[order], hours(field, "sun_hours_point")[order], expected, el,
            float(diameter))  # one step of 1 h: the hours are the shares


@pytest.mark.parametrize("diameter,luxels", [(None, 16), (4.0, 16), (4.0, 7)])
def test_penumbra_of_a_vertical_edge_has_the_analytic_width(diameter, luxels):
    settings = SunSettings(luxels=luxels, angular_diameter=diameter)
    x, share, share_p, expected, el, diam = edge_study(settings)
    assert share[0] == 1.0 and share[-1] == 0.0  # lit beside the edge, umbra behind the wall
    pen = x[(share > 0.0) & (share < 1.0)]
    width = pen.max() - pen.min()
    step = x[2] - x[0]  # two vertices (the strip's two rows) at each x
    luxel = (6.0 / np.sin(el)) * np.tan(np.radians(diam)) / luxels  # one luxel's footprint on the ground
    assert abs(width - expected) <= luxel + 2 * step, (width, expected, luxel)
    assert abs(0.5 * (pen.max() + pen.min())) <= luxel  # centred on the hard shadow's edge x = 0
    assert np.all(np.diff(share) <= 1e-12)  # from lit to umbra, never back
    # the point sun: hard, switching at the edge x = 0 within one vertex
    assert set(np.unique(share_p)) == {0.0, 1.0}
    assert x[share_p == 1.0].max() < step and x[share_p == 0.0].min() > -step


# ------------------------------------------------------------------------------------------------ 7. limb darkening
def test_limb_darkening_weights_follow_the_linear_law():
    """I(mu) / I(1) = 1 - u (1 - mu), mu = sqrt(1 - (sin theta / sin alpha)^2), theta measured here from the
    luxel's direction (arccos), not from its tangent coordinates."""
    for diameter, g in ((0.53, 15), (8.0, 9)):
        light = AreaLight.distant([0.3, -0.2, 0.9], diameter, luxels=g)
        for u in (0.0, 0.6, 1.0):
            w = limb_darkening(light, u)
            assert w.shape == (g, g)
            dirs = light.luxel_directions()
            cos_t = (dirs / np.linalg.norm(dirs, axis=1, keepdims=True)) @ light.direction
            rho = np.sin(np.arccos(np.clip(cos_t, -1, 1))) / np.sin(np.radians(diameter / 2))
            law = 1.0 - u * (1.0 - np.sqrt(1.0 - np.minimum(rho, 1.0) ** 2))
            solid = cos_t ** 3  # the tangent-plane cell's solid angle, (1 + tau^2)^(-3/2)
            np.testing.assert_allclose(w[light.mask], law * solid, rtol=0, atol=1e-9)
            assert w[g // 2, g // 2] == pytest.approx(1.0, abs=1e-15)  # the centre: the full intensity
            # outside the disk (a corner cell): the rim's value, 1 - u, times the cell's solid angle
            corner = w[0, 0] * (1.0 + (light.samples[0, 0] ** 2).sum()) ** 1.5
            assert corner == pytest.approx(1.0 - u, abs=1e-12)
            assert np.all(w[light.mask] / solid >= corner - 1e-12) and np.all(w <= 1.0 + 1e-15)


@pytest.mark.parametrize("darkened", [False, True])
def test_limb_darkened_sun_lights_a_free_point_fully_and_half_hides_behind_an_edge(darkened):
    """Symmetry: the edge x = 0 through the disk's centre direction hides exactly the luxels on one side, whose
    weights mirror those on the other (the grid and the law are symmetric about the centre)."""
    settings = SunSettings(luxels=16, angular_diameter=4.0, limb_darkening=darkened)
    x, share, _, _, _, _ = edge_study(settings, n=400)
    assert share[0] == 1.0  # fully lit: the weighted share is 1, darkened or not
    mid = np.abs(x) < 1e-9  # the strip's vertices on the hard edge's line
    assert mid.sum() == 2
    np.testing.assert_allclose(share[mid], 0.5, atol=1e-12)
    # darkening moves weight to the centre: just inside the shadow the darkened disk is less lit than the plain
    if darkened:
        plain = edge_study(dataclasses.replace(settings, limb_darkening=False), n=400)[1]
        inner = (share > 0) & (share < 0.5) & (plain > 0)
        assert inner.any() and np.all(share[inner] <= plain[inner] + 1e-12)
        assert np.any(share[inner] < plain[inner] - 1e-3)


# ------------------------------------------------------------------------------------------------ 4. conservation
def _shadow_hull(direction, lo, hi):
    """The area and perimeter of a box's shadow on z = 0 along ``direction`` (toward the sun): the convex hull of
    its corners projected down along the rays (the footprint included)."""
    from scipy.spatial import ConvexHull

    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    d = np.asarray(direction, float)
    flat = corners[:, :2] - corners[:, 2:] / d[2] * d[:2]
    hull = ConvexHull(flat)
    return hull.volume, hull.area  # in 2-D: area, perimeter


def test_a_box_shadow_conserves_the_hours_of_finite_and_point_sun():
    """The area-weighted integrals of sun_hours and sun_hours_point over ground holding the box's whole shadow agree
    with each other and with the analytic lit area (ground minus the shadow's convex hull, per luxel direction).

    Bound: each vertex value is the (weighted) mean over luxels of a lit/hidden indicator, and the integral of the
    field is that of its linear interpolant (vertex_areas).  Interpolating one indicator is exact on every
    triangle the shadow's outline does not cross; those it crosses lie within one triangle diameter ``d`` of the
    outline (perimeter ``P``), an area of at most ``2 d P + pi d^2``.  By linearity the same holds for the luxel
    mean, so each integral is within ``sum_k step_h (2 d P_k + pi d^2)`` of its analytic value; the finite and
    point analytic values themselves differ by the disk's second-order effect (computed, not assumed)."""
    lo, hi = np.array([-2.0, -2.0, 0.0]), np.array([2.0, 2.0, 6.0])
    ground = prim.plane(size=(20.0, 20.0), resolution=(1, 1), name="ground")
    block = prim.box(center=(lo + hi) / 2, size=hi - lo, name="block", receives_shadows=False)
    settings = SunSettings(luxels=9)
    field, steps, _ = sun_study(Scene(meshes=[ground, block], lights=[]), PARIS, "2026-06-21T11:00",
                                "2026-06-21T17:00", "1h", settings, max_edge=0.2)
    area = vertex_areas(field)
    assert area.sum() == pytest.approx(400.0, rel=1e-12)
    got, got_p = float(area @ hours(field)), float(area @ hours(field, "sun_hours_point"))
    pts = np.asarray(field.points)
    f = np.asarray(field.regular_faces)
    d = max(np.linalg.norm(pts[f[:, a]] - pts[f[:, b]], axis=1).max() for a, b in ((0, 1), (1, 2), (2, 0)))
    path = sun_path(PARIS, "2026-06-21T11:00", "2026-06-21T17:00", "1h")
    assert len(path.times) == 7 and path.elevation.min() > 40.0  # shadows at most 6 / tan 40 = 7.2 long: inside
    want_p = want = bound = 0.0
    for s, diam in zip(path.directions, path.angular_diameter):
        a_p, p_p = _shadow_hull(s, lo, hi)
        light = sun_light(s, diam, settings)
        w = light.luxel_weights()
        hulls = np.array([_shadow_hull(dj, lo, hi) for dj in light.luxel_directions()])
        want_p += 400.0 - a_p
        want += 400.0 - float(w @ hulls[:, 0]) / w.sum()
        bound += 2 * d * max(p_p, hulls[:, 1].max()) + np.pi * d * d
    assert abs(got_p - want_p) <= bound, (got_p, want_p, bound)
    assert abs(got - want) <= bound, (got, want, bound)
    assert abs(got - got_p) <= 2 * bound + abs(want - want_p), (got, got_p, bound)
    assert abs(want - want_p) < 1e-4 * want  # the disk's own effect on the shadow's area is second order
    print(f"conservation: finite {got:.3f}, point {got_p:.3f}, analytic {want:.3f} / {want_p:.3f} m2 h, "
          f"bound {bound:.3f} (d = {d:.3f} m)")


# ------------------------------------------------------------------------------------------------ 5. exactness
def _random_receivers_scene(seed):
    """Random triangles (casting and receiving) over a ground plane and two tilted planes (one nearly vertical,
    facing away from the morning sun: its tangent plane cuts the disk)."""
    rng = np.random.default_rng(seed)
    n = 30
    centres = rng.uniform([-3, -3, 0.4], [3, 3, 2.5], (n, 1, 3))
    tri = centres + rng.normal(0, 0.5, (n, 3, 3))
    tris = Mesh(tri.reshape(-1, 3), np.arange(3 * n).reshape(-1, 3), name="tris")
    ground = prim.plane(size=(9.0, 9.0), resolution=(6, 6), name="ground")
    tilt = prim.plane(center=(2.0, -2.0, 1.0), normal=rng.normal(size=3) * [1, 1, 0.3] + [0, 0, 0.5],
                      size=(2.0, 2.0), resolution=(3, 3), name="tilted")
    wall = prim.plane(center=(-3.5, 0.0, 1.0), normal=(-1.0, 0.05, 0.02), size=(2.0, 2.0), resolution=(3, 3),
                      name="west wall")
    return Scene(meshes=[ground, tris, tilt, wall], lights=[])


@pytest.mark.parametrize("seed,settings", [
    (0, SunSettings(luxels=8, angular_diameter=12.0)),  # a wide disk: the horizon and tangent planes cut it
    (1, SunSettings(luxels=8, angular_diameter=12.0, limb_darkening=True, pattern="jittered")),
    (2, SunSettings(luxels=15)),
])
def test_per_step_shares_equal_the_brute_force_rays(seed, settings):
    """One-step studies (hours / step = the share) at a few steps, against ShadowSetup.reference_visible of the
    same sun from the same ray starts (query point + receiver offset toward the sun), the luxels below the
    horizon or behind the vertex's tangent plane hidden, weighted by the light's luxel weights."""
    from tests.test_distant import ray_ties

    rng = np.random.default_rng(100 + seed)
    scene = _random_receivers_scene(seed)
    day = sun_path(PARIS, "2026-06-21", "2026-06-21", "10min")
    half = 0.5 * (settings.angular_diameter or 0.53)
    low = np.flatnonzero(np.abs(day.elevation) < half)  # the disk on the horizon
    high = np.flatnonzero(day.elevation > half)
    picks = [int(rng.choice(low)), int(rng.choice(high)), int(rng.choice(high))]
    partial = 0
    for k in picks:
        when = day.times[k].isoformat()
        field, steps, _ = sun_study(scene, PARIS, when, when, "10min", settings, max_edge=1.0)
        assert len(steps) == 1 and steps["time"].iloc[0] == day.times[k]
        share = hours(field) * 6.0
        q = np.asarray(field.point_data["query_points"])
        n = np.asarray(field.point_data["Normals"])
        lift = np.asarray(field.point_data["receiver_offset"])
        s = day.directions[k]
        light = sun_light(s, float(settings.angular_diameter or day.angular_diameter[k]), settings)
        setup = ShadowSetup(scene_with_lights(scene, [light]), 0)
        idx = rng.choice(len(q), 60, replace=False)
        start = q[idx] + lift[idx, None] * s
        dirs = light.luxel_directions()
        vis = setup.reference_visible(start) & (dirs @ UP > 0.0) & (n[idx] @ dirs.T > 0.0)
        w = light.luxel_weights()
        ref = (vis * w).sum(axis=1) / w.sum()
        diff = np.abs(share[idx] - ref) > 1e-12
        if diff.any():  # only where some ray grazes an edge (a tie), by at most the tied luxels' weight
            rows = np.flatnonzero(diff)
            n_idx, l_idx = np.repeat(rows, len(dirs)), np.tile(np.arange(len(dirs)), len(rows))
            ties = ray_ties(start, dirs, setup.tris_world, n_idx, l_idx, config.TIE_TOLERANCE * scene.size,
                            4 * scene.size).reshape(len(rows), -1)
            assert np.all(np.abs(share[idx][rows] - ref[rows]) <= (ties * w).sum(axis=1) / w.sum() + 1e-12)
        partial += int(((ref > 0) & (ref < 1)).sum())
        if k == picks[0]:
            assert (ref < 1).all()  # the horizon hides part of the disk from every vertex
    assert partial > 0, "no vertex in a penumbra: the test would not see a luxel wrong"


# ------------------------------------------------------------------------------------------------ 6. units
def test_direct_irradiation_of_a_tilted_plane_equals_pvlib_beam_on_the_plane():
    """kWh/m^2 on an unobstructed tilted plane against pvlib.irradiance.beam_component over a morning, the site's
    north turned 30 degrees: the plane's compass azimuth is taken from the turned axes."""
    north = np.array([np.sin(np.radians(-30.0)), np.cos(np.radians(-30.0)), 0.0])  # 30 degrees west of +y
    site = dataclasses.replace(PARIS, north=tuple(north))
    east = np.array([north[1], -north[0], 0.0])  # clockwise from north, seen from above
    normal = np.array([0.35, -0.6, 0.72])
    normal /= np.linalg.norm(normal)
    tilt = np.degrees(np.arccos(normal[2]))
    azimuth = np.degrees(np.arctan2(normal @ east, normal @ north)) % 360.0
    panel = prim.plane(normal=normal, size=(2.0, 2.0), resolution=(1, 1), name="panel")
    start, end = "2026-06-21T04:00", "2026-06-21T13:00"  # a morning: the compass azimuth matters
    field, steps, _ = sun_study(Scene(meshes=[panel], lights=[]), site, start, end, "10min",
                                SunSettings(luxels=6, irradiance=True), max_edge=2.0)
    times = pd.date_range(pd.Timestamp(start).tz_localize(site.timezone), pd.Timestamp(end).tz_localize(site.timezone),
                          freq="10min")
    assert len(times) == len(steps) == 55
    pos = pvlib.solarposition.get_solarposition(times, site.latitude, site.longitude, altitude=site.altitude)
    place = pvlib.location.Location(site.latitude, site.longitude, tz=site.timezone, altitude=site.altitude)
    dni = place.get_clearsky(times, model="ineichen")["dni"]
    beam = pvlib.irradiance.beam_component(tilt, azimuth, pos["apparent_zenith"], pos["azimuth"], dni)
    want = float(np.nansum(beam.to_numpy())) / 6.0 / 1000.0
    got = np.asarray(field.point_data["direct_irradiation_kwh_m2"])
    assert 2.0 < want < 6.0  # a clear June morning on a panel facing south-east (kWh/m^2)
    np.testing.assert_allclose(got, want, rtol=0.01)
    np.testing.assert_allclose(steps["dni_w_m2"].to_numpy(), np.where(pos["apparent_elevation"] > 0, dni, 0.0),
                               rtol=1e-9, atol=1e-9)
    # the unturned axes would give another azimuth and another number: the test sees a wrong north
    wrong = pvlib.irradiance.beam_component(tilt, np.degrees(np.arctan2(normal[0], normal[1])) % 360.0,
                                            pos["apparent_zenith"], pos["azimuth"], dni)
    assert abs(float(np.nansum(wrong.to_numpy())) / 6000.0 - want) > 0.03 * want


# ------------------------------------------------------------------------------------------------ 8. Dask
def test_sun_study_on_a_local_cluster_is_bit_identical():
    """Bands of steps on one worker process (local:1), added in band order: the same numbers bit for bit."""
    from lightbuffer_viz import cluster

    ground = prim.plane(size=(8.0, 8.0), resolution=(1, 1), name="ground")
    block = prim.box(center=(0.0, 0.0, 1.5), size=(2.0, 1.0, 3.0), name="block")
    scene = Scene(meshes=[ground, block], lights=[])
    args = (scene, PARIS, "2026-06-21", "2026-06-21", "30min", SunSettings(luxels=5, irradiance=True), 1.0)
    here, steps_here, info = sun_study(*args)
    assert info["steps_evaluated"] > config.SUN_BAND_STEPS  # more than one band
    with cluster.scheduler("local:1"):
        there, steps_there, _ = sun_study(*args)
    for name in ("sun_hours", "sun_hours_point", "sun_hours_difference", "direct_irradiation_kwh_m2"):
        assert np.array_equal(np.asarray(here.point_data[name]), np.asarray(there.point_data[name])), name
    assert hours(here).max() > 0 and (hours(here) < hours(here).max()).any()  # lit and shaded vertices
    cols = ["elevation_deg", "evaluated", "evaluated_point", "mean_visible"]
    assert steps_here[cols].equals(steps_there[cols])


# ------------------------------------------------------------------------------------------------ 10. lights
def test_the_scenes_own_lights_are_ignored():
    ground = prim.plane(size=(8.0, 8.0), resolution=(1, 1), name="ground")
    block = prim.box(center=(1.0, 0.0, 1.0), size=(1.0, 2.0, 2.0), name="block")
    lamp = AreaLight.disk((0.0, -3.0, 2.0), (0.0, 0.0, 0.0), 0.5, luxels=4, name="lamp")
    sky = AreaLight.distant((0.0, 0.0, 1.0), 5.0, luxels=4, name="sky")
    args = (PARIS, "2026-06-21T08:00", "2026-06-21T12:00", "1h", SunSettings(luxels=5), 0.8)
    bare, _, _ = sun_study(Scene(meshes=[ground, block], lights=[]), *args)
    lit, _, _ = sun_study(Scene(meshes=[ground, block], lights=[lamp, sky]), *args)
    for name in ("sun_hours", "sun_hours_point"):
        assert np.array_equal(hours(bare, name), hours(lit, name))
    assert (hours(bare) < hours(bare).max()).any()  # the block shades something


# ------------------------------------------------------------------------------------------------ 9. the command
SITE_TABLE = '[site]\nlatitude = 48.8566\nlongitude = 2.3522\ntimezone = "Europe/Paris"\nnorth = [0.5, 0.866, 0.0]\n'
SMALL = '''[scene]
name = "small-block"

[[meshes]]
name = "ground"
primitive = "plane"
size = [12.0, 12.0]

[[meshes]]
name = "block"
primitive = "box"
center = [0.0, 0.0, 2.0]
size = [3.0, 2.0, 4.0]
'''


def _run_sun(tmp_path, capsys, text, *extra, name="scene.toml", out="out/sun.vtp"):
    from lightbuffer_viz.cli import main

    f = tmp_path / name
    f.write_text(text)
    o = tmp_path / out
    rc = main(["sun", str(f), "--start", "2026-06-21T08:00", "--end", "2026-06-21T18:00", "--step", "2h",
               "--luxels", "4", "--max-edge", "1.5", "-o", str(o), *extra])
    got = capsys.readouterr()
    return rc, got.out, got.err, f, o


def test_lbviz_sun_writes_the_vtp_csvs_and_pictures_and_they_agree(tmp_path, capsys):
    import imageio.v3 as iio
    import pyvista as pv

    rc, printed, err, scene_file, out = _run_sun(tmp_path, capsys, SMALL + SITE_TABLE, "--irradiance")
    assert rc == 0, err
    stem = out.with_suffix("")
    files = [out, stem.with_suffix(".csv"), Path(f"{stem}_steps.csv"), stem.with_suffix(".png"),
             Path(f"{stem}_path.png")]
    assert sorted(p.name for p in out.parent.iterdir()) == sorted(p.name for p in files)  # and no temporaries
    assert "6 steps" in printed and "wrote" in printed
    field = pv.read(out)
    vertices = pd.read_csv(files[1])
    cols = ["sun_hours", "sun_hours_point", "sun_hours_difference", "direct_irradiation_kwh_m2"]
    assert list(vertices.columns) == ["x", "y", "z", "nx", "ny", "nz"] + cols + ["mesh"]
    assert len(vertices) == field.n_points
    np.testing.assert_allclose(vertices[["x", "y", "z"]].to_numpy(), np.asarray(field.points), rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(vertices[["nx", "ny", "nz"]].to_numpy(), np.asarray(field.point_data["Normals"]),
                               rtol=1e-8, atol=1e-12)
    for c in cols:
        np.testing.assert_allclose(vertices[c].to_numpy(), np.asarray(field.point_data[c]), rtol=1e-8, atol=1e-12)
    assert set(vertices["mesh"]) == {"ground", "block"}
    # the numbers are those of sun_study on the loaded scene (its [site], its north)
    from lightbuffer_viz.scene.loader import load_scene

    scene = load_scene(scene_file)
    again, steps, _ = sun_study(scene, scene.site, "2026-06-21T08:00", "2026-06-21T18:00", "2h",
                                SunSettings(luxels=4, irradiance=True), max_edge=1.5)
    for c in cols:
        assert np.array_equal(np.asarray(field.point_data[c]), np.asarray(again.point_data[c])), c
    assert scene.site.north == pytest.approx((0.5, 0.866, 0.0), rel=1e-3)
    table = pd.read_csv(files[2])
    assert list(table.columns) == ["time", "elevation_deg", "azimuth_deg", "angular_diameter_deg", "dni_w_m2",
                                   "evaluated", "evaluated_point", "mean_visible"]
    assert len(table) == 6 and pd.Timestamp(table["time"][0]) == pd.Timestamp("2026-06-21T08:00+02:00")
    np.testing.assert_allclose(table["elevation_deg"], steps["elevation_deg"], rtol=1e-5)
    for png, wide in ((files[3], True), (files[4], False)):
        img = iio.imread(png)
        assert img.ndim == 3 and img.shape[0] >= 300 and (img.shape[1] > 2 * img.shape[0]) == wide, img.shape
        assert img[..., :3].std() > 10  # a picture, not a blank window


@pytest.mark.parametrize("text,extra,field", [
    (SMALL, (), "scene.toml: site: the scene has no [site] table; give --lat and --lon"),
    (SMALL, ("--lat", "48.0"), "give --lat and --lon"),                    # --lat alone is not a site
    (SMALL + SITE_TABLE, ("--step", "0min"), "lbviz sun: --step: needs a positive duration"),
    (SMALL + SITE_TABLE, ("--step", "often"), "--step"),
    (SMALL + SITE_TABLE, ("--step", "1ms"), "lbviz sun: --step: '1ms' gives 36,000,001 steps"),  # not a hang
    (SMALL + SITE_TABLE, ("--angular-diameter", "45"), "lbviz sun: --angular-diameter: must be > 0 and < 30"),
    (SMALL.replace("size = [12.0, 12.0]", "size = [12.0, 12.0]\nreceives_shadows = false")
     .replace("size = [3.0, 2.0, 4.0]", "size = [3.0, 2.0, 4.0]\nreceives_shadows = false") + SITE_TABLE, (),
     "scene.toml: meshes: no mesh receives shadows"),
    (SMALL + SITE_TABLE, ("--end", "2026-06-20T10:00"), "lbviz sun: --end: is before the start"),
    (SMALL + SITE_TABLE, ("--tz", "Mars/Olympus"), "lbviz sun: --tz: is not a known IANA time zone"),
    (SMALL, ("--lat", "48.0", "--lon", "2.0", "--tz", "Europe/Pariss"), "--tz"),
    (SMALL, ("--lat", "95.0", "--lon", "2.0"), "lbviz sun: --lat:"),
    (SMALL + SITE_TABLE, ("--start", "midsummer"), "lbviz sun: --start:"),
    (SMALL + SITE_TABLE.replace("48.8566", "95.0"), (), "site.latitude"),
    (SMALL + SITE_TABLE + "elevation = 3.0\n", (), "site.elevation"),
    (SMALL + SITE_TABLE.replace("north = [0.5, 0.866, 0.0]", "north = [0.0, 0.0, 2.0]"), (), "site.north"),
    (SMALL + SITE_TABLE.replace('"Europe/Paris"', "3"), (), "scene.toml: site.timezone"),
    (SMALL + SITE_TABLE.replace('"Europe/Paris"', '"Europe/Pariss"'), (), "scene.toml: site.timezone"),
])
def test_lbviz_sun_refuses_bad_input_in_one_line_and_writes_nothing(tmp_path, capsys, text, extra, field):
    import re

    rc, _, err, _, out = _run_sun(tmp_path, capsys, text, *extra)
    # (an --end or --start given here follows _run_sun's own: argparse keeps the later)
    # the progress bar's line (when the error comes from the study) is cleared before the message, not run into it
    lines = [line for line in re.split(r"[\r\n]", err) if line.strip() and not line.startswith("sun:")]
    assert rc == 2 and len(lines) == 1, err
    assert lines[0].startswith("lbviz: error:") and field in lines[0] and "Traceback" not in err, lines[0]
    assert not out.parent.exists() or not any(out.parent.iterdir())


def test_lbviz_sun_takes_the_site_from_the_options_and_the_scene_needs_no_lights(tmp_path, capsys):
    rc, printed, err, _, out = _run_sun(tmp_path, capsys, SMALL, "--lat", "-33.87", "--lon", "151.21", "--tz",
                                        "Australia/Sydney", "--no-png")
    assert rc == 0, err
    assert "latitude -33.87, longitude 151.21 (Australia/Sydney)" in printed
    assert sorted(p.name for p in out.parent.iterdir()) == ["sun.csv", "sun.vtp", "sun_steps.csv"]


def test_site_table_loads_names_its_keys_and_saves_back(tmp_path):
    from lightbuffer_viz.scene.loader import load_scene
    from lightbuffer_viz.scene.writer import read_document, save_scene

    f = tmp_path / "s.toml"
    f.write_text(SMALL + SITE_TABLE.replace("north", "altitude = 35.0\nnorth"))
    scene = load_scene(f)
    assert scene.site == Site(48.8566, 2.3522, "Europe/Paris", 35.0, (0.5, 0.866, 0.0), source=scene.site.source)
    for bad, field in (("latitude = 48.8566", "latitude = \"north\""), ("longitude = 2.3522", "")):
        g = tmp_path / "bad.toml"
        g.write_text((SMALL + SITE_TABLE).replace(bad, field))
        key = bad.split()[0]
        with pytest.raises(SceneError, match=rf"bad\.toml: site\.{key}"):
            load_scene(g)
    g.write_text(SMALL + "[site]\nlatitude = 1.0\nlongitude = 2.0\nlat = 3.0\n")
    with pytest.raises(SceneError, match=r"site\.lat\b"):
        load_scene(g)
    out = tmp_path / "saved" / "again.toml"
    save_scene(out, scene, read_document(f))
    assert tomllib.loads(out.read_text())["site"] == tomllib.loads(f.read_text())["site"]
    back = load_scene(out)
    assert dataclasses.replace(back.site, source="") == dataclasses.replace(scene.site, source="")
    # the shipped city block keeps its turned north through a save
    city = load_scene("city_block")
    saved = tmp_path / "city.toml"
    save_scene(saved, city, read_document("city_block"))
    assert dataclasses.replace(load_scene(saved).site, source="") == dataclasses.replace(city.site, source="")
    assert city.site.north != (0.0, 1.0, 0.0)


def test_a_date_alone_ends_at_the_end_of_that_local_day_even_when_the_clocks_change():
    """Counted here from the calendar: the local day has 23 hours when the clocks go forward, 25 when back; an end
    that is the start's own date (lbviz sun's default --end) ends that day, even after a start at 08:00."""
    for date, n in (("2026-03-29", 23), ("2026-10-25", 25), ("2026-06-21", 24)):
        path = sun_path(PARIS, date, date, "1h")
        assert len(path.times) == n and {t.date().isoformat() for t in path.times} == {date}, path.times
    morning = sun_path(PARIS, "2026-06-21T08:00", "2026-06-21", "1h")
    assert len(morning.times) == 16 and morning.times[-1].hour == 23
    with pytest.raises(SceneError, match=r"end: is before the start"):
        sun_path(PARIS, "2026-06-21T08:00", "2026-06-20", "1h")
    for when in ("2026-03-29T02:30", "2026-10-25T02:30"):  # skipped, and lived twice, in Paris
        with pytest.raises(SceneError, match=r"start: .* does not exist or is ambiguous in Europe/Paris"):
            sun_path(PARIS, when, "2026-10-26", "1h")
    assert len(sun_path(PARIS, "2026-10-25T02:30+01:00", "2026-10-25T03:30", "30min").times) == 3
    # a year every minute is allowed (525,600 steps); two are refused in one message, not computed
    assert config.SUN_MAX_STEPS >= 365 * 24 * 60
    with pytest.raises(SceneError, match=r"step: '1min' gives 1,051,200 steps"):
        sun_path(PARIS, "2026-01-01", "2027-12-31", "1min")


def test_lbviz_sun_with_a_start_time_and_no_end_runs_to_the_end_of_that_day(tmp_path, capsys):
    from lightbuffer_viz.cli import main

    f = tmp_path / "scene.toml"
    f.write_text(SMALL + SITE_TABLE)
    out = tmp_path / "sun.vtp"
    rc = main(["sun", str(f), "--start", "2026-06-21T20:00", "--step", "1h", "--luxels", "3", "--max-edge", "3",
               "--no-png", "-o", str(out)])
    got = capsys.readouterr()
    assert rc == 0, got.err
    assert "4 steps" in got.out  # 20:00, 21:00, 22:00, 23:00
    assert len(pd.read_csv(tmp_path / "sun_steps.csv")) == 4
