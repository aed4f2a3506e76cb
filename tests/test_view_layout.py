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
from lightbuffer_viz.views import ViewOptions, draw_view, view_names  # noqa: E402
from tests.text_layout import check_layout, covered_fraction, vtk_actor_mask, vtk_content_mask  # noqa: E402

SCENES = ("paper_like", "lamp_in_room")
VIEWS = tuple(v for v in view_names() if v != "terminator")
CURVED = "paper_like"  # a scene with curved receivers (B-spline patches), for the terminator view
CASES = [(v, s) for s in SCENES for v in VIEWS] + [("terminator", CURVED)]


@pytest.fixture(scope="module")
def build():
    """Draw view ``(view, scene)`` through the registry, as ``lbviz view`` does, with lbviz view's defaults
    (ViewOptions()) at the view's default window size; each scene's field and render are computed once."""
    scenes, caches = {}, {}

    def make(view, name):
        scene = scenes.setdefault(name, lb.load_scene(name))
        return draw_view(view, scene, ViewOptions(), cache=caches.setdefault(name, {}))
    return make


@pytest.mark.parametrize("view,name", CASES, ids=[f"{v}-{s}" for v, s in CASES])
def test_no_text_overlaps(build, view, name):
    p = build(view, name)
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


def test_render_view_frames_both_halves_alike(build):
    """The render view's 3-D half shows the scene at the size of the image beside it: the content's height
    in each panel agrees within a few per cent (lamp_in_room: the room fills both)."""
    p = build("render", "lamp_in_room")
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
