"""The study's written results: ``results.csv``, the conclusions, and ``report.md``, one function per section.

Every sentence and table is computed from the :class:`.rows.StudyRow` rows
and the run's :class:`.rows.StudyInfo`; nothing here measures.
"""

import csv
import io
import math

import numpy as np

from ...io import atomic_path
from ..occlusion import embree_available
from .plans import DE_BOUND, PAPER_MINUTES, RMS_BOUND, has_mask_lights, lights_phrase, size_label
from .rows import CSV_COLUMNS, StudyInfo, StudyRow, find, select, values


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


def write_csv(path, rows: list[StudyRow]) -> None:
    """Write ``rows`` to ``path`` as ``results.csv``: :data:`.rows.CSV_COLUMNS`, empty cells where None or NaN.

    Parameters
    ----------
    path : str or Path
        Written atomically.
    rows : list of StudyRow
    """
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for r in rows:
        w.writerow([_cell(v) for v in r.csv_values()])
    with atomic_path(path) as tmp:
        tmp.write_text(buf.getvalue())


def versions_line() -> str:
    """The plotting, colour and Embree packages' versions, for the report's machine line."""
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


# ----------------------------------------------------------------------------- conclusions
def _cheapest(rows, pred):
    ok = [r for r in rows if pred(r)]
    return min(ok, key=lambda r: r.seconds) if ok else None


def _grid_conclusions(grid, sizes):
    out = []
    for size in sizes:
        g = select(grid, light_size=size)
        slowest_exact = max((r for r in g if r.S == 1), key=lambda r: r.seconds)
        c = _cheapest(g, lambda r: r.de2000_mean < DE_BOUND)
        out.append(f"The cheapest setting with mean CIEDE2000 < {DE_BOUND:g} for the {size} lights is `{c.id}` "
                   f"({c.seconds:.3f} s, mean ΔE00 {c.de2000_mean:.3f}, p95 {c.de2000_p95:.3f}, "
                   f"{100 * c.state_differs_share:.3f}% of pixels misclassified), "
                   f"{slowest_exact.seconds / c.seconds:,.1f}x faster than the slowest exact setting "
                   f"`{slowest_exact.id}` ({slowest_exact.seconds:.2f} s).")
        strict = _cheapest(g, lambda r: r.de2000_mean < DE_BOUND and r.lit_umbra_swaps == 0
                           and r.state_differs_share < 0.005 and r.de2000_p95 < DE_BOUND)
        if strict is not None and strict is not c:
            out.append(f"With also p95 ΔE00 < {DE_BOUND:g}, no lit↔umbra swap and under 0.5% of pixels "
                       f"misclassified, the cheapest for the {size} lights is `{strict.id}` "
                       f"({strict.seconds:.3f} s).")
    # the best B at each (size, S)
    cells = {}
    for r in grid:
        cells.setdefault((r.light_size, r.S), []).append(r)
    best = [min(v, key=lambda r: r.seconds).B for v in cells.values()]
    counts = {b: best.count(b) for b in sorted(set(best))}
    out.append("Fastest light-buffer granularity per (light size, S) cell: " + ", ".join(
        f"B = {b} in {n} of {len(best)}" for b, n in counts.items()) + ".")
    # the paper's ratios, medium lights
    med = {(r.B, r.S): r for r in select(grid, light_size="medium")}
    if (1, 1) in med:
        base = med[(1, 1)].seconds
        parts = []
        for key in [k for k in PAPER_MINUTES if k != (1, 1) and k in med]:
            parts.append(f"B = {key[0]}, S = {key[1]}: {base / med[key].seconds:,.1f}x here, "
                         f"{PAPER_MINUTES[(1, 1)] / PAPER_MINUTES[key]:,.1f}x in 1987")
        if parts:
            out.append("Speed-up over no assistance (B = 1, S = 1), medium lights — " + "; ".join(parts) + ".")
    return out


