"""The gallery's examples (``examples/*.py``) run, and each makes the pictures it promises.

Every script runs in its own Python process, the way sphinx-gallery runs it for ``make docs``: from
the ``examples`` folder, headless (VTK's EGL window, matplotlib's Agg), with ``pyvista.OFF_SCREEN``
and ``pyvista.BUILDING_GALLERY`` set so plotters outlive ``show()``. Afterwards the driver saves every
open matplotlib figure and every PyVista plotter as a PNG, which is what the gallery would show; the
test then checks each picture is not blank. Only the dev dependencies are needed (no Sphinx).
"""

import ast
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
SCRIPTS = sorted(EXAMPLES.glob("*.py"))

#: runs one example (argv[1]) from its folder and saves its pictures into argv[2] as NN.png
DRIVER = r"""
import os, runpy, sys
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pyvista as pv
import pyvista.plotting.plotter as pv_plotter
import imageio.v3 as iio

pv.OFF_SCREEN = True
pv.BUILDING_GALLERY = True  # as sphinx-gallery's conf: plotters stay alive after show() to be scraped
script, out = Path(sys.argv[1]), Path(sys.argv[2])
os.chdir(script.parent)
runpy.run_path(str(script), run_name="__main__")
k = 0
for num in plt.get_fignums():
    plt.figure(num).savefig(out / f"{k:02d}.png")
    k += 1
for p in list(pv_plotter._ALL_PLOTTERS.values()):
    img = p.screenshot(return_img=True)  # a closed plotter gives the picture its show() rendered
    iio.imwrite(out / f"{k:02d}.png", np.asarray(img, np.uint8))
    k += 1
print(f"PICTURES {k}")
"""


def _blank_reason(img):
    """Why ``img`` ((H, W, 3|4) uint8) is blank, or None: a picture has a background and something on it."""
    rgb = np.asarray(img)[..., :3].reshape(-1, 3).astype(np.int16)
    if len(rgb) < 100 * 100:
        return f"only {len(rgb)} pixels"
    colours, counts = np.unique(rgb, axis=0, return_counts=True)
    background = colours[np.argmax(counts)]
    differs = np.abs(rgb - background).max(axis=1) > 24   # clearly not the background colour
    if differs.mean() < 0.01:
        return f"{100 * differs.mean():.2f}% of the pixels differ from the background {tuple(background)}"
    if len(colours) < 16:
        return f"only {len(colours)} distinct colours"
    return None


def test_gallery_layout():
    """sphinx-gallery's layout: a README.rst, and only plot_*.py scripts (the ones it executes)."""
    assert (EXAMPLES / "README.rst").is_file()
    assert SCRIPTS, "no examples found"
    others = [p.name for p in SCRIPTS if not p.name.startswith("plot_")]
    assert not others, f"sphinx-gallery would not execute these: {others}"


@pytest.mark.parametrize("script", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_example_header(script):
    """Each example opens with an rst docstring: a title underlined with '=', then a paragraph."""
    doc = ast.get_docstring(ast.parse(script.read_text(encoding="utf-8")), clean=True)
    assert doc, f"{script.name}: no module docstring (sphinx-gallery needs its rst header)"
    lines = doc.splitlines()
    assert len(lines) >= 4 and lines[1] == "=" * len(lines[0]) and lines[0].strip(), \
        f"{script.name}: the docstring must start with a title underlined by '=' of its length"
    assert any(line.strip() for line in lines[2:]), f"{script.name}: no description under the title"


@pytest.mark.parametrize("script", SCRIPTS, ids=[p.stem for p in SCRIPTS])
def test_example_runs_and_draws(script, tmp_path):
    before = sorted(p.name for p in EXAMPLES.iterdir())
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT)] + [p for p in [env.get("PYTHONPATH")] if p])
    env.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    env["MPLBACKEND"] = "Agg"
    run = subprocess.run([sys.executable, "-c", DRIVER, str(script), str(tmp_path)], env=env,
                         capture_output=True, text=True, timeout=900, check=False)
    assert run.returncode == 0, f"{script.name} failed:\n{run.stdout[-3000:]}\n{run.stderr[-6000:]}"
    assert sorted(p.name for p in EXAMPLES.iterdir()) == before, f"{script.name} wrote files beside itself"

    import imageio.v3 as iio

    pictures = sorted(tmp_path.glob("*.png"))
    assert pictures, f"{script.name} made no picture"
    # one picture at least per show() the script calls: a view that silently drew nothing fails here
    shows = len(re.findall(r"^\s*\w+\.show\(\)", script.read_text(encoding="utf-8"), re.MULTILINE))
    assert len(pictures) >= shows, f"{script.name}: {shows} show() calls but {len(pictures)} pictures"
    for png in pictures:
        reason = _blank_reason(iio.imread(png))
        assert reason is None, f"{script.name}: picture {png.name} is blank: {reason} (kept in {tmp_path})"
