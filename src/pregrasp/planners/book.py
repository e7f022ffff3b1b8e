"""The three pregrasp planners of the paper (Sec. III, VI-A) behind one interface.

- ``reconfiguration`` (Reconfiguration CHOMP): the free start lies on the table-plane constraint
  (13)-(15) and pays the start cost alpha * u_R* (12); transport and reconfiguration are optimized
  jointly (5).
- ``pregrasp`` (Pre-Grasp CHOMP): o_tau is fixed first as the cheapest graspable pose,
  argmin u_R* over S; IK gives the start; CHOMP optimizes the transport with that fixed start.
- ``startset`` (Start-Set CHOMP): the start constraint without a start cost (u_R* = 0): the best
  transport from anywhere on the table, whatever it costs to push the object there.

Every plan is verified after optimization: a push path to o_tau must exist on the lattice, the
arm must follow it (IK with bounded joint steps), and the transport with the held book must pass
the exact checker (coal, on the URDF's link primitives; not the optimizer's spheres).

Total cost = transport cost (CHOMP smoothness + obstacle terms, unweighted by alpha) +
alpha * u_R*(o_tau), u_R* the push distance in metres.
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
from ..chomp.start_costs import planar_object_pose
from ..errors import PregraspInputError
from ..geometry import inverse
from ..push.field import PushPath
from ..push.planner import PushPlanner
from ..robot.ik import solve_ik
from ..scene.scene import Scene, load_scene
from .validate import TransportChecker, ValidationReport

ALGORITHMS = ("reconfiguration", "pregrasp", "startset")
STAGES = ("input", "push_lattice", "grasp", "transport", "validation", "arm_follow", "done")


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
    validation: ValidationReport | None = None
    chomp_status: str = ""
    iterations: int = 0
    timings: dict = field(default_factory=dict)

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
        # the held book as spheres attached to the tool frame (for the transport's obstacle cost):
        # a 5 x 4 grid over the cover, each sphere reaching its cell's corners, so the box is covered
        lx, ly, lz = scene.obj.parts[0].dims
        nx_, ny_ = 5, 4
        xs = (np.arange(nx_) + 0.5) * lx / nx_ - lx / 2
        ys = (np.arange(ny_) + 0.5) * ly / ny_ - ly / 2
        r = float(np.sqrt((lx / nx_ / 2) ** 2 + (ly / ny_ / 2) ** 2 + (lz / 2) ** 2))
        P = np.array([[x, y, lz / 2] for x in xs for y in ys])
        P_tool = P @ self.T_g[:3, :3].T + self.T_g[:3, 3]
        hand_links = tuple(
            lk for lk in base.frame_names if any(k in lk for k in ("hand", "f1_", "f2_", "f3_", "wam7"))
        )
        self.chain = base.with_attached_spheres(
            base.tool_frame, P_tool, np.full(len(P), r), [f"book_{i}" for i in range(len(P))], hand_links
        )
        self.held = np.arange(len(base.sphere_names), len(self.chain.sphere_names))
        self.grasp_spheres = np.array(
            [i for i, lk in enumerate(base.sphere_links) if any(k in lk for k in ("f1_", "f2_", "f3_"))],
            np.int64,
        )
        self.free_chain = base
        self.world = scene.collision_world()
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
        self.goal_q = self._goal(goal_seed)
        self.checker = TransportChecker(
            scene.robot,
            base,
            scene.static_boxes(),
            scene.obj.parts,
            self.T_g,
            support="table",
            placement_support=("shelf_board_mid",),
        )
        self._pregrasp = None
        self._starts: dict = {}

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

    def _goal(self, seed: int) -> np.ndarray:
        T = self.scene.goal.T_world_object @ inverse(self.T_g)
        ok = self._clear_accept(exclude_held=True)
        r = solve_ik(self.chain, T, restarts=40, rng=seed, candidates=8, accept=ok)
        if not r.success:
            raise _StageError(
                "grasp",
                f"no collision-free IK for the goal (book in the slot): residual "
                f"{r.position_error * 100:.1f} cm",
            )
        return r.q

    def _clear_accept(self, exclude_held: bool, margin: float = 0.0):
        def ok(q):
            c, _ = self.chain.spheres(q)
            d, _ = self.world.sphere_distances(c, self.chain.sphere_radius)
            d = d[0]
            if exclude_held:
                d = np.delete(d, self.held)
            return bool(d.min() > margin)

        return ok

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
            accept=self._clear_accept(exclude_held=True),
        )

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
        liftoff_fraction=0.03,
    )


def optimize(task: BookTask, algorithm: str, alpha: float, xi0: np.ndarray, iterations: int = 150):
    """One CHOMP run of an algorithm from a seed trajectory; returns the ChompResult."""
    opts = chomp_options(alpha, iterations)
    if algorithm == "reconfiguration":
        sc = PlanarFieldStartCost(task.start_field.with_curvature, task.scene.table.T_world_table, task.T_g)
        prob = TransportProblem(
            task.chain, task.world, task.goal_q, True, [task.constraint], sc, task.held, task.grasp_spheres
        )
    elif algorithm == "startset":
        prob = TransportProblem(
            task.chain, task.world, task.goal_q, True, [task.constraint], None, task.held, task.grasp_spheres
        )
    elif algorithm == "pregrasp":
        prob = TransportProblem(
            task.chain, task.world, task.goal_q, False, [], None, task.held, task.grasp_spheres
        )
    else:
        raise PregraspInputError(None, "algorithm", f"is {algorithm!r}", "one of " + ", ".join(ALGORITHMS))
    return Chomp(prob, len(xi0), opts).optimize(xi0)


def object_pose_of(task, q: np.ndarray) -> np.ndarray:
    """o_tau = proj(FK(q) T_g): the held object's table-frame pose at configuration q."""
    return planar_object_pose(task.chain, q, task.T_g, task.scene.table.T_world_table)


