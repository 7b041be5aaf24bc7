"""Shared test helpers (a module, not conftest: notebooks/ has a conftest too)."""

import functools
import os
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np


def wait_until(condition, *, timeout, what, pause=None, interval=0.25, state=None):
    """``condition()``'s first value that is not None or False, polled every ``interval`` seconds for
    at most ``timeout``; a test failure naming ``what`` when it never comes (an array counts as a value). ``pause`` waits between polls (a page's
    ``wait_for_timeout``, in milliseconds, lets its events run); default ``time.sleep``. ``state()``,
    if given, says in the failure what there was instead."""
    import time

    import pytest

    deadline = time.monotonic() + timeout
    while True:
        value = condition()
        if value is not None and value is not False:
            return value
        if time.monotonic() > deadline:
            pytest.fail(f"timed out after {timeout} s waiting for {what}" + (f": {state()}" if state else ""))
        if pause is None:
            time.sleep(interval)
        else:
            pause(1000 * interval)


#: JavaScript: how many times an offline page's viewer has drawn (``viewer.js`` counts them).
DRAWS_JS = "() => Number(document.body.dataset.draws || 0)"


def wait_for_draw(page, after: int = 0, timeout: float = 30.0) -> int:
    """Wait until an offline page (or frame) has drawn more than ``after`` times; the count now."""
    page.wait_for_function(f"() => Number(document.body.dataset.draws || 0) > {int(after)}", timeout=1000 * timeout)
    return page.evaluate(DRAWS_JS)


def where_data() -> str:
    """How to give this run the shared data: the repository's data folder where there is one beside
    the clone (as in CI), else how to point ``MAPWIDGET_DATA`` at a folder of one's own."""
    if (Path(__file__).resolve().parent.parent.parent / "shared" / "data").is_dir():
        return "export MAPWIDGET_DATA=../shared/data"
    return (
        "the data are not in this clone: point MAPWIDGET_DATA at a folder of meshes and maps laid out as "
        "CONTRIBUTING.md's 'The real data' says"
    )


def data_dir():
    value = os.environ.get("MAPWIDGET_DATA")
    return Path(value) if value else None


def grid(nx=12, ny=9, size=(1.0, 0.75)):
    """A flat rectangular triangulated grid (a mesh with boundary)."""
    xs = np.linspace(0, size[0], nx)
    ys = np.linspace(0, size[1], ny)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    v = np.stack([X.ravel(), Y.ravel(), np.zeros(X.size)], 1)
    idx = np.arange(nx * ny).reshape(nx, ny)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    f = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return v, f


def run_checked(cmd, **kwargs):
    """Run a command; on failure, fail with the tail of its output. Returns stdout."""
    import subprocess

    done = subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kwargs)
    assert done.returncode == 0, f"{cmd} failed:\n{done.stdout[-4000:]}\n{done.stderr[-3000:]}"
    return done.stdout


def fresh_venv(path, drop=()):
    """A new virtual environment at ``path``: (its python, an environment for it).

    The environment puts the venv first on PATH and leaves out this process's
    venv and the variables named in ``drop``.
    """
    import sys

    run_checked([sys.executable, "-m", "venv", path])
    bindir = Path(path) / "bin"
    env = {
        k: v
        for k, v in os.environ.items()
        # a pytest run in the venv is a session of its own, with a cache of its own
        if k not in ("VIRTUAL_ENV", "PYTHONPATH", "MAPWIDGET_TEST_CACHE", *drop) and not k.startswith("PYTEST_XDIST")
    }
    env.update(
        PATH=f"{bindir}{os.pathsep}{env.get('PATH', '')}", PIP_DISABLE_PIP_VERSION_CHECK="1", MAPWIDGET_PROGRESS="off"
    )
    return bindir / "python", env


def uv_install(python, *requirements, env):
    """Install ``requirements`` (uv pip's arguments) into the venv of ``python`` with uv, a test
    dependency, which installs what pip would, in seconds.

    No ``--compile-bytecode``: these venvs run a few processes, which compile what they import
    (compiling every installed module cost the lowest-dependency test 16 s of CPU more to
    install, and saved its session 4.5 s)."""
    import sys

    return run_checked(
        [sys.executable, "-m", "uv", "pip", "install", "-q", "--python", str(python), *requirements], env=env
    )


