"""What every planner returns: one :class:`PlanResult`, its :class:`Stage`, and the typed statuses.

The statuses are ``StrEnum`` members: they compare equal to their strings ("success",
"push_lattice"...), so plan files and result rows keep their schema, and code can name them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np


class Stage(StrEnum):
    """The stage of a plan that failed (``DONE`` on success)."""

    INPUT = "input"  # the request or the scene
    PUSH_LATTICE = "push_lattice"  # no push path reaches o_tau
    GRASP = "grasp"  # no grasp, start on S, or grasp approach
    PLACEMENT = "placement"  # the goal: no goal IK, insertion or release
    TRANSPORT = "transport"  # CHOMP (and its sampling-based seeds) found no clear transport
    VALIDATION = "validation"  # the exact check of the transport, or segments that do not join
    ARM_FOLLOW = "arm_follow"  # the pushing arm cannot follow the push
    SLIDE = "slide"  # the held object cannot be slid to o_tau
    TIMING = "timing"  # the time parametrization, or the exact check of the timed motion
    DONE = "done"


class PlanStatus(StrEnum):
    SUCCESS = "success"
    FAILED = "failed"  # no plan was found; one may exist
    INFEASIBLE = "infeasible"  # no plan exists in the task's model, with the evidence (info["evidence"])
    CANDIDATE = "candidate"  # transport and reconfiguration checked, arm motion not planned


STAGES = tuple(s.value for s in Stage)


class StageError(Exception):
    """Raised while building a task when a stage cannot succeed for any run (caught by the planners,
    which return it as a failed PlanResult)."""

    def __init__(self, stage: Stage | str, reason: str, evidence: dict | None = None):
        super().__init__(reason)
        self.stage = Stage(stage)
        self.reason = reason
        self.evidence = evidence  # a certified claim that no plan exists (Task.infeasibility), or None


@dataclass
class PlanResult:
    """A whole plan, or the stage that failed and why. Poses: table frame unless named T_world_*."""

    status: str  # a PlanStatus
    stage: str  # a Stage: the one that failed ("done" on success)
    reason: str
    scene: str
    algorithm: str
    alpha: float
    seed: int
    joint_names: tuple[str, ...] = ()
    arm: str = ""  # the arm that grasps (the scene's, or another: tasks.task_for); "" before a task
    transport: np.ndarray | None = None  # (N, D)
    transport_times: np.ndarray | None = None  # (N,) s, strictly increasing
    object_pose: np.ndarray | None = None  # o_tau as (x, y, theta)
    T_world_tool_grasp: np.ndarray | None = None
    T_tool_object: np.ndarray | None = None  # the grasp T_g the plan holds the object by (13)
    grasp: dict = field(default_factory=dict)  # which of the task's grasp set (tasks.grasps.Grasp)
    T_world_object_goal: np.ndarray | None = None  # where the plan leaves the object
    push_path: object | None = None  # the PushPath of a push reconfiguration
    push_arm: np.ndarray | None = None  # (M, D)
    costs: dict = field(default_factory=dict)
    validation: object | None = None  # the transport's exact check (ValidationReport)
    chomp_status: str = ""
    iterations: int = 0
    timings: dict = field(default_factory=dict)
    segments: list = field(default_factory=list)  # the whole motion (Segment), on success
    timing: object | None = None  # the time parametrization's TimingReport, on success
    failure: dict = field(default_factory=dict)  # the first failing segment, waypoint and pair
    seed_digest: str = ""  # identifies the seed trajectory (restarts must differ)
    info: dict = field(default_factory=dict)  # how it was seeded

    @property
    def success(self) -> bool:
        return self.status == PlanStatus.SUCCESS
