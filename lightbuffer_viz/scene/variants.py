"""Variants of a scene's lights: other radii, sizes, luxel grids, places and names (for the CLI, studies and
the GUI).

Each returns new lights (the scene model is plain data; nothing is modified
in place) that keep every other property of the original: frame, pattern,
seed, name, colour, attenuation, spot cone, window, and the per-luxel intensity
table wherever the luxel grid stays the same.  This module is the one place
that rebuilds a light (the views, the GUI, the CLI and the study call it).
"""

import dataclasses
from typing import TYPE_CHECKING

import numpy as np

from ..errors import SceneError
from .light import AreaLight, light_frame
from .validate import positive, vec3

if TYPE_CHECKING:
    from collections.abc import Iterable, Sequence

    from .scene import Scene


def _rebuilt(light, built):
    """``light`` with the luxel grid of ``built`` (same frame and appearance)."""
    return dataclasses.replace(light, shape=built.shape, cell_origin=built.cell_origin, cell_size=built.cell_size,
                               mask=built.mask, samples=built.samples, intensity=built.intensity,
                               radius=built.radius, outline=built.outline)


def with_radius(light: AreaLight, radius: float) -> AreaLight:
    """The same light with another radius (disk and round mask lights only).

    Parameters
    ----------
    light : AreaLight
        A disk, or a mask light with square cells (it has an equal-area radius).
    radius : float
        The new radius (scene units).

    Returns
    -------
    AreaLight
        The light rebuilt on its own grid, pattern and seed; every other property kept.

    Raises
    ------
    SceneError
        For a light of another shape, or an invalid radius.
    """
    if light.shape == "disk":
        built = AreaLight.disk(light.center, light.center + light.w, radius, luxels=light.grid[0],
                               pattern=light.pattern, seed=light.seed, intensity=light.intensity, up=light.v)
    elif light.shape == "mask" and light.radius is not None:
        built = AreaLight.from_mask(light.center, light.center + light.w, light.mask, radius=radius,
                                    pattern=light.pattern, seed=light.seed, intensity=light.intensity, up=light.v)
    else:
        raise SceneError("<arrays>", f"light {light.name!r}.radius",
                         f"only disk and round mask lights have a radius; this one is a {light.shape}")
    return _rebuilt(light, built)


def _flat_rebuilt(light, luxels, intensity=None):
    """A rectangle or polygon light rebuilt on ``luxels`` (g or [gx, gy]) with its own pattern; else None."""
    if light.shape == "rectangle":
        x0, x1, y0, y1 = light.extent
        built = AreaLight.rectangle(light.center, light.center + light.w, x1 - x0, y1 - y0, luxels=luxels,
                                    pattern=light.pattern, seed=light.seed, intensity=intensity, up=light.v)
    elif light.shape == "polygon":
        built = AreaLight.polygon(light.center, light.center + light.w, light.outline, luxels=luxels,
                                  pattern=light.pattern, seed=light.seed, intensity=intensity, up=light.v)
    else:
        return None
    return _rebuilt(light, built)


def _regrid_intensity(light, g):
    """Refuse to move a per-luxel intensity table onto another grid (there is no right way to guess it)."""
    if light.intensity is not None and tuple(light.grid) != (g, g):
        gx, gy = light.grid
        raise SceneError("<arrays>", f"light {light.name!r}.intensity",
                         f"a per-luxel intensity table is given for its {gx} x {gy} luxels and cannot be moved to "
                         f"{g} x {g}; keep luxels = [{gx}, {gy}], or give a table for the new grid")


