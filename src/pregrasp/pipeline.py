"""The planning pipeline: any algorithm (:mod:`pregrasp.algorithms`) over any task
(:mod:`pregrasp.tasks`), as MoveIt's pipeline runs a planner between request adapters: the
algorithm's seed, the transport (CHOMP, optionally from an OMPL seed), its exact check, the
reconfiguration to the grasp's object pose, and the rest of the motion.

A plan is the whole motion, as labelled segments (:mod:`pregrasp.planners.segments`): the motion
the task's reconfiguration model realises (approach, push or slide, transfers, grasp), the
transport, and the goal's segments (insertion, release). ``status: success`` means every segment
passed the exact whole-robot checker (:mod:`pregrasp.planners.validate`: URDF primitives and scene
boxes, coal, at the checker's motion resolution), the segments join without a jump, and the
reconfiguration ends where the grasp begins. Otherwise the result names the stage, the first
failing segment, its waypoint and the pair.

Total cost = transport cost (CHOMP smoothness + obstacle terms, unweighted by alpha) +
alpha * u_R*(o_tau), u_R* in metres (of the push path or slide actually planned).
"""

from __future__ import annotations

import dataclasses
import time
import zlib

import numpy as np

from . import algorithms
from .chomp import Chomp
from .errors import PregraspInputError
from .planners.motion import resample, rrt_connect
from .planners.result import PlanResult, PlanStatus, Stage, StageError
from .planners.segments import Segment, continuity_error, idle_error, stitch_times, time_parametrize
from .planners.timing import TimingError, retime, timed_segment
from .tasks import Task, TaskCache

# how a transport is seeded: the paper's straight line; an OMPL RRTConnect path in the optimizer's
# sphere model (simplified, resampled); or "auto": the straight line, and if CHOMP ends in
# collision in its own model, once more from an RRTConnect seed
SEED_PLANNERS = ("straight", "rrtconnect", "auto")


def optimize(task: Task, algorithm: str, alpha: float, xi0: np.ndarray, iterations: int = 150, **options):
    """One CHOMP run of an algorithm from a seed trajectory (the task's start problem and CHOMP
    settings; ``options`` override ChompOptions fields, e.g. a callback); returns the ChompResult."""
    if algorithm not in task.facts.algorithms:
        raise PregraspInputError(
            None, "algorithm", f"is {algorithm!r}", "one of " + ", ".join(task.facts.algorithms)
        )
    free, constraints, start_cost = algorithms.get(algorithm).start_problem(task, xi0)
    prob = task.problem(free, constraints, start_cost)
    return Chomp(prob, len(xi0), task.chomp_options(alpha, iterations, **options)).optimize(xi0)


def ompl_planner(name: str) -> str:
    """The OMPL geometric planner called ``name`` (any case: "rrtconnect" -> "RRTConnect");
    PregraspInputError naming the known ones otherwise."""
    from ompl import geometric as og  # a required dependency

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


def rrt_transport(
    task: Task,
    q_start: np.ndarray,
    seed: int,
    time_limit: float = 1.0,
    planner: str = "RRTConnect",
    wall_clock: bool = False,
) -> tuple[np.ndarray | None, str]:
    """A transport by a sampling-based planner alone: the object lifted straight up from q_start
    (:meth:`Task.lift`), then OMPL's ``planner`` to the task's goal, every state and motion clear
    in the optimizer's sphere model with the held object (its spheres ignoring the table, its
    lowest points never below the table top minus the contact depth), simplified by OMPL; its
    budget as :func:`~pregrasp.planners.motion.rrt_connect`'s. (path (M, D) or None, why not)."""
    up = task.lift(q_start)
    if up is None:
        return None, "the object cannot be lifted straight up clear"
    path = rrt_connect(
        task.rrt_checker(lifted=True),
        up[-1],
        task.goal_q,
        time_limit=time_limit,
        seed=seed,
        planner=planner,
        wall_clock=wall_clock,
    )
    if path is None:
        return None, f"{planner} found no path in {time_limit:g} s"
    return np.concatenate([up, path[1:]]), ""


