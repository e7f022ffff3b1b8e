"""Trajectory costs. Each returns (value, gradient over all waypoints (N, D)); weights are
applied by the caller (the problem's list of terms). Adding a cost is one function here and one
line in :class:`~pregrasp.chomp.problem.TransportProblem`'s term list.

Obstacle cost (9), per body sphere u with centre x_u, clearance d = sdf(x_u) - r and margin eps:

    c(d) = -d + eps/2              (d < 0)
           (d - eps)^2 / (2 eps)   (0 <= d <= eps)
           0                       (d > eps)

    f_obs = integral sum_u c(x_u) w(x_u') dt,   w(v) = sqrt(|v|^2 + s0^2)

The velocity weighting w makes the cost invariant to re-timing; s0 (m per unit time, default
0.02) keeps a sphere that happens to be at rest still repelled (s0 = 0 is CHOMP's |x'|). We use the
*functional* gradient (8) of that integral, with one w factor (the original code carried one more):

    grad_u = J_u^T w [ P grad c - c kappa ],  P = I - x' x'^T / w^2,  kappa = P x'' / w^2

with x' and x'' by central differences (one-sided at the ends). It is the Euler-Lagrange
derivative of the continuous functional, so it matches finite differences of the discretized
sum up to discretization error, which the tests bound and show shrinking with N.

Self-collision: f_self = sum over sphere pairs of c(d_ab) dt with its own margin, no velocity
weighting (the exact gradient of the discrete sum).

Support contact: while a held object rests on (or rises from) its support, its lowest points p_v
must stay above the plane z = z0 (the support's top minus the allowed contact depth):
f_sup = sum over those waypoints and points of c(z_v - z0) with its own margin (exact gradient).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def _hinge(d, eps):
    """c(d) and dc/dd of (9)."""
    if d < 0.0:
        return -d + 0.5 * eps, -1.0
    if d <= eps:
        t = d - eps
        return t * t / (2.0 * eps), t / eps
    return 0.0, 0.0


@njit(cache=True)
def obstacle_kernel(centers, jac, clearance, sdf_grad, weight, eps, s0, dt, grad_out):
    """Velocity-weighted obstacle cost (9) and its functional gradient, added into grad_out (N, D).

    centers (N, S, 3), jac (N, S, 3, D), clearance (N, S) = sdf - r, sdf_grad (N, S, 3),
    weight (N, S) per-waypoint sphere weights, eps (S,) per-sphere margins. Returns the cost.
    """
    N, S, _ = centers.shape
    D = jac.shape[3]
    total = 0.0
    f = np.empty(3)
    for i in range(N):
        ia = i - 1 if i > 0 else 0
        ib = i + 1 if i < N - 1 else N - 1
        span = (ib - ia) * dt
        for u in range(S):
            wu = weight[i, u]
            if wu == 0.0:
                continue
            c, dc = _hinge(clearance[i, u], eps[u])
            if c == 0.0:
                continue
            vx = (centers[ib, u, 0] - centers[ia, u, 0]) / span
            vy = (centers[ib, u, 1] - centers[ia, u, 1]) / span
            vz = (centers[ib, u, 2] - centers[ia, u, 2]) / span
            if 0 < i < N - 1:
                ax = (centers[ib, u, 0] - 2.0 * centers[i, u, 0] + centers[ia, u, 0]) / (dt * dt)
                ay = (centers[ib, u, 1] - 2.0 * centers[i, u, 1] + centers[ia, u, 1]) / (dt * dt)
                az = (centers[ib, u, 2] - 2.0 * centers[i, u, 2] + centers[ia, u, 2]) / (dt * dt)
            else:
                ax = 0.0
                ay = 0.0
                az = 0.0
            w2 = vx * vx + vy * vy + vz * vz + s0 * s0
            w = np.sqrt(w2)
            total += wu * c * w * dt
            gx = dc * sdf_grad[i, u, 0]
            gy = dc * sdf_grad[i, u, 1]
            gz = dc * sdf_grad[i, u, 2]
            vg = (vx * gx + vy * gy + vz * gz) / w2
            va = (vx * ax + vy * ay + vz * az) / w2
            # w [ P grad c - c P x'' / w^2 ]
            f[0] = w * ((gx - vg * vx) - c * (ax - va * vx) / w2)
            f[1] = w * ((gy - vg * vy) - c * (ay - va * vy) / w2)
            f[2] = w * ((gz - vg * vz) - c * (az - va * vz) / w2)
            s = wu * dt
            for d in range(D):
                grad_out[i, d] += s * (
                    jac[i, u, 0, d] * f[0] + jac[i, u, 1, d] * f[1] + jac[i, u, 2, d] * f[2]
                )
    return total


@njit(cache=True)
def self_collision_kernel(centers, jac, radii, pairs, eps, dt, grad_out):
    """Self-collision cost sum_i sum_pairs c(d_ab) dt and its exact gradient into grad_out (N, D)."""
    N = centers.shape[0]
    D = jac.shape[3]
    total = 0.0
    for i in range(N):
        for k in range(pairs.shape[0]):
            a = pairs[k, 0]
            b = pairs[k, 1]
            dx = centers[i, a, 0] - centers[i, b, 0]
            dy = centers[i, a, 1] - centers[i, b, 1]
            dz = centers[i, a, 2] - centers[i, b, 2]
            dist = np.sqrt(dx * dx + dy * dy + dz * dz)
            c, dc = _hinge(dist - radii[a] - radii[b], eps)
            if c == 0.0:
                continue
            total += c * dt
            inv = 1.0 / max(dist, 1e-12)
            ux = dx * inv * dc * dt
            uy = dy * inv * dc * dt
            uz = dz * inv * dc * dt
            for d in range(D):
                grad_out[i, d] += (
                    (jac[i, a, 0, d] - jac[i, b, 0, d]) * ux
                    + (jac[i, a, 1, d] - jac[i, b, 1, d]) * uy
                    + (jac[i, a, 2, d] - jac[i, b, 2, d]) * uz
                )
    return total


def obstacle_cost(centers, jac, clearance, sdf_grad, weight, eps, s0: float = 0.02):
    """Obstacle cost (9) and its functional gradient over all waypoints, (N, D). ``eps`` is one
    margin for all spheres or an (S,) array of per-sphere margins."""
    N, S = centers.shape[:2]
    g = np.zeros((N, jac.shape[3]))
    eps = np.broadcast_to(np.asarray(eps, np.float64), (S,)).copy()
    clearance, weight = np.ascontiguousarray(clearance), np.ascontiguousarray(weight)  # one layout
    v = obstacle_kernel(centers, jac, clearance, sdf_grad, weight, eps, s0, 1.0 / (N - 1), g)
    return v, g


def self_collision_cost(centers, jac, radii, pairs, eps: float, groups: SelfPairGroups | None = None):
    """Self-collision cost and its gradient over all waypoints, (N, D); with ``groups`` (the same
    pairs grouped by link), link pairs farther apart than eps are skipped (the same value)."""
    N = centers.shape[0]
    g = np.zeros((N, jac.shape[3]))
    if len(pairs) == 0:
        return 0.0, g
    if groups is not None:
        v = grouped_self_kernel(
            centers,
            jac,
            radii,
            groups.pairs,
            groups.start,
            groups.bodies,
            groups.members,
            groups.mstart,
            groups.radius,
            eps,
            1.0 / (N - 1),
            g,
        )
        return v, g
    v = self_collision_kernel(centers, jac, radii, pairs, eps, 1.0 / (N - 1), g)
    return v, g


def support_cost(points: np.ndarray, jac: np.ndarray, z0: float, eps: float):
    """Support-contact cost of points (N, P, 3) with Jacobians (N, P, 3, D) above the plane z = z0,
    and its gradient (N, D)."""
    d = points[..., 2] - z0
    c = np.where(d < 0, -d + 0.5 * eps, np.where(d <= eps, (d - eps) ** 2 / (2 * eps), 0.0))
    dc = np.where(d < 0, -1.0, np.where(d <= eps, (d - eps) / eps, 0.0))
    return float(c.sum()), np.einsum("np,npd->nd", dc, jac[:, :, 2, :])


# ------------------------------------------------------------------------------------------------
# Self-collision pairs grouped by link: a pair of links whose bounding spheres are farther apart
# than the margin skips all its sphere pairs (most of them, at most waypoints).


class SelfPairGroups:
    """A chain's self-collision pairs grouped by the pair of frames (links) their spheres are on.

    ``pairs`` (P, 2) sorted so that group q owns ``pairs[start[q]:start[q+1]]``; ``bodies`` (q, 2)
    the frames' body indices; a body's spheres are ``members[mstart[b]:mstart[b+1]]`` and its
    bounding sphere (about the centroid of its sphere centres, a point fixed to the frame) has
    radius ``radius[b]``."""

    def __init__(self, chain):
        pairs = np.asarray(chain.self_pairs, np.int64).reshape(-1, 2)
        frame = np.asarray(chain.sphere_frame)
        bodies = np.unique(frame)
        body_of = np.searchsorted(bodies, frame)  # each sphere's body index
        members = [np.flatnonzero(frame == f) for f in bodies]
        self.members = np.concatenate(members).astype(np.int64) if members else np.zeros(0, np.int64)
        self.mstart = np.concatenate([[0], np.cumsum([len(m) for m in members])]).astype(np.int64)
        local = np.asarray(chain.sphere_local)
        rad = np.asarray(chain.sphere_radius)
        self.radius = np.array(
            [(np.linalg.norm(local[m] - local[m].mean(axis=0), axis=1) + rad[m]).max() for m in members]
        )
        key = body_of[pairs].reshape(-1, 2)
        order = np.lexsort((key[:, 1], key[:, 0])) if len(key) else np.zeros(0, np.int64)
        self.pairs = np.ascontiguousarray(pairs[order])
        key = key[order]
        change = np.ones(len(key), bool)
        change[1:] = np.any(key[1:] != key[:-1], axis=1)
        first = np.flatnonzero(change)
        self.start = np.concatenate([first, [len(key)]]).astype(np.int64)
        self.bodies = np.ascontiguousarray(key[first]).reshape(-1, 2).astype(np.int64)


def pair_groups(chain) -> SelfPairGroups:
    """The grouping of a chain's pairs, kept in the chain's memo (re-derived for a copy of the
    chain whose pair array differs, e.g. one with attached spheres)."""
    hit = chain.memo.get("pair_groups")
    if hit is None or hit[0] is not chain.self_pairs:
        hit = (chain.self_pairs, SelfPairGroups(chain))
        chain.memo["pair_groups"] = hit
    return hit[1]


@njit(cache=True)
def _body_centres(centers, i, members, mstart, out):
    for b in range(mstart.shape[0] - 1):
        x = 0.0
        y = 0.0
        z = 0.0
        n = mstart[b + 1] - mstart[b]
        for k in range(mstart[b], mstart[b + 1]):
            m = members[k]
            x += centers[i, m, 0]
            y += centers[i, m, 1]
            z += centers[i, m, 2]
        out[b, 0] = x / n
        out[b, 1] = y / n
        out[b, 2] = z / n


@njit(cache=True)
def grouped_self_kernel(
    centers, jac, radii, pairs, start, bodies, members, mstart, bradius, eps, dt, grad_out
):
    """Self-collision cost sum_i sum_pairs c(d_ab) dt and its exact gradient into grad_out (N, D),
    skipping the sphere pairs of link pairs whose bounding spheres are farther apart than eps."""
    N = centers.shape[0]
    D = jac.shape[3]
    cb = np.empty((mstart.shape[0] - 1, 3))
    total = 0.0
    for i in range(N):
        _body_centres(centers, i, members, mstart, cb)
        for q in range(bodies.shape[0]):
            A = bodies[q, 0]
            B = bodies[q, 1]
            dx = cb[A, 0] - cb[B, 0]
            dy = cb[A, 1] - cb[B, 1]
            dz = cb[A, 2] - cb[B, 2]
            if np.sqrt(dx * dx + dy * dy + dz * dz) - bradius[A] - bradius[B] > eps:
                continue
            for k in range(start[q], start[q + 1]):
                a = pairs[k, 0]
                b = pairs[k, 1]
                dx = centers[i, a, 0] - centers[i, b, 0]
                dy = centers[i, a, 1] - centers[i, b, 1]
                dz = centers[i, a, 2] - centers[i, b, 2]
                dist = np.sqrt(dx * dx + dy * dy + dz * dz)
                c, dc = _hinge(dist - radii[a] - radii[b], eps)
                if c == 0.0:
                    continue
                total += c * dt
                inv = 1.0 / max(dist, 1e-12)
                ux = dx * inv * dc * dt
                uy = dy * inv * dc * dt
                uz = dz * inv * dc * dt
                for d in range(D):
                    grad_out[i, d] += (
                        (jac[i, a, 0, d] - jac[i, b, 0, d]) * ux
                        + (jac[i, a, 1, d] - jac[i, b, 1, d]) * uy
                        + (jac[i, a, 2, d] - jac[i, b, 2, d]) * uz
                    )
    return total


@njit(cache=True)
def grouped_min_self_kernel(
    centers, radii, pairs, start, bodies, members, mstart, bradius, threshold, dmin, kmin
):
    """Per configuration (N,), the smallest gap |c_a - c_b| - r_a - r_b over the pairs and its
    pair index, exact where it is below ``threshold``: link pairs whose bounding spheres are at
    least that far apart are skipped (dmin is then a lower bound; 1e3 and kmin = -1 when no pair
    was evaluated)."""
    N = centers.shape[0]
    cb = np.empty((mstart.shape[0] - 1, 3))
    for i in range(N):
        dmin[i] = 1e3
        kmin[i] = -1
        _body_centres(centers, i, members, mstart, cb)
        for q in range(bodies.shape[0]):
            A = bodies[q, 0]
            B = bodies[q, 1]
            dx = cb[A, 0] - cb[B, 0]
            dy = cb[A, 1] - cb[B, 1]
            dz = cb[A, 2] - cb[B, 2]
            lb = np.sqrt(dx * dx + dy * dy + dz * dz) - bradius[A] - bradius[B]
            if lb >= dmin[i]:
                continue
            if lb >= threshold:
                dmin[i] = lb
                continue
            for k in range(start[q], start[q + 1]):
                a = pairs[k, 0]
                b = pairs[k, 1]
                dx = centers[i, a, 0] - centers[i, b, 0]
                dy = centers[i, a, 1] - centers[i, b, 1]
                dz = centers[i, a, 2] - centers[i, b, 2]
                d = np.sqrt(dx * dx + dy * dy + dz * dz) - radii[a] - radii[b]
                if d < dmin[i]:
                    dmin[i] = d
                    kmin[i] = k


def min_self_gap(chain, centers: np.ndarray, threshold: float = np.inf) -> tuple[np.ndarray, np.ndarray]:
    """Smallest self-collision gap per configuration (N,) of sphere centres (N, S, 3), exact below
    ``threshold`` (a lower bound at or above it), and the sphere pair (N, 2) realizing it (-1
    where the value is a bound)."""
    g = pair_groups(chain)
    N = centers.shape[0]
    dmin = np.empty(N)
    kmin = np.empty(N, np.int64)
    if not len(g.pairs):
        return np.full(N, 1e3), np.full((N, 2), -1)
    grouped_min_self_kernel(
        np.ascontiguousarray(centers),
        chain.sphere_radius,
        g.pairs,
        g.start,
        g.bodies,
        g.members,
        g.mstart,
        g.radius,
        float(threshold),
        dmin,
        kmin,
    )
    pair = np.where(kmin[:, None] >= 0, g.pairs[np.maximum(kmin, 0)], -1)
    return dmin, pair
