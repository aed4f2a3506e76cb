"""The study's figures, one function per figure; :func:`write_figures` draws and saves them all.

Each ``figure_*`` function returns a Matplotlib figure drawn from the
:class:`.rows.StudyRow` rows (and the kept images); nothing here measures.
"""

import numpy as np

from ...io import atomic_path
from .plans import StudyPlan, lights_phrase
from .rows import KeptImage, StudyInfo, StudyRow, select, values

SIZE_COLOURS = {"point": "#4c72b0", "medium": "#dd8452", "large": "#55a868"}
#: what B and S mean, on the time-versus-B / S axes
AXIS_NOTES = {"B": "lb-regions per side; 1 = no light buffer", "S": "strip height in pixels; 1 = exact everywhere"}
#: CIEDE2000 where the error maps' colour scale is clipped
DE_VMAX = 5.0


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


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


def _resolution(plan):
    return f"{plan.width} x {plan.width}"


# ----------------------------------------------------------------------------- time versus error
def _panel_renders(ax, rows, plan):
    """Every (B, S) render: time against mean ΔE00, with each light size's Pareto front."""
    grid = select(rows, part="grid")
    for size in plan.sizes:
        g = select(grid, light_size=size)
        pts = [(r.seconds, r.de2000_mean) for r in g]
        ax.scatter([p[1] for p in pts], [p[0] for p in pts], color=SIZE_COLOURS[size], alpha=0.35, s=18)
        fr = _pareto(pts)
        ax.plot([pts[i][1] for i in fr], [pts[i][0] for i in fr], "-o", color=SIZE_COLOURS[size],
                label=f"{size} lights (front)")
        for i in fr:
            ax.annotate(f"B{g[i].B} S{g[i].S}", (pts[i][1], pts[i][0]), fontsize=7,
                        xytext=(3, 3), textcoords="offset points")
    ax.set_xscale("symlog", linthresh=0.01)
    ax.set_yscale("log")
    ax.set_xlim(left=-3e-3)
    ax.set_xlabel("mean CIEDE2000 ΔE00 vs the exact image (0 = exact; symlog)")
    ax.set_ylabel("render time (s)")
    ax.set_title(f"Renders {_resolution(plan)}: every (B, S); line = Pareto front")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)


def _panel_peers(ax, rows, plan, n_points, lights="all lights"):
    """The methods on the receiver points: µs per point against RMS occlusion error."""
    from matplotlib.lines import Line2D

    peers = select(rows, part="peers")
    styles = {"point": ":", "medium": "-", "large": "--"}
    kinds = (("lightbuffer", "s", 40, f"light buffer, B ∈ {{{', '.join(map(str, plan.b_values))}}}"),
             ("bruteforce", "X", 70, "brute force"), ("embree", "^", 55, "Embree rays to the luxels"))
    for size in plan.sizes:
        p = select(peers, light_size=size)
        col = SIZE_COLOURS[size]
        for kind, marker, ms, _ in kinds:
            k = select(p, kind=kind)
            ax.scatter([r.rms_occlusion_error for r in k], [r.us_per_point for r in k], marker=marker,
                       color=col, s=ms, alpha=0.8)
        mc = sorted(select(p, kind="montecarlo"), key=lambda r: r.N)
        if mc:
            ax.plot([r.rms_occlusion_error for r in mc], [r.us_per_point for r in mc], styles[size] + "o",
                    color=col, ms=4)
            for r in mc:
                if r.equal_time:
                    ax.scatter([r.rms_occlusion_error], [r.us_per_point], s=160, facecolors="none",
                               edgecolors="k", linewidths=1.2, zorder=5)
                ax.annotate(f"N={r.N}", (r.rms_occlusion_error, r.us_per_point), fontsize=7,
                            xytext=(4, -9 if r.equal_time else 3), textcoords="offset points")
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
    ax.set_ylabel(f"time per receiver point, {lights} (µs)")
    ax.set_title(f"Receiver points ({n_points:,}): methods side by side")
    ax.grid(True, which="both", alpha=0.3)


