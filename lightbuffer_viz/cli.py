"""The ``lbviz`` command.

Every ``SCENE.toml`` may also be a shipped scene's name (``lbviz render paper_like``; the names are
:func:`lightbuffer_viz.examples.scene_names`).

``lbviz field SCENE.toml -o out/field.vtp``
    Occlusion and state of every light at the vertices of the receiving
    meshes: a ``.vtp`` (point arrays ``occlusion_<k>``, ``state_<k>``), a PNG
    heatmap beside it, and the timings.
``lbviz render SCENE.toml -o out/render.png [--sampling S] [--lb B] [--luxels G] [--supersample K]``
    A soft-shadow image by adaptive interpolation, the per-pixel occlusion,
    state and sampling passes (``.npz``), a timing breakdown and, with
    ``--compare-exact``, the error against the exact image.
``lbviz plan SCENE.toml [--json]``
    The effects plan: per light and mesh, which stages run and why, and the estimated work.
``lbviz view SCENE.toml --view classification|heatmap|lightbuffer|luxels|sampling|render|wireframe|anaglyph|terminator [-o out/view.png]``
    Any view, exported headless with ``-o`` or in an interactive window.
``lbviz gui [SCENE.toml | MESH.stl|.ply|.obj|.vtp|.vtk] [--view V] [--no-ground]``
    The desktop analysis window (``apps/gui``): controls, every view in a
    tab, probe a point by right-clicking it, export views and fields; a mesh file becomes a scene.
``lbviz teach [STEP ...] [-o out/teach/]``
    The teaching demonstrations (``apps/teaching``): each step a picture
    (and an animation where motion helps) with its caption; without ``-o``,
    each step in an interactive window.
``lbviz bench occlusion [--scene S ...]``
    Brute force, the cluster hierarchy, the light buffer at B = 1, 16, 64,
    128, and Embree (when installed) on the same points and luxels, for
    every light of each scene.
``lbviz bench scale [--family F ...] [--tier 20k|300k|1.3M|5M ...]``
    The same on meshes of 2e4 to 1.3e6 triangles (sphere, city, terrain,
    PyVista's nut): build, query, memory, growth exponents, point lights.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING

from . import config, examples
from .cluster import SCHEDULER_HELP
from .errors import LbvizError

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence


def _number(kind: type, low: float | None = None, strict: bool = True, high: float | None = None
            ) -> Callable[[str], int | float]:
    """An argparse type: a finite ``kind`` (int or float) above ``low`` (``strict``: > low, else >= low).

    Parameters
    ----------
    kind : type
        ``int`` or ``float``.
    low : int or float, optional
        The lower bound (None: none).
    strict : bool, default True
        The bound is exclusive (``> low``), else inclusive (``>= low``).
    high : int or float, optional
        The upper bound, inclusive (None: none).

    Returns
    -------
    callable
        ``parse(text) -> kind``, named after ``kind`` (argparse names the type in its messages).
    """
    def parse(text: str) -> int | float:
        """Parse one option value: a finite ``kind`` within the bounds given to :func:`_number`.

        Parameters
        ----------
        text : str
            The option's text on the command line.

        Returns
        -------
        int or float
            The value, of type ``kind``.

        Raises
        ------
        argparse.ArgumentTypeError
            When ``text`` is not a ``kind``, not finite, or out of bounds (argparse reports it, naming
            the option).
        """
        try:
            x = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {'an integer' if kind is int else 'a number'}, "
                                             f"got {text!r}") from None
        bound = "" if low is None else (f" > {low}" if strict else f" >= {low}")
        if kind is float and not math.isfinite(x):
            raise argparse.ArgumentTypeError(f"expected a finite number{bound}, got {text!r}")
        if low is not None and (x <= low if strict else x < low) or high is not None and x > high:
            allowed = f"{bound.strip()}" + (f" and <= {high}" if high is not None else "")
            raise argparse.ArgumentTypeError(f"must be {allowed}, got {text!r}")
        return x
    parse.__name__ = kind.__name__  # argparse names the type in its messages
    return parse


#: the option types used more than once
B_TYPE = _number(int, 1, False, config.MAX_LB_RESOLUTION)  # light-buffer regions per side
AT_LEAST_1 = _number(int, 1, False)
INDEX = _number(int, 0, False)
SUPERSAMPLE = _number(int, 1, False, 8)


def check_output(path: str | os.PathLike | None, option: str, suffixes: Sequence[str] | None = None,
                 folder: bool = False) -> None:
    """Refuse an output path that cannot be written, before any work: named by its option.

    The path's folders need not exist yet: the nearest existing one must be writable (tried with a real
    write, right for root, read-only mounts and pseudo file systems too).

    Parameters
    ----------
    path : str or os.PathLike or None
        The output (None: nothing to check).
    option : str
        The option that gave it (``"--output"``), named in the error.
    suffixes : sequence of str, optional
        The allowed file suffixes (``(".png",)``).
    folder : bool, default False
        The path is a directory to write into.

    Raises
    ------
    LbvizError
        When the suffix is not allowed, a file stands where a directory should (or the reverse), or the
        folder cannot be written.
    """
    if path is None:
        return
    p = Path(path)
    if suffixes and p.suffix.lower() not in suffixes:
        raise LbvizError(f"{option} {path}: the output must be a {' or '.join(suffixes)} file")
    if p.exists() and p.is_dir() != folder:
        raise LbvizError(f"{option} {path}: is {'a file' if folder else 'a directory'}; give a "
                         f"{'directory' if folder else 'file name'}")
    parent = p if folder else p.parent
    while not parent.exists():  # the folders that will be made: the nearest existing one must be writable
        parent = parent.parent
    if not parent.is_dir():
        raise LbvizError(f"{option} {path}: {parent} is a file, not a directory")
    try:  # a real write, not os.access: right for root, read-only mounts and pseudo file systems too
        fd, probe = tempfile.mkstemp(prefix=".lbviz-probe-", dir=parent)
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise LbvizError(f"{option} {path}: cannot write in {parent} ({e.strerror or e})") from None



#: what a scene argument may be: a file, or a shipped scene's name (lightbuffer_viz.examples)
SCENE_HELP = ("scene file (.toml), or a shipped scene's name: " + ", ".join(examples.scene_names(include_hard=False))
              + " (and the hard cases under data/hard)")


def _progress(total, desc, size=None, force=False, unit="pt"):
    """A tqdm bar on stderr for ``total`` points (None: open-ended, as refinement is), shown only for work
    of at least 200,000 points (``size``, default ``total``), or always with ``force`` (a run on a cluster)."""
    from tqdm import tqdm

    size = total if size is None else size
    return tqdm(total=total, desc=desc, unit=unit, unit_scale=unit == "pt", leave=False,
                disable=not force and (size or 0) < 200_000, file=sys.stderr)


def _scheduler(spec):
    """``--scheduler``'s Dask session (:func:`lightbuffer_viz.cluster.scheduler`), or nothing without it."""
    import contextlib

    if not spec:
        return contextlib.nullcontext()
    from .cluster import scheduler

    return scheduler(spec)


