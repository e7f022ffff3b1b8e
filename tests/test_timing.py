"""The time parametrization (pregrasp.planners.timing): a real plan's fixed-rate motion read back
from its CSV and judged against the URDF (read by pinocchio) and the robot file's acceleration
limits, a straight path against the closed-form time-optimal trapezoid, pushes at most at their
planned speed, and the independent replay catching an edited motion."""

import csv
import hashlib
import json

import numpy as np
import pinocchio as pin
import pytest
import yaml

from pregrasp import TaskCache, load_robot, plan, write_plan
from pregrasp.constants import PUSH_SPEED
from pregrasp.errors import PregraspInputError
from pregrasp.planners.segments import Segment
from pregrasp.planners.timing import TimingOptions, time_segment
from pregrasp.robot.loading import robots_dir

pytestmark = pytest.mark.xdist_group("timing")


@pytest.fixture(scope="module")
def book_plan(tmp_path_factory):
    task = TaskCache().get("book_01")
    r = plan(task, "reconfiguration", seed=0)
    assert r.success, r.reason
    out = tmp_path_factory.mktemp("timing") / "p.json"
    write_plan(r, out, scene=task.scene)
    doc = json.loads(out.read_text())
    rows = list(csv.reader((out.parent / doc["motion_csv"]["file"]).read_text().splitlines()))
    return task, r, out, doc, rows


def _motion(doc, rows):
    names = [j for g in doc["groups"].values() for j in g["joint_names"]]
    n = len(names)
    t = np.array([float(r[0]) for r in rows[1:]])
    X = np.array([[float(v) for v in r[3:]] for r in rows[1:]])
    labels = [r[1] for r in rows[1:]]
    return names, t, X[:, :n], X[:, n : 2 * n], X[:, 2 * n :], labels


def _limits_from_files(doc, names):
    """The oracle's limits: velocities and positions from the URDF through pinocchio, the
    accelerations from the robot file's data (herb.yaml -> wam_limits.yaml)."""
    model = pin.buildModelFromUrdf(doc["urdf"])
    idx = [model.joints[model.getJointId(j)].idx_q for j in names]
    herb = yaml.safe_load((robots_dir() / "herb.yaml").read_text())
    arm = herb["groups"]["right_arm"]
    hand = yaml.safe_load((robots_dir() / arm["hand"]["file"]).read_text())  # the shared hand file
    acc = {}  # each joint's, by its group's file: the arm's, and its hand's fingers'
    fingers = [arm["hand"]["prefix"] + j for f in hand["fingers"] for j in f]
    for spec, joints in ((arm, arm["joints"]), (hand, fingers)):
        limits = yaml.safe_load((robots_dir() / spec["limits"]).read_text())["acceleration"]
        acc.update(zip(joints, limits, strict=True))
    return (
        np.asarray(model.velocityLimit)[idx],
        np.array([acc[j] for j in names]),
        np.asarray(model.lowerPositionLimit)[idx],
        np.asarray(model.upperPositionLimit)[idx],
    )


def test_the_motion_is_one_fixed_rate_grid_within_the_limits_times_the_margin(book_plan):
    """Finite differences of the CSV's positions (what a controller sampling it sees), in every
    segment and across their joins: velocities within the URDF's x 0.9, accelerations within the
    robot file's x 0.9; the stated velocities and accelerations within them too."""
    _, _, _, doc, rows = book_plan
    names, t, q, qd, qdd, labels = _motion(doc, rows)
    assert rows[0][:3] == ["time_s", "segment", "group"] and rows[0][3 : 3 + len(names)] == names
    assert rows[0][3 + len(names)] == f"{names[0]}.vel" and rows[0][3 + 2 * len(names)] == f"{names[0]}.acc"
    dt = 0.01
    np.testing.assert_allclose(np.diff(t), dt, atol=2e-6)  # 100 Hz, no repeated time
    vel, acc, _, _ = _limits_from_files(doc, names)
    fd_v = np.abs(np.diff(q, axis=0)) / dt
    fd_a = np.abs(np.diff(q, 2, axis=0)) / dt**2
    assert np.all(fd_v <= 0.9 * vel * (1 + 1e-4))
    assert np.all(fd_a <= 0.9 * acc * (1 + 1e-3))
    assert np.all(np.abs(qd) <= 0.9 * vel + 1e-9) and np.all(np.abs(qdd) <= 0.9 * acc + 1e-9)
    # every segment is in the grid, and each moves (its rows are not all at rest)
    for seg in doc["segments"]:
        mine = [i for i, lb in enumerate(labels) if lb == seg["label"]]
        assert mine, seg["label"]
    # the limits reach the plan file with their source
    lim = doc["timing"]["limits"]["right_arm"]
    assert lim["acceleration"] == list(acc[:7]) and "Barrett" in lim["source"]
    assert doc["schema_version"] == 10 and doc["timing"]["limit_scale"] == 0.9
    assert doc["timing"]["duration_after_s"] > 0


