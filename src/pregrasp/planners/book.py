"""The three pregrasp planners of the paper (Sec. III, VI-A) behind one interface.

- ``reconfiguration`` (Reconfiguration CHOMP): the free start lies on the table-plane constraint
  (13)-(15) and pays the start cost alpha * u_R* (12); transport and reconfiguration are optimized
  jointly (5).
- ``pregrasp`` (Pre-Grasp CHOMP): o_tau is fixed first as the cheapest graspable pose,
  argmin u_R* over S; IK gives the start; CHOMP optimizes the transport with that fixed start.
- ``startset`` (Start-Set CHOMP): the start constraint without a start cost (u_R* = 0): the best
  transport from anywhere on the table, whatever it costs to push the object there.

A plan is the whole motion, as labelled segments (see :mod:`.segments`): the approach from the
robot's start, the push to o_tau (exactly: its path ends at o_tau), every transfer where the hand
changes sides, the grasp approach, the transport, the insertion into the slot and the release.
``status: success`` means every segment passed the exact whole-robot checker (:mod:`.validate`:
URDF primitives and scene boxes, coal, 1 cm motion resolution), the segments join without a jump,
and the push ends where the grasp begins (within 5 mm and 1 degree). Otherwise the result names the
stage, the first failing segment, its waypoint and the pair.

Total cost = transport cost (CHOMP smoothness + obstacle terms, unweighted by alpha) +
alpha * u_R*(o_tau), u_R* the push distance in metres (of the push path actually planned).
"""

from __future__ import annotations

import time
import zlib
from dataclasses import dataclass, field

import numpy as np

from ..chomp import (
    Chomp,
    ChompOptions,
    PlanarFieldStartCost,
    TablePlaneConstraint,
    TransportProblem,
    straight_line,
)
from ..chomp.costs import min_self_gap
from ..chomp.optimizer import SupportContact, sphere_clearance
from ..chomp.start_costs import planar_object_pose
from ..errors import PregraspInputError
from ..geometry import inverse, rotation_log
from ..push.field import PushPath
from ..push.planner import ArmFollow, PushPlanner
from ..robot.ik import solve_ik
from ..scene.arm_world import SupportWindow
from ..scene.scene import Scene, load_scene
from .motion import cartesian_path
from .segments import Segment, check_segment, continuity_error, stitch_times
from .segments import time_parametrize as time_parametrize
from .validate import AllowedContact, MotionChecker, ValidationReport

# Time fraction of the transport over which the book rests on (or rises from) the table: its
# spheres ignore the table there, its lowest points stay at most CONTACT_DEPTH inside it. The same
# window in the optimizer and in the exact checker.
LIFTOFF = 0.05
CONTACT_DEPTH = 0.002  # m
HELD_SPHERE_TOLERANCE = 0.015  # m: the held book's spheres protrude at most this (48 spheres)
GRASP_APPROACH = 0.10  # m: the hand slides onto the spine along its approach axis from this far back
RELEASE = 0.10  # m: and leaves the placed book the same way
PUSH_END_TOLERANCE = (0.005, np.radians(1.0))  # m, rad: the push must end at the grasp's pose

ALGORITHMS = ("reconfiguration", "pregrasp", "startset")
STAGES = ("input", "push_lattice", "grasp", "placement", "transport", "validation", "arm_follow", "done")


@dataclass
class PlanResult:
    """A whole plan, or the stage that failed and why. Poses: table frame unless named T_world_*."""

    status: str  # "success" or "failed"
    stage: str  # the stage that failed ("done" on success), one of STAGES
    reason: str
    scene: str
    algorithm: str
    alpha: float
    seed: int
    joint_names: tuple[str, ...] = ()
    transport: np.ndarray | None = None  # (N, D)
    transport_times: np.ndarray | None = None  # (N,) s, strictly increasing
    object_pose: np.ndarray | None = None  # o_tau as (x, y, theta)
    T_world_tool_grasp: np.ndarray | None = None
    push_path: PushPath | None = None
    push_arm: np.ndarray | None = None  # (M, D)
    push_arm_times: np.ndarray | None = None
    costs: dict = field(default_factory=dict)
    validation: ValidationReport | None = None  # the transport's exact check
    chomp_status: str = ""
    iterations: int = 0
    timings: dict = field(default_factory=dict)
    segments: list = field(default_factory=list)  # the whole motion (Segment), on success
    failure: dict = field(default_factory=dict)  # the first failing segment, waypoint and pair
    seed_digest: str = ""  # identifies the seed trajectory (restarts must differ)

    @property
    def success(self) -> bool:
        return self.status == "success"