def with_luxels(light: AreaLight, g: int) -> AreaLight:
    """The same light on a ``g x g`` grid; a mask light becomes a disk of its equal-area radius.

    A light with a per-luxel intensity table keeps it when the grid is unchanged and is refused otherwise.

    Parameters
    ----------
    light : AreaLight
        The light.
    g : int
        Luxels per side, 1..64.

    Returns
    -------
    AreaLight
        The regridded light.

    Raises
    ------
    SceneError
        For an intensity table on another grid, a light that cannot be regridded (a mask light without
        square cells), or an invalid ``g``.
    """
    _regrid_intensity(light, g)
    if light.is_distant:  # its disk of directions on a g x g grid, in tangent coordinates on its own frame
        built = AreaLight.distant(light.direction, light.angular_diameter, luxels=g, pattern=light.pattern,
                                  seed=light.seed, intensity=light.intensity, up=light.v)
        return _rebuilt(light, built)
    if light.shape in ("disk", "mask") and light.radius is not None:
        built = AreaLight.disk(light.center, light.center + light.w, light.radius, luxels=g,
                               pattern=light.pattern, seed=light.seed, intensity=light.intensity, up=light.v)
        return _rebuilt(light, built)
    built = _flat_rebuilt(light, g, light.intensity)
    if built is None:
        raise SceneError("<arrays>", f"light {light.name!r}.luxels", f"cannot regrid a {light.shape} light")
    return built


def with_pattern(light: AreaLight, pattern: str) -> AreaLight:
    """The same light with luxels placed by another pattern (``"grid"`` or ``"jittered"``).

    Same frame, size, grid, seed, intensity table, name and appearance; only the samples move.

    Parameters
    ----------
    light : AreaLight
        The light.
    pattern : {"grid", "jittered"}
        The new pattern.

    Returns
    -------
    AreaLight
        The light with its samples re-placed (``light`` itself for a point light or the same pattern).

    Raises
    ------
    SceneError
        For an unknown pattern or a light whose luxels cannot be re-placed.
    """
    if light.is_point or pattern == light.pattern:
        return light
    light = dataclasses.replace(light, pattern=pattern)
    if light.is_distant:  # its disk of directions, re-placed in tangent coordinates on its own frame
        built = AreaLight.distant(light.direction, light.angular_diameter, luxels=light.grid[0], pattern=pattern,
                                  seed=light.seed, intensity=light.intensity, up=light.v)
        return _rebuilt(light, built)
    if light.shape in ("disk", "mask") and light.radius is not None:
        return with_radius(light, light.radius)
    if light.shape == "mask":  # a mask of given width and height
        x0, x1, y0, y1 = light.extent
        built = AreaLight.from_mask(light.center, light.center + light.w, light.mask.astype(np.uint8),
                                    width=x1 - x0, height=y1 - y0, pattern=pattern, seed=light.seed,
                                    intensity=light.intensity, up=light.v)
        return _rebuilt(light, built)
    built = _flat_rebuilt(light, list(light.grid), light.intensity)
    if built is None:
        raise SceneError("<arrays>", f"light {light.name!r}.pattern", f"cannot re-place a {light.shape} light's luxels")
    return built


def aim_point(light: AreaLight) -> np.ndarray:
    """The point ``light`` aims at.

    Parameters
    ----------
    light : AreaLight

    Returns
    -------
    (3,) float64 ndarray
        The aim its frame was made from (:attr:`AreaLight.frame_given`), else ``center + w``.
    """
    given = light.frame_given
    if given is not None and np.array_equal(given[0], light.center):
        return np.array(given[1], float)
    return light.center + light.w


