"""``lbviz field``: files, their contents against the reference, the heatmap, and bad input."""

from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz import config
from lightbuffer_viz.cli import main
from lightbuffer_viz.io import atomic_path

DATA = Path(__file__).resolve().parent.parent / "data"
SPHERE = DATA / "scenes" / "sphere_on_plane.toml"


def test_field_writes_vtp_matching_the_reference_and_a_heatmap(tmp_path, capsys):
    import pyvista as pv

    from tests.test_fields import smooth_reference

    out = tmp_path / "out" / "field.vtp"
    assert main(["field", str(SPHERE), "-o", str(out), "--max-edge", "0.4"]) == 0
    printed = capsys.readouterr().out
    assert "occlusion" in printed and "JIT" in printed and "leaf triangles/point" in printed
    field = pv.read(out)
    for name in ("occlusion", "state", "occlusion_0", "state_0"):
        assert name in field.point_data, name
    occ = np.asarray(field.point_data["occlusion"])
    # independent check: brute force at the documented receiver points (vertex + offset * normal)
    scene = lb.load_scene(SPHERE)
    # (each receiving mesh is lifted by 1e-4 of its own diagonal, recorded per vertex in receiver_offset)
    lift = np.asarray(field.point_data["receiver_offset"])
    own = {round(config.RECEIVER_OFFSET * float(np.linalg.norm(np.ptp(m.vertices, axis=0))), 15)
           for m in scene.meshes if m.receives_shadows}
    assert {round(float(x), 15) for x in np.unique(lift)} <= own
    pts = np.asarray(field.points) + lift[:, None] * np.asarray(field.point_data["Normals"])
    flat = np.asarray(field.point_data["curved"]) == 0  # (curved faces: the terminator treatment's points)
    assert flat.mean() > 0.3 and np.array_equal(np.asarray(field.point_data["query_points"])[flat], pts[flat])
    ref = smooth_reference(scene, field, 0, "reference")
    assert np.mean(occ == ref) > 0.999  # equal but for tie pairs
    assert np.max(np.abs(occ - ref)) <= 2 / scene.lights[0].n_luxels
    state = np.asarray(field.point_data["state"])
    assert np.array_equal(state, lb.occlusion_state(occ))
    assert {0, 1, 2} <= set(np.unique(state))
    # the heatmap: written beside the .vtp, with both shadow (dark) and lit (light) pixels
    img = iio.imread(out.with_suffix(".png"))
    assert img.ndim == 3 and img.shape[0] >= 400 and img.shape[1] >= 400
    lum = img[..., :3].mean(axis=2)
    assert (lum < 40).mean() > 0.005 and (lum > 200).mean() > 0.2
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")]  # no temporary files left


