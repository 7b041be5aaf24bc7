"""How a shape is seen: which way is up, the unit frame, and camera poses.

Every view (the pythreejs scenes, the offline HTML page, the static figures)
draws a shape in its *upright unit frame*: centred, scaled to radius 1 and
rotated so that the shape's up axis is +y. Mesh files come y-up (most
graphics data, FAUST, the Sumner–Popović meshes) or z-up (TOSCA, SHREC'19);
:func:`up_axis` tells which from the geometry, and every view takes ``up=`` to
override it. A mesh turned off its file axes (:func:`along_axes`) is stood up
by the other shape of its pair, through the map (:func:`pair_views`).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation

from ..geometry import face_areas

try:
    from scipy.spatial import QhullError
except ImportError:  # scipy < 1.11
    from scipy.spatial.qhull import QhullError

__all__ = [
    "UP_AXES",
    "frame",
    "pair_views",
    "PairViews",
    "rigid_fit",
    "FIT_LIMIT",
    "along_axes",
    "axis_alignment",
    "ALONG_AXES",
    "ALONG_AXES_DECISIVE",
    "WIDE_CONTACT",
    "FLOOR_CONE",
    "DISAGREE_DECISIVE",
    "VIEW",
    "visible",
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


def checked_up(up) -> str | np.ndarray:
    """``up`` as one of :data:`UP_AXES`, or as a view frame; else a ValueError naming what is allowed.

    ``up`` is an axis name, a direction (3 numbers: the shape's up in its own
    coordinates, for a mesh whose file is turned off its axes), or a view frame
    (a 3×3 rotation, as :attr:`PairViews.up` may be). A direction gives the
    smallest rotation that takes it to +y.
    """
    if not isinstance(up, str) and np.ndim(up) in (1, 2):
        try:
            value = np.asarray(up, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"up as a direction must be 3 numbers, got {up!r}") from None
        if value.shape == (3,):
            norm = float(np.linalg.norm(value))
            if not np.isfinite(norm) or norm == 0:
                raise ValueError(f"up as a direction must be 3 finite numbers, not all zero, got {up!r}")
            return _turn(value / norm, np.array([0.0, 1.0, 0.0]))
        if value.ndim == 2:
            return _checked_frame(value)
        raise ValueError(f"up as a direction must be 3 numbers, got shape {value.shape}")
    text = str(up).strip().lower()
    if text in ("x", "y", "z"):
        text = "+" + text
    if text not in UP_AXES:
        raise ValueError(
            f"up must be one of {', '.join(UP_AXES)}, a direction (3 numbers) or a 3x3 view frame "
            f"(or None to detect it), got {up!r}"
        )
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
    area = face_areas(v, faces)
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


def _contact_along(vertices, direction, *, of_box=False) -> float:
    """Ground contact if ``direction`` were up: the area of the convex hull of the
    lowest :data:`CONTACT_SLAB` of vertices, projected on the floor, for the shape
    scaled to unit RMS radius (comparable between directions of one shape).

    ``of_box=True``: as a fraction of the shape's own box on that floor (the
    rectangle along the principal axes of its projection), as :func:`_contact`
    measures it along file axes, but for any direction.
    """
    v = _normalised(np.asarray(vertices, dtype=np.float64))
    u = np.asarray(direction, dtype=np.float64)
    u = u / np.linalg.norm(u)
    h = v @ u
    low = h <= h.min() + CONTACT_SLAB * (h.max() - h.min())
    a = np.cross(u, [1.0, 0.0, 0.0] if abs(u[0]) < 0.9 else [0.0, 1.0, 0.0])
    a /= np.linalg.norm(a)
    plane = np.column_stack([v @ a, v @ np.cross(u, a)])
    try:
        area = float(ConvexHull(plane[low]).volume) if low.sum() >= 3 else 0.0
    except QhullError:  # a collinear contact
        area = 0.0
    if not of_box:
        return area
    centred = plane - plane.mean(axis=0)
    spread = centred @ np.linalg.eigh(centred.T @ centred)[1]
    return area / max(float(np.prod(np.ptp(spread, axis=0))), 1e-300)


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
    evidence: dict = {}
    for shape in shapes:
        for key, (hull, height) in _contact(shape.vertices, shape.faces).items():
            got = evidence.get(key, (0.0, 0.0))
            evidence[key] = (got[0] + hull, got[1] + height)
    return _decide(evidence)


def _widest(evidence, axis) -> float:
    """The widest ground contact along ``axis`` ("y" or "z"), either sign."""
    return max(evidence["+" + axis][0], evidence["-" + axis][0])


def _decisive(evidence) -> bool:
    """True when one axis' ground contact is :data:`DECISIVE` times the other's (see :func:`pair_views`)."""
    y, z = _widest(evidence, "y"), _widest(evidence, "z")
    return max(y, z) >= DECISIVE * min(y, z)


def _decide(evidence) -> str:
    """The up axis from contact evidence {axis: (contact, height)} (see :func:`up_axis`)."""
    axis = max("yz", key=lambda a: _widest(evidence, a))
    plus, minus = evidence["+" + axis][0], evidence["-" + axis][0]
    if max(plus, minus) > SIGN_MARGIN * min(plus, minus):
        return ("+" if plus >= minus else "-") + axis
    return ("+" if evidence["+" + axis][1] > 0 else "-") + axis


def _checked_frame(R) -> np.ndarray:
    R = np.asarray(R, dtype=np.float64)
    if R.shape != (3, 3) or not np.allclose(R @ R.T, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0:
        raise ValueError(f"a view frame must be a 3x3 rotation (orthonormal, determinant 1), got shape {R.shape}")
    return R


def frame(up="+y") -> np.ndarray:
    """The 3×3 rotation from a shape's coordinates to view coordinates (+y up on screen).

    ``up`` is an axis of :data:`UP_AXES` (the rotation that takes it to +y), a
    direction (see :func:`checked_up`) or already such a rotation (a 3×3 array,
    as :func:`pair_views` gives).
    """
    checked = checked_up(up)
    return checked if isinstance(checked, np.ndarray) else _TO_Y[checked]


def upright(vertices, up="+y"):
    """Vertices in view coordinates: rotated so that the ``up`` axis points along +y (float64).

    ``up`` is an axis name or a view frame (see :func:`frame`).
    """
    return np.asarray(vertices, dtype=np.float64) @ frame(up).T


#: Fraction of a map's point pairs the rigid fit of :func:`pair_views` keeps (the best ones).
FIT_KEEP = 0.5
#: Rounds of the trimmed fit.
FIT_ROUNDS = 3
#: Largest RMS distance of the kept pairs after the fit, for shapes scaled to unit RMS radius,
#: at which the second shape is still turned by the map (see :func:`pair_views`). A map
#: of random indices between two of the project's meshes fits no better than 0.6.
FIT_LIMIT = 0.5
#: The second shape keeps its own up axis when the fit puts that axis within this
#: cosine of the anchor's up (78°): files are written upright, and what the fit adds
#: beyond that is the pose (a sitting cat's body is tilted against a standing one's).
AGREE = 0.2
#: How much ground the second shape's own up axis must stand it on, against the
#: fit's up, to keep it when the fit does not lay it on the anchor's up (1.5 lost
#: two TOSCA maps in their own files and won 1 of 111 randomly turned targets).
CONTACT_GAIN = 1.0
#: An axis of the second shape counts as evidence for the anchor's axis the fit
#: lays it on when the two are within this cosine (26°): a larger tilt is pose, not a file
#: axis (a sitting cat leans 64° against a standing one).
MATCH = 0.9
#: A shape's own ground-contact evidence decides its up alone (not pooled with the
#: other shape's, not overruled by the fit) when its widest contact along one axis
#: (±y or ±z) is at least this many times its widest along the other: it plainly
#: stands that way, whatever pose the other shape is in (a cat rearing on its hind
#: legs beside a standing one). On the project's 117 good real maps the ratio is at
#: most 3.0 wherever the other shape's evidence was needed (camels, lions lying low)
#: and at least 5.0 for the standing and rearing Sumner animals.
DECISIVE = 4.0
#: A decisive anchor's up (:data:`DECISIVE`) and the other shape's, laid on it by the
#: fit, are said to disagree below this cosine (90°); an anchor that is not decisive,
#: below :data:`AGREE` (78°). Either way the frames stay; only the note changes.
DISAGREE_DECISIVE = 0.0
#: Point pairs the fit uses at most (every m-th source vertex).
FIT_SAMPLES = 4000
#: A mesh counts as written along its file axes when one of its principal axes
#: (of its surface area) lies within 11.5° of a file axis (cosine ≥ this): a body
#: drawn upright in its file keeps its own axes along the file's, as a bilaterally
#: symmetric one keeps the normal of its plane of symmetry.
ALONG_AXES = 0.98
#: ... or within 18° (cosine ≥ this) when its ground contact along the file axes is
#: decisive (:data:`DECISIVE`) and wide (:data:`WIDE_CONTACT`): the two TOSCA gorillas
#: lean on their knuckles, 14° and 17° off. On the project's 51 real meshes all 51
#: pass; of 306 copies turned by random rotations 20.6 % pass by chance (63; with the
#: first clause alone 61, with a decisive contact of any width 75), and their up is then
#: read along file axes as before (a picture can then be wrong without saying so).
ALONG_AXES_DECISIVE = 0.95
#: Widest ground contact, as a fraction of the box face (:func:`_contact`), that counts as a
#: stance for :data:`ALONG_AXES_DECISIVE`: feet spread on a floor (the gorillas' 0.29 and
#: 0.53), not the lowest tip of a turned shape (12 of the 14 turned copies that passed
#: the clause without it had at most 0.14).
WIDE_CONTACT = 0.15
#: Cone (cosine, 37°) about an up carried from the other shape in which the
#: anchor's own floor (a face of its convex hull) may stand it instead: the
#: carried up leans by the two shapes' difference in pose.
FLOOR_CONE = 0.8


def _normalised(points):
    centred = points - points.mean(axis=0)
    return centred / max(float(np.sqrt((centred**2).sum(axis=1).mean())), 1e-300)


def rigid_fit(points, partners, *, keep=FIT_KEEP, rounds=FIT_ROUNDS):
    """The rotation R that best takes ``partners`` onto ``points``: ``points ≈ partners @ R.T``.

    Both sets are centred and scaled to unit RMS radius first (shapes of
    different size and position compare), only rotations are fitted (no
    reflection: a mirrored map is not made to look right), and each of
    ``rounds`` rounds keeps the ``keep`` fraction of pairs that fit best, so a
    wrong part of a map does not turn the whole shape.

    Parameters
    ----------
    points, partners : (n, 3) array
        Corresponding points (row i of one with row i of the other).

    Returns
    -------
    R : (3, 3) ndarray
    rms : float
        RMS distance of the kept pairs after the fit, in units of the RMS radius.
    """
    X, Y = _normalised(np.asarray(points, dtype=np.float64)), _normalised(np.asarray(partners, dtype=np.float64))
    kept = np.ones(X.shape[0], dtype=bool)
    R = np.eye(3)
    for _ in range(rounds):
        # centred and scaled on the kept pairs: the wrong ones move no centre, no size either
        cx, cy = X[kept].mean(axis=0), Y[kept].mean(axis=0)
        size = np.sqrt(((X[kept] - cx) ** 2).sum() / max(((Y[kept] - cy) ** 2).sum(), 1e-300))
        U, _, Vt = np.linalg.svd((Y[kept] - cy).T @ (X[kept] - cx))
        D = np.diag([1.0, 1.0, np.sign(np.linalg.det(Vt.T @ U.T)) or 1.0])
        R = Vt.T @ D @ U.T
        gap = np.linalg.norm(X - cx - size * (Y - cy) @ R.T, axis=1)
        kept = gap <= np.quantile(gap, keep)
    return R, float(np.sqrt((gap[kept] ** 2).mean()))


def axis_alignment(vertices, faces) -> float:
    """Cosine between a file axis and the area-weighted principal axis nearest it (1: along it).

    What :func:`along_axes` reads first: a mesh written along its file axes has
    a principal axis on one of them.
    """
    v = np.asarray(vertices, dtype=np.float64)
    area = face_areas(v, faces)
    centre = v[np.asarray(faces)].mean(axis=1)
    spread = centre - (centre * area[:, None]).sum(0) / max(float(area.sum()), 1e-300)
    _, axes = np.linalg.eigh((spread * area[:, None]).T @ spread)
    return float(np.abs(axes).max())


def along_axes(vertices, faces, *, evidence=None) -> bool:
    """True when a mesh looks written along its file axes (:data:`ALONG_AXES`, :data:`ALONG_AXES_DECISIVE`,
    :data:`WIDE_CONTACT`).

    Its up is then read along those axes (:func:`up_axis`). A mesh turned off
    them (a scan in a scanner's frame, a file turned by hand) has no file axis
    pointing up, and :func:`pair_views` takes its up from the other shape of
    the pair instead, through the map, or says that it cannot tell.
    ``evidence``: the mesh's :func:`_contact`, when the caller has it already.
    """
    v = np.asarray(vertices, dtype=np.float64)
    nearest = axis_alignment(v, faces)
    if nearest >= ALONG_AXES:
        return True
    if evidence is None:
        evidence = _contact(v, faces)
    widest = max(_widest(evidence, "y"), _widest(evidence, "z"))
    return nearest >= ALONG_AXES_DECISIVE and _decisive(evidence) and widest >= WIDE_CONTACT


def _floor_near(vertices, up) -> np.ndarray:
    """The up within :data:`FLOOR_CONE` of ``up`` that stands the shape on the widest ground.

    The candidates are ``up`` itself and the inward normals of the shape's
    convex hull faces in the cone (a floor a shape stands on is such a face:
    the feet touch it), compared by :func:`_contact_along` as a fraction of the
    shape's box on each floor (4 more of 85 turned sources upright than by area).
    """
    v = np.asarray(vertices, dtype=np.float64)
    try:
        normals = -ConvexHull(v).equations[:, :3]
    except QhullError:  # a flat shape
        return up
    best, chosen = _contact_along(v, up, of_box=True), up
    # hull faces of one flat floor share a normal: one candidate each (to 3 decimals)
    for d in np.unique(np.round(normals[normals @ up >= FLOOR_CONE], 3), axis=0):
        d = d / np.linalg.norm(d)
        contact = _contact_along(v, d, of_box=True)
        if contact > best:
            best, chosen = contact, d
    return chosen


def _other_up(first, second_evidence, R) -> str:
    """The second shape's up axis: its own contact evidence if decisive, else pooled with
    the first shape's, the first laid in the second's frame by the fit ``R``."""
    if _decisive(second_evidence):
        return _decide(second_evidence)
    laid = _contact(np.asarray(first.vertices) @ R, first.faces)
    return _decide({k: (e[0] + laid[k][0], e[1] + laid[k][1]) for k, e in second_evidence.items()})


def _degrees(a, b) -> float:
    """The angle between unit vectors ``a`` and ``b``, in degrees."""
    return float(np.degrees(np.arccos(np.clip(np.dot(a, b), -1.0, 1.0))))


def _turn(a, b):
    """The smallest rotation taking unit vector ``a`` to unit vector ``b``."""
    v, c = np.cross(a, b), float(np.dot(a, b))
    if c < -1 + 1e-12:  # opposite: half a turn about any axis normal to a
        n = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
        n /= np.linalg.norm(n)
        return 2 * np.outer(n, n) - np.eye(3)
    K = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + K + K @ K / (1 + c)


class PairViews(tuple):
    """``(R_source, R_target)``: two 3×3 rotations from each shape's coordinates to view coordinates.

    Attributes
    ----------
    turned : bool
        True when the second shape was turned by the map (the fit); False when
        the map was too inconsistent to fit and it is shown in its own frame.
    own_up : bool
        True when the second shape stands on its own up axis (the fit agreed
        with it); False when the fit overruled it.
    fit_error : float
        The fit's RMS distance of the kept pairs (unit RMS radius); see :func:`rigid_fit`.
    note : str
        What a picture should say about the frames ("" when the map and the
        shapes' own up axes agree).
    up : str or (3, 3) ndarray
        The anchor's up axis (:data:`UP_AXES`), or its view frame when it stands
        on no file axis (a mesh turned off its axes): pass it as ``up=`` to frame
        further shapes beside the same anchor (other maps of one source).
    """

    turned: bool
    own_up: bool
    fit_error: float
    note: str
    up: str

    def __new__(cls, source_frame, target_frame, *, up="+y", turned=True, own_up=True, fit_error=0.0, note=""):
        views = super().__new__(cls, (source_frame, target_frame))
        views.turned, views.own_up = bool(turned), bool(own_up)
        views.fit_error, views.note, views.up = float(fit_error), note, up
        return views


def _axis_vector(up):
    return frame(up)[1]  # row 1 of a frame: the shape's direction shown as screen up


def _fit_pairs(source, target, t):
    """The point pairs :func:`pair_views` fits: every m-th source vertex and its image (at most :data:`FIT_SAMPLES`)."""
    rows = np.arange(0, source.n_vertices, max(1, source.n_vertices // FIT_SAMPLES))
    return source.vertices[rows], target.vertices[t[rows]]


def pair_views(source, target, t, *, up=None, anchor="source") -> PairViews:
    """View frames of two shapes a map joins: the anchor upright, the other turned to match it.

    The rule, in order:

    1. A rigid fit of the map's own point pairs (:func:`rigid_fit`: rotation
       only, normalised coordinates, the best half of the pairs, 3 rounds)
       says how the other shape lies against the anchor.
    2. The anchor's up is ``up`` when given. Otherwise it is read from the
       anchor's ground contact (:func:`up_axis` evidence). When that evidence
       is decisive (one axis' contact :data:`DECISIVE` times the other's) it
       decides alone. When it is not, each axis of the other shape that the
       fit lays within 26° of an anchor axis (cosine ≥ :data:`MATCH`) adds its
       evidence to that axis: evidence pooled in one frame, never file axes
       pooled blindly. An anchor that does not look written along its file
       axes (:func:`along_axes`) takes the other shape's up instead (its own
       evidence if decisive, else pooled with the anchor's in its frame), laid
       on it by the fit and then onto the anchor's own floor within 37°
       (:data:`FLOOR_CONE`), and the note says so; when neither shape looks
       written along its axes, the note says the up is a guess. When both do
       and the other's up laid on the anchor by the fit is more than 78° from
       the anchor's (90° when the anchor's own evidence is decisive,
       :data:`DISAGREE_DECISIVE`; when both shapes' evidence is decisive, step
       3's note says it), the note says by how much they disagree.
    3. The other shape stands on the file axis the fit lays on the anchor's
       up, or on its own axis if the fit puts that within 78° of the anchor's
       up (cosine ≥ :data:`AGREE`) and it gives at least as much ground as the
       fit's up: files are written upright, and the remaining tilt is pose.
       Otherwise its own axis was misread (or the file is turned) and the fit
       decides its up; the note says so. When its own evidence is decisive and
       the axis it is stood on lies more than 78° from it, the note says by
       how much ("shown as the map lays it, 90° from its own up axis"): a pose
       far from the anchor's (a rearing cat beside a standing one), a wrong
       map, or a misread up.
    4. The fit turns it about its up axis to face the way the anchor faces.
    5. A map too inconsistent to fit (kept pairs farther apart than
       :data:`FIT_LIMIT` after the fit) leaves the other shape in its own
       frame, and the note says so.

    Parameters
    ----------
    source, target : Shape
    t : (n_source,) int array
        The map source → target.
    up : str, (3,) or (3, 3) array, optional
        The anchor's up: an axis of :data:`UP_AXES`, a direction in its
        coordinates or a view frame (:func:`checked_up`); default detected.
    anchor : {"source", "target"}
        Which shape stands by its own up axis (a collection's target is the
        reference its sources turn to).

    Returns
    -------
    PairViews
        ``(R_source, R_target)``: rotations from world to view coordinates
        (view +y is up on screen, +x to the right, +z towards the viewer).
    """
    if anchor not in ("source", "target"):
        raise ValueError(f"anchor must be 'source' or 'target', got {anchor!r}")
    t = np.asarray(t)
    if t.shape != (source.n_vertices,):
        raise ValueError(
            f"map has {t.size} entries but the source shape has {source.n_vertices} vertices; "
            "pair_views needs the map source -> target"
        )
    points, partners = _fit_pairs(source, target, t.astype(np.int64))
    first, second = (source, target) if anchor == "source" else (target, source)
    # R takes the second shape's coordinates to the anchor's
    R, rms = rigid_fit(points, partners) if anchor == "source" else rigid_fit(partners, points)
    if rms > FIT_LIMIT:
        other = frame(up_axis(second))
        first_up = up_axis(first) if up is None else checked_up(up)
        anchored = frame(first_up)
        views = (anchored, other) if anchor == "source" else (other, anchored)
        note = f"map too inconsistent to align: {'target' if anchor == 'source' else 'source'} shown in its own frame"
        if up is None and not along_axes(first.vertices, first.faces):
            note += f"; {anchor}'s up is a guess: its file axes look turned (pass up=)"
        return PairViews(*views, up=first_up, turned=False, own_up=True, fit_error=rms, note=note)
    # Both shapes' ground-contact evidence, each axis of the second counted for the
    # anchor's axis the fit lays it on (evidence pooled in one frame, not file axes
    # pooled blindly: a y-up file beside a z-up one adds its +y to the other's +z);
    # the pooled evidence is used only where the anchor's own does not decide.
    own_first = _contact(first.vertices, first.faces)
    evidence = dict(own_first)
    second_evidence = _contact(second.vertices, second.faces)
    matched = {}
    for key, (hull, height) in second_evidence.items():
        laid = R @ _axis_vector(key)
        near = max(evidence, key=lambda k: float(_axis_vector(k) @ laid))
        if float(_axis_vector(near) @ laid) >= MATCH:
            evidence[near] = (evidence[near][0] + hull, evidence[near][1] + height)
            matched[near] = key
    name = "target" if anchor == "source" else "source"
    said = ""
    if up is not None:
        first_up = checked_up(up)
    else:
        first_up = _decide(own_first if _decisive(own_first) else evidence)
        second_along = along_axes(second.vertices, second.faces, evidence=second_evidence)
        if not along_axes(first.vertices, first.faces, evidence=own_first):
            if second_along:
                # no file axis of the anchor points up: the other shape's up, laid on the
                # anchor by the fit, then onto the anchor's own floor near it (the pose's lean)
                second_up = _other_up(first, second_evidence, R)
                carried = R @ _axis_vector(second_up)
                floor = _floor_near(first.vertices, carried)
                first_up = frame(second_up) @ R.T @ _turn(floor, carried)
                said = f"{anchor} stood up as the map lays the {name}'s up: its own file axes look turned (pass up=)"
            else:
                said = f"{anchor}'s up is a guess: neither shape's file axes look upright (pass up=)"
        elif second_along and not (_decisive(own_first) and _decisive(second_evidence)):
            # both read along their file axes: when the other's up, laid on the anchor by the
            # fit, is more than 78° from the anchor's (more than 90° when the anchor's own
            # evidence is decisive: a decisive stance can lean by the pose, not point below the
            # other's horizon), one of the two is misread (or the poses differ that much), and
            # the picture says so; when both are decisive, the other shape's note says it
            carried = R @ _axis_vector(_other_up(first, second_evidence, R))
            if float(carried @ _axis_vector(first_up)) < (DISAGREE_DECISIVE if _decisive(own_first) else AGREE):
                apart = _degrees(carried, _axis_vector(first_up))
                said = f"{anchor}'s up and the {name}'s disagree by {apart:.0f}° through the map (pass up=)"
    anchored = frame(first_up)
    up_anchor = _axis_vector(anchored)  # the anchor's up, in its coordinates
    # the second shape's file axis the fit lays on the anchor's up
    laid_on_up = isinstance(first_up, str) and first_up in matched
    if laid_on_up:
        own = matched[first_up]
    else:
        own = _decide(second_evidence)
    fitted_up = R.T @ up_anchor  # where the fit puts that up in the second shape's coordinates
    own_vector = _axis_vector(own)
    fitted_up /= np.linalg.norm(fitted_up)
    # Not laid on the anchor's up by the fit: either pose tilts it (then its own axis
    # is the better up, and its feet touch more ground that way) or its file is turned
    # or misread (then the fit's up stands it on more ground).
    own_up = laid_on_up or (
        float(own_vector @ fitted_up) >= AGREE
        and _contact_along(second.vertices, own_vector) >= CONTACT_GAIN * _contact_along(second.vertices, fitted_up)
    )
    chosen = own_vector if own_up else fitted_up
    decided = _decide(second_evidence)
    if _decisive(second_evidence) and _axis_vector(decided) @ chosen < AGREE:
        # its own evidence plainly says otherwise: a pose far from the anchor's, a wrong map or a misread up
        lean = _degrees(_axis_vector(decided), chosen)
        note = (
            f"{name} shown as the map lays it, {lean:.0f}° from its own up axis ({decided}): "
            "a pose, a wrong map or a misread up (pass up=)"
        )
    elif not own_up:
        note = f"{name} turned by the map: its own up axis ({own}) disagrees"
    else:
        note = ""
    note = "; ".join(part for part in (said, note) if part)
    R = _turn(R @ chosen, up_anchor) @ R  # stands the chosen axis up, keeps the fit's heading
    other = anchored @ R
    views = (anchored, other) if anchor == "source" else (other, anchored)
    return PairViews(*views, up=first_up, turned=True, own_up=own_up, fit_error=rms, note=note)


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
    depth. Overlays drawn only where this is true do not show through the mesh.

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


def unit_frame(vertices, up="+y"):
    """Vertices in view coordinates (``up`` along +y, or a view frame), moved to their
    bounding-box centre and scaled to radius 1, float32."""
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
