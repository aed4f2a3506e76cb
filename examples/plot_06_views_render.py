"""
Views of a render: sampling and render
======================================

Two views draw a render (:func:`lightbuffer_viz.render.render`): ``lbviz view SCENE --view sampling
| render``. The *sampling* view shows which pixels the adaptive interpolation computed exactly, and by
which pass (the paper's Figure 2); the *render* view sets the image beside the 3-D scene shaded per
vertex with the same Phong shading and the occlusion of a field.
"""

import dataclasses

import pyvista as pv

import lightbuffer_viz as lb
from lightbuffer_viz.fields import scene_field
from lightbuffer_viz.render import RenderSettings, render
from lightbuffer_viz.viz.render_view import render_plotter
from lightbuffer_viz.viz.sampling import sampling_plotter

scene = lb.load_scene("sphere_on_plane")
scene = dataclasses.replace(scene, camera=dataclasses.replace(scene.camera, width=400, height=400))
result = render(scene, RenderSettings(sampling=8))
print(result)

# %%
# Sampling
# --------
# Over the image, dimmed, every pixel computed exactly is coloured by the pass that computed it: the
# samples every ``S`` pixels on each strip's first and last rows, the binary search between samples
# whose state differs, the middle rows of strips whose two rows disagree, and the columns searched
# where their ends disagree. Everything else was interpolated.
p = sampling_plotter(result, light=0, off_screen=pv.OFF_SCREEN)
p.show()

# %%
# The same, cropped to a window of the pixel grid: one square per pixel.
p = sampling_plotter(result, light=0, crop=(150, 230, 120, 230), off_screen=pv.OFF_SCREEN)
p.show()

# %%
# Render
# ------
# Left the rendered sRGB image, one flat cell per pixel; right the receivers in 3-D, each vertex
# coloured by the renderer's shading with its occlusion from a field — turn it around in a window.
field, _ = scene_field(scene)
p = render_plotter(scene, result=result, field=field, off_screen=pv.OFF_SCREEN)
p.show()