def _luxel_conclusions(rows):
    out = []
    lr = [r for r in select(rows, part="luxels-render") if r.G not in (None, 64)]
    lp = [r for r in select(rows, part="luxels-points") if r.G is not None]
    if not lr:
        return out
    c = min((r for r in lr if r.de2000_mean < DE_BOUND), key=lambda r: r.G, default=None)
    if c is not None:
        ref = find(rows, part="luxels-render", kind="lightbuffer", G=64)
        out.append(f"The coarsest luxel grid whose S = 1 image is within mean CIEDE2000 < {DE_BOUND:g} of "
                   f"G = 64 is `{c.id}` ({c.luxels} luxels per light, mean ΔE00 {c.de2000_mean:.3f}, "
                   f"{c.seconds:.3f} s vs {ref.seconds:.3f} s for G = 64).")
    c = min((r for r in lp if r.G != 64 and r.rms_occlusion_error < RMS_BOUND), key=lambda r: r.G, default=None)
    if c is not None:
        out.append(f"On the receiver points the coarsest grid with RMS occlusion error < {RMS_BOUND:g} against "
                   f"G = 64 is `{c.id}` (RMS {c.rms_occlusion_error:.4f}, max {c.max_occlusion_error:.3f}).")
    mask_points = find(rows, part="luxels-points", kind="mask")
    if mask_points is not None:
        mask_render = find(rows, part="luxels-render", kind="mask")
        out.append(f"The scene's mask lights ({mask_points.luxels} luxels each, the paper's pixelated lights) differ from the G = 64 disk by RMS "
                   f"{mask_points.rms_occlusion_error:.4f} on the points and mean ΔE00 "
                   f"{mask_render.de2000_mean:.3f} on the image "
                   f"(discretisation and the mask's staircase outline together).")
    return out


def _peer_conclusions(rows, plan, lights):
    out = []
    for size in plan.sizes:
        p = select(rows, part="peers", light_size=size)
        lbr = find(p, kind="lightbuffer", B=plan.figure_b)
        if lbr is None:
            continue
        brute, embree = find(p, kind="bruteforce"), find(p, kind="embree")
        line = (f"Receiver points, {size} lights: the light buffer (`{lbr.id}`) takes "
                f"{lbr.us_per_point:.3f} µs per point for {lights}, "
                f"{brute.us_per_point / lbr.us_per_point:,.0f}x faster than brute force")
        if embree is not None:
            ratio = embree.us_per_point / lbr.us_per_point
            line += (f" and {ratio:,.1f}x faster than" if ratio >= 1 else f" and {1 / ratio:,.1f}x slower than")
            line += (f" Embree rays to the same luxels (Embree agrees with brute force on "
                     f"{100 * embree.agreement:.4f}% of the (point, luxel) pairs, the light buffer on "
                     f"{100 * lbr.agreement:.4f}%)")
        out.append(line + ".")
        mc = sorted(select(p, kind="montecarlo"), key=lambda r: r.N)
        if mc:
            eq = next(r for r in mc if r.equal_time)
            good = next((r for r in mc if r.rms_occlusion_error < RMS_BOUND), None)
            s = (f"Monte Carlo at about the light buffer's time (`{eq.id}`, {eq.seconds:.4f} s vs "
                 f"{lbr.seconds:.4f} s) has RMS occlusion error {eq.rms_occlusion_error:.4f} "
                 f"(max {eq.max_occlusion_error:.2f}, {100 * eq.state_differs_share:.1f}% of points "
                 f"in the wrong state); ")
            if good is None:
                s += (f"no N in the sweep (up to {mc[-1].N}, {mc[-1].seconds / lbr.seconds:,.0f}x the light "
                      f"buffer's time, RMS {mc[-1].rms_occlusion_error:.4f}) reached RMS < {RMS_BOUND:g}.")
            else:
                s += (f"RMS < {RMS_BOUND:g} first at `{good.id}`, {good.seconds / lbr.seconds:,.0f}x the "
                      f"light buffer's time.")
            out.append(s)
    return out


