"""The exact checker's broad phase: lower bounds on the signed distance of body pairs along a motion.

Every body is a coal shape centred on its frame: a box (half extents), a cylinder (radius,
half length along z), a sphere, or a mesh's convex hull, bounded by its box (centred on its frame:
:mod:`pregrasp.shapes`). For a pair at one check point the bound is the largest of

- the gap of their bounding spheres (centre distance minus both radii);
- for a sphere and a box or cylinder: the sphere's signed distance to the box, or to the
  cylinder's bounding box (exact for a box: outside, the centre's distance to the box minus the
  radius; inside, minus the distance to the nearest face and the radius);
- for two boxes or cylinders: the smaller one's bounding sphere against the other's box, and where
  that does not reach ``margin``, the largest separation of their boxes' projections on the 15
  separating axes (the 3 + 3 face normals and the 9 edge cross products). A projection is
  1-Lipschitz, so each axis's gap bounds the distance from below; for overlapping convex sets the
  penetration depth is the smallest overlap over all directions, so the bound holds inside too
  (and for two boxes it is the penetration depth itself, the separating axis theorem).

A cylinder or a hull is bounded by its box: a body's bound against a superset is a bound against
the body (a hull's penetration depth is coal's EPA on the hull itself).
Where a pair with a cylinder may overlap (a bound below 0) the bound is -inf: coal, the judge,
reports a cylinder's penetration deeper than it is (a sphere inside a cylinder: up to 23 cm deeper
in 3000 random trials), so no bound can stand in for coal's value there.

Along a motion no point of a body moves more than ``delta`` (the pair's, per check step: the
motion resolution for a moving body against a static one, twice it for two moving bodies) between
consecutive check points, so a pair's signed distance changes by at most ``delta`` per step: a
bound ``lb`` at check point m bounds every later point m + j by ``lb - j * delta``. Where that
stays above ``margin`` those points are not evaluated again; a pair of ``delta`` 0 (an object at
rest against the static world, a held object against the hand) is evaluated once.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .shapes import BOX, CAPSULE, CYLINDER, MESH, SPHERE, box_sdf


def shape_arrays(geoms) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The kernel's description of coal primitives: kind (N,), the half extents of each one's
    bounding box in its frame (N, 3) (a sphere's radius thrice) and its bounding sphere's radius
    (N,)."""
    import coal

    kind, half = [], []
    for g in geoms:
        if isinstance(g, coal.Box):
            kind.append(BOX)
            half.append(np.asarray(g.halfSide, float))
        elif isinstance(g, coal.Cylinder):
            kind.append(CYLINDER)
            half.append(np.array([g.radius, g.radius, g.halfLength]))
        elif isinstance(g, coal.Sphere):
            kind.append(SPHERE)
            half.append(np.full(3, float(g.radius)))
        elif isinstance(g, coal.Capsule):  # bounded by its box (as a hull is)
            kind.append(CAPSULE)
            half.append(np.array([g.radius, g.radius, g.halfLength + g.radius]))
        elif isinstance(g, coal.ConvexBase):
            g.computeLocalAABB()
            lo, hi = np.asarray(g.aabb_local.min_), np.asarray(g.aabb_local.max_)
            if np.max(np.abs(lo + hi)) > 1e-9:
                raise ValueError("a hull must be centred on its frame (pregrasp.shapes)")
            kind.append(MESH)
            half.append(0.5 * (hi - lo))
        else:
            raise TypeError(f"no broad-phase bound for {type(g).__name__}")
    half = np.array(half, float).reshape(-1, 3)
    radius = np.where(np.array(kind) == SPHERE, half[:, 0], np.linalg.norm(half, axis=1))
    radius = np.where(np.array(kind) == CYLINDER, np.hypot(half[:, 0], half[:, 2]), radius)
    return np.array(kind, np.int64), half, radius