def _panel_luxels(ax, rows, plan, n_points):
    """The luxel grids G x G: time against RMS occlusion error vs G = 64, renders and points."""
    for part, marker, label in (("luxels-render", "o", f"render {_resolution(plan)}, S = 1 (s)"),
                                ("luxels-points", "s", f"{n_points:,} points (s)")):
        lr = sorted((r for r in select(rows, part=part) if r.G is not None), key=lambda r: r.G)
        ax.plot([r.rms_occlusion_error for r in lr], [r.seconds for r in lr], "-" + marker, label=label)
        for r in lr:
            ax.annotate(f"G={r.G}", (r.rms_occlusion_error, r.seconds), fontsize=7, xytext=(3, 3),
                        textcoords="offset points")
    ax.set_xscale("symlog", linthresh=1e-3)
    ax.set_yscale("log")
    ax.set_xlim(left=-3e-4)
    ax.set_xlabel("RMS occlusion error vs G = 64 (0 = the reference; symlog)")
    ax.set_ylabel("time (s)")
    ax.set_title("Luxel resolution G x G, medium lights, B = 64")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)


def figure_time_vs_error(rows: list[StudyRow], plan: StudyPlan, n_points: int, lights: str = "all lights"):
    """Time versus error: renders (left), methods on receiver points (middle), luxel resolution (right).

    Parameters
    ----------
    rows : list of StudyRow
        Every row of the study.
    plan : StudyPlan
    n_points : int
        How many receiver points the peers and luxel rows used (for the labels).
    lights : str, default "all lights"
        How the labels name the lights a point's time covers (:func:`.plans.lights_phrase`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(18, 5.6))
    _panel_renders(axes[0], rows, plan)
    _panel_peers(axes[1], rows, plan, n_points, lights)
    _panel_luxels(axes[2], rows, plan, n_points)
    fig.suptitle("Time versus error", fontsize=13)
    fig.tight_layout()
    return fig


# ----------------------------------------------------------------------------- time versus B or S
def figure_time_vs(key: str, rows: list[StudyRow], plan: StudyPlan, title: str):
    """Render time against ``key`` (``"B"`` or ``"S"``), one panel per light size, one line per other value.

    Parameters
    ----------
    key : {"B", "S"}
        The x axis; the lines are the other one's values.
    rows : list of StudyRow
    plan : StudyPlan
    title : str
        The figure's title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    other = "S" if key == "B" else "B"
    grid = select(rows, part="grid")
    fig, axes = plt.subplots(1, len(plan.sizes), figsize=(5.2 * len(plan.sizes), 4.4), sharey=True, squeeze=False)
    for ax, size in zip(axes[0], plan.sizes):
        g = select(grid, light_size=size)
        for o in values(g, other):
            line = sorted(select(g, **{other: o}), key=lambda r: getattr(r, key))
            ax.plot([getattr(r, key) for r in line], [r.seconds for r in line], "-o", label=f"{other} = {o}")
        ax.set_xscale("log", base=2)
        ax.set_xticks(values(g, key))
        ax.set_xticklabels([str(v) for v in values(g, key)])
        ax.set_yscale("log")
        ax.set_xlabel(f"{key} ({AXIS_NOTES[key]})")
        ax.set_title(f"{size} lights")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    axes[0][0].set_ylabel(f"render time, {_resolution(plan)} (s)")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


# ----------------------------------------------------------------------------- images
def _dilation(plan):
    """Odd size of the maximum filter that keeps single-pixel errors visible at the figures' scale."""
    dil = max(1, int(round(plan.width / 256)))
    return dil + 1 - dil % 2


def _show_error(ax, de, dil):
    if dil > 1:
        from scipy.ndimage import maximum_filter

        de = maximum_filter(de, size=dil)
    return ax.imshow(np.minimum(de, DE_VMAX), cmap="magma", vmin=0, vmax=DE_VMAX, interpolation="nearest")


def _no_ticks(axes):
    for ax in axes.flat:
        ax.set_xticks([])
        ax.set_yticks([])


