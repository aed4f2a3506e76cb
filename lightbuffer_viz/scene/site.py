"""Where a scene is on Earth: a scene file's ``[site]`` table (latitude, longitude, time zone, altitude, and
where north is in the scene's axes).  Sun studies (:mod:`lightbuffer_viz.sun`) read it; the scene only carries it.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import SceneError
from .validate import number, text, vec3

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