def transport(
    task: Task,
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
    cache: TaskCache | None = None,
) -> PlanResult:
    """Plan a scene's task with one algorithm. ``scene``: a Scene, a shipped scene's name, a scene
    file, or a Task already built. ``start`` chooses the seed trajectory's first configuration:
    "sampled" (on the constraint surface, from ``seed``) or "optimum" (the grasp at argmin u_R*,
    the reconfiguration-informed seed). With ``follow_arm`` False only the transport and the
    reconfiguration are planned and checked: the status is then "candidate", never "success".
    Given a scene, the task is built for this call, or taken from ``cache`` (a TaskCache the
    caller holds) when given. Never raises for a planning failure."""
    t0 = time.perf_counter()
    name = getattr(scene, "name", None) or getattr(getattr(scene, "scene", None), "name", str(scene))
    whole = isinstance(seed, int | np.integer) and not isinstance(seed, bool)
    res = PlanResult(
        PlanStatus.FAILED, Stage.INPUT, "", name, algorithm, float(alpha), int(seed) if whole else -1
    )
    if not whole or seed < 0:
        res.reason = f"seed must be a whole number >= 0 (it numbers the sampled starts), got {seed!r}"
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
    if algorithm not in algorithms.REGISTRY:
        res.reason = f"unknown algorithm {algorithm!r}; expected one of {', '.join(algorithms.names())}"
        return res
    alg = algorithms.get(algorithm)
    try:
        task = scene if isinstance(scene, Task) else (cache if cache is not None else TaskCache(1)).get(scene)
    except StageError as e:
        res.stage, res.reason = e.stage, e.reason
        if e.evidence is not None:  # a task that cannot be built bars every algorithm
            res.status, res.info["evidence"] = PlanStatus.INFEASIBLE, e.evidence
        return res
    except PregraspInputError as e:  # a scene that does not load, or a Scene that fails its checks
        res.reason = str(e)
        return res
    if algorithm not in task.facts.algorithms:
        res.reason = (
            f"the {task.kind} task does not offer {algorithm!r}; it offers "
            + ", ".join(task.facts.algorithms)
            + f" ({task.facts.source})"
        )
        return res
    res.scene = task.scene.name
    res.arm = task.scene.arm
    res.joint_names = task.chain.joint_names
    res.timings.update({k: v for k, v in task.timings.items() if k != "task_s"})
    if alg.uses_start_set:  # no plan can exist: say so, with the evidence
        evidence = task.infeasibility()
        if evidence is not None:
            res.status, res.stage, res.reason = (
                PlanStatus.INFEASIBLE,
                Stage(evidence["stage"]),
                evidence["reason"],
            )
            res.info["evidence"] = evidence
            return res
    # -- seed trajectory -----------------------------------------------------------------------
    t1 = time.perf_counter()
    task = task.view(alg.grasp(task, seed, start))  # the run holds one grasp of the set throughout
    res.grasp, res.T_tool_object = task.grasp.to_dict(), task.T_g
    res.grasp["set_size"] = len(task.views)
    res.T_world_object_goal = task.scene.goal.T_world_object @ task.grasp.T_object_goal
    xi0, why = alg.seed(task, seed, start, n_waypoints)
    res.timings["seed_s"] = time.perf_counter() - t1
    if xi0 is None:
        res.stage, res.reason = Stage.GRASP, why
        return res
    t2 = time.perf_counter()
    r, info = transport(task, algorithm, alpha, xi0, seed, iterations, seed_planner)
    res.seed_digest = f"{zlib.crc32(np.round(info.pop('seed'), 9).tobytes()):08x}" if "seed" in info else ""
    res.info = info
    if task.arms_tried:  # the grasping arm was chosen (tasks.task_for)
        res.info["grasping_arms"] = task.arms_tried
    res.timings["optimize_s"] = time.perf_counter() - t2
    if r is None:
        res.stage, res.reason = Stage.TRANSPORT, info["reason"]
        return res
    res.chomp_status, res.iterations = r.status, r.iterations
    res.transport = r.xi
    res.transport_times = time_parametrize(r.xi, task.chain.velocity)
    if not r.success:
        res.stage, res.reason = Stage.TRANSPORT, f"CHOMP {r.status}: {r.reason}"
        if r.penetration is not None:
            res.failure = {"segment": "transport", **r.penetration.__dict__}
        return res
    return finish(task, res, r.xi, r.costs, alpha, follow_arm, t0)


def _fail(res: PlanResult, stage: str, reason: str, t0: float, **failure) -> PlanResult:
    res.status, res.stage, res.reason = PlanStatus.FAILED, Stage(stage), reason
    res.failure = failure
    res.timings["total_s"] = time.perf_counter() - t0
    return res


def _transport_costs(res: PlanResult, costs: dict) -> None:
    """The transport's cost terms (CHOMP's breakdown) into the plan's costs."""
    res.costs.update(
        transport=float(costs["smoothness"] + costs["obstacle"] + costs["self_collision"]),
        smoothness=float(costs["smoothness"]),
        obstacle=float(costs["obstacle"]),
        self_collision=float(costs["self_collision"]),
    )


