"""Both of HERB's arms push (issue: reach): a push run is taken by whichever arm can, the idle arm
waits at its start, and every segment is checked on the whole robot with both arms'
configurations, by this package's checker and by the independent replay (pinocchio + coal)."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pregrasp.pipeline import plan
from pregrasp.planners.files import write_plan
from pregrasp.planners.segments import Segment, continuity_error, idle_error
from pregrasp.push.contact import same_hand
from pregrasp.robot.ik import solve_ik
from shared_tasks import TASKS

ROOT = Path(__file__).resolve().parents[1]
PAPERBACK = str(ROOT / "tests" / "data" / "paperback_15.yaml")


def _replay(path) -> list[str]:
    sys.path.insert(0, str(ROOT / "tools"))
    try:
        from replay_check import replay
    finally:
        sys.path.pop(0)
    return replay(str(path))


@pytest.fixture(scope="module")
def paperback_plan(tmp_path_factory):
    """A 15 cm wide paperback planned from book_01's start into its slot (seed 1: a plan whose
    push both arms share, the test asserts how)."""
    task = TASKS.get(PAPERBACK)
    r = plan(task, "reconfiguration", seed=1)
    out = tmp_path_factory.mktemp("two_arms") / "paperback.json"
    write_plan(r, out, scene=task.scene)
    return task, r, out


def test_herb_s_hands_are_the_same_and_both_arms_push():
    task = TASKS.get("book_01")
    robot = task.scene.robot
    assert same_hand(robot, robot.chain("right_arm"), robot.chain("left_arm"))
    assert [c.arm for c in task.pushers()] == ["right_arm", "left_arm"]
    # another robot's hand (the UR5e's gripper) is not HERB's
    ur5e = TASKS.get("ur5e_book_01").scene.robot
    assert not same_hand(robot, robot.chain("left_arm"), ur5e.chain(next(iter(ur5e.groups))), ur5e)


def test_the_other_arm_plans_in_the_scene_seen_from_it():
    s = TASKS.get("book_01").scene
    left = s.for_arm("left_arm")
    g = s.robot.groups["left_arm"]
    np.testing.assert_allclose(left.start_q, g.stow)  # where book_01 holds it: stowed
    # the planning arm is static there, at its start
    np.testing.assert_allclose([left.q_other[j] for j in s.chain().joint_names], s.start_q)
    assert set(left.q_other).isdisjoint(g.joints)
    assert s.for_arm(s.arm) is s


def test_a_paperback_push_shared_by_both_arms_plans_into_its_slot(paperback_plan):
    task, r, out = paperback_plan
    assert r.status == "success", r.reason
    groups = [s.group for s in r.segments]
    pushes = {s.group for s in r.segments if s.label == "push"}
    assert pushes == {"", "left_arm"}  # both arms push: the path switches arms
    # one arm moves at a time; the idle one is where it started; each group's segments join
    starts = {g: q for g, (_, q) in task.groups().items()}
    assert idle_error(r.segments, starts, task.hand_expected)[0] == 0.0  # the hand: closed while held
    assert idle_error(r.segments, starts)[0] > 0.1  # (which holds it elsewhere than its start)
    assert continuity_error(r.segments, starts)[0] <= 1e-9
    # every hand-over: the arm that pushed returns to its start before the other moves
    arms = [s for s in r.segments if s.group != task.hand.name]
    for a, b in zip(arms[:-1], arms[1:], strict=True):
        if a.group != b.group:
            assert a.label == "return", (a.label, b.label)
    assert "left_arm" in groups and r.segments[-1].group == ""
    assert all(s.validation is not None and s.validation.ok for s in r.segments)
    # the plan file: every segment's group named, the CSV has both arms' joints and the hand's
    doc = json.loads(out.read_text())
    assert doc["schema_version"] == 10
    assert list(doc["groups"]) == ["right_arm", "left_arm", "right_hand"]  # the hand closes (schema 8)
    assert {s["group"] for s in doc["segments"]} == {"right_arm", "left_arm", "right_hand"}
    header = (out.parent / doc["motion_csv"]["file"]).read_text().splitlines()[0].split(",")
    assert header[:3] == ["time_s", "segment", "group"]
    joints = [j for g in ("right_arm", "left_arm", "right_hand") for j in doc["groups"][g]["joint_names"]]
    assert header[3:] == joints + [f"{j}.vel" for j in joints] + [f"{j}.acc" for j in joints]


def test_the_two_arm_plan_replays_clean_and_its_faults_are_found(paperback_plan, tmp_path):
    task, _, out = paperback_plan
    assert _replay(out) == []
    doc = json.loads(out.read_text())
    # the left arm's push with its hand 5 cm lower (IK from each waypoint): into the table, found
    # on the left arm
    k = next(i for i, s in enumerate(doc["segments"]) if s["group"] == "left_arm" and s["label"] == "push")
    chain = task.groups()["left_arm"][0]
    low = []
    for q in np.asarray(doc["segments"][k]["q"]):
        T = chain.tool_pose(q)[0]
        T[2, 3] -= 0.05
        r = solve_ik(chain, T, seed_q=q, restarts=0)
        assert r.success and T[2, 3] < task.scene.table.height  # the tool frame below the top
        low.append(r.q)
    doc["segments"][k]["q"] = np.array(low).tolist()
    doc["segments"] = doc["segments"][: k + 1]  # the plan up to the fault (the whole one replayed above)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    problems = _replay(bad)
    assert any(p.startswith(f"segment {k} (push): left_") for p in problems), problems[:4]
    # the right arm away from its start while the left moves: a left segment that starts where
    # the right arm's configuration would put it is a jump for the left arm's own motion
    doc = json.loads(out.read_text())
    k = next(i for i, s in enumerate(doc["segments"]) if s["group"] == "left_arm")
    doc["segments"][k]["group"] = "right_arm"
    doc["segments"] = doc["segments"][: k + 1]
    bad.write_text(json.dumps(doc))
    assert any("from where right_arm's last motion left it" in p for p in _replay(bad))


def test_the_two_arm_plan_reaches_its_slot_in_physics(paperback_plan):
    _, _, out = paperback_plan
    rep = subprocess.run(
        [
            sys.executable,
            "-m",
            "pregrasp",
            "simulate",
            str(out),
            "--open-loop",
            "--weld",
            "--report",
            str(out) + ".sim",
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert rep.returncode == 0, rep.stderr[-2000:]
    report = json.loads(Path(str(out) + ".sim").read_text())
    assert report["success"], report["final"]
    # the left arm's pushes moved the book in physics: each ends nearer the plan's pose than a
    # third of the way the push moves it (open loop, the pushes' errors add up; the grasp and the
    # slot take out what is left: 0.26 cm from the slot at the end)
    doc = json.loads(out.read_text())
    for i, s in enumerate(doc["segments"]):
        if s["group"] == "left_arm" and s["label"] == "push":
            xy = np.asarray(s["info"]["table_poses"])[:, :2]
            moved_cm = 100 * float(np.linalg.norm(xy[-1] - xy[0]))
            assert report["segments"][i]["object_error_cm"] < moved_cm / 3, (moved_cm, report["segments"][i])


def test_idle_error_finds_an_arm_that_is_not_back_at_its_start():
    a = np.zeros(3)
    moved = Segment("push", np.array([a, a + 0.1]), "static", group="")
    left = Segment("approach", np.array([a, a + 0.2]), "static", group="left")
    starts = {"": a, "left": a}
    d, at, who = idle_error([moved, left], starts)
    assert (round(d, 6), at, who) == (0.1, 1, "")
    back = Segment("return", np.array([a + 0.1, a]), "static", group="")
    assert idle_error([moved, back, left], starts)[0] == 0.0
    # a group's first segment must start at its start
    assert continuity_error([left], {"left": a + 0.05})[0] == pytest.approx(0.05)


def test_the_lattice_counts_a_hand_placement_either_arm_reaches():
    """book_08's book lies where only the left arm's hand reaches its far side: with the right arm
    alone the push lattice reaches none of S (an infeasibility claim), with both arms every
    placement the right arm reaches still counts, more do, and the field reaches S."""
    from pregrasp.push.planner import PushPlanner

    task = TASKS.get("book_08")
    s = task.scene
    assert task.pushing_groups() == ("right_arm", "left_arm")
    right = PushPlanner(s, arms=("right_arm",)).lattice
    both = task.push.lattice
    assert PushPlanner(s).arms == task.pushing_groups()  # the planner's default: every such arm
    assert (both.hand_free >= right.hand_free).all()
    assert both.hand_free.sum() > 1.2 * right.hand_free.sum()
    assert task.infeasibility() is None
    assert (np.isfinite(task.field.dist) & task.graspable).any()


MIRRORED = str(ROOT / "tests" / "data" / "book_01_mirrored.yaml")


def test_the_arm_that_grasps_is_the_one_that_reaches_the_goal(tmp_path):
    """book_01 mirrored (the shelf on the robot's left) still names the right arm, whose wrist
    cannot come within reach of the slot by any grasp of the set: the left arm grasps, pushes and
    places the book, and the independent replay (pinocchio + coal, from the URDF and the scene
    file) finds the plan clean. With the grasping arm pinned to the scene's (facts grasp.arms:
    planning) the task is infeasible, and the claim is the reach's: at the goal the wrist centre
    lies beyond the farthest the right arm's joints put it (pinocchio's FK over random
    configurations never puts it that far)."""
    import dataclasses

    import pinocchio as pin

    from pregrasp.planners.result import StageError
    from pregrasp.scene.scene import load_scene
    from pregrasp.tasks import task_for
    from pregrasp.tasks.facts import load_facts
    from pregrasp.tasks.goals import GOAL_OUT_OF_REACH

    task = TASKS.get(MIRRORED)
    assert task.scene.arm == "left_arm" and task.infeasibility() is None
    tried = {a["arm"]: a for a in task.arms_tried}
    assert tried["left_arm"]["chosen"] and not tried["right_arm"]["chosen"]
    assert tried["right_arm"]["certified"] and GOAL_OUT_OF_REACH in tried["right_arm"]["reason"]
    r = plan(task, "reconfiguration", seed=0)
    assert r.success, r.reason
    assert r.info["grasping_arms"] == task.arms_tried
    out = tmp_path / "mirrored.json"
    write_plan(r, out, scene=TASKS.get(MIRRORED).scene)
    doc = json.loads(out.read_text())
    assert doc["planning_group"] == "left_arm" and doc["joint_names"][0].startswith("left_")
    # the right arm starts (and stays, unless it pushes) where the scene puts it: home
    right = task.scene.robot.groups["right_arm"]
    start = doc["groups"]["right_arm"]["start"] if "right_arm" in doc["groups"] else None
    held = start if start is not None else [doc["other_joints"][j] for j in right.joints]
    np.testing.assert_allclose(held, task.scene.robot.chain("right_arm").home)
    assert _replay(out) == []

    facts = dataclasses.replace(load_facts("book"), grasping_arms="planning")
    with pytest.raises(StageError) as e:
        task_for(load_scene(MIRRORED), facts=facts)
    ev = e.value.evidence
    assert ev is not None and ev["claim"] == GOAL_OUT_OF_REACH and ev["arm"] == "right_arm"
    r_hi = ev["reach_m"][1]
    assert min(ev["beyond_reach_m"]) > 0.1  # every grasp's goal is more than 10 cm beyond it
    # the bound against pinocchio: the wrist centre (on the last joint's axis, where the wrist
    # axes meet) is never farther from the shoulder than r_hi
    robot = task.scene.robot
    model = pin.buildModelFromUrdf(str(robot.urdf_path))
    data = model.createData()
    names = robot.groups["right_arm"].joints
    lo = np.array([robot.joints[j].lower for j in names])
    hi = np.array([robot.joints[j].upper for j in names])
    wrist_joint = model.getJointId(names[-1])
    shoulder_joint = model.getJointId(names[0])
    rng = np.random.default_rng(0)
    far = 0.0
    for qa in rng.uniform(lo, hi, size=(2000, len(names))):
        q = pin.neutral(model)
        for j, v in zip(names, qa, strict=True):
            q[model.joints[model.getJointId(j)].idx_q] = v
        pin.forwardKinematics(model, data, q)
        far = max(
            far,
            float(np.linalg.norm(data.oMi[wrist_joint].translation - data.oMi[shoulder_joint].translation)),
        )
    assert far <= r_hi


def test_a_retreat_out_of_contact_is_checked_whole_not_only_at_its_end():
    """A generated scene (gen_0_12) whose straight retreat out of a push contact ends clear but
    passes 0.9 mm into the stowed left arm on its way: the retreat search checks the whole line on
    the whole robot and takes the next retreat that is clear, so the plan succeeds (before, every
    seed 1-3 failed at the pushing arm on that line), and its retreats pass the exact check."""
    task = TASKS.get(str(ROOT / "tests" / "data" / "retreat_past_the_left_arm.yaml"))
    r = plan(task, "reconfiguration", seed=2, seed_planner="straight")
    assert r.status == "success", r.reason
    retreats = [s for s in r.segments if s.label == "retreat"]
    assert retreats and all(s.validation.ok for s in retreats)