class BookTask:
    """Everything a book plan needs, built once per scene: chains, world, cost field, goal."""

    def __init__(self, scene: Scene, goal_seed: int = 0):
        t0 = time.perf_counter()
        if scene.obj.kind != "book" or scene.shelf is None:
            raise PregraspInputError(
                scene.source,
                "object.type",
                f"is {scene.obj.kind!r}",
                "a book scene with a bookshelf for the book planners",
            )
        self.scene = scene
        self.T_g = scene.obj.T_tool_object
        base = scene.chain()
        # the held book as spheres attached to the tool frame, containing the whole book (the rule
        # of pregrasp.robot.spheres), for the transport's obstacle and self-collision costs
        c_obj, r_obj = scene.obj.sphere_cover(HELD_SPHERE_TOLERANCE)
        P_tool = c_obj @ self.T_g[:3, :3].T + self.T_g[:3, 3]
        self.chain = base.with_attached_spheres(
            base.tool_frame, P_tool, r_obj, [f"book_{i}" for i in range(len(r_obj))]
        )
        self.held = np.arange(len(base.sphere_names), len(self.chain.sphere_names))
        self.grasp_spheres = np.array(
            [i for i, lk in enumerate(base.sphere_links) if lk in base.fingers], np.int64
        )
        self.free_chain = base
        self.placement_support = self._placement_support()
        self.windows = (SupportWindow(self.held, 0.0, LIFTOFF, ("table",), CONTACT_DEPTH),)
        self.world = scene.arm_world(self.chain).with_windows(self.windows)
        pts_tool = scene.obj.extreme_points() @ self.T_g[:3, :3].T + self.T_g[:3, 3]
        self.supports = [SupportContact(pts_tool, scene.table.height, 0.0, LIFTOFF, CONTACT_DEPTH)]
        self.constraint = TablePlaneConstraint(scene.table.T_world_table, self.T_g)
        self.push = PushPlanner(scene)
        t1 = time.perf_counter()
        self.field, status, reason = self.push.cost_field()
        self.field_time = time.perf_counter() - t1
        self.lattice_time = t1 - t0
        if status != "success":
            raise _StageError("push_lattice", reason)
        self.graspable = self._graspable_mask()
        # S of (5): the start cost counts only stable, reachable *and graspable* poses; elsewhere its
        # extension pulls the start back toward them (the full field still gives the push paths)
        self.start_field = self.field.restricted(self.graspable)
        self.checker = MotionChecker(scene.robot, base, scene.static_boxes(), scene.obj.parts)
        self.transport_contacts = (AllowedContact(("object",), "table", CONTACT_DEPTH, 0.0, LIFTOFF),)
        # the goal: the pre-place configuration, then the insertion and the release (the same for
        # every seed)
        self.goal_q, self.placement = self._placement(goal_seed)
        self._pregrasp = None
        self._branches: dict = {}
        self._starts: dict = {}
        self._push_arm = None

    def _graspable_mask(self) -> np.ndarray:
        """Lattice poses whose spine overhangs a table edge by 6-10 cm (the fingers can close on
        it) and whose grasp passes the wrist-reach test, (nx, ny, K)."""
        from ..push.lattice import WristReach

        L = self.push.lattice
        n = np.arange(L.n_nodes)
        poses = L.node_pose(n)
        half_w = 0.5 * self.scene.obj.footprint[1]
        normal = np.stack([np.sin(poses[:, 2]), -np.cos(poses[:, 2])], 1)
        ok = self.scene.table.contains_xy(poses[:, :2] + (half_w - 0.10) * normal)
        ok &= ~self.scene.table.contains_xy(poses[:, :2] + (half_w - 0.06) * normal)
        reach = WristReach.of(self.chain)
        if reach is not None and ok.any():
            idx = np.flatnonzero(ok)
            T = self.scene.T_world_object_batch(poses[idx]) @ inverse(self.T_g)
            ok[idx] = reach.reachable(T)
        return ok.reshape(L.nx, L.ny, L.K)

    def _placement_support(self) -> str:
        """The static box the book rests on in its goal pose: the one whose top face is level with
        the book's lowest point there (within 5 mm) and lies under the book's centre."""
        T = self.scene.goal.T_world_object
        pts = self.scene.obj.extreme_points() @ T[:3, :3].T + T[:3, 3]
        low, centre = pts[:, 2].min(), pts.mean(axis=0)
        for b in self.scene.static_boxes():
            loc = inverse(b.T_world_box) @ np.append(centre, 1.0)
            if abs(self.scene.support_top(b.name) - low) < 0.005 and np.all(
                np.abs(loc[:2]) <= b.size[:2] / 2
            ):
                return b.name
        raise _StageError(
            "grasp", "no box supports the book in its goal pose (its lowest point rests on none)"
        )

    def clear(self, q: np.ndarray, fraction: float, held: bool = True) -> bool:
        """Whether configuration q is clear in the optimizer's model at time fraction ``fraction``
        of the transport (support windows honoured); without ``held``, the book is ignored."""
        c, _ = self.chain.spheres(q)
        d = sphere_clearance(self.world, c, self.chain.sphere_radius, np.array([fraction]))[0]
        chain = self.chain if held else self.free_chain
        if not held:
            d = np.delete(d, self.held)
            c = c[:, : len(self.free_chain.sphere_names)]
        if d.min() < 0:
            return False
        return bool(min_self_gap(chain, c)[0].min() >= 0)

    def _placement(self, seed: int):
        """The transport's goal (the pre-place configuration: the book aligned with the slot in
        front of it) and the placement segments after it: the straight insertion with the book held,
        the straight release with the book left in the slot, both checked exactly. Tries up to
        eight pre-place IK solutions; raises _StageError("placement") when none works."""
        shelf = self.scene.shelf
        T_place = shelf.T_world_slot @ inverse(self.T_g)
        T_pre = shelf.T_world_preplace() @ inverse(self.T_g)
        rng = np.random.default_rng(seed)
        last = "no collision-free IK for the pre-place pose"
        tried = []
        for _attempt in range(8):
            r = solve_ik(
                self.chain,
                T_pre,
                restarts=20,
                rng=int(rng.integers(1 << 31)),
                candidates=2,
                accept=lambda q: self.clear(q, 1.0) and not any(np.abs(q - t).max() < 0.3 for t in tried),
            )
            if not r.success:
                continue
            tried.append(r.q)
            ins = cartesian_path(self.chain, r.q, T_place)
            if not ins.success:
                last = f"the insertion from the pre-place pose: {ins.reason}"
                continue
            T_out = T_place.copy()
            T_out[:3, 3] -= RELEASE * T_place[:3, 2]
            rel = cartesian_path(self.free_chain, ins.q[-1], T_out)
            if not rel.success:
                last = f"the release from the slot: {rel.reason}"
                continue
            segs = [
                Segment(
                    "insert",
                    ins.q,
                    "held",
                    None,
                    (AllowedContact(("object",), self.placement_support, CONTACT_DEPTH, 0.8, 1.0),),
                ),
                Segment(
                    "release",
                    rel.q,
                    "static",
                    shelf.T_world_slot[None],
                    (AllowedContact(("object",), self.placement_support, CONTACT_DEPTH),),
                ),
            ]
            bad = next(
                (
                    sg
                    for sg in segs
                    if not check_segment(self.checker, sg, self.T_g, self.free_chain.fingers).ok
                ),
                None,
            )
            if bad is not None:
                last = f"the {bad.label} segment: {bad.validation.reason}"
                continue
            return r.q, segs
        raise _StageError("placement", f"no placement works: {last}")

    def grasp_ik(self, planar, seed: int = 0, q_seed=None):
        """IK for grasping the book at table pose (x, y, theta), hand clear of the table."""
        T = self.scene.T_world_object(planar) @ inverse(self.T_g)
        return solve_ik(
            self.chain,
            T,
            seed_q=q_seed,
            restarts=8,
            rng=seed,
            candidates=2,
            accept=lambda q: self.clear(q, 0.0),
        )

    def grasp_branches(self, planar, count: int = 6) -> list[np.ndarray]:
        """Distinct collision-free grasp configurations for the book at table pose (x, y, theta):
        IK from different random starts, solutions closer than 0.3 rad in every joint merged.
        Cached per pose."""
        key = tuple(np.round(planar, 6))
        if key not in self._branches:
            T = self.scene.T_world_object(planar) @ inverse(self.T_g)
            found: list[np.ndarray] = []
            for k in range(4 * count):
                r = solve_ik(self.chain, T, restarts=3, rng=7919 * k + 1, accept=lambda q: self.clear(q, 0.0))
                if r.success and all(np.abs(r.q - f).max() > 0.3 for f in found):
                    found.append(r.q)
                    if len(found) >= count:
                        break
            self._branches[key] = found
        return self._branches[key]

    def push_arm(self):
        """The pushing arm's planning context (built on first use)."""
        if self._push_arm is None:
            from .push_arm import PushArmContext

            self._push_arm = PushArmContext(self)
        return self._push_arm

    def start(self, seed: int) -> np.ndarray | None:
        """A start configuration sampled uniformly on the constraint surface: an object pose
        uniform over the table top (x, y, theta), reached by IK (poses without IK are redrawn).
        Seed k always gives the same start (its own random stream, per scene)."""
        if seed in self._starts:
            return self._starts[seed]
        rng = np.random.default_rng([zlib.crc32(self.scene.name.encode()), seed])
        half = self.scene.table.size / 2
        q = None
        for _ in range(200):
            p = (rng.uniform(-half[0], half[0]), rng.uniform(-half[1], half[1]), rng.uniform(-np.pi, np.pi))
            T = self.scene.T_world_object(p) @ inverse(self.T_g)
            r = solve_ik(self.chain, T, restarts=3, rng=int(rng.integers(1 << 31)), max_iters=80)
            if r.success:
                q = r.q
                break
        self._starts[seed] = q
        return q

    def pregrasp_pose(self):
        """argmin u_R* over graspable poses (S of (5)): graspable lattice poses (see
        :meth:`_graspable_mask`) in increasing u_R*, the first with a collision-free grasp IK. Cached."""
        if self._pregrasp is None:
            L = self.push.lattice
            d = np.where(self.graspable, self.field.dist, np.inf).reshape(-1)
            order = np.argsort(d)
            order = order[np.isfinite(d[order])]
            self._pregrasp = (None, None)
            for n in order[:150]:
                pose = L.node_pose(n)
                r = self.grasp_ik(pose, seed=int(n) % 1000)
                if r.success:
                    self._pregrasp = (pose, r.q)
                    break
        return self._pregrasp


