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

import dataclasses
import hashlib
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
from ..chomp.constraints import TableEdgeConstraint
from ..chomp.costs import min_self_gap
from ..chomp.optimizer import SupportContact, sphere_clearance
from ..chomp.start_costs import EdgeSlideWall
from ..errors import PregraspInputError
from ..geometry import inverse, rotation_log
from ..push.field import PushPath, classify_target
from ..push.planner import ArmFollow, PushPlanner
from ..robot.held import grasp_tool_pose, planar_object_pose
from ..robot.ik import ik_branches, solve_ik
from ..scene.arm_world import SupportWindow
from ..scene.scene import Scene, check_scene, load_scene, resolve_scene_path
from .motion import cartesian_path, resample, rrt_connect
from .segments import Segment, check_segment, continuity_error, stitch_times
from .segments import time_parametrize as time_parametrize
from .sphere_check import PlaneRule, SphereChecker
from .validate import AllowedContact, MotionChecker, ValidationReport

# Time fraction of the transport over which the book rests on (or rises from) the table: its
# spheres ignore the table there, its lowest points stay at most CONTACT_DEPTH inside it. The same
# window in the optimizer and in the exact checker.
LIFTOFF = 0.05
LIFTED_CLEARANCE = 0.001  # m: a sampled transport keeps the book this far above the table after the lift
CONTACT_DEPTH = 0.002  # m
HELD_SPHERE_TOLERANCE = 0.015  # m: the held book's spheres protrude at most this (48 spheres)
GRASP_APPROACH = (0.10, 0.08, 0.065)  # m: the hand slides onto the spine along its approach axis from
# this far back (the longest the arm can do; the fingers overlap the spine by about 6 cm)
RELEASE = 0.10  # m: and leaves the placed book the same way
PUSH_END_TOLERANCE = (0.005, np.radians(1.0))  # m, rad: the push must end at the grasp's pose

ALGORITHMS = ("reconfiguration", "pregrasp", "startset")
# how a transport is seeded: the paper's straight line; an OMPL RRTConnect path in the optimizer's
# sphere model (simplified, resampled); or "auto": the straight line, and if CHOMP ends in
# collision in its own model, once more from an RRTConnect seed
SEED_PLANNERS = ("straight", "rrtconnect", "auto")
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
    info: dict = field(default_factory=dict)  # how it was seeded

    @property
    def success(self) -> bool:
        return self.status == "success"


OVERHANG = 0.08  # m: the spine overhangs the table edge by this in S (the graspable band is 6-10 cm)
S_STEP = 0.01  # m: S is discretized along each edge this finely