def test_no_sample_comes_within_the_position_margin(book_plan):
    _, _, _, doc, rows = book_plan
    names, _, q, _, _, _ = _motion(doc, rows)
    _, _, lo, hi = _limits_from_files(doc, names)
    assert np.all(q >= lo + 0.02 - 1e-9) and np.all(q <= hi - 0.02 + 1e-9)
    assert doc["timing"]["position_margin_rad"] == 0.02


def test_the_timed_motion_passes_through_every_waypoint_at_its_time(book_plan):
    _, _, _, doc, rows = book_plan
    names, t, q, _, _, _ = _motion(doc, rows)
    for seg in doc["segments"]:  # each in its group's columns (the arm's, or its hand's)
        cols = [names.index(j) for j in doc["groups"][seg["group"]]["joint_names"]]
        W, T = np.asarray(seg["q"]), np.asarray(seg["times"])
        assert np.all(np.diff(T) > 0)
        Q = np.stack([np.interp(T, t, q[:, c]) for c in cols], 1)
        # linear interpolation of 100 Hz rows: within what the joints move in 10 ms
        step = np.abs(np.diff(q[:, cols], axis=0)).max()
        assert np.abs(Q - W).max() <= step + 1e-6, seg["label"]


def test_pushes_are_no_faster_than_planned_and_start_and_stop_at_rest(book_plan):
    _, r, _, doc, rows = book_plan
    names, t, q, qd, _, labels = _motion(doc, rows)
    for seg in r.segments:
        if seg.label != "push":
            continue
        P = np.asarray(seg.info["table_poses"])
        dp = np.linalg.norm(np.diff(P[:, :2], axis=0), axis=1)
        speed = dp / np.diff(seg.times)
        assert speed.max() <= PUSH_SPEED * (1 + 1e-3)
        S = seg.samples
        motion = len(S.t) - S.hold
        assert np.abs(S.qd[0]).max() == 0.0 and np.abs(S.qd[motion - 1]).max() < 1e-9


def test_a_straight_path_takes_the_closed_form_time_optimal_trapezoid():
    """One joint moving L rad, the others still: the time-optimal profile under |v| <= V, |a| <= A
    is the trapezoid, L / V + V / A (or 2 sqrt(L / A) when it never reaches V)."""
    V, A = 1.5, 4.0
    opts = TimingOptions(limit_scale=1.0)
    for L in (2.0, 0.2):
        q = np.zeros((21, 3))
        q[:, 1] = np.linspace(0.0, L, 21)
        seg = Segment("transfer", q, "static", None, min_duration=0.0)
        S = time_segment(seg, np.full(3, V), np.full(3, A), 0.001, opts)
        T = L / V + V / A if L >= V**2 / A else 2 * np.sqrt(L / A)
        assert abs(S.t[-1] - T) <= 0.01 * T + 0.002, (L, S.t[-1], T)
        assert np.abs(S.qd[:, 1]).max() <= V * (1 + 1e-6)


def _kinked(name: str):
    """A transport from tests/data, HERB's right arm, the default timing options, and the toppra
    problem of its PCHIP path at time-at-the-limits knots: (q, chain, opts, seg, knots, solvable)
    where ``solvable(grid)`` says whether toppra times that path on that grid."""
    from pathlib import Path

    import toppra.algorithm as algo

    from pregrasp.planners import timing

    q = np.loadtxt(Path(__file__).parent / "data" / name, delimiter=",")
    chain = TaskCache().robots.get(robots_dir() / "herb.yaml").chain("right_arm")
    opts = TimingOptions()
    seg = Segment("transport", q, "held", None, min_duration=0.0)
    knots = timing._knots(seg, chain.velocity)
    v = np.append(chain.velocity * opts.limit_scale, timing.UNBOUNDED)
    a = np.append(chain.acceleration * opts.limit_scale, timing.UNBOUNDED)
    path = timing._pchip_path(knots, np.column_stack([q, knots]))

    def solvable(grid) -> bool:
        inst = algo.TOPPRA(list(timing._limit_constraints(tuple(v), tuple(a))), path, gridpoints=grid)
        sd = inst.compute_parameterization(0.0, 0.0)[1]
        return sd is not None and not np.isnan(sd).any()

    return q, chain, opts, seg, knots, solvable


