"""One task abstraction behind every planner: the drill and a goal-pose book scene plan through the
same functions as the shelf scenes, write the same plan-file schema and survive the independent
replay; task facts are data whose errors name the file and the field."""

import json

import numpy as np
import pytest

from pregrasp.errors import PregraspInputError
from pregrasp.pipeline import plan
from pregrasp.planners.files import write_plan
from pregrasp.tasks.facts import load_facts
from replay_check import replay
from shared_tasks import TASKS


def _replayed(r, task, path):
    write_plan(r, path, scene=task.scene)
    return replay(str(path)), json.loads(path.read_text())


def test_drill_plan_slides_then_lifts_within_the_motor_limits_and_replays(tmp_path):
    task = TASKS.get("drill_01")
    r = plan(task, "reconfiguration")
    assert r.success, r.reason
    labels = [s.label for s in r.segments]
    assert labels == ["approach", "grasp", "close", "slide", "transport"]  # the hand closes, then slides
    problems, doc = _replayed(r, task, tmp_path / "drill.json")
    assert problems == []
    assert doc["schema_version"] == 10 and doc["object"]["parts"][0]["name"] == "battery"
    # the slide starts with the drill where it lies and ends where the lift begins (FK of the ends)
    slide = next(s for s in r.segments if s.label == "slide")
    np.testing.assert_allclose(task.object_pose_of(slide.q[0]), task.scene.obj.start, atol=2e-3)
    np.testing.assert_allclose(task.object_pose_of(slide.q[-1]), r.object_pose, atol=1e-9)
    assert r.costs["reconfiguration_m"] == pytest.approx(np.hypot(*(r.object_pose[:2] - task.rest_pose[:2])))
    # every waypoint of the whole motion within the motors' continuous torques (the task's model)
    assert task.worst_load(r.transport)[0]


def test_drill_without_reconfiguration_has_no_slide():
    task = TASKS.get("drill_01")
    for alg in ("fixed_start", "posture"):
        r = plan(task, alg)
        assert r.success, (alg, r.reason)
        assert [s.label for s in r.segments] == ["approach", "grasp", "close", "transport"]
        np.testing.assert_allclose(r.object_pose, task.rest_pose, atol=1e-3)


def test_an_overloaded_lift_is_a_failed_plan_not_a_success():
    """The drill's motor check is part of the plan: 6 kg fails at the transport, naming the motor."""
    import dataclasses

    from pregrasp.tasks import DrillTask

    task = TASKS.get("drill_01")
    heavy = dataclasses.replace(task.scene, obj=dataclasses.replace(task.scene.obj, mass=6.0))
    r = plan(DrillTask(heavy), "fixed_start")
    assert not r.success and r.stage == "transport" and "motor" in r.reason


def test_a_goal_pose_book_scene_plans_and_replays(tmp_path):
    task = TASKS.get("book_10")
    assert task.goal.kind == "pose" and task.goal.segments == []
    r = plan(task, "reconfiguration", seed=0)
    assert r.success, r.reason
    labels = [s.label for s in r.segments]
    assert labels[0] == "approach" and "push" in labels and labels[-1] == "transport"
    problems, _ = _replayed(r, task, tmp_path / "book.json")
    assert problems == []
    # the transport ends holding the book at the goal pose (FK)
    T = task.free_chain.tool_pose(r.transport[-1])[0] @ r.T_tool_object  # the plan's grasp
    np.testing.assert_allclose(T, task.scene.goal.T_world_object, atol=2e-3)


def test_task_facts_come_from_their_files():
    book, drill = load_facts("book"), load_facts("drill")
    assert (book.model, drill.model) == ("push", "slide")
    assert "pregrasp" in book.algorithms and "pregrasp" not in drill.algorithms
    opts = book.chomp_options(2.0, 50)
    assert (opts.obstacle_weight, opts.start_cost_weight, opts.iterations) == (30.0, 2.0, 50)
    assert drill.chomp_options(1.0, 70).min_iterations == 70  # "all"
    # the task built from a scene reads them
    task = TASKS.get("book_01")
    assert len(task.held) > 0 and task.facts is not None
    assert task.supports[0].last == book.liftoff_fraction


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda d: d["optimizer"].update(obstacle_wieght=3.0), "optimizer.obstacle_wieght"),
        (lambda d: d["liftoff"].update(fraction=1.5), "liftoff.fraction"),
        (lambda d: d["start_set"].update(rule="anywhere"), "start_set.rule"),
        (lambda d: d.update(algorithms=["teleport"]), "algorithms"),
        (lambda d: d["grasp"].pop("approach"), "grasp.approach"),
        (lambda d: d["reconfiguration"].update(replans=2.5), "reconfiguration.replans"),
        (lambda d: d["reconfiguration"].update(replans=-1), "reconfiguration.replans"),
    ],
)
def test_a_bad_facts_file_names_its_field(tmp_path, edit, field):
    import yaml

    from pregrasp.tasks.facts import facts_dir

    doc = yaml.safe_load((facts_dir() / "book.yaml").read_text())
    edit(doc)
    p = tmp_path / "book.yaml"
    p.write_text(yaml.safe_dump(doc))
    with pytest.raises(PregraspInputError) as e:
        load_facts(p)
    assert str(p) in str(e.value) and field in str(e.value)


def test_a_task_cache_is_bounded_and_held_by_the_caller(tmp_path):
    import shutil

    from pregrasp.scene.scene import resolve_scene_path
    from pregrasp.tasks import TaskCache

    other = tmp_path / "drill_02.yaml"
    shutil.copy(resolve_scene_path("drill_01"), other)
    c = TaskCache(size=1)
    a = c.get("drill_01")
    assert c.get("drill_01") is a and len(c) == 1
    b = c.get(other)
    assert len(c) == 1 and c.get(other) is b and c.get("drill_01") is not a
    other.write_text(other.read_text().replace("mass: 2.0 ", "mass: 2.5 "))  # rewritten in place
    assert c.get(other) is not b and c.get(other).mass == 2.5