def cmd_field(args: argparse.Namespace) -> int:
    """``lbviz field``: occlusion fields on the receiving meshes' vertices, a ``.vtp`` and a PNG heatmap.

    Refined along the shadows (:func:`lightbuffer_viz.fields.scene_field`), or with ``--uniform``
    subdivided uniformly (default edge: ``config.FIELD_UNIFORM_EDGE`` of the meshes' diagonal); the field
    and its heatmap are replaced together or not at all.  Prints the timings and, per light, the shares of
    the area lit, in penumbra and in umbra.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``lbviz field`` (:func:`build_parser`): ``scene``, ``output``, ``png``,
        ``no_png``, ``lb``, ``uniform``, ``max_edge``, ``min_edge``, ``tolerance``, ``terminator``,
        ``offset``, ``scheduler`` (``local:N`` or an address: the same field computed on a Dask cluster,
        :mod:`lightbuffer_viz.cluster`).

    Returns
    -------
    int
        The exit status, 0.

    Raises
    ------
    LbvizError
        For an output that cannot be written, an invalid scene or setting, or a field too large for
        memory (:func:`main` prints it and exits with status 2).
    """
    from .api import warmup
    from .fields import require_memory, scene_field, state_area_shares, uniform_edge, vertex_areas
    from .io import atomic_paths
    from .scene.loader import load_scene

    out = Path(args.output)
    check_output(out, "--output", (".vtp",))
    png = Path(args.png) if args.png else out.with_suffix(".png")
    if not args.no_png:
        check_output(png, "--png", (".png",))
    scene = load_scene(args.scene)
    refine = not args.uniform
    max_edge = args.max_edge
    if not refine and max_edge is None:
        max_edge = uniform_edge(scene)
    require_memory(scene, max_edge, refine)  # before anything is compiled or allocated (refined: its start)
    t_compile = warmup(engines=("clusters",), reference=False)  # what a field computes
    t0 = time.perf_counter()
    from .fields import receiver_count

    n_start = receiver_count(scene, max_edge if not refine else None) * len(scene.lights)
    with _scheduler(args.scheduler):  # --scheduler: the points' chunks on a Dask cluster, the same field
        bar = _progress(None if refine else n_start, "occlusion", n_start, force=bool(args.scheduler))
        field, timings = scene_field(scene, args.lb, max_edge, args.offset, progress=bar.update, refine=refine,
                                     min_edge=args.min_edge, tolerance=args.tolerance, terminator=args.terminator)
        bar.close()
    t_field = time.perf_counter() - t0
    t1 = time.perf_counter()
    # the field and its heatmap are replaced together or not at all
    with atomic_paths(out, *([] if args.no_png else [png])) as tmps:
        field.save(tmps[0])
        if not args.no_png:
            from .viz.heatmap import heatmap_plotter

            plotter = heatmap_plotter(scene, field)
            plotter.screenshot(str(tmps[1]))
            plotter.close()
    t_png = time.perf_counter() - t1
    import numpy as np

    fd = field.field_data
    how = (f"refined along the shadows from {int(fd['start_vertices'][0]):,} in {int(fd['refine_passes'][0])} "
           f"passes (tolerance {float(fd['tolerance'][0]):g}), terminator {fd['terminator'][0]}" if refine else
           f"uniform, edges <= {min(np.atleast_1d(max_edge)):.4g}, terminator {fd['terminator'][0]}")
    print(f"scene {scene.name!r}: {field.n_points:,} receiver vertices, {how}; {len(scene.lights)} light(s), "
          f"{scene.n_triangles:,} triangles, engine clusters")
    if refine and fd["refine_stopped"][0] != "no":
        print(f"  warning: refinement stopped early: {fd['refine_stopped'][0]}", file=sys.stderr)
    print(f"  JIT compile / cache load      {t_compile:8.3f} s")
    w = vertex_areas(field)
    w = w / w.sum() if w.sum() > 0 else w
    for k, light in enumerate(scene.lights):
        occ = np.asarray(field.point_data[f"occlusion_{k}"])
        lit, pen, umb = state_area_shares(field, k)
        print(f"  light {k} {light.name!r:<14} build {timings[f'light_{k}_build_s']:.3f} s, occlusion "
              f"{timings[f'light_{k}_occlusion_s']:.3f} s, {timings[f'light_{k}_mean_candidates']:.1f} leaf triangles"
              f"/point; of the area lit {100 * lit:.1f}% penumbra {100 * pen:.1f}% umbra "
              f"{100 * umb:.1f}%, mean occlusion {np.dot(w, occ):.3f}"
              + (f", min edge {float(np.min(fd[f'min_edge_{k}'])):.3g}" if refine else ""))
    if refine:
        print(f"  refinement (geometry)         {timings['refine_s']:8.3f} s")
    print(f"  field total                   {t_field:8.3f} s")
    print(f"  heatmap render                {t_png:8.3f} s")
    print(f"wrote {out}" + ("" if args.no_png else f" and {png}"))
    return 0