def with_frame(light: AreaLight, center: "np.typing.ArrayLike | None" = None,
               aim: "np.typing.ArrayLike | None" = None) -> AreaLight:
    """The same light moved to ``center`` and aimed at ``aim``.

    A new frame (:func:`~.light.light_frame`, with the ``up`` it was made with, or its own ``v``), the same
    luxels on its plane, every other property kept.  ``frame_given`` records the values, so a scene writer
    can write them.

    Parameters
    ----------
    light : AreaLight
    center, aim : (3,) array_like of float or None
        World points; None keeps each.

    Returns
    -------
    AreaLight

    Raises
    ------
    SceneError
        A point that is not three finite numbers, or ``aim`` equal to ``center``.
    """
    where = f"light {light.name!r}"
    if light.is_distant:
        raise SceneError("<arrays>", f"{where}.center", "a distant light has no position or aim: set its direction "
                         "and angular diameter instead (with_direction)")
    c = np.array(light.center, float) if center is None else vec3(center, "<arrays>", f"{where}.center")
    a = aim_point(light) if aim is None else vec3(aim, "<arrays>", f"{where}.aim")
    given = light.frame_given
    up = given[2] if given is not None and np.array_equal(given[0], light.center) else np.array(light.v)
    u, v, w = light_frame(c, a, up, "<arrays>", where)
    return dataclasses.replace(light, center=c, u=u, v=v, w=w,
                               frame_given=(c.copy(), a.copy(), None if up is None else np.array(up, float)))


def with_direction(light: AreaLight, direction: "np.typing.ArrayLike | None" = None,
                   angular_diameter: float | None = None) -> AreaLight:
    """A distant light toward another ``direction`` and / or of another ``angular_diameter`` (degrees).

    The luxel grid, pattern, seed, intensity table, name and appearance stay; the frame follows the
    direction (with the ``up`` it was made with, where that is not parallel to the new direction).

    Parameters
    ----------
    light : AreaLight
        A distant light (:meth:`AreaLight.distant`).
    direction : (3,) array_like of float or None
        Toward the light (any nonzero length); None keeps it.
    angular_diameter : float or None
        Degrees, in (0, 30); None keeps it.

    Returns
    -------
    AreaLight
        ``light`` itself when nothing changes.

    Raises
    ------
    SceneError
        For a finite light, a zero or non-finite direction or an angular diameter outside (0, 30).
    """
    where = f"light {light.name!r}"
    if not light.is_distant:
        raise SceneError("<arrays>", f"{where}.direction", f"only a distant light has a direction (this one is a "
                         f"{light.shape} light: move it with with_frame)")
    if direction is None and angular_diameter is None:
        return light
    s = light.direction if direction is None else vec3(direction, "<arrays>", f"{where}.direction")
    ang = light.angular_diameter if angular_diameter is None else angular_diameter
    given = light.frame_given
    up = None if given is None or given[2] is None else np.array(given[2], float)
    n = float(np.linalg.norm(s))
    if up is not None and n > 0 and np.linalg.norm(np.cross(s / n, up / np.linalg.norm(up))) < 1e-6:
        up = None  # the new direction is along the old up: the default frame
    built = AreaLight.distant(s, ang, luxels=light.grid[0], pattern=light.pattern, seed=light.seed,
                              intensity=light.intensity, up=up, name=light.name, field=where)
    return dataclasses.replace(light, u=built.u, v=built.v, w=built.w, cell_origin=built.cell_origin,
                               cell_size=built.cell_size, mask=built.mask, samples=built.samples, radius=built.radius,
                               direction=built.direction, angular_diameter=built.angular_diameter,
                               frame_given=built.frame_given)


def given_size(light: AreaLight) -> tuple[float, float]:
    """``(width, height)`` of the light's grid rectangle as given: twice its corner's distance from the centre
    (the rectangle is centred), the values a rectangle's or a width-sized mask's constructor was given.

    Parameters
    ----------
    light : AreaLight

    Returns
    -------
    tuple of float
        Width along ``u`` and height along ``v`` (scene units).
    """
    return -2.0 * float(light.cell_origin[0]), -2.0 * float(light.cell_origin[1])


