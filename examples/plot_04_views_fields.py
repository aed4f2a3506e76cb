"""
Views of a field: classification, heatmap, terminator
=====================================================

Three views draw an occlusion field (:func:`lightbuffer_viz.fields.scene_field`: exact occlusion at
every vertex of the receiving meshes, refined along the shadow). They are what ``lbviz view SCENE
--view classification | heatmap | terminator`` exports.

The scene is the shipped ``sphere_on_plane``: a sphere over a plane under one disk light.
"""

import pyvista as pv

import lightbuffer_viz as lb
from lightbuffer_viz.fields import scene_field
from lightbuffer_viz.viz.classification import classification_plotter
from lightbuffer_viz.viz.heatmap import heatmap_plotter, terminator_plotter

scene = lb.load_scene("sphere_on_plane")
field, timings = scene_field(scene)
print(f"field: {field.n_points:,} vertices, occlusion in {timings['light_0_occlusion_s']:.2f} s")

# %%
# Classification
# --------------
# Every receiver vertex lit, penumbra or umbra for one light, with each state's share; right, an
# overview that shows where the light is (its luxels, and a line to where it aims).
#
# (``off_screen=pv.OFF_SCREEN``: a window on a desktop, off-screen when these pages are built.)
p = classification_plotter(scene, field, light=0, off_screen=pv.OFF_SCREEN)
p.show()

# %%
# Heatmap
# -------
# The occlusion itself, continuous, with a perceptually uniform colour map: one panel per light
# (``combined=True``: the mean over the lights).
p = heatmap_plotter(scene, field, off_screen=pv.OFF_SCREEN)
p.show()

# %%
# The shadow terminator
# ---------------------
# A coarse tessellation of a smooth surface shadows itself near the terminator, where the surface
# turns away from the light: left, the field on the flat triangles (``terminator="none"``); right,
# on the smooth surface the vertex normals describe (``terminator="smooth"``, the default: Hanika's
# shift of the query points, and nothing seen behind the smooth tangent plane).
faceted, _ = scene_field(scene, terminator="none")
p = terminator_plotter(scene, faceted, field, light=0, off_screen=pv.OFF_SCREEN)
p.show()
