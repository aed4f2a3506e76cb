"""Sweeps: one light of a scene at many positions or sizes, its occlusion at every receiver vertex for each, and the mean.

A sweep is a field (:func:`lightbuffer_viz.fields.scene_field`, uniform: the same vertices for every step) of a
scene whose lights are the swept light's positions (:func:`sweep_lights`), so it is computed by the same engine,
on threads here or, inside :func:`lightbuffer_viz.cluster.scheduler` (``lbviz sweep --scheduler``), on a Dask
cluster.  The summary ``mean_occlusion`` is the time-integrated occlusion over equally long steps (the exposure is
``1 - mean_occlusion``).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from . import config
from .errors import SceneError

if TYPE_CHECKING:
    import os
    from collections.abc import Callable

    import pyvista

    from .scene.light import AreaLight
    from .scene.scene import Scene


def orbit_centers(light: AreaLight, steps: int, degrees: float = 360.0) -> np.ndarray:
    """``steps`` positions of ``light``'s centre turned about the vertical (z) axis through the point it aims at.

    Parameters
    ----------
    light : AreaLight
        The light; step 0 is where it is.
    steps : int
        Positions, >= 1.
    degrees : float, default 360
        The whole turn the steps cover; 360 spaces them evenly round a full circle (the last step one
        interval before the first again).

    Returns
    -------
    (steps, 3) float64 ndarray
        The centres.

    Raises
    ------
    SceneError
        For fewer than one step or a non-finite angle.
    """
    from .scene.variants import aim_point

    if int(steps) != steps or steps < 1:
        raise SceneError("sweep", "orbit", f"needs a whole number of steps >= 1, got {steps!r}")
    if not np.isfinite(degrees):
        raise SceneError("sweep", "degrees", f"needs a finite angle, got {degrees!r}")
    aim, c = aim_point(light), np.asarray(light.center, np.float64)
    full = abs(degrees) % 360.0 == 0.0
    angles = np.radians(degrees) * np.arange(int(steps)) / (int(steps) if full else max(1, int(steps) - 1))
    d = c - aim
    cos, sin = np.cos(angles), np.sin(angles)
    return np.column_stack([aim[0] + cos * d[0] - sin * d[1], aim[1] + sin * d[0] + cos * d[1],
                            np.full(len(angles), c[2])])


def path_centers(path: str | os.PathLike) -> np.ndarray:
    """The light's centres from a file: ``.npy`` of shape (K, 3), or text (``.csv``, ``.txt``) of K rows ``x, y, z``.

    Parameters
    ----------
    path : str or os.PathLike
        The file.

    Returns
    -------
    (K, 3) float64 ndarray
        The centres, K >= 1.

    Raises
    ------
    SceneError
        For a file that cannot be read or is not K rows of three finite numbers.
    """
    path = Path(path)
    try:
        if path.suffix == ".npy":
            pts = np.load(path, allow_pickle=False)
        else:
            pts = np.loadtxt(path, delimiter="," if path.suffix == ".csv" else None, ndmin=2, comments="#")
    except (OSError, ValueError) as e:
        raise SceneError(path, "path", f"cannot be read as light positions (.npy, or text rows x, y, z): {e}") \
            from None
    pts = np.asarray(pts)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 1 or not np.issubdtype(pts.dtype, np.number) \
            or not np.isfinite(pts).all():
        raise SceneError(path, "path", f"needs K >= 1 rows of three finite numbers x, y, z, got an array of shape "
                         f"{pts.shape}" + ("" if not np.issubdtype(pts.dtype, np.number) or np.isfinite(pts).all()
                                           else " with non-finite values"))
    return pts.astype(np.float64)


def sweep_lights(light: AreaLight, centers: np.ndarray, scales: np.ndarray | None = None) -> list[AreaLight]:
    """``light`` moved to each of ``centers``, aimed at the point it aims at now, and scaled by each of
    ``scales`` (named ``NAME@k``).

    Parameters
    ----------
    light : AreaLight
        The light swept.
    centers : (K, 3) array_like of float
        Its centres.
    scales : (K,) array_like of float, optional
        Its size at each step, a factor on its own (:func:`lightbuffer_viz.scene.variants.scaled_light`);
        default 1 at every step.

    Returns
    -------
    list of AreaLight
        One light per step; luxels and intensity kept (and the size, without ``scales``).

    Raises
    ------
    SceneError
        For a centre equal to the aim point, or a scale that is not a positive number.
    """
    import dataclasses

    from .scene.variants import scaled_light, with_frame

    centers = np.asarray(centers, np.float64)
    scales = np.ones(len(centers)) if scales is None else np.asarray(scales, np.float64).reshape(-1)
    if len(scales) != len(centers):
        raise SceneError("sweep", "sizes", f"needs one scale per step ({len(centers)}), got {len(scales)}")
    return [dataclasses.replace(scaled_light(with_frame(light, center=c), f), name=f"{light.name}@{k}")
            for k, (c, f) in enumerate(zip(centers, scales))]


def size_steps(light: AreaLight, text: str) -> tuple[np.ndarray, np.ndarray]:
    """The steps of a size sweep from ``--sizes F1,F2,...``: the light where it is, scaled by each factor.

    Parameters
    ----------
    light : AreaLight
        The light swept.
    text : str
        Comma-separated factors > 0 on the light's size (1 = as the scene gives it).

    Returns
    -------
    centers : (K, 3) float64 ndarray
        The light's centre at every step.
    scales : (K,) float64 ndarray
        The factors.

    Raises
    ------
    SceneError
        For a list that is not positive finite numbers.
    """
    try:
        scales = np.array([float(x) for x in str(text).split(",") if x.strip()], np.float64)
    except ValueError:
        scales = np.array([np.nan])
    if len(scales) < 1 or not np.isfinite(scales).all() or (scales <= 0).any():
        raise SceneError("sweep", "--sizes", f"needs comma-separated factors > 0 on the light's size (e.g. "
                         f"0.5,1,2), got {text!r}")
    return np.repeat(np.asarray(light.center, np.float64)[None], len(scales), axis=0), scales


def sweep_field(scene: Scene, centers: np.ndarray, light: int | str = 0, max_edge: float | None = None,
                lb_resolution: int = config.DEFAULT_LB_RESOLUTION, terminator: str = "smooth",
                progress: Callable[[int], object] | None = None,
                scales: np.ndarray | None = None) -> tuple[pyvista.PolyData, Scene]:
    """Occlusion of ``light`` at each of ``centers`` at every receiver vertex, and its mean over the steps.

    Parameters
    ----------
    scene : Scene
        The scene; its other lights are left out.
    centers : (K, 3) array_like of float
        The light's centres (:func:`orbit_centers`, :func:`path_centers`).
    light : int or str, default 0
        The light swept.
    max_edge : float, optional
        Receivers subdivided uniformly to this edge (default ``config.FIELD_UNIFORM_EDGE`` of the meshes'
        diagonal); every step has the same vertices.
    lb_resolution : int, default ``config.DEFAULT_LB_RESOLUTION``
        ``B`` (speed only).
    terminator : {"smooth", "none"}, default "smooth"
        As in :func:`lightbuffer_viz.fields.occlusion_field`.
    progress : callable, optional
        ``progress(k)`` after each chunk of ``k`` point evaluations.
    scales : (K,) array_like of float, optional
        The light's size at each step, a factor on its own (:func:`sweep_lights`; :func:`size_steps`).

    Returns
    -------
    field : pyvista.PolyData
        Point arrays ``occlusion_<k>`` and ``state_<k>`` per step, ``mean_occlusion``; field data
        ``sweep_centers`` (K, 3), ``sweep_scales`` (K,) and the timings of :func:`~lightbuffer_viz.fields.scene_field`.
    sweep_scene : Scene
        The scene with one light per step (for the views).

    Raises
    ------
    SceneError
        For an unknown light, a step whose light faces away from the scene or has a caster behind it (named
        ``NAME@k``), or an invalid setting.
    """
    from .fields import scene_field
    from .scene.variants import scene_with_lights

    centers = np.asarray(centers, np.float64)
    if centers.ndim != 2 or centers.shape[1] != 3 or len(centers) < 1:
        raise SceneError(scene.source, "sweep centers", f"needs (K, 3) points, K >= 1, got shape {centers.shape}")
    swept = scene_with_lights(scene, sweep_lights(scene.light(light), centers, scales))
    if max_edge is None:
        lo, hi = scene.bounds(False)
        max_edge = float(np.linalg.norm(hi - lo)) * config.FIELD_UNIFORM_EDGE
    field, _ = scene_field(swept, lb_resolution, max_edge, progress=progress, refine=False, terminator=terminator)
    occ = np.stack([np.asarray(field.point_data[f"occlusion_{k}"]) for k in range(len(centers))])
    field.point_data["mean_occlusion"] = occ.mean(axis=0)
    field.field_data["sweep_centers"] = centers
    field.field_data["sweep_scales"] = np.ones(len(centers)) if scales is None else np.asarray(scales, np.float64)
    return field, swept