def compute_conclusions(rows: list[StudyRow], info: StudyInfo) -> list[str]:
    """Sentences computed from the rows, each naming a configuration id that is in ``results.csv``.

    Parameters
    ----------
    rows : list of StudyRow
        Every row of the study.
    info : StudyInfo
        The run (its plan's light sizes and figure B are used).

    Returns
    -------
    list of str
        The grid's, then the luxel grids', then the peers' conclusions.
    """
    grid = select(rows, part="grid")
    return _grid_conclusions(grid, info.plan.sizes) + _luxel_conclusions(rows) + _peer_conclusions(rows, info.plan, lights_phrase(info.scene))


# ----------------------------------------------------------------------------- report
def _f(v, fmt):
    return "—" if v is None or (isinstance(v, float) and not math.isfinite(v)) else format(v, fmt)


def section_header(info: StudyInfo) -> list[str]:
    """The title, what ran where, the machine and how times were taken (report lines)."""
    plan = info.plan
    lines = ["# What accuracy costs in time: the study of Fossum & Fussell's Figure 13, reproduced and extended", ""]
    lines += [f"`lbviz study{' --quick' if plan.quick else ''}` on `{info.scene_path}` "
              f"({info.scene.n_triangles:,} triangles) at {plan.width} x {plan.width} pixels; "
              f"the whole run took {info.seconds:.0f} s.", "",
              f"Machine: {info.machine}; {info.cpus} CPU cores visible; {info.versions}. The machine is "
              f"shared: 1-minute load average {info.load[0]:.2f} at the start, {info.load[1]:.2f} at the end "
              f"(on {info.cpus} cores; above that, other work competed for the cores and the times are longer). "
              f"The light buffer runs on every Numba thread; Embree (through embreex) traces on one "
              f"(CPU/wall in `results.csv`).", ""]
    timing = ("Timing: " + (f"median of {plan.repeats} runs after a warm-up run; a configuration whose first run "
                            f"took longer than {plan.slow_s:g} s was run once."
                            if plan.repeats > 1 else "one run per configuration (quick mode).")
              + " Render times are the sum of the render's stages (depth buffer, light buffers, adaptive "
              "occlusion, shading, sRGB encoding); point times are the occlusion queries alone (light buffers "
              "built beforehand, Embree's BVH built beforehand). JIT, not in any time: " +
              "; ".join(f"{k} {v:.2f} s" for k, v in info.jit.items()) + ".")
    if info.notes.embree_first_run_s:
        timing += (f" Embree's first run per light (BVH build + traversal, not in the times): "
                   f"{', '.join(f'{t:.3f}' for t in info.notes.embree_first_run_s)} s.")
    return lines + [timing, ""]


def section_what_ran(rows: list[StudyRow], info: StudyInfo) -> list[str]:
    """``## What ran``: the grid per light size, the luxel grids, the peers; then what the errors are against."""
    plan = info.plan
    grid = select(rows, part="grid")
    lines = ["## What ran", ""]
    for size in [s for s in plan.sizes if select(grid, light_size=s)]:
        g = select(grid, light_size=size)
        per_b = "; ".join(f"B = {b}: S ∈ {{{', '.join(str(s) for s in values(select(g, B=b), 'S'))}}}"
                          for b in values(g, "B"))
        lines.append(f"- grid, {size_label(info.exacts[size][0], size)}: {len(g)} renders — {per_b}")
    if info.notes.b1_limited is not None:
        cid, sec = info.notes.b1_limited
        lines.append(f"- `{cid}` took {sec:.0f} s (over {plan.b1_limit_s:g} s), so from then on B = 1 ran only at "
                     f"S ∈ {{1, 8}} to keep the study within about 20 minutes")
    gl = values(select(rows, part="luxels-render"), "G")
    lines.append(f"- luxels: G ∈ {{{', '.join(map(str, gl))}}} (a G x G grid on each light; a mask light becomes a "
                 f"disk of its radius)" + (" and the scene's own mask lights" if has_mask_lights(info.scene) else "")
                 + f", medium lights, S = 1, B = 64, against G = 64; images and "
                 f"{info.n_points:,} receiver points")
    pn = values(rows, "N")
    lines.append(f"- peers: {info.n_points:,} receiver points (uniform by area on the receivers, offset 1e-4 of "
                 f"the scene size along the normal), {lights_phrase(info.scene)} of each size; brute force on the first "
                 f"{min(plan.n_ref_points, info.n_points):,}; light buffer at B ∈ "
                 f"{{{', '.join(map(str, plan.b_values))}}}; " +
                 (f"Embree rays to the same luxels; Monte Carlo with N ∈ {{{', '.join(map(str, pn))}}} random "
                  f"points on the light (uniform on its luxel cells) per receiver point"
                  if info.embree else "Embree not installed: no Embree or Monte Carlo rows"))
    lines.append("")
    lines += ["Errors: grid renders against the S = 1 render of the same lights (exact at every pixel, identical "
              "for every B); luxel grids against G = 64; point methods against the light buffer's exact occlusion "
              "on the same luxels (which brute force confirms: see the agreement column). Monte Carlo samples the "
              "light's continuous area, so its error includes the difference between the light and its 100 "
              "luxels, besides its noise. Occlusion errors are over the shaded pixels (or points) and both "
              "lights; 'misclassified' is the share of pixels (points) whose lit / penumbra / umbra state differs "
              "for some light; ΔE00 is CIEDE2000 between the sRGB images, over all pixels.", ""]
    return lines


