"""Where a picture's text, colour bars and legends land: display boxes, measured from the rendering.

Used by the tests that check that no text overlaps anything (issue: "pictures that read at a glance").

* :func:`vtk_boxes` measures a PyVista plotter.  Every 2-D overlay (text, corner annotation, point
  labels, scalar bar, legend) is rendered alone on the empty background and its box is the bounding
  box of the pixels it changed.  A scalar bar is measured in three parts: ``title``, ``labels`` (its
  tick labels) and ``bar`` (the colour strip), so a title touching its tick labels is caught.  Nothing
  here knows how a view placed its text: the box is what was drawn.
* :func:`mpl_boxes` measures a matplotlib figure from its artists' window extents: titles, axis labels,
  tick labels, texts and annotations, legends and colour bars.  An annotation is measured by its text
  (its arrow is a line: the line's bounding box says nothing about what the line crosses), and the tick
  labels of an axis that is not drawn (a twin axes' shared axis) are left out.
* :func:`overlaps` lists the pairs of boxes that intersect (after shrinking each by a pixel, so that
  touching anti-aliased edges do not count; pass ``gap`` to demand clear space instead).

Boxes are ``Box(label, x0, y0, x1, y1)`` in pixels of the rendered image, x to the right, y down,
``x1`` / ``y1`` exclusive.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Box(NamedTuple):
    """One drawn element's extent in image pixels (x right, y down; x1, y1 exclusive)."""

    label: str
    x0: float
    y0: float
    x1: float
    y1: float

    @property
    def area(self) -> float:
        return max(0.0, self.x1 - self.x0) * max(0.0, self.y1 - self.y0)

    def intersects(self, other: "Box", gap: float = -1.0) -> bool:
        """Whether the two boxes come closer than ``gap`` pixels (``gap < 0``: overlap by more than -gap)."""
        return (self.x0 - gap < other.x1 and other.x0 - gap < self.x1
                and self.y0 - gap < other.y1 and other.y0 - gap < self.y1)


def overlaps(boxes: list[Box], gap: float = -1.0, ignore: tuple = ()) -> list[tuple[str, str]]:
    """The pairs of labels whose boxes intersect (see :meth:`Box.intersects`), skipping pairs in ``ignore``.

    ``ignore`` holds frozensets of two labels, or single labels whose every pair is skipped.
    """
    out = []
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            if a.label in ignore or b.label in ignore or frozenset((a.label, b.label)) in ignore:
                continue
            if a.intersects(b, gap):
                out.append((a.label, b.label))
    return out


# ------------------------------------------------------------------------------------------ VTK
def _image(plotter) -> np.ndarray:
    plotter.render()
    return np.asarray(plotter.screenshot(return_img=True)).astype(np.int16)


def _ink_box(img: np.ndarray, base: np.ndarray, label: str, threshold: int = 24) -> Box | None:
    changed = np.abs(img - base).max(axis=2) > threshold
    if not changed.any():
        return None
    ys = np.nonzero(changed.any(axis=1))[0]
    xs = np.nonzero(changed.any(axis=0))[0]
    return Box(label, float(xs[0]), float(ys[0]), float(xs[-1] + 1), float(ys[-1] + 1))


def _name(plotter, renderer, prop, k: int) -> str:
    """``r<renderer>:<actor name>[:<its text>]``: PyVista's name where it was given one, else the class."""
    name = prop.GetClassName()
    for key, actor in getattr(renderer, "actors", {}).items():
        if actor is prop and "Addr=" not in key:
            name = key
    text = ""
    if prop.IsA("vtkTextActor"):
        text = prop.GetInput() or ""
    elif prop.IsA("vtkCornerAnnotation"):
        text = " | ".join(filter(None, (prop.GetText(i) for i in range(8))))
    elif prop.IsA("vtkScalarBarActor"):
        text = prop.GetTitle() or ""
    text = " ".join(text.split())[:40]
    return f"r{k}:{name}" + (f":{text}" if text else "")


def vtk_props(plotter) -> list:
    """Every (renderer index, renderer, prop) of the plotter: 3-D props and 2-D overlays."""
    out = []
    for k, r in enumerate(plotter.renderers):
        props = r.GetViewProps()
        props.InitTraversal()
        for _ in range(props.GetNumberOfItems()):
            out.append((k, r, props.GetNextProp()))
    return out


def _is_overlay(prop) -> bool:
    return prop.IsA("vtkActor2D") or prop.IsA("vtkCornerAnnotation")