@dataclass
class StartSet:
    """S of (5) as the paper's book experiment defines it (Sec. VI-A): the book flat on the table,
    its spine parallel to a table edge and OVERHANG beyond it, at the poses along the edges (every
    S_STEP, the centre of mass at least the stability margin inside the top) where the book is
    clear of every obstacle and the arm has a collision-free grasp from which the book can be lifted
    straight up. ``poses`` (M, 3) table frame, ``edge`` (M,) index into ``edges``, ``q`` (M, D) the
    grasps; ``sampled`` counts the edge poses tried."""

    edges: list
    poses: np.ndarray
    edge: np.ndarray
    q: np.ndarray
    sampled: int

    @classmethod
    def build(cls, task) -> StartSet:
        from ..chomp.constraints import table_edges
        from ..push.field import _object_checks

        scene = task.scene
        edges = table_edges(scene.table.size)
        half_w = 0.5 * scene.obj.footprint[1]
        margin = 0.02  # the stability margin along the edge
        from ..push.lattice import WristReach

        checks = _object_checks(task.push.lattice, scene)
        reach = WristReach.of(task.chain)
        poses, edge_of, qs, sampled = [], [], [], 0
        for e_i, e in enumerate(edges):
            q_prev = None
            for s_ in np.arange(e.lo + margin, e.hi - margin + 1e-9, S_STEP):
                p = e.pose_at(s_, OVERHANG, half_w)
                sampled += 1
                if not checks.stable(p[None]) or checks.clearance(p[None])[0] < 0:
                    q_prev = None
                    continue
                T = grasp_tool_pose(scene.T_world_object(p), task.T_g)
                if reach is not None and not reach.necessary(T):
                    q_prev = None
                    continue
                r = None
                if q_prev is not None:  # continue along the edge from the neighbour's grasp
                    r = solve_ik(
                        task.chain, T, seed_q=q_prev, restarts=0, accept=lambda q: task.clear(q, 0.0)
                    )
                if r is None or not r.success:
                    r = solve_ik(task.chain, T, restarts=12, rng=sampled, accept=lambda q: task.clear(q, 0.0))
                if not r.success or not task.liftable(r.q):
                    q_prev = None
                    continue
                poses.append(p)
                edge_of.append(e_i)
                qs.append(r.q)
                q_prev = r.q
        D = task.chain.dof
        return cls(
            edges,
            np.array(poses).reshape(-1, 3),
            np.array(edge_of, np.int64),
            np.array(qs).reshape(-1, D),
            sampled,
        )

    def node_mask(self, L) -> np.ndarray:
        """The lattice poses nearest to S's poses, (nx, ny, K)."""
        mask = np.zeros(L.n_nodes, bool)
        for p in self.poses:
            n, ok = L.nearest_node(p)
            mask[n] |= ok
        return mask.reshape(L.nx, L.ny, L.K)

    def edge_of_pose(self, planar, half_width: float) -> int:
        """The edge a planar pose lies on in S: the one whose spine direction it has and whose
        overhang line its spine is nearest to."""
        x, y, th = planar
        best, arg = np.inf, 0
        for i, e in enumerate(self.edges):
            n = np.asarray(e.normal)
            ps = np.array([x + half_width * np.sin(th), y - half_width * np.cos(th)])
            r = (1.0 - np.cos(th - e.theta)) + abs(n @ ps - e.offset + OVERHANG)
            if r < best:
                best, arg = r, i
        return arg

    def stretch(self, edge: int) -> tuple[float, float]:
        """The positions along edge ``edge`` S covers (its reachable poses' extreme slides)."""
        e = self.edges[edge]
        s = self.poses[self.edge == edge, :2] @ e.tangent
        return (float(s.min()), float(s.max())) if len(s) else (e.lo, e.hi)


