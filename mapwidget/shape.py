"""Triangle meshes and the checks that every input goes through.

A :class:`Shape` is an immutable triangle mesh: its arrays are read-only, so
derived quantities (edges, areas, components) are computed once and cached.
Vertex order is never changed, because point-to-point maps index vertices.
"""

from __future__ import annotations

import hashlib
import warnings
from functools import cached_property
from typing import NamedTuple

import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike
from scipy.sparse.csgraph import connected_components

from .exceptions import MapWarning, MeshWarning, outside_stacklevel
from .geometry import NEEDLE_RATIO, face_areas, face_cross, mass, stiffness
from .nearest import nearest_neighbors

__all__ = ["Shape", "check_map", "check_indexable", "index_array", "SolveLayout", "UNMATCHED", "OUTSIDE_MARGIN"]

#: What a negative entry of a map means, and what to do (check_map and load_map say it).
UNMATCHED = (
    "an unmatched vertex (a tool's -1 for no match)? A map needs a target vertex for every source vertex: "
    "give each unmatched one a target (for instance the image of its nearest matched neighbour)"
)


def index_array(values, what, fix):
    """Integer array from ints or integral floats; reject NaN and fractions."""
    arr = np.asarray(values)
    if arr.dtype == object:
        raise ValueError(f"{what} must hold integer indices, got an object array ({fix})")
    if arr.dtype.kind == "b":
        raise ValueError(f"{what} must hold integer indices, got booleans ({fix})")
    if arr.dtype.kind == "f":
        if not np.all(np.isfinite(arr)):
            bad = np.flatnonzero(~np.isfinite(arr.ravel()))[0]
            raise ValueError(f"{what} has a non-finite entry (NaN or inf) at position {bad} ({fix})")
        rounded = np.rint(arr)
        if not np.array_equal(rounded, arr):
            bad = np.flatnonzero((rounded != arr).ravel())[0]
            raise ValueError(
                f"{what} has a non-integer entry {float(arr.ravel()[bad])} at position "
                f"{bad}; indices must be whole numbers ({fix})"
            )
        arr = rounded
    elif arr.dtype.kind not in "iu":
        raise ValueError(f"{what} must hold integer indices, got dtype {arr.dtype} ({fix})")
    return arr.astype(np.int64)


def _triangulate(faces):
    """Split quads (a b c d) into (a b c), (a c d)."""
    return np.concatenate([faces[:, [0, 1, 2]], faces[:, [0, 2, 3]]], axis=0)


