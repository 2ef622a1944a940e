"""Sphinx configuration for the halfcar_isd user guide.

Offline by design: intersphinx reads the inventories kept in ``_inventories/`` (see
``scripts/make_inventories.py``), and the gallery is built from ``../examples``.
``-D plot_gallery=0`` builds the gallery pages without running the examples (the
test suite does that; it runs every example headless on its own).
"""

import pathlib
import re
import sys

sys.path.insert(0, str(pathlib.Path(__file__).parent / "_ext"))   # gallery_hooks

project = "halfcar_isd"
author = "halfcar_isd developers"
copyright = "2026, halfcar_isd developers"

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.intersphinx",
    "matplotlib.sphinxext.plot_directive",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
]
numpydoc_show_class_members = False
autodoc_member_order = "bysource"
html_theme = "alabaster"
html_static_path = ["_static"]
html_css_files = ["custom.css"]
exclude_patterns = ["_build", "auto_examples/*.ipynb", "auto_examples/*.py",
                    "auto_examples/*.zip", "auto_examples/*.json", "auto_examples/*.md5"]

# -- intersphinx: local inventories, so that the build works offline -------------------------
_INV = pathlib.Path(__file__).parent / "_inventories"
intersphinx_mapping = {
    "control": ("https://python-control.readthedocs.io/en/0.10.2/", str(_INV / "control.inv")),
    "numpy": ("https://numpy.org/doc/stable/", str(_INV / "numpy.inv")),
    "scipy": ("https://docs.scipy.org/doc/scipy/", str(_INV / "scipy.inv")),
    "matplotlib": ("https://matplotlib.org/stable/", str(_INV / "matplotlib.inv")),
}
intersphinx_timeout = 1

# -- the plot directive of the tutorials ------------------------------------------------------
plot_include_source = True
plot_html_show_source_link = False
plot_html_show_formats = False
plot_formats = [("png", 90)]
plot_rcparams = {"figure.figsize": (7.0, 4.2)}

# -- sphinx-gallery: every examples/*.py that opens with a title and an ===== underline -------
_EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
_TITLED = re.compile(r'^[rRuU]?"""[^\n]+\n=+\n')


def _untitled():
    """Example files without a gallery title, left out (a regex for ignore_pattern)."""
    names = [p.name for p in sorted(_EXAMPLES.glob("*.py"))
             if not _TITLED.match(p.read_text(encoding="utf-8"))]
    return "|".join(re.escape(n) + "$" for n in names) or r"^$"


sphinx_gallery_conf = {
    "examples_dirs": str(_EXAMPLES),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r".*\.py",          # run every example (figures in the docs)
    "ignore_pattern": _untitled(),
    "download_all_examples": True,          # .py and Jupyter notebooks
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "reset_modules": ("matplotlib", "gallery_hooks.keep_figures_open"),
    "doc_module": ("halfcar_isd",),
    "reference_url": {"halfcar_isd": None},
    "backreferences_dir": None,
    "show_memory": False,
    "capture_repr": ("_repr_html_", "__repr__"),
}

# numpydoc renames the citations of a References section per docstring; a reference
# listed for reading but not cited in the text is not a defect of the page
suppress_warnings = ["ref.citation"]
