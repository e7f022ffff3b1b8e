"""The book's grasp set (pregrasp.tasks.grasps): grasps along the spine and turned over, checked
against pinocchio's forward kinematics of the URDF (tool and finger links) and coal's bounding
boxes; S as the union of the grasps' own start sets; the scene and facts fields that shape it."""

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from pin_oracle import PinArm
from pregrasp.errors import PregraspInputError
from pregrasp.tasks import BookTask
from pregrasp.tasks.grasps import grasp_set
from shared_tasks import TASKS, scene

pytestmark = pytest.mark.xdist_group("grasps")


@pytest.fixture(scope="module")
def task():
    return TASKS.get("book_01")


def _pin_world(task):
    """pinocchio's FK of the scene's URDF: (PinArm, geometry model and data, world from root)."""
    robot, chain = task.scene.robot, task.free_chain
    arm = PinArm(robot, chain)
    geom = pin.buildGeomFromUrdf(arm.model, str(robot.urdf_path), pin.GeometryType.COLLISION)
    return arm, geom, geom.createData(), task.scene.T_world_robot


def _tool_and_fingers(task, arm, geom, gdata, T_root, q):
    """T_world_tool and the world corners of every grasping finger's collision box (coal's AABB of
    pinocchio's geometry object at its pinocchio placement)."""
    m, d = arm.model, arm.data
    qf = arm.q(q)
    pin.framesForwardKinematics(m, d, qf)
    pin.updateGeometryPlacements(m, d, geom, gdata, qf)
    tool = task.free_chain.frame_names[task.free_chain.tool_frame]
    T_tool = T_root @ d.oMf[m.getFrameId(tool)].homogeneous
    corners = []
    for k, go in enumerate(geom.geometryObjects):
        link = m.frames[go.parentFrame].name
        if link not in task.free_chain.fingers:
            continue
        g = go.geometry
        g.computeLocalAABB()
        lo, hi = np.asarray(g.aabb_local.min_), np.asarray(g.aabb_local.max_)
        box = np.array(
            [[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
        )
        corners.append((T_root @ gdata.oMg[k].homogeneous @ box.T).T[:, :3])
    return T_tool, np.concatenate(corners)


def test_herb_holds_the_book_along_its_spine_and_turned_over(task):
    """The set of book_01 (HERB, the 28 x 21 cm book, spine_step 3 cm, a slot that takes the book
    turned over): the scene's grasp, the points 3 cm either side and each turned over, all with
    a goal; each grasp's start configurations hold the book where S says it lies (pinocchio's FK
    of the tool), its fingers on the book with the centre of mass between them along the spine
    (pinocchio's finger placements), the hand at the grasp's point of the spine, turned a half turn
    from the scene's grasp where the grasp is turned."""
    offsets = sorted((g.offset, g.turned) for g in task.grasps)
    assert offsets == [(-0.03, False), (-0.03, True), (0.0, False), (0.0, True), (0.03, False), (0.03, True)]
    assert task.grasps[0].offset == 0 and not task.grasps[0].turned  # the scene's grasp first
    np.testing.assert_array_equal(task.grasps[0].T_tool_object, task.scene.obj.T_tool_object)
    assert len(task.views) == 6 and not task.grasp_refused
    arm, geom, gdata, T_root = _pin_world(task)
    S = task.start_set
    L = task.scene.obj.footprint[0]
    for v in task.views:
        idx = np.flatnonzero(S.grasp == v.grasp.index)
        assert len(idx), f"grasp {v.grasp.index} holds no pose of S"
        for i in idx[:: max(1, len(idx) // 3)]:
            T_tool, fingers = _tool_and_fingers(v, arm, geom, gdata, T_root, S.q[i])
            T_obj = task.scene.T_world_object(S.poses[i])
            # the held book is where S's pose puts it, the hand turned a half turn about the
            # book's centre line across the spine from the scene's grasp where the grasp is turned
            np.testing.assert_allclose(T_tool @ v.T_g, T_obj, atol=1e-3)  # IK tolerance
            R_hand = (np.linalg.inv(T_obj) @ T_tool)[:3, :3]
            R_scene = np.linalg.inv(task.scene.obj.T_tool_object)[:3, :3]
            flip = np.diag([-1.0, 1.0, -1.0]) if v.grasp.turned else np.eye(3)
            np.testing.assert_allclose(R_hand, flip @ R_scene, atol=2e-3)
            # the fingers along the spine, in the resting book's frame: on the book, the centre
            # of mass between them
            x = (np.linalg.inv(T_obj) @ np.c_[fingers, np.ones(len(fingers))].T)[0]
            assert -L / 2 - 1e-3 <= x.min() <= 0.0 <= x.max() <= L / 2 + 1e-3
            spine_point = (np.linalg.inv(T_obj) @ np.append(T_tool[:3, 3], 1.0))[0]
            scene_point = (np.linalg.inv(task.scene.obj.T_tool_object) @ np.array([0, 0, 0, 1.0]))[0]
            assert spine_point == pytest.approx(scene_point + v.grasp.offset, abs=2e-3)


def test_a_turned_grasp_places_the_book_turned_over_from_the_same_hand_pose(task):
    """The goal of a turned grasp: the hand at the pre-place pose as the scene's grasp has it
    (pinocchio's FK of both goal configurations), the book left in the slot turned over."""
    arm, geom, gdata, T_root = _pin_world(task)
    base = task.view(0)
    turned = next(v for v in task.views if v.grasp.turned and v.grasp.offset == 0)
    T_a, _ = _tool_and_fingers(base, arm, geom, gdata, T_root, base.goal_q)
    T_b, _ = _tool_and_fingers(turned, arm, geom, gdata, T_root, turned.goal_q)
    np.testing.assert_allclose(T_a, T_b, atol=1e-3)
    # the book left in the slot turned over: the same box (its corners map onto themselves as a
    # set), its frame a half turn from the slot's
    rel = next(s for s in turned.goal.segments if s.label == "release")
    T_slot = task.scene.shelf.T_world_slot
    T_left = rel.object_poses[0]
    np.testing.assert_allclose(T_slot[:3, :3].T @ T_left[:3, :3], np.diag([-1.0, 1.0, -1.0]), atol=1e-9)
    lx, ly, lz = task.scene.obj.parts[0].dims
    box = np.array([[x, y, z, 1.0] for x in (-lx / 2, lx / 2) for y in (-ly / 2, ly / 2) for z in (0.0, lz)])
    placed = [np.sort(np.round((T @ box.T).T[:, :3], 6), axis=0) for T in (T_slot, T_left)]
    np.testing.assert_allclose(placed[0], placed[1], atol=1e-9)


def test_s_is_the_union_of_each_grasps_own_start_set(task):
    """S's poses held by a grasp are exactly the start set of the same scene with that grasp pinned
    as its only one (the oracle: a task that knows no other grasp)."""
    g = next(v.grasp for v in task.views if v.grasp.offset < 0 and not v.grasp.turned)
    obj = dataclasses.replace(task.scene.obj, T_tool_object=g.T_tool_object, grasp_pinned=True)
    pinned = BookTask(dataclasses.replace(task.scene, obj=obj))
    assert len(pinned.grasps) == 1
    mine = task.start_set.poses[task.start_set.grasp == g.index]
    np.testing.assert_allclose(mine, pinned.start_set.poses, atol=1e-12)
    # and the union is every grasp's poses, each pose once per grasp that holds it
    S = task.start_set
    assert sum((S.grasp == v.grasp.index).sum() for v in task.views) == len(S.poses)


def test_the_scene_and_the_facts_shape_the_set(task):
    s = scene("book_01")
    chain = s.chain()
    pinned = dataclasses.replace(s, obj=dataclasses.replace(s.obj, grasp_pinned=True))
    assert len(grasp_set(pinned, chain, 0.03, True)) == 1
    no_turn = dataclasses.replace(s, shelf=dataclasses.replace(s.shelf, turned_over=False))
    assert {g.turned for g in grasp_set(no_turn, chain, 0.03, True)} == {False}
    assert [g.offset for g in grasp_set(s, chain, 0.0, False)] == [0.0]
    # a parallel gripper's 2.2 cm pads hold the spine at the scene's point only; a goal pose takes
    # no turned book
    u = scene("ur5e_book_01")
    assert len(grasp_set(u, u.chain(), 0.03, True)) == 1


def test_a_pinned_grasp_that_is_not_true_or_false_is_refused(tmp_path):
    from pregrasp.scene import load_scene
    from pregrasp.scene.scene import scenes_dir

    text = (scenes_dir() / "book_01.yaml").read_text()
    bad = tmp_path / "pinned.yaml"
    bad.write_text(
        text.replace(
            "    rpy: [1.5707963267948966, 0.0, 3.141592653589793]\n",
            "    rpy: [1.5707963267948966, 0.0, 3.141592653589793]\n    pinned: 1\n",
            1,
        )
    )
    with pytest.raises(PregraspInputError, match=r"object\.grasp\.pinned.*true or false"):
        load_scene(bad)


def test_the_seeds_take_each_pose_first_with_the_grasp_nearest_its_goal(task):
    """The seeds' order over S: every distinct pose once before any pose repeats, each with the
    grasp whose start configuration lies nearest that grasp's goal configuration (joint space),
    among those that do not turn the book over where the pose has such a grasp; every (pose,
    grasp) of S once in all. Every start of S is one the hand can approach (its approach line:
    IK along the tool's approach axis from the shortest of the facts' lengths)."""
    S = task.start_set
    assert all(task.view(int(g)).approachable(q) for q, g in zip(S.q, S.grasp, strict=True))
    order = task.seed_order()
    assert sorted(order.tolist()) == list(range(len(S.poses)))
    keys = [tuple(np.round(p, 6)) for p in S.poses]
    distinct = len(set(keys))
    first = order[:distinct]
    assert len({keys[i] for i in first}) == distinct
    goal = {v.grasp.index: v.goal_q for v in task.views}
    turned = np.array([task.view(int(g)).grasp.turned for g in S.grasp])
    assert turned.any() and not turned.all()
    for i in first:
        rank = [j for j in range(len(keys)) if keys[j] == keys[i]]
        assert not turned[i] or turned[rank].all()
        rank = [j for j in rank if turned[j] == turned[i]]
        d = [np.linalg.norm(S.q[j] - goal[int(S.grasp[j])]) for j in rank]
        assert np.linalg.norm(S.q[i] - goal[int(S.grasp[i])]) == pytest.approx(min(d))
    assert [task.start_index(k) for k in range(3)] == order[:3].tolist()


def test_s_lies_on_the_goal_s_ik_branch():
    """book_10 places the book on the table (a goal pose whose IK branch is far from random IK's):
    S's start configurations, IK from the placement's configuration, lie on its shoulder and elbow
    branch (the signs of joints 2 and 4, checked by pinocchio's FK to hold the book where S says),
    so a transport from them need not cross the shoulder; random restarts alone put 73 of its 110
    on the other shoulder branch, 7.4 rad away (median)."""
    task = TASKS.get("book_10")
    S = task.start_set
    goal = np.array([task.view(int(g)).goal_q for g in S.grasp])
    same = (np.sign(S.q[:, 1]) == np.sign(goal[:, 1])) & (np.sign(S.q[:, 3]) == np.sign(goal[:, 3]))
    assert same.mean() >= 0.95, same.mean()
    assert np.median(np.linalg.norm(S.q - goal, axis=1)) < 1.5
    arm, geom, gdata, T_root = _pin_world(task)
    for i in np.flatnonzero(same)[::10]:  # the configuration holds its pose's grasp (pinocchio FK)
        T_tool, _ = _tool_and_fingers(task, arm, geom, gdata, T_root, S.q[i])
        np.testing.assert_allclose(T_tool, task.view(int(S.grasp[i])).grasp_pose(S.poses[i]), atol=1e-3)
