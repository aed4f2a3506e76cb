"""
The desktop window
==================

``lbviz gui`` opens the analysis window (Qt through pyvistaqt and PySide6): controls for the light,
``B``, ``S`` and the fields on the left, every view in a tab, the last run's timings at the bottom;
right-click a surface to probe a point. It needs a display, so these pages (built headless) show a
picture of it instead of opening it. On a desktop:

.. code-block:: bash

    lbviz gui data/scenes/paper_like.toml
    # on a machine without a display, under a virtual one; saves the window after the first run:
    xvfb-run -a lbviz gui data/scenes/paper_like.toml --screenshot out/gui.png --view classification

or from Python, ``from apps.gui import main; main("data/scenes/paper_like.toml")``.

What the window computes has no Qt in it (``apps.gui.model``): a ``Settings`` record — what the
controls set — and ``compute(scene, settings)``, whose ``Results`` the tabs draw through the same
registry of views as ``lbviz view`` (``lightbuffer_viz.views.VIEWS``). That part runs anywhere, so
this example runs it, as the window would after you move the large light's radius slider to 1.0.
"""

import dataclasses
from pathlib import Path

import matplotlib.pyplot as plt
from matplotlib.image import imread

import lightbuffer_viz as lb
from apps.gui.model import LightControls, Settings, compute

scene = lb.load_scene("paper_like")
scene = dataclasses.replace(scene, camera=dataclasses.replace(scene.camera, width=320, height=320))
settings = Settings(light=1, lights={1: LightControls(radius=1.0)}, sampling=8)
results = compute(scene, settings)
print(results.summary())          # the text of the window's status area

# %%
# The window, on the paper-like scene: the controls, the classification tab with the probed point
# (green) and the status area (``lbviz gui ... --screenshot``, made under ``xvfb-run``).
root = Path.cwd() if (Path.cwd() / "docs" / "images").is_dir() else Path.cwd().parent
fig, ax = plt.subplots(figsize=(12, 7.6), constrained_layout=True)
ax.imshow(imread(root / "docs" / "images" / "gui.png"))
ax.set_axis_off()
plt.show()
