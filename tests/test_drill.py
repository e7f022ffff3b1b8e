"""Drill torque costs (16)-(17): exact gradients (kinematic Hessian) against finite differences and
physics (torques as the derivative of potential energy), arm gravity against pinocchio and against
libbarrett's own DH model, motor loads against the transmission's virtual-work relation, and the
reconfiguration's effect checked by an independent torque and collision check."""

import importlib.util
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from pregrasp import load_robot
from pregrasp.drill.torque import (
    GravityLoad,
    distance_cost,
    drill_start_cost,
    motor_weights,
    point_jacobian_hessian,
    table_extent_cost,
    torque_cost,
    torque_cost_fd,
)
from pregrasp.errors import PregraspInputError
from pregrasp.geometry import inverse, make_transform
from pregrasp.robot.loading import robots_dir
from pregrasp.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def drill():
    s = load_scene("drill_01")
    T_tool_com = s.obj.T_tool_object @ make_transform(s.obj.com)
    return s, s.chain(), T_tool_com


@pytest.fixture(scope="module")
def task():
    from shared_tasks import TASKS

    return TASKS.get("drill_01")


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


@pytest.mark.parametrize("ours", [False, True], ids=["paper_17", "motor_loads_with_arm"])
def test_exact_and_finite_difference_torque_gradients_agree(drill, rng, ours):
    s, c, T = drill
    load = GravityLoad(c, s.obj.mass, T, s.robot if ours else None)
    W = motor_weights(c) if ours else None
    for _ in range(10):
        q = rng.uniform(c.lower, c.upper)
        _, g, _ = torque_cost(load, q, W)
        fd = torque_cost_fd(load, q, W)
        np.testing.assert_allclose(g, fd, rtol=1e-6, atol=1e-6 * np.abs(fd).max())


def test_gravity_load_jacobian_matches_finite_differences(drill, rng):
    s, c, T = drill
    load = GravityLoad(c, s.obj.mass, T, s.robot)
    for _ in range(5):
        q = rng.uniform(c.lower, c.upper)
        _, dtau = load(q)
        h = 1e-6
        fd = np.array([(load(q + h * e)[0] - load(q - h * e)[0]) / (2 * h) for e in np.eye(c.dof)]).T
        np.testing.assert_allclose(dtau, fd, atol=1e-6)


def test_paper_cost_17_is_the_squared_norm_of_J_transpose_F(drill, rng):
    s, c, T = drill
    q = rng.uniform(c.lower, c.upper)
    _, J, _ = point_jacobian_hessian(c, q, T)
    F = np.array([0.0, 0.0, -s.obj.mass * 9.81])
    assert torque_cost(GravityLoad(c, s.obj.mass, T), q)[0] == pytest.approx(F @ J @ J.T @ F, rel=1e-12)


def test_holding_torques_are_the_gradient_of_potential_energy(drill, rng):
    s, c, T = drill
    m = s.obj.mass
    q = rng.uniform(c.lower, c.upper)

    def V(q):  # the payload's potential energy m g z
        return m * 9.81 * (c.tool_pose(q)[0] @ T)[2, 3]

    h = 1e-6
    dV = np.array([(V(q + h * e) - V(q - h * e)) / (2 * h) for e in np.eye(c.dof)])
    np.testing.assert_allclose(GravityLoad(c, m, T)(q)[0], dV, atol=1e-6)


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
    ok, load, _, _ = GravityLoad(c, 20.0, T, s.robot).check(q_out)
    assert not ok and load > 1
    ok, load, _, _ = GravityLoad(c, 0.1, T, s.robot).check(c.home)
    assert ok and load < 1


def test_motor_loads_follow_the_transmission_by_virtual_work():
    """tau_joint = joint_to_motor^T tau_motor (power balance), with the matrix read from the file."""
    c = load_robot("arms").chain("right_arm")
    doc = yaml.safe_load((robots_dir() / "wam_drives.yaml").read_text())
    M, limit = np.array(doc["joint_to_motor"]), np.array(doc["motor_continuous_torque"])
    tau = np.random.default_rng(1).normal(size=(20, 7)) * 5
    tau_m = c.torque_load(tau) * limit * np.sign(tau @ c.motor_from_joint.T)
    np.testing.assert_allclose(tau_m @ M, tau, atol=1e-12)
    # j2 alone is shared by the differential's two motors: 28.25:1 each, so 2 x 28.25 x 1.49 N m
    assert c.torque_load(np.array([0, 84.185, 0, 0, 0, 0, 0])).max() == pytest.approx(1.0, abs=1e-4)
    assert c.effort[1] == pytest.approx(2 * 28.25 * 1.49, rel=1e-6)


