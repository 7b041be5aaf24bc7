"""The matplotlib renderer: draws a :class:`~mapwidget.viz.picture.Picture` as a static figure.

No browser is needed, so these serve paper figures, READMEs, CI and the PNG
in every inspector's display bundle. Each shape is drawn in its view frame
(:mod:`mapwidget.viz.camera`) as a depth-sorted polygon collection, shaded by
the theme's fixed light (:data:`mapwidget.viz.theme.THEME`).

Cameras: unless ``azim=`` is given, a pane turns so that its strongest values
face the viewer, summed over the panes of the same shape that take its camera
(:attr:`Pane.camera <mapwidget.viz.picture.Pane.camera>`); a pane that takes
another's camera (a target the map laid on its source) is seen from that side.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..geometry import face_normals
from .camera import VIEW, facing_azimuth, upright
from .colors import DEFAULT_CMAP, POINT_PALETTE, hex_colour, to_rgb
from .deps import require
from .picture import Chart, Pane, Picture
from .theme import THEME

if TYPE_CHECKING:  # matplotlib is imported when a figure is drawn
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "figure",
    "draw_shape",
    "draw_pane",
    "draw_chart",
    "plot_singular_values",
    "azimuths",
    "plot_coordinates",
    "visible",
    "view_direction",
    "join_points",
    "hidden_note",
    "plain",
    "FILL",
]

#: Fraction of its panel a shape may fill (what is left keeps titles and bars clear).
FILL = 0.9
#: Smallest span of the singular-value axis: values equal to round-off (an identity map, all
#: s = 1) would otherwise be drawn on an axis of 1e-10 with an offset text over the title.
SV_SPAN = 0.1


def plain(text) -> str:
    """Text for a matplotlib label: file names are data, never mathtext."""
    return str(text).replace("$", r"\$")


def _light(v, f):
    """Per-face Lambert shading factor in [floor, 1] from the theme's fixed light."""
    n = face_normals(v, f)
    light = np.asarray(THEME.shading_light, dtype=np.float64)
    light /= np.linalg.norm(light)
    return THEME.shading_floor + (1 - THEME.shading_floor) * np.abs(n @ light)


def plot_coordinates(points, up="+y"):
    """Points in matplotlib's z-up axes from their upright frame (up along +y): ``(x, -z, y)``."""
    return upright(points, up)[:, [0, 2, 1]] * np.array([1.0, -1.0, 1.0])


def draw_shape(
    ax,
    shape,
    values,
    vmin,
    vmax,
    cmap=DEFAULT_CMAP,
    elev=VIEW[0],
    azim=None,
    zoom=1.45,
    colors=None,
    *,
    up="+y",
    points=None,
    point_colors=None,
    face_colors=None,
):
    """Draw a shape on a 3D axes, coloured by per-vertex ``values``.

    ``zoom`` enlarges the shape within its panel (matplotlib leaves a wide
    margin), at most until it fills :data:`FILL` of the panel from this side.
    ``colors``, an ``(n_vertices, 3)`` RGB array, replaces the colour map (for
    categories such as regions); ``values`` is then ignored. ``azim`` None
    turns the strongest values towards the viewer (:func:`facing_azimuth`).
    ``points`` (vertex indices) are marked in ``point_colors`` (default
    :data:`mapwidget.viz.colors.POINT_PALETTE`). ``face_colors``, an
    ``(n_faces, 3)`` RGB array, paints one colour per face (a pattern's sharp edges).

    Returns
    -------
    (n_points, 2) ndarray
        The points' positions in the axes' data coordinates (to join them by lines).
    """
    from mpl_toolkits.mplot3d import proj3d
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    v = plot_coordinates(shape.vertices, up)
    f = shape.faces
    if face_colors is not None:
        rgb = np.asarray(face_colors, dtype=float)
    elif colors is None:
        rgb = to_rgb(np.asarray(values)[f].mean(1), vmin, vmax, cmap)
    else:
        rgb = np.asarray(colors, dtype=float)[f].mean(1)
    rgb = rgb * _light(v, f)[:, None]
    poly = Poly3DCollection(v[f], facecolors=np.clip(rgb, 0, 1), edgecolors="none", linewidths=0)
    ax.add_collection3d(poly)
    centre = 0.5 * (v.min(0) + v.max(0))
    half = 0.5 * (v.max(0) - v.min(0)).max()
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    if azim is None:
        azim = facing_azimuth(v, None if colors is not None or face_colors is not None else values, f)
    ax.view_init(elev=elev, azim=azim)
    ax.set_axis_off()
    # Fill the panel: enlarge up to ``zoom``, but never so far that the shape,
    # seen from this side, is cut off (a side view of a long body is wide).
    ax.set_box_aspect((1, 1, 1), zoom=1.0)
    x, y, _ = proj3d.proj_transform(v[:, 0], v[:, 1], v[:, 2], ax.get_proj())
    seen = ax.transData.transform(np.column_stack([x, y]))
    extent = np.ptp(seen, axis=0)
    fit = FILL * min(ax.bbox.width / max(extent[0], 1e-9), ax.bbox.height / max(extent[1], 1e-9))
    ax.set_box_aspect((1, 1, 1), zoom=min(zoom, fit))
    if points is None or len(points) == 0:
        return np.zeros((0, 2))
    points = np.asarray(points, dtype=np.int64)
    if point_colors is None:
        point_colors = POINT_PALETTE[np.arange(points.size) % len(POINT_PALETTE)]
    p = v[points]
    seen = visible(p, v, f, view_direction(elev, azim))
    # drawn over the surface (mplot3d's depth sorting would bury points in it), so
    # only the points on the side facing the viewer: the others would show through
    ax.computed_zorder = False
    poly.set_zorder(1)
    ax.scatter(
        p[seen, 0],
        p[seen, 1],
        p[seen, 2],
        c=np.asarray(point_colors)[seen],
        s=30,
        edgecolors="black",
        linewidths=0.6,
        depthshade=False,
        zorder=5,
    )
    x, y, _ = proj3d.proj_transform(p[:, 0], p[:, 1], p[:, 2], ax.get_proj())
    xy = np.column_stack([x, y])
    xy[~seen] = np.nan  # hidden: no line is drawn to it
    return xy


