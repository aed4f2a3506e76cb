"""
Views of the geometry: wireframe and anaglyph
=============================================

The paper-like scene's three bicubic B-spline patches are subdivided into flat triangles to a
flatness tolerance (without cracks), as in the paper. ``lbviz view paper_like --view wireframe``
draws that subdivision, one colour per patch (the paper's Figure 8); ``--view anaglyph`` the same
lines as a red–cyan stereo pair, for red–cyan glasses (the paper's Figure 7).
"""

import pyvista as pv

import lightbuffer_viz as lb
from lightbuffer_viz.viz.wireframe import anaglyph_wireframe, subdivision_wireframe

scene = lb.load_scene("paper_like")
for mesh in scene.meshes:
    print(mesh)

# %%
# The subdivision (``control_nets=True`` also draws each patch's control net, faintly).
p = subdivision_wireframe(scene, off_screen=pv.OFF_SCREEN)
p.show()

# %%
# The anaglyph: the left eye's view in red, the right eye's in cyan.
p = anaglyph_wireframe(scene, off_screen=pv.OFF_SCREEN)
p.show()
