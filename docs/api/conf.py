"""Sphinx configuration of boundfit's API reference (``make docs``): the pages come from the
docstrings of the public names (autodoc, numpydoc sections); warnings are errors in CI."""

from importlib.metadata import version as _version

project = "boundfit"
author = "the boundfit authors"
copyright = "the boundfit authors, Apache License 2.0"
release = _version("boundfit")
version = ".".join(release.split(".")[:2])

extensions = ["sphinx.ext.autodoc", "sphinx.ext.mathjax", "numpydoc"]
root_doc = "index"
exclude_patterns = ["_build"]

autodoc_typehints = "signature"
autodoc_preserve_defaults = True      # signatures show the defaults as written
numpydoc_show_class_members = False   # the pages list the public members explicitly
numpydoc_xref_param_type = False
nitpicky = False

html_theme = "alabaster"
html_title = f"boundfit {release} API reference"