@pytest.mark.parametrize(
    "rows, words",
    [([[1.0] * 7] * 7, "singular"), ([[1.0] * 7] * 6, "square")],
)
def test_bad_drives_file_is_reported(tmp_path, rows, words):
    d = tmp_path / "robots"
    shutil.copytree(robots_dir(), d)
    doc = yaml.safe_load((d / "wam_drives.yaml").read_text())
    doc["joint_to_motor"] = [list(r) for r in rows]  # distinct lists: no YAML aliases (refused)
    (d / "wam_drives.yaml").write_text(yaml.safe_dump(doc))
    with pytest.raises(PregraspInputError) as ei:
        load_robot(d / "wam7.yaml")
    msg = str(ei.value)
    assert "wam_drives.yaml" in msg and "joint_to_motor" in msg and words in msg


def _dh(q, alpha_pi, a, d):
    ct, st, ca, sa = np.cos(q), np.sin(q), np.cos(alpha_pi * np.pi), np.sin(alpha_pi * np.pi)
    return np.array(
        [[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]]
    )


def test_urdf_inertials_reproduce_libbarretts_dh_model(rng):
    """The arm's gravity torques from the URDF equal those of libbarrett's DH parameters and
    inertials (the source table, in its own frames), as the derivative of potential energy."""
    spec = importlib.util.spec_from_file_location("mk", ROOT / "tools" / "make_robot_urdfs.py")
    mk = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mk)
    robot = load_robot("wam7")
    c = robot.chain("right_arm")
    arm_only = type("R", (), {"inertials": {f"wam{i}": robot.inertials[f"wam{i}"] for i in range(1, 8)}})

    def V(q):  # potential energy of libbarrett's links, DH frames (z up at the WAM base)
        T, e = np.eye(4), 0.0
        for i in range(7):
            T = T @ _dh(q[i], *mk.WAM_DH[i])
            m, com, _ = mk.WAM_INERTIALS_DH[i]
            e += m * 9.81 * (T[:3, :3] @ np.array(com) + T[:3, 3])[2]
        return e

    for _ in range(10):
        q = rng.uniform(c.lower, c.upper)
        h = 1e-6
        dV = np.array([(V(q + h * e) - V(q - h * e)) / (2 * h) for e in np.eye(7)])
        np.testing.assert_allclose(GravityLoad(c, 0.0, np.eye(4), arm_only)(q)[0], dV, atol=1e-6)


