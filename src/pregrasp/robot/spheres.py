"""Collision spheres derived from collision primitives, conservatively, and the check that they cover.

One geometric truth (docs/design.md §8): the URDF's collision primitives are the robot's shape.
The optimizer works with spheres, so every link's spheres are generated from its primitives such
that every point of the primitive lies inside the union of the spheres, with as few spheres as a
protrusion tolerance ``delta`` allows. The rules (each exact: a cell is inside its sphere because
its corners are):

- sphere: itself.
- cylinder of radius r and length L: n = ceil(L / s_max) spheres on the axis at the centres of n
  equal slabs (s = L / n, s_max = 2 sqrt(2 r delta + delta^2)), each of radius sqrt(r^2 + (s/2)^2),
  the distance from its centre to its slab's rim. They protrude at most delta sideways; past the
  flat ends they protrude sqrt(r^2 + (s/2)^2) - s/2 (any sphere containing a disk of radius r
  reaches at least that far past it). Where that exceeds END_TOLERANCE (a fat, short cylinder:
  a shoulder housing), each end slab is covered instead by a sphere over its central disk and a
  ring of sector spheres around it (each containing its cell's corners and outer arc), with axis
  spheres between the two end slabs; the cheapest such cover within END_TOLERANCE is kept.
- box: cells, each in the sphere through its corners (radius = the cell's half diagonal |h|). A
  cell touching the box's faces protrudes |h| minus its centre's distance to the nearest face. Two
  partitions are tried and the one with fewer spheres kept: the equal-cell nx x ny x nz grid with the
  fewest cells whose protrusion is at most delta (best for plates such as a book), and a k-d split
  that halves a cell along its longest side while it protrudes more than delta (large interior
  cells, small ones at the surface: best for bulky boxes).

Hand-written spheres (an override file) must pass :func:`coverage_gaps`, which samples every
primitive's surface and interior on a grid and reports the points no sphere of the same link contains.
"""

from __future__ import annotations

import functools
import heapq
from dataclasses import dataclass

import numpy as np
from numba import njit

SPHERE_TOLERANCE = 0.01  # m: default protrusion bound delta
END_TOLERANCE = 0.035  # m: past a cylinder's flat ends, covers may protrude this much
MAX_CELLS = 4096  # a primitive needing more spheres than this is refused (a bound on the work)


@dataclass(frozen=True)
class Cover:
    """Spheres covering one primitive, in the primitive's own frame."""

    centers: np.ndarray  # (k, 3)
    radii: np.ndarray  # (k,)
    protrusion: float  # m, the largest distance of a sphere point from the primitive


def cover_sphere(radius: float) -> Cover:
    return Cover(np.zeros((1, 3)), np.array([float(radius)]), 0.0)


def _cell_sphere(ra, rb, a0, a1, z0, z1):
    """Centre and radius of a sphere containing the cylindrical cell [ra, rb] x [a0, a1] x [z0, z1]:
    centred in the box of its extreme points, through the farthest of them (corners and outer-arc
    points; the arc between samples adds at most half a sample step)."""
    A = np.linspace(a0, a1, 33)
    pts = np.array([(rr * np.cos(a), rr * np.sin(a), z) for z in (z0, z1) for rr in (ra, rb) for a in A])
    c = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    R = float(np.linalg.norm(pts - c, axis=1).max() + rb * (a1 - a0) / 64)
    return c, R


