"""Teaching demonstrations (apps.teaching): every step renders headless, and its numbers are the engine's.

One module-scoped fixture renders all eleven steps into a temporary folder; the tests check the
files (PNG / GIF decode, sizes, not blank, README links) and compare the numbers behind a few
pictures with independent computations: brute-force ray tests (engine.reference), the projection
formula, the exact S = 1 render, winding numbers counted naively (tests/naive_fill.py).
"""

import re

import numpy as np
import pytest

pytest.importorskip("pyvista")
iio = pytest.importorskip("imageio.v3")

import lightbuffer_viz as lb  # noqa: E402
from apps.teaching import STEPS, run_steps, step  # noqa: E402
from lightbuffer_viz.engine.hierarchy_occlusion import STAT_CLUSTERS, STAT_EDGES, STAT_NODES  # noqa: E402
from tests.naive_fill import covered  # noqa: E402
from lightbuffer_viz.engine.light_space import screen, to_light  # noqa: E402
from lightbuffer_viz.engine.reference import reference_visibility  # noqa: E402


#: where each step's text landed, measured during the module's one run of all steps (see ``made``):
#: step number -> {"vtk": [boxes of each 3-D part's overlays], "mpl": boxes of the still figure, "size": (W, H)}
LAYOUT = {}


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """All steps written once into a temporary folder: (folder, written paths, progress lines).

    While they run, every 3-D part's plotter is measured before it is closed (the overlays' boxes,
    :func:`tests.text_layout.vtk_boxes`, through :func:`apps.teaching.common.inspect_plotters`) and,
    once a step is made, its still figure (:func:`tests.text_layout.mpl_boxes`); see :data:`LAYOUT`.
    """
    from apps.teaching.common import inspect_plotters
    from tests.text_layout import mpl_boxes, vtk_boxes

    out = tmp_path_factory.mktemp("teach")
    lines, parts = [], []

    def progress(line):
        number = int(re.match(r"step (\d+)/", line).group(1))
        fig = step(number).made.figure
        LAYOUT[number] = dict(vtk=list(parts), mpl=mpl_boxes(fig), size=(fig.bbox.width, fig.bbox.height))
        parts.clear()
        lines.append(line)

    with inspect_plotters(lambda plotter: parts.append(vtk_boxes(plotter))):
        paths = run_steps(out_dir=out, progress=progress)
    return out, paths, lines


def _blockers(setup, points):
    """Per point: the caster triangles that, alone, hide at least one luxel from it (brute force, one at a time)."""
    pts = np.ascontiguousarray(np.asarray(points, float).reshape(-1, 3))
    lux = setup.light.luxel_positions()
    out = np.empty((len(pts), len(lux)), bool)
    hit = [[] for _ in pts]
    for t in range(len(setup.tris_world)):
        reference_visibility(pts, lux, setup.tris_world[t:t + 1], setup.frame.center, setup.frame.w, out)
        for k in np.nonzero(~out.all(axis=1))[0]:
            hit[k].append(t)
    return hit


# ------------------------------------------------------------------ the interface and the files
def test_steps_interface():
    """STEPS: numbers 1..11 in order, unique file-safe slugs, titles and captions."""
    assert [s.number for s in STEPS] == list(range(1, 12))
    assert len({s.slug for s in STEPS}) == 11
    for s in STEPS:
        assert s.title and s.caption and re.fullmatch(r"[a-z0-9_]+", s.slug)


