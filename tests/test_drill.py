"""Drill torque costs (16)-(17): exact gradient (kinematic Hessian) against finite differences and
physics (torques as the derivative of potential energy)."""

import numpy as np
import pytest

from pregrasp.drill.torque import (
    distance_cost,
    holding_torques,
    point_jacobian_hessian,
    torque_check,
    torque_cost,
    torque_cost_fd,
)
from pregrasp.geometry import make_transform
from pregrasp.scene import load_scene


@pytest.fixture(scope="module")
def drill():
    s = load_scene("drill_01")
    T_tool_com = s.obj.T_tool_object @ make_transform(s.obj.com)
    return s, s.chain(), T_tool_com


def test_kinematic_hessian_matches_finite_differences_of_the_jacobian(drill, rng):
    s, c, T = drill
    for _ in range(5):
        q = rng.uniform(c.lower, c.upper)
        _, J, H = point_jacobian_hessian(c, q, T)
        h = 1e-6
        for k in range(c.dof):
            e = np.zeros(c.dof)
            e[k] = h
            Jp = point_jacobian_hessian(c, q + e, T)[1]
            Jm = point_jacobian_hessian(c, q - e, T)[1]
            np.testing.assert_allclose(H[k], (Jp - Jm) / (2 * h), atol=1e-7)


def test_exact_and_finite_difference_torque_gradients_agree(drill, rng):
    s, c, T = drill
    for _ in range(10):
        q = rng.uniform(c.lower, c.upper)
        _, g, _ = torque_cost(c, q, s.obj.mass, T)
        np.testing.assert_allclose(g, torque_cost_fd(c, q, s.obj.mass, T), rtol=1e-6, atol=1e-5)


def test_holding_torques_are_the_gradient_of_potential_energy(drill, rng):
    s, c, T = drill
    m = s.obj.mass
    q = rng.uniform(c.lower, c.upper)

    def V(q):  # the payload's potential energy m g z
        return m * 9.81 * (c.tool_pose(q)[0] @ T)[2, 3]

    h = 1e-6
    dV = np.array([(V(q + h * e) - V(q - h * e)) / (2 * h) for e in np.eye(c.dof)])
    np.testing.assert_allclose(holding_torques(c, q, m, T), dV, atol=1e-6)


def test_distance_cost_gradient(drill, rng):
    s, c, T = drill
    q = rng.uniform(c.lower, c.upper)
    p0 = np.array([0.8, -0.2, 0.8])
    _, g, _ = distance_cost(c, q, p0, T)
    h = 1e-6
    fd = [
        (distance_cost(c, q + h * e, p0, T)[0] - distance_cost(c, q - h * e, p0, T)[0]) / (2 * h)
        for e in np.eye(7)
    ]
    np.testing.assert_allclose(g, fd, atol=1e-6)


def test_torque_check_flags_an_outstretched_lift(drill):
    s, c, T = drill
    q_out = c.home.copy()
    q_out[1], q_out[3] = -1.2, 0.0  # the arm stretched out sideways
    ok, ratio, _, j = torque_check(c, q_out, 20.0, T, c.effort)
    assert not ok and ratio > 1
    ok, ratio, _, _ = torque_check(c, c.home, 0.1, T, c.effort)
    assert ok


def test_table_extent_cost_gradient_and_zero_inside(drill, rng):
    from pregrasp.drill.torque import table_extent_cost
    from pregrasp.geometry import inverse

    s, c, T = drill
    T_tw = inverse(s.table.T_world_table)
    half = s.table.size / 2 - 0.05

    def f(q):
        return table_extent_cost(point_jacobian_hessian(c, q, T), T_tw, half)

    for _ in range(5):
        q = rng.uniform(c.lower, c.upper)
        v, g, _ = f(q)
        h = 1e-6
        fd = [(f(q + h * e)[0] - f(q - h * e)[0]) / (2 * h) for e in np.eye(7)]
        np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-4)
    # the drill's start grasp lies over the table: no penalty
    q0 = c.home
    from pregrasp.robot.ik import solve_ik

    q0 = solve_ik(c, s.T_world_object_start @ inverse(s.obj.T_tool_object), rng=0).q
    assert f(q0)[0] == 0.0


def test_arm_gravity_torques_match_pinocchio(drill, rng):
    import pinocchio as pin

    from pregrasp.drill.torque import gravity_torques

    s, c, T = drill
    robot = s.robot
    model = pin.buildModelFromUrdf(str(robot.urdf_path))
    data = model.createData()
    cols = [model.joints[model.getJointId(j)].idx_v for j in c.joint_names]
    home = robot.home_positions()
    for _ in range(10):
        q = rng.uniform(c.lower, c.upper)
        qf = pin.neutral(model)
        for jn, v in home.items():
            qf[model.joints[model.getJointId(jn)].idx_q] = v
        for jn, v in zip(c.joint_names, q, strict=True):
            qf[model.joints[model.getJointId(jn)].idx_q] = v
        ref = pin.computeGeneralizedGravity(model, data, qf)[cols]
        np.testing.assert_allclose(gravity_torques(robot, c, q), ref, atol=1e-8)
