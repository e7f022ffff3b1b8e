"""Plans that work: one geometric truth (spheres cover the URDF), the exact whole-robot checker
rejects what it must, the fast checker is conservative, and a real plan survives an independent
replay (pinocchio + coal, none of this package's code)."""

import json

import coal
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pregrasp import load_robot
from pregrasp.exact import coal_tf
from pregrasp.geometry import inverse
from pregrasp.pipeline import plan
from pregrasp.planners.files import write_plan
from pregrasp.planners.validate import AllowedContact
from pregrasp.robot.ik import solve_ik
from pregrasp.robot.model import Sphere
from pregrasp.robot.spheres import coverage_gaps
from shared_tasks import TASKS
from shared_tasks import scene as shared_scene


# -- one geometric truth ------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["wam7", "herb", "arms"])
def test_every_shipped_robot_s_spheres_cover_its_moving_links(name):
    robot = load_robot(name)
    moved = set()
    for g in robot.groups.values():
        moved |= robot.moved_links(g.joints)
    geometry = [g for g in robot.geometry if g.link in moved]
    assert geometry and coverage_gaps(geometry, robot.spheres, spacing=0.004) == []


def test_coverage_check_fails_for_a_model_with_a_link_removed():
    robot = load_robot("wam7")
    moved = robot.moved_links(robot.groups["right_arm"].joints)
    geometry = [g for g in robot.geometry if g.link in moved]
    without = [s for s in robot.spheres if s.link != "wam4"]
    gaps = coverage_gaps(geometry, without)
    assert [g.link for g in gaps] == ["wam4"] and gaps[0].gap == np.inf
    # and a sphere shrunk by 5 mm leaves its link's surface uncovered by about that much
    shrunk = [
        Sphere(s.name, s.link, s.center, s.radius - 0.005 if s.link == "wam2" else s.radius)
        for s in robot.spheres
    ]
    gap = [g for g in coverage_gaps(geometry, shrunk) if g.link == "wam2"][0]
    assert 0.004 < gap.gap <= 0.005 + 1e-9


def test_a_hand_written_sphere_file_must_cover_its_links(tmp_path):
    """An override that under-covers a link is refused at load, naming the file and the link."""
    import shutil

    from pregrasp.errors import PregraspInputError
    from pregrasp.robot.loading import robots_dir

    for f in ("wam7.urdf", "wam_collision.yaml", "wam_drives.yaml", "wam_limits.yaml", "barrett_hand.yaml"):
        shutil.copy(robots_dir() / f, tmp_path / f)
    shutil.copy(robots_dir() / "barrett_hand_limits.yaml", tmp_path / "barrett_hand_limits.yaml")
    (tmp_path / "elbow.yaml").write_text(
        "spheres:\n  - {name: elbow, link: wam4, center: [0, 0, 0], radius: 0.06}\n"
    )
    text = (robots_dir() / "wam7.yaml").read_text()
    text = text.replace(
        '  - {file: wam_collision.yaml, prefix: ""}',
        '  - {file: wam_collision.yaml, prefix: ""}\n  - {file: elbow.yaml}',
    )
    (tmp_path / "r.yaml").write_text(text)
    with pytest.raises(PregraspInputError) as e:
        load_robot(tmp_path / "r.yaml")
    assert "elbow.yaml" in str(e.value) and "wam4" in str(e.value) and "5.0 mm" in str(e.value)
    (tmp_path / "elbow.yaml").write_text(
        "spheres:\n  - {name: elbow, link: wam4, center: [0, 0, 0], radius: 0.066}\n"
    )
    r = load_robot(tmp_path / "r.yaml")
    assert [s.radius for s in r.spheres if s.link == "wam4"] == [0.066]


# -- the exact whole-robot checker rejects -------------------------------------------------------
@pytest.fixture(scope="module")
def task():
    return TASKS.get("book_01")


