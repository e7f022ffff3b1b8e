"""Kinematics kernels against pinocchio (an independent URDF parser and FK) and finite differences."""

import numpy as np
import pinocchio as pin
import pytest

from pin_oracle import PinArm
from pregrasp import load_robot
from pregrasp.errors import PregraspInputError
from pregrasp.geometry import make_transform

CASES = [
    ("ur5e", "arm"),
    ("wam7", "right_arm"),
    ("herb", "right_arm"),
    ("herb", "left_arm"),
    ("arms", "right_arm"),
    ("panda", "arm"),  # example-robot-data's own URDFs
    ("ur5", "arm"),
]


@pytest.mark.parametrize("robot_name,group", CASES)
def test_link_and_tool_poses_match_pinocchio(robot_name, group, rng):
    robot = load_robot(robot_name)
    chain = robot.chain(group)
    arm = PinArm(robot, chain)
    model, data = arm.model, arm.data
    qs = rng.uniform(chain.lower, chain.upper, size=(120, chain.dof))
    ours = chain.link_poses(qs)
    worst = 0.0
    for n, q in enumerate(qs):
        pin.framesForwardKinematics(model, data, arm.q(q))
        for f, name in enumerate(chain.frame_names):
            ref = data.oMf[model.getFrameId(name, pin.FrameType.BODY)].homogeneous
            worst = max(worst, np.abs(ours[n, f] - ref).max())
    assert worst < 1e-9


@pytest.mark.parametrize("robot_name,group", CASES)
def test_tool_jacobian_matches_pinocchio(robot_name, group, rng):
    robot = load_robot(robot_name)
    chain = robot.chain(group)
    arm = PinArm(robot, chain)
    qs = rng.uniform(chain.lower, chain.upper, size=(100, chain.dof))
    J = chain.tool_jacobian(qs)
    fid = arm.model.getFrameId(robot.groups[group].tool_frame, pin.FrameType.BODY)
    for n, q in enumerate(qs):
        Jp = pin.computeFrameJacobian(arm.model, arm.data, arm.q(q), fid, pin.LOCAL_WORLD_ALIGNED)[
            :, arm.cols
        ]
        np.testing.assert_allclose(J[n], Jp, atol=1e-9)


def test_base_placement_composes_with_world(rng):
    chain = load_robot("herb").chain("right_arm")
    T = make_transform((0.3, -0.2, 0.1), (0.1, -0.2, 0.7))
    q = rng.uniform(chain.lower, chain.upper, size=(5, chain.dof))
    np.testing.assert_allclose(chain.placed(T).link_poses(q), T @ chain.link_poses(q), atol=1e-12)


@pytest.mark.parametrize("robot_name,group", CASES[:2])
def test_sphere_jacobians_match_finite_differences(robot_name, group, rng):
    chain = load_robot(robot_name).chain(group).placed(make_transform((0.1, 0.2, 0.3), (0, 0, 0.5)))
    qs = rng.uniform(chain.lower, chain.upper, size=(10, chain.dof))
    c, J = chain.spheres(qs)
    assert c.shape == (10, len(chain.sphere_names), 3)
    assert J.shape == (10, len(chain.sphere_names), 3, chain.dof)
    h = 1e-6
    for d in range(chain.dof):
        dq = np.zeros(chain.dof)
        dq[d] = h
        cp, _ = chain.spheres(qs + dq)
        cm, _ = chain.spheres(qs - dq)
        np.testing.assert_allclose(J[..., d], (cp - cm) / (2 * h), atol=1e-8)


def test_tool_jacobian_matches_finite_differences(rng):
    chain = load_robot("herb").chain("right_arm")
    q = rng.uniform(chain.lower, chain.upper, size=chain.dof)
    J = chain.tool_jacobian(q)[0]
    h = 1e-6
    T0 = chain.tool_pose(q)[0]
    for d in range(chain.dof):
        dq = np.zeros(chain.dof)
        dq[d] = h
        Tp, Tm = chain.tool_pose(q + dq)[0], chain.tool_pose(q - dq)[0]
        np.testing.assert_allclose(J[:3, d], (Tp[:3, 3] - Tm[:3, 3]) / (2 * h), atol=1e-8)
        dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ T0[:3, :3].T  # = [omega]x
        omega = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
        np.testing.assert_allclose(J[3:, d], omega, atol=1e-7)


def test_spheres_only_move_with_their_ancestors():
    chain = load_robot("herb").chain("right_arm")
    # only links the group moves carry spheres (the rest of the robot is an exact obstacle)
    assert all(chain.sphere_moved_by[i].any() for i in range(len(chain.sphere_names)))
    i = chain.sphere_links.index("right_wam1")
    assert chain.sphere_moved_by[i].tolist() == [True] + [False] * 6  # moved by j1 alone
    j = chain.sphere_links.index("right_hand")
    assert chain.sphere_moved_by[j].all()


def test_home_is_free_of_self_collision():
    from pregrasp.scene.collision import self_distances

    for name in ("wam7", "herb", "arms"):
        robot = load_robot(name)
        for g in robot.groups:
            chain = robot.chain(g)
            c, _ = chain.spheres(chain.home)
            d, _ = self_distances(c, chain.sphere_radius, chain.self_pairs)
            assert d.min() > 0, (name, g)


def test_plain_urdf_loads_as_serial_chain(tmp_path):
    """The WAM's URDF alone: its hand's finger joints branch off the arm, so the chain's end must
    be named; the arm's seven joints are then the group, the fingers held at 0."""
    urdf = load_robot("wam7").urdf_path
    with pytest.raises(PregraspInputError, match="tool=<link>.*f1_dist"):
        load_robot(urdf)
    robot = load_robot(urdf, tool="tool")
    chain = robot.chain("arm")
    assert chain.dof == 7 and chain.joint_names == tuple(f"j{i}" for i in range(1, 8))
    assert chain.frame_names[chain.tool_frame] == "tool"


