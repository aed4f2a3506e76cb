"""Teaching demonstrations: the method of Fossum & Fussell (1987) explained step by step.

Eleven steps, each a picture (PNG) and, where motion helps, an animation (GIF), with a short caption
whose numbers are measured while the picture is made — every number and every shape comes from
the engine (:mod:`lightbuffer_viz`), never from a re-implementation here.  Steps 2-7 show the
paper's light buffer, so they run ``ShadowSetup(..., engine="lightbuffer")``; step 10 sets it beside
the library's default engine, the cluster hierarchy (``engine="clusters"``), and step 11 shows how that
engine walks a light at infinity (docs/design.md §14):

1. point lights give hard shadows, area lights penumbrae        (:mod:`.steps_shadows`)
2. the light coordinate system and the window (Figure 1)         (:mod:`.steps_shadows`)
3. building the light buffer: regions, depth-sorted lists        (:mod:`.steps_lightbuffer`)
4. a point's neighbourhood and its depth-dependent size (Fig. 3) (:mod:`.steps_lightbuffer`)
5. projecting a triangle from the point (Figures 4 and 5)        (:mod:`.steps_projection`)
6. a triangle crossing the point's depth plane (Figure 6)        (:mod:`.steps_projection`)
7. scan conversion into luxel bit rows, popcount                 (:mod:`.steps_scan`)
8. adaptive sampling along strips, binary search (Figure 2)      (:mod:`.steps_adaptive`)
9. what accuracy costs in time: a live measurement               (:mod:`.steps_cost`)
10. clusters: one polygon instead of thousands of triangles      (:mod:`.steps_clusters`)
11. a light at infinity: projection becomes a translation       (:mod:`.steps_distant`)

Use :func:`run_steps`: with ``out_dir`` it writes ``NN_slug.png`` (and ``NN_slug.gif``), the
filled caption ``NN_slug.txt`` and a ``README.md`` listing the steps found in ``out_dir``; without,
it shows each step in a window, one after another.  ``lbviz teach`` is the command-line front end.
"""

import time
from pathlib import Path

from . import common as _c
from .common import Step
from .steps_adaptive import make_adaptive
from .steps_clusters import make_clusters
from .steps_cost import make_cost
from .steps_distant import make_distant
from .steps_lightbuffer import make_build, make_neighbourhood
from .steps_projection import make_crossing, make_projection
from .steps_scan import make_scan
from .steps_shadows import make_frame, make_shadows

__all__ = ["STEPS", "Step", "run_steps", "step"]

