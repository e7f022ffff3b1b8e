"""Motions between configurations that no paper equation covers: free moves and straight lines.

- :func:`free_motion`: an arm move between two configurations among obstacles (the approach from
  the robot's start, the transfers where the hand changes sides, the move to the grasp). CHOMP with
  fixed ends from a straight seed; if that ends in collision in its own model, a sampling-based
  seed (OMPL's RRTConnect, on the same sphere model) simplified and smoothed by CHOMP. Returns a
  status, never raises for a planning failure.
- :func:`cartesian_path`: the tool along a straight line (position linear, orientation by slerp)
  by IK seeded step by step, with bounded joint steps: contacts, retreats, grasp approach,
  insertion.

Both work in the optimizer's sphere model; the plan's exact checker judges every motion after.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..chomp import Chomp, ChompOptions, TransportProblem, straight_line
from ..chomp.costs import min_self_gap
from ..constants import MOTION_RESOLUTION
from ..geometry import rotation_log
from ..robot.ik import ik_path
from ..robot.model import ArmChain
from ..robot.motion import checkpoints, point_motion_bounds
from .sphere_check import SphereChecker


@dataclass
class MotionResult:
    status: str  # "success" | "in_collision" | "ik_failed" | "no_path"
    q: np.ndarray | None  # (M, D)
    reason: str = ""
    planner: str = ""  # which method produced it ("chomp", "rrtconnect+chomp", "line")

    @property
    def success(self) -> bool:
        return self.status == "success"


# An RRT's time budget counted in its work, not the clock (the same answer on any machine and any
# load): a check (a state or a motion, one callback from OMPL) costs CHECK_S, each state the sphere
# model evaluates in it STATE_S. Fitted on this machine to 12 RRTConnect runs on book_03 and book_05
# (0.05-1.0 s each, predicted within 10 %).
CHECK_S = 9.3e-6
STATE_S = 3.2e-6


def free_motion_options() -> ChompOptions:
    """CHOMP settings for free moves: the book task's obstacle terms, fixed ends."""
    return ChompOptions(iterations=120, obstacle_weight=30.0, obstacle_eps=0.08, s0=1.0, lam=20.0)


def sphere_model_clear(
    chain: ArmChain, world, q: np.ndarray, resolution: float = MOTION_RESOLUTION
) -> tuple[bool, str]:
    """Whether the motion through configurations ``q`` (M, D) is clear in the sphere model at the
    motion resolution (spheres against ``world``, the chain's self-collision pairs)."""
    qs, wps = checkpoints(np.atleast_2d(q), point_motion_bounds(chain), resolution)
    c, _ = chain.spheres(qs)
    d, _ = world.sphere_distances(c, chain.sphere_radius)
    i, s = np.unravel_index(np.argmin(d), d.shape)
    if d[i, s] < 0:
        return (
            False,
            f"{chain.sphere_names[s]} {-d[i, s] * 100:.1f} cm into an obstacle at waypoint {wps[i]:.1f}",
        )
    gap, pair = min_self_gap(chain, c)
    i = int(np.argmin(gap))
    if gap[i] < 0:
        a, b = pair[i]
        return False, f"{chain.sphere_names[a]} into {chain.sphere_names[b]} at waypoint {wps[i]:.1f}"
    return True, ""


