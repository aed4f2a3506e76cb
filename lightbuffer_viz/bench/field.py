"""``lbviz bench field``: fields refined along the shadow against uniform subdivision, side by side.

For each scene three fields of the same receivers are computed, exactly at
every vertex, with the same lights:

* **refined** — the default (:mod:`lightbuffer_viz.refine`): a modest start,
  split along the shadows down to each light's minimum edge;
* **uniform** — the previous default: every edge subdivided to the meshes'
  diagonal / 300 (``config.FIELD_UNIFORM_EDGE``);
* **reference** — uniform subdivision to the refined field's smallest
  minimum edge: what refinement would have to match everywhere.

The first two are timed (median of ``repeats`` runs after a warm-up run,
JIT compilation excluded) and then interpolated linearly (VTK's probe
filter, :meth:`pyvista.DataSetFilters.sample`) at every reference vertex; the
table gives the mean and largest occlusion error there, the share of the
area whose state (lit / penumbra / umbra) differs, and the largest error of
the lit / penumbra / umbra area shares.

The *user mesh* scene is what a user brings: a 10^4-vertex STL terrain
under a finely tessellated PLY ball, written to a temporary folder and read
through the scene loader like any user's files.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .. import config
from ..fields import scene_field, state_area_shares, vertex_areas
from ..examples import scene_path
from ..scene.loader import load_scene
from .occlusion import _median_time

if TYPE_CHECKING:
    import os
    from collections.abc import Callable, Sequence

#: ``--scene user`` (the default list's last entry) is :func:`user_mesh_scene`'s.
USER = "user"


def user_mesh_scene(folder: str | os.PathLike, side: int = 100, ball: tuple[int, int] = (360, 180)) -> Path:
    """Write a user-like scene (an STL terrain under a PLY ball) into ``folder``; its path.

    The files are ``terrain.stl`` (a ``side`` x ``side``-vertex height field, 20 x 20 units), ``ball.ply``
    (a sphere of radius 2 with ``ball`` = (theta, phi) resolution) and ``user_meshes.toml``, a scene using both.

    Parameters
    ----------
    folder : str or os.PathLike
        An existing folder.
    side : int, default 100
        Vertices per side of the terrain.
    ball : (int, int), default (360, 180)
        The ball's theta and phi resolution.

    Returns
    -------
    pathlib.Path
        The scene file.
    """
    import pyvista as pv

    folder = Path(folder)
    x = np.linspace(-10, 10, side)
    xx, yy = np.meshgrid(x, x)
    zz = 0.6 * np.sin(0.45 * xx) * np.cos(0.3 * yy) + 0.25 * np.sin(1.3 * xx + 0.7 * yy)
    terrain = pv.StructuredGrid(xx, yy, zz).extract_surface(algorithm="dataset_surface").triangulate()
    terrain.save(folder / "terrain.stl")
    pv.Sphere(radius=2.0, center=(0.0, 0.0, 3.6), theta_resolution=ball[0], phi_resolution=ball[1]) \
        .save(folder / "ball.ply")
    scene = folder / "user_meshes.toml"
    scene.write_text(f"""[scene]
name = "user meshes"
description = "A {side * side:,}-vertex STL terrain under a PLY ball of {ball[0]} x {ball[1]}"

[[meshes]]
name = "terrain"
file = "terrain.stl"

[[meshes]]
name = "ball"
file = "ball.ply"

[[lights]]
name = "sun-like"
shape = "disk"
center = [-6.0, -4.0, 18.0]
radius = 1.2
luxels = 16
""")
    return scene


def _interpolated(field, at):
    """``field``'s point arrays interpolated linearly at the points of ``at`` (a PolyData)."""
    probe = at.sample(field, tolerance=1e-6 * max(field.length, 1e-300), snap_to_closest_point=True,
                      pass_point_data=False, pass_cell_data=False, pass_field_data=False)
    return probe


def _errors(field, ref, n_lights):
    """Error of ``field`` interpolated at the vertices of ``ref`` (the exact field there)."""
    from ..api import occlusion_state

    probe = _interpolated(field, ref)
    w = vertex_areas(ref)
    w = w / w.sum()
    mean_err, max_err, state_area, share_err = [], [], [], []
    for k in range(n_lights):
        exact = np.asarray(ref.point_data[f"occlusion_{k}"])
        approx = np.clip(np.asarray(probe.point_data[f"occlusion_{k}"]), 0.0, 1.0)  # (rounding in the probe)
        err = np.abs(approx - exact)
        mean_err.append(float(np.dot(w, err)))
        max_err.append(float(err.max()))
        state_area.append(float(w[occlusion_state(approx) != occlusion_state(exact)].sum()))
        share_err.append(float(np.abs(state_area_shares(field, k) - state_area_shares(ref, k)).max()))
    return {"mean_error": max(mean_err), "max_error": max(max_err), "state_area": max(state_area),
            "share_error": max(share_err)}


