"""Plans as files: JSON (schema in docs/plan_schema.md) and the whole motion as one CSV.

A plan file holds what an independent checker needs to replay it from the URDF and the scene
file alone: their paths, the planning group's joint names and every other joint's value, the
object's parts and grasp transform, and the motion as labelled segments (times, joint values, the
object's pose or attachment, the contacts each allows).
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
from pathlib import Path

import numpy as np

from ..errors import PregraspInputError
from ..io import dumps_json, write_texts_atomic
from .result import PlanResult

SCHEMA_VERSION = 10  # 10: `object.grasp.depth_m`: the grasp this far out from the spine along the
# approach axis (a narrow book's: pregrasp.tasks.grasps)
# 9: a held segment slowed for its grip: `timing.grip_margin`,
# `object.grasp.hand.slowed_for_grip` (each slowed segment's uniform slow-down)
# 8: a hand that closes: its finger joints a group of their own (`groups[<hand>]`,
# `hand_of` its arm), `close` and `open` segments, the held segments checked with it closed, and
# `object.grasp.hand` (the closed fingers, their contacts, the friction the grasp needs)
# 7: `object.grasp` (which member of the task's grasp set the plan holds: its
# offset along the spine, turned over or not) and `object.T_world_object_goal` (where the plan leaves
# the object: the goal's pose, turned over with a turned grasp), `T_tool_object` the plan's grasp
# 6: `timing` (the time parametrization: rate, scale, limits and their source);
# the CSV on a fixed-rate grid with velocities and accelerations; waypoint times where the timed
# path passes them; joints planned a margin inside their limits
# 4: each segment's `group`, the plan's `groups`, the CSV's every moving joint;
# 5: `package_dirs` (where the URDF's package:// meshes resolve), `other_joints` every joint outside
# the planning group (a hand held open included)
# 3: `checks` from the checker that ran (null where none did)


def _arr(a):
    return None if a is None else np.asarray(a, float).tolist()


def _checks(r: PlanResult) -> dict | None:
    """What the exact checks that ran on this plan used (the coarsest where segments differ),
    from their reports; None where nothing was checked exactly."""
    reports = [s.validation for s in r.segments] + [r.validation]
    ran = [v for v in reports if v is not None and v.resolution is not None]
    if not ran:
        return None
    return {
        "motion_resolution_m": max(v.resolution for v in ran),
        "tolerance_m": max(v.tolerance for v in ran),
    }


def planned_scene(r: PlanResult, scene):
    """The scene as the plan saw it: seen from the arm that grasped where that is not the scene's
    own (:func:`pregrasp.tasks.task_for` chose another), else ``scene`` itself."""
    return scene if scene is None or not r.arm else scene.for_arm(r.arm)  # (itself for its own)


def plan_scene(doc: dict):
    """The scene file a plan document names, loaded and seen from the plan's planning group (the
    arm that grasped: :func:`planned_scene`)."""
    from ..scene.scene import load_scene

    scene = load_scene(doc["scene_file"])
    arm = doc.get("planning_group", scene.arm)
    return scene.for_arm(arm) if arm in scene.robot.groups else scene


def plan_to_dict(r: PlanResult, scene=None) -> dict:
    """The plan as plain data (see docs/plan_schema.md). ``scene``: the planned Scene (for the
    robot, scene file and object facts a replay needs)."""
    push = None if r.push_path is None else r.push_path.to_dict()
    scene = planned_scene(r, scene)
    out = {
        "schema_version": SCHEMA_VERSION,
        "scene": r.scene,
        "algorithm": r.algorithm,
        "alpha": r.alpha,
        "seed": r.seed,
        "status": r.status,
        "stage": r.stage,
        "reason": r.reason,
        "failure": r.failure,
        "seed_digest": r.seed_digest,
        "info": r.info,
        "joint_names": list(r.joint_names),
        "push_path": push,
        "grasp": None
        if r.object_pose is None
        else {"object_pose_table": _arr(r.object_pose), "T_world_tool": _arr(r.T_world_tool_grasp)},
        "segments": [s.to_dict(getattr(scene, "arm", "")) for s in r.segments],
        "transport": None
        if r.transport is None
        else {"times": _arr(r.transport_times), "q": _arr(r.transport)},
        "costs": {k: float(v) for k, v in r.costs.items()},  # non-finite -> null in dumps_json
        "validation": None if r.validation is None else r.validation.to_dict(),
        "chomp": {"status": r.chomp_status, "iterations": r.iterations},
        "timings_s": dict(r.timings),
    }
    if scene is not None:
        chain = scene.chain()
        out.update(
            scene_file=str(Path(scene.source).resolve()),
            robot=scene.robot.name,
            urdf=str(Path(scene.robot.urdf_path).resolve()),
            package_dirs=list(scene.robot.package_dirs),
            planning_group=scene.arm,
            tool_frame=chain.frame_names[chain.tool_frame],
            # the robot's disabled collision pairs (its robot file; joint neighbours are implied)
            self_collision_exclude=sorted(sorted(p) for p in scene.robot.self_collision_exclude),
            T_world_robot=_arr(scene.T_world_robot),
            other_joints={
                k: float(v)
                for k, v in {**scene.robot.home_positions(), **scene.q_other}.items()
                if k not in set(chain.joint_names)
            },
            object={
                "parts": [
                    {"name": p.name, **p.shape.to_dict(), "T_object_part": _arr(p.T_object_part)}
                    for p in scene.obj.parts
                ],
                "T_tool_object": _arr(
                    scene.obj.T_tool_object if r.T_tool_object is None else r.T_tool_object
                ),
                "grasp": r.grasp or None,
                "T_world_object_goal": _arr(
                    scene.goal.T_world_object if r.T_world_object_goal is None else r.T_world_object_goal
                ),
                "start_pose_table": _arr(scene.obj.start),
                "grasping_fingers": list(chain.fingers),
                "T_world_table": _arr(scene.table.T_world_table),
            },
            checks=_checks(r),
            groups=plan_groups(r, scene),
            timing=_timing(r, scene),
        )
    return out


def _timing(r: PlanResult, scene) -> dict | None:
    """How the motion is timed (:mod:`pregrasp.planners.timing`), with each group's limits."""
    if r.timing is None:
        return None
    rep = r.timing.to_dict()
    opts = rep.pop("options")
    limits = {}
    for g in plan_groups(r, scene):
        c = scene.robot.group_chain(g)
        limits[g] = {
            "velocity": _arr(c.velocity),
            "acceleration": _arr(c.acceleration),
            "jerk": _arr(c.jerk),
            "source": c.limits_source,
            "position_lower": _arr(c.lower),
            "position_upper": _arr(c.upper),
        }
    return {
        "parametrization": "TOPP-RA (toppra) of a PCHIP path through each segment's waypoints",
        **opts,
        "position_margin_rad": scene.robot.position_margin,
        "limits": limits,
        **rep,
    }


