"""Self-contained HTML reports: of an evaluated dataset (``mapwidget evaluate``), of one diagnosis.

Everything is inline (PNG images as data URIs, no script, no remote file), so
the page opens offline and can be mailed. Text from files is escaped.
"""

from __future__ import annotations

import base64
import html
import io
import os

import numpy as np

from ..diagnosis import REGION_LEVEL, MapDiagnosis
from ..evaluation import RANKING, ROW_FIELDS, rank_correlation
from ..shape import Shape
from .camera import frame, pair_views, standing
from .colors import SCORE_CMAP
from .mpl import draw_shape

__all__ = ["write_report", "write_diagnosis_report", "thumbnail_png"]


def _png(fig, dpi):
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return buf.getvalue()


def thumbnail_png(vertices, faces, score, size: float = 1.6, dpi: int = 80, *, up=None) -> bytes:
    """A small PNG of a source shape coloured by its diagnosis score (shared range 0..2 × region level).

    ``up`` is the shape's up setting or view frame (as :func:`mapwidget.viz.camera.pair_views`
    gives); default the configured up of the shape alone.
    """
    import matplotlib.pyplot as plt

    shape = Shape(vertices, faces)
    fig = plt.figure(figsize=(size, size))
    fig.subplots_adjust(0, 0, 1, 1)
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    draw_shape(ax, shape, score, 0.0, 2 * REGION_LEVEL, SCORE_CMAP, zoom=1.9, up=frame(standing(shape, up)[0]))
    return _png(fig, dpi)


def _data_uri(png):
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def _fmt(value):
    if value is None:
        return ""
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (float, np.floating)):
        return f"{value:.3f}"
    return html.escape(str(value))


def _curves_png(rows, thumbnails):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    drawn = 0
    for row, th in zip(rows, thumbnails):
        if th is None or th["curve"] is None:
            continue
        thresholds, fraction = th["curve"]
        name = os.path.basename(row["map"])
        ax.plot(thresholds, 100 * np.asarray(fraction), lw=1.2, label=f"{name} ({row['curve_auc']:.3f})")
        drawn += 1
    if not drawn:
        plt.close(fig)
        return None
    ax.set_xlabel("geodesic error / √area")
    ax.set_ylabel("% of points within the error")
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3)
    if drawn <= 12:
        ax.legend(fontsize=6, frameon=False, loc="lower right")
    fig.tight_layout()
    return _png(fig, 100)


