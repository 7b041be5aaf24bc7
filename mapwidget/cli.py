"""Command line: ``mapwidget demo``, ``analyze``, ``diagnose`` and ``evaluate``.

The command is an application on top of the engine; it imports the figure
code of :mod:`mapwidget.viz` only when ``--output`` asks for a figure or a
report, so that the analysis itself starts fast and runs where matplotlib
cannot be imported.
"""

from __future__ import annotations

import argparse
import csv
import os
import re
import sys
import warnings
from typing import Any

import numpy as np

from . import datasets
from .analysis import checked_positions
from .axes import checked_up
from .correspondence import analyze_map, diagnose_map
from .diagnosis import region_summary
from .evaluation import ROW_FIELDS, evaluate, rank_correlation, read_pairs
from .formats import load_map, load_shape, map_from_vts
from .io import save_analysis
from .measures import MEASURES
from .metrics import detection_auc, error_curve
from .orientation import VERDICTS

__all__ = ["main", "build_parser"]

EXAMPLES = """\
examples:
  mapwidget demo --output demo.png
  mapwidget analyze lion.off cat.off lion2cat.txt --k 30 --output lion2cat.png
  mapwidget analyze A.off B.off A_B.map --base 1 --measure hks --save A_B.npz
  mapwidget diagnose A.off B.off A_B.map --base 1 --truth A.vts B.vts --output report.html
  mapwidget evaluate pairs.csv --output results --jobs 2
"""

# the engine's messages name its parameters (base=1); on the command line the
# same things are flags (--base 1)
_PARAMETER = re.compile(r"\b(base|column|k_source|k)=(\S+?)(?=[\s,;:)]|$)")


def _as_flags(text):
    return _PARAMETER.sub(lambda m: f"--{m.group(1).replace('_', '-')} {m.group(2)}", str(text))


def _show_warning(message, category, filename, lineno, file=None, line=None):
    print(f"mapwidget: warning: {_as_flags(message)}", file=sys.stderr)


class _QuietPipe:
    """stdout that stops writing, silently, once the reader has gone (``| head``).

    The work (figure, saved analysis) still completes.
    """

    def __init__(self, stream):
        self._stream = stream
        self.closed_by_reader = False

    def write(self, text):
        if not self.closed_by_reader:
            try:
                self._stream.write(text)
            except BrokenPipeError:
                self._reader_gone()
        return len(text)

    def flush(self):
        if not self.closed_by_reader:
            try:
                self._stream.flush()
            except BrokenPipeError:
                self._reader_gone()

    def _reader_gone(self):
        self.closed_by_reader = True
        # the interpreter flushes stdout at exit; point it at /dev/null so that
        # flush cannot fail again
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, self._stream.fileno())
        except (OSError, ValueError):
            pass
        finally:
            os.close(devnull)

    def __getattr__(self, name):
        return getattr(self._stream, name)


def _report(analysis):
    s = analysis.singular_values
    print(f"{analysis!r}")
    print("singular values: " + " ".join(f"{x:.3f}" for x in s))


def _figure_kinds():
    """The file types matplotlib writes, or a one-line error when matplotlib is missing."""
    try:
        from matplotlib.backend_bases import FigureCanvasBase
    except ImportError:
        raise ValueError(
            "writing a figure (--output) needs matplotlib, a dependency of mapwidget that is missing here: "
            "pip install matplotlib (or reinstall mapwidget-shapes)"
        ) from None
    return FigureCanvasBase.get_supported_filetypes()


def _check_folder(flag, path):
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ValueError(f"{flag} {path}: the folder {folder} does not exist")


def _check_figure_path(path):
    """Fail before any work when the figure cannot be written."""
    if path is None:
        return
    kinds = _figure_kinds()
    suffix = os.path.splitext(path)[1].lower().lstrip(".")
    if suffix not in kinds:
        what = f"cannot write a .{suffix} figure" if suffix else "the figure path has no extension"
        raise ValueError(f"--output {path}: {what}; use one of {', '.join('.' + k for k in sorted(kinds))}")
    _check_folder("--output", path)


def _check_save_path(path):
    """Fail before any work when --save names a file the analysis would not be written to."""
    if path is None:
        return
    if not str(path).lower().endswith(".npz"):
        raise ValueError(f"--save {path}: an analysis is saved as a .npz file; give a name ending in .npz")
    _check_folder("--save", path)


