"""
Views of the engine: the light buffer and the luxels
====================================================

Two views show how the engine answers *one* point, from the engine's own record of its walk
(:meth:`ShadowSetup.explain <lightbuffer_viz.ShadowSetup.explain>`): ``lbviz view SCENE --view
lightbuffer | luxels [--point X Y Z]``. Without a point they pick a receiver point in the penumbra
(:func:`lightbuffer_viz.views.penumbra_point`). The views only draw: what they draw is computed first
(here by hand, or by the registry's :func:`lightbuffer_viz.views.lightbuffer_inputs` and
:func:`~lightbuffer_viz.views.luxels_inputs`, as ``lbviz view`` and the GUI do).

The scene is the shipped ``paper_like``: three B-spline patches over a ground plane, two disk lights.
"""

import pyvista as pv

import lightbuffer_viz as lb
from lightbuffer_viz import views
from lightbuffer_viz.viz.lightbuffer_view import lightbuffer_plotter
from lightbuffer_viz.viz.luxels_view import luxels_plotter

scene = lb.load_scene("paper_like")
point = views.penumbra_point(scene, light=1)  # a receiver point that sees part of the large light
print("the point:", point.round(3))

# %%
# What the engine did there, in numbers (the default engine, the cluster hierarchy):
setup = lb.ShadowSetup(scene, light=1)
info = setup.explain(point)
print(setup)
print(f"occlusion {info.occlusion:.3f}: {info.visible.sum()} of {len(info.visible)} luxels visible; "
      f"{len(info.nodes)} hierarchy nodes visited, {len(info.clusters)} clusters filled as one polygon, "
      f"{len(info.scanned)} leaf triangles projected")

# %%
# The light buffer
# ----------------
# The paper's light buffer (``engine="lightbuffer"``) for light 1: left, its ``B x B`` lb-regions
# over the light's view, coloured by how many triangles each lists, with the point's neighbourhood
# and the regions walked; right, in 3-D, the candidate triangles (culled, projected, or hiding a
# luxel) and the frustum from the point to the light.
lb_setup = lb.ShadowSetup(scene, light=1, lb_resolution=16, engine="lightbuffer")
p = lightbuffer_plotter(scene, lb_setup, lb_setup.explain(point), point, off_screen=pv.OFF_SCREEN)
p.show()

# %%
# The luxels
# ----------
# The light seen from the point: each luxel visible or hidden, and what the cluster hierarchy
# projected onto the light's plane to hide them — the outlines of the clusters it filled by their
# winding number, and the leaf triangles it projected one by one. Left the light's own ``grid``
# pattern, right the same light with ``jittered`` samples (one walk per pattern, from the registry).
inputs = views.luxels_inputs(scene, views.ViewOptions(light=1, point=point))
p = luxels_plotter(inputs.lights, inputs.explanations, point, off_screen=pv.OFF_SCREEN)
p.show()