def with_size(light: AreaLight, radius: float | None = None, width: float | None = None,
              height: float | None = None, scale: float | None = None) -> AreaLight:
    """The same light at another size; the luxel grid, pattern, seed, intensity table, frame, name and
    appearance stay.

    Parameters
    ----------
    light : AreaLight
    radius : float or None
        A disk's or round mask's radius (scene units).
    width, height : float or None
        A rectangle's (or a width-sized mask's) extent along ``u`` and ``v`` (scene units).
    scale : float or None
        A polygon's outline scaled about its centre.

    Returns
    -------
    AreaLight

    Raises
    ------
    SceneError
        A size the light's shape does not have, or a value out of range.
    """
    where = f"light {light.name!r}"
    if radius is not None:
        light = with_radius(light, radius)
    if width is None and height is None and scale is None:
        return light
    wd0, ht0 = given_size(light)
    if light.shape == "rectangle" and scale is None:
        wd = wd0 if width is None else positive(width, "<arrays>", f"{where}.width", allow_zero=True)
        ht = ht0 if height is None else positive(height, "<arrays>", f"{where}.height", allow_zero=True)
        built = AreaLight.rectangle(light.center, light.center + light.w, wd, ht, luxels=list(light.grid),
                                    pattern=light.pattern, seed=light.seed, intensity=light.intensity, up=light.v)
    elif light.shape == "mask" and light.radius is None and scale is None:
        wd = wd0 if width is None else positive(width, "<arrays>", f"{where}.width")
        ht = ht0 if height is None else positive(height, "<arrays>", f"{where}.height")
        built = AreaLight.from_mask(light.center, light.center + light.w, light.mask.astype(np.uint8), width=wd,
                                    height=ht, pattern=light.pattern, seed=light.seed, intensity=light.intensity,
                                    up=light.v)
    elif light.shape == "polygon" and width is None and height is None:
        s = positive(scale, "<arrays>", f"{where}.scale")
        built = AreaLight.polygon(light.center, light.center + light.w, light.outline * s, luxels=list(light.grid),
                                  pattern=light.pattern, seed=light.seed, intensity=light.intensity, up=light.v)
    else:
        given = ", ".join(k for k, x in (("width", width), ("height", height), ("scale", scale)) if x is not None)
        raise SceneError("<arrays>", where, f"a {light.shape} light has no {given}: disks and round masks take "
                         "radius, rectangles width and height, polygons scale")
    return _rebuilt(light, built)


def scaled_light(light: AreaLight, factor: float) -> AreaLight:
    """The same light ``factor`` times its size, whatever its shape (a point light stays a point).

    Parameters
    ----------
    light : AreaLight
    factor : float
        The scale, > 0: a disk's or round mask's radius, a rectangle's or mask's width and height, a polygon's
        outline, all multiplied by it.

    Returns
    -------
    AreaLight
        Rebuilt through :func:`with_size` (grid, pattern, seed, intensity, frame, name and appearance kept).
    """
    factor = positive(factor, "<arrays>", f"light {light.name!r} scale")
    if factor == 1.0 or light.shape == "disk" and light.radius == 0.0:  # AreaLight.point: a disk of radius 0
        return light
    if light.shape == "disk" or light.shape == "mask" and light.radius is not None:
        return with_size(light, radius=light.radius * factor)
    if light.shape == "polygon":
        return with_size(light, scale=factor)
    wd, ht = given_size(light)
    return with_size(light, width=wd * factor, height=ht * factor)


def renamed(light: AreaLight, name: str) -> AreaLight:
    """The same light called ``name``.

    Parameters
    ----------
    light : AreaLight
    name : str
        A non-empty name.

    Returns
    -------
    AreaLight

    Raises
    ------
    SceneError
        An empty or non-string name.
    """
    if not isinstance(name, str) or not name.strip():
        raise SceneError("<arrays>", f"light {light.name!r}.name", f"must be a non-empty string, got {name!r}")
    return dataclasses.replace(light, name=name)