#: ``--up``'s help, shared by the commands that draw a pair.
_UP_HELP = (
    "how pictures stand the source: auto (the default, or $MAPWIDGET_UP), an axis +x, -x, +y, -y, +z, -z, "
    "or a direction in its coordinates such as 0,0,1; the target is laid beside it by the map"
)


def _checked_up(args):
    """``--up`` checked before any work (one line naming the allowed values): an axis, ``auto``,
    or a direction written as three numbers (``0,0,1``)."""
    value = getattr(args, "up", None)
    if value is None:
        return
    parts = value.replace(",", " ").split()
    if len(parts) == 3:
        try:
            value = [float(x) for x in parts]
        except ValueError:
            pass  # not numbers: checked_up names what is allowed
    args.up = checked_up(value)


def _figure(analysis, path, index, up=None):
    import matplotlib

    matplotlib.use("Agg")
    from .viz.static import plot_analysis

    plot_analysis(analysis, index=index, path=path, up=up)
    print(f"figure written to {path}")


def _finish(analysis, args, index):
    if args.output:
        _figure(analysis, args.output, index, args.up)
    if args.save:
        save_analysis(args.save, analysis)
        print(f"analysis saved to {args.save}")


def _demo(args):
    _checked_up(args)
    _check_figure_path(args.output)
    _check_save_path(args.save)
    d = datasets.demo_pair()
    a = analyze_map(d.source, d.target, d.map, k=args.k, cache=not args.no_cache, progress=not args.quiet)
    _report(a)
    hi = a.stretch(1).target_functions[:, 0]
    lo = a.shrink(3).target_functions
    rows: list[tuple[str, str, float]] = [
        ("target_patch_destination", "top stretch w_1", detection_auc(hi, d.masks["target_patch_destination"]))
    ]
    for name in ("target_patch_true_image", "target_inflated"):
        best = max(detection_auc(np.abs(lo[:, i]), d.masks[name]) for i in range(lo.shape[1]))
        rows.append((name, "best of 3 shrink |w|", best))
    print("planted defects, found by the indicators (area under ROC, 1 = perfect):")
    width = [max(len(r[0]) for r in rows), max(len(r[1]) for r in rows)]
    print(f"  {'planted region':<{width[0]}}  {'indicator':<{width[1]}}  AUC")
    for region, indicator, auc in rows:
        print(f"  {region:<{width[0]}}  {indicator:<{width[1]}}  {auc:.3f}")
    _finish(a, args, 0)
    return 0


def _analyze(args):
    _checked_up(args)
    _check_figure_path(args.output)
    _check_save_path(args.save)
    checked_positions(args.index, args.k)  # refused before any work, in the words of every other view
    source = load_shape(args.source)
    target = load_shape(args.target)
    t = load_map(args.map, base=args.base, column=args.column, source=source, target=target)
    a = analyze_map(
        source,
        target,
        t,
        k=args.k,
        k_source=args.k_source,
        measure=args.measure,
        cache=not args.no_cache,
        progress=not args.quiet,
    )
    _report(a)
    _finish(a, args, args.index)
    return 0


def _check_report_path(path):
    suffix = os.path.splitext(path)[1].lower()
    if suffix not in (".png", ".html"):
        raise ValueError(f"--output {path}: a diagnosis report is .png or .html, got {suffix or 'no extension'!r}")
    _figure_kinds()  # both need matplotlib
    _check_folder("--output", path)


