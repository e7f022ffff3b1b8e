"""Time parametrization of a whole plan: each segment's path timed within the joint velocity and
acceleration limits by TOPP-RA (toppra), sampled on one fixed-rate grid, and the timed path
checked again exactly.

Why toppra: it is path-constrained. TOPP-RA (Pham and Pham 2018, "A new approach to time-optimal
path parameterization based on reachability analysis") finds the fastest timing s(t) of a given
geometric path p(s) under constraints on q' = p'(s) s' and q'' = p'(s) s'' + p''(s) s'^2, so the
robot follows the path the planner checked. A jerk-limited online generator (ruckig) is
time-optimal between waypoints but does not follow the path between them. toppra bounds velocity
and acceleration only (jerk is reported, not limited).

The path through a segment's waypoints is their shape-preserving piecewise cubic (PCHIP: Fritsch
and Carlson 1980, scipy's PchipInterpolator), parametrized by the time each step takes at the
velocity limits (a push: at the task's push speed, as planned). It is C1 and passes through every
waypoint, and between two waypoints each joint stays between its values at them (PCHIP never
overshoots), so the path stays in the box the two waypoints span, next to the straight joint-space
line the planner checked, and no joint leaves the range the waypoints keep (a cubic spline through
a push's waypoints overshot them by 0.13 rad). It is not that line, so the timed samples are
checked again on the whole robot (the pipeline's timing stage; a pushed object there follows the
hand, :func:`timed_segment`). Each segment starts and ends at rest. Limits: the URDF's velocities
and the robot file's accelerations (:mod:`pregrasp.robot.limits`), each times ``limit_scale``; every sample is
verified against them (toppra meets its constraints at its grid points; between them a sample may
exceed them slightly, and the timing is then slowed uniformly by just enough). A timing that
would last more than MAX_DURATION, or need slowing more than MAX_STRETCH, is refused (TimingError:
the plan fails at its timing stage, saying which segment).
A segment that holds an object may be slowed further, uniformly, for the grip (``retime``'s
``slowdown``: ``Task.grip_slowdown``): the time-optimal timing accelerates the held object as hard
as the joints allow (8.6-9.1 m/s^2 at the book's centre of mass in book_01's transports, seeds
0-2), which a hand holding by friction may not survive; slowed by k, its accelerations scale by
1 / k^2, so the least k with which the hand's friction cones hold the object's weight and inertia
within ``grip_margin`` of the scene's friction coefficient is one linear program on the loads as
first timed. A uniform slow-down keeps the path, keeps every velocity and acceleration within
the limits, and scales the Cartesian accelerations exactly (velocity-dependent terms included),
which lowering the acceleration limits alone does not.
A push's path parameter is its planned time, so s' <= 1 keeps the push at most at its planned speed
and s'' <= push_accel / PUSH_SPEED bounds the object's acceleration where the push starts and
stops (an extra path coordinate equal to s carries those two bounds).
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from ..constants import PUSH_SPEED
from .segments import SEGMENT_PAUSE, Segment, push_times

UNBOUNDED = 1e6  # a constraint that never binds (the path parameter of a segment that is not a push)
MAX_STRETCH = 50.0  # a segment's timing slowed more than this to meet its limits is refused
SLOWDOWN_TRIES = 4  # a slow-down asked for is asked again of the samples slowed (finite differences
# of a slowed motion's sharper peaks fall less than 1 / k^2)
MAX_DURATION = 3600.0  # s: a segment timed longer than this is refused (a push of 1 m takes 33 s)


@dataclass(frozen=True)
class TimingOptions:
    limit_scale: float = 0.9  # of every velocity and acceleration limit
    rate_hz: float = 100.0  # the motion's fixed sampling rate
    pause_s: float = SEGMENT_PAUSE  # at rest between segments
    push_accel: float = 0.1  # m/s^2: the pushed object's acceleration bound where a push starts and stops
    grip_margin: float = 0.9  # a held segment is slowed until its grasp needs at most this x mu_finger

    def __post_init__(self):
        if not 0 < self.limit_scale <= 1:
            raise ValueError(f"limit_scale is {self.limit_scale}: a fraction in (0, 1]")
        if not 0 < self.grip_margin <= 1:
            raise ValueError(f"grip_margin is {self.grip_margin}: a fraction in (0, 1]")
        if not 1 <= self.rate_hz <= 10_000:
            raise ValueError(f"rate_hz is {self.rate_hz}: a rate in [1, 10000] Hz")


@dataclass
class Samples:
    """A segment's motion on the plan's grid: times (K,) absolute, positions, velocities and
    accelerations (K, D), and the path parameter (K,) (waypoint i at ``knots[i]``)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    s: np.ndarray
    knots: np.ndarray
    hold: int = 0  # trailing rows at rest after the motion (the pause before the next segment)
    worst: tuple = (0.0, 0.0)  # the joints' largest velocity and acceleration over limit x scale
    slowdown: float = 1.0  # the uniform slow-down asked for beyond the limits' (a held object's grip)


