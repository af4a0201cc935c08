"""Sphinx configuration of the pd_implicit site (``python3 -m sphinx -W -b html docs docs/_build/html``).

Why Sphinx: the API reference comes from the docstrings by autodoc, the tutorials are plain Python scripts
that sphinx-gallery runs at every build (a broken example fails the build, its figures are made then), and
myst-parser reads the existing Markdown notes unchanged. The scene and command-line references are written
here, at build time, by :mod:`pd_implicit.docgen` from the parser's schema and the argparse parser.
"""
from __future__ import annotations

import os
import pathlib
import sys

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))          # the checkout's package, even without an install
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("DASK_LOGGING__DISTRIBUTED", "warning")     # the study tutorial's cluster: no INFO lines

import pd_implicit  # noqa: E402
from pd_implicit import docgen  # noqa: E402

project = "pd_implicit"
author = "pd_implicit developers"
release = version = pd_implicit.__version__
copyright = "2026, pd_implicit developers"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "sphinx_gallery.gen_gallery",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "tutorials/README.rst", "**/GALLERY_HEADER.rst",
                    "sg_execution_times.rst"]
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
html_theme = "furo"
html_title = f"pd_implicit {release}"
templates_path = []

autodoc_member_order = "bysource"
autodoc_typehints = "description"
napoleon_google_docstring = False

sphinx_gallery_conf = {
    "examples_dirs": ["tutorials"],
    "gallery_dirs": ["auto_tutorials"],
    "filename_pattern": r"/plot_",               # every tutorial runs at build time
    "within_subsection_order": "FileNameSortKey",
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "download_all_examples": False,
    "remove_config_comments": True,
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "capture_repr": ("_repr_html_",),          # a block's last value is shown only when it is a table
    "reset_modules": ("matplotlib",),
}


def _write_references(app):
    """The generated pages (never edited by hand): docs/reference/scene.md and cli.md."""
    out = HERE / "reference"
    out.mkdir(exist_ok=True)
    for name, text in (("scene.md", docgen.scene_reference()), ("cli.md", docgen.cli_reference())):
        path = out / name
        if not path.exists() or path.read_text() != text:   # unchanged: keep the file (no rebuild)
            path.write_text(text)


def setup(app):
    app.connect("builder-inited", _write_references)