def section_conclusions(conclusions: list[str]) -> list[str]:
    """``## Conclusions``: one bullet per sentence of :func:`compute_conclusions`."""
    return ["## Conclusions (computed from the table below)", ""] + [f"- {c}" for c in conclusions] + [""]


def section_figure13(rows: list[StudyRow], info: StudyInfo) -> list[str]:
    """``## Figure 13, then and now``: seconds per (light size, B, S) beside the paper's minutes."""
    grid = select(rows, part="grid")
    lines = ["## Figure 13, then and now", "",
             "Seconds here (this machine, this resolution) beside the paper's minutes (its 1987 workstation, "
             "medium lights); — where the paper gives nothing or the study did not run.", ""]
    s_vals = values(grid, "S")
    head = "| light size | B |" + "".join(f" S = {s}: here s | S = {s}: 1987 min |" for s in s_vals)
    lines += [head, "|---|---:|" + "---:|---:|" * len(s_vals)]
    for size in [s for s in info.plan.sizes if select(grid, light_size=s)]:
        for b in values(select(grid, light_size=size), "B"):
            cells = []
            for s in s_vals:
                r = find(grid, light_size=size, B=b, S=s)
                cells.append(_f(r.seconds if r else None, ".3f"))
                cells.append(_f(r.paper_minutes if r else None, "g"))
            lines.append(f"| {size} | {b}{' (none)' if b == 1 else ''} | " + " | ".join(cells) + " |")
    lines.append("")
    return lines


