"""``lbviz bench scale``: exact occlusion on meshes of 2e4 .. 1.3e6 (5e6) triangles, every method side by side.

For each scene family (:mod:`.scale_scenes`) and size, on the same receiver
points and the same luxels, in one process:

* the cluster hierarchy (``engine="clusters"``, the default engine),
* the paper's light buffer (``engine="lightbuffer"``, B = 64), on a subset of
  the points when the mesh is large (its cost per point grows with the mesh),
* Embree occlusion rays to the same luxels (the optional ``embreex`` peer),
  queried from one thread and from as many threads as the Numba engines use,
* brute force on a small subset: the yardstick of every method's agreement.

Reported per row: build time, median query time over ``repeats`` runs after
a warm-up run, points/s, what each point examined (nodes, leaf triangles,
clusters filled, boundary edges; candidate triangles for the light buffer),
the structure's bytes per triangle and the process's peak memory growth
during the build, the ratios to Embree on one thread and on the same number
of threads, the agreement with brute force; per
family, the growth exponent of time per point against triangles.
"""

from __future__ import annotations

import threading
import time
from typing import TYPE_CHECKING

import numpy as np

from .. import config
from ..api import ShadowSetup, warmup
from ..engine import hierarchy_occlusion as ho
from ..engine.bits import rows_to_bool
from ..engine.hierarchy import build_topology, for_light
from ..engine.light_space import to_light
from .occlusion import _median_time, embree_available, embree_method, embree_visible, machine_line, sample_receivers
from .scale_scenes import FAMILIES, TIERS, scale_scene

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from ..scene.scene import Scene


class PeakMemory:
    """Peak resident memory growth (bytes) of this process while the ``with`` block runs (sampled every 2 ms)."""

    def __enter__(self):
        self.base = self.peak = _rss()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._watch, daemon=True)
        self._thread.start()
        return self

    def _watch(self):
        while not self._stop.wait(0.002):
            self.peak = max(self.peak, _rss())

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.peak = max(self.peak, _rss())
        self.grown = self.peak - self.base
        return False


def _rss():
    try:
        with open("/proc/self/statm") as f:
            import os

            return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except OSError:
        return 0


def _embree(tris, points, luxels, threads=1, light=None):
    """(build seconds, run(), peak bytes): :func:`.occlusion.embree_visible` timed and measured."""
    with PeakMemory() as mem:
        t0 = time.perf_counter()
        run = embree_visible(tris, points, luxels, threads, light)
        build = time.perf_counter() - t0
    return build, run, mem.grown


def auto_ref_points(n_tri: int, n_lux: int, budget: float = 4e9, lo: int = 16, hi: int = 2000) -> int:
    """Points for brute force: about ``budget`` segment-triangle tests, within ``lo .. hi``.

    Parameters
    ----------
    n_tri : int
        Triangles.
    n_lux : int
        Luxels.
    budget : float, default 4e9
        Segment-triangle tests allowed.
    lo, hi : int, default 16, 2000
        Bounds on the number of points.

    Returns
    -------
    int
        The number of points.
    """
    return int(min(hi, max(lo, budget / max(1, n_tri * n_lux))))


