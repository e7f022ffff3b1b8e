"""`pregrasp simulate`: a plan file replayed in MuJoCo physics.

The robot's joints follow the plan's timed motion, the fixed-rate grid of its motion CSV that a
controller is sent (schema 6; between its rows the quintic through their positions, velocities and
accelerations, as a ros2_control joint trajectory controller interpolates them; a push re-planned
in the loop its own timed motion, :mod:`pregrasp.sim.replan`; a plan before schema 6, linear
between its waypoints), held during the
pauses between segments, written every step as an ideal stiff servo; the object moves only
through physics: pushed through real contact with the hand, resting on its support of many
contacts, and held from the first ``held`` segment until the next that is not (the release): by a
hand that closes (plan schema 8), whose fingers are then position servos pressing onto it with the
hand's force, so that friction holds it (the report gives its slip in the hand through the held
segments); or, with ``--weld``, welded to the tool with the pose it has relative to the tool at
that instant (no snap to the planned grasp); a gripper whose fingers do not move holds it by its
contacts alone, as it is (``fixed``). Per segment the report gives
the object's pose error at its end against the plan (cm, deg) and the contacts the plan does not
allow (bodies, depth, first time); at the end, the object's pose against the goal (the slot, or
the goal pose).

A book plan's pushes run closed loop by default: after each push run the observed book is
compared with the plan and, where it is off, the rest of the push is re-planned from where it is
(:mod:`pregrasp.sim.replan`; the report's ``replans`` says when, how far off, and what came of
it); ``closed_loop=False`` (``--open-loop``) replays the plan exactly.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from ..geometry import transform_to_planar
from ..io import move_into_place
from ..planners.files import plan_scene, read_plan
from ..planners.segments import sample
from .mjcf import body_name, body_pose, finger_gain, scene_mjcf
from .params import PhysicsParams, load_physics


def video_environment() -> None:
    """Headless rendering: MuJoCo's EGL backend unless the user chose one (MUJOCO_GL)."""
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")
    os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])


@dataclass
class SegmentReport:
    label: str
    t_end: float
    error_cm: float
    error_deg: float
    unexpected: list = field(default_factory=list)  # {"a", "b", "depth_mm", "t"}
    slip: tuple | None = None  # (cm, deg): the held object against its pose in the hand at the grasp

    def to_dict(self) -> dict:
        return {
            "label": self.label,
            "slip_mm": None if self.slip is None else round(10.0 * self.slip[0], 2),
            "slip_deg": None if self.slip is None else round(self.slip[1], 3),
            "t_end_s": round(self.t_end, 4),
            "object_error_cm": round(self.error_cm, 3),
            "object_error_deg": round(self.error_deg, 3),
            "unexpected_contacts": self.unexpected,
        }


def pose_error(T_a: np.ndarray, T_b: np.ndarray) -> tuple[float, float]:
    """(distance cm, angle deg) between two poses."""
    d = 100.0 * float(np.linalg.norm(T_a[:3, 3] - T_b[:3, 3]))
    a = float(np.degrees(Rotation.from_matrix(T_a[:3, :3].T @ T_b[:3, :3]).magnitude()))
    return d, a