def _grasp_at(task: Task, res: PlanResult, xi: np.ndarray) -> np.ndarray:
    pose = task.object_pose_of(xi[0])
    res.object_pose, res.transport = pose, xi
    res.T_world_tool_grasp = task.chain.tool_pose(xi[0])[0]
    return pose


def finish(
    task: Task,
    res: PlanResult,
    xi: np.ndarray,
    chomp_costs: dict,
    alpha: float,
    follow_arm: bool,
    t0: float,
) -> PlanResult:
    """Verification and the rest of the motion for an optimized transport ``xi`` whose CHOMP term
    breakdown is ``chomp_costs`` (a ChompResult's ``costs``), in three stages, each of which may
    end the plan: the transport's exact check (:func:`_check_transport`), the reconfiguration to
    exactly o_tau (:func:`_reconfigure`), and with ``follow_arm`` every other segment
    (:func:`_whole_motion`). Shared by plan and the benchmark's final check."""
    pose = _grasp_at(task, res, xi)
    res.costs = {"reconfiguration_m": float("inf"), "total": float("inf")}
    _transport_costs(res, chomp_costs)
    res.costs["constraint_violation"] = float(chomp_costs["constraint_violation"])
    transport = Segment("transport", xi, "held", None, task.transport_contacts)
    failed = _check_transport(task, res, transport, t0)
    if failed is not None:
        return failed
    reached = _reconfigure(task, res, xi, pose, alpha, transport, t0)
    if isinstance(reached, PlanResult):
        return reached
    xi, pose, transport = reached
    if not follow_arm:
        res.status, res.stage, res.reason = (
            PlanStatus.CANDIDATE,
            Stage.DONE,
            "transport and reconfiguration checked; arm not planned",
        )
        res.timings["total_s"] = time.perf_counter() - t0
        return res
    return _whole_motion(task, res, xi, pose, transport, alpha, t0)


def _check_transport(task: Task, res: PlanResult, transport: Segment, t0: float) -> PlanResult | None:
    """The transport's exact check and the task's own (the drill's motor limits): the failed plan,
    or None when both pass."""
    t3 = time.perf_counter()
    rep = task.check(transport)
    res.validation = rep
    res.timings["validate_s"] = time.perf_counter() - t3
    if not rep.ok:
        v = rep.violation or rep.worst
        return _fail(
            res,
            Stage.VALIDATION,
            f"transport: {rep.reason}",
            t0,
            segment="transport",
            **({} if v is None else v.to_dict()),
        )
    bad = task.verify_transport(transport.q)
    if bad is not None:
        return _fail(res, bad[0], bad[1], t0, segment="transport")
    return None


def _reconfigure(task: Task, res: PlanResult, xi, pose, alpha: float, transport: Segment, t0: float):
    """The reconfiguration, to exactly the grasp's object pose; where it cannot reach it, o_tau
    moves to the nearest pose it reaches (the task's candidates) and the transport is re-optimized
    there. (xi, pose, transport segment) as they then are, or the failed plan."""
    t4 = time.perf_counter()
    u, path = task.reconfiguration(pose)
    if not np.isfinite(u):
        snapped = snap_transport(task, xi, alpha)
        if snapped is None:
            res.timings["reconfiguration_s"] = time.perf_counter() - t4
            stage, reason, failure = task.unreachable(pose)
            return _fail(res, stage, reason, t0, **failure)
        xi, chomp_costs, transport, u, path = snapped
        res.info["snapped"] = {
            "from": np.round(pose, 4).tolist(),
            "to": np.round(task.object_pose_of(xi[0]), 4).tolist(),
        }
        pose = _grasp_at(task, res, xi)
        res.validation = transport.validation
        _transport_costs(res, chomp_costs)
    res.timings["reconfiguration_s"] = time.perf_counter() - t4
    res.costs["reconfiguration_m"] = float(u)
    res.costs["total"] = float(res.costs["transport"] + alpha * u)
    res.push_path = path
    return xi, pose, transport


