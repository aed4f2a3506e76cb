"""Step 8: adaptive sampling in strips and the binary searches (the paper's Figure 2).

The renderer (:func:`lightbuffer_viz.render.render`, kernel
:func:`lightbuffer_viz.engine.adaptive.adaptive_occlusion`) paints the image in strips ``S`` rows
tall.  On each strip's first and last rows (the paper's lines A and B) occlusion is computed
exactly every ``S`` pixels, and binary-searched between samples whose state (lit / penumbra /
umbra) or surface differs; where the two rows' orders of transitions differ, the middle row is
scanned too (the paper's lines C, D, E), and columns whose ends disagree are binary-searched; all
other pixels are interpolated.  :class:`~lightbuffer_viz.render.RenderResult` records which pass
computed each pixel exactly; the colours and the dimmed image come from
:func:`lightbuffer_viz.viz.sampling.pass_image` (the sampling view's own helper).

The picture shows the whole image with the exactly computed pixels coloured by pass, a zoom on a
shadow edge with the strip boundaries, and the occlusion error against the exact ``S = 1``
render.  The animation steps through ``S = 1, 2, 4, 8, 16``.
"""

import numpy as np

from lightbuffer_viz.engine.adaptive import PASS_NAMES
from lightbuffer_viz.render import RenderSettings, compare, render
from lightbuffer_viz.viz.sampling import PASS_COLOURS, pass_counts, pass_image

from . import common as c

S_STILL = 8
S_SWEEP = (1, 2, 4, 8, 16)
SIZE = 256
CROP = 56



def _render(s, size=SIZE):
    """The teaching scene (disk light) at ``size`` x ``size`` with sampling ``S = s``."""
    return render(c.teaching_scene(width=size, height=size), RenderSettings(sampling=s, lb_resolution=16))


def shadow_crop(exact, size=CROP):
    """``(row0, row1, col0, col1)`` of the ``size`` x ``size`` window with the most penumbra pixels (exact render)."""
    pen = (exact.state[0] == 1).astype(np.int64)
    ii = np.pad(pen, ((1, 0), (1, 0))).cumsum(0).cumsum(1)
    win = ii[size:, size:] - ii[:-size, size:] - ii[size:, :-size] + ii[:-size, :-size]
    r, col = np.unravel_index(int(np.argmax(win)), win.shape)
    return int(r), int(r + size), int(col), int(col + size)


def _pass_legend(ax, counts, **kw):
    """A legend of the pass colours (:data:`PASS_COLOURS`) with each pass's pixel count."""
    from matplotlib.patches import Patch

    handles = [Patch(facecolor=colour, edgecolor="#444444", label=f"{PASS_NAMES[code]}: {counts[code]:,} px")
               for code, colour in PASS_COLOURS.items()]
    handles.append(Patch(facecolor="#D9D9D9", edgecolor="#444444",
                         label=f"interpolated (or unlit, background): {counts[0]:,} px"))
    ax.legend(handles=handles, **kw)