class Simulation:
    """A scene's MuJoCo model and data with the robot driven along a plan's segments."""

    def __init__(
        self,
        scene,
        groups: dict,
        params: PhysicsParams,
        object_pose=None,
        hand: str | None = None,
        shares=None,
    ):
        """``groups``: the joint names of every group the plan moves, by group (the planning arm's
        first); ``hand``: the one of them that is a hand (plan schema 8), its joints servoed, each
        finger's gain and force cap by its share of the grip (``shares``, per finger; default 1)."""
        import mujoco

        self.mj = mujoco
        self.scene = scene
        self.params = params
        moving = [j for names in groups.values() for j in names]
        fingers = {} if hand is None else finger_shares(scene.robot, hand, shares, params.finger_min_share)
        self.model = mujoco.MjModel.from_xml_string(scene_mjcf(scene, params, object_pose, moving, fingers))
        self.data = mujoco.MjData(self.model)
        self._bad_qacc = self.data.warning[mujoco.mjtWarning.mjWARN_BADQACC]  # a view into data
        m = self.model
        self.hand = hand
        self.finger_dofs = np.array([m.joint(n).dofadr[0] for n in fingers], int)
        self.finger_act = np.array([m.actuator(f"finger.{n}").id for n in fingers], int)
        self.gripping = False  # the fingers servoed onto the object (else rigid, placed)
        self.squeeze = np.zeros(len(fingers))  # rad past the planned contact the servos aim, now
        self.qadr = {g: np.array([m.joint(n).qposadr[0] for n in names]) for g, names in groups.items()}
        self.vadr = {g: np.array([m.joint(n).dofadr[0] for n in names]) for g, names in groups.items()}
        self.obj = m.body("object").id
        chain = scene.chain()
        self.tool = m.body(body_name(chain.frame_names[chain.tool_frame])).id
        self.weld = m.equality("grasp").id
        self._names = [self._geom_owner(g) for g in range(m.ngeom)]
        self.T_table_world = np.linalg.inv(scene.table.T_world_table)

    def _geom_owner(self, g: int) -> str:
        """What a geom belongs to, as the plan names it: "object", a robot link, a scene box."""
        b = self.model.geom_bodyid[g]
        name = self.model.body(b).name
        if name in ("object", "object_support"):
            return "object"
        if name.startswith("scene."):
            return name[len("scene.") :]
        return "world" if name == "robot.world" else name

    def set_arm(self, group: str, q, dq) -> None:
        """Group ``group``'s joints to q, moving at dq (an ideal stiff servo); a gripping hand's
        servos aimed at q plus the squeeze instead (the fingers move by physics)."""
        if group == self.hand:
            self.data.ctrl[self.finger_act] = q + self.squeeze
            if self.gripping:
                return
        self.data.qpos[self.qadr[group]] = q
        self.data.qvel[self.vadr[group]] = dq

    def grip(self, on: bool) -> None:
        """The fingers servoed (their armature light: they press onto the object and give) or
        rigid parts of the hand again (placed where their group's configuration has them)."""
        self.model.dof_armature[self.finger_dofs] = self.params.finger_armature[0 if on else 1]
        self.gripping = on
        if not on:
            self.squeeze[:] = 0.0

    def object_pose(self) -> np.ndarray:
        return body_pose(self.data, self.obj)

    def planar(self, T_world_object: np.ndarray) -> np.ndarray:
        """A world pose of the object as its table-frame (x, y, theta)."""
        return transform_to_planar(self.T_table_world @ T_world_object)

    def tool_pose(self) -> np.ndarray:
        return body_pose(self.data, self.tool)

    def grasp(self, on: bool) -> None:
        """Close the weld with the object's current pose relative to the tool, or open it."""
        if on:
            rel = np.linalg.inv(self.tool_pose()) @ self.object_pose()
            q = Rotation.from_matrix(rel[:3, :3]).as_quat()
            self.model.eq_data[self.weld, 3:6] = rel[:3, 3]
            self.model.eq_data[self.weld, 6:10] = [q[3], q[0], q[1], q[2]]
        self.data.eq_active[self.weld] = 1 if on else 0

    def contacts(self, min_depth: float = 0.0):
        """(a, b, depth m) of every contact deeper than ``min_depth``."""
        d = self.data
        if d.ncon == 0:
            return
        c = d.contact
        dist = np.asarray(c.dist)
        for i in np.flatnonzero(dist < -min_depth):
            yield self._names[int(c.geom1[i])], self._names[int(c.geom2[i])], -float(dist[i])

    def step(self) -> None:
        self.mj.mj_step(self.model, self.data)

    def diverged(self) -> bool:
        """MuJoCo flagged a non-finite or huge acceleration (it then resets the state)."""
        return self._bad_qacc.number > 0


def finger_shares(robot, hand: str, shares, least: float) -> dict:
    """Each finger joint of the hand named ``hand`` and its finger's share of the grip (the plan's
    ``grip_shares``; every finger 1 where none is given), at least ``least`` (physics.yaml's
    finger_min_share: a finger that touches nothing still holds its place)."""
    spec = robot.groups[robot.hand_owner(hand)].hand
    w = np.ones(len(spec.fingers)) if shares is None else np.maximum(np.asarray(shares, float), least)
    return {j: float(w[f]) for f, joints in enumerate(spec.fingers) for j in joints}