def _coal_pair(task, q, a_link, b_link):
    """coal's distance between two links' primitives at q (the independent oracle)."""
    robot = task.scene.robot
    poses = robot.link_poses(
        {**task.scene.q_other, **dict(zip(task.free_chain.joint_names, q, strict=True))},
        task.scene.T_world_robot,
    )
    best = np.inf
    for ga in [g for g in robot.geometry if g.link == a_link]:
        for gb in [g for g in robot.geometry if g.link == b_link]:
            best = min(
                best,
                _coal(
                    ga.kind,
                    ga.dims,
                    poses[a_link] @ ga.T_link_geom,
                    gb.kind,
                    gb.dims,
                    poses[b_link] @ gb.T_link_geom,
                ),
            )
    return best


def _geom(kind, dims):
    return (
        coal.Box(*dims)
        if kind == "box"
        else coal.Cylinder(*dims)
        if kind == "cylinder"
        else coal.Sphere(*dims)
    )


def _coal(ka, da, Ta, kb, db, Tb):
    tf = lambda T: coal.Transform3s(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))  # noqa: E731
    return coal.distance(
        _geom(ka, da), tf(Ta), _geom(kb, db), tf(Tb), coal.DistanceRequest(), coal.DistanceResult()
    )


def test_checker_rejects_the_right_arm_through_the_left_arm(task):
    """The other arm (stowed) is an obstacle: the right hand driven into it is refused, naming both."""
    scene, chain = task.scene, task.free_chain
    left_elbow = scene.robot.link_poses(scene.q_other, scene.T_world_robot)["left_wam4"][:3, 3]
    T = chain.tool_pose(chain.home)[0]
    T[:3, 3] = left_elbow
    q = solve_ik(chain, T, restarts=40, rng=0, pos_tol=0.02, rot_tol=10.0).q
    assert (
        min(_coal_pair(task, q, f"right_{lk}", "left_wam4") for lk in ("hand", "wam7", "f1_dist", "f3_dist"))
        < -0.005
    )
    rep = task.checker.check(q[None])
    assert not rep.ok and rep.violation.b.startswith("left_") or rep.violation.a.startswith("left_")


def test_checker_rejects_the_held_book_through_the_arm_s_own_links(task):
    """The held book against the arm's own links (all but the fingers holding it): a posture that
    folds it into the upper arm or the shoulder (coal decides) is refused, naming the pair."""
    chain = task.free_chain
    robot = task.scene.robot
    arm_links = ["right_wam1", "right_wam3", "right_wam4", "right_wam5"]
    rng = np.random.default_rng(3)
    found = None
    for _ in range(4000):
        q = rng.uniform(chain.lower, chain.upper)
        T = chain.tool_pose(q)[0] @ task.T_g @ task.scene.obj.parts[0].T_object_part
        poses = robot.link_poses(
            {**task.scene.q_other, **dict(zip(chain.joint_names, q, strict=True))}, task.scene.T_world_robot
        )
        for lk in arm_links:
            g = [g for g in robot.geometry if g.link == lk][0]
            if (
                _coal("box", task.scene.obj.parts[0].dims, T, g.kind, g.dims, poses[lk] @ g.T_link_geom)
                < -0.01
            ):
                found = (q, lk)
                break
        if found:
            break
    assert found is not None
    q, lk = found
    rep = task.checker.check(q[None], attached=task.T_g, excepted=chain.fingers)
    assert not rep.ok
    pairs = {frozenset((c.a, c.b)) for c in rep.violations}
    assert frozenset(("object.book", lk)) in pairs