def cmd_render(args: argparse.Namespace) -> int:
    """``lbviz render``: a soft-shadow image, its per-pixel arrays (``.npz``) and a timing breakdown.

    With ``--compare-exact`` the scene is also rendered exactly (``S = 1``) and the error printed
    (:func:`lightbuffer_viz.render.compare`).  The PNG and the ``.npz`` are replaced together or not at all.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``lbviz render`` (:func:`build_parser`): ``scene``, ``output``,
        ``sampling``, ``lb``, ``engine``, ``terminator``, ``luxels``, ``supersample``, ``exact``,
        ``compare_exact``, ``scheduler`` (``local:N`` or an address: the same image, its bands of rows
        computed on a Dask cluster).

    Returns
    -------
    int
        The exit status, 0.

    Raises
    ------
    LbvizError
        For an output that cannot be written, an invalid scene or setting, or a render too large for
        memory.
    """
    import imageio.v3 as iio

    from .io import atomic_paths, write_npz
    from .render import RenderSettings, compare, pass_counts, render, seconds_after_jit
    from .scene.loader import load_scene

    out = Path(args.output)
    check_output(out, "--output", (".png",))
    check_output(out.with_suffix(".npz"), "--output (its .npz)")
    scene = load_scene(args.scene)
    settings = RenderSettings(sampling=1 if args.exact else args.sampling, lb_resolution=args.lb,
                              luxels=args.luxels, supersample=args.supersample,
                              engine=args.engine, terminator=args.terminator).validated(args.scene)
    log = (lambda line: print("  " + line, file=sys.stderr))
    with _scheduler(args.scheduler) as session:  # --scheduler: the bands of rows on a Dask cluster, the same image
        bar = _progress(100, "render", force=session is not None, unit="%")
        res = render(scene, settings, log=log, progress=lambda f, stage: bar.update(round(100 * f) - bar.n))
        bar.close()
        exact = render(scene, dataclasses.replace(settings, sampling=1)) if args.compare_exact else None
    h, w = res.image.shape[:2]
    with atomic_paths(out, out.with_suffix(".npz")) as (tmp_png, tmp_npz):  # replaced together or not at all
        iio.imwrite(tmp_png, res.image, extension=".png")
        write_npz(tmp_npz, **res.arrays())
    shaded = int((res.surface >= 0).sum())
    print(f"scene {scene.name!r}: {w} x {h} pixels (supersample {settings.supersample}), {len(scene.lights)} "
          f"light(s), sampling S = {settings.sampling}, engine {settings.engine}"
          + (f", B = {settings.lb_resolution}" if settings.engine == "lightbuffer" else ""))
    print("timing (s):")
    for stage, sec in res.timings.items():
        print(f"  {stage:<24} {sec:8.3f}")
    total = seconds_after_jit(res.timings)
    print(f"  {'total (after JIT)':<24} {total:8.3f}")
    print(f"exact occlusion evaluations: {res.n_exact:,} for {len(scene.lights)} light(s) over {shaded:,} "
          f"pixels with a surface ({100 * res.n_exact / max(1, shaded * len(scene.lights)):.1f}%)")
    for k, counts in enumerate(pass_counts(res)):
        print(f"  light {k}: " + ", ".join(f"{name} {n:,}" for name, n in counts.items()))
    if args.compare_exact:
        m = compare(res, exact)
        print("error against the exact render (S = 1):")
        print(f"  occlusion error: max {m['max_occlusion_error']:.4f}, RMS {m['rms_occlusion_error']:.5f}")
        print(f"  pixels whose state differs: {100 * m['state_differs_share']:.3f}%   lit<->umbra swaps: "
              f"{m['lit_umbra_swaps']}")
        print(f"  CIEDE2000: mean {m['de2000_mean']:.3f}, 95th percentile {m['de2000_p95']:.3f}, "
              f"max {m['de2000_max']:.2f}")
        t_exact = seconds_after_jit(exact.timings)
        print(f"  exact render took {t_exact:.3f} s ({t_exact / max(total, 1e-9):.1f}x this one)")
    print(f"wrote {out} and {out.with_suffix('.npz')}")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    """``lbviz sweep``: one light at many positions or sizes; per-vertex occlusion for each and the mean, a ``.vtp``
    and a PNG.

    The steps are an orbit about the vertical through the point the light aims at (``--orbit STEPS``,
    ``--degrees``), a file of centres (``--path``) or the light where it is at several sizes (``--sizes``); :func:`lightbuffer_viz.sweep.sweep_field` computes them
    (on threads, or with ``--scheduler`` on a Dask cluster: the same output).  ``DIR/sweep.vtp`` and
    ``DIR/sweep.png`` (the mean occlusion) are replaced together or not at all.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``lbviz sweep`` (:func:`build_parser`): ``scene``, ``light``, ``orbit``,
        ``degrees``, ``path``, ``sizes``, ``output``, ``max_edge``, ``lb``, ``terminator``, ``no_png``, ``scheduler``.

    Returns
    -------
    int
        The exit status, 0.

    Raises
    ------
    LbvizError
        For an output that cannot be written, an invalid scene, path or setting.
    """
    import numpy as np

    from .io import atomic_paths
    from .scene.loader import load_scene
    from .sweep import orbit_centers, path_centers, size_steps, sweep_field

    out_dir = Path(args.output)
    vtp, png = out_dir / "sweep.vtp", out_dir / "sweep.png"
    check_output(vtp, "--output (its sweep.vtp)")
    scene = load_scene(args.scene)
    light = scene.light(args.light)
    scales = None
    if args.sizes:
        centers, scales = size_steps(light, args.sizes)
        steps = f"{len(centers)} sizes (x {', '.join(f'{f:g}' for f in scales)})"
    else:
        centers = path_centers(args.path) if args.path else orbit_centers(light, args.orbit, args.degrees)
        steps = f"{len(centers)} positions"
    t0 = time.perf_counter()
    with _scheduler(args.scheduler) as session:  # --scheduler: the points' chunks on a Dask cluster, the same sweep
        bar = _progress(None, "sweep", force=session is not None)
        field, swept = sweep_field(scene, centers, args.light, args.max_edge, args.lb, args.terminator, bar.update,
                                   scales=scales)
        bar.close()
    t_sweep = time.perf_counter() - t0
    with atomic_paths(vtp, *([] if args.no_png else [png])) as tmps:
        field.save(tmps[0])
        if not args.no_png:
            from .viz.heatmap import heatmap_plotter

            plotter = heatmap_plotter(swept, field, combined=True,
                                      title=f"{scene.name}: light {light.name!r} at {steps}, "
                                            "mean occlusion over the sweep")
            plotter.screenshot(str(tmps[1]))
            plotter.close()
    mean = np.asarray(field.point_data["mean_occlusion"])
    print(f"scene {scene.name!r}: light {light.name!r} at {steps}, {field.n_points:,} receiver "
          f"vertices; sweep {t_sweep:.3f} s; mean occlusion over the vertices {float(mean.mean()):.3f}, "
          f"never lit {100 * float((mean >= 1).mean()):.1f}%, always lit {100 * float((mean <= 0).mean()):.1f}%")
    print(f"wrote {vtp}" + ("" if args.no_png else f" and {png}"))
    return 0


