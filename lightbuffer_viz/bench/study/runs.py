"""The study's runs: the grid of renders, the luxel grids, the peers on receiver points, and the whole study.

:func:`run_grid`, :func:`run_luxels` and :func:`run_peers` each return
:class:`.rows.StudyRow` rows (plus what the figures and the report need);
:func:`run_study` runs all three and writes the report, the CSV and the
figures.  Timing (:func:`..occlusion.measure`, :func:`..occlusion.timed`)
and Embree (:class:`..occlusion.EmbreeOccluder`,
:func:`..occlusion.embree_visible`) are the occlusion benchmark's.
"""

import dataclasses
import os
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ...api import ShadowSetup, warmup
from ...colour import ciede2000
from ...io import atomic_path
from ...render import RenderSettings, compare, render, warmup_render
from ...scene.variants import scene_with_luxels
from ...stages import STAGE_OCCLUSION, seconds_after_jit
from ..occlusion import (EmbreeOccluder, embree_available, embree_visible, fresh_compile_seconds, machine_line,
                         measure, sample_receivers, timed)
from .figures import write_figures
from .plans import FULL, PAPER_MINUTES, QUICK, StudyPlan, has_mask_lights, sized_scene
from .report import compute_conclusions, format_report, versions_line, write_csv
from .rows import EqualTime, KeptImage, StudyInfo, StudyNotes, StudyRow, find


# ----------------------------------------------------------------------------- timing
def _measure(run, plan):
    """``run() -> (s, cpu s, out)`` timed as the plan says: (times, cpu / wall, last out)."""
    return measure(run, plan.runs_after_warmup, plan.slow_s)


def _render_run(scene, settings):
    """``() -> (s, cpu s, result)``; ``run.occlusion`` collects each run's adaptive-occlusion seconds.

    A render's seconds are the sum of its stages, without the JIT warm-up.
    """

    def run():
        c0 = time.process_time()
        res = render(scene, settings)
        t = seconds_after_jit(res.timings)
        run.occlusion.append(res.timings[STAGE_OCCLUSION])
        return t, time.process_time() - c0, res

    run.occlusion = []
    return run


def _median_occlusion(run, times):
    return statistics.median(run.occlusion[-len(times):])


def _time_fields(times):
    """The :class:`StudyRow` time fields of the kept runs' seconds."""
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


def run_grid(base, plan: StudyPlan, log: Callable[[str], None], notes: StudyNotes | None = None):
    """Light size x ``S`` x ``B`` renders, each against the ``S = 1`` render of the same lights.

    Parameters
    ----------
    base : Scene
        The scene; its lights are resized to each of ``plan.sizes``.
    plan : StudyPlan
    log : callable
        Gets one progress line per render.
    notes : StudyNotes, optional
        Where a B = 1 render over ``plan.b1_limit_s`` is noted (and read:
        after one, B = 1 runs only at S in {1, 8}).

    Returns
    -------
    rows : list of StudyRow
        One ``grid`` row per render.
    exacts : dict
        Light size -> (sized scene, exact render).
    kept : dict
        (light size, S) -> :class:`.rows.KeptImage` of the renders at ``plan.figure_b``.
    """
    rows, exacts, kept = [], {}, {}
    notes = StudyNotes() if notes is None else notes
    rng = np.random.default_rng(0)
    s_values = sorted(set(plan.s_values) | {1})
    fb = plan.figure_b
    for size in plan.sizes:
        scene = sized_scene(base, size, plan.width)
        exact = None
        for b in plan.b_values:
            for s in s_values:
                if b == 1 and notes.b1_limited is not None and s not in (1, 8):
                    continue
                run = _render_run(scene, RenderSettings(sampling=s, lb_resolution=b, engine="lightbuffer"))
                times, cpu, res = _measure(run, plan)
                if exact is None:
                    exact = res  # S = 1 comes first: exact at every pixel (identical for every B)
                m = compare(res, exact)
                shaded = int((res.surface >= 0).sum())
                row = StudyRow(part="grid", light_size=size, kind="lightbuffer", method="light buffer + adaptive",
                               B=b, S=s, luxels=scene.lights[0].n_luxels, pixels=plan.width * plan.width,
                               cpu_per_wall=cpu, **_time_fields(times), occlusion_s=_median_occlusion(run, times),
                               exact_evaluations=res.n_exact,
                               exact_share=res.n_exact / max(1, shaded * len(scene.lights)),
                               candidates_per_point=_render_candidates(scene, res, b, plan.candidate_sample, rng),
                               paper_minutes=PAPER_MINUTES.get((b, s)) if size == "medium" else None, **m)
                rows.append(row)
                if b == 1 and s == 1 and row.seconds > plan.b1_limit_s and notes.b1_limited is None:
                    notes.b1_limited = (row.id, row.seconds)
                if b == fb:
                    kept[(size, s)] = KeptImage(res.image, ciede2000(res.image, exact.image) if s != 1 else None, row)
                log(f"  {row.id}: {row.seconds:.3f} s ({row.runs} run(s)), {res.n_exact:,} exact, "
                    f"mean dE00 {m['de2000_mean']:.3f}")
        exacts[size] = (scene, exact)
    return rows, exacts, kept