def _strips(ax, s, crop, shade=True):
    """Outline the strips' first / last rows (every S rows: the paper's rows A and B) over a crop in pixel units."""
    from matplotlib.patches import Rectangle

    r0, r1, c0, c1 = crop
    first = ((r0 + s - 1) // s) * s
    for r in range(first, r1, s):
        ax.add_patch(Rectangle((-0.5, r - r0 - 0.5), c1 - c0, 1.0, fill=False, edgecolor="black", lw=0.9))
    if shade:
        for r in range(first, r1, 2 * s):
            ax.axhspan(r - r0 + 0.5, min(r + s, r1) - r0 - 0.5, color="black", alpha=0.05, lw=0)


def make_adaptive():
    """Step 8: which pixels the adaptive strips computed exactly (by pass), zoomed, and the error vs S = 1."""
    exact = _render(1)
    res = _render(S_STILL)
    crop = shadow_crop(exact)
    err = compare(res, exact)
    counts = pass_counts(res)
    counts_crop = pass_counts(res, crop=crop)
    shaded = int(np.count_nonzero(res.surface >= 0))
    n_exact = int(res.evaluations[0])
    diff = np.abs(res.occlusion[0] - exact.occlusion[0])
    diff[res.surface < 0] = np.nan
    r0, r1, c0, c1 = crop
    with c.rc():
        fig = c.new_figure(17.5, 7.6)
        fig.suptitle(f"Step 8 — adaptive sampling in strips of S = {S_STILL} rows (Figure 2): only the coloured "
                     f"pixels were computed exactly; the rest is interpolated")
        ax = fig.add_axes([0.02, 0.2, 0.3, 0.68])
        c.image_axes(ax, pass_image(res), f"{SIZE} x {SIZE} render, S = {S_STILL}: exact pixels by pass")
        from matplotlib.patches import Rectangle

        ax.add_patch(Rectangle((c0 - 0.5, r0 - 0.5), c1 - c0, r1 - r0, fill=False, edgecolor="black", lw=2))
        ax.text(c0, r0 - 3, "zoom", fontsize=10, va="bottom")
        _pass_legend(ax, counts, loc="upper center", bbox_to_anchor=(0.5, -0.02), fontsize=9.5, ncol=1)
        ax2 = fig.add_axes([0.35, 0.2, 0.3, 0.68])
        ax2.imshow(pass_image(res, crop=crop), interpolation="nearest")
        _strips(ax2, S_STILL, crop)
        ax2.set_title(f"zoom on a shadow edge (rows {r0}..{r1 - 1}, columns {c0}..{c1 - 1})\n"
                      f"outlined: every S = {S_STILL}-th row, the strips' first / last rows (A, B)")
        ax2.set_xlabel("column")
        ax2.set_ylabel("row")
        ax2.set_xticks(np.arange(0, c1 - c0, 8), [str(c0 + k) for k in range(0, c1 - c0, 8)])
        ax2.set_yticks(np.arange(0, r1 - r0, 8), [str(r0 + k) for k in range(0, r1 - r0, 8)])
        _pass_legend(ax2, counts_crop, loc="upper center", bbox_to_anchor=(0.5, -0.1), fontsize=9.5, ncol=2)
        ax3 = fig.add_axes([0.69, 0.2, 0.26, 0.68])
        from matplotlib import colormaps

        cm = colormaps["magma_r"].with_extremes(bad="white")
        top = 0.1
        im = ax3.imshow(diff, cmap=cm, vmin=0, vmax=top, interpolation="nearest")
        ax3.set_axis_off()
        ax3.set_title(f"|occlusion(S = {S_STILL}) - occlusion(S = 1)|\n(S = 1: exact at every pixel)")
        cb = fig.colorbar(im, ax=ax3, fraction=0.046, pad=0.02, extend="max" if np.nanmax(diff) > top else "neither")
        cb.set_label(f"occlusion error (colours end at {top:g})")
        fig.text(0.69, 0.03,
                 f"exact evaluations: {n_exact:,} of {shaded:,} shaded pixels ({100 * n_exact / shaded:.1f}%)\n"
                 f"S = 1 needs {int(exact.evaluations[0]):,}; error: RMS {err['rms_occlusion_error']:.4f}, "
                 f"max {err['max_occlusion_error']:.3f};\n"
                 f"{100 * err['state_differs_share']:.2f}% of pixels change state, mean CIEDE2000 "
                 f"{err['de2000_mean']:.3f}",
                 fontsize=10.5, va="bottom", bbox=dict(facecolor="white", edgecolor="#888888"))

    frames, sweep = [], []
    with c.rc():
        for s in S_SWEEP:
            r = exact if s == 1 else _render(s)
            e = compare(r, exact)
            ne = int(r.evaluations[0])
            sweep.append(dict(S=s, exact=ne, share=ne / shaded, rms=e["rms_occlusion_error"],
                              max=e["max_occlusion_error"]))
            ff = c.new_figure(8.6, 4.9, dpi=85)
            ff.suptitle(f"S = {s}: {ne:,} exact evaluations ({100 * ne / shaded:.1f}% of shaded pixels),\n"
                        f"RMS occlusion error vs S = 1: {e['rms_occlusion_error']:.4f}", fontsize=12)
            a1 = ff.add_axes([0.01, 0.02, 0.47, 0.8])
            c.image_axes(a1, pass_image(r))
            a2 = ff.add_axes([0.52, 0.02, 0.47, 0.8])
            a2.imshow(pass_image(r, crop=crop), interpolation="nearest")
            _strips(a2, s, crop, shade=False)
            a2.set_axis_off()
            frames.append(c.figure_rgb(ff))
    values = dict(S=S_STILL, size=SIZE, exact=n_exact, shaded=shaded, share=100 * n_exact / shaded,
                  exact1=int(exact.evaluations[0]), rms=err["rms_occlusion_error"], max=err["max_occlusion_error"],
                  states=100 * err["state_differs_share"], de=err["de2000_mean"],
                  row=counts[1], search=counts[2], bisect=counts[3], column=counts[4],
                  s16=100 * sweep[-1]["share"], rms16=sweep[-1]["rms"])
    return c.Made(fig, frames=frames, fps=1.0, values=values,
                  data=dict(result=res, exact=exact, crop=crop, counts=counts, sweep=sweep))
