"""CHOMP with trajectory-wide constraints and start costs (paper Sec. IV).

One iteration, with g the gradient of U = f_prior + w_obs f_obs + w_self f_self + w_R u_R* over
the free waypoints (the start cost's gradient lands on the start waypoint):

    xi <- xi - (1/lambda) A^-1 g                                                   (7), (11a)
              + (1/lambda) A^-1 C^T (C A^-1 C^T)^-1 C A^-1 g                          (11b)
              -            A^-1 C^T (C A^-1 C^T)^-1 b                                 (11c)

C stacks the constraints' Jacobians at their waypoints; because each touches one waypoint k,
A^-1 C^T = (A^-1 e_k) (x) C_k^T and C A^-1 C^T has blocks (A^-1)_kl C_k C_l^T: a tiny dense
matrix (3 x 3 for the start constraint), built from precomputed columns of A^-1.

The metric. CHOMP's step (6) minimizes a linearization of U regularized by (lambda/2)||.||_A^2.
When the start cost supplies a (Gauss-Newton) Hessian H_0 at the start waypoint we regularize with
M = lambda A + E_0 H_0 E_0^T instead: a Newton step on the start cost, CHOMP's step elsewhere.
Without it a stiff start cost (a large weight alpha) makes the start waypoint oscillate. M^-1 is a
rank-D update of A^-1 (Woodbury) that only needs a = A^-1 e_0:

    M^-1 g = (u - a (x) P H_0 u_0) / lambda,  u = A^-1 g,  P = (lambda I + a_0 H_0)^-1
    M^-1 E_0 X = a (x) P X

so (11b)-(11c) keep their form with A^-1 replaced by M^-1 (for constraints at the start
waypoint; constraints elsewhere use A alone). With H_0 = 0 this is exactly (11a)-(11c).

Joint limits: after each step the trajectory is projected back into the limits in the A metric
(the smallest smooth correction that puts every violating waypoint on its bound, found by an
active set per joint; the original planner shifted along single columns of A^-1 instead).

Its own collisions. The spheres contain the robot's (and a held object's) collision geometry, so
a trajectory whose spheres are clear is clear. After the iterations, the result is checked in the
optimizer's own model at the package's motion resolution (no point moves more than 1 cm between
check points, :mod:`pregrasp.robot.motion`); a trajectory that is not clear there ends with status
``in_collision``, naming the deepest sphere, what it penetrates and where: a failure, never a
candidate for validation.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Protocol

import numpy as np
from numba import njit

from ..constants import MOTION_RESOLUTION
from ..robot import kinematics as K
from ..robot.kinematics import cholesky_in_place, cholesky_solve
from ..robot.model import ArmChain
from ..robot.motion import checkpoints, point_motion_bounds
from ..scene.collision import CollisionWorld
from .constraints import WaypointState
from .costs import min_self_gap, obstacle_cost, pair_groups, self_collision_cost, support_cost
from .prior import SmoothnessPrior


class ChompStatus(StrEnum):
    """How a CHOMP run ended (equal to its string: result rows keep their schema)."""

    CONVERGED = "converged"
    ITERATION_LIMIT = "iteration_limit"
    TIME_LIMIT = "time_limit"
    IN_COLLISION = "in_collision"
    INVALID_INPUT = "invalid_input"
    DIVERGED = "diverged"


STATUSES = tuple(s.value for s in ChompStatus)


class Constraint(Protocol):
    """A constraint h(q) = 0 at one waypoint (13)-(15): ``evaluate(state) -> (h (m,), C (m, D))``
    for a :class:`WaypointState`."""

    waypoint: int

    def evaluate(self, state: WaypointState) -> tuple[np.ndarray, np.ndarray]: ...


class StartCost(Protocol):
    """A cost on the start configuration (12): ``value_and_gradient(state) -> (value, gradient
    (D,), Hessian (D, D) or None)``; ``psd`` (optional) declares the Hessian positive
    semi-definite."""

    def value_and_gradient(self, state: WaypointState) -> tuple: ...


@dataclass
class Trajectory:
    """One iterate and what every cost term needs of it: chain frames (N, F, 4, 4), sphere centres
    (N, S, 3) and their Jacobians, and each sphere's clearance from the world and its gradient."""

    xi: np.ndarray
    frames: np.ndarray
    centers: np.ndarray
    jac: np.ndarray
    clearance: np.ndarray
    sgrad: np.ndarray


