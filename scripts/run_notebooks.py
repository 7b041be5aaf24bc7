"""Execute the tutorial notebooks in place and normalise them for a clean diff.

    python scripts/run_notebooks.py                 # all of notebooks/*.ipynb
    python scripts/run_notebooks.py notebooks/02-method.ipynb

Run it with ``MAPWIDGET_DATA`` pointing at the real data (the committed outputs
show the real-data branch). Widget model ids are replaced by ids derived from
the notebook name and their order, execution timings are dropped and widget
state is not stored, so re-running an unchanged notebook rewrites the same file.
"""

from __future__ import annotations

import os
import sys
import time
import uuid
from pathlib import Path

import nbformat
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parent.parent
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


def stable_ids(nb, name):
    """Replace every widget model id by one derived from (notebook, order)."""
    mapping = {}
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            view = out.get("data", {}).get(WIDGET_VIEW)
            if view is not None:
                old = view["model_id"]
                mapping.setdefault(old, uuid.uuid5(uuid.NAMESPACE_URL, f"mapwidget/{name}/{len(mapping)}").hex)
                view["model_id"] = mapping[old]
    return len(mapping)


def clean(nb):
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        if cell.cell_type == "code":
            # a progress bar left in stderr would differ from run to run
            outputs = [o for o in cell.outputs if not (o.get("name") == "stderr" and "it/s" in o.get("text", ""))]
            # how prints split into stream messages depends on timing: merge neighbours
            merged = []
            for o in outputs:
                if (
                    merged
                    and o.get("output_type") == "stream"
                    and merged[-1].get("output_type") == "stream"
                    and merged[-1]["name"] == o["name"]
                ):
                    merged[-1]["text"] += o["text"]
                else:
                    merged.append(o)
            cell.outputs = merged


def run(path, timeout=900, allow_errors=False):
    path = Path(path)
    nb = nbformat.read(path, as_version=4)
    client = NotebookClient(
        nb,
        timeout=timeout,
        kernel_name="python3",
        resources={"metadata": {"path": str(path.parent)}},
        store_widget_state=False,
        allow_errors=allow_errors,
    )
    start = time.perf_counter()
    client.execute()
    clean(nb)
    n = stable_ids(nb, path.stem)
    nbformat.write(nb, path)
    return time.perf_counter() - start, n


def main(argv=None):
    args = list(argv or sys.argv[1:])
    # --allow-errors: keep executing past a failing cell and write the tracebacks (for authoring)
    allow_errors = "--allow-errors" in args
    paths = [a for a in args if a != "--allow-errors"] or sorted((ROOT / "notebooks").glob("*.ipynb"))
    os.environ.setdefault("MAPWIDGET_PROGRESS", "off")
    if os.environ.get("MAPWIDGET_DATA", "").strip():
        # the kernels run in notebooks/: resolve a relative folder from here (as notebooks/conftest.py)
        os.environ["MAPWIDGET_DATA"] = os.path.abspath(os.path.expanduser(os.environ["MAPWIDGET_DATA"].strip()))
    else:
        print("note: MAPWIDGET_DATA is not set, so notebooks will show the demo fallback", file=sys.stderr)
    for p in paths:
        seconds, n = run(p, allow_errors=allow_errors)
        print(f"{p}: {seconds:.1f} s, {n} widget(s)")


if __name__ == "__main__":
    main()
