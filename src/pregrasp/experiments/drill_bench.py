"""The drill experiment (paper Sec. VI-B): torque-aware reconfiguration before a lift.

For random start poses of the drill (seeded, from the reachable set: poses with a grasp IK), the
lift without reconfiguration (the drill stays where it lies: ``fixed_start`` from the least-loaded
grasp, and ``posture``, the grasp posture optimized in the arm's null space) is compared with the
lift after reconfiguration (``reconfiguration``: CHOMP frees the start on the table plane under
the start cost beta_f u_f + beta_d u_d (16)) with our u_f (motor loads, the arm's weight
included), with beta_f = 0 (an ablation) and with the paper's (17). Every run goes through the
same planner functions as ``pregrasp plan`` (:mod:`pregrasp.pipeline`) on the drill
task (:class:`~pregrasp.tasks.drill.DrillTask`), and every lift is checked at every waypoint
against the motors' continuous torques through the WAM's transmissions (data/robots/
wam_drives.yaml) and for collisions (coal). The figure is :mod:`pregrasp.viz.drill`'s, the report
:mod:`.drill_report`'s.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..chomp import Chomp, ChompOptions, straight_line
from ..drill.torque import torque_cost, torque_cost_fd
from ..errors import PregraspInputError
from ..geometry import wrap_angle
from ..io import append_jsonl, dumps_json, write_text_atomic
from ..pipeline import optimize
from ..planners.result import StageError
from ..planners.segments import Segment
from ..robot.held import grasp_tool_pose
from ..robot.ik import solve_ik
from ..scene.scene import load_scene
from ..tasks import DrillTask
from .timing import paired_timing

ITERATIONS = 100
N_WAYPOINTS = 101
# The reconfigurations the benchmark compares, as (beta_f, beta_d, rho): ours; the same with
# beta_f = 0 (an ablation: the free start and u_d alone, no torque cost); the paper's (17), whose
# u_f is in N^2 m^2 (order 10^3) rather than squared loads (order 1); and ours and the ablation again
# with the drill's turns priced in u_d (rho = 1 m per rad), so that the turn the smoothness otherwise
# gets for nothing costs as much as a slide.
VARIANTS = {
    "ours": (1.0, 10.0, 0.0),
    "distance_only": (0.0, 10.0, 0.0),
    "paper": (1.0, 1000.0, 0.0),
    "ours_turn": (1.0, 100.0, 1.0),
    "distance_only_turn": (0.0, 100.0, 1.0),
}


def drill_tasks(scene="drill_01", mass=None) -> dict:
    """The drill task with each variant's weights (the paper's with its u_f (17)), by variant name;
    "ours" also serves the lifts without reconfiguration."""
    s = load_scene(scene)
    try:
        ours = DrillTask(s, mass=mass)
    except StageError as e:  # the benchmark cannot run at all: the scene is what is wrong
        raise PregraspInputError(s.source, "task.pose", e.reason, "a goal pose the arm reaches") from None
    paper = DrillTask(s, mass=mass, paper_cost=True)
    return {k: (paper if k == "paper" else ours).with_weights(w) for k, w in VARIANTS.items()}


def start_poses(task: DrillTask, n: int, seed: int):
    """``n`` random drill poses on the far part of the table (x > 0.1 m, table frame: the drill
    "must be pulled close"), heading within +-0.8 rad, each with its least-loaded grasp."""
    rng = np.random.default_rng(seed)
    half = task.scene.table.size / 2 - 0.05
    out = []
    while len(out) < n:
        p = np.array([rng.uniform(0.1, half[0]), rng.uniform(-half[1], half[1]), rng.uniform(-0.8, 0.8)])
        q = task.least_loaded_grasp(p, int(rng.integers(1 << 30)))
        if q is not None:
            out.append((p, q))
    return out


def run(task: DrillTask, algorithm: str, q0, record=None):
    """One lift of ``algorithm`` from the grasp q0 (the drill lying there): 100 CHOMP iterations
    from the straight line to the goal, through the planners' :func:`optimize`."""
    t = task.with_rest(q0)
    xi0 = straight_line(q0, t.goal_q, N_WAYPOINTS)
    return optimize(t, algorithm, 1.0, xi0, ITERATIONS, **({"callback": record} if record else {}))


def evaluate(task: DrillTask, result, q0) -> dict:
    """One lift: CHOMP's status, motor loads along it, collisions (coal) and the slide before it."""
    ok, load, waypoint, motor = task.worst_load(result.xi)
    report = task.check(Segment("transport", result.xi, "held", None, task.transport_contacts))
    p0, p1 = task.object_pose_of(q0), task.object_pose_of(result.xi[0])
    return {
        "status": result.status,
        "feasible": ok,
        "load": load,
        "waypoint": waypoint,
        "motor": motor,
        "collision_free": report.ok,
        "collision": report.reason,
        "end_pose": p1.tolist(),
        "moved_m": float(np.linalg.norm(task.com_position(result.xi[0]) - task.com_position(q0))),
        "turned_rad": float(abs(wrap_angle(p1[2] - p0[2]))),
        "constraint_violation": result.costs.get("constraint_violation", 0.0),
        "time_s": result.elapsed,
    }


