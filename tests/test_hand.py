"""The hand that closes (pregrasp.robot.hand): HERB's fingers closed onto the book against
pinocchio's FK and coal (an independent URDF parser), a closing into the table refused by the
exact check, and the grasp's friction against a closed form."""

import dataclasses

import coal
import numpy as np
import pinocchio as pin
import pytest

from pregrasp.planners.segments import Segment
from pregrasp.robot.hand import Contact, friction_needed
from pregrasp.robot.ik import solve_ik
from shared_tasks import TASKS


@pytest.fixture(scope="module")
def task():
    return TASKS.get("book_01")


class PinHand:
    """pinocchio's model of the scene's robot with its collision geometry: the finger links'
    shapes and the tool frame placed for a full configuration."""

    def __init__(self, robot, tool: str):
        self.model = pin.buildModelFromUrdf(str(robot.urdf_path))
        self.data = self.model.createData()
        dirs = [str(d) for d in robot.package_dirs]
        self.geom = pin.buildGeomFromUrdf(
            self.model, str(robot.urdf_path), pin.GeometryType.COLLISION, package_dirs=dirs
        )
        self.gdata = self.geom.createData()
        self.tool = self.model.getFrameId(tool)

    def q(self, values: dict) -> np.ndarray:
        q = pin.neutral(self.model)
        for name, v in values.items():
            q[self.model.joints[self.model.getJointId(name)].idx_q] = v
        return q

    def shapes(self, q, links) -> list:
        """(link, coal shape, T_root_shape) of every collision shape of ``links``, and T_root_tool."""
        pin.framesForwardKinematics(self.model, self.data, q)
        pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata, q)
        out = []
        for k, o in enumerate(self.geom.geometryObjects):
            link = self.model.frames[o.parentFrame].name
            if link in links:
                out.append((link, o.geometry, self.gdata.oMg[k].homogeneous))
        return out, self.data.oMf[self.tool].homogeneous


def _dist(g1, T1, g2, T2) -> float:
    tf = [coal.Transform3s(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3])) for T in (T1, T2)]
    return coal.distance(g1, tf[0], g2, tf[1], coal.DistanceRequest(), coal.DistanceResult())


@pytest.mark.parametrize("scene", ["book_01", "panda_book_01", "ur5e_book_01"])
def test_each_finger_closes_until_it_touches_the_book_by_pinocchio(scene):
    """HERB's BarrettHand (turning fingers), the Panda's and the UR5e's grippers (sliding ones): at
    the closure every finger link is clear of the book (to 1e-6 m) and each finger touches it
    (within 0.5 mm); the joint that stopped each finger moved 0.01 (rad or m) further presses that
    finger into the book: pinocchio's FK of the URDF and coal, not the package's."""
    task = TASKS.get(scene)
    robot, hand, closure = task.scene.robot, task.hand, task.closure
    tool = task.free_chain.frame_names[task.free_chain.tool_frame]
    ph = PinHand(robot, tool)
    book = [(p.shape.coal(), task.T_g @ p.T_object_part) for p in task.scene.obj.parts]

    def finger_gaps(qh, links):
        shapes, T_root_tool = ph.shapes(ph.q(dict(zip(hand.joints, qh, strict=True))), links)
        inv = np.linalg.inv(T_root_tool)
        return [min(_dist(g, inv @ T, b, Tb) for b, Tb in book) for _, g, T in shapes]

    assert all(closure.touching)
    first = [hand.joints.index(f[0]) for f in hand.fingers]
    assert np.all(hand.sign * (closure.q[first] - hand.open[first]) > 0.005)  # every finger closed
    for finger in hand.fingers:
        links = {robot.joints[j].child for j in finger}
        gaps = finger_gaps(closure.q, links)
        assert min(gaps) >= -1e-6 and min(gaps) <= 5e-4
        ks = [hand.joints.index(j) for j in finger]
        moved = [k for k in ks if hand.sign * (closure.q[k] - hand.open[k]) > 1e-9]
        deeper = closure.q.copy()
        deeper[moved[-1]] += 0.01 * hand.sign
        assert min(finger_gaps(deeper, links)) < -1e-4
    # the contacts the grasp's quality uses are on the book's faces, pressing into it
    assert len(closure.contacts) >= 3
    for c in closure.contacts:
        assert np.linalg.norm(c.normal) == pytest.approx(1.0)


def test_the_held_segments_are_checked_with_the_hand_closed(task):
    """The held checker places the fingers where pinocchio places them with the hand closed (so a
    transport is checked with the fingers where they then are), the open checker where they are
    open."""
    chain = task.free_chain
    q = chain.home
    tool = chain.frame_names[chain.tool_frame]
    ph = PinHand(task.scene.robot, tool)
    base = {**task.scene.q_other, **dict(zip(chain.joint_names, q, strict=True))}
    for checker, qh in ((task.held_checker, task.closure.q), (task.checker, task.hand.open)):
        shapes, _ = ph.shapes(
            ph.q({**base, **dict(zip(task.hand.joints, qh, strict=True))}), set(chain.fingers)
        )
        _, _, T_dyn, _ = checker._placements(q[None], None, None)
        placed = {b.name: T_dyn[0, i] for i, b in enumerate(checker.moving)}
        for link, _, T in shapes:
            assert np.abs(task.scene.T_world_robot @ T - placed[link]).max() < 1e-9