@njit(cache=True)
def _sphere_box(c, r, T, h) -> float:
    """Signed distance from a sphere (centre c, radius r) to the box of half extents h at pose T."""
    l0 = l1 = l2 = 0.0
    for i in range(3):
        v = c[i] - T[i, 3]
        l0 += T[i, 0] * v
        l1 += T[i, 1] * v
        l2 += T[i, 2] * v
    return box_sdf(l0, l1, l2, h[0], h[1], h[2]) - r


@njit(cache=True)
def _axis_gap(u0, u1, u2, t, A, ha, B, hb) -> float:
    """Separation of the projections of boxes A and B (poses, half extents) on the unit axis u;
    t = B's centre minus A's."""
    ra = 0.0
    rb = 0.0
    for k in range(3):
        ra += ha[k] * abs(A[0, k] * u0 + A[1, k] * u1 + A[2, k] * u2)
        rb += hb[k] * abs(B[0, k] * u0 + B[1, k] * u1 + B[2, k] * u2)
    return abs(t[0] * u0 + t[1] * u1 + t[2] * u2) - ra - rb


@njit(cache=True)
def _box_box(A, ha, B, hb) -> float:
    """The largest separation of two boxes over the 15 separating axes."""
    t = np.empty(3)
    for i in range(3):
        t[i] = B[i, 3] - A[i, 3]
    best = -np.inf
    for i in range(3):
        best = max(best, _axis_gap(A[0, i], A[1, i], A[2, i], t, A, ha, B, hb))
        best = max(best, _axis_gap(B[0, i], B[1, i], B[2, i], t, A, ha, B, hb))
    for i in range(3):
        for j in range(3):
            u0 = A[1, i] * B[2, j] - A[2, i] * B[1, j]
            u1 = A[2, i] * B[0, j] - A[0, i] * B[2, j]
            u2 = A[0, i] * B[1, j] - A[1, i] * B[0, j]
            n = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
            if n > 1e-6:
                best = max(best, _axis_gap(u0 / n, u1 / n, u2 / n, t, A, ha, B, hb))
    return best


@njit(cache=True)
def pair_bound(Ta, ka, ha, ra, Tb, kb, hb, rb, margin) -> float:
    """A lower bound on the signed distance of bodies a and b (module docstring); the bounding
    spheres' gap alone where it already reaches ``margin``."""
    dx = Tb[0, 3] - Ta[0, 3]
    dy = Tb[1, 3] - Ta[1, 3]
    dz = Tb[2, 3] - Ta[2, 3]
    g = math.sqrt(dx * dx + dy * dy + dz * dz) - ra - rb
    if g >= margin or (ka == SPHERE and kb == SPHERE):
        return g
    if ka == SPHERE:
        g = max(g, _sphere_box(Ta[:3, 3], ra, Tb, hb))
    elif kb == SPHERE:
        g = max(g, _sphere_box(Tb[:3, 3], rb, Ta, ha))
    else:
        # the smaller body's bounding sphere against the other's box first: cheaper, often enough
        s = _sphere_box(Ta[:3, 3], ra, Tb, hb) if ra <= rb else _sphere_box(Tb[:3, 3], rb, Ta, ha)
        g = max(g, s)
        if g < margin:
            g = max(g, _box_box(Ta, ha, Tb, hb))
    if g < 0.0 and (ka == CYLINDER or kb == CYLINDER):
        return -np.inf  # coal's penetration depth of a cylinder exceeds the true one: coal decides
    return g


