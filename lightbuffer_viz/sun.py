"""The sun over a site: where it is at each step of a time range, in the scene's axes (building block of sun studies).

Solar positions come from pvlib (:func:`pvlib.solarposition.get_solarposition`, NREL's SPA), never from an
algorithm of our own; clear-sky direct normal irradiance, when asked for, from pvlib's Ineichen model
(:meth:`pvlib.location.Location.get_clearsky`).  This module turns them into what the engine needs: unit
vectors toward the sun in the scene's coordinates.  A scene's axes are x east, y north, z up unless its
``[site]`` table says where north is (:class:`Site`, :meth:`Site.from_table`)::

    [site]
    latitude = 48.85        # degrees, north positive
    longitude = 2.35        # degrees, east positive
    timezone = "Europe/Paris"
    north = [0.0, 1.0, 0.0] # the scene's horizontal direction of geographic north (default +y)

The sun as a light (a distant disk of about 0.53 degrees through the same exact kernels) is designed in
docs/design.md §14; this module gives its directions.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from .errors import SceneError
from .scene.validate import number, text, vec3

if TYPE_CHECKING:
    import pandas

#: the scene's up axis (sun studies keep z up; [site] north turns the compass about it)
UP = np.array([0.0, 0.0, 1.0])


@dataclasses.dataclass(frozen=True)
class Site:
    """Where a scene is on Earth, and how its axes lie.

    Attributes
    ----------
    latitude : float
        Degrees, -90..90, north positive.
    longitude : float
        Degrees, -180..180, east positive.
    timezone : str, default "UTC"
        An IANA time zone (``"Europe/Paris"``): the times of a sun path are local times there.
    altitude : float, default 0
        Metres above sea level (pvlib's atmospheric refraction and clear sky use it).
    north : (3,) float, default (0, 1, 0)
        The scene's horizontal direction of geographic north (any length; not vertical).
    source : str, default "<arrays>"
        Where the values came from, for error messages.

    Raises
    ------
    SceneError
        For a value out of range, an unknown time zone, or a north that is not horizontal-able.
    """

    latitude: float
    longitude: float
    timezone: str = "UTC"
    altitude: float = 0.0
    north: tuple = (0.0, 1.0, 0.0)
    source: str = "<arrays>"

    def __post_init__(self) -> None:
        import zoneinfo

        src = self.source
        object.__setattr__(self, "latitude", number(self.latitude, src, "site.latitude", -90.0, 90.0))
        object.__setattr__(self, "longitude", number(self.longitude, src, "site.longitude", -180.0, 180.0))
        object.__setattr__(self, "altitude", number(self.altitude, src, "site.altitude", -500.0, 9000.0))
        tz = text(self.timezone, src, "site.timezone")
        try:
            zoneinfo.ZoneInfo(tz)
        except (zoneinfo.ZoneInfoNotFoundError, ValueError):
            raise SceneError(src, "site.timezone", f"is not a known IANA time zone (e.g. \"UTC\", "
                             f"\"Europe/Paris\", \"America/New_York\"), got {tz!r}") from None
        object.__setattr__(self, "timezone", tz)
        n = vec3(self.north, src, "site.north")
        flat = n - UP * float(n @ UP)
        if float(np.linalg.norm(flat)) <= 1e-9 * max(1.0, float(np.linalg.norm(n))):
            raise SceneError(src, "site.north", f"needs a horizontal direction (z is up), got {n.tolist()}")
        object.__setattr__(self, "north", tuple(float(x) for x in flat / np.linalg.norm(flat)))

    @classmethod
    def from_table(cls, table: dict, source: str = "<arrays>") -> Site:
        """A site from a scene file's ``[site]`` table (keys ``latitude``, ``longitude``, ``timezone``,
        ``altitude``, ``north``).

        Parameters
        ----------
        table : dict
            The table.
        source : str, default "<arrays>"
            The file, for error messages.

        Returns
        -------
        Site

        Raises
        ------
        SceneError
            For an unknown key, a missing latitude or longitude, or an invalid value.
        """
        if not isinstance(table, dict):
            raise SceneError(source, "site", f"needs a table, got {type(table).__name__}")
        known = {"latitude", "longitude", "timezone", "altitude", "north"}
        extra = sorted(set(table) - known)
        if extra:
            raise SceneError(source, f"site.{extra[0]}", f"is not a site key (allowed: {', '.join(sorted(known))})")
        for key in ("latitude", "longitude"):
            if key not in table:
                raise SceneError(source, f"site.{key}", "is required (degrees)")
        return cls(source=str(source), **table)

    def axes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(east, north, up)``: the site's compass as unit vectors in scene coordinates (right-handed)."""
        north = np.asarray(self.north, np.float64)
        return np.cross(north, UP), north, UP.copy()