def test_written_files(made):
    """Every PNG decodes, is big enough and not blank; GIFs have several different frames and stay small."""
    out, paths, lines = made
    assert len(lines) == 11 and all(f"step {k}/11" in line for k, line in zip(range(1, 12), lines))
    assert all(p.exists() for p in paths) and (out / "README.md") in paths
    total = 0
    for s in STEPS:
        png = out / f"{s.stem}.png"
        img = iio.imread(png)
        assert img.ndim == 3 and img.shape[1] >= 800 and img.shape[0] >= 500, png.name
        rgb = img[..., :3].reshape(-1, 3)
        assert len(np.unique(rgb[:: max(1, len(rgb) // 200_000)], axis=0)) > 50, f"{png.name} looks blank"
        assert rgb.std() > 20, png.name
        total += png.stat().st_size
        gif = out / f"{s.stem}.gif"
        assert gif.exists() == s.animated, gif.name
        if s.animated:
            frames = iio.imread(gif, index=None)
            assert frames.shape[0] > 1 and frames.shape[0] <= 40, gif.name
            assert frames.shape[2] <= 800, gif.name
            assert any(np.abs(frames[0].astype(int) - f.astype(int)).mean() > 1 for f in frames[1:]), gif.name
            assert gif.stat().st_size < 3_000_000, gif.name
            total += gif.stat().st_size
    assert total < 8_000_000


def test_readme(made):
    """README.md names every step with its filled caption (2-4 sentences) and links existing files."""
    out, _, _ = made
    text = (out / "README.md").read_text()
    for s in STEPS:
        assert s.title in text
        assert s.caption in text  # the caption filled with this run's numbers
        assert "{" not in s.caption and s.caption != s.summary
        assert 2 <= len(re.findall(r"[.!?](\s|$)", s.caption)) <= 5, s.caption
    links = re.findall(r"\]\(([^)]+)\)", text)
    assert len(links) >= 9
    for link in links:
        assert (out / link).exists(), link


# ------------------------------------------------------------------ every picture reads at a glance
@pytest.mark.parametrize("number", range(1, 12))
def test_no_text_overlaps(made, number):
    """In every step's still no two texts (titles, axis and tick labels, annotations, legends, colour bars)
    overlap, none leaves the figure, and in each of its 3-D parts no two overlays (labels, texts) overlap.

    No pair is allowed to overlap: where a text sits inside something on purpose (a legend inside its
    axes, a label on an image) the axes and images are not boxes, only the texts, legends and colour bars
    drawn on them are; a legend is one box (its own texts are not listed apart).  An annotation counts by
    its text, not by its arrow (see tests/text_layout.py).
    """
    from tests.text_layout import overlaps

    lay = LAYOUT[number]
    boxes, (w, h) = lay["mpl"], lay["size"]
    assert len(boxes) >= 10, [b.label for b in boxes]  # the measurer found the figure's texts
    assert overlaps(boxes) == []
    outside = [b.label for b in boxes if b.x0 < -1 or b.y0 < -1 or b.x1 > w + 1 or b.y1 > h + 1]
    assert outside == []
    for part in lay["vtk"]:
        assert overlaps(part) == []


def test_layout_measured_the_3d_parts(made):
    """The 3-D parts were measured: steps 2, 3 and 10 each render one; step 2's labels (its axes, the light's
    plane, the window, the vertex) are six separate overlays, all inside the picture."""
    assert [len(LAYOUT[k]["vtk"]) for k in (2, 3, 10)] == [1, 1, 1]
    assert all(LAYOUT[k]["vtk"] == [] for k in (1, 4, 5, 6, 7, 8, 9, 11))
    labels = LAYOUT[2]["vtk"][0]
    assert len(labels) == 6 and all(b.x0 >= 0 and b.y0 >= 0 and b.x1 <= 900 and b.y1 <= 760 for b in labels)


def test_step3_list_labels_point_at_their_triangles(made):
    """Step 3's list positions, written beside the 3-D picture, each lead to its own triangle's part in the
    pyramid: the line's end is where VTK draws that 3-D point (checked against VTK's own world-to-display)."""
    from apps.teaching.steps_lightbuffer import _region_3d, project_to_pixels
    from lightbuffer_viz.viz.common import new_plotter

    d = step(3).data
    ix, iy = d["region"]
    build, anchors, camera = _region_3d(d["setup"], ix, iy, d["list"], labels3d=False)
    p = new_plotter(off_screen=True, window_size=(640, 640))
    try:
        build(p)
        p.render()
        want = []
        for x in anchors:
            p.renderer.SetWorldPoint(*x, 1.0)
            p.renderer.WorldToDisplay()
            dx, dy, _ = p.renderer.GetDisplayPoint()
            want.append((dx, 640 - dy))
    finally:
        p.close()
    assert np.allclose(project_to_pixels(anchors, *camera, (640, 640)), want, atol=1.0)
    # ... and the picture's labels are those: one per list position, its line ending there
    from matplotlib.text import Annotation

    image_ax = next(ax for ax in step(3).made.figure.axes if ax.images and ax.images[0].get_array().ndim == 3)
    drawn = {t.get_text(): t.xy for t in image_ax.texts if isinstance(t, Annotation)}
    assert sorted(drawn, key=int) == [str(k) for k in range(len(anchors))]
    assert np.allclose([drawn[str(k)] for k in range(len(anchors))], want, atol=1.0)


# ------------------------------------------------------------------ the numbers are the engine's, and right
def test_step1_point_light_has_no_penumbra(made):
    """The point-light render has no penumbra pixel; the disk-light render has a real penumbra."""
    d = step(1).data
    hard, soft = d["hard"], d["soft"]
    shaded = hard.surface >= 0
    assert not np.any(hard.state[0][shaded] == 1)
    assert np.count_nonzero(soft.state[0][shaded] == 1) > 0.02 * shaded.sum()


def test_step2_screen_position(made):
    """The example vertex's screen position is (a/d, b/d), inside the window, which holds every vertex."""
    d = step(2).data
    loc, s = d["local"], d["screen"]
    assert np.allclose(s, loc[:2] / loc[2])
    x0, x1, y0, y1 = d["geometry"]["rect"]
    assert x0 < s[0] < x1 and y0 < s[1] < y1
    # the window holds every caster vertex
    scr = screen(to_light(d["setup"].tris_world.reshape(-1, 3), d["setup"].frame))
    assert scr[:, 0].min() >= x0 and scr[:, 0].max() <= x1 and scr[:, 1].min() >= y0 and scr[:, 1].max() <= y1


def test_step3_list_sorted_and_touching(made):
    """The region's list is sorted by its keys and every listed triangle's projection reaches the region."""
    d = step(3).data
    setup, (ix, iy), lst = d["setup"], d["region"], d["list"]
    assert np.all(np.diff(lst["key"]) >= 0)
    assert np.all(lst["key"] <= lst["dmax"] + 1e-9)  # a lower bound of the depth inside the region
    b = setup.buffer
    x0, y0, rw, rh = b.window
    scr = screen(to_light(setup.tris_world[lst["tri"]].reshape(-1, 3), setup.frame)).reshape(-1, 3, 2)
    lo, hi = scr.min(axis=1), scr.max(axis=1)
    rx0, ry0 = x0 + ix * rw, y0 + iy * rh
    assert np.all(lo[:, 0] <= rx0 + rw + 1e-9) and np.all(hi[:, 0] >= rx0 - 1e-9)
    assert np.all(lo[:, 1] <= ry0 + rh + 1e-9) and np.all(hi[:, 1] >= ry0 - 1e-9)
    assert step(3).made.values["entries"] == int(np.asarray(b.list_lengths).sum())


def test_step4_neighbourhood_holds_every_real_blocker(made):
    """Every triangle that brute force finds hiding a luxel is a candidate, and reaches the neighbourhood."""
    d = step(4).data
    setup = d["setup"]
    b = setup.buffer
    x0, y0, rw, rh = b.window
    points = [d["point"]] + list(d["frame_points"])
    for point, blockers in zip(points, _blockers(setup, points)):
        info = setup.explain(point)
        assert set(blockers) <= set(int(t) for t in info.candidates)
        if not blockers:
            continue
        ix0, ix1, iy0, iy1 = info.neighbourhood
        scr = screen(to_light(setup.tris_world[blockers].reshape(-1, 3), setup.frame)).reshape(-1, 3, 2)
        lo, hi = scr.min(axis=1), scr.max(axis=1)
        assert np.all(hi[:, 0] >= x0 + ix0 * rw) and np.all(lo[:, 0] <= x0 + (ix1 + 1) * rw)
        assert np.all(hi[:, 1] >= y0 + iy0 * rh) and np.all(lo[:, 1] <= y0 + (iy1 + 1) * rh)
    nb = d["numbers"]
    assert np.allclose(nb["extent"], setup.luxels.half * (1 / b.d_min - 1 / nb["local"][2]))
    # the occlusion drawn is the brute-force one
    ref = setup.reference_visible(np.asarray(d["point"])[None])[0]
    assert np.array_equal(ref, nb["info"].visible)


def test_step5_projection_and_figure5(made):
    """The engine's projected vertices follow q = p + (t - p) d_p / (d_p - d_t); Figure 5's t' matches the paper."""
    ex = step(5).data["example"]
    p, loc = ex["p"], ex["local"]
    want = p[:2] + (loc[:, :2] - p[:2]) * (p[2] / (p[2] - loc[:, 2]))[:, None]
    assert ex["polygon"].shape == (3, 2)
    assert np.allclose(ex["polygon"], want, rtol=1e-12, atol=1e-12)
    assert np.allclose(ex["t_measured"], ex["t_paper"], atol=1e-9)
    assert abs(ex["t_measured"][len(ex["t"]) // 2] - 0.5) > 0.05  # visibly non-linear


def test_step6_clipping_stays_finite_and_exact(made):
    """Across the sweep the plotted polygon (the engine's, clipped in homogeneous coordinates) is finite, inside
    the light's rectangle, and exactly the part of the light the triangle hides from p: a dense grid of points on
    the light's rectangle is inside the polygon where a brute-force ray from p to the point hits the triangle.
    The sweep curve plots that polygon's largest |x|, which the caption bounds; visibility = brute force."""
    from matplotlib.path import Path

    d, v = step(6).data, step(6).made.values
    ex = d["example"]
    assert ex["W"][2] < 0  # the vertex really is behind the point's depth plane
    naive, hides = [], []
    for s in d["sweep"]:
        e = s["ex"]
        setup = e["setup"]
        poly, clip, f = e["polygon"], setup.luxels.clip, setup.frame
        assert np.all(np.isfinite(poly))
        assert np.array_equal(e["info"].visible, e["reference"]), s["z"]
        assert len(poly) >= 3
        assert poly[:, 0].min() >= clip[0] and poly[:, 0].max() <= clip[1]
        assert poly[:, 1].min() >= clip[2] and poly[:, 1].max() <= clip[3]
        assert s["poly_max"] == np.abs(poly[:, 0]).max() <= max(abs(clip[0]), abs(clip[1]))
        # brute force: which points of the light's rectangle does the triangle hide from p?
        gx, gy = np.meshgrid(np.linspace(clip[0], clip[1], 61)[1:-1], np.linspace(clip[2], clip[3], 61)[1:-1])
        q = np.column_stack([gx.ravel(), gy.ravel()])
        world = f.center + q[:, :1] * f.u + q[:, 1:] * f.v
        tri = setup.tris_world[e["tri"]: e["tri"] + 1]
        seen = np.empty((1, len(world)), bool)
        reference_visibility(e["point"][None], np.ascontiguousarray(world), np.ascontiguousarray(tri), f.center,
                             f.w, seen)
        inside = Path(poly).contains_points(q)
        # off the polygon's edges (1e-6 of the light's size) the two must agree point for point
        edge = Path(poly).contains_points(q, radius=2e-6 * (clip[1] - clip[0])) != \
            Path(poly).contains_points(q, radius=-2e-6 * (clip[1] - clip[0]))
        assert np.array_equal(inside[~edge], ~seen[0][~edge]), s["z"]
        hides.append(inside.any())
        if np.isfinite(s["naive_x"]):
            naive.append(abs(s["naive_x"]))
    assert v["sweep_pmax"] == max(s["poly_max"] for s in d["sweep"])
    assert v["naive_max"] == max(naive) > 10 * v["sweep_pmax"]  # what the picture contrasts
    assert v["n_sweep"] == len(d["sweep"]) and all(hides)
    assert 0 < ex["info"].occlusion < 1


def test_step7_count_equals_brute_force(made):
    """The counted visible luxels (popcount of the scanned rows) are exactly the brute-force visible luxels."""
    d = step(7).data
    sc, ref, info, setup = d["scan"], d["reference"], d["info"], d["setup"]
    assert len(info.polygons) >= 2
    assert sc["n_visible"] == int(ref.sum()) == int(info.visible.sum())
    assert np.array_equal(sc["visible"], ref)
    assert sc["popcount"].sum() == sc["n_visible"]
    assert info.occlusion == pytest.approx(1 - sc["n_visible"] / sc["n_luxels"])
    assert step(7).made.values["differ"] == 0
    # the union of the per-polygon masks, ANDed out of the light, is the final row
    union = np.bitwise_or.reduce(sc["masks"], axis=0)
    assert np.array_equal(sc["light"] & ~union, sc["after"][-1])
    # a second brute-force check on the same point, through the api
    assert setup.occlusion_from_visible(ref[None])[0] == pytest.approx(info.occlusion)


def test_step8_exact_pixels_are_exact(made):
    """Pixels marked as computed exactly at S = 8 carry exactly the S = 1 occlusion, and they are few."""
    d = step(8).data
    res, exact = d["result"], d["exact"]
    computed = res.passes[0] != 0
    assert computed.sum() > 0 and computed.sum() < 0.5 * (res.surface >= 0).sum()
    assert np.array_equal(res.occlusion[0][computed], exact.occlusion[0][computed])


def test_step9_live_measurement(made):
    """S = 1 has no error for any B; B never changes the error (speed is the benchmarks' business, not a test's)."""
    d = step(9).data
    rows = {(r["S"], r["B"]): r for r in d["rows"]}
    assert rows[(1, 64)]["rms_occlusion_error"] == 0.0
    assert rows[(1, 16)]["rms_occlusion_error"] == 0.0  # B changes the time only, never the image
    assert rows[(16, 64)]["rms_occlusion_error"] == rows[(16, 16)]["rms_occlusion_error"]
    assert all(r["seconds"] > 0 for r in rows.values())


def _by_gid(ax, gid):
    found = [a for a in ax.get_children() if a.get_gid() == gid]
    assert len(found) == 1, gid
    return found[0]


def test_step2_to_7_draw_the_light_buffer(made):
    """Steps 2-7 are about the paper's light buffer: what they explain is that engine's walk."""
    for k in (2, 3, 4):
        assert step(k).data["setup"].engine == "lightbuffer", k
    assert step(5).data["example"]["info"].engine == "lightbuffer"
    assert step(6).data["example"]["info"].engine == "lightbuffer"
    assert step(7).data["info"].engine == "lightbuffer" and step(7).data["setup"].engine == "lightbuffer"


def test_step10_clusters_beside_the_light_buffer(made):
    """Step 10: its numbers are each engine's own walk for the point (recomputed here on fresh setups), its
    panels draw exactly those polygons and outlines, the luxels they leave visible are the brute-force ones,
    and every filled cluster really faces the point one way and hides, by its outline's winding number,
    exactly the luxels its triangles hide (brute force on the cluster alone)."""
    from lightbuffer_viz.engine.reference import reference_visibility

    d, v = step(10).data, step(10).made.values
    scene, point = d["scene"], d["point"]
    lbuf = lb.ShadowSetup(scene, 0, 64, engine="lightbuffer")
    clus = lb.ShadowSetup(scene, 0, 64, engine="clusters")
    il, ic = lbuf.explain(point), clus.explain(point)
    ref = lb.visible_luxels(scene, [point], method="reference")[0]
    assert np.array_equal(il.visible, ref) and np.array_equal(ic.visible, ref)
    assert 0 < ic.occlusion < 1 and v["vis"] == int(ref.sum()) and v["n_lux"] == ref.size
    assert v["n_tri"] == len(clus.tris_world) == scene.n_triangles and 95_000 < v["n_sphere"] < 105_000
    # the caption's numbers
    assert v["lb_cand"] == len(il.candidates) and v["lb_scan"] == len(il.scanned) == il.stats[2]
    assert v["nodes"] == len(ic.nodes) == ic.stats[STAT_NODES]
    assert v["clusters"] == len(ic.clusters) == ic.stats[STAT_CLUSTERS] > 0
    assert v["edges"] == sum(len(o) for o in ic.cluster_outlines) == ic.stats[STAT_EDGES]
    assert v["in_clusters"] == sum(len(t) for t in ic.cluster_triangles)
    assert v["leaf"] == len(ic.candidates) and v["leaf_scan"] == len(ic.scanned) == ic.stats[2]
    assert v["cl_hid"] == int(ic.cluster_hid.sum())
    # what the title claims: thousands of triangles against a few polygons
    assert v["lb_scan"] >= 1000 and 10 * (v["clusters"] + v["leaf_scan"]) < v["lb_scan"]
    # the panels draw exactly the engines' polygons and outlines
    ax1, ax2, _ = d["axes"]
    left = _by_gid(ax1, "lightbuffer_triangles").get_paths()
    assert len(left) == len(il.scanned)
    for k in (0, len(left) - 1):
        assert np.allclose(left[k].vertices[:len(il.polygons[k])], il.polygons[k])
    segs = np.asarray(_by_gid(ax2, "cluster_outlines").get_segments())
    assert np.allclose(segs, np.vstack(ic.cluster_outlines))
    leaf = [p.vertices[:len(q)] for p, q in zip(_by_gid(ax2, "leaf_triangles").get_paths(), ic.polygons)]
    assert len(leaf) == len(ic.scanned)
    # (triangles the walk tested against a few luxels' segments: drawn by their images)
    tested = [p.vertices[:len(q)] for p, q in zip(_by_gid(ax2, "tested_triangles").get_paths(), ic.tested_polygons)]
    assert len(tested) == len(ic.tested)
    leaf += tested
    # ... and what the middle panel drew hides exactly the hidden luxels: nonzero winding of each drawn outline
    # (split per cluster) or inside a drawn leaf triangle
    ends = np.cumsum([len(o) for o in ic.cluster_outlines])[:-1]
    lux2 = clus.light.luxel_offsets()
    assert np.array_equal(covered(lux2, np.split(segs, ends), leaf), ~ref)
    # each filled cluster: between the light's plane and the point's depth plane, facing the point one way, and
    # its outline's winding number is nonzero exactly where one of its triangles cuts the segment to a luxel
    f = clus.frame
    d_p = float((point - f.center) @ f.w)
    lux = clus.light.luxel_positions()
    out = np.empty((1, len(lux)), bool)
    for tris, outline in zip(ic.cluster_triangles, ic.cluster_outlines):
        t = clus.tris_world[tris]
        depth = (t - f.center) @ f.w
        assert depth.min() > 0 and depth.max() < d_p
        side = np.einsum("ij,ij->i", np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), point - t[:, 0])
        assert np.all(side > 0) or np.all(side < 0)
        reference_visibility(point[None], lux, np.ascontiguousarray(t), f.center, f.w, out)
        assert np.array_equal(covered(lux2, [outline]), ~out[0])
    # the 3-D panel's colours: the cluster each triangle was filled with, leaf triangles apart
    role = d["role"]
    assert np.count_nonzero(role >= 0) == v["in_clusters"] and np.count_nonzero(role == -2) == v["leaf"]
    # the timing points: penumbra points where the two engines agree as often as the caption says
    timed = d["timed"]
    assert len(timed) == v["n_pts"] >= 200
    vc, vl = clus.visible(timed), lbuf.visible(timed)
    assert v["agree"] == int(np.count_nonzero(np.all(vc == vl, axis=1))) >= len(timed) - 2  # (ties aside)
    occ = clus.occlusion_from_visible(vc)
    assert np.all((occ > 0) & (occ < 1))
    sub = timed[:: len(timed) // 8]
    assert np.array_equal(clus.reference_visible(sub), vc[:: len(timed) // 8])
    assert v["t_lb"] > 0 and v["t_cl"] > 0 and v["speedup"] == pytest.approx(v["t_lb"] / v["t_cl"])


def test_step10_tint_is_the_nonzero_winding_region():
    """The tint step 10 draws for a cluster (``nonzero_path``, filled by matplotlib's Agg) covers exactly the
    points its edges wind around: the union of two squares of one orientation, a ring for opposite ones, in
    whatever order the edges come."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import PathPatch

    from apps.teaching.steps_clusters import nonzero_path

    def square(r, reverse=False):
        p = np.array([[-r, -r], [r, -r], [r, r], [-r, r]], float)[::-1 if reverse else 1]
        return np.stack([p, np.roll(p, -1, axis=0)], axis=1)

    rng = np.random.default_rng(4)
    q = rng.uniform(-2.9, 2.9, (400, 2))
    q = q[np.min(np.abs(np.abs(q)[:, :, None] - [1.0, 2.0]), axis=(1, 2)) > 0.05]  # off the edges
    for edges in (np.vstack([square(2), square(1)]), np.vstack([square(2), square(1, True)])):
        edges = edges[rng.permutation(len(edges))]
        fig = Figure(figsize=(3, 3), dpi=100)
        FigureCanvasAgg(fig)
        ax = fig.add_axes([0, 0, 1, 1])
        ax.set_xlim(-3, 3)
        ax.set_ylim(-3, 3)
        ax.set_axis_off()
        ax.add_patch(PathPatch(nonzero_path(edges), facecolor="black", edgecolor="none"))
        fig.canvas.draw()
        img = np.asarray(fig.canvas.buffer_rgba())[..., 0]
        filled = img[((3 - q[:, 1]) / 6 * 300).astype(int), ((q[:, 0] + 3) / 6 * 300).astype(int)] < 128
        assert np.array_equal(filled, covered(q, [edges]))


def test_step11_a_distant_light_is_a_virtual_finite_light_per_point(made):
    """Step 11: its numbers are the engine's walk for the point under the distant light (recomputed on a fresh
    setup), the virtual light on d = 0 is (a_p, b_p) + d_p τ for p and for q, the visible luxels are the rays'
    (no far end), and the bottom panels draw the engine's polygons: in τ on the right, moved to d = 0 in the
    middle, and what they hold is exactly the hidden luxels."""
    d, v = step(11).data, step(11).made.values
    scene, point, second = d["scene"], d["point"], d["second"]
    sun = lb.ShadowSetup(scene)
    info = sun.explain(point)
    ref = sun.reference_visible(point[None])[0]
    lt = sun.light
    assert lt.is_distant and v["angle"] == lt.angular_diameter and v["n_lux"] == lt.n_luxels == ref.size
    assert np.array_equal(info.visible, ref) and v["vis"] == v["ref"] == int(ref.sum())
    assert 0 < v["occ"] < 1 and v["occ"] == pytest.approx(lb.occlusion(scene, [point])[0])
    assert v["nodes"] == len(info.nodes) == info.stats[STAT_NODES]
    assert v["clusters"] == len(info.clusters) == info.stats[STAT_CLUSTERS] and v["leaf"] == len(info.candidates)
    # the virtual lights: the sun's disk scaled by the point's depth and moved under it
    f = sun.frame
    tan_a = np.tan(np.radians(lt.angular_diameter / 2))
    for x, (ka, kb, kd, kr) in ((point, ("ap", "bp", "dp", "rp")), (second, ("aq", "bq", "dq", "rq"))):
        a, b, dd = (x - f.center) @ f.u, (x - f.center) @ f.v, (x - f.center) @ f.w
        assert (v[ka], v[kb], v[kd]) == pytest.approx((a, b, dd), abs=1e-9 * scene.size)
        assert v[kr] == pytest.approx(dd * tan_a, rel=1e-12)
        np.testing.assert_allclose(sun.explain(x).virtual_luxels, [a, b] + dd * lt.luxel_offsets(), atol=1e-9)
    assert v["dq"] < v["dp"] and np.hypot(v["aq"] - v["ap"], v["bq"] - v["bp"]) > 1.0  # another depth and place
    # under the finite disk from the same point: that engine's own count
    fin = lb.ShadowSetup(d["finite_scene"])
    vf = fin.reference_visible(point[None])[0]
    assert v["vis_f"] == int(fin.explain(point).visible.sum()) == int(vf.sum()) and v["n_lux_f"] == vf.size
    # the bottom panels: the engine's polygons in τ (right) and on d = 0 (middle); what they hold is the hidden luxels
    _, _, _, ax4, ax5 = d["axes"]
    polys = [q for q in info.polygons + info.tested_polygons if len(q) >= 3]
    drawn = [p.vertices[:len(q)] for p, q in zip(_by_gid(ax5, "tangent_polygons").get_paths(), polys)]
    assert len(drawn) == len(polys) and all(np.allclose(p, q) for p, q in zip(drawn, polys))
    seg5 = np.asarray(_by_gid(ax5, "tangent_outlines").get_segments()).reshape(-1, 2, 2)
    if info.cluster_outlines:
        assert np.allclose(seg5, np.vstack(info.cluster_outlines))
    ends = np.cumsum([len(o) for o in info.cluster_outlines])[:-1]
    tau = lt.luxel_offsets()
    assert np.array_equal(covered(tau, np.split(seg5, ends) if len(seg5) else [], drawn), ~ref)
    moved = [p.vertices[:len(q)] for p, q in zip(_by_gid(ax4, "virtual_polygons").get_paths(), polys)]
    dp = v["dp"]
    assert all(np.allclose(m, [v["ap"], v["bp"]] + dp * np.asarray(q)) for m, q in zip(moved, polys))
    seg4 = np.asarray(_by_gid(ax4, "virtual_outlines").get_segments()).reshape(-1, 2, 2)
    assert np.array_equal(covered(info.virtual_luxels, np.split(seg4, ends) if len(seg4) else [], moved), ~ref)


# ------------------------------------------------------------------ without -o: windows, one after another
def test_without_out_dir_each_step_opens_windows(monkeypatch, capsys):
    """run_steps(out_dir=None) shows the picture, plays the animation and opens the 3-D scene (no files).

    ``plt.show`` and ``Plotter.show`` are replaced by recorders (a real window would wait to be closed);
    what would be shown is checked instead: window titles, the animation's frames, the 3-D plotter.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pyvista as pv

    shown, scenes = [], []

    def fake_show(*_a, **_k):
        for n in plt.get_fignums():
            fig = plt.figure(n)
            fig.canvas.draw()  # what a window would paint first (and the animation's first frame)
            shown.append((fig.canvas.manager.get_window_title(), fig.axes[0].images[0].get_array().shape))
        plt.close("all")

    monkeypatch.setattr(plt, "show", fake_show)
    monkeypatch.setattr(pv.Plotter, "show", lambda self, *a, **k: scenes.append(self))
    assert run_steps([2], out_dir=None) == []
    titles = [t for t, _ in shown]
    assert any("step 2 (picture)" in t for t in titles) and any("step 2 (animation)" in t for t in titles)
    assert len(scenes) == 1  # step 2 has a 3-D scene to turn around
    assert "Step 2: " + step(2).title in capsys.readouterr().out