def section_grid(rows: list[StudyRow], info: StudyInfo) -> list[str]:
    """``## The grid``: every render's time, work and errors."""
    lines = ["## The grid", "",
             "| id | time s | runs | occlusion s | exact evaluations | share exact | candidates / exact eval. "
             "| RMS occl. err | max occl. err | misclassified | lit↔umbra | mean ΔE00 | p95 ΔE00 | max ΔE00 |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in select(rows, part="grid"):
        lines.append(f"| `{r.id}` | {r.seconds:.3f} | {r.runs} | {r.occlusion_s:.3f} | "
                     f"{r.exact_evaluations:,} | {100 * r.exact_share:.1f}% | {r.candidates_per_point:,.1f} | "
                     f"{r.rms_occlusion_error:.4f} | {r.max_occlusion_error:.3f} | "
                     f"{100 * r.state_differs_share:.3f}% | {r.lit_umbra_swaps} | {r.de2000_mean:.3f} | "
                     f"{r.de2000_p95:.3f} | {r.de2000_max:.2f} |")
    lines += ["", f"Candidates per exact evaluation: the mean of `ShadowSetup.rows` stats column 1 over a random "
              f"sample of up to {info.plan.candidate_sample:,} of the exactly computed pixels' points (all lights), "
              f"weighted by each light's exact evaluations.", ""]
    return lines


def section_luxels(rows: list[StudyRow]) -> list[str]:
    """``## Luxel resolution``: the luxel grids' renders and receiver points against G = 64."""
    lines = ["## Luxel resolution (medium lights, S = 1, B = 64, against G = 64)", "",
             "| id | luxels / light | time s | µs / point | RMS occl. err | max occl. err | misclassified "
             "| mean ΔE00 | p95 ΔE00 | max ΔE00 |", "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in (r for r in rows if r.part.startswith("luxels")):
        de = (f"{r.de2000_mean:.3f} | {r.de2000_p95:.3f} | {r.de2000_max:.2f}" if r.de2000_mean is not None
              else "— | — | —")
        lines.append(f"| `{r.id}` | {r.luxels:,} | {_f(r.seconds, '.3f')} | "
                     f"{_f(r.us_per_point, '.3f')} | {r.rms_occlusion_error:.4f} | "
                     f"{r.max_occlusion_error:.3f} | {100 * r.state_differs_share:.3f}% | {de} |")
    lines += ["", "Render rows: the S = 1 image; point rows: all the scene's lights on the receiver points. The mask row (a scene of "
              "mask lights only) reuses the grid's exact render of the medium lights (its time is in the grid table).", ""]
    return lines


def section_peers(rows: list[StudyRow], info: StudyInfo) -> list[str]:
    """``## Peers on the receiver points``: every method's time, agreement and errors; Monte Carlo's equal time."""
    lines = ["## Peers on the receiver points", "",
             "| id | points | time s | runs | µs / point | CPU/wall | candidates / point | agreement with brute force "
             "| RMS occl. err | max occl. err | misclassified |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in select(rows, part="peers"):
        agree = r.agreement is not None
        lines.append(f"| `{r.id}`{' (equal time)' if r.equal_time else ''} | {r.points:,} | "
                     f"{r.seconds:.4f} | {r.runs} | {r.us_per_point:.3f} | {r.cpu_per_wall:.1f} | "
                     f"{_f(r.candidates_per_point, ',.1f')} | "
                     f"{_f(100 * r.agreement if agree else None, '.4f')}{'%' if agree else ''} | "
                     f"{r.rms_occlusion_error:.4f} | {r.max_occlusion_error:.3f} | "
                     f"{100 * r.state_differs_share:.2f}% |")
    for size, eq in info.notes.equal_time.items():
        lines.append("")
        lines.append(f"Equal time, {size} lights: the sweep's times fit t = {eq.intercept:.4f} s + N x "
                     f"{eq.slope:.5f} s; the light buffer's {eq.light_buffer_s:.4f} s gives N = {eq.n}.")
    return lines


def section_figures(figures: dict[str, str]) -> list[str]:
    """``## Figures``: each figure under its title, then where the rows are."""
    lines = ["", "## Figures", ""]
    for title, fn in figures.items():
        lines += [f"**{title}**", "", f"![{title}]({fn})", ""]
    lines += ["Every row is in `results.csv` (one row per configuration, empty cells where a column does not "
              "apply)."]
    return lines


def format_report(rows: list[StudyRow], conclusions: list[str], figures: dict[str, str], info: StudyInfo) -> str:
    """``report.md``: the header, what ran, the conclusions, Figure 13, the grid, the luxels, the peers, figures.

    Parameters
    ----------
    rows : list of StudyRow
    conclusions : list of str
        From :func:`compute_conclusions`.
    figures : dict
        Title -> PNG file name (beside the report), in order.
    info : StudyInfo

    Returns
    -------
    str
        The Markdown text.
    """
    lines = (section_header(info) + section_what_ran(rows, info) + section_conclusions(conclusions)
             + section_figure13(rows, info) + section_grid(rows, info) + section_luxels(rows)
             + section_peers(rows, info) + section_figures(figures))
    return "\n".join(lines) + "\n"