def cmd_sun(args: argparse.Namespace) -> int:
    """``lbviz sun``: hours of direct sun at every receiver vertex from a finite sun and a point sun, over a time
    range at a site (:func:`lightbuffer_viz.sun.sun_study`).

    The site comes from ``--lat``, ``--lon``, ``--tz`` or else the scene's ``[site]`` table; the scene's own
    lights are ignored.  Writes, replaced together or not at all: the ``.vtp`` (``sun_hours``,
    ``sun_hours_point``, ``sun_hours_difference``, with ``--irradiance`` ``direct_irradiation_kwh_m2``), a CSV of
    the vertices and one of the steps beside it, the three-panel heatmap PNG and the sun-path plot.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``lbviz sun`` (:func:`build_parser`).

    Returns
    -------
    int
        The exit status, 0.

    Raises
    ------
    LbvizError
        For an output that cannot be written, a missing or invalid site, time range or setting.
    """
    import numpy as np

    from .io import atomic_paths
    from .errors import SceneError
    from .scene.loader import load_scene
    from .sun import Site, SunSettings, parse_step, sun_path, sun_study

    vtp = Path(args.output)
    check_output(vtp, "--output", (".vtp",))
    stem = vtp.with_suffix("")
    csv, steps_csv = stem.with_suffix(".csv"), Path(f"{stem}_steps.csv")
    png, path_png = stem.with_suffix(".png"), Path(f"{stem}_path.png")
    scene = load_scene(args.scene)
    given = {k: v for k, v in (("latitude", args.lat), ("longitude", args.lon), ("timezone", args.tz))
             if v is not None}
    option = {"latitude": "--lat", "longitude": "--lon", "timezone": "--tz", "start": "--start", "end": "--end",
              "step": "--step", "luxels": "--luxels", "angular_diameter": "--angular-diameter"}
    parse_step(args.step, "lbviz sun", "--step")
    try:  # a bad value given as an option is named as that option, not as the scene file's field
        if scene.site is not None:
            site = dataclasses.replace(scene.site, **given)
        elif {"latitude", "longitude"} <= set(given):
            site = Site(source=scene.source, **given)
        else:
            raise LbvizError(f"{scene.source}: site: the scene has no [site] table; give --lat and --lon (and --tz)")
        settings = SunSettings(args.luxels, "grid", args.limb_darkening, args.irradiance, args.angular_diameter)
        end = args.end or str(args.start)[:10]
        n_steps = len(sun_path(site, args.start, end, args.step).times)
    except SceneError as e:
        key = e.field.removeprefix("site.").removeprefix("sun.")
        if key in option and (key in given or key in ("start", "end", "step", "luxels", "angular_diameter")):
            raise SceneError("lbviz sun", option[key], e.problem) from None
        raise
    with _scheduler(args.scheduler):  # --scheduler: bands of steps on a Dask cluster, the same numbers
        bar = _progress(n_steps, "sun", force=True, unit="step")
        try:
            field, steps, info = sun_study(scene, site, args.start, end, args.step, settings, args.max_edge,
                                           progress=bar.update)
        finally:  # an error's message starts on its own line, not after the bar's
            bar.close()
    cols = ["sun_hours", "sun_hours_point", "sun_hours_difference"]
    if args.irradiance:
        cols.append("direct_irradiation_kwh_m2")
    mesh_of_vertex = _vertex_mesh(field, scene)
    table = np.column_stack([np.asarray(field.points), np.asarray(field.point_data["Normals"])]
                            + [np.asarray(field.point_data[c]) for c in cols])
    outputs = [vtp, csv, steps_csv] + ([] if args.no_png else [png, path_png])
    with atomic_paths(*outputs) as tmps:
        field.save(tmps[0])
        import pandas as pd

        vertices = pd.DataFrame(table, columns=["x", "y", "z", "nx", "ny", "nz"] + cols)
        vertices["mesh"] = mesh_of_vertex
        vertices.to_csv(tmps[1], index=False, float_format="%.9g")
        steps.to_csv(tmps[2], index=False, float_format="%.6g")
        if not args.no_png:
            from .viz.sun_view import sun_hours_plotter, sun_path_figure

            plotter = sun_hours_plotter(scene, field)
            plotter.screenshot(str(tmps[3]))
            plotter.close()
            sun_path_figure(steps, site).savefig(tmps[4], format="png")
    hours = np.asarray(field.point_data["sun_hours"])
    diff = np.abs(np.asarray(field.point_data["sun_hours_difference"]))
    print(f"scene {scene.name!r} at latitude {site.latitude:g}, longitude {site.longitude:g} ({site.timezone}): "
          f"{info['steps']:,} steps, {info['steps_evaluated']:,} with the sun up; {info['vertices']:,} receiver "
          f"vertices")
    print(f"evaluated {info['pairs']:,} (vertex, time) pairs for the finite sun and {info['pairs_point']:,} for the "
          f"point sun, of {info['pairs_possible']:,} ({100 * info['pairs'] / max(info['pairs_possible'], 1):.0f}%: "
          "night and faces turned away skipped)")
    print(f"sun {info['total_s']:.2f} s (receivers {info['geometry_s']:.2f} s, suns {info['build_s']:.2f} s, "
          f"occlusion {info['query_s']:.2f} s: {info['pairs'] / max(info['query_s'], 1e-9):,.0f} pairs/s); "
          f"sun hours {hours.min():.2f} .. {hours.max():.2f}, largest finite - point difference {diff.max():.2f} h")
    print("wrote " + ", ".join(map(str, outputs)))
    return 0


def _vertex_mesh(field, scene):
    """(V,) the name of a mesh each vertex of ``field`` lies on (cell array ``mesh_id``)."""
    import numpy as np

    ids = np.asarray(field.cell_data["mesh_id"])
    faces = np.asarray(field.faces).reshape(-1, 4)[:, 1:] if field.n_cells else np.zeros((0, 3), int)
    out = np.zeros(field.n_points, np.int64)
    out[faces.ravel()] = np.repeat(ids, 3)
    return [scene.meshes[k].name for k in out]


def cmd_plan(args: argparse.Namespace) -> int:
    """``lbviz plan``: the effects plan, per light and mesh, as a table or JSON (``--json``).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``lbviz plan`` (:func:`build_parser`): ``scene``, ``json``, ``lb``,
        ``sampling``, ``supersample``.

    Returns
    -------
    int
        The exit status, 0.

    Raises
    ------
    LbvizError
        For an invalid scene or setting.
    """
    from .plan import make_plan
    from .render import RenderSettings
    from .scene.loader import load_scene

    scene = load_scene(args.scene)
    settings = RenderSettings(sampling=args.sampling, lb_resolution=args.lb,
                              supersample=args.supersample).validated(args.scene)
    plan = make_plan(scene, settings)
    print(plan.to_json() if args.json else plan.to_table())
    return 0


