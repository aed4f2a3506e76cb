"""Every view of ``lbviz view`` reads at a glance: no text overlaps other text, a colour bar or a legend, nothing
leaves the window, and legends stay off what they explain (issue 15, "pictures that read at a glance").

Each view is built as ``lbviz view`` builds it (``cmd_view``), at its default window size, on the shipped
scenes; the boxes are measured from the rendered pixels (tests/text_layout.py), not from where the views
meant to put their text.
"""

import numpy as np
import pytest

pv = pytest.importorskip("pyvista")

import lightbuffer_viz as lb  # noqa: E402
from lightbuffer_viz.fields import scene_field  # noqa: E402
from lightbuffer_viz.render import RenderSettings, render  # noqa: E402
from tests.text_layout import covered_fraction, overlaps, vtk_actor_mask, vtk_boxes, vtk_content_mask  # noqa: E402

LB = 64  # lbviz view's --lb default
SCENES = ("paper_like", "lamp_in_room")
VIEWS = ("classification", "heatmap", "lightbuffer", "luxels", "sampling", "render", "wireframe", "anaglyph")
CURVED = "paper_like"  # a scene with curved receivers (B-spline patches), for the terminator view


@pytest.fixture(scope="module")
def inputs():
    """Per scene, lazily: the scene, its refined field, its render (computed once for the module)."""
    cache = {}

    def get(name, what):
        key = (name, what)
        if key not in cache:
            scene = cache.setdefault((name, "scene"), lb.load_scene(name))
            if what == "field":
                cache[key] = scene_field(scene, LB)[0]
            elif what == "faceted":
                cache[key] = scene_field(scene, LB, terminator="none")[0]
            elif what == "result":
                cache[key] = render(scene, RenderSettings(sampling=8, lb_resolution=LB))
        return cache[key]
    return get


# one builder per view, as cmd_view builds it (default window sizes)
def build_classification(get, name):
    from lightbuffer_viz.viz.classification import classification_plotter
    return classification_plotter(get(name, "scene"), get(name, "field"), light=0)


def build_heatmap(get, name):
    from lightbuffer_viz.viz.heatmap import heatmap_plotter
    return heatmap_plotter(get(name, "scene"), get(name, "field"))


def build_lightbuffer(get, name):
    from lightbuffer_viz.viz.lightbuffer_view import lightbuffer_plotter
    return lightbuffer_plotter(get(name, "scene"), light=0, lb_resolution=LB)


def build_luxels(get, name):
    from lightbuffer_viz.viz.luxels_view import luxels_plotter
    return luxels_plotter(get(name, "scene"), light=0, lb_resolution=LB)


def build_sampling(get, name):
    from lightbuffer_viz.viz.sampling import sampling_plotter
    return sampling_plotter(get(name, "result"), light=0)


def build_render(get, name):
    from lightbuffer_viz.viz.render_view import render_plotter
    return render_plotter(get(name, "scene"), result=get(name, "result"), field=get(name, "field"))


def build_terminator(get, name):
    from lightbuffer_viz.viz.heatmap import terminator_plotter
    return terminator_plotter(get(name, "scene"), get(name, "faceted"), get(name, "field"), light=0)


def build_wireframe(get, name):
    from lightbuffer_viz.viz.wireframe import subdivision_wireframe
    return subdivision_wireframe(get(name, "scene"))


def build_anaglyph(get, name):
    from lightbuffer_viz.viz.wireframe import anaglyph_wireframe
    return anaglyph_wireframe(get(name, "scene"))


BUILDERS = {v: globals()[f"build_{v}"] for v in (*VIEWS, "terminator")}
CASES = [(v, s) for s in SCENES for v in VIEWS] + [("terminator", CURVED)]


