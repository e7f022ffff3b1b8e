"""A book too narrow for the scene's grasp (issue: reach, books 12-28 cm wide): HERB's hand needs
7.5 cm of a 3 cm book over the edge at book_01's grasp, and a 12 cm book's centre of mass allows
4 cm. The grasp set then holds the hand moved out from the spine, at the least depth whose band
holds an overhang; checked against coal (the hand against the table), pinocchio's FK (where the
hand holds the book) and the independent replay (tools/replay_check.py), which also finds a plan
whose stated grasp is not its T_tool_object."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest

from book_variants import book_of_width, hand_table, out_from_spine, variant
from pin_oracle import PinArm
from pregrasp.pipeline import plan
from pregrasp.planners.files import write_plan
from pregrasp.robot.spheres import SPHERE_TOLERANCE
from pregrasp.tasks import TaskCache
from replay_check import replay  # tools/ (conftest.py puts it on the path)

WIDTH = 0.12

pytestmark = pytest.mark.xdist_group("narrow_books")


@pytest.fixture(scope="module")
def narrow(tmp_path_factory):
    scene = variant(tmp_path_factory.mktemp("narrow"), "narrow_12", book_of_width(WIDTH))
    return TaskCache().get(scene)


def test_the_grasps_move_out_from_the_spine_to_the_least_depth_whose_band_fits(narrow):
    task, f = narrow, narrow.facts
    hi = WIDTH / 2 - f.stability_margin
    deeper = [g for g in task.grasps if g.depth > 0]
    assert deeper and task.grasps[0].depth == 0  # the scene's grasp stays a member, at its depth
    assert task.grasps[0].band[0] > task.grasps[0].band[1]  # whose band is empty
    for g in deeper:
        lo_g, hi_g = g.band
        assert hi_g == pytest.approx(hi, abs=2e-6) and lo_g <= hi_g
        # by coal here: at its depth the hand clears the table at the band's lower end; one depth
        # step nearer the spine it does not clear it even at the largest overhang the centre of
        # mass allows (so the band was empty there: the least depth)
        assert hand_table(task, g.T_tool_object, lo_g) >= SPHERE_TOLERANCE
        nearer = out_from_spine(-f.depth_step) @ g.T_tool_object
        assert hand_table(task, nearer, hi) < SPHERE_TOLERANCE
    # and S holds poses of the deeper grasps only, at overhangs in their bands
    S = task.start_set
    assert len(S.poses) and set(S.grasp) <= {g.index for g in deeper}
    assert (S.overhang <= hi + 1e-9).all()


def test_pinocchio_puts_the_hand_out_from_the_spine_by_the_grasp_s_depth(narrow):
    """At an S configuration of the deeper grasp with the scene's point and palm, pinocchio's FK
    of the URDF puts the tool where the scene's grasp would, moved back along its approach axis
    by the grasp's depth, in the resting book's frame."""
    task = narrow
    g = next(g for g in task.grasps if g.depth > 0 and g.offset == 0 and not g.turned)
    S = task.start_set
    i = np.flatnonzero(S.grasp == g.index)[0]
    chain, robot = task.free_chain, task.scene.robot
    arm = PinArm(robot, chain)
    qf = arm.q(S.q[i])
    pin.framesForwardKinematics(arm.model, arm.data, qf)
    tool = arm.model.getFrameId(chain.frame_names[chain.tool_frame])
    T_tool = task.scene.T_world_robot @ arm.data.oMf[tool].homogeneous
    T_obj = task.scene.T_world_object(S.poses[i])
    T_scene = task.scene.obj.T_tool_object  # the scene's grasp: object in the tool frame
    want = T_obj @ np.linalg.inv(T_scene) @ out_from_spine(-g.depth)
    np.testing.assert_allclose(T_tool, want, atol=2e-3)  # the IK's tolerance


def test_a_12_cm_book_plans_into_its_slot_by_a_grasp_out_from_the_spine(narrow, tmp_path):
    r = plan(narrow, "reconfiguration", seed=0)
    assert r.status == "success", r.reason
    assert r.grasp["depth_m"] > 0
    hand = r.grasp["hand"]
    assert all(hand["fingers_touching"])
    # every closed finger's contact at least the facts' bite in from the spine
    T = np.linalg.inv(narrow.view(r.grasp["index"]).T_g)
    for c in hand["contacts"]:
        y = (T[:3, :3] @ np.asarray(c["point_tool"]) + T[:3, 3])[1]
        assert y + WIDTH / 2 >= narrow.facts.bite - 1e-9
    out = tmp_path / "narrow.json"
    write_plan(r, out, scene=narrow.scene)
    assert replay(out) == []
    # a plan whose stated grasp is not its T_tool_object is found
    doc = json.loads(out.read_text())
    doc["object"]["grasp"]["depth_m"] = 0.0
    bad = tmp_path / "misstated.json"
    bad.write_text(json.dumps(doc))
    problems = replay(bad)
    assert any("not the grasp its object.grasp states" in p for p in problems), problems


@pytest.mark.parametrize("width", [0.12, 0.1414, 0.1529, 0.1566, 0.21])
def test_the_band_s_upper_end_passes_the_stability_test(tmp_path, width):
    """A pose at the band's upper end keeps the centre of mass the margin inside the edge, and the
    stability rule (the table's containment test) agrees along every edge: at
    exactly the margin its float sums rounded either way (generated books 15.66 and 15.29 cm wide
    had every pose of S refused by stability)."""
    from pregrasp.chomp.constraints import table_edges
    from pregrasp.scene import load_scene
    from pregrasp.tasks.facts import load_facts
    from pregrasp.tasks.grasps import overhang_band

    f = load_facts("book")
    s = load_scene(variant(tmp_path, "band", book_of_width(width)))
    hw = width / 2
    _, hi = overhang_band(s, s.chain(), s.obj.T_tool_object, f.stability_margin, f.lifts[-1])
    assert hw - hi >= f.stability_margin and hi == pytest.approx(hw - f.stability_margin, abs=2e-6)
    for e in table_edges(s.table.size):
        for t in np.linspace(e.lo + f.stability_margin + 0.005, e.hi - f.stability_margin - 0.005, 7):
            p = e.pose_at(t, hi, hw)
            c, si = np.cos(p[2]), np.sin(p[2])
            com = p[:2] + np.array(
                [c * s.obj.com[0] - si * s.obj.com[1], si * s.obj.com[0] + c * s.obj.com[1]]
            )
            assert s.table.contains_xy(com, f.stability_margin), (e, t)