def test_rotation_log_is_exact_near_pi(rng):
    """rotation_log against Rodrigues' closed form, for angles within 1e-3 of pi (where the trace
    formula loses digits: the old one erred by up to 9.4e-6 rad), and against it and scipy's
    rotation vector at every angle from 1e-12 rad up (its antisymmetric-part branch below 2 pi / 3,
    scipy's above)."""
    from scipy.spatial.transform import Rotation

    from pregrasp.geometry import rotation_log

    def rodrigues(w):
        a = np.linalg.norm(w)
        k = w / a
        K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K

    for _ in range(200):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = np.pi - 10 ** rng.uniform(-12, -3)
        R = rodrigues(angle * axis)
        w = rotation_log(R)
        assert abs(np.linalg.norm(w) - angle) < 1e-9
        assert np.abs(rodrigues(w) - R).max() < 1e-12
    for _ in range(400):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        angle = rng.choice(
            [10 ** rng.uniform(-12, 0), rng.uniform(0, np.pi), 2 * np.pi / 3 + rng.normal() * 1e-6]
        )
        R = rodrigues(angle * axis)
        w = rotation_log(R)
        assert np.abs(w - angle * axis).max() < 1e-11
        assert np.abs(w - Rotation.from_matrix(R).as_rotvec()).max() < 1e-12


def test_a_plain_urdf_tree_must_name_its_chain_and_then_loads_that_chain(rng):
    """load_robot(urdf): a tree (HERB: two arms, fingers) is refused unless tool= names the chain's
    end; with it, the group is that chain, whose FK equals the robot file's arm."""
    from pregrasp.errors import PregraspInputError
    from pregrasp.robot import load_robot

    herb = load_robot("herb")
    with pytest.raises(PregraspInputError, match="tool=<link>"):
        load_robot(herb.urdf_path)
    plain = load_robot(herb.urdf_path, tool="right_tool")
    a, b = plain.chain("arm"), herb.chain("right_arm")
    assert a.joint_names == b.joint_names
    q = rng.uniform(b.lower, b.upper, (20, b.dof))
    np.testing.assert_allclose(a.link_poses(q)[:, a.tool_frame], b.link_poses(q)[:, b.tool_frame], atol=1e-12)
    assert len(a.sphere_names) > 0  # spheres generated from the URDF primitives
    with pytest.raises(PregraspInputError, match="base"):
        load_robot(herb.urdf_path, tool="right_tool", base="left_tool")


def test_plain_urdf_self_collision_exclusions_from_an_srdf_or_computed(tmp_path):
    """Without an SRDF, the pairs in contact at every sampled configuration are excluded (checked
    against coal at fresh samples: they touch there too) and no pair that can be apart is; with an
    SRDF, its disable_collisions pairs, an unknown link refused."""
    from pregrasp.exact import distance
    from pregrasp.robot import load_robot

    urdf = load_robot("wam7").urdf_path
    plain = load_robot(urdf, tool="tool")
    ex = plain.self_collision_exclude
    assert ex
    rng = np.random.default_rng(5)
    movable = plain.movable_joints
    lo = np.array([plain.joints[j].lower for j in movable])
    hi = np.array([plain.joints[j].upper for j in movable])
    geo = {}
    for g in plain.geometry:
        geo.setdefault(g.link, []).append((g.shape.coal(), g.T_link_geom))
    for q in rng.uniform(lo, hi, (20, len(movable))):
        T = plain.link_poses(dict(zip(movable, q, strict=True)))
        for pair in ex:
            a, b = tuple(pair)
            assert min(distance(ga, T[a] @ Ta, gb, T[b] @ Tb) for ga, Ta in geo[a] for gb, Tb in geo[b]) <= 0
    assert frozenset(("wam1", "wam7")) not in ex
    srdf = tmp_path / "r.srdf"
    srdf.write_text('<robot name="r"><disable_collisions link1="wam1" link2="wam5" reason="x"/></robot>')
    assert load_robot(urdf, tool="tool", srdf=srdf).self_collision_exclude == {frozenset(("wam1", "wam5"))}
    srdf.write_text('<robot name="r"><disable_collisions link1="wam1" link2="nope"/></robot>')
    with pytest.raises(PregraspInputError, match="nope"):
        load_robot(urdf, tool="tool", srdf=srdf)


def test_ur5e_flange_is_the_published_dh_chain(rng):
    """The second arm's URDF against Universal Robots' published DH parameters (standard DH, the
    UR5e's: d1 0.1625, a2 -0.425, a3 -0.3922, d4 0.1333, d5 0.0997, d6 0.0996) on its pedestal."""
    robot = load_robot("ur5e")
    chain = robot.chain("arm")
    d = [0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996]
    a = [0.0, -0.425, -0.3922, 0.0, 0.0, 0.0]
    alpha = [np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0]
    flange = chain.frame_index("gripper")
    for q in rng.uniform(chain.lower, chain.upper, size=(50, chain.dof)):
        T = make_transform((0.0, 0.0, 0.74))  # the pedestal
        for i in range(6):
            ct, st, ca, sa = np.cos(q[i]), np.sin(q[i]), np.cos(alpha[i]), np.sin(alpha[i])
            T = T @ np.array(
                [
                    [ct, -st * ca, st * sa, a[i] * ct],
                    [st, ct * ca, -ct * sa, a[i] * st],
                    [0, sa, ca, d[i]],
                    [0, 0, 0, 1],
                ]
            )
        np.testing.assert_allclose(chain.link_poses(q)[0, flange], T, atol=1e-9)
