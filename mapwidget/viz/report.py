"""Self-contained HTML reports: of an evaluated dataset (``mapwidget evaluate``), of one diagnosis.

Everything is inline (PNG images as data URIs, no script, no remote file), so
the page opens offline and can be mailed. Text from files is escaped.
"""

from __future__ import annotations

import base64
import html
import io
import os
import warnings

import numpy as np

from ..diagnosis import REGION_LEVEL, MapDiagnosis
from ..evaluation import RANKING, ROW_FIELDS, rank_correlation, tier_of
from ..exceptions import MeshWarning
from ..shape import Shape
from .camera import frame, pair_views, standing
from .colors import SCORE_CMAP
from .mpl import draw_shape
from .paints import score_range

__all__ = ["write_report", "write_diagnosis_report", "thumbnail_png"]


def _png(fig, dpi):
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return buf.getvalue()


def thumbnail_png(
    vertices, faces, score, size: float = 1.6, dpi: int = 80, *, up=None, color_range: tuple[float, float] | None = None
) -> bytes:
    """A small PNG of a source shape coloured by its diagnosis score, on a light ground.

    ``color_range`` is the score range every thumbnail of a report shares (default 0 to 2 × the
    region level, :func:`mapwidget.viz.paints.score_range` of this score). ``up`` is the
    shape's up setting or view frame (as :func:`mapwidget.viz.camera.pair_views` gives);
    default the configured up of the shape alone.
    """
    import matplotlib.pyplot as plt

    with warnings.catch_warnings():  # what the mesh holds was said when it was evaluated
        warnings.simplefilter("ignore", MeshWarning)
        shape = Shape(vertices, faces)
    lo, hi = score_range(np.asarray(score)) if color_range is None else color_range
    fig = plt.figure(figsize=(size, size))
    fig.subplots_adjust(0, 0, 1, 1)
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    draw_shape(ax, shape, score, lo, hi, SCORE_CMAP, zoom=1.9, up=frame(standing(shape, up)[0]))
    return _png(fig, dpi)


