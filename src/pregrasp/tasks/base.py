"""A pregrasp task (the paper's (5)): everything the planners need about one scene, built once.

A task holds the robot chain with the held object, the grasp T_g, the start set S and its
constraint, the reconfiguration model (its start cost u_R*, which poses it can realise, and how:
a push path and the pushing arm, or a slide of the grasped object), the goal (a shelf slot with
its insertion, or a pose), and the verifiers (the optimizer's sphere model, the sampling planners'
checker, the exact whole-robot checker). An algorithm (:mod:`pregrasp.algorithms`) composes the
pieces a task supplies (its seeds, its start problem on S, its posture problem); the pipeline
(:mod:`pregrasp.pipeline`) runs it over the task. A task type is a subclass that defines the
reconfiguration model
(:class:`~pregrasp.tasks.book.BookTask`: push; :class:`~pregrasp.tasks.drill.DrillTask`: slide).
Its numbers are data (:mod:`.facts`).
"""

from __future__ import annotations

import copy
import hashlib
import time
import zlib
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from ..cache import remember
from ..chomp import TablePlaneConstraint, TransportProblem
from ..chomp.costs import min_self_gap
from ..chomp.optimizer import SupportContact, sphere_clearance
from ..constants import GRAVITY
from ..errors import PregraspInputError
from ..planners.motion import cartesian_path, free_motion
from ..planners.result import Stage, StageError
from ..planners.segments import Segment, check_segment
from ..planners.sphere_check import PlaneRule, SphereChecker
from ..planners.timing import MAX_STRETCH, TimingOptions
from ..planners.validate import AllowedContact, MotionChecker
from ..robot.hand import (
    close_hand,
    finger_forces,
    finger_poses,
    friction_needed,
    grip_weights,
    holds,
    load_scale,
)
from ..robot.held import grasp_tool_pose, planar_object_pose
from ..robot.ik import ik_branches, solve_ik
from ..scene.arm_world import SupportWindow
from ..scene.scene import Scene
from .facts import TaskFacts, load_facts
from .goals import make_goal, out_of_reach
from .grasps import Grasp, task_grasps


def arms_reason(tried) -> str:
    """The arms considered for the grasp (:attr:`Task.arms_tried` entries), each with why it was
    refused, in one clause: "left_arm: <why>; ..."."""
    return "; ".join(f"{a['arm']}: {a['reason']}" for a in tried)


HAND_STEP = 0.05  # rad: the hand's closing and opening, a waypoint at most this far apart per joint
HAND_CHECKERS = 8  # the hand's checkers a task keeps (one per arm configuration the hand moves at)
SLOWDOWN_TOLERANCE = 0.01  # grip_slowdown's k: this fraction above the least
GRIP_MEMO = 256  # grip_slowdown's answers a grasp keeps


@dataclass
class Realisation:
    """How the object gets from its start to o_tau, as the motion before the transport: the
    segments from the robot's start to the grasp at o_tau (approach, push or slide, grasp), its
    cost u_R (m) and, for a push, the path. ``stage``/``reason``/``failure`` when it fails."""

    segments: list = field(default_factory=list)
    cost: float = float("inf")
    path: object | None = None
    stage: Stage = Stage.DONE
    reason: str = ""
    failure: dict = field(default_factory=dict)
    extra: dict = field(default_factory=dict)  # e.g. the pushing arm's joint path

    @property
    def success(self) -> bool:
        return self.stage == Stage.DONE