# ----------------------------------------------------------------------------- luxels
def _state(occ):
    return np.where(occ <= 0.0, 0, np.where(occ >= 1.0, 2, 1))


def _point_errors(occ, ref):
    """The :class:`StudyRow` error fields of per-light occlusions ``occ`` against ``ref``, pooled over lights."""
    occ, ref = np.concatenate(occ), np.concatenate(ref)
    err = np.abs(occ - ref)
    return dict(rms_occlusion_error=float(np.sqrt(np.mean(err ** 2))), max_occlusion_error=float(err.max()),
                state_differs_share=float(np.mean(_state(occ) != _state(ref))))


def run_luxels(base, pts: np.ndarray, plan: StudyPlan, exacts: dict, log: Callable[[str], None]):
    """``G x G`` luxel grids against ``G = 64`` on the medium lights: renders (``S = 1``) and receiver points.

    Parameters
    ----------
    base : Scene
    pts : (n, 3) float array
        The receiver points.
    plan : StudyPlan
    exacts : dict
        :func:`run_grid`'s exact renders; with a ``"medium"`` one, the
        paper's 100-luxel mask light is compared too (reusing that render).
    log : callable

    Returns
    -------
    rows : list of StudyRow
        ``luxels-render`` and ``luxels-points`` rows, two per luxel grid.
    kept : dict
        G (or ``"mask"``) -> :class:`.rows.KeptImage`.
    """
    medium = sized_scene(base, "medium", plan.width)
    gs = sorted(set(plan.g_values) | {64}, reverse=True)  # the reference first
    rows, kept, ref_img, ref_pts = [], {}, None, None
    variants = [(g, scene_with_luxels(medium, g)) for g in gs]
    if "medium" in exacts and has_mask_lights(medium):
        variants.append(("mask", medium))  # the paper's 100-luxel mask: a pixelated disk of equal area
    for g, scene in variants:
        n_lux = scene.lights[0].n_luxels
        mask = g == "mask"
        if mask:
            res = exacts["medium"][1]
            times, cpu = None, None
        else:
            run = _render_run(scene, RenderSettings(sampling=1, lb_resolution=64, engine="lightbuffer"))
            times, cpu, res = _measure(run, plan)
        if ref_img is None:
            ref_img = res
        m = compare(res, ref_img)
        key = dict(light_size="medium", kind="mask" if mask else "lightbuffer", B=64, G=None if mask else g,
                   luxels=n_lux)
        method = "paper's 100-luxel mask" if mask else "light buffer"
        row = StudyRow(part="luxels-render", method=f"{method}, S = 1", S=1, pixels=plan.width * plan.width,
                       exact_evaluations=res.n_exact, **key, **m)
        if times is not None:
            row = dataclasses.replace(row, **_time_fields(times), cpu_per_wall=cpu,
                                      occlusion_s=_median_occlusion(run, times))
        rows.append(row)
        kept[g] = KeptImage(res.image, ciede2000(res.image, ref_img.image) if g != 64 else None, row)
        # the same lights on the receiver points
        setups = [ShadowSetup(scene, k, 64) for k in range(len(scene.lights))]
        times, cpu, occ = _measure(timed(lambda: [s.occlusion(pts) for s in setups]), plan)
        if ref_pts is None:
            ref_pts = occ
        point_row = StudyRow(part="luxels-points", method=f"{method}, points", points=len(pts), cpu_per_wall=cpu,
                             us_per_point=1e6 * statistics.median(times) / len(pts), **_time_fields(times),
                             **_point_errors(occ, ref_pts), **key)
        rows.append(point_row)
        render_s = row.seconds if row.seconds is not None else float("nan")
        log(f"  luxels {row.id.rsplit('/', 1)[1]}: render {render_s:.3f} s, mean dE00 vs G=64 "
            f"{m['de2000_mean']:.3f}; points RMS {point_row.rms_occlusion_error:.4f}")
    return rows, kept


