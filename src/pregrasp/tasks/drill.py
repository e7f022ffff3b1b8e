"""The drill task (paper Sec. VI-B): a heavy object whose lift, from where it lies, would exceed
the arm's motor limits; it is slid on the table first, then lifted to a goal pose.

Reconfiguration model: a slide. The start set is the table plane (14) (the drill upright on the
table anywhere); the start cost is (16), beta_f u_f + beta_d u_d (:mod:`pregrasp.drill.torque`:
u_f the motors' squared loads holding the drill and the arm, or the paper's (17) with
``paper_cost``; u_d the distance slid, a turn priced at rho m per rad). A pose is realised by
grasping the drill where it lies and sliding it, held, along a straight tool line on the table to
o_tau; u_R is the distance its footprint centre slides (m, plus rho times its turn).
"""

from __future__ import annotations

import copy

import numpy as np

from ..chomp import JointStartCost, TablePoseConstraint
from ..drill.torque import GravityLoad, drill_start_cost, motor_weights
from ..errors import PregraspInputError
from ..geometry import inverse, make_transform, wrap_angle
from ..planners.motion import cartesian_path
from ..planners.result import Stage
from ..planners.segments import Segment
from ..robot.ik import solve_ik
from .base import Realisation, Task

SAME_POSE = (1e-3, np.radians(0.1))  # m, rad: o_tau this close to the rest pose needs no slide


