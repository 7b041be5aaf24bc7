"""Which way a shape stands by itself: the file axis it rests on, read from its geometry.

Mesh files are written y-up or z-up, so :func:`auto_up` reads ±y and ±z: the
axis whose lowest slab of vertices spans the widest ground (the soles of feet,
not the ankles), on the side with the wider contact. It is the ``"auto"`` of
the up setting (:mod:`mapwidget.axes`), which every picture stands a shape on
(:mod:`mapwidget.viz.camera`), and the evidence :mod:`mapwidget.orientation`
needs to tell whether two files share a frame (both stand on the same axis),
before it calls a large turn of a map a half turn.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull

from .geometry import face_areas

try:
    from scipy.spatial import QhullError
except ImportError:  # scipy < 1.11
    from scipy.spatial.qhull import QhullError

__all__ = ["auto_up", "CONTACT_SLAB", "SIGN_MARGIN", "HEIGHT_MARGIN", "AXIS_MARGIN"]

#: Thickness of the slab of lowest vertices taken as a side's ground contact, as a share of the
#: shape's extent: the soles of feet, not the ankles.
CONTACT_SLAB = 0.03
#: How many times the ground of the opposite side a side needs for its contact to decide up from
#: down (:func:`auto_up`): spread feet against a head, a hand or the top of a back.
SIGN_MARGIN = 3.0
#: How far (a share of the extent along the axis) the centre of area must lie from the middle to say
#: which side is up where the contacts do not (a body's area sits high above thin legs). On the 57
#: shared meshes it halves the notes on shapes whose up is right (14 to 7) and leaves as many wrong
#: ups with a note as before (5 of 8).
HEIGHT_MARGIN = 0.05
#: How many times the other axis' ground the chosen axis needs for :func:`auto_up` to call it
#: without a note: a shape that rests nearly as well on its flank may be lying.
AXIS_MARGIN = 1.5


def _contact(shape) -> dict[str, tuple[float, float]]:
    """Per up candidate (±y, ±z): ``(contact, height)``, the convex hull of the lowest :data:`CONTACT_SLAB`
    as a share of the bounding box's face, and the area centroid's offset from the box centre, in extents."""
    v, faces = shape.vertices, shape.faces
    lo, hi = v.min(0), v.max(0)
    extent = np.where(hi > lo, hi - lo, 1.0)
    area = face_areas(v, faces)
    centroid = (v[faces].mean(1) * area[:, None]).sum(0) / max(area.sum(), 1e-300)
    out = {}
    for axis in (1, 2):
        floor = [0, 3 - axis]
        for sign in (1.0, -1.0):
            h = sign * v[:, axis]
            low = v[h <= h.min() + CONTACT_SLAB * extent[axis]][:, floor]
            try:
                hull = ConvexHull(low).volume / (extent[floor[0]] * extent[floor[1]]) if len(low) >= 3 else 0.0
            except QhullError:  # a collinear contact
                hull = 0.0
            height = sign * (centroid[axis] - 0.5 * (lo[axis] + hi[axis])) / extent[axis]
            out[("+" if sign > 0 else "-") + "xyz"[axis]] = (hull, height)
    return out


def auto_up(shape) -> tuple[str, bool]:
    """``(axis, weak)``: the file axis a shape stands on by itself, and whether that is a guess.

    Mesh files are written y-up or z-up, so the axis is ±y or ±z: the one whose
    lowest slab spans the widest ground (the feet), on the side with the
    wider contact, or, when the two sides are within :data:`SIGN_MARGIN` of
    each other, the side towards which the surface area lies (legs are thin,
    bodies high). ``weak`` is True when the sign came from the area, or the
    other axis' ground is within :data:`AXIS_MARGIN` of the chosen one's.

    ``weak`` (the up is a guess, and pictures say so) where neither evidence
    decides the sign: the two sides' contacts within :data:`SIGN_MARGIN` of
    each other *and* the centre of area less than :data:`HEIGHT_MARGIN` of the
    extent from the middle; or where the other axis rests nearly as wide
    (within :data:`AXIS_MARGIN`): a shape that may be lying on its side.
    """
    evidence = _contact(shape)
    widest = {a: max(evidence["+" + a][0], evidence["-" + a][0]) for a in "yz"}
    axis = max("yz", key=lambda a: widest[a])
    plus, minus = evidence["+" + axis][0], evidence["-" + axis][0]
    by_contact = max(plus, minus) > SIGN_MARGIN * min(plus, minus)
    height = evidence["+" + axis][1]
    positive = plus >= minus if by_contact else height > 0
    by_height = abs(height) >= HEIGHT_MARGIN
    weak = not (by_contact or by_height) or max(widest.values()) <= AXIS_MARGIN * min(widest.values())
    return ("+" if positive else "-") + axis, bool(weak)
