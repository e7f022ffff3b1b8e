"""Closed loop for the robot's own pushes in ``pregrasp simulate``: re-plan at each contact.

Each time the hand has left the book after a push run (a ``retreat`` followed by a ``transfer``),
the simulator observes the book. Where it lies more than ``TRIGGER`` from where the plan has it
then, a corrective push is planned by the same push planner and pushing arm that made the plan
(:meth:`BookTask.push_with_arm`, every new segment checked exactly): from the observed pose back
to the planned one, the arm from its current configuration to where the plan's next motion
starts, and the plan resumes; where none is found, the whole remaining push to the plan's o_tau,
the arm ending at the plan's pre-grasp configuration. Everything after the new segments runs later
by the time they take. The grasp, transport and insertion are the plan's own: the loop brings the
book back to where they were planned for.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..planners.segments import stitch_times
from ..planners.timing import TimingError, retime
from .pushing import pose_error

TRIGGER = (0.005, float(np.radians(2.5)))  # m, rad: a re-plan when the book is farther than this off
MAX_REPLANS = 16


@dataclass
class Replan:
    """One re-plan: when, where the book was against the plan, and what came of it."""

    t: float
    segment: int
    observed: list
    error_cm: float
    error_deg: float
    status: str
    reason: str = ""
    pushes: int = 0
    wall_s: float = 0.0

    def to_dict(self) -> dict:
        return {
            "t_s": round(self.t, 3),
            "segment": self.segment,
            "observed_table_pose": [round(v, 5) for v in self.observed],
            "error_cm": round(self.error_cm, 3),
            "error_deg": round(self.error_deg, 3),
            "status": self.status,
            "reason": self.reason,
            "pushes": self.pushes,
            "wall_s": round(self.wall_s, 3),
        }


class PushCorrector:
    """The re-planning of a book plan's pushes from the observed pose (module docstring)."""

    def __init__(self, scene, doc: dict, trigger=TRIGGER, max_replans: int = MAX_REPLANS):
        self.scene = scene
        self.target = np.asarray(doc["grasp"]["object_pose_table"], float)
        self.seed = int(doc.get("seed") or 0)
        self.trigger = trigger
        self.max_replans = max_replans
        self._task = None
        self.replans: list[Replan] = []

    @property
    def task(self):
        if self._task is None:  # built on the first re-plan only: a plan that needs none pays nothing
            from ..tasks import task_for

            self._task = task_for(self.scene)
        return self._task

    @staticmethod
    def due(segs: list[dict], i: int) -> bool:
        """Whether segment i starts with the hand just out of contact after a push run (the same
        arm's next move: where another arm takes over, the plan's hand-over runs as planned)."""
        return (
            i > 0
            and segs[i]["label"] == "transfer"
            and segs[i - 1]["label"] == "retreat"
            and segs[i]["group"] == segs[i - 1]["group"]
        )

    def correct(self, segs: list[dict], i: int, observed: np.ndarray, planned: np.ndarray, t: float):
        """Segments replacing ``segs[i:j]`` and j, or None where the book is close enough or no
        re-plan works (recorded in ``replans``). First a local correction: a push from the observed
        pose back to the planned one, the arm returning to where the plan's next motion starts (the
        plan then resumes); where none is found, the whole remaining push to o_tau (up to the plan's
        grasp)."""
        d, a = pose_error(observed, planned)
        if (d <= self.trigger[0] and a <= self.trigger[1]) or len(self.replans) >= self.max_replans:
            return None
        rec = Replan(t, i, observed.tolist(), 100 * d, float(np.degrees(a)), "failed")
        self.replans.append(rec)
        t_wall = time.perf_counter()
        q_now = np.asarray(segs[i - 1]["q"][-1], float)
        rng = self.seed + 101 * len(self.replans)
        task = self.task
        group = segs[i]["group"]  # the arm that just pushed corrects (the others stay put)
        tries = [(planned, np.asarray(segs[i]["q"][-1], float), i + 1, "corrected")]
        j = next((k for k in range(i, len(segs)) if segs[k]["label"] == "grasp"), None)
        if j is not None and j > i + 1 and all(s["group"] == group for s in segs[i:j]):
            tries.append((self.target, np.asarray(segs[j]["q"][0], float), j, "replanned"))
        whys = []
        for goal, q_to, j_, how in tries:
            pr, arm, _ = task.push_with_arm(goal, q_now, q_to, rng=rng, start=observed, arms=[group])
            if pr.success and arm is not None and arm.success:
                rec.wall_s = time.perf_counter() - t_wall
                rec.status, rec.pushes = how, sum(s.label == "push" for s in arm.segments)
                return self._splice(segs, i, j_, arm.segments, t), j_
            whys.append(pr.reason if arm is None or arm.success else arm.reason)
        rec.wall_s = time.perf_counter() - t_wall
        rec.reason = "; ".join(whys)
        return None

    def _splice(self, segs: list[dict], i: int, j: int, new: list, t: float) -> list[dict]:
        """The new segments timed from t, as plan-file dicts, each with its timed motion (TOPP-RA,
        as a plan's: ``motion``, which the simulation follows; at the velocity limits, linear
        between waypoints, where the timing fails); every segment from j on runs later by the
        difference between their end and the end of the ones they replace."""
        if new[0].label == "approach":  # from where the arm is, not from the robot's start
            new[0].label = "transfer"
        stitch_times(new, self.task.velocities())  # at the velocity limits: retime's "before"
        try:
            retime(new, {g: chain for g, (chain, _) in self.task.groups().items()}, self.task.timing)
        except TimingError:  # retime timed some in place: every one at the velocity limits again
            for s in new:
                s.samples = None
            stitch_times(new, self.task.velocities())
        out = []
        for s in new:
            S = s.samples
            motion = None if S is None else (S.t - s.times[0], S.q, S.qd, S.qdd)
            s.times = s.times + t + 0.2
            out.append(s.to_dict(self.scene.arm))
            if motion is not None:
                out[-1]["motion"] = motion
        shift = out[-1]["times"][-1] - segs[j - 1]["times"][-1]
        for k in range(j, len(segs)):
            segs[k]["times"] = (np.asarray(segs[k]["times"], float) + shift).tolist()
        return out