def _allowed(seg: dict, fingers, frac: float, a: str, b: str) -> bool:
    """Whether the plan's segment allows a contact between a and b at its time fraction ``frac``:
    its allowed contacts, the object on the table or its support (at rest), the grasping fingers
    on a held object."""
    pair = {a, b}
    if "object" in pair:
        other = b if a == "object" else a
        if seg["object"] == "held" and other in fingers:
            return True
    for ac in seg.get("allowed_contacts", []):
        if ac["first"] - 1e-9 <= frac <= ac["last"] + 1e-9:
            names = set(ac["a"])
            if (a in names and b == ac["b"]) or (b in names and a == ac["b"]):
                return True
    return False


def simulate(
    plan_path: str | Path,
    params: PhysicsParams | None = None,
    video: str | Path | None = None,
    progress=None,
    closed_loop: bool = True,
    start_offset=None,
    weld: bool = False,
) -> dict:
    """Run a plan file in physics; the report (module docstring) as a dict. ``video``: an MP4 of
    the whole run (MuJoCo's offscreen renderer). ``closed_loop``: a book plan's pushes re-planned
    from the observed pose after each push run (:mod:`pregrasp.sim.replan`); else the plan as it is.
    ``start_offset``: (dx, dy, dtheta) added to the object's start pose (table frame), a
    perturbation the plan does not know of. The grasp (the report's ``grasp``): ``friction`` where
    the plan closes a hand (its fingers press onto the object; friction holds it), ``weld`` with
    ``weld`` (the object welded to the tool from the first held segment: for comparison; a hand's
    fingers then stay open, its segments pauses), else ``fixed`` (a gripper whose fingers do not move, as it
    is: nothing holds the object but its contacts)."""
    from .replan import PushCorrector

    t_wall = time.perf_counter()
    doc = read_plan(plan_path)
    params = params or load_physics()
    scene = plan_scene(doc)
    start = None if start_offset is None else scene.T_world_object(scene.obj.start + np.asarray(start_offset))
    planning = doc.get("planning_group", scene.arm)
    specs = doc.get("groups") or {planning: {"joint_names": doc["joint_names"]}}
    hand = next((g for g, v in specs.items() if "hand_of" in v), None)  # schema 8
    mode = "weld" if weld else ("friction" if hand is not None else "fixed")
    if mode == "weld":  # the fingers stay open, rigid (a closing onto a welded object only fights it)
        hand = None
    groups = {g: v["joint_names"] for g, v in specs.items() if "hand_of" not in v or g == hand}
    quality = (doc["object"].get("grasp") or {}).get("hand") or {}
    sim = Simulation(scene, groups, params, object_pose=start, hand=hand, shares=quality.get("grip_shares"))
    segs = [dict(s) for s in doc["segments"]]  # the re-plans replace some: the file is not touched
    for s in segs:
        s.setdefault("group", planning)  # before schema 4: the planning arm's
    _attach_motion(Path(plan_path), doc, segs, groups)
    fingers = set(doc["object"].get("grasping_fingers", []))
    T_g = np.asarray(doc["object"]["T_tool_object"], float)
    corrector = (
        PushCorrector(scene, doc)
        if closed_loop
        and scene.obj.kind == "book"
        and doc.get("grasp")
        and any(s["label"] == "push" for s in segs)
        else None
    )
    dt = params.timestep
    t0 = float(segs[0]["times"][0])
    recorder = _Recorder(sim, video) if video else None
    # every group where the plan starts it; a group holds where its last segment left it
    hold = {g: _first_q(segs, g, doc) for g in groups}
    rest = {g: np.zeros(len(q)) for g, q in hold.items()}

    def hold_others(moving: str | None) -> None:
        for g, q in hold.items():
            if g != moving:
                sim.set_arm(g, q, rest[g])

    hold_others(None)
    sim.mj.mj_forward(sim.model, sim.data)
    # let the object settle on its support with the arms at rest (0.2 s)
    for _ in range(int(0.2 / dt)):
        hold_others(None)
        sim.step()
    reports: list[SegmentReport] = []
    held = False
    rel0 = None  # the object's pose in the tool frame where the grasp closed (the slip's zero)
    k = 0
    diverged_at = None
    i = 0
    while i < len(segs) and diverged_at is None:
        if corrector is not None and corrector.due(segs, i):
            planned = sim.planar(np.asarray(segs[i]["T_world_object"], float)[0])
            fix = corrector.correct(segs, i, sim.planar(sim.object_pose()), planned, t0 + k * dt)
            if fix is not None:
                new, j = fix
                segs[i:j] = new
        seg = segs[i]
        if seg["object"] == "held" and not held:
            if mode == "weld":
                sim.grasp(True)
            held = True
            rel0 = np.linalg.inv(sim.tool_pose()) @ sim.object_pose()
        elif seg["object"] != "held" and held:
            sim.grasp(False)
            held = False
        ramp = None
        if mode == "friction" and seg["group"] == hand:
            if seg["label"] == "close":  # the servos take the fingers; they squeeze as they close
                sim.grip(True)
                step = np.asarray(seg["q"][-1]) - np.asarray(seg["q"][0])  # the way each closed
                effort = np.array([scene.robot.joints[j].effort for j in groups[hand]])
                gain = np.array([finger_gain(scene.robot, j, params.finger_kp) for j in groups[hand]])
                past = params.finger_grip * effort / gain  # pressing with finger_grip of the cap
                ramp = np.sign(step) * (np.abs(step) > 1e-9) * past
            else:  # opening: the squeeze let go first
                sim.squeeze[:] = 0.0
        elif sim.gripping and not held and seg["group"] != hand:  # opened: rigid again
            sim.grip(False)
        t_b = float(seg["times"][-1])
        t_next = float(segs[i + 1]["times"][0]) if i + 1 < len(segs) else t_b + 0.5  # the pause after
        rep = SegmentReport(seg["label"], t_b, 0.0, 0.0)
        k, seen, diverged_at = _step_segment(
            sim, seg, (t0, dt, k), t_next, params, fingers, hold_others, recorder, ramp
        )
        if seg["group"] in hold:
            hold[seg["group"]] = np.asarray(seg["q"][-1], float)
        expected = _expected_pose(seg, sim, T_g)
        rep.error_cm, rep.error_deg = pose_error(sim.object_pose(), expected)
        rep.unexpected = list(seen.values())
        if held:  # how far the object moved in the hand since the grasp closed
            rep.slip = pose_error(np.linalg.inv(sim.tool_pose()) @ sim.object_pose(), rel0)
        reports.append(rep)
        if progress:
            progress(rep)
        i += 1
    if recorder is not None:
        recorder.close()
    goal = doc["object"].get("T_world_object_goal")  # schema 7: turned over by a turned grasp
    return _report(
        plan_path,
        scene,
        scene.goal.T_world_object if goal is None else np.asarray(goal, float),
        sim,
        params,
        (t0, float(segs[-1]["times"][-1]), t_wall),
        reports,
        diverged_at,
        corrector,
        video,
        mode,
    )


