"""`pregrasp simulate`: a plan file replayed in MuJoCo physics.

The robot's joints follow the plan's timed segments (linear between waypoints, held during the
pauses between segments), written every step as an ideal stiff servo; the object moves only
through physics: pushed through real contact with the hand, resting on its support of many
contacts, welded to the tool from the first ``held`` segment (the grasp closes there, with the
object's pose relative to the tool at that instant, no snap to the planned grasp) until the next
segment that is not held (the release). A hand's fingers (plan schema 8) are not simulated: they
stay open (the weld holds the object), and the hand's ``close`` and ``open`` segments are pauses.
Per segment the report gives the object's pose error at its end against the plan (cm, deg) and
the contacts the plan does not allow (bodies, depth, first time); at the end, the object's pose
against the goal (the slot, or the goal pose).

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
from ..planners.files import read_plan
from ..planners.segments import sample
from .mjcf import body_name, body_pose, scene_mjcf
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

    def to_dict(self) -> dict:
        return {
            "label": self.label,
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

    def __init__(self, scene, groups: dict, params: PhysicsParams, object_pose=None):
        """``groups``: the joint names of every group the plan moves, by group (the planning arm's
        first)."""
        import mujoco

        self.mj = mujoco
        self.scene = scene
        self.params = params
        moving = [j for names in groups.values() for j in names]
        self.model = mujoco.MjModel.from_xml_string(scene_mjcf(scene, params, object_pose, moving))
        self.data = mujoco.MjData(self.model)
        m = self.model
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
        """Group ``group``'s joints to q, moving at dq (an ideal stiff servo)."""
        self.data.qpos[self.qadr[group]] = q
        self.data.qvel[self.vadr[group]] = dq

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
        return self.data.warning[self.mj.mjtWarning.mjWARN_BADQACC].number > 0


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
) -> dict:
    """Run a plan file in physics; the report (module docstring) as a dict. ``video``: an MP4 of
    the whole run (MuJoCo's offscreen renderer). ``closed_loop``: a book plan's pushes re-planned
    from the observed pose after each push run (:mod:`pregrasp.sim.replan`); else the plan as it is.
    ``start_offset``: (dx, dy, dtheta) added to the object's start pose (table frame), a
    perturbation the plan does not know of."""
    from ..scene.scene import load_scene
    from .replan import PushCorrector

    t_wall = time.perf_counter()
    doc = read_plan(plan_path)
    params = params or load_physics()
    scene = load_scene(doc["scene_file"])
    start = None if start_offset is None else scene.T_world_object(scene.obj.start + np.asarray(start_offset))
    planning = doc.get("planning_group", scene.arm)
    # the arms; a hand's fingers (schema 8) stay where the robot file holds them open: the weld
    # holds the object (its segments run as pauses, the arms held)
    groups = {
        g: v["joint_names"]
        for g, v in (doc.get("groups") or {planning: {"joint_names": doc["joint_names"]}}).items()
        if "hand_of" not in v
    }
    sim = Simulation(scene, groups, params, object_pose=start)
    segs = [dict(s) for s in doc["segments"]]  # the re-plans replace some: the file is not touched
    for s in segs:
        s.setdefault("group", planning)  # before schema 4: the planning arm's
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

    def hold_others(moving: str | None) -> None:
        for g, q in hold.items():
            if g != moving:
                sim.set_arm(g, q, np.zeros(len(q)))

    hold_others(None)
    sim.mj.mj_forward(sim.model, sim.data)
    # let the object settle on its support with the arms at rest (0.2 s)
    for _ in range(int(0.2 / dt)):
        hold_others(None)
        sim.step()
    reports: list[SegmentReport] = []
    held = False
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
            sim.grasp(True)
            held = True
        elif seg["object"] != "held" and held:
            sim.grasp(False)
            held = False
        t_b = float(seg["times"][-1])
        t_next = float(segs[i + 1]["times"][0]) if i + 1 < len(segs) else t_b + 0.5  # the pause after
        rep = SegmentReport(seg["label"], t_b, 0.0, 0.0)
        k, seen, diverged_at = _step_segment(
            sim, seg, (t0, dt, k), t_next, params, fingers, hold_others, recorder
        )
        if seg["group"] in hold:
            hold[seg["group"]] = np.asarray(seg["q"][-1], float)
        expected = _expected_pose(seg, sim, T_g)
        rep.error_cm, rep.error_deg = pose_error(sim.object_pose(), expected)
        rep.unexpected = list(seen.values())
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
    )


def _step_segment(sim, seg: dict, clock, t_next: float, params, fingers, hold_others, recorder):
    """Run one segment in the simulation, its group following its trajectory (and held at its
    end in the pause until ``t_next``), the others held, the unexpected contacts recorded.
    ``clock``: (t0, dt, k), the run's start time, step and step count. (k after it, the unexpected
    contacts by body pair, the time the physics diverged or None)."""
    t0, dt, k = clock
    Ti, Qi = np.asarray(seg["times"], float), np.asarray(seg["q"], float)
    t_a, t_b = float(Ti[0]), float(Ti[-1])
    seen: dict = {}
    while t0 + k * dt < t_next:
        t = t0 + k * dt
        if seg["group"] in sim.qadr:  # a hand's segment: a pause (its fingers are not simulated)
            sim.set_arm(seg["group"], *sample(Ti, Qi, t))  # held at its end in the pause after it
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


def _report(plan_path, scene, T_goal, sim, params, times, reports, diverged_at, corrector, video) -> dict:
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