def write_diagnosis_report(path: str | os.PathLike, diagnosis: MapDiagnosis, lines: list[str], figure) -> None:
    """One self-contained HTML page of a diagnosis (``mapwidget diagnose --output x.html``).

    The figure (from :func:`mapwidget.plot_diagnosis`) is inlined as a PNG, the
    regions are a table, ``lines`` the printed report; text from files is escaped.
    """
    buf = io.BytesIO()
    figure.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    title = html.escape(diagnosis.summary())
    rows = "".join(
        f"<tr><td>{i + 1}</td><td>{100 * r.area_fraction:.1f}%</td><td>{r.vertices.size}</td>"
        f"<td>{r.mean_score:.2f}</td><td>{html.escape(r.dominant)}</td><td>{r.image.size}</td>"
        f"<td>#{r.indicator + 1} (s = {r.singular_value:.2f})</td></tr>"
        for i, r in enumerate(diagnosis.regions)
    )
    text = html.escape("\n".join(lines))
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>mapwidget diagnosis</title>
<style>body{{font-family:sans-serif;margin:2em;max-width:1400px}}table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:2px 8px;text-align:right}}img{{max-width:100%}}</style></head>
<body><h1>Map diagnosis</h1><p>{title}</p>
<img alt="diagnosis figure" src="{_data_uri(buf.getvalue())}">
<h2>Problem regions</h2><table><tr><th>region</th><th>area of M</th><th>vertices</th><th>mean score</th>
<th>dominant signal</th><th>image vertices on N</th><th>indicator</th></tr>{rows}</table>
<h2>Report</h2><pre>{text}</pre></body></html>
"""
    _write(path, page)


def _write(path, text):
    """Write next to ``path`` and move into place: a failure leaves no half-written page."""
    tmp = f"{os.fspath(path)}.partial"
    with open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
    os.replace(tmp, path)


def write_report(
    path: str | os.PathLike, rows: list[dict], thumbnails: list, title: str = "mapwidget evaluation"
) -> None:
    """Write the report: ranking by the no-truth score, per-map rows with thumbnails, error curves.

    The file is written next to ``path`` and moved into place at the end, so a
    failure leaves no half-written report.
    """
    ok = [r for r in rows if r["status"] == "ok"]
    failed = [r for r in rows if r["status"] != "ok"]
    ranked = sorted(range(len(rows)), key=lambda i: (rows[i].get("rank") is None, rows[i].get("rank") or 0, i))
    rho, rho_kept = rank_correlation(rows), rank_correlation(rows, kept_only=True)
    flagged = [r for r in ok if r.get("verdict", "kept") != "kept"]
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>{html.escape(title)}</title>",
        # the table wraps its cells and scrolls inside its own box, so that a 1200-px window shows the
        # rank, the verdict and the tier (the first columns) whatever the names' lengths
        "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
        "td,th{border:1px solid #ccc;padding:2px 6px;font-size:13px}th{white-space:nowrap}"
        "td.name{overflow-wrap:anywhere;min-width:9em;max-width:12em}td.n{text-align:right}.failed{background:#fde8e8}"
        ".maps{overflow-x:auto;max-width:100%}</style></head><body>",
        f"<h1>{html.escape(title)}</h1>",
        f"<p>{len(rows)} maps: {len(ok)} evaluated, {len(failed)} failed; {len(flagged)} flagged as mirrored "
        f"or unclear in orientation. {html.escape(RANKING)}</p>",
    ]
    if rho is not None:
        with_truth = [r for r in rows if r.get("mean_error") is not None]
        kept = [r for r in with_truth if r.get("verdict", "kept") == "kept"]
        parts.append(
            f"<p>Spearman rank correlation of the median score with the true mean error: <b>{rho:.3f}</b> "
            f"over {len(with_truth)} maps with ground truth"
            + ("" if rho_kept is None else f"; <b>{rho_kept:.3f}</b> over the {len(kept)} whose orientation is kept")
            + ".</p>"
        )
    curves = _curves_png(rows, thumbnails)
    if curves is not None:
        parts.append(f"<h2>Error curves</h2><img alt='error curves' src='{_data_uri(curves)}'>")
    first = ("verdict", "median_score")  # what the ranking reads, beside the rank
    header = ["rank", "tier", *first, "score on source", "source", "target", "map", "status"]
    header += [f for f in ROW_FIELDS if f not in first]
    parts.append(
        "<h2>Maps</h2><div class='maps'><table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr>"
    )
    for i in ranked:
        row, th = rows[i], thumbnails[i]
        rank = "" if row.get("rank") is None else row["rank"]
        image = ""
        if th is not None:
            up = None
            if th.get("target") is not None:  # the source's frame, as every picture of the map frames it
                up = pair_views(Shape(th["vertices"], th["faces"]), th["target"], th["map"])[0]
            png = thumbnail_png(th["vertices"], th["faces"], th["score"], up=up)
            image = f"<img alt='score' src='{_data_uri(png)}'>"
        status = "ok" if row["status"] == "ok" else f"failed: {row['error']}"
        cells = [
            f"<td class='n'>{rank}</td>",
            f"<td>{_fmt(row.get('tier'))}</td>",
            *(f"<td class='n'>{_fmt(row.get(c))}</td>" for c in first),
            f"<td>{image}</td>",
            *(f"<td class='name'>{html.escape(os.path.basename(row[c]))}</td>" for c in ("source", "target", "map")),
            f"<td>{html.escape(status)}</td>",
            *(f"<td class='n'>{_fmt(row.get(c))}</td>" for c in ROW_FIELDS if c not in first),
        ]
        cls = " class='failed'" if row["status"] != "ok" else ""
        parts.append(f"<tr{cls}>" + "".join(cells) + "</tr>")
    parts.append("</table></div></body></html>\n")
    _write(path, "".join(parts))
