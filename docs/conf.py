"""Sphinx configuration for the halfcar_isd user guide."""

project = "halfcar_isd"
author = "halfcar_isd developers"
copyright = "2026, halfcar_isd developers"

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "numpydoc",
]
numpydoc_show_class_members = False
autodoc_member_order = "bysource"
html_theme = "alabaster"
html_static_path = ["_static"]
exclude_patterns = ["_build"]