STEPS = (
    Step(1, "hard_and_soft_shadows", "Point lights give hard shadows, area lights penumbrae",
         "The same scene rendered with a point light and with a disk light at the same place: the point light "
         "gives only lit and umbra pixels, the area light adds penumbrae (partly lit).",
         "The same scene rendered with a point light (left) and with a disk light of radius {radius:g} "
         "({luxels} luxels) at the same place, {dist:.1f} units from the scene. Under the point light every "
         "shaded pixel is either lit or in umbra ({pen_h:.1f}% penumbra, {umb_h:.1f}% umbra); under the disk "
         "light {pen_s:.1f}% of the shaded pixels are in penumbra (partly lit) and the umbra shrinks to "
         "{umb_s:.1f}%. Along the dashed row the occlusion jumps straight from 0 to 1 for the point light but "
         "ramps through {pen_px} penumbra pixels for the disk; the animation grows the radius from 0 to {rmax:g}.",
         make_shadows, animated=True),
    Step(2, "light_coordinates", "The light coordinate system and the window (Figure 1)",
         "The light's plane with its axes u, v and the depth axis w; a point's light coordinates (a, b, d) and "
         "its screen position (a/d, b/d); the window holding every vertex.",
         "Left, in 3-D: the light's plane with its axes u and v and the depth axis w (the light vector); a point "
         "x has light coordinates a = (x-c)·u, b = (x-c)·v and depth d = (x-c)·w, its distance from the light's "
         "plane. The marked plate vertex has (a, b, d) = ({a:.2f}, {b:.2f}, {d:.2f}), so the light sees it at "
         "screen position (a/d, b/d) = ({sx:.3f}, {sy:.3f}). Right: all {n_tri} triangles projected that way; "
         "the window, the smallest rectangle holding every vertex, spans x {x0:.3f} to {x1:.3f} and y {y0:.3f} "
         "to {y1:.3f} (drawn in 3-D at the depth of the nearest vertex, d = {depth:.2f}); the animation circles "
         "the 3-D view.",
         make_frame, animated=True),
    Step(3, "light_buffer", "Building the light buffer: lb-regions and depth-sorted lists",
         "The window cut into lb-regions, the number of triangles each lists, one region's pyramid in 3-D and "
         "its list in depth order.",
         "The window is cut into {B} x {B} lb-regions and every triangle is listed in each region its "
         "projection from the light's centre touches: the {n_tri} triangles make {entries} list entries "
         "({mean:.1f} per region on average, at most {longest}; {empty} regions are empty). Region ({ix}, {iy}), "
         "outlined, lists {n_list} triangles ({meshes}); in 3-D it is a pyramid from the light's centre. Its "
         "list is sorted by depth, keys from {key0:.2f} to {key1:.2f}, so a walk can stop at the depth of the "
         "point being shaded.",
         make_build),
    Step(4, "neighbourhood", "A point's neighbourhood and why its size depends on depths (Figure 3)",
         "Only lb-regions near the point's screen position can hold its occluders; the bound h (1/d_h - 1/d_p) "
         "grows with the gap between the nearest caster depth and the point's depth.",
         "Everything that can hide part of the light from a point p lies in the cone between p and the light; "
         "seen from the light's centre, that cone covers s(p) ± h (1/d - 1/d_p) of the screen at depth d "
         "(h: the light's half-extent), widest at the nearest caster depth d_h. For this ground point "
         "(d_p = {dp:.2f}, d_h = {d_h:.2f}, h = {h:.2f}) the bound is ±{ex:.4f} screen units = {rx:.2f} region "
         "widths of the {B} x {B} buffer: the engine walks {walked} regions and examines {cand} of the {n_tri} "
         "triangles, of which {cover} hid luxels (occlusion {occ:.2f}). The animation raises the point toward "
         "the occluders and the neighbourhood shrinks.",
         make_neighbourhood, animated=True),
    Step(5, "projection", "Projecting a triangle from the point onto the light (Figures 4 and 5)",
         "An occluding triangle projected from the point onto the light's plane, and the non-linearity of that "
         "projection along an edge.",
         "Each vertex t of an occluding triangle is projected from the point p onto the light's plane: "
         "q = p + (t - p) d_p / (d_p - d_t); here the {mesh} triangle's vertex t0 (depth {d0:.2f}), seen from "
         "p (depth {dp:.2f}), lands at ({qx:.2f}, {qy:.2f}), and {vis} of the {n_lux} luxels stay visible "
         "(occlusion {occ:.2f}). The projection is not linear along an edge (Figure 5): the edge's midpoint in "
         "3-D lands at t' = {tmid:.3f} of its image, as the paper's t' = d2 t / (d1 + (d2 - d1) t) predicts "
         "({tpaper:.3f}, with d1 = {d1:.2f}, d2 = {d2:.2f}). The animation moves p across the penumbra "
         "(occlusion {occ_min:.2f} to {occ_max:.2f}).",
         make_projection, animated=True),
    Step(6, "crossing_depth_plane", "A triangle crossing the point's depth plane (Figure 6)",
         "A vertex deeper than the point makes the naive projection flip or go to infinity; clipping in "
         "homogeneous coordinates gives a bounded polygon.",
         "Vertex C of this triangle lies deeper than the point p (d_C = {dc:.2f}, d_p = {dp:.2f}), so "
         "W = d_p - d_C = {wc:.2f} is negative and dividing by it throws C's image to the wrong side of p, to "
         "({ncx:.1f}, {ncy:.1f}); as C sinks through p's depth plane the naive image runs off to infinity and "
         "comes back flipped. The engine clips the triangle against W ≥ 0 and the light's rectangle before "
         "dividing: a polygon of {n_poly} finite vertices (|x|, |y| ≤ {pmax:.3f}); over the animation's {n_sweep} "
         "depths of C the clipped polygon's |x| never exceeds {sweep_pmax:.3f}, while the naive image of C reaches "
         "|x| = {naive_max:.0f}. It hides {hidden} luxels, "
         "the same {hidden_ref} that brute-force ray tests find ({agree} of {n_lux} luxels agree).",
         make_crossing, animated=True),
    Step(7, "scan_conversion", "Scan conversion into luxel bit rows, and counting",
         "Each projected polygon becomes one bit mask per luxel row, ANDed out of the light's bits; popcount "
         "counts the visible luxels, checked against brute force.",
         "The light is a {gx} x {gy} bitmap of {n_lux} luxels, one 64-bit word per row. Each polygon projected "
         "from the point ({names}) is intersected with every row's centre line, and the span becomes a bit mask "
         "that is ANDed out of the row (visible &= ~mask). Counting the remaining bits (popcount) gives {vis} "
         "visible luxels, a visible fraction of {frac:.3f} (occlusion {occ:.3f}); brute-force rays against all "
         "{n_tri} triangles find {ref} visible and differ on {differ} luxels. The animation scans the rows one "
         "by one.",
         make_scan, animated=True),
    Step(8, "adaptive_sampling", "Adaptive sampling along strips and the binary search (Figure 2)",
         "Which pixels the adaptive strips computed exactly, by pass, and the error of the interpolated image "
         "against the exact one.",
         "A {size} x {size} render in strips S = {S} rows tall: occlusion is computed exactly every S pixels on "
         "each strip's first and last rows ({row:,} row samples), binary-searched between samples whose state "
         "differs ({search:,}), on the middle rows of strips whose two rows disagree ({bisect:,}) and down columns "
         "whose ends disagree ({column:,}); everything else is interpolated. That is {exact:,} exact evaluations "
         "for {shaded:,} shaded pixels ({share:.1f}%) instead of {exact1:,} for S = 1, for an RMS occlusion "
         "error of {rms:.4f} (max {max:.2f}, mean CIEDE2000 {de:.3f}). The animation steps S through 1, 2, 4, "
         "8 and 16 (S = 16: {s16:.1f}% exact, RMS error {rms16:.4f}).",
         make_adaptive, animated=True),
    Step(9, "cost", "What accuracy costs in time",
         "A live measurement of render time against error for a few strip heights S and light-buffer "
         "resolutions B (the paper's light buffer), beside the full study (docs/study/report.md).",
         "Measured live on this machine with the paper's light buffer: the paper-like scene at {size} x {size}, "
         "each setting the median of 3 renders after a warm-up ({n} settings, {took:.1f} s in all). The exact "
         "image (S = 1, B = 64) took "
         "{t1:.3f} s; S = 8 took {t8:.3f} s with RMS occlusion error {rms8:.4f} (mean CIEDE2000 {de8:.3f}) and "
         "S = 16 {t16:.3f} s (RMS {rms16:.4f}); with no light buffer to speak of (B = 1, S = 16) it took "
         "{tb1:.3f} s, and B never changes the image. {study}",
         make_cost),
    Step(10, "clusters", "Clusters: one polygon instead of thousands of triangles",
         "A finely tessellated sphere seen from one penumbra point: the light buffer projects thousands of "
         "triangles one by one, the cluster hierarchy fills a few clusters as one polygon each (their boundary, "
         "by its winding number) and projects only the leaf triangles near the silhouette; the same luxels stay "
         "visible.",
         "Over a sphere of {n_sphere:,} triangles (a disk light of radius {radius:g}, {n_lux} luxels), the light "
         "buffer examines {lb_cand:,} candidate triangles for one penumbra point and projects {lb_scan:,} of them "
         "one by one (left). The cluster hierarchy visits {nodes} nodes and fills {clusters} clusters of "
         "{in_clusters:,} triangles as one polygon each, their {edges} boundary edges projected from the point and "
         "filled by the nonzero winding rule, and projects only {leaf_scan} leaf triangles near the silhouette "
         "(middle; right: the sphere's triangles coloured by the cluster that filled them). Both leave the same "
         "{vis} of {n_lux} luxels visible, as brute-force rays against all {n_tri:,} triangles do. Over {n_pts} "
         "penumbra points, after a warm-up, the light buffer took {t_lb:,.0f} µs per point and the hierarchy "
         "{t_cl:,.0f} µs ({speedup:.0f}x faster; wall time on {threads} Numba threads), with the same visible "
         "luxels at {agree} of the {n_pts} points.",
         make_clusters),
    Step(11, "distant_light", "A light at infinity: projection becomes a translation",
         "One point under a distant light: its cone of rays reaches the frame's plane d = 0, beyond every caster, "
         "on a finite light of its own, the sun's disk scaled by the point's depth and moved under it, which the "
         "cluster walk handles as it handles the finite disk beside it.",
         "A distant light {angle:g}° across ({n_lux} luxels, about the angle the disk light subtends from the "
         "ground) shines from the disk's direction; its luxels are directions of tangent coordinates τ, and the "
         "ray from p along τ reaches the frame's plane d = 0, beyond every caster, at (a_p, b_p) + d_p τ. For p at "
         "(a_p, b_p, d_p) = ({ap:.2f}, {bp:.2f}, {dp:.2f}) that is a finite disk of radius d_p tan α = {rp:.3f} "
         "centred at ({ap:.2f}, {bp:.2f}), and for a point q on the box (d_q = {dq:.2f}) the same disk scaled to "
         "{rq:.3f} and moved to ({aq:.2f}, {bq:.2f}). The engine walks that virtual light as it walks a finite "
         "one: for p it visited {nodes} nodes, filled {filled} and examined {leaf} leaf triangles, "
         "leaving {vis} of {n_lux} luxels visible (occlusion {occ:.3f}), as rays with no far end find ({ref}). "
         "Divided by d_p and moved by (-a_p, -b_p) its picture is the sun's disk in tangent coordinates, where "
         "the image of a vertex t is the translation (a_t - a_p, b_t - b_p) / (d_p - d_t) in place of the disk "
         "light's central projection (under the disk p sees {vis_f} of {n_lux_f} luxels).",
         make_distant),
)


