"""Shape kinds, their one integer code, and collision meshes.

Every backend names a shape's kind by one code: the optimizer's numba kernels
(:mod:`pregrasp.scene.collision`), the exact checker's broad phase (:mod:`pregrasp.broad_phase`)
and the robot's geometry (:class:`pregrasp.robot.model.Geometry`, by name).

A collision mesh (STL, OBJ, DAE, PLY, read by trimesh) is checked as its **convex hull**: the hull
contains the mesh, so every clearance measured to the hull is at most the mesh's (conservative),
and coal's GJK/EPA gives the hull's signed distance, penetration included (coal's BVH models give
an unsigned distance to the surface: a body wholly inside a BVH mesh reads as clear). Where a
mesh is not convex the hull over-approximates it; :attr:`Mesh.hull_ratio` says by how much (the
Panda's collision meshes: 1.00; the UR5's upper arm: 1.46, the hull closing over the space
between its two joint housings). The sphere cover (:func:`pregrasp.robot.spheres.cover_mesh`)
covers the hull, so it covers the mesh.

A mesh is placed in a frame centred on its hull's bounding box (``centre`` in the file's frame),
so that, like every primitive, it is centred on its frame.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

BOX, SPHERE, CYLINDER, MESH, CAPSULE = 0, 1, 2, 3, 4


@njit(cache=True, inline="always")
def box_sdf(lx, ly, lz, hx, hy, hz):
    """The box's exact signed distance: the one formula every kernel uses. (lx, ly, lz): a point
    in the box's frame (centred); (hx, hy, hz): its half extents."""
    qx = abs(lx) - hx
    qy = abs(ly) - hy
    qz = abs(lz) - hz
    ox = max(qx, 0.0)
    oy = max(qy, 0.0)
    oz = max(qz, 0.0)
    return np.sqrt(ox * ox + oy * oy + oz * oz) + min(max(qx, max(qy, qz)), 0.0)


@njit(cache=True, inline="always")
def cylinder_sdf(lx, ly, lz, radius, half_length):
    """The cylinder's exact signed distance (axis z, centred): the one formula every kernel uses."""
    qr = np.sqrt(lx * lx + ly * ly) - radius
    qz = abs(lz) - half_length
    orr = max(qr, 0.0)
    oz = max(qz, 0.0)
    return np.sqrt(orr * orr + oz * oz) + min(max(qr, qz), 0.0)


@dataclass(frozen=True, eq=False)
class Mesh:
    """A collision mesh scaled, with its convex hull; both in the frame centred on the hull's
    bounding box (``centre``: that centre in the mesh file's frame, scaled)."""

    file: Path
    scale: tuple[float, float, float]
    vertices: np.ndarray  # (V, 3) the mesh itself
    faces: np.ndarray  # (F, 3) int
    hull_vertices: np.ndarray  # (H, 3)
    hull_faces: np.ndarray  # (G, 3) int
    equations: np.ndarray  # (E, 4) unit outward normal n and offset d: n . x + d <= 0 inside the hull
    centre: np.ndarray  # (3,)
    half: np.ndarray  # (3,) the hull's bounding box half extents
    volume: float  # the mesh's (0 when it does not enclose a volume)
    hull_volume: float

    @property
    def hull_ratio(self) -> float:
        """How much the hull over-approximates the mesh (hull volume / mesh volume; inf for an
        open mesh)."""
        return self.hull_volume / self.volume if self.volume > 0 else float("inf")

    def depth(self, points: np.ndarray) -> np.ndarray:
        """Signed depth of points inside the hull (positive inside: the distance to its surface;
        negative outside: a lower bound on minus the distance, exact off edges and corners)."""
        P = np.asarray(points, float).reshape(-1, 3)
        return -np.max(P @ self.equations[:, :3].T + self.equations[:, 3], axis=1)


def load_mesh(path: str | Path, scale=(1.0, 1.0, 1.0)) -> Mesh:
    """Read and scale a mesh file, and build its hull (memoized by file content and scale).
    Raises ValueError with the reason when the file is not a usable mesh."""
    path = Path(path)
    st = path.stat()
    return _load_mesh(str(path.resolve()), st.st_mtime_ns, st.st_size, tuple(float(s) for s in scale))