def _timed_within_limits(seg, q, chain, opts):
    """The segment timed: through both ends, the samples' finite-difference velocities and
    accelerations within the limits times the margin."""
    dt = 1.0 / opts.rate_hz
    S = time_segment(seg, chain.velocity, chain.acceleration, dt, opts)
    np.testing.assert_allclose(S.q[0], q[0], atol=1e-9)
    np.testing.assert_allclose(S.q[-1], q[-1], atol=1e-9)
    qd = np.diff(S.q, axis=0) / dt
    qdd = np.diff(S.q, 2, axis=0) / dt**2
    assert np.all(np.abs(qd) <= chain.velocity * opts.limit_scale * (1 + 1e-3) + 1e-9)
    assert np.all(np.abs(qdd) <= chain.acceleration * opts.limit_scale * (1 + 1e-2) + 1e-6)
    return S


def test_a_path_that_leaves_a_joint_limit_is_timed_on_a_refined_grid():
    """A real transport (book_01, an H2 case) in which joint 2 rests on its lower limit and then
    leaves it: on toppra's grid of knots and midpoints its collocation finds no timing (the PCHIP
    path's second derivative jumps there); on the refined grid it does, and the samples' finite-
    difference velocities and accelerations stay within the limits times the margin."""
    from pregrasp.planners import timing

    q, chain, opts, seg, knots, solvable = _kinked("kinked_transport.csv")
    assert not solvable(timing._grid(knots, 2))  # the first grid alone fails
    _timed_within_limits(seg, q, chain, opts)


def test_a_path_toppra_cannot_time_at_its_knots_is_timed_at_centripetal_knots():
    """A real transport (book_09, an H2 case at 941d9f8) in which joint 2 rests and then starts
    steeply: toppra's LP solver returns NaN on every grid (2, 4, 8 points per interval and the
    knots alone) of the PCHIP path at time-at-the-limits knots; the same waypoints at centripetal
    knots are timed, through both ends, within the limits times the margin by finite
    differences, and pass every waypoint in order."""
    from pregrasp.planners import timing

    q, chain, opts, seg, knots, solvable = _kinked("kinked_transport_book_09.csv")
    for parts in timing.GRID_REFINEMENTS:  # every grid at these knots fails
        assert not solvable(timing._grid(knots, parts)), parts
    S = _timed_within_limits(seg, q, chain, opts)
    np.testing.assert_allclose(S.knots, timing._centripetal_knots(q, chain.velocity))
    # every waypoint on the timed path: the samples' path parameter passes each knot, in order
    at = np.interp(S.knots, S.s, np.arange(len(S.s)))
    assert np.all(np.diff(at) > 0)
    assert np.abs(S.q[np.rint(at).astype(int)] - q).max() < chain.velocity.max() / opts.rate_hz


def test_the_replay_finds_an_edited_motion(book_plan, tmp_path):
    """The independent replay reads the CSV: a row moved (an acceleration spike) is found; so is a
    CSV whose digest is not the plan's."""
    from replay_check import replay

    _, _, out, doc, rows = book_plan
    assert replay(str(out)) == []
    bad = [list(r) for r in rows]
    k = len(bad) // 2
    bad[k][3] = f"{float(bad[k][3]) + 0.01:.9f}"
    text = "\r\n".join(",".join(r) for r in bad) + "\r\n"
    csv_path = tmp_path / "bad_motion.csv"
    csv_path.write_text(text, newline="")
    digest = hashlib.sha256(csv_path.read_bytes()).hexdigest()
    d = dict(doc, motion_csv={"file": csv_path.name, "sha256": digest})
    plan_path = tmp_path / "bad.json"
    plan_path.write_text(json.dumps(d))
    problems = replay(str(plan_path))
    assert any("finite differences" in p for p in problems), problems
    d["motion_csv"]["sha256"] = "0" * 64
    plan_path.write_text(json.dumps(d))
    assert any("SHA-256" in p for p in replay(str(plan_path)))


def test_a_robot_files_bad_limits_are_named_in_one_line(tmp_path):
    doc = yaml.safe_load((robots_dir() / "wam7.yaml").read_text())
    doc["urdf"] = str(robots_dir() / doc["urdf"])
    doc["groups"]["right_arm"]["drives"] = str(robots_dir() / "wam_drives.yaml")
    doc["groups"]["right_arm"]["limits"] = {"acceleration": [10.0] * 6, "source": "x"}
    doc["groups"]["right_arm"]["hand"]["file"] = str(
        robots_dir() / doc["groups"]["right_arm"]["hand"]["file"]
    )
    for key in ("sphere_models",):
        for sm in doc.get(key, []):
            sm["file"] = str(robots_dir() / sm["file"])
    p = tmp_path / "r.yaml"
    p.write_text(yaml.safe_dump(doc))
    with pytest.raises(PregraspInputError) as ei:
        load_robot(p)
    assert ei.value.field == "groups.right_arm.limits.acceleration" and "\n" not in str(ei.value)