def test_checker_allows_touching_the_table_at_lift_off_but_not_pressing_5_mm_into_it(task):
    pose, q0 = task.pregrasp_pose()
    chain = task.free_chain
    xi = task.goal.segments[0].q  # any clear continuation; we only look at the first waypoints

    def pressed(depth):
        T = chain.tool_pose(q0)[0]
        T[2, 3] -= depth
        q = solve_ik(chain, T, seed_q=q0, restarts=0).q
        return np.vstack([q0, q, q0, np.repeat(q0[None], 60, 0)])

    ok = task.checker.check(
        pressed(0.001), attached=task.T_g, excepted=chain.fingers, allowed=task.transport_contacts
    )
    assert ok.ok, ok.reason
    bad = task.checker.check(
        pressed(0.005), attached=task.T_g, excepted=chain.fingers, allowed=task.transport_contacts
    )
    assert not bad.ok and {bad.violation.a, bad.violation.b} == {"object.book", "table"}
    assert -0.006 < bad.violations[0].distance < -0.004  # the deepest: 5 mm at the pressed waypoint
    assert xi.shape[1] == 7


def test_checker_rejects_a_pushing_fingertip_1_cm_into_the_table(task):

    pr = task.push_to(task.pregrasp_pose()[0])
    path = pr.path
    T = path.hand_poses[0].copy()
    T_obj = task.scene.T_world_object(path.poses[0])
    allowed = (
        AllowedContact(("object",), "table", 0.002),
        AllowedContact(task.push.lattice.contact.contact_links, "object", 0.002),
    )
    q = solve_ik(task.free_chain, T, restarts=30, rng=0).q
    assert task.checker.check(q[None], object_poses=T_obj[None], allowed=allowed).ok  # the designed contact
    T[2, 3] -= 0.01
    q_low = solve_ik(task.free_chain, T, seed_q=q, restarts=0).q
    rep = task.checker.check(q_low[None], object_poses=T_obj[None], allowed=allowed)
    assert not rep.ok and "table" in (rep.violation.a, rep.violation.b)


def test_a_push_ending_one_lattice_heading_from_the_grasp_is_refused(task):
    task = task.view(task.pregrasp_grasp())  # the grasp S's configuration there holds
    pose, q = task.pregrasp_pose()
    assert task.push_end_matches(pose, q)[0]
    off = pose + np.array([0.0, 0.0, 2 * np.pi / task.push.lattice.K])
    ok, dp, da = task.push_end_matches(off, q)
    assert not ok and da == pytest.approx(np.pi / 8, abs=2e-3)


def test_book_06_path_through_box_a_is_refused():
    """A path whose sweep cuts into box_a between lattice headings fails the continuous check."""
    from pregrasp.push.field import PushPath, validate_path
    from pregrasp.push.planner import PushPlanner

    s = shared_scene("book_06")
    P = PushPlanner(s)
    box = [o for o in s.obstacles if o.name == "box_a"][0]
    c = (inverse(s.table.T_world_table) @ box.T_world_box)[:2, 3]
    th = np.radians(-53.0)  # between lattice headings
    poses = np.array([c + [0.0, 0.22 - 0.02 * i] for i in range(12)])
    poses = np.column_stack([poses, np.full(len(poses), th)])
    path = PushPath(
        poses,
        np.zeros(len(poses), int),
        np.array([-1]),
        np.zeros(len(poses), int),
        np.zeros(0, int),
        np.zeros((len(poses), 4, 4)),
        0.2,
    )
    ok, why, i = validate_path(path, s, P.lattice)
    assert not ok and "box_a" in why and i > 0