def step(number):
    """The :class:`Step` with this number (1..11); an unknown number is a clear LbvizError (a ValueError)."""
    from lightbuffer_viz.errors import LbvizError

    for s in STEPS:
        if s.number == int(number):
            return s
    raise LbvizError(f"teach: step {number} does not exist; the steps are 1..{len(STEPS)}")


def _chosen(steps):
    """The :class:`Step` objects for ``steps`` (None: all; one number or an iterable of numbers)."""
    if steps is None:
        return list(STEPS)
    if isinstance(steps, (int, str)):
        steps = [steps]
    return [step(n) for n in steps]


def run_steps(steps=None, out_dir=None, progress=None):
    """Make the teaching steps: write them to ``out_dir``, or show them one after another.

    Parameters
    ----------
    steps : iterable of int, optional
        Step numbers (1..11) in the order to make them; None makes all.
    out_dir : path-like, optional
        Folder for ``NN_slug.png``, ``NN_slug.gif`` (animated steps), ``NN_slug.txt`` (the filled
        caption) and ``README.md`` (every step found in the folder: title, caption, pictures).
        All files are written atomically.  None shows each step in a window instead
        (matplotlib, then PyVista for the 3-D steps), which needs a display.
    progress : callable, optional
        Receives one line per step.

    Returns
    -------
    list of pathlib.Path
        The files written (empty when showing).
    """
    chosen = _chosen(steps)
    out = None if out_dir is None else Path(out_dir)
    written = []
    for s in chosen:
        t0 = time.perf_counter()
        made = s.make()
        s.made = made
        if out is None:
            _show(s, made)
            files = []
        else:
            files = [_c.write_png(made.figure, out / f"{s.stem}.png")]
            if made.frames:
                files.append(_c.write_gif(made.frames, out / f"{s.stem}.gif", made.fps))
            files.append(_write_text(out / f"{s.stem}.txt", s.caption + "\n"))
            written += files
        if progress is not None:
            what = ", ".join(p.name for p in files) if files else "shown"
            progress(f"step {s.number}/{len(STEPS)} {s.title}: {what} ({time.perf_counter() - t0:.1f} s)")
    if out is not None:
        written.append(write_readme(out))
    return written


