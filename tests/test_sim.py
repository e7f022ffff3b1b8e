"""The physics replay (MuJoCo) against quasi-static pushing theory, and plans run in it.

Theory (paper Sec. V; pregrasp.push.mechanics): the ellipsoidal limit surface of a uniformly
supported rectangle, twist ~ (f_x, f_y, m / c^2), c its mean distance from the centroid; a point
push that sticks has its centre of rotation on the line through the contact along the push; two
contacts spread +-h follow an arc of the book's centre down to R_min (the motion cone).
"""

import json

import numpy as np
import pytest

from pregrasp.push.mechanics import PushModel, c_rectangle
from pregrasp.sim.pusher import Pusher, two_finger
from shared_tasks import TASKS
from shared_tasks import scene as shared_scene

R = 0.006  # m: the fingers' radius


@pytest.fixture(scope="module")
def book():
    return shared_scene("book_01")


def _face_x(book):
    return -book.obj.footprint[0] / 2 - R - 0.0005  # the carriage's x with its fingers 0.5 mm off the -x face


def test_a_centred_two_finger_push_moves_the_book_straight(book):
    x0 = _face_x(book)
    sim = Pusher(book, [[0, 0.04], [0, -0.04]], radius=R, object_pose=(0, 0, 0))
    out, _ = sim.run(np.array([[x0, 0, 0], [x0 + 0.05, 0, 0]]), np.array([0.0, 0.05 / 0.03]))
    x, y, th = out[-1]
    assert abs(np.degrees(th)) < 0.05 and abs(y) < 1e-4
    assert x == pytest.approx(0.05 - 0.0005, abs=0.002)  # moved with the fingers, after the gap


def test_an_off_centre_push_turns_about_the_quasi_static_centre_of_rotation(book):
    """One finger 6 cm off the centre line, pushing along +x: the measured centre of rotation
    (from the book's motion once in contact) within 25 % of the theory's (sticking contact:
    f_y = x_c d f_x / (c^2 + x_c^2), COR = (-f_y, f_x) / omega, omega = (x_c f_y - d f_x) / c^2)."""
    L, W = book.obj.footprint
    d, x0 = 0.06, _face_x(book)
    sim = Pusher(book, [[0, d]], radius=R, object_pose=(0, 0, 0))
    out, _ = sim.run(np.array([[x0, 0, 0], [x0 + 0.03, 0, 0]]), np.array([0.0, 1.0]))
    i, j = len(out) // 3, len(out) - 1
    dp, dth = out[j, :2] - out[i, :2], out[j, 2] - out[i, 2]
    cor = np.array([-dp[1], dp[0]]) / dth  # relative to the centre of mass
    c, xc = c_rectangle(L, W), -L / 2
    fy = xc * d / (c * c + xc * xc)
    omega = (xc * fy - d) / (c * c)
    theory = np.array([-fy, 1.0]) / omega
    assert np.linalg.norm(cor - theory) <= 0.25 * np.linalg.norm(theory), (cor, theory)
    assert np.sign(dth) == np.sign(omega) and cor[1] < 0  # turns away from the finger's side


def _arc(book, k: float, h: float = 0.04, length: float = 0.15):
    """The book's centre on an arc of radius k R_min (turning left, heading tangent), the two
    fingers rigidly behind its -x face: (final pose, planned final pose)."""
    L, W = book.obj.footprint
    r_min = PushModel.for_rectangle((L, W), book.obj.mu_finger, h).r_min[0]
    radius = k * r_min
    th = np.linspace(0.0, length / radius, 80)
    cx, cy = radius * np.sin(th), radius * (1 - np.cos(th))
    xo = _face_x(book)
    path = np.stack([cx + np.cos(th) * xo, cy + np.sin(th) * xo, th], 1)
    sim = Pusher(book, [[0, h], [0, -h]], radius=R, object_pose=(0, 0, 0))
    out, _ = sim.run(path, radius * th / 0.03)
    return out[-1], np.array([cx[-1], cy[-1], th[-1]])


@pytest.mark.parametrize("k", [1.5, 2.5])
def test_a_two_finger_arc_at_or_above_r_min_is_followed(book, k):
    got, planned = _arc(book, k)
    assert np.hypot(*(got[:2] - planned[:2])) < 0.01 and abs(np.degrees(got[2] - planned[2])) < 3.0


def test_a_two_finger_arc_below_r_min_is_not_followed(book):
    got, planned = _arc(book, 0.5)
    assert np.degrees(planned[2] - got[2]) > 10.0  # the book lags the turn: the fingers slip


@pytest.fixture(scope="module")
def plan_file(tmp_path_factory):
    from pregrasp.pipeline import plan
    from pregrasp.planners.files import write_plan

    task = TASKS.get("book_01")
    r = plan(task, "reconfiguration", seed=0)  # 56 s of motion (Pre-Grasp CHOMP's takes 103 s)
    assert r.success, r.reason
    path = tmp_path_factory.mktemp("sim") / "p.json"
    write_plan(r, path, scene=task.scene)
    return path