def vtk_boxes(plotter, threshold: int = 24) -> list[Box]:
    """The box of every visible 2-D overlay of a PyVista plotter, measured by drawing it alone over the 3-D scene.

    The plotter must be off-screen (or shown) and is left as it was.  Scalar bars give three boxes,
    ``<name>/title``, ``<name>/labels`` and ``<name>/bar``.  Overlays that draw nothing are left out.
    """
    _image(plotter)  # a first render frames the camera on what is visible: do it with everything shown
    props = vtk_props(plotter)
    visible = [p.GetVisibility() for _, _, p in props]
    for _, _, p in props:
        if _is_overlay(p):
            p.SetVisibility(False)  # the 3-D scene stays: labels it hides are not drawn, and not measured
    boxes = []
    try:
        base = _image(plotter)
        for (k, r, p), was in zip(props, visible):
            if not was or not _is_overlay(p):
                continue
            label = _name(plotter, r, p, k)
            p.SetVisibility(True)
            if p.IsA("vtkScalarBarActor"):
                boxes += _scalar_bar_boxes(plotter, p, base, label, threshold)
            else:
                box = _ink_box(_image(plotter), base, label, threshold)
                if box is not None:
                    boxes.append(box)
            p.SetVisibility(False)
    finally:
        for (_, _, p), was in zip(props, visible):
            p.SetVisibility(was)
        plotter.render()
    return boxes


def _scalar_bar_boxes(plotter, bar, base, label, threshold):
    title, ticks, strip = bar.GetTitle(), bar.GetDrawTickLabels(), bar.GetDrawColorBar()
    out = []
    try:
        for part, (t, lab, col) in {"title": (title, False, False), "labels": ("", ticks, False),
                                     "bar": ("", False, strip)}.items():
            bar.SetTitle(t)
            bar.SetDrawTickLabels(lab)
            bar.SetDrawColorBar(col)
            box = _ink_box(_image(plotter), base, f"{label}/{part}", threshold)
            if box is not None:
                out.append(box)
    finally:
        bar.SetTitle(title)
        bar.SetDrawTickLabels(ticks)
        bar.SetDrawColorBar(strip)
    return out


def _drawn_by(plotter, keep, threshold: int) -> np.ndarray:
    """Pixels that the visible props for which ``keep(renderer index, prop)`` holds change from the empty
    background (every other prop hidden); the plotter is left as it was."""
    _image(plotter)  # as in vtk_boxes: the camera framed with everything shown
    props = vtk_props(plotter)
    visible = [p.GetVisibility() for _, _, p in props]
    try:
        for _, _, p in props:
            p.SetVisibility(False)
        base = _image(plotter)
        for (k, _, p), was in zip(props, visible):
            if was and keep(k, p):
                p.SetVisibility(True)
        img = _image(plotter)
    finally:
        for (_, _, p), was in zip(props, visible):
            p.SetVisibility(was)
        plotter.render()
    return np.abs(img - base).max(axis=2) > threshold


def vtk_content_mask(plotter, threshold: int = 24, renderers: tuple | None = None) -> np.ndarray:
    """Pixels that the 3-D props (everything but the 2-D overlays) change from the empty background.

    ``renderers``: only the props of these renderer indices (default all).  A bool image, True where
    3-D content is drawn; e.g. to check that a legend does not cover the shadows it explains.
    """
    return _drawn_by(plotter, lambda k, p: not _is_overlay(p) and (renderers is None or k in renderers), threshold)


def covered_fraction(mask: np.ndarray, box: Box) -> float:
    """The share of ``box``'s pixels where ``mask`` is True (0 for an empty box)."""
    x0, y0 = max(0, int(box.x0)), max(0, int(box.y0))
    x1, y1 = min(mask.shape[1], int(np.ceil(box.x1))), min(mask.shape[0], int(np.ceil(box.y1)))
    if x1 <= x0 or y1 <= y0:
        return 0.0
    return float(mask[y0:y1, x0:x1].mean())