def _bar_png(lo: float, hi: float) -> bytes:
    """The thumbnails' colour bar: the score from ``lo`` to ``hi``."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(1.6, 0.42))
    fig.subplots_adjust(left=0.06, right=0.94, bottom=0.55, top=0.95)
    fig.colorbar(plt.cm.ScalarMappable(cmap=SCORE_CMAP, norm=plt.Normalize(lo, hi)), cax=ax, orientation="horizontal")
    ax.tick_params(labelsize=6, length=2)
    return _png(fig, 100)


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


#: Line styles of the error curves: with the colours of a 10-colour cycle, 40 curves look distinct.
_STYLES = ("-", "--", ":", "-.")


def _curves_png(rows, thumbnails, folder):
    import matplotlib.pyplot as plt

    drawn = [(row, th["curve"]) for row, th in zip(rows, thumbnails) if th is not None and th["curve"] is not None]
    if not drawn:
        return None
    # the legend beside the plot, never on the curves; each curve its own colour and line style
    fig, ax = plt.subplots(figsize=(9, 4.2))
    colours = plt.get_cmap("tab10")(np.arange(10))
    for n, (row, (thresholds, fraction)) in enumerate(drawn):
        style = {"color": colours[n % 10], "ls": _STYLES[(n // 10) % len(_STYLES)]}
        label = f"{_pair_name(row, folder)} (AUC {row['curve_auc']:.3f})"
        ax.plot(thresholds, 100 * np.asarray(fraction), lw=1.3, label=label, **style)
    ax.set_xlabel("geodesic error / √area")
    ax.set_ylabel("% of points within the error")
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6, frameon=False, loc="upper left", bbox_to_anchor=(1.01, 1.0), ncol=1 + len(drawn) // 24)
    fig.tight_layout()
    return _png(fig, 100)


def _pair_name(row, folder=None):
    """A row by its pair and its map file: "a -> b (maps/x.map)"."""
    stem = lambda path: os.path.splitext(os.path.basename(path))[0]  # noqa: E731
    where = row["map"] if folder is None else os.path.relpath(row["map"], folder)
    return f"{stem(row['source'])} -> {stem(row['target'])} ({where})"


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
    flagged = [r for r in ok if tier_of(r) > 1]
    folder = os.path.commonpath([os.path.dirname(os.path.abspath(r["map"])) for r in rows]) if rows else None
    scores = [th["score"] for th in thumbnails if th is not None]
    # one range for every thumbnail, wide enough for most of their scores to read
    lo, hi = score_range(np.concatenate(scores)) if scores else (0.0, 2 * REGION_LEVEL)
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>{html.escape(title)}</title>",
        # the table wraps its names and scrolls inside its own box; what the ranking reads and the
        # ground truth come first, so that a 1200-px window shows them whatever the names' lengths
        "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
        "td,th{border:1px solid #ccc;padding:2px 6px;font-size:13px}th{white-space:nowrap}"
        "td.name{overflow-wrap:anywhere;min-width:9em;max-width:16em}td.n{text-align:right}.failed{background:#fde8e8}"
        ".maps{overflow-x:auto;max-width:100%}</style></head><body>",
        f"<h1>{html.escape(title)}</h1>",
        f"<p>{len(rows)} maps: {len(ok)} evaluated, {len(failed)} failed; {len(flagged)} flagged as mirrored, "
        f"turned half round or unclear in orientation. {html.escape(RANKING)}</p>",
        "<p>Median score: no unit, about 1 on a typical real map, lower is better. True mean error: geodesic, "
        "in units of √area of the target.</p>",
    ]
    if rho is not None:
        with_truth = [r for r in rows if r.get("mean_error") is not None]
        first = [r for r in with_truth if tier_of(r) == 1]
        sign = (
            "positive: the maps the score calls worse are the worse ones"
            if rho > 0
            else "negative: the score ranks these maps against their true error"
        )
        parts.append(
            f"<p>Spearman rank correlation of the median score with the true mean error: <b>{rho:+.3f}</b> "
            f"over {len(with_truth)} maps with ground truth ({html.escape(sign)}; +1 would rank them as the truth does)"
            + ("" if rho_kept is None else f"; <b>{rho_kept:+.3f}</b> over the {len(first)} of the first tier")
            + ".</p>"
        )
    curves = _curves_png(rows, thumbnails, folder)
    if curves is not None:
        parts.append(f"<h2>Error curves</h2><img alt='error curves' src='{_data_uri(curves)}'>")
    first_fields = ("verdict", "turned", "median_score", "mean_error", "curve_auc")  # the ranking and the truth
    rest = [f for f in ROW_FIELDS if f not in first_fields]
    units = {"median_score": "median score", "mean_error": "true mean error (√area)", "curve_auc": "error-curve AUC"}
    bar = f"<br><img alt='score colour bar' src='{_data_uri(_bar_png(lo, hi))}'>"
    header = [
        "rank",
        "tier",
        *(units.get(f, f) for f in first_fields),
        "pair and map",
        "score on source" + bar,
        "status",
        *rest,
    ]
    parts.append(
        "<h2>Maps</h2><div class='maps'><table><tr>"
        + "".join(f"<th>{h if h.endswith('>') else html.escape(h)}</th>" for h in header)
        + "</tr>"
    )
    for i in ranked:
        row, th = rows[i], thumbnails[i]
        rank = "" if row.get("rank") is None else row["rank"]
        image = ""
        if th is not None:
            up = None
            if th.get("target") is not None:  # the source's frame, as every picture of the map frames it
                with warnings.catch_warnings():  # said when the map was evaluated
                    warnings.simplefilter("ignore", MeshWarning)
                    source = Shape(th["vertices"], th["faces"])
                up = pair_views(source, th["target"], th["map"])[0]
            png = thumbnail_png(th["vertices"], th["faces"], th["score"], up=up, color_range=(lo, hi))
            image = f"<img alt='score' src='{_data_uri(png)}'>"
        status = "ok" if row["status"] == "ok" else f"failed: {row['error']}"
        cells = [
            f"<td class='n'>{rank}</td>",
            f"<td>{_fmt(row.get('tier'))}</td>",
            *(f"<td class='n'>{_fmt(row.get(c))}</td>" for c in first_fields),
            f"<td class='name'>{html.escape(_pair_name(row, folder))}</td>",
            f"<td>{image}</td>",
            f"<td>{html.escape(status)}</td>",
            *(f"<td class='n'>{_fmt(row.get(c))}</td>" for c in rest),
        ]
        cls = " class='failed'" if row["status"] != "ok" else ""
        parts.append(f"<tr{cls}>" + "".join(cells) + "</tr>")
    parts.append("</table></div></body></html>\n")
    _write(path, "".join(parts))