def _capped_cylinder(radius: float, length: float, delta: float) -> Cover | None:
    """The cheapest end-capped cover of a cylinder within END_TOLERANCE (module docstring)."""
    best = None
    for t_frac in (0.15, 0.2, 0.25, 0.3):
        t = t_frac * length
        for inner in (0.3, 0.4, 0.5):
            for k in (6, 8, 10, 12):
                centers, radii = [], []
                for z0, z1 in ((-length / 2, -length / 2 + t), (length / 2 - t, length / 2)):
                    c, R = _cell_sphere(0.0, inner * radius, 0.0, 2 * np.pi, z0, z1)
                    centers.append(c)
                    radii.append(R)
                    for j in range(k):
                        c, R = _cell_sphere(
                            inner * radius, radius, 2 * np.pi * j / k, 2 * np.pi * (j + 1) / k, z0, z1
                        )
                        centers.append(c)
                        radii.append(R)
                mid = cover_cylinder(radius, length - 2 * t, delta, caps=False)
                centers = np.concatenate([np.array(centers), mid.centers])
                radii = np.concatenate([np.array(radii), mid.radii])
                rho = np.hypot(centers[:, 0], centers[:, 1])
                inner_d = np.minimum(radius - rho, length / 2 - np.abs(centers[:, 2]))
                prot = float(np.max(radii - inner_d))
                if prot <= END_TOLERANCE and (best is None or len(radii) < len(best.radii)):
                    best = Cover(centers, radii, prot)
    return best


def cover_cylinder(radius: float, length: float, delta: float = SPHERE_TOLERANCE, caps: bool = True) -> Cover:
    """Spheres covering a cylinder along z, centred at the origin (see the module docstring)."""
    s_max = 2.0 * np.sqrt(2.0 * radius * delta + delta * delta)
    n = max(1, int(np.ceil(length / s_max - 1e-12)))
    if n > MAX_CELLS:
        raise ValueError(f"a cylinder of length {length:g} m needs {n} spheres (more than {MAX_CELLS})")
    s = length / n
    z = -length / 2 + s * (np.arange(n) + 0.5)
    R = float(np.hypot(radius, s / 2))
    centers = np.column_stack([np.zeros(n), np.zeros(n), z])
    axis = Cover(centers, np.full(n, R), max(R - radius, R - s / 2))
    if caps and axis.protrusion > END_TOLERANCE:
        capped = _capped_cylinder(radius, length, delta)
        if capped is not None:
            return capped
    return axis


