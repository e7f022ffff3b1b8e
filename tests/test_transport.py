"""A transport that finds its way: the fast checker's motions are conservative, IK explores distinct
branches, sampling-based seeds (OMPL) give plans the exact checker and an independent replay
accept, and the CLI takes any OMPL planner by name."""

import json

import numpy as np
import pinocchio as pin
import pytest

from pin_oracle import PinArm
from pregrasp.chomp import straight_line
from pregrasp.cli import main
from pregrasp.experiments.transport_bench import exact_check
from pregrasp.geometry import inverse, rotation_log
from pregrasp.pipeline import rrt_transport, transport
from pregrasp.planners.validate import AllowedContact
from pregrasp.robot.ik import ik_branches
from shared_tasks import TASKS


@pytest.fixture(scope="module")
def task():
    return TASKS.get("book_01")


def _near_obstacles(task, n, rng, spread=0.25):
    base = np.vstack([task.goal_q, task.start_set.q[: min(5, len(task.start_set.q))]])
    Q = base[rng.integers(len(base), size=n)] + rng.normal(0, spread, (n, task.chain.dof))
    return np.clip(Q, task.chain.lower, task.chain.upper)


def _exact(task, Q):
    return task.checker.check(
        Q,
        attached=task.T_g,
        excepted=task.free_chain.fingers,
        allowed=(AllowedContact(("object",), "table", 0.002),),
    )


def test_fast_checker_motions_it_accepts_are_clear_all_along(task):
    """Motions near the table and shelf that the fast checker accepts (its margins certify most of
    each motion, so it checks few states) are clear for the exact checker at 40 states along them."""
    ck, chain = task.rrt_checker(), task.chain
    rng = np.random.default_rng(1)
    A = _near_obstacles(task, 300, rng)
    d = rng.normal(size=A.shape)
    B = np.clip(A + 0.4 * d / np.linalg.norm(d, axis=1, keepdims=True), chain.lower, chain.upper)
    ok = np.array([ck.motion_valid(a, b) for a, b in zip(A, B, strict=True)])
    assert 0.05 < ok.mean() < 0.95  # near obstacles: both verdicts occur
    for a, b in list(zip(A[ok], B[ok], strict=True))[:25]:
        s = np.linspace(0, 1, 40)[:, None]
        rep = _exact(task, (1 - s) * a + s * b)
        assert rep.ok, rep.reason


