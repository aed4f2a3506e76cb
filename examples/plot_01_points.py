"""
Occlusion at points
===================

The public API's first question: *how much of a light does each point see?*
:func:`lightbuffer_viz.occlusion` answers it exactly for any array of points, and
:func:`lightbuffer_viz.visible_luxels` says which of the light's sample points (*luxels*) each point
sees. Here they are asked on a grid of points just above the ground of the shipped
``sphere_on_plane`` scene: the shadow of the sphere, with its umbra (light fully hidden) and its
penumbra (partly hidden).
"""

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.patches import Patch

import lightbuffer_viz as lb

scene = lb.load_scene("sphere_on_plane")  # a shipped scene, by name
print(scene)

# %%
# Points are taken as given, so lift them a little off the ground (z = 0): a point exactly on a
# surface may be shadowed by that surface through rounding.
n = 200
box = (-1.5, 3.0, -1.5, 3.0)                        # the part of the ground the sphere shadows
X, Y = np.meshgrid(np.linspace(*box[:2], n), np.linspace(*box[2:], n))
points = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, 1e-3)])

occ = lb.occlusion(scene, points).reshape(n, n)     # 0: lit, 1: umbra, between: penumbra
state = lb.occlusion_state(occ)                     # 0 lit, 1 penumbra, 2 umbra
print(f"{n * n:,} points: lit {np.mean(state == 0):.1%}, penumbra {np.mean(state == 1):.1%}, "
      f"umbra {np.mean(state == 2):.1%}")

# %%
# One penumbra point: which luxels does it see? ``visible_luxels`` returns one row of booleans per
# point, in the order of ``light.luxel_offsets()`` (their positions on the light's plane).
light = scene.lights[0]
pen = np.argwhere(state == 1)
j, i = pen[np.argmin(np.abs(occ[tuple(pen.T)] - 0.5))]   # the penumbra point nearest occlusion 0.5
probe = points[j * n + i]
visible = lb.visible_luxels(scene, probe[None])[0]
xy = light.luxel_offsets()
print(f"point {np.round(probe, 2)}: sees {visible.sum()} of {light.n_luxels} luxels "
      f"(occlusion {occ[j, i]:.3f})")

fig, (ax0, ax1, ax2) = plt.subplots(1, 3, figsize=(13, 4.4), constrained_layout=True)
im = ax0.imshow(occ, origin="lower", extent=box, cmap="magma_r", vmin=0, vmax=1)
ax0.plot(*probe[:2], "c+", ms=16, mew=2.5)
ax0.set(title="occlusion on the ground", xlabel="x", ylabel="y")
fig.colorbar(im, ax=ax0, shrink=0.8, label="share of the light hidden")

states = ListedColormap(["#F0E442", "#E69F00", "#0072B2"])  # lit, penumbra, umbra (colour-blind safe)
ax1.imshow(state, origin="lower", extent=box, cmap=states, vmin=-0.5, vmax=2.5)
ax1.legend(handles=[Patch(color=states(k), label=name) for k, name in enumerate(("lit", "penumbra", "umbra"))],
           loc="lower right", fontsize=8)
ax1.set(title="state", xlabel="x")

ax2.scatter(xy[visible, 0], xy[visible, 1], s=60, marker="s", c="#F0E442", edgecolors="k", label="visible")
ax2.scatter(xy[~visible, 0], xy[~visible, 1], s=60, marker="s", c="#0072B2", edgecolors="k", label="hidden")
ax2.set(title=f"the light seen from +: {visible.sum()} of {light.n_luxels} luxels",
        xlabel="u (light plane)", ylabel="v", aspect="equal")
ax2.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, fontsize=8)
plt.show()
