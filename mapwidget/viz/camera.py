"""How a shape is seen: which way is up, the unit frame, and camera poses.

Every view (the pythreejs scenes, the offline HTML page, the static figures)
draws a shape in its *upright unit frame*: centred, scaled to radius 1 and
rotated so that the shape's up axis is +y. Mesh files come y-up (most
graphics data, FAUST, the Sumner–Popović meshes) or z-up (TOSCA, SHREC'19);
:func:`up_axis` tells which from the geometry, and every view takes ``up=`` to
override it.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

try:
    from scipy.spatial import QhullError
except ImportError:  # scipy < 1.11
    from scipy.spatial.qhull import QhullError

__all__ = [
    "UP_AXES",
    "VIEW",
    "FOV",
    "up_axis",
    "checked_up",
    "upright",
    "unit_frame",
    "camera_position",
    "look_at_quaternion",
]

#: Allowed values of ``up=``: an axis with its sign ("z" means "+z").
UP_AXES = ("+x", "-x", "+y", "-y", "+z", "-z")

#: Default viewing direction in the upright frame: front, a little right and above.
VIEW = (0.35, 0.28, 0.89)
FOV = 36.0

#: Thickness of the slab of lowest vertices taken as the ground contact, as a
#: fraction of the shape's extent along the candidate up axis.
CONTACT_SLAB = 0.03
#: Below this ratio of the two sides' contact areas the sign is decided by
#: where the surface area lies instead (legs and feet are thin, bodies high).
SIGN_MARGIN = 3.0

# rotations taking each up axis to +y (rows are the new x, y, z)
_TO_Y = {
    "+y": np.eye(3),
    "-y": np.diag([1.0, -1.0, -1.0]),
    "+z": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]),
    "-z": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]),
    "+x": np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
    "-x": np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
}


def checked_up(up) -> str:
    """``up`` as one of :data:`UP_AXES`, or a ValueError naming the allowed values."""
    text = str(up).strip().lower()
    if text in ("x", "y", "z"):
        text = "+" + text
    if text not in UP_AXES:
        raise ValueError(f"up must be one of {', '.join(UP_AXES)} (or None to detect it), got {up!r}")
    return text


def _contact(vertices, faces):
    """Per candidate up axis (±y, ±z): (ground contact area, area-centroid height).

    The contact is the convex hull of the lowest vertices (a slab of
    :data:`CONTACT_SLAB` of the extent), as a fraction of the bounding box's
    face: the feet of a standing shape span a wide polygon, the tip of a nose,
    tail or hand does not.
    """
    v = np.asarray(vertices, dtype=np.float64)
    lo, hi = v.min(0), v.max(0)
    ext = np.where(hi > lo, hi - lo, 1.0)
    tri = v[np.asarray(faces)]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    centroid = (tri.mean(1) * area[:, None]).sum(0) / max(area.sum(), 1e-300)
    out = {}
    for axis in (1, 2):
        others = [0, 3 - axis]
        for sign in (1.0, -1.0):
            h = sign * v[:, axis]
            low = v[h <= h.min() + CONTACT_SLAB * ext[axis]][:, others]
            try:
                hull = ConvexHull(low).volume / (ext[others[0]] * ext[others[1]]) if len(low) >= 3 else 0.0
            except QhullError:  # a collinear contact
                hull = 0.0
            height = sign * (centroid[axis] - 0.5 * (lo[axis] + hi[axis])) / ext[axis]
            out[("+" if sign > 0 else "-") + "xyz"[axis]] = (hull, height)
    return out


def up_axis(*shapes) -> str:
    """The up axis of one or more shapes drawn together, one of :data:`UP_AXES`.

    Files come y-up or z-up, so the choice is among ±y and ±z (pass ``up="x"``
    to a view for the rare x-up file). The axis is the one whose lowest
    vertices span the widest ground contact (the feet); its sign is the side
    with the wider contact, or, when the two sides are within a factor
    :data:`SIGN_MARGIN`, the side towards which the surface area lies. Shapes
    drawn together (a map's source and target) pool their evidence and share
    one answer, so that linked cameras agree.

    On the 66 meshes of the project's test data (TOSCA and SHREC'19-style
    z-up, Sumner–Popović, FAUST and camel y-up) this is right for 57, and for
    both shapes of all 56 real algorithm maps; it fails on some strongly posed
    animals (lying, rearing). Views take ``up=`` for those.

    Parameters
    ----------
    *shapes : Shape
    """
    if not shapes:
        raise ValueError("up_axis needs at least one shape")
    evidence = [_contact(s.vertices, s.faces) for s in shapes]

    def total(key, i):
        return sum(e[key][i] for e in evidence)

    axis = max("yz", key=lambda a: max(total("+" + a, 0), total("-" + a, 0)))
    plus, minus = total("+" + axis, 0), total("-" + axis, 0)
    if max(plus, minus) > SIGN_MARGIN * min(plus, minus):
        return ("+" if plus >= minus else "-") + axis
    return ("+" if total("+" + axis, 1) > 0 else "-") + axis


def upright(vertices, up="+y"):
    """Vertices rotated so that the ``up`` axis points along +y (float64)."""
    return np.asarray(vertices, dtype=np.float64) @ _TO_Y[checked_up(up)].T


def unit_frame(vertices, up="+y"):
    """Vertices upright (``up`` along +y), moved to their bounding-box centre and scaled to radius 1, float32."""
    v = upright(vertices, up)
    centre = 0.5 * (v.min(0) + v.max(0))
    radius = np.linalg.norm(v - centre, axis=1).max() or 1.0
    return ((v - centre) / radius).astype(np.float32)


def camera_position(direction=VIEW, fov=FOV, margin=1.08):
    """A camera position that frames the unit sphere (the shape's bounding radius)."""
    d = np.asarray(direction, dtype=np.float64)
    return (d / np.linalg.norm(d) * margin / np.sin(np.radians(fov) / 2)).tolist()


def look_at_quaternion(position, up=(0.0, 1.0, 0.0)):
    """three.js quaternion (x, y, z, w) of a camera at ``position`` looking at the origin.

    A three.js camera looks down its local -z axis; without this it would face
    -z until the orbit controls first move it, and show the shape off-centre.
    """
    z = np.asarray(position, dtype=np.float64)
    z = z / np.linalg.norm(z)
    x = np.cross(up, z)
    x = x / np.linalg.norm(x)
    y = np.cross(z, x)
    qx, qy, qz, qw = Rotation.from_matrix(np.column_stack([x, y, z])).as_quat()
    return (float(qx), float(qy), float(qz), float(qw))