def test_fast_checker_refuses_a_motion_with_a_deep_state_on_it(task):
    """A state 3 cm deep (in the sphere model) anywhere on a motion makes the motion invalid, even
    when both ends are clear: no gap between the checker's states can hide it."""
    ck = task.rrt_checker()
    rng = np.random.default_rng(2)
    V = _near_obstacles(task, 600, rng, spread=0.5)
    V = V[ck.states_valid(V)]  # motions between clear states, some of them through the table
    A, B = V[: len(V) // 2], V[len(V) // 2 : 2 * (len(V) // 2)]
    s = np.linspace(0, 1, 201)
    tested = 0
    for a, b in zip(A, B, strict=True):
        m = ck.clearance((1 - s)[:, None] * a + s[:, None] * b)
        if m[0] >= 0 and m[-1] >= 0 and m.min() < -0.03:
            assert not ck.motion_valid(a, b)
            tested += 1
    assert tested >= 5


def test_grasp_ik_branches_are_distinct_solutions(task):
    pose, _ = task.pregrasp_pose()
    T = task.scene.T_world_object(pose) @ inverse(task.T_g)
    chain = task.chain
    br = ik_branches(chain, T, 10, starts=160, rng=3, accept=lambda q: task.clear(q, 0.0))
    assert len(br) >= 5
    D = np.array([[np.abs(a - b).max() for b in br] for a in br])
    assert D[np.triu_indices(len(br), 1)].min() > 0.3
    # every one reaches the grasp (pinocchio's forward kinematics) and is clear
    robot = task.scene.robot
    arm = PinArm(robot, chain)
    fid = arm.model.getFrameId(chain.frame_names[chain.tool_frame], pin.FrameType.BODY)
    for q in br:
        pin.framesForwardKinematics(arm.model, arm.data, arm.q(q))
        T_pin = chain.T_world_root @ arm.data.oMf[fid].homogeneous  # within the IK's tolerances
        assert np.linalg.norm(T_pin[:3, 3] - T[:3, 3]) < 1e-4
        assert np.linalg.norm(rotation_log(T[:3, :3].T @ T_pin[:3, :3])) < 1e-3
        assert task.clear(q, 0.0)
    # and the planner's restarts use them
    assert len(task.grasp_branches(pose)) >= 5


def test_rrtconnect_transport_is_clear_for_the_exact_checker(task):
    _, q0 = task.pregrasp_pose()
    path, why = rrt_transport(task, q0, seed=0, time_limit=2.0)
    assert path is not None, why
    np.testing.assert_allclose(path[0], q0)
    np.testing.assert_allclose(path[-1], task.goal_q)
    seg_allowed = task.transport_contacts
    rep = task.checker.check(path, attached=task.T_g, excepted=task.free_chain.fingers, allowed=seg_allowed)
    assert rep.ok, rep.reason


def test_an_ompl_seeded_transport_succeeds_where_the_straight_seed_fails():
    """book_05 from the Pre-Grasp pose's grasp IK branch farthest from the joint limits of those
    whose straight-line CHOMP transport ends in the table (a transport sub-problem of
    benchmarks/transport.py, 5.6 rad from the goal; at b6be5dd the 4th branch in that order):
    CHOMP from the straight line ends with the wrist (wam5) 8 cm into the table in its own model;
    seeded by RRTConnect (OMPL seed 2: within 3 s of counted work, the same path on any machine;
    the limit is 30 s because the wall-clock safety net is 5x it, and under load 15 s of wall time
    once cut the search short) CHOMP converges and the exact whole-robot check accepts the
    transport."""
    t = TASKS.get("book_05")
    pose, _ = t.pregrasp_pose()
    t = t.view(0)  # the scene's grasp (the sub-problem predates the grasp set)
    lo, hi = t.chain.lower, t.chain.upper

    def margin(q):  # the branch's distance from the joint limits (ik_branches's own order)
        return float(np.min(np.minimum(q - lo, hi - q) / (hi - lo)))

    for q in sorted(t.grasp_branches(pose, 10), key=margin, reverse=True):
        xi0 = straight_line(q, t.goal_q, 101)
        r, _ = transport(t, "pregrasp", 0.0, xi0, 0, 300, "straight")
        if r.status == "in_collision" and "into table" in r.reason:
            break
    assert r.status == "in_collision" and "into table" in r.reason
    assert not exact_check(t, r.xi).ok
    r, info = transport(t, "pregrasp", 0.0, xi0, 2, 300, "rrtconnect", time_limit=30.0)
    assert r is not None and r.success, info
    assert info["seed_planner"] == "rrtconnect"
    np.testing.assert_allclose(r.xi[0], q, atol=1e-9)
    rep = exact_check(t, r.xi)
    assert rep.ok, rep.reason


def test_cli_plan_with_an_ompl_seed_planner_writes_a_valid_plan(tmp_path):
    from replay_check import replay

    out = tmp_path / "p.json"
    assert (
        main(
            ["plan", "book_01", "--algorithm", "pregrasp", "--seed-planner", "rrtconnect", "--out", str(out)]
        )
        == 0
    )
    doc = json.loads(out.read_text())
    assert doc["status"] == "success" and doc["info"]["seed_planner"].startswith("rrtconnect")
    assert replay(str(out)) == []


def test_cli_refuses_an_unknown_seed_planner_naming_the_known_ones(tmp_path, capsys):
    out = tmp_path / "p.json"
    assert main(["plan", "book_01", "--seed-planner", "rrtfast", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "seed_planner" in err and "RRTConnect" in err and "Traceback" not in err
    assert not out.exists()


def test_grasp_branches_come_goal_s_branch_first():
    """The same branches, ordered by their joint-space distance from the placement's configuration
    (the seeds of Pre-Grasp CHOMP's restarts take them in this order)."""
    t = TASKS.get("book_01")
    pose, _ = t.pregrasp_pose()
    qs = t.grasp_branches(pose)
    d = [float(np.linalg.norm(q - t.goal_q)) for q in qs]
    assert d == sorted(d) and len(qs) >= 5
    assert np.sign(qs[0][1]) == np.sign(t.goal_q[1])  # the first on the goal's shoulder branch