def test_fused_start_cost_equals_its_parts_and_finite_differences(drill, rng):
    s, c, T = drill
    load = GravityLoad(c, s.obj.mass, T, s.robot)
    W = motor_weights(c)
    T_tw = inverse(s.table.T_world_table)
    half = s.table.size / 2 - 0.2  # small: some samples hit the walls
    p0 = np.array([0.9, -0.1, 0.8])
    fn = drill_start_cost(c, load, p0, 1.5, 2.0, T_tw, half, W)
    fd_fn = drill_start_cost(c, load, p0, 1.5, 2.0, T_tw, half, W, gradient="fd")
    walls = 0
    for _ in range(20):
        q = rng.uniform(c.lower, c.upper)
        pjh = point_jacobian_hessian(c, q, T)
        parts = [torque_cost(load, q, W), distance_cost(c, q, p0, T), table_extent_cost(pjh, T_tw, half)]
        walls += parts[2][0] > 0
        v, g, H = fn(q)
        for i, k in enumerate((0, 1, 2)):
            ref = 1.5 * parts[0][k] + 2.0 * parts[1][k] + parts[2][k]
            np.testing.assert_allclose((v, g, H)[i], ref, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(fd_fn(q)[1], g, rtol=1e-5, atol=1e-5 * np.abs(g).max())
        h = 1e-6
        fdv = np.array([(fn(q + h * e)[0] - fn(q - h * e)[0]) / (2 * h) for e in np.eye(7)])
        np.testing.assert_allclose(g, fdv, rtol=1e-5, atol=1e-5 * np.abs(g).max())
        np.testing.assert_allclose(fn(q, c.link_poses(q))[0], v)  # the optimizer's frames give the same
    assert walls > 0


def test_reconfiguration_makes_an_overloaded_lift_feasible(task):
    """A start whose lift overloads a wrist motor: after reconfiguration with our u_f the whole lift
    is within every motor's limit, collision-free (coal), and the drill still lies on the table."""
    from pregrasp.experiments.drill_bench import evaluate, run, start_poses

    p, q0 = start_poses(task, 2, 0)[1]
    plain = evaluate(task, run(task, "fixed_start", q0), q0)
    assert not plain["feasible"] and plain["load"] > 1.0
    r = run(task.with_weights((1.0, 1.0, 0.0)), "reconfiguration", q0)
    after = evaluate(task, r, q0)
    assert after["feasible"] and after["collision_free"], after
    assert after["constraint_violation"] < 1e-6
    T = task.chain.tool_pose(r.xi[0])[0] @ task.T_g  # the drill at the start of the lift
    loc = inverse(task.scene.table.T_world_table) @ T
    assert abs(loc[2, 3]) < 1e-4 and np.all(np.abs(loc[:2, 3]) <= task.scene.table.size / 2)


def test_bench_drill_runs_end_to_end(tmp_path):
    """One start through the whole benchmark (no figure): a row per start, stats and a report."""
    from pregrasp.experiments.drill_bench import run_drill_bench

    stats = run_drill_bench(tmp_path, n_starts=1, progress=False, timing_repeats=1, masses=(), figure=False)
    assert len((tmp_path / "results.jsonl").read_text().splitlines()) == 1
    assert stats["counts"]["starts"] == 1 and stats["gradients"]["ours"]["max_rel_diff"] < 1e-5
    assert "the paper | 30 -> 38" in (tmp_path / "report.md").read_text()


def _synthetic(fixed: dict, broken: dict, infeasible=(3, 4), n=10, paper_motor=5):
    """Stats and rows of a drill benchmark, made up: ``fixed``/``broken`` per variant."""
    from pregrasp.experiments.drill_bench import VARIANTS

    counts = {"starts": n, "infeasible_as_grasped": infeasible[0], "infeasible_posture": infeasible[1]}
    counts["infeasible_without"] = min(infeasible)
    for k in VARIANTS:
        counts[f"fixed_{k}"], counts[f"broken_{k}"] = fixed[k], broken[k]
    for k in ("as_grasped", "posture", "without", *VARIANTS):
        counts[f"collision_free_{k}"] = n
    lift = {
        "feasible": False,
        "load": 1.2,
        "motor": paper_motor,
        "moved_m": 0.1,
        "turned_rad": 0.2,
        "end_pose": [0.0, 0.0, 0.0],
    }
    rows = [{"start": [0.2, 0.0, 0.0], **{k: dict(lift) for k in ("without", *VARIANTS)}}]
    stats = {
        "scene": "drill_x",
        "mass": 2.0,
        "counts": counts,
        "goal_load": 0.5,
        "wall_s": 1.0,
        "heavier": [{"mass": 3.0, "goal_load": 0.6, **{k: v for k, v in counts.items() if k != "starts"}}],
        "timing": None,
        "gradients": None,
        "weightings": {k: list(v) for k, v in VARIANTS.items()},
        "median_moved_m": dict.fromkeys(VARIANTS, 0.1),
        "median_turned_rad": dict.fromkeys(VARIANTS, 0.2),
        "median_load": dict.fromkeys(("without", *VARIANTS), 0.9),
    }
    return stats, rows


def test_drill_report_states_what_the_numbers_show(tmp_path):
    """The report's conclusions follow the numbers: swap which variant wins and the sentence flips;
    a sentence the numbers do not support is absent."""
    from pregrasp.experiments.drill_report import findings, write_report

    zero = dict.fromkeys(("ours", "distance_only", "paper", "ours_turn", "distance_only_turn"), 0)
    a, rows = _synthetic({**zero, "ours": 3, "distance_only": 3, "paper": 1, "ours_turn": 3}, zero)
    text = " ".join(findings(a, rows))
    assert "Freeing the start does most of the work" in text
    assert "ours rescues more than beta_f = 0 (3 against 0) of 3 (2 kg)" in text
    assert "does worse than ours" in text and "motor: 6" in text  # paper_motor 5 is motor 6
    assert "null space alone makes more lifts infeasible (4 against 3" in text
    b, rows = _synthetic(
        {**zero, "ours": 3, "distance_only": 1, "paper": 3, "distance_only_turn": 2}, zero, infeasible=(4, 3)
    )
    text = " ".join(findings(b, rows))
    assert "The torque term does the work: ours rescues 3 of 3, beta_f = 0" in text
    assert "ours rescues fewer than beta_f = 0 (0 against 2)" in text
    assert "does as well as ours" in text and "null space" not in text
    none, rows = _synthetic(zero, zero, infeasible=(0, 0))
    assert findings(none, rows) == [
        "No start is over a motor's limit without reconfiguration: there is nothing to rescue here."
    ]
    write_report(tmp_path, a, None, rows)
    report = (tmp_path / "report.md").read_text()
    assert "Freeing the start does most of the work" in report and "| 3 kg (0.60) | 3 of 10 |" in report


def test_table_extent_cost_gradient_and_zero_inside(drill, rng):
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

    from pin_oracle import PinArm

    s, c, T = drill
    robot = s.robot
    arm = PinArm(robot, c)
    for _ in range(10):
        q = rng.uniform(c.lower, c.upper)
        ref = pin.computeGeneralizedGravity(arm.model, arm.data, arm.q(q))[arm.cols]
        np.testing.assert_allclose(GravityLoad(c, 0.0, np.eye(4), robot)(q)[0], ref, atol=1e-8)


def test_paper_distance_direction_moves_the_drill_straight_away_from_its_start(drill, rng):
    """J^+ u (the paper's u_d direction): a joint step along it moves the drill's centre of mass
    along u, the unit vector from its start, to first order; it is also a descent direction."""
    s, c, T = drill
    load = GravityLoad(c, s.obj.mass, T)
    p0 = np.array([0.9, -0.1, 0.8])
    g_pinv = drill_start_cost(c, load, p0, 0.0, 1.0, distance_direction="pinv")
    g_grad = drill_start_cost(c, load, p0, 0.0, 1.0)
    for _ in range(5):
        q = rng.uniform(c.lower, c.upper)
        p, J, _ = point_jacobian_hessian(c, q, T)
        u = (p - p0) / np.linalg.norm(p - p0)
        step = g_pinv(q)[1]
        np.testing.assert_allclose(J @ step, u, atol=1e-9)
        assert step @ g_grad(q)[1] > 0


def test_cli_rejects_a_nonpositive_start_count(capsys):
    from pregrasp.cli import main

    with pytest.raises(SystemExit) as ei:
        main(["bench", "drill", "--out", "x", "--starts", "0"])
    assert ei.value.code == 2
    assert "--starts" in capsys.readouterr().err


def test_cli_reports_an_unwritable_output_directory(tmp_path, capsys):
    from pregrasp.cli import main

    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    assert main(["bench", "drill", "--out", str(blocker / "out"), "--starts", "1"]) == 2
    err = capsys.readouterr().err
    assert str(blocker) in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_cli_unreachable_drill_goal_is_reported(tmp_path, capsys):
    from pregrasp.cli import main
    from pregrasp.scene.scene import resolve_scene_path

    doc = yaml.safe_load(resolve_scene_path("drill_01").read_text())
    doc["task"]["pose"]["xyz"] = [3.0, 0.0, 1.0]  # 3 m away: no arm reaches it
    path = tmp_path / "far_goal.yaml"
    path.write_text(yaml.safe_dump(doc))
    assert main(["bench", "drill", "--out", str(tmp_path / "out"), "--scene", str(path)]) == 2
    err = capsys.readouterr().err
    assert "far_goal.yaml" in err and "task.pose" in err and "Traceback" not in err


def test_turn_priced_distance_matches_its_reference_and_finite_differences(drill, rng):
    """u_d = sqrt(|dp|^2 + (rho dtheta)^2): the fused kernel against distance_cost with the heading
    term, and its gradient against finite differences; with no turn and no slide it is zero."""
    from pregrasp.drill.torque import heading_error
    from pregrasp.robot.held import planar_object_pose

    s, c, T = drill
    load = GravityLoad(c, s.obj.mass, T)
    T_tw = inverse(s.table.T_world_table)
    Tg = s.obj.T_tool_object
    for _ in range(5):
        q0 = rng.uniform(c.lower, c.upper)
        p0 = point_jacobian_hessian(c, q0, T)[0]
        th0 = planar_object_pose(c, q0, Tg, s.table.T_world_table)[2]
        fn = drill_start_cost(c, load, p0, 0.0, 1.0, T_tw, np.array([50.0, 50.0]), turn=(0.7, Tg, th0))
        assert fn(q0)[0] == pytest.approx(0.0, abs=1e-9)
        q = q0 + rng.normal(scale=0.2, size=7)
        dth, gth = heading_error(c, c.link_poses(q), Tg, T_tw, th0)
        ref = distance_cost(c, q, p0, T, turn=(0.7, dth, gth))
        v, g, H = fn(q)
        np.testing.assert_allclose((v, g, H)[0], ref[0], rtol=1e-12)
        np.testing.assert_allclose(g, ref[1], rtol=1e-9, atol=1e-12)
        h = 1e-6
        fd = np.array([(fn(q + h * e)[0] - fn(q - h * e)[0]) / (2 * h) for e in np.eye(7)])
        np.testing.assert_allclose(g, fd, rtol=1e-5, atol=1e-7)