def cmd_view(args: argparse.Namespace) -> int:
    """``lbviz view``: any view of :data:`lightbuffer_viz.views.VIEWS`, exported headless with ``-o`` or shown in
    a window.

    The view's inputs are computed by the registry (``spec.inputs``) with :class:`lightbuffer_viz.views.ViewOptions`
    made from the options, as the GUI's tabs are: views of a field compute it refined along the shadows, as
    ``lbviz field`` does; ``sampling`` and ``render`` render the scene with ``--sampling`` and ``--lb``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``lbviz view`` (:func:`build_parser`): ``scene``, ``view``, ``light``,
        ``point``, ``lb``, ``sampling``, ``output``.

    Returns
    -------
    int
        The exit status, 0.

    Raises
    ------
    LbvizError
        For an output that cannot be written, an invalid scene, a bad light index (before any work), or
        a view the scene cannot give (``--view terminator`` on a scene with no curved receiving mesh).
    """
    from .errors import ViewError
    from .render import RenderSettings
    from .scene.loader import load_scene
    from .views import ViewOptions, view

    check_output(args.output, "--output", (".png",))
    scene = load_scene(args.scene)
    scene.light(args.light)  # a clear error for a bad index, before any work
    spec = view(args.view)
    options = ViewOptions(light=args.light, point=None if args.point is None else tuple(float(x) for x in args.point),
                          render=RenderSettings(sampling=args.sampling, lb_resolution=args.lb).validated(args.scene))
    off = args.output is not None
    try:
        inputs = spec.inputs(scene, options, {})
    except ViewError as e:
        raise LbvizError(f"{args.scene}: --view {args.view}: {e}") from None
    p = spec.draw(inputs, off_screen=off)
    if off:
        from .viz.common import save_screenshot

        save_screenshot(p, args.output)
        print(f"wrote {args.output}")
    else:
        p.show()
    return 0


#: the title of each benchmark's markdown file (``-o``): docs/benchmarks.md lists these files as pages
BENCH_TITLES = {"occlusion": "The shipped scenes: which luxels each point sees, every method",
                "render": "Images: what the sampling density costs and saves",
                "scale": "Real meshes: exact occlusion at growing tessellation",
                "field": "Fields: refined along the shadow against uniform subdivision",
                "distributed": "Dask: task overhead, local workers against threads, and a model for N machines",
                "sun": "Sun studies: a day, a year and one step against a plain field"}


def _write_tables(path, what, text):
    """A benchmark's tables as markdown at ``path`` (atomically), under a title naming the command."""
    from .io import atomic_path

    with atomic_path(path) as tmp:
        tmp.write_text(f"# {BENCH_TITLES[what]} (`lbviz bench {what}`)\n\n{text}\n")


def cmd_bench(args: argparse.Namespace) -> int:
    """``lbviz bench``: the occlusion and render benchmarks; ``scale`` and ``field`` go to their own commands.

    Prints each scene's table, the machine and the JIT times (compiling from scratch in a new process,
    and loading from the cache; in none of the times); with ``-o`` the tables are also written as markdown.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``lbviz bench`` (:func:`build_parser`): ``what``, ``scene``, ``points``,
        ``ref_points``, ``repeats``, ``light``, ``seed``, ``no_embree``, ``output`` (and for ``scale``
        and ``field`` those of :func:`cmd_bench_scale` and :func:`cmd_bench_field`; ``distributed`` uses
        the first ``scene`` (default the sphere on a plane), ``points``, ``seed`` and ``output``).

    Returns
    -------
    int
        The exit status, 0.

    Raises
    ------
    LbvizError
        For an output that cannot be written or an invalid scene.
    """
    from .api import warmup
    from .bench.occlusion import fresh_compile_seconds, machine_line
    from .scene.loader import load_scene

    check_output(args.output, "--output")
    if args.what == "scale":
        return cmd_bench_scale(args)
    if args.what == "field":
        return cmd_bench_field(args)
    if args.what == "sun":  # a day, a year and one step against the plain field (bench/sun.py)
        from .bench.sun import format_table, run_bench

        scene = load_scene(args.scene[0] if args.scene else str(examples.scene_path("city_block")))
        warmup(engines=("clusters",), reference=False)
        with _scheduler(args.scheduler):
            runs, step, edge = run_bench(scene, args.points, args.repeats, year=not args.no_year,
                                         log=lambda s: print(s, file=sys.stderr))
        table = format_table(scene, runs, step, edge, args.scheduler or "threads")
        footer = f"Machine: {machine_line()}."
        print(table + "\n\n" + footer)
        if args.output:
            _write_tables(args.output, args.what, table + "\n\n" + footer)
        return 0
    if args.what == "distributed":  # Dask: per-task overhead, 1 and 2 local workers, the model for N machines
        from .bench.distributed import format_table, run_bench

        scene = load_scene(args.scene[0] if args.scene else str(examples.scene_path("sphere_on_plane")))
        warmup(engines=("clusters",), reference=False)
        table = format_table(run_bench(scene, args.points, seed=args.seed, log=lambda s: print(s, file=sys.stderr),
                                       repeats=args.repeats))
        footer = f"Machine: {machine_line()}; medians of {args.repeats} runs each after a warm-up chunk."
        print(table + "\n\n" + footer)
        if args.output:
            _write_tables(args.output, args.what, table + "\n\n" + footer)
        return 0
    scenes = [load_scene(path) for path in args.scene or [str(examples.scene_path(examples.DEFAULT_SCENE))]]
    compile_s = fresh_compile_seconds()
    cache_s = warmup()
    jit = (f"JIT: compiling every kernel from scratch took {compile_s:.2f} s (a new process, empty Numba "
           f"cache); loading them from the cache {cache_s:.2f} s. Neither is in the times above.")
    print(jit, file=sys.stderr)
    tables = []
    for scene in scenes:
        if args.what == "occlusion":
            from .bench.occlusion import format_table, run_bench

            for light in range(len(scene.lights)) if args.light is None else [args.light]:
                res = run_bench(scene, args.points, args.ref_points, args.repeats, light,
                                with_embree=not args.no_embree, seed=args.seed,
                                log=lambda s: print(s, file=sys.stderr))
                tables.append(format_table(res))
                if light != (len(scene.lights) - 1 if args.light is None else args.light):
                    print(tables[-1] + "\n")
        else:
            from .bench.render import PAPER_RADII, format_table, run_bench

            radii = PAPER_RADII if not args.scene else None  # the paper's Figure 11 lights; a given scene keeps its own
            resized, rows = run_bench(scene, radii=radii, repeats=args.repeats, log=lambda s: print(s, file=sys.stderr))
            tables.append(format_table(resized, rows, args.repeats))
        print(tables[-1] + "\n")
    footer = f"Machine: {machine_line()}; medians of {args.repeats} runs after a warm-up run.\n\n{jit}"
    print(footer)
    if args.output:
        _write_tables(args.output, args.what, "\n\n".join(tables) + "\n\n" + footer)
    return 0