def light_variant(light: AreaLight, radius: float | None = None, luxels: int | None = None,
                  pattern: str | None = None) -> AreaLight:
    """``light`` with any of: another luxel ``pattern``, a ``luxels x luxels`` grid, another ``radius``.

    None keeps the light's own.  Applied in that order, so a mask light given
    ``luxels`` becomes a disk of its equal-area radius first.

    Parameters
    ----------
    light : AreaLight
        The light.
    radius : float, optional
        Another radius (:func:`with_radius`).
    luxels : int, optional
        Another ``luxels x luxels`` grid (:func:`with_luxels`).
    pattern : {"grid", "jittered"}, optional
        Another pattern (:func:`with_pattern`).

    Returns
    -------
    AreaLight
        The variant (``light`` itself when nothing changes).

    Raises
    ------
    SceneError
        As the functions it applies.
    """
    if pattern is not None:
        light = with_pattern(light, pattern)
    if luxels is not None and (light.shape == "mask" or tuple(light.grid) != (luxels, luxels)):
        light = with_luxels(light, luxels)
    if radius is not None and (light.radius is None or not np.isclose(radius, light.radius, rtol=1e-12)):
        light = with_radius(light, radius)
    return light


def scene_with_lights(scene: "Scene", lights: "Iterable[AreaLight]") -> "Scene":
    """A copy of ``scene`` with other lights (re-checked against the geometry).

    Parameters
    ----------
    scene : Scene
        The scene.
    lights : iterable of AreaLight
        The new lights.

    Returns
    -------
    Scene
        The copy; meshes, materials and camera are shared.

    Raises
    ------
    SceneError
        When a light faces away from the scene.
    """
    return dataclasses.replace(scene, lights=list(lights))


def scene_with_radii(scene: "Scene", radii: "float | Sequence[float]") -> "Scene":
    """``scene`` with light ``k`` resized to ``radii[k]``.

    Parameters
    ----------
    scene : Scene
        The scene; its lights must be disks or round mask lights.
    radii : float or sequence of float
        One radius for every light, or one per light (scene units).

    Returns
    -------
    Scene
        The copy.

    Raises
    ------
    SceneError
        As :func:`with_radius`.
    """
    radii = np.broadcast_to(np.asarray(radii, float), (len(scene.lights),))
    return scene_with_lights(scene, [with_radius(light, r) for light, r in zip(scene.lights, radii)])


def scene_with_luxels(scene: "Scene", g: int) -> "Scene":
    """``scene`` with every light on a ``g x g`` luxel grid.

    Parameters
    ----------
    scene : Scene
        The scene.
    g : int
        Luxels per side, 1..64.

    Returns
    -------
    Scene
        The copy.

    Raises
    ------
    SceneError
        As :func:`with_luxels`.
    """
    return scene_with_lights(scene, [with_luxels(light, g) for light in scene.lights])


def scaled_scene(scene: "Scene", scale: float = 1.0, translate: "np.typing.ArrayLike" = (0.0, 0.0, 0.0)) -> "Scene":
    """``scene`` uniformly scaled about the origin, then translated (meshes, lights and camera).

    The result is the same picture at another size and place: every answer
    of the engine should be the same (tested on the hard cases at 1e-6,
    1e6 and 1e6 away from the origin).

    Parameters
    ----------
    scene : Scene
        The scene.
    scale : float, default 1.0
        Uniform scale factor.
    translate : (3,) array_like of float, default (0, 0, 0)
        Offset added after scaling (scene units).

    Returns
    -------
    Scene
        The scaled copy (distant lights unchanged: their luxels are directions).
    """
    s = float(scale)
    t = np.asarray(translate, float)
    meshes = [m.transformed(scale=s, translate=t) for m in scene.meshes]
    lights = [dataclasses.replace(
        x, center=x.center * s + t, cell_origin=x.cell_origin * s, cell_size=x.cell_size * s, samples=x.samples * s,
        radius=None if x.radius is None else x.radius * s, outline=None if x.outline is None else x.outline * s)
        if not x.is_distant else x  # a distant light's luxels are directions: unchanged
        for x in scene.lights]
    cam = scene.camera
    if cam is not None:
        cam = dataclasses.replace(cam, eye=tuple(np.asarray(cam.eye) * s + t), look_at=tuple(np.asarray(cam.look_at) * s + t))
    return dataclasses.replace(scene, meshes=meshes, lights=lights, camera=cam)