def test_a_successful_plan_puts_the_book_in_the_slot_in_physics(plan_file):
    """The plan's motion in physics, the book welded to the hand while held (what the motion does,
    apart from the grasp: the grasp by friction is the test below)."""
    from pregrasp.sim.run import simulate

    rep = simulate(plan_file, weld=True)
    assert rep["grasp"] == "weld" and rep["slip"]["mm"] < 5.0  # stiff, not rigid: the insertion presses it
    assert rep["success"] and rep["final"]["in_goal"], rep["final"]
    assert rep["final"]["object_error_cm"] < 2.0
    labels = [s["label"] for s in rep["segments"]]
    assert labels[0] == "approach" and labels[-1] == "release" and "push" in labels
    assert rep["unexpected_contacts"] == 0, [s["unexpected_contacts"] for s in rep["segments"]]
    assert rep["real_time_factor"] > 1.0  # faster than real time
    push = [s for s in rep["segments"] if s["label"] == "push"][-1]
    assert push["object_error_cm"] < 3.0  # the plan's own push ends within 3 cm of its plan
    assert rep["closed_loop"] and all(r["status"] != "failed" for r in rep["replans"])


def test_closed_loop_execution_corrects_a_start_the_plan_did_not_expect(plan_file):
    """The book starts 1.2 cm and 6 deg from where the plan has it: executed as planned, the grasp
    closes on a book 1.5 cm off o_tau (measured; the slot's insertion happens to forgive it here);
    re-planned from the observed book after the push run (pregrasp simulate's default), it is
    pushed back to o_tau before the grasp (measured 0.2 cm) and ends in the slot."""
    from pregrasp.sim.run import simulate

    off = (0.008, -0.009, np.radians(6.0))
    ol = simulate(plan_file, closed_loop=False, start_offset=off, weld=True)
    cl = simulate(plan_file, start_offset=off, weld=True)
    pre = [s for s in ol["segments"] if s["label"] == "grasp"][0]
    assert pre["object_error_cm"] > 0.5 or pre["object_error_deg"] > 2.5  # open loop: off at the grasp
    assert cl["replans"] and cl["replans"][0]["status"] != "failed", cl["replans"]
    grasp = [s for s in cl["segments"] if s["label"] == "grasp"][0]
    assert grasp["object_error_cm"] < 0.5 and grasp["object_error_deg"] < 2.5
    assert cl["success"], cl["final"]


def test_a_book_whose_grasp_needs_more_friction_than_it_has_slips_out_of_the_fingers(plan_file):
    """Physics without a weld against the grasp's quality (the closed hand's point contacts and
    friction cones, a quasi-static linear program: an independent model): book_01's book (0.8 kg,
    mu_finger 0.6) needs mu 2.45 held by three fingertips (the thumb at 20 N, the two fingers
    opposite at 10 N each), and in physics, held by the fingers alone, it slips out of the hand
    and misses its slot (the other side, a grasp that holds carried to its goal by its fingers, is
    the Panda's: tests/test_meshes.py)."""
    from pregrasp.sim.run import simulate

    heavy = json.loads(plan_file.read_text())["object"]["grasp"]["hand"]
    assert not heavy["holds"] and heavy["friction_needed"] > 1.5 * heavy["mu_finger"]
    rep = simulate(plan_file, closed_loop=False)
    assert rep["grasp"] == "friction" and not rep["final"]["in_goal"] and rep["slip"]["mm"] > 20.0


def _can_render() -> bool:
    """Whether MuJoCo's headless (EGL) renderer starts here: a machine without EGL cannot make videos."""
    import subprocess
    import sys

    code = (
        "import os; os.environ['MUJOCO_GL'] = 'egl'; import mujoco; "
        "mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco/>'), 16, 16)"
    )
    return subprocess.run([sys.executable, "-c", code], capture_output=True, timeout=60).returncode == 0


def test_simulate_refuses_a_failed_plan_and_writes_a_video_of_the_right_size(plan_file, tmp_path):
    """The CLI: a failed plan is refused (exit 2, one line); a short plan (the first two segments
    of a real one) gives a video of the stated size, frame rate and length, and a report."""
    import imageio_ffmpeg

    from test_bad_input import assert_refused, cli

    doc = json.loads(plan_file.read_text())
    bad = dict(doc, status="failed")
    (tmp_path / "bad.json").write_text(json.dumps(bad))
    code, so, se = cli("simulate", str(tmp_path / "bad.json"))
    assert_refused(code, so, se, "bad.json", "status")
    if not _can_render():
        pytest.skip("MuJoCo's EGL renderer does not start on this machine (no libEGL): no video to check")
    short = dict(doc, segments=doc["segments"][:2])
    (tmp_path / "short.json").write_text(json.dumps(short))
    csv_name = doc["motion_csv"]["file"]  # its motion, beside it (each segment takes its own rows)
    (tmp_path / csv_name).write_bytes((plan_file.parent / csv_name).read_bytes())
    code, so, se = cli(
        "simulate",
        str(tmp_path / "short.json"),
        "--video",
        str(tmp_path / "v.mp4"),
        "--report",
        str(tmp_path / "r.json"),
        timeout=120,
    )
    assert code == 1, se  # two segments do not reach the slot: exit 1, and it says so
    assert "NOT reached" in so
    rep = json.loads((tmp_path / "r.json").read_text())
    frames = imageio_ffmpeg.read_frames(str(tmp_path / "v.mp4"))
    meta = next(frames)
    n = sum(1 for _ in frames)
    assert tuple(meta["size"]) == (512, 384) and meta["fps"] == 30
    expected = (rep["simulated_s"] + 0.5) * 30 / 2.0  # 2x speed, the last segment's pause included
    assert abs(n - expected) <= 3, (n, expected)


