"""Command line: ``mapwidget demo`` and ``mapwidget analyze SOURCE TARGET MAP``.

The command is an application on top of the engine; it imports the figure
code of :mod:`mapwidget.viz` only when ``--output`` asks for a figure, since
matplotlib is an optional dependency.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import warnings

import numpy as np

from . import datasets
from .analysis import analyze_map
from .io import load_map, load_shape
from .measures import MEASURES
from .metrics import detection_auc

__all__ = ["main", "build_parser"]

EXAMPLES = """\
examples:
  mapwidget demo --output demo.png
  mapwidget analyze lion.off cat.off lion2cat.txt --k 30 --output lion2cat.png
  mapwidget analyze A.off B.off A_B.map --base 1 --measure hks --save A_B.npz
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


def _check_figure_path(path):
    """Fail before any work when the figure cannot be written."""
    if path is None:
        return
    try:
        from matplotlib.backend_bases import FigureCanvasBase
    except ImportError:
        raise ValueError("writing a figure (--output) needs matplotlib: pip install 'mapwidget[widget]'") from None
    kinds = FigureCanvasBase.get_supported_filetypes()
    suffix = os.path.splitext(path)[1].lower().lstrip(".")
    if suffix not in kinds:
        what = f"cannot write a .{suffix} figure" if suffix else "the figure path has no extension"
        raise ValueError(f"--output {path}: {what}; use one of {', '.join('.' + k for k in sorted(kinds))}")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise ValueError(f"--output {path}: the folder {folder} does not exist")


def _figure(analysis, path, index):
    import matplotlib

    matplotlib.use("Agg")
    from .viz.static import plot_analysis

    plot_analysis(analysis, index=index, path=path)
    print(f"figure written to {path}")


def _finish(analysis, args, index):
    if args.output:
        _figure(analysis, args.output, index)
    if args.save:
        analysis.save(args.save)
        print(f"analysis saved to {args.save}")


def _demo(args):
    _check_figure_path(args.output)
    d = datasets.demo_pair()
    a = analyze_map(d.source, d.target, d.map, k=args.k, cache=not args.no_cache, progress=not args.quiet)
    _report(a)
    hi = a.stretch(1).target_functions[:, 0]
    lo = a.shrink(3).target_functions
    rows = [("target_patch_destination", "top stretch w_1", detection_auc(hi, d.masks["target_patch_destination"]))]
    for name in ("target_patch_true_image", "target_inflated"):
        best = max(detection_auc(np.abs(lo[:, i]), d.masks[name]) for i in range(lo.shape[1]))
        rows.append((name, "best of 3 shrink |w|", best))
    print("planted defects, found by the indicators (area under ROC, 1 = perfect):")
    width = [max(len(r[c]) for r in rows) for c in (0, 1)]
    print(f"  {'planted region':<{width[0]}}  {'indicator':<{width[1]}}  AUC")
    for region, indicator, auc in rows:
        print(f"  {region:<{width[0]}}  {indicator:<{width[1]}}  {auc:.3f}")
    _finish(a, args, 0)
    return 0


def _analyze(args):
    _check_figure_path(args.output)
    source = load_shape(args.source)
    target = load_shape(args.target)
    t = load_map(args.map, base=args.base, column=args.column, n_target=target.n_vertices)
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


def build_parser():
    fmt = argparse.ArgumentDefaultsHelpFormatter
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
    d = sub.add_parser(
        "demo",
        parents=[common],
        help="analyse the embedded demo pair",
        formatter_class=fmt,
        epilog="example: mapwidget demo --output demo.png",
    )
    d.set_defaults(func=_demo)
    a = sub.add_parser(
        "analyze",
        parents=[common],
        help="analyse a map between two mesh files",
        formatter_class=fmt,
        epilog="example: mapwidget analyze lion.off cat.off lion2cat.txt --base 0 --k 30 -o lion2cat.png",
    )
    a.add_argument("source", help="source mesh M (OFF, OBJ, PLY; STL corners are merged)")
    a.add_argument("target", help="target mesh N")
    a.add_argument("map", help="map M -> N: one target index per source vertex (text or .npy)")
    a.add_argument(
        "--base",
        type=int,
        default=0,
        choices=(0, 1),
        help="index of the first vertex in the map file (1 for Matlab files)",
    )
    a.add_argument(
        "--column",
        type=int,
        default=None,
        help="column of a multi-column map file (default: the first, with a warning)",
    )
    a.add_argument("--k-source", type=int, default=None, help="basis size on the source (default: max(10k, 100))")
    a.add_argument("--measure", default="area", choices=tuple(MEASURES), help="vertex measure")
    a.add_argument(
        "--index", type=int, default=0, help="singular vector shown in the figure (0 = top stretch, -1 = top shrink)"
    )
    a.set_defaults(func=_analyze)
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