def _own_strip(a, b):
    """A colour bar's strip and its own tick labels touch by design, and so do two axes of one panel at
    their common corner."""
    (pa, _, ka), (pb, _, kb) = a.rpartition("/"), b.rpartition("/")
    if pa == pb and {ka, kb} == {"bar", "labels"}:
        return True
    ra, rb = a.split(":")[0], b.split(":")[0]
    return ra == rb and a.split(":")[1].startswith("axis_") and b.split(":")[1].startswith("axis_")


def check_layout(p):
    """The boxes of every overlay: none overlaps another, a colour bar's title clears its labels by 2 px,
    each lies inside the window.  Returns the boxes."""
    boxes = vtk_boxes(p)
    assert len(boxes) >= 1
    w, h = p.window_size
    for b in boxes:
        assert b.x0 >= 0 and b.y0 >= 0 and b.x1 <= w and b.y1 <= h, f"{b} leaves the {w} x {h} window"
    bad = [(a, b) for a, b in overlaps(boxes) if not _own_strip(a, b)]
    assert bad == [], f"overlapping: {bad}"
    by = {b.label: b for b in boxes}
    for label, b in by.items():
        if label.endswith("/title"):
            labels = by.get(label[:-len("title")] + "labels")
            if labels is not None:
                assert not b.intersects(labels, gap=2), f"{label} closer than 2 px to its labels"
    return boxes


@pytest.mark.parametrize("view,name", CASES, ids=[f"{v}-{s}" for v, s in CASES])
def test_no_text_overlaps(inputs, view, name):
    p = BUILDERS[view](inputs, name)
    try:
        boxes = check_layout(p)
        if view == "classification":
            # the legend is in the overview panel: it covers none of the main view's receivers (their shadows)
            legend = next(b for b in boxes if b.label.startswith("r1:legend"))
            assert covered_fraction(vtk_content_mask(p, renderers=(0,)), legend) == 0.0
            assert covered_fraction(vtk_content_mask(p, renderers=(1,)), legend) <= 0.05
        if view == "luxels":
            # the legend covers (almost) none of the projected occluders, clipped to the light's window
            for col in (0, 1):
                legend = next(b for b in boxes if b.label.startswith(f"r{col}:legend"))
                mask = vtk_actor_mask(p, ("occluders", "occluder_edges", "tested", "tested_edges",
                                          "cluster_outlines"), renderer=col)
                assert covered_fraction(mask, legend) <= 0.01
        if view in ("heatmap", "terminator", "lightbuffer"):
            # the colour bars' labels are round: 0, 0.2, ... 1 for occlusion; whole numbers for counts
            for r in p.renderers:
                for a in r.actors.values():
                    if a.IsA("vtkScalarBarActor"):
                        assert a.GetUseCustomLabels()
                        ticks = np.array([a.GetCustomLabels().GetValue(i)
                                          for i in range(a.GetCustomLabels().GetNumberOfTuples())])
                        if view == "lightbuffer":
                            assert np.array_equal(ticks, np.round(ticks)) and ticks[0] == 0
                        else:
                            np.testing.assert_allclose(ticks, np.linspace(0, 1, 6), atol=1e-12)
    finally:
        p.close()


def test_render_view_frames_both_halves_alike(inputs):
    """The render view's 3-D half shows the scene at the size of the image beside it: the content's height
    in each panel agrees within a few per cent (lamp_in_room: the room fills both)."""
    p = build_render(inputs, "lamp_in_room")
    try:
        w = p.window_size[0]
        rows = []
        for k in (0, 1):
            mask = vtk_actor_mask(p, ("image",) if k == 0 else ("receivers",), renderer=k)
            half = mask[:, :w // 2] if k == 0 else mask[:, w // 2:]
            ys = np.nonzero(half.any(axis=1))[0]
            rows.append((ys[0], ys[-1]))
        # the image's top and bottom rows against the 3-D content's (which runs past the image: a few px)
        (a0, a1), (b0, b1) = rows
        assert abs(a0 - b0) <= 0.03 * p.window_size[1] or b0 <= a0
        assert abs(a1 - b1) <= 0.03 * p.window_size[1] or b1 >= a1
    finally:
        p.close()
