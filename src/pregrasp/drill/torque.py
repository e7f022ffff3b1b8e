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

Beyond the paper, u_f can weigh the torques by what the drives can hold (:func:`motor_weights`:
motor torques through the WAM's cable differentials, each over its continuous limit) and include
the arm's own weight (:class:`GravityLoad` with the robot's inertials): a lift is feasible when
every motor load is at most 1, and the paper's unweighted sum is blind to the wrist, whose limits
are ten times smaller than the shoulder's.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..constants import GRAVITY as G
from ..geometry import wrap_angle
from ..robot.held import held_object_pose_and_jacobian, planar_pose_and_jacobian
from ..robot.kinematics import joint_axes
from ..robot.model import ArmChain


def point_jacobian_hessian(chain: ArmChain, q: np.ndarray, T_tool_point: np.ndarray, frames=None):
    """Position p (3,), translational Jacobian J (3, D) and its derivative H (D, 3, D) with
    H[k] = dJ/dq_k, of a point rigidly attached to the tool frame (revolute joints)."""
    frames = chain.link_poses(q) if frames is None else frames
    P, J, H = _points(chain, frames, np.array([chain.tool_frame]), np.asarray(T_tool_point)[None, :3, 3])
    return P[0], J[0], H[0]


def _points(chain: ArmChain, frames: np.ndarray, point_frame: np.ndarray, local: np.ndarray, moved=None):
    """Positions (P, 3), Jacobians (P, 3, D) and Hessians (P, D, 3, D) of points fixed in frames."""
    n, D = len(point_frame), chain.dof
    moved = chain.frame_moved_by[point_frame] if moved is None else moved
    P, J, H = np.empty((n, 3)), np.empty((n, 3, D)), np.empty((n, D, 3, D))
    local = np.ascontiguousarray(local, float)  # one layout: each one compiles the kernel anew
    _points_kernel(frames, chain.joint_frame, chain.joint_axis, point_frame, local, moved, P, J, H)
    return P, J, H


@njit(cache=True)
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True)
def _points_kernel(frames, joint_frame, joint_axis, point_frame, local, moved, P, J, H):
    """P[n] the world position of point n, J[n][:, i] = z_i x (p - p_i) and H[n, k][:, i] = dJ_i/dq_k
    by the closed forms above; joints that do not move the point contribute zero columns."""
    D = joint_frame.shape[0]
    z = np.empty((D, 3))
    o = np.empty((D, 3))
    joint_axes(frames, 0, joint_frame, joint_axis, z, o)
    for n in range(point_frame.shape[0]):
        T = frames[0, point_frame[n]]
        for a in range(3):
            P[n, a] = T[a, 0] * local[n, 0] + T[a, 1] * local[n, 1] + T[a, 2] * local[n, 2] + T[a, 3]
        for i in range(D):
            rx, ry, rz = P[n, 0] - o[i, 0], P[n, 1] - o[i, 1], P[n, 2] - o[i, 2]
            if moved[n, i]:
                J[n, 0, i], J[n, 1, i], J[n, 2, i] = _cross(z[i, 0], z[i, 1], z[i, 2], rx, ry, rz)
            else:
                J[n, 0, i], J[n, 1, i], J[n, 2, i] = 0.0, 0.0, 0.0
            for k in range(D):
                if not (moved[n, i] and moved[n, k]):
                    H[n, k, 0, i], H[n, k, 1, i], H[n, k, 2, i] = 0.0, 0.0, 0.0
                elif k < i:
                    a = _cross(z[k, 0], z[k, 1], z[k, 2], z[i, 0], z[i, 1], z[i, 2])
                    t1 = _cross(a[0], a[1], a[2], rx, ry, rz)
                    b = _cross(z[k, 0], z[k, 1], z[k, 2], rx, ry, rz)
                    t2 = _cross(z[i, 0], z[i, 1], z[i, 2], b[0], b[1], b[2])
                    H[n, k, 0, i], H[n, k, 1, i], H[n, k, 2, i] = t1[0] + t2[0], t1[1] + t2[1], t1[2] + t2[2]
                else:
                    sx, sy, sz = P[n, 0] - o[k, 0], P[n, 1] - o[k, 1], P[n, 2] - o[k, 2]
                    b = _cross(z[k, 0], z[k, 1], z[k, 2], sx, sy, sz)
                    H[n, k, 0, i], H[n, k, 1, i], H[n, k, 2, i] = _cross(
                        z[i, 0], z[i, 1], z[i, 2], b[0], b[1], b[2]
                    )