def cmd_bench_scale(args: argparse.Namespace) -> int:
    """``lbviz bench scale``: exact occlusion on meshes of 2e4 to 1.3e6 triangles (or 5e6 with ``--tier 5M``).

    Without ``--points`` and ``--repeats`` it uses 20,000 points and 3 repeats (not the 100,000 and 5 of
    ``lbviz bench occlusion``).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``lbviz bench`` (:func:`build_parser`): ``family``, ``tier``, ``points``,
        ``repeats``, ``no_embree``, ``no_lightbuffer``, ``output``.

    Returns
    -------
    int
        The exit status, 0.

    Raises
    ------
    LbvizError
        For an unknown ``--family`` or ``--tier``.
    """
    from .bench.scale import format_scale, run_scale
    from .bench.scale_scenes import FAMILIES, TIERS

    families = args.family or list(FAMILIES)
    tiers = args.tier or ["20k", "300k", "1.3M"]
    for f in families:
        if f not in FAMILIES:
            raise LbvizError(f"bench scale: --family {f!r}: must be one of {', '.join(FAMILIES)}")
    for t in tiers:
        if t not in TIERS:
            raise LbvizError(f"bench scale: --tier {t!r}: must be one of {', '.join(TIERS)}")
    res = run_scale(families, tiers, n_points=args.points if args.points != 100_000 else 20_000,
                    repeats=args.repeats if args.repeats != 5 else 3, with_embree=not args.no_embree,
                    with_lightbuffer=not args.no_lightbuffer, point_light_tier=tiers[min(1, len(tiers) - 1)],
                    log=lambda s: print(s, file=sys.stderr))
    text = format_scale(res)
    print(text)
    if args.output:
        _write_tables(args.output, args.what, text)
    return 0


def cmd_bench_field(args: argparse.Namespace) -> int:
    """``lbviz bench field``: fields refined along the shadow against uniform subdivision.

    Without ``--repeats`` it uses 3 repeats; ``--scene user`` is the 10^4-vertex STL terrain under a PLY
    ball (:data:`lightbuffer_viz.bench.field.USER`).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``lbviz bench`` (:func:`build_parser`): ``scene``, ``repeats``, ``output``.

    Returns
    -------
    int
        The exit status, 0.

    Raises
    ------
    LbvizError
        For an invalid scene.
    """
    from .api import warmup
    from .bench.field import USER, format_table, run_field_bench
    from .bench.occlusion import machine_line

    scenes = [s if s == USER else str(Path(s)) for s in args.scene] if args.scene else None
    t_compile = warmup(engines=("clusters",), reference=False)
    repeats = args.repeats if args.repeats != 5 else 3
    rows = run_field_bench(scenes, repeats=repeats, log=lambda s: print(s, file=sys.stderr))
    text = (format_table(rows, repeats) + f"\n\nMachine: {machine_line()}; JIT compile / cache load "
            f"{t_compile:.2f} s, not in the times.")
    print(text)
    if args.output:
        _write_tables(args.output, args.what, text)
    return 0


def cmd_study(args: argparse.Namespace) -> int:
    """``lbviz study``: time against error (light size x S x B, luxel resolution, peers) into a folder.

    Prints the study's conclusions and the files written (report.md, results.csv, figures).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``lbviz study`` (:func:`build_parser`): ``quick``, ``scene``,
        ``no_embree``, ``output``.

    Returns
    -------
    int
        The exit status, 0.

    Raises
    ------
    LbvizError
        For an output folder that cannot be written or an invalid scene.
    """
    from .bench.study import run_study

    check_output(args.output, "--output", folder=True)
    scene = args.scene or str(examples.scene_path(examples.DEFAULT_SCENE))
    t0 = time.perf_counter()
    out = run_study(scene, args.output, quick=args.quick, with_embree=not args.no_embree,
                    log=lambda s: print(s, file=sys.stderr))
    for line in out["conclusions"]:
        print("- " + line)
    print(f"study took {time.perf_counter() - t0:.1f} s; wrote " + ", ".join(str(f) for f in out["files"]))
    return 0


def cmd_gui(args: argparse.Namespace) -> int:
    """``lbviz gui``: the desktop analysis window (``apps/gui``).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``lbviz gui`` (:func:`build_parser`): ``scene`` (optional),
        ``screenshot``, ``view``.

    Returns
    -------
    int
        The window's exit status.

    Raises
    ------
    LbvizError
        For a scene file that does not exist, a screenshot path that cannot be written, or
        ``--screenshot`` without a scene.
    """
    if args.scene is not None and not Path(args.scene).is_file():
        try:  # a shipped scene's name, as every other command takes
            args.scene = str(examples.scene_path(args.scene))
        except LbvizError:
            raise LbvizError(f"{args.scene}: no such scene file or mesh file, and no shipped scene of that name "
                             f"(shipped: {', '.join(examples.scene_names())})") from None
    if args.screenshot is not None:
        check_output(args.screenshot, "--screenshot", (".png",))
        if args.scene is None:
            raise LbvizError("gui --screenshot needs a scene or mesh file")
    from apps.gui import main as gui_main

    return gui_main(args.scene, screenshot=args.screenshot, view=args.view, ground=not args.no_ground)