class SunPath(NamedTuple):
    """The sun at each step of a time range (K steps).

    Attributes
    ----------
    times : pandas.DatetimeIndex
        The steps, local times of the site's time zone.
    elevation : (K,) float64 ndarray
        Apparent elevation above the horizon (degrees; refraction included).
    azimuth : (K,) float64 ndarray
        Degrees clockwise from north (90 = east).
    directions : (K, 3) float64 ndarray
        Unit vectors from the site toward the sun, in scene coordinates.
    up : (K,) bool ndarray
        Whether the sun's centre is above the horizon (elevation > 0).
    dni : (K,) float64 ndarray or None
        Clear-sky direct normal irradiance (W/m^2, pvlib's Ineichen model), when asked for.
    """

    times: pandas.DatetimeIndex
    elevation: np.ndarray
    azimuth: np.ndarray
    directions: np.ndarray
    up: np.ndarray
    dni: np.ndarray | None


def parse_step(step: str, source: str = "<arrays>", field: str = "step") -> pandas.Timedelta:
    """A positive time step from text such as ``"10min"``, ``"1h"``, ``"30s"`` (pandas' offsets).

    Parameters
    ----------
    step : str
        The step.
    source, field : str
        Where it came from, for the error message.

    Returns
    -------
    pandas.Timedelta

    Raises
    ------
    SceneError
        For text that is not a positive duration.
    """
    import pandas as pd

    try:
        td = pd.Timedelta(str(step))
    except (ValueError, TypeError):
        td = None
    if td is None or pd.isna(td) or td <= pd.Timedelta(0):
        raise SceneError(source, field, f"needs a positive duration such as \"10min\", \"1h\" or \"30s\", got {step!r}")
    return td


def sun_path(site: Site, start: str, end: str, step: str = "10min", irradiance: bool = False) -> SunPath:
    """Where the sun is over ``site`` at every ``step`` from ``start`` to ``end`` (both included when on a step).

    Parameters
    ----------
    site : Site
        The site.
    start, end : str
        ISO dates or date-times (``"2026-06-21"``, ``"2026-06-21T05:00"``), local times of ``site.timezone``
        unless they carry an offset.
    step : str, default "10min"
        The step (:func:`parse_step`).
    irradiance : bool, default False
        Also the clear-sky direct normal irradiance.

    Returns
    -------
    SunPath

    Raises
    ------
    SceneError
        For a time that cannot be read, an end before the start, or a bad step.
    """
    import pandas as pd
    import pvlib

    td = parse_step(step, site.source)
    ends = []
    for name, value in (("start", start), ("end", end)):
        try:
            t = pd.Timestamp(value)
        except (ValueError, TypeError):
            t = None
        if t is None or pd.isna(t):
            raise SceneError(site.source, name, f"needs an ISO date or date-time (e.g. \"2026-06-21T05:00\"), "
                             f"got {value!r}")
        ends.append(t.tz_localize(site.timezone) if t.tzinfo is None else t.tz_convert(site.timezone))
    if ends[1] < ends[0]:
        raise SceneError(site.source, "end", f"is before the start ({ends[1]} < {ends[0]})")
    times = pd.date_range(ends[0], ends[1], freq=td)
    pos = pvlib.solarposition.get_solarposition(times, site.latitude, site.longitude, altitude=site.altitude)
    el = pos["apparent_elevation"].to_numpy(np.float64)
    az = pos["azimuth"].to_numpy(np.float64)
    east, north, up = site.axes()
    e, a = np.radians(el), np.radians(az)
    dirs = (np.cos(e) * np.sin(a))[:, None] * east + (np.cos(e) * np.cos(a))[:, None] * north \
        + np.sin(e)[:, None] * up
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    dni = None
    if irradiance:
        place = pvlib.location.Location(site.latitude, site.longitude, tz=site.timezone, altitude=site.altitude)
        dni = place.get_clearsky(times, model="ineichen")["dni"].to_numpy(np.float64, copy=True)
        dni[el <= 0.0] = 0.0
    return SunPath(times, el, az, dirs, el > 0.0, dni)
