"""Plans as files: JSON (schema in docs/plan_schema.md) and joint trajectories as CSV."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np

from ..io import write_text_atomic
from .book import PlanResult

SCHEMA_VERSION = 1


def _arr(a):
    return None if a is None else np.asarray(a, float).tolist()


def plan_to_dict(r: PlanResult, robot: str = "") -> dict:
    """The plan as plain data (see docs/plan_schema.md)."""
    push = None if r.push_path is None else r.push_path.to_dict()
    return {
        "schema_version": SCHEMA_VERSION,
        "scene": r.scene,
        "robot": robot,
        "algorithm": r.algorithm,
        "alpha": r.alpha,
        "seed": r.seed,
        "status": r.status,
        "stage": r.stage,
        "reason": r.reason,
        "joint_names": list(r.joint_names),
        "push_path": push,
        "push_arm_trajectory": None
        if r.push_arm is None
        else {"times": _arr(r.push_arm_times), "q": _arr(r.push_arm)},
        "grasp": None
        if r.object_pose is None
        else {"object_pose_table": _arr(r.object_pose), "T_world_tool": _arr(r.T_world_tool_grasp)},
        "transport": None
        if r.transport is None
        else {"times": _arr(r.transport_times), "q": _arr(r.transport)},
        "costs": {k: (float(v) if np.isfinite(v) else None) for k, v in r.costs.items()},
        "validation": None if r.validation is None else r.validation.to_dict(),
        "chomp": {"status": r.chomp_status, "iterations": r.iterations},
        "timings_s": dict(r.timings),
    }


def trajectory_csv(times, q, joint_names) -> str:
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["time_s", *joint_names])
    for t, row in zip(times, q, strict=True):
        w.writerow([f"{t:.6f}", *(f"{v:.9f}" for v in row)])
    return buf.getvalue()


def write_plan(r: PlanResult, out: str | Path, robot: str = "") -> list[Path]:
    """Write plan.json and, next to it, <stem>_transport.csv and <stem>_push_arm.csv."""
    out = Path(out)
    write_text_atomic(out, json.dumps(plan_to_dict(r, robot), indent=1))
    written = [out]
    for name, times, q in (
        ("transport", r.transport_times, r.transport),
        ("push_arm", r.push_arm_times, r.push_arm),
    ):
        if q is not None and times is not None:
            p = out.with_name(f"{out.stem}_{name}.csv")
            write_text_atomic(p, trajectory_csv(times, q, r.joint_names))
            written.append(p)
    return written