# ----------------------------------------------------------------------------------- matplotlib
def mpl_boxes(fig, min_area: float = 1.0) -> list[Box]:
    """The window extent of every drawn text-like artist of a matplotlib figure, in image pixels.

    Titles, axis labels, the tick labels matplotlib draws, texts and annotations (``a<k>:text:...``,
    ``a<k>:xtick:...``, ``a<k>:ytick:...``), each legend as one box (``legend<k>``) and each colour bar's axes
    (``a<k>:colorbar``; its tick labels and label are listed like any axes').  The figure is drawn first.
    """
    from matplotlib.text import Annotation, Text

    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    height = fig.bbox.height
    out = []

    def add(label, artist):
        # an annotation's own extent includes its arrow's bounding box; measure the text it writes
        ext = (Text.get_window_extent(artist, renderer) if isinstance(artist, Annotation)
               else artist.get_window_extent(renderer))
        b = Box(label, float(ext.x0), float(height - ext.y1), float(ext.x1), float(height - ext.y0))
        if b.area >= min_area:
            out.append(b)

    def drawn(t):
        return t.get_visible() and t.get_text().strip() != ""

    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    in_legend = {id(t) for leg in legends for t in [*leg.get_texts(), leg.get_title()]}
    for t in fig.texts:
        if drawn(t) and id(t) not in in_legend:
            add(f"fig:text:{t.get_text()[:40]}", t)
    for k, ax in enumerate(fig.axes):
        if not ax.get_visible():
            continue
        if ax.get_label() == "<colorbar>":
            add(f"a{k}:colorbar", ax)
        ticks = set()
        if ax.axison:
            for name, axis in (("xtick", ax.xaxis), ("ytick", ax.yaxis)):
                for tick in axis._update_ticks():  # the ticks matplotlib draws (in the view interval)
                    for t in (tick.label1, tick.label2):
                        ticks.add(id(t))
                        if drawn(t) and axis.get_visible():
                            add(f"a{k}:{name}:{t.get_text()[:40]}", t)
        for axis in (ax.xaxis, ax.yaxis):
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                ticks.update((id(tick.label1), id(tick.label2)))
        for t in ax.findobj(Text, include_self=False):
            if id(t) in ticks or id(t) in in_legend or not drawn(t):
                continue
            if t is ax.xaxis.label or t is ax.yaxis.label:
                if not ax.axison:
                    continue
            add(f"a{k}:text:{t.get_text()[:40]}", t)
    for k, leg in enumerate(legends):
        if leg.get_visible():
            add(f"legend{k}", leg)
    return out


def vtk_actor_mask(plotter, names, renderer: int, threshold: int = 24) -> np.ndarray:
    """Pixels drawn by only the named 3-D actors (``renderer.actors`` keys) of one renderer.

    Like :func:`vtk_content_mask`, with every other prop hidden: e.g. the luxel view's projected
    occluders alone, to check that its legend does not cover them.
    """
    actors = plotter.renderers[renderer].actors
    # VTK objects compared by their C++ address: Python ids of wrappers that are let go are reused
    wanted = {actors[n].GetAddressAsString("vtkObject") for n in names if n in actors}
    return _drawn_by(plotter, lambda k, p: k == renderer and p.GetAddressAsString("vtkObject") in wanted, threshold)


# ------------------------------------------------------------------------------------ the checks
def _own_strip(a, b):
    """Pairs that are one mark by design: a colour bar's strip and its own tick labels, two axes of one panel
    at their common corner, and an overlay ``X`` with its outline ``X_edge`` (the GUI's probe marker)."""
    (pa, _, ka), (pb, _, kb) = a.rpartition("/"), b.rpartition("/")
    if pa == pb and {ka, kb} == {"bar", "labels"}:
        return True
    ra, rb = a.split(":")[0], b.split(":")[0]
    na, nb = a.split(":")[1], b.split(":")[1]
    if ra == rb and {na, nb} in ({na, na + "_edge"}, {nb, nb + "_edge"}):
        return True
    return ra == rb and na.startswith("axis_") and nb.startswith("axis_")


def check_layout(p):
    """The boxes of every overlay: none overlaps another, a colour bar's title clears its labels by 2 px,
    each lies inside the window.  Returns the boxes."""
    boxes = vtk_boxes(p)
    assert len(boxes) >= 1
    w, h = p.window_size
    for b in boxes:
        assert b.x0 >= 0 and b.y0 >= 0 and b.x1 <= w and b.y1 <= h, f"{b} leaves the {w} x {h} window"
    bad = [(a, b) for a, b in overlaps(boxes) if not _own_strip(a, b)]
    assert bad == [], f"overlapping: {bad}"
    by = {b.label: b for b in boxes}
    for label, b in by.items():
        if label.endswith("/title"):
            labels = by.get(label[:-len("title")] + "labels")
            if labels is not None:
                assert not b.intersects(labels, gap=2), f"{label} closer than 2 px to its labels"
    return boxes