def box_grid(size, delta: float = SPHERE_TOLERANCE) -> tuple[int, int, int]:
    """The (nx, ny, nz) cell grid with the fewest cells whose spheres protrude at most delta."""
    size = np.asarray(size, float)
    best = None
    caps = [max(1, int(np.ceil(L / (2 * delta))) + 1) for L in size]  # h_i <= delta is always enough
    for nx in range(1, min(caps[0], MAX_CELLS) + 1):
        for ny in range(1, min(caps[1], MAX_CELLS // nx) + 1):
            for nz in range(1, min(caps[2], MAX_CELLS // (nx * ny)) + 1):
                h = size / (2 * np.array([nx, ny, nz]))
                p = np.linalg.norm(h) - h.min()
                if p <= delta + 1e-12:
                    key = (nx * ny * nz, p)
                    if best is None or key < best[0]:
                        best = (key, (nx, ny, nz))
                    break  # more cells along z only adds spheres
    if best is None:
        raise ValueError(f"a box of size {size.tolist()} m needs more than {MAX_CELLS} spheres")
    return best[1]


def _kd_cells(size: np.ndarray, delta: float) -> list[tuple[np.ndarray, np.ndarray]] | None:
    """(centre, half size) of the k-d cells of a box centred at the origin (see the module doc)."""
    H = size / 2
    out, stack = [], [(np.zeros(3), H.copy())]
    while stack:
        c, h = stack.pop()
        inner = float(np.min(H - np.abs(c)))  # the cell centre's distance to the nearest face
        if np.linalg.norm(h) - inner <= delta + 1e-12:
            out.append((c, h))
            if len(out) > MAX_CELLS:
                return None
            continue
        a = int(np.argmax(h))
        h2 = h.copy()
        h2[a] /= 2
        for s in (-1.0, 1.0):
            c2 = c.copy()
            c2[a] += s * h2[a]
            stack.append((c2, h2))
    return out


def cover_box(size, delta: float = SPHERE_TOLERANCE) -> Cover:
    """Spheres through the corners of a box's cells (box centred at the origin; module docstring)."""
    size = np.asarray(size, float)
    cands = []
    try:
        n = np.array(box_grid(size, delta))
        h = size / (2 * n)
        axes = [-size[a] / 2 + 2 * h[a] * (np.arange(n[a]) + 0.5) for a in range(3)]
        centers = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
        cands.append((centers, np.full(len(centers), np.linalg.norm(h))))
    except ValueError:
        pass
    cells = _kd_cells(size, delta)
    if cells is not None:
        cands.append((np.array([c for c, _ in cells]), np.array([np.linalg.norm(h) for _, h in cells])))
    if not cands:
        raise ValueError(f"a box of size {size.tolist()} m needs more than {MAX_CELLS} spheres")
    centers, radii = min(cands, key=lambda c: len(c[1]))
    inner = np.min(size / 2 - np.abs(centers), axis=1)
    return Cover(centers, radii, float(np.max(radii - inner)))


def cover_primitive(kind: str, dims, delta: float = SPHERE_TOLERANCE) -> Cover:
    """The cover of one primitive (its own frame); memoized by (kind, dims, delta): every robot
    load asks for the same few, and the capped cylinder's search is not free."""
    c = _cover_memo(kind, tuple(float(v) for v in dims), float(delta))
    return Cover(c.centers.copy(), c.radii.copy(), c.protrusion)


@functools.lru_cache(maxsize=1024)
def _cover_memo(kind: str, dims: tuple, delta: float) -> Cover:
    if kind == "sphere":
        return cover_sphere(dims[0])
    if kind == "cylinder":
        return cover_cylinder(dims[0], dims[1], delta)
    if kind == "box":
        return cover_box(dims, delta)
    if kind == "capsule":
        return cover_capsule(dims[0], dims[1], delta)
    raise ValueError(f"no sphere cover for primitive kind {kind!r}")


def cover_capsule(radius: float, length: float, delta: float = SPHERE_TOLERANCE) -> Cover:
    """Spheres of radius r + delta centred along a capsule's segment (z), ends included, at most
    2 sqrt((r + delta)^2 - r^2) apart: a point within r of the segment lies within r + delta of
    the nearest centre, so they cover it, each protruding exactly delta."""
    R = radius + delta
    s_max = 2.0 * np.sqrt(R * R - radius * radius)
    n = max(1, int(np.ceil(length / s_max - 1e-12)))
    if n > MAX_CELLS:
        raise ValueError(f"a capsule of length {length:g} m needs {n + 1} spheres (more than {MAX_CELLS})")
    z = np.linspace(-length / 2, length / 2, n + 1)
    return Cover(np.column_stack([np.zeros(n + 1), np.zeros(n + 1), z]), np.full(n + 1, R), delta)


def cover_in_frame(shape, T_frame_geom: np.ndarray, delta: float = SPHERE_TOLERANCE) -> Cover:
    """A shape's cover (:meth:`pregrasp.shapes.Shape.cover`) with centres in the frame the shape
    is placed in."""
    c = shape.cover(delta)
    centers = c.centers @ T_frame_geom[:3, :3].T + T_frame_geom[:3, 3]
    return Cover(centers, c.radii, c.protrusion)


def cover_geometry(g, delta: float = SPHERE_TOLERANCE) -> Cover:
    """The cover of a link's collision shape (a :class:`Geometry`) in the link frame."""
    return cover_in_frame(g.shape, g.T_link_geom, delta)


# ------------------------------------------------------------------------------------------------
# Meshes: a greedy set cover of the hull's surface and interior samples


MESH_EDGE = (
    0.005  # m (at most 0.6 delta): the hull's surface is sampled at the vertices of triangles this long
)
MESH_INTERIOR = 2.0  # x delta: its interior samples on a grid of this spacing
MESH_CANDIDATES = 1.0  # x delta: candidate centres on a grid of this spacing, and one surface sample per cell


def cover_mesh(mesh, delta: float = SPHERE_TOLERANCE) -> Cover:
    """Spheres covering a mesh's convex hull (:mod:`pregrasp.shapes`), each protruding at most
    ``delta`` beyond it, in the mesh's centred frame; memoized per mesh and delta.

    The set-cover construction of sphere trees (Bradshaw and O'Sullivan 2004, "Adaptive
    medial-axis approximation for sphere-tree construction"), with the protrusion bound as the
    radius rule:

    - A sphere centred at depth d inside a convex body protrudes at most r - d beyond it (the
      ball of radius d about the centre lies inside), so a candidate centre c gets the radius
      d(c) + delta. Candidates: an interior grid and the surface samples themselves (radius
      delta there: one per grid cell, and any sample no other candidate covers), so that every
      sample has a candidate covering it.
    - The surface is sampled at the vertices of its triangles subdivided to edges of at most
      MESH_EDGE; every surface point lies within e = MESH_EDGE / sqrt(3) of a sample. A surface
      sample counts as covered by a sphere only when it lies e inside it, so that every point of
      the surface lies inside some sphere: the cover is exact on the surface. Interior samples
      (a grid of MESH_INTERIOR delta) must lie inside a sphere.
    - Greedily, the candidate covering the most uncovered samples is taken until every sample is
      covered; each sphere's radius is then cut to what its own samples need.
    """
    return _mesh_memo(mesh, float(delta))


def triangle_grid(V: np.ndarray, F: np.ndarray, edge: float) -> np.ndarray:
    """The vertices of each triangle's regular subdivision into n^2 similar triangles, n the
    least for which every edge is at most ``edge`` long: every point of the surface is within
    edge / sqrt(3) of one of them."""
    A, B, C = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    longest = np.max(
        [np.linalg.norm(B - A, axis=1), np.linalg.norm(C - B, axis=1), np.linalg.norm(A - C, axis=1)], 0
    )
    ns = np.maximum(1, np.ceil(longest / edge - 1e-9).astype(np.int64))
    out = []
    for n in np.unique(ns):
        i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
        keep = i + j <= n
        u, v = i[keep] / n, j[keep] / n  # barycentric weights of B and C
        sel = ns == n
        a, b, c = A[sel], B[sel], C[sel]
        P = a[:, None] + u[None, :, None] * (b - a)[:, None] + v[None, :, None] * (c - a)[:, None]
        out.append(P.reshape(-1, 3))
    return np.unique(np.round(np.concatenate(out), 9), axis=0)


@njit(cache=True)
def cover_pairs_kernel(cands, radius, samples, need):
    """CSR (start (C + 1,), sample indices) of the samples each candidate sphere covers: those
    whose distance from the centre plus their ``need`` is at most the radius. ``samples`` must be
    sorted by x (only those within a radius in x are looked at)."""
    C = cands.shape[0]
    xs = samples[:, 0].copy()
    lo = np.searchsorted(xs, cands[:, 0] - radius)
    hi = np.searchsorted(xs, cands[:, 0] + radius, side="right")
    start = np.zeros(C + 1, np.int64)
    for p in range(2):  # count, then fill
        idx = np.empty(start[C], np.int64)
        for i in range(C):
            n = start[i]
            for k in range(lo[i], hi[i]):
                reach = radius[i] - need[k]
                if reach < 0.0:
                    continue
                dx = samples[k, 0] - cands[i, 0]
                dy = samples[k, 1] - cands[i, 1]
                dz = samples[k, 2] - cands[i, 2]
                if dx * dx + dy * dy + dz * dz <= reach * reach:
                    if p == 1:
                        idx[n] = k
                    n += 1
            if p == 0:
                start[i + 1] = n - start[i]
        if p == 0:
            start = np.cumsum(start)
    return start, idx


@functools.lru_cache(maxsize=512)
def _mesh_memo(mesh, delta: float) -> Cover:
    edge = min(MESH_EDGE, 0.6 * delta)
    surf = triangle_grid(mesh.hull_vertices, mesh.hull_faces, edge)
    e = edge / np.sqrt(3.0)
    grid = _grid(mesh.half, MESH_INTERIOR * delta)
    inner = grid[mesh.depth(grid) > 0]
    samples = np.concatenate([surf, inner])
    need = np.concatenate([np.full(len(surf), e), np.zeros(len(inner))])  # how far inside a sphere
    order = np.argsort(samples[:, 0], kind="stable")  # the kernel's x-sorted order
    samples, need = np.ascontiguousarray(samples[order]), need[order]
    step = MESH_CANDIDATES * delta
    grid = _grid(mesh.half, step)
    _, one = np.unique(np.floor(surf / step).astype(np.int64), axis=0, return_index=True)
    cands = np.concatenate([grid[mesh.depth(grid) > 0], surf[one]])

    def coverage(cands: np.ndarray) -> list[np.ndarray]:  # per candidate: the samples it covers
        radius = np.maximum(mesh.depth(cands), 0.0) + delta
        start, idx = cover_pairs_kernel(cands, radius, samples, need)
        return [idx[start[i] : start[i + 1]] for i in range(len(cands))]

    rows = coverage(cands)
    seen = np.zeros(len(samples), bool)
    seen[np.concatenate(rows)] = True
    alone = np.flatnonzero(~seen)  # samples no candidate covers: their own candidates
    if len(alone):
        cands = np.concatenate([cands, samples[alone]])
        rows += coverage(samples[alone])
    # lazy greedy (gains only fall): a candidate whose recounted gain still tops the heap is taken
    uncovered = np.ones(len(samples), bool)
    owner = np.full(len(samples), -1)
    chosen: list[int] = []
    heap = [(-len(r), i) for i, r in enumerate(rows)]
    heapq.heapify(heap)
    left = len(samples)
    while left:
        _, i = heapq.heappop(heap)
        got = rows[i][uncovered[rows[i]]]
        if heap and len(got) < -heap[0][0]:
            heapq.heappush(heap, (-len(got), i))
            continue
        owner[got] = len(chosen)
        uncovered[got] = False
        left -= len(got)
        chosen.append(i)
    centers = cands[chosen]
    radii = np.zeros(len(chosen))
    dist = np.linalg.norm(samples - centers[owner], axis=1) + need
    np.maximum.at(radii, owner, dist)
    radii = np.maximum(radii, 1e-4)
    prot = float(np.max(radii - mesh.depth(centers)))
    return Cover(centers, radii, prot)


# ------------------------------------------------------------------------------------------------
# Sampling primitives, for the coverage check


def primitive_samples(shape, spacing: float = 0.003) -> np.ndarray:
    """Points (P, 3) on the surface and in the interior of a shape (:class:`pregrasp.shapes.Shape`)
    centred at its origin: a grid of the given spacing through the solid plus a finer grid on its
    boundary (corners, edges and rims included). A mesh: its hull's surface sampled at that
    spacing (uniformly, seeded) and its vertices, and the interior grid inside the hull."""
    kind, dims, mesh = shape.kind, shape.dims, shape.mesh
    if kind == "mesh":
        import trimesh

        hull = trimesh.Trimesh(mesh.hull_vertices, mesh.hull_faces, process=False)
        n = max(200, int(np.ceil(hull.area / spacing**2)))
        surf, _ = trimesh.sample.sample_surface(hull, n, seed=0)
        g = _grid(mesh.half, spacing * 2)
        return np.concatenate([surf, mesh.vertices, g[mesh.depth(g) > 0]])
    if kind == "sphere":
        r = dims[0]
        n = max(8, int(np.ceil(np.pi * r / spacing)))
        th, ph = np.meshgrid(np.linspace(0, np.pi, n), np.linspace(0, 2 * np.pi, 2 * n), indexing="ij")
        surf = r * np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1).reshape(-1, 3)
        g = _grid(np.full(3, r), spacing)
        return np.concatenate([surf, g[np.linalg.norm(g, axis=1) <= r]])
    if kind == "capsule":
        r, L = dims
        g = _grid(np.array([r, r, L / 2 + r]), spacing)
        inside = g[
            np.linalg.norm(
                g - np.column_stack([0 * g[:, 0], 0 * g[:, 0], np.clip(g[:, 2], -L / 2, L / 2)]), axis=1
            )
            <= r
        ]
        n = max(8, int(np.ceil(np.pi * r / spacing)))
        th, ph = np.meshgrid(np.linspace(0, np.pi, n), np.linspace(0, 2 * np.pi, 2 * n), indexing="ij")
        u = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1).reshape(-1, 3)
        nz = max(2, int(np.ceil(L / spacing)) + 1)
        a, z = np.meshgrid(np.linspace(0, 2 * np.pi, 2 * n, endpoint=False), np.linspace(-L / 2, L / 2, nz))
        side = np.stack([r * np.cos(a), r * np.sin(a), z], -1).reshape(-1, 3)
        caps = np.concatenate([r * u[u[:, 2] >= 0] + [0, 0, L / 2], r * u[u[:, 2] <= 0] - [0, 0, L / 2]])
        return np.concatenate([inside, side, caps])
    if kind == "cylinder":
        r, L = dims
        g = _grid(np.array([r, r, L / 2]), spacing)
        inside = g[np.hypot(g[:, 0], g[:, 1]) <= r]
        na = max(12, int(np.ceil(2 * np.pi * r / spacing)))
        nz = max(2, int(np.ceil(L / spacing)) + 1)
        a, z = np.meshgrid(np.linspace(0, 2 * np.pi, na, endpoint=False), np.linspace(-L / 2, L / 2, nz))
        side = np.stack([r * np.cos(a), r * np.sin(a), z], -1).reshape(-1, 3)
        caps = inside.copy()
        caps[:, 2] = np.where(caps[:, 2] >= 0, L / 2, -L / 2)
        return np.concatenate([inside, side, caps])
    h = np.asarray(dims, float) / 2
    g = _grid(h, spacing)
    faces = []
    for a in range(3):
        for s in (-1.0, 1.0):
            f = _grid(h, spacing / 2)
            f[:, a] = s * h[a]
            faces.append(f)
    return np.concatenate([g, *faces])


def _grid(h: np.ndarray, spacing: float) -> np.ndarray:
    axes = [np.linspace(-h[a], h[a], max(2, int(np.ceil(2 * h[a] / spacing)) + 1)) for a in range(3)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)


@dataclass(frozen=True)
class CoverageGap:
    link: str
    point: np.ndarray  # in the link frame
    gap: float  # m: how far the point lies outside every sphere of the link


def coverage_gaps(geometry, spheres, spacing: float = 0.003, tolerance: float = 1e-9) -> list[CoverageGap]:
    """For every link with collision geometry, the worst sampled point of its primitives that no
    sphere of the same link contains (one entry per uncovered link; empty when all are covered).

    ``geometry``: objects with ``link``, ``kind``, ``dims``, ``T_link_geom``; ``spheres``: objects
    with ``link``, ``center`` (link frame) and ``radius``."""
    by_link: dict[str, list] = {}
    for s in spheres:
        by_link.setdefault(s.link, []).append(s)
    out = []
    worst: dict[str, CoverageGap] = {}
    for g in geometry:
        P = primitive_samples(g.shape, spacing) @ g.T_link_geom[:3, :3].T + g.T_link_geom[:3, 3]
        ss = by_link.get(g.link, [])
        if not ss:
            gap = CoverageGap(g.link, P[0], np.inf)
        else:
            C = np.array([s.center for s in ss])
            R = np.array([s.radius for s in ss])
            d = np.full(len(P), np.inf)
            for c, r in zip(C, R, strict=True):  # spheres are few: loop over them, vectorize points
                d = np.minimum(d, np.linalg.norm(P - c, axis=1) - r)
            i = int(np.argmax(d))
            gap = CoverageGap(g.link, P[i], float(d[i]))
        if gap.gap > tolerance and (g.link not in worst or gap.gap > worst[g.link].gap):
            worst[g.link] = gap
    out = sorted(worst.values(), key=lambda w: -w.gap)
    return out
