"""The layout measurer itself (tests/text_layout.py): it finds overlaps that are there and none that are not."""

import pytest

pv = pytest.importorskip("pyvista")
matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")

from tests.text_layout import covered_fraction, mpl_boxes, overlaps, vtk_boxes, vtk_content_mask  # noqa: E402


def test_vtk_boxes_find_texts_and_scalar_bar_parts():
    p = pv.Plotter(off_screen=True, window_size=(600, 400))
    m = pv.Sphere()
    m["s"] = m.points[:, 2]
    p.add_mesh(m, scalars="s", show_scalar_bar=False)
    p.add_scalar_bar(title="a title", n_labels=3, vertical=False, position_x=0.3, position_y=0.05)
    p.add_text("apart", position=(10, 300), font_size=12, name="apart")
    p.add_text("one", position=(10, 200), font_size=12, name="one")
    p.add_text("two", position=(14, 204), font_size=12, name="two")  # drawn over "one"
    boxes = vtk_boxes(p)
    labels = {b.label.split(":")[1] for b in boxes}
    assert {"apart", "one", "two"} <= labels
    assert sum("/title" in b.label or "/labels" in b.label or "/bar" in b.label for b in boxes) == 3
    found = overlaps(boxes)
    assert any({a.split(":")[1], b.split(":")[1]} == {"one", "two"} for a, b in found)
    assert not any("apart" in a or "apart" in b for a, b in found)
    by = {b.label.split(":")[1]: b for b in boxes}
    assert by["apart"].y1 < by["one"].y0  # y grows downward: the text placed higher is above
    mask = vtk_content_mask(p)
    assert 0.05 < mask.mean() < 0.6  # the sphere, not the background
    assert covered_fraction(mask, by["apart"]) == 0.0
    p.close()


def test_mpl_boxes_find_colliding_texts_only():
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4, 3), dpi=100)
    ax.plot([0, 1], [0, 1], label="line")
    ax.legend(loc="lower right")
    ax.set_title("title")
    ax.text(0.1, 0.8, "note")
    assert overlaps(mpl_boxes(fig)) == []
    ax.text(0.12, 0.81, "collides")
    assert any("collides" in a or "collides" in b for a, b in overlaps(mpl_boxes(fig)))
    plt.close(fig)


def test_mpl_boxes_annotations_by_their_text_and_twins_by_their_drawn_axes():
    """An annotation is measured by its text, not by its arrow's bounding box; a twin axes' hidden shared
    axis adds no tick labels; a twin's drawn tick labels are measured."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(4, 3), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_axes([0.15, 0.15, 0.7, 0.7])
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.text(0.5, 0.5, "middle", ha="center", va="center")
    ann = ax.annotate("far", (0.9, 0.9), xytext=(0.1, 0.1), arrowprops=dict(arrowstyle="->"))
    assert overlaps(mpl_boxes(fig)) == []  # the arrow crosses "middle", but its text is far from it
    top = ax.twiny()
    top.set_xlim(0, 1)
    top.set_xticks([0.25, 0.75], ["a", "b"])
    labels = [b.label for b in mpl_boxes(fig)]
    assert "a1:xtick:a" in labels and "a1:xtick:b" in labels
    assert not any(lab.startswith("a1:ytick") for lab in labels)  # the shared y axis is not drawn twice
    ann.set_position((0.52, 0.52))  # now the text itself collides
    assert overlaps(mpl_boxes(fig))