def test_physics_follows_the_timed_motion_a_controller_is_sent(plan_file, tmp_path):
    """The servos' set points are the plan's motion CSV (the fixed-rate grid): at its rows, each
    segment's set points are the rows themselves, positions and velocities; between them their
    finite-difference accelerations stay within 2 % of the robot file's limits (the timing keeps
    the rows within 0.9 of them; the interpolant overshoots that where the timing's acceleration
    switches between two rows: 1.005 of the limits at most on book_01; a set point linear
    between waypoints jumps in velocity at every one). A CSV that is not the plan's is refused
    (exit 2, naming motion_csv.sha256)."""
    from pregrasp.export import read_motion
    from pregrasp.sim.run import _attach_motion, _follow_motion
    from test_bad_input import assert_refused, cli

    doc = json.loads(plan_file.read_text())
    groups = {g: v["joint_names"] for g, v in doc["groups"].items()}
    segs = [dict(s) for s in doc["segments"]]
    _attach_motion(plan_file, doc, segs, groups)
    names, t, Q, Qd, _ = read_motion(plan_file, doc)
    assert all("motion" in s for s in segs)
    dt = 0.001
    for s in segs:
        tm = s["motion"][0]
        cols = [names.index(j) for j in groups[s["group"]]]
        rows = np.flatnonzero(np.isin(np.round(t, 6), np.round(tm + s["times"][0], 6)))
        assert len(rows) == len(tm)
        q, v = _follow_motion(s["motion"], tm)
        np.testing.assert_allclose(q, Q[rows][:, cols], atol=1e-12)
        np.testing.assert_allclose(v[1:-1], Qd[rows][1:-1][:, cols], atol=1e-12)
        q, _ = _follow_motion(s["motion"], np.arange(0.0, tm[-1], dt))
        ratio = (
            np.abs(np.diff(q, 2, axis=0))
            / dt**2
            / np.asarray(doc["timing"]["limits"][s["group"]]["acceleration"])
        )
        assert ratio.max() <= 1.02, (s["label"], ratio.max())
    # a motion CSV edited after the plan was written is not the plan's
    csv_name = doc["motion_csv"]["file"]
    (tmp_path / "p.json").write_text(plan_file.read_text())
    text = (plan_file.parent / csv_name).read_text().splitlines()
    text[5] = text[5].replace("0", "1", 1)
    (tmp_path / csv_name).write_text("\n".join(text) + "\n")
    code, so, se = cli("simulate", str(tmp_path / "p.json"))
    assert_refused(code, so, se, "p.json", "motion_csv.sha256")


def test_the_cost_to_go_field_is_the_forward_field_read_backward():
    """One search from the target on the reversed graph gives, at the start node, the same push
    distance as a forward search from the start node gives at the target (and 0 at the target)."""
    from pregrasp.sim.pushing import cost_to_go

    task = TASKS.get("book_03")
    target = task.pregrasp_pose()[0]
    L = task.push.lattice
    dist, t_node = cost_to_go(L, target)
    from scipy.sparse import csgraph

    s_node, _ = L.nearest_node(task.scene.obj.start)
    forward = csgraph.dijkstra(
        L.graph(), directed=True, indices=s_node
    )  # the forward search from the start node
    assert dist[t_node] == 0.0 and np.isfinite(dist[s_node])
    assert dist[s_node] == pytest.approx(forward[t_node], rel=1e-9)
    assert np.isinf(dist).any() and (dist >= 0).all()


@pytest.mark.parametrize("offset", [(0.0, 0.0, 0.0), (0.01, 0.0, np.radians(10.0))])
def test_closed_loop_pushing_reaches_the_target_from_the_observed_pose(offset):
    """book_03's push, four runs and side changes, from its start and from 1 cm / 10 deg off it (a
    heading between the lattice's): closed loop ends within 1 cm and 5 deg of the target (open
    loop ends 1.3 and 1.8 cm off: benchmarks/push_physics.py)."""
    from pregrasp.sim.pushing import closed_loop, pose_error

    task = TASKS.get("book_03")
    target = task.pregrasp_pose()[0]
    L = task.push.lattice
    start = np.asarray(task.scene.obj.start, float) + offset
    final = closed_loop(two_finger(task.scene, L.contact.halfwidth, object_pose=start), L, target)
    d, a = pose_error(final, target)
    assert d <= 0.01 and a <= np.radians(5.0), (d, np.degrees(a))
