"""Torque-aware reconfiguration costs for the drill (paper Sec. VI-B, eq. (16)-(17)).

u_R*(o_tau) = beta_f u_f + beta_d u_d                                                      (16)
u_f(q) = ||J(q)^T F||^2: the sum of squared joint torques that hold the drill's weight F   (17)
u_d(q) = ||p(q) - p_s||: the translational distance of the drill from its start pose

J is the 3 x D translational Jacobian of the drill's centre of mass (where its weight acts; the
rigid grasp transmits the wrench), F = (0, 0, -m g). The exact gradient of u_f needs dJ/dq, the
kinematic Hessian of the serial chain, in closed form for revolute joints with world axes z_i
through points p_i and the point p:

    dJ_i/dq_k = (z_k x z_i) x (p - p_i) + z_i x (z_k x (p - p_i))    k < i
    dJ_i/dq_k = z_i x (z_k x (p - p_k))                               k >= i

The paper differentiated u_f by finite differences; both are here and tested against each other.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..robot.model import ArmChain

G = 9.81


def _joint_axes(chain: ArmChain, frames: np.ndarray):
    """World axes z (D, 3) and origins o (D, 3) of the chain's joints at one configuration."""
    z = np.array([frames[f][:3, :3] @ chain.joint_axis[d] for d, f in enumerate(chain.joint_frame)])
    o = np.array([frames[f][:3, 3] for f in chain.joint_frame])
    return z, o


def point_jacobian_hessian(chain: ArmChain, q: np.ndarray, T_tool_point: np.ndarray):
    """Position p (3,), translational Jacobian J (3, D) and its derivative H (D, 3, D) with
    H[k] = dJ/dq_k, of a point rigidly attached to the tool frame (revolute joints)."""
    frames = chain.link_poses(q)[0]
    p = (frames[chain.tool_frame] @ T_tool_point)[:3, 3]
    D = chain.dof
    z, o = _joint_axes(chain, frames)
    z = z * chain.frame_moved_by[chain.tool_frame].astype(float)[:, None]  # joints not moving the tool: 0
    J = np.empty((3, D))
    H = np.empty((D, 3, D))
    _jacobian_hessian_kernel(np.ascontiguousarray(z), np.ascontiguousarray(o), p, J, H)
    return p, J, H


@njit(cache=True)
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True)
def _jacobian_hessian_kernel(z, o, p, J, H):
    """J[:, i] = z_i x (p - p_i) and H[k][:, i] = dJ_i/dq_k by the closed forms above."""
    D = z.shape[0]
    for i in range(D):
        rx, ry, rz = p[0] - o[i, 0], p[1] - o[i, 1], p[2] - o[i, 2]
        J[0, i], J[1, i], J[2, i] = _cross(z[i, 0], z[i, 1], z[i, 2], rx, ry, rz)
        for k in range(D):
            if k < i:
                a = _cross(z[k, 0], z[k, 1], z[k, 2], z[i, 0], z[i, 1], z[i, 2])
                t1 = _cross(a[0], a[1], a[2], rx, ry, rz)
                b = _cross(z[k, 0], z[k, 1], z[k, 2], rx, ry, rz)
                t2 = _cross(z[i, 0], z[i, 1], z[i, 2], b[0], b[1], b[2])
                H[k, 0, i], H[k, 1, i], H[k, 2, i] = t1[0] + t2[0], t1[1] + t2[1], t1[2] + t2[2]
            else:
                sx, sy, sz = p[0] - o[k, 0], p[1] - o[k, 1], p[2] - o[k, 2]
                b = _cross(z[k, 0], z[k, 1], z[k, 2], sx, sy, sz)
                t = _cross(z[i, 0], z[i, 1], z[i, 2], b[0], b[1], b[2])
                H[k, 0, i], H[k, 1, i], H[k, 2, i] = t[0], t[1], t[2]


def holding_torques(chain: ArmChain, q: np.ndarray, mass: float, T_tool_com: np.ndarray) -> np.ndarray:
    """Joint torques (D,) that hold a payload of ``mass`` at T_tool_com: tau = -J^T F, F = m g down."""
    _, J, _ = point_jacobian_hessian(chain, q, T_tool_com)
    return -J.T @ np.array([0.0, 0.0, -mass * G])


def torque_cost(chain: ArmChain, q: np.ndarray, mass: float, T_tool_com: np.ndarray, pjh=None):
    """u_f = ||J^T F||^2 (17), its exact gradient (kinematic Hessian) and a Gauss-Newton Hessian."""
    F = np.array([0.0, 0.0, -mass * G])
    _, J, H = pjh if pjh is not None else point_jacobian_hessian(chain, q, T_tool_com)
    tau = J.T @ F
    dtau = np.einsum("kai,a->ik", H, F)  # dtau_i / dq_k
    return float(tau @ tau), 2.0 * dtau.T @ tau, 2.0 * dtau.T @ dtau