def _diagnose(args):
    _checked_up(args)
    if args.output:
        _check_report_path(args.output)
    source = load_shape(args.source)
    target = load_shape(args.target)
    t = load_map(args.map, base=args.base, column=args.column, source=source, target=target)
    reverse = None
    if args.reverse:
        reverse = load_map(args.reverse, base=args.base, source=target, target=source)
        if reverse.size != target.n_vertices:
            raise ValueError(
                f"--reverse {args.reverse}: has {reverse.size} entries but the target has {target.n_vertices} "
                "vertices; the reverse map needs one source vertex per target vertex (N -> M)"
            )
    truth = None
    if args.truth:
        truth = map_from_vts(args.truth[0], args.truth[1], source.n_vertices, source, target=target, fill=False)
    d = diagnose_map(source, target, t, reverse=reverse, k=args.k, cache=not args.no_cache, progress=not args.quiet)
    lines = [d.summary()]
    lines += region_summary(d, n=args.regions)
    if not d.regions:
        lines.append("no problem region (no part of the source scores above the region level)")
    lines.append(
        f"orientation: {100 * d.orientation:.1f}% of source triangles reversed"
        + (f", {100 * d.reverse_orientation:.1f}% of the reverse map's" if d.reverse_orientation is not None else "")
        + f": {VERDICTS[d.verdict]}"
    )
    if d.turned:
        lines.append(f"TURNED: {d.swapped} swapped: the map lays the target half round (a half turn keeps orientation)")
    curve = None
    if truth is not None:
        t_true, mask = truth
        curve = error_curve(target, t, t_true, mask=mask)
        err = curve.errors
        idx = np.flatnonzero(mask)
        lab = err > 0.05
        auc = detection_auc(d.score[idx], lab) if 0 < lab.sum() < lab.size else float("nan")
        lines.append(
            f"ground truth at {idx.size} vertices: mean error {err.mean():.4f} sqrt(area), error-curve area "
            f"{curve.auc:.3f}; {100 * lab.mean():.0f}% are more than 0.05 off; ROC AUC of the score for them {auc:.3f}"
        )
    for line in lines:
        print(line)
    if args.output:
        import matplotlib

        matplotlib.use("Agg")
        from .viz.report import write_diagnosis_report
        from .viz.static import plot_diagnosis

        # the error curve above holds the true errors: the figure does not recompute them
        kwargs: dict[str, Any] = {} if truth is None else {"t_true": truth[0], "mask": truth[1], "curve": curve}
        fig = plot_diagnosis(d, up=args.up, **kwargs)
        if args.output.lower().endswith(".png"):
            fig.savefig(args.output, dpi=110, bbox_inches="tight")
        else:
            write_diagnosis_report(args.output, d, lines, fig)
        print(f"report written to {args.output}")
    return 0


#: summary.csv's columns: the rank and its tier (1 kept, 2 unclear, 3 mirrored or turned: evaluation.RANKING) first.
SUMMARY_FIELDS = ("line", "rank", "tier", "source", "target", "map", "status", "error", *ROW_FIELDS)


def _write_summary(path, rows):
    tmp = f"{path}.partial"
    with open(tmp, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=SUMMARY_FIELDS, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: ("" if row.get(k) is None else row[k]) for k in SUMMARY_FIELDS})
    os.replace(tmp, path)


#: Rows of the ranking printed by ``mapwidget evaluate`` (all of them are in summary.csv).
SHOWN_ROWS = 30


def _row_name(row, folder):
    """A row as a reader tells it from the others: its pair (source -> target) and its map file."""
    stem = lambda path: os.path.splitext(os.path.basename(path))[0]  # noqa: E731
    return f"{stem(row['source'])} -> {stem(row['target'])} ({os.path.relpath(row['map'], folder)})"


def _row_numbers(row):
    truth = "" if row["mean_error"] is None else f", true mean error {row['mean_error']:.4f} √area"
    flags = [row["verdict"]] if row["verdict"] != "kept" else []
    flags += [f"turned: {row['turned']} swapped"] if row.get("turned") else []
    return f"median score {row['median_score']:.2f}{truth}" + (f" [{'; '.join(flags)}]" if flags else "")


def _correlation_says(rho):
    """What the sign and size of a rank correlation of the score with the true error mean."""
    if abs(rho) < 0.1:
        return "about 0, the score does not rank these maps by their true error"
    if rho > 0:
        return "positive, the maps the score calls worse are the worse ones (+1 would rank them as the truth does)"
    return "negative, the score ranks these maps against their true error: do not rank them by it"


