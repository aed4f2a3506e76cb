"""Sphinx configuration of the lightbuffer_viz documentation (``make docs``).

The site is built with the PyData theme, numpydoc for the docstrings, autosummary for the API reference
(stubs in ``docs/api/generated``), myst-parser for the design document (``docs/design.md``, kept in
Markdown: it is the one the code cites by section) and sphinx-gallery for ``examples/`` (executed on
every build into ``docs/gallery``; VTK renders headless through EGL).

Two pages are written from the code at build time, so they cannot drift from it: the command-line
reference (``lbviz <command> --help`` of every command, from :func:`lightbuffer_viz.cli.build_parser`)
and the list of teaching steps (:data:`apps.teaching.STEPS`, with the captions measured in the committed
run under ``docs/images/teach``). Both go to ``docs/_generated`` (ignored by git).
"""

import os
import sys
from importlib.metadata import PackageNotFoundError
from importlib.metadata import version as _version
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))  # the package and apps/ from this checkout, installed or not

# headless rendering for the gallery, before anything imports VTK
os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
os.environ.setdefault("MPLBACKEND", "Agg")

import pyvista
from pyvista.plotting.utilities.sphinx_gallery import Scraper

import lightbuffer_viz  # noqa: F401  (fail here, clearly, when the package cannot be imported)

pyvista.OFF_SCREEN = True
pyvista.BUILDING_GALLERY = True  # plotters stay alive after show() so the scraper can save them

# -- project -------------------------------------------------------------------------------------------
project = "lightbuffer_viz"
author = "the lightbuffer_viz authors"
copyright = "the lightbuffer_viz authors, MIT licence"
try:
    release = _version("lightbuffer_viz")
except PackageNotFoundError:  # not installed (only on sys.path): the checkout's pyproject says it
    release = "0.1.0"
version = release

# -- extensions ----------------------------------------------------------------------------------------
extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
# Markdown pages: the design, the benchmarks (with the full tables under bench/ and the study's report),
# the layout; the teaching run's README under images/ is data the teaching page draws from, not a page
exclude_patterns = ["_build", "_generated", "images", "gallery/*.ipynb",
                    "**/*.py.md5", "sg_execution_times.rst"]
templates_path = ["_templates"]

# autodoc / autosummary / numpydoc
autosummary_generate = True
autosummary_imported_members = False
autodoc_typehints = "none"  # the numpydoc sections say the types
autodoc_member_order = "bysource"
numpydoc_show_class_members = False  # the class template (_templates/autosummary/class.rst) documents members
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# myst: the design document uses plain CommonMark plus tables
myst_enable_extensions = []
myst_heading_anchors = 3

# -- sphinx-gallery ------------------------------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "gallery",
    "filename_pattern": r"plot_",  # every plot_*.py is executed (the test suite runs them all too)
    "within_subsection_order": "FileNameSortKey",
    "image_scrapers": ("matplotlib", Scraper()),
    "reset_modules": ("matplotlib",),
    "download_all_examples": False,
    "remove_config_comments": True,
    "show_memory": False,
    "plot_gallery": "True",
    # run every example, then fail the build if any of them raised (with each one's traceback)
    "abort_on_example_error": False,
    "only_warn_on_example_error": False,
    "capture_repr": ("_repr_html_", "__repr__"),
    "matplotlib_animations": False,
}

# -- HTML ----------------------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = "lightbuffer_viz"
html_static_path = []
html_logo = None
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "header_links_before_dropdown": 6,
    "navbar_align": "left",
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
    "secondary_sidebar_items": ["page-toc"],
}
html_context = {"default_mode": "light"}
html_show_sourcelink = False


# -- pages written from the code -----------------------------------------------------------------------
def _indent(text, by="   "):
    return "\n".join(by + line if line.strip() else "" for line in text.splitlines())


def write_cli_reference(path):
    """``lbviz --help`` and ``lbviz <command> --help`` for every command, as literal blocks."""
    from lightbuffer_viz.cli import build_parser

    parser = build_parser()
    columns = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "100"  # argparse wraps to the terminal's width; a fixed one keeps the page stable
    try:
        text = _cli_pages(parser)
    finally:
        if columns is None:
            del os.environ["COLUMNS"]
        else:
            os.environ["COLUMNS"] = columns
    path.write_text(text, encoding="utf-8")


def _cli_pages(parser):
    import argparse

    lines = [".. This file is written by docs/conf.py from lightbuffer_viz.cli.build_parser(); do not edit.", "",
             "``lbviz --help``", "-" * 16, "", "::", "", _indent(parser.format_help()), ""]
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, command in sub.choices.items():
        title = f"``lbviz {name}``"
        lines += [f".. _cli-{name}:", "", title, "-" * len(title), "", "::", "", _indent(command.format_help()), ""]
    return "\n".join(lines) + "\n"


def _rst_text(text):
    """``text`` as literal reST inline text: the markup characters escaped (captions hold ``|x|``, ``d_p``)."""
    text = text.replace("\\", "\\\\")
    for c in "*`|_[]<>":
        text = text.replace(c, "\\" + c)
    return text


def write_teaching_steps(path):
    """One section per teaching step: title, what it shows, the committed picture and its measured caption."""
    from apps.teaching import STEPS

    pictures = DOCS / "images" / "teach"
    lines = [".. This file is written by docs/conf.py from apps.teaching.STEPS and docs/images/teach; do not edit.",
             ""]
    for s in STEPS:
        title = _rst_text(f"{s.number}. {s.title}")
        lines += [f".. _teach-step-{s.number}:", "", title, "-" * len(title), "", _rst_text(s.summary), ""]
        png = pictures / f"{s.stem}.png"
        if png.exists():
            lines += [f".. figure:: /images/teach/{png.name}", f"   :alt: step {s.number}: {s.title}",
                      "   :width: 100%", ""]
        caption = pictures / f"{s.stem}.txt"
        if caption.exists():
            lines += ["*Measured in the committed run:* " + _rst_text(caption.read_text(encoding="utf-8").strip()), ""]
        gif = pictures / f"{s.stem}.gif"
        if gif.exists():
            lines += [f"The animation: :download:`{gif.name} </images/teach/{gif.name}>`.", ""]
        lines += [f"Make it yourself: ``lbviz teach {s.number} -o out/teach/``.", ""]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def _write_generated(app):
    out = DOCS / "_generated"
    out.mkdir(exist_ok=True)
    write_cli_reference(out / "cli_reference.rst")
    write_teaching_steps(out / "teaching_steps.rst")


def setup(app):
    app.connect("builder-inited", _write_generated)
