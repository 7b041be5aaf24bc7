"""How a map orients the shapes it joins: its handedness and its rigid fit.

Two questions about a map ``T: M → N`` that need no eigenbasis, and that the
diagnosis, the evaluation's ranking and every picture answer the same way:

*Does it mirror the shape?* The share of source triangles whose image winds
against the target's surface normals (:func:`triangle_orientation`). Every
shape's faces are wound outward where it is made (:class:`mapwidget.Shape`), so
the share does not depend on a file's winding convention; where an open
surface's outside cannot be read, a map is called mirrored only where a
reflection also lays its points better than any rotation (:func:`winding_decides`). A map
that sends left to right reverses almost every triangle (0.75–0.97 on the
mirrored TOSCA truths, ``.sym.vts``); real algorithm maps and true maps stay
far below. The verdict (:func:`orientation_verdict`) has a margin,
:data:`ORIENTATION_BAND`: at most 35 % reversed is "kept", more than 65 %
"mirrored", between "unclear". A swap of front/back *and* left/right is a
half turn, which keeps orientation: this cannot see it.

*How does the target lie against the source?* The orthogonal transform that
best lays the map's point pairs on each other, trimmed so that a wrong part of
the map does not turn the whole shape (:func:`rigid_fit`). For a mirrored map
the best fit is a reflection: a picture removes it along its own mirror axis
(the direction it reverses), so that the target faces the way the source
faces and the mirror shows as left swapped with right (:func:`map_orientation`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .axes import frame
from .formats import ShapeLike, as_pair
from .geometry import vertex_normals
from .shape import Shape
from .standing import auto_up

__all__ = [
    "ORIENTATION_BAND",
    "FLIP_LEVEL",
    "VERDICTS",
    "FIT_KEEP",
    "FIT_LIMIT",
    "TURN_LIMIT",
    "half_turn",
    "rotation_angle",
    "triangle_orientation",
    "orientation_verdict",
    "winding_decides",
    "rigid_fit",
    "MapOrientation",
    "map_orientation",
    "orientation_of",
]

#: The orientation verdict: a reversed fraction up to the first value is "kept", above
#: the second "mirrored", between "unclear": a map that reverses half its triangles is
#: neither.
ORIENTATION_BAND = (0.35, 0.65)
#: ``flipped`` is ``orientation > FLIP_LEVEL``: the verdict "mirrored".
FLIP_LEVEL = ORIENTATION_BAND[1]
#: What each orientation verdict says, in reports.
VERDICTS = {
    "kept": "orientation kept",
    "unclear": "orientation UNCLEAR (between kept and mirrored)",
    "mirrored": "FLIPPED (mirrors the shape)",
}
#: Share of the point pairs the rigid fit keeps (the best ones) in each round: a map that is
#: wrong on less than half the shape does not turn it.
FIT_KEEP = 0.5
#: Largest RMS distance of the kept pairs after the fit (shapes scaled to unit RMS radius) at
#: which a map is still laid on its source: uniformly random indices fit no better than 0.6.
FIT_LIMIT = 0.5
#: A fit that turns the target more than this many degrees against the frame both files share
#: swaps front with back, or head with feet: a half turn. On the shared data the half-turn maps turn
#: it 131–180°, every other map at most 31° (one scrambled map, fit error 0.50, 97°): the limit is
#: between, nearer the half turns, and a setting because other data may sit between.
TURN_LIMIT = 120.0
#: Rounds of trimming (each keeps :data:`FIT_KEEP` of the pairs nearest the last fit).
_ROUNDS = 3
#: Point pairs the fit uses at most (every m-th source vertex).
_SAMPLES = 4000


def triangle_orientation(source: ShapeLike, target: ShapeLike, t: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Which source triangles the map reverses.

    The image of triangle (a, b, c) is the triangle (T(a), T(b), T(c)) in the
    target's coordinates; it is reversed when its normal points against the
    target's vertex normals at its corners.

    Returns
    -------
    reversed : (n_faces,) bool ndarray
    valid : (n_faces,) bool ndarray
        False where the image is degenerate (two corners on one vertex).
    """
    return _triangle_orientation(*as_pair(source, target, t))