class Shape:
    """A triangle mesh with a fixed vertex order.

    Parameters
    ----------
    vertices : (n_vertices, 3) array_like of float
        Vertex positions; converted to float64.
    faces : (n_faces, 3) array_like of int
        Vertex indices of each triangle (0-based). Quads ``(n_faces, 4)`` are
        split into two triangles each, with a :class:`MeshWarning`.
    name : str, optional
        Shown in reprs, plots and error messages.
    merged_corners : bool
        True for a mesh whose vertices were made by merging coincident
        corners (an STL file, see :func:`mapwidget.load_shape`): its vertex
        order is not a file's, so an index map cannot refer to it
        (:func:`check_indexable`).
    split_polygons : int
        How many polygons of more than three corners a reader split into these
        triangles (:func:`mapwidget.load_shape`): said once, and kept in ``findings``.

    Attributes
    ----------
    findings : tuple of str
        What the checks below found, one line each (also said as a
        :class:`MeshWarning` when the shape was made): a shape made again, or
        a basis read from the cache, says the same.
    outside_known : bool
        Whether the faces are wound so that their normals point outward, as far
        as the surface says (True for every closed surface): False for an open
        surface whose outside cannot be read from its faces.

    Notes
    -----
    Every mesh is checked when it is made (the bad-input table of the docs):

    ===========================  ================================================================
    finding                      what happens
    ===========================  ================================================================
    quads, polygons              split into triangles (two a quad; a reader's polygons in a fan)
    a face with a repeated       dropped (it has no area and no stiffness)
    vertex
    a duplicate face (the same   dropped: the Laplacian would count its edges twice
    three vertices as another)
    zero-area or needle faces    kept; their cotangent weights are bounded
                                 (:data:`mapwidget.geometry.NEEDLE_RATIO`)
    non-manifold edges (three    kept; the Laplacian there is not a surface's: repair the mesh
    faces or more on one edge)   for trustworthy indicators
    vertices in no face          kept, so that maps stay valid; a negligible mass, their
                                 nearest vertex's values
    duplicated vertices (one     glued when bases are solved, so that seams do not act as
    position twice)              boundaries
    faces wound against their    reoriented to agree with their neighbours (trimesh's
    neighbours                   ``fix_winding``)
    faces wound inward           reversed, so the normals point outward: a closed surface by its
                                 signed volume, an open one (a scan) where its faces say so by
                                 a margin (:data:`OUTSIDE_MARGIN`); an open surface whose
                                 outside cannot be read is kept as wound, and a map's mirror
                                 verdict does not rest on its winding (``outside_known`` False)
    ===========================  ================================================================

    Each fix keeps the vertex order, since maps index vertices. The
    orientation verdicts therefore do not depend on a file's winding
    convention.
    """

    def __init__(self, vertices, faces, name=None, *, merged_corners=False, split_polygons=0):
        label = f"shape {name!r}" if name else "shape"
        v = np.asarray(vertices)
        if v.dtype == object or v.dtype.kind not in "iuf":
            raise ValueError(f"{label}: vertices must be numeric, got dtype {v.dtype}")
        if v.ndim != 2 or v.shape[1] != 3:
            raise ValueError(f"{label}: vertices must have shape (n_vertices, 3), got {v.shape}")
        v = np.ascontiguousarray(v, dtype=np.float64)
        if not np.all(np.isfinite(v)):
            rows = np.flatnonzero(~np.all(np.isfinite(v), axis=1))
            raise ValueError(
                f"{label}: {rows.size} vertices have NaN or infinite coordinates "
                f"(first at vertex {rows[0]}); remove or repair them before analysis"
            )
        if v.shape[0] < 3:
            raise ValueError(f"{label}: needs at least 3 vertices, got {v.shape[0]}")

        f = np.asarray(faces)
        if f.ndim != 2 or f.shape[0] == 0:
            raise ValueError(f"{label}: faces must have shape (n_faces, 3) with at least one face, got {f.shape}")
        f = index_array(f, f"{label}: faces", "faces are 0-based vertex indices")
        findings: list[str] = []
        if split_polygons:
            findings.append(f"{split_polygons} polygons with more than 3 corners were split into triangles")
        if f.shape[1] == 4:
            findings.append(f"{f.shape[0]} quad faces were split into triangles")
            f = _triangulate(f)
        elif f.shape[1] != 3:
            raise ValueError(
                f"{label}: faces must be triangles (n_faces, 3) or quads (n_faces, 4), "
                f"got {f.shape}; triangulate the mesh first (e.g. trimesh)"
            )
        n = v.shape[0]
        if f.min() < 0 or f.max() >= n:
            bad = int(f.min()) if f.min() < 0 else int(f.max())
            row = int(np.flatnonzero(np.any((f < 0) | (f >= n), axis=1))[0])
            hint = " (1-based faces? subtract 1)" if f.min() >= 1 and f.max() == n else ""
            raise ValueError(
                f"{label}: face {row} indexes vertex {bad}, but the mesh has {n} vertices (valid: 0..{n - 1}){hint}"
            )
        repeated = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])
        if repeated.any():
            findings.append(f"dropped {int(repeated.sum())} faces with a repeated vertex")
            f = f[~repeated]
            if f.shape[0] == 0:
                raise ValueError(f"{label}: no face is left after dropping degenerate ones")
        # the same three vertices, in any order, as an earlier face
        _, first = np.unique(np.sort(f, axis=1), axis=0, return_index=True)
        if first.size < f.shape[0]:
            findings.append(f"dropped {f.shape[0] - first.size} duplicate faces (the same three vertices as another)")
            f = f[np.sort(first)]
        f, wound, self.outside_known = _outward(v, f)
        findings += wound
        findings += _mesh_findings(v, f)
        for finding in findings:
            warnings.warn(f"{label}: {finding}", MeshWarning, stacklevel=outside_stacklevel())
        self.findings = tuple(findings)
        v.setflags(write=False)
        f = np.ascontiguousarray(f)
        f.setflags(write=False)
        self.vertices = v
        self.faces = f
        self.name = name
        self.merged_corners = bool(merged_corners)

    # -- sizes -------------------------------------------------------------
    @property
    def n_vertices(self) -> int:
        return self.vertices.shape[0]

    @property
    def n_faces(self) -> int:
        return self.faces.shape[0]

    def __repr__(self):
        name = f"{self.name!r}, " if self.name else ""
        return f"Shape({name}{self.n_vertices} vertices, {self.n_faces} faces)"

    # -- derived, cached ---------------------------------------------------
    @cached_property
    def edges(self):
        """(n_edges, 2) int ndarray: unique undirected edges, smaller index first."""
        e = np.concatenate([self.faces[:, [0, 1]], self.faces[:, [1, 2]], self.faces[:, [2, 0]]])
        e = np.sort(e, axis=1)
        return np.unique(e, axis=0)

    @cached_property
    def edge_lengths(self):
        """(n_edges,) ndarray: Euclidean length of each edge."""
        d = self.vertices[self.edges[:, 0]] - self.vertices[self.edges[:, 1]]
        return np.linalg.norm(d, axis=1)

    @cached_property
    def mean_edge_length(self) -> float:
        return float(self.edge_lengths.mean())

    @cached_property
    def face_areas(self):
        """(n_faces,) ndarray: area of each triangle."""
        return face_areas(self.vertices, self.faces)

    @cached_property
    def area(self) -> float:
        return float(self.face_areas.sum())

    @cached_property
    def referenced(self):
        """(n_vertices,) bool ndarray: vertices used by at least one face."""
        used = np.zeros(self.n_vertices, dtype=bool)
        used[self.faces.ravel()] = True
        return used

    @cached_property
    def graph(self):
        """(n, n) sparse matrix of edge lengths (the mesh's edge graph)."""
        e = self.edges
        w = self.edge_lengths
        n = self.n_vertices
        g = sp.coo_matrix((w, (e[:, 0], e[:, 1])), shape=(n, n))
        return (g + g.T).tocsr()

    @cached_property
    def closed_adjacency(self):
        """(n, n) sparse 0/1 matrix: each vertex's edge neighbours and itself."""
        a = self.graph.copy()
        a.data[:] = 1.0
        return (a + sp.eye(self.n_vertices, format="csr")).tocsr()

    @cached_property
    def component_labels(self):
        """(n_vertices,) int ndarray: connected component of each vertex."""
        return connected_components(self.graph, directed=False)[1]

    @cached_property
    def n_components(self) -> int:
        """Connected components of the faces (unreferenced vertices not counted)."""
        return int(np.unique(self.component_labels[self.referenced]).size)

    @cached_property
    def solve_layout(self):
        """How the eigenproblem sees this mesh: duplicates glued, unused vertices out.

        Returns
        -------
        SolveLayout
            ``rep``: (n_vertices,) index of each vertex in the reduced problem
            (unused vertices point at the nearest used one); ``vertices`` and
            ``faces`` of the reduced mesh; ``multiplicity``: how many original
            vertices share each reduced vertex; ``unreferenced``: bool mask.
            ``identity`` is True when nothing was reduced.
        """
        used = np.flatnonzero(self.referenced)
        pos, first, inverse = np.unique(self.vertices[used], axis=0, return_index=True, return_inverse=True)
        inverse = inverse.ravel()
        n_reduced = pos.shape[0]
        if n_reduced == self.n_vertices:
            return SolveLayout(
                np.arange(self.n_vertices),
                self.vertices,
                self.faces,
                np.ones(self.n_vertices, np.int64),
                ~self.referenced,
                True,
            )
        # keep the reduced vertices in original order of first appearance
        order = np.argsort(first, kind="stable")
        relabel = np.empty(n_reduced, np.int64)
        relabel[order] = np.arange(n_reduced)
        rep = np.full(self.n_vertices, -1, np.int64)
        rep[used] = relabel[inverse]
        vertices = pos[order]
        faces = rep[self.faces]
        keep = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
        faces = faces[keep]
        unreferenced = ~self.referenced
        if unreferenced.any():
            rep[unreferenced] = nearest_neighbors(vertices, self.vertices[unreferenced])
        multiplicity = np.bincount(rep[used], minlength=n_reduced)
        return SolveLayout(rep, vertices, faces, multiplicity, unreferenced, False)

    @cached_property
    def stiffness(self):
        """(n, n) sparse csr_matrix: cotangent stiffness, see :func:`mapwidget.geometry.stiffness`."""
        return stiffness(self.vertices, self.faces, warn=False)  # said when the shape was made (findings)

    @cached_property
    def voronoi_mass(self):
        """(n,) ndarray: mixed Voronoi vertex areas, see :func:`mapwidget.geometry.mass`."""
        return mass(self.vertices, self.faces, kind="voronoi")

    @cached_property
    def fingerprint(self) -> str:
        """Hex digest of the vertex and face arrays: the mesh's identity for caching."""
        h = hashlib.sha256()
        h.update(np.asarray(self.vertices.shape, dtype=np.int64).tobytes())
        h.update(self.vertices.tobytes())
        h.update(np.asarray(self.faces.shape, dtype=np.int64).tobytes())
        h.update(self.faces.astype(np.int64).tobytes())
        return h.hexdigest()

    def to_trimesh(self):
        import trimesh  # on first use: ~0.5 s to import

        return trimesh.Trimesh(self.vertices.copy(), self.faces.copy(), process=False)