class GravityLoad:
    """Joint torques tau(q) (D,) that hold point masses against gravity, and dtau/dq (D, D) exact.

    The points are the payload (``mass`` at ``T_tool_com``, rigid in the tool frame: the grasp
    transmits its weight) and, given ``robot``, the centre of mass of every link the group moves
    (the URDF's inertials). For a point p of mass m, tau_i = m g (z_i x (p - p_i))_z, i.e. -J^T F
    with F = (0, 0, -m g); its derivative is the z row of the kinematic Hessian above. Point 0 is
    the payload: :meth:`points` gives its position, Jacobian and Hessian too."""

    def __init__(self, chain: ArmChain, mass: float, T_tool_com: np.ndarray, robot=None):
        frames, local, masses = [chain.tool_frame], [np.asarray(T_tool_com)[:3, 3]], [mass]
        if robot is not None:
            for f, name in enumerate(chain.frame_names):
                if name in robot.inertials and chain.frame_moved_by[f].any():
                    m, com = robot.inertials[name]
                    frames.append(f), local.append(com), masses.append(m)
        self.chain = chain
        self.frame = np.array(frames, np.int64)
        self.local = np.array(local, float)
        self.mg = np.array(masses, float) * G
        self.moved = chain.frame_moved_by[self.frame]

    def points(self, q: np.ndarray, frames: np.ndarray | None = None):
        frames = self.chain.link_poses(q) if frames is None else frames
        return _points(self.chain, frames, self.frame, self.local, self.moved)

    def __call__(self, q: np.ndarray, frames: np.ndarray | None = None, pts=None):
        _, J, H = self.points(q, frames) if pts is None else pts
        D = self.chain.dof
        tau, dtau = np.zeros(D), np.zeros((D, D))
        _load_sum(J, H, self.mg, tau, dtau)
        return tau, dtau

    def check(self, xi: np.ndarray):
        """Motor loads along a trajectory: (ok, worst load, waypoint, motor). The load is
        |tau_motor| / the motor's continuous torque (:meth:`ArmChain.torque_load`, so the shoulder
        and wrist differentials are modelled); ``ok`` when every load is at most 1 everywhere."""
        xi = np.atleast_2d(xi)
        frames = self.chain.link_poses(xi)
        load = self.chain.torque_load(np.array([self(q, frames[n : n + 1])[0] for n, q in enumerate(xi)]))
        i, j = np.unravel_index(np.argmax(load), load.shape)
        return bool(load.max() <= 1.0), float(load.max()), int(i), int(j)


@njit(cache=True)
def _load_sum(J, H, mg, tau, dtau):
    """tau_i += sum_n m_n g J_n[z, i] and dtau[i, k] += sum_n m_n g dJ_n[z, i]/dq_k (point 0 first)."""
    D = J.shape[2]
    for n in range(J.shape[0]):
        for i in range(D):
            tau[i] += mg[n] * J[n, 2, i]
            for k in range(D):
                dtau[i, k] += mg[n] * H[n, k, 2, i]


@njit(cache=True)
def _torque_terms(tau, dtau, W, scale, g, h):
    """Adds scale * u_f = scale ||W tau||^2 to (g, h): its gradient and Gauss-Newton Hessian."""
    wt = W @ tau
    wd = W @ dtau
    g += 2.0 * scale * (wd.T @ wt)
    h += 2.0 * scale * (wd.T @ wd)
    return scale * (wt @ wt)


@njit(cache=True)
def _distance_terms(p, J, p_start, rho, dth, gth, scale, g, h):
    """Adds scale * u_d, u_d = sqrt(|p - p_s|^2 + (rho dtheta)^2), to (g, h)."""
    d = p - p_start
    nd = np.sqrt(d @ d + (rho * dth) ** 2)
    Ju = (J.T @ d + rho * rho * dth * gth) / max(nd, 1e-12)
    g += scale * Ju
    h += scale * np.outer(Ju, Ju) / max(nd, 1e-3)
    return scale * nd