def run_case(scene: Scene, n_points: int = 20_000, lb_points: int | None = None, ref_points: int | None = None,
             repeats: int = 3, with_embree: bool = True, with_lightbuffer: bool = True, seed: int = 0,
             log: Callable[[str], object] = print) -> dict:
    """One scene: every method on the same points; returns a dict of rows (see module doc).

    Parameters
    ----------
    scene : Scene
        The scene (its first light is used).
    n_points : int, default 20_000
        Receiver points.
    lb_points : int, optional
        Points for the light buffer (default all).
    ref_points : int, optional
        Points for brute force (default :func:`auto_ref_points`).
    repeats : int, default 3
        Timed runs after a warm-up run.
    with_embree, with_lightbuffer : bool, default True
        Include Embree (when installed) and the light buffer.
    seed : int, default 0
        Seed of the receiver points.
    log : callable, default print
        Receives progress lines.

    Returns
    -------
    dict
        ``scene``, ``n_triangles``, ``n_luxels``, ``n_points``, ``n_ref`` and ``rows`` (one dict per method).
    """
    pts = sample_receivers(scene, n_points, seed)
    tris, _ = scene.caster_triangles()
    n_tri = len(tris)
    rows = []

    with PeakMemory() as mem:
        setup = ShadowSetup(scene, 0, engine="clusters")
    lux = setup.light.luxel_positions()
    n_ref = ref_points if ref_points is not None else auto_ref_points(n_tri, len(lux))
    n_ref = min(n_ref, n_points)
    log(f"{scene.name}: {n_tri:,} triangles, {len(lux)} luxels; brute force on {n_ref} points ...")
    t0 = time.perf_counter()
    ref = setup.reference_visible(pts[:n_ref])
    ref_s = time.perf_counter() - t0
    rows.append(dict(method="brute force (reference)", points=n_ref, build_s=0.0, seconds=ref_s, cpu=float("nan"),
                     examined="every triangle", agreement=1.0, bytes_per_tri=0.0, peak_mb=0.0))

    t, cpu, (r, stats) = _median_time(lambda: setup.rows(pts), repeats)
    vis = setup.visible(pts[:n_ref])
    m = stats.mean(axis=0)
    rows.append(dict(method="clusters", points=n_points, build_s=setup.build_seconds, seconds=t, cpu=cpu,
                     examined=f"{m[0]:,.0f} nodes, {m[1]:,.1f} tris, {m[3]:,.1f} clusters / {m[4]:,.0f} edges",
                     agreement=float(np.mean(vis == ref)), bytes_per_tri=setup.nbytes / max(1, setup.n_triangles),
                     peak_mb=mem.grown / 1e6, stats=m))
    log(f"  clusters: build {setup.build_seconds:.3f} s, query {t:.3f} s")
    clusters_vis = None

    # the same hierarchy without cluster fills: what the coverage-culled walk alone does
    nofill = for_light(build_topology(*scene.caster_mesh(), scene.size, config.DEGENERATE_AREA,
                                      min_cluster=2 ** 62), setup.frame, setup.luxels.clip)
    local = np.ascontiguousarray(to_light(pts, setup.frame))
    out_rows = np.empty((n_points, len(setup.luxels.rows)), np.uint64)
    out_stats = np.empty((n_points, ho.N_STATS), np.int64)

    def walk():
        ho.hierarchy_visibility(local, nofill, setup.luxels, setup.tolerances, out_rows, out_stats)
        return out_rows

    t, cpu, r = _median_time(walk, repeats)
    vis = rows_to_bool(r[:n_ref], setup.light.mask)
    m = out_stats.mean(axis=0)
    rows.append(dict(method="hierarchy, no fills", points=n_points, build_s=float("nan"), seconds=t, cpu=cpu,
                     examined=f"{m[0]:,.0f} nodes, {m[1]:,.1f} tris",
                     agreement=float(np.mean(vis == ref)), bytes_per_tri=float("nan"), peak_mb=float("nan")))
    log(f"  hierarchy without fills: query {t:.3f} s")

    if with_lightbuffer:
        n_lb = n_points if lb_points is None else min(lb_points, n_points)
        with PeakMemory() as mem:
            t0 = time.perf_counter()
            lbs = ShadowSetup(scene, 0, 64, engine="lightbuffer")
            build = time.perf_counter() - t0
        t, cpu, (r, stats) = _median_time(lambda: lbs.rows(pts[:n_lb]), repeats)
        vis = lbs.visible(pts[:n_ref])
        rows.append(dict(method="light buffer B=64", points=n_lb, build_s=build, seconds=t, cpu=cpu,
                         examined=f"{stats[:, 1].mean():,.1f} candidate tris",
                         agreement=float(np.mean(vis == ref)), bytes_per_tri=lbs.nbytes / max(1, lbs.n_triangles),
                         peak_mb=mem.grown / 1e6))
        log(f"  light buffer: build {build:.3f} s, query {t:.3f} s on {n_lb:,} points")
        del lbs

    if with_embree and embree_available():
        clusters_vis = setup.visible(pts)
        for threads in embree_threads():
            build, run, grown = _embree(tris, pts, lux, threads, setup.light)
            t, cpu, vis = _median_time(run, repeats)
            rows.append(dict(method=embree_method(threads), points=n_points, build_s=build, seconds=t, cpu=cpu,
                             examined=f"{len(lux)} rays", agreement=float(np.mean(vis[:n_ref] == ref)),
                             bytes_per_tri=float("nan"), peak_mb=grown / 1e6,
                             vs_clusters=float(np.mean(vis == clusters_vis))))
            log(f"  Embree, {threads} thread(s): build {build:.3f} s, query {t:.3f} s")
    for row in rows:
        row["points_per_s"] = row["points"] / row["seconds"] if row["seconds"] > 0 else float("nan")
        row["us_per_point"] = 1e6 / row["points_per_s"]
    return dict(scene=scene.name, n_triangles=n_tri, n_luxels=len(lux), n_points=n_points, n_ref=n_ref, rows=rows)