class _StageError(Exception):
    def __init__(self, stage: str, reason: str):
        super().__init__(reason)
        self.stage = stage
        self.reason = reason


_TASKS: dict = {}


def book_task(scene: Scene | str) -> BookTask:
    """The (cached) task of a scene."""
    s = load_scene(scene) if not isinstance(scene, Scene) else scene
    key = str(s.source)
    if key not in _TASKS:
        _TASKS[key] = BookTask(s)
    return _TASKS[key]


def chomp_options(alpha: float, iterations: int = 150) -> ChompOptions:
    """The book task's CHOMP settings (tuned on book_01; see the README): obstacle weight 30,
    margin 10 cm, speed floor s0 = 1 (static parts of the arm count as much as moving ones, so a
    grasp cannot hide a finger in the table at the slow start), lift-off over the first 3 %."""
    return ChompOptions(
        iterations=iterations,
        start_cost_weight=alpha,
        obstacle_weight=30.0,
        obstacle_eps=0.1,
        s0=1.0,
        liftoff_fraction=LIFTOFF,
    )


def optimize(task: BookTask, algorithm: str, alpha: float, xi0: np.ndarray, iterations: int = 150):
    """One CHOMP run of an algorithm from a seed trajectory; returns the ChompResult."""
    opts = chomp_options(alpha, iterations)
    common = dict(held=task.held, grasp_spheres=task.grasp_spheres, supports=task.supports)
    if algorithm == "reconfiguration":
        sc = PlanarFieldStartCost(task.start_field.with_curvature, task.scene.table.T_world_table, task.T_g)
        prob = TransportProblem(task.chain, task.world, task.goal_q, True, [task.constraint], sc, **common)
    elif algorithm == "startset":
        prob = TransportProblem(task.chain, task.world, task.goal_q, True, [task.constraint], None, **common)
    elif algorithm == "pregrasp":
        prob = TransportProblem(task.chain, task.world, task.goal_q, False, [], None, **common)
    else:
        raise PregraspInputError(None, "algorithm", f"is {algorithm!r}", "one of " + ", ".join(ALGORITHMS))
    return Chomp(prob, len(xi0), opts).optimize(xi0)