def test_a_closing_into_the_table_is_refused(task):
    """The hand pointing down, its open fingertips 1 mm above the table: closing swings them down
    (a splayed finger's tip is lowest upright, 2 mm below where it is open) into the table, which
    the check of the closing segment refuses, naming a finger and the table; pinocchio and coal
    agree that the open hand is clear of the table and the half-closed one is in it."""
    scene, chain, hand = task.scene, task.free_chain, task.hand
    table = scene.table
    tool = chain.frame_names[chain.tool_frame]
    ph = PinHand(scene.robot, tool)
    top = coal.Box(*table.size[:2], 0.04)
    T_top = table.T_world_table @ np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, -0.02], [0, 0, 0, 1.0]])
    fingers = {scene.robot.joints[j].child for j in hand.joints}
    closed = hand.open + np.array([0.18, 0.0] * 3)  # each fingertip at its lowest

    def table_gap(q_arm, qh):
        values = {**scene.q_other, **dict(zip(chain.joint_names, q_arm, strict=True))}
        shapes, _ = ph.shapes(ph.q({**values, **dict(zip(hand.joints, qh, strict=True))}), fingers)
        return min(_dist(g, scene.T_world_robot @ T, top, T_top) for _, g, T in shapes)

    T = table.T_world_table @ np.diag([1.0, -1.0, -1.0, 1.0])  # tool z down, over the table's centre
    T[:3, 3] = table.T_world_table[:3, 3] + [0.0, -0.1, 0.25]
    q = None
    for _ in range(6):  # lower the hand until its open fingertips are 1 mm above the top
        r = solve_ik(chain, T, seed_q=q if q is not None else chain.home, restarts=10, rng=0)
        assert r.success
        q = r.q
        gap = table_gap(q, hand.open)
        if abs(gap - 0.001) < 1e-4:
            break
        T[2, 3] -= gap - 0.001
    assert 0.0 < table_gap(q, hand.open) < 0.0015 and table_gap(q, closed) < -5e-4
    T_obj = scene.T_world_object(scene.obj.start + np.array([0.0, 0.3, 0.0]))  # the book out of the way
    seg = Segment(
        "close",
        hand.open + np.linspace(0, 1, 11)[:, None] * (closed - hand.open),
        "static",
        T_obj[None],
        (task.on_table,),
        group=hand.name,
        info={"arm_q": q.tolist()},
    )
    rep = task.check(seg)
    assert not rep.ok
    v = rep.violation
    assert "table" in (v.a, v.b) and {v.a, v.b} - {"table"} <= fingers


def test_the_friction_a_pinch_needs_is_the_closed_form():
    """Two opposed point contacts on a box's faces, pressing with at most F each, holding a weight
    W along the faces through its centre: the least friction coefficient is W / (2 F); the weight
    5 cm off the contacts' line makes a moment about an axis through both contacts' points, which
    two point contacts cannot balance at any coefficient (inf)."""
    F, W = 10.0, 6.0
    contacts = [
        Contact("a", 0, np.array([0.0, 0.01, 0.0]), np.array([0.0, -1.0, 0.0])),
        Contact("b", 1, np.array([0.0, -0.01, 0.0]), np.array([0.0, 1.0, 0.0])),
    ]
    com = np.zeros(3)
    mu = friction_needed(contacts, F, com, np.array([[0.0, 0.0, -W]]))
    exact = W / (2 * F)
    assert exact <= mu <= exact / np.cos(np.pi / 8) + 2e-3  # the inscribed cone: an upper bound
    off = friction_needed(contacts, F, np.array([0.05, 0.0, 0.0]), np.array([[0.0, 0.0, -W]]))
    assert off == float("inf")