class BookTask:
    """Everything a book plan needs, built once per scene: chains, world, cost field, goal."""

    def __init__(self, scene: Scene, goal_seed: int = 0):
        t0 = time.perf_counter()
        if scene.obj.kind != "book":
            raise PregraspInputError(
                scene.source, "object.type", f"is {scene.obj.kind!r}", "a book for the book planners"
            )
        if scene.shelf is None:
            raise PregraspInputError(
                scene.source, "bookshelf", "is missing", "a bookshelf with a slot for the book planners"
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
        # S of (5), the paper's start set: edge poses with a clear, liftable grasp (StartSet)
        self.start_set = StartSet.build(self)
        self.graspable = self.start_set.node_mask(self.push.lattice)
        # the start cost counts only the poses of S a push reaches; elsewhere its extension pulls
        # the start back toward them (the full field still gives the push paths)
        self.start_field = self.field.restricted(self.graspable)
        self.checker = MotionChecker(scene.robot, base, scene.static_boxes(), scene.obj.parts, scene.q_other)
        self.transport_contacts = (AllowedContact(("object",), "table", CONTACT_DEPTH, 0.0, LIFTOFF),)
        # the goal: the pre-place configuration, then the insertion and the release (the same for
        # every seed)
        self.goal_q, self.placement = self._placement(goal_seed)
        self._pregrasp = None
        self._branches: dict = {}
        self._starts: dict = {}
        self._push_arm = None

    def edge_constraint(self, planar) -> TableEdgeConstraint:
        """The start-set constraint (TableEdgeConstraint) on the edge a start pose lies on."""
        half_w = 0.5 * self.scene.obj.footprint[1]
        e = self.start_set.edges[self.start_set.edge_of_pose(planar, half_w)]
        return TableEdgeConstraint(
            self.scene.table.T_world_table, self.T_g, edge=e, overhang=OVERHANG, half_width=half_w
        )

    def liftable(self, q: np.ndarray) -> bool:
        """Whether the book grasped at q can be lifted straight up by LIFTS[-1] clear in the sphere
        model (the sampling planners' model: its spheres ignore the table)."""
        checker = self.rrt_checker()
        T = self.chain.tool_pose(q)[0]
        T[2, 3] += LIFTS[-1]
        line = cartesian_path(self.chain, q, T)
        return line.success and checker.path_valid(line.q)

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
        T_place = grasp_tool_pose(shelf.T_world_slot, self.T_g)
        T_pre = grasp_tool_pose(shelf.T_world_preplace(), self.T_g)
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
        T = grasp_tool_pose(self.scene.T_world_object(planar), self.T_g)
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
        """Distinct collision-free grasp configurations for the book at table pose (x, y, theta)
        (:func:`~pregrasp.robot.ik.ik_branches`: 16 random IK starts per wanted branch, solutions
        closer than 0.3 rad in every joint merged, the hand clear of the table), farthest from the
        joint limits first. Cached per pose."""
        key = (tuple(np.round(planar, 6)), count)
        if key not in self._branches:
            T = grasp_tool_pose(self.scene.T_world_object(planar), self.T_g)
            rng = zlib.crc32(self.scene.name.encode())
            self._branches[key] = ik_branches(
                self.chain, T, count, starts=16 * count, rng=rng, accept=lambda q: self.clear(q, 0.0)
            )
        return self._branches[key]

    def rrt_checker(self, lifted: bool = False) -> SphereChecker:
        """The sampling planners' checker for transports, with the held book: its spheres ignore
        the table and its lowest points (the box's vertices) stay above the table top. At the
        grasp and along the lift (``lifted`` False) they may sink by the contact depth (the book
        rests on the table there); once lifted, never below the top plus LIFTED_CLEARANCE (the exact
        check allows no contact after the lift-off)."""
        key = "_rrt_checker_lifted" if lifted else "_rrt_checker"
        if not hasattr(self, key):
            sup = self.supports[0]
            world = self.world.with_windows(()).ignoring(self.held, ("table",))
            z = sup.top + LIFTED_CLEARANCE if lifted else sup.top - sup.depth
            setattr(self, key, SphereChecker(self.chain, world, PlaneRule(sup.points, z)))
        return getattr(self, key)

    def push_arm(self):
        """The pushing arm's planning context (built on first use)."""
        if self._push_arm is None:
            from .push_arm import PushArmContext

            self._push_arm = PushArmContext(self)
        return self._push_arm

    def start(self, seed: int) -> np.ndarray | None:
        """A start configuration sampled uniformly on S (in arc length over its reachable parts:
        the poses along the table's edges with a clear, liftable grasp, every S_STEP), with that
        grasp: seeds take S's poses in one random order per scene, each pose once before any
        repeats (a repeated pose's seed is bent: see :func:`seed_trajectory`)."""
        S = self.start_set
        if not len(S.q):
            return None
        # a fixed random order of S's poses per scene: seeds 0, 1, ... take them in turn, each once
        order = np.random.default_rng(zlib.crc32(self.scene.name.encode())).permutation(len(S.q))
        return S.q[order[seed % len(S.q)]]

    def pregrasp_pose(self):
        """argmin u_R* over S (5): the poses of S in increasing u_R* (the field's value), the first
        a push reaches exactly; its grasp. Cached."""
        if self._pregrasp is None:
            S = self.start_set
            self._pregrasp = (None, None)
            u = np.array([self.field(*p)[0] if self.field.is_reachable(p) else np.inf for p in S.poses])
            for i in np.argsort(u):
                if not np.isfinite(u[i]):
                    break
                if push_to(self, S.poses[i]).success:
                    self._pregrasp = (S.poses[i], S.q[i])
                    break
        return self._pregrasp


class _StageError(Exception):
    def __init__(self, stage: str, reason: str):
        super().__init__(reason)
        self.stage = stage
        self.reason = reason


_TASKS: dict = {}
_TASKS_KEPT = 32  # tasks kept per process (the oldest dropped first)


def book_task(scene: Scene | str) -> BookTask:
    """The task of a scene, cached by the scene's content (:meth:`Scene.fingerprint`): a Scene
    changed in any way, or a file rewritten in place, gets its own task, never a stale one. A name
    or path is looked up by the file's bytes before the file is loaded. A Scene built or modified
    through the API is checked as a loaded one is (PregraspInputError otherwise)."""
    if isinstance(scene, Scene):
        check_scene(scene)
        key = ("scene", scene.fingerprint())
        s = scene
    else:
        path = resolve_scene_path(scene)
        try:
            data = path.read_bytes()
        except OSError as e:
            raise PregraspInputError(
                path, "<file>", f"cannot be read ({e.strerror})", "a scene file"
            ) from None
        key = ("file", str(path.resolve()), hashlib.sha256(data).hexdigest())
        s = None
    if key not in _TASKS:
        skey = key
        if s is None:
            s = load_scene(path)
            skey = ("scene", s.fingerprint())
        task = _TASKS.get(skey)  # the same scene met before under its other key
        if task is None:
            while len(_TASKS) >= _TASKS_KEPT:
                _TASKS.pop(next(iter(_TASKS)))
            task = BookTask(s)
        _TASKS[key] = _TASKS[skey] = task
    return _TASKS[key]


def chomp_options(alpha: float, iterations: int = 150) -> ChompOptions:
    """The book task's CHOMP settings (tuned on book_01; see the README): obstacle and
    self-collision weight 30, obstacle margin 10 cm, speed floor s0 = 1 (static parts of the arm
    count as much as moving ones, so a grasp cannot hide a finger in the table at the slow start),
    lift-off over the first LIFTOFF of the transport."""
    return ChompOptions(
        iterations=iterations,
        start_cost_weight=alpha,
        obstacle_weight=30.0,
        obstacle_eps=0.1,
        self_weight=30.0,
        s0=1.0,
        liftoff_fraction=LIFTOFF,
    )


def optimize(task: BookTask, algorithm: str, alpha: float, xi0: np.ndarray, iterations: int = 150):
    """One CHOMP run of an algorithm from a seed trajectory; returns the ChompResult."""
    opts = chomp_options(alpha, iterations)
    common = dict(held=task.held, grasp_spheres=task.grasp_spheres, supports=task.supports)
    if algorithm in ("reconfiguration", "startset"):
        # the start on S: the edge of the seed's start, its stretch held by a wall (the edge is
        # fixed within a run: crossing a corner would turn the book a quarter turn at once)
        con = task.edge_constraint(object_pose_of(task, xi0[0]))
        lo, hi = task.start_set.stretch(task.start_set.edges.index(con.edge))
        field = (
            PlanarFieldStartCost(task.start_field.with_curvature, task.scene.table.T_world_table, task.T_g)
            if algorithm == "reconfiguration"
            else None
        )
        sc = EdgeSlideWall(con, lo, hi, base=field)
        prob = TransportProblem(task.chain, task.world, task.goal_q, True, [con], sc, **common)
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
            xi0 = _bend(task, xi0, seed)
        return xi0, ""
    q0 = task.start(seed)
    if q0 is None:
        return None, "could not sample a start configuration on the constraint surface"
    xi0 = straight_line(q0, task.goal_q, n_waypoints)
    if seed >= len(task.start_set.q):  # every pose of S used once: bend the line too
        xi0 = _bend(task, xi0, seed)
    return xi0, ""


def _bend(task: BookTask, xi0: np.ndarray, seed: int) -> np.ndarray:
    """A straight seed bent by a smooth random perturbation, zero at both ends (the paper's
    random restarts)."""
    rng = np.random.default_rng([zlib.crc32(task.scene.name.encode()), seed])
    s = np.linspace(0.0, 1.0, len(xi0))[:, None]
    bump = np.sin(np.pi * s) * rng.normal(0.0, 0.4, task.chain.dof)
    return np.clip(xi0 + bump, task.chain.lower, task.chain.upper)


LIFTS = (0.06, 0.04, 0.025)  # m: a sampling-based transport seed starts by lifting the book straight up


def ompl_planner(name: str) -> str:
    """The OMPL geometric planner called ``name`` (any case: "rrtconnect" -> "RRTConnect");
    PregraspInputError naming the known ones otherwise."""
    try:
        from ompl import geometric as og
    except ImportError as e:  # pragma: no cover - ompl is a dependency
        raise PregraspInputError(
            None, "seed_planner", f"is {name!r} but OMPL is not installed", "straight"
        ) from e
    known = {
        n.lower(): n for n in dir(og) if isinstance(getattr(og, n), type) and hasattr(getattr(og, n), "solve")
    }
    known = {k: v for k, v in known.items() if k not in ("simplesetup", "planner")}
    if name.lower() not in known:
        raise PregraspInputError(
            None,
            "seed_planner",
            f"is {name!r}",
            "straight, auto, or an OMPL geometric planner: " + ", ".join(sorted(known.values())),
        )
    return known[name.lower()]


def lift(task: BookTask, q_start: np.ndarray) -> np.ndarray | None:
    """The book lifted straight up from q_start: a Cartesian line of the tool, the highest of
    LIFTS that is clear in the sampling planners' checker (:meth:`BookTask.rrt_checker`); None if
    none is."""
    checker = task.rrt_checker()
    for h in LIFTS:
        T = task.chain.tool_pose(q_start)[0]
        T[2, 3] += h
        line = cartesian_path(task.chain, q_start, T)
        if line.success and checker.path_valid(line.q):
            return line.q
    return None


def rrt_transport(
    task: BookTask, q_start: np.ndarray, seed: int, time_limit: float = 1.0, planner: str = "RRTConnect"
) -> tuple[np.ndarray | None, str]:
    """A transport by a sampling-based planner alone: the book lifted straight up from q_start
    (:func:`lift`), then OMPL's ``planner`` to the task's goal, every state and motion clear in the
    optimizer's sphere model with the held book (its spheres ignoring the table, its lowest points
    never below the table top minus the contact depth), simplified by OMPL. (path (M, D) or None,
    why not)."""
    up = lift(task, q_start)
    if up is None:
        return None, "the book cannot be lifted straight up clear"
    path = rrt_connect(
        task.rrt_checker(lifted=True), up[-1], task.goal_q, time_limit=time_limit, seed=seed, planner=planner
    )
    if path is None:
        return None, f"{planner} found no path in {time_limit:g} s"
    return np.concatenate([up, path[1:]]), ""


def transport(
    task: BookTask,
    algorithm: str,
    alpha: float,
    xi0: np.ndarray,
    seed: int,
    iterations: int = 300,
    seed_planner: str = "auto",
    time_limit: float = 1.0,
):
    """The transport of one run from its straight seed ``xi0`` (N, D), by ``seed_planner``:

    - "straight": CHOMP from xi0 (the paper's protocol);
    - an OMPL planner's name ("rrtconnect", ...): CHOMP from that planner's path from xi0's start
      (:func:`rrt_transport`, resampled to N waypoints); where CHOMP ends in collision in its own
      model, the sampled path itself, unoptimized, if it is clear;
    - "auto": "straight", and "rrtconnect" where CHOMP from the straight seed ends in collision.

    Returns (ChompResult or None, info): None when the sampling planner found no path (info
    "reason" says why); info "seed_planner" says which seed the result is from, "seed" the seed
    trajectory itself."""
    if seed_planner == "straight":
        return optimize(task, algorithm, alpha, xi0, iterations), {"seed_planner": "straight", "seed": xi0}
    info: dict = {}
    if seed_planner == "auto":
        r = optimize(task, algorithm, alpha, xi0, iterations)
        if r.status != "in_collision":
            return r, {"seed_planner": "straight", "seed": xi0}
        info["straight"] = r.reason
        name = "RRTConnect"
    else:
        r, name = None, ompl_planner(seed_planner)
    path, why = rrt_transport(task, xi0[0], seed, time_limit, name)
    if path is None:
        if r is not None:  # auto: the straight seed's result stands
            return r, {**info, "seed_planner": "straight", "seed": xi0, name.lower(): why}
        return None, {**info, "reason": why}
    xi_r = resample(path, len(xi0))
    after = " (after a straight seed ended in collision)" if seed_planner == "auto" else ""
    r2 = optimize(task, algorithm, alpha, xi_r, iterations)
    info.update(seed_planner=name.lower() + after, seed=xi_r)
    if not r2.success:  # the sampled path itself, unoptimized, if it is clear
        r3 = optimize(task, algorithm, alpha, xi_r, 0)
        if r3.success:
            info["seed_planner"] = f"{name.lower()}, unoptimized (CHOMP from it ended in collision)"
            r2 = r3
    return r2, info


def plan(
    scene,
    algorithm: str = "reconfiguration",
    alpha: float = 1.0,
    seed: int = 0,
    start: str = "sampled",
    iterations: int = 300,
    follow_arm: bool = True,
    n_waypoints: int = 101,
    seed_planner: str = "auto",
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
    if seed_planner not in SEED_PLANNERS:
        try:
            ompl_planner(seed_planner)
        except PregraspInputError as e:
            res.reason = str(e)
            return res
    if not (np.isfinite(alpha) and alpha >= 0):
        res.reason = f"alpha must be a finite number >= 0, got {alpha}"
        return res
    try:
        task = book_task(scene)
    except _StageError as e:
        res.stage, res.reason = e.stage, e.reason
        return res
    except PregraspInputError as e:  # a scene that does not load, or a Scene that fails its checks
        res.reason = str(e)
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
    t2 = time.perf_counter()
    r, info = transport(task, algorithm, alpha, xi0, seed, iterations, seed_planner)
    res.seed_digest = f"{zlib.crc32(np.round(info.pop('seed'), 9).tobytes()):08x}" if "seed" in info else ""
    res.info = info
    if r is None:
        res.timings["optimize_s"] = time.perf_counter() - t2
        res.stage, res.reason = "transport", info["reason"]
        return res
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
    # the push, to exactly the grasp's object pose; where none reaches it, o_tau moves to the
    # nearest graspable lattice pose a push reaches and the transport is re-optimized from there
    t4 = time.perf_counter()
    pr = push_to(task, pose)
    if not pr.success:
        snapped = snap_transport(task, xi, pose, alpha)
        if snapped is None:
            res.timings["push_s"] = time.perf_counter() - t4
            why = classify_target(task.push.lattice, task.scene, pose)
            return _fail(
                res,
                "push_lattice",
                f"no push reaches o_tau = {np.round(pose, 3).tolist()} ({why}): {pr.reason}; "
                "and no nearby graspable lattice pose works",
                t0,
                segment="push",
                target=why,
            )
        xi, chomp_costs, transport, pr = snapped
        res.info["snapped"] = {
            "from": np.round(pose, 4).tolist(),
            "to": np.round(object_pose_of(task, xi[0]), 4).tolist(),
        }
        pose = object_pose_of(task, xi[0])
        res.object_pose, res.transport = pose, xi
        res.T_world_tool_grasp = task.chain.tool_pose(xi[0])[0]
        res.validation = transport.validation
        transport_cost = chomp_costs["smoothness"] + chomp_costs["obstacle"] + chomp_costs["self_collision"]
        res.costs.update(
            transport=float(transport_cost),
            smoothness=float(chomp_costs["smoothness"]),
            obstacle=float(chomp_costs["obstacle"]),
            self_collision=float(chomp_costs["self_collision"]),
        )
    res.timings["push_s"] = time.perf_counter() - t4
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


SNAP_REACH = 0.03  # m: o_tau moves to a lattice pose at most this far (and one heading) away


def snap_transport(task: BookTask, xi: np.ndarray, pose, alpha: float):
    """When no push reaches o_tau exactly: the nearest graspable lattice poses a push reaches (at
    most SNAP_REACH and one heading away), each with a grasp IK seeded at xi[0]; the transport
    re-optimized from that exact start (fixed), checked in its own model and exactly. Returns
    (xi, costs, transport segment, push result) of the first that works, or None."""
    L = task.push.lattice
    res_, dth = L.options.resolution, 2 * np.pi / L.K
    w = int(np.ceil(SNAP_REACH / res_))
    ix0, iy0 = int(round((pose[0] - L.x0) / res_)), int(round((pose[1] - L.y0) / res_))
    kf = pose[2] / dth
    cands = []
    for ix in range(max(0, ix0 - w), min(L.nx, ix0 + w + 1)):
        for iy in range(max(0, iy0 - w), min(L.ny, iy0 + w + 1)):
            for k in {int(np.floor(kf)) % L.K, int(np.ceil(kf)) % L.K}:
                if task.graspable[ix, iy, k] and np.isfinite(task.field.dist[ix, iy, k]):
                    n = int(L.node(ix, iy, k))
                    p = L.node_pose(n)
                    gap = np.hypot(*(p[:2] - pose[:2])) + 0.1 * abs(
                        (p[2] - pose[2] + np.pi) % (2 * np.pi) - np.pi
                    )
                    cands.append((gap, tuple(p)))
    for _, p in sorted(cands)[:6]:
        r = task.grasp_ik(np.array(p), seed=0, q_seed=xi[0])
        if not r.success:
            continue
        s = np.linspace(1.0, 0.0, len(xi))[:, None]
        xi0 = xi + s * (r.q - xi[0])  # the old transport, bent to start at the new grasp
        out = optimize(task, "pregrasp", alpha, np.clip(xi0, task.chain.lower, task.chain.upper), 120)
        if not out.success:
            continue
        seg = Segment("transport", out.xi, "held", None, task.transport_contacts)
        if not check_segment(task.checker, seg, task.T_g, task.free_chain.fingers).ok:
            continue
        pr = push_to(task, np.array(p))
        if pr.success:
            return out.xi, out.costs, seg, pr
    return None


def push_end_matches(task: BookTask, push_end, q_grasp: np.ndarray) -> tuple[bool, float, float]:
    """Whether the push's last pose (table frame) is where the grasp at q_grasp holds the book
    (forward kinematics: FK(q) T_g), within PUSH_END_TOLERANCE; (ok, distance m, angle rad)."""
    T_held = task.free_chain.tool_pose(q_grasp)[0] @ task.T_g
    T_end = task.scene.T_world_object(push_end)
    dp = float(np.linalg.norm(T_held[:3, 3] - T_end[:3, 3]))
    da = float(np.linalg.norm(rotation_log(T_end[:3, :3].T @ T_held[:3, :3])))
    return dp <= PUSH_END_TOLERANCE[0] and da <= PUSH_END_TOLERANCE[1], dp, da


def assemble(task: BookTask, pose, xi: np.ndarray, transport: Segment, res: PlanResult):
    """Plan and check every segment but the transport (already checked) and join them; fills
    ``res`` (segments, push path, push arm) and returns None, or (stage, reason, failure)."""
    chain, scene = task.free_chain, task.scene
    # the grasp approach: along the tool's approach axis onto the spine, ending exactly at xi[0]
    T_grasp = chain.tool_pose(xi[0])[0]
    for length in GRASP_APPROACH:
        T_pre = T_grasp.copy()
        T_pre[:3, 3] -= length * T_grasp[:3, 2]
        back = cartesian_path(chain, xi[0], T_pre)
        if back.success:
            break
    if not back.success:
        return (
            "grasp",
            f"grasp approach ({GRASP_APPROACH[-1] * 100:g} cm): {back.reason}",
            {"segment": "grasp"},
        )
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
    # the push the arm follows may differ from the first one found (re-plans): its length counts
    res.costs["reconfiguration_m"] = float(pr.path.cost)
    res.costs["total"] = float(res.costs["transport"] + res.alpha * pr.path.cost)
    res.push_arm = arm.follow.q
    res.push_arm_times = time_parametrize(arm.follow.q, chain.velocity) if len(arm.follow.q) > 1 else None
    # the task's placement segments are shared by every plan: each plan times its own copies
    segments = [*arm.segments, grasp, transport, *(dataclasses.replace(p) for p in task.placement)]
    jump, at = continuity_error(segments)
    if jump > 1e-6:
        return (
            "validation",
            f"segments {segments[at - 1].label} and {segments[at].label} do not join: a {jump:.3f} rad jump",
            {"segment": segments[at].label},
        )
    ok, dp, da = push_end_matches(task, pr.path.poses[-1], xi[0])
    if not ok:
        return (
            "validation",
            f"the push ends {dp * 1000:.1f} mm and {np.degrees(da):.2f} deg from the grasp's object pose",
            {"segment": "push"},
        )
    stitch_times(segments, chain.velocity)
    res.segments = segments
    res.transport_times = transport.times.copy()
    return None