def _step_segment(sim, seg: dict, clock, t_next: float, params, fingers, hold_others, recorder, ramp=None):
    """Run one segment in the simulation, its group following its trajectory (and held at its
    end in the pause until ``t_next``), the others held, the unexpected contacts recorded.
    ``clock``: (t0, dt, k), the run's start time, step and step count; ``ramp``: a hand's squeeze
    (rad per joint) reached over its closing, in proportion to the segment's time. (k after it,
    the unexpected contacts by body pair, the time the physics diverged or None)."""
    t0, dt, k = clock
    Ti, Qi = np.asarray(seg["times"], float), np.asarray(seg["q"], float)
    t_a, t_b = float(Ti[0]), float(Ti[-1])
    seen: dict = {}
    # the steps' times t0 + k dt before t_next, and the group's set points at them
    ts = t0 + np.arange(k, max(k, int(np.ceil((t_next - t0) / dt)) + 2)) * dt
    ts = ts[ts < t_next]
    follow = seg["group"] in sim.qadr  # (a hand's segment under a weld: a pause)
    if follow and "motion" in seg:  # the timed motion, as a controller is sent it
        Qs, Vs = _follow_motion(seg["motion"], ts - t_a)
    elif follow:  # a plan before schema 6 (or a re-plan whose timing failed): linear between waypoints
        Qs, Vs = sample(Ti, Qi, ts)  # held at its end in the pause after it
    for i, t in enumerate(ts.tolist()):
        if ramp is not None:
            sim.squeeze[:] = ramp * (min(1.0, max(0.0, (t - t_a) / (t_b - t_a))) if t_b > t_a else 1.0)
        if follow:
            sim.set_arm(seg["group"], Qs[i], Vs[i])
        hold_others(seg["group"])
        sim.step()
        if sim.diverged():
            return k, seen, t
        if k % params.check_every == 0:
            frac = min(1.0, max(0.0, (t - t_a) / (t_b - t_a))) if t_b > t_a else 1.0
            for a, b, depth in sim.contacts(params.unexpected_depth):
                if not _allowed(seg, fingers, frac, a, b):
                    key = tuple(sorted((a, b)))
                    if key not in seen:
                        seen[key] = {"a": key[0], "b": key[1], "depth_mm": 0.0, "t": round(t, 3)}
                    seen[key]["depth_mm"] = round(max(seen[key]["depth_mm"], 1000 * depth), 2)
        if recorder is not None:
            recorder.maybe_frame(t)
        k += 1
    return k, seen, None