def _write_text(path, text):
    """Write ``text`` to ``path`` atomically."""
    from lightbuffer_viz.io import atomic_path

    with atomic_path(path) as tmp:
        Path(tmp).write_text(text, encoding="utf-8")
    return Path(path)


def write_readme(out_dir):
    """Write ``out_dir/README.md``: every step whose picture is in ``out_dir``, with title, caption, links.

    The caption is the one filled by this process's run of the step, else the one saved beside the
    picture (``NN_slug.txt``), else the step's summary.
    """
    out = Path(out_dir)
    lines = ["# Soft shadows from area lights, step by step", "",
             "Teaching demonstrations of the light-buffer method of Fossum & Fussell, *Generating Soft Shadows "
             "Efficiently* (1987), made with `lightbuffer_viz` (`lbviz teach`). Every number and shape in the "
             "pictures comes from the engine itself.", ""]
    for s in STEPS:
        png = out / f"{s.stem}.png"
        if not png.exists():
            continue
        saved = out / f"{s.stem}.txt"
        caption = s.caption if s.made is not None else (
            saved.read_text(encoding="utf-8").strip() if saved.exists() else s.summary)
        lines += [f"## {s.number}. {s.title}", "", caption, "", f"![{s.title}]({png.name})", ""]
        gif = out / f"{s.stem}.gif"
        if gif.exists():
            lines += [f"Animation ([{gif.name}]({gif.name})):", "", f"![{s.title}: animation]({gif.name})", ""]
    return _write_text(out / "README.md", "\n".join(lines))


def _show(s, made):
    """Show a made step in windows: its picture (and its animation, playing) with matplotlib, then its
    3-D scene (PyVista, to turn around) if it has one; the caption is printed and titles the window."""
    import matplotlib.pyplot as plt

    print(f"\nStep {s.number}: {s.title}\n{s.caption}\n")
    keep = []
    for kind, images in (("picture", [_c.figure_rgb(made.figure)]), ("animation", made.frames or [])):
        if not images:
            continue
        h, w = images[0].shape[:2]
        dpi = made.figure.dpi
        fig = plt.figure(figsize=(w / dpi, h / dpi), dpi=dpi)
        fig.canvas.manager.set_window_title(f"lbviz teach — step {s.number} ({kind}): {s.title}")
        ax = fig.add_axes([0, 0, 1, 1])
        shown = ax.imshow(images[0])
        ax.set_axis_off()
        if len(images) > 1:
            from matplotlib.animation import FuncAnimation

            keep.append(FuncAnimation(fig, lambda k, _im=shown, _f=images: _im.set_data(_f[k]) or (_im,),
                                      frames=len(images), interval=1000 / max(1, made.fps)))
    plt.show()
    if made.scene3d is not None:
        made.scene3d().show()