def _triangle_orientation(source: Shape, target: Shape, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    image = t[source.faces]
    v = target.vertices
    normal = np.cross(v[image[:, 1]] - v[image[:, 0]], v[image[:, 2]] - v[image[:, 0]])
    surface = vertex_normals(target.vertices, target.faces)[image].sum(axis=1)
    valid = np.linalg.norm(normal, axis=1) > 0
    return valid & (np.einsum("ij,ij->i", normal, surface) < 0), valid


def winding_decides(source: Shape, target: Shape) -> bool:
    """Whether the triangles' winding says a map's handedness: both shapes' normals point outward
    as far as their surfaces tell (:attr:`mapwidget.Shape.outside_known`)."""
    return bool(source.outside_known and target.outside_known)


def reversed_fraction(source: Shape, target: Shape, t: np.ndarray) -> float:
    """The share of source triangles (with a non-degenerate image) that the map reverses."""
    reversed_, valid = _triangle_orientation(source, target, t)
    return float(reversed_.sum() / max(valid.sum(), 1))


def orientation_verdict(reversed_fraction: float) -> str:
    """ "kept", "unclear" or "mirrored" for a fraction of reversed triangles (:data:`ORIENTATION_BAND`)."""
    low, high = ORIENTATION_BAND
    if reversed_fraction > high:
        return "mirrored"
    return "kept" if reversed_fraction <= low else "unclear"


def _normalised(points: np.ndarray) -> np.ndarray:
    centred = points - points.mean(axis=0)
    return centred / max(float(np.sqrt((centred**2).sum(axis=1).mean())), 1e-300)


def rigid_fit(points: ArrayLike, partners: ArrayLike, *, reflect: bool = False) -> tuple[np.ndarray, float]:
    """The orthogonal Q that best takes ``partners`` onto ``points``: ``points ≈ partners @ Q.T``.

    Both sets are centred and scaled to unit RMS radius first (shapes of
    different size and position compare), and each of three rounds keeps the
    :data:`FIT_KEEP` share of pairs that fit best, so a wrong part of a map
    does not turn the whole shape.

    Parameters
    ----------
    points, partners : (n, 3) array_like
        Corresponding points (row i of one with row i of the other).
    reflect : bool
        False: Q is a rotation (determinant 1). True: Q is a reflection
        (determinant -1), the fit of a mirrored map.

    Returns
    -------
    Q : (3, 3) ndarray
    rms : float
        RMS distance of the kept pairs after the fit, in units of the RMS radius.
    """
    X, Y = _normalised(np.asarray(points, dtype=np.float64)), _normalised(np.asarray(partners, dtype=np.float64))
    kept = np.ones(X.shape[0], dtype=bool)
    Q = np.eye(3)
    gap = np.zeros(X.shape[0])
    for _ in range(_ROUNDS):
        # centred and scaled on the kept pairs: the wrong ones move no centre, no size either
        cx, cy = X[kept].mean(axis=0), Y[kept].mean(axis=0)
        size = np.sqrt(((X[kept] - cx) ** 2).sum() / max(((Y[kept] - cy) ** 2).sum(), 1e-300))
        U, _, Vt = np.linalg.svd((Y[kept] - cy).T @ (X[kept] - cx))
        sign = np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0
        Q = Vt.T @ np.diag([1.0, 1.0, -sign if reflect else sign]) @ U.T
        gap = np.linalg.norm(X - cx - size * (Y - cy) @ Q.T, axis=1)
        kept = gap <= np.quantile(gap, FIT_KEEP)
    return Q, float(np.sqrt((gap[kept] ** 2).mean()))


def rotation_angle(R: np.ndarray) -> float:
    """The angle of a rotation, in degrees (0..180)."""
    return float(np.degrees(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))))


def _rotation_axis(R: np.ndarray) -> np.ndarray:
    """The unit axis of a rotation (its eigenvector of eigenvalue 1)."""
    values, vectors = np.linalg.eig(R)
    axis = np.real(vectors[:, int(np.argmin(np.abs(values - 1)))])
    return axis / np.linalg.norm(axis)


def half_turn(R: np.ndarray, up: str | None, limit: float = TURN_LIMIT) -> str:
    """What a fit that turns a shape by more than ``limit`` degrees swaps, in the frame whose up axis
    is ``up`` (an axis name): "front and back" (a turn about up), "head and feet" (about a horizontal
    axis); "" under the limit, or where the frame is not shared (``up`` None)."""
    if up is None or rotation_angle(R) <= limit:
        return ""
    about_up = abs(float(_rotation_axis(R) @ frame(up)[1])) >= np.cos(np.radians(45.0))
    return "front and back" if about_up else "head and feet"


def mirror_axis(Q: np.ndarray) -> np.ndarray:
    """The unit direction a reflection Q reverses (its eigenvector of eigenvalue -1)."""
    values, vectors = np.linalg.eig(Q)
    axis = np.real(vectors[:, int(np.argmin(np.abs(values + 1)))])
    return axis / np.linalg.norm(axis)


