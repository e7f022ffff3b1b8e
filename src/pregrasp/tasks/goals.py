"""A task's goal: where the transport ends and what follows it.

- :class:`SlotGoal` (``task.goal: shelf_slot``): the transport ends at the pre-place configuration
  (the object aligned with the slot in front of it); the straight insertion with the object held
  and the straight release with the object left in the slot follow, both checked exactly.
- :class:`PoseGoal` (``task.goal: pose``): the transport ends holding the object at the pose; no
  segment follows (the plan ends with the object held there).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry import inverse
from ..planners.motion import cartesian_path
from ..planners.result import Stage, StageError
from ..planners.segments import Segment
from ..planners.validate import AllowedContact
from ..robot.held import grasp_tool_pose
from ..robot.ik import solve_ik


@dataclass
class PoseGoal:
    """The transport's goal configuration ``q`` holding the object at its goal pose."""

    q: np.ndarray
    segments: list = field(default_factory=list)  # what follows the transport: nothing

    kind = "pose"

    @staticmethod
    def targets(scene, grasp) -> np.ndarray:
        """The tool poses (1, 4, 4) the arm must reach holding the object by ``grasp``."""
        return grasp_tool_pose(scene.goal.T_world_object @ grasp.T_object_goal, grasp.T_tool_object)[None]

    @classmethod
    def build(cls, task, seed: int = 0) -> PoseGoal:
        T = cls.targets(task.scene, task.grasp)[0]
        prefer = task.goal_preference()
        r = solve_ik(
            task.chain,
            T,
            restarts=40,
            rng=seed,
            candidates=8,
            accept=lambda q: task.clear(q, 1.0),
            prefer=prefer,
        )
        if not r.success:
            raise StageError(
                Stage.PLACEMENT,
                f"the arm has no collision-free IK holding the object at the goal pose (task.pose of "
                f"{task.scene.source}; position residual {r.position_error * 100:.1f} cm)",
            )
        return cls(r.q)


@dataclass
class SlotGoal:
    """The pre-place configuration ``q`` and the insertion and release ``segments`` after it."""

    q: np.ndarray
    segments: list
    support: str  # the static box the object rests on in the slot

    kind = "shelf_slot"

    @staticmethod
    def targets(scene, grasp) -> np.ndarray:
        """The tool poses (2, 4, 4) the arm must reach holding the object by ``grasp``: at the
        pre-place pose and in the slot (a turned grasp places the object turned over)."""
        shelf, turn = scene.shelf, grasp.T_object_goal
        return np.stack(
            [
                grasp_tool_pose(shelf.T_world_preplace() @ turn, grasp.T_tool_object),
                grasp_tool_pose(shelf.T_world_slot @ turn, grasp.T_tool_object),
            ]
        )

    @classmethod
    def build(cls, task, seed: int = 0, attempts: int = 8) -> SlotGoal:
        """Tries up to ``attempts`` pre-place IK solutions; StageError(placement) when none works."""
        shelf = task.scene.shelf
        support = placement_support(task)
        depth = task.facts.contact_depth
        T_slot = shelf.T_world_slot @ task.grasp.T_object_goal  # a turned grasp: turned over
        T_pre, T_place = cls.targets(task.scene, task.grasp)
        rng = np.random.default_rng(seed)
        last = "no collision-free IK for the pre-place pose"
        tried: list = []
        for _attempt in range(attempts):
            r = solve_ik(
                task.chain,
                T_pre,
                restarts=20,
                rng=int(rng.integers(1 << 31)),
                candidates=2,
                accept=lambda q: task.clear(q, 1.0) and not any(np.abs(q - t).max() < 0.3 for t in tried),
            )
            if not r.success:
                continue
            tried.append(r.q)
            ins = cartesian_path(task.chain, r.q, T_place)
            if not ins.success:
                last = f"the insertion from the pre-place pose: {ins.reason}"
                continue
            T_out = T_place.copy()
            T_out[:3, 3] -= task.facts.release * T_place[:3, 2]
            rel = cartesian_path(task.free_chain, ins.q[-1], T_out)
            if not rel.success:
                last = f"the release from the slot: {rel.reason}"
                continue
            segs = [
                Segment(
                    "insert", ins.q, "held", None, (AllowedContact(("object",), support, depth, 0.8, 1.0),)
                ),
                Segment(
                    "release",
                    rel.q,
                    "static",
                    T_slot[None],
                    (AllowedContact(("object",), support, depth),),
                ),
            ]
            bad = next((sg for sg in segs if not task.check(sg).ok), None)
            if bad is not None:
                last = f"the {bad.label} segment: {bad.validation.reason}"
                continue
            return cls(r.q, segs, support)
        raise StageError(Stage.PLACEMENT, f"no placement works: {last}")