def object_pose_of(task, q: np.ndarray) -> np.ndarray:
    """o_tau = proj(FK(q) T_g): the held object's table-frame pose at configuration q."""
    return planar_object_pose(task.chain, q, task.T_g, task.scene.table.T_world_table)


def push_to(task: BookTask, pose, follow=None):
    """The push from the book's start pose to exactly ``pose`` (a PushResult)."""
    return task.push.plan(np.asarray(pose, float), follow=follow)


def reconfiguration_cost(task: BookTask, pose) -> float:
    """u_R* (m): the length of the push path that ends exactly at ``pose``; inf if there is none."""
    r = push_to(task, pose)
    return r.path.cost if r.success else np.inf


def seed_trajectory(task: BookTask, algorithm: str, seed: int, start: str, n_waypoints: int):
    """The seed of one run: (xi0 (N, D) or None, reason). Restarts differ: Reconfiguration and
    Start-Set CHOMP start from the seed's own sampled start; Pre-Grasp CHOMP (and the "optimum"
    start) from the seed's grasp IK branch at the pregrasp pose, and once the branches are used up,
    from that branch's straight line bent by a smooth random perturbation (the paper's restarts)."""
    if algorithm == "pregrasp" or start == "optimum":
        pose, q0 = task.pregrasp_pose()
        if q0 is None:
            return None, "no graspable pose is reachable by pushing (u_R* finite, IK, clear)"
        branches = task.grasp_branches(pose) or [q0]
        q0 = branches[seed % len(branches)]
        xi0 = straight_line(q0, task.goal_q, n_waypoints)
        if seed >= len(branches):
            rng = np.random.default_rng([zlib.crc32(task.scene.name.encode()), seed])
            s = np.linspace(0.0, 1.0, n_waypoints)[:, None]
            bump = np.sin(np.pi * s) * rng.normal(0.0, 0.4, task.chain.dof)  # zero at both ends
            xi0 = np.clip(xi0 + bump, task.chain.lower, task.chain.upper)
        return xi0, ""
    q0 = task.start(seed)
    if q0 is None:
        return None, "could not sample a start configuration on the constraint surface"
    return straight_line(q0, task.goal_q, n_waypoints), ""


