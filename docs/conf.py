"""Sphinx configuration of the documentation site: getting started, the user guide, the
tutorials (the notebooks, with their committed outputs), the gallery and the API reference.

    python -m pip install -e ".[docs]"
    python -m sphinx -W -b html docs docs/_build/html      # then open docs/_build/html/index.html

The site works from ``file://`` and loads nothing from the network (MathJax is served from the
build by sphinx-mathjax-offline; the notebooks' widgets are shown as the offline page or the PNG each one carries).
CI builds it with warnings as errors and opens it in Chromium (tests/test_docs.py).
"""

import base64
import json
import re
from pathlib import Path

import mapwidget
from mapwidget.viz.html import FIGURE_CLASS, figures_script

DOCS = Path(__file__).resolve().parent
NOTEBOOKS = DOCS.parent / "notebooks"

project = "mapwidget"
author = "mapwidget developers"
copyright = "2026, mapwidget developers"
release = mapwidget.__version__
version = release

extensions = [
    "myst_nb",  # Markdown pages and the notebooks, not executed: the committed outputs are shown
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",  # reads the numpydoc sections (Parameters, Returns, ...)
    "sphinx.ext.viewcode",
    "sphinx_copybutton",
    "sphinx-mathjax-offline",  # MathJax from the build, not a CDN: the site works offline
]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
exclude_patterns = ["_build", "**.ipynb_checkpoints"]

# --- notebooks -------------------------------------------------------------------------------
nb_execution_mode = "off"  # the tutorials run under nbval in CI; the site shows what they printed
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
myst_heading_anchors = 3
# No widget state is saved in the notebooks, so an embedded widget would draw nothing and its
# script would come from a CDN: show what each inspector puts beside its widget instead, its
# offline page where the notebook saved one (see "turnable figures" below), else its PNG.
nb_ipywidgets_js = {}
nb_mime_priority_overrides = [("html", "application/vnd.jupyter.widget-view+json", None)]
nb_output_stderr = "remove"  # progress bars and warnings the notebooks assert on are not the lesson

# --- API reference ---------------------------------------------------------------------------
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_use_rtype = False
autodoc_typehints = "none"  # the docstrings state types with shapes, e.g. (n_vertices, k) ndarray
# napoleon turns type phrases such as "(vertices, faces)" into cross-references;
# they are prose, not links, and "vertices" names attributes of two classes
suppress_warnings = ["ref.python", "mystnb.unknown_mime_type"]
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "show-inheritance": False}
autosummary_generate = False  # the summary tables link to the entries on the API pages


def _public_signature(app, what, name, obj, options, signature, return_annotation):
    """Drop parameters whose names start with an underscore: they are internal hooks, not API."""
    if not signature:
        return signature, return_annotation
    inner = signature[1:-1]
    parts, depth, start = [], 0, 0
    for i, ch in enumerate(inner):
        depth += ch in "([{"
        depth -= ch in ")]}"
        if ch == "," and depth == 0:
            parts.append(inner[start:i])
            start = i + 1
    parts.append(inner[start:])
    kept = [p for p in parts if not re.match(r"\s*\**_", p)]
    # a bare "*" left with nothing after it is not valid
    while kept and kept[-1].strip() == "*":
        kept.pop()
    return "(" + ",".join(kept).strip() + ")", return_annotation


# --- gallery ---------------------------------------------------------------------------------
# A notebook cell tagged "gallery-figure-N" draws the paper's Figure N; its last picture is the
# gallery's thumbnail, taken from the committed output (nothing is executed).
GALLERY = DOCS / "_gallery"


def gallery_pictures(notebooks=NOTEBOOKS):
    """``{figure number: (notebook stem, PNG bytes)}`` from the tagged cells of the notebooks."""
    found = {}
    for path in sorted(notebooks.glob("*.ipynb")):
        nb = json.loads(path.read_text(encoding="utf-8"))
        for cell in nb["cells"]:
            for tag in cell.get("metadata", {}).get("tags", []):
                m = re.fullmatch(r"gallery-figure-(\d+)", tag)
                if not m:
                    continue
                pngs = [o["data"]["image/png"] for o in cell.get("outputs", []) if "image/png" in o.get("data", {})]
                if not pngs:
                    raise ValueError(f"{path.name}: the cell tagged {tag} has no picture; run the notebook")
                data = pngs[-1] if isinstance(pngs[-1], str) else "".join(pngs[-1])
                found[int(m.group(1))] = (path.stem, base64.b64decode(data))
    return found


def _write_gallery(app):
    GALLERY.mkdir(exist_ok=True)
    for number, (_, png) in gallery_pictures().items():
        target = GALLERY / f"figure{number}.png"
        if not target.exists() or target.read_bytes() != png:  # unchanged files keep the build incremental
            target.write_bytes(png)


#: The line that tells nbval to compare a cell's output: for the tests, not for the reader.
CHECK_MARK = "# NBVAL_CHECK_OUTPUT"


def _hide_test_markers(app, doctree):
    """Drop the tests' marker lines from the tutorials' code cells."""
    from docutils import nodes

    for block in list(doctree.findall(nodes.literal_block)):
        text = block.astext()
        if CHECK_MARK not in text:
            continue
        kept = "\n".join(line for line in text.splitlines() if line.strip() != CHECK_MARK)
        block.replace_self(nodes.literal_block(kept, kept, **block.attributes))


# --- turnable figures ------------------------------------------------------------------------
# A tutorial whose shapes are generated saves its inspector's page as a figure in its output
# (mw.renderers.offline_page = True): the page's data and its PNG, without the viewer. A page of
# the site that holds figures gets the viewer once, inline (a module file is refused from
# file://), and it draws every figure where its PNG was.


def _figures_script(app, pagename, templatename, context, doctree):
    if FIGURE_CLASS in context.get("body", ""):
        context["body"] += figures_script()


def setup(app):
    app.connect("builder-inited", _write_gallery)
    app.connect("html-page-context", _figures_script)
    app.connect("autodoc-process-signature", _public_signature)
    app.connect("doctree-read", _hide_test_markers)


# --- theme -----------------------------------------------------------------------------------
html_theme = "furo"
html_title = f"mapwidget {release}"
html_static_path = ["_static"]
html_css_files = ["gallery.css"]
html_theme_options = {"navigation_with_keys": True}
html_last_updated_fmt = None
html_show_sourcelink = False
copybutton_prompt_text = r">>> |\.\.\. |\$ "
copybutton_prompt_is_regexp = True
