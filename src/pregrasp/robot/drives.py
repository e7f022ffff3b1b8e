"""A group's motor drives (see data/robots/wam_drives.yaml): the transmission from joint to motor
torques and each motor's continuous torque, for the drill task's torque checks."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io import Node, load_yaml


def parse_drives(group: Node, path: Path, dof: int):
    """A group's ``drives`` file (see wam_drives.yaml): (motor_from_joint, motor_limit), or Nones."""
    if group.raw("drives", None) is None:
        return None, None
    ddoc = load_yaml(path.parent / group.string("drives"))
    ddoc.unknown_keys({"motor_continuous_torque", "joint_to_motor"})
    limit = np.array(ddoc.vector("motor_continuous_torque", dof))
    if (limit <= 0).any():
        raise ddoc.error("motor_continuous_torque", f"has {limit.min():g}", "positive torques (N m)")
    rows = ddoc.raw("joint_to_motor")
    if not (
        isinstance(rows, list)
        and len(rows) == dof
        and all(isinstance(r, list) and len(r) == dof for r in rows)
    ):
        raise ddoc.error("joint_to_motor", "is not a square matrix", f"{dof} rows of {dof} numbers")
    M = np.array(rows, float)
    if abs(np.linalg.det(M)) < 1e-9:
        raise ddoc.error("joint_to_motor", "is singular", "an invertible transmission matrix")
    return np.linalg.inv(M.T), limit