@dataclass(frozen=True)
class CostTerm:
    """One term of the trajectory's cost: ``fn(chomp, trajectory) -> (value, gradient (N, D))``.
    The optimizer adds ``weight`` times it to the cost reported under ``name`` and to the gradient.
    Adding a cost is one such function and one entry in :meth:`Chomp.cost_terms` (or in a
    problem's ``extra_costs``)."""

    name: str
    weight: float
    fn: Callable


@dataclass(frozen=True)
class ChompOptions:
    """Controls of the optimizer. Units: metres, radians; trajectory time runs over [0, 1]."""

    iterations: int = 100  # maximum number of iterations
    min_iterations: int = 10
    tolerance: float = 1e-4  # converged when U fell by less than this fraction over `window` its
    window: int = 5
    time_budget: float | None = None  # seconds; None: no limit
    lam: float = 20.0  # lambda of (6)-(7): larger is a smaller, more conservative step
    obstacle_weight: float = 10.0
    obstacle_eps: float = 0.12  # m, obstacle margin of (9)
    self_weight: float = 10.0
    self_eps: float = 0.03  # m, self-collision margin
    start_cost_weight: float = 1.0
    velocity_weight: float = 1.0
    acceleration_weight: float = 0.0
    s0: float = 0.02  # m per unit time: speed floor of the obstacle cost's velocity weighting
    liftoff_fraction: float = 0.05  # the grasp spheres' heavier weight applies over this first part
    support_weight: float = 100.0  # weight of the support-contact term (held object above its support)
    support_eps: float = 0.005  # m, its margin
    max_step: float = 0.15  # rad: largest change of any joint at any waypoint in one iteration
    constraint_tolerance: float = 1e-6  # |h| (m, rad) required at the end
    # Newton-correct constrained waypoints after every update (about one FK per iteration), so that
    # every iterate lies on the constraint set; off, they drift by the linearization error of a
    # step (mm) and (11c) pulls them back next iteration. The final result is always re-projected.
    reproject: bool = False
    reproject_tolerance: float = 1e-6  # |h| below which that correction is skipped
    # joint limits after each step: "pinned" (default; what the benchmarks ran with) pins every
    # waypoint that violated a limit at that limit, with the smallest A-metric correction for that
    # pinned set: feasible, but not the smallest correction overall (the exact box QP costs up to
    # 5x less in the tests); "exact" solves the box QP (Chomp._project_limits). Measured on the book
    # benchmark, "exact" was 2x slower per run and Start-Set CHOMP succeeded less often (27 % vs 51 %).
    limit_projection: str = "pinned"
    callback: Callable | None = field(default=None, compare=False)


@dataclass(frozen=True)
class SupportContact:
    """Over the waypoints of time fraction in [first, last] (the lift-off, the placement) a held
    object rests on, or rises from, a support whose top is the world plane z = ``top``; its points
    ``points`` (tool frame: the object's vertices) must stay above ``top - depth``. (Its spheres
    ignore the support there: see :class:`~pregrasp.scene.arm_world.SupportWindow`.)"""

    points: np.ndarray  # (P, 3) in the tool frame
    top: float  # m, world z of the support's top face
    first: float
    last: float
    depth: float = 0.002  # m: the most the object may press into its support

    def rows(self, fractions: np.ndarray) -> np.ndarray:
        """Indices of the time fractions that fall in the window."""
        return np.flatnonzero((fractions >= self.first - 1e-12) & (fractions <= self.last + 1e-12))

    def waypoints(self, N: int) -> np.ndarray:
        return self.rows(np.arange(N) / (N - 1))


def sphere_clearance(world, centers: np.ndarray, radii: np.ndarray, fractions: np.ndarray | None = None):
    """Clearance (M, S) of spheres at configurations with time fractions ``fractions`` (default:
    M evenly spaced waypoints); a world without time windows ignores them."""
    if fractions is not None and getattr(world, "windows", ()):
        return world.sphere_distances(centers, radii, fractions)[0]
    return world.sphere_distances(centers, radii)[0]