def free_motion(
    chain: ArmChain,
    world,
    q_a: np.ndarray,
    q_b: np.ndarray,
    n_waypoints: int = 41,
    seed: int = 0,
    rrt_time: float = 1.0,
) -> MotionResult:
    """A collision-free move from q_a to q_b in the sphere model (module docstring)."""
    q_a, q_b = np.asarray(q_a, float), np.asarray(q_b, float)
    for q, what in ((q_a, "start"), (q_b, "end")):
        ok, why = sphere_model_clear(chain, world, q[None])
        if not ok:
            return MotionResult("in_collision", None, f"the {what} configuration is in collision: {why}")
    if np.abs(q_b - q_a).max() < 1e-9:
        return MotionResult("success", np.stack([q_a, q_b]), planner="none")
    ok, _ = sphere_model_clear(chain, world, np.stack([q_a, q_b]))
    if ok:  # the straight line is already clear
        return MotionResult("success", straight_line(q_a, q_b, max(3, n_waypoints // 4)), planner="line")
    problem = TransportProblem(chain, world, q_b, start_free=False)
    opt = Chomp(problem, n_waypoints, free_motion_options())
    r = opt.optimize(straight_line(q_a, q_b, n_waypoints))
    r.xi[0] = q_a
    if r.success:
        return MotionResult("success", r.xi, planner="chomp")
    seed_path = rrt_connect(SphereChecker(chain, world), q_a, q_b, time_limit=rrt_time, seed=seed)
    if seed_path is None:
        return MotionResult(
            "no_path",
            None,
            f"CHOMP {r.reason}; RRTConnect found no path in its budget (~{rrt_time:g} s of checks)",
        )
    xi0 = resample(seed_path, n_waypoints)
    r2 = opt.optimize(xi0)
    r2.xi[0] = q_a
    if r2.success:
        return MotionResult("success", r2.xi, planner="rrtconnect+chomp")
    ok, why = sphere_model_clear(chain, world, seed_path)
    if ok:
        return MotionResult("success", seed_path, planner="rrtconnect")
    return MotionResult("in_collision", None, f"CHOMP {r.reason}; after an RRTConnect seed: {r2.reason}")


def resample(path: np.ndarray, n: int) -> np.ndarray:
    """``n`` configurations evenly spaced by joint-space arc length along a polyline (M, D)."""
    path = np.asarray(path, float)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    if s[-1] <= 0:
        return np.repeat(path[:1], n, axis=0)
    t = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(t, s, path[:, d]) for d in range(path.shape[1])], 1)


def rrt_connect(
    checker,
    q_a: np.ndarray,
    q_b: np.ndarray,
    time_limit: float = 1.0,
    seed: int = 0,
    planner: str = "RRTConnect",
    step: float = 0.3,
    wall_clock: bool = False,
) -> np.ndarray | None:
    """A path (M, D) from q_a to q_b by an OMPL geometric planner (RRTConnect by default) over the
    chain's joint limits; states and motions judged by ``checker`` (a
    :class:`~pregrasp.planners.sphere_check.SphereChecker`: each motion in one batched call at the
    motion resolution); simplified by OMPL. None if the start or goal is invalid, or if none is
    found within the budget: ``time_limit`` s of this machine's work, counted from the checks and
    the states evaluated (CHECK_S, STATE_S: a deterministic budget, the same answer however loaded
    the machine is; the time limit only a 5x safety net), or, with ``wall_clock``, ``time_limit`` s
    of wall time (a planner benchmark's)."""
    from ompl import base as ob  # a required dependency: a broken install is an error, not "no path"
    from ompl import geometric as og
    from ompl import util as ou

    chain = checker.chain
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    ou.RNG.setSeed(int(seed) + 1)
    D = chain.dof
    space = ob.RealVectorStateSpace(D)
    bounds = ob.RealVectorBounds(D)
    for d in range(D):
        bounds.setLow(d, float(chain.lower[d]))
        bounds.setHigh(d, float(chain.upper[d]))
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)

    def vec(state) -> np.ndarray:
        return np.array([state[i] for i in range(D)])

    checks = [0]

    def state_valid(state) -> bool:
        checks[0] += 1
        return bool(checker.states_valid(vec(state)[None])[0])

    si.setStateValidityChecker(state_valid)

    class Motions(ob.MotionValidator):
        def checkMotion(self, s1, s2, *last):
            checks[0] += 1
            return checker.motion_valid(vec(s1), vec(s2))

    motions = Motions(si)
    si.setMotionValidator(motions)
    si.setup()
    ss = og.SimpleSetup(si)
    start, goal = si.allocState(), si.allocState()
    for d in range(D):
        start[d], goal[d] = float(q_a[d]), float(q_b[d])
    ss.setStartAndGoalStates(start, goal)
    algo = getattr(og, planner)(si)
    if hasattr(algo, "setRange"):
        algo.setRange(step)
    ss.setPlanner(algo)
    if not (checker.states_valid(np.stack([q_a, q_b]))).all():
        return None  # OMPL would spend its whole budget finding that out
    states0 = checker.states_checked

    def spent() -> bool:
        return CHECK_S * checks[0] + STATE_S * (checker.states_checked - states0) >= time_limit

    if wall_clock:
        ss.solve(float(time_limit))
    else:
        ss.solve(
            ob.plannerOrTerminationCondition(
                ob.PlannerTerminationCondition(spent),
                ob.timedPlannerTerminationCondition(5.0 * float(time_limit)),
            )
        )
    if not ss.haveExactSolutionPath():
        return None
    ss.simplifySolution()
    p = ss.getSolutionPath()
    out = np.array([vec(p.getState(i)) for i in range(p.getStateCount())])
    out[0], out[-1] = q_a, q_b
    return out


def cartesian_path(
    chain: ArmChain,
    q_start: np.ndarray,
    T_goal: np.ndarray,
    step: float = 0.005,
    max_joint_step: float = 0.1,
    T_start: np.ndarray | None = None,
) -> MotionResult:
    """The tool from its pose at ``q_start`` (or ``T_start``) to ``T_goal`` along a straight line,
    by IK seeded at each step with the previous solution; joint steps at most ``max_joint_step``."""
    q = np.asarray(q_start, float)
    T0 = chain.tool_pose(q)[0] if T_start is None else T_start
    dist = float(np.linalg.norm(T_goal[:3, 3] - T0[:3, 3]))
    rel = rotation_log(T0[:3, :3].T @ T_goal[:3, :3])
    n = max(2, int(np.ceil(max(dist / step, np.linalg.norm(rel) / 0.05))) + 1)
    ts = np.linspace(0.0, 1.0, n)[1:]
    # every step's orientation at once, slerp from T0's: R0 exp(t log(R0^T R1))
    T = np.tile(np.eye(4), (len(ts), 1, 1))
    T[:, :3, :3] = T0[:3, :3] @ Rotation.from_rotvec(ts[:, None] * rel).as_matrix()
    T[:, :3, 3] = (1 - ts)[:, None] * T0[:3, 3] + ts[:, None] * T_goal[:3, 3]
    qs, done, converged = ik_path(chain, q, T, max_joint_step)
    if done < len(ts):
        prev = qs[done - 1] if done else np.clip(q, chain.lower, chain.upper)
        why = f"a joint step of {np.abs(qs[done] - prev).max():.2f} rad" if converged else "no IK"
        return MotionResult("ik_failed", None, f"the straight tool line breaks at {ts[done]:.0%}: {why}")
    qs = np.vstack([q[None], qs])
    return MotionResult("success", qs, planner="line")


def pose_offset(T: np.ndarray, d_world: np.ndarray) -> np.ndarray:
    """T translated by a world vector."""
    out = T.copy()
    out[:3, 3] = out[:3, 3] + d_world
    return out
