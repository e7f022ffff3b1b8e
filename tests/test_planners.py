"""Planners: one interface, verified success, failures as answers, validation, plan files, resume."""

import dataclasses
import json

import numpy as np
import pytest

import pregrasp
from pregrasp.algorithms import PAPER
from pregrasp.pipeline import plan
from pregrasp.planners.files import write_plan
from pregrasp.planners.result import STAGES
from shared_tasks import TASKS


@pytest.fixture(scope="module")
def pregrasp_plan():
    return plan("book_01", algorithm="pregrasp", alpha=1.0, seed=0, cache=TASKS)


def test_pregrasp_chomp_succeeds_with_every_stage_verified(pregrasp_plan):
    r = pregrasp_plan
    assert r.success, r.reason
    task = TASKS.get("book_01").view(r.grasp["index"])  # the grasp of the set the plan holds
    # a push path from the book's exact start reaches o_tau and the arm follows it
    assert r.push_path is not None and r.push_arm is not None
    assert len(r.push_arm) == len(r.push_path.poses)
    np.testing.assert_allclose(r.push_path.poses[0], task.scene.obj.start, atol=1e-12)
    # the transport passed the exact checker and respects the limits
    assert r.validation.ok and task.chain.within_limits(r.transport).all()
    # costs add up: total = transport + alpha * the push's length
    c = r.costs
    assert c["total"] == pytest.approx(c["transport"] + r.alpha * c["reconfiguration_m"])
    assert c["reconfiguration_m"] == pytest.approx(r.push_path.cost)
    assert (
        c["reconfiguration_m"] >= task.reconfiguration(r.object_pose)[0] - 1e-9
    )  # the shortest push, or a re-plan
    # the grasp holds the book flat on the table at the start, to IK precision: constraint (14)
    from pregrasp.chomp.constraints import WaypointState

    h, _ = task.constraint.evaluate(
        WaypointState(task.chain, r.transport[0], task.chain.link_poses(r.transport[0])[0])
    )
    assert np.abs(h).max() < 2e-3
    assert np.all(np.diff(r.transport_times) > 0)


@pytest.mark.parametrize("algorithm", ["reconfiguration", "startset"])
def test_both_free_start_planners_solve_book_01_with_every_segment_checked_again(algorithm):
    """book_01 is solvable from seed 0 by both (a failure here is a regression, not an answer);
    every segment passes the exact check again, run now on the stored motion."""
    r = pregrasp.plan("book_01", algorithm=algorithm, alpha=1.0, seed=0, cache=TASKS)
    task = TASKS.get("book_01").view(r.grasp["index"])
    assert r.algorithm == algorithm and r.stage in STAGES
    assert r.success, f"{r.stage}: {r.reason}"
    assert r.validation.ok and r.push_arm is not None and r.transport.shape == (101, 7)
    assert [s.label for s in r.segments][-6:] == ["grasp", "close", "transport", "insert", "open", "release"]
    for seg in r.segments:
        assert task.check(dataclasses.replace(seg, validation=None)).ok, seg.label


def test_free_start_planners_end_on_the_start_set():
    """Reconfiguration and Start-Set CHOMP end with the book on S: flat, spine parallel to a table
    edge and the stated overhang beyond it (the edge constraint's residual is zero)."""
    from pregrasp.chomp.constraints import WaypointState

    for alg in ("reconfiguration", "startset"):
        r = plan("book_01", algorithm=alg, seed=0, follow_arm=False, cache=TASKS)
        task = TASKS.get("book_01").view(r.grasp["index"])  # the run's grasp: its constraint
        assert r.status == "candidate", r.reason
        q = r.transport[0]
        con = task.edge_constraint(r.object_pose)
        h, _ = con.evaluate(WaypointState(task.chain, q, task.chain.link_poses(q)[0]))
        assert np.abs(h).max() <= 1e-6


