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
    v = obstacle_kernel(centers, jac, clearance, sdf_grad, weight, eps, s0, 1.0 / (N - 1), g)
    return v, g


def self_collision_cost(centers, jac, radii, pairs, eps: float):
    """Self-collision cost and its gradient over all waypoints, (N, D)."""
    N = centers.shape[0]
    g = np.zeros((N, jac.shape[3]))
    if len(pairs) == 0:
        return 0.0, g
    v = self_collision_kernel(centers, jac, radii, pairs, eps, 1.0 / (N - 1), g)
    return v, g
