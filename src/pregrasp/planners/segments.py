"""A plan's motion as one timed sequence of labelled segments, each checked by the exact checker.

Labels (docs/plan_schema.md): ``approach`` (free move from the robot's start), ``engage`` (the tool
along a straight line into contact with a face), ``push``, ``retreat`` (straight out of contact),
``transfer`` (free move between contacts, or to the grasp), ``return`` (an arm that pushed, back to
its start before another arm moves), ``grasp`` (straight approach onto the spine), ``close`` (the
hand's fingers onto the object), ``transport``, ``insert`` (straight into the slot), ``open`` (the
fingers off the object), ``release`` (straight out of the slot, the object left there).

Each segment moves one group of the robot (``group``; "" is the planning arm; a hand is a group of
its finger joints); every other group is where it started then, a hand closed through the held
segments (:func:`idle_error`).

The object in a segment is ``static`` (at rest at one pose), ``pushed`` (one pose per waypoint,
moving with the hand) or ``held`` (attached to the tool with the grasp transform). Each segment
carries the contacts it allows (:class:`~pregrasp.planners.validate.AllowedContact`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..constants import PUSH_SPEED
from ..geometry import wrap_angle
from .validate import AllowedContact, MotionChecker, ValidationReport

LABELS = (
    "approach",
    "engage",
    "push",
    "retreat",
    "transfer",
    "return",
    "grasp",
    "close",
    "slide",
    "transport",
    "insert",
    "open",
    "release",
)
# the hand comes into contact at the push speed: a faster hand kicks the object wherever it is not
# exactly where the plan has it (seen in physics, pregrasp simulate)


@dataclass
class Segment:
    label: str
    q: np.ndarray  # (M, D) planning-arm waypoints
    object_mode: str  # "static" | "pushed" | "held"
    object_poses: np.ndarray | None = None  # (M or 1, 4, 4) T_world_object (static: one pose)
    allowed: tuple[AllowedContact, ...] = ()
    times: np.ndarray | None = None  # (M,) s, absolute, strictly increasing
    validation: ValidationReport | None = None
    info: dict = field(default_factory=dict)  # e.g. the pushed side, the planner used
    min_duration: float = 0.3  # s: the segment takes at least this long (a motion into contact: slow)
    group: str = ""  # the robot group that moves (its joints are q's columns); "": the planning arm
    samples: object = None  # its timed motion on the plan's grid (planners.timing.Samples), once timed
    # q is a timed motion's fixed-rate samples (planners.timing.timed_segment): denser than the
    # motion resolution, checked at it (robot.motion.checkpoints' thinning), not at every sample
    dense: bool = False

    def to_dict(self, planning: str = "") -> dict:
        """As plan-file data; ``planning``: the planning arm's name, written for the group ""."""
        out = {
            "label": self.label,
            "group": self.group or planning,
            "object": self.object_mode,
            "times": None if self.times is None else np.asarray(self.times, float).tolist(),
            "q": np.asarray(self.q, float).tolist(),
            "allowed_contacts": [a.to_dict() for a in self.allowed],
            "validation": None if self.validation is None else self.validation.to_dict(),
            "info": self.info,
        }
        if self.object_mode in ("static", "pushed"):
            out["T_world_object"] = np.asarray(self.object_poses, float).tolist()
        return out


def check_segment(
    checker: MotionChecker, seg: Segment, T_tool_object: np.ndarray, fingers
) -> ValidationReport:
    """The exact check of one segment (its validation is stored on it too)."""
    if seg.object_mode == "held":
        rep = checker.check(
            seg.q, attached=T_tool_object, excepted=tuple(fingers), allowed=seg.allowed, thin=seg.dense
        )
    else:
        rep = checker.check(seg.q, object_poses=seg.object_poses, allowed=seg.allowed, thin=seg.dense)
    seg.validation = rep
    return rep


def time_parametrize(q: np.ndarray, velocity: np.ndarray, min_duration: float = 0.5) -> np.ndarray:
    """Waypoint times (M,) from 0 for a uniform timing that respects the joint velocity limits."""
    q = np.atleast_2d(q)
    if len(q) < 2:
        return np.zeros(1)
    steps = np.abs(np.diff(q, axis=0)) / velocity
    dt = max(float(steps.max()), min_duration / (len(q) - 1))
    return np.arange(len(q)) * dt


