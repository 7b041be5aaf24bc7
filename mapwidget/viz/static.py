"""Static matplotlib figures: both shapes under one camera and colour scale.

No browser is needed, so these serve paper figures, READMEs and CI.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ..analysis import MapAnalysis
from ..geometry import face_normals
from ..metrics import ErrorCurve
from ..shape import Shape
from .colors import DEFAULT_CMAP, shared_range, to_rgb

if TYPE_CHECKING:  # matplotlib is imported when a figure is drawn
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["plot_analysis", "plot_shapes", "plot_error_curves", "plot_singular_values", "draw_shape"]


def _light(v, f):
    """Per-face Lambert shading factor in [0.35, 1] from a fixed light."""
    n = face_normals(v, f)
    light = np.array([0.3, -0.5, 0.8])
    light /= np.linalg.norm(light)
    return 0.35 + 0.65 * np.abs(n @ light)


def draw_shape(ax, shape, values, vmin, vmax, cmap=DEFAULT_CMAP, elev=20, azim=-65, zoom=1.45):
    """Draw a shape on a 3D axes, coloured by per-vertex ``values``.

    ``zoom`` enlarges the shape within its panel (matplotlib leaves a wide margin).
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    # matplotlib's 3D axes are z-up; meshes are usually y-up: plot (x, -z, y)
    v = shape.vertices[:, [0, 2, 1]] * np.array([1.0, -1.0, 1.0])
    f = shape.faces
    face_values = np.asarray(values)[f].mean(1)
    rgb = to_rgb(face_values, vmin, vmax, cmap) * _light(v, f)[:, None]
    poly = Poly3DCollection(v[f], facecolors=np.clip(rgb, 0, 1), edgecolors="none", linewidths=0)
    ax.add_collection3d(poly)
    centre = 0.5 * (v.min(0) + v.max(0))
    half = 0.5 * (v.max(0) - v.min(0)).max()
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1), zoom=zoom)
    ax.view_init(elev=elev, azim=azim)
    ax.set_axis_off()


def plot_singular_values(ax: Axes, singular_values: ArrayLike, selected: int | None = None) -> None:
    """All s_i against i, a line at 1, the stretch (> 1) and shrink (< 1) ends coloured."""
    s = np.asarray(singular_values)
    i = np.arange(1, s.size + 1)
    ax.axhline(1.0, color="0.5", lw=1, ls="--", zorder=0)
    ax.scatter(i[s >= 1], s[s >= 1], c="tab:red", s=18, label="stretch (s > 1)")
    ax.scatter(i[s < 1], s[s < 1], c="tab:blue", s=18, label="shrink (s < 1)")
    ax.plot(i, s, color="0.6", lw=0.8, zorder=0)
    if selected is not None:
        ax.scatter(
            [selected + 1],
            [s[selected]],
            s=120,
            facecolors="none",
            edgecolors="k",
            lw=1.5,
            label=f"selected: s_{selected + 1} = {s[selected]:.3f}",
        )
    ax.set_xlabel("index i")
    ax.set_ylabel("singular value $s_i$")
    ax.legend(loc="best", fontsize=8, frameon=False)
    ax.grid(alpha=0.3)