def _whole_motion(task: Task, res: PlanResult, xi, pose, transport: Segment, alpha: float, t0: float):
    """The motion before the transport (the pushing arm or the slide, the grasp), the transport
    and the goal's segments, joined and timed: the successful plan, or the failed one."""
    t5 = time.perf_counter()
    real = task.realise(pose, xi, res)
    res.timings["arm_follow_s"] = time.perf_counter() - t5
    if real.path is not None:
        res.push_path = real.path
    if not real.success:
        return _fail(res, real.stage, real.reason, t0, **real.failure)
    res.costs["reconfiguration_m"] = float(real.cost)
    res.costs["total"] = float(res.costs["transport"] + alpha * real.cost)
    if "arm_q" in real.extra:
        res.push_arm = real.extra["arm_q"]
    # the goal's segments are shared by every plan of the task: each plan times its own copies
    segments = task.with_hand(
        [*real.segments, transport, *(dataclasses.replace(p) for p in task.goal.segments)]
    )
    for seg in segments:  # the hand's closing and opening, checked where the arm then is
        if seg.validation is None:
            v = task.check(seg)
            if not v.ok:
                stage = Stage.GRASP if seg.label == "close" else Stage.PLACEMENT
                fail = {} if v.violation is None else v.violation.to_dict()
                return _fail(res, stage, f"the hand's {seg.label}: {v.reason}", t0, segment=seg.label, **fail)
    groups = task.groups()
    starts = {g: q for g, (_, q) in groups.items()}
    jump, at = continuity_error(segments, starts)
    if jump > 1e-6:
        before = next(
            (s.label for s in reversed(segments[:at]) if s.group == segments[at].group), "the start"
        )
        return _fail(
            res,
            Stage.VALIDATION,
            f"segments {before} and {segments[at].label} do not join: a {jump:.3f} rad jump",
            t0,
            segment=segments[at].label,
        )
    away, at, who = idle_error(segments, starts, task.hand_expected)
    if away > 1e-6:  # the exact checks held every other group at its start (the hand: open or closed)
        return _fail(
            res,
            Stage.VALIDATION,
            f"{who or task.scene.arm} is {away:.3f} rad from its start while {segments[at].label} moves "
            f"{segments[at].group or task.scene.arm}",
            t0,
            segment=segments[at].label,
        )
    stitch_times(segments, task.velocities())  # the waypoints at the velocity limits: "before"
    chains = {g: chain for g, (chain, _) in task.groups().items()}
    try:
        report = retime(segments, chains, task.timing, task.grip_slowdown)
    except TimingError as e:
        return _fail(res, Stage.TIMING, str(e), t0)
    t_check = time.perf_counter()
    for seg in segments:  # the timed motion (a spline through the waypoints) checked again
        v = task.check_group(timed_segment(seg, chains[seg.group]))
        if not v.ok:
            return _fail(
                res,
                Stage.TIMING,
                f"the timed {seg.label} (a PCHIP curve through its checked waypoints) fails the exact "
                f"check: {v.reason}",
                t0,
                segment=seg.label,
            )
    res.timings["timing_check_s"] = time.perf_counter() - t_check  # (the grasp's quality not in it)
    quality = task.grasp_quality(segments)
    if quality is not None:
        res.grasp["hand"] = quality
    res.timings["timing_s"] = report.seconds
    res.timing = report
    res.segments = segments
    res.transport_times = transport.times.copy()
    res.status, res.stage, res.reason = PlanStatus.SUCCESS, Stage.DONE, ""
    res.timings["total_s"] = time.perf_counter() - t0
    return res


def complete(task: Task, candidate: PlanResult) -> PlanResult:
    """The whole plan of a candidate (a :func:`plan` run with ``follow_arm`` False, status
    "candidate"): :func:`finish` with every segment, from the candidate's transport and its CHOMP
    cost terms, on the task of the candidate's grasp (``task.view``). Returns the candidate,
    completed (or failed at the stage that failed)."""
    if candidate.grasp:
        task = task.view(candidate.grasp["index"])
    terms = {
        k: candidate.costs[k] for k in ("smoothness", "obstacle", "self_collision", "constraint_violation")
    }
    return finish(task, candidate, candidate.transport, terms, candidate.alpha, True, time.perf_counter())


def snap_transport(task: Task, xi: np.ndarray, alpha: float):
    """When the reconfiguration cannot reach o_tau exactly: the task's nearest poses it reaches
    (:meth:`Task.snap_candidates`), each with a grasp IK seeded at xi[0]; the transport
    re-optimized from that exact start (fixed), checked in its own model and exactly. Returns
    (xi, costs, transport segment, u_R*, path) of the first that works, or None."""
    for p in task.snap_candidates(task.object_pose_of(xi[0])):
        r = task.grasp_ik(p, seed=0, q_seed=xi[0])
        if not r.success:
            continue
        s = np.linspace(1.0, 0.0, len(xi))[:, None]
        xi0 = xi + s * (r.q - xi[0])  # the old transport, bent to start at the new grasp
        xi0 = np.clip(xi0, task.chain.lower, task.chain.upper)
        out = Chomp(task.problem(False), len(xi0), task.chomp_options(alpha, 120)).optimize(xi0)
        if not out.success:
            continue
        seg = Segment("transport", out.xi, "held", None, task.transport_contacts)
        if not task.check(seg).ok:
            continue
        u, path = task.reconfiguration(p)
        if np.isfinite(u):
            return out.xi, out.costs, seg, u, path
    return None
