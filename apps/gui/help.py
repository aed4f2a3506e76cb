"""The Help menu's texts (Markdown, shown in a text browser), without Qt.

- :func:`guide_markdown` — the guide to the window, ``apps/gui/guide.md`` (the documentation includes the
  same file);
- :func:`teaching_markdown` — the steps ``lbviz teach`` offers (:data:`apps.teaching.STEPS`);
- :data:`STATUS_NUMBERS` — what each number in the *Last run* area and the probe box means, with units.
"""


#: the guide to the window: one file, shown by Help > Using this window and included in the documentation
#: (docs/user_guide/gui.rst); shipped with the package (package data of ``apps``)
GUIDE = "guide.md"


def guide_markdown():
    """The guide to the window (``apps/gui/guide.md``) as Markdown.

    Returns
    -------
    tuple of (str, None)
        The Markdown, and the folder its image paths are relative to (None: it has no images).
    """
    from importlib import resources

    return resources.files("apps.gui").joinpath(GUIDE).read_text(encoding="utf-8"), None


def teaching_markdown():
    """The teaching steps as Markdown: number, title, what it shows, and the command that makes it."""
    from apps.teaching import STEPS

    lines = ["## Teaching steps (`lbviz teach`)", "",
             f"The method explained in {len(STEPS)} steps, each a picture (most with an animation) and a "
             "caption whose numbers are measured while the picture is made. Run them from a terminal:", "",
             "- `lbviz teach` shows every step in a window, one after another;",
             "- `lbviz teach 3 7` shows steps 3 and 7;",
             "- `lbviz teach -o out/teach/` writes each step's PNG (and GIF) with its caption and a README.md.", ""]
    for s in STEPS:
        lines += [f"### {s.number}. {s.title}", "", s.summary + (" *(animated)*" if s.animated else ""), "",
                  f"`lbviz teach {s.number} -o out/teach/`", ""]
    return "\n".join(lines)


STATUS_NUMBERS = """\
## The numbers in the *Last run* area

**First line** — the scene's name; the image size in pixels (W x H px, before supersampling); the number of
lights; the scene's triangles; the image *mode* (adaptive or exact) with its settings: **S** the adaptive
strip height in pixels (S = 1 is exact), **B** the light buffer's lb-regions per side (the Lightbuffer
tab's granularity; it never changes a result), **K** supersampling (K x K samples per pixel); and how the
receiver *fields* were computed (refined, uniform or adaptive).

**timing (s)** — wall-clock seconds per stage of this run, on this machine:

- *scene variant*: applying the controls' light edits (variants of the scene's lights);
- *render: jit warm-up*: compiling the Numba kernels (only in a run that needed it; not in the total);
- *render: plan*, *depth buffer*, *light buffers*, *occlusion (adaptive / exact)*, *shading*,
  *sRGB encode*: the render's stages (the depth buffer finds each pixel's surface point; occlusion is
  the share of each light hidden from it);
- *field (receiver vertices)*: the occlusion field on the receiving meshes (the 3-D tabs draw it);
- *exact render*, *compare* (with *report the error*): the exact image and the comparison
  (not in the total);
- *total (this run, after JIT)*: the sum of the stages above that are counted.

**exact occlusion evaluations** — how many (pixel, light) pairs were computed exactly, of all shaded
pixels x lights, and that share in percent; adaptive mode interpolates the rest along strips.

**light k 'name'** — per light: its number of luxels (sample points on the light); the share of the
receivers' surface *area* lit (occlusion 0), in penumbra (partly hidden) and in umbra (occlusion 1), in
percent; and the field's number of vertices.

**error against the exact result** (with *report the error*):

- *image: occlusion max, RMS* — the largest and root-mean-square difference of per-pixel occlusion
  (a share of the light, 0 to 1) from the exact render;
- *state differs* — percent of pixels whose state (lit / penumbra / umbra) differs;
- *lit<->umbra swaps* — pixels lit in one image and in umbra in the other (a count; should be 0);
- *CIEDE2000 mean, p95, max* — colour difference of the images in ΔE00 units (about 1 is just
  noticeable; p95 is the 95th percentile over pixels);
- *the exact render took* — seconds;
- *field, light k* (adaptive fields): max and RMS occlusion error at the vertices (0 to 1), percent of
  vertices in another state, and the percent of vertices computed exactly (the rest interpolated).

## The probe box

*point* — the probed receiver point (scene units); *occlusion* — the share of the light hidden from it
(0 lit, 1 umbra) and its state; *luxels visible* — of the light's luxels. The clusters engine (drawn in
the Luxels tab): hierarchy *nodes visited*, *clusters filled* (and their outline *edges*), *leaf
triangles* reached, triangles *projected* onto the light and *tested* against a few luxels' segments,
and the triangles and clusters that hide luxels. The light buffer (the Lightbuffer tab): *lb-regions
walked* around the point, *candidate triangles* listed there, triangles *projected*, and those that
hide luxels. All counts.

## The progress line and the bar at the bottom

The line under the progress bar names the stage running (with points done for fields); the window's
bottom bar shows short messages (a file written, a probe outside the receivers, a refused edit).
"""