def _evaluate(args):
    out = os.path.abspath(args.output)
    parent = os.path.dirname(out)
    if not os.path.isdir(parent):
        raise ValueError(f"--output {args.output}: the folder {parent} does not exist")
    if os.path.exists(out) and not os.path.isdir(out):
        raise ValueError(f"--output {args.output} is a file; give a folder for summary.csv and report.html")
    if not args.no_report:
        _figure_kinds()  # the report's pictures need matplotlib
    rows = read_pairs(args.pairs)  # a missing file or bad header stops here, before any work
    os.makedirs(out, exist_ok=True)
    jobs = args.jobs
    if args.scheduler:
        import joblib

        try:
            from distributed import Client
        except ImportError:
            raise ValueError("--scheduler needs Dask's distributed: pip install distributed") from None
        with Client(args.scheduler), joblib.parallel_config(backend="dask"):
            results, thumbnails = evaluate(rows, k=args.k, n_jobs=-1, cache=not args.no_cache, progress=not args.quiet)
    else:
        results, thumbnails = evaluate(rows, k=args.k, n_jobs=jobs, cache=not args.no_cache, progress=not args.quiet)
    _write_summary(os.path.join(out, "summary.csv"), results)
    failed = [r for r in results if r["status"] != "ok"]
    for r in failed:
        print(f"failed: {r['error']}", file=sys.stderr)
    ranked = sorted((r for r in results if r["rank"] is not None), key=lambda r: r["rank"])
    print(f"{len(results) - len(failed)} of {len(results)} maps evaluated; {len(failed)} failed")
    print(
        "ranked from the most trustworthy in tiers: orientation kept, then unclear, then mirrored or turned; "
        "each by median score (no unit: about 1 on a typical real map, lower is better)"
    )
    folder = os.path.dirname(os.path.abspath(args.pairs))
    for r in ranked[:SHOWN_ROWS]:
        print(f"  {r['rank']:2d}. {_row_name(r, folder)}: {_row_numbers(r)}")
    if len(ranked) > SHOWN_ROWS:
        print(f"  ... and {len(ranked) - SHOWN_ROWS} more: every row is in summary.csv")
    with_truth = [r for r in ranked if r["mean_error"] is not None]
    rho, rho_kept = rank_correlation(results), rank_correlation(results, kept_only=True)
    if rho is not None:
        print(
            f"rank correlation (Spearman) of the median score with the true mean error: {rho:+.3f} over "
            f"{len(with_truth)} maps with ground truth: {_correlation_says(rho)}"
        )
        if rho_kept is not None:
            print(f"  {rho_kept:+.3f} over the maps of the first tier (orientation kept, no half turn)")
    print(f"summary written to {os.path.join(args.output, 'summary.csv')}")
    if not args.no_report:
        import matplotlib

        matplotlib.use("Agg")
        from .viz.report import write_report

        write_report(os.path.join(out, "report.html"), results, thumbnails, title=f"mapwidget evaluate {args.pairs}")
        print(f"report written to {os.path.join(args.output, 'report.html')}")
    return 1 if failed else 0


class _Help(argparse.RawDescriptionHelpFormatter):
    """Each option's default said once (none for options that default to nothing), epilogs as written."""

    def _get_help_string(self, action):
        text = action.help or ""
        nothing = action.default is None or action.default is False or action.default == argparse.SUPPRESS
        if "default" in text or nothing or not action.option_strings:
            return text
        return f"{text} (default: %(default)s)"