# ----------------------------------------------------------------------------- peers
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


def _mc_occlusion(occluder, sampler, pts, n_rays, rng, max_rays=2_000_000):
    """(N,) occlusion by ``n_rays`` random points on the light per receiver point (Embree rays)."""
    out = np.empty(len(pts))
    step = max(1, max_rays // n_rays)
    for s in range(0, len(pts), step):
        p = pts[s:s + step]
        origins = np.repeat(p, n_rays, axis=0)
        occ = occluder.occluded(origins, sampler(len(origins), rng))
        out[s:s + step] = occ.reshape(len(p), n_rays).mean(axis=1)
    return out


@dataclasses.dataclass
class _PerLight:
    """One method's measurement for one light, before the lights are pooled into a row."""

    times: list
    cpu: float
    occ: np.ndarray
    ref: np.ndarray
    agreement: float | None = None
    candidates: float | None = None
    vis: np.ndarray | None = None


def _pooled(per_light):
    """:class:`StudyRow` fields of per-light measurements: times summed, errors pooled over lights."""
    times = [sum(t) for t in zip(*[m.times for m in per_light])]
    out = dict(_time_fields(times), cpu_per_wall=float(np.mean([m.cpu for m in per_light])),
               **_point_errors([m.occ for m in per_light], [m.ref for m in per_light]))
    if per_light[0].agreement is not None:
        out["agreement"] = float(np.mean([m.agreement for m in per_light]))
    if per_light[0].candidates is not None:
        out["candidates_per_point"] = float(np.mean([m.candidates for m in per_light]))
    return out


def _peer_row(size, kind, method, n_points, per_light, **key):
    row = StudyRow(part="peers", light_size=size, kind=kind, method=method, points=n_points, **key,
                   **_pooled(per_light))
    row.us_per_point = 1e6 * row.seconds / n_points
    return row


def run_peers(base, pts: np.ndarray, plan: StudyPlan, with_embree: bool, log: Callable[[str], None],
              notes: StudyNotes | None = None):
    """Light buffer, brute force, Embree and Monte Carlo on the same receiver points.

    Parameters
    ----------
    base : Scene
    pts : (n, 3) float array
        The receiver points; brute force runs on the first
        ``plan.n_ref_points``.
    plan : StudyPlan
    with_embree : bool
        Also Embree rays to the luxels and Monte Carlo (when embreex is
        installed).
    log : callable
    notes : StudyNotes, optional
        Where Embree's first runs and Monte Carlo's equal-time N go.

    Returns
    -------
    rows : list of StudyRow
        ``peers`` rows: per light size, brute force, the light buffer at each
        B, Embree, then the Monte Carlo sweep (and its equal-time N when that
        is not in the sweep).
    notes : StudyNotes
    """
    rows = []
    notes = StudyNotes() if notes is None else notes
    n, n_ref = len(pts), min(plan.n_ref_points, len(pts))
    rng = np.random.default_rng(1)
    embree = with_embree and embree_available()
    fb = plan.figure_b
    for size in plan.sizes:
        scene = sized_scene(base, size)
        n_lights = len(scene.lights)
        common = dict(luxels=scene.lights[0].n_luxels)
        lb = {b: [] for b in plan.b_values}
        exact, ref_vis = [], []
        for k in range(n_lights):
            for b in plan.b_values:
                setup = ShadowSetup(scene, k, b, engine="lightbuffer")
                times, cpu, (r, st) = _measure(timed(lambda: setup.rows(pts)), plan)
                occ = setup.occlusion_from_rows(r)
                if b == plan.b_values[0]:
                    exact.append(occ)
                lb[b].append(_PerLight(times, cpu, occ, exact[k], candidates=float(st[:, 1].mean()),
                                       vis=setup.visible(pts[:n_ref])))
        # brute force: the oracle, on the first n_ref points
        bf = []
        for k in range(n_lights):
            setup = ShadowSetup(scene, k, fb, engine="lightbuffer")
            times, cpu, vis = _measure(timed(lambda: setup.reference_visible(pts[:n_ref])), plan)
            ref_vis.append(vis)
            bf.append(_PerLight(times, cpu, setup.occlusion_from_visible(vis), exact[k][:n_ref], agreement=1.0,
                                candidates=float(len(setup.tris_world))))
        brute = _peer_row(size, "bruteforce", "brute force (reference)", n_ref, bf, **common)
        rows.append(brute)
        for b in plan.b_values:
            for k, m in enumerate(lb[b]):
                m.agreement = float(np.mean(m.vis == ref_vis[k]))
            rows.append(_peer_row(size, "lightbuffer", f"light buffer B={b}", n, lb[b], B=b, **common))
        lb_row = find(rows, part="peers", light_size=size, kind="lightbuffer", B=fb)
        log(f"  peers {size}: light buffer B={fb} {lb_row.seconds:.4f} s for {n:,} points x {n_lights} lights; "
            f"brute force {brute.seconds:.3f} s for {n_ref:,}")
        if not embree:
            continue
        occluders, samplers, ey = [], [], []
        for k in range(n_lights):
            setup = ShadowSetup(scene, k, fb, engine="lightbuffer")
            t0 = time.perf_counter()
            run = embree_visible(setup.tris_world, pts, setup.light.luxel_positions(), light=setup.light)  # + BVH
            run()  # BVH build + first traversal: not timed below
            notes.embree_first_run_s.append(time.perf_counter() - t0)
            times, cpu, vis = _measure(timed(run), plan)
            ey.append(_PerLight(times, cpu, setup.occlusion_from_visible(vis), exact[k],
                                agreement=float(np.mean(vis[:n_ref] == ref_vis[k]))))
            occluder = EmbreeOccluder(setup.tris_world)
            occluder.occluded(pts[:10], np.repeat(setup.light.center[None], 10, 0))  # build the BVH
            occluders.append(occluder)
            samplers.append(_light_sampler(setup.light))
        rows.append(_peer_row(size, "embree", "Embree occlusion rays (same luxels)", n, ey, **common))
        if scene.lights[0].is_point:
            continue  # a point light has no area to sample

        # Monte Carlo: N random points on the light per receiver point
        def mc_row(nr):
            per = []
            for k in range(n_lights):
                times, cpu, occ = _measure(timed(lambda: _mc_occlusion(occluders[k], samplers[k], pts, nr, rng)),
                                           plan)
                per.append(_PerLight(times, cpu, occ, exact[k]))
            row = _peer_row(size, "montecarlo", f"Monte Carlo + Embree, N={nr}", n, per, N=nr, **common)
            rows.append(row)
            return row

        sweep = [mc_row(nr) for nr in plan.mc_n]
        # N at equal time: a straight line t = a + b N through the sweep
        ns = np.array([r.N for r in sweep], float)
        ts = np.array([r.seconds for r in sweep])
        slope, icpt = np.polyfit(ns, ts, 1) if len(ns) > 1 else (ts[0] / ns[0], 0.0)
        n_eq = int(max(1, round((lb_row.seconds - icpt) / slope))) if slope > 0 else 1
        notes.equal_time[size] = EqualTime(n_eq, lb_row.seconds, icpt, slope)
        eq = next((r for r in sweep if r.N == n_eq), None)
        if eq is None:
            eq = mc_row(n_eq)
        eq.equal_time = True
        log(f"  peers {size}: Monte Carlo at equal time N={n_eq}: {eq.seconds:.4f} s, "
            f"RMS {eq.rms_occlusion_error:.4f}")
    return rows, notes


# ----------------------------------------------------------------------------- the whole study
def _scene_path_label(scene_path):
    """A shipped scene as ``lightbuffer_viz/data/...`` (the same in a checkout and an installed wheel), any
    other scene file as given."""
    from ...examples import data_dir

    path, data = Path(scene_path).resolve(), data_dir().resolve()
    if data in path.parents:
        return path.relative_to(data.parent.parent).as_posix()
    return str(scene_path)


def run_study(scene_path, out_dir, quick: bool = False, with_embree: bool = True,
              log: Callable[[str], None] = print, plan: StudyPlan | None = None) -> dict:
    """Run the study and write ``report.md``, ``results.csv`` and the figures into ``out_dir``.

    Parameters
    ----------
    scene_path : str or Path
        The scene file.
    out_dir : str or Path
        The output folder (made when missing).
    quick : bool
        :data:`.plans.QUICK` instead of :data:`.plans.FULL` (when ``plan`` is None).
    with_embree : bool
        Also Embree and Monte Carlo on the receiver points.
    log : callable
        Gets the progress lines.
    plan : StudyPlan, optional
        What to run; overrides ``quick``.

    Returns
    -------
    dict
        ``rows`` (the :class:`.rows.StudyRow` rows of the CSV), ``conclusions``
        (sentences), ``files`` (paths written), ``seconds``.
    """
    from ...scene.loader import load_scene

    plan = plan or (QUICK if quick else FULL)
    t_start = time.perf_counter()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    base = load_scene(scene_path)
    load_start = os.getloadavg()[0]
    log("JIT: compiling / loading every kernel ...")
    jit = {"this process (compile or cache load)": warmup_render()}
    if plan.fresh_jit:
        jit["a new process, empty Numba cache (true compile)"] = fresh_compile_seconds(
            "lightbuffer_viz.render:warmup_render")
    warmup()
    notes = StudyNotes()
    log("grid: light size x S x B renders ...")
    grid, exacts, kept = run_grid(base, plan, log, notes)
    pts = sample_receivers(base, plan.n_points, seed=0)
    log("luxels: G x G against G = 64 ...")
    lux_rows, lux_kept = run_luxels(base, pts, plan, exacts, log)
    log("peers: brute force, light buffer, Embree, Monte Carlo ...")
    peer_rows, _ = run_peers(base, pts, plan, with_embree, log, notes)
    rows = grid + lux_rows + peer_rows
    info = StudyInfo(plan=plan, machine=machine_line(), versions=versions_line(), jit=jit, notes=notes,
                     scene=base, scene_path=_scene_path_label(scene_path), n_points=len(pts),
                     embree=with_embree and embree_available(), cpus=os.cpu_count(), exacts=exacts)
    log("figures ...")
    figures = write_figures(out_dir, rows, kept, lux_kept, info)
    info.seconds = time.perf_counter() - t_start
    info.load = (load_start, os.getloadavg()[0])
    conclusions = compute_conclusions(rows, info)
    write_csv(out_dir / "results.csv", rows)
    report = format_report(rows, conclusions, figures, info)
    with atomic_path(out_dir / "report.md") as tmp:
        tmp.write_text(report)
    files = [out_dir / "report.md", out_dir / "results.csv"] + [out_dir / f for f in figures.values()]
    return dict(rows=rows, conclusions=conclusions, files=files, seconds=info.seconds)