@dataclass(frozen=True)
class MapOrientation:
    """How a map orients its shapes (see :mod:`mapwidget.orientation`).

    Attributes
    ----------
    reversed_fraction : float
        Share of source triangles whose image is reversed.
    verdict : {"kept", "unclear", "mirrored"}
        :func:`orientation_verdict` of it.
    mirrored : bool
        The verdict is "mirrored", or "unclear" and a reflection fits the
        map's point pairs better than any rotation (and within :data:`FIT_LIMIT`).
    rotation : (3, 3) ndarray
        The rotation that lays the target on the source
        (``source ≈ target @ rotation.T``, up to position and size): the
        trimmed fit, with its reflection removed along :attr:`mirror_axis`
        when :attr:`mirrored`.
    fit_error : float
        RMS distance of the fit's kept pairs (unit RMS radius).
    aligned : bool
        ``fit_error <= FIT_LIMIT``: the map is consistent enough to lay the target on the source.
    mirror_axis : (3,) ndarray or None
        In the target's coordinates, the direction the map reverses (when mirrored).
    turn : float
        The angle (degrees) by which :attr:`rotation` turns the target.
    up : str or None
        The file axis both shapes stand on (:func:`mapwidget.standing.auto_up`), when they
        share it: the frame :attr:`turned` is judged in; None where the files' frames differ.
    swapped : str
        What a half turn swaps ("front and back", "head and feet"; :func:`half_turn`), or "".
    """

    reversed_fraction: float
    verdict: str
    mirrored: bool
    rotation: np.ndarray
    fit_error: float
    aligned: bool
    mirror_axis: np.ndarray | None = None
    turn: float = 0.0
    up: str | None = None
    swapped: str = ""

    @property
    def turned(self) -> bool:
        """The map is consistent enough to lay the target, and lays it turned by more than
        :data:`TURN_LIMIT` in the frame both files share: a half turn."""
        return bool(self.swapped)

    def describe_turn(self, swapped: str | None = None) -> str:
        """One line for a picture when the map is a half turn ("" otherwise); ``swapped``: what the
        frames a picture stands the shapes in say it swaps (default :attr:`swapped`)."""
        swapped = self.swapped if swapped is None else swapped
        if not swapped:
            return ""
        return f"map looks turned: {swapped} swapped (its fit turns the target {self.turn:.0f}°)"

    def describe(self) -> str:
        """One line for a picture when the map is mirrored ("" otherwise)."""
        share = f"{100 * self.reversed_fraction:.0f} % of its triangles are reversed"
        if not self.mirrored:
            return ""
        if self.verdict == "mirrored":
            return f"map looks mirrored: {share}"
        return f"map may be mirrored: {share} and a reflection fits it better than a rotation"


def map_orientation(source: ShapeLike, target: ShapeLike, t: ArrayLike) -> MapOrientation:
    """The handedness and the rigid fit of a map source → target (see :class:`MapOrientation`)."""
    return orientation_of(*as_pair(source, target, t))


def orientation_of(source: Shape, target: Shape, t: np.ndarray) -> MapOrientation:
    """:func:`map_orientation` of a map already checked (a :class:`mapwidget.Correspondence`'s)."""
    share = reversed_fraction(source, target, t)
    verdict = orientation_verdict(share)
    rows = np.arange(0, source.n_vertices, max(1, source.n_vertices // _SAMPLES))
    points, partners = source.vertices[rows], target.vertices[t[rows]]
    rotation, error = rigid_fit(points, partners)
    mirrored, axis = verdict == "mirrored", None
    if verdict != "kept":
        reflection, reflected_error = rigid_fit(points, partners, reflect=True)
        reflects = reflected_error < min(error, FIT_LIMIT)
        if verdict == "mirrored" and not winding_decides(source, target) and not reflects:
            # an open surface's winding may face in or out: it alone calls no map mirrored
            verdict, mirrored = "unclear", False
        # an unclear map is mirrored when a reflection lays its pairs better, and lays them at all
        mirrored = mirrored or reflects
        if mirrored:
            axis = mirror_axis(reflection)
            rotation, error = reflection @ (np.eye(3) - 2 * np.outer(axis, axis)), reflected_error
    aligned = error <= FIT_LIMIT
    # a half turn is judged only in a frame both files share (both stand on one file axis)
    up_source, up_target = auto_up(source)[0], auto_up(target)[0]
    up = up_source if up_source == up_target else None
    swapped = half_turn(rotation, up) if aligned else ""
    return MapOrientation(
        share, verdict, mirrored, rotation, error, aligned, axis, rotation_angle(rotation), up, swapped
    )
