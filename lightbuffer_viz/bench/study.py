"""``lbviz study``: what accuracy costs in time -- the paper's Figure 13, reproduced and extended.

Fossum & Fussell (1987, Fig. 13) measured time against light size, sampling
density ``S`` and light-buffer granularity ``B``, but not error.  This study
measures both, in one process, on the paper-like scene:

* **grid** -- light size (point / medium / large) x ``S`` x ``B`` renders;
  errors against the ``S = 1`` render of the same lights (exact at every
  pixel; identical for every ``B``).
* **luxels** -- luxel grids ``G x G`` (medium lights, ``S = 1``, ``B = 64``)
  against ``G = 64``: what discretising the light costs, on the images and on
  the receiver points.
* **peers** -- on receiver points (:func:`.occlusion.sample_receivers`), the
  light buffer against brute force, Embree occlusion rays to the same luxels,
  and Monte Carlo with Embree (``N`` random points on the light per receiver
  point), with ``N`` also chosen so its time matches the light buffer's.

Times are medians of repeated runs after a warm-up run (a configuration whose
first run is slower than ``slow_s`` is run once); JIT compilation is done
first and reported apart.  Every number in ``report.md``, ``results.csv`` and
the figures is measured in the same run, and the report's conclusions are
computed from those numbers.
"""

import csv
import dataclasses
import io
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ..api import ShadowSetup, warmup
from ..colour import ciede2000
from ..io import atomic_path
from ..render import RenderSettings, compare, render, warmup_render
from ..scene import AreaLight
from ..scene.variants import scene_with_lights, scene_with_luxels, scene_with_radii
from .occlusion import embree_available, embree_visible, machine_line, sample_receivers

#: light sizes: None = a point light at each light's centre, else the two lights' radii
LIGHT_SIZES = {"point": None, "medium": (0.5, 1.5), "large": (1.5, 4.5)}
#: Fossum & Fussell (1987), Fig. 13, medium lights: minutes on their workstation, (B, S) -> min
PAPER_MINUTES = {(1, 1): 830.0, (1, 8): 90.0, (64, 1): 55.0, (64, 8): 11.7}
DE_BOUND = 1.0  # "hard to see": mean CIEDE2000 below this
RMS_BOUND = 0.01  # occlusion RMS error bound used in the conclusions

CSV_COLUMNS = ("id", "part", "light_size", "method", "B", "S", "G", "N", "luxels", "pixels", "points", "runs",
               "seconds", "seconds_min", "seconds_max", "occlusion_s", "cpu_per_wall", "us_per_point",
               "exact_evaluations", "exact_share", "candidates_per_point", "agreement",
               "rms_occlusion_error", "max_occlusion_error", "state_differs_share", "lit_umbra_swaps",
               "de2000_mean", "de2000_p95", "de2000_max", "paper_minutes")


@dataclasses.dataclass
class Plan:
    """What one study run measures."""

    width: int = 768
    sizes: tuple = ("point", "medium", "large")
    s_values: tuple = (1, 4, 8, 16)
    b_values: tuple = (1, 16, 64, 128)
    g_values: tuple = (4, 8, 16, 32, 64)
    mc_n: tuple = (1, 2, 4, 8, 16, 32, 64, 256)
    n_points: int = 100_000
    n_ref_points: int = 2_000
    repeats: int = 3
    slow_s: float = 5.0
    candidate_sample: int = 20_000
    fresh_jit: bool = True
    quick: bool = False
    #: when the first B = 1, S = 1 render takes longer than this, B = 1 runs only at S in {1, 8} from then on
    #: (so the full study stays within about 20 minutes on a slow or busy machine)
    b1_limit_s: float = 120.0


FULL = Plan()
QUICK = Plan(width=192, s_values=(1, 8), b_values=(1, 64), g_values=(4, 16, 64), mc_n=(1, 4, 16, 64),
             n_points=20_000, n_ref_points=200, repeats=1, slow_s=0.0, candidate_sample=4_000,
             fresh_jit=False, quick=True, b1_limit_s=float("inf"))


# ----------------------------------------------------------------------------- scenes
def sized_scene(scene, size, width=None):
    """``scene`` with its lights at ``size`` (a key of :data:`LIGHT_SIZES`), camera at ``width`` square."""
    if LIGHT_SIZES[size] is None:
        lights = [dataclasses.replace(AreaLight.point(x.center, x.center + x.w, name=x.name), color=dict(x.color),
                                      attenuation=x.attenuation, spot_angle=x.spot_angle,
                                      spot_softness=x.spot_softness) for x in scene.lights]
        scene = scene_with_lights(scene, lights)
    else:
        scene = scene_with_radii(scene, LIGHT_SIZES[size])
    if width is not None and scene.camera is not None:
        scene = dataclasses.replace(scene, camera=dataclasses.replace(scene.camera, width=width, height=width))
    return scene


def size_label(scene, size):
    if LIGHT_SIZES[size] is None:
        return f"{size} (a point light at each light's centre)"
    return f"{size} (radii {', '.join(f'{r:g}' for r in LIGHT_SIZES[size])}; {scene.lights[0].n_luxels} luxels each)"


# ----------------------------------------------------------------------------- timing
def _measure(fn, repeats, slow_s):
    """Run ``fn() -> (seconds, cpu_seconds, out)``; returns (times, cpu/wall, last out).

    One warm-up run first when more follow; a configuration whose first run
    takes longer than ``slow_s`` (or ``repeats <= 1``) keeps that one run.
    """
    t, c, out = fn()
    if repeats <= 1 or t > slow_s:
        return [t], (c / t if t > 0 else float("nan")), out
    times, cpus = [], []
    for _ in range(repeats):
        t, c, out = fn()
        times.append(t)
        cpus.append(c)
    med = statistics.median(times)
    return times, (statistics.median(cpus) / med if med > 0 else float("nan")), out


def _wall(fn):
    """Wrap ``fn() -> out`` as ``() -> (wall s, cpu s, out)``."""

    def run():
        t0, c0 = time.perf_counter(), time.process_time()
        out = fn()
        return time.perf_counter() - t0, time.process_time() - c0, out

    return run


def _render_run(scene, settings):
    """``() -> (s, cpu s, result)``; ``run.occlusion`` collects each run's adaptive-occlusion seconds."""

    def run():
        c0 = time.process_time()
        res = render(scene, settings)
        t = sum(v for k, v in res.timings.items() if k != "jit warm-up")
        run.occlusion.append(res.timings["occlusion (adaptive)"])
        return t, time.process_time() - c0, res

    run.occlusion = []
    return run


def _median_occlusion(run, times):
    return statistics.median(run.occlusion[-len(times):])


