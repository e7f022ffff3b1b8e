"""A group's motion limits beyond the URDF's: joint accelerations and jerks, with their source.

The URDF gives position and velocity limits. A robot file's group names its acceleration (and,
where published, jerk) limits, inline or in a file shared by identical arms, with ``source``
saying where they come from (a datasheet, or the reasoning behind a conservative choice):

    groups:
      arm:
        limits: {acceleration: [15, 7.5, 10, 12.5, 15, 20, 20], jerk: [...], source: "Franka ..."}
      right_arm:
        limits: wam_limits.yaml     # the same keys, in a file beside the robot file

A group without ``limits`` gets DEFAULT_ACCELERATION on every joint and says so in its source.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..io import Node, load_yaml

DEFAULT_ACCELERATION = 2.0  # rad/s^2 (m/s^2): a robot file that states none gets this
DEFAULT_SOURCE = (
    f"none given: {DEFAULT_ACCELERATION:g} rad/s^2 on every joint, a conservative default "
    "(state the arm's published limits in its robot file)"
)
ACCELERATION_BOUND = 1e3  # rad/s^2: a stated acceleration limit is at most this
JERK_BOUND = 1e6  # rad/s^3


@dataclass(frozen=True)
class MotionLimits:
    acceleration: np.ndarray  # (D,)
    jerk: np.ndarray | None  # (D,), or None where not published
    source: str

    @classmethod
    def default(cls, dof: int) -> MotionLimits:
        return cls(np.full(dof, DEFAULT_ACCELERATION), None, DEFAULT_SOURCE)


def parse_limits(group: Node, path: Path, dof: int) -> MotionLimits:
    """A group's ``limits`` (a mapping, or a file relative to the robot file ``path``)."""
    raw = group.raw("limits", None)
    if raw is None:
        return MotionLimits.default(dof)
    node = (
        load_yaml(path.parent / group.string("limits")) if isinstance(raw, str) else group.mapping("limits")
    )
    node.unknown_keys({"acceleration", "jerk", "source"})
    acc = np.array(node.vector("acceleration", dof, positive=True, bound=ACCELERATION_BOUND, unit=" rad/s^2"))
    jerk = (
        np.array(node.vector("jerk", dof, positive=True, bound=JERK_BOUND, unit=" rad/s^3"))
        if node.has("jerk")
        else None
    )
    return MotionLimits(acc, jerk, node.string("source"))