def run_cli(*args, cwd=None, **kwargs):
    """``python -m mapwidget ARGS`` in a subprocess; the CompletedProcess, output as text."""
    import subprocess
    import sys

    return subprocess.run(
        [sys.executable, "-m", "mapwidget", *map(str, args)], capture_output=True, text=True, cwd=cwd, **kwargs
    )


def session_cache(tmp_path_factory):
    """The basis cache of this test session (never the user's; conftest points every test at it).

    ``$MAPWIDGET_TEST_CACHE`` when set (scripts/test.sh sets it, so that its
    two-thread notebook run finds the bases of the first run). Otherwise, under
    pytest-xdist every worker has a base folder of its own inside the session's; the cache sits in the session's, shared by the workers (entries
    are written to a temporary file and renamed, so concurrent writers are safe).
    """
    if os.environ.get("MAPWIDGET_TEST_CACHE"):  # scripts/test.sh: one cache for its two runs
        return Path(os.environ["MAPWIDGET_TEST_CACHE"])
    base = tmp_path_factory.getbasetemp()
    worker = os.environ.get("PYTEST_XDIST_WORKER")
    # a worker's base folder is <session>/popen-<worker>; anything else (a pytest run in a
    # subprocess of a worker, which inherits the variable) has a session of its own
    return (base.parent if worker and base.name == f"popen-{worker}" else base) / "cache"


def start_jupyter(root, front_end, cache, progress=False, kernels=True, env=None, disabled=()):
    """A JupyterLab (``"lab"``) or Notebook 7 server on 127.0.0.1 serving ``root``, no token.

    Kernels run with progress bars off unless ``progress`` (bars as a user sees
    them), and keep their bases in ``cache``: pass the session's cache folder
    (conftest's), so that no run depends on the user's cache and the notebook
    checks later in the session find the bases the browser runs solved.

    ``kernels=False``: opening a notebook starts no kernel (the front ends'
    ``notebook_starts_kernel``), as in a host without one. ``env``: more variables
    for the server and its kernels (``VSCODE_PID``, as VS Code sets it).
    ``disabled``: front-end extensions the page config turns off
    (``"jupyter-threejs"``: a host that cannot load pythreejs' front end).

    Returns ``(process, base_url)`` once the server answers; fails the test with
    the end of its log if it does not start. Stop it with :func:`stop_jupyter`.
    """
    import socket
    import subprocess
    import sys
    import urllib.request

    import pytest

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    config = Path(root) / ".config"
    if disabled:
        import json

        (config / "labconfig").mkdir(parents=True, exist_ok=True)
        (config / "labconfig" / "page_config.json").write_text(
            json.dumps({"disabledExtensions": {name: True for name in disabled}})
        )
    env = dict(
        os.environ,
        MAPWIDGET_PROGRESS="on" if progress else "off",
        MAPWIDGET_CACHE=str(cache),
        JUPYTER_CONFIG_DIR=str(config),
        JUPYTER_RUNTIME_DIR=str(Path(root) / ".runtime"),
        **(env or {}),
    )
    module = "jupyterlab" if front_end == "lab" else "notebook"
    cmd = [
        sys.executable,
        "-m",
        module,
        "--no-browser",
        f"--port={port}",
        "--ServerApp.ip=127.0.0.1",
        "--IdentityProvider.token=",
        "--ServerApp.password=",
        f"--ServerApp.root_dir={root}",
        "--expose-app-in-browser",
        "--ServerApp.disable_check_xsrf=True",
        "--allow-root",
    ]
    if not kernels:
        app = "LabApp" if front_end == "lab" else "JupyterNotebookApp"
        cmd.append(f"--{app}.notebook_starts_kernel=False")
    log_path = Path(root) / "server.log"
    with open(log_path, "w") as log:
        proc = subprocess.Popen(cmd, cwd=root, env=env, stdout=log, stderr=subprocess.STDOUT)
    base = f"http://127.0.0.1:{port}"

    def answering():
        if proc.poll() is not None:
            proc.kill()
            pytest.fail(f"jupyter {module} stopped: {log_path.read_text()[-2000:]}")
        try:
            urllib.request.urlopen(f"{base}/api/status", timeout=2)
            return True
        except OSError:
            return False

    wait_until(answering, timeout=90, what=f"jupyter {module} to answer ({log_path})", interval=0.5)
    return proc, base


