"""Step 9: what accuracy costs in time — a small live measurement on this machine, and the full study.

The paper-like scene (``data/scenes/paper_like.toml``: three B-spline sheets over a ground plane,
two 100-luxel disk lights) is rendered at 192 x 192 with :func:`lightbuffer_viz.render.render` for a
few combinations of the strip height ``S`` and the light buffer's resolution ``B``, with the paper's
light buffer (``engine="lightbuffer"``: ``B`` is its parameter; the default cluster engine has none).  Each time is
the median of 3 renders after one warm-up render, counted like the study
(:mod:`lightbuffer_viz.bench.study`): the sum of the render's stages without JIT warm-up.  The
error of each image is measured against the exact ``S = 1`` render with
:func:`lightbuffer_viz.render.compare` (``B`` never changes a result, only the time).  The whole
measurement takes a few seconds (under 30 s on a 2-core machine, JIT included).

Beside it, the full study at 768 x 768 (``docs/study/report.md``), read from
``docs/study/results.csv`` when that file exists.
"""

import csv
import dataclasses
import statistics
import time
from pathlib import Path

from lightbuffer_viz.examples import scene_path
from lightbuffer_viz.render import RenderSettings, compare, render, seconds_after_jit
from lightbuffer_viz.scene import load_scene

from . import common as c

ROOT = Path(__file__).resolve().parents[2]
SCENE = scene_path("paper_like")
STUDY_CSV = ROOT / "docs" / "study" / "results.csv"
STUDY_REPORT = "docs/study/report.md"
SIZE = 192
#: (S, B) combinations measured live; (1, 64) is the exact reference
CONFIGS = ((1, 64), (2, 64), (4, 64), (8, 64), (16, 64), (1, 16), (4, 16), (16, 16), (16, 1))
REPEATS = 3
S_COLOURS = {1: c.OI["black"], 2: c.OI["sky"], 4: c.OI["green"], 8: c.OI["orange"], 16: c.OI["vermillion"]}
B_MARKERS = {1: "s", 8: "^", 16: "v", 64: "o", 128: "D"}



def paper_scene(size=SIZE):
    """The paper-like scene with its camera reduced to ``size`` x ``size`` pixels."""
    sc = load_scene(SCENE)
    return dataclasses.replace(sc, camera=dataclasses.replace(sc.camera, width=size, height=size))


def _stage_seconds(result):
    """Seconds of a render as the study counts them: every stage but the JIT warm-up."""
    return seconds_after_jit(result.timings)


def measure(configs=CONFIGS, repeats=REPEATS, size=SIZE):
    """Render the paper-like scene for each (S, B); returns (rows, seconds the whole measurement took).

    Each row: ``S``, ``B``, ``seconds`` (median of ``repeats`` after a warm-up), ``exact`` (exact
    evaluations, all lights), and the :func:`~lightbuffer_viz.render.compare` errors against the
    ``S = 1`` render.
    """
    t0 = time.perf_counter()
    scene = paper_scene(size)
    results = {}
    rows = []
    for s, b in configs:
        settings = RenderSettings(sampling=s, lb_resolution=b, engine="lightbuffer")  # the paper's B
        render(scene, settings)  # warm-up (and JIT on a first run)
        times = []
        for _ in range(repeats):
            res = render(scene, settings)
            times.append(_stage_seconds(res))
        results[(s, b)] = res
        rows.append(dict(S=s, B=b, seconds=statistics.median(times), exact=res.n_exact))
    exact = next(results[k] for k in results if k[0] == 1)
    for row in rows:
        row.update(compare(results[(row["S"], row["B"])], exact))
    return rows, time.perf_counter() - t0, exact


def read_study(path=STUDY_CSV):
    """The study's grid rows for the medium lights (list of dicts with S, B, seconds, errors), or None."""
    if not Path(path).exists():
        return None
    out = []
    with open(path, newline="") as fh:
        for r in csv.DictReader(fh):
            if r.get("part") == "grid" and r.get("light_size") == "medium":
                out.append(dict(S=int(r["S"]), B=int(r["B"]), seconds=float(r["seconds"]),
                                de=float(r["de2000_mean"]), rms=float(r["rms_occlusion_error"]),
                                pixels=int(r["pixels"]) if r.get("pixels") else None))
    return out or None