def plan(
    scene,
    algorithm: str = "reconfiguration",
    alpha: float = 1.0,
    seed: int = 0,
    start: str = "sampled",
    iterations: int = 300,
    follow_arm: bool = True,
    n_waypoints: int = 101,
) -> PlanResult:
    """Plan the book task with one algorithm. ``start`` chooses the seed trajectory's first
    configuration: "sampled" (on the constraint surface, from ``seed``) or "optimum" (the grasp at
    argmin u_R*, the reconfiguration-informed seed). With ``follow_arm`` False only the transport
    and the push path are planned and checked: the status is then "candidate", never "success".
    Never raises for a planning failure."""
    t0 = time.perf_counter()
    name = getattr(scene, "name", str(scene))
    res = PlanResult("failed", "input", "", name, algorithm, float(alpha), int(seed))
    if algorithm not in ALGORITHMS:
        res.reason = f"unknown algorithm {algorithm!r}; expected one of {', '.join(ALGORITHMS)}"
        return res
    if not (np.isfinite(alpha) and alpha >= 0):
        res.reason = f"alpha must be a finite number >= 0, got {alpha}"
        return res
    try:
        task = book_task(scene)
    except _StageError as e:
        res.stage, res.reason = e.stage, e.reason
        return res
    res.scene = task.scene.name
    res.joint_names = task.chain.joint_names
    res.timings["lattice_s"] = task.lattice_time
    res.timings["cost_field_s"] = task.field_time
    # -- seed trajectory -----------------------------------------------------------------------
    t1 = time.perf_counter()
    xi0, why = seed_trajectory(task, algorithm, seed, start, n_waypoints)
    res.timings["seed_s"] = time.perf_counter() - t1
    if xi0 is None:
        res.stage, res.reason = "grasp", why
        return res
    res.seed_digest = f"{zlib.crc32(np.round(xi0, 9).tobytes()):08x}"
    # -- optimization --------------------------------------------------------------------------
    t2 = time.perf_counter()
    r = optimize(task, algorithm, alpha, xi0, iterations)
    res.timings["optimize_s"] = time.perf_counter() - t2
    res.chomp_status, res.iterations = r.status, r.iterations
    res.transport = r.xi
    res.transport_times = time_parametrize(r.xi, task.chain.velocity)
    if not r.success:
        res.stage, res.reason = "transport", f"CHOMP {r.status}: {r.reason}"
        if r.penetration is not None:
            res.failure = {"segment": "transport", **r.penetration.__dict__}
        return res
    return finish(task, res, r.xi, r.costs, alpha, follow_arm, t0)


