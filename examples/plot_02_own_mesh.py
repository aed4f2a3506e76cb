"""
An occlusion field on your own mesh
===================================

Any PyVista surface can receive shadows: once lightbuffer_viz is installed, every PyVista dataset has
the ``mesh.lightbuffer`` accessor, whose :meth:`~lightbuffer_viz.accessor.LightBufferAccessor.occlusion`
computes the exact occlusion of every light of a scene at the surface's vertices.

Here PyVista's offline ant (``pyvista.examples.load_ant()``) stands on a ground plane made with
``pyvista.Plane``, under a disk light. The ant is the scene (it casts the shadows); the ground is
the surface the field is computed on.
"""

import numpy as np
import pyvista as pv
from pyvista import examples

import lightbuffer_viz as lb

# the ant, turned upright (its legs point along -y in the file), about 2 units long, feet on z = 0
ant = examples.load_ant().triangulate().clean().rotate_x(90).scale(0.06)
ant = ant.translate((0.0, 0.0, -ant.bounds.z_min))

light = lb.AreaLight.disk(center=(1.6, -1.2, 3.2), aim=(0.0, 0.0, 0.0), radius=0.6, luxels=16, name="disk")
scene = lb.Scene([lb.Mesh(ant.points, ant.regular_faces, name="ant")], [light], name="ant")

# %%
# The field is *refined along the shadow*: it starts from the plane cut into edges of at most
# ``max_edge`` (by default 1/100 of its diagonal; coarser here, to make the refinement visible), computes exactly
# at every vertex, and splits the edges whose ends differ in state (lit / penumbra / umbra) or in
# occlusion by more than 0.1, down to a fraction of the penumbra's width. Nothing is interpolated.
ground = pv.Plane(center=(-0.6, 0.5, 0.0), i_size=4.5, j_size=4.0, i_resolution=16, j_resolution=16)
field = ground.lightbuffer.occlusion(scene, max_edge=0.3)   # start from edges of at most 0.3
print(f"{ground.n_points} vertices refined to {field.n_points:,}; point arrays: {', '.join(field.point_data)}")
shares = [np.mean(field["state"] == s) for s in (0, 1, 2)]
print("vertices lit {:.1%}, penumbra {:.1%}, umbra {:.1%}".format(*shares))

# %%
# Left: the occlusion on the ground, the ant and the light (orange disk, with its aim). Right: the same
# field seen from above with its triangles drawn, coloured by state: the edges are short only along
# the penumbra, where the occlusion changes.
p = pv.Plotter(shape=(1, 2), window_size=(1400, 620), border=False)
p.set_background("white")
p.add_mesh(field, scalars="occlusion", cmap="magma_r", clim=(0, 1),
           scalar_bar_args={"title": "occlusion (share of the light hidden)", "color": "black"})
p.add_mesh(ant, color="#b0b0b0", smooth_shading=False)
outline = light.outline_world()                                    # the disk's rim, (K, 3) world points
p.add_mesh(pv.PolyData(outline, faces=[len(outline), *range(len(outline))]), color="#E69F00")
p.add_mesh(pv.Line(light.center, (0.0, 0.0, 0.4)), color="#E69F00", line_width=2)
p.add_text("occlusion on the ground under a disk light", font_size=12, color="black")
p.camera_position = [(-4.0, -8.5, 5.0), (0.4, 0.0, 1.4), (0.0, 0.0, 1.0)]
p.camera.zoom(1.25)

p.subplot(0, 1)
p.add_mesh(field, scalars="state", cmap=["#F0E442", "#E69F00", "#0072B2"], clim=(0, 2), n_colors=3,
           categories=True, annotations={0: "lit", 1: "penumbra", 2: "umbra"}, show_edges=True,
           edge_color="#505050", line_width=0.5, lighting=False,
           scalar_bar_args={"title": "state", "color": "black", "n_labels": 0, "vertical": True, "position_x": 0.86})
p.add_text(f"refined along the shadow: {field.n_points:,} vertices", font_size=12, color="black")
p.view_xy()
p.camera.zoom(1.3)
p.show()
