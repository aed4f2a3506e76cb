"""
Render a shipped scene
======================

:func:`lightbuffer_viz.render.render` makes a soft-shadow image: an eye depth buffer finds the surface
at every pixel, *adaptive interpolation* computes the occlusion of each light exactly only where the
shadow changes (strips ``S`` rows tall, binary search between samples that differ; the paper's
Figure 2) and interpolates the rest, and Phong shading turns it into colour. ``lbviz render
paper_like -o out/render.png`` does the same from the command line.

The scene is the shipped ``paper_like`` scene: three B-spline patches over a ground plane under two
disk lights of 100 luxels each (radius 0.5, warm, and 1.5, cool).
"""

import dataclasses

import matplotlib.pyplot as plt
import numpy as np

import lightbuffer_viz as lb
from lightbuffer_viz.render import RenderSettings, compare, render

scene = lb.load_scene("paper_like")
# a smaller image than the scene's camera asks for (768 x 768), to keep this example fast
scene = dataclasses.replace(scene, camera=dataclasses.replace(scene.camera, width=384, height=384))

result = render(scene, RenderSettings(sampling=8))          # S = 8: exact only where shadows change
exact = render(scene, RenderSettings(sampling=1))           # S = 1: exact at every pixel
errors = compare(result, exact)

shaded = int((result.surface >= 0).sum())
total = sum(v for k, v in result.timings.items() if k != "jit warm-up")
print(f"S = 8: {total:.3f} s, {result.n_exact:,} exact evaluations for {shaded:,} shaded pixels x "
      f"{len(scene.lights)} lights ({result.n_exact / (shaded * len(scene.lights)):.1%})")
print(f"S = 1: {exact.n_exact:,} exact evaluations")
print("error of S = 8 against S = 1: max occlusion {max_occlusion_error:.3f}, RMS {rms_occlusion_error:.4f}, "
      "mean CIEDE2000 {de2000_mean:.3f}".format(**errors))

# %%
# The image, then per light the occlusion the shading used (0 lit, 1 umbra; a surface facing away
# from a light counts as 1) and the pixels whose occlusion was computed exactly (black): everything
# else was interpolated along the strips.
fig, axes = plt.subplot_mosaic([["image", "occ0", "exact0"], ["image", "occ1", "exact1"]],
                               figsize=(13, 8.2), width_ratios=(2, 1, 1), constrained_layout=True)
axes["image"].imshow(result.image)
axes["image"].set_title(f"paper-like, S = 8: {total:.2f} s, mean CIEDE2000 {errors['de2000_mean']:.3f} "
                        "against S = 1")
for k, light in enumerate(scene.lights):
    occ = np.where(result.surface >= 0, result.occlusion[k], np.nan)
    axes[f"occ{k}"].imshow(occ, cmap="magma_r", vmin=0, vmax=1)
    axes[f"occ{k}"].set_title(f"light {k} ({light.name}, radius {light.radius:g}): occlusion")
    axes[f"exact{k}"].imshow(result.passes[k] > 0, cmap="Greys", interpolation="nearest")
    axes[f"exact{k}"].set_title(f"light {k}: {result.evaluations[k]:,} exact pixels")
for ax in axes.values():
    ax.set_axis_off()
plt.show()
