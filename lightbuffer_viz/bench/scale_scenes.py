"""Scenes of ``lbviz bench scale``: the same shapes at growing tessellation.

Each family keeps its shapes and changes only how finely they are
tessellated (the city keeps its footprint and adds buildings), so time per
point against triangles measures how the engines scale.  Every scene is
built procedurally or from PyVista's offline examples: nothing is
downloaded.

All share one light: a disk of radius 1.5 with 16 x 16 cells (208 luxels),
17 from the scene centre at elevation 55 degrees (the issue's measurements).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..scene import AreaLight, Mesh, Scene

if TYPE_CHECKING:
    from numpy.typing import ArrayLike
from ..scene.mesh import subdivide
from ..scene.primitives import plane, sphere

#: families and their tessellation per size tier
FAMILIES = ("sphere", "city", "terrain", "nut")
TIERS = {"20k": 2e4, "300k": 3e5, "1.3M": 1.3e6, "5M": 5e6}


def light_for(centre: ArrayLike, distance: float = 17.0, elevation: float = 55.0, azimuth: float = -120.0,
              radius: float = 1.5, luxels: int = 16) -> AreaLight:
    """The benchmark light, aimed at ``centre``.

    Parameters
    ----------
    centre : (3,) array_like of float
        The point aimed at.
    distance : float, default 17.0
        Distance from ``centre`` (scene units).
    elevation, azimuth : float, default 55.0, -120.0
        Direction from ``centre``, degrees.
    radius : float, default 1.5
        The disk's radius.
    luxels : int, default 16
        Luxels per side.

    Returns
    -------
    AreaLight
        A disk named ``"key"``.
    """
    e, a = np.radians(elevation), np.radians(azimuth)
    direction = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
    c = np.asarray(centre, float)
    return AreaLight.disk(c + distance * direction, c, radius, luxels=luxels, name="key")


def sphere_scene(target: float) -> Scene:
    """A UV sphere of radius 1 floating over a 10 x 10 ground, about ``target`` triangles.

    Parameters
    ----------
    target : float
        Triangles wanted.

    Returns
    -------
    Scene
        The ground receives, the sphere casts.
    """
    # 2 * n_theta * (n_phi - 1) triangles with n_theta = 2 n_phi
    n_phi = max(4, int(round(0.5 + np.sqrt(target / 4.0))))
    ground = plane(size=(10.0, 10.0), name="ground")
    ball = sphere(center=(0, 0, 1.5), radius=1.0, resolution=(2 * n_phi, n_phi), name="sphere",
                  receives_shadows=False)
    return Scene([ground, ball], [light_for((0, 0, 1.25))], name=f"sphere ({ball.n_faces:,} triangles)")


def _boxes(centres, sizes):
    """One mesh of axis-aligned boxes (12 outward triangles each)."""
    unit = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], float) - 0.5
    faces = np.array([[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
                      [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]])
    n = len(centres)
    v = (centres[:, None, :] + unit[None] * sizes[:, None, :]).reshape(-1, 3)
    f = (faces[None] + 8 * np.arange(n)[:, None, None]).reshape(-1, 3)
    return v, f


def city_scene(target: float, seed: int = 0) -> Scene:
    """Buildings on a 10 x 10 ground: an n x n grid of boxes of random heights, about ``target`` triangles.

    Parameters
    ----------
    target : float
        Triangles wanted.
    seed : int, default 0
        Seed of the buildings' sizes.

    Returns
    -------
    Scene
        The ground receives, the buildings cast.
    """
    n = max(2, int(round(np.sqrt(target / 12.0))))
    rng = np.random.default_rng(seed)
    pitch = 8.0 / n
    ix, iy = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    cx = -4.0 + (ix.ravel() + 0.5) * pitch
    cy = -4.0 + (iy.ravel() + 0.5) * pitch
    foot = pitch * rng.uniform(0.35, 0.7, (n * n, 2))
    height = rng.lognormal(np.log(0.6), 0.6, n * n).clip(0.1, 3.0)
    centres = np.stack([cx, cy, height / 2], 1)
    sizes = np.stack([foot[:, 0], foot[:, 1], height], 1)
    v, f = _boxes(centres, sizes)
    buildings = Mesh(v, f, name="buildings", receives_shadows=False)
    ground = plane(size=(10.0, 10.0), name="ground")
    return Scene([ground, buildings], [light_for((0, 0, 0.5))], name=f"city ({buildings.n_faces:,} triangles)")


def terrain_height(x: ArrayLike, y: ArrayLike) -> np.ndarray:
    """A smooth procedural terrain (sum of a few sine ridges), heights about 0..1.4.

    Parameters
    ----------
    x, y : array_like of float
        Ground coordinates.

    Returns
    -------
    ndarray
        Heights, same shape.
    """
    return (0.45 * np.sin(0.9 * x + 0.3) * np.cos(0.7 * y) + 0.3 * np.sin(1.7 * x - 1.3 * y)
            + 0.15 * np.cos(2.9 * x + 2.1 * y) + 0.7)


def terrain_scene(target: float) -> Scene:
    """A 10 x 10 heightfield, about ``target`` triangles; it shadows itself (receivers on the terrain).

    Parameters
    ----------
    target : float
        Triangles wanted.

    Returns
    -------
    Scene
        One mesh, casting and receiving.
    """
    n = max(2, int(round(np.sqrt(target / 2.0))))
    ground = plane(size=(10.0, 10.0), resolution=(n, n), name="terrain")
    v = ground.vertices.copy()
    v[:, 2] = terrain_height(v[:, 0], v[:, 1])
    mesh = Mesh(v, ground.faces, name="terrain")
    return Scene([mesh], [light_for((0, 0, 0.7), elevation=35.0)], name=f"terrain ({mesh.n_faces:,} triangles)")


def nut_scene(target: float) -> Scene:
    """PyVista's offline nut (1,046 triangles) scaled to 2.5 across, split 4^k times, over a ground.

    Parameters
    ----------
    target : float
        Triangles wanted (the nut is subdivided to the nearest power of 4).

    Returns
    -------
    Scene
        The ground receives, the nut casts.
    """
    from pyvista import examples

    surface = examples.load_nut().extract_surface(algorithm="dataset_surface").triangulate()
    v = np.asarray(surface.points, float)
    f = np.asarray(surface.faces).reshape(-1, 4)[:, 1:]
    lo, hi = v.min(axis=0), v.max(axis=0)
    v = (v - (lo + hi) / 2) * (2.5 / (hi - lo).max()) + [0.0, 0.0, 1.6]
    nut = Mesh(v, f, name="nut", receives_shadows=False)
    levels = max(0, int(round(np.log(max(target, 1) / nut.n_faces) / np.log(4.0))))
    nut = subdivide(nut, levels)
    ground = plane(size=(10.0, 10.0), name="ground")
    return Scene([ground, nut], [light_for((0, 0, 1.2))], name=f"nut ({nut.n_faces:,} triangles)")


BUILDERS = {"sphere": sphere_scene, "city": city_scene, "terrain": terrain_scene, "nut": nut_scene}


def scale_scene(family: str, target: float) -> Scene:
    """The scene of ``family`` at about ``target`` triangles.

    Parameters
    ----------
    family : str
        One of :data:`FAMILIES`.
    target : float
        Triangles wanted.

    Returns
    -------
    Scene
        The scene.
    """
    return BUILDERS[family](target)
