"""The one registry of views (lightbuffer_viz.views): the CLI's choices and dispatch come from it, its inputs are
what the CLI computes, and the views (lightbuffer_viz/viz) only draw (no occlusion, field or render in them)."""

import argparse
import ast
import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz import config, views
from lightbuffer_viz.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[1]
SPHERE = ROOT / "data" / "scenes" / "sphere_on_plane.toml"
VIZ = ROOT / "lightbuffer_viz" / "viz"

#: what computes occlusion, fields or renders: the views must neither import (at run time) nor call these
COMPUTE_NAMES = {"ShadowSetup", "scene_field", "occlusion_field", "render", "occlusion", "visible_luxels",
                 "penumbra_point", "uniform_field"}
#: methods that run an engine (``setup.explain(point)``, ``setup.rows(points)``)
COMPUTE_METHODS = {"explain", "rows", "occlusion_from_rows", "reference_visible"}


def _choices(parser, command, option="--view"):
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return list(next(a for a in sub.choices[command]._actions if option in a.option_strings).choices)


def test_cli_view_choices_are_the_registry():
    names = list(views.VIEWS)
    assert names == views.view_names() and len(names) == len(set(names)) == 9
    parser = build_parser()
    assert _choices(parser, "view") == names
    assert _choices(parser, "gui") == names
    for name, spec in views.VIEWS.items():
        assert spec.name == name and spec.title.lower() == name and spec.description
    with pytest.raises(lb.LbvizError, match="unknown view 'nope': the views are classification, heatmap"):
        views.view("nope")


def test_one_set_of_defaults():
    """``lbviz view``'s defaults are the registry's; B is the library's everywhere (no view hard-codes 64)."""
    import inspect

    from lightbuffer_viz.settings import RenderSettings
    from lightbuffer_viz.viz import lightbuffer_view, luxels_view

    o = views.ViewOptions()
    assert o.lb_resolution == config.DEFAULT_LB_RESOLUTION and o.render == RenderSettings() and o.light == 0
    args = build_parser().parse_args(["view", str(SPHERE), "--view", "heatmap"])
    assert args.lb == o.lb_resolution and args.sampling == o.render.sampling and args.light == o.light
    for f in (lightbuffer_view.lightbuffer_plotter, luxels_view.luxels_plotter):
        assert "lb_resolution" not in inspect.signature(f).parameters  # B is the setup's, made by the caller


class _Spy:
    """Wraps a view's ``inputs``: records what it returned (the inputs ``lbviz view`` drew)."""

    def __init__(self, inputs):
        self.inputs, self.calls = inputs, []

    def __call__(self, scene, options, cache):
        out = self.inputs(scene, options, cache)
        self.calls.append((options, out))
        return out


def _spy_on(monkeypatch, name):
    spy = _Spy(views.VIEWS[name].inputs)
    monkeypatch.setitem(views.VIEWS, name, dataclasses.replace(views.VIEWS[name], inputs=spy))
    return spy


def test_cmd_view_draws_the_registry_inputs(tmp_path, monkeypatch, capsys):
    """``lbviz view --view lightbuffer`` goes through the registry, and its walk is the light buffer's own,
    computed here independently on a fresh setup."""
    scene = lb.load_scene(SPHERE)
    point = views.penumbra_point(scene, 0)
    spy = _spy_on(monkeypatch, "lightbuffer")
    out = tmp_path / "lb.png"
    assert main(["view", str(SPHERE), "--view", "lightbuffer", "--lb", "16", "--point",
                 *(repr(float(x)) for x in point), "-o", str(out)]) == 0
    assert out.exists() and f"wrote {out}" in capsys.readouterr().out
    (options, inputs), = spy.calls
    assert options.lb_resolution == 16 and np.array_equal(inputs.point, point)
    assert inputs.setup.engine == "lightbuffer" and inputs.setup.lb_resolution == 16
    want = lb.ShadowSetup(scene, 0, 16, engine="lightbuffer").explain(point)
    for attr in ("visible", "candidates", "scanned", "covering", "regions", "neighbourhood"):
        np.testing.assert_array_equal(getattr(inputs.explanation, attr), getattr(want, attr), err_msg=attr)
    assert inputs.explanation.occlusion == pytest.approx(lb.occlusion(scene, [point])[0], abs=1e-12)


