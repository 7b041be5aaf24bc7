"""One install: the widget layer's dependencies are core, and the engine still works without them."""

import subprocess
import sys

HIDDEN = ("ipywidgets", "pythreejs", "matplotlib")

ENGINE_WITHOUT_WIDGETS = """
import sys, importlib.abc

class Hide(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {hidden!r}:
            raise ModuleNotFoundError(f"No module named {{name!r}}", name=name.split(".")[0])
        return None

sys.meta_path.insert(0, Hide())
import numpy as np
import mapwidget as mw
from mapwidget import datasets

demo = datasets.demo_pair(subdivisions=2)
a = mw.analyze_map(demo.source, demo.target, demo.map, k=10)
d = mw.diagnose_map(demo.source, demo.target, demo.map, k=10)
rows = mw.compare_maps(demo.source, demo.target, {{"demo": demo.map}}, k=10)
print("engine ok", a.k, len(d.score), len(rows))
print("loaded:", sorted(m for m in {hidden!r} if m in sys.modules))
for name, make in (
    ("inspector", lambda: mw.MapInspector(demo.source, demo.target, demo.map, k=10)),
    ("figure", lambda: mw.plot_analysis(a)),
):
    try:
        make()
    except ImportError as exc:
        print(f"{{name}}:", exc)
"""


def test_engine_works_without_the_widget_dependencies():
    done = subprocess.run(
        [sys.executable, "-c", ENGINE_WITHOUT_WIDGETS.format(hidden=HIDDEN)], capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith("engine ok 10 ") and lines[1] == "loaded: []"
    # the widget layer says what is missing and how to get it, in one line
    for what, missing in (
        ("inspector: MapInspector needs ipywidgets", "ipywidgets"),
        ("figure: a static figure needs matplotlib", "matplotlib"),
    ):
        message = next(x for x in lines if x.startswith(what.split(":")[0] + ":"))
        assert message.startswith(what) and f"pip install {missing}" in message, message
        assert "the engine works without it" in message


def test_the_widget_dependencies_are_core():
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib
    from pathlib import Path

    meta = tomllib.loads((Path(__file__).resolve().parent.parent / "pyproject.toml").read_text())["project"]
    names = {dep.split(">=")[0].strip() for dep in meta["dependencies"]}
    assert set(HIDDEN) <= names
    assert meta["optional-dependencies"]["widget"] == []  # the old extra still resolves