class DrillTask(Task):
    """The drill task of one scene (module docstring). ``paper_cost``: u_f is the paper's (17);
    ``weights``: (beta_f, beta_d, rho) instead of the facts'; ``mass``: instead of the scene's."""

    kind = "drill"
    start_rule = "table_plane"
    model = "slide"

    def __init__(
        self,
        scene,
        facts=None,
        goal_seed: int = 0,
        paper_cost: bool = False,
        weights=None,
        mass=None,
        artifacts=None,
    ):
        if scene.obj.kind != "drill":
            raise PregraspInputError(
                scene.source, "object.type", f"is {scene.obj.kind!r}", "a drill for the drill task"
            )
        self.T_tool_com = scene.obj.T_tool_object @ make_transform(scene.obj.com)
        self.mass = scene.obj.mass if mass is None else float(mass)
        self.paper_cost = paper_cost
        self._weights = weights
        super().__init__(scene, facts, goal_seed, artifacts)
        self.q_rest = self.least_loaded_grasp(scene.obj.start, seed=0)
        self.rest_pose = np.asarray(scene.obj.start, float)

    def build_reconfiguration(self) -> None:
        # the full model (drill + arm links) is what every lift is checked against; u_f's torques:
        # the paper's (17) is the payload alone, unweighted; ours adds the arm's weight and weighs
        # each motor by its continuous limit (pregrasp.drill.torque)
        self.full = GravityLoad(self.chain, self.mass, self.T_tool_com, self.scene.robot)
        self.load = GravityLoad(self.chain, self.mass, self.T_tool_com) if self.paper_cost else self.full
        self.W = None if self.paper_cost else motor_weights(self.chain)
        w = self.facts.weights
        self.weights = self._weights or (w.get("beta_f", 1.0), w.get("beta_d", 10.0), w.get("rho", 0.0))

    def verify_transport(self, xi: np.ndarray):
        """The lift within every motor's continuous torque at every waypoint (full model)."""
        ok, load, waypoint, motor = self.worst_load(xi)
        if ok:
            return None
        return (
            Stage.TRANSPORT,
            f"the lift loads motor {motor + 1} to {load:.2f} of its continuous torque at waypoint {waypoint}",
        )

    def goal_preference(self):
        return lambda q: -self.worst_load(q)[1]

    def with_rest(self, q_rest: np.ndarray) -> DrillTask:
        """The same task with the drill lying where the grasp ``q_rest`` holds it (a benchmark's
        random start): a new task object sharing everything else."""
        out = copy.copy(self)
        out.q_rest = np.asarray(q_rest, float)
        out.rest_pose = self.object_pose_of(out.q_rest)
        return out

    def with_weights(self, weights) -> DrillTask:
        """The same task with the start cost's (beta_f, beta_d, rho) = ``weights``."""
        out = copy.copy(self)
        out.weights = tuple(float(w) for w in weights)
        return out

    # -- the torque model ---------------------------------------------------------------------------
    def worst_load(self, xi):
        """(ok, worst motor load, waypoint, motor) of a configuration or trajectory, full model."""
        return self.full.check(xi)

    def least_loaded_grasp(self, planar, seed: int = 0, candidates: int = 8):
        """Of ``candidates`` grasp IK solutions for the drill lying at ``planar`` (the arm is
        redundant), the one whose motors are least loaded holding it; None when IK fails."""
        r = solve_ik(
            self.chain,
            self.grasp_pose(planar),
            restarts=5 * candidates,
            rng=seed,
            candidates=candidates,
            prefer=lambda q: -self.worst_load(q)[1],
        )
        return r.q if r.success else None

    def com_position(self, q) -> np.ndarray:
        return (self.chain.tool_pose(q)[0] @ self.T_tool_com)[:3, 3]

    def start_cost(self, beta_f: float, beta_d: float, rho: float) -> JointStartCost:
        """(16) for the drill grasped at q_rest where it lies, as CHOMP's start cost."""
        fn = drill_start_cost(
            self.chain,
            self.load,
            self.com_position(self.q_rest),
            beta_f,
            beta_d,
            inverse(self.scene.table.T_world_table),
            self.scene.table.size / 2 - self.facts.stability_margin,
            self.W,
            turn=(rho, self.T_g, self.rest_pose[2]) if rho else None,
        )
        return JointStartCost(fn, uses_frames=True, psd=True)

    # -- the task interface -----------------------------------------------------------------------
    def rest_grasp(self):
        return self.q_rest

    def start(self, seed: int):
        return self.q_rest

    def start_set_problem(self, xi0, reconfigure: bool):
        return [self.constraint], (self.start_cost(*self.weights) if reconfigure else None)

    def posture_problem(self):
        # the drill stays; the grasp posture settles where u_f is least
        fixed = TablePoseConstraint(self.scene.table.T_world_table, self.T_g, planar=tuple(self.rest_pose))
        return [fixed], self.start_cost(1.0, 0.0, 0.0)

    def slide_length(self, pose) -> float:
        """u_R (m): how far the footprint centre slides from the rest pose to ``pose``, plus rho
        times the turn."""
        rho = self.weights[2]
        d = np.asarray(pose[:2]) - self.rest_pose[:2]
        return float(np.hypot(np.hypot(*d), rho * wrap_angle(pose[2] - self.rest_pose[2])))

    def reconfiguration(self, pose):
        if not self.scene.table.contains_xy(np.asarray(pose[:2])[None], self.facts.stability_margin)[0]:
            return np.inf, None
        return self.slide_length(pose), None

    def unreachable(self, pose):
        return (
            Stage.SLIDE,
            f"o_tau = {np.round(pose, 3).tolist()} is not on the table top (at least "
            f"{self.facts.stability_margin * 100:g} cm inside its edges)",
            {"segment": "slide"},
        )

    def realise(self, pose, xi: np.ndarray, res) -> Realisation:
        """The approach from the robot's start, the grasp where the drill lies, and the slide to
        o_tau (a straight tool line with the drill held on the table), every segment checked."""
        moved = np.hypot(*(np.asarray(pose[:2]) - self.rest_pose[:2]))
        turned = abs(wrap_angle(pose[2] - self.rest_pose[2]))
        segments = []
        q_grasp = xi[0]
        if moved > SAME_POSE[0] or turned > SAME_POSE[1]:
            # planned backward from the transport's start, so that the slide ends exactly there
            back = cartesian_path(self.free_chain, xi[0], self.grasp_pose(self.rest_pose))
            if not back.success:
                return Realisation(
                    stage=Stage.SLIDE, reason=f"slide: {back.reason}", failure={"segment": "slide"}
                )
            slide = Segment(
                "slide", back.q[::-1], "held", None, (self.on_table,), info={"moved_m": float(moved)}
            )
            rep = self.check(slide)
            if not rep.ok:
                v = rep.violation
                return Realisation(
                    stage=Stage.SLIDE,
                    reason=f"slide: {rep.reason}",
                    failure={"segment": "slide", **({} if v is None else v.to_dict())},
                )
            segments.append(slide)
            q_grasp = slide.q[0]
        grasp, why, failure = self.grasp_segment(q_grasp, self.rest_pose)
        if grasp is None:
            return Realisation(stage=Stage.GRASP, reason=why, failure=failure)
        approach, why = self.approach_segment(grasp.q[0], self.rest_pose, seed=res.seed)
        if approach is None:
            return Realisation(stage=Stage.GRASP, reason=why, failure={"segment": "approach"})
        return Realisation([approach, grasp, *segments], self.slide_length(pose))