def plot_analysis(
    analysis: MapAnalysis,
    index: int = 0,
    cmap: str = DEFAULT_CMAP,
    elev: float = 20,
    azim: float = -65,
    figsize: tuple[float, float] = (12, 4.2),
    path: str | os.PathLike | None = None,
    dpi: int = 110,
) -> Figure:
    """Figure of one indicator on both shapes plus the singular-value plot.

    Parameters
    ----------
    analysis : MapAnalysis
    index : int
        Which singular vector to show (0 = strongest stretch, -1 = strongest shrink).
    path : str, optional
        Save the figure there.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    k = analysis.k
    index = index % k
    w_n = analysis.target_functions[:, index]
    w_m = analysis.source_functions[:, index]
    vmin, vmax = shared_range(w_m, w_n)
    fig = plt.figure(figsize=figsize)
    ax_m = fig.add_subplot(1, 3, 1, projection="3d")
    ax_n = fig.add_subplot(1, 3, 2, projection="3d")
    ax_s = fig.add_subplot(1, 3, 3)
    draw_shape(ax_m, analysis.source, w_m, vmin, vmax, cmap, elev, azim)
    draw_shape(ax_n, analysis.target, w_n, vmin, vmax, cmap, elev, azim)
    ax_m.set_title(f"source M: $w_{{{index + 1}}}\\circ T$", fontsize=10)
    ax_n.set_title(f"target N: $w_{{{index + 1}}}$", fontsize=10)
    plot_singular_values(ax_s, analysis.singular_values, selected=index)
    ax_s.set_title(f"singular values (k = {k})", fontsize=10)
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(vmin, vmax))
    fig.colorbar(
        sm,
        ax=[ax_m, ax_n],
        orientation="horizontal",
        fraction=0.05,
        pad=0.02,
        label=f"$w_{{{index + 1}}}$ (shared scale)",
    )
    if path is not None:
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
    return fig


def plot_shapes(
    panels: Sequence[tuple[Shape, ArrayLike, str]],
    ncols: int | None = None,
    shared: bool = False,
    cmap: str = DEFAULT_CMAP,
    elev: float = 20,
    azim: float = -65,
    zoom: float = 1.8,
    panel_size: float = 3.0,
    colorbar: bool = True,
    path: str | os.PathLike | None = None,
    dpi: int = 110,
) -> Figure:
    """A row (or grid) of shapes, each coloured by its own function.

    Parameters
    ----------
    panels : sequence of (Shape, (n_vertices,) ndarray, str)
        Shape, per-vertex values and title of each panel.
    ncols : int, optional
        Panels per row; default all in one row.
    shared : bool
        One colour range for all panels (for functions that correspond, e.g. w
        and w∘T); otherwise each panel gets its own (symmetric when signed).
    path : str, optional
        Save the figure there.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    panels = list(panels)
    if not panels:
        raise ValueError("plot_shapes needs at least one (shape, values, title) panel")
    ncols = len(panels) if ncols is None else int(ncols)
    nrows = -(-len(panels) // ncols)
    fig = plt.figure(figsize=(panel_size * ncols, panel_size * nrows * 1.05))
    # 3D axes come with wide default margins; the shapes should fill their panels
    fig.subplots_adjust(left=0, right=1, top=0.93, bottom=0.1 if colorbar else 0.0, wspace=0.0, hspace=0.12)
    common = shared_range(*[v for _, v, _ in panels]) if shared else None
    axes = []
    for i, (shape, values, title) in enumerate(panels):
        values = np.asarray(values, dtype=float)
        if values.shape != (shape.n_vertices,):
            raise ValueError(
                f"panel {i} ({title!r}): values have shape {values.shape} but the shape has {shape.n_vertices} vertices"
            )
        vmin, vmax = common if shared else shared_range(values)
        ax = fig.add_subplot(nrows, ncols, i + 1, projection="3d")
        draw_shape(ax, shape, values, vmin, vmax, cmap, elev, azim, zoom)
        ax.set_title(title, fontsize=10)
        axes.append(ax)
        if colorbar and not shared:
            sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(vmin, vmax))
            fig.colorbar(sm, ax=ax, orientation="horizontal", fraction=0.04, pad=0.0, shrink=0.7)
    if colorbar and shared:
        sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(*common))
        fig.colorbar(sm, ax=axes, orientation="horizontal", fraction=0.04, pad=0.02, shrink=0.5, label="shared scale")
    if path is not None:
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
    return fig


def plot_error_curves(
    curves: Mapping[str, ErrorCurve],
    *,
    ax: Axes | None = None,
    title: str | None = None,
    path: str | os.PathLike | None = None,
    dpi: int = 110,
) -> Figure:
    """Cumulative error curves of several maps on one axis, as papers plot them.

    Parameters
    ----------
    curves : mapping of str to ErrorCurve
        One labelled curve per map (:func:`mapwidget.error_curve`); the legend
        gives each map's area under the curve.
    ax : matplotlib Axes, optional
        Draw there; default a new figure.
    title : str, optional
    path : str, optional
        Save the figure there.

    Returns
    -------
    matplotlib.figure.Figure
    """
    import matplotlib.pyplot as plt

    curves = dict(curves)
    if not curves:
        raise ValueError("plot_error_curves needs at least one {name: ErrorCurve} entry")
    for name, curve in curves.items():
        if not isinstance(curve, ErrorCurve):
            raise TypeError(
                f"curve {name!r} is a {type(curve).__name__}, not an ErrorCurve (make it with mapwidget.error_curve)"
            )
    if ax is None:
        fig, ax = plt.subplots(figsize=(5.5, 4.0))
    else:
        fig = ax.figure
    for name, curve in curves.items():
        ax.plot(curve.thresholds, 100 * curve.fraction, lw=1.8, label=f"{name} (AUC {curve.auc:.3f})")
    ax.set_xlabel("geodesic error / √area")
    ax.set_ylabel("% of points within the error")
    ax.set_ylim(0, 100)
    ax.set_xlim(min(c.thresholds[0] for c in curves.values()), max(c.thresholds[-1] for c in curves.values()))
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8, frameon=False)
    if title:
        ax.set_title(title, fontsize=10)
    if path is not None:
        fig.savefig(path, dpi=dpi, bbox_inches="tight")
    return fig