def shutdown_kernels(base):
    """Shut down every kernel of the Jupyter server at ``base`` (closing a page leaves its kernel running)."""
    import json
    import urllib.error
    import urllib.request

    def listed():
        try:
            with urllib.request.urlopen(f"{base}/api/kernels", timeout=10) as reply:
                return [json.load(reply)]
        except urllib.error.HTTPError as exc:
            # jupyter_server answers 500 while it lists a kernel that is still starting
            # ("'last_activity' trait ... expected a datetime, not the NoneType None")
            if exc.code < 500:
                raise
            return None

    (kernels,) = wait_until(listed, timeout=10, what=f"{base} to list its kernels", interval=0.5)
    for kernel in kernels:
        request = urllib.request.Request(f"{base}/api/kernels/{kernel['id']}", method="DELETE")
        try:
            urllib.request.urlopen(request, timeout=30).close()
        except OSError:
            pass  # already gone


def stop_jupyter(proc):
    import subprocess

    proc.terminate()
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        proc.kill()


# -- the browser tests ----------------------------------------------------------------

CHROMIUM = os.environ.get("MAPWIDGET_CHROMIUM", "/usr/bin/chromium")

#: True once the current notebook's kernel is idle (JupyterLab and Notebook 7 with
#: ``--expose-app-in-browser``).
#: Share of non-background pixels and a hash of one WebGL canvas (by id), drawn into a
#: 2-D canvas to read it: for pages evaluated with Playwright (the HTML viewer, in or out of an iframe).
PIXELS = """(id) => {
  const c = document.getElementById(id), t = document.createElement("canvas");
  t.width = c.width; t.height = c.height;
  const g = t.getContext("2d"); g.drawImage(c, 0, 0);
  const d = g.getImageData(0, 0, t.width, t.height).data;
  let n = 0, h = 0;
  for (let i = 0; i < d.length; i += 4) {
    if (Math.abs(d[i] - 233) + Math.abs(d[i + 1] - 235) + Math.abs(d[i + 2] - 239) > 30) n++;
    h = (h * 31 + d[i] + 7 * d[i + 1] + 13 * d[i + 2]) >>> 0;
  }
  return [n / (d.length / 4), h];
}"""

#: JavaScript: how many times the current notebook's kernel has gone idle since the first call (it
#: installs the counter): a count that has grown says the kernel has handled what was sent since.
KERNEL_IDLES_JS = """() => {
    const w = window.jupyterapp.shell.currentWidget;
    const k = w.sessionContext.session.kernel;
    if (window.__mapwidgetIdles === undefined || window.__mapwidgetKernel !== k) {
        window.__mapwidgetIdles = 0;
        window.__mapwidgetKernel = k;
        k.statusChanged.connect((_, status) => { if (status === 'idle') window.__mapwidgetIdles += 1; });
    }
    return window.__mapwidgetIdles;
}"""


def handled(page, act, timeout: float = 60.0):
    """Do ``act()`` (a click, a choice in a menu) and wait until the kernel has gone idle after it:
    the widget's message reached Python and its answer came back."""
    before = page.evaluate(KERNEL_IDLES_JS)
    act()
    page.wait_for_function(f"() => ({KERNEL_IDLES_JS})() > {before} && ({KERNEL_IDLE_JS})()", timeout=1000 * timeout)


KERNEL_IDLE_JS = """() => {
    const app = window.jupyterapp;
    if (!app) return false;
    const w = app.shell.currentWidget;
    const ctx = w && w.sessionContext;
    const k = ctx && ctx.session && ctx.session.kernel;
    return !!k && k.status === 'idle';
}"""