def test_bad_requests_are_answers_not_exceptions():
    r = plan("book_01", algorithm="teleport", cache=TASKS)
    assert not r.success and r.stage == "input" and "teleport" in r.reason
    r = plan("book_01", alpha=-1.0, cache=TASKS)
    assert not r.success and r.stage == "input"


def test_checker_rejects_a_trajectory_through_the_table_and_names_the_pair():
    task = TASKS.get("book_01")
    chain = task.chain
    q_top = task.goal_q
    # a configuration with the hand well below the table top: IK for a tool pose inside the table
    T = task.scene.T_world_object((0.0, 0.0, 0.0)) @ np.linalg.inv(task.T_g)
    T[2, 3] -= 0.12
    from pregrasp.robot.ik import solve_ik

    q_in = solve_ik(chain, T, restarts=20, rng=0).q
    xi = np.repeat(q_in[None], 11, axis=0)  # the hand held 12 cm inside the table throughout
    rep = task.checker.check(xi)
    assert not rep.ok
    assert rep.worst.b == "table" and rep.worst.distance < -0.01 and not rep.worst.a.startswith("object")
    assert "penetrates table" in rep.reason
    # a trajectory from there to the shelf is rejected too, naming the deepest pair
    rep = task.checker.check(np.linspace(q_in, q_top, 21))
    assert (
        not rep.ok and rep.worst.distance < -0.01 and rep.violations[0].distance <= rep.worst.distance + 1e-12
    )


def test_checker_accepts_the_verified_plan(pregrasp_plan):
    task = TASKS.get("book_01").view(pregrasp_plan.grasp["index"])
    rep = task.checker.check(
        pregrasp_plan.transport,
        attached=task.T_g,
        excepted=task.free_chain.fingers,
        allowed=task.transport_contacts,
    )
    assert rep.ok and rep.min_distance > -2e-3


def test_plan_file_follows_the_schema(tmp_path, pregrasp_plan):
    task = TASKS.get("book_01")
    paths = write_plan(pregrasp_plan, tmp_path / "plan.json", scene=task.scene)
    doc = json.loads((tmp_path / "plan.json").read_text())
    for key in (
        "schema_version",
        "scene",
        "scene_file",
        "robot",
        "urdf",
        "planning_group",
        "tool_frame",
        "other_joints",
        "self_collision_exclude",
        "object",
        "algorithm",
        "alpha",
        "status",
        "stage",
        "reason",
        "joint_names",
        "push_path",
        "grasp",
        "segments",
        "transport",
        "costs",
        "validation",
        "timings_s",
    ):
        assert key in doc
    assert doc["schema_version"] == 10 and doc["robot"] == "herb" and len(doc["joint_names"]) == 7
    checker = TASKS.get("book_01").checker
    assert doc["checks"] == {"motion_resolution_m": checker.resolution, "tolerance_m": checker.tolerance}
    labels = [s["label"] for s in doc["segments"]]
    assert labels[0] == "approach" and labels[-1] == "release" and "push" in labels
    t = np.concatenate([s["times"] for s in doc["segments"]])
    assert np.all(np.diff(t) > 0)
    for seg in doc["segments"]:
        assert np.array(seg["q"]).shape == (
            len(seg["times"]),
            len(doc["groups"][seg["group"]]["joint_names"]),
        )
        assert seg["object"] in ("static", "pushed", "held") and seg["validation"]["ok"]
        if seg["object"] != "held":
            assert np.array(seg["T_world_object"]).shape[1:] == (4, 4)
    assert set(doc["push_path"]["sides"]) <= {0, 1, 2, 3}
    csv_path = tmp_path / "plan_motion.csv"
    assert csv_path in paths
    lines = csv_path.read_text().splitlines()
    j = [n for g in doc["groups"].values() for n in g["joint_names"]]  # the arm's, then its hand's
    assert j[: len(doc["joint_names"])] == doc["joint_names"] and len(j) == 13
    assert lines[0].split(",") == [
        "time_s",
        "segment",
        "group",
        *j,
        *(f"{n}.vel" for n in j),
        *(f"{n}.acc" for n in j),
    ]
    # one row per 10 ms from the first waypoint's time to the last segment's pause
    rows = [float(r.split(",")[0]) for r in lines[1:]]
    assert rows[0] == t[0] and rows[-1] >= t[-1] and len(rows) == round((rows[-1] - rows[0]) / 0.01) + 1