def test_cmd_view_field_is_lbviz_field(tmp_path, monkeypatch, capsys):
    """The heatmap view draws the field ``lbviz field`` writes, vertex for vertex."""
    import pyvista as pv

    spy = _spy_on(monkeypatch, "heatmap")
    assert main(["view", str(SPHERE), "--view", "heatmap", "-o", str(tmp_path / "h.png")]) == 0
    assert main(["field", str(SPHERE), "-o", str(tmp_path / "f.vtp"), "--no-png"]) == 0
    (_, inputs), = spy.calls
    written = pv.read(tmp_path / "f.vtp")
    assert inputs.field.n_points == written.n_points
    np.testing.assert_allclose(np.asarray(inputs.field.points), np.asarray(written.points))
    np.testing.assert_allclose(inputs.field["occlusion_0"], written["occlusion_0"])


def test_gui_uniform_field_is_lbviz_field_uniform(tmp_path, capsys):
    """The GUI's uniform field (its model, no Qt) has the vertices of ``lbviz field --uniform`` (one default edge,
    ``config.FIELD_UNIFORM_EDGE``); the scene's camera is made small, which changes the render, not the field."""
    from apps.gui import model

    scene = lb.load_scene(SPHERE)
    small = dataclasses.replace(scene, camera=dataclasses.replace(scene.camera, width=32, height=32))
    settings = model.Settings(field_mode="uniform")
    assert settings.field_edge == config.FIELD_UNIFORM_EDGE
    res = model.compute(small, settings)
    assert main(["field", str(SPHERE), "--uniform", "-o", str(tmp_path / "u.vtp"), "--no-png"]) == 0
    m = re.search(r"([0-9,]+) receiver vertices, uniform", capsys.readouterr().out)
    assert m and res.field.n_points == int(m.group(1).replace(",", "")) > 1000


# ------------------------------------------------------------------ the views only draw
def _runtime_nodes(tree):
    """Every node of ``tree`` outside ``if TYPE_CHECKING:`` blocks (imports there are for annotations only)."""
    out, todo = [], [tree]
    while todo:
        node = todo.pop()
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
            todo.extend(node.orelse)
            continue
        out.append(node)
        todo.extend(ast.iter_child_nodes(node))
    return out


def compute_uses(source):
    """``(line, what)`` of every run-time import of :data:`COMPUTE_NAMES` and every call of one of them or of
    :data:`COMPUTE_METHODS` in ``source`` (``plotter.render()`` draws: an attribute ``render`` is allowed)."""
    found = []
    for node in _runtime_nodes(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            found += [(node.lineno, f"import {a.name}") for a in node.names if a.name in COMPUTE_NAMES]
        elif isinstance(node, ast.Call):
            f = node.func
            if isinstance(f, ast.Name) and f.id in COMPUTE_NAMES:
                found.append((node.lineno, f"call {f.id}"))
            elif isinstance(f, ast.Attribute) and f.attr in COMPUTE_METHODS | (COMPUTE_NAMES - {"render"}):
                found.append((node.lineno, f"call .{f.attr}"))
    return found


def test_the_scanner_finds_computation():
    """The check below can fail: it finds each way a view could compute."""
    src = ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from ..api import ShadowSetup\n"
           "from ..api import ShadowSetup\nfrom ..fields import scene_field\n"
           "def f(scene, p):\n    s = ShadowSetup(scene)\n    s.explain(p)\n    s.rows(p)\n"
           "    scene_field(scene)\n    render(scene)\n    p.render()\n    lb.occlusion(scene, p)\n")
    assert {w for _, w in compute_uses(src)} == {"import ShadowSetup", "import scene_field", "call ShadowSetup",
                                                 "call .explain", "call .rows", "call scene_field", "call render",
                                                 "call .occlusion"}
    assert compute_uses("def f(p):\n    p.render()\n") == []


@pytest.mark.parametrize("path", sorted(VIZ.glob("*.py")), ids=lambda p: p.name)
def test_views_do_not_compute(path):
    assert compute_uses(path.read_text()) == [], f"{path.name} computes; move it to lightbuffer_viz/views.py"