def lifts(tasks: dict, q0, variants) -> dict:
    """The evaluated lifts from one start. Without reconfiguration: from the grasp as found
    (``as_grasped``: fixed start), from the grasp posture optimized in the arm's null space
    (``posture``), and the better (lower worst load) of the two, the baseline (``without``). Then
    each reconfiguration variant. Every lift is evaluated in the full torque model ("ours")."""
    ours = tasks["ours"]
    out = {
        "as_grasped": evaluate(ours, run(ours, "fixed_start", q0), q0),
        "posture": evaluate(ours, run(ours, "posture", q0), q0),
    }
    out["without"] = min(out["as_grasped"], out["posture"], key=lambda e: e["load"])
    for name in variants:
        out[name] = evaluate(ours, run(tasks[name], "reconfiguration", q0), q0)
    return out


def counts(rows, variants) -> dict:
    """Starts over a limit without reconfiguration (each way, and the baseline: both ways), and per
    variant those it makes feasible (fixed) and the feasible ones it makes infeasible (broken)."""
    out = {f"infeasible_{k}": sum(not r[k]["feasible"] for r in rows) for k in ("as_grasped", "posture")}
    out["infeasible_without"] = sum(not r["without"]["feasible"] for r in rows)
    for k in variants:
        out[f"fixed_{k}"] = sum((not r["without"]["feasible"]) and r[k]["feasible"] for r in rows)
        out[f"broken_{k}"] = sum(r["without"]["feasible"] and not r[k]["feasible"] for r in rows)
    return out


def mass_counts(scene, mass: float, n_starts: int, seed: int, progress: bool) -> dict:
    """The feasibility counts for a heavier drill: the same start poses, every variant but the
    paper's."""
    tasks = drill_tasks(scene, mass)
    variants = [k for k in VARIANTS if k != "paper"]
    rows = [lifts(tasks, q0, variants) for _, q0 in start_poses(tasks["ours"], n_starts, seed)]
    ours = tasks["ours"]
    out = {"mass": mass, "goal_load": ours.worst_load(ours.goal_q)[1], **counts(rows, variants)}
    if progress:
        print(
            f"{mass:g} kg: {out['infeasible_without']} over a limit without reconfiguration; fixed "
            + ", ".join(f"{out[f'fixed_{k}']} ({k})" for k in variants)
        )
    return out


def gradient_check(tasks: dict, starts, repeats: int = 20) -> dict:
    """Exact (kinematic Hessian) against finite-difference gradients of u_f at the start grasps:
    the largest relative difference, and the time of each (median over the starts of the mean of
    ``repeats`` calls)."""
    out = {}
    for name in ("ours", "paper"):
        task = tasks[name]
        err, t_exact, t_fd = [], [], []
        for _, q in starts:
            g = torque_cost(task.load, q, task.W)[1]
            g_fd = torque_cost_fd(task.load, q, task.W)
            err.append(float(np.abs(g - g_fd).max() / max(np.abs(g).max(), 1e-12)))
            for fn, acc in ((torque_cost, t_exact), (torque_cost_fd, t_fd)):
                t = time.perf_counter()
                for _ in range(repeats):
                    fn(task.load, q, task.W)
                acc.append((time.perf_counter() - t) / repeats)
        out[name] = {
            "max_rel_diff": max(err),
            "exact_us": 1e6 * float(np.median(t_exact)),
            "fd_us": 1e6 * float(np.median(t_fd)),
        }
    return out


def chomp_timing(task: DrillTask, q0, repeats: int = 15) -> dict:
    """100 iterations of plain single-goal CHOMP against 100 with the table-plane constraint and
    the start cost (16), from the straight line out of q0 (:func:`paired_timing`)."""
    t = task.with_rest(q0)
    opts = ChompOptions(iterations=ITERATIONS, min_iterations=ITERATIONS, tolerance=0.0)
    plain = Chomp(t.problem(False), N_WAYPOINTS, opts)
    cons, sc = t.start_set_problem(None, reconfigure=True)
    constrained = Chomp(t.problem(True, cons, sc), N_WAYPOINTS, opts)
    return paired_timing(plain, constrained, straight_line(q0, t.goal_q, N_WAYPOINTS), repeats)


# Fig. 9's sweep (beta_f, beta_d) with our u_f.
WEIGHTINGS = ((1.0, 0.0), (1.0, 1.0), (1.0, 10.0), (1.0, 100.0))