@pytest.mark.parametrize("text, field", [
    ("[[meshes]]\nprimitive = 'sphere'\nradius = 1.0\ncolour = 3\n", "colour"),
    ("[[meshes]]\nprimitive = 'sphere'\nradius = nan\n", "radius"),
    ("[[meshes]]\nprimitive = 'plane'\n[[lights]]\nshape = 'disk'\nradius = 1\ncenter = [0,0,5]\n"
     "aim = [0,0,0]\nluxels = 65\n", "luxels"),
])
def test_bad_scene_gives_one_clear_line_and_writes_nothing(tmp_path, capsys, text, field):
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    out = tmp_path / "out"
    assert main(["field", str(bad), "-o", str(out / "field.vtp")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("lbviz: error:") and "bad.toml" in err and field in err
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert not out.exists() or not any(out.iterdir())


def test_atomic_path_leaves_nothing_when_writing_fails(tmp_path):
    target = tmp_path / "x.vtp"
    target.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("boom")
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["x.vtp"]


def test_render_writes_png_and_npz_and_reports_the_error(tmp_path, capsys):
    out = tmp_path / "r" / "render.png"
    assert main(["render", str(SPHERE), "-o", str(out), "--sampling", "8", "--compare-exact"]) == 0
    printed = capsys.readouterr().out
    for word in ("depth buffer", "occlusion (adaptive)", "shading", "exact occlusion evaluations",
                 "CIEDE2000", "lit<->umbra swaps: 0"):
        assert word in printed, word
    img = iio.imread(out)
    scene = lb.load_scene(SPHERE)
    assert img.shape == (scene.camera.height, scene.camera.width, 3)
    data = np.load(out.with_suffix(".npz"))
    occ, state, passes = data["occlusion_0"], data["state_0"], data["passes_0"]
    assert occ.shape == img.shape[:2] and np.array_equal(state, lb.occlusion_state(occ).reshape(occ.shape))
    assert 0 < np.count_nonzero(passes) < 0.2 * passes.size  # computed exactly only in places
    assert np.array_equal(data["image"], img)


@pytest.mark.parametrize("flag, value, field", [("--sampling", "0", "sampling"), ("--lb", "300", "lb_resolution"),
                                                ("--luxels", "65", "luxels"), ("--supersample", "9", "supersample")])
def test_render_refuses_bad_settings_and_writes_nothing(tmp_path, capsys, flag, value, field):
    """The option is checked where it is parsed (named, with what is allowed), before the scene is read."""
    out = tmp_path / "r"
    with pytest.raises(SystemExit) as e:
        main(["render", str(SPHERE), "-o", str(out / "x.png"), flag, value])
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert e.value.code == 2 and err.startswith("lbviz render: error: argument") and flag in err and "must be" in err
    assert not out.exists() or not any(out.iterdir())
    # the same setting from Python is refused by RenderSettings, naming the field
    from lightbuffer_viz.render import RenderSettings

    kwargs = {"sampling": int(value), "lb_resolution": int(value), "luxels": int(value), "supersample": int(value)}
    with pytest.raises(lb.LbvizError, match=field):
        RenderSettings(**{field: kwargs[field]}).validated(str(SPHERE))


@pytest.mark.parametrize("view", ["classification", "heatmap", "lightbuffer", "luxels", "sampling", "render",
                                  "wireframe", "anaglyph", "terminator"])
def test_view_exports_every_view_headless(tmp_path, capsys, view):
    out = tmp_path / f"{view}.png"
    assert main(["view", str(SPHERE), "--view", view, "-o", str(out)]) == 0
    img = iio.imread(out)
    assert img.ndim == 3 and img.shape[0] >= 400 and img.shape[1] >= 600
    assert img[..., :3].std() > 10  # a picture, not a blank window
    assert f"wrote {out}" in capsys.readouterr().out


def test_terminator_view_of_a_scene_without_curved_receivers_says_so(tmp_path, capsys):
    scene = tmp_path / "flat.toml"
    scene.write_text('[[meshes]]\nprimitive = "plane"\nsize = [8.0, 8.0]\n[[meshes]]\nprimitive = "box"\n'
                     'center = [0.0, 0.0, 1.0]\n[[lights]]\nshape = "disk"\ncenter = [1.0, -2.0, 9.0]\nradius = 1.0\n')
    assert main(["view", str(scene), "--view", "terminator", "-o", str(tmp_path / "t.png")]) == 2
    err = capsys.readouterr().err
    assert "--view terminator: no receiving mesh of this scene is curved" in err and "Traceback" not in err
    assert not (tmp_path / "t.png").exists()


def test_field_refines_by_default_and_is_uniform_on_request(tmp_path, capsys):
    """The summary says how the vertices were made; --uniform gives the uniform subdivision's count."""
    from lightbuffer_viz.fields import receiver_count

    out = tmp_path / "f.vtp"
    assert main(["field", str(SPHERE), "-o", str(out), "--no-png"]) == 0
    printed = capsys.readouterr().out
    assert "refined along the shadows from" in printed and "min edge" in printed
    assert main(["field", str(SPHERE), "-o", str(out), "--no-png", "--uniform", "--max-edge", "0.4"]) == 0
    printed = capsys.readouterr().out
    scene = lb.load_scene(SPHERE)
    assert f"{receiver_count(scene, 0.4):,} receiver vertices, uniform" in printed
    assert main(["field", str(SPHERE), "-o", str(out), "--no-png", "--tolerance", "2"]) == 2
    assert "tolerance" in capsys.readouterr().err


def test_gui_without_a_display_says_so(monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["gui", str(DATA / "scenes" / "sphere_on_plane.toml")]) == 2
    err = capsys.readouterr().err
    assert "no display" in err and "xvfb-run" in err


def test_gui_refuses_a_missing_scene_file(capsys):
    assert main(["gui", "no/such/scene.toml"]) == 2
    assert "no/such/scene.toml: no such scene file" in capsys.readouterr().err


def test_teach_writes_a_step_and_refuses_unknown_ones(tmp_path, capsys):
    out = tmp_path / "teach"
    assert main(["teach", "7", "-o", str(out)]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == ["07_scan_conversion.gif", "07_scan_conversion.png", "07_scan_conversion.txt", "README.md"]
    assert iio.imread(out / "07_scan_conversion.png").shape[0] > 300
    assert "Scan conversion" in (out / "README.md").read_text()
    assert main(["teach", "12", "-o", str(out)]) == 2
    assert "step 12 does not exist" in capsys.readouterr().err


def test_field_of_a_scene_without_receivers_is_one_clear_line(tmp_path, capsys):
    text = (DATA / "scenes" / "sphere_on_plane.toml").read_text()
    scene = tmp_path / "none.toml"
    scene.write_text(text.replace("resolution = [1, 1]\n", "resolution = [1, 1]\nreceives_shadows = false\n")
                     .replace("resolution = [48, 24]\n", "resolution = [48, 24]\nreceives_shadows = false\n"))
    out = tmp_path / "f.vtp"
    assert main(["field", str(scene), "-o", str(out)]) == 2
    assert f"{scene}: meshes: no mesh receives shadows" in capsys.readouterr().err
    assert not out.exists()