class SolveLayout(NamedTuple):
    rep: np.ndarray
    vertices: np.ndarray
    faces: np.ndarray
    multiplicity: np.ndarray
    unreferenced: np.ndarray
    identity: bool

    @property
    def n_duplicates(self) -> int:
        return int((self.multiplicity - 1).sum())


#: An open surface's outside is read from its faces where their signed volume about the surface's
#: centroid is at least this share of its absolute volume (1 for a closed convex surface, about 1 for
#: a scan with small holes, about 0 for a sheet): below it, which side is out is not decided.
OUTSIDE_MARGIN = 0.5


def _outward(v: np.ndarray, f: np.ndarray) -> tuple[np.ndarray, list[str], bool]:
    """Faces wound consistently and outward (vertex order kept), what was changed, and whether the
    outside could be read (see :class:`Shape`'s table; trimesh's ``fix_winding`` and ``fix_normals``)."""
    from scipy.sparse.csgraph import breadth_first_order

    found = []
    n_faces = f.shape[0]
    directed = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    owner = np.tile(np.arange(n_faces), 3)
    low, high = np.minimum(directed[:, 0], directed[:, 1]), np.maximum(directed[:, 0], directed[:, 1])
    # an undirected edge as one integer: a 1-D unique is many times faster than one over rows
    _, edge, counts = np.unique(low * np.int64(v.shape[0]) + high, return_inverse=True, return_counts=True)
    edge = edge.ravel()
    # the faces on each manifold edge (two faces): agree when they run along it in opposite directions
    order = np.argsort(edge, kind="stable")
    paired = counts[edge[order]] == 2
    first, second = order[paired][0::2], order[paired][1::2]
    a, b = owner[first], owner[second]
    same = directed[first, 0] == directed[second, 0]
    if same.any():
        # walk each component from one face, each face taking the winding its neighbour implies
        relation = sp.coo_matrix((same.astype(np.float64) + 1.0, (a, b)), shape=(n_faces, n_faces)).tocsr()
        relation = relation + relation.T
        flip = np.zeros(n_faces, dtype=bool)
        seen = np.zeros(n_faces, dtype=bool)
        for root in range(n_faces):
            if seen[root]:
                continue
            nodes, parents = breadth_first_order(relation, root, directed=False, return_predecessors=True)
            seen[nodes] = True
            # each face after its parent in the walk: its winding is its parent's, flipped where they agree
            flips = np.asarray(relation[parents[nodes[1:]], nodes[1:]]).ravel() == 2.0
            for node, parent, turn in zip(nodes[1:].tolist(), parents[nodes[1:]].tolist(), flips.tolist()):
                flip[node] = flip[parent] ^ turn
        f = np.where(flip[:, None], f[:, [0, 2, 1]], f)
        still = (flip[a] ^ flip[b]) != same
        found.append(
            f"{int(flip.sum())} faces were wound against their neighbours: reoriented to agree (vertex order kept)"
            + ("; the surface is not orientable everywhere" if still.any() else "")
        )
    # outward: each connected part's signed volume about its centroid (exact for a closed surface);
    # parts by their vertices, so that a fin on a non-manifold edge belongs to the surface it is on
    n_components, by_vertex = connected_components(
        sp.coo_matrix((np.ones(directed.shape[0]), (directed[:, 0], directed[:, 1])), shape=(v.shape[0],) * 2),
        directed=False,
    )
    component = by_vertex[f[:, 0]]
    boundary = np.bincount(component[owner[counts[edge] == 1]], minlength=n_components) > 0
    corners = v[f]
    weight = np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1)
    centroid = (
        np.stack([np.bincount(component, weight * corners[:, :, c].mean(1), n_components) for c in range(3)], axis=1)
        / np.maximum(np.bincount(component, weight, n_components), 1e-300)[:, None]
    )
    rel = corners - centroid[component][:, None, :]
    det = np.einsum("ij,ij->i", rel[:, 0], np.cross(rel[:, 1], rel[:, 2]))
    signed = np.bincount(component, det, n_components)
    share = signed / np.maximum(np.bincount(component, np.abs(det), n_components), 1e-300)
    # a closed part says its outside exactly; an open one by a margin (a flat one never); a part
    # without area (degenerate faces, vertices in no face) has none to say
    area = np.bincount(component, weight, n_components)
    decided = ~boundary | (np.abs(share) >= OUTSIDE_MARGIN) | (area <= 1e-12 * max(area.max(), 1e-300))
    inward = decided & (signed < 0)
    if inward.any():
        f = np.where(inward[component][:, None], f[:, [0, 2, 1]], f)
        found.append(
            f"faces wound inward (normals pointing in) in {int(inward.sum())} of {int(np.unique(component).size)} parts: reversed, "
            "so that the normals point outward (vertex order kept)"
        )
    known = bool(decided.all())
    if not known:
        found.append(
            "an open surface whose outside cannot be read from its faces: kept as wound; a map's mirror verdict "
            "does not rest on its winding alone"
        )
    return np.ascontiguousarray(f), found, known


