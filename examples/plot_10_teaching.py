"""
A teaching step: projecting a triangle from the point
=====================================================

``lbviz teach`` explains the method in ten steps (``apps/teaching``), each a picture with a caption
whose numbers are measured while it is made, from the engine itself. This is step 5, the heart of
exact occlusion: a point in the penumbra of the small teaching scene, an occluding triangle projected
from that point onto the light's plane (the paper's Figure 4), the luxels it hides, and why that
projection is not linear along an edge (Figure 5).

``lbviz teach 5 -o out/teach/`` writes the same picture, its animation (the point moving across the
penumbra) and the caption; ``lbviz teach`` without a number makes all ten.
"""

import textwrap

import matplotlib.pyplot as plt

from apps.teaching import STEPS, step
from apps.teaching.common import figure_rgb

for s in STEPS:
    print(f"{s.number:2d}. {s.title}")

# %%
# Make step 5: ``make()`` returns the picture (a matplotlib figure), the animation's frames and the
# numbers it measured; the caption is filled with them.
projection = step(5)
made = projection.make()
projection.made = made
print()
print(textwrap.fill(projection.caption, 100))
print(f"\n{len(made.frames or [])} animation frames")

fig, ax = plt.subplots(figsize=(13, 13 * made.figure.get_figheight() / made.figure.get_figwidth()),
                       constrained_layout=True)
ax.imshow(figure_rgb(made.figure))
ax.set_axis_off()
plt.show()

# %%
# Four frames of the animation: the point moves across the penumbra, and the projected triangle
# sweeps over the light.
frames = made.frames[:: max(1, len(made.frames) // 4)][:4]
fig, axes = plt.subplots(1, len(frames), figsize=(16, 16 / len(frames) * frames[0].shape[0] / frames[0].shape[1]),
                         constrained_layout=True)
for ax, frame in zip(axes, frames, strict=True):
    ax.imshow(frame)
    ax.set_axis_off()
plt.show()