def test_the_friction_need_over_many_loads_is_the_least_at_which_every_one_holds(task):
    """book_01's closed hand against loads of every direction and size (its weight tilted and
    scaled, as a transport's accelerations give): the figure is within the bisection's tolerance
    above the least coefficient at which the one LP over all the loads holds (checked at the figure
    and just below it), and equals that LP's own bisection within the tolerance, whether or not the
    largest load is the one that needs the most."""
    from pregrasp.robot.hand import MU_MAX, MU_TOLERANCE, _holds, _least, finger_forces, grip_weights

    cl = task.closure
    robot, arm = task.scene.robot, task.scene.arm
    tip = finger_forces(robot, arm, cl) * grip_weights(cl.contacts, len(task.hand.fingers))
    obj = task.scene.obj
    vols = np.array([p.shape.volume for p in obj.parts])
    centre = np.array([p.T_object_part[:3, 3] for p in obj.parts]).T @ vols / vols.sum()
    com = task.T_g[:3, :3] @ centre + task.T_g[:3, 3]
    rng = np.random.default_rng(0)
    W = obj.mass * 9.81
    largest_binding = 0
    for _ in range(6):
        loads = rng.normal(size=(12, 3))
        loads *= (W * rng.uniform(0.3, 1.5, 12) / np.linalg.norm(loads, axis=1))[:, None]
        mu = friction_needed(cl.contacts, tip, com, loads)
        ref = _least(cl.contacts, tip, com, loads)
        if not np.isfinite(ref):
            assert mu == ref
            continue
        assert abs(mu - ref) <= MU_TOLERANCE
        assert _holds(cl.contacts, mu, tip, com, loads)
        assert mu == 0.0 or not _holds(cl.contacts, mu - MU_TOLERANCE - 1e-9, tip, com, loads)
        # a hint (the at-rest need that grasp_quality passes) moves the bracket, not the figure:
        # from below, above, at it and far off, within the tolerance above the least
        for hint in (ref - 0.3, ref - 0.01, ref, ref + 0.02, ref + 1.1, 0.001, MU_MAX - 0.01):
            hinted = friction_needed(cl.contacts, tip, com, loads, hint=hint)
            assert _holds(cl.contacts, hinted, tip, com, loads)
            assert hinted == 0.0 or not _holds(cl.contacts, hinted - MU_TOLERANCE - 1e-9, tip, com, loads)
        k = int(np.argmax(np.linalg.norm(loads, axis=1)))
        largest_binding += abs(_least(cl.contacts, tip, com, loads[k : k + 1]) - ref) <= MU_TOLERANCE
    assert largest_binding < 6  # some draws need the fall-back search over all the loads


def _light_book(task, mass: float, mu: float):
    """The task with a lighter book of another friction (its hand closed as before: the grasp's
    contacts do not depend on either)."""
    import copy

    light = copy.copy(task)
    obj = dataclasses.replace(task.scene.obj, mass=mass, mu_finger=mu)
    light.scene = dataclasses.replace(task.scene, obj=obj)
    light._hold(task.grasp)  # everything the grasp derives, from its own scene
    return light


def test_a_held_motion_is_slowed_just_enough_for_the_grip_to_hold(task):
    """A fast held swing whose accelerations the grip cannot take, though it holds the book's weight
    at rest all along (a 0.2 kg book; mu_finger between the two needs): timed with the task's grip
    slow-down, its need (friction_needed's bisection over every sample's load, not the slow-down's
    own linear program) is within grip_margin x mu, every joint within its limits x the scale;
    slowed 10 % less, the same path needs more; unslowed it needs more than mu. A segment that
    holds nothing, and a grasp whose weight alone needs more than it has, are not slowed."""
    from pregrasp.planners.timing import retime, time_segment
    from pregrasp.robot.hand import MU_TOLERANCE

    ch = task.free_chain
    q0 = task.start_set.q[0]
    q1 = np.clip(q0 + np.array([0.6, -0.4, 0.5, -0.5, 0.6, 0.6, 0.6]), ch.lower, ch.upper)
    swing = Segment("transport", np.linspace(q0, q1, 12), "held")
    light = _light_book(task, 0.2, 1.0)
    c = light.closure.contacts
    tip, _, com = light._grip()

    def need(S):
        w, i = light._held_loads(S, com)
        return friction_needed(c, tip, com, w + i), friction_needed(c, tip, com, w)

    fast = time_segment(swing, ch.velocity, ch.acceleration, 0.01, light.timing)
    moving, still = need(fast)
    assert moving > still + 0.02  # the accelerations matter
    target = 0.5 * (moving + still)
    light = _light_book(task, 0.2, target / light.timing.grip_margin)
    assert light.grip_slowdown(swing, fast) > 1.0
    seg = dataclasses.replace(swing)
    report = retime([seg], {"": ch}, light.timing, light.grip_slowdown)
    k = seg.samples.slowdown
    assert k > 1.0 and need(seg.samples)[0] <= target + MU_TOLERANCE
    assert max(report.worst_velocity_ratio, report.worst_acceleration_ratio) <= 1.0 + 1e-9
    less = time_segment(swing, ch.velocity, ch.acceleration, 0.01, light.timing, slowdown=k / 1.1)
    assert need(less)[0] > target
    # nothing held, or a grip the weight alone defeats: not slowed
    assert light.grip_slowdown(dataclasses.replace(swing, object_mode="static"), fast) == 1.0
    weak = _light_book(task, 0.2, 0.5 * still / light.timing.grip_margin)
    assert weak.grip_slowdown(swing, fast) == 1.0
