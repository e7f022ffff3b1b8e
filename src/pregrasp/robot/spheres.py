"""Collision spheres derived from collision primitives, conservatively, and the check that they cover.

One geometric truth (DESIGN.md section 8): the URDF's collision primitives are the robot's shape.
The optimizer works with spheres, so every link's spheres are generated from its primitives such
that every point of the primitive lies inside the union of the spheres, with as few spheres as a
protrusion tolerance ``delta`` allows. The rules (each exact: a cell is inside its sphere because
its corners are):

- sphere: itself.
- cylinder of radius r and length L: n = ceil(L / s_max) spheres on the axis at the centres of n
  equal slabs (s = L / n, s_max = 2 sqrt(2 r delta + delta^2)), each of radius sqrt(r^2 + (s/2)^2),
  the distance from its centre to its slab's rim. They protrude at most delta sideways; past the
  flat ends they protrude sqrt(r^2 + (s/2)^2) - s/2 (any sphere containing a disk of radius r
  reaches at least that far past it).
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

from dataclasses import dataclass

import numpy as np

SPHERE_TOLERANCE = 0.01  # m: default protrusion bound delta
MAX_CELLS = 4096  # a primitive needing more spheres than this is refused (a bound on the work)


@dataclass(frozen=True)
class Cover:
    """Spheres covering one primitive, in the primitive's own frame."""

    centers: np.ndarray  # (k, 3)
    radii: np.ndarray  # (k,)
    protrusion: float  # m, the largest distance of a sphere point from the primitive


def cover_sphere(radius: float) -> Cover:
    return Cover(np.zeros((1, 3)), np.array([float(radius)]), 0.0)


def cover_cylinder(radius: float, length: float, delta: float = SPHERE_TOLERANCE) -> Cover:
    """Spheres on the axis (z) of a cylinder centred at the origin (see the module docstring)."""
    s_max = 2.0 * np.sqrt(2.0 * radius * delta + delta * delta)
    n = max(1, int(np.ceil(length / s_max - 1e-12)))
    if n > MAX_CELLS:
        raise ValueError(f"a cylinder of length {length:g} m needs {n} spheres (more than {MAX_CELLS})")
    s = length / n
    z = -length / 2 + s * (np.arange(n) + 0.5)
    R = float(np.hypot(radius, s / 2))
    centers = np.column_stack([np.zeros(n), np.zeros(n), z])
    return Cover(centers, np.full(n, R), max(R - radius, R - s / 2))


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
    if kind == "sphere":
        return cover_sphere(dims[0])
    if kind == "cylinder":
        return cover_cylinder(dims[0], dims[1], delta)
    if kind == "box":
        return cover_box(dims, delta)
    raise ValueError(f"no sphere cover for primitive kind {kind!r}")


def cover_in_frame(kind: str, dims, T_frame_geom: np.ndarray, delta: float = SPHERE_TOLERANCE) -> Cover:
    """A primitive's cover with centres in the frame the primitive is placed in."""
    c = cover_primitive(kind, dims, delta)
    centers = c.centers @ T_frame_geom[:3, :3].T + T_frame_geom[:3, 3]
    return Cover(centers, c.radii, c.protrusion)


# ------------------------------------------------------------------------------------------------
# Sampling primitives, for the coverage check


def primitive_samples(kind: str, dims, spacing: float = 0.003) -> np.ndarray:
    """Points (P, 3) on the surface and in the interior of a primitive centred at its origin:
    a grid of the given spacing through the solid plus a finer grid on its boundary (corners,
    edges and rims included)."""
    if kind == "sphere":
        r = dims[0]
        n = max(8, int(np.ceil(np.pi * r / spacing)))
        th, ph = np.meshgrid(np.linspace(0, np.pi, n), np.linspace(0, 2 * np.pi, 2 * n), indexing="ij")
        surf = r * np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1).reshape(-1, 3)
        g = _grid(np.full(3, r), spacing)
        return np.concatenate([surf, g[np.linalg.norm(g, axis=1) <= r]])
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
        P = primitive_samples(g.kind, g.dims, spacing) @ g.T_link_geom[:3, :3].T + g.T_link_geom[:3, 3]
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