def run_field_bench(scenes: Sequence[str] | None = None, repeats: int = 3, with_reference: bool = True,
                    log: Callable[[str], object] = print) -> list[dict]:
    """Rows of the table: per scene, the refined and the uniform field (and the reference's size and time).

    Parameters
    ----------
    scenes : sequence of str, optional
        Paths of scene files, or :data:`USER` for :func:`user_mesh_scene` (default: the paper-like
        scene, the sphere on a plane and the user meshes).
    repeats : int, default 3
        Timed runs per field after a warm-up run.
    with_reference : bool, default True
        Also compute the reference field and the errors against it.
    log : callable, default print
        Receives progress lines.

    Returns
    -------
    list of dict
        Per scene and method (``refined``, ``uniform``): ``vertices``, ``seconds``, ``occlusion_s``,
        ``min_edge``, ``passes``, the reference's ``reference_vertices`` and ``reference_s``, and with the
        reference ``mean_error``, ``max_error``, ``state_area``, ``share_error`` (worst light).
    """
    scenes = scenes or [str(scene_path("paper_like")), str(scene_path("sphere_on_plane")), USER]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for path in scenes:
            scene = load_scene(user_mesh_scene(tmp) if path == USER else path)
            uniform_edge = scene.geometry_size * config.FIELD_UNIFORM_EDGE
            runs = {}
            for method, kw in (("refined", {}), ("uniform", {"refine": False, "max_edge": uniform_edge})):
                log(f"bench field: {scene.name}: {method} ...")
                seconds, _, (field, timings) = _median_time(lambda kw=kw: scene_field(scene, **kw), repeats)
                runs[method] = (field, seconds, timings)
            refined = runs["refined"][0]
            min_edge = min(float(np.min(refined.field_data[f"min_edge_{k}"])) for k in range(len(scene.lights)))
            ref, ref_s = None, float("nan")
            if with_reference:
                log(f"bench field: {scene.name}: reference, uniform to the minimum edge {min_edge:.3g} ...")
                t0 = time.perf_counter()
                ref, _ = scene_field(scene, refine=False, max_edge=min_edge)
                ref_s = time.perf_counter() - t0
            for method, (field, seconds, timings) in runs.items():
                row = {"scene": scene.name, "method": method, "vertices": field.n_points, "seconds": seconds,
                       "occlusion_s": sum(v for k, v in timings.items() if k.endswith("_occlusion_s")),
                       "min_edge": min_edge if method == "refined" else uniform_edge,
                       "passes": int(field.field_data["refine_passes"][0]),
                       "reference_vertices": ref.n_points if ref is not None else 0, "reference_s": ref_s}
                if ref is not None:
                    log(f"bench field: {scene.name}: {method}: errors at the reference's vertices ...")
                    row.update(_errors(field, ref, len(scene.lights)))
                rows.append(row)
    return rows


def format_table(rows: Sequence[dict], repeats: int) -> str:
    """A markdown table of :func:`run_field_bench`'s rows.

    Parameters
    ----------
    rows : list of dict
        The rows.
    repeats : int
        The repeats they were measured with (named in the caption).

    Returns
    -------
    str
        Markdown, with a caption explaining the columns.
    """
    head = ("| scene | field | vertices | time (s) | of it occlusion (s) | smallest edge | "
            "mean error | largest error | area in a wrong state | share error | reference |\n"
            "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    lines = [head]
    for r in rows:
        err = ("| {:.2e} | {:.3f} | {:.3%} | {:.3%} ".format(r["mean_error"], r["max_error"], r["state_area"],
                                                          r["share_error"]) if "mean_error" in r else
               "| | | | ")
        ref = (f"{r['reference_vertices']:,} vertices, {r['reference_s']:.1f} s" if r["reference_vertices"]
               else "-")
        edge = ("min " if r["method"] == "refined" else "") + f"{r['min_edge']:.3g}"
        lines.append(f"| {r['scene']} | {r['method']} | {r['vertices']:,} | {r['seconds']:.2f} | "
                     f"{r['occlusion_s']:.2f} | {edge} {err}| {ref} |")
    return ("\n".join(lines) + f"\n\nTimes: medians of {repeats} runs after a warm-up run, JIT compilation "
            "excluded. Errors: each field interpolated linearly at every vertex of the reference (a uniform "
            "subdivision to the refined field's smallest minimum edge, exact there); mean (area-weighted) and "
            "largest occlusion error, share of the area whose lit / penumbra / umbra state differs, largest "
            "error of the three area shares; the worst light of each scene.")