def torque_cost_fd(chain: ArmChain, q: np.ndarray, mass: float, T_tool_com: np.ndarray, h: float = 1e-6):
    """The paper's gradient of u_f: central finite differences."""
    g = np.zeros(chain.dof)
    for k in range(chain.dof):
        e = np.zeros(chain.dof)
        e[k] = h
        g[k] = (
            torque_cost(chain, q + e, mass, T_tool_com)[0] - torque_cost(chain, q - e, mass, T_tool_com)[0]
        ) / (2 * h)
    return g


def distance_cost(
    chain: ArmChain,
    q: np.ndarray,
    p_start: np.ndarray,
    T_tool_point: np.ndarray,
    direction: str = "gradient",
    pjh=None,
):
    """u_d = ||p(q) - p_s|| and its joint-space direction: the exact gradient J^T u, or (as the
    paper) u through the pseudo-inverse of the translational Jacobian, J^+ u."""
    p, J, _ = pjh if pjh is not None else point_jacobian_hessian(chain, q, T_tool_point)
    d = p - p_start
    n = float(np.linalg.norm(d))
    u = d / max(n, 1e-12)
    g = J.T @ u if direction == "gradient" else np.linalg.pinv(J) @ u
    return n, g, np.outer(J.T @ u, J.T @ u) / max(n, 1e-3)


def table_extent_cost(pjh, T_table_world: np.ndarray, half_extent: np.ndarray, weight: float = 1e4):
    """A quadratic wall keeping the drill's centre of mass over the table top (it may only slide
    on it): weight * sum(max(0, |x_i| - half_i)^2) in the table frame, with gradient and
    Gauss-Newton Hessian."""
    p, J, _ = pjh
    loc = T_table_world[:3, :3] @ p + T_table_world[:3, 3]
    Jl = T_table_world[:3, :3] @ J
    over = np.maximum(np.abs(loc[:2]) - half_extent, 0.0) * np.sign(loc[:2])
    v = weight * float(over @ over)
    g = 2 * weight * Jl[:2].T @ over
    active = (over != 0).astype(float)
    h = 2 * weight * (Jl[:2].T * active) @ Jl[:2]
    return v, g, h


def drill_start_cost(
    chain: ArmChain,
    mass: float,
    T_tool_com: np.ndarray,
    p_start: np.ndarray,
    beta_f: float,
    beta_d: float,
    T_table_world=None,
    half_extent=None,
):
    """(16) as a joint-space start cost fn(q) -> (value, gradient, Gauss-Newton Hessian); with the
    table given, plus :func:`table_extent_cost` (the drill slides on the table, never off it)."""

    def fn(q):
        pjh = point_jacobian_hessian(chain, q, T_tool_com)
        vf, gf, hf = torque_cost(chain, q, mass, T_tool_com, pjh)
        vd, gd, hd = distance_cost(chain, q, p_start, T_tool_com, pjh=pjh)
        v, g, h = beta_f * vf + beta_d * vd, beta_f * gf + beta_d * gd, beta_f * hf + beta_d * hd
        if T_table_world is not None:
            vt, gt, ht = table_extent_cost(pjh, T_table_world, half_extent)
            v, g, h = v + vt, g + gt, h + ht
        return v, g, h

    return fn


def torque_check(
    chain: ArmChain,
    xi: np.ndarray,
    mass: float,
    T_tool_com: np.ndarray,
    limits: np.ndarray,
    joints=None,
    robot=None,
):
    """Joint torques along a trajectory against the limits: (ok, worst ratio, waypoint, joint).
    Torques hold the payload and, given ``robot``, the arm's own links; ``joints`` restricts the
    check to some joints (indices)."""
    taus = []
    for q in np.atleast_2d(xi):
        t = holding_torques(chain, q, mass, T_tool_com)
        if robot is not None:
            t = t + gravity_torques(robot, chain, q)
        taus.append(t)
    ratio = np.abs(np.array(taus)) / limits
    if joints is not None:
        mask = np.zeros(ratio.shape[1], bool)
        mask[list(joints)] = True
        ratio = np.where(mask, ratio, 0.0)
    i, j = np.unravel_index(np.argmax(ratio), ratio.shape)
    return bool(ratio.max() <= 1.0), float(ratio.max()), int(i), int(j)


def gravity_torques(robot, chain: ArmChain, q: np.ndarray) -> np.ndarray:
    """Joint torques (D,) holding the arm's own links against gravity: sum over links of
    m g dz_com/dq, from the URDF's inertials (masses and centres of mass)."""
    frames = chain.link_poses(q)[0]
    z, o = _joint_axes(chain, frames)
    tau = np.zeros(chain.dof)
    for f, name in enumerate(chain.frame_names):
        if name not in robot.inertials:
            continue
        m, com = robot.inertials[name]
        c = frames[f][:3, :3] @ com + frames[f][:3, 3]
        moved = chain.frame_moved_by[f]
        Jz = np.cross(z, c - o)[:, 2] * moved  # d z_com / d q_i for revolute joints
        tau += m * G * Jz
    return tau
