"""Sphinx configuration: the API reference, built from the numpydoc docstrings.

    python -m sphinx -W --keep-going -b html docs docs/_build/html

CI builds it with warnings as errors (tests/test_docs.py).
"""

import mapwidget

project = "mapwidget"
author = "mapwidget developers"
release = mapwidget.__version__
version = release

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",  # reads the numpydoc sections (Parameters, Returns, ...)
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
]
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False
autodoc_typehints = "none"  # the docstrings state types with shapes, e.g. (n_vertices, k) ndarray
# napoleon turns type phrases such as "(vertices, faces)" into cross-references;
# they are prose, not links, and "vertices" names attributes of two classes
suppress_warnings = ["ref.python"]
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "show-inheritance": False}
# the widget layer's optional dependencies may be missing where the docs are built
autodoc_mock_imports = []
exclude_patterns = ["_build"]
html_theme = "alabaster"
html_static_path = []