@dataclass
class TransportProblem:
    """What CHOMP optimizes: an arm trajectory to a fixed goal, start fixed or free.

    ``world`` is what the chain's spheres are checked against: a
    :class:`~pregrasp.scene.collision.CollisionWorld` or an
    :class:`~pregrasp.scene.arm_world.ArmWorld` (the scene plus the static robot, with each
    sphere's exclusions and a held object's support windows). ``chain`` includes any held-object
    spheres (``held`` lists their indices); ``supports`` keep a held object above its support while
    it rests on it; ``grasp_spheres`` (the fingers) work close to the support and use the smaller
    margin ``grasp_eps``; ``constraints`` act at waypoints (free start: typically the table-plane
    constraint at waypoint 0); ``start_cost`` is an optional cost on the start configuration.
    """

    chain: ArmChain
    world: CollisionWorld
    goal_q: np.ndarray
    start_free: bool = False
    constraints: list[Constraint] = field(default_factory=list)
    start_cost: StartCost | None = None
    held: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    grasp_spheres: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    grasp_eps: float = 0.02  # m: the obstacle margin of the grasp spheres (they work close to the support)
    grasp_weight: float = 100.0  # their weight multiplier over the lift-off: a grasp may not hide a finger
    supports: list = field(default_factory=list)  # SupportContact terms
    extra_costs: list[CostTerm] = field(default_factory=list)  # added after the standard terms


@dataclass
class Penetration:
    """The deepest violation of the optimizer's own model along a trajectory."""

    waypoint: float  # fractional waypoint index
    a: str  # sphere (or object point) name
    b: str  # what it penetrates: an obstacle, another sphere, or "support <name>"
    depth: float  # m, > 0

    def describe(self) -> str:
        return f"{self.a} {self.depth * 100:.1f} cm into {self.b} at waypoint {self.waypoint:.1f}"


@dataclass
class ChompResult:
    status: str
    reason: str
    xi: np.ndarray  # (N, D)
    costs: dict  # final per-term breakdown (weighted terms, and the constraint violation)
    log: list  # one dict per iteration
    iterations: int
    elapsed: float  # s
    penetration: Penetration | None = None  # set when status is "in_collision"

    @property
    def success(self) -> bool:
        """Optimized and clear in the optimizer's own model (at the motion resolution)."""
        return self.status in (ChompStatus.CONVERGED, ChompStatus.ITERATION_LIMIT, ChompStatus.TIME_LIMIT)

    @property
    def times(self) -> np.ndarray:
        return np.linspace(0.0, 1.0, len(self.xi))