def _scatter(ax, rows, key, log_x=True, labels=True):
    """Time (x) against an error column (y), colour by S, marker by B.

    Points of one ``B`` are joined in order of ``S`` by a thin line.  ``labels``: True writes
    ``S=.., B=..`` beside every point, a callable ``labels(row)`` gives the text (None: no label),
    False none; labels are placed where they meet no other label or marker
    (:func:`common.place_labels`), and the log axis gets round ticks whose labels never run into each
    other (:func:`common.log_ticks`).
    """
    for b in sorted({r["B"] for r in rows}):
        line = sorted((r for r in rows if r["B"] == b), key=lambda r: r["S"])
        ax.plot([r["seconds"] for r in line], [r[key] for r in line], color="#AAAAAA", lw=1, zorder=1)
    for r in rows:
        ax.plot(r["seconds"], r[key], B_MARKERS.get(r["B"], "o"), color=S_COLOURS.get(r["S"], "#555555"), ms=10,
                mec="black", zorder=3)
    if log_x:
        ax.set_xscale("log")
        ax.margins(x=0.18, y=0.08)
    c.freeze_limits(ax)
    if log_x:
        c.log_ticks(ax, fontsize=c.RC["xtick.labelsize"])
    if labels:
        text = labels if callable(labels) else (lambda r: f"S={r['S']}, B={r['B']}")
        chosen = [(r, text(r)) for r in rows]
        chosen = [(r, t) for r, t in chosen if t]
        # every marker is avoided, labelled or not
        c.place_labels(ax, [(r["seconds"], r[key]) for r, _ in chosen], [t for _, t in chosen], marker_size=11,
                       avoid=[(r["seconds"], r[key]) for r in rows], zorder=4)
    ax.grid(alpha=0.3, which="both")


def _legend(ax, s_values, b_values):
    """A legend below ``ax``: colours for the S values, marker shapes for the B values."""
    from matplotlib.lines import Line2D

    h = [Line2D([], [], marker="o", ls="", color=S_COLOURS[s], mec="black", ms=8, label=f"S = {s}") for s in s_values]
    h += [Line2D([], [], marker=B_MARKERS[b], ls="", color="white", mec="black", ms=8, label=f"B = {b}")
          for b in b_values]
    ax.legend(handles=h, loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=9, ncol=5, framealpha=0.95)


def make_cost():
    """Step 9: live time-vs-error of (S, B) on the paper-like scene at 192 x 192, beside the full study."""
    rows, took, exact = measure()
    study = read_study()
    by = {(r["S"], r["B"]): r for r in rows}
    s_values = sorted({r["S"] for r in rows})
    b_values = sorted({r["B"] for r in rows})
    with c.rc():
        fig = c.new_figure(17.5, 7.6)
        fig.suptitle(f"Step 9 — what accuracy costs in time: measured just now on this machine with the paper's light "
                     f"buffer (paper-like scene, {SIZE} x {SIZE}, {len(rows)} settings, {took:.1f} s in all)")
        ax = fig.add_axes([0.05, 0.24, 0.26, 0.62])
        _scatter(ax, rows, "rms_occlusion_error")
        ax.set_xlabel("render time (s, median of 3, log scale)")
        ax.set_ylabel("RMS occlusion error vs exact S = 1")
        ax.set_title("occlusion error")
        _legend(ax, s_values, b_values)
        ax2 = fig.add_axes([0.37, 0.24, 0.26, 0.62])
        _scatter(ax2, rows, "de2000_mean")
        ax2.set_xlabel("render time (s, median of 3, log scale)")
        ax2.set_ylabel("mean CIEDE2000 vs exact S = 1")
        ax2.set_title("colour difference of the images")
        _legend(ax2, s_values, b_values)
        ax3 = fig.add_axes([0.7, 0.24, 0.28, 0.62])
        if study:
            _scatter(ax3, study, "de", labels=lambda r: f"S={r['S']}" if r["B"] == 64 else None)
            ax3.set_xlabel("render time (s, log scale)")
            ax3.set_ylabel("mean CIEDE2000 vs exact S = 1")
            ax3.set_title(f"the full study: 768 x 768, medium lights\n({STUDY_REPORT}; B = 1, 16, 64, 128)")
            _legend(ax3, sorted({r["S"] for r in study}), sorted({r["B"] for r in study}))
        else:
            ax3.set_axis_off()
            ax3.text(0.5, 0.5, f"docs/study/results.csv not found:\nrun `lbviz study` for the full study\n"
                               f"({STUDY_REPORT})", ha="center", va="center", fontsize=12, transform=ax3.transAxes)

    e, s8 = by[(1, 64)], by[(8, 64)]
    values = dict(size=SIZE, n=len(rows), took=took, t1=e["seconds"], t8=s8["seconds"], rms8=s8["rms_occlusion_error"],
                  de8=s8["de2000_mean"], t16=by[(16, 64)]["seconds"], rms16=by[(16, 64)]["rms_occlusion_error"],
                  tb1=by[(16, 1)]["seconds"], speedup=by[(16, 1)]["seconds"] / by[(16, 64)]["seconds"],
                  tb16=by[(1, 16)]["seconds"],
                  ex1=e["exact"], ex8=s8["exact"])
    sb = {(r["S"], r["B"]): r for r in (study or [])}
    if study and (1, 64) in sb and (8, 64) in sb:
        values["study"] = (f"The full study ({STUDY_REPORT}, 768 x 768, medium lights, B = 64) found "
                           f"{sb[(1, 64)]['seconds']:.2f} s for S = 1 and {sb[(8, 64)]['seconds']:.2f} s for S = 8 "
                           f"(mean CIEDE2000 {sb[(8, 64)]['de']:.3f}).")
    else:
        values["study"] = (f"The full study is described in {STUDY_REPORT}; its results file docs/study/results.csv "
                           "was not found, so its numbers are not shown here.")
    return c.Made(fig, values=values, data=dict(rows=rows, took=took, study=study, exact=exact))