@functools.lru_cache(maxsize=256)
def _load_mesh(path: str, mtime_ns: int, size: int, scale: tuple) -> Mesh:
    import trimesh
    from scipy.spatial import ConvexHull, QhullError

    try:
        m = trimesh.load(path, force="mesh", process=True)
    except Exception as e:  # trimesh raises many kinds for a bad file
        raise ValueError(f"is not a readable mesh ({type(e).__name__}: {e})") from None
    if not isinstance(m, trimesh.Trimesh) or len(m.faces) == 0:
        raise ValueError("holds no triangles")
    V = np.asarray(m.vertices, float) * np.asarray(scale, float)
    if not np.all(np.isfinite(V)):
        raise ValueError("has vertices that are not finite")
    try:
        hull = ConvexHull(V)
    except QhullError:
        raise ValueError("is flat (no volume: its convex hull is degenerate)") from None
    lo, hi = V[hull.vertices].min(axis=0), V[hull.vertices].max(axis=0)
    centre = 0.5 * (lo + hi)
    Vc = V - centre
    eq = hull.equations.copy()
    eq[:, 3] += eq[:, :3] @ centre  # the same planes in the centred frame
    used = np.unique(hull.simplices)
    remap = np.full(len(V), -1)
    remap[used] = np.arange(len(used))
    flip = np.linalg.det(np.diag(np.sign(scale))) < 0  # a mirroring scale turns the faces inside out
    faces = np.asarray(m.faces)[:, ::-1] if flip else np.asarray(m.faces)
    return Mesh(
        Path(path),
        scale,
        Vc,
        faces.astype(np.int64),
        Vc[used],
        remap[_outward(hull)].astype(np.int64),
        eq,
        centre,
        0.5 * (hi - lo),
        float(abs(m.volume * np.prod(scale))) if m.is_watertight else 0.0,
        float(hull.volume),
    )


def _outward(hull) -> np.ndarray:
    """The hull's triangles, wound counter-clockwise seen from outside."""
    tri = hull.simplices.copy()
    P = hull.points
    n = np.cross(P[tri[:, 1]] - P[tri[:, 0]], P[tri[:, 2]] - P[tri[:, 0]])
    wrong = np.einsum("ij,ij->i", n, hull.equations[:, :3]) < 0
    tri[wrong] = tri[wrong][:, ::-1]
    return tri


def _coal_arrays(V: np.ndarray, F: np.ndarray):
    import coal

    pts = coal.StdVec_Vec3s()
    pts.extend([np.array(v, float) for v in V])
    tris = coal.StdVec_Triangle()
    tris.extend([coal.Triangle(int(a), int(b), int(c)) for a, b, c in F])
    return pts, tris


@functools.lru_cache(maxsize=512)
def mesh_coal(mesh: Mesh):
    """The hull as a coal convex shape (centred frame), built once per mesh."""
    import coal

    return coal.Convex(*_coal_arrays(mesh.hull_vertices, mesh.hull_faces))


def mesh_bvh(mesh: Mesh):
    """The mesh itself as a coal BVH model (centred frame): an oracle for tests, never a checker
    (its distance is unsigned; module docstring)."""
    import coal

    bvh = coal.BVHModelOBBRSS()
    bvh.beginModel(len(mesh.faces), len(mesh.vertices))
    bvh.addSubModel(*_coal_arrays(mesh.vertices, mesh.faces))
    bvh.endModel()
    return bvh


KINDS = {"box": BOX, "sphere": SPHERE, "cylinder": CYLINDER, "capsule": CAPSULE, "mesh": MESH}