def _time_cols(times):
    return dict(runs=len(times), seconds=statistics.median(times), seconds_min=min(times), seconds_max=max(times))


# ----------------------------------------------------------------------------- grid
def _render_candidates(scene, res, b, n_sample, rng):
    """Mean candidate triangles per exact evaluation: ``rows`` on a sample of the exactly computed pixels."""
    total, weight = 0.0, 0
    per_light = max(1, n_sample // max(1, len(scene.lights)))
    for k in range(len(scene.lights)):
        pts = res.points[res.passes[k] > 0]
        if not len(pts):
            continue
        take = pts[rng.choice(len(pts), min(per_light, len(pts)), replace=False)]
        stats = ShadowSetup(scene, k, b, engine="lightbuffer").rows(take)[1]
        total += float(stats[:, 1].mean()) * len(pts)
        weight += len(pts)
    return total / weight if weight else 0.0


def figure_b(plan):
    return 64 if 64 in plan.b_values else max(plan.b_values)


def run_grid(base, plan, log, notes=None):
    """Light size x S x B renders; returns (rows, exact results per size, kept images per (size, S))."""
    rows, exacts, kept = [], {}, {}
    notes = {} if notes is None else notes
    rng = np.random.default_rng(0)
    s_values = sorted(set(plan.s_values) | {1})
    fb = figure_b(plan)
    for size in plan.sizes:
        scene = sized_scene(base, size, plan.width)
        exact = None
        for b in plan.b_values:
            for s in s_values:
                if b == 1 and "b1_limited" in notes and s not in (1, 8):
                    continue
                run = _render_run(scene, RenderSettings(sampling=s, lb_resolution=b, engine="lightbuffer"))
                times, cpu, res = _measure(run, plan.repeats, plan.slow_s)
                if exact is None:
                    exact = res  # S = 1 comes first: exact at every pixel (identical for every B)
                m = compare(res, exact)
                shaded = int((res.surface >= 0).sum())
                row = dict(id=f"grid/{size}/B{b}/S{s}", part="grid", light_size=size,
                           method="light buffer + adaptive", B=b, S=s, luxels=scene.lights[0].n_luxels,
                           pixels=plan.width * plan.width, cpu_per_wall=cpu, **_time_cols(times),
                           occlusion_s=_median_occlusion(run, times), exact_evaluations=res.n_exact,
                           exact_share=res.n_exact / max(1, shaded * len(scene.lights)),
                           candidates_per_point=_render_candidates(scene, res, b, plan.candidate_sample, rng),
                           paper_minutes=PAPER_MINUTES.get((b, s)) if size == "medium" else None, **m)
                rows.append(row)
                if b == 1 and s == 1 and row["seconds"] > plan.b1_limit_s and "b1_limited" not in notes:
                    notes["b1_limited"] = (row["id"], row["seconds"])
                if b == fb:
                    kept[(size, s)] = (res.image, ciede2000(res.image, exact.image) if s != 1 else None, row)
                log(f"  {row['id']}: {row['seconds']:.3f} s ({row['runs']} run(s)), {res.n_exact:,} exact, "
                    f"mean dE00 {m['de2000_mean']:.3f}")
        exacts[size] = (scene, exact)
    return rows, exacts, kept


# ----------------------------------------------------------------------------- luxels
def _point_errors(occ, ref):
    err = np.abs(np.concatenate(occ) - np.concatenate(ref))
    return dict(rms_occlusion_error=float(np.sqrt(np.mean(err ** 2))), max_occlusion_error=float(err.max()),
                state_differs_share=float(np.mean(_state(np.concatenate(occ)) != _state(np.concatenate(ref)))))


def _state(occ):
    return np.where(occ <= 0.0, 0, np.where(occ >= 1.0, 2, 1))


def run_luxels(base, pts, plan, exacts, log):
    """G x G luxel grids against G = 64 on the medium lights: renders (S = 1) and receiver points."""
    medium = sized_scene(base, "medium", plan.width)
    gs = sorted(set(plan.g_values) | {64}, reverse=True)  # the reference first
    rows, kept, ref_img, ref_pts = [], {}, None, None
    variants = [(g, scene_with_luxels(medium, g)) for g in gs]
    if "medium" in exacts:
        variants.append(("mask", medium))  # the paper's 100-luxel mask: a pixelated disk of equal area
    for g, scene in variants:
        n_lux = scene.lights[0].n_luxels
        if g == "mask":
            res = exacts["medium"][1]
            times, cpu = None, float("nan")
        else:
            run = _render_run(scene, RenderSettings(sampling=1, lb_resolution=64, engine="lightbuffer"))
            times, cpu, res = _measure(run, plan.repeats, plan.slow_s)
        if ref_img is None:
            ref_img = res
        m = compare(res, ref_img)
        gid = f"G{g}" if g != "mask" else "mask100"
        row = dict(id=f"luxels/render/{gid}", part="luxels-render", light_size="medium",
                   method="light buffer, S = 1" if g != "mask" else "paper's 100-luxel mask, S = 1", B=64, S=1,
                   G=g if g != "mask" else None, luxels=n_lux, pixels=plan.width * plan.width,
                   exact_evaluations=res.n_exact, **m)
        if times is not None:
            row.update(_time_cols(times), cpu_per_wall=cpu, occlusion_s=_median_occlusion(run, times))
        rows.append(row)
        if g != 64:
            kept[g] = (res.image, ciede2000(res.image, ref_img.image), row)
        else:
            kept[g] = (res.image, None, row)
        # the same lights on the receiver points
        setups = [ShadowSetup(scene, k, 64) for k in range(len(scene.lights))]
        times, cpu, occ = _measure(_wall(lambda: [s.occlusion(pts) for s in setups]), plan.repeats, plan.slow_s)
        if ref_pts is None:
            ref_pts = occ
        rows.append(dict(id=f"luxels/points/{gid}", part="luxels-points", light_size="medium",
                         method=row["method"].replace(", S = 1", ", points"), B=64,
                         G=g if g != "mask" else None, luxels=n_lux, points=len(pts), cpu_per_wall=cpu,
                         us_per_point=1e6 * statistics.median(times) / len(pts), **_time_cols(times),
                         **_point_errors(occ, ref_pts)))
        log(f"  luxels {gid}: render {row.get('seconds', float('nan')):.3f} s, mean dE00 vs G=64 "
            f"{m['de2000_mean']:.3f}; points RMS {rows[-1]['rms_occlusion_error']:.4f}")
    return rows, kept


# ----------------------------------------------------------------------------- peers
class _Embree:
    """One Embree scene of the casters, for occlusion rays from points to targets (float32, as Embree computes)."""

    def __init__(self, tris):
        from embreex import rtcore_scene as rtcs
        from embreex.mesh_construction import TriangleMesh

        self.scene = rtcs.EmbreeScene()
        TriangleMesh(self.scene, tris.astype(np.float32))

    def occluded(self, origins, targets):
        o = origins.astype(np.float32)
        d = (targets - origins).astype(np.float32)
        hit = self.scene.run(o, d, dists=np.ones(len(o), np.float32), query="OCCLUDED")
        return np.asarray(hit) != -1


def _light_sampler(light):
    """``sample(n, rng) -> (n, 3)``: points uniform on the light's luxel cells, weighted by luxel weight.

    For the paper's mask light the cells are exactly the light's area.
    """
    cells = np.argwhere(light.mask)  # (L, 2) rows (j, i)
    wg = light.weight_grid() if hasattr(light, "weight_grid") else light.intensity
    p = None if wg is None else np.asarray(wg, float)[light.mask] / np.asarray(wg, float)[light.mask].sum()
    (x0, y0), (dx, dy) = light.cell_origin, light.cell_size

    def sample(n, rng):
        k = rng.choice(len(cells), n, p=p) if p is not None else rng.integers(0, len(cells), n)
        x = x0 + (cells[k, 1] + rng.random(n)) * dx
        y = y0 + (cells[k, 0] + rng.random(n)) * dy
        return light.center + x[:, None] * light.u + y[:, None] * light.v

    return sample


def _mc_occlusion(emb, sampler, pts, n_rays, rng, max_rays=2_000_000):
    """(N,) occlusion by ``n_rays`` random points on the light per receiver point (Embree rays)."""
    out = np.empty(len(pts))
    step = max(1, max_rays // n_rays)
    for s in range(0, len(pts), step):
        p = pts[s:s + step]
        origins = np.repeat(p, n_rays, axis=0)
        occ = emb.occluded(origins, sampler(len(origins), rng))
        out[s:s + step] = occ.reshape(len(p), n_rays).mean(axis=1)
    return out


def _agg(per_light):
    """Aggregate per-light measurements: times summed, errors pooled over lights."""
    times = [sum(t) for t in zip(*[m["times"] for m in per_light])]
    out = dict(_time_cols(times), cpu_per_wall=float(np.mean([m["cpu"] for m in per_light])))
    if "occ" in per_light[0]:
        out.update(_point_errors([m["occ"] for m in per_light], [m["ref"] for m in per_light]))
    if "agreement" in per_light[0]:
        out["agreement"] = float(np.mean([m["agreement"] for m in per_light]))
    if "candidates" in per_light[0]:
        out["candidates_per_point"] = float(np.mean([m["candidates"] for m in per_light]))
    return out


def run_peers(base, pts, plan, with_embree, log):
    """Light buffer, brute force, Embree and Monte Carlo on the same receiver points; returns (rows, notes)."""
    rows, notes = [], {}
    n, n_ref = len(pts), min(plan.n_ref_points, len(pts))
    rng = np.random.default_rng(1)
    embree = with_embree and embree_available()
    fb = figure_b(plan)
    for size in plan.sizes:
        scene = sized_scene(base, size)
        n_lights = len(scene.lights)
        lb = {b: [] for b in plan.b_values}
        exact, ref_vis = [], []
        for k in range(n_lights):
            for b in plan.b_values:
                setup = ShadowSetup(scene, k, b, engine="lightbuffer")
                times, cpu, (r, st) = _measure(_wall(lambda: setup.rows(pts)), plan.repeats, plan.slow_s)
                occ = setup.occlusion_from_rows(r)
                if b == plan.b_values[0]:
                    exact.append(occ)
                lb[b].append(dict(times=times, cpu=cpu, occ=occ, ref=exact[k], candidates=float(st[:, 1].mean()),
                                  vis=setup.visible(pts[:n_ref])))
        base_id = f"peers/{size}"
        common = dict(part="peers", light_size=size, luxels=scene.lights[0].n_luxels)
        # brute force: the oracle, on the first n_ref points
        bf = []
        for k in range(n_lights):
            setup = ShadowSetup(scene, k, fb, engine="lightbuffer")
            times, cpu, vis = _measure(_wall(lambda: setup.reference_visible(pts[:n_ref])), plan.repeats,
                                       plan.slow_s)
            ref_vis.append(vis)
            bf.append(dict(times=times, cpu=cpu, occ=setup.occlusion_from_visible(vis), ref=exact[k][:n_ref],
                           agreement=1.0, candidates=float(len(setup.tris_world))))
        row = dict(id=f"{base_id}/bruteforce", method="brute force (reference)", points=n_ref, **common, **_agg(bf))
        row["us_per_point"] = 1e6 * row["seconds"] / n_ref
        rows.append(row)
        for b in plan.b_values:
            for k, m in enumerate(lb[b]):
                m["agreement"] = float(np.mean(m["vis"] == ref_vis[k]))
            row = dict(id=f"{base_id}/lightbuffer/B{b}", method=f"light buffer B={b}", B=b, points=n, **common,
                       **_agg(lb[b]))
            row["us_per_point"] = 1e6 * row["seconds"] / n
            rows.append(row)
        log(f"  peers {size}: light buffer B={fb} {[r for r in rows if r['id'] == f'{base_id}/lightbuffer/B{fb}'][0]['seconds']:.4f} s"
            f" for {n:,} points x {n_lights} lights; brute force {rows[-len(plan.b_values) - 1]['seconds']:.3f} s "
            f"for {n_ref:,}")
        if not embree:
            continue
        scenes_e, samplers, ey = [], [], []
        for k in range(n_lights):
            setup = ShadowSetup(scene, k, fb, engine="lightbuffer")
            t0 = time.perf_counter()
            run = embree_visible(setup.tris_world, pts, setup.light.luxel_positions())  # builds the BVH
            run()  # BVH build + first traversal: not timed below
            notes.setdefault("embree_first_run_s", []).append(time.perf_counter() - t0)
            times, cpu, vis = _measure(_wall(run), plan.repeats, plan.slow_s)
            ey.append(dict(times=times, cpu=cpu, occ=setup.occlusion_from_visible(vis), ref=exact[k],
                           agreement=float(np.mean(vis[:n_ref] == ref_vis[k]))))
            emb = _Embree(setup.tris_world)
            emb.occluded(pts[:10], np.repeat(setup.light.center[None], 10, 0))  # build the BVH
            scenes_e.append(emb)
            samplers.append(_light_sampler(setup.light))
        row = dict(id=f"{base_id}/embree", method="Embree occlusion rays (same luxels)", points=n, **common,
                   **_agg(ey))
        row["us_per_point"] = 1e6 * row["seconds"] / n
        rows.append(row)
        if scene.lights[0].is_point:
            continue  # a point light has no area to sample
        # Monte Carlo: N random points on the light per receiver point
        lb_time = [r for r in rows if r["id"] == f"{base_id}/lightbuffer/B{fb}"][0]["seconds"]

        def mc_row(nr, tag):
            per = []
            for k in range(n_lights):
                times, cpu, occ = _measure(_wall(lambda: _mc_occlusion(scenes_e[k], samplers[k], pts, nr, rng)),
                                           plan.repeats, plan.slow_s)
                per.append(dict(times=times, cpu=cpu, occ=occ, ref=exact[k]))
            row = dict(id=f"{base_id}/montecarlo/N{nr}{tag}", method=f"Monte Carlo + Embree, N={nr}", N=nr,
                       points=n, **common, **_agg(per))
            row["us_per_point"] = 1e6 * row["seconds"] / n
            rows.append(row)
            return row

        sweep = [mc_row(nr, "") for nr in plan.mc_n]
        # N at equal time: a straight line t = a + b N through the sweep
        ns = np.array([r["N"] for r in sweep], float)
        ts = np.array([r["seconds"] for r in sweep])
        slope, icpt = np.polyfit(ns, ts, 1) if len(ns) > 1 else (ts[0] / ns[0], 0.0)
        n_eq = int(max(1, round((lb_time - icpt) / slope))) if slope > 0 else 1
        notes.setdefault("n_eq", {})[size] = (n_eq, lb_time, icpt, slope)
        eq = next((r for r in sweep if r["N"] == n_eq), None)
        if eq is None:
            eq = mc_row(n_eq, "")
        eq["equal_time"] = True
        log(f"  peers {size}: Monte Carlo at equal time N={n_eq}: {eq['seconds']:.4f} s, "
            f"RMS {eq['rms_occlusion_error']:.4f}")
    return rows, notes


# ----------------------------------------------------------------------------- the whole study
def fresh_jit_seconds():
    """Seconds :func:`render.warmup_render` takes in a new process with an empty Numba cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = subprocess.run([sys.executable, "-c", "from lightbuffer_viz.render import warmup_render; "
                              "print(warmup_render())"], env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def versions_line():
    import matplotlib

    parts = [f"matplotlib {matplotlib.__version__}"]
    try:
        import colour

        parts.append(f"colour-science {colour.__version__}")
    except ImportError:  # pragma: no cover
        pass
    if embree_available():
        try:
            from importlib.metadata import version

            parts.append(f"embreex {version('embreex')}")
        except Exception:  # pragma: no cover
            parts.append("embreex")
    return ", ".join(parts)


def run_study(scene_path, out_dir, quick=False, with_embree=True, log=print, plan=None):
    """Run the study and write ``report.md``, ``results.csv`` and the figures into ``out_dir``.

    Returns a dict: ``rows`` (the CSV rows), ``conclusions``, ``files``, ``seconds``.
    """
    from ..scene.loader import load_scene

    plan = plan or (QUICK if quick else FULL)
    t_start = time.perf_counter()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    base = load_scene(scene_path)
    load = [os.getloadavg()[0]]
    log("JIT: compiling / loading every kernel ...")
    jit = {"this process (compile or cache load)": warmup_render()}
    if plan.fresh_jit:
        jit["a new process, empty Numba cache (true compile)"] = fresh_jit_seconds()
    warmup()
    log("grid: light size x S x B renders ...")
    grid_notes = {}
    grid, exacts, kept = run_grid(base, plan, log, grid_notes)
    pts = sample_receivers(base, plan.n_points, seed=0)
    log("luxels: G x G against G = 64 ...")
    lux_rows, lux_kept = run_luxels(base, pts, plan, exacts, log)
    log("peers: brute force, light buffer, Embree, Monte Carlo ...")
    peer_rows, notes = run_peers(base, pts, plan, with_embree, log)
    notes.update(grid_notes)
    rows = grid + lux_rows + peer_rows
    info = dict(plan=plan, machine=machine_line(), versions=versions_line(), jit=jit, notes=notes,
                scene=base, n_points=len(pts), embree=with_embree and embree_available(),
                cpus=os.cpu_count(), exacts=exacts)
    log("figures ...")
    figures = write_figures(out_dir, rows, kept, lux_kept, info)
    info["seconds"] = time.perf_counter() - t_start
    info["load"] = load + [os.getloadavg()[0]]
    try:
        info["scene_path"] = os.path.relpath(scene_path, Path(__file__).resolve().parents[2])
    except ValueError:  # pragma: no cover (another drive)
        info["scene_path"] = str(scene_path)
    if info["scene_path"].startswith(".."):
        info["scene_path"] = str(scene_path)
    conclusions = compute_conclusions(rows, info)
    write_csv(out_dir / "results.csv", rows)
    report = format_report(rows, conclusions, figures, info)
    with atomic_path(out_dir / "report.md") as tmp:
        tmp.write_text(report)
    files = [out_dir / "report.md", out_dir / "results.csv"] + [out_dir / f for f in figures.values()]
    return dict(rows=rows, conclusions=conclusions, files=files, seconds=info["seconds"])


# ----------------------------------------------------------------------------- CSV
def _cell(v):
    if v is None:
        return ""
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return "" if not math.isfinite(v) else f"{float(v):.6g}"
    return str(v)


def write_csv(path, rows):
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in CSV_COLUMNS])
    with atomic_path(path) as tmp:
        tmp.write_text(buf.getvalue())


# ----------------------------------------------------------------------------- conclusions
def _cheapest(rows, pred):
    ok = [r for r in rows if pred(r)]
    return min(ok, key=lambda r: r["seconds"]) if ok else None


def compute_conclusions(rows, info):
    """Sentences computed from the rows (each names a configuration id that is in ``results.csv``)."""
    plan = info["plan"]
    out = []
    grid = [r for r in rows if r["part"] == "grid"]
    for size in plan.sizes:
        g = [r for r in grid if r["light_size"] == size]
        slowest_exact = max((r for r in g if r["S"] == 1), key=lambda r: r["seconds"])
        c = _cheapest(g, lambda r: r["de2000_mean"] < DE_BOUND)
        out.append(f"The cheapest setting with mean CIEDE2000 < {DE_BOUND:g} for the {size} lights is `{c['id']}` "
                   f"({c['seconds']:.3f} s, mean ΔE00 {c['de2000_mean']:.3f}, p95 {c['de2000_p95']:.3f}, "
                   f"{100 * c['state_differs_share']:.3f}% of pixels misclassified), "
                   f"{slowest_exact['seconds'] / c['seconds']:,.1f}x faster than the slowest exact setting "
                   f"`{slowest_exact['id']}` ({slowest_exact['seconds']:.2f} s).")
        strict = _cheapest(g, lambda r: r["de2000_mean"] < DE_BOUND and r["lit_umbra_swaps"] == 0
                           and r["state_differs_share"] < 0.005 and r["de2000_p95"] < DE_BOUND)
        if strict is not None and strict["id"] != c["id"]:
            out.append(f"With also p95 ΔE00 < {DE_BOUND:g}, no lit↔umbra swap and under 0.5% of pixels "
                       f"misclassified, the cheapest for the {size} lights is `{strict['id']}` "
                       f"({strict['seconds']:.3f} s).")
    # the best B at each (size, S)
    cells = {}
    for r in grid:
        cells.setdefault((r["light_size"], r["S"]), []).append(r)
    best = [min(v, key=lambda r: r["seconds"])["B"] for v in cells.values()]
    counts = {b: best.count(b) for b in sorted(set(best))}
    out.append("Fastest light-buffer granularity per (light size, S) cell: " + ", ".join(
        f"B = {b} in {n} of {len(best)}" for b, n in counts.items()) + ".")
    # the paper's ratios, medium lights
    med = {(r["B"], r["S"]): r for r in grid if r["light_size"] == "medium"}
    if (1, 1) in med:
        base = med[(1, 1)]["seconds"]
        parts = []
        for key in [k for k in PAPER_MINUTES if k != (1, 1) and k in med]:
            parts.append(f"B = {key[0]}, S = {key[1]}: {base / med[key]['seconds']:,.1f}x here, "
                         f"{PAPER_MINUTES[(1, 1)] / PAPER_MINUTES[key]:,.1f}x in 1987")
        if parts:
            out.append("Speed-up over no assistance (B = 1, S = 1), medium lights — " + "; ".join(parts) + ".")
    # luxels
    lr = [r for r in rows if r["part"] == "luxels-render" and r["G"] not in (None, 64)]
    lp = {r["G"]: r for r in rows if r["part"] == "luxels-points" and r["G"] is not None}
    if lr:
        c = min((r for r in lr if r["de2000_mean"] < DE_BOUND), key=lambda r: r["G"], default=None)
        if c is not None:
            out.append(f"The coarsest luxel grid whose S = 1 image is within mean CIEDE2000 < {DE_BOUND:g} of "
                       f"G = 64 is `{c['id']}` ({c['luxels']} luxels per light, mean ΔE00 {c['de2000_mean']:.3f}, "
                       f"{c['seconds']:.3f} s vs {[r for r in rows if r['id'] == 'luxels/render/G64'][0]['seconds']:.3f}"
                       f" s for G = 64).")
        c = min((r for r in lp.values() if r["G"] != 64 and r["rms_occlusion_error"] < RMS_BOUND),
                key=lambda r: r["G"], default=None)
        if c is not None:
            out.append(f"On the receiver points the coarsest grid with RMS occlusion error < {RMS_BOUND:g} against "
                       f"G = 64 is `{c['id']}` (RMS {c['rms_occlusion_error']:.4f}, max "
                       f"{c['max_occlusion_error']:.3f}).")
        mask = [r for r in rows if r["id"] == "luxels/points/mask100"]
        if mask:
            out.append(f"The paper's 100-luxel mask light differs from the G = 64 disk by RMS "
                       f"{mask[0]['rms_occlusion_error']:.4f} on the points and mean ΔE00 "
                       f"{[r for r in rows if r['id'] == 'luxels/render/mask100'][0]['de2000_mean']:.3f} on the image "
                       f"(discretisation and the mask's staircase outline together).")
    # peers
    fb = figure_b(plan)
    for size in plan.sizes:
        p = {r["id"].split("/", 2)[2]: r for r in rows if r["part"] == "peers" and r["light_size"] == size}
        lbr = p.get(f"lightbuffer/B{fb}")
        if lbr is None:
            continue
        line = (f"Receiver points, {size} lights: the light buffer (`{lbr['id']}`) takes "
                f"{lbr['us_per_point']:.3f} µs per point for both lights, "
                f"{p['bruteforce']['us_per_point'] / lbr['us_per_point']:,.0f}x faster than brute force")
        if "embree" in p:
            ratio = p['embree']['us_per_point'] / lbr['us_per_point']
            line += (f" and {ratio:,.1f}x faster than" if ratio >= 1 else f" and {1 / ratio:,.1f}x slower than")
            line += (f" Embree rays to the same luxels (Embree agrees with brute force on {100 * p['embree']['agreement']:.4f}% of "
                     f"the (point, luxel) pairs, the light buffer on {100 * lbr['agreement']:.4f}%)")
        out.append(line + ".")
        mc = sorted((r for r in p.values() if r.get("N")), key=lambda r: r["N"])
        if mc:
            eq = next(r for r in mc if r.get("equal_time"))
            good = next((r for r in mc if r["rms_occlusion_error"] < RMS_BOUND), None)
            s = (f"Monte Carlo at about the light buffer's time (`{eq['id']}`, {eq['seconds']:.4f} s vs "
                 f"{lbr['seconds']:.4f} s) has RMS occlusion error {eq['rms_occlusion_error']:.4f} "
                 f"(max {eq['max_occlusion_error']:.2f}, {100 * eq['state_differs_share']:.1f}% of points "
                 f"in the wrong state); ")
            if good is None:
                s += (f"no N in the sweep (up to {mc[-1]['N']}, {mc[-1]['seconds'] / lbr['seconds']:,.0f}x the light "
                      f"buffer's time, RMS {mc[-1]['rms_occlusion_error']:.4f}) reached RMS < {RMS_BOUND:g}.")
            else:
                s += (f"RMS < {RMS_BOUND:g} first at `{good['id']}`, {good['seconds'] / lbr['seconds']:,.0f}x the "
                      f"light buffer's time.")
            out.append(s)
    return out


# ----------------------------------------------------------------------------- report
def _f(v, fmt):
    return "—" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)


def _grid_values(rows, key):
    return sorted({r[key] for r in rows if r.get(key) is not None})


def format_report(rows, conclusions, figures, info):
    plan = info["plan"]
    grid = [r for r in rows if r["part"] == "grid"]
    lines = ["# What accuracy costs in time: the study of Fossum & Fussell's Figure 13, reproduced and extended", ""]
    lines += [f"`lbviz study{' --quick' if plan.quick else ''}` on `{info['scene_path']}` "
              f"({info['scene'].n_triangles:,} triangles) at {plan.width} x {plan.width} pixels; "
              f"the whole run took {info['seconds']:.0f} s.", "",
              f"Machine: {info['machine']}; {info['cpus']} CPU cores visible; {info['versions']}. The machine is "
              f"shared: 1-minute load average {info['load'][0]:.2f} at the start, {info['load'][1]:.2f} at the end "
              f"(on {info['cpus']} cores; above that, other work competed for the cores and the times are longer). "
              f"The light buffer runs on every Numba thread; Embree (through embreex) traces on one "
              f"(CPU/wall in `results.csv`).", "",
              "Timing: " + (f"median of {plan.repeats} runs after a warm-up run; a configuration whose first run "
                            f"took longer than {plan.slow_s:g} s was run once."
                            if plan.repeats > 1 else "one run per configuration (quick mode).")
              + " Render times are the sum of the render's stages (depth buffer, light buffers, adaptive "
              "occlusion, shading, sRGB encoding); point times are the occlusion queries alone (light buffers "
              "built beforehand, Embree's BVH built beforehand). JIT, not in any time: " +
              "; ".join(f"{k} {v:.2f} s" for k, v in info["jit"].items()) + ".", ""]
    if "embree_first_run_s" in info["notes"]:
        lines[-2] += (f" Embree's first run per light (BVH build + traversal, not in the times): "
                      f"{', '.join(f'{t:.3f}' for t in info['notes']['embree_first_run_s'])} s.")
    # what ran
    sizes = [s for s in plan.sizes if any(r["light_size"] == s for r in grid)]
    lines += ["## What ran", ""]
    for size in sizes:
        g = [r for r in grid if r["light_size"] == size]
        bs = _grid_values(g, "B")
        per_b = "; ".join(f"B = {b}: S ∈ {{{', '.join(str(s) for s in _grid_values([r for r in g if r['B'] == b], 'S'))}}}"
                          for b in bs)
        lines.append(f"- grid, {size_label(info['exacts'][size][0], size)}: {len(g)} renders — {per_b}")
    if "b1_limited" in info["notes"]:
        cid, sec = info["notes"]["b1_limited"]
        lines.append(f"- `{cid}` took {sec:.0f} s (over {plan.b1_limit_s:g} s), so from then on B = 1 ran only at "
                     f"S ∈ {{1, 8}} to keep the study within about 20 minutes")
    gl = _grid_values([r for r in rows if r["part"] == "luxels-render"], "G")
    lines.append(f"- luxels: G ∈ {{{', '.join(map(str, gl))}}} (G x G grid on a disk of the same radius) and the "
                 f"paper's 100-luxel mask, medium lights, S = 1, B = 64, against G = 64; images and "
                 f"{info['n_points']:,} receiver points")
    pn = sorted({r["N"] for r in rows if r.get("N")})
    lines.append(f"- peers: {info['n_points']:,} receiver points (uniform by area on the receivers, offset 1e-4 of "
                 f"the scene size along the normal), both lights of each size; brute force on the first "
                 f"{min(plan.n_ref_points, info['n_points']):,}; light buffer at B ∈ "
                 f"{{{', '.join(map(str, plan.b_values))}}}; " +
                 (f"Embree rays to the same luxels; Monte Carlo with N ∈ {{{', '.join(map(str, pn))}}} random "
                  f"points on the light (uniform on its luxel cells) per receiver point"
                  if info["embree"] else "Embree not installed: no Embree or Monte Carlo rows"))
    lines.append("")
    lines += ["Errors: grid renders against the S = 1 render of the same lights (exact at every pixel, identical "
              "for every B); luxel grids against G = 64; point methods against the light buffer's exact occlusion "
              "on the same luxels (which brute force confirms: see the agreement column). Monte Carlo samples the "
              "light's continuous area, so its error includes the difference between the light and its 100 "
              "luxels, besides its noise. Occlusion errors are over the shaded pixels (or points) and both "
              "lights; 'misclassified' is the share of pixels (points) whose lit / penumbra / umbra state differs "
              "for some light; ΔE00 is CIEDE2000 between the sRGB images, over all pixels.", ""]
    lines += ["## Conclusions (computed from the table below)", ""] + [f"- {c}" for c in conclusions] + [""]
    # figure 13
    lines += ["## Figure 13, then and now", "",
              "Seconds here (this machine, this resolution) beside the paper's minutes (its 1987 workstation, "
              "medium lights); — where the paper gives nothing or the study did not run.", ""]
    s_vals = _grid_values(grid, "S")
    head = "| light size | B |" + "".join(f" S = {s}: here s | S = {s}: 1987 min |" for s in s_vals)
    lines += [head, "|---|---:|" + "---:|---:|" * len(s_vals)]
    for size in sizes:
        for b in _grid_values([r for r in grid if r["light_size"] == size], "B"):
            cells = []
            for s in s_vals:
                r = next((r for r in grid if r["light_size"] == size and r["B"] == b and r["S"] == s), None)
                cells.append(_f(r["seconds"] if r else None, ".3f"))
                cells.append(_f(r.get("paper_minutes") if r else None, "g"))
            lines.append(f"| {size} | {b}{' (none)' if b == 1 else ''} | " + " | ".join(cells) + " |")
    lines.append("")
    # full grid table
    lines += ["## The grid", "",
              "| id | time s | runs | occlusion s | exact evaluations | share exact | candidates / exact eval. "
              "| RMS occl. err | max occl. err | misclassified | lit↔umbra | mean ΔE00 | p95 ΔE00 | max ΔE00 |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in grid:
        lines.append(f"| `{r['id']}` | {r['seconds']:.3f} | {r['runs']} | {r['occlusion_s']:.3f} | "
                     f"{r['exact_evaluations']:,} | {100 * r['exact_share']:.1f}% | {r['candidates_per_point']:,.1f} | "
                     f"{r['rms_occlusion_error']:.4f} | {r['max_occlusion_error']:.3f} | "
                     f"{100 * r['state_differs_share']:.3f}% | {r['lit_umbra_swaps']} | {r['de2000_mean']:.3f} | "
                     f"{r['de2000_p95']:.3f} | {r['de2000_max']:.2f} |")
    lines += ["", f"Candidates per exact evaluation: the mean of `ShadowSetup.rows` stats column 1 over a random "
              f"sample of up to {plan.candidate_sample:,} of the exactly computed pixels' points (all lights), "
              f"weighted by each light's exact evaluations.", ""]
    # luxels
    lines += ["## Luxel resolution (medium lights, S = 1, B = 64, against G = 64)", "",
              "| id | luxels / light | time s | µs / point | RMS occl. err | max occl. err | misclassified "
              "| mean ΔE00 | p95 ΔE00 | max ΔE00 |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in (r for r in rows if r["part"].startswith("luxels")):
        de = (f"{r['de2000_mean']:.3f} | {r['de2000_p95']:.3f} | {r['de2000_max']:.2f}" if "de2000_mean" in r
              else "— | — | —")
        lines.append(f"| `{r['id']}` | {r['luxels']:,} | {_f(r.get('seconds'), '.3f')} | "
                     f"{_f(r.get('us_per_point'), '.3f')} | {r['rms_occlusion_error']:.4f} | "
                     f"{r['max_occlusion_error']:.3f} | {100 * r['state_differs_share']:.3f}% | {de} |")
    lines += ["", "Render rows: the S = 1 image; point rows: both lights on the receiver points. The mask row "
              "reuses the grid's exact render of the medium lights (its time is in the grid table).", ""]
    # peers
    lines += ["## Peers on the receiver points", "",
              "| id | points | time s | runs | µs / point | CPU/wall | candidates / point | agreement with brute force "
              "| RMS occl. err | max occl. err | misclassified |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in (r for r in rows if r["part"] == "peers"):
        lines.append(f"| `{r['id']}`{' (equal time)' if r.get('equal_time') else ''} | {r['points']:,} | "
                     f"{r['seconds']:.4f} | {r['runs']} | {r['us_per_point']:.3f} | {r['cpu_per_wall']:.1f} | "
                     f"{_f(r.get('candidates_per_point'), ',.1f')} | "
                     f"{_f(100 * r['agreement'] if 'agreement' in r else None, '.4f')}{'%' if 'agreement' in r else ''} | "
                     f"{r['rms_occlusion_error']:.4f} | {r['max_occlusion_error']:.3f} | "
                     f"{100 * r['state_differs_share']:.2f}% |")
    for size, (n_eq, t_lb, a, b) in info["notes"].get("n_eq", {}).items():
        lines.append("")
        lines.append(f"Equal time, {size} lights: the sweep's times fit t = {a:.4f} s + N x {b:.5f} s; the light "
                     f"buffer's {t_lb:.4f} s gives N = {n_eq}.")
    lines += ["", "## Figures", ""]
    for title, fn in figures.items():
        lines += [f"**{title}**", "", f"![{title}]({fn})", ""]
    lines += ["Every row is in `results.csv` (one row per configuration, empty cells where a column does not "
              "apply)."]
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------- figures
SIZE_COLOURS = {"point": "#4c72b0", "medium": "#dd8452", "large": "#55a868"}


def _save(fig, path):
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=130, bbox_inches="tight")


def _pareto(points):
    """Indices of the (time, error) points on the front: none both faster and at most as wrong."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], float("inf")
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def write_figures(out_dir, rows, kept, lux_kept, info):
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    plan = info["plan"]
    figs = {}
    grid = [r for r in rows if r["part"] == "grid"]
    res = f"{plan.width} x {plan.width}"

    # --- time versus error
    fig, axes = plt.subplots(1, 3, figsize=(18, 5.6))
    ax = axes[0]
    for size in plan.sizes:
        g = [r for r in grid if r["light_size"] == size]
        pts = [(r["seconds"], r["de2000_mean"]) for r in g]
        ax.scatter([p[1] for p in pts], [p[0] for p in pts], color=SIZE_COLOURS[size], alpha=0.35, s=18)
        fr = _pareto(pts)
        ax.plot([pts[i][1] for i in fr], [pts[i][0] for i in fr], "-o", color=SIZE_COLOURS[size],
                label=f"{size} lights (front)")
        for i in fr:
            ax.annotate(f"B{g[i]['B']} S{g[i]['S']}", (pts[i][1], pts[i][0]), fontsize=7,
                        xytext=(3, 3), textcoords="offset points")
    ax.set_xscale("symlog", linthresh=0.01)
    ax.set_yscale("log")
    ax.set_xlim(left=-3e-3)
    ax.set_xlabel("mean CIEDE2000 ΔE00 vs the exact image (0 = exact; symlog)")
    ax.set_ylabel("render time (s)")
    ax.set_title(f"Renders {res}: every (B, S); line = Pareto front")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)

    ax = axes[1]
    peers = [r for r in rows if r["part"] == "peers"]
    styles = {"point": ":", "medium": "-", "large": "--"}
    kinds = (("lightbuffer", "s", 40, f"light buffer, B ∈ {{{', '.join(map(str, plan.b_values))}}}"),
             ("bruteforce", "X", 70, "brute force"), ("embree", "^", 55, "Embree rays to the luxels"))
    for size in plan.sizes:
        p = [r for r in peers if r["light_size"] == size]
        col = SIZE_COLOURS[size]
        for kind, marker, ms, _ in kinds:
            k = [r for r in p if r["id"].split("/")[2] == kind]
            ax.scatter([r["rms_occlusion_error"] for r in k], [r["us_per_point"] for r in k], marker=marker,
                       color=col, s=ms, alpha=0.8)
        mc = sorted((r for r in p if r.get("N")), key=lambda r: r["N"])
        if mc:
            ax.plot([r["rms_occlusion_error"] for r in mc], [r["us_per_point"] for r in mc], styles[size] + "o",
                    color=col, ms=4)
            for r in mc:
                if r.get("equal_time"):
                    ax.scatter([r["rms_occlusion_error"]], [r["us_per_point"]], s=160, facecolors="none",
                               edgecolors="k", linewidths=1.2, zorder=5)
                ax.annotate(f"N={r['N']}", (r["rms_occlusion_error"], r["us_per_point"]), fontsize=7,
                            xytext=(4, -9 if r.get("equal_time") else 3), textcoords="offset points")
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], ls="", marker=m, color="0.3", ms=7, label=lab) for _, m, _, lab in kinds]
    handles += [Line2D([], [], ls="-", marker="o", color="0.3", ms=4, label="Monte Carlo + Embree, N rays / point"),
                Line2D([], [], ls="", marker="o", ms=11, mfc="none", mec="k",
                       label="Monte Carlo at the light buffer's time")]
    handles += [Line2D([], [], ls="", marker="o", color=SIZE_COLOURS[s], ms=7, label=f"{s} lights")
                for s in plan.sizes]
    ax.legend(handles=handles, fontsize=7, loc="upper right")
    ax.set_xscale("symlog", linthresh=1e-3)
    ax.set_yscale("log")
    ax.set_xlim(left=-3e-4)
    ax.set_xlabel("RMS occlusion error vs the exact occlusion (0 = exact; symlog)")
    ax.set_ylabel("time per receiver point, both lights (µs)")
    ax.set_title(f"Receiver points ({info['n_points']:,}): methods side by side")
    ax.grid(True, which="both", alpha=0.3)

    ax = axes[2]
    for part, marker, label, key in (("luxels-render", "o", f"render {res}, S = 1 (s)", "seconds"),
                                     ("luxels-points", "s", f"{info['n_points']:,} points (s)", "seconds")):
        lr = sorted((r for r in rows if r["part"] == part and r["G"] is not None), key=lambda r: r["G"])
        ax.plot([r["rms_occlusion_error"] for r in lr], [r[key] for r in lr], "-" + marker, label=label)
        for r in lr:
            ax.annotate(f"G={r['G']}", (r["rms_occlusion_error"], r[key]), fontsize=7, xytext=(3, 3),
                        textcoords="offset points")
    ax.set_xscale("symlog", linthresh=1e-3)
    ax.set_yscale("log")
    ax.set_xlim(left=-3e-4)
    ax.set_xlabel("RMS occlusion error vs G = 64 (0 = the reference; symlog)")
    ax.set_ylabel("time (s)")
    ax.set_title("Luxel resolution G x G, medium lights, B = 64")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.suptitle("Time versus error", fontsize=13)
    fig.tight_layout()
    _save(fig, out_dir / "time_vs_error.png")
    plt.close(fig)
    figs["Time versus error: renders (left), methods on receiver points (middle), luxel resolution (right)"] = \
        "time_vs_error.png"

    # --- time versus B and versus S
    for key, other, fname, title in (("B", "S", "time_vs_B.png", "Render time versus light-buffer granularity B"),
                                     ("S", "B", "time_vs_S.png", "Render time versus sampling density S")):
        fig, axes = plt.subplots(1, len(plan.sizes), figsize=(5.2 * len(plan.sizes), 4.4), sharey=True,
                                 squeeze=False)
        for ax, size in zip(axes[0], plan.sizes):
            g = [r for r in grid if r["light_size"] == size]
            for o in _grid_values(g, other):
                line = sorted((r for r in g if r[other] == o), key=lambda r: r[key])
                ax.plot([r[key] for r in line], [r["seconds"] for r in line], "-o", label=f"{other} = {o}")
            ax.set_xscale("log", base=2)
            ax.set_xticks(_grid_values(g, key))
            ax.set_xticklabels([str(v) for v in _grid_values(g, key)])
            ax.set_yscale("log")
            ax.set_xlabel(f"{key} ({'lb-regions per side; 1 = no light buffer' if key == 'B' else 'strip height in pixels; 1 = exact everywhere'})")
            ax.set_title(f"{size} lights")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=8)
        axes[0][0].set_ylabel(f"render time, {res} (s)")
        fig.suptitle(title)
        fig.tight_layout()
        _save(fig, out_dir / fname)
        plt.close(fig)
        figs[title] = fname

    # --- image grid with error maps
    fb = figure_b(plan)
    s_err = [s for s in sorted(set(plan.s_values)) if s != 1]
    dil = max(1, int(round(plan.width / 256)))
    dil += 1 - dil % 2  # odd
    vmax = 5.0

    def show_err(ax, de):
        if dil > 1:
            from scipy.ndimage import maximum_filter

            de = maximum_filter(de, size=dil)
        return ax.imshow(np.minimum(de, vmax), cmap="magma", vmin=0, vmax=vmax, interpolation="nearest")

    fig, axes = plt.subplots(len(plan.sizes), 1 + len(s_err), figsize=(3.6 * (1 + len(s_err)) + 0.8,
                                                                         3.6 * len(plan.sizes)), squeeze=False)
    im = None
    for i, size in enumerate(plan.sizes):
        img, _, row = kept[(size, 1)]
        axes[i][0].imshow(img, interpolation="antialiased")
        axes[i][0].set_title(f"{size} lights, exact (S = 1)\nB = {fb}: {row['seconds']:.2f} s", fontsize=9)
        for j, s in enumerate(s_err):
            _, de, row = kept[(size, s)]
            im = show_err(axes[i][j + 1], de)
            axes[i][j + 1].set_title(f"{size}, S = {s}: {row['seconds']:.2f} s\nΔE00 mean {row['de2000_mean']:.3f}, "
                                     f"p95 {row['de2000_p95']:.2f}, max {row['de2000_max']:.1f}", fontsize=9)
    for ax in axes.flat:
        ax.set_xticks([])
        ax.set_yticks([])
    if im is not None:
        cb = fig.colorbar(im, ax=axes, shrink=0.6, pad=0.02)
        cb.set_label(f"CIEDE2000 ΔE00 vs the exact image (clipped at {vmax:g})")
    fig.suptitle(f"Renders ({res}, B = {fb}) and their error maps"
                 + (f" (error maps dilated by a {dil} x {dil} maximum filter so single pixels stay visible)"
                    if dil > 1 else ""), fontsize=10)
    _save(fig, out_dir / "images.png")
    plt.close(fig)
    figs["Renders and their error maps"] = "images.png"

    # --- luxel grid images
    gs = [g for g in sorted(k for k in lux_kept if k != "mask" and k != 64)] + (["mask"] if "mask" in lux_kept else [])
    fig, axes = plt.subplots(1, 1 + len(gs), figsize=(3.6 * (1 + len(gs)) + 0.8, 4.0), squeeze=False)
    img, _, row = lux_kept[64]
    axes[0][0].imshow(img, interpolation="antialiased")
    axes[0][0].set_title(f"G = 64 ({row['luxels']:,} luxels / light)\nthe reference", fontsize=9)
    for j, g in enumerate(gs):
        _, de, row = lux_kept[g]
        im = show_err(axes[0][j + 1], de)
        name = f"G = {g} ({row['luxels']:,} luxels)" if g != "mask" else f"paper's mask ({row['luxels']} luxels)"
        axes[0][j + 1].set_title(f"{name}\nΔE00 mean {row['de2000_mean']:.3f}, p95 {row['de2000_p95']:.2f}",
                                 fontsize=9)
    for ax in axes.flat:
        ax.set_xticks([])
        ax.set_yticks([])
    cb = fig.colorbar(im, ax=axes, shrink=0.8, pad=0.02)
    cb.set_label(f"ΔE00 vs G = 64 (clipped at {vmax:g})")
    fig.suptitle(f"Luxel resolution: medium lights, S = 1, {res}"
                 + (f" (error maps dilated {dil} x {dil})" if dil > 1 else ""), fontsize=10)
    _save(fig, out_dir / "luxels.png")
    plt.close(fig)
    figs["Luxel resolution: error maps against G = 64"] = "luxels.png"
    return figs