def embree_threads() -> list[int]:
    """Embree is queried from one thread and from as many as the Numba engines use (same cores).

    Returns
    -------
    list of int
        The thread counts, sorted.
    """
    import numba

    return sorted({1, numba.get_num_threads()})


def run_point_light(scene: Scene, n_points: int = 100_000, repeats: int = 3, log: Callable[[str], object] = print
                   ) -> dict:
    """Hard shadows: the clusters engine against Embree's one ray per point, on the same points.

    The scene's first light is replaced by a point light at its centre; the cluster hierarchy's walk
    is timed beside the direction grid.

    Parameters
    ----------
    scene : Scene
        The scene.
    n_points : int, default 100_000
        Receiver points.
    repeats : int, default 3
        Timed runs after a warm-up run.
    log : callable, default print
        Receives a summary line.

    Returns
    -------
    dict
        ``clusters_s``, ``build_s``, ``bytes_per_triangle``, ``tested``, ``hierarchy_s``,
        ``hierarchy_agrees``, and with Embree ``embree_s_<threads>`` and ``agreement``.
    """
    from ..scene import AreaLight

    light = scene.lights[0]
    point = AreaLight.point(light.center, light.center + light.w, name="point")
    hard = type(scene)(scene.meshes, [point], name=scene.name)
    pts = sample_receivers(hard, n_points, 1)
    setup = ShadowSetup(hard, 0, engine="clusters")  # a one-luxel light: its direction grid
    t, cpu, (r, st) = _median_time(lambda: setup.rows(pts), repeats)
    out = dict(scene=scene.name, n_points=n_points, clusters_s=t, build_s=setup.build_seconds,
               bytes_per_triangle=setup.nbytes / max(1, setup.n_triangles),
               tested=float(st[:, ho.STAT_TRIANGLES].mean()))
    # beside it, the cluster hierarchy's walk that point lights took before, on the same points
    from ..api import scene_topology

    hier = for_light(scene_topology(hard), setup.frame, setup.luxels.clip)
    local = np.ascontiguousarray(to_light(pts, setup.frame))
    h_rows = np.empty((n_points, len(setup.luxels.rows)), np.uint64)
    h_stats = np.empty((n_points, ho.N_STATS), np.int64)
    th, _, _ = _median_time(lambda: ho.hierarchy_visibility(local, hier, setup.luxels, setup.tolerances, h_rows,
                                                             h_stats), repeats)
    out["hierarchy_s"] = th
    out["hierarchy_agrees"] = bool(np.array_equal(h_rows, r))
    if embree_available():
        tris, _ = hard.caster_triangles()
        for threads in embree_threads():
            _, run, _ = _embree(tris, pts, point.luxel_positions(), threads, point)
            te, _, vis = _median_time(run, repeats)
            out[f"embree_s_{threads}"] = te
            out["agreement"] = min(out.get("agreement", 1.0), float(np.mean(vis == setup.visible(pts))))
    log(f"  point light: grid {t:.3f} s, hierarchy {th:.3f} s, "
        f"Embree {out.get('embree_s_1', float('nan')):.3f} s (1 thread)")
    return out