def torque_field(task, q0, half, nx: int = 12, ny: int = 15, headings: int = 8):
    """u_f and the worst motor load of the grasp over the table, each the lowest over ``headings``
    drill headings (the drill may turn as it slides): (U, L, xs, ys), NaN where no heading has a
    grasp IK."""
    xs = np.linspace(-half[0] + 0.05, half[0] - 0.05, nx)
    ys = np.linspace(-half[1] + 0.05, half[1] - 0.05, ny)
    U = np.full((nx, ny), np.inf)
    L = np.full((nx, ny), np.inf)
    seeds = [q0] * headings
    for i, x in enumerate(xs):
        for j, y in enumerate(ys if i % 2 == 0 else ys[::-1]):  # a snake: the neighbour seeds the IK
            j = j if i % 2 == 0 else ny - 1 - j
            for k, th in enumerate(np.linspace(-np.pi, np.pi, headings, endpoint=False)):
                T = grasp_tool_pose(task.scene.T_world_object((x, y, th)), task.T_g)
                r = solve_ik(
                    task.chain, T, seed_q=seeds[k], restarts=2, rng=(i * ny + j) * headings + k, max_iters=60
                )
                if r.success:
                    seeds[k] = r.q
                    U[i, j] = min(U[i, j], torque_cost(task.load, r.q, task.W)[0])
                    L[i, j] = min(L[i, j], task.worst_load(r.q)[1])
    U[~np.isfinite(U)], L[~np.isfinite(L)] = np.nan, np.nan
    return U, L, xs, ys


def weighting_sweeps(task: DrillTask, start) -> list:
    """Fig. 9's runs: per weighting of WEIGHTINGS, (beta_f, beta_d, the start's planar pose at
    every iteration (M, 3) from the rest pose on, the lift's worst motor load)."""
    p0, q0 = start
    out = []
    for bf, bd in WEIGHTINGS:
        poses = [np.asarray(p0, float)]

        def record(entry, xi, poses=poses):
            poses.append(task.object_pose_of(xi[0]))

        r = run(task.with_weights((bf, bd, 0.0)), "reconfiguration", q0, record=record)
        out.append((bf, bd, np.array(poses), task.worst_load(r.xi)[1]))
    return out


def figure_start(rows) -> int:
    """The start drawn in Fig. 9: the first one that needs reconfiguration (else the first)."""
    return next((i for i, r in enumerate(rows) if not r["without"]["feasible"]), 0)


def run_drill_bench(
    out,
    n_starts: int = 20,
    seed: int = 0,
    progress: bool = True,
    field: tuple[int, int, int] = (12, 15, 8),
    timing_repeats: int = 15,
    masses: tuple[float, ...] = (2.5, 3.0),
    scene: str = "drill_01",
    figure: bool = True,
) -> dict:
    """For each random start, the lifts without reconfiguration and after it (VARIANTS), every
    lift checked for motor loads along its whole length and for collisions (coal). Writes
    results.jsonl (a row per start, as they finish), fig9_weightings.png, stats.json and report.md
    into ``out``. ``field`` is Fig. 9's torque-field grid (x cells, y cells, headings); ``masses``:
    heavier drills for which the feasibility counts are repeated."""
    from .drill_report import write_report

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    tasks = drill_tasks(scene)
    ours = tasks["ours"]
    starts = start_poses(ours, n_starts, seed)
    rows = []
    results = out / "results.jsonl"
    results.unlink(missing_ok=True)
    for i, (p, q0) in enumerate(starts):
        row = {"start": p.tolist(), **lifts(tasks, q0, VARIANTS)}
        rows.append(row)
        append_jsonl(results, row)
        if progress:
            print(
                f"start {i}: "
                + "; ".join(
                    f"{k} {'ok' if row[k]['feasible'] else 'over'} {row[k]['load']:.2f}"
                    f" (motor {row[k]['motor'] + 1}), slid {row[k]['moved_m'] * 100:.0f} cm"
                    for k in ("as_grasped", "posture", *VARIANTS)
                )
            )
    c = {"starts": len(rows), **counts(rows, VARIANTS)}
    for k in ("as_grasped", "posture", "without", *VARIANTS):
        c[f"collision_free_{k}"] = sum(r[k]["collision_free"] for r in rows)
    heavier = [mass_counts(scene, m, n_starts, seed, progress) for m in masses]
    fig = None
    if figure and rows:
        from ..viz.drill import sweep_figure

        p0, q0 = starts[figure_start(rows)]
        tf = torque_field(ours, q0, ours.scene.table.size / 2, *field)
        sweeps = weighting_sweeps(ours, (p0, q0))
        fig = sweep_figure(ours.scene, p0, tf, sweeps, out / "fig9_weightings.png")
    stats = {
        "scene": ours.scene.name,
        "mass": ours.mass,
        "counts": c,
        "heavier": heavier,
        "timing": chomp_timing(ours, starts[0][1], timing_repeats) if starts else None,
        "gradients": gradient_check(tasks, starts) if starts else None,
        "weightings": {k: list(v) for k, v in VARIANTS.items()},
        "goal_load": ours.worst_load(ours.goal_q)[1],
        "median_moved_m": {k: _median(rows, k, "moved_m") for k in VARIANTS},
        "median_turned_rad": {k: _median(rows, k, "turned_rad") for k in VARIANTS},
        "median_load": {k: _median(rows, k, "load") for k in ("without", *VARIANTS)},
        "wall_s": time.perf_counter() - t0,
    }
    write_text_atomic(out / "stats.json", dumps_json(stats, indent=2) + "\n")
    write_report(out, stats, fig, rows)
    return stats


def _median(rows, k: str, field: str) -> float:
    return float(np.median([r[k][field] for r in rows])) if rows else float("nan")