GOAL_OUT_OF_REACH = "the goal is out of reach"


def out_of_reach(scene, chain, grasps) -> dict | None:
    """The evidence that the arm ``chain`` (``scene``'s planning arm) reaches the goal by none of
    ``grasps``: for each, a tool pose the goal needs (:meth:`SlotGoal.targets`,
    :meth:`PoseGoal.targets`) puts the wrist centre farther from the shoulder, or nearer, than
    any configuration does (:meth:`~pregrasp.push.lattice.WristReach.necessary`, a necessary
    condition: a claim about the model, not a search's failure). None where some grasp's goal
    passes the test (an IK may then exist) or the arm has no spherical wrist to test."""
    from ..push.lattice import WristReach

    reach = WristReach.of(chain)
    if reach is None or not grasps:
        return None
    goal = GOALS[scene.goal.kind]
    beyond, r_all = [], []
    for g in grasps:
        T = goal.targets(scene, g)
        if reach.necessary(T).all():
            return None
        r = reach.radius(T)
        beyond.append(float(np.max(np.maximum(r - reach.r_hi, reach.r_lo - r))))
        r_all += r.tolist()
    return {
        "claim": GOAL_OUT_OF_REACH,
        "stage": str(Stage.PLACEMENT),
        "reason": (
            f"{GOAL_OUT_OF_REACH} of {scene.arm}: by each of the {len(grasps)} grasps of the set, its "
            f"wrist centre would be {min(r_all):.3f}-{max(r_all):.3f} m from the shoulder, where the "
            f"arm reaches {reach.r_lo:.3f}-{reach.r_hi:.3f} m"
        ),
        "arm": scene.arm,
        "reach_m": [round(reach.r_lo, 4), round(reach.r_hi, 4)],
        "beyond_reach_m": np.round(beyond, 4).tolist(),  # per grasp: its worst target's excess
    }


def placement_support(task) -> str:
    """The static box the object rests on in its goal pose: the one whose top face is level with
    the object's lowest point there (within 5 mm) and lies under the object's centre."""
    scene = task.scene
    T = scene.goal.T_world_object
    pts = scene.obj.extreme_points() @ T[:3, :3].T + T[:3, 3]
    low, centre = pts[:, 2].min(), pts.mean(axis=0)
    for b in scene.static_shapes():
        if not hasattr(b, "size"):
            continue  # a mesh is no support
        loc = inverse(b.T_world_box) @ np.append(centre, 1.0)
        if abs(scene.support_top(b.name) - low) < 0.005 and np.all(np.abs(loc[:2]) <= b.size[:2] / 2):
            return b.name
    raise StageError(
        Stage.PLACEMENT, "no box supports the object in its goal pose (its lowest point rests on none)"
    )


GOALS = {"shelf_slot": SlotGoal, "pose": PoseGoal}


def make_goal(task, seed: int = 0):
    """The goal of the task's scene (``task.goal`` of the scene file)."""
    return GOALS[task.scene.goal.kind].build(task, seed)
