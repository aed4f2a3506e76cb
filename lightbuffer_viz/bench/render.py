"""``lbviz bench render``: what adaptive interpolation saves, and what it costs in accuracy.

By default the paper-like scene at 768 x 768 with the paper's Figure 11 lights
(radii 1.5 and 4.5 at distance 17, 100 luxels: :data:`PAPER_RADII`); a scene
given with ``--scene`` keeps its own lights.  Rendered with the default engine
(the cluster hierarchy) for each sampling density S.  Times are medians of ``repeats`` renders after a warm-up render
(JIT excluded); errors are against the S = 1 render (exact everywhere).
"""

from __future__ import annotations

import statistics
from typing import TYPE_CHECKING

from ..render import STAGE_JIT, STAGE_OCCLUSION, RenderSettings, compare, render, seconds_after_jit
from ..scene.variants import scene_with_radii
from .study.plans import lights_description

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from ..scene.scene import Scene

S_VALUES = (1, 4, 8, 16)
#: the paper-like scene's lights resized to Fossum & Fussell's Figure 11 lights (its "large" lights)
PAPER_RADII = (1.5, 4.5)


def run_bench(scene: Scene, radii: Sequence[float] | None = None, s_values: Sequence[int] = S_VALUES,
              lb_resolution: int = 64, repeats: int = 3, log: Callable[[str], object] = print
             ) -> tuple[Scene, list[dict]]:
    """Render ``scene`` (lights resized to ``radii``) for each S; returns the scene and a list of row dicts.

    Parameters
    ----------
    scene : Scene
        The scene (it needs a camera: :func:`format_table` reads its size).
    radii : sequence of float or None, default None
        The lights' radii (one per light, disk or round mask lights; e.g. :data:`PAPER_RADII` on the
        paper-like scene); None keeps the lights as the scene gives them.
    s_values : sequence of int, default ``S_VALUES``
        The sampling densities; the errors are against the ``S = 1`` render, so 1 should come first.
    lb_resolution : int, default 64
        ``B`` of the light buffers.
    repeats : int, default 3
        Timed renders per S after a warm-up render.
    log : callable, default print
        Receives one line per S.

    Returns
    -------
    scene : Scene
        The scene with the lights resized.
    rows : list of dict
        Per S: ``S``, ``seconds`` (median after JIT), ``occlusion_s``, ``exact``, ``shaded``, ``stages``,
        ``speedup`` against the first, and the errors of :func:`lightbuffer_viz.render.compare`.
    """
    if radii is not None:
        scene = scene_with_radii(scene, radii)
    rows, exact = [], None
    for s in s_values:
        settings = RenderSettings(sampling=s, lb_resolution=lb_resolution)  # the default engine: clusters
        render(scene, settings)  # warm-up
        times, occ_times, res = [], [], None
        for _ in range(repeats):
            res = render(scene, settings)
            times.append(seconds_after_jit(res.timings))
            occ_times.append(res.timings[STAGE_OCCLUSION])
        occ_t = statistics.median(occ_times)
        if s == 1:
            exact = res
        row = dict(S=s, seconds=statistics.median(times), occlusion_s=occ_t, exact=res.n_exact,
                   shaded=int((res.surface >= 0).sum()), stages=dict(res.timings))
        if exact is not None:
            row.update(compare(res, exact))
        rows.append(row)
        log(f"  S={s}: {row['seconds']:.3f} s, {res.n_exact:,} exact evaluations")
    base = rows[0]["seconds"]
    for row in rows:
        row["speedup"] = base / row["seconds"]
    return scene, rows


def format_table(scene: Scene, rows: Sequence[dict], repeats: int) -> str:
    """A markdown table of :func:`run_bench`'s rows, with the stages of one S = 8 render.

    Parameters
    ----------
    scene : Scene
        The scene :func:`run_bench` returned.
    rows : list of dict
        Its rows.
    repeats : int
        The repeats they were measured with (named in the caption).

    Returns
    -------
    str
        Markdown.
    """
    w, h = scene.camera.width, scene.camera.height
    n = len(scene.lights)
    lines = [f"**{scene.name}**, {w} x {h}, {n} light{'s' if n != 1 else ''} ({lights_description(scene)}), "
             f"cluster hierarchy; medians of {repeats} renders after a warm-up render",
             "",
             "| S | total s | occlusion s | speed-up vs S=1 | exact evaluations | share of shaded pixels x lights "
             "| max occl. err | RMS occl. err | state differs | lit<->umbra | mean ΔE00 | p95 ΔE00 | max ΔE00 |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        share = r["exact"] / max(1, r["shaded"] * len(scene.lights))
        lines.append(f"| {r['S']} | {r['seconds']:.3f} | {r['occlusion_s']:.3f} | {r['speedup']:.1f}x | "
                     f"{r['exact']:,} | {100 * share:.1f}% | {r['max_occlusion_error']:.3f} | "
                     f"{r['rms_occlusion_error']:.4f} | {100 * r['state_differs_share']:.3f}% | "
                     f"{r['lit_umbra_swaps']} | {r['de2000_mean']:.3f} | {r['de2000_p95']:.3f} | "
                     f"{r['de2000_max']:.2f} |")
    stages = rows[[r["S"] for r in rows].index(8)]["stages"] if any(r["S"] == 8 for r in rows) else rows[0]["stages"]
    lines += ["", "Stages of one S = 8 render (s): " + ", ".join(f"{k} {v:.3f}" for k, v in stages.items()
                                                                 if k != STAGE_JIT)]
    return "\n".join(lines)