def _mesh_findings(v: np.ndarray, f: np.ndarray) -> list[str]:
    """What a mesh's faces hold that the method should know (see :class:`Shape`'s table)."""
    found = []
    corners = [v[f[:, c]] for c in range(3)]
    longest = np.max([np.sum((corners[(c + 1) % 3] - corners[c]) ** 2, axis=1) for c in range(3)], axis=0)
    thin = np.linalg.norm(face_cross(v, f), axis=1) < NEEDLE_RATIO * longest
    if thin.any():
        found.append(f"{int(thin.sum())} zero-area or needle faces: kept, their cotangent weights bounded")
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, per_edge = np.unique(edges[:, 0] * np.int64(v.shape[0]) + edges[:, 1], return_counts=True)
    if (per_edge > 2).any():
        found.append(
            f"{int((per_edge > 2).sum())} non-manifold edges (three faces or more on one edge): the Laplacian "
            "there is not a surface's; repair the mesh (trimesh, PyMeshLab) for trustworthy indicators"
        )
    unused = v.shape[0] - np.unique(f).size
    if unused:
        found.append(
            f"{unused} vertices belong to no face: kept, with their nearest vertex's values and a negligible mass"
        )
    used = np.unique(f)
    duplicated = used.size - np.unique(v[used], axis=0).shape[0]
    if duplicated:
        found.append(
            f"{duplicated} duplicated vertices (same position): glued when bases are solved, so seams do not act as boundaries"
        )
    return found