def cmd_teach(args: argparse.Namespace) -> int:
    """``lbviz teach``: the teaching demonstrations (``apps/teaching``), written to a folder or shown.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of ``lbviz teach`` (:func:`build_parser`): ``steps`` (default all),
        ``output`` (without it each step is shown in a window).

    Returns
    -------
    int
        The exit status, 0.

    Raises
    ------
    LbvizError
        For an output folder that cannot be written.
    """
    check_output(args.output, "--output", folder=True)
    from apps.teaching import run_steps

    t0 = time.perf_counter()
    files = run_steps(args.steps or None, out_dir=args.output,
                      progress=lambda line: print("  " + line, file=sys.stderr))
    if args.output:
        print(f"wrote {len(files)} files to {args.output} in {time.perf_counter() - t0:.1f} s "
              f"(captions in {Path(args.output) / 'README.md'})")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The ``lbviz`` argument parser: one subcommand per ``cmd_*`` function.

    Each subcommand's parser sets ``func`` to its ``cmd_*`` function; the options of every command are
    listed in the documentation's command-line reference (written from this parser).

    Returns
    -------
    argparse.ArgumentParser
        The parser.
    """
    p = argparse.ArgumentParser(prog="lbviz", description="Soft shadows from area lights with light buffers.")
    sub = p.add_subparsers(dest="command", required=True)

    f = sub.add_parser("field", help="occlusion fields on the receiving meshes' vertices (.vtp + PNG heatmap)")
    f.add_argument("scene", help=SCENE_HELP)
    f.add_argument("-o", "--output", default="out/field.vtp", help="output .vtp (default out/field.vtp)")
    f.add_argument("--png", help="heatmap PNG (default: beside the .vtp)")
    f.add_argument("--no-png", action="store_true", help="skip the heatmap")
    f.add_argument("--lb", type=B_TYPE, default=config.DEFAULT_LB_RESOLUTION, help="light-buffer regions per side B")
    f.add_argument("--uniform", action="store_true", help="subdivide receivers uniformly (to --max-edge) "
                   "instead of refining along the shadows")
    f.add_argument("--max-edge", type=_number(float, 0), help="uniform subdivision to this edge length first: "
                   "the start of refinement (default 1/100 of each receiving mesh's diagonal) or, with --uniform, "
                   "the whole subdivision (default the meshes' diagonal / 300)")
    f.add_argument("--min-edge", type=_number(float, 0), help="shortest edge refinement splits (default per "
                   "light and mesh: an eighth of the light's typical penumbra width)")
    f.add_argument("--tolerance", type=_number(float, 0), default=config.FIELD_TOLERANCE,
                   help=f"largest occlusion step refinement leaves along a longer edge (default "
                   f"{config.FIELD_TOLERANCE:g}, at most 1)")
    f.add_argument("--terminator", choices=("smooth", "none"), default="smooth",
                   help="shadow-terminator treatment on curved meshes: 'smooth' evaluates the smooth surface the "
                   "normals (or B-spline patches) describe, 'none' the flat triangles (default smooth)")
    f.add_argument("--offset", type=_number(float, 0, False),
                   help="receiver offset along the normal (default 1e-4 of each receiving mesh's diagonal)")
    f.add_argument("--scheduler", metavar="local:N|ADDRESS", help=SCHEDULER_HELP)
    f.set_defaults(func=cmd_field)

    r = sub.add_parser("render", help="a soft-shadow image (adaptive interpolation, Phong shading)")
    r.add_argument("scene", help=SCENE_HELP)
    r.add_argument("-o", "--output", default="out/render.png", help="output PNG (default out/render.png); "
                   "per-pixel occlusion, state and sampling passes go to a .npz beside it")
    r.add_argument("--sampling", type=AT_LEAST_1, default=8, help="adaptive strip height S (1 = exact everywhere)")
    r.add_argument("--lb", type=B_TYPE, default=config.DEFAULT_LB_RESOLUTION, help="light-buffer regions per side B")
    r.add_argument("--engine", choices=["clusters", "lightbuffer"], default="clusters",
                   help="exact engine: the cluster hierarchy (default) or the paper's light buffer")
    r.add_argument("--terminator", choices=("smooth", "none"), default="smooth",
                   help="shadow-terminator treatment on curved triangles: 'smooth' shifts the shaded points toward "
                   "the smooth surface (Hanika), 'none' shades the flat triangles (default smooth)")
    r.add_argument("--luxels", type=_number(int, 1, False, config.MAX_LUXELS),
                   help="replace every light's grid by G x G luxels")
    r.add_argument("--supersample", type=SUPERSAMPLE, default=1, help="K x K samples per pixel")
    r.add_argument("--exact", action="store_true", help="exact occlusion at every pixel (same as --sampling 1)")
    r.add_argument("--compare-exact", action="store_true", help="also render exactly and print the error")
    r.add_argument("--scheduler", metavar="local:N|ADDRESS", help=SCHEDULER_HELP)
    r.set_defaults(func=cmd_render)

    sw = sub.add_parser("sweep", help="one light at many positions or sizes: per-vertex occlusion at each and the mean "
                        "(.vtp + PNG)")
    sw.add_argument("scene", help=SCENE_HELP)
    sw.add_argument("--light", type=INDEX, default=0, help="the light swept (index, default 0)")
    where = sw.add_mutually_exclusive_group(required=True)
    where.add_argument("--orbit", type=AT_LEAST_1, metavar="STEPS", help="STEPS positions turned about the "
                       "vertical through the point the light aims at")
    where.add_argument("--path", metavar="FILE", help="the light's centres: .npy (K, 3) or text rows x, y, z "
                       "(.csv, .txt); it stays aimed where it aims")
    where.add_argument("--sizes", metavar="F1,F2,...", help="the light where it is at several sizes: factors on "
                       "its size (radius, width and height, or outline; 1 = as the scene gives it)")
    sw.add_argument("--degrees", type=_number(float), default=360.0, help="the orbit's turn (default 360: a full "
                    "circle of evenly spaced steps)")
    sw.add_argument("-o", "--output", default="out/sweep", help="output folder: sweep.vtp (occlusion_<k> per step, "
                    "mean_occlusion) and sweep.png (default out/sweep)")
    sw.add_argument("--max-edge", type=_number(float, 0), help="receivers subdivided uniformly to this edge "
                    "(default the meshes' diagonal / 300)")
    sw.add_argument("--lb", type=B_TYPE, default=config.DEFAULT_LB_RESOLUTION, help="light-buffer regions per side B")
    sw.add_argument("--terminator", choices=("smooth", "none"), default="smooth",
                    help="shadow-terminator treatment on curved meshes (as for lbviz field; default smooth)")
    sw.add_argument("--no-png", action="store_true", help="skip the picture")
    sw.add_argument("--scheduler", metavar="local:N|ADDRESS", help=SCHEDULER_HELP)
    sw.set_defaults(func=cmd_sweep)

    su = sub.add_parser("sun", help="hours of direct sun at every receiver vertex, finite and point sun, over a "
                        "time range at a site (.vtp, CSV, heatmap and sun-path PNGs)")
    su.add_argument("scene", help=SCENE_HELP + "; its lights are ignored")
    su.add_argument("--lat", type=_number(float), help="latitude, degrees north (default the scene's [site])")
    su.add_argument("--lon", type=_number(float), help="longitude, degrees east (default the scene's [site])")
    su.add_argument("--tz", help="IANA time zone of the times, e.g. Europe/Paris (default the scene's [site], "
                    "else UTC)")
    su.add_argument("--start", required=True, help="ISO date or date-time, local time (2026-06-21, "
                    "2026-06-21T06:00)")
    su.add_argument("--end", help="ISO date or date-time; a date alone means the end of that day (default the "
                    "end of the start's day)")
    su.add_argument("--step", default="10min", help="time step: 10min, 1h, 30s ... (default 10min)")
    su.add_argument("-o", "--output", default="out/sun.vtp", help="output .vtp (default out/sun.vtp); NAME.csv, "
                    "NAME_steps.csv, NAME.png and NAME_path.png beside it")
    su.add_argument("--luxels", type=_number(int, 1, False, config.MAX_LUXELS), default=config.SUN_LUXELS,
                    help=f"G: the sun's disk sampled by a G x G grid (default {config.SUN_LUXELS})")
    su.add_argument("--limb-darkening", action="store_true", help="weigh the disk by the linear limb-darkening "
                    f"law, u = {config.SUN_LIMB_DARKENING_U:g}")
    su.add_argument("--irradiance", action="store_true", help="also direct_irradiation_kwh_m2 from pvlib's "
                    "clear-sky direct normal irradiance")
    su.add_argument("--angular-diameter", type=_number(float, 0), help="the sun's angular diameter, degrees "
                    "(default the true one at each step, 0.524..0.542)")
    su.add_argument("--max-edge", type=_number(float, 0), help="receivers subdivided uniformly to this edge "
                    "(default the meshes' diagonal / 100)")
    su.add_argument("--no-png", action="store_true", help="skip the pictures")
    su.add_argument("--scheduler", metavar="local:N|ADDRESS", help=SCHEDULER_HELP)
    su.set_defaults(func=cmd_sun)

    pl = sub.add_parser("plan", help="which effects the scene calls for, which stages run, and why")
    pl.add_argument("scene", help=SCENE_HELP)
    pl.add_argument("--json", action="store_true", help="print the plan as JSON")
    pl.add_argument("--lb", type=B_TYPE, default=config.DEFAULT_LB_RESOLUTION)
    pl.add_argument("--sampling", type=AT_LEAST_1, default=8)
    pl.add_argument("--supersample", type=SUPERSAMPLE, default=1)
    pl.set_defaults(func=cmd_plan)

    from .views import ViewOptions, view_names

    views, view_defaults = view_names(), ViewOptions()
    v = sub.add_parser("view", help="a view: " + ", ".join(views))
    v.add_argument("scene", help=SCENE_HELP)
    v.add_argument("--view", required=True, choices=views)
    v.add_argument("--light", type=INDEX, default=0, help="light index (default 0)")
    v.add_argument("--point", nargs=3, type=_number(float), metavar=("X", "Y", "Z"),
                   help="receiver point for lightbuffer / luxels "
                   "(default: a penumbra point)")
    v.add_argument("--lb", type=B_TYPE, default=view_defaults.lb_resolution, help="light-buffer regions per side B")
    v.add_argument("--sampling", type=AT_LEAST_1, default=view_defaults.render.sampling,
                   help="adaptive strip height S for sampling / render")
    v.add_argument("-o", "--output", help="export the view as PNG (headless); without it, open a window")
    v.set_defaults(func=cmd_view)

    b = sub.add_parser("bench", help="benchmarks: occlusion (methods side by side), render (sampling density), "
                       "scale (meshes of 2e4 .. 1.3e6 triangles), field (refined against uniform fields), "
                       "distributed (Dask: task overhead, 1 and 2 local workers, a model for N machines)")
    b.add_argument("what", choices=["occlusion", "render", "scale", "field", "distributed", "sun"])
    b.add_argument("--scene", action="append", help="scene file (repeatable; default the paper-like scene; "
                   "field: also 'user', a 10^4-vertex STL terrain under a PLY ball, and by default the "
                   "paper-like scene, the sphere on a plane and 'user')")
    b.add_argument("--points", type=AT_LEAST_1, default=100_000)
    b.add_argument("--ref-points", type=AT_LEAST_1, default=None,
                   help="run the brute-force reference on only this many points (default: all)")
    b.add_argument("--repeats", type=AT_LEAST_1, default=5)
    b.add_argument("--light", type=INDEX, default=None, help="occlusion: one light (default: each light in turn)")
    b.add_argument("--family", action="append", help="scale: scene family (repeatable; default all: sphere, "
                   "city, terrain, nut)")
    b.add_argument("--tier", action="append", help="scale: size (repeatable; 20k, 300k, 1.3M, 5M; "
                   "default the first three)")
    b.add_argument("--no-lightbuffer", action="store_true", help="scale: leave the paper's light buffer out")
    b.add_argument("--seed", type=int, default=0)
    b.add_argument("--no-embree", action="store_true")
    b.add_argument("--no-year", action="store_true", help="sun: leave the year at hourly steps out")
    b.add_argument("--scheduler", metavar="local:N|ADDRESS", help="sun: the year's bands of steps on a Dask "
                   "cluster")
    b.add_argument("-o", "--output", help="also write the tables (markdown) here")
    b.set_defaults(func=cmd_bench)

    st = sub.add_parser("study", help="time against error: light size x S x B, luxel resolution, peers "
                        "(report.md, results.csv, figures)")
    st.add_argument("--quick", action="store_true", help="a small study (192 x 192, fewer S / B / G), under 2 min")
    st.add_argument("--scene", help="scene file (default the paper-like scene)")
    st.add_argument("--no-embree", action="store_true", help="skip Embree and Monte Carlo")
    st.add_argument("-o", "--output", default="out/study", help="output folder (default out/study)")
    st.set_defaults(func=cmd_study)
    g = sub.add_parser("gui", help="the desktop analysis window (Qt)")
    g.add_argument("scene", nargs="?", help="scene file (.toml) or mesh file (.stl, .ply, .obj, .vtp, .vtk: made "
                   "into a scene with a ground, a disk light and a camera) to open; File > Open opens others")
    g.add_argument("--screenshot", metavar="PNG", help="save a picture of the window after the first run, then quit")
    g.add_argument("--view", choices=views, help="the tab shown (with --screenshot): a tab per view of lbviz view")
    g.add_argument("--no-ground", action="store_true", help="a mesh file opened gets no ground plane under it")
    g.set_defaults(func=cmd_gui)

    t = sub.add_parser("teach", help="the method step by step: pictures, animations and captions")
    t.add_argument("steps", nargs="*", type=AT_LEAST_1, metavar="STEP", help="step numbers (default: all)")
    t.add_argument("-o", "--output", help="write PNG / GIF files and README.md here (e.g. out/teach/); "
                   "without it, show each step in a window")
    t.set_defaults(func=cmd_teach)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``lbviz`` with ``argv``: parse, call the command, turn errors into messages.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments after the program's name (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status: the command's (0 on success), 2 after an :class:`~lightbuffer_viz.errors.LbvizError`
        (printed as ``lbviz: error: ...``), 130 when interrupted (nothing half-written is left).
        argparse itself exits with status 2 on bad options.
    """
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except LbvizError as e:
        print(f"lbviz: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # nothing was written: outputs are renamed into place only when complete
        print("lbviz: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