def push_times(q: np.ndarray, velocity: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """Times (M,) from 0 along a push: each step at most the joint velocity limits allow and no
    faster than PUSH_SPEED for the object (and 2 s per rad of its rotation)."""
    dq = np.abs(np.diff(np.atleast_2d(q), axis=0)) / velocity
    dp = np.linalg.norm(np.diff(poses[:, :2], axis=0), axis=1) / PUSH_SPEED
    dth = np.abs(wrap_angle(np.diff(poses[:, 2]))) * 2.0  # a heading across 0 turns the short way
    dt = np.maximum(np.maximum(dq.max(axis=1), dp), np.maximum(dth, 1e-3))
    return np.concatenate([[0.0], np.cumsum(dt)])


def sample(times: np.ndarray, values: np.ndarray, t) -> tuple[np.ndarray, np.ndarray]:
    """Waypoints ``values`` (M, D) at ``times`` (M,), linearly interpolated at time t, and the
    velocity there; before the first and after the last time: the end's value, zero velocity.
    ``t`` a time: (D,) each; an array of times (K,): (K, D) each."""
    times, values = np.asarray(times, float), np.asarray(values, float)
    ts = np.atleast_1d(np.asarray(t, float))
    q = np.repeat(values[:1], len(ts), axis=0)
    v = np.zeros_like(q)
    if len(times) >= 2:
        after = ts > times[0]
        late = after & (ts >= times[-1])
        q[late] = values[-1]
        mid = after & ~late
        j = np.searchsorted(times, ts[mid], side="right") - 1
        h = (times[j + 1] - times[j])[:, None]
        s = ((ts[mid] - times[j]) / h[:, 0])[:, None]
        q[mid] = (1 - s) * values[j] + s * values[j + 1]
        v[mid] = (values[j + 1] - values[j]) / h
    return (q[0], v[0]) if np.ndim(t) == 0 else (q, v)


SEGMENT_PAUSE = 0.2  # s at rest between consecutive segments


def stitch_times(segments: list[Segment], velocity, pause: float = SEGMENT_PAUSE) -> None:
    """Give every segment absolute times: one sequence, a short pause between segments.
    ``velocity``: the joint velocity limits (D,), or a dict of them by segment group."""
    t0 = 0.0
    for seg in segments:
        v = velocity[seg.group] if isinstance(velocity, dict) else velocity
        if seg.label == "push" and "table_poses" in seg.info:
            rel = push_times(seg.q, v, np.asarray(seg.info["table_poses"]))
        else:
            rel = time_parametrize(seg.q, v, min_duration=seg.min_duration)
        seg.times = t0 + rel
        t0 = float(seg.times[-1]) + pause


def continuity_error(segments: list[Segment], starts: dict | None = None) -> tuple[float, int]:
    """The largest joint jump (rad) between consecutive segments of the same group, and where
    (segment index): each group's segment starts where that group's previous one ended, and with
    ``starts`` (configurations by group) a group's first segment where the group starts."""
    worst, at = 0.0, -1
    last = {g: np.asarray(q, float) for g, q in (starts or {}).items()}
    for i, seg in enumerate(segments):
        if seg.group in last:
            j = float(np.abs(seg.q[0] - last[seg.group]).max())
            if j > worst:
                worst, at = j, i
        last[seg.group] = seg.q[-1]
    return worst, at


def idle_error(segments: list[Segment], starts: dict, expected=None) -> tuple[float, int, str]:
    """One group moves at a time and every other is where it started (``starts``: configurations
    by group), or where ``expected(group, segment)`` says it must be while that segment runs (a
    hand: closed through a held segment) when that is not None: the largest distance (rad) of a
    group from there while another group's segment runs, that segment's index and the group;
    (0, -1, "") when it holds. Then each segment's exact check, made with the other groups there,
    is the whole robot's."""
    worst, at, who = 0.0, -1, ""
    now = {g: np.asarray(q, float) for g, q in starts.items()}
    for i, seg in enumerate(segments):
        for g, q in now.items():
            if g == seg.group:
                continue
            want = None if expected is None else expected(g, seg)
            d = float(np.abs(q - (starts[g] if want is None else want)).max())
            if d > worst:
                worst, at, who = d, i, g
        now[seg.group] = np.asarray(seg.q[-1], float)
    return worst, at, who