@njit(cache=True)
def _wall_terms(p, J, R, t, half, weight, g, h):
    """Adds weight * sum(max(0, |x_a| - half_a)^2) over the table-frame x, y of p to (g, h)."""
    loc = R @ p + t
    Jl = R @ J
    v = 0.0
    for a in range(2):
        over = max(abs(loc[a]) - half[a], 0.0) * np.sign(loc[a])
        if over != 0.0:
            v += weight * over * over
            g += 2.0 * weight * over * Jl[a]
            h += 2.0 * weight * np.outer(Jl[a], Jl[a])
    return v


def _zeros(D: int):
    return np.zeros(D), np.zeros((D, D))


def motor_weights(chain: ArmChain) -> np.ndarray:
    """W with W tau = the motor loads |tau_motor| / limit (signed): (17) with W weights each motor
    by its own limit instead of summing raw joint torques (see :func:`torque_cost`)."""
    return chain.motor_from_joint / chain.motor_limit[:, None]


def torque_cost(load: GravityLoad, q: np.ndarray, W: np.ndarray | None = None, pts=None):
    """u_f = ||W tau(q)||^2 (17), its exact gradient (kinematic Hessian) and a Gauss-Newton Hessian.

    With W = I and the payload alone, this is the paper's (17): F^T J J^T F, the sum of squared
    joint torques. ``W = motor_weights(chain)`` with the arm's weight included (``GravityLoad(...,
    robot=...)``) is our default for the drill: the sum of squared motor loads, which sees the wrist
    (1.4-6.9 N m limits) as well as the shoulder (50-84 N m) and the differentials' shared motors."""
    tau, dtau = load(q, pts=pts)
    g, h = _zeros(len(tau))
    v = _torque_terms(tau, dtau, np.eye(len(tau)) if W is None else np.ascontiguousarray(W, float), 1.0, g, h)
    return float(v), g, h


def torque_cost_fd(load: GravityLoad, q: np.ndarray, W: np.ndarray | None = None, h: float = 1e-6):
    """The paper's gradient of u_f: central finite differences."""
    g = np.zeros(len(q))
    for k in range(len(q)):
        e = np.zeros(len(q))
        e[k] = h
        g[k] = (torque_cost(load, q + e, W)[0] - torque_cost(load, q - e, W)[0]) / (2 * h)
    return g


def distance_cost(
    chain: ArmChain,
    q: np.ndarray,
    p_start: np.ndarray,
    T_tool_point: np.ndarray,
    pjh=None,
    turn=None,
):
    """u_d = ||p(q) - p_s||, its gradient J^T u and a Gauss-Newton Hessian (the paper's J^+ u
    direction: :func:`drill_start_cost` with ``distance_direction="pinv"``).

    ``turn = (rho, dtheta, gtheta)`` also counts the drill's turn from its start heading:
    u_d = sqrt(||p - p_s||^2 + rho^2 dtheta^2), with dtheta/dq = gtheta (see :func:`heading_error`);
    rho (m per rad) prices a turn as a slide. The paper's u_d is rho = 0."""
    p, J, _ = pjh if pjh is not None else point_jacobian_hessian(chain, q, T_tool_point)
    rho, dth, gth = (0.0, 0.0, np.zeros(chain.dof)) if turn is None else turn
    g, h = _zeros(chain.dof)
    v = _distance_terms(
        p, np.ascontiguousarray(J), np.ascontiguousarray(p_start, float), rho, dth, gth, 1.0, g, h
    )
    return float(v), g, h


def heading_error(chain: ArmChain, frames: np.ndarray, T_tool_object, T_table_world, theta_start: float):
    """The drill's heading on the table minus its start heading, wrapped to [-pi, pi), and its
    gradient (D,): theta = atan2 of the object's x axis in the table frame (12)."""
    T, J = held_object_pose_and_jacobian(chain, frames[0], T_tool_object, T_table_world)
    planar, Jp = planar_pose_and_jacobian(T, J)
    return float(wrap_angle(planar[2] - theta_start)), Jp[2].copy()


def table_extent_cost(pjh, T_table_world: np.ndarray, half_extent: np.ndarray, weight: float = 1e4):
    """A quadratic wall keeping the drill's centre of mass over the table top (it may only slide
    on it): weight * sum(max(0, |x_i| - half_i)^2) in the table frame, with gradient and
    Gauss-Newton Hessian."""
    p, J, _ = pjh
    g, h = _zeros(J.shape[1])
    R, t = np.ascontiguousarray(T_table_world[:3, :3]), np.ascontiguousarray(T_table_world[:3, 3])
    v = _wall_terms(p, np.ascontiguousarray(J), R, t, np.asarray(half_extent, float), weight, g, h)
    return float(v), g, h