class Task:
    """What every task type shares (module docstring). Subclasses define ``start_set_problem``,
    ``start``, ``reconfiguration``, ``unreachable`` and ``realise`` (and may define
    ``posture_problem``, ``pregrasp_pose``, ``snap_candidates``, ``goal_preference``)."""

    kind = "object"
    # the arms task_for considered for the grasp ({arm, chosen, certified, reason}; empty: only the
    # scene's)
    arms_tried: tuple | list = ()
    start_rule = ""  # the facts' start_set.rule this task type implements
    model = ""  # and their reconfiguration.model

    def __init__(self, scene: Scene, facts: TaskFacts | None = None, goal_seed: int = 0, artifacts=None):
        """``artifacts``: an :class:`~pregrasp.cache.ArtifactCache` for the reconfiguration model's
        work done once (a book's push lattice and cost field)."""
        t0 = time.perf_counter()
        self.scene = scene
        self.artifacts = artifacts
        self.artifact_keys: list[str] = []  # the artefact cache's keys of this task's work done once
        self.facts = facts if facts is not None else load_facts(scene.obj.kind)
        self.timing = TimingOptions()  # how its plans' motions are timed (planners.timing)
        self._check_facts()
        f = self.facts
        base = scene.chain()
        self.free_chain = base
        self.grasp_spheres = np.array(
            [i for i, lk in enumerate(base.sphere_links) if lk in base.fingers], np.int64
        )
        # the grasps it may hold the object by (.grasps); this task holds the first with a goal
        self.grasps = task_grasps(scene, base, f)
        self.checker = MotionChecker(scene.robot, base, scene.static_shapes(), scene.obj.parts, scene.q_other)
        self.hand = scene.robot.groups[scene.arm].hand  # the fingers that close, if they move
        self._hold(self.grasps[0])
        self.transport_contacts = (
            AllowedContact(("object",), "table", f.contact_depth, 0.0, f.liftoff_fraction),
        )
        self.on_table = AllowedContact(("object",), "table", f.contact_depth)
        self.timings = {"task_s": 0.0}
        self.build_reconfiguration()
        # one task per grasp with a goal (its configuration and the segments after the transport,
        # the same for every seed): this one and its views (.views, .view)
        self._build_views(goal_seed)
        self.build_start_set()
        self.timings["task_s"] = time.perf_counter() - t0

    def _hold(self, grasp: Grasp) -> None:
        """Hold the object by ``grasp``: T_g and everything derived from it (the chain with the
        held object's spheres, the optimizer's world, the support contact, the start constraint
        (14)); the caches that depend on it emptied."""
        f, scene, base = self.facts, self.scene, self.free_chain
        self.grasp = grasp
        self.T_g = grasp.T_tool_object
        # the held object as spheres attached to the tool frame, containing the whole object (the
        # rule of pregrasp.robot.spheres), for the transport's obstacle and self-collision costs
        c_obj, r_obj = scene.obj.sphere_cover(f.sphere_tolerance)
        P_tool = c_obj @ self.T_g[:3, :3].T + self.T_g[:3, 3]
        self.chain = base.with_attached_spheres(
            base.tool_frame, P_tool, r_obj, [f"{scene.obj.kind}_{i}" for i in range(len(r_obj))]
        )
        self.held = np.arange(len(base.sphere_names), len(self.chain.sphere_names))
        self.windows = (SupportWindow(self.held, 0.0, f.liftoff_fraction, ("table",), f.contact_depth),)
        # the arm's obstacles, the held object's spheres ignoring what its link ignores
        self.world = scene.arm_world(base).for_chain(scene.robot, self.chain).with_windows(self.windows)
        pts_tool = scene.obj.extreme_points() @ self.T_g[:3, :3].T + self.T_g[:3, 3]
        self.supports = [
            SupportContact(pts_tool, scene.table.height, 0.0, f.liftoff_fraction, f.contact_depth)
        ]
        self.constraint = TablePlaneConstraint(scene.table.T_world_table, self.T_g)  # (14): flat on the table
        # the hand closed on the object (its fingers touching it): how every held segment is checked
        self.closure = (
            None if self.hand is None else close_hand(scene.robot, scene.arm, scene.obj.parts, self.T_g)
        )
        self._grip_cache = None  # the closed hand's grip (_grip)
        self._grip_memo: dict = {}  # what grip_slowdown found: held resting by mu, lam by path
        self.held_checker = (
            self.checker
            if self.closure is None
            else self.checker.with_links_at(finger_poses(scene.robot, scene.arm, self.closure.q))
        )
        self._checkers: dict = {}
        self._branches: dict = {}
        self._hand_checkers: dict = {}

    def _build_views(self, goal_seed: int) -> None:
        """The task of each grasp of the set that has a goal (its placement IK): this one holds the
        first, the others are shallow copies that share everything not derived from the grasp.
        ``grasp_refused``: the grasps without a goal and why. StageError (placement) if none has,
        with the evidence where none can (:func:`~pregrasp.tasks.goals.out_of_reach`)."""
        views, first_error = [], None
        self.grasp_refused: list[dict] = []
        for g in self.grasps:
            view = self if not views else copy.copy(self)
            if view.grasp is not g:  # (this task holds the first already)
                view._hold(g)
            try:
                view.goal = make_goal(view, goal_seed)
            except StageError as e:
                first_error = first_error or e
                self.grasp_refused.append({**g.to_dict(), "reason": e.reason})
                continue
            view.goal_q = view.goal.q
            views.append(view)
        if not views:  # certified where every grasp's goal is beyond the arm's reach
            claim = out_of_reach(self.scene, self.free_chain, self.grasps)
            if claim is not None:
                raise StageError(Stage.PLACEMENT, claim["reason"], claim)
            raise first_error
        for v in views:  # this task holds the first grasp with a goal (it is re-held until one has)
            v.views = views

    def view(self, index: int) -> Task:
        """The task holding grasp ``index`` of the set (this one where it does)."""
        for v in self.views:
            if v.grasp.index == index:
                return v
        raise KeyError(f"grasp {index} has no goal in {self.scene.name} (grasp_refused)")

    def build_start_set(self) -> None:
        """Build the start set over every view's grasp (a task type with one defines this)."""

    # -- what a task type defines ---------------------------------------------------------------
    def build_reconfiguration(self) -> None:
        """Build the reconfiguration model (a book's cost field); raise StageError if none."""

    def _check_facts(self) -> None:
        """The facts must describe this task type's start rule and reconfiguration model (the
        ones its code implements): PregraspInputError naming the field otherwise."""
        for name, value, own in (
            ("start_set.rule", self.facts.start_rule, self.start_rule),
            ("reconfiguration.model", self.facts.model, self.model),
        ):
            if value != own:
                raise PregraspInputError(
                    self.facts.source,
                    name,
                    f"is {value!r}, but the {self.kind} task implements {own!r}",
                    repr(own),
                )

    # -- the pieces algorithms compose (pregrasp.algorithms) -------------------------------------
    def start_set_problem(self, xi0: np.ndarray, reconfigure: bool):
        """(constraints, start cost or None) of a start free on S from the seed ``xi0``: the start
        set's constraint, and with ``reconfigure`` the reconfiguration's start cost u_R*."""
        raise NotImplementedError

    def posture_problem(self):
        """(constraints, start cost) of a start whose object stays where it lies and whose grasp
        posture is free under the task's posture cost."""
        raise NotImplementedError(f"the {self.kind} task has no posture cost")

    def bend(self, xi0: np.ndarray, seed: int) -> np.ndarray:
        """A straight seed bent by a smooth random perturbation, zero at both ends (the paper's
        random restarts), the same for the same scene and seed."""
        rng = np.random.default_rng([zlib.crc32(self.scene.name.encode()), seed])
        s = np.linspace(0.0, 1.0, len(xi0))[:, None]
        bump = np.sin(np.pi * s) * rng.normal(0.0, 0.4, self.chain.dof)
        return np.clip(xi0 + bump, self.chain.lower, self.chain.upper)

    def start(self, seed: int) -> np.ndarray | None:
        """The seed trajectory's first configuration for the free-start algorithms."""
        raise NotImplementedError

    def rest_grasp(self) -> np.ndarray | None:
        """The grasp of the object where it lies (fixed start, posture), or None."""
        r = self.grasp_ik(self.scene.obj.start)
        return r.q if r.success else None

    def pregrasp_pose(self):
        """(o_tau, grasp) minimizing u_R* over S with a realisable reconfiguration, or (None, None)."""
        return None, None

    def infeasibility(self) -> dict | None:
        """Evidence that no plan grasping on S exists in this task's model (``claim``, ``stage``,
        ``reason``, ``resolution`` and what proves it), or None: no such claim can be made."""
        return None

    def reconfiguration(self, pose):
        """(u_R* (m), path or None): the cost of moving the object from its start to ``pose`` by
        the task's reconfiguration model; (inf, None) if it cannot be done."""
        raise NotImplementedError

    def unreachable(self, pose) -> tuple:
        """(stage, reason, failure) when the reconfiguration cannot reach ``pose``."""
        raise NotImplementedError

    def start_count(self) -> int:
        """How many distinct starts :meth:`start` gives before it repeats."""
        return 1

    def start_grasp(self, seed: int) -> int:
        """The index of the grasp (of :attr:`grasps`) that :meth:`start` holds in run ``seed``."""
        return self.grasp.index

    def pregrasp_grasp(self) -> int:
        """The index of the grasp that :meth:`pregrasp_pose` holds."""
        return self.grasp.index

    def realise(self, pose, xi: np.ndarray, res) -> Realisation:
        """The motion from the robot's start to the grasp at xi[0], the object moved to ``pose``."""
        raise NotImplementedError

    def snap_candidates(self, pose) -> list:
        """Poses near o_tau that the reconfiguration reaches, when it does not reach o_tau."""
        return []

    def verify_transport(self, xi: np.ndarray) -> tuple[Stage, str] | None:
        """A task's own check of a transport beyond collisions (the drill's motor limits), or None
        when it passes."""
        return None

    def goal_preference(self):
        """A score over goal IK solutions (higher is better), or None: the first clear one."""
        return None

    def groups(self) -> dict:
        """The robot groups a plan of this task moves, as {group: (chain, start configuration)}:
        "" is the planning arm (a book task's other pushing arms are added by it)."""
        return {"": (self.free_chain, self.scene.start_q), **self.hand_group()}

    def velocities(self) -> dict:
        """The joint velocity limits of every group a plan moves, by group (:meth:`groups`)."""
        return {g: chain.velocity for g, (chain, _) in self.groups().items()}

    # -- shared -----------------------------------------------------------------------------------
    def chomp_options(self, alpha: float, iterations: int, **overrides):
        return self.facts.chomp_options(alpha, iterations, **overrides)

    def problem(self, free: bool, constraints=(), start_cost=None) -> TransportProblem:
        """The transport as a CHOMP problem: the held object's spheres, the fingers' lift-off
        weighting and the support contact; ``free``: the start moves under ``constraints``."""
        return TransportProblem(
            self.chain,
            self.world,
            self.goal_q,
            free,
            list(constraints),
            start_cost,
            held=self.held,
            grasp_spheres=self.grasp_spheres,
            supports=self.supports,
        )

    def object_pose_of(self, q: np.ndarray) -> np.ndarray:
        """o_tau = proj(FK(q) T_g): the held object's table-frame pose at configuration q (12)."""
        return planar_object_pose(self.chain, q, self.T_g, self.scene.table.T_world_table)

    def grasp_pose(self, planar) -> np.ndarray:
        """T_world_tool of the grasp of the object lying at table pose (x, y, theta)."""
        return grasp_tool_pose(self.scene.T_world_object(planar), self.T_g)

    def clear(self, q: np.ndarray, fraction: float, held: bool = True) -> bool:
        """Whether configuration q is clear in the optimizer's model at time fraction ``fraction``
        of the transport (support windows honoured); without ``held``, the object is ignored."""
        c, _ = self.chain.spheres(q)
        d = sphere_clearance(self.world, c, self.chain.sphere_radius, np.array([fraction]))[0]
        chain = self.chain if held else self.free_chain
        if not held:
            d = np.delete(d, self.held)
            c = c[:, : len(self.free_chain.sphere_names)]
        if d.min() < 0:
            return False
        return bool(min_self_gap(chain, c)[0].min() >= 0)

    def grasp_ik(self, planar, seed: int = 0, q_seed=None):
        """IK for grasping the object at table pose (x, y, theta), the hand clear of the table."""
        return solve_ik(
            self.chain,
            self.grasp_pose(planar),
            seed_q=q_seed,
            restarts=8,
            rng=seed,
            candidates=2,
            accept=lambda q: self.clear(q, 0.0),
        )

    def grasp_branches(self, planar, count: int = 6) -> list[np.ndarray]:
        """Distinct collision-free grasp configurations for the object at table pose (x, y, theta)
        (:func:`~pregrasp.robot.ik.ik_branches`: 16 random IK starts per wanted branch, solutions
        closer than 0.3 rad in every joint merged, the hand clear of the table: the ``count``
        farthest from the joint limits), with the IK from the placement's configuration (goal_q)
        among them where it converges clear; the goal's branch first: nearest goal_q in joint
        space, so that a seed's transport need not cross the shoulder or the elbow to reach it.
        Remembered per pose (this task's own table)."""
        key = (tuple(np.round(planar, 6)), count)
        if key not in self._branches:
            rng = zlib.crc32(self.scene.name.encode())
            T = self.grasp_pose(planar)
            found = ik_branches(
                self.chain, T, count, starts=16 * count, rng=rng, accept=partial(self.clear, fraction=0.0)
            )
            near = self.ik_toward_goal(T)
            if near:
                found = near + [q for q in found if np.abs(q - near[0]).max() > 0.3][: count - 1]
            self._branches[key] = self.nearest_goal_first(found)
        return self._branches[key]

    def nearest_goal_first(self, qs) -> list[np.ndarray]:
        """Configurations in increasing joint-space distance to the placement's configuration
        (goal_q): the goal's IK branch first."""
        return sorted(qs, key=lambda q: float(np.linalg.norm(q - self.goal_q)))

    def ik_toward_goal(self, T_world_tool: np.ndarray, seeds=()) -> list[np.ndarray]:
        """The tool at ``T_world_tool`` by IK from the placement's configuration (goal_q) and from
        each of ``seeds`` (one local solve each, no restarts): the solutions clear at the grasp
        (the hand clear of the table), nearest goal_q first. On the goal's IK branch where the
        solve from goal_q converges, so that a transport from them need not cross the shoulder or
        the elbow."""
        accept = partial(self.clear, fraction=0.0)
        runs = (
            solve_ik(self.chain, T_world_tool, seed_q=s, restarts=0, accept=accept)
            for s in (self.goal_q, *seeds)
        )
        return self.nearest_goal_first([r.q for r in runs if r.success])

    def rrt_checker(self, lifted: bool = False) -> SphereChecker:
        """The sampling planners' checker for transports, with the held object: its spheres ignore
        the table and its lowest points (its vertices) stay above the table top. At the grasp and
        along the lift (``lifted`` False) they may sink by the contact depth (the object rests on
        the table there); once lifted, never below the top plus the lifted clearance (the exact
        check allows no contact after the lift-off)."""
        if lifted not in self._checkers:
            sup = self.supports[0]
            world = self.world.with_windows(()).ignoring(self.held, ("table",))
            z = sup.top + self.facts.lifted_clearance if lifted else sup.top - sup.depth
            self._checkers[lifted] = SphereChecker(self.chain, world, PlaneRule(sup.points, z))
        return self._checkers[lifted]

    def lift(self, q_start: np.ndarray) -> np.ndarray | None:
        """The object lifted straight up from q_start: a Cartesian line of the tool, the highest of
        the facts' lifts that is clear in the sampling planners' checker; None if none is."""
        checker = self.rrt_checker()
        for h in self.facts.lifts:
            T = self.chain.tool_pose(q_start)[0]
            T[2, 3] += h
            line = cartesian_path(self.chain, q_start, T)
            if line.success and checker.path_valid(line.q):
                return line.q
        return None

    def liftable(self, q: np.ndarray) -> bool:
        """Whether the object grasped at q can be lifted straight up by the smallest lift, clear in
        the sampling planners' model."""
        checker = self.rrt_checker()
        T = self.chain.tool_pose(q)[0]
        T[2, 3] += self.facts.lifts[-1]
        line = cartesian_path(self.chain, q, T)
        return line.success and checker.path_valid(line.q)

    def _approach_line(self, q_grasp: np.ndarray, length: float):
        """The tool's straight line back out of the grasp at q_grasp along its approach axis, this
        long (a MotionResult: reversed, the grasp approach)."""
        T_pre = self.free_chain.tool_pose(q_grasp)[0]
        T_pre[:3, 3] -= length * T_pre[:3, 2]
        return cartesian_path(self.free_chain, q_grasp, T_pre)

    def approachable(self, q: np.ndarray) -> bool:
        """Whether the hand can come onto the object at grasp configuration q along its approach
        axis from the shortest of the facts' approach lengths (the IK line :meth:`grasp_segment`
        needs; its exact check comes with the plan)."""
        return self._approach_line(q, self.facts.grasp_approach[-1]).success

    def check(self, seg: Segment):
        """The exact check of one segment (its validation is stored on it): a held segment with the
        hand closed on the object, a segment of the hand (its closing or opening) with the arm
        where it then is, every other with the hand open."""
        if self.hand is not None and seg.group == self.hand.name:
            return check_segment(self.hand_checker(seg.info["arm_q"]), seg, self.T_g, ())
        checker = self.held_checker if seg.object_mode == "held" else self.checker
        return check_segment(checker, seg, self.T_g, self.free_chain.fingers)

    def hand_checker(self, arm_q) -> MotionChecker:
        """The exact checker of the hand's fingers moving, the arm at ``arm_q`` (the rest of the
        robot where the scene holds it); kept for the last HAND_CHECKERS arm configurations."""
        arm_q = np.asarray(arm_q, float)

        def build():
            chain = self.scene.robot.hand_chain(self.scene.arm, arm_q).placed(self.scene.T_world_robot)
            q = {**self.scene.q_other, **dict(zip(self.free_chain.joint_names, arm_q, strict=True))}
            return MotionChecker(self.scene.robot, chain, self.scene.static_shapes(), self.scene.obj.parts, q)

        # a plan's two (its close, its open): the oldest go
        return remember(self._hand_checkers, arm_q.round(9).tobytes(), build, HAND_CHECKERS)

    def hand_group(self) -> dict:
        """The hand's group, {name: (chain, open configuration)}, where its fingers move."""
        if self.hand is None:
            return {}
        return {self.hand.name: (self.scene.robot.hand_chain(self.scene.arm), self.hand.open)}

    def hand_expected(self, group: str, seg: Segment):
        """Where ``group`` is while another group's segment ``seg`` runs, where that is not where
        it started (else None): the hand closed on the object through a held segment, else open;
        the planning arm, while its hand moves, where the hand closes or opens."""
        if self.hand is None:
            return None
        if group == self.hand.name:
            return self.closure.q if seg.object_mode == "held" else self.hand.open
        if group == "" and seg.group == self.hand.name:
            return np.asarray(seg.info["arm_q"], float)
        return None

    def with_hand(self, segments: list[Segment]) -> list[Segment]:
        """The plan's segments with the hand's: its closing onto the object before the first held
        segment (the arm where that one starts, the object where the segment before left it), its
        opening after the last held one where a segment that leaves the object follows; each
        allows the contacts of the segment beside it (the object on its support) and the fingers
        on the object (the designed contact: they touch it when closed)."""
        if self.hand is None:
            return segments
        held = [i for i, s in enumerate(segments) if s.object_mode == "held"]
        if not held:
            return segments
        first, last = held[0], held[-1]
        out = list(segments)
        if last + 1 < len(out):  # the opening, then the release
            nxt = out[last + 1]
            out.insert(
                last + 1, self._hand_segment("open", out[last].q[-1], nxt.object_poses[0], nxt.allowed)
            )
        prev = out[first - 1]
        out.insert(first, self._hand_segment("close", out[first].q[0], prev.object_poses[-1], prev.allowed))
        return out

    def _grip(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The closed hand's grip: each finger's most normal force (N; its strength times its share,
        the squeeze balanced: :func:`~pregrasp.robot.hand.grip_weights`), the shares, and the
        object's centre of mass in the tool frame. Remembered per grasp."""
        if self._grip_cache is not None:
            return self._grip_cache
        obj = self.scene.obj
        vols = np.array([p.shape.volume for p in obj.parts])
        centre = np.array([p.T_object_part[:3, 3] for p in obj.parts]).T @ vols / vols.sum()
        com = self.T_g[:3, :3] @ centre + self.T_g[:3, 3]
        shares = grip_weights(self.closure.contacts, len(self.hand.fingers))
        strength = finger_forces(self.scene.robot, self.scene.arm, self.closure)
        self._grip_cache = (strength * shares, shares, com)
        return self._grip_cache

    def _holds_resting(self, mu: float) -> bool:
        """Whether the closed hand holds the object's weight alone with friction ``mu`` as the
        object rests on its support, where every transport starts (its z axis up: flat on the
        table, (14)). One small linear program, remembered by mu."""
        key = ("resting", mu)
        if key not in self._grip_memo:
            tip, _, com = self._grip()
            w = self.T_g[:3, :3] @ (self.scene.obj.mass * np.array([0.0, 0.0, -GRAVITY]))
            self._grip_memo[key] = holds(self.closure.contacts, mu, tip, com, w[None])
        return self._grip_memo[key]

    def _held_loads(self, S, com: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """What the fingers must balance at every sample of a held segment's timed motion ``S``, in
        the tool frame: the object's weight m g, and its inertia -m a (its centre of mass's
        acceleration a by finite differences: the peaks matter), each (N, 3)."""
        T = self.free_chain.tool_pose(S.q)  # (N, 4, 4)
        c = T[:, :3, :3] @ com + T[:, :3, 3]
        dt = float(S.t[1] - S.t[0]) if len(S.t) > 1 else 1.0
        a = np.zeros_like(c)
        if len(c) > 2:
            a[1:-1] = (c[2:] - 2 * c[1:-1] + c[:-2]) / dt**2
        m, R = self.scene.obj.mass, T[:, :3, :3]
        weight = np.einsum("nji,j->ni", R, m * np.array([0.0, 0.0, -GRAVITY]))
        return weight, np.einsum("nji,nj->ni", R, -m * a)

    def grip_slowdown(self, seg: Segment, S) -> float:
        """The least uniform slow-down k >= 1 of a held segment's timed motion ``S`` with which the
        closed hand holds the object by friction, within the timing's ``grip_margin`` of the scene's
        ``mu_finger``: slowed by k, every acceleration of the motion scales by 1 / k^2 (velocities by
        1 / k), so the loads are m (g - a / k^2) at the same path points, and the least k is one
        linear program on them (:func:`~pregrasp.robot.hand.load_scale`; SLOWDOWN_TOLERANCE
        above it), without timing the path again. 1 where it holds as timed, where the segment
        holds no object, where no hand closes, and where slowing cannot help: where the weight
        alone needs more friction than that at rest at any sample, or as the object rests on its
        support before the transport (the grasp, not the speed, is what fails: HERB's book, which
        would slip before its insertion), or where it would take more than MAX_STRETCH."""
        if self.closure is None or seg.object_mode != "held" or len(S.q) < 3:
            return 1.0
        mu = self.timing.grip_margin * self.scene.obj.mu_finger
        if not self._holds_resting(mu):  # the grasp, not the speed, fails
            return 1.0
        # a grasp's insertion is the same path, timed the same, in every plan: asked once
        digest = hashlib.blake2b(np.ascontiguousarray(S.q).tobytes(), digest_size=16).digest()
        key = ("scale", digest, float(S.t[1] - S.t[0]), mu)
        if key not in self._grip_memo:
            if len(self._grip_memo) >= GRIP_MEMO:  # a bound: each plan's transport is its own path
                self._grip_memo.clear()
            tip, _, com = self._grip()
            weight, inertia = self._held_loads(S, com)
            self._grip_memo[key] = load_scale(self.closure.contacts, mu, tip, com, weight, inertia)
        lam = self._grip_memo[key]
        if lam >= 1.0 or lam * MAX_STRETCH**2 <= 1.0:  # held as timed, or not by slowing
            return 1.0
        return float(np.sqrt(1.0 / lam)) * (1.0 + SLOWDOWN_TOLERANCE)

    def grasp_quality(self, segments: list[Segment]) -> dict | None:
        """The closed hand and what its grasp needs (:func:`~pregrasp.robot.hand.friction_needed`):
        the friction coefficient with which its contacts hold the object against its weight at the
        transport's first waypoint ("at rest"), and against its weight and inertia through every
        held segment's timed motion (its centre of mass's accelerations by finite differences at
        every sample: the peaks matter; only the loads' convex hull is solved for), beside the
        scene's ``mu_finger``; and the held segments' slow-down for the grip
        (:meth:`grip_slowdown`). None without a hand."""
        if self.closure is None:
            return None
        obj = self.scene.obj
        tip, shares, com = self._grip()
        loads, rest, slowed = [], None, {}
        for seg in segments:
            if seg.object_mode != "held" or seg.samples is None:
                continue
            weight, inertia = self._held_loads(seg.samples, com)
            if rest is None:
                rest = weight[0]
            loads.append(weight + inertia)
            if seg.samples.slowdown > 1.0:
                slowed[seg.label] = round(float(seg.samples.slowdown), 4)
        if rest is None:
            return None
        still = friction_needed(self.closure.contacts, tip, com, rest[None])
        hint = still if np.isfinite(still) else None  # the moving need is near it: a few programs
        moving = friction_needed(self.closure.contacts, tip, com, np.concatenate(loads), hint=hint)
        finite = np.isfinite(moving)
        return {
            **self.closure.to_dict(),
            "hand": self.hand.name,
            "finger_force_N": np.round(tip, 3).tolist(),  # each finger's most, the squeeze balanced
            "grip_shares": np.round(shares, 4).tolist(),
            "friction_needed_at_rest": still if np.isfinite(still) else None,
            "friction_needed": moving if finite else None,
            "mu_finger": obj.mu_finger,
            "holds": bool(finite and moving <= obj.mu_finger),
            "slowed_for_grip": slowed,
        }

    def _hand_segment(self, label: str, arm_q, T_world_object, allowed) -> Segment:
        """The hand closing (``label`` "close": open to :attr:`closure`) or opening ("open"), the
        arm at ``arm_q`` and the object at rest at T_world_object; straight in joint space."""
        a, b = (self.hand.open, self.closure.q) if label == "close" else (self.closure.q, self.hand.open)
        n = max(2, int(np.ceil(np.abs(b - a).max() / HAND_STEP)) + 1)
        q = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
        fingers = tuple(self.scene.robot.joints[j].child for j in self.hand.joints)
        touch = AllowedContact(fingers, "object", self.facts.contact_depth)
        return Segment(
            label,
            q,
            "static",
            np.asarray(T_world_object, float)[None],
            (*allowed, touch),
            group=self.hand.name,
            info={"arm_q": np.asarray(arm_q, float).tolist()},
        )

    def check_group(self, seg: Segment):
        """The exact check of a segment of any group the task's plans move (:meth:`groups`)."""
        return self.check(seg)

    def grasp_segment(self, q_grasp: np.ndarray, planar) -> tuple[Segment | None, str, dict]:
        """The grasp approach onto the object lying at ``planar``: along the tool's approach axis,
        ending exactly at q_grasp, from the longest of the facts' approach lengths the arm can do
        and whose motion the exact check passes (a longer one may start where a link touches
        another: ur5e_book_01's forearm against its gripper). (segment, "", {}) or (None, reason,
        failure): the shortest length's."""
        T_obj = self.scene.T_world_object(planar)
        why = None
        for length in self.facts.grasp_approach:
            back = self._approach_line(q_grasp, length)
            if not back.success:
                why = (f"grasp approach ({length * 100:g} cm): {back.reason}", {"segment": "grasp"})
                continue
            grasp = Segment("grasp", back.q[::-1], "static", T_obj[None], (self.on_table,))
            rep = self.check(grasp)
            if rep.ok:
                return grasp, "", {}
            why = (
                f"grasp approach ({length * 100:g} cm): {rep.reason}",
                {"segment": "grasp", **rep.violation.to_dict()},
            )
        return None, *why

    def approach_segment(self, q_to: np.ndarray, planar, seed: int = 0) -> tuple[Segment | None, str]:
        """The free move from the robot's start to ``q_to``, the object lying at ``planar``: in the
        sphere model (CHOMP, then an RRTConnect seed), then checked exactly."""
        T_obj = self.scene.T_world_object(planar)
        world = self.scene.arm_world(self.free_chain).with_shapes(
            self.scene.obj.shapes(T_obj), self.scene.robot, self.free_chain
        )
        move = free_motion(self.free_chain, world, self.scene.start_q, q_to, seed=seed)
        if not move.success:
            return None, f"approach: {move.reason}"
        seg = Segment(
            "approach", move.q, "static", T_obj[None], (self.on_table,), info={"planner": move.planner}
        )
        rep = self.check(seg)
        if not rep.ok:
            return None, f"approach: {rep.reason}"
        return seg, ""


__all__ = ["Realisation", "StageError", "Task"]