#: JavaScript: run code in the current notebook's kernel (JupyterLab, Notebook 7) and return what it printed.
RUN_JS = """async (code) => {
    const kernel = window.jupyterapp.shell.currentWidget.sessionContext.session.kernel;
    const future = kernel.requestExecute({ code });
    let out = "";
    future.onIOPub = (msg) => { if (msg.header.msg_type === "stream") out += msg.content.text; };
    await future.done;
    return out;
}"""


#: CSS selector of the notebook under test in a reused JupyterLab page (:func:`open_in_lab`).
UNDER_TEST = "[data-under-test]"


def lab_page(context, base, workspace):
    """JupyterLab loaded once in a page of ``context``: open notebooks in it with
    :func:`open_in_lab`, one after another, as a Lab user does (loading the
    application is most of what opening a notebook's URL costs)."""
    page = context.new_page()
    page.goto(f"{base}/lab/workspaces/{workspace}")
    page.wait_for_function("() => !!window.jupyterapp", timeout=60_000)
    page.evaluate("() => window.jupyterapp.restored.then(() => true)")
    return page


def open_in_lab(page, path):
    """Open the notebook at ``path`` (relative to the server's root) in a :func:`lab_page`,
    wait until it is the current widget, and mark its node :data:`UNDER_TEST`."""
    page.evaluate("(path) => window.jupyterapp.commands.execute('docmanager:open', {path}).then(() => true)", path)
    page.wait_for_function(
        "(path) => { const w = window.jupyterapp.shell.currentWidget; return !!w && !!w.context && w.context.path === path; }",
        arg=path,
        timeout=60_000,
    )
    page.evaluate("() => window.jupyterapp.shell.currentWidget.node.setAttribute('data-under-test', '1')")


def close_in_lab(page):
    """Close the notebook :func:`open_in_lab` opened, without a dialog (its kernel is left to the caller)."""
    page.evaluate(
        "() => { for (const w of window.jupyterapp.shell.widgets('main')) "
        "if (w.node.hasAttribute('data-under-test')) { w.dispose(); return; } }"
    )


def open_notebook(context, lab, base, name, on_dialog=None):
    """Open notebook ``name`` for a test: in the reused JupyterLab page ``lab``
    (:func:`open_in_lab`), or, when ``lab`` is None, in a new Notebook 7 page of
    ``context`` (``on_dialog`` then watches its dialogs from the start).

    Returns the page and the CSS scope of the notebook on it; :func:`close_notebook` closes it.
    """
    if lab is not None:
        open_in_lab(lab, name)
        return lab, UNDER_TEST
    page = context.new_page()
    if on_dialog is not None:
        page.on("dialog", on_dialog)
    page.goto(f"{base}/notebooks/{name}")
    return page, "body"


def close_notebook(page, lab):
    """Close what :func:`open_notebook` opened (the notebook in JupyterLab, the page in Notebook 7)."""
    if lab is None:
        page.close()
    else:
        close_in_lab(page)


def require_chromium():
    """Fail (not skip) when Debian's chromium is missing: scripts/test.sh installs it."""
    import pytest

    if not Path(CHROMIUM).exists():
        pytest.fail(f"{CHROMIUM} is missing: the browser tests need Debian's chromium (scripts/test.sh installs it)")


def launch_chromium(playwright):
    """Headless Debian Chromium with software WebGL (SwiftShader), quiet about updates.

    WebGL canvases draw through SwiftShader; the page itself is composited by
    Chromium's software compositor (``--disable-gpu-compositing``). Compositing
    every page through SwiftShader as well cost the GPU process most of the CPU
    the browser tests took (about 460 of 700 CPU-seconds in one CI run), and
    kept it busy redrawing an idle JupyterLab page (10 % of a core); the tests'
    pixel checks and screenshots show the same with either.
    """
    return playwright.chromium.launch(
        executable_path=CHROMIUM,
        headless=True,
        args=[
            "--no-sandbox",
            "--use-gl=angle",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-gpu-compositing",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
        ],
    )