def drill_start_cost(
    chain: ArmChain,
    load: GravityLoad,
    p_start: np.ndarray,
    beta_f: float,
    beta_d: float,
    T_table_world=None,
    half_extent=None,
    W: np.ndarray | None = None,
    gradient: str = "exact",
    wall_weight: float = 1e4,
    turn=None,
    distance_direction: str = "gradient",
):
    """(16) as a joint-space start cost fn(q, frames=None) -> (value, gradient, Gauss-Newton
    Hessian): beta_f u_f (:func:`torque_cost` with ``W``) + beta_d u_d (:func:`distance_cost`);
    with the table given, plus :func:`table_extent_cost` (the drill slides on the table, never off
    it). The three are evaluated by one kernel (:func:`_start_cost_kernel`, tested against those
    functions); ``gradient="fd"`` differentiates u_f numerically instead, as the paper did.
    ``turn = (rho, T_tool_object, theta_start)`` makes u_d count the drill's turn as well (see
    :func:`distance_cost`); it needs the table. ``distance_direction="pinv"`` replaces u_d's
    gradient by the paper's direction, the start-to-now vector through the pseudo-inverse of the
    translational Jacobian (translation only: not with ``turn``)."""
    if distance_direction not in ("gradient", "pinv"):
        raise ValueError(f"distance_direction is {distance_direction!r}; expected 'gradient' or 'pinv'")
    if turn is not None and T_table_world is None:
        raise ValueError("turn needs the table: pass T_table_world (and half_extent)")
    if distance_direction == "pinv" and turn is not None:
        raise ValueError("distance_direction='pinv' is the paper's translational u_d: pass turn=None")
    D = chain.dof
    Wm = np.eye(D) if W is None else np.ascontiguousarray(W, float)
    walls = T_table_world is not None
    R = np.ascontiguousarray(T_table_world[:3, :3]) if walls else np.eye(3)
    t = np.ascontiguousarray(T_table_world[:3, 3]) if walls else np.zeros(3)
    half = np.asarray(half_extent, float) if walls else np.zeros(2)
    p_start = np.ascontiguousarray(p_start, float)
    rho = 0.0 if turn is None else float(turn[0])

    def fn(q, frames=None):
        frames = chain.link_poses(q) if frames is None else frames
        P, J, H = load.points(q, frames)
        dth, gth = (
            heading_error(chain, frames, turn[1], T_table_world, turn[2]) if rho else (0.0, np.zeros(D))
        )
        g, h = np.empty(D), np.empty((D, D))
        v = _start_cost_kernel(
            P, J, H, load.mg, Wm, p_start, rho, dth, gth, beta_f, beta_d, walls, R, t, half, wall_weight, g, h
        )
        if gradient == "fd":
            g += beta_f * (torque_cost_fd(load, q, W) - torque_cost(load, q, W, pts=(P, J, H))[1])
        if distance_direction == "pinv" and beta_d:
            d = P[0] - p_start
            u = d / max(float(np.linalg.norm(d)), 1e-12)
            g += beta_d * (np.linalg.pinv(J[0]) @ u - J[0].T @ u)
        return v, g, h

    return fn


@njit(cache=True)
def _start_cost_kernel(
    P, J, H, mg, W, p_start, rho, dth, gth, beta_f, beta_d, walls, R, t, half, wall_weight, g, h
):
    """beta_f u_f + beta_d u_d (+ the table walls): value, and gradient g and Gauss-Newton Hessian h
    filled in place. Point 0 of (P, J, H) is the payload; the torques sum over all points."""
    D = J.shape[2]
    tau = np.zeros(D)
    dtau = np.zeros((D, D))
    _load_sum(J, H, mg, tau, dtau)
    g[:] = 0.0
    h[:, :] = 0.0
    v = _torque_terms(tau, dtau, W, beta_f, g, h)
    v += _distance_terms(P[0], J[0], p_start, rho, dth, gth, beta_d, g, h)
    if walls:
        v += _wall_terms(P[0], J[0], R, t, half, wall_weight, g, h)
    return v