def test_the_object_s_clearance_is_coal_s_minimum_over_every_pose_and_box():
    """The push checks' clearance (broad-phase bounds, coal best first) against coal for every
    pose, part and box: the same minimum, pose and box; with a cut, the same where the minimum is
    below it and nothing where it is not."""
    from pregrasp.push.field import object_checks
    from pregrasp.push.planner import PushPlanner

    s = shared_scene("book_06")
    checks = object_checks(PushPlanner(s).lattice, s)
    rng = np.random.default_rng(4)
    signs = set()
    for _ in range(6):  # random walks over the table, past box_a and box_b or into them
        walk = np.cumsum(rng.normal(0, [0.01, 0.01, 0.03], (40, 3)), axis=0)
        poses = walk + [*(rng.uniform(-0.5, 0.5, 2) * s.table.size[:2]), 0.0]
        Tw = s.T_world_object_batch(poses)
        ref = (np.inf, -1, "")
        for i, T in enumerate(Tw):
            for g, Tp in checks.parts:
                for name, bg, Tb in checks.boxes:
                    d = coal.distance(
                        g, coal_tf(T @ Tp), bg, coal_tf(Tb), coal.DistanceRequest(), coal.DistanceResult()
                    )
                    ref = min(ref, (d, i, name), key=lambda x: x[0])
        got = checks.clearance(poses)
        assert got[1:] == ref[1:] and got[0] == pytest.approx(ref[0], abs=1e-12)
        for cut in (ref[0] + 1e-3, ref[0] - 1e-3):
            got = checks.clearance(poses, below=cut)
            want = (pytest.approx(ref[0], abs=1e-12), *ref[1:]) if ref[0] < cut else (np.inf, -1, "")
            assert got == want
        signs.add(bool(ref[0] < 0))
    assert signs == {True, False}  # overlapping and apart


def test_the_optimizer_refuses_its_own_collision_and_names_it():
    """A transport CHOMP cannot clear ends as a failure naming its deepest penetration."""
    from pregrasp.chomp import Chomp, ChompOptions, TransportProblem, straight_line

    s = shared_scene("book_01")
    chain = s.chain()
    world = s.arm_world(chain)
    T = s.T_world_object((0.0, 0.0, 0.0)) @ inverse(s.obj.T_tool_object)
    T[2, 3] -= 0.02  # the hand 2 cm below the top, inside the 4 cm slab: no clear goal
    q = solve_ik(chain, T, restarts=20, rng=0).q
    r = Chomp(TransportProblem(chain, world, q), 21, ChompOptions(iterations=5)).optimize(
        straight_line(chain.home, q, 21)
    )
    assert r.status == "in_collision" and not r.success
    assert r.penetration.b == "table" and r.penetration.depth > 0.01 and "into table" in r.reason


# -- the fast checker is conservative -----------------------------------------------------------
def test_fast_checker_never_calls_clear_what_the_exact_checker_rejects(task):
    """Random states near the table and the shelf: valid in the sphere model implies clear."""
    ck = task.rrt_checker()
    chain = task.chain
    rng = np.random.default_rng(0)
    base = np.vstack([task.goal_q, task.start_set.q[: min(5, len(task.start_set.q))]])
    Q = base[rng.integers(len(base), size=400)] + rng.normal(0, 0.25, (400, chain.dof))
    Q = np.clip(Q, chain.lower, chain.upper)
    valid = ck.states_valid(Q)
    assert 0.05 < valid.mean() < 0.95  # near obstacles: both verdicts occur
    for q in Q[valid][:60]:
        rep = task.checker.check(
            q[None],
            attached=task.T_g,
            excepted=task.free_chain.fingers,
            allowed=(AllowedContact(("object",), "table", 0.002),),
        )
        assert rep.ok, rep.reason


# -- a real plan survives an independent replay ---------------------------------------------------
@pytest.fixture(scope="module")
def book01_plan():
    return plan("book_01", "pregrasp", seed=0, cache=TASKS)


def test_a_successful_plan_is_whole_and_its_push_ends_at_the_grasp(task, book01_plan):
    r = book01_plan
    assert r.success, r.reason
    labels = [s.label for s in r.segments]
    assert (
        labels[0] == "approach"
        and "push" in labels
        and labels[-5:] == ["close", "transport", "insert", "open", "release"]
    )
    assert all(s.validation is not None and s.validation.ok for s in r.segments)
    np.testing.assert_allclose(r.push_path.poses[0], task.scene.obj.start, atol=1e-12)
    task = task.view(r.grasp["index"])  # the grasp of the set the plan holds
    assert task.push_end_matches(r.push_path.poses[-1], r.transport[0])[0]
    t = np.concatenate([s.times for s in r.segments])
    assert np.all(np.diff(t) > 0)