def page_colours(data, pane):
    """The RGB colours (n, 3) uint8 a page pane carries: its bytes, through its colour map's table
    where the pane names rows of one (``pane["cmap"]``, one byte a vertex)."""
    import base64

    import numpy as np

    raw = np.frombuffer(base64.b64decode(pane["colors"]), dtype=np.uint8)
    if "cmap" not in pane:
        return raw.reshape(-1, 3)
    table = np.frombuffer(base64.b64decode(data["luts"][pane["cmap"]]), dtype=np.uint8).reshape(-1, 3)
    return table[raw]


def centre_in_view(locator):
    """Scroll ``locator`` to the middle of the window. A screenshot of an element scrolled
    only "into view" can lie at the window's top edge, under a sticky toolbar's shadow
    (Notebook 7 draws one over the first rows), which reads as shape pixels there."""
    locator.evaluate("e => e.scrollIntoView({block: 'center', inline: 'nearest'})")


def png_array(png_bytes):
    """(h, w, 3) float array of a PNG (a screenshot)."""
    import io

    import numpy as np
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png_bytes)).convert("RGB"), dtype=np.float64)


class SharedMap(NamedTuple):
    """One map of the shared data, as tests and benchmarks walk them (:func:`shared_maps`)."""

    name: str
    source: Any
    target: Any
    map: np.ndarray
    #: the files' up axis, the same for both shapes: +z for TOSCA, +y for the camels and Sumner poses
    up: np.ndarray
    #: mean straight-line landmark error in √area (None without truth: the camels)
    error: float | None
    #: the full true map source -> target (None without truth), or the mirrored truth for mirrored maps
    truth: np.ndarray | None


Z_UP, Y_UP = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])


@functools.cache
def shared_maps(data: Path, *, mirrored: bool = False) -> tuple[SharedMap, ...]:
    """The shared real maps (TOSCA WKS, BIM, BCICP, camel, the Sumner poses' identities), or with
    ``mirrored=True`` the left-right mirrored truth of each TOSCA pair with a map (a shape's
    ``.vts`` composed with the other's ``.sym.vts``: left goes to right).

    Read once per process, and each mesh once for both (:func:`_shared_shape`): the
    parametrizations that name them run in every pytest-xdist worker's collection, and the
    modules' fixtures take the same maps.
    """
    return tuple(_walk_shared_maps(data, mirrored))


@functools.cache
def _shared_shape(path: str):
    import mapwidget as mw

    return mw.load_shape(path)


def _walk_shared_maps(data, mirrored):
    import glob
    import warnings

    import mapwidget as mw

    shape = _shared_shape

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the maps' own warnings (repeated .vts rows, ties) are not the subject
        for folder, method, base in [
            ("tosca5k", "wks_direct", 1),
            ("tosca_noniso", "bim", 0),
            ("tosca_noniso", "bcicp", 1),
        ]:
            for f in sorted(glob.glob(str(data / folder / "maps" / method / "*.map"))):
                stem = os.path.basename(f)[:-4]
                if folder == "tosca_noniso":
                    cut = stem.index("_8_", 1)
                    a, b = stem[:cut], stem[cut + 1 :]
                else:
                    a, b = stem.split("_", 1)
                s, g = shape(str(data / folder / f"{a}.off")), shape(str(data / folder / f"{b}.off"))
                corres = data / folder / "corres"
                truth, mask = mw.map_from_vts(str(corres / f"{a}.vts"), str(corres / f"{b}.vts"), s.n_vertices, s)
                if mirrored:
                    sym, _ = mw.map_from_vts(str(corres / f"{a}.vts"), str(corres / f"{b}.sym.vts"), s.n_vertices, s)
                    yield SharedMap(f"mirrored {a}->{b} ({method})", s, g, sym, Z_UP, None, truth)
                    continue
                t = mw.load_map(f, base=base)
                # straight-line error at the landmarks (≤ the geodesic one, and cheap), in √area
                gap = np.linalg.norm(g.vertices[t[mask]] - g.vertices[truth[mask]], axis=1)
                yield SharedMap(f"{method} {a}->{b}", s, g, t, Z_UP, float(gap.mean() / np.sqrt(g.area)), truth)
        if mirrored:
            return
        for f in sorted(glob.glob(str(data / "camel_gallop" / "maps" / "*"))):
            a, b = os.path.basename(f).split("_to_")
            s = shape(str(data / "camel_gallop" / f"camel-gallop-{int(a):02d}.off"))
            g = shape(str(data / "camel_gallop" / f"camel-gallop-{int(b):02d}.off"))
            yield SharedMap(f"camel {a}->{b}", s, g, np.loadtxt(f, dtype=np.int64), Y_UP, None, None)
        for animal in ("cat", "lion"):
            reference = shape(str(data / "sumner" / f"{animal}-00.off"))
            for i in range(1, 10):
                posed = shape(str(data / "sumner" / "poses" / f"{animal}-0{i}.off"))
                identity = np.arange(posed.n_vertices)
                yield SharedMap(f"sumner {animal}-0{i}->00", posed, reference, identity, Y_UP, 0.0, identity)
                yield SharedMap(f"sumner {animal}-00->0{i}", reference, posed, identity, Y_UP, 0.0, identity)


