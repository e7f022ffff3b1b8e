"""Inverse kinematics: reachable targets are reached within limits; free yaw is really free."""

import numpy as np

from pregrasp import load_robot
from pregrasp.geometry import rot_z
from pregrasp.robot.ik import solve_ik


def test_reaches_targets_made_by_forward_kinematics(rng):
    chain = load_robot("herb").chain("right_arm")
    for k in range(8):
        q_true = rng.uniform(chain.lower, chain.upper)
        T = chain.tool_pose(q_true)[0]
        r = solve_ik(chain, T, rng=k)
        assert r.success, r
        assert chain.within_limits(r.q)[0]
        T_found = chain.tool_pose(r.q)[0]
        assert np.linalg.norm(T_found[:3, 3] - T[:3, 3]) < 1e-4
        assert np.abs(T_found[:3, :3] - T[:3, :3]).max() < 2e-3


def test_free_yaw_leaves_only_rotation_about_the_axis(rng):
    chain = load_robot("herb").chain("right_arm")
    q_true = rng.uniform(chain.lower, chain.upper)
    T = chain.tool_pose(q_true)[0].copy()
    T[:3, :3] = rot_z(0.9) @ T[:3, :3]  # a yaw the arm may not be able to match exactly
    r = solve_ik(chain, T, free_axis=[0, 0, 1], rng=1)
    assert r.success
    Tf = chain.tool_pose(r.q)[0]
    rel = T[:3, :3] @ Tf[:3, :3].T  # must be a rotation about world z
    np.testing.assert_allclose(rel[:, 2], [0, 0, 1], atol=2e-3)
    assert np.linalg.norm(Tf[:3, 3] - T[:3, 3]) < 1e-4


def test_unreachable_target_reports_failure_with_residual():
    chain = load_robot("wam7").chain("right_arm")
    T = np.eye(4)
    T[:3, 3] = [3.0, 0.0, 0.5]  # three metres away: out of reach
    r = solve_ik(chain, T, restarts=3, rng=0)
    assert r.status == "not_converged"
    assert r.position_error > 1.0
    assert chain.within_limits(r.q)[0]


def test_nan_target_is_invalid():
    chain = load_robot("wam7").chain("right_arm")
    T = np.full((4, 4), np.nan)
    assert solve_ik(chain, T).status == "invalid_target"


def test_ik_along_a_path_is_solve_ik_step_by_step(rng):
    """ik_path (one kernel) against solve_ik called per target, each seeded with the previous
    solution: the same solutions, stopping at the same step, for reachable lines and for a line
    that leaves the arm's reach or needs too big a joint step."""
    from pregrasp.robot.ik import ik_path

    chain = load_robot("herb").chain("right_arm")
    outcomes = set()
    for trial in range(8):
        q0 = rng.uniform(chain.lower, chain.upper) * 0.5
        T0 = chain.tool_pose(q0)[0]
        T = np.tile(T0, (25, 1, 1))
        T[:, :3, 3] += np.linspace(0, 1, 26)[1:, None] * rng.normal(0, 0.05, 3)
        if trial >= 6:
            T[:, :3, 3] += [3.0, 0.0, 0.0]  # out of reach from the first target on
        step = 0.1 if trial != 5 else 0.002
        qs, done, converged = ik_path(chain, q0, T, step)
        q, ref = q0, 0
        for Ti in T:
            r = solve_ik(chain, Ti, seed_q=q, restarts=0, max_iters=300)
            if not r.success or np.abs(r.q - np.clip(q, chain.lower, chain.upper)).max() > step:
                assert converged == r.success
                break
            np.testing.assert_allclose(qs[ref], r.q, atol=1e-12)
            q, ref = r.q, ref + 1
        assert done == ref
        outcomes.add((done == 25, 0 < done < 25, converged))
    assert {(True, False, True), (False, True, True), (False, False, False)} <= outcomes