def view_direction(elev, azim) -> np.ndarray:
    """From the shape towards a matplotlib 3D camera at ``elev``, ``azim`` (degrees), in plot
    coordinates (z up): ``(3,)``, or ``(n, 3)`` for ``n`` azimuths."""
    e, a = np.radians(elev), np.radians(azim)
    return np.stack(np.broadcast_arrays(np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)), axis=-1)


#: Cells across the depth buffer of :func:`visible`.
VISIBLE_GRID = 160
#: Depth a point may lie behind the nearest surface of its cell and still be seen,
#: as a fraction of the shape's extent (the point itself is on the surface).
VISIBLE_TOLERANCE = 0.02


def visible(points, vertices, faces, view) -> np.ndarray:
    """Which ``points`` on a surface a viewer in direction ``view`` sees: an (n,) bool array.

    A depth buffer of the surface (its vertices and face centroids, on a grid of
    :data:`VISIBLE_GRID` cells across) keeps the nearest depth per cell; a point
    is seen when it lies within :data:`VISIBLE_TOLERANCE` of the extent of that
    depth. Marks drawn only where this is true do not show through the mesh.

    Parameters
    ----------
    points : (n, 3) array
    vertices : (n_vertices, 3) array
    faces : (n_faces, 3) int array
    view : (3,) array
        From the shape towards the viewer, in the same coordinates.
    """
    v = np.asarray(vertices, dtype=np.float64)
    samples = np.vstack([v, v[np.asarray(faces)].mean(axis=1)])
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    d = np.asarray(view, dtype=np.float64)
    d = d / np.linalg.norm(d)
    a = np.cross(d, [0.0, 0.0, 1.0] if abs(d[2]) < 0.9 else [1.0, 0.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(d, a)
    plane = np.column_stack([samples @ a, samples @ b])
    lo, size = plane.min(0), max(float(np.ptp(plane, axis=0).max()), 1e-300)

    def cells(xy):
        return np.clip(((xy - lo) / size * VISIBLE_GRID).astype(np.int64), 0, VISIBLE_GRID - 1)

    cell = cells(plane)
    nearest = np.full((VISIBLE_GRID, VISIBLE_GRID), -np.inf)
    np.maximum.at(nearest, (cell[:, 0], cell[:, 1]), samples @ d)
    pc = cells(np.column_stack([p @ a, p @ b]))
    depth_range = float(np.ptp(samples @ d)) or 1.0
    return p @ d >= nearest[pc[:, 0], pc[:, 1]] - VISIBLE_TOLERANCE * depth_range


def hidden_note(xy, what="marked points"):
    """The caption "n of m marked points on the far side" for positions from :func:`draw_shape`, or ""."""
    hidden = int(np.isnan(xy[:, 0]).sum()) if len(xy) else 0
    return f"{hidden} of {len(xy)} {what} on the far side" if hidden else ""


def join_points(fig, ax_a, xy_a, ax_b, xy_b, colors=None):
    """Lines joining corresponding points of two panels (from :func:`draw_shape`)."""
    from matplotlib.patches import ConnectionPatch

    if colors is None:
        colors = POINT_PALETTE[np.arange(len(xy_a)) % len(POINT_PALETTE)]
    for a, b, c in zip(xy_a, xy_b, colors):
        if np.isnan(a).any() or np.isnan(b).any():  # one end is on the far side
            continue
        fig.add_artist(
            ConnectionPatch(
                xyA=tuple(a), coordsA=ax_a.transData, xyB=tuple(b), coordsB=ax_b.transData, color=c, lw=1.0, alpha=0.8
            )
        )


def azimuths(panes, frames, elev=VIEW[0], azim=None) -> list[float]:
    """One azimuth per pane (see the module docstring): ``azim`` for all when given.

    ``panes`` are :class:`~mapwidget.viz.picture.Pane` s (or objects with ``id``,
    ``camera``, ``shape`` and ``values``), ``frames`` their view frames.
    """
    if azim is not None:
        return [float(azim)] * len(panes)
    ids = [p.id for p in panes]
    lead = [ids.index(p.camera) if p.camera in ids else i for i, p in enumerate(panes)]
    side = {}
    for i in sorted(set(lead)):
        shape = panes[i].shape
        strength = None
        for j, p in enumerate(panes):  # the values of the panes of this shape that take this camera
            if lead[j] != i or p.shape is not shape or p.values is None:
                continue
            x = np.asarray(p.values, dtype=np.float64)
            x = np.abs(x) if x.min() < 0 < x.max() else x - x.min()
            x = x / (x.max() or 1.0)
            strength = x if strength is None else strength + x
        side[i] = facing_azimuth(plot_coordinates(shape.vertices, frames[i]), strength, shape.faces)
    return [side[i] for i in lead]


def plot_singular_values(ax: Axes, singular_values, selected: int | None = None) -> None:
    """All s_i against i, a line at 1, the stretch (>= 1) and shrink (< 1) ends coloured."""
    s = np.asarray(singular_values)
    i = np.arange(1, s.size + 1)
    ax.axhline(1.0, color=THEME.reference, lw=1, ls="--", zorder=0)
    ax.scatter(i[s >= 1], s[s >= 1], c=THEME.stretch, s=18, label="stretch (s > 1)")
    ax.scatter(i[s < 1], s[s < 1], c=THEME.shrink, s=18, label="shrink (s < 1)")
    ax.plot(i, s, color=THEME.trace, lw=0.8, zorder=0)
    if selected is not None:
        ax.scatter(
            [selected + 1],
            [s[selected]],
            s=120,
            facecolors="none",
            edgecolors=THEME.selection,
            lw=1.5,
            label=f"selected: s_{selected + 1} = {s[selected]:.3f}",
        )
    ax.set_xlabel("index i")
    ax.set_ylabel("singular value $s_i$")
    ax.legend(loc="best", fontsize=8, frameon=False)
    ax.grid(alpha=0.3)
    lo, hi = ax.get_ylim()
    if hi - lo < SV_SPAN:  # round-off, not a spread: a readable axis around the values
        middle = 0.5 * (float(s.min()) + float(s.max()))
        ax.set_ylim(middle - SV_SPAN / 2, middle + SV_SPAN / 2)
    ax.ticklabel_format(axis="y", useOffset=False)


def draw_chart(ax: Axes, chart: Chart, fontsize: float = 10) -> None:
    """A picture's chart on a 2-D axes: the singular values, or one bar per map."""
    if chart.kind == "singular values":
        plot_singular_values(ax, chart.values, chart.selected)
    else:
        n = len(chart.values)
        ax.bar(
            np.arange(n), chart.values, color=[THEME.highlight if i == chart.selected else THEME.bar for i in range(n)]
        )
        ax.axhline(1.0, color=THEME.reference, ls="--", lw=1)
        ax.set_xticks(np.arange(n))
        ax.set_xticklabels([str(i) for i in range(n)], fontsize=7)
        ax.set_xlabel(chart.xlabel)
        ax.set_ylabel(chart.ylabel)
    ax.set_title(plain(chart.title), fontsize=fontsize)


def _pane_colours(pane: Pane) -> dict:
    """What :func:`draw_shape` takes for a pane: per-face colours, per-vertex colours, or values."""
    if pane.face_rgb is not None:
        return {"values": None, "vmin": 0, "vmax": 1, "face_colors": pane.face_rgb}
    if pane.rgb is not None:
        return {"values": None, "vmin": 0, "vmax": 1, "colors": pane.rgb}
    assert pane.values is not None and pane.range is not None
    return {"values": pane.values, "vmin": pane.range[0], "vmax": pane.range[1], "cmap": pane.cmap or DEFAULT_CMAP}


def _marks(pane: Pane) -> tuple[np.ndarray, np.ndarray]:
    """The pane's marked points, the picked one last (in the next mark colour)."""
    points, colours = pane.marks, pane.mark_rgb
    if pane.picked is not None and pane.picked not in points.tolist():
        points = np.append(points, pane.picked)
        colours = np.vstack([colours, POINT_PALETTE[len(colours) % len(POINT_PALETTE)]])
    return points, colours


def draw_pane(ax, pane: Pane, *, elev=VIEW[0], azim=None, zoom=1.45, fontsize=10) -> np.ndarray:
    """One pane on a 3D axes: its shape in its frame, its colours and marks, its title over it.

    Returns the marked points' positions in the axes' data coordinates (:func:`draw_shape`).
    """
    points, colours = _marks(pane)
    xy = draw_shape(
        ax, pane.shape, elev=elev, azim=azim, zoom=zoom, up=pane.frame, points=points, point_colors=colours,
        **_pane_colours(pane),
    )  # fmt: skip
    # the shape on one line, what it shows on the next: a long label (the shrink end's
    # smooth counterpart) on one line ran into the next panel's title
    ax.set_title(plain(f"{pane.title}\n{pane.label}" if pane.label else pane.title), fontsize=fontsize)
    note = hidden_note(xy)
    if note:  # inside the panel: the figure keeps its size
        ax.text2D(0.02, 0.02, note, transform=ax.transAxes, fontsize=7, color="0.3")
    return xy


def _text_lines(picture: Picture) -> list[tuple[str, str]]:
    """The bar label (where no bar is drawn), the readout and the legend: (text, colour) per line."""
    lines = [] if picture.bar.scaled or not picture.bar.label else [(picture.bar.label, "0.1")]
    lines += [(text, "0.25") for text in picture.readout]
    return lines + [("■ " + text, hex_colour(rgb)) for text, rgb in picture.legend]


def figure(
    picture: Picture,
    *,
    elev: float = VIEW[0],
    azim: float | None = None,
    azims: dict[str, float] | None = None,
    zoom: float | None = None,
    figsize: tuple[float, float] | None = None,
) -> Figure:
    """A matplotlib figure of a picture: its panes in a row (or its columns side by side), the
    colour bar under the shapes, the chart beside them, the notes above and the readout below.

    Parameters
    ----------
    picture : Picture
    elev, azim : float
        Camera angles (degrees); ``azim`` None turns each pane as the module docstring says.
    azims : dict, optional
        A fixed azimuth for some panes, by pane id.
    zoom : float, optional
        How far the shapes fill their panels (default 1.45 in a row, 1.8 in columns).
    figsize : (float, float), optional
        Default 4 wide per shape and chart, 4.2 high (columns: 3.2 per map and per row).
    """
    plt = require("matplotlib.pyplot", "a static figure")
    if picture.columns:
        return _columns_figure(plt, picture, elev, azim, azims or {}, zoom or 1.8, figsize)
    panes = picture.panes
    n = len(panes) + (picture.chart is not None)
    width, height = figsize or (4.0 * n, 4.2)
    lines = _wrapped(_text_lines(picture), width - 0.3, 8)
    line = 0.16  # inches per line of 8-point text
    # under the shapes: the bar, or room for the chart's axis label
    bar = 0.7 if picture.bar.scaled else 0.55
    heights = [height - 0.7, bar, *([line * len(lines)] if lines else [])]
    notes = 0.14 * len(picture.notes)
    fig = plt.figure(figsize=(width, sum(heights) + notes))
    grid = fig.add_gridspec(len(heights), n, height_ratios=heights, hspace=0.05, wspace=0.1)
    total = sum(heights) + notes
    fig.subplots_adjust(left=0.02, right=0.98, top=1 - (0.45 + notes) / total, bottom=0.02)
    axes = [fig.add_subplot(grid[0, i], projection="3d") for i in range(len(panes))]
    turns = azimuths(panes, [p.frame for p in panes], elev, azim)
    xys = [
        draw_pane(ax, pane, elev=elev, azim=(azims or {}).get(pane.id, a), zoom=zoom or 1.45)
        for ax, pane, a in zip(axes, panes, turns)
    ]
    if picture.lines and len(panes) >= 2 and len(xys[0]):
        join_points(fig, axes[0], xys[0], axes[1], xys[1])
    if picture.notes:  # over the shape panels, not across the chart's title
        share = len(panes) / n
        top = 1 - 0.05 / total
        fig.text(share / 2, top, "\n".join(picture.notes), ha="center", va="top", fontsize=8, color=THEME.note)
    if picture.chart is not None:  # its axis labels in the row under it
        draw_chart(fig.add_subplot(grid[0, n - 1]), picture.chart)
    if picture.bar.scaled:
        assert picture.bar.range is not None
        cax = fig.add_axes(_narrowed(grid[1, : len(panes)].get_position(fig), 0.7, 0.3).bounds)
        sm = plt.cm.ScalarMappable(cmap=picture.bar.cmap, norm=plt.Normalize(*picture.bar.range))
        fig.colorbar(sm, cax=cax, orientation="horizontal", label=plain(picture.bar.label))
    if lines:  # figure text in the last row (an axes there would read as one more plot)
        box = grid[-1, :].get_position(fig)
        for i, (text, colour) in enumerate(lines):
            y = box.y1 - i * box.height / len(lines)
            fig.text(box.x0, y, plain(text), fontsize=8, ha="left", va="top", color=colour)
    return fig


def _wrapped(lines, inches, fontsize):
    """Lines (text, colour) wrapped to a width in inches at a font size."""
    import textwrap

    width = max(20, int(inches * 72 / (0.55 * fontsize)))
    return [(part, colour) for text, colour in lines for part in textwrap.wrap(text, width) or [""]]


def _columns_figure(plt, picture, elev, azim, azims, zoom, figsize):
    """Side-by-side maps: a column per map (its source above its target, its notes, readout and
    legend under it), one bar for all under the columns."""
    columns = picture.columns
    ncols, rows = len(columns), max(len(c.panes) for c in columns)
    width = 3.2
    texts = [
        _wrapped(
            [(n, THEME.note) for n in c.notes]
            + [(t, "0.25") for t in c.readout]
            + [("■ " + t, hex_colour(rgb)) for t, rgb in c.legend],
            width,
            7,
        )
        for c in columns
    ]
    line = 0.13  # inches per line of 7-point text
    text_height = line * max(1, max(len(t) for t in texts))
    bar_height = 0.75 if picture.bar.scaled else 0.35
    heights = [width] * rows + [text_height, bar_height]
    fig = plt.figure(figsize=figsize or (width * ncols, sum(heights) + 0.5))
    grid = fig.add_gridspec(len(heights), ncols, height_ratios=heights, hspace=0.25, wspace=0.0)
    fig.subplots_adjust(left=0.02, right=0.98, top=0.93, bottom=0.02)
    by_id = {p.id: p for p in picture.panes}
    panes = [by_id[i] for c in columns for i in c.panes]
    turns = dict(zip([p.id for p in panes], azimuths(panes, [p.frame for p in panes], elev, azim)))
    for c, column in enumerate(columns):
        for r, pid in enumerate(column.panes):
            ax = fig.add_subplot(grid[r, c], projection="3d")
            draw_pane(ax, by_id[pid], elev=elev, azim=azims.get(pid, turns[pid]), zoom=zoom, fontsize=9)
        box = grid[rows, c].get_position(fig)
        for i, (text, colour) in enumerate(texts[c]):
            y = box.y1 - i * box.height * line / text_height
            fig.text((box.x0 + box.x1) / 2, y, plain(text), fontsize=7, ha="center", va="top", color=colour)
    box = grid[rows + 1, :].get_position(fig)
    if picture.bar.scaled:
        sm = plt.cm.ScalarMappable(cmap=picture.bar.cmap, norm=plt.Normalize(*picture.bar.range))
        bar = fig.add_axes(_narrowed(box, 0.6, 0.35).bounds)
        fig.colorbar(sm, cax=bar, orientation="horizontal", label=plain(picture.bar.label))
    else:
        fig.text((box.x0 + box.x1) / 2, (box.y0 + box.y1) / 2, plain(picture.bar.label), fontsize=9, ha="center")
    return fig


def _narrowed(box, width, height):
    """A box of ``width`` and ``height`` shares of ``box``, centred across it, at its top."""
    from matplotlib.transforms import Bbox

    w, h = box.width * width, box.height * height
    x0 = box.x0 + (box.width - w) / 2
    return Bbox.from_bounds(x0, box.y1 - h, w, h)
