"""pythreejs views of one shape: geometry sent once, colours updated in place.

Each shape is drawn in its own unit frame (centred, scaled to radius 1), so two
cameras with the same pose frame their own shape; that is what lets the
inspector link two views by copying one camera's pose to the other (through
Python, when an interaction ends). Normals are computed here (pythreejs'
``computeVertexNormals`` call fails in JupyterLab), and every array is sent as
float32/uint32/uint8 so that pythreejs neither casts nor warns.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..geometry import vertex_normals

__all__ = ["ShapeView", "unit_frame", "look_at_quaternion", "camera_position", "VIEW"]

#: Default viewing direction in the unit frame: front, a little right and above,
#: y up (the convention of most mesh files and of the demo data).
VIEW = (0.35, 0.28, 0.89)
FOV = 36.0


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


def unit_frame(vertices):
    """Vertices moved to their bounding-box centre and scaled to radius 1, float32."""
    v = np.asarray(vertices, dtype=np.float64)
    centre = 0.5 * (v.min(0) + v.max(0))
    radius = np.linalg.norm(v - centre, axis=1).max() or 1.0
    return ((v - centre) / radius).astype(np.float32)


class ShapeView:
    """A pythreejs renderer showing one shape with per-vertex colours.

    Parameters
    ----------
    shape : Shape
    width, height : int
        Canvas size in pixels; the camera's aspect ratio is set to match.
    pickable : bool
        Add a double-click picker on the mesh.

    Attributes
    ----------
    renderer : pythreejs.Renderer
    camera : pythreejs.PerspectiveCamera
    colors : pythreejs.BufferAttribute
        The only attribute that changes after construction.
    picker : pythreejs.Picker or None
    """

    def __init__(self, shape, width=400, height=360, pickable=False, background="#e9ebef"):
        import pythreejs as p3

        self.shape = shape
        self.positions = unit_frame(shape.vertices)
        n = shape.n_vertices
        # colours travel as normalised uint8 (3 bytes per vertex), the only
        # buffer a selection change sends
        self.colors = p3.BufferAttribute(array=np.full((n, 3), 204, dtype=np.uint8), normalized=True)
        geometry = p3.BufferGeometry(
            attributes={
                "position": p3.BufferAttribute(array=self.positions, normalized=False),
                "normal": p3.BufferAttribute(
                    array=vertex_normals(self.positions, shape.faces).astype(np.float32), normalized=False
                ),
                "color": self.colors,
                "index": p3.BufferAttribute(
                    array=np.ascontiguousarray(shape.faces, dtype=np.uint32).ravel(), normalized=False
                ),
            }
        )
        material = p3.MeshLambertMaterial(vertexColors="VertexColors", side="DoubleSide")
        self.mesh = p3.Mesh(geometry=geometry, material=material)
        self.marker = p3.Mesh(
            geometry=p3.SphereBufferGeometry(radius=0.035, widthSegments=12, heightSegments=8),
            material=p3.MeshLambertMaterial(color="#111111"),
            visible=False,
        )
        # Hemisphere light from above plus a little ambient: the surface shades
        # by how it faces up. Shadow-casting lights (directional, point, spot)
        # are avoided: creating one makes pythreejs 2.4.2 log "Error setting
        # state: t.on is not a function" in JupyterLab 4 (their `shadow` object).
        lights = [
            p3.HemisphereLight(color="#ffffff", groundColor="#1a1a1a", intensity=0.95, position=[0.2, 1.0, 0.35]),
            p3.AmbientLight(color="white", intensity=0.15),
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
        self.scene = p3.Scene(children=[self.mesh, self.marker, *lights], background=background)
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

    def set_colors(self, rgb):
        """Replace the vertex colours, (n, 3) floats in [0, 1]; sent as uint8."""
        rgb = np.asarray(rgb)
        if rgb.shape != (self.shape.n_vertices, 3):
            raise ValueError(f"colours must have shape ({self.shape.n_vertices}, 3), got {rgb.shape}")
        self.colors.array = np.ascontiguousarray(np.rint(np.clip(rgb, 0.0, 1.0) * 255.0), dtype=np.uint8)

    def mark(self, vertex):
        """Show the marker at a vertex (None hides it)."""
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
