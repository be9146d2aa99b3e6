"""Sphinx configuration: the user guide (MyST Markdown), the API reference generated from
the numpydoc docstrings and the gallery of ``examples/`` (sphinx-gallery, which runs them at a
tiny scale). Build: ``python -m sphinx -W docs docs/_build``."""

import sys
from importlib.metadata import version as _version
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))  # _gallery, the examples' arguments

project = "gluondiag"
author = "the gluondiag developers"
copyright = f"2026, {author}"
release = _version("gluondiag")
extensions = ["sphinx.ext.autodoc", "sphinx.ext.autosummary", "numpydoc", "myst_parser",
              "sphinx_gallery.gen_gallery"]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build", "sg_execution_times.rst"]
templates_path = ["_templates"]
autosummary_generate = True
autodoc_member_order = "bysource"
numpydoc_show_class_members = False
myst_heading_anchors = 3
html_theme = "pydata_sphinx_theme"   # scikit-learn's, SciPy's and MNE-Python's
html_title = f"gluondiag {release}"
html_theme_options = {
    # the navbar: the top-level pages of the index's toctrees, all shown (no "More" menu)
    "header_links_before_dropdown": 8,
    "navbar_align": "left",
    # The page's own contents under the section's pages, left, and no right column: at 1280 px
    # the text column then holds code lines of 100 characters.
    "secondary_sidebar_items": [],
    "show_toc_level": 2,
    "navigation_with_keys": False,
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version", "theme-version"],
}
# Left: the section's pages, then the page's own sections (the theme's components since 0.13;
# the landing page has neither).
html_sidebars = {"index": [], "**": ["sidebar-nav-bs", "page-toc"]}
sphinx_gallery_conf = {
    "examples_dirs": "../examples",
    "gallery_dirs": "gallery",
    "filename_pattern": r"\.py$",           # run every example, not only plot_*
    "reset_argv": "_gallery.tiny_arguments",
    "abort_on_example_error": True,
    "download_all_examples": False,
}


def _skip_metadata_requests(app, what, name, obj, skip, options):
    """scikit-learn's generated ``set_*_request`` methods document its metadata routing, not
    ours (their docstrings refer to its own documentation)."""
    return True if name.startswith("set_") and name.endswith("_request") else skip


def _public_names():
    """(module, name) of every public class and function defined in a public gluondiag module."""
    import importlib
    import pkgutil

    import gluondiag

    for info in pkgutil.walk_packages(gluondiag.__path__, "gluondiag."):
        if any(part.startswith("_") for part in info.name.split(".")):
            continue  # private modules (and __main__, whose import runs the command line)
        module = importlib.import_module(info.name)
        for name, obj in vars(module).items():
            if not name.startswith("_") and getattr(obj, "__module__", None) == info.name \
                    and callable(obj):
                yield info.name, name


def _check_every_public_name(app, exception):
    """Warn (an error under ``-W``) of a public class or function the reference lacks."""
    if exception is not None or app.builder.name != "html":
        return
    from sphinx.util import logging

    out = Path(app.outdir) / "generated"
    for module, name in _public_names():
        page = out / f"{module}.html"
        if not page.is_file() or f'id="{module}.{name}"' not in page.read_text():
            logging.getLogger(__name__).warning(f"{module}.{name} is not in the API reference")


def setup(app):
    app.connect("autodoc-skip-member", _skip_metadata_requests)
    app.connect("build-finished", _check_every_public_name)
