"""Bad input and faults (issue 13): the right answer, or one clear refusal naming where and what is allowed.

Classes covered here: degenerate lights (right answer or refused), public entries given arrays of the
wrong shape or type, type mistakes in constructors, the one error hierarchy, interrupted and killed
writes (nothing half-written, results replaced together, stale temporaries cleaned).
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import lightbuffer_viz as lb
from lightbuffer_viz.errors import EngineError, LbvizError, SceneError, ViewError
from lightbuffer_viz.io import atomic_path, atomic_paths
from lightbuffer_viz.scene.primitives import plane

DATA = Path(__file__).resolve().parent.parent / "data"
GROUND = plane(size=(10, 10))
CARD = plane(center=(0.3, 0.1, 2.0), size=(2.0, 1.5))


def refused(fn, kind=LbvizError):
    with pytest.raises(kind) as e:
        fn()
    return str(e.value)


# ------------------------------------------------------------------ 1. degenerate lights
@settings(max_examples=30, deadline=None)
@given(shape=st.sampled_from(["disk", "rect0x0", "rect_w0", "rect_0h"]), g=st.integers(2, 9),
       pattern=st.sampled_from(["grid", "jittered"]))
def test_a_light_of_zero_extent_with_coinciding_luxels_is_refused(shape, g, pattern):
    make = {"disk": lambda: lb.AreaLight.disk((0, 0, 6), (0, 0, 0), 0.0, luxels=g, pattern=pattern),
            "rect0x0": lambda: lb.AreaLight.rectangle((0, 0, 6), (0, 0, 0), 0.0, 0.0, luxels=g, pattern=pattern),
            "rect_w0": lambda: lb.AreaLight.rectangle((0, 0, 6), (0, 0, 0), 0.0, 2.0, luxels=(g, 1)),
            "rect_0h": lambda: lb.AreaLight.rectangle((0, 0, 6), (0, 0, 0), 2.0, 0.0, luxels=(1, g))}[shape]
    msg = refused(make, SceneError)
    assert "light.luxels" in msg and "coincide" in msg and ("luxels = 1" in msg or "[gx, 1]" in msg)


@settings(max_examples=20, deadline=None)
@given(g=st.integers(1, 24), width=st.floats(0.1, 4.0), along_u=st.booleans(),
       pattern=st.sampled_from(["grid", "jittered"]), engine=st.sampled_from(["clusters", "lightbuffer"]))
def test_a_line_light_of_zero_width_equals_the_reference(g, width, along_u, pattern, engine):
    """Zero extent across one axis with one luxel across it is allowed, and exact."""
    w, h, lux = (width, 0.0, (g, 1)) if along_u else (0.0, width, (1, g))
    light = lb.AreaLight.rectangle((0, 0, 6), (0, 0, 0), w, h, luxels=lux, pattern=pattern, seed=g)
    scene = lb.Scene([GROUND, CARD], [light])
    pts = np.c_[np.random.default_rng(g).uniform(-3, 3, (300, 2)), np.full(300, 1e-3)]
    setup = lb.ShadowSetup(scene, engine=engine)
    ref = setup.occlusion_from_visible(setup.reference_visible(pts))
    occ = setup.occlusion(pts)
    assert np.array_equal(occ, ref)
    assert (ref == 1).any() and (ref == 0).any()  # points under the opaque card are in umbra


def test_a_zero_radius_in_a_scene_file_is_refused_naming_the_file_and_field(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('[[meshes]]\nprimitive = "plane"\nsize = [4.0, 4.0]\n'
                 '[[lights]]\nshape = "disk"\ncenter = [0.0, 0.0, 5.0]\nradius = 0.0\nluxels = 8\n')
    msg = refused(lambda: lb.load_scene(f), SceneError)
    assert str(f) in msg and "lights[0].luxels" in msg and "radius 0" in msg
    f.write_text(f.read_text().replace("luxels = 8", "luxels = 1"))
    scene = lb.load_scene(f)  # a point light: allowed
    assert scene.lights[0].is_point


# ------------------------------------------------------------------ 2. arrays of the wrong shape or type
SCENE = lb.Scene([GROUND, CARD], [lb.AreaLight.disk((0, 0, 6), (0, 0, 0), 1.0, luxels=6)])


@settings(max_examples=40, deadline=None)
@given(n=st.integers(0, 5), cols=st.integers(0, 12), dtype=st.sampled_from(["uint64", "float64", "int32", "bool"]),
       ndim=st.sampled_from([1, 2, 3]))
def test_occlusion_from_rows_refuses_what_rows_did_not_make(n, cols, dtype, ndim):
    setup = lb.ShadowSetup(SCENE)
    gy = len(setup.luxels.rows)
    shape = {1: (cols,), 2: (n, cols), 3: (n, cols, 2)}[ndim]
    rows = np.zeros(shape, dtype)
    if dtype == "uint64" and ndim == 2 and cols == gy:
        assert setup.occlusion_from_rows(rows).shape == (n,)  # the right kind is computed (all hidden: 1)
        assert np.all(setup.occlusion_from_rows(rows) == 1.0)
        return
    msg = refused(lambda: setup.occlusion_from_rows(rows), SceneError)
    assert "rows" in msg and f"(N, {gy}) uint64" in msg and str(shape) in msg


def test_public_entries_refuse_wrong_shapes_with_the_argument_named():
    setup = lb.ShadowSetup(SCENE)
    assert "explain: point: expected shape (3,), got (2,)" in refused(lambda: setup.explain([0, 0]))
    assert "points" in refused(lambda: setup.occlusion(np.zeros((4, 2))))
    assert "points" in refused(lambda: lb.occlusion(SCENE, [[0, 0, np.nan]]))
    n = setup.light.n_luxels
    assert "visible" in refused(lambda: setup.occlusion_from_visible(np.zeros((3, n))))  # floats, not bool
    assert f"(N, {n}) bool" in refused(lambda: setup.occlusion_from_visible(np.zeros((3, n + 1), bool)))
    # the right kinds still work
    vis = setup.visible(np.zeros((3, 3)))
    assert np.array_equal(setup.occlusion_from_visible(vis), setup.occlusion(np.zeros((3, 3))))


@settings(max_examples=30, deadline=None)
@given(values=st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.floats(0, 1)), min_size=1,
                       max_size=8))
def test_occlusion_state_refuses_nan_and_values_outside_0_1(values):
    occ = np.array(values)
    if np.all(np.isfinite(occ) & (occ >= 0) & (occ <= 1)):
        state = lb.occlusion_state(occ)
        assert np.array_equal(state, np.where(occ == 0, 0, np.where(occ == 1, 2, 1)))
    else:
        msg = refused(lambda: lb.occlusion_state(occ), SceneError)
        assert "occ" in msg and ("NaN" in msg or "outside [0, 1]" in msg)


# ------------------------------------------------------------------ 6. type mistakes, one hierarchy
def test_scene_constructor_refuses_wrong_types_naming_the_argument():
    light = SCENE.lights[0]
    assert "meshes[0]: expected a Mesh, got a str" in refused(lambda: lb.Scene(["x"], [light]))
    assert "meshes: expected a list of Mesh, got a Mesh (a single one goes in a list: [mesh])" in \
        refused(lambda: lb.Scene(GROUND, [light]))
    assert "lights: expected a list of AreaLight, got an AreaLight" in refused(lambda: lb.Scene([GROUND], light))
    assert "lights[1]: expected an AreaLight, got a dict" in refused(lambda: lb.Scene([GROUND], [light, {}]))
    assert "lights: expected a list of AreaLight, got a str" in refused(lambda: lb.Scene([GROUND], "light"))


def test_every_error_raised_on_purpose_is_an_lbviz_error():
    for cls in (SceneError, EngineError, ViewError):
        assert issubclass(cls, LbvizError)
    # a camera is refused where it is made, naming the field
    assert "<arrays>: camera.look_at: must differ from the camera's eye" in \
        refused(lambda: lb.Camera(eye=(0, 0, 5), look_at=(0, 0, 5), width=8, height=8), SceneError)
    import pyvista as pv

    from lightbuffer_viz.viz.classification import classification_plotter

    msg = refused(lambda: classification_plotter(SCENE, pv.Plane()), ViewError)  # a mesh that is no field
    assert "state_0" in msg


# ------------------------------------------------------------------ 5. interrupts and kills
def test_an_exception_while_writing_leaves_every_old_target_and_no_temporary(tmp_path):
    a, b = tmp_path / "r.png", tmp_path / "r.npz"
    a.write_text("old png")
    b.write_text("old npz")
    with pytest.raises(RuntimeError):
        with atomic_paths(a, b) as (ta, tb):
            ta.write_text("new png")
            raise RuntimeError("disk full")
    assert a.read_text() == "old png" and b.read_text() == "old npz"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.npz", "r.png"]
    with atomic_paths(a, b) as (ta, tb):
        ta.write_text("new png")
        tb.write_text("new npz")
    assert a.read_text() == "new png" and b.read_text() == "new npz"


def test_stale_temporaries_of_dead_processes_are_removed_by_the_next_write(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True).stdout.strip()
    stale = tmp_path / f".field-lbtmp{dead}-abc123.vtp"
    stale.write_text("half")
    live = tmp_path / f".field-lbtmp{os.getppid()}-def456.vtp"  # a live process's: kept
    live.write_text("in progress")
    other = tmp_path / ".other-lbtmp1-x.vtp"  # another target's: not ours to touch
    other.write_text("x")
    with atomic_path(tmp_path / "field.vtp") as t:
        t.write_text("done")
    assert not stale.exists() and live.exists() and other.exists()
    assert (tmp_path / "field.vtp").read_text() == "done"


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")
def test_ctrl_c_prints_one_line_exits_130_and_changes_no_output(tmp_path):
    out = tmp_path / "render.png"
    out.write_bytes(b"old png")
    out.with_suffix(".npz").write_bytes(b"old npz")
    lbviz = Path(sys.executable).parent / "lbviz"
    proc = subprocess.Popen([str(lbviz), "render", str(DATA / "scenes" / "paper_like.toml"), "-o", str(out),
                             "--exact", "--supersample", "3"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(2.0)  # inside the render (JIT load, then ~5 s per light at S = 1 and 9 samples per pixel)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    if proc.returncode in (0, -signal.SIGINT) and out.read_bytes() != b"old png":
        pytest.skip("the render finished before the interrupt (a signal during shutdown kills the process)")
    assert proc.returncode == 130
    assert err.strip().splitlines()[-1] == "lbviz: interrupted"
    assert "Traceback" not in err
    assert out.read_bytes() == b"old png" and out.with_suffix(".npz").read_bytes() == b"old npz"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["render.npz", "render.png"]


# ------------------------------------------------------------------ 2. parts far apart
@pytest.mark.parametrize("far", [1e6, 1e12], ids=["1e6", "1e12"])
def test_a_far_invisible_object_changes_no_pixel_and_no_field_value(far):
    import dataclasses

    from lightbuffer_viz.fields import scene_field
    from lightbuffer_viz.render import RenderSettings, render
    from lightbuffer_viz.scene.primitives import box

    base = lb.load_scene(DATA / "scenes" / "sphere_on_plane.toml")
    base = dataclasses.replace(base, camera=dataclasses.replace(base.camera, width=72, height=54))
    with_far = dataclasses.replace(base, meshes=base.meshes + [box(center=(far, -far, 0.5), size=(1, 1, 1))])
    with_far.__post_init__()  # (re-validated as a new scene)
    assert with_far.size > 0.5 * far
    for s in (1, 8):
        a, b = render(base, RenderSettings(sampling=s)), render(with_far, RenderSettings(sampling=s))
        assert np.array_equal(a.surface, b.surface) and np.array_equal(a.occlusion, b.occlusion)
        assert np.array_equal(a.image, b.image)
        assert 0 < a.occlusion[0][a.surface >= 0].mean() < 1
    # the render's points are the API's: the same occlusion there, in both scenes
    shaded = a.passes[0] != 0
    for sc in (base, with_far):
        assert np.array_equal(lb.occlusion(sc, a.points[shaded]), a.occlusion[0][shaded])
    # fields, uniform and refined: the same vertices and values (the far box receives shadows too: its own
    # vertices are extra, and refinement numbers them among the others, so compare them sorted)
    for refine in (False, True):
        fa, _ = scene_field(base, 16, max_edge=None if refine else 0.25, refine=refine)
        fb, _ = scene_field(with_far, 16, max_edge=None if refine else 0.25, refine=refine)
        near = np.zeros(fb.n_points, bool)
        near[np.asarray(fb.regular_faces)[np.asarray(fb.cell_data["mesh_id"]) < len(base.meshes)].ravel()] = True
        assert near.sum() == fa.n_points

        def rows(f, sel):
            table = np.column_stack([np.asarray(f.points)[sel], np.asarray(f.point_data["occlusion"])[sel]])
            return table[np.lexsort(table.T[::-1])]
        assert np.array_equal(rows(fb, near), rows(fa, slice(None)))


# ------------------------------------------------------------------ 3. memory
def lbviz(*args, limit=None, cwd=None):
    """Run the CLI in a new process (optionally under ``LBVIZ_MEMORY_LIMIT``); (rc, stdout, stderr)."""
    env = dict(os.environ)
    if limit is not None:
        env["LBVIZ_MEMORY_LIMIT"] = limit
    p = subprocess.run([str(Path(sys.executable).parent / "lbviz"), *map(str, args)], capture_output=True, text=True,
                       env=env, cwd=cwd, timeout=300)
    return p.returncode, p.stdout, p.stderr


def test_the_budget_follows_the_environment_and_the_process_limit(monkeypatch):
    from lightbuffer_viz import memory

    monkeypatch.setenv("LBVIZ_MEMORY_LIMIT", "3G")
    assert memory.budget() <= 3 * 2 ** 30
    monkeypatch.setenv("LBVIZ_MEMORY_LIMIT", "100M")
    msg = refused(lambda: memory.require(200 * 2 ** 20, "a test", "ask for less"), EngineError)
    assert "needs about 200 MB" in msg and "ask for less" in msg


@pytest.mark.parametrize("case", ["sphere", "camera", "max_edge"])
def test_requests_too_big_for_the_memory_are_refused_before_they_allocate(tmp_path, case):
    scene = tmp_path / "big.toml"
    sphere = "[4096, 4096]" if case == "sphere" else "[32, 16]"
    side = 8192 if case == "camera" else 64
    scene.write_text(f'[[meshes]]\nprimitive = "plane"\nsize = [8.0, 8.0]\n'
                     f'[[meshes]]\nprimitive = "sphere"\ntranslate = [0.0, 0.0, 1.5]\nresolution = {sphere}\n'
                     f'[[lights]]\nshape = "disk"\ncenter = [1.0, -2.0, 9.0]\nradius = 1.0\n'
                     f'[camera]\neye = [0.0, -9.0, 6.0]\nlook_at = [0.0, 0.0, 0.0]\nwidth = {side}\nheight = {side}\n')
    out = tmp_path / ("r.png" if case == "camera" else "f.vtp")
    if case == "camera":
        args = ["render", scene, "-o", out]
    else:
        args = ["field", scene, "-o", out] + (["--max-edge", "1e-4"] if case == "max_edge" else [])
    t0 = time.perf_counter()
    rc, _, err = lbviz(*args, limit="4G")
    assert rc == 2 and err.count("\n") == 1 and "Traceback" not in err, err
    assert "of memory" in err and "Refused before allocating" in err
    want = {"sphere": "meshes[1].resolution", "camera": "camera.width", "max_edge": "--max-edge"}[case]
    assert want in err
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["big.toml"]
    assert time.perf_counter() - t0 < 120  # refused up front, not after building gigabytes


def test_occlusion_of_many_points_streams_within_input_output_and_a_bounded_workspace():
    """5e6 points: peak memory growth stays near input + output (the (N, gy) rows are never whole)."""
    code = ("import resource, numpy as np, lightbuffer_viz as lb\n"
            "from lightbuffer_viz.scene.primitives import plane\n"
            "sc = lb.Scene([plane(size=(10, 10)), plane(center=(0, 0, 2), size=(1, 1))],"
            " [lb.AreaLight.disk((0, 0, 6), (0, 0, 0), 1.0, luxels=64)])\n"
            "lb.occlusion(sc, np.zeros((10, 3)))\n"
            "n = 5_000_000\n"
            "pts = np.column_stack([np.linspace(-4, 4, n), np.zeros(n), np.full(n, 1e-3)])\n"
            "before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024\n"
            "occ = lb.occlusion(sc, pts)\n"
            "grew = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024 - before\n"
            "print(grew, occ.nbytes, (occ == 1).sum() > 0, (occ == 0).sum() > 0)\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    grew, out_bytes, has_umbra, has_lit = p.stdout.split()
    rows_whole = 5_000_000 * (64 + 6) * 8  # what the (N, gy) rows and counters would take at once: 2.8 GB
    assert has_umbra == "True" and has_lit == "True"
    assert int(grew) < int(out_bytes) + 5_000_000 * 24 + 2 ** 30 < rows_whole


# ------------------------------------------------------------------ 4. validation before the work
SPHERE = DATA / "scenes" / "sphere_on_plane.toml"
BAD_ARGS = [
    (["field", SPHERE, "--max-edge", "0"], "--max-edge", "must be > 0"),
    (["field", SPHERE, "--max-edge", "-1"], "--max-edge", "must be > 0"),
    (["field", SPHERE, "--max-edge", "nan"], "--max-edge", "finite number"),
    (["field", SPHERE, "--offset", "nan"], "--offset", "finite number >= 0"),
    (["field", SPHERE, "--lb", "0"], "--lb", "must be >= 1 and <= 256"),
    (["render", SPHERE, "--sampling", "0"], "--sampling", "must be >= 1"),
    (["render", SPHERE, "--supersample", "99"], "--supersample", "<= 8"),
    (["render", SPHERE, "--luxels", "65"], "--luxels", "<= 64"),
    (["bench", "occlusion", "--points", "-5"], "--points", "must be >= 1"),
    (["bench", "occlusion", "--points", "0"], "--points", "must be >= 1"),
    (["bench", "occlusion", "--repeats", "0"], "--repeats", "must be >= 1"),
    (["bench", "occlusion", "--ref-points", "-3"], "--ref-points", "must be >= 1"),
    (["view", SPHERE, "--view", "luxels", "--point", "a", "b", "c"], "--point", "expected a number, got 'a'"),
    (["view", SPHERE, "--view", "luxels", "--light", "-1"], "--light", "must be >= 0"),
    (["teach", "0"], "STEP", "must be >= 1"),
]


@pytest.mark.parametrize("args, option, words", BAD_ARGS,
                         ids=[" ".join(map(str, a[0][:1] + a[0][2:])) for a in BAD_ARGS])
def test_bad_options_are_refused_by_name_before_any_work(args, option, words, capsys):
    from lightbuffer_viz.cli import main

    t0 = time.perf_counter()
    with pytest.raises(SystemExit) as e:
        main([str(a) for a in args])
    err = capsys.readouterr().err
    assert e.value.code == 2 and option in err and words in err and "Traceback" not in err, err
    assert time.perf_counter() - t0 < 5  # nothing compiled or computed


def test_output_paths_that_cannot_be_written_are_refused_before_any_work(tmp_path, capsys):
    from lightbuffer_viz.cli import main

    a_file = tmp_path / "file.txt"
    a_file.write_text("x")
    (tmp_path / "dir.png").mkdir()
    cases = [(["render", SPHERE, "-o", tmp_path / "dir.png"], "is a directory"),
             (["render", SPHERE, "-o", a_file / "x.png"], "is a file, not a directory"),
             (["render", SPHERE, "-o", "/proc/lbviz/x.png"], "cannot write in /proc"),
             (["render", SPHERE, "-o", tmp_path / "x.jpg"], "must be a .png file"),
             (["field", SPHERE, "-o", tmp_path / "f.vtp", "--png", tmp_path / "dir.png"], "--png"),
             (["view", SPHERE, "--view", "heatmap", "-o", a_file / "v.png"], "is a file"),
             (["study", "--quick", "-o", a_file], "is a file; give a directory"),
             (["teach", "1", "-o", a_file], "is a file; give a directory"),
             (["bench", "render", "-o", tmp_path / "dir.png"], "is a directory")]
    for args, words in cases:
        t0 = time.perf_counter()
        assert main([str(a) for a in args]) == 2, args
        err = capsys.readouterr().err
        assert err.startswith("lbviz: error: --") and words in err and err.count("\n") == 1, (args, err)
        assert time.perf_counter() - t0 < 5, args
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dir.png", "file.txt"]  # nothing written, no probe left
    # missing parents are fine: they are made when the result is written
    assert main(["render", str(SPHERE), "-o", str(tmp_path / "new" / "deeper" / "r.png"), "--sampling", "16"]) == 0
    assert (tmp_path / "new" / "deeper" / "r.png").exists() and (tmp_path / "new" / "deeper" / "r.npz").exists()


# ------------------------------------------------------------------ 7. noise and wording
@pytest.mark.parametrize("name, content, reason", [
    ("empty.stl", b"solid x\nendsolid\n", "no triangles"),
    ("noise.ply", bytes(range(256)) * 2, "Could not open PLY file"),
    ("empty.obj", b"", "no triangles (it holds no polygons)"),
    ("garbage.vtp", b"garbage", "Error parsing XML"),
    ("zero.stl", b"", "no triangles"),
])
def test_unreadable_mesh_files_give_one_line_without_vtk_noise(tmp_path, name, content, reason):
    (tmp_path / name).write_bytes(content)
    scene = tmp_path / "s.toml"
    scene.write_text(f'[[meshes]]\nfile = "{name}"\n[[lights]]\nshape = "disk"\ncenter = [0.0, 0.0, 5.0]\n'
                     'radius = 0.5\n')
    rc, out, err = lbviz("plan", scene)
    assert rc == 2 and out == "" and err.count("\n") == 1, err
    assert err.startswith(f"lbviz: error: {scene}: meshes[0].file: cannot read mesh file") and reason in err, err
    assert "deprecat" not in err.lower() and "algorithm" not in err


@settings(max_examples=12, deadline=None)
@given(exponent=st.integers(-150, 150))
def test_scenes_scaled_within_the_supported_range_agree_and_beyond_it_are_refused(exponent):
    from lightbuffer_viz.scene.scene import sample_receivers
    from lightbuffer_viz.scene.variants import scaled_scene

    base = lb.load_scene(DATA / "scenes" / "sphere_on_plane.toml")
    pts = sample_receivers(base, 400, 1)
    s = 10.0 ** exponent
    if -40 <= exponent <= 40:
        assert np.array_equal(lb.occlusion(scaled_scene(base, s), pts * s), lb.occlusion(base, pts))
    elif exponent < -52 or exponent > 50:
        msg = refused(lambda: scaled_scene(base, s), SceneError)
        assert "supported" in msg and ("1e+50" in msg or "1e-50" in msg)


@pytest.mark.parametrize("radius, words", [(1e300, "supported: up to 1e+50"), (1e-60, "or at least 1e-50")])
def test_light_sizes_beyond_the_supported_range_are_refused_without_overflow(radius, words, tmp_path):
    import warnings

    f = tmp_path / "s.toml"
    f.write_text(f'[[meshes]]\nprimitive = "plane"\nsize = [4.0, 4.0]\n'
                 f'[[lights]]\nshape = "disk"\ncenter = [0.0, 0.0, 5.0]\nradius = {radius!r}\n')
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow warning on the way to the message
        msg = refused(lambda: lb.load_scene(f), SceneError)
    assert str(f) in msg and "lights[0].radius" in msg and words in msg


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS as Linux counts it")
def test_under_a_real_address_space_cap_a_huge_render_is_refused_not_killed(tmp_path):
    import resource

    scene = tmp_path / "cam.toml"
    scene.write_text('[[meshes]]\nprimitive = "plane"\nsize = [8.0, 8.0]\n[[lights]]\nshape = "disk"\n'
                     'center = [1.0, -2.0, 9.0]\nradius = 1.0\n[camera]\neye = [0.0, -9.0, 6.0]\n'
                     'look_at = [0.0, 0.0, 0.0]\nwidth = 8192\nheight = 8192\n')

    def cap():
        resource.setrlimit(resource.RLIMIT_AS, (6 << 30, 6 << 30))

    lbviz_exe = str(Path(sys.executable).parent / "lbviz")
    p = subprocess.run([lbviz_exe, "render", str(scene), "-o", str(tmp_path / "r.png")],
                       preexec_fn=cap, capture_output=True, text=True, timeout=300)
    assert p.returncode == 2 and p.stderr.count("\n") == 1, p.stderr
    assert "8192 x 8192 pixels" in p.stderr and "camera.width" in p.stderr and "GB is available" in p.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == ["cam.toml"]
