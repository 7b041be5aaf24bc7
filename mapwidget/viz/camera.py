"""How shapes are seen: which way is up, how a map lays its target beside its source, where cameras look.

Every view (3D scenes, HTML pages, figures, thumbnails) draws a shape in its
*upright unit frame*: its up along +y on screen, centred, radius 1. The rules:

1. **The source stands on its up setting**: ``up=`` of a call, the ``up``
   trait of an inspector, else :func:`mapwidget.config_context` or
   ``$MAPWIDGET_UP`` (the table in :mod:`mapwidget.axes`), else ``"auto"``.
   ``"auto"`` stands a shape on the side it rests on (:func:`auto_up`); where
   that evidence is weak the picture says "up guessed from the file's axes;
   set up=". A scan saved in an arbitrary pose stands as its file says.
2. **The target is laid on the source by the map**: the map's trimmed rigid
   fit (:func:`mapwidget.orientation.map_orientation`; a mirrored map's
   reflection removed along its mirror axis, and the picture says the map
   looks mirrored), then stood on a file axis: its own up where that reads
   clearly (:func:`auto_up`) and the map lays the source's up less than 90°
   from it (files are written upright; the rest of the tilt is the pose),
   else the axis nearest to where the map lays it, and the picture says so.
3. **A map too inconsistent to fit** leaves the target on its own ``auto``
   up, and the picture says so. **A half turn** (the fit turns the target more
   than :data:`mapwidget.orientation.TURN_LIMIT` in a frame both files share)
   is drawn as the map lays it, and the picture says what it swaps.
4. **Facing**: a static figure turns the source so that its strongest values
   face the viewer (:func:`facing_azimuth`); a target laid by the map turns with it.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..axes import UP_AXES, UP_CHOICES, checked_up, frame, turn
from ..config import up_setting
from ..geometry import vertex_normals
from ..orientation import MapOrientation, half_turn, map_orientation
from ..standing import auto_up

# fmt: off
__all__ = ["UP_AXES", "UP_CHOICES", "FOV", "VIEW", "DEFAULT_AZIM", "GUESSED", "checked_up", "frame", "upright",
           "unit_frame", "auto_up", "standing", "PairViews", "pair_views", "facing_azimuth",
           "camera_position", "look_at_quaternion"]
# fmt: on

#: Vertical field of view of every 3D view, degrees.
FOV = 36.0
#: Elevation and azimuth (degrees) of the default camera: above and to the right of the shape's
#: front (view +z), so that its front, one side and its top are all seen.
VIEW = (20.0, 25.0)
#: Weight of the default azimuth in :func:`facing_azimuth`: where no side shows the strong values
#: clearly better (a spot on top of a head), the usual front view stays.
FACING_PRIOR = 0.15

#: matplotlib's azimuth of the default view (its -90° looks at the front, view +z).
DEFAULT_AZIM = VIEW[1] - 90.0
#: What a picture says when :func:`auto_up`'s evidence is weak.
GUESSED = "up guessed from the file's axes; set up="


def upright(vertices, up="+y") -> np.ndarray:
    """Vertices in view coordinates: rotated so that ``up`` (an axis or a frame) points along +y."""
    return np.asarray(vertices, dtype=np.float64) @ frame(up).T


def unit_frame(vertices, up="+y") -> np.ndarray:
    """Vertices in view coordinates, moved to their bounding-box centre and scaled to radius 1, float32."""
    v = upright(vertices, up)
    centre = 0.5 * (v.min(0) + v.max(0))
    radius = np.linalg.norm(v - centre, axis=1).max() or 1.0
    return ((v - centre) / radius).astype(np.float32)


class PairViews(tuple):
    """``(R_source, R_target)``: rotations from each shape's coordinates to view coordinates.

    Attributes: ``up``, the anchor's decided up (an axis or a frame: pass it as
    ``up=`` to frame more shapes beside the same anchor); ``turned``, True when
    the map laid the other shape; ``orientation``, the map's
    :class:`~mapwidget.orientation.MapOrientation` (None without a map); ``notes``,
    what a picture says about the frames (:attr:`note` joins them).
    """

    up: str | np.ndarray
    turned: bool
    orientation: MapOrientation | None
    notes: tuple[str, ...]

    def __new__(cls, source_frame, target_frame, *, up="+y", turned=False, orientation=None, notes=()):
        views = super().__new__(cls, (np.asarray(source_frame), np.asarray(target_frame)))
        views.up, views.turned, views.orientation, views.notes = up, bool(turned), orientation, tuple(notes)
        return views

    @property
    def note(self) -> str:
        return "; ".join(self.notes)

    @property
    def mirrored(self) -> bool:
        return self.orientation is not None and self.orientation.mirrored


def standing(shape, up=None) -> tuple[str | np.ndarray, list[str]]:
    """``(up, notes)``: a shape's decided up (an axis or a frame; ``frame(up)`` draws it) for an up
    setting (default the configured one), and the note a guess needs."""
    chosen = up_setting(up)
    if isinstance(chosen, str) and chosen == "auto":
        axis, weak = auto_up(shape)
        return axis, [GUESSED] if weak else []
    return chosen, []


def pair_views(source, target, t=None, *, up=None, anchor="source", orientation=None) -> PairViews:
    """View frames of two shapes a map joins (the rules in :mod:`mapwidget.viz.camera`).

    Parameters
    ----------
    source, target : Shape
    t : (n_source,) int array, optional
        The map source → target; without one each shape stands on its own up.
    up : str, (3,) or (3, 3) array, optional
        The anchor's up (:mod:`mapwidget.axes`); default the configured one.
    anchor : {"source", "target"}
        Which shape stands on ``up`` (a collection's target is the reference its sources turn to).
    orientation : MapOrientation, optional
        The map's, when the caller has it (:func:`mapwidget.orientation.map_orientation`).

    Returns
    -------
    PairViews
    """
    if anchor not in ("source", "target"):
        raise ValueError(f"anchor must be 'source' or 'target', got {anchor!r}")
    first, second = (source, target) if anchor == "source" else (target, source)
    first_up, notes = standing(first, up)
    anchored = frame(first_up)
    if t is None:
        views = (anchored, frame(auto_up(second)[0]))
        return PairViews(*(views if anchor == "source" else views[::-1]), up=first_up, notes=notes)
    fit = map_orientation(source, target, t) if orientation is None else orientation  # checks the map
    notes.append(fit.describe())
    own, weak = auto_up(second)
    name = "target" if anchor == "source" else "source"
    # a half turn is claimed only in a frame the files share: the anchor's up (given or auto) is the other's
    shared = first_up if isinstance(first_up, str) and first_up == own else None
    turned = fit.describe_turn(half_turn(fit.rotation, shared) if fit.aligned else "")
    notes.append(turned)
    if not fit.aligned:
        notes.append(f"map too inconsistent to align: {name} on its own up")
        other = frame(own)
    else:
        R = fit.rotation if anchor == "source" else fit.rotation.T  # the second shape's coordinates to the anchor's
        up_anchor = anchored[1]  # row 1 of a frame: the shape's direction shown as screen up
        laid, i = R.T @ up_anchor, int(np.argmax(np.abs(R.T @ up_anchor)))  # where the fit lays it, nearest axis
        axis = own if not weak and frame(own)[1] @ laid > 0 else ("+" if laid[i] > 0 else "-") + "xyz"[i]
        other = anchored @ turn(R @ frame(axis)[1], up_anchor) @ R  # that axis up, the fit's heading kept
        if not weak and own != axis and not turned:  # its own up reads clearly otherwise: a pose or a misread
            notes.append(f"{name} as the map lays it, {90 if own[1] != axis[1] else 180}° from its own up ({own})")
    views = (anchored, other) if anchor == "source" else (other, anchored)
    return PairViews(*views, up=first_up, turned=fit.aligned, orientation=fit, notes=[n for n in notes if n])


def facing_azimuth(points, values, faces=None, default=DEFAULT_AZIM) -> float:
    """Azimuth (degrees, matplotlib's; ``points`` in plot coordinates, z up) from which the strongest
    ``values`` are best seen: of 24 azimuths, the one whose camera faces the most value squared (of
    ``|values|`` for a signed function, else of the values above their minimum) times the cosine of
    the normals, with a preference :data:`FACING_PRIOR` for ``default`` where no side wins clearly."""
    if values is None or faces is None:
        return default
    x = np.asarray(values, dtype=np.float64)
    x = np.abs(x) if x.min() < 0 < x.max() else x - x.min()
    if not np.isfinite(x).all() or x.max() <= 0:
        return default
    azims = default + np.arange(0.0, 360.0, 15.0)
    a, e = np.radians(azims), np.radians(VIEW[0])
    view = np.stack([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.full_like(a, np.sin(e))], axis=1)
    seen = ((x / x.max()) ** 2) @ np.clip(vertex_normals(points, faces) @ view.T, 0.0, None)
    return float(azims[int(np.argmax(seen * (1.0 + FACING_PRIOR * np.cos(a - np.radians(default)))))] % 360.0)


def camera_position(direction=None, fov=FOV, margin=1.08) -> list[float]:
    """A camera position (view coordinates) that frames the unit sphere with ``margin`` room, from
    ``direction`` (default the :data:`VIEW` direction). The HTML viewer keeps its distance."""
    if direction is None:
        e, a = np.radians(VIEW)
        direction = (np.cos(e) * np.sin(a), np.sin(e), np.cos(e) * np.cos(a))
    d = np.asarray(direction, dtype=np.float64)
    return (d / np.linalg.norm(d) * margin / np.sin(np.radians(fov) / 2)).tolist()


def look_at_quaternion(position, up=(0.0, 1.0, 0.0)) -> tuple[float, float, float, float]:
    """three.js quaternion (x, y, z, w) of a camera at ``position`` looking at the origin (a three.js
    camera looks down its -z: without this it would show the shape off-centre until first moved)."""
    z = np.asarray(position, dtype=np.float64)
    z = z / np.linalg.norm(z)
    x = np.cross(up, z)
    x = x / np.linalg.norm(x)
    y = np.cross(z, x)
    qx, qy, qz, qw = Rotation.from_matrix(np.column_stack([x, y, z])).as_quat()
    return (float(qx), float(qy), float(qz), float(qw))
