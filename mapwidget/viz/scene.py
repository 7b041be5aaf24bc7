"""The pythreejs renderer: one view per pane of a :class:`~mapwidget.viz.picture.Picture`, geometry sent once.

Each shape is drawn in its own upright unit frame (:mod:`mapwidget.viz.camera`:
up axis along +y, centred, scaled to radius 1), so two cameras with the same
pose frame their own shape; that is what lets the
inspector link two views by copying one camera's pose to the other (through
Python, when an interaction ends). Normals are computed here (pythreejs'
``computeVertexNormals`` call fails in JupyterLab), and every array is sent as
float32/uint32/uint8 so that pythreejs neither casts nor warns.
"""

from __future__ import annotations

import numpy as np

from ..geometry import vertex_normals
from .camera import FOV, camera_position, look_at_quaternion, unit_frame
from .theme import THEME

__all__ = ["ShapeView", "PictureScene"]


def _bytes(rgb) -> np.ndarray:
    """Colours in [0, 1] as the normalised uint8 buffer a view sends (3 bytes per vertex or corner)."""
    return np.ascontiguousarray(np.rint(np.clip(np.asarray(rgb), 0.0, 1.0) * 255.0), dtype=np.uint8)


class ShapeView:
    """A pythreejs renderer showing one shape with per-vertex colours.

    Parameters
    ----------
    shape : Shape
    width, height : int
        Canvas size in pixels; the camera's aspect ratio is set to match.
    pickable : bool
        Add a double-click picker on the mesh.
    up : str or (3, 3) array
        The shape's up axis or view frame (:func:`mapwidget.viz.camera.pair_views`);
        :meth:`set_frame` changes it in place.

    Attributes
    ----------
    renderer : pythreejs.Renderer
    camera : pythreejs.PerspectiveCamera
    colors : pythreejs.BufferAttribute
        The only mesh attribute that changes after construction.
    wireframe : pythreejs.Mesh
        The mesh's edges over the surface (shares its geometry), hidden by default.
    points : pythreejs.Points
        Landmark points with their own colours, hidden while there are none.
    picker : pythreejs.Picker or None
    """

    def __init__(self, shape, width=400, height=360, pickable=False, background=THEME.background, up="+y"):
        import pythreejs as p3

        self.shape = shape
        self._frame = np.asarray(up) if not isinstance(up, str) else up
        self.positions = unit_frame(shape.vertices, up)
        n = shape.n_vertices
        # colours travel as normalised uint8 (3 bytes per vertex), the only
        # buffer a selection change sends
        grey = round(255 * THEME.placeholder)
        self.colors = p3.BufferAttribute(array=np.full((n, 3), grey, dtype=np.uint8), normalized=True)
        self._position = p3.BufferAttribute(array=self.positions, normalized=False)
        self._normal = p3.BufferAttribute(
            array=vertex_normals(self.positions, shape.faces).astype(np.float32), normalized=False
        )
        geometry = p3.BufferGeometry(
            attributes={
                "position": self._position,
                "normal": self._normal,
                "color": self.colors,
                "index": p3.BufferAttribute(
                    array=np.ascontiguousarray(shape.faces, dtype=np.uint32).ravel(), normalized=False
                ),
            }
        )
        material = p3.MeshLambertMaterial(vertexColors="VertexColors", side="DoubleSide")
        self.mesh = p3.Mesh(geometry=geometry, material=material)
        self.faceted = None  # the per-face mesh of set_face_colors, made on first use
        self._points: np.ndarray = np.zeros(0, dtype=np.int64)  # the vertices set_points shows, and their colours
        self._point_rgb: np.ndarray = np.zeros((0, 3))
        self._placed = False  # set_points has run since the positions last changed
        self._marked: int | None = None
        self.marker = p3.Mesh(
            geometry=p3.SphereBufferGeometry(radius=THEME.marker_radius, widthSegments=12, heightSegments=8),
            material=p3.MeshLambertMaterial(color=THEME.marker),
            visible=False,
        )
        self.wireframe = p3.Mesh(
            geometry=geometry,
            material=p3.MeshBasicMaterial(
                color=THEME.wireframe, wireframe=True, transparent=True, opacity=THEME.wireframe_opacity
            ),
            visible=False,
        )
        # one placeholder point: three.js is not given an empty buffer
        self.points = p3.Points(
            geometry=self._point_geometry(self.positions[:1], np.zeros((1, 3))),
            material=p3.PointsMaterial(size=THEME.point_size, sizeAttenuation=False, vertexColors="VertexColors"),
            visible=False,
        )
        # Hemisphere light from above plus a little ambient: the surface shades
        # by how it faces up. Shadow-casting lights (directional, point, spot)
        # are avoided: creating one makes pythreejs 2.4.2 log "Error setting
        # state: t.on is not a function" in JupyterLab 4 (their `shadow` object).
        lights = [
            p3.HemisphereLight(
                color=THEME.sky,
                groundColor=THEME.ground,
                intensity=THEME.hemisphere,
                position=list(THEME.sky_position),
            ),
            p3.AmbientLight(color="white", intensity=THEME.ambient),
        ]
        position = camera_position()
        self.camera = p3.PerspectiveCamera(
            position=position,
            quaternion=look_at_quaternion(position),
            up=[0, 1, 0],
            fov=FOV,
            aspect=width / height,
            near=0.05,
            far=50,
        )
        self.scene = p3.Scene(
            children=[self.mesh, self.wireframe, self.points, self.marker, *lights], background=background
        )
        self.orbit = p3.OrbitControls(controlling=self.camera)
        controls = [self.orbit]
        self.picker = None
        if pickable:
            self.picker = p3.Picker(controlling=self.mesh, event="dblclick")
            controls.append(self.picker)
        # _width/_height given up front: pythreejs links them to width/height after
        # construction, and the update that link would send arrives while the
        # front-end model is still being built ("Error setting state: t.on is not
        # a function" in JupyterLab 4).
        self.renderer = p3.Renderer(
            scene=self.scene,
            camera=self.camera,
            controls=controls,
            width=width,
            height=height,
            _width=width,
            _height=height,
            antialias=True,
        )

    def set_frame(self, up):
        """Draw the shape in another view frame (a new ``up``): positions and normals are sent again,
        and the faceted mesh, points and marker follow; colours and cameras stay."""
        frame = np.asarray(up) if not isinstance(up, str) else up
        if type(frame) is type(self._frame) and np.array_equal(frame, self._frame):
            return
        self._frame = frame
        positions = unit_frame(self.shape.vertices, up)
        if np.array_equal(positions, self.positions):
            return
        self.positions = positions
        normals = vertex_normals(positions, self.shape.faces).astype(np.float32)
        self._position.array, self._normal.array = positions, normals
        if self.faceted is not None:
            f = self.shape.faces.ravel()
            attributes = self.faceted.geometry.attributes
            attributes["position"].array = np.ascontiguousarray(positions[f])
            attributes["normal"].array = np.ascontiguousarray(normals[f])
        self._placed = False
        if self._points.size:
            self.set_points(self._points, self._point_rgb)
        self.mark(self._marked, moved=True)

    def show(self, pane):
        """Draw one :class:`~mapwidget.viz.picture.Pane`: its frame, its colours (per face where it
        has them), its marks and its picked vertex. Only what changed is sent."""
        self.set_frame(pane.frame)
        if pane.face_rgb is not None:
            self.set_face_colors(pane.face_rgb)
        else:
            self.set_colors(pane.vertex_rgb)
        self.set_points(pane.marks, pane.mark_rgb)
        self.mark(pane.picked)

    def set_colors(self, rgb):
        """Replace the vertex colours, (n, 3) floats in [0, 1]; sent as uint8 (not sent when unchanged)."""
        rgb = np.asarray(rgb)
        if rgb.shape != (self.shape.n_vertices, 3):
            raise ValueError(f"colours must have shape ({self.shape.n_vertices}, 3), got {rgb.shape}")
        colours = _bytes(rgb)
        if not np.array_equal(colours, self.colors.array):
            self.colors.array = colours
        if self.faceted is not None:
            self.faceted.visible, self.mesh.visible = False, True

    def set_face_colors(self, rgb):
        """Show one colour per face, (n_faces, 3) floats in [0, 1] (a pattern with sharp edges).

        A second mesh with three corners of its own per face carries them (sent
        once, on first use); :meth:`set_colors` shows the shared-vertex mesh again.
        Picking works on the shared-vertex mesh only.
        """
        import pythreejs as p3

        rgb = np.asarray(rgb)
        n_faces = self.shape.faces.shape[0]
        if rgb.shape != (n_faces, 3):
            raise ValueError(f"face colours must have shape ({n_faces}, 3), got {rgb.shape}")
        corners = np.repeat(_bytes(rgb), 3, axis=0)
        if self.faceted is None:
            f = self.shape.faces.ravel()
            normals = vertex_normals(self.positions, self.shape.faces).astype(np.float32)
            self.face_colors = p3.BufferAttribute(array=corners, normalized=True)
            geometry = p3.BufferGeometry(
                attributes={
                    "position": p3.BufferAttribute(array=np.ascontiguousarray(self.positions[f]), normalized=False),
                    "normal": p3.BufferAttribute(array=np.ascontiguousarray(normals[f]), normalized=False),
                    "color": self.face_colors,
                }
            )
            self.faceted = p3.Mesh(geometry=geometry, material=self.mesh.material, visible=False)
            self.scene.children = (*self.scene.children, self.faceted)
        elif not np.array_equal(corners, self.face_colors.array):
            self.face_colors.array = corners
        self.faceted.visible, self.mesh.visible = True, False

    @staticmethod
    def _point_geometry(positions, rgb):
        import pythreejs as p3

        return p3.BufferGeometry(
            attributes={
                "position": p3.BufferAttribute(array=np.asarray(positions, dtype=np.float32), normalized=False),
                "color": p3.BufferAttribute(array=_bytes(rgb), normalized=True),
            }
        )

    def set_points(self, vertices, rgb):
        """Show points at ``vertices`` (int array) in colours ``rgb`` ((n, 3) in [0, 1]); none hides them."""
        vertices = np.asarray(vertices, dtype=np.int64).ravel()
        rgb = np.asarray(rgb).reshape(-1, 3)
        if np.array_equal(vertices, self._points) and np.array_equal(rgb, self._point_rgb) and self._placed:
            return
        self._points, self._point_rgb, self._placed = vertices, rgb, True
        if vertices.size == 0:
            self.points.visible = False
            return
        self.points.geometry = self._point_geometry(self.positions[vertices], np.asarray(rgb).reshape(-1, 3))
        self.points.visible = True

    def mark(self, vertex, moved=False):
        """Show the marker at a vertex (None hides it)."""
        if vertex == self._marked and not moved:
            return
        self._marked = vertex
        if vertex is None:
            self.marker.visible = False
            return
        self.marker.position = tuple(float(x) for x in self.positions[int(vertex)])
        self.marker.visible = True

    def nearest_vertex(self, face, point):
        """The corner of ``face`` nearest to a picked point (in the unit frame)."""
        corners = self.shape.faces[int(face)]
        d = np.linalg.norm(self.positions[corners] - np.asarray(point, dtype=np.float32), axis=1)
        return int(corners[np.argmin(d)])


class PictureScene:
    """The pythreejs views of pictures: one :class:`ShapeView` per pane (made on first use, by
    pane id, role and shape), each showing its pane; what a new picture changes is all that is sent.

    Parameters
    ----------
    width, height : int
        Size of each canvas.
    """

    def __init__(self, width: int = 400, height: int = 360):
        self.size = (width, height)
        self.views: dict[tuple[str, str, int], ShapeView] = {}

    def view(self, pane) -> ShapeView:
        """The view of ``pane`` (a :class:`~mapwidget.viz.picture.Pane`), made the first time."""
        key = (pane.id, pane.role, id(pane.shape))
        if key not in self.views:
            self.views[key] = ShapeView(pane.shape, *self.size, pickable=pane.pickable, up=pane.frame)
        return self.views[key]

    def show(self, picture) -> list[ShapeView]:
        """Draw every pane of ``picture``; the views, in the picture's pane order."""
        shown = []
        for pane in picture.panes:
            view = self.view(pane)
            view.show(pane)
            shown.append(view)
        return shown
