"""Sun studies: hours of direct sun (and irradiation) at every receiver vertex, from the sun as a disk.

Solar positions come from pvlib (:func:`pvlib.solarposition.get_solarposition`, NREL's SPA), never from an
algorithm of our own; the Earth-sun distance (the disk's size) from :func:`pvlib.solarposition.nrel_earthsun_distance`;
clear-sky direct normal irradiance, when asked for, from pvlib's Ineichen model
(:meth:`pvlib.location.Location.get_clearsky`).  :func:`sun_path` turns them into unit vectors toward the sun
in the scene's coordinates: x east, y north, z up unless the scene's ``[site]`` table says where north is
(:class:`~lightbuffer_viz.scene.site.Site`)::

    [site]
    latitude = 48.85        # degrees, north positive
    longitude = 2.35        # degrees, east positive
    timezone = "Europe/Paris"
    north = [0.0, 1.0, 0.0] # the scene's horizontal direction of geographic north (default +y)

:func:`sun_study` (``lbviz sun``) puts the sun at each step as a distant disk light (:func:`sun_light`,
optionally limb-darkened) through the default engine's exact kernels, and sums at every vertex the hours of
the finite sun, of the point sun beside it, and optionally the direct irradiation.  docs/design.md §14
derives distant lights and gives the sun study's decisions (horizon, tangent plane, the rays' start, the
point sun, bands of steps).
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from . import config
from .api import ShadowSetup
from .errors import SceneError
from .scene.light import AreaLight
from .scene.site import Site

if TYPE_CHECKING:
    from collections.abc import Callable

    import pandas
    import pyvista

    from .scene.scene import Scene

__all__ = ["Site", "SunPath", "SunSettings", "limb_darkening", "parse_step", "sun_light", "sun_path", "sun_study"]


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
    angular_diameter : (K,) float64 ndarray
        The disk's angular diameter (degrees): ``2 asin(R_sun / distance)`` with the Earth-sun distance of
        pvlib (:func:`pvlib.solarposition.nrel_earthsun_distance`), 0.524..0.542.
    """

    times: pandas.DatetimeIndex
    elevation: np.ndarray
    azimuth: np.ndarray
    directions: np.ndarray
    up: np.ndarray
    dni: np.ndarray | None
    angular_diameter: np.ndarray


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
        unless they carry an offset.  An ``end`` that is a date alone means the end of that local day (23 or 25
        hours long when the clocks change), also after a ``start`` on that day: from ``"2026-01-01"`` to
        ``"2026-12-31"`` is the whole year (its last step the last one before midnight).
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
        For a time that cannot be read, a local time the clocks skip or repeat (give its offset), an end
        before the start, or a bad step.
    """
    import pandas as pd
    import pvlib

    td = parse_step(step, site.source)
    ends = []
    whole_day = _date_only(end)
    for name, value in (("start", start), ("end", end)):
        try:
            t = pd.Timestamp(value)
        except (ValueError, TypeError):
            t = None
        if t is None or pd.isna(t):
            raise SceneError(site.source, name, f"needs an ISO date or date-time (e.g. \"2026-06-21T05:00\"), "
                             f"got {value!r}")
        if t.tzinfo is None:
            try:
                t = t.tz_localize(site.timezone)
            except ValueError:  # pandas' NonExistentTimeError, AmbiguousTimeError: a clock change
                raise SceneError(site.source, name, f"{value!r} does not exist or is ambiguous in {site.timezone} "
                                 "(the clocks change then); give its UTC offset, e.g. \"2026-10-25T02:30+01:00\"",
                                 ) from None
        ends.append(t.tz_convert(site.timezone))
    if whole_day:  # the end of that local day: a calendar day (23 or 25 hours when the clocks change)
        last = ends[1] + pd.DateOffset(days=1)
        if last <= ends[0]:
            raise SceneError(site.source, "end", f"is before the start (the end of {str(end).strip()} = {last} <= "
                             f"{ends[0]})")
        n = -(-(last - ends[0]) // td)  # the steps of [start, last)
    else:
        if ends[1] < ends[0]:
            raise SceneError(site.source, "end", f"is before the start ({ends[1]} < {ends[0]})")
        last = ends[1]
        n = (last - ends[0]) // td + 1  # the steps of [start, end]
    if n > config.SUN_MAX_STEPS:  # counted before any array is made: a mistyped step is not a hang
        raise SceneError(site.source, "step", f"{str(step).strip()!r} gives {n:,} steps from {ends[0]} to {last}; "
                         f"at most {config.SUN_MAX_STEPS:,} (config.SUN_MAX_STEPS): give a longer step")
    times = pd.date_range(ends[0], last, freq=td, inclusive="left" if whole_day else "both")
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
    distance = pvlib.solarposition.nrel_earthsun_distance(times).to_numpy(np.float64) * config.ASTRONOMICAL_UNIT_KM
    diameter = np.degrees(2.0 * np.arcsin(config.SOLAR_RADIUS_KM / distance))
    return SunPath(times, el, az, dirs, el > 0.0, dni, diameter)


def _date_only(value: object) -> bool:
    """Whether ``value`` is a date with no time of day (``"2026-06-21"``)."""
    import datetime

    if isinstance(value, datetime.datetime):
        return False
    if isinstance(value, datetime.date):
        return True
    try:
        datetime.date.fromisoformat(str(value).strip())
    except ValueError:
        return False
    return True


# ------------------------------------------------------------------------------------------ the sun as a light
@dataclasses.dataclass(frozen=True)
class SunSettings:
    """How a sun study samples the sun.

    Attributes
    ----------
    luxels : int, default ``config.SUN_LUXELS``
        ``G``: the disk's luxel grid is ``G x G`` (1..64; 1 is a point sun).
    pattern : {"grid", "jittered"}, default "grid"
        Cell centres, or one seeded random point per cell.
    limb_darkening : bool, default False
        Weigh the luxels by the linear limb-darkening law (:func:`limb_darkening`): the disk's rim is darker
        than its centre, as the paper's non-homogeneous light intensity.
    irradiance : bool, default False
        Also the direct irradiation in kWh/m^2 from pvlib's clear-sky direct normal irradiance.
    angular_diameter : float, optional
        Degrees, the same at every step; default the true one at each step (:attr:`SunPath.angular_diameter`).
    """

    luxels: int = config.SUN_LUXELS
    pattern: str = "grid"
    limb_darkening: bool = False
    irradiance: bool = False
    angular_diameter: float | None = None

    def __post_init__(self) -> None:
        """Check the settings as the sun's light checks them (:meth:`AreaLight.distant`), before any step: a bad
        one is one :class:`SceneError` (source ``"sun settings"``) naming it."""
        AreaLight.distant((0.0, 0.0, 1.0), 0.53 if self.angular_diameter is None else self.angular_diameter,
                          luxels=self.luxels, pattern=self.pattern, source="sun settings", field="sun")


def limb_darkening(light: AreaLight, u: float = config.SUN_LIMB_DARKENING_U) -> np.ndarray:
    """(G, G) relative intensities of a distant light's cells under the linear limb-darkening law.

    ``I(mu) / I(1) = 1 - u (1 - mu)``, ``mu = cos`` of the angle between the line of sight and the Sun's
    surface normal there: ``mu = sqrt(1 - rho^2)`` with ``rho = sin(theta) / sin(alpha)`` the sample's share
    of the disk's radius (``theta = atan |tau|`` its angle from the centre, ``alpha`` the disk's half-angle).
    Each cell is also weighed by the solid angle of its tangent-plane cell, ``(1 + |tau|^2)^(-3/2)`` (a
    change below 1e-5 for the sun).  ``u = 0.6`` by default: see ``config.SUN_LIMB_DARKENING_U``.

    Parameters
    ----------
    light : AreaLight
        A distant light (:meth:`AreaLight.distant`).
    u : float, default ``config.SUN_LIMB_DARKENING_U``
        The coefficient, 0..1.

    Returns
    -------
    (G, G) float64 ndarray
        The weights of every cell (those outside the disk too, which are not luxels).
    """
    tau = light.samples
    t2 = (tau ** 2).sum(axis=-1)
    sin_theta = np.sqrt(t2 / (1.0 + t2))
    sin_alpha = light.radius / np.sqrt(1.0 + light.radius ** 2)
    rho = np.minimum(sin_theta / sin_alpha, 1.0) if sin_alpha > 0 else np.zeros_like(t2)
    mu = np.sqrt(1.0 - rho ** 2)
    return (1.0 - u * (1.0 - mu)) * (1.0 + t2) ** -1.5


def sun_light(direction: np.ndarray, angular_diameter: float, settings: SunSettings = SunSettings(),
              name: str = "sun") -> AreaLight:
    """The sun toward ``direction`` as a distant light of ``angular_diameter`` degrees with ``settings``' luxels.

    Parameters
    ----------
    direction : (3,) float64 ndarray
        Toward the sun's centre (scene coordinates).
    angular_diameter : float
        Degrees.
    settings : SunSettings
        Luxels, pattern and limb darkening.
    name : str, default "sun"
        The light's name.

    Returns
    -------
    AreaLight
    """
    light = AreaLight.distant(direction, angular_diameter, luxels=settings.luxels, pattern=settings.pattern,
                              name=name, source="lbviz sun", field="sun")
    if settings.limb_darkening and settings.luxels > 1:
        light = AreaLight.distant(direction, angular_diameter, luxels=settings.luxels, pattern=settings.pattern,
                                  intensity=limb_darkening(light), name=name, source="lbviz sun", field="sun")
    return light


# ------------------------------------------------------------------------------------------------ sun study
@dataclasses.dataclass
class _SunWork:
    """What every band of a sun study needs (sent to each Dask worker once)."""

    scene: Scene  # the scene with no lights
    points: np.ndarray  # (N, 3) query points
    normals: np.ndarray  # (N, 3) unit normals (zero: no normal)
    lifts: np.ndarray  # (N,) each vertex's receiver offset: the rays start that far toward the sun
    directions: np.ndarray  # (K, 3) toward the sun at the steps evaluated
    diameters: np.ndarray  # (K,) degrees
    dni: np.ndarray | None  # (K,) W/m^2
    step_hours: float
    up: np.ndarray  # (3,) the site's up
    settings: SunSettings


class SunBand(NamedTuple):
    """A band of steps' sums: ``sun_hours``, ``sun_hours_point``, irradiation (or None), and per step the
    vertices evaluated for the finite and the point sun and the mean visible share over all vertices."""

    hours: np.ndarray
    hours_point: np.ndarray
    irradiation: np.ndarray | None
    evaluated: np.ndarray
    evaluated_point: np.ndarray
    mean_visible: np.ndarray
    build_s: float
    query_s: float


def centre_luxel(light: AreaLight) -> int | None:
    """The index (in luxel order) of the luxel whose direction is exactly the light's, or None.

    An odd grid's middle cell has its sample at ``tau = (0, 0)`` exactly when ``-r + (G // 2 + 1/2) (2r / G)``
    rounds to 0 (checked, not assumed); its ray is then the point sun's ray bit for bit, so the point sun
    costs nothing beyond the finite one.

    Parameters
    ----------
    light : AreaLight
        A distant light.

    Returns
    -------
    int or None
    """
    gx, gy = light.grid
    if gx % 2 == 0 or gy % 2 == 0:
        return None
    j, i = gy // 2, gx // 2
    if not light.mask[j, i] or light.samples[j, i, 0] != 0.0 or light.samples[j, i, 1] != 0.0:
        return None
    return int(np.count_nonzero(light.mask.ravel()[: j * gx + i]))


def _visible_share(setup: ShadowSetup, light: AreaLight, q: np.ndarray, normals: np.ndarray, cosn: np.ndarray,
                   up: np.ndarray, centre: int | None = None) -> tuple[np.ndarray, np.ndarray | None]:
    """The (weighted) share of ``light``'s luxels each point sees, (n,) float64, and whether it sees luxel
    ``centre`` ((n,) bool, or None without one).  A luxel is hidden by the scene (the engine), by the surface
    itself where its direction is behind the point's tangent plane, and by the Earth where it is below the
    horizon; the last two are tested only where some luxel can be."""
    from .engine.bits import rows_to_bool

    dirs = light.luxel_directions()
    above = dirs @ up > 0.0
    tan_a = float(light.radius)
    out = np.empty(len(q))
    seen = None if centre is None else np.empty(len(q), bool)
    if centre is not None:
        cj, ci = np.argwhere(light.mask)[centre]
    for s in range(0, len(q), config.STREAM_POINTS):
        e = min(s + config.STREAM_POINTS, len(q))
        rows, _ = setup.rows(q[s:e])
        share = 1.0 - setup.occlusion_from_rows(rows)
        if centre is not None:
            seen[s:e] = ((rows[:, cj] >> np.uint64(ci)) & np.uint64(1)).astype(bool)
        n, c = normals[s:e], cosn[s:e]
        has = (n != 0.0).any(axis=1)
        cut = np.flatnonzero(has & (c <= tan_a)) if above.all() else np.arange(e - s)
        if len(cut):
            vis = rows_to_bool(rows[cut], setup.light.mask) & above
            front = n[cut] @ dirs.T > 0.0
            vis &= front | ~has[cut, None]
            share[cut] = 1.0 - setup.occlusion_from_visible(vis)
            if centre is not None:
                seen[s + cut] = vis[:, centre]
        out[s:e] = share
    return out, seen


def sun_band(work: _SunWork, a: int, b: int, progress: Callable[[int], object] | None = None) -> SunBand:
    """Steps ``a..b-1`` of a sun study: the sums of their sun hours over every vertex.

    A vertex turned away from the whole disk (``n . s <= -tan(alpha)``; from the centre, ``n . s <= 0``, for
    the point sun) is not evaluated and gets nothing for that step.  The rays of a vertex start from its query
    point moved its receiver offset toward the sun, as a ray tracer starts its rays at ``t_min``: a point
    that lies on another caster's plane (a wall's foot on the ground, a face where two boxes meet) is then
    off that plane for every luxel and for the point sun alike, not a tie decided luxel by luxel.  The point
    sun is the finite sun's centre luxel when that luxel's direction is exactly the sun's
    (:func:`centre_luxel`: an odd grid), else a one-luxel light of its own.

    Parameters
    ----------
    work : _SunWork
        The study (:func:`sun_study`).
    a, b : int
        The steps (indices into ``work.directions``).
    progress : callable, optional
        ``progress(1)`` after each step.

    Returns
    -------
    SunBand
    """
    import time

    from .scene.variants import scene_with_lights

    n = len(work.points)
    hours, hours_p = np.zeros(n), np.zeros(n)
    irr = np.zeros(n) if work.dni is not None else None
    evaluated, evaluated_p = np.zeros(b - a, np.int64), np.zeros(b - a, np.int64)
    mean_visible = np.zeros(b - a)
    build_s = query_s = 0.0
    point_settings = dataclasses.replace(work.settings, luxels=1, limb_darkening=False)
    has = (work.normals != 0.0).any(axis=1)
    for k in range(a, b):
        s_dir, diameter = work.directions[k], float(work.diameters[k])
        cosn = work.normals @ s_dir
        t0 = time.perf_counter()
        light = sun_light(s_dir, diameter, work.settings)
        setup = ShadowSetup(scene_with_lights(work.scene, [light]), 0)
        centre = centre_luxel(light)
        setup_p = None
        if centre is None:
            point = sun_light(s_dir, diameter, point_settings, name="sun centre")
            setup_p = ShadowSetup(scene_with_lights(work.scene, [point]), 0)
        t1 = time.perf_counter()
        idx = np.flatnonzero(~has | (cosn > -float(light.radius)))
        p_mask = (~has | (cosn > 0.0)) & (float(s_dir @ work.up) > 0.0)
        # the rays start a receiver offset toward the sun (a ray tracer's t_min): a point on another caster's
        # plane, such as a wall's foot on the ground, is then off it for every luxel alike (no tie)
        start = work.points + work.lifts[:, None] * s_dir
        share = np.zeros(n)
        if len(idx):
            share[idx], seen = _visible_share(setup, light, start[idx], work.normals[idx], cosn[idx], work.up,
                                              centre)
            if seen is not None:  # the centre luxel's ray is the point sun's; its masks are the point sun's too
                hours_p[idx] += work.step_hours * seen
        idx_p = np.flatnonzero(p_mask)
        if setup_p is not None and len(idx_p):
            hours_p[idx_p] += work.step_hours * (1.0 - setup_p.occlusion(start[idx_p]))
        query_s += time.perf_counter() - t1
        build_s += t1 - t0
        hours += work.step_hours * share
        if irr is not None:
            irr += work.dni[k] * np.where(has, np.maximum(cosn, 0.0), 1.0) * share * (work.step_hours / 1000.0)
        evaluated[k - a], evaluated_p[k - a] = len(idx), len(idx_p)
        mean_visible[k - a] = float(share.mean()) if n else 0.0
        if progress is not None:
            progress(1)
    return SunBand(hours, hours_p, irr, evaluated, evaluated_p, mean_visible, build_s, query_s)


def _remote_band(work: _SunWork, a: int, b: int) -> SunBand:
    """:func:`sun_band` as a Dask task (no progress callback crosses the wire)."""
    return sun_band(work, a, b)


def sun_study(scene: Scene, site: Site, start: str, end: str, step: str = "10min",
              settings: SunSettings = SunSettings(), max_edge: float | None = None,
              progress: Callable[[int], object] | None = None) -> tuple[pyvista.PolyData, pandas.DataFrame, dict]:
    """Hours of direct sun (and optionally irradiation) at every receiver vertex of ``scene`` over a time range.

    The sun at each step is a distant disk light (:func:`sun_light`) through the default engine's exact
    kernels; the scene's own lights are ignored.  Steps when no part of the disk is above the horizon are
    skipped, and so is every vertex turned away from the sun at a step (:func:`sun_band`).  A luxel below the
    horizon counts as hidden (the Earth), and so does one behind a vertex's own tangent plane.  Each step
    stands for ``step`` of time: ``sun_hours = sum_k step_hours x visible share``.

    Inside a :func:`lightbuffer_viz.cluster.scheduler` block the bands of steps (``config.SUN_BAND_STEPS``)
    run on the cluster; here they run one after another with the points on threads.  Either way the bands'
    sums are added in band order, so the numbers are the same bit for bit.

    Parameters
    ----------
    scene : Scene
        Its receiving meshes carry the result, its casting meshes cast the shadows; it may have no lights.
    site : Site
        Where the scene is (its latitude, longitude, time zone and north).
    start, end, step : str
        The time range (:func:`sun_path`).
    settings : SunSettings
        Luxels, limb darkening, irradiance, angular diameter.
    max_edge : float, optional
        Receivers subdivided uniformly to this edge (scene units); default ``config.SUN_UNIFORM_EDGE`` of the
        meshes' diagonal (:func:`lightbuffer_viz.fields.uniform_edge`).
    progress : callable, optional
        ``progress(k)`` after every ``k`` steps (the steps skipped, with the sun down, first at once).

    Returns
    -------
    field : pyvista.PolyData
        The receivers with point arrays ``sun_hours``, ``sun_hours_point``, ``sun_hours_difference``
        (finite minus point) and, with irradiance, ``direct_irradiation_kwh_m2``; ``Normals``,
        ``query_points``; cell array ``mesh_id``; field data describing the run (site, range, luxels, pairs).
    steps : pandas.DataFrame
        One row per step of the range: ``time``, ``elevation_deg``, ``azimuth_deg``, ``angular_diameter_deg``,
        ``dni_w_m2`` (with irradiance), ``evaluated``, ``evaluated_point`` (vertices evaluated),
        ``mean_visible`` (the sun's mean visible share over all vertices).
    info : dict
        ``steps``, ``steps_evaluated``, ``vertices``, ``pairs`` (vertex, time pairs evaluated for the finite
        sun), ``pairs_point``, ``pairs_possible`` (vertices x steps), ``geometry_s``, ``build_s``, ``query_s``,
        ``total_s``.

    Raises
    ------
    SceneError
        When no mesh receives shadows, or for an invalid time range or setting.
    """
    import time

    import pandas as pd

    from .cluster import current, run_bands
    from .fields import scene_field, uniform_edge
    from .scene.variants import scene_with_lights

    t_start = time.perf_counter()
    if not isinstance(settings, SunSettings):
        raise SceneError(scene.source, "settings", f"expected SunSettings, got {type(settings).__name__}")
    bare = scene_with_lights(scene, [])
    path = sun_path(site, start, end, step, irradiance=settings.irradiance)
    diam = path.angular_diameter if settings.angular_diameter is None \
        else np.full(len(path.times), float(settings.angular_diameter))
    sun_light(np.array([0.0, 0.0, 1.0]), float(diam[0]) if len(diam) else 0.53, settings)  # checks the settings
    up = np.asarray(site.axes()[2])
    tan_half = np.tan(np.radians(diam / 2.0))
    keep = np.flatnonzero(path.directions @ up > -tan_half)  # some of the disk above the horizon
    edge = uniform_edge(scene, config.SUN_UNIFORM_EDGE) if max_edge is None else max_edge
    geometry, _ = scene_field(bare, max_edge=edge, refine=False)
    geometry_s = time.perf_counter() - t_start
    q = np.ascontiguousarray(geometry.point_data["query_points"], np.float64)
    normals = np.ascontiguousarray(geometry.point_data["Normals"], np.float64)
    step_hours = parse_step(step, site.source).total_seconds() / 3600.0
    lifts = np.ascontiguousarray(geometry.point_data["receiver_offset"], np.float64)
    work = _SunWork(bare, q, normals, lifts, path.directions[keep], diam[keep],
                    None if path.dni is None else path.dni[keep], step_hours, up, settings)
    bands = [(a, min(a + config.SUN_BAND_STEPS, len(keep))) for a in range(0, len(keep), config.SUN_BAND_STEPS)]
    if progress is not None and len(keep) < len(path.times):
        progress(len(path.times) - len(keep))  # the night's steps, skipped
    session = current()
    if session is not None:
        sizes = [b - a for a, b in bands]
        results = run_bands(_remote_band, work, bands, session,
                            None if progress is None else (lambda i: progress(sizes[i])), scene.source)
    else:
        results = [sun_band(work, a, b, progress) for a, b in bands]
    n = len(q)
    hours, hours_p = np.zeros(n), np.zeros(n)
    irr = np.zeros(n) if settings.irradiance else None
    for r in results:  # in band order, here and on a cluster alike
        hours += r.hours
        hours_p += r.hours_point
        if irr is not None:
            irr += r.irradiation
    evaluated = np.zeros(len(path.times), np.int64)
    evaluated_p = np.zeros(len(path.times), np.int64)
    mean_visible = np.zeros(len(path.times))
    if results:
        evaluated[keep] = np.concatenate([r.evaluated for r in results])
        evaluated_p[keep] = np.concatenate([r.evaluated_point for r in results])
        mean_visible[keep] = np.concatenate([r.mean_visible for r in results])

    field = geometry
    for key in [k for k in field.point_data.keys() if k not in ("Normals", "query_points", "receiver_offset")]:
        del field.point_data[key]
    for key in list(field.field_data.keys()):
        del field.field_data[key]
    field.point_data["sun_hours"] = hours
    field.point_data["sun_hours_point"] = hours_p
    field.point_data["sun_hours_difference"] = hours - hours_p
    if irr is not None:
        field.point_data["direct_irradiation_kwh_m2"] = irr
    steps = pd.DataFrame({"time": path.times, "elevation_deg": path.elevation, "azimuth_deg": path.azimuth,
                          "angular_diameter_deg": diam})
    if path.dni is not None:
        steps["dni_w_m2"] = path.dni
    steps["evaluated"] = evaluated
    steps["evaluated_point"] = evaluated_p
    steps["mean_visible"] = mean_visible
    info = {"steps": len(path.times), "steps_evaluated": len(keep), "vertices": n,
            "pairs": int(evaluated.sum()), "pairs_point": int(evaluated_p.sum()),
            "pairs_possible": n * len(path.times), "geometry_s": geometry_s,
            "build_s": float(sum(r.build_s for r in results)), "query_s": float(sum(r.query_s for r in results))}
    info["total_s"] = time.perf_counter() - t_start
    fd = field.field_data
    fd["scene"] = [scene.name]
    fd["site"] = [f"latitude {site.latitude:g}, longitude {site.longitude:g}, {site.timezone}"]
    fd["site_latitude"], fd["site_longitude"] = [site.latitude], [site.longitude]
    fd["site_timezone"], fd["site_north"] = [site.timezone], np.asarray(site.north)
    fd["start"], fd["end"], fd["step"] = [str(path.times[0]) if len(path.times) else str(start)], \
        [str(path.times[-1]) if len(path.times) else str(end)], [str(step)]
    fd["step_hours"] = [step_hours]
    fd["max_edge"] = [float(edge)]
    fd["angular_diameter_deg"] = [float(np.mean(diam[keep])) if len(keep) else float(np.mean(diam))]
    fd["luxels"] = [int(settings.luxels)]
    fd["sun_luxels"] = [sun_light(np.array([0.0, 0.0, 1.0]), 0.53, settings).n_luxels]
    fd["limb_darkening"] = [int(settings.limb_darkening)]
    fd["limb_darkening_u"] = [config.SUN_LIMB_DARKENING_U if settings.limb_darkening else 0.0]
    for key in ("steps", "steps_evaluated", "pairs", "pairs_point", "pairs_possible"):
        fd[key] = [info[key]]
    for key in ("geometry_s", "build_s", "query_s", "total_s"):
        fd[key] = [info[key]]
    return field, steps, info