def _same_verdict(rep, ref):
    """The broad-phase checker's report equals the one from every pair at every check point."""
    assert rep.ok == ref.ok and rep.checkpoints == ref.checkpoints
    assert rep.min_distance == pytest.approx(ref.min_distance, abs=1e-7)
    if ref.violation is not None:
        assert (rep.violation.a, rep.violation.b, rep.violation.waypoint) == (
            ref.violation.a,
            ref.violation.b,
            ref.violation.waypoint,
        )
        deepest = lambda r: {(c.a, c.b): round(c.distance, 7) for c in r.violations}  # noqa: E731
        assert deepest(rep) == deepest(ref)
    assert rep.pairs_checked < ref.pairs_checked / 20  # and coal did a small part of the work


def test_the_broad_phase_changes_no_verdict_of_every_pair_at_every_check_point(task, book01_plan):
    """The exact checker's broad phase (bounds, pairs skipped along a motion) against the
    exhaustive check (coal for every pair at every check point): the same verdict, the same first
    violation, the same deepest failing pairs and the same closest distance, for a plan's motions
    with the object at rest, pushed and held, and for the same motions pushed into collision."""
    chain = task.free_chain
    segs = {s.label: s for s in book01_plan.segments}

    def both(seg, q=None, **kw):
        q = seg.q if q is None else q
        if seg.object_mode == "held":
            kw.update(attached=task.T_g, excepted=tuple(chain.fingers))
        else:
            kw.update(object_poses=seg.object_poses)
        return [task.checker.check(q, allowed=seg.allowed, exhaustive=e, **kw) for e in (False, True)]

    _same_verdict(*both(segs["push"]))  # allowed contacts all along
    for label in ("approach", "push", "transport"):
        seg = segs[label]
        low = seg.q.copy()  # the same motion with the shoulder pitched down into the table
        low[len(low) // 3 :, 1] += 0.35
        rep, ref = both(seg, low)
        assert not ref.ok
        _same_verdict(rep, ref)


def test_a_successful_plan_survives_an_independent_replay(tmp_path, task, book01_plan):
    from replay_check import replay

    write_plan(book01_plan, tmp_path / "p.json", scene=task.scene)
    assert replay(str(tmp_path / "p.json")) == []
    # and the replay is not blind: the same file with the transport pushed 4 cm down fails it
    doc = json.loads((tmp_path / "p.json").read_text())
    seg = [s for s in doc["segments"] if s["label"] == "transport"][0]
    q = np.array(seg["q"])
    q[5:40, 1] += 0.25  # the shoulder dips: the arm sweeps through the table
    seg["q"] = q.tolist()
    (tmp_path / "bad.json").write_text(json.dumps(doc))
    assert any("transport" in p for p in replay(str(tmp_path / "bad.json")))
    # nor blind to an object that moves between motions: a transfer that has the book 8 mm from
    # where the push before left it (what the pushing arm once planned at every side switch)
    doc = json.loads((tmp_path / "p.json").read_text())
    i = next(k for k, s in enumerate(doc["segments"]) if s["label"] == "transfer" and k > 0)
    T = np.array(doc["segments"][i]["T_world_object"])
    T[:, 0, 3] += 0.008
    doc["segments"][i]["T_world_object"] = T.tolist()
    (tmp_path / "moved.json").write_text(json.dumps(doc))
    found = replay(str(tmp_path / "moved.json"))
    assert any(f"segment {i} (transfer) has the object 8.0 mm" in p for p in found), found
    # nor to where the plan leaves the book (schema 7): the same plan read against a scene file
    # whose slot lies 3 cm along the row is 30 mm from its goal
    import yaml

    doc = json.loads((tmp_path / "p.json").read_text())
    sc = yaml.safe_load(open(doc["scene_file"]))
    sc["bookshelf"]["slot"]["pose"]["xyz"][0] += 0.03
    (tmp_path / "moved_slot.yaml").write_text(yaml.safe_dump(sc))
    doc["scene_file"] = str(tmp_path / "moved_slot.yaml")
    (tmp_path / "slot.json").write_text(json.dumps(doc))
    found = replay(str(tmp_path / "slot.json"))
    assert any("leaves the object 30.0 mm" in p for p in found), found


def test_every_push_run_starts_where_the_last_one_left_the_book(task):
    """The object poses of consecutive pushing-arm segments join: each run of one side begins with
    the step across the side switch, from the pose the run before ended at (the pushing arm once
    skipped that step: in physics its engage then shoved the book, 9 mm and 3 deg, by surprise)."""
    _, q_pregrasp = task.pregrasp_pose()
    pr, arm, _ = task.push_with_arm(np.array([0.1, -0.1, 0.0]), task.scene.start_q, q_pregrasp)
    assert pr.success and arm.success, pr.reason
    assert len(pr.path.switches) >= 1 and [s.label for s in arm.segments].count("push") >= 2
    segs = arm.segments
    for a, b in zip(segs[:-1], segs[1:], strict=True):
        np.testing.assert_allclose(a.object_poses[-1], b.object_poses[0], atol=1e-9, err_msg=b.label)
        np.testing.assert_allclose(a.q[-1], b.q[0], atol=1e-9)
    np.testing.assert_allclose(segs[-1].object_poses[-1], task.scene.T_world_object(pr.path.poses[-1]))
    # each run's first contact is the hand on that run's side of the book where it rests
    from pregrasp.push.field import hand_poses

    for s in segs:
        if s.label == "push":
            p0 = np.asarray(s.info["table_poses"][0])
            want = hand_poses(task.push.lattice, p0[None], [s.info["side"]], task.scene)[0]
            got = task.free_chain.tool_pose(s.q[0])[0]
            assert np.linalg.norm(got[:3, 3] - want[:3, 3]) < 1e-3


def test_restarts_of_pre_grasp_chomp_start_from_different_seeds():
    a, b = (
        plan("book_01", "pregrasp", seed=0, follow_arm=False, cache=TASKS),
        plan("book_01", "pregrasp", seed=1, follow_arm=False, cache=TASKS),
    )
    assert a.seed_digest and b.seed_digest and a.seed_digest != b.seed_digest


def test_a_urdf_with_mesh_collision_geometry_is_refused_not_ignored(tmp_path):
    from pregrasp.errors import PregraspInputError
    from pregrasp.robot.loading import load_robot as load

    urdf = tmp_path / "m.urdf"
    urdf.write_text(
        '<robot name="m"><link name="base"/><link name="l1"><collision><geometry>'
        '<mesh filename="l1.stl"/></geometry></collision></link>'
        '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>'
    )
    with pytest.raises(PregraspInputError, match=r"link 'l1' collision.*mesh"):
        load(str(urdf))


def test_the_replay_holds_the_hand_where_it_closed(tmp_path, task, book01_plan):
    """Schema 8: the plan closes HERB's hand onto the book before the transport and opens it
    before the release, and the replay holds each group where its last segment left it: a closing
    that goes 0.15 rad past the contact presses the fingers into the book (the close segment
    fails), and the transport is then replayed with the fingers so closed (they are excepted from
    the held book, but not from the table it lifts off)."""
    from replay_check import replay

    write_plan(book01_plan, tmp_path / "p.json", scene=task.scene)
    doc = json.loads((tmp_path / "p.json").read_text())
    labels = [s["label"] for s in doc["segments"]]
    hand = task.hand.name
    assert labels.index("grasp") + 1 == labels.index("close") == labels.index("transport") - 1
    assert labels.index("insert") + 1 == labels.index("open") == labels.index("release") - 1
    assert {doc["segments"][labels.index(k)]["group"] for k in ("close", "open")} == {hand}
    assert doc["groups"][hand]["hand_of"] == task.scene.arm and hand not in doc["joint_names"]
    quality = doc["object"]["grasp"]["hand"]
    assert quality["fingers_touching"] == [True, True, True] and quality["friction_needed_at_rest"] > 0
    seg = doc["segments"][labels.index("close")]
    q = np.array(seg["q"])
    q[-1] += 0.15 * (q[-1] > 1e-9)  # the moved joints past the contact
    seg["q"] = q.tolist()
    (tmp_path / "deep.json").write_text(json.dumps(doc))
    found = replay(str(tmp_path / "deep.json"))
    close = labels.index("close")
    assert any(f"segment {close} (close): object.book into right_f" in p for p in found), found


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1), st.floats(0.0005, 0.03))
def test_thinned_check_points_keep_every_sample_within_the_resolution_of_one(seed, step):
    """A dense motion (a timed one's samples) thinned: the first and the last waypoint are check
    points, the kept ones are waypoints at their own indices, consecutive check points are at most
    the resolution apart (by the motion bound), and every waypoint left out is at most the
    resolution, along the motion, from the check point before it (the bound's own arithmetic)."""
    from pregrasp.robot.motion import checkpoints

    rng = np.random.default_rng(seed)
    L = rng.uniform(0.1, 1.2, 7)
    xi = np.cumsum(rng.normal(0, step, (rng.integers(2, 300), 7)), axis=0)
    res = 0.01
    qs, wps = checkpoints(xi, L, res, thin=True)
    assert wps[0] == 0 and wps[-1] == len(xi) - 1 and np.all(np.diff(wps) > 0)
    whole = np.isclose(wps, np.round(wps))
    np.testing.assert_array_equal(qs[whole], xi[np.round(wps[whole]).astype(int)])
    assert np.all(np.abs(np.diff(qs, axis=0)) @ L <= res + 1e-12)
    cum = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(xi, axis=0)) @ L)])
    kept = np.round(wps[whole]).astype(int)
    before = kept[np.searchsorted(kept, np.arange(len(xi)), side="right") - 1]
    assert np.all(cum - cum[before] <= res + 1e-12)
    full, _ = checkpoints(xi, L, res)
    assert len(qs) <= len(full)