def plan_groups(r: PlanResult, scene) -> dict:
    """The robot groups the plan's segments move, the planning group first: for each, its joint
    names (the columns of its segments' ``q``) and its configuration at the plan's start."""
    names = [scene.arm, *dict.fromkeys(s.group for s in r.segments if s.group and s.group != scene.arm)]
    out = {}
    for g in names:
        owner = scene.robot.hand_owner(g)
        if owner is not None:  # a hand: its finger joints, open when the plan starts
            chain = scene.robot.hand_chain(owner)
            out[g] = {
                "joint_names": list(chain.joint_names),
                "start": _arr(scene.robot.groups[owner].hand.open),
                "tool_frame": chain.frame_names[chain.tool_frame],
                "hand_of": owner,
            }
            continue
        spec = scene.robot.groups[g]
        joints = list(spec.joints)
        start = scene.start_q if g == scene.arm else [scene.q_other[j] for j in joints]
        out[g] = {"joint_names": joints, "start": _arr(start), "tool_frame": spec.tool_frame}
    return out


def motion_csv(r: PlanResult, scene) -> str:
    """The whole motion on its fixed-rate grid (the time parametrization's samples,
    :mod:`pregrasp.planners.timing`): time, segment label, the group that moves, then the
    positions of every group the plan moves (the planning arm's joints first, then each other
    group's, :func:`plan_groups`' order), then their velocities (``<joint>.vel``) and accelerations
    (``<joint>.acc``). A group that does not move in a segment holds where its last segment left it
    (its start before its first), at rest; each segment's rows end with its pause at rest."""
    scene = planned_scene(r, scene)
    groups = plan_groups(r, scene)
    names = [j for v in groups.values() for j in v["joint_names"]]
    now = {g: np.asarray(v["start"], float) for g, v in groups.items()}
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(
        ["time_s", "segment", "group", *names, *(f"{j}.vel" for j in names), *(f"{j}.acc" for j in names)]
    )
    zero = {g: np.zeros(len(v["joint_names"])) for g, v in groups.items()}
    for seg in r.segments:
        g = seg.group or scene.arm
        S = seg.samples
        for t, q, qd, qdd in zip(S.t, S.q, S.qd, S.qdd, strict=True):
            now[g] = q
            rows = [(now[k], qd if k == g else zero[k], qdd if k == g else zero[k]) for k in groups]
            w.writerow(
                [
                    f"{t:.6f}",
                    seg.label,
                    g,
                    *(f"{v:.9f}" for p, _, _ in rows for v in p),
                    *(f"{v:.9f}" for _, d, _ in rows for v in d),
                    *(f"{v:.9f}" for _, _, a in rows for v in a),
                ]
            )
    return buf.getvalue()