class Chomp:
    """The optimizer for one problem and trajectory length (A is factored once)."""

    def __init__(
        self, problem: TransportProblem, n_waypoints: int = 101, options: ChompOptions | None = None
    ):
        self.problem = problem
        self.options = options or ChompOptions()
        o = self.options
        self.N = n_waypoints
        self.prior = SmoothnessPrior.build(
            n_waypoints, problem.start_free, o.velocity_weight, o.acceleration_weight
        )
        self.dt = 1.0 / (n_waypoints - 1)
        chain = problem.chain
        # per-waypoint sphere weights: the fingers weigh more over the lift-off (a grasp may not
        # hide a finger in the support); a held object's contact with its support is the world's
        # support window and the support term, not a weight
        self.sphere_weight = np.ones((n_waypoints, len(chain.sphere_names)))
        self.sphere_eps = np.full(len(chain.sphere_names), o.obstacle_eps)
        self.sphere_eps[np.asarray(problem.grasp_spheres, np.int64)] = problem.grasp_eps
        k = max(1, int(round(o.liftoff_fraction * (n_waypoints - 1))))
        grasp = np.asarray(problem.grasp_spheres, np.int64)
        if len(grasp):
            self.sphere_weight[: k + 1, grasp] = problem.grasp_weight
        self.motion_bounds = point_motion_bounds(chain)
        self._support_wps = [sc.waypoints(n_waypoints) for sc in problem.supports]
        self._identity = np.eye(problem.chain.dof)
        # columns of A^-1 for the constrained waypoints
        free = self.prior.free
        self._pos = {int(w): int(np.searchsorted(free, w)) for w in free}
        self._ainv_cols = {}
        for c in problem.constraints:
            if c.waypoint not in self._pos:
                raise ValueError(f"constraint at waypoint {c.waypoint}, which is not free")
            k = self._pos[c.waypoint]
            if k not in self._ainv_cols:
                e = np.zeros(len(free))
                e[k] = 1.0
                self._ainv_cols[k] = self.prior.solve(e)

    # -- the cost terms -----------------------------------------------------------------------------
    def cost_terms(self) -> list[CostTerm]:
        """The weighted terms of U the optimizer sums (module docstring): the smoothness prior (8),
        the obstacle cost (9)-(10), the self-collision cost, the held object's support contact
        (reported with the obstacle cost), then the problem's extra terms."""
        o = self.options
        return [
            CostTerm("smoothness", 1.0, Chomp.smoothness_term),
            CostTerm("obstacle", o.obstacle_weight, Chomp.obstacle_term),
            CostTerm("self_collision", o.self_weight, Chomp.self_collision_term),
            CostTerm("obstacle", o.support_weight, Chomp.support_term),
            *self.problem.extra_costs,
        ]

    def smoothness_term(self, t: Trajectory):
        """f_prior (8): the trajectory's squared velocities (and accelerations) through A."""
        return self.prior.value_and_gradient(t.xi)

    def obstacle_term(self, t: Trajectory):
        """f_obs (9)-(10): each sphere's clearance cost, weighted by its speed (floor s0)."""
        o = self.options
        return obstacle_cost(
            t.centers, t.jac, t.clearance, t.sgrad, self.sphere_weight, self.sphere_eps, o.s0
        )

    def self_collision_term(self, t: Trajectory):
        """The sphere pairs' self-collision cost (margin self_eps)."""
        chain = self.problem.chain
        return self_collision_cost(
            t.centers, t.jac, chain.sphere_radius, chain.self_pairs, self.options.self_eps, pair_groups(chain)
        )

    def support_term(self, t: Trajectory):
        """A held object's points above its support over the support windows."""
        f, G = 0.0, np.zeros_like(t.xi)
        for sc, wps in zip(self.problem.supports, self._support_wps, strict=True):
            if len(wps):
                pts, pj = self.attached_points(t.frames[wps], sc.points)
                f_s, g_s = support_cost(pts, pj, sc.top - sc.depth, self.options.support_eps)
                f += f_s
                G[wps] += g_s
        return f, G

    # ------------------------------------------------------------------------------------------
    def evaluate(self, xi: np.ndarray):
        """Per-term costs (weighted) and the total gradient over all waypoints, (N, D): the sum of
        :meth:`cost_terms`, then the start cost and the constraints."""
        p, o = self.problem, self.options
        chain = p.chain
        frames = chain.link_poses(xi)
        centers, jac = chain.spheres(xi, frames)
        clearance, sgrad = p.world.sphere_distances(centers, chain.sphere_radius)
        traj = Trajectory(xi, frames, centers, jac, clearance, sgrad)
        costs = {"smoothness": 0.0, "obstacle": 0.0, "self_collision": 0.0}
        G = None
        for term in self.cost_terms():
            f, g = term.fn(self, traj)
            costs[term.name] = costs.get(term.name, 0.0) + term.weight * f
            G = term.weight * g if G is None else G + term.weight * g
        costs["start_cost"] = 0.0
        states = {}

        def state(w):
            if w not in states:
                states[w] = WaypointState(chain, xi[w], frames[w])
            return states[w]

        H0 = None
        if p.start_cost is not None:
            v, gs, hs0 = p.start_cost.value_and_gradient(state(0))
            costs["start_cost"] = o.start_cost_weight * v
            G[0] += o.start_cost_weight * gs
            if hs0 is not None and self.prior.start_free:
                if getattr(p.start_cost, "psd", False):
                    H0 = o.start_cost_weight * hs0
                else:
                    w, V = np.linalg.eigh(0.5 * (hs0 + hs0.T))  # keep the metric positive
                    H0 = o.start_cost_weight * (V * np.maximum(w, 0.0)) @ V.T
        hs, Cs = [], []
        for c in p.constraints:
            h, C = c.evaluate(state(c.waypoint))
            hs.append(h)
            Cs.append(C)
        costs["total"] = sum(v for k, v in costs.items())
        costs["constraint_violation"] = float(max((np.abs(h).max() for h in hs), default=0.0))
        active = self.sphere_weight > 0.5
        costs["min_clearance"] = float(clearance[active].min()) if active.any() else float("inf")
        return costs, G, hs, Cs, H0

    def _constraint_terms(self, Cs):
        """Blocks of A^-1 C^T (per constraint: (n,) column and C_k) and C A^-1 C^T."""
        cons = self.problem.constraints
        ks = [self._pos[c.waypoint] for c in cons]
        m = sum(C.shape[0] for C in Cs)
        S = np.empty((m, m))
        r = 0
        for j, Cj in enumerate(Cs):
            c0 = 0
            for l, Cl in enumerate(Cs):
                S[r : r + Cj.shape[0], c0 : c0 + Cl.shape[0]] = self._ainv_cols[ks[l]][ks[j]] * (Cj @ Cl.T)
                c0 += Cl.shape[0]
            r += Cj.shape[0]
        return ks, S

    def _step(self, G_free: np.ndarray, hs, Cs, H0) -> tuple[np.ndarray, np.ndarray]:
        """The update of (11a)-(11c) in the metric M (see the module docstring), as the projected
        step ((11a) + (11b)) and the offset correction ((11c)), both (n, D)."""
        lam = self.options.lam
        u = self.prior.solve(G_free)
        D = u.shape[1]
        wps = {c.waypoint for c in self.problem.constraints}
        if len(wps) > 1 or (H0 is not None and wps - {0}):
            proj, offs = self._apply_constraints_general(u, hs, Cs)  # metric A only
            return -proj / lam, -offs
        a0 = self.prior.a_first
        if H0 is not None:
            P, w = start_metric_kernel(lam, a0[0], np.ascontiguousarray(H0), np.ascontiguousarray(u[0]))
        else:
            P, w = np.eye(D) / lam, np.zeros(D)
        if wps:
            k = self._pos[next(iter(wps))]
            col, C, h = self._ainv_cols[k], np.vstack(Cs), np.concatenate(hs)
        else:
            k, col, C, h = 0, a0, np.zeros((0, D)), np.zeros(0)
        u = np.ascontiguousarray(u)  # one layout: each one a kernel is called with compiles anew
        step, offset = np.empty_like(u), np.empty_like(u)
        metric_step_kernel(u, a0, col, k, C, h, P, w, lam, step, offset)
        return step, offset

    def _apply_constraints_general(self, step, hs, Cs):
        """(11b) and (11c) for constraints at several waypoints: the projected step and the
        offset correction, both (n, D)."""
        ks, S = self._constraint_terms(Cs)
        Cstep = np.concatenate([C @ step[k] for C, k in zip(Cs, ks, strict=True)])
        b = np.concatenate(hs)
        y1 = np.linalg.solve(S, Cstep)
        y2 = np.linalg.solve(S, b)
        proj = np.zeros_like(step)
        offs = np.zeros_like(step)
        r = 0
        for C, k in zip(Cs, ks, strict=True):
            m = C.shape[0]
            col = self._ainv_cols[k]
            proj += np.outer(col, C.T @ y1[r : r + m])
            offs += np.outer(col, C.T @ y2[r : r + m])
            r += m
        return step - proj, offs

    def _project_limits(self, xf: np.ndarray) -> np.ndarray:
        """Put every free waypoint within the joint limits, per joint, by an A-metric correction
        x = x0 + A^-1 E mu that pins waypoints at their violated bounds (banded solves).

        ``limit_projection="pinned"``: waypoints that violate a limit are pinned, and pinned they
        stay, until none violates -- the smallest correction *for that pinned set*, not overall.
        ``"exact"``: min (x - x0)^T A (x - x0) over lo <= x <= hi (:func:`_box_projection`)."""
        lo, hi = self.problem.chain.lower, self.problem.chain.upper
        bad = (xf < lo) | (xf > hi)
        if not bad.any():
            return xf
        out = xf.copy()
        exact = self.options.limit_projection == "exact"
        for d in np.flatnonzero(bad.any(axis=0)):
            proj = _box_projection if exact else _pinned_projection
            out[:, d] = proj(self.prior, xf[:, d], lo[d], hi[d])
        return out

    def attached_points(self, frames: np.ndarray, local: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """World positions (N, P, 3) and Jacobians (N, P, 3, D) of points fixed in the tool frame."""
        chain = self.problem.chain
        P = len(local)
        tool = chain.tool_frame
        centers = np.empty((len(frames), P, 3))
        jac = np.empty((len(frames), P, 3, chain.dof))
        K.spheres_kernel(
            np.ascontiguousarray(frames),
            np.full(P, tool, np.int64),
            np.ascontiguousarray(local, float),
            np.ascontiguousarray(np.repeat(chain.frame_moved_by[tool][None], P, 0)),
            chain.joint_frame,
            chain.joint_axis,
            chain.joint_type,
            centers,
            jac,
        )
        return centers, jac

    def deepest_penetration(
        self, xi: np.ndarray, resolution: float = MOTION_RESOLUTION
    ) -> Penetration | None:
        """The deepest violation of the optimizer's own model along ``xi`` at the motion resolution:
        a sphere inside an obstacle, two spheres of a self-collision pair overlapping, a held object
        pressed into its support by more than the allowed depth; None when all are clear."""
        p = self.problem
        chain = p.chain
        qs, wps = checkpoints(xi, self.motion_bounds, resolution)
        frames = chain.link_poses(qs)
        centers, _ = chain.spheres(qs, frames)
        worst = None
        frac = wps / (len(xi) - 1)
        clearance = sphere_clearance(p.world, centers, chain.sphere_radius, frac)
        i, s = np.unravel_index(np.argmin(clearance), clearance.shape)
        if clearance[i, s] < 0:
            worst = Penetration(
                float(wps[i]),
                chain.sphere_names[s],
                self._obstacle_at(centers[i, s], s),
                -float(clearance[i, s]),
            )
        if len(chain.self_pairs):
            gap, pair = min_self_gap(chain, centers)
            i = int(np.argmin(gap))
            if gap[i] < 0 and (worst is None or -gap[i] > worst.depth):
                a, b = pair[i]
                worst = Penetration(
                    float(wps[i]), chain.sphere_names[a], chain.sphere_names[b], -float(gap[i])
                )
        for sc in p.supports:
            sel = sc.rows(frac)
            if not len(sel):
                continue
            pts, _ = self.attached_points(frames[sel], sc.points)
            z = pts[..., 2] - (sc.top - sc.depth)
            i, v = np.unravel_index(np.argmin(z), z.shape)
            if z[i, v] < 0 and (worst is None or -z[i, v] > worst.depth):
                worst = Penetration(float(wps[sel[i]]), f"held point {v}", "its support", -float(z[i, v]))
        return worst

    def _obstacle_at(self, point: np.ndarray, sphere: int) -> str:
        world = self.problem.world
        return getattr(world, "world", world).nearest_name(point)

    # ------------------------------------------------------------------------------------------
    def optimize(self, xi0: np.ndarray) -> ChompResult:
        """Run CHOMP from the initial trajectory xi0 (N, D); its last row is the goal."""
        t0 = time.perf_counter()
        o, p = self.options, self.problem
        xi = np.array(xi0, float)
        if xi.shape != (self.N, p.chain.dof) or not np.all(np.isfinite(xi)):
            return ChompResult(
                ChompStatus.INVALID_INPUT,
                f"initial trajectory must be a finite ({self.N}, {p.chain.dof}) array",
                xi,
                {},
                [],
                0,
                0.0,
            )
        xi[-1] = p.goal_q
        free = self.prior.free
        xi[free] = self._project_limits(xi[free])
        log = []
        status, reason = ChompStatus.ITERATION_LIMIT, f"reached {o.iterations} iterations"
        for it in range(o.iterations):
            costs, G, hs, Cs, H0 = self.evaluate(xi)
            if not np.isfinite(costs["total"]) or not np.all(np.isfinite(G)):
                status, reason = ChompStatus.DIVERGED, f"non-finite cost or gradient at iteration {it}"
                break
            step, offset = self._step(G[free], hs, Cs, H0)
            big = np.abs(step).max()
            if big > o.max_step:  # trust region on the step; the constraint correction is kept whole
                step *= o.max_step / big
            xi[free] = self._project_limits(xi[free] + step + offset)
            if p.constraints and o.reproject:
                xi = self._reproject(xi, o.reproject_tolerance, 5)
            entry = {"iteration": it, "time": time.perf_counter() - t0, "step": float(big), **costs}
            log.append(entry)
            if o.callback is not None:
                o.callback(entry, xi)
            if it + 1 >= max(o.min_iterations, o.window + 1):
                past = log[-1 - o.window]["total"]
                if (
                    past - costs["total"] <= o.tolerance * max(abs(past), 1e-9)
                    and costs["constraint_violation"] < 1e-3
                    and costs["min_clearance"] >= 0.0  # never "converged" while in collision
                ):
                    status, reason = (
                        ChompStatus.CONVERGED,
                        f"cost changed by < {o.tolerance:g} over {o.window} iterations",
                    )
                    break
            if o.time_budget is not None and time.perf_counter() - t0 > o.time_budget:
                status, reason = ChompStatus.TIME_LIMIT, f"time budget {o.time_budget:g} s used"
                break
        if status != ChompStatus.DIVERGED and p.constraints:
            xi = self._reproject(xi, 0.1 * o.constraint_tolerance, 30)
        costs = self.evaluate(xi)[0]
        if (
            p.constraints
            and costs["constraint_violation"] > o.constraint_tolerance
            and status != ChompStatus.DIVERGED
        ):
            status = ChompStatus.DIVERGED
            reason = f"constraint violation {costs['constraint_violation']:.2e} after the final projection"
        pen = None
        if status not in (ChompStatus.DIVERGED, ChompStatus.INVALID_INPUT):
            pen = self.deepest_penetration(xi)
            if pen is not None:
                status, reason = (
                    ChompStatus.IN_COLLISION,
                    f"ends in collision in its own model: {pen.describe()}",
                )
        return ChompResult(status, reason, xi, costs, log, len(log), time.perf_counter() - t0, pen)

    def _reproject(self, xi: np.ndarray, tolerance: float, newton_steps: int) -> np.ndarray:
        """Newton steps of (11c) alone, in the metric A, until every |h| < tolerance (joint limits
        kept): after each update, so the constrained waypoints stay on their constraint sets
        rather than drifting by the step's linearization error, and once more at the end."""
        p = self.problem
        free = self.prior.free
        wps = sorted({c.waypoint for c in p.constraints})
        D = p.chain.dof
        lo, hi = p.chain.lower, p.chain.upper
        for _ in range(newton_steps):
            states = {w: WaypointState(p.chain, xi[w], p.chain.link_poses(xi[w])[0]) for w in wps}
            hs, Cs = zip(*(c.evaluate(states[c.waypoint]) for c in p.constraints), strict=True)
            if max(np.abs(h).max() for h in hs) < tolerance:
                break
            # joints held (an active set, per Newton step): where the correction would push a
            # joint on its limit at any free waypoint further out (the metric spreads the start's
            # correction over the waypoints after it), the step is taken again without that joint
            rows = max(
                sum(len(h) for c, h in zip(p.constraints, hs, strict=True) if c.waypoint == w) for w in wps
            )
            held = np.zeros(D, bool)
            x0 = xi[free]
            on_lo, on_hi = x0 <= lo + 1e-9, x0 >= hi - 1e-9
            for _pass in range(D):
                offset = self._newton_offset(wps, hs, [np.where(held, 0.0, C) for C in Cs])
                x = x0 + offset
                out = ~held & (((x < lo) & on_lo) | ((x > hi) & on_hi)).any(axis=0)
                if not out.any() or held.sum() + out.sum() > D - rows:
                    break
                held |= out
            xi[free] = self._project_limits(xi[free] + offset)
        return xi

    def _newton_offset(self, wps, hs, Cs) -> np.ndarray:
        """The metric-A Newton correction (11c) of the free waypoints for constraint values ``hs``
        with Jacobians ``Cs`` (one per constraint)."""
        free = self.prior.free
        D = self.problem.chain.dof
        if len(wps) == 1:
            k = self._pos[wps[0]]
            step, offset = np.empty((len(free), D)), np.empty((len(free), D))
            z = np.zeros((len(free), D))
            metric_step_kernel(
                z,
                self.prior.a_first,
                self._ainv_cols[k],
                k,
                np.vstack(Cs),
                np.concatenate(hs),
                self._identity,
                np.zeros(D),
                1.0,
                step,
                offset,
            )
        else:
            _, offset = self._apply_constraints_general(np.zeros((len(free), D)), list(hs), list(Cs))
            offset = -offset
        return offset


@njit(cache=True)
def start_metric_kernel(lam, a00, H0, u0):
    """P = (lam I + a00 H0)^-1 and w = P H0 u0: the start waypoint's block of the Woodbury update
    (lam > 0, a00 > 0, H0 positive semi-definite: the matrix is positive definite, inverted by
    Cholesky, C-ordered)."""
    D = H0.shape[0]
    A = np.empty((D, D))
    for i in range(D):
        for j in range(D):
            A[i, j] = a00 * H0[i, j] + (lam if i == j else 0.0)
    cholesky_in_place(A)
    P = np.empty((D, D))
    e = np.zeros(D)
    y = np.empty(D)
    for j in range(D):
        e[j] = 1.0
        cholesky_solve(A, e, y)
        e[j] = 0.0
        for i in range(D):
            P[i, j] = y[i]
    hu = np.zeros(D)
    for i in range(D):
        for j in range(D):
            hu[i] += H0[i, j] * u0[j]
    w = np.zeros(D)
    for i in range(D):
        for j in range(D):
            w[i] += P[i, j] * hu[j]
    return P, w


@njit(cache=True)
def metric_step_kernel(u, a0, col, k, C, h, P, w, lam, step, offset):
    """step = -M^-1 g + M^-1 C^T (C M^-1 C^T)^-1 C M^-1 g   ((11a) + (11b))
    offset = -M^-1 C^T (C M^-1 C^T)^-1 h                      ((11c))
    for constraints at free waypoint k (C (m, D), h (m,)), with M^-1 g = (u - a0 (x) w) / lam and
    M^-1 E_k X = col (x) P X. Exactly (11a)-(11c) when P = I / lam and w = 0. The m x m system
    (C M^-1 C^T, positive definite for constraints of full rank) is solved by Cholesky."""
    n, D = u.shape
    m = C.shape[0]
    for j in range(n):
        for d in range(D):
            step[j, d] = -(u[j, d] - a0[j] * w[d]) / lam
            offset[j, d] = 0.0
    if m == 0:
        return
    PC = np.zeros((D, m))  # P C^T
    for d in range(D):
        for i in range(m):
            for e in range(D):
                PC[d, i] += P[d, e] * C[i, e]
    S = np.zeros((m, m))
    for i in range(m):
        for r in range(m):
            for d in range(D):
                S[i, r] += C[i, d] * PC[d, r]
            S[i, r] *= col[k]
    g = np.empty(m)
    for i in range(m):
        s = 0.0
        for d in range(D):
            s -= C[i, d] * step[k, d]  # C (M^-1 g)_k
        g[i] = s
    cholesky_in_place(S)
    y1 = np.empty(m)
    y2 = np.empty(m)
    cholesky_solve(S, g, y1)
    cholesky_solve(S, h, y2)
    v1 = np.zeros(D)
    v2 = np.zeros(D)
    for d in range(D):
        for i in range(m):
            v1[d] += PC[d, i] * y1[i]
            v2[d] += PC[d, i] * y2[i]
    for j in range(n):
        a = col[j]
        for d in range(D):
            step[j, d] += a * v1[d]
            offset[j, d] = -a * v2[d]


def _pin(prior, x0: np.ndarray, V: np.ndarray, target: np.ndarray):
    """x = x0 + A^-1 E mu with x[V] = target (E the unit columns of the waypoints V); (x, mu)."""
    if not len(V):
        return x0.copy(), np.zeros(0)
    E = np.zeros((len(x0), len(V)))
    E[V, np.arange(len(V))] = 1.0
    AinvE = prior.solve(E)
    mu = np.linalg.solve(AinvE[V], target - x0[V])
    return x0 + AinvE @ mu, mu


def _pinned_projection(prior, x0: np.ndarray, lo: float, hi: float, tol: float = 1e-12) -> np.ndarray:
    """The default limit projection (see Chomp._project_limits): every waypoint that violates a
    limit is pinned at its own value clipped to the limits, until none violates."""
    pinned = np.zeros(len(x0), bool)
    x = x0
    for _ in range(20):
        viol = (x < lo - tol) | (x > hi + tol)
        if not (viol & ~pinned).any():
            break
        pinned |= viol
        V = np.flatnonzero(pinned)
        x, _ = _pin(prior, x0, V, np.clip(x0[V], lo, hi))
    return np.clip(x, lo, hi)


def _box_projection(prior, x0: np.ndarray, lo: float, hi: float, tol: float = 1e-12) -> np.ndarray:
    """argmin (x - x0)^T A (x - x0) over lo <= x <= hi, A the prior's metric (see
    Chomp._project_limits)."""
    n = len(x0)
    pinned = np.zeros(n, np.int8)  # 0 free, -1 at lo, +1 at hi
    x = x0
    for _ in range(4 * n + 10):
        viol = ((x < lo - tol) | (x > hi + tol)) & (pinned == 0)
        if viol.any():
            pinned[viol & (x < lo)] = -1
            pinned[viol & (x > hi)] = 1
        V = np.flatnonzero(pinned)
        x, mu = _pin(prior, x0, V, np.where(pinned[V] < 0, lo, hi))
        if viol.any():
            continue
        wrong = np.flatnonzero((pinned[V] < 0) & (mu < -1e-12) | (pinned[V] > 0) & (mu > 1e-12))
        if not len(wrong):
            return np.clip(x, lo, hi)
        pinned[V[wrong[np.argmax(np.abs(mu[wrong]))]]] = 0
    from scipy.optimize import lsq_linear

    A = prior.M[np.ix_(prior.free, prior.free)]
    L = np.linalg.cholesky(A).T
    return lsq_linear(L, L @ x0, bounds=(lo, hi), method="bvls").x


def straight_line(q_start: np.ndarray, q_goal: np.ndarray, n_waypoints: int = 101) -> np.ndarray:
    """A straight line in joint space, (N, D): the usual CHOMP seed."""
    s = np.linspace(0.0, 1.0, n_waypoints)[:, None]
    return (1 - s) * np.asarray(q_start, float) + s * np.asarray(q_goal, float)