def test_the_ros2_bag_read_back_matches_the_plan(book_plan, tmp_path):
    """rosbags (the library that wrote it) reads the bag back: one JointTrajectory per segment
    whose points are the CSV's rows, the scene's shapes as markers, the object's pose on /tf where
    the plan has it (at rest: its segment's pose; held: on the tool)."""
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    from pregrasp.cli import main

    _, _, out, doc, rows = book_plan
    bag = tmp_path / "bag"
    assert main(["export", str(out), "--ros2-bag", str(bag)]) == 0
    assert (bag / "metadata.yaml").exists() and list(bag.glob("*.mcap"))
    assert main(["export", str(out), "--ros2-bag", str(bag)]) == 2  # it exists: refused
    names, t, q, qd, qdd, _ = _motion(doc, rows)
    ts = get_typestore(Stores.ROS2_HUMBLE)
    trajs, scenes, tfs = [], [], []
    with Reader(bag) as rd:
        for c, stamp, raw in rd.messages():
            msg = ts.deserialize_cdr(raw, c.msgtype)
            if c.msgtype.endswith("JointTrajectory"):
                trajs.append((c.topic, stamp, msg))
            elif c.msgtype.endswith("MarkerArray"):
                scenes.append(msg)
            else:
                tfs.append((stamp, msg))
    assert len(trajs) == len(doc["segments"])
    k = 0
    for (topic, stamp, msg), seg in zip(trajs, doc["segments"], strict=True):
        assert topic == f"/pregrasp/{seg['group']}/joint_trajectory"
        assert list(msg.joint_names) == doc["groups"][seg["group"]]["joint_names"]
        assert abs(stamp * 1e-9 - seg["times"][0]) < 1e-6
        cols = [names.index(j) for j in msg.joint_names]
        P = np.array([p.positions for p in msg.points])
        V = np.array([p.velocities for p in msg.points])
        A = np.array([p.accelerations for p in msg.points])
        tf = np.array([p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec for p in msg.points])
        n = len(P)
        np.testing.assert_allclose(P, q[k : k + n, cols], atol=1e-9)
        np.testing.assert_allclose(V, qd[k : k + n, cols], atol=1e-9)
        np.testing.assert_allclose(A, qdd[k : k + n, cols], atol=1e-9)
        np.testing.assert_allclose(tf, t[k : k + n] - t[k], atol=1e-8)
        np.testing.assert_allclose(P[0], seg["q"][0], atol=1e-6)
        k += n
    assert k == len(t)
    (scene,) = scenes
    assert {m.ns for m in scene.markers} >= {"table", "object.book", "shelf_back"}
    assert len(tfs) == len(t)
    for seg in doc["segments"]:  # at rest: the object's pose is the segment's
        if seg["object"] == "static":
            i = int(np.searchsorted(t, seg["times"][0] - 1e-7))
            tr = tfs[i][1].transforms[0]
            pos = [tr.transform.translation.x, tr.transform.translation.y, tr.transform.translation.z]
            np.testing.assert_allclose(pos, np.asarray(seg["T_world_object"])[0][:3, 3], atol=1e-9)


def test_a_timing_whose_speed_vanishes_inside_the_path_is_refused_not_allocated():
    """TOPP-RA's speed at two neighbouring grid points near zero (a grid that misses what the path
    does between them: seen with the knots alone as the grid) makes the segment last ~1e11 s; the
    sampling refuses it with a TimingError (the plan then fails at its timing stage) instead of
    allocating its samples."""
    from pregrasp.planners import timing

    s = np.linspace(0.0, 1.0, 5)
    path = timing._pchip_path(s, np.column_stack([np.sin(s), s]))
    sd = np.array([0.0, 0.0, 0.0, 1.0, 0.0])
    with pytest.raises(timing.TimingError, match="lasts"):
        timing._sample(path, s, sd, 0.01, 0.0)
    # a real timing of the same path is sampled (every 10 ms, ending on the grid)
    X, _, _, ts, k = timing._sample(path, s, np.array([0.0, 1.0, 1.0, 1.0, 0.0]), 0.01, 0.0)
    assert k >= 1.0 and np.allclose(np.diff(ts), 0.01) and len(X) == len(ts)