@dataclass(frozen=True)
class TimingReport:
    options: TimingOptions
    seconds: float  # wall time of the parametrization (the checks excluded)
    duration_before_s: float
    duration_after_s: float
    worst_velocity_ratio: float  # the largest |qd| / (limit x scale) over every sample
    worst_acceleration_ratio: float
    worst_jerk: float  # rad/s^3, finite differences (not limited)

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


class TimingError(Exception):
    pass


GRID_REFINEMENTS = (2, 4, 8, 1)  # toppra's grid points per waypoint interval, tried in this order


def _knots(seg: Segment, velocity: np.ndarray) -> np.ndarray:
    q = np.atleast_2d(seg.q)
    if seg.label == "push" and "table_poses" in seg.info:
        return push_times(q, velocity, np.asarray(seg.info["table_poses"]))
    step = np.abs(np.diff(q, axis=0)) / velocity
    return np.concatenate([[0.0], np.cumsum(step.max(axis=1))])


def time_segment(
    seg: Segment,
    velocity,
    acceleration,
    dt: float,
    opts: TimingOptions,
    max_tries: int = 6,
    slowdown: float = 1.0,
) -> Samples:
    """One segment timed by TOPP-RA and sampled every ``dt`` from 0 (see the module docstring),
    slowed uniformly by at least ``slowdown`` (>= 1)."""
    import toppra.algorithm as algo

    q = np.atleast_2d(np.asarray(seg.q, float))
    knots = _knots(seg, velocity)
    keep = np.concatenate([[True], np.diff(knots) > 1e-12])
    if keep.sum() < 2:  # nothing moves: at rest for its minimum duration
        n = max(1, int(np.ceil(seg.min_duration / dt - 1e-9)))
        Q = np.repeat(q[:1], n + 1, axis=0)
        return Samples(np.arange(n + 1) * dt, Q, np.zeros_like(Q), np.zeros_like(Q), np.zeros(n + 1), knots)
    D = q.shape[1]
    push = seg.label == "push"
    v = np.append(velocity * opts.limit_scale, 1.0 if push else UNBOUNDED)
    a = np.append(acceleration * opts.limit_scale, opts.push_accel / PUSH_SPEED if push else UNBOUNDED)
    # toppra's grid: the knots and the midpoints between them; where its collocation finds the
    # path uncontrollable (a PCHIP path is only C1: its second derivative jumps at the knots,
    # where a joint leaves a limit it rested on), or its timing cannot be sampled within the limits,
    # the grid refined to quarters, then eighths, and last the knots alone. The knots alone for
    # every segment took 0.69-0.82x the time on the shipped scenes' plans but made their motions
    # up to 18 % longer (panda_book_01 79.4 -> 93.7 s, drill_01 13 %, book_02 9 %; at e5f0640).
    # Where toppra fails on every grid (its LP solver returns NaN where a joint that rested starts
    # steeply: the H2 transports of book_02, book_09 and mesh_book_01 at 941d9f8), a segment other
    # than a push is tried once more as the PCHIP path through the same waypoints at centripetal
    # knots (the square roots of their steps: Lee 1989), which bends less sharply there; a push's
    # parameter is its planned time and stays.
    params = [knots] if push else [knots, _centripetal_knots(q, velocity)]
    unsampled = None  # the last timing found that could not be sampled within the limits
    for ks in params:
        keep = np.concatenate([[True], np.diff(ks) > 1e-12])
        su, qu = ks[keep], q[keep]
        path = _pchip_path(su, np.column_stack([qu, su]))
        for parts in GRID_REFINEMENTS:
            grid = _grid(su, parts)
            # seidel: toppra's own LP solver for its two-variable stage problems (named, not probed)
            inst = algo.TOPPRA(
                list(_limit_constraints(tuple(v), tuple(a))), path, gridpoints=grid, solver_wrapper="seidel"
            )
            _, sd, _ = inst.compute_parameterization(0.0, 0.0)
            if sd is None or np.isnan(sd).any():
                continue
            try:
                return _within_limits(seg, path, grid, sd, ks, keep, D, v, a, dt, max_tries, slowdown)
            except TimingError as e:
                unsampled = e
    if unsampled is not None:
        raise unsampled
    grids = ", ".join(str(p) for p in GRID_REFINEMENTS if p > 1)
    raise TimingError(
        f"{seg.label}: TOPP-RA found no timing of the path (grids of {grids} points per interval and "
        "the knots alone" + ("" if push else ", at both knot spacings") + ")"
    )