def figure_images(kept: dict[tuple[str, int], KeptImage], plan: StudyPlan):
    """The exact render of each light size and the error maps of its ``S > 1`` renders, at ``plan.figure_b``.

    Parameters
    ----------
    kept : dict
        (light size, S) -> :class:`.rows.KeptImage`, from :func:`.runs.run_grid`.
    plan : StudyPlan

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    fb = plan.figure_b
    s_err = [s for s in sorted(set(plan.s_values)) if s != 1]
    dil = _dilation(plan)
    fig, axes = plt.subplots(len(plan.sizes), 1 + len(s_err), figsize=(3.6 * (1 + len(s_err)) + 0.8,
                                                                         3.6 * len(plan.sizes)), squeeze=False)
    im = None
    for i, size in enumerate(plan.sizes):
        exact = kept[(size, 1)]
        axes[i][0].imshow(exact.image, interpolation="antialiased")
        axes[i][0].set_title(f"{size} lights, exact (S = 1)\nB = {fb}: {exact.row.seconds:.2f} s", fontsize=9)
        for j, s in enumerate(s_err):
            k = kept[(size, s)]
            im = _show_error(axes[i][j + 1], k.de2000, dil)
            axes[i][j + 1].set_title(f"{size}, S = {s}: {k.row.seconds:.2f} s\nΔE00 mean {k.row.de2000_mean:.3f}, "
                                     f"p95 {k.row.de2000_p95:.2f}, max {k.row.de2000_max:.1f}", fontsize=9)
    _no_ticks(axes)
    if im is not None:
        cb = fig.colorbar(im, ax=axes, shrink=0.6, pad=0.02)
        cb.set_label(f"CIEDE2000 ΔE00 vs the exact image (clipped at {DE_VMAX:g})")
    fig.suptitle(f"Renders ({_resolution(plan)}, B = {fb}) and their error maps"
                 + (f" (error maps dilated by a {dil} x {dil} maximum filter so single pixels stay visible)"
                    if dil > 1 else ""), fontsize=10)
    return fig


def figure_luxels(lux_kept: dict, plan: StudyPlan):
    """The G = 64 render of the medium lights and the error maps of the coarser grids and the paper's mask.

    Parameters
    ----------
    lux_kept : dict
        G (or ``"mask"``) -> :class:`.rows.KeptImage`, from :func:`.runs.run_luxels`.
    plan : StudyPlan

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    dil = _dilation(plan)
    gs = sorted(k for k in lux_kept if k != "mask" and k != 64) + (["mask"] if "mask" in lux_kept else [])
    fig, axes = plt.subplots(1, 1 + len(gs), figsize=(3.6 * (1 + len(gs)) + 0.8, 4.0), squeeze=False)
    ref = lux_kept[64]
    axes[0][0].imshow(ref.image, interpolation="antialiased")
    axes[0][0].set_title(f"G = 64 ({ref.row.luxels:,} luxels / light)\nthe reference", fontsize=9)
    im = None
    for j, g in enumerate(gs):
        k = lux_kept[g]
        im = _show_error(axes[0][j + 1], k.de2000, dil)
        name = f"G = {g} ({k.row.luxels:,} luxels)" if g != "mask" else f"paper's mask ({k.row.luxels} luxels)"
        axes[0][j + 1].set_title(f"{name}\nΔE00 mean {k.row.de2000_mean:.3f}, p95 {k.row.de2000_p95:.2f}",
                                 fontsize=9)
    _no_ticks(axes)
    if im is not None:
        cb = fig.colorbar(im, ax=axes, shrink=0.8, pad=0.02)
        cb.set_label(f"ΔE00 vs G = 64 (clipped at {DE_VMAX:g})")
    fig.suptitle(f"Luxel resolution: medium lights, S = 1, {_resolution(plan)}"
                 + (f" (error maps dilated {dil} x {dil})" if dil > 1 else ""), fontsize=10)
    return fig


# ----------------------------------------------------------------------------- all of them
def write_figures(out_dir, rows: list[StudyRow], kept: dict, lux_kept: dict, info: StudyInfo) -> dict[str, str]:
    """Draw every figure and save it as a PNG in ``out_dir``.

    Parameters
    ----------
    out_dir : Path
        The study's output folder.
    rows : list of StudyRow
    kept : dict
        The grid's kept images (:func:`figure_images`).
    lux_kept : dict
        The luxel grids' kept images (:func:`figure_luxels`).
    info : StudyInfo

    Returns
    -------
    dict
        Title -> file name (in ``out_dir``), in the report's order.
    """
    plt = _pyplot()
    plan = info.plan
    made = [("Time versus error: renders (left), methods on receiver points (middle), luxel resolution (right)",
             "time_vs_error.png", lambda: figure_time_vs_error(rows, plan, info.n_points, lights_phrase(info.scene)))]
    for key, fname, title in (("B", "time_vs_B.png", "Render time versus light-buffer granularity B"),
                              ("S", "time_vs_S.png", "Render time versus sampling density S")):
        made.append((title, fname, lambda key=key, title=title: figure_time_vs(key, rows, plan, title)))
    made += [("Renders and their error maps", "images.png", lambda: figure_images(kept, plan)),
             ("Luxel resolution: error maps against G = 64", "luxels.png", lambda: figure_luxels(lux_kept, plan))]
    figs = {}
    for title, fname, draw in made:
        fig = draw()
        _save(fig, out_dir / fname)
        plt.close(fig)
        figs[title] = fname
    return figs