def reachable_node(task: BookTask, pose) -> int | None:
    """The cheapest reachable lattice pose among the corners of the lattice cell around ``pose``
    (the interpolation cell of u_R*: at most one cell and one heading away), or None."""
    L = task.push.lattice
    res, dth = L.options.resolution, 2 * np.pi / L.K
    fx, fy = (pose[0] - L.x0) / res, (pose[1] - L.y0) / res
    fk = pose[2] / dth
    best, best_n = np.inf, None
    for ix in (int(np.floor(fx)), int(np.floor(fx)) + 1):
        for iy in (int(np.floor(fy)), int(np.floor(fy)) + 1):
            for k in (int(np.floor(fk)), int(np.floor(fk)) + 1):
                if 0 <= ix < L.nx and 0 <= iy < L.ny:
                    n = int(L.node(ix, iy, k))
                    v = task.field.value_at_node(n)
                    if v < best:
                        best, best_n = v, n
    return best_n


def reconfiguration_cost(task: BookTask, pose) -> float:
    """u_R* (m) at :func:`reachable_node` of ``pose``; inf if no push reaches that cell."""
    n = reachable_node(task, pose)
    return np.inf if n is None else task.field.value_at_node(n)


def time_parametrize(xi: np.ndarray, velocity: np.ndarray, min_duration: float = 0.5) -> np.ndarray:
    """Waypoint times (N,) for a uniform timing that respects the joint velocity limits."""
    steps = np.abs(np.diff(xi, axis=0)) / velocity
    dt = max(float(steps.max()), min_duration / (len(xi) - 1))
    return np.arange(len(xi)) * dt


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
    argmin u_R*, the reconfiguration-informed seed). Never raises for a planning failure."""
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
    if algorithm == "pregrasp" or start == "optimum":
        pose, q0 = task.pregrasp_pose()
        if q0 is None:
            res.stage, res.reason = (
                "grasp",
                "no graspable pose is reachable by pushing (u_R* finite, IK, clear)",
            )
            return res
        if seed > 0:  # a restart: another grasp configuration for the same pose
            alt = task.grasp_ik(pose, seed=seed)
            q0 = alt.q if alt.success else q0
    else:
        q0 = task.start(seed)
        if q0 is None:
            res.stage, res.reason = (
                "grasp",
                "could not sample a start configuration on the constraint surface",
            )
            return res
    xi0 = straight_line(q0, task.goal_q, n_waypoints)
    res.timings["seed_s"] = time.perf_counter() - t1
    # -- optimization --------------------------------------------------------------------------
    t2 = time.perf_counter()
    r = optimize(task, algorithm, alpha, xi0, iterations)
    res.timings["optimize_s"] = time.perf_counter() - t2
    res.chomp_status, res.iterations = r.status, r.iterations
    res.transport = r.xi
    res.transport_times = time_parametrize(r.xi, task.chain.velocity)
    if not r.success:
        res.stage, res.reason = "transport", f"CHOMP {r.status}: {r.reason}"
        return res
    return finish(task, res, r.xi, r.costs, alpha, follow_arm, t0)


def finish(
    task: BookTask,
    res: PlanResult,
    xi: np.ndarray,
    chomp_costs: dict,
    alpha: float,
    follow_arm: bool,
    t0: float,
) -> PlanResult:
    """Costs and the verification stages for an optimized transport ``xi`` whose CHOMP term
    breakdown is ``chomp_costs`` (shared by plan and the benchmark's final check)."""
    pose = object_pose_of(task, xi[0])
    res.object_pose = pose
    res.T_world_tool_grasp = task.chain.tool_pose(xi[0])[0]
    u = reconfiguration_cost(task, pose)
    transport_cost = chomp_costs["smoothness"] + chomp_costs["obstacle"] + chomp_costs["self_collision"]
    res.costs = {
        "transport": float(transport_cost),
        "smoothness": float(chomp_costs["smoothness"]),
        "obstacle": float(chomp_costs["obstacle"]),
        "self_collision": float(chomp_costs["self_collision"]),
        "reconfiguration_m": float(u),
        "total": float(transport_cost + alpha * u),
        "constraint_violation": float(chomp_costs["constraint_violation"]),
    }
    t3 = time.perf_counter()
    if not np.isfinite(u):
        res.stage, res.reason = (
            "push_lattice",
            (
                f"no push path reaches o_tau = {np.round(pose, 3).tolist()} "
                "(the optimizer's start is not reachable by pushing)"
            ),
        )
        res.timings["validate_s"] = time.perf_counter() - t3
        return res
    rep = task.checker.check(xi)
    res.validation = rep
    res.timings["validate_s"] = time.perf_counter() - t3
    if not rep.ok:
        res.stage, res.reason = "validation", rep.reason
        return res
    if follow_arm:
        t4 = time.perf_counter()
        target = task.push.lattice.node_pose(reachable_node(task, pose))
        pr = PushPlanner(task.scene, lattice=task.push.lattice).plan(
            target, chain=task.free_chain, q_seed=task.scene.start_q, max_replans=3
        )
        res.timings["arm_follow_s"] = time.perf_counter() - t4
        res.push_path = pr.path
        if not pr.success:
            res.stage, res.reason = "arm_follow", f"{pr.status}: {pr.reason}"
            return res
        res.push_arm = pr.arm.q
        res.push_arm_times = (
            time_parametrize(pr.arm.q, task.free_chain.velocity) if len(pr.arm.q) > 1 else None
        )
    res.status, res.stage = "success", "done"
    res.timings["total_s"] = time.perf_counter() - t0
    return res