def _attach_motion(plan_path: Path, doc: dict, segs: list[dict], groups: dict) -> None:
    """Give each segment its rows of the plan's timed motion (schema 6: the fixed-rate grid a
    controller is sent, :func:`~pregrasp.export.read_motion`) as ``motion``: (times from the
    segment's first, positions, velocities, accelerations) of its group's joints, its pause after
    it included.
    Times are relative so that a re-plan's shift of the later segments keeps them; a plan before
    schema 6 gets none (its segments run linear between their waypoints)."""
    if doc.get("schema_version", 0) < 6 or not doc.get("motion_csv"):
        return
    from ..export import read_motion

    names, t, Q, Qd, Qdd, label, group = read_motion(plan_path, doc, labels=True)
    col = {n: i for i, n in enumerate(names)}
    for i, s in enumerate(segs):
        if s["group"] not in groups:
            continue
        cols = [col[j] for j in groups[s["group"]]]
        t_a = float(s["times"][0])
        t_next = float(segs[i + 1]["times"][0]) if i + 1 < len(segs) else np.inf
        # its rows: from its first time on, while they are its own (its label and group) and
        # before the next segment's first time
        a = int(np.searchsorted(t, t_a - 1e-6))
        mine = (label[a:] == s["label"]) & (group[a:] == s["group"]) & (t[a:] < t_next - 1e-6)
        b = a + (int(np.argmin(mine)) if not mine.all() else len(mine))
        if b - a >= 2:
            s["motion"] = (t[a:b] - t_a, Q[a:b][:, cols], Qd[a:b][:, cols], Qdd[a:b][:, cols])