def growth_exponent(cases: Sequence[dict], method: str) -> float:
    """Least-squares slope of log(seconds per point) against log(triangles) over a family's sizes.

    Parameters
    ----------
    cases : list of dict
        A family's results of :func:`run_case`.
    method : str
        The row's method name.

    Returns
    -------
    float
        The slope (NaN with fewer than two sizes).
    """
    xs, ys = [], []
    for c in cases:
        for r in c["rows"]:
            if r["method"] == method:
                xs.append(np.log(c["n_triangles"]))
                ys.append(np.log(r["seconds"] / r["points"]))
    if len(xs) < 2:
        return float("nan")
    return float(np.polyfit(xs, ys, 1)[0])


def run_scale(families: Sequence[str] = FAMILIES, tiers: Sequence[str] = ("20k", "300k", "1.3M"),
              n_points: int = 20_000, lb_budget: float = 2e8, repeats: int = 3, with_embree: bool = True,
              with_lightbuffer: bool = True, point_light_tier: str = "300k",
              log: Callable[[str], object] = print) -> dict:
    """Every family at every tier; returns ``{"families": {name: [case, ...]}, "point_lights": [...], ...}``.

    Parameters
    ----------
    families : sequence of str, default ``FAMILIES``
        Scene families (:data:`~lightbuffer_viz.bench.scale_scenes.FAMILIES`).
    tiers : sequence of str, default ("20k", "300k", "1.3M")
        Size tiers (:data:`~lightbuffer_viz.bench.scale_scenes.TIERS`).
    n_points : int, default 20_000
        Receiver points per case.
    lb_budget : float, default 2e8
        Budget of the light buffer's candidate tests, which sets its points: ``lb_budget / triangles**0.75``
    (at least 500; it examines more per point on larger meshes).
    repeats : int, default 3
        Timed runs after a warm-up run.
    with_embree, with_lightbuffer : bool, default True
        Include Embree (when installed) and the light buffer.
    point_light_tier : str, default "300k"
        The tier at which point lights are compared too.
    log : callable, default print
        Receives progress lines.

    Returns
    -------
    dict
        ``families`` (name -> list of :func:`run_case` results, each with its ``tier``),
        ``point_lights`` (:func:`run_point_light` results), ``jit_s``, ``machine``, ``repeats``.
    """
    t_jit = warmup()
    result = dict(families={}, point_lights=[], jit_s=t_jit, machine=machine_line(), repeats=repeats)
    for fam in families:
        cases = []
        for tier in tiers:
            scene = scale_scene(fam, TIERS[tier])
            # the light buffer's cost per point grows with the mesh: give it a budget of candidate tests
            n_tri = sum(m.n_faces for m in scene.meshes)
            lb_points = int(min(n_points, max(500, lb_budget / max(1.0, n_tri ** 0.75))))
            case = run_case(scene, n_points, lb_points, None, repeats, with_embree, with_lightbuffer, log=log)
            case["tier"] = tier
            cases.append(case)
            if tier == point_light_tier:
                result["point_lights"].append(run_point_light(scene, repeats=repeats, log=log))
        result["families"][fam] = cases
    return result


