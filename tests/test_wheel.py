"""The package as a user gets it: a wheel built from this tree, installed (not editable) into a fresh
virtual environment, used from a directory that is not the checkout.

Scenes by name, ``bench render`` and ``study --quick`` must work there: they read the shipped data through
``importlib.resources`` (lightbuffer_viz/examples.py), never through the checkout's folders.  The
dependencies come from the package index (pip's cache makes a second install fast); the wheel itself is
built from this tree.  Set ``LBVIZ_SKIP_WHEEL=1`` to leave this out of a local run (CI never sets it).
"""

import os
import subprocess
import sys
import venv
import zipfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(os.environ.get("LBVIZ_SKIP_WHEEL") == "1", reason="LBVIZ_SKIP_WHEEL=1")


def _run(cmd, cwd, env, timeout=1200):
    r = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, f"{' '.join(map(str, cmd))} failed ({r.returncode}):\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    return r.stdout + r.stderr


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(venv bin folder, a working directory outside the checkout, the environment to run in)."""
    tmp = tmp_path_factory.mktemp("wheel")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "NUMBA_CACHE_DIR")}
    env["VTK_DEFAULT_OPENGL_WINDOW"] = "vtkEGLRenderWindow"
    dist = tmp / "dist"
    _run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", dist, ROOT], tmp, env)
    (wheel,) = dist.glob("lightbuffer_viz-*.whl")
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
    shipped = {p.relative_to(ROOT / "lightbuffer_viz").as_posix() for p in (ROOT / "lightbuffer_viz" / "data").rglob("*")
               if p.is_file() and "__pycache__" not in p.parts}
    missing = sorted(s for s in shipped if f"lightbuffer_viz/{s}" not in names)
    assert not missing, f"the wheel lacks shipped data files: {missing}"
    venv.create(tmp / "venv", with_pip=True)
    bin_ = tmp / "venv" / "bin"
    _run([bin_ / "python", "-m", "pip", "install", "-q", wheel], tmp, env)
    work = tmp / "elsewhere"
    work.mkdir()
    return bin_, work, env


def test_the_installed_package_is_not_the_checkout(installed):
    bin_, work, env = installed
    out = _run([bin_ / "python", "-c", "import lightbuffer_viz, sys; print(lightbuffer_viz.__file__)"], work, env)
    path = Path(out.strip().splitlines()[-1]).resolve()
    assert ROOT not in path.parents and "site-packages" in path.parts


def test_a_shipped_scene_renders_by_name_from_another_directory(installed):
    bin_, work, env = installed
    _run([bin_ / "lbviz", "render", "sphere_on_plane", "-o", "out/sphere.png"], work, env)
    import imageio.v3 as iio

    img = iio.imread(work / "out" / "sphere.png")
    assert img.ndim == 3 and img.std() > 5  # a picture, not a blank
    occ = np.load(work / "out" / "sphere.npz")["occlusion_0"]
    assert occ.shape[:2] == img.shape[:2] and 0 < np.mean(occ > 0) < 1  # shadows, and lit ground


def test_bench_render_and_the_quick_study_run_installed(installed):
    bin_, work, env = installed
    # the small lamp-in-room scene, by name: the same code paths as the paper-like default at a fraction of
    # the time (tests/test_study.py runs the quick study on the paper-like scene itself)
    _run([bin_ / "lbviz", "bench", "render", "--scene", "lamp_in_room", "--repeats", "1", "--no-embree",
          "-o", "out/bench_render.md"], work, env)
    table = (work / "out" / "bench_render.md").read_text()
    assert "lamp-in-room" in table and "| 8 |" in table
    _run([bin_ / "lbviz", "study", "--quick", "--no-embree", "--scene", "lamp_in_room", "-o", "out/study"], work,
         env, timeout=1800)
    report = (work / "out" / "study" / "report.md").read_text()
    assert "lamp_in_room" in report and "the light" in report
    assert (work / "out" / "study" / "results.csv").stat().st_size > 0