def _follow_motion(motion, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities (K, n) at times ``ts`` (from the segment's first) of a segment's
    timed motion: the piecewise quintic through its rows' positions, velocities and accelerations
    (scipy's BPoly.from_derivatives; what a ros2_control joint trajectory controller does with
    them): C2, so the servo's set points accelerate as the timed motion does (where the timing's
    acceleration switches between two rows, up to 12 % past the margin-scaled limit: book_01's
    transport); before its first row and after its last, that row at rest."""
    from scipy.interpolate import BPoly

    t, q, qd, qdd = motion
    f = BPoly.from_derivatives(t, np.stack([q, qd, qdd], axis=1))
    inside = (ts >= t[0]) & (ts <= t[-1])
    tc = np.clip(ts, t[0], t[-1])
    return f(tc), np.where(inside[:, None], f(tc, 1), 0.0)


def _report(
    plan_path, scene, T_goal, sim, params, times, reports, diverged_at, corrector, video, mode
) -> dict:
    """The run's report (module docstring): the object's final error against the goal (the plan's
    T_world_object_goal: the scene's, turned over by a turned grasp), each
    segment's, the re-plans. ``times``: (t0, t_end, t_wall), the plan's start and end and when
    the run began (wall clock)."""
    t0, t_end, t_wall = times
    d_cm, a_deg = pose_error(sim.object_pose(), T_goal)
    tol = params.goal_tolerance
    in_goal = diverged_at is None and d_cm / 100 <= tol[0] and np.radians(a_deg) <= tol[1]
    wall = time.perf_counter() - t_wall
    replans = [] if corrector is None else [r.to_dict() for r in corrector.replans]
    return {
        "plan": str(plan_path),
        "scene": scene.name,
        "goal": scene.goal.kind,
        "success": bool(in_goal),
        "final": {
            "object_error_cm": round(d_cm, 3),
            "object_error_deg": round(a_deg, 3),
            "in_goal": bool(in_goal),
            "tolerance": {"distance_m": tol[0], "angle_deg": float(np.degrees(tol[1]))},
        },
        # how the object was held: by the fingers' friction, a weld (--weld), or a fixed gripper
        "grasp": mode,
        # the most the object moved in the hand through the held segments (the transport, the
        # insertion): against its pose in the tool frame where the grasp closed
        "slip": _slip(reports),
        "segments": [r.to_dict() for r in reports],
        "unexpected_contacts": sum(len(r.unexpected) for r in reports),
        # the physics diverged here (MuJoCo's bad-acceleration warning): the run stopped, no goal
        "diverged_at_s": diverged_at,
        # closed loop: the pushes re-planned from the observed book (sim.replan); null: open loop
        "closed_loop": corrector is not None,
        "replans": replans,
        "simulated_s": round(t_end - t0, 3),
        "wall_s": round(wall, 3),
        "real_time_factor": round((t_end - t0) / wall, 2) if wall > 0 else None,
        "physics": params.to_dict(),
        "video": None if video is None else str(video),
    }


def _slip(reports) -> dict | None:
    held = [r.slip for r in reports if r.slip is not None]
    if not held:
        return None
    return {"mm": round(10.0 * max(d for d, _ in held), 2), "deg": round(max(a for _, a in held), 3)}


def _first_q(segs: list[dict], group: str, doc: dict) -> np.ndarray:
    """Where group ``group`` is when the plan starts: its start in the plan's ``groups``, else
    (schema before 4) its first segment's first configuration."""
    start = (doc.get("groups") or {}).get(group, {}).get("start")
    if start is not None:
        return np.asarray(start, float)
    return np.asarray(next(s["q"][0] for s in segs if s["group"] == group), float)


def _expected_pose(seg: dict, sim: Simulation, T_g: np.ndarray) -> np.ndarray:
    """Where the plan has the object at the end of a segment."""
    if seg["object"] == "held":
        return sim.tool_pose() @ T_g  # the arm is at the segment's last configuration
    return np.asarray(seg["T_world_object"], float)[-1]


class _Recorder:
    """Frames of the run into an MP4 (H.264): FPS frames per second of video, each SPEEDUP / FPS s
    of simulated time apart (the software renderer takes tens of ms per frame on a CPU)."""

    FPS = 30
    SPEEDUP = 2.0
    SIZE = (384, 512)  # height, width: multiples of 16 (H.264 macro blocks)

    def __init__(self, sim: Simulation, path: str | Path):
        import imageio_ffmpeg

        self.sim = sim
        self.path = Path(path)
        self.renderer = sim.mj.Renderer(sim.model, *self.SIZE)
        self.camera = sim.mj.MjvCamera()
        c = sim.scene.table.T_world_table[:3, 3]
        g = sim.scene.goal.T_world_object[:3, 3]
        look = 0.6 * c + 0.4 * g  # between the table and the goal
        self.camera.lookat[:] = [look[0], look[1], max(c[2], look[2]) + 0.05]
        # from the robot's left-behind, above: the table, the arm and the shelf's opening in view
        self.camera.distance, self.camera.azimuth, self.camera.elevation = 2.6, -50.0, -32.0
        self.tmp = self.path.with_name(f".{self.path.name}.part.mp4")
        self.writer = imageio_ffmpeg.write_frames(
            str(self.tmp), (self.SIZE[1], self.SIZE[0]), fps=self.FPS, quality=6, macro_block_size=16
        )
        self.writer.send(None)
        self.next_t = None
        self.frames = 0

    def maybe_frame(self, t: float) -> None:
        if self.next_t is None:
            self.next_t = t
        if t + 1e-12 < self.next_t:
            return
        self.renderer.update_scene(self.sim.data, self.camera)
        self.writer.send(np.ascontiguousarray(self.renderer.render()))
        self.frames += 1
        self.next_t += self.SPEEDUP / self.FPS

    def close(self) -> None:
        self.writer.close()
        self.renderer.close()
        move_into_place(self.tmp, self.path)