def test_cli_plan_writes_files_and_rejects_bad_algorithm(tmp_path, capsys):
    from pregrasp.cli import main

    out = tmp_path / "p.json"
    code = main(
        ["plan", "book_01", "--algorithm", "pregrasp", "--out", str(out), "--figure", str(tmp_path / "p.png")]
    )
    assert code == 0 and out.exists() and (tmp_path / "p.png").exists()
    with pytest.raises(SystemExit) as e:
        main(["plan", "book_01", "--algorithm", "nope", "--out", str(out)])
    assert e.value.code == 2


def test_benchmark_resumes_where_it_stopped(tmp_path, monkeypatch):
    from pregrasp.experiments import book_bench

    calls = []

    def fake_job(args):
        kind, scene, x = args[:3]
        calls.append(args)
        alg = {
            "success": x != 1,
            "stage": "done",
            "reason": "",
            "total": 1.0 + 0.1 * float(x),
            "transport": 1.0,
            "reconfiguration_m": 0.1,
            "object_pose": [0.0, 0.0, 0.0],
            "time_s": 0.1,
            "arm_follow_s": 0.0,
            "single_run_s": 0.1,
            "equal_time_s": 0.1,
            "runs": 1,
        }
        row = {"kind": kind, "scene": scene, "algorithms": {a: dict(alg) for a in PAPER}}
        row["seed" if kind == "h1" else "alpha"] = x
        if kind == "h1":
            row["algorithms"]["reconfiguration"]["total"] = 0.5
        return row

    from pregrasp.experiments import report as report_module

    monkeypatch.setattr(book_bench, "_job", fake_job)
    monkeypatch.setattr(report_module, "_figures", lambda *a, **k: [])  # figures: test_generate.py
    out = tmp_path / "b"
    book_bench.run_benchmark(
        out, jobs=1, scenes=["book_01"], seeds=4, alphas=(0.1, 1.0), progress=False, cache=False
    )
    assert len(calls) == 6
    lines = (out / "results.jsonl").read_text().splitlines()
    # an interruption: the last case lost and a half-written line left behind
    (out / "results.jsonl").write_text("\n".join(lines[:-1]) + "\n" + lines[-1][: len(lines[-1]) // 2])
    calls.clear()
    stats = book_bench.run_benchmark(
        out, jobs=1, resume=True, scenes=["book_01"], seeds=4, alphas=(0.1, 1.0), progress=False, cache=False
    )
    assert len(calls) == 1  # only the lost case ran again
    assert stats["cases"] == 4
    report = (out / "report.md").read_text()
    assert "H1 verdict" in report and "H2 verdict" in report and "t |" in report


def test_one_real_benchmark_case_runs_all_three_with_equal_time():
    from pregrasp.experiments.book_bench import run_case

    row = run_case("book_01", 0)
    assert set(row["algorithms"]) == set(PAPER)
    for s in row["algorithms"].values():
        assert s["equal_time_s"] >= min(s["single_run_s"], row["budget_s"]) - 1e-9
        assert s["stage"] in STAGES and (s["success"] == (s["stage"] == "done" and s["reason"] == ""))
        assert s["distinct_seeds"] == s["runs"]  # every restart starts from its own seed
    # Pre-Grasp CHOMP succeeds on the open table (see the benchmark report), every segment verified
    assert row["algorithms"]["pregrasp"]["success"]


def test_seeds_lie_on_the_start_set_and_are_distinct():
    """The 14 seeds of a scene start on S (the edge constraint of their own grasp's view vanishes at
    their grasp), from clear grasps, each (pose, grasp) of S once."""
    from pregrasp.chomp.constraints import WaypointState

    root = TASKS.get("book_01")
    poses = []
    for k in range(14):
        task = root.view(root.start_grasp(k))
        q = task.start(k)
        p = task.object_pose_of(q)
        con = task.edge_constraint(p)
        h, _ = con.evaluate(WaypointState(task.chain, q, task.chain.link_poses(q)[0]))
        assert np.abs(h).max() < 1e-3 and task.clear(q, 0.0)
        poses.append((tuple(np.round(p, 3)), task.grasp.index))
    assert len(set(poses)) == min(14, len(root.start_set.q))


def test_insertion_is_a_straight_line_into_the_slot_that_the_checker_accepts():
    task = TASKS.get("book_01")
    insert, release = task.goal.segments
    assert insert.label == "insert" and insert.validation.ok and release.validation.ok
    T = task.free_chain.tool_pose(insert.q)[:, :3, 3]
    a, b = T[0], T[-1]
    u = (b - a) / np.linalg.norm(b - a)
    off = np.linalg.norm((T - a) - np.outer((T - a) @ u, u), axis=1)
    assert off.max() < 2e-3  # a straight line (IK precision along it)
    shelf = task.scene.shelf
    T_end = task.free_chain.tool_pose(insert.q[-1])[0] @ task.T_g
    np.testing.assert_allclose(T_end[:3, 3], shelf.T_world_slot[:3, 3], atol=1e-3)
    assert np.linalg.norm(b - a) == pytest.approx(np.hypot(shelf.insert_length, shelf.insert_rise), abs=2e-3)
    np.testing.assert_allclose(
        task.free_chain.tool_pose(insert.q[0])[0], task.chain.tool_pose(task.goal_q)[0], atol=1e-9
    )


@pytest.mark.parametrize("algorithm", ["reconfiguration", "pregrasp"])
def test_the_same_seed_gives_an_identical_plan(algorithm):
    """Planning is deterministic: the same scene, algorithm and seed give the same plan file (all
    but its timings), to the last digit, from a task built earlier and from one built anew."""
    from pregrasp.planners.files import plan_to_dict

    a, b = (
        plan_to_dict(pregrasp.plan("book_03", algorithm, seed=2, follow_arm=False, cache=c))
        for c in (TASKS, None)
    )
    for d in (a, b):
        d.pop("timings_s")
        d["info"].pop("seed_s", None)
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
    assert a["seed_digest"]


def test_the_plan_file_says_what_the_checker_that_ran_used(pregrasp_plan, tmp_path):
    """`checks` comes from the checks' reports, not from literals: every segment checked again at
    5 mm is written as 5 mm."""
    from pregrasp.planners.segments import check_segment

    r = pregrasp_plan
    assert r.success, r.reason
    task = TASKS.get("book_01").view(r.grasp["index"])  # the grasp of the set the plan holds
    segs = [dataclasses.replace(s, validation=None) for s in r.segments]
    for s in segs:  # each by its checker (held: the hand closed; the hand's own: the arm still)
        if s.group == task.hand.name:
            checker, fingers = task.hand_checker(s.info["arm_q"]), ()
        else:
            checker = task.held_checker if s.object_mode == "held" else task.checker
            fingers = task.free_chain.fingers
        fine = dataclasses.replace(checker, resolution=0.005)
        assert check_segment(fine, s, task.T_g, fingers).ok, s.label
    transport = next(s for s in segs if s.label == "transport")
    again = dataclasses.replace(r, segments=segs, validation=transport.validation)
    write_plan(again, tmp_path / "p.json", scene=task.scene)
    doc = json.loads((tmp_path / "p.json").read_text())
    assert doc["checks"] == {"motion_resolution_m": 0.005, "tolerance_m": task.checker.tolerance}