def picture_checks(views, item: SharedMap, source_up=None, rotation=None) -> dict:
    """How a pair's picture stands: each shape's true up within 18° of screen up, and whether the
    target faces as the source does (the truth's rigid fit lays the source's screen front within
    45° of the target's screen front, about screen up). ``source_up``: the source's true up when
    its vertices were turned; ``rotation``: that turn."""
    from mapwidget.orientation import rigid_fit

    up_s = item.up if source_up is None else source_up
    out = {
        "source_upright": float((views[0] @ up_s)[1]) >= 0.95,
        "target_upright": float((views[1] @ item.up)[1]) >= 0.95,
        "facing": None,
    }
    if item.truth is not None:
        source = item.source.vertices if rotation is None else item.source.vertices @ rotation.T
        rows = np.arange(0, item.source.n_vertices, max(1, item.source.n_vertices // 4000))
        R, _ = rigid_fit(source[rows], item.target.vertices[item.truth[rows]])  # target coords -> source coords
        front = views[0].T @ np.array([0.0, 0.0, 1.0])  # the source's direction towards the viewer
        shown = views[1] @ (R.T @ front)  # where the target's matching direction is drawn
        heading = np.degrees(np.arctan2(shown[0], shown[2]))
        out["facing"] = bool(abs(heading) <= 45.0)
    return out


#: The mark of a notebook cell whose outputs must reproduce (nbval's; scripts/run_notebooks.py keeps it).
CHECK_MARK = "# NBVAL_CHECK_OUTPUT"
#: what nbval leaves out of a comparison (nbval.plugin.IPyNbFile.skip_compare, images included)
SKIP_COMPARE = {"metadata", "traceback", "prompt_number", "output_type", "name", "execution_count", "transient"}
SKIP_COMPARE |= {"application/vnd.jupyter.widget-view+json", "image/png", "image/jpeg"}


def checked_outputs(outputs):
    """A cell's outputs as nbval compares them: streams merged by name, every other key and MIME type
    flattened into lists, the sanitize patterns of ``notebooks/sanitize.cfg`` applied. Outputs that
    carry a widget (a progress bar, on in the browser run and off when the notebooks were saved)
    are left out on both sides."""

    import re

    import nbformat
    from nbval.plugin import coalesce_streams, get_sanitize_patterns

    sanitize = get_sanitize_patterns(
        (Path(__file__).resolve().parent.parent / "notebooks" / "sanitize.cfg").read_text()
    )

    def text(value):
        value = "".join(value) if isinstance(value, list) else value
        if isinstance(value, str):
            for regex, replace in sanitize:
                value = re.sub(regex, replace, value)
        return value

    kept = [nbformat.from_dict(o) for o in outputs]
    kept = [o for o in kept if "application/vnd.jupyter.widget-view+json" not in o.get("data", {})]
    flat: dict[str, list] = {}
    for o in coalesce_streams(kept):
        if o.output_type == "stream":
            flat.setdefault(o.name, []).append(text(o.text))
            continue
        for key, value in o.items():
            if key == "data":
                for mime, data in value.items():
                    if mime not in SKIP_COMPARE:
                        flat.setdefault(mime, []).append(text(data))
            elif key not in SKIP_COMPARE:
                flat.setdefault(key, []).append(text(value))
    return flat
