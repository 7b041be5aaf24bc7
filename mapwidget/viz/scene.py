"""pythreejs views of one shape: geometry sent once, colours updated in place.

Each shape is drawn in its own unit frame (centred, scaled to radius 1), so two
cameras with the same position frame their own shape; that is what lets the
inspector link cameras with a plain front-end link. Normals are computed here
(pythreejs' ``computeVertexNormals`` call fails in JupyterLab), and every array
is sent as float32/uint32 so that pythreejs neither casts nor warns.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ShapeView", "vertex_normals", "unit_frame"]


def vertex_normals(vertices, faces):
    """(n, 3) float32 area-weighted vertex normals (unit length; zero where undefined)."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    fn = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])  # length = 2 * area
    n = np.zeros_like(v)
    for c in range(3):
        np.add.at(n, f[:, c], fn)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return (n / np.where(length > 0, length, 1.0)).astype(np.float32)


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

    def __init__(self, shape, width=400, height=360, pickable=False, background="#ffffff"):
        import pythreejs as p3

        self.shape = shape
        self.positions = unit_frame(shape.vertices)
        n = shape.n_vertices
        self.colors = p3.BufferAttribute(array=np.full((n, 3), 0.8, dtype=np.float32), normalized=False)
        geometry = p3.BufferGeometry(
            attributes={
                "position": p3.BufferAttribute(array=self.positions, normalized=False),
                "normal": p3.BufferAttribute(array=vertex_normals(self.positions, shape.faces), normalized=False),
                "color": self.colors,
                "index": p3.BufferAttribute(array=np.ascontiguousarray(shape.faces, dtype=np.uint32).ravel(), normalized=False),
            }
        )
        material = p3.MeshLambertMaterial(vertexColors="VertexColors", side="DoubleSide")
        self.mesh = p3.Mesh(geometry=geometry, material=material)
        self.marker = p3.Mesh(
            geometry=p3.SphereBufferGeometry(radius=0.035, widthSegments=12, heightSegments=8),
            material=p3.MeshLambertMaterial(color="#111111"),
            visible=False,
        )
        key_light = p3.DirectionalLight(color="white", intensity=0.65, position=[2.0, 3.0, 2.5])
        self.camera = p3.PerspectiveCamera(position=[0.0, 0.0, 2.9], up=[0, 1, 0], fov=40, aspect=width / height, near=0.05, far=50, children=[key_light])
        self.scene = p3.Scene(children=[self.mesh, self.marker, self.camera, p3.AmbientLight(color="white", intensity=0.45)], background=background)
        self.orbit = p3.OrbitControls(controlling=self.camera)
        controls = [self.orbit]
        self.picker = None
        if pickable:
            self.picker = p3.Picker(controlling=self.mesh, event="dblclick")
            controls.append(self.picker)
        self.renderer = p3.Renderer(scene=self.scene, camera=self.camera, controls=controls, width=width, height=height, antialias=True)

    def set_colors(self, rgb):
        """Replace the vertex colours: an (n, 3) float32 array is the only thing sent."""
        rgb = np.ascontiguousarray(rgb, dtype=np.float32)
        if rgb.shape != (self.shape.n_vertices, 3):
            raise ValueError(f"colours must have shape ({self.shape.n_vertices}, 3), got {rgb.shape}")
        self.colors.array = rgb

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