def check_indexable(shape: Shape, role: str = "shape") -> None:
    """A one-line ValueError when an index map cannot refer to ``shape``'s vertices (merged STL corners)."""
    if shape.merged_corners:
        label = f"{role} {shape.name!r}" if shape.name else role
        raise ValueError(
            f"{label} is an STL mesh whose corners were merged into vertices numbered by first appearance, so an "
            "index map cannot refer to its vertices: give the mesh as OFF, OBJ or PLY (for a map made for this "
            "merged order, pass mw.Shape(shape.vertices, shape.faces))"
        )


def check_map(t: ArrayLike, n_source: int, n_target: int, name: str = "map", warn_coverage: bool = True) -> np.ndarray:
    """Validate a point-to-point map and return it as an int64 array.

    Parameters
    ----------
    t : (n_source,) array_like of int
        ``t[i]`` is the target vertex that source vertex ``i`` maps to.
        Integral floats are accepted.
    n_source, n_target : int
        Vertex counts of the source and target shapes.

    Raises
    ------
    ValueError
        With the counts, the first bad index and a suggested fix.
    """
    arr = np.asarray(t)
    if arr.ndim == 2 and 1 in arr.shape:
        arr = arr.ravel()
    if arr.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array of target vertex indices, got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError(
            f"{name} is empty, but the source shape has {n_source} vertices; "
            "a map needs one target index per source vertex"
        )
    arr = index_array(arr, name, "a map holds one target vertex index per source vertex")
    if arr.size != n_source:
        hint = ""
        if arr.size == n_target:
            hint = (
                " It has as many entries as the target has vertices: is it the map in "
                "the other direction (target -> source)? Swap source and target."
            )
        raise ValueError(
            f"{name} has {arr.size} entries but the source shape has {n_source} "
            f"vertices (the target has {n_target}).{hint}"
        )
    lo, hi = int(arr.min()), int(arr.max())
    if lo < 0:
        i = int(np.flatnonzero(arr < 0)[0])
        raise ValueError(
            f"{name} has a negative index {arr[i]} at source vertex {i}; entries must be target vertex indices "
            f"in 0..{n_target - 1}: {UNMATCHED}"
        )
    if hi >= n_target:
        i = int(np.flatnonzero(arr >= n_target)[0])
        hint = ""
        if lo >= 1 and hi == n_target:
            hint = " Every index lies in 1..n: the map looks 1-based; load it with base=1 (or subtract 1)."
        raise ValueError(
            f"{name} has index {arr[i]} at source vertex {i}, but the target shape has "
            f"{n_target} vertices (valid: 0..{n_target - 1}).{hint}"
        )
    if warn_coverage:
        hit = np.unique(arr).size
        if hit < 0.1 * n_target:
            warnings.warn(
                f"{name} reaches only {hit} of the {n_target} target vertices "
                f"({100 * hit / n_target:.1f}%); the shrink end of the spectrum will show "
                "the uncovered part of the target",
                MapWarning,
                stacklevel=2,
            )
    return arr