def test_the_second_arm_plans_its_book_scene_end_to_end(tmp_path):
    """A UR5e (6 DOF, parallel gripper), loaded from its URDF and SRDF: the same planners push the
    book, grasp it and lift it, and the plan survives the independent replay."""
    task = TASKS.get("ur5e_book_01")
    assert task.chain.dof == 6 and task.free_chain.fingers == ("left_finger", "right_finger")
    # seed 1: seed 0's start (S's IK on the goal's branch) fails at the grasp approach, whose
    # backed-off end puts the forearm 0.3 mm into the gripper (refused by the exact check)
    r = plan(task, "reconfiguration", seed=1)
    assert r.success, r.reason
    labels = [s.label for s in r.segments]
    assert labels[0] == "approach" and "push" in labels and labels[-3:] == ["grasp", "close", "transport"]
    problems, _ = _replayed(r, task, tmp_path / "ur.json")
    assert problems == []


def test_a_robot_cache_reparses_a_file_changed_in_any_way(tmp_path):
    """RobotCache keys robots by the content of every file read: the URDF, the SRDF, the robot file."""
    import shutil

    from pregrasp.robot.loading import RobotCache, robots_dir

    for f in ("ur5e.urdf", "ur5e.srdf", "ur5e.yaml", "ur_limits.yaml"):
        shutil.copy(robots_dir() / f, tmp_path / f)
    cache = RobotCache()
    path = tmp_path / "ur5e.yaml"
    a = cache.get(path)
    assert cache.get(path) is a
    srdf = tmp_path / "ur5e.srdf"
    srdf.write_text(
        srdf.read_text().replace(
            '<disable_collisions link1="forearm_link" link2="wrist_2_link" reason="Never"/>', ""
        )
    )
    b = cache.get(path)
    assert b is not a and frozenset(("forearm_link", "wrist_2_link")) not in b.self_collision_exclude
    urdf = tmp_path / "ur5e.urdf"
    urdf.write_text(urdf.read_text().replace('<box size="0.07 0.11 0.07"/>', '<box size="0.07 0.12 0.07"/>'))
    c = cache.get(path)
    assert c is not b and any(tuple(np.round(g.dims, 6)) == (0.07, 0.12, 0.07) for g in c.geometry)


@pytest.mark.parametrize(
    "edit, field",
    [
        (lambda d: d["start_set"].update(rule="table_plane"), "start_set.rule"),
        (lambda d: d["reconfiguration"].update(model="slide"), "reconfiguration.model"),
    ],
)
def test_facts_that_describe_another_task_type_are_refused_by_the_task(tmp_path, edit, field):
    """Every fact is read: a book task's facts saying "slide" or "table_plane" (valid for the
    drill) are refused where the task is built, naming the file and the field."""
    import yaml

    from pregrasp.tasks import BookTask
    from pregrasp.tasks.facts import facts_dir

    doc = yaml.safe_load((facts_dir() / "book.yaml").read_text())
    edit(doc)
    p = tmp_path / "book.yaml"
    p.write_text(yaml.safe_dump(doc))
    facts = load_facts(p)  # valid facts of some task type
    with pytest.raises(PregraspInputError) as e:
        BookTask(TASKS.get("book_01").scene, facts=facts)
    assert str(p) in str(e.value) and field in str(e.value)
    assert load_facts("book").stability_margin == 0.02  # the default: pregrasp.constants' one margin


def test_the_grasp_approach_takes_the_longest_length_the_exact_check_passes():
    """Where the longest approach the arm can do fails the exact check (a link touching another at
    its backed-off end), the next shorter one is taken, and where every one fails, the shortest's
    reason is given, naming its length."""
    task = TASKS.get("book_01")
    S = task.start_set
    lengths = task.facts.grasp_approach
    assert len(lengths) >= 2

    def tool_travel(seg):
        T = task.free_chain.tool_pose(seg.q[[0, -1]])
        return float(np.linalg.norm(T[0, :3, 3] - T[1, :3, 3]))

    # a pose of S from which two approach lengths have their IK line (book_01: 8 and 6.5 cm)
    def able_at(q):
        return [L for L in lengths if task._approach_line(q, L).success]

    i = next((i for i, q in enumerate(S.q) if len(able_at(q)) >= 2), None)
    assert i is not None, "no pose of S has two approach lengths"
    q, planar, able = S.q[i], S.poses[i], able_at(S.q[i])
    whole, _, _ = task.grasp_segment(q, planar)
    assert whole is not None and abs(tool_travel(whole) - able[0]) < 1e-3
    check = task.check

    def refusing(longer_than):
        """The exact check, but a grasp approach longer than this is refused."""
        import dataclasses

        from pregrasp.planners.validate import Contact

        def fake(seg):
            rep = check(seg)
            if seg.label == "grasp" and tool_travel(seg) > longer_than:
                touch = Contact(0.0, "link_a", "link_b", -1e-4)
                return dataclasses.replace(rep, ok=False, reason="link_a penetrates link_b", violation=touch)
            return rep

        return fake

    try:
        task.check = refusing(able[0] - 1e-3)
        seg, _, _ = task.grasp_segment(q, planar)
        assert seg is not None and abs(tool_travel(seg) - able[1]) < 1e-3
        task.check = refusing(0.0)
        seg, why, failure = task.grasp_segment(q, planar)
        assert seg is None and f"({lengths[-1] * 100:g} cm)" in why and failure["segment"] == "grasp"
    finally:
        del task.check