def build_parser():
    fmt = _Help
    p = argparse.ArgumentParser(
        prog="mapwidget",
        description="Evaluate and visualise maps between 3D shapes.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = p.add_subparsers(dest="command", required=True)
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--k", type=int, default=30, help="scale: basis size on the target")
    common.add_argument("--output", "-o", help="write a static figure (.png, .pdf, .svg, ...)")
    common.add_argument("--save", help="save the analysis to a .npz file")
    common.add_argument("--no-cache", action="store_true", help="do not read or write the basis cache")
    common.add_argument("--quiet", action="store_true", help="no progress bars")
    common.add_argument(
        "--up",
        help=_UP_HELP,
    )
    d = sub.add_parser(
        "demo",
        parents=[common],
        help="analyse the embedded demo pair",
        formatter_class=fmt,
        epilog="example: mapwidget demo --output demo.png",
    )
    d.set_defaults(func=_demo)
    # the inputs of every command that reads a pair and a map from files
    map_files = argparse.ArgumentParser(add_help=False)
    map_files.add_argument("source", help="source mesh M (OFF, OBJ, PLY; STL corners are merged)")
    map_files.add_argument("target", help="target mesh N")
    map_files.add_argument("map", help="map M -> N: one target index per source vertex (text or .npy)")
    map_files.add_argument(
        "--base",
        type=int,
        default=0,
        choices=(0, 1),
        help="index of the first vertex in the map file (1 for Matlab files)",
    )
    map_files.add_argument(
        "--column",
        type=int,
        default=None,
        help="column of a multi-column map file (default: the first, with a warning)",
    )
    a = sub.add_parser(
        "analyze",
        parents=[map_files, common],
        help="analyse a map between two mesh files",
        formatter_class=fmt,
        epilog="example: mapwidget analyze lion.off cat.off lion2cat.txt --base 0 --k 30 -o lion2cat.png",
    )
    a.add_argument("--k-source", type=int, default=None, help="basis size on the source (default: max(10k, 100))")
    a.add_argument("--measure", default="area", choices=tuple(MEASURES), help="vertex measure")
    a.add_argument(
        "--index", type=int, default=0, help="singular vector shown in the figure (0 = top stretch, -1 = top shrink)"
    )
    a.set_defaults(func=_analyze)
    g = sub.add_parser(
        "diagnose",
        parents=[map_files],
        help="where is a map wrong: score, problem regions, orientation",
        formatter_class=fmt,
        epilog="example: mapwidget diagnose A.off B.off A_B.map --base 1 --truth A.vts B.vts -o report.html",
    )
    g.add_argument("--reverse", help="a map N -> M (same --base): adds the round trip")
    g.add_argument(
        "--truth",
        nargs=2,
        metavar=("VTS_SOURCE", "VTS_TARGET"),
        help="ground truth as two .vts files: 1-based vertex indices, row r of each naming the same point",
    )
    g.add_argument("--k", type=int, default=30, help="scale of the indicator signal")
    g.add_argument("--regions", type=int, default=5, help="regions printed")
    g.add_argument("--output", "-o", help="write the report: .png (figure) or .html (figure and tables, one file)")
    g.add_argument("--no-cache", action="store_true", help="do not read or write the cache")
    g.add_argument("--quiet", action="store_true", help="no progress bars")
    g.add_argument(
        "--up",
        help=_UP_HELP,
    )
    g.set_defaults(func=_diagnose)
    e = sub.add_parser(
        "evaluate",
        help="evaluate a dataset of maps listed in a CSV into summary.csv and report.html",
        formatter_class=fmt,
        epilog="example:\n  mapwidget evaluate pairs.csv --output results --jobs 2\n\n"
        "The CSV starts with a header row naming its columns: source,target,map and optionally\n"
        "base (0 or 1, of the map file), truth_source,truth_target (1-based .vts files). Paths are\n"
        "relative to the CSV. Exit status 1 when a row failed (it is listed in summary.csv).",
    )
    e.add_argument("pairs", help="CSV of pairs with a header row: source,target,map[,base,truth_source,truth_target]")
    e.add_argument("--output", "-o", required=True, help="folder for summary.csv and report.html")
    e.add_argument("--k", type=int, default=30, help="scale of the analysis")
    e.add_argument("--jobs", type=int, default=1, help="maps evaluated at once (joblib; -1 = all cores)")
    e.add_argument(
        "--scheduler",
        default=os.environ.get("DASK_SCHEDULER_ADDRESS"),
        help="address of a Dask scheduler: evaluate on that cluster (default: $DASK_SCHEDULER_ADDRESS, if set)",
    )
    e.add_argument("--no-report", action="store_true", help="write summary.csv only")
    e.add_argument("--no-cache", action="store_true", help="do not read or write the cache")
    e.add_argument("--quiet", action="store_true", help="no progress bars")
    e.set_defaults(func=_evaluate)
    return p


def main(argv=None):
    args = build_parser().parse_args(argv)
    stdout = sys.stdout
    sys.stdout = _QuietPipe(stdout)
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            return args.func(args)
    except (ValueError, OSError) as exc:
        print(f"mapwidget: error: {_as_flags(exc)}", file=sys.stderr)
        return 2
    finally:
        sys.stdout.flush()
        sys.stdout = stdout


if __name__ == "__main__":
    sys.exit(main())