def _fail(res: PlanResult, stage: str, reason: str, t0: float, **failure) -> PlanResult:
    res.status, res.stage, res.reason = "failed", stage, reason
    res.failure = failure
    res.timings["total_s"] = time.perf_counter() - t0
    return res


def finish(
    task: BookTask,
    res: PlanResult,
    xi: np.ndarray,
    chomp_costs: dict,
    alpha: float,
    follow_arm: bool,
    t0: float,
) -> PlanResult:
    """Verification and the rest of the motion for an optimized transport ``xi`` whose CHOMP term
    breakdown is ``chomp_costs``: the transport's exact check, the push to exactly o_tau, and with
    ``follow_arm`` every other segment (shared by plan and the benchmark's final check)."""
    pose = object_pose_of(task, xi[0])
    res.object_pose = pose
    res.T_world_tool_grasp = task.chain.tool_pose(xi[0])[0]
    transport_cost = chomp_costs["smoothness"] + chomp_costs["obstacle"] + chomp_costs["self_collision"]
    res.costs = {
        "transport": float(transport_cost),
        "smoothness": float(chomp_costs["smoothness"]),
        "obstacle": float(chomp_costs["obstacle"]),
        "self_collision": float(chomp_costs["self_collision"]),
        "reconfiguration_m": float("inf"),
        "total": float("inf"),
        "constraint_violation": float(chomp_costs["constraint_violation"]),
    }
    t3 = time.perf_counter()
    transport = Segment("transport", xi, "held", None, task.transport_contacts)
    rep = check_segment(task.checker, transport, task.T_g, task.free_chain.fingers)
    res.validation = rep
    res.timings["validate_s"] = time.perf_counter() - t3
    if not rep.ok:
        v = rep.violation or rep.worst
        return _fail(
            res,
            "validation",
            f"transport: {rep.reason}",
            t0,
            segment="transport",
            **({} if v is None else v.to_dict()),
        )
    # the push, to exactly the grasp's object pose
    t4 = time.perf_counter()
    pr = push_to(task, pose)
    res.timings["push_s"] = time.perf_counter() - t4
    if not pr.success:
        return _fail(
            res,
            "push_lattice",
            f"no push reaches o_tau = {np.round(pose, 3).tolist()}: {pr.reason}",
            t0,
            segment="push",
        )
    u = pr.path.cost
    res.costs["reconfiguration_m"] = float(u)
    res.costs["total"] = float(transport_cost + alpha * u)
    res.push_path = pr.path
    if not follow_arm:
        res.status, res.stage, res.reason = (
            "candidate",
            "done",
            "transport and push path checked; arm not planned",
        )
        res.timings["total_s"] = time.perf_counter() - t0
        return res
    # the pushing arm, the grasp approach and the placement
    t5 = time.perf_counter()
    out = assemble(task, pose, xi, transport, res)
    res.timings["arm_follow_s"] = time.perf_counter() - t5
    if out is not None:
        stage, reason, failure = out
        return _fail(res, stage, reason, t0, **failure)
    res.status, res.stage, res.reason = "success", "done", ""
    res.timings["total_s"] = time.perf_counter() - t0
    return res