def format_scale(result: dict) -> str:
    """Markdown: one table per family, the growth exponents, the point-light comparison.

    Parameters
    ----------
    result : dict
        A result of :func:`run_scale`.

    Returns
    -------
    str
        Markdown.
    """
    out = []
    for fam, cases in result["families"].items():
        out += [f"**{fam}** — receivers: 20,000 points (light buffer: a subset on large meshes, brute force: the "
                f"first points), one disk light of 208 luxels", "",
                "| triangles | method | build s | query s | points | µs / point | CPU/wall | examined per point "
                "| bytes / triangle | peak MB | vs Embree 1 thread | vs Embree same threads | agreement |",
                "|---:|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|"]
        for c in cases:
            embs = [r for r in c["rows"] if r["method"].startswith("Embree")]
            for r in c["rows"]:
                ratios = []
                for emb in (embs[:1] + embs[-1:]) if embs else [None, None]:
                    ok = emb is not None and r["method"] != "brute force (reference)"
                    ratios.append(f"{emb['us_per_point'] / r['us_per_point']:.2f}x" if ok else "—")
                bpt = "—" if not r["bytes_per_tri"] == r["bytes_per_tri"] or r["bytes_per_tri"] == 0 \
                    else f"{r['bytes_per_tri']:.0f}"
                cpu = "—" if r["cpu"] != r["cpu"] else f"{r['cpu']:.1f}"
                build = "—" if r["build_s"] != r["build_s"] else f"{r['build_s']:.3f}"
                peak = "—" if r["peak_mb"] != r["peak_mb"] else f"{r['peak_mb']:.0f}"
                out.append(f"| {c['n_triangles']:,} | {r['method']} | {build} | {r['seconds']:.3f} | "
                           f"{r['points']:,} | {r['us_per_point']:.2f} | {cpu} | {r['examined']} | {bpt} | "
                           f"{peak} | {ratios[0]} | {ratios[1]} | {100 * r['agreement']:.4f}% |")
        methods = [r["method"] for r in cases[0]["rows"] if r["method"] != "brute force (reference)"]
        exps = ", ".join(f"{m} {growth_exponent(cases, m):+.2f}" for m in methods)
        out += ["", f"Growth exponent of time per point against triangles ({cases[0]['n_triangles']:,} → "
                f"{cases[-1]['n_triangles']:,}): {exps}.", ""]
    if result["point_lights"]:
        out += ["**Point lights** (hard shadows, 100,000 points: one segment per point; Embree: one ray per "
                "point, from 1 thread and from as many as the Numba engines use)", "",
                "A one-luxel light goes to its direction grid (`engine/point_grid.py`); the hierarchy walk it "
                "took before is timed beside it on the same points.", "",
                "| scene | grid s | build s | B/tri | tested / point | hierarchy s | Embree s, 1 thread "
                "| Embree s, same threads | grid vs Embree 1 thread | vs Embree same threads | agreement |",
                "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for p in result["point_lights"]:
            keys = sorted(k for k in p if k.startswith("embree_s_"))
            e1 = p[keys[0]] if keys else float("nan")
            en = p[keys[-1]] if keys else float("nan")
            out.append(f"| {p['scene']} | {p['clusters_s']:.3f} | {p['build_s']:.2f} | {p['bytes_per_triangle']:.0f} | "
                       f"{p['tested']:.1f} | {p['hierarchy_s']:.3f}{'' if p['hierarchy_agrees'] else ' (differs!)'} | "
                       f"{e1:.3f} | {en:.3f} | {e1 / p['clusters_s']:.2f}x | "
                       f"{en / p['clusters_s']:.2f}x | {100 * p.get('agreement', float('nan')):.4f}% |")
        out.append("")
    out.append(f"Machine: {result['machine']}; medians of {result['repeats']} runs after a warm-up run; "
               f"JIT compile / cache load before the runs: {result['jit_s']:.2f} s.")
    return "\n".join(out)


__all__ = ["run_scale", "run_case", "format_scale", "growth_exponent"]