@njit(cache=True)
def pair_bounds_kernel(T_dyn, T_sta, pa, pb, kind, half, radius, delta, margin, out):
    """Bounds ``out`` (M, P) for pairs (pa[p], pb[p]) of bodies over M check points.

    Bodies 0..ND-1 are dynamic, at T_dyn (M, ND, 4, 4); bodies ND.. are static, at T_sta (NS, 4,
    4). ``kind`` (NB,): BOX, CYLINDER or SPHERE; ``half`` (NB, 3) the box's half extents (a
    cylinder's bounding box, a sphere's radius thrice); ``radius`` (NB,) the bounding sphere's.
    ``delta`` (P,): the most the pair's distance changes per check step (0: constant). Points a
    bound skips hold ``lb - j * delta`` (>= margin); a constant pair's later points hold +inf."""
    M = out.shape[0]
    ND = T_dyn.shape[1]
    for p in range(len(pa)):
        a = pa[p]
        b = pb[p]
        m = 0
        while m < M:
            Ta = T_dyn[m, a] if a < ND else T_sta[a - ND]
            Tb = T_dyn[m, b] if b < ND else T_sta[b - ND]
            lb = pair_bound(Ta, kind[a], half[a], radius[a], Tb, kind[b], half[b], radius[b], margin)
            out[m, p] = lb
            dp = delta[p]
            if dp <= 0.0:
                for j in range(m + 1, M):
                    out[j, p] = np.inf
                break
            k = 0
            if lb >= margin + dp:
                k = int((lb - margin) / dp)
                for j in range(1, k + 1):
                    if m + j < M:
                        out[m + j, p] = lb - j * dp
            m += k + 1


def step_bound(T: np.ndarray, radius: np.ndarray) -> float:
    """The most any point of bodies at poses T (M, D, 4, 4) -- D bodies over M samples, bounding
    radii (D,) -- moves between consecutive samples: centre displacement plus rotation angle times
    radius (1.0 for a single sample: nothing follows it)."""
    if len(T) < 2:
        return 1.0
    dc = np.linalg.norm(np.diff(T[:, :, :3, 3], axis=0), axis=-1)
    tr = np.einsum("mdji,mdji->md", T[:-1, :, :3, :3], T[1:, :, :3, :3])  # trace(R_a^T R_b)
    ang = np.arccos(np.clip((tr - 1.0) / 2.0, -1.0, 1.0))
    return max(float((dc + ang * radius).max()), 1e-9)


def closest_to_static(dyn_geoms, T_dyn, static_geoms, static_T, static_tf, shapes, below=np.inf):
    """The closest pair of moving and static bodies: coal geometries ``dyn_geoms`` at poses T_dyn
    (M, D, 4, 4) and ``static_geoms`` at static_T (S, 4, 4) (their coal transforms ``static_tf``);
    ``shapes``: :func:`shape_arrays` of both lists, dynamic first. Returns (distance, sample,
    dynamic body, static body), where the distance is below ``below`` ((inf, -1, -1, -1)
    elsewhere): the kernel bounds every pair at every sample, carried between samples by
    :func:`step_bound`; coal computes the pairs whose bound is below ``below``, closest bound first,
    until no bound left is below the closest distance found."""
    import coal

    from .exact import coal_tf

    M, D = T_dyn.shape[:2]
    S = len(static_geoms)
    best = (np.inf, -1, -1, -1)
    if not S or not M or not D:
        return best
    T_dyn = np.ascontiguousarray(T_dyn, float)
    pa, pb = (a.ravel() for a in np.meshgrid(np.arange(D), D + np.arange(S), indexing="ij"))
    delta = np.full(D * S, step_bound(T_dyn, shapes[2][:D]))
    lb = np.empty((M, D * S))
    pair_bounds_kernel(T_dyn, static_T, pa, pb, *shapes, delta, float(below), lb)
    flat = lb.reshape(-1)
    cand = np.flatnonzero(flat < below)
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    for idx in cand[np.argsort(flat[cand], kind="stable")]:
        if flat[idx] >= best[0]:
            break  # every remaining pair is at least this far
        m, k = divmod(int(idx), D * S)
        i, j = divmod(k, S)
        res.clear()
        d = coal.distance(dyn_geoms[i], coal_tf(T_dyn[m, i]), static_geoms[j], static_tf[j], req, res)
        if d < best[0]:
            best = (float(d), m, i, j)
    return best if best[0] < below else (np.inf, -1, -1, -1)
