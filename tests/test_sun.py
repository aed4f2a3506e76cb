"""lightbuffer_viz.sun: the sun's directions over a site, in the scene's axes, checked against astronomy that
does not come from pvlib (the declination's textbook approximation, the equinox's twelve hours, the sun due
south at noon in the north) and against the axes' geometry."""

import numpy as np
import pytest

pytest.importorskip("pvlib")

from lightbuffer_viz.errors import SceneError  # noqa: E402
from lightbuffer_viz.sun import Site, parse_step, sun_path  # noqa: E402


def _declination(day_of_year):
    """Cooper (1969): the sun's declination in degrees, to about a degree."""
    return 23.45 * np.sin(np.radians(360.0 / 365.0 * (284 + day_of_year)))


@pytest.mark.parametrize("latitude,date", [(0.0, "2026-03-20"), (45.0, "2026-06-21"), (-33.9, "2026-12-21"),
                                           (60.0, "2026-09-23")])
def test_noon_elevation_is_ninety_minus_latitude_plus_declination(latitude, date):
    site = Site(latitude, 0.0, "UTC")
    path = sun_path(site, f"{date}T10:00", f"{date}T14:00", "1min")
    day = path.times[0].day_of_year
    expected = 90.0 - abs(latitude - _declination(day))
    assert abs(path.elevation.max() - expected) < 1.2  # the approximation's error, and refraction (~0.0-0.6)


def test_the_sun_is_due_south_at_noon_in_the_north_and_rises_in_the_east():
    site = Site(45.0, 7.0, "Europe/Rome")
    path = sun_path(site, "2026-06-21T00:00", "2026-06-21T23:59", "5min")
    noon = int(np.argmax(path.elevation))
    d = path.directions[noon]
    e = np.radians(path.elevation[noon])
    np.testing.assert_allclose(d, [0.0, -np.cos(e), np.sin(e)], atol=0.02)  # x east, y north: south is -y
    rise = int(np.flatnonzero(path.up)[0])
    assert path.directions[rise][0] > 0.5  # in June the sun rises north of east: east component large
    np.testing.assert_allclose(np.linalg.norm(path.directions, axis=1), 1.0, atol=1e-12)
    # local clock: solar noon at 7 degrees east is 12:00 UTC - 28 min, plus about 2 min (the equation of time in
    # late June) = 11:34 UTC = 13:34 in Rome's summer time (UTC+2)
    assert 13.4 < path.times[noon].hour + path.times[noon].minute / 60 < 13.75


def test_a_turned_north_turns_every_direction_about_the_vertical():
    base = Site(40.0, -3.7, "Europe/Madrid")
    turned = Site(40.0, -3.7, "Europe/Madrid", north=(1.0, 0.0, 0.3))  # north along +x (its z part dropped)
    a = sun_path(base, "2026-04-01", "2026-04-02", "30min")
    b = sun_path(turned, "2026-04-01", "2026-04-02", "30min")
    # +x north: what was (east, north, up) = (x, y, z) is now (-y, x, z)
    np.testing.assert_allclose(b.directions, np.column_stack([a.directions[:, 1], -a.directions[:, 0],
                                                              a.directions[:, 2]]), atol=1e-12)
    east, north, up = turned.axes()
    np.testing.assert_allclose(np.cross(east, north), up)


def test_the_equinox_day_at_the_equator_has_twelve_hours_of_sun():
    path = sun_path(Site(0.0, 0.0, "UTC"), "2026-03-20T00:00", "2026-03-20T23:59", "1min")
    hours = path.up.sum() / 60.0
    assert 12.0 <= hours < 12.3  # refraction and the disk's upper limb add a few minutes at each end


def test_clear_sky_dni_is_zero_at_night_and_plausible_at_noon():
    path = sun_path(Site(35.0, -106.6, "America/Denver", altitude=1600.0), "2026-06-21", "2026-06-22", "15min",
                    irradiance=True)
    assert path.dni is not None and (path.dni[~path.up] == 0.0).all()
    assert 800.0 < path.dni.max() < 1100.0  # a clear summer day at altitude (W/m^2)


def test_bad_sites_and_times_name_the_field():
    for kwargs, field in (({"latitude": 95.0, "longitude": 0.0}, "site.latitude"),
                          ({"latitude": 0.0, "longitude": 200.0}, "site.longitude"),
                          ({"latitude": 0.0, "longitude": 0.0, "timezone": "Mars/Olympus"}, "site.timezone"),
                          ({"latitude": 0.0, "longitude": 0.0, "north": (0.0, 0.0, 1.0)}, "site.north")):
        with pytest.raises(SceneError, match=field.replace(".", r"\.")):
            Site(**kwargs)
    with pytest.raises(SceneError, match="site.foo"):
        Site.from_table({"latitude": 1.0, "longitude": 2.0, "foo": 3}, "scene.toml")
    with pytest.raises(SceneError, match=r"scene\.toml: site\.longitude"):
        Site.from_table({"latitude": 1.0}, "scene.toml")
    site = Site.from_table({"latitude": 1.0, "longitude": 2.0, "timezone": "Asia/Tokyo"}, "scene.toml")
    assert site.timezone == "Asia/Tokyo" and site.north == (0.0, 1.0, 0.0)
    for bad in ("10 parsecs", "-5min", "0s"):
        with pytest.raises(SceneError, match="positive duration"):
            parse_step(bad)
    with pytest.raises(SceneError, match="end"):
        sun_path(site, "2026-06-22", "2026-06-21")
    with pytest.raises(SceneError, match="start"):
        sun_path(site, "yesterday-ish", "2026-06-21")
