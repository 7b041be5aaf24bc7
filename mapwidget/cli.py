"""Command line: ``mapwidget demo`` and ``mapwidget analyze SRC TGT MAP``."""

from __future__ import annotations

import argparse
import sys

import numpy as np

__all__ = ["main"]


def _report(analysis, out):
    s = analysis.singular_values
    print(f"{analysis!r}", file=out)
    print("singular values: " + " ".join(f"{x:.3f}" for x in s), file=out)


def _figure(analysis, path, index):
    import matplotlib

    matplotlib.use("Agg")
    from .viz.static import plot_analysis

    plot_analysis(analysis, index=index, path=path)
    print(f"figure written to {path}")


def _demo(args):
    from . import datasets
    from .analysis import analyze_map
    from .metrics import detection_auc

    d = datasets.demo_pair()
    a = analyze_map(d.source, d.target, d.map, k=args.k, cache=not args.no_cache, progress=not args.quiet)
    _report(a, sys.stdout)
    hi = a.stretch(1).target_functions[:, 0]
    lo = a.shrink(3).target_functions
    print("planted defects, found by the indicators (area under ROC, 1 = perfect):")
    print(f"  target_patch_destination<- top stretch w_1     : {detection_auc(hi, d.masks['target_patch_destination']):.3f}")
    for name in ("target_patch_true_image", "target_inflated"):
        best = max(detection_auc(np.abs(lo[:, i]), d.masks[name]) for i in range(lo.shape[1]))
        print(f"  {name:<24}<- best of 3 shrink |w| : {best:.3f}")
    if args.output:
        _figure(a, args.output, 0)
    if args.save:
        a.save(args.save)
        print(f"analysis saved to {args.save}")
    return 0


def _analyze(args):
    from .analysis import analyze_map
    from .io import load_map, load_shape

    source = load_shape(args.source)
    target = load_shape(args.target)
    t = load_map(args.map, base=args.base)
    a = analyze_map(source, target, t, k=args.k, k_source=args.k_source, measure=args.measure, cache=not args.no_cache, progress=not args.quiet)
    _report(a, sys.stdout)
    if args.output:
        _figure(a, args.output, args.index)
    if args.save:
        a.save(args.save)
        print(f"analysis saved to {args.save}")
    return 0


def build_parser():
    p = argparse.ArgumentParser(prog="mapwidget", description="Evaluate and visualise maps between 3D shapes.")
    sub = p.add_subparsers(dest="command", required=True)
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--k", type=int, default=30, help="scale: basis size on the target (default 30)")
    common.add_argument("--output", "-o", help="write a static figure (PNG/PDF/SVG)")
    common.add_argument("--save", help="save the analysis to a .npz file")
    common.add_argument("--no-cache", action="store_true", help="do not read or write the basis cache")
    common.add_argument("--quiet", action="store_true", help="no progress bars")
    d = sub.add_parser("demo", parents=[common], help="analyse the embedded demo pair")
    d.set_defaults(func=_demo)
    a = sub.add_parser("analyze", parents=[common], help="analyse a map between two mesh files")
    a.add_argument("source", help="source mesh M (OFF/OBJ/PLY/STL)")
    a.add_argument("target", help="target mesh N")
    a.add_argument("map", help="map M -> N: one target index per source vertex (text or .npy)")
    a.add_argument("--base", type=int, default=0, choices=(0, 1), help="index of the first vertex in the map file")
    a.add_argument("--k-source", type=int, default=None, help="basis size on the source (default max(10k, 100))")
    a.add_argument("--measure", default="area", choices=("area", "barycentric", "hks"))
    a.add_argument("--index", type=int, default=0, help="singular vector shown in the figure (0 = top stretch, -1 = top shrink)")
    a.set_defaults(func=_analyze)
    return p


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, OSError) as exc:
        print(f"mapwidget: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