LEGACY_CSV = ("transport", "push_arm")  # names earlier versions wrote next to a plan


def write_plan(r: PlanResult, out: str | Path, scene=None) -> list[Path]:
    """Write plan.json and, next to it, <stem>_motion.csv (when the plan has a motion), as a set:
    both go to temporary files first and are renamed CSV first, JSON last; the JSON names the CSV
    and its SHA-256, so a CSV that does not belong to the JSON is detectable. CSVs an earlier plan
    of that name left (its motion CSV when this plan has none, older versions' trajectory CSVs)
    are removed."""
    out = Path(out)
    csv_path = out.with_name(f"{out.stem}_motion.csv")
    scene = planned_scene(r, scene)  # once: the dict and the CSV then take it as it is
    data = plan_to_dict(r, scene)
    files = []
    if r.segments:
        if scene is None:
            raise ValueError("write_plan needs the plan's scene to write its motion (its groups' joints)")
        text = motion_csv(r, scene)
        data["motion_csv"] = {
            "file": csv_path.name,
            "sha256": hashlib.sha256(text.encode("utf-8")).hexdigest(),
        }
        files.append((csv_path, text))
    else:
        data["motion_csv"] = None
    files.append((out, dumps_json(data, indent=1)))
    write_texts_atomic(files)
    stale = [out.with_name(f"{out.stem}_{n}.csv") for n in LEGACY_CSV]
    if not r.segments:
        stale.append(csv_path)
    for p in stale:
        p.unlink(missing_ok=True)
    return [p for p, _ in files][::-1]


def read_plan(path: str | Path) -> dict:
    """A plan file that can be simulated (a success, with its scene file); PregraspInputError."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as e:
        raise PregraspInputError(
            path, "<file>", f"is not a readable plan file ({e})", "a plan JSON"
        ) from None
    if not isinstance(doc, dict) or doc.get("status") != "success":
        got = doc.get("status") if isinstance(doc, dict) else type(doc).__name__
        raise PregraspInputError(
            path, "status", f"is {got!r}", "a successful plan (only a whole motion can be run)"
        )
    for key in ("scene_file", "segments", "joint_names", "object"):
        if key not in doc:
            raise PregraspInputError(path, key, "is missing", "a plan file written by pregrasp plan")
    return doc