@dataclass(frozen=True, eq=False)
class Shape:
    """One collision shape in its own frame, centred on it: the one description every backend
    derives its own from (the exact check's coal shape, the sphere cover, the broad phase's box,
    MuJoCo's geom, the top views' outline, the plan file's entry).

    ``kind``: 'box' (``dims`` its full sizes), 'cylinder' (radius, length, along z), 'capsule'
    (radius, length of its axis segment, along z: the points within radius of the segment),
    'sphere' (radius,) or 'mesh' (``dims`` the file's scale; ``mesh`` the mesh and its hull,
    which every backend uses)."""

    kind: str
    dims: tuple
    mesh: Mesh | None = None

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"unknown shape kind {self.kind!r}: one of {', '.join(KINDS)}")
        if (self.kind == "mesh") != (self.mesh is not None):
            raise ValueError("a mesh shape, and only a mesh shape, carries its mesh")

    @property
    def code(self) -> int:
        """The kind's integer code (BOX, SPHERE, CYLINDER, MESH) the kernels use."""
        return KINDS[self.kind]

    @property
    def half(self) -> np.ndarray:
        """Half extents of its bounding box (its frame)."""
        d = np.asarray(self.dims, float)
        if self.kind == "box":
            return d / 2
        if self.kind == "sphere":
            return np.full(3, d[0])
        if self.kind == "cylinder":
            return np.array([d[0], d[0], d[1] / 2])
        if self.kind == "capsule":
            return np.array([d[0], d[0], d[1] / 2 + d[0]])
        return np.asarray(self.mesh.half, float)

    @property
    def volume(self) -> float:
        d = np.asarray(self.dims, float)
        if self.kind == "box":
            return float(np.prod(d))
        if self.kind == "sphere":
            return float(4 / 3 * np.pi * d[0] ** 3)
        if self.kind == "cylinder":
            return float(np.pi * d[0] ** 2 * d[1])
        if self.kind == "capsule":
            return float(np.pi * d[0] ** 2 * d[1] + 4 / 3 * np.pi * d[0] ** 3)
        return self.mesh.hull_volume

    def hull_points(self, n_rim: int = 16) -> np.ndarray:
        """Points (P, 3) whose convex hull contains the shape: a box's corners, polygons
        circumscribing a cylinder's rims (and a sphere's equator, with its poles' caps), a mesh's
        hull vertices."""
        if self.kind == "mesh":
            return self.mesh.hull_vertices
        if self.kind == "box":
            h = self.half
            return np.array([[x, y, z] for x in (-h[0], h[0]) for y in (-h[1], h[1]) for z in (-h[2], h[2])])
        r = float(self.dims[0]) / np.cos(np.pi / n_rim)  # circumscribed polygon
        a = np.linspace(0, 2 * np.pi, n_rim, endpoint=False)
        ring = np.stack([r * np.cos(a), r * np.sin(a), np.zeros(n_rim)], 1)
        z = self.half[2]  # a sphere, a capsule: a prism around it, its rims at the poles' height
        return np.concatenate([ring + [0, 0, -z], ring + [0, 0, z]])

    def coal(self):
        """The exact checkers' coal shape (a mesh: its hull, :func:`mesh_coal`)."""
        import coal

        d = [float(v) for v in self.dims]
        if self.kind == "box":
            return coal.Box(*d)
        if self.kind == "cylinder":
            return coal.Cylinder(d[0], d[1])
        if self.kind == "sphere":
            return coal.Sphere(d[0])
        if self.kind == "capsule":
            return coal.Capsule(d[0], d[1])
        return mesh_coal(self.mesh)

    def cover(self, delta: float):
        """Its sphere cover in its frame (:mod:`pregrasp.robot.spheres`): every point inside a
        sphere, no sphere protruding more than ``delta``."""
        from .robot.spheres import cover_mesh, cover_primitive

        return (
            cover_mesh(self.mesh, delta)
            if self.kind == "mesh"
            else cover_primitive(self.kind, self.dims, delta)
        )

    def mjcf(self, asset: str = "") -> str:
        """Its MuJoCo geom's type and size attributes (a mesh: the hull asset named ``asset``)."""
        d = np.asarray(self.dims, float)
        if self.kind == "box":
            h = d / 2
            return f'type="box" size="{h[0]:.9g} {h[1]:.9g} {h[2]:.9g}"'
        if self.kind == "cylinder":
            return f'type="cylinder" size="{d[0]:.9g} {d[1] / 2:.9g}"'
        if self.kind == "sphere":
            return f'type="sphere" size="{d[0]:.9g}"'
        if self.kind == "capsule":
            return f'type="capsule" size="{d[0]:.9g} {d[1] / 2:.9g}"'
        return f'type="mesh" mesh="{asset}"'

    def to_dict(self) -> dict:
        """As plan-file data: ``type`` and ``dims`` (a mesh: its file and scale too)."""
        out = {"type": self.kind, "dims": [float(v) for v in self.dims]}
        if self.mesh is not None:
            out.update(file=str(self.mesh.file), scale=list(self.mesh.scale))
        return out