def assemble(task: BookTask, pose, xi: np.ndarray, transport: Segment, res: PlanResult):
    """Plan and check every segment but the transport (already checked) and join them; fills
    ``res`` (segments, push path, push arm) and returns None, or (stage, reason, failure)."""
    chain, scene = task.free_chain, task.scene
    # the grasp approach: along the tool's approach axis onto the spine, ending exactly at xi[0]
    T_grasp = chain.tool_pose(xi[0])[0]
    T_pre = T_grasp.copy()
    T_pre[:3, 3] -= GRASP_APPROACH * T_grasp[:3, 2]
    back = cartesian_path(chain, xi[0], T_pre)
    if not back.success:
        return "grasp", f"grasp approach: {back.reason}", {"segment": "grasp"}
    T_obj = scene.T_world_object(pose)
    grasp = Segment(
        "grasp", back.q[::-1], "static", T_obj[None], (AllowedContact(("object",), "table", CONTACT_DEPTH),)
    )
    rep = check_segment(task.checker, grasp, task.T_g, chain.fingers)
    if not rep.ok:
        v = rep.violation
        return "grasp", f"grasp approach: {rep.reason}", {"segment": "grasp", **v.to_dict()}
    ctx = task.push_arm()
    from .push_arm import plan_push_arm

    box = {}

    def follow(path: PushPath) -> ArmFollow:
        plan_ = plan_push_arm(ctx, path, scene.start_q, grasp.q[0], rng=res.seed)
        if plan_.success:  # exact checks of every pushing-arm segment
            for seg in plan_.segments:
                rep = check_segment(task.checker, seg, task.T_g, chain.fingers)
                if not rep.ok:
                    a = seg.info.get("path_poses", [len(path.poses) - 1])[0]
                    plan_.status, plan_.reason = "in_collision", f"{seg.label}: {rep.reason}"
                    plan_.failed_pose = int(a)
                    box["failure"] = {
                        "segment": seg.label,
                        **(rep.violation.to_dict() if rep.violation else {}),
                    }
                    break
        box["plan"] = plan_
        if plan_.success:
            return plan_.follow
        return ArmFollow(plan_.status, None, (), max(plan_.failed_pose, 0), -1, plan_.reason)

    pr = push_to(task, pose, follow=follow)
    arm = box.get("plan")
    res.push_path = pr.path
    if not pr.success or arm is None or not arm.success:
        why = pr.reason if arm is None or arm.success else arm.reason
        return "arm_follow", f"pushing arm: {why}", box.get("failure", {"segment": "push"})
    res.push_arm = arm.follow.q
    res.push_arm_times = time_parametrize(arm.follow.q, chain.velocity) if len(arm.follow.q) > 1 else None
    segments = [*arm.segments, grasp, transport, *task.placement]
    jump, at = continuity_error(segments)
    if jump > 1e-6:
        return (
            "validation",
            f"segments {segments[at - 1].label} and {segments[at].label} do not join: a {jump:.3f} rad jump",
            {"segment": segments[at].label},
        )
    # the push ends where the grasp begins: the held object's pose at the grasp (FK) against the
    # pushed object's last pose
    T_held = chain.tool_pose(xi[0])[0] @ task.T_g
    T_end = scene.T_world_object(pr.path.poses[-1])
    dp = float(np.linalg.norm(T_held[:3, 3] - T_end[:3, 3]))
    da = float(np.linalg.norm(rotation_log(T_end[:3, :3].T @ T_held[:3, :3])))
    if dp > PUSH_END_TOLERANCE[0] or da > PUSH_END_TOLERANCE[1]:
        return (
            "validation",
            f"the push ends {dp * 1000:.1f} mm and {np.degrees(da):.2f} deg from the grasp's object pose",
            {"segment": "push"},
        )
    stitch_times(segments, chain.velocity)
    res.segments = segments
    res.transport_times = transport.times.copy()
    return None