def _grid(knots: np.ndarray, parts: int) -> np.ndarray:
    """toppra's grid: the knots and ``parts - 1`` points evenly between each two."""
    f = np.arange(1, parts) / parts
    return np.unique(np.concatenate([knots, (knots[:-1, None] + f[None] * np.diff(knots)[:, None]).ravel()]))


def _centripetal_knots(q: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """Knots at the square roots of the waypoints' steps (each at the velocity limits, as
    :func:`_knots`): the centripetal parametrization of a spline through them."""
    step = np.linalg.norm(np.diff(q, axis=0) / velocity, axis=1)
    return np.concatenate([[0.0], np.cumsum(np.sqrt(step))])


def _within_limits(seg, path, grid, sd, knots, keep, D, v, a, dt, max_tries, slowdown) -> Samples:
    """TOPP-RA's timing ``sd`` on ``grid`` sampled every ``dt``, slowed uniformly by at least
    ``slowdown`` and then by just enough for every sample to be within the limits (TimingError
    where that takes more than MAX_STRETCH or ``max_tries``). ``knots``: the waypoints' path
    parameters, ``keep`` those the path passes through (distinct)."""
    q_end, s_end = np.atleast_2d(np.asarray(seg.q, float))[keep][-1], knots[keep][-1]
    stretch = float(slowdown)
    for _ in range(max_tries):
        try:
            X, Xd, Xdd, ts, k = _sample(path, grid, sd, dt, seg.min_duration, stretch)
        except TimingError as e:
            raise TimingError(f"{seg.label}: {e}") from None
        X[-1] = np.append(q_end, s_end)  # the end exactly (the path ends there)
        rv, ra = _worst_ratio(X, Xd, Xdd, dt, v, a)
        if max(rv, ra) <= 1.0 + 1e-9:
            joints = _worst_ratio(X[:, :D], Xd[:, :D], Xdd[:, :D], dt, v[:D], a[:D])  # the report's
            return Samples(
                ts, X[:, :D], Xd[:, :D], Xdd[:, :D], X[:, D], knots, worst=joints, slowdown=float(slowdown)
            )
        # between toppra's grid points a sample exceeds a limit: the same timing, slowed uniformly
        # (velocities scale by 1 / f, accelerations by 1 / f^2)
        stretch = k * max(rv, np.sqrt(ra)) * (1 + 1e-6)
        if stretch > MAX_STRETCH:  # the grid misses what the path does between its points
            raise TimingError(
                f"{seg.label}: between TOPP-RA's grid points the timed path exceeds the limits "
                f"x{max(rv, ra):.3g}; slowing it {stretch:.3g}x (more than {MAX_STRETCH:g}x) is refused"
            )
    raise TimingError(
        f"{seg.label}: no timing within the limits after {max_tries} tries (x{max(rv, ra):.3f})"
    )


@functools.lru_cache(maxsize=64)
def _limit_constraints(v: tuple, a: tuple) -> tuple:
    """toppra's joint velocity and acceleration constraints for limits ``v`` and ``a`` (symmetric),
    made once per limits: they hold no path (toppra evaluates them on the path it is given), and
    making one formats its limits into a string, a quarter of a plan's timing when made per
    segment."""
    import toppra.constraint as constraint

    v, a = np.array(v), np.array(a)
    return (
        constraint.JointVelocityConstraint(np.stack([-v, v], 1)),
        constraint.JointAccelerationConstraint(np.stack([-a, a], 1)),
    )


def _pchip_path(s: np.ndarray, X: np.ndarray):
    """A PCHIP path as toppra's geometric path (its AbstractGeometricPath gives eval, evald, evaldd
    and waypoints from the call)."""
    from scipy.interpolate import PchipInterpolator
    from toppra.interpolator import AbstractGeometricPath

    class Pchip(AbstractGeometricPath):
        def __init__(self):
            p = PchipInterpolator(s, X, axis=0)
            self._p = (p, p.derivative(1), p.derivative(2))

        def __call__(self, path_positions, order: int = 0):
            return self._p[order](path_positions)

        @property
        def dof(self) -> int:
            return X.shape[1]

        @property
        def path_interval(self):
            return np.array([s[0], s[-1]])

    return Pchip()


def _sample(path, grid: np.ndarray, sd: np.ndarray, dt: float, min_duration: float, stretch: float = 1.0):
    """The timing TOPP-RA found (s' at its grid points, s'' constant between them: toppra's
    ParametrizeConstAccel), slowed uniformly by at least ``stretch``, to end on the ``dt`` grid and
    to last at least ``min_duration``, sampled every ``dt``: positions, velocities, accelerations
    (K, n), times, and the slow-down factor k >= stretch used."""
    ds = np.diff(grid)
    u = (sd[1:] ** 2 - sd[:-1] ** 2) / (2 * ds)  # s'' on each interval
    t_grid = np.concatenate([[0.0], np.cumsum(2 * ds / np.maximum(sd[1:] + sd[:-1], 1e-12))])
    T = float(t_grid[-1])
    if not T * stretch <= MAX_DURATION:  # (nan too) its speed vanishes inside the path
        raise TimingError(
            f"TOPP-RA's timing of the path lasts {T * stretch:.3g} s (more than {MAX_DURATION:g} s)"
        )
    n = max(1, int(np.ceil(max(T * stretch, min_duration) / dt - 1e-9)))
    k = n * dt / T  # >= 1: the same timing, slowed by k
    ts = np.arange(n + 1) * dt
    tau = np.minimum(ts / k, T)
    i = np.clip(np.searchsorted(t_grid, tau, side="right") - 1, 0, len(ds) - 1)
    h = tau - t_grid[i]
    s = np.minimum(grid[i] + sd[i] * h + 0.5 * u[i] * h**2, grid[-1])
    sdot = (sd[i] + u[i] * h) / k
    sddot = u[i] / k**2
    P1 = path(s, 1)
    return path(s), P1 * sdot[:, None], P1 * sddot[:, None] + path(s, 2) * sdot[:, None] ** 2, ts, k


def _worst_ratio(X, Xd, Xdd, dt, v, a) -> tuple[float, float]:
    """The largest excess over the velocity and the acceleration limits, of the stated derivatives
    and of the samples' finite differences (what a controller reading the positions sees)."""
    rv, ra = float(np.max(np.abs(Xd) / v)), float(np.max(np.abs(Xdd) / a))
    if len(X) > 1:
        rv = max(rv, float(np.max(np.abs(np.diff(X, axis=0)) / dt / v)))
    if len(X) > 2:
        ra = max(ra, float(np.max(np.abs(np.diff(X, 2, axis=0)) / dt**2 / a)))
    return rv, ra


def retime(
    segments: list[Segment], chains: dict, opts: TimingOptions = TimingOptions(), slowdown=None
) -> TimingReport:
    """Time every segment (in place): its ``samples`` on one grid of ``opts.rate_hz`` over the
    whole plan, a pause at rest after each, and its waypoints' ``times`` where the timed path passes
    them. ``chains``: each segment group's ArmChain (velocity, acceleration limits). ``slowdown``:
    where given, ``slowdown(seg, samples)`` says by how much more (>= 1) a segment timed within
    the limits must be slowed uniformly (a held object's grip: ``Task.grip_slowdown``); the
    segment is then timed again so, and asked again, at most SLOWDOWN_TRIES times."""
    import time

    t_start = time.perf_counter()
    dt = 1.0 / opts.rate_hz
    before = float(segments[-1].times[-1] - segments[0].times[0]) if segments[0].times is not None else 0.0
    t0, vmax, amax, jerk = 0.0, 0.0, 0.0, 0.0
    pause = int(round(opts.pause_s / dt))
    for seg in segments:
        chain = chains[seg.group]
        S = time_segment(seg, chain.velocity, chain.acceleration, dt, opts)
        k = 1.0
        for _ in range(SLOWDOWN_TRIES if slowdown is not None else 0):
            more = float(slowdown(seg, S))  # asked of the samples as timed: 1 where they do
            if more <= 1.0:
                break
            k *= more
            S = time_segment(seg, chain.velocity, chain.acceleration, dt, opts, slowdown=k)
        vmax, amax = max(vmax, S.worst[0]), max(amax, S.worst[1])
        if len(S.q) > 3:
            jerk = max(jerk, float(np.max(np.abs(np.diff(S.q, 3, axis=0))) / dt**3))
        # the waypoints' times: where the timed path's parameter reaches their knots
        moved = S.s[-1] > 0
        rel = np.interp(S.knots, S.s, S.t) if moved else np.linspace(0, S.t[-1], len(S.knots))
        seg.times = _strictly_increasing(t0 + rel)
        n = len(S.t)
        S.t = t0 + np.arange(n + pause) * dt
        S.q = np.concatenate([S.q, np.repeat(S.q[-1:], pause, axis=0)])
        S.qd = np.concatenate([S.qd, np.zeros((pause, S.qd.shape[1]))])
        S.qdd = np.concatenate([S.qdd, np.zeros((pause, S.qdd.shape[1]))])
        S.s = np.concatenate([S.s, np.full(pause, S.s[-1])])
        S.hold = pause
        seg.samples = S
        t0 = float(S.t[-1]) + dt
    after = float(segments[-1].samples.t[-1 - segments[-1].samples.hold] - segments[0].samples.t[0])
    return TimingReport(opts, time.perf_counter() - t_start, before, after, vmax, amax, jerk)


def _strictly_increasing(t: np.ndarray) -> np.ndarray:
    """Waypoint times with repeated waypoints (the same time) spread a microsecond apart."""
    t = np.asarray(t, float).copy()
    for i in range(1, len(t)):
        if t[i] <= t[i - 1]:
            t[i] = t[i - 1] + 1e-6
    return t


def _lerp_poses(knots, T, s) -> np.ndarray:
    """Poses (M, 4, 4) at ``knots`` interpolated at ``s``: translation linearly, rotation by slerp."""
    s = np.clip(s, knots[0], knots[-1])
    out = np.tile(np.eye(4), (len(s), 1, 1))
    for a in range(3):
        out[:, a, 3] = np.interp(s, knots, T[:, a, 3])
    out[:, :3, :3] = Slerp(knots, Rotation.from_matrix(T[:, :3, :3]))(s).as_matrix()
    return out


def follow_tool(knots, T_tool, T_object, s, T_tool_at_s) -> np.ndarray:
    """A pushed object's poses (K, 4, 4) at ``s`` (K,) between the knots where its world poses
    T_object and the tool's T_tool (M, 4, 4) are known: its pose relative to the tool interpolated
    and carried by the tool (T_tool_at_s), in the support's plane only (the world's x, y and yaw;
    height, roll and pitch stay those of the world poses interpolated), so the object moves with
    the hand that pushes it and stays on the table it slides on."""
    W = _lerp_poses(knots, T_object, s)
    F = T_tool_at_s @ _lerp_poses(knots, np.linalg.inv(T_tool) @ T_object, s)
    dyaw = np.arctan2(F[:, 1, 0], F[:, 0, 0]) - np.arctan2(W[:, 1, 0], W[:, 0, 0])
    c, si = np.cos(dyaw), np.sin(dyaw)
    Rz = np.zeros((len(dyaw), 3, 3))
    Rz[:, 0, 0], Rz[:, 0, 1], Rz[:, 1, 0], Rz[:, 1, 1], Rz[:, 2, 2] = c, -si, si, c, 1.0
    out = W.copy()
    out[:, :3, :3] = Rz @ W[:, :3, :3]
    out[:, :2, 3] = F[:, :2, 3]
    return out


def timed_segment(seg: Segment, chain) -> Segment:
    """The segment as its timed samples (the pause excluded): the configurations a controller is
    sent, for the exact check. A pushed object follows the hand (``chain``'s tool): its pose
    relative to the tool, known at the waypoints, is interpolated in time between theirs, so
    where the timed path leaves the straight line between two waypoints the object moves with the
    hand that pushes it rather than the hand moving into it."""
    S = seg.samples
    m = len(S.t) - S.hold
    poses = seg.object_poses
    if seg.object_mode == "pushed" and poses is not None and len(poses) > 1:
        T_tool = chain.tool_pose(np.atleast_2d(seg.q))
        poses = follow_tool(
            np.asarray(seg.times), T_tool, np.asarray(poses), S.t[:m], chain.tool_pose(S.q[:m])
        )
    return dataclasses.replace(
        seg, q=S.q[:m], object_poses=poses, times=S.t[:m], validation=None, samples=None, dense=True
    )
