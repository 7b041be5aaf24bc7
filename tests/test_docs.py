"""The documentation site: it builds with Sphinx without a warning, every page and picture it
promises is there, every internal link and image resolves, and it works from ``file://`` in a
browser with nothing fetched from the network."""

import importlib.util
import json
import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
ARTIFACTS = ROOT / "artifacts" / "docs"


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("site")
    done = subprocess.run(
        [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", str(DOCS), str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, f"the docs build warned or failed:\n{done.stderr[-4000:]}"
    return out


class _Page(HTMLParser):
    """The links, pictures and element ids of one HTML page."""

    def __init__(self):
        super().__init__()
        self.links, self.sources, self.ids, self.images = [], [], set(), []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "a" and a.get("href"):
            self.links.append(a["href"])
        if tag in ("img", "script") and a.get("src"):
            self.sources.append(a["src"])
            if tag == "img":
                self.images.append(a["src"])
        if tag == "link" and a.get("href"):
            self.sources.append(a["href"])


def _parse(path):
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    return page


def _internal(url):
    parts = urlsplit(url)
    return not parts.scheme and not parts.netloc and not url.startswith("//")


def test_every_internal_link_and_picture_resolves_and_nothing_is_remote(site):
    pages = {p: _parse(p) for p in site.rglob("*.html")}
    broken, remote = [], []
    for path, page in pages.items():
        # the source listings too (viewcode's, under _modules): every name links to its entry
        for src in page.sources:
            if src.startswith("data:") or not urlsplit(src).path:
                continue
            if not _internal(src):
                remote.append(f"{path.relative_to(site)}: {src}")
            elif not (path.parent / unquote(urlsplit(src).path)).is_file():
                broken.append(f"{path.relative_to(site)}: {src}")
        for href in page.links:
            if not _internal(href) or href.startswith("mailto:"):
                continue
            parts = urlsplit(href)
            target = path if not parts.path else (path.parent / unquote(parts.path)).resolve()
            if target.is_dir():
                target = target / "index.html"
            if not target.is_file():
                broken.append(f"{path.relative_to(site)}: {href}")
            elif parts.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else _parse(target).ids
                if unquote(parts.fragment) not in ids:
                    broken.append(f"{path.relative_to(site)}: {href} (no such anchor)")
    assert not broken, broken[:20]
    # the site is read offline: scripts, styles and pictures all come from the build
    assert not remote, remote[:20]


def test_the_site_has_getting_started_a_guide_the_tutorials_and_the_gallery(site):
    index = (site / "index.html").read_text(encoding="utf-8")
    for page in ("getting-started.html", "guide/index.html", "tutorials/index.html", "gallery.html", "api.html"):
        assert (site / page).is_file(), page
        assert page in index, f"the front page does not link {page}"
    guide = sorted(p.stem for p in (site / "guide").glob("*.html") if p.stem != "index")
    assert len(guide) >= 6, guide
    text = re.sub(r"<[^>]+>", "", (site / "getting-started.html").read_text(encoding="utf-8"))
    assert "pip install mapwidget-shapes" in text


def _outputs(notebook):
    nb = json.loads(notebook.read_text(encoding="utf-8"))
    return [o.get("data", {}) for c in nb["cells"] for o in c.get("outputs", [])]


def _figures(notebook):
    """How many outputs of a notebook hold an inspector's page as a figure (mw.renderers.offline_page)."""
    return sum("mapwidget-figure" in "".join(d.get("text/html", "")) for d in _outputs(notebook))


@pytest.mark.parametrize("notebook", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_tutorial_is_a_page_with_its_pictures(site, notebook):
    outputs = _outputs(notebook)
    # an output with HTML shows that (an inspector's figure), the others their PNG
    pictures = sum("image/png" in d and "text/html" not in d for d in outputs)
    page = site / "tutorials" / f"{notebook.stem}.html"
    assert page.is_file(), f"{notebook.name} has no page"
    images = [src for src in _parse(page).images if "_images/" in src]
    # every picture the notebook saved is on its page (an inspector shows as the PNG it saves)
    assert len(images) == pictures, (notebook.name, len(images), pictures)
    html = page.read_text(encoding="utf-8")
    assert "widget-view+json" not in html and "require.min.js" not in html
    # each saved figure is on the page, and the viewer once, only where there are figures
    figures = _figures(notebook)
    assert html.count('<div class="mapwidget-figure"><script type="application/json">') == figures
    assert html.count("mountFigures();") == (1 if figures else 0)
    assert html.count("three.js r160") == (1 if figures else 0)


def test_the_tutorials_with_generated_shapes_save_their_inspector_as_a_figure():
    # the quickstart's demo and figure 3's sphere are made by the package: their pages turn
    for stem in ("01-quickstart", "03-figure3-north-pole"):
        assert _figures(ROOT / "notebooks" / f"{stem}.ipynb") == 1, stem


def test_the_gallery_shows_each_of_the_papers_ten_figures_with_its_notebook(site):
    conf = _conf()
    pictures = conf.gallery_pictures()
    assert sorted(pictures) == list(range(1, 11)), sorted(pictures)
    gallery = site / "gallery.html"
    html = gallery.read_text(encoding="utf-8")
    figures = re.findall(r"<figure.*?</figure>", html, re.S)
    assert len(figures) == 10
    for n, (stem, png) in pictures.items():
        assert png[:8] == b"\x89PNG\r\n\x1a\n"
        block = next((f for f in figures if f"Figure {n}</strong>" in f), None)
        assert block, f"Figure {n} has no captioned picture in the gallery"
        img = re.search(r'<img[^>]*src="([^"]+)"', block).group(1)
        assert (gallery.parent / img).read_bytes() == png, f"Figure {n} shows another picture"
        assert f"tutorials/{stem}.html" in block, f"Figure {n} does not link {stem}"


def test_the_api_reference_lists_every_public_name_and_no_private_parameter(site):
    import mapwidget

    api = (site / "api.html").read_text(encoding="utf-8")
    for name in mapwidget.__all__:
        where = f"{getattr(mapwidget, name).__module__}.{name}"
        assert f'id="{where}"' in api, f"{where} is missing from the API reference"
    # the summary table at the top names each of them
    table = api[: api.index('id="module-mapwidget.correspondence"')]
    missing = [n for n in mapwidget.__all__ if f">{n}<" not in table and f">mapwidget.{n}<" not in table]
    assert not missing, f"the summary table misses {missing}"
    assert "Parameters" in api and "Returns" in api
    params = re.findall(r'<em class="sig-param">.*?<span class="n"><span class="pre">([^<]+)</span>', api, re.S)
    assert params and not [p for p in params if p.startswith("_")]


def _conf():
    spec = importlib.util.spec_from_file_location("docs_conf", DOCS / "conf.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize(
    "signature, shown",
    [
        ("(a, b=1)", "(a, b=1)"),
        ("(a, *, _svd=None, k=3)", "(a, *, k=3)"),
        ("(a, *, _svd=None)", "(a)"),
        ("(x, d={'a': 1, '_b': 2}, _c=(1, 2))", "(x, d={'a': 1, '_b': 2})"),
    ],
)
def test_private_parameters_are_dropped_from_signatures(signature, shown):
    assert _conf()._public_signature(None, "function", "f", None, {}, signature, None) == (shown, None)


def test_readme_is_short_and_its_links_exist():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(readme.splitlines()) <= 150
    for target in re.findall(r"\]\(([^)]+)\)", readme):
        if target.startswith(("http://", "https://")):
            pytest.fail(f"the README links outside the repository: {target}")
        path = target.split("#")[0]
        assert (ROOT / path).exists(), f"the README links {target}, which does not exist"
    assert "@article{ovsjanikov2013analysis" in readme
    assert "mybinder.org/badge" not in readme


def test_citation_file_names_the_software_and_the_paper():
    import mapwidget

    cff = (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    assert re.search(r"^cff-version: 1\.2\.0$", cff, re.M)
    assert re.search(rf"^version: {re.escape(mapwidget.__version__)}$", cff, re.M), "CITATION.cff's version is stale"
    assert "preferred-citation:" in cff and "Analysis and Visualization of Maps Between Shapes" in cff


@pytest.mark.ui
def test_the_site_works_from_file_in_chromium(site):
    from helpers import CHROMIUM, launch_chromium

    if not Path(CHROMIUM).exists():
        pytest.fail(f"{CHROMIUM} is missing: scripts/test.sh installs Debian's chromium")
    from playwright.sync_api import sync_playwright

    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    pages = ["index.html", "gallery.html", "getting-started.html"] + [f"tutorials/{p.stem}.html" for p in NOTEBOOKS]
    with sync_playwright() as p:
        browser = launch_chromium(p)
        context = browser.new_context(viewport={"width": 1280, "height": 900})
        outside = []

        def block(route):
            if route.request.url.startswith("file://"):
                route.continue_()
            else:  # no network: anything else is refused and recorded
                outside.append(route.request.url)
                route.abort()

        context.route("**/*", block)
        page = context.new_page()
        errors = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        for name in pages:
            page.goto((site / name).as_uri())
            page.wait_for_load_state("load")
            # every picture decoded and drawn: a broken one has naturalWidth 0
            page.wait_for_function(
                "() => [...document.images].every(i => { i.loading = 'eager'; return i.complete && i.naturalWidth > 0 })",
                timeout=30_000,
            )
            count = page.evaluate("() => document.images.length")
            assert count > 0 or name == "index.html", f"{name} shows no picture"
            if name.startswith("tutorials/") and _figures(ROOT / "notebooks" / f"{Path(name).stem}.ipynb"):
                _turn_and_switch_the_figures(page, name)
            if name in ("index.html", "gallery.html", "tutorials/01-quickstart.html"):
                page.screenshot(path=str(ARTIFACTS / (name.replace("/", "-") + ".png")), full_page=True)
        browser.close()
    assert not outside, outside[:10]
    assert not errors, errors[:10]


def _turn_and_switch_the_figures(page, name):
    """Every figure of a tutorial draws its shapes in place of its PNG, turns when dragged and
    shows another picture of its menu when switched."""
    draws = "() => [...document.querySelectorAll('.mw-figure')].map(r => Number(r.dataset.draws || 0))"
    page.wait_for_function(f"() => ({draws})().length > 0 && ({draws})().every(n => n > 0)", timeout=60_000)
    assert page.evaluate("() => [...document.querySelectorAll('img.mw-fallback')].every(i => i.hidden)"), name
    figure = page.locator(".mw-figure").first
    figure.scroll_into_view_if_needed()
    canvas = figure.locator(".mw-view canvas").first
    before = canvas.evaluate("c => c.toDataURL()")
    box = canvas.bounding_box()
    drawn = page.evaluate(draws)[0]
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.down()
    page.mouse.move(box["x"] + box["width"] / 2 + 120, box["y"] + box["height"] / 2, steps=5)
    page.mouse.up()
    page.wait_for_function(f"() => ({draws})()[0] > {drawn}", timeout=30_000)
    turned = canvas.evaluate("c => c.toDataURL()")
    assert turned != before, f"{name}: dragging did not turn the shapes"
    menu = figure.locator("select")
    options = menu.locator("option")
    assert options.count() > 2, name
    drawn = page.evaluate(draws)[0]
    menu.select_option(index=options.count() - 1)
    page.wait_for_function(f"() => ({draws})()[0] > {drawn}", timeout=30_000)
    assert canvas.evaluate("c => c.toDataURL()") != turned, f"{name}: another picture drew the same"