def test_the_timed_motion_checked_at_the_resolution_agrees_with_every_sample_checked(task, book01_plan):
    """The timed motion is checked at the motion resolution, not at every 100 Hz sample: the same
    verdicts as checking every sample, its closest distance within what the skipped samples can
    move, fewer check points; and a sample knocked into the table is still caught (its jump keeps
    it a check point)."""
    import dataclasses

    from pregrasp.planners.timing import timed_segment

    r = book01_plan
    chains = {g: c for g, (c, _) in task.groups().items()}
    fewer = 0
    for seg in r.segments:
        dense = timed_segment(seg, chains[seg.group])
        a, b = task.check_group(dense), task.check_group(dataclasses.replace(dense, dense=False))
        assert a.ok == b.ok and a.within_limits == b.within_limits
        assert b.min_distance <= a.min_distance <= b.min_distance + 0.01 + 1e-9
        fewer += a.checkpoints < b.checkpoints
    assert fewer >= len(r.segments) // 2
    transport = next(s for s in r.segments if s.label == "transport")
    dense = timed_segment(transport, chains[transport.group])
    k = 3  # just after the lift-off: the book's inner half over the table
    T = task.free_chain.tool_pose(dense.q[k])[0]
    T[2, 3] -= 0.03  # the held book 3 cm into the table top
    low = solve_ik(task.free_chain, T, seed_q=dense.q[k], restarts=0)
    assert low.success
    q = dense.q.copy()
    q[k] = low.q
    rep = task.check_group(dataclasses.replace(dense, q=q))
    assert not rep.ok
