"""The drill experiment (paper Sec. VI-B): torque-aware reconfiguration before a lift.

For random start poses of the drill (seeded, from the reachable set: poses with a grasp IK), the
lift without reconfiguration (the drill stays where it lies; the grasp posture is optimized in the
arm's null space) is compared with the lift after reconfiguration, where CHOMP frees the start on
the table plane with the start cost beta_f u_f + beta_d u_d (16): with our u_f (motor loads, the
arm's weight included), with beta_f = 0 (an ablation) and with the paper's (17). Every lift is
checked at every waypoint against the motors' continuous torques through the WAM's transmissions
(data/robots/wam_drives.yaml) and for collisions (coal).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..chomp import (
    Chomp,
    ChompOptions,
    JointStartCost,
    TablePlaneConstraint,
    TablePoseConstraint,
    TransportProblem,
    straight_line,
)
from ..chomp.optimizer import SupportContact
from ..errors import PregraspInputError
from ..experiments.timing import paired_timing
from ..geometry import inverse, make_transform, wrap_angle
from ..io import dumps_json, write_text_atomic
from ..planners.validate import AllowedContact, MotionChecker
from ..robot.held import grasp_tool_pose, planar_object_pose
from ..robot.ik import solve_ik
from ..scene.arm_world import SupportWindow
from ..scene.scene import load_scene
from .torque import (
    GravityLoad,
    drill_start_cost,
    motor_weights,
    torque_cost,
    torque_cost_fd,
)

LIFT_OFF = 0.1  # the first tenth of a lift: the drill rises from the table
# the obstacle cost's speed floor (m per unit time): as the book task's, so that the held drill and the
# arm are kept off obstacles at the slow start too (the start cost pulls the drill toward the robot)
S0 = 1.0

# Fig. 9's sweep (beta_f, beta_d) with our u_f.
WEIGHTINGS = ((1.0, 0.0), (1.0, 1.0), (1.0, 10.0), (1.0, 100.0))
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


class DrillTask:
    """The drill lift on one scene: the robot's chain, the lift's goal configuration, the torque
    model of u_f (ours, or the paper's with ``paper_cost``), and the lifts the benchmark compares
    (:meth:`lift`, :meth:`posture`, :meth:`reconfigure`), each checked by :meth:`evaluate`."""

    def __init__(self, scene="drill_01", paper_cost: bool = False, rho: float = 0.0, mass=None):
        self.scene = load_scene(scene)
        s = self.scene
        self.T_g = s.obj.T_tool_object
        self.arm = s.chain()
        # the held drill as spheres containing it (as the book's), the whole robot as obstacles,
        # and the drill's lift-off from the table (its spheres ignore the table over the first
        # tenth of the lift, its lowest points stay above the table minus 2 mm)
        c_obj, r_obj = s.obj.sphere_cover(0.015)
        P_tool = c_obj @ self.T_g[:3, :3].T + self.T_g[:3, 3]
        self.chain = self.arm.with_attached_spheres(
            self.arm.tool_frame, P_tool, r_obj, [f"drill_{i}" for i in range(len(r_obj))]
        )
        self.held = np.arange(len(self.arm.sphere_names), len(self.chain.sphere_names))
        self.world = s.arm_world(self.chain).with_windows(
            [SupportWindow(self.held, 0.0, LIFT_OFF, ("table",), 0.002)]
        )
        pts = s.obj.extreme_points() @ self.T_g[:3, :3].T + self.T_g[:3, 3]
        self.supports = [SupportContact(pts, s.table.height, 0.0, LIFT_OFF, 0.002)]
        self.T_tool_com = self.T_g @ make_transform(s.obj.com)
        self.mass = s.obj.mass if mass is None else float(mass)  # ``mass`` overrides the scene's
        # u_f's torques: the paper's (17) is the payload alone, unweighted; ours adds the arm's
        # weight and weighs each motor by its continuous limit (torque.py)
        self.paper_cost = paper_cost
        self.rho = rho
        # the full model (drill + arm links) is what every lift is checked against
        self.full = GravityLoad(self.chain, self.mass, self.T_tool_com, s.robot)
        self.load = GravityLoad(self.chain, self.mass, self.T_tool_com) if paper_cost else self.full
        self.W = None if paper_cost else motor_weights(self.chain)
        self.constraint = TablePlaneConstraint(s.table.T_world_table, self.T_g)
        self.goal_q = self._goal()
        self.checker = MotionChecker(s.robot, self.arm, s.static_boxes(), s.obj.parts, s.q_other)
        # the drill rests on the table at the grasp: over the lift-off it may touch it (at most
        # 2 mm deep), never pass through it -- the optimizer's rule
        self.lift_contacts = (AllowedContact(("object",), "table", 0.002, 0.0, LIFT_OFF),)

    def _goal(self):
        """The lift's goal configuration: the least-loaded IK solution for the goal pose."""
        r = self.least_loaded_ik(grasp_tool_pose(self.scene.goal.T_world_object, self.T_g), seed=0)
        if r is None:
            raise PregraspInputError(
                self.scene.source,
                "task.pose",
                "the arm has no IK solution holding the drill there",
                "a reachable pose",
            )
        return r

    def least_loaded_ik(self, T_world_tool, seed: int, candidates: int = 8):
        """Of ``candidates`` IK solutions for a tool pose (the arm is redundant: the elbow and wrist
        can take many postures for one grasp), the one whose motors are least loaded holding the
        drill; None when IK fails."""
        r = solve_ik(
            self.chain,
            T_world_tool,
            restarts=5 * candidates,
            rng=seed,
            candidates=candidates,
            prefer=lambda q: -self.worst_load(q)[1],
        )
        return r.q if r.success else None

    def com_position(self, q) -> np.ndarray:
        return (self.chain.tool_pose(q)[0] @ self.T_tool_com)[:3, 3]

    def evaluate(self, result, q0) -> dict:
        """One lift: CHOMP's status, motor loads along it, collisions (coal) and the slide before it."""
        ok, load, waypoint, motor = self.worst_load(result.xi)
        report = self.checker.check(
            result.xi, attached=self.T_g, excepted=self.arm.fingers, allowed=self.lift_contacts
        )
        p0, p1 = self.planar_of(q0), self.planar_of(result.xi[0])
        return {
            "status": result.status,
            "feasible": ok,
            "load": load,
            "waypoint": waypoint,
            "motor": motor,
            "collision_free": report.ok,
            "collision": report.reason,
            "end_pose": p1.tolist(),
            "moved_m": float(np.linalg.norm(self.com_position(result.xi[0]) - self.com_position(q0))),
            "turned_rad": float(abs(wrap_angle(p1[2] - p0[2]))),
            "constraint_violation": result.costs.get("constraint_violation", 0.0),
            "time_s": result.elapsed,
        }

    def worst_load(self, xi):
        """(ok, worst motor load, waypoint, motor) of a configuration or trajectory, full model."""
        return self.full.check(xi)

    def grasp(self, planar, seed=0):
        """The least-loaded grasp of the drill lying at ``planar`` (table frame), or None."""
        return self.least_loaded_ik(grasp_tool_pose(self.scene.T_world_object(planar), self.T_g), seed)

    def start_poses(self, n: int, seed: int):
        rng = np.random.default_rng(seed)
        half = self.scene.table.size / 2 - 0.05
        out = []
        while len(out) < n:
            # the far part of the table (x > 0.1 m, table frame): the drill "must be pulled close"
            p = np.array([rng.uniform(0.1, half[0]), rng.uniform(-half[1], half[1]), rng.uniform(-0.8, 0.8)])
            q = self.grasp(p, int(rng.integers(1 << 30)))
            if q is not None:
                out.append((p, q))
        return out

    def problem(self, free: bool, start_cost=None, constraint=None):
        """The lift as a CHOMP problem; with ``free`` the start moves under ``constraint`` (the
        table plane unless given)."""
        cons = [constraint or self.constraint] if free else []
        return TransportProblem(
            self.chain,
            self.world,
            self.goal_q,
            free,
            cons,
            start_cost,
            held=self.held,
            supports=self.supports,
        )

    def planar_of(self, q):
        """The drill's planar pose (x, y, theta) on the table when held at q (12)."""
        return planar_object_pose(self.chain, q, self.T_g, self.scene.table.T_world_table)

    def start_cost(self, q0, beta_f, beta_d, rho: float | None = None) -> JointStartCost:
        """(16) for the drill grasped at q0 where it lies, as CHOMP's start cost; u_d prices a turn
        of the drill at ``rho`` m per rad (the task's default; 0 is the paper's u_d)."""
        rho = self.rho if rho is None else rho
        T_tw = inverse(self.scene.table.T_world_table)
        fn = drill_start_cost(
            self.chain,
            self.load,
            self.com_position(q0),
            beta_f,
            beta_d,
            T_tw,
            self.scene.table.size / 2 - 0.05,
            self.W,
            turn=(rho, self.T_g, self.planar_of(q0)[2]) if rho else None,
        )
        return JointStartCost(fn, uses_frames=True, psd=True)

    def reconfigure(self, q0, beta_f, beta_d, iterations=100, record=None, rho=None):
        """Lift after reconfiguration: the start is free on the table plane under the start cost."""
        fn = self.start_cost(q0, beta_f, beta_d, rho)
        opts = ChompOptions(iterations=iterations, min_iterations=iterations, callback=record, s0=S0)
        return Chomp(self.problem(True, fn), 101, opts).optimize(straight_line(q0, self.goal_q))

    def posture(self, q0, iterations=100):
        """Lift without reconfiguration, but from the best grasp posture: the start is free only in
        the arm's null space (the drill stays where it lies, :class:`TablePoseConstraint`) and pays
        u_f, so the elbow and wrist settle where the motors are least loaded."""
        fixed = TablePoseConstraint(
            self.scene.table.T_world_table, self.T_g, planar=tuple(self.planar_of(q0))
        )
        opts = ChompOptions(iterations=iterations, min_iterations=iterations, s0=S0)
        problem = self.problem(True, self.start_cost(q0, 1.0, 0.0), fixed)
        return Chomp(problem, 101, opts).optimize(straight_line(q0, self.goal_q))

    def lift(self, q0, iterations=100):
        """Lift from the grasp q0 as it is: plain single-goal CHOMP, the start fixed."""
        return Chomp(self.problem(False), 101, ChompOptions(iterations=iterations, s0=S0)).optimize(
            straight_line(q0, self.goal_q)
        )


def run_drill_bench(
    out,
    n_starts: int = 20,
    seed: int = 0,
    progress: bool = True,
    field: tuple[int, int, int] = (12, 15, 8),
    timing_repeats: int = 15,
    masses: tuple[float, ...] = (2.5, 3.0),
    scene: str = "drill_01",
) -> dict:
    """For each random start, two lifts without reconfiguration (from the least-loaded grasp IK,
    and from the grasp posture optimized in the arm's null space; the baseline is the better of the
    two) and the lifts after reconfiguration (VARIANTS); every lift checked for motor loads along
    its whole length and for collisions (coal). Writes results.jsonl (a row per start, as they
    finish), fig9_weightings.png, stats.json and report.md into ``out``. ``field`` is Fig. 9's
    torque-field grid (x cells, y cells, headings); ``masses``: heavier drills for which the
    feasibility counts are repeated."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    ours, paper = DrillTask(scene), DrillTask(scene, paper_cost=True)
    starts = ours.start_poses(n_starts, seed)
    rows = []
    with open(out / "results.jsonl", "w") as f:
        for i, (p, q0) in enumerate(starts):
            row = {"start": p.tolist(), **_lifts(ours, paper, q0, VARIANTS)}
            rows.append(row)
            f.write(dumps_json(row) + "\n")
            f.flush()
            if progress:
                print(
                    f"start {i}: "
                    + "; ".join(
                        f"{k} {'ok' if row[k]['feasible'] else 'over'} {row[k]['load']:.2f}"
                        f" (motor {row[k]['motor'] + 1}), slid {row[k]['moved_m'] * 100:.0f} cm"
                        for k in ("as_grasped", "posture", *VARIANTS)
                    )
                )
    counts = {"starts": len(rows), **_counts(rows, VARIANTS)}
    for k in ("as_grasped", "posture", "without", *VARIANTS):
        counts[f"collision_free_{k}"] = sum(r[k]["collision_free"] for r in rows)
    heavier = [_mass_counts(scene, m, n_starts, seed, progress) for m in masses]
    timing = chomp_timing(ours, starts[0][1], timing_repeats)
    grads = _gradient_check(ours, paper, starts)
    fig = _sweep_figure(ours, starts[_figure_start(rows)], out / "fig9_weightings.png", field)
    stats = {
        "scene": ours.scene.name,
        "mass": ours.mass,
        "counts": counts,
        "heavier": heavier,
        "timing": timing,
        "gradients": grads,
        "weightings": {k: list(v) for k, v in VARIANTS.items()},
        "goal_load": ours.worst_load(ours.goal_q)[1],
        "median_moved_m": {k: float(np.median([r[k]["moved_m"] for r in rows])) for k in VARIANTS},
        "median_turned_rad": {k: float(np.median([r[k]["turned_rad"] for r in rows])) for k in VARIANTS},
        "median_load": {k: float(np.median([r[k]["load"] for r in rows])) for k in ("without", *VARIANTS)},
        "wall_s": time.perf_counter() - t0,
    }
    write_text_atomic(out / "stats.json", dumps_json(stats, indent=2) + "\n")
    _report(out, stats, fig, rows)
    return stats


def _lifts(ours: DrillTask, paper: DrillTask | None, q0, variants) -> dict:
    """The evaluated lifts from one start. Without reconfiguration: from the grasp as found
    (``as_grasped``), from the grasp posture optimized in the arm's null space (``posture``), and the
    better (lower worst load) of the two, the baseline (``without``). Then each reconfiguration
    variant (the paper's with ``paper``'s u_f)."""
    out = {"as_grasped": ours.evaluate(ours.lift(q0), q0), "posture": ours.evaluate(ours.posture(q0), q0)}
    out["without"] = min(out["as_grasped"], out["posture"], key=lambda e: e["load"])
    for name, (bf, bd, rho) in variants.items():
        task = paper if name == "paper" else ours
        out[name] = ours.evaluate(task.reconfigure(q0, bf, bd, rho=rho), q0)
    return out


def _counts(rows, variants) -> dict:
    """Starts over a limit without reconfiguration (each way, and the baseline: both ways), and per
    variant those it makes feasible (fixed) and the feasible ones it makes infeasible (broken)."""
    out = {f"infeasible_{k}": sum(not r[k]["feasible"] for r in rows) for k in ("as_grasped", "posture")}
    out["infeasible_without"] = sum(not r["without"]["feasible"] for r in rows)
    for k in variants:
        out[f"fixed_{k}"] = sum((not r["without"]["feasible"]) and r[k]["feasible"] for r in rows)
        out[f"broken_{k}"] = sum(r["without"]["feasible"] and not r[k]["feasible"] for r in rows)
    return out


def _mass_counts(scene, mass: float, n_starts: int, seed: int, progress: bool) -> dict:
    """The feasibility counts for a heavier drill: the same start poses, every variant but the
    paper's."""
    task = DrillTask(scene, mass=mass)
    variants = {k: v for k, v in VARIANTS.items() if k != "paper"}
    rows = [_lifts(task, None, q0, variants) for _, q0 in task.start_poses(n_starts, seed)]
    out = {"mass": mass, "goal_load": task.worst_load(task.goal_q)[1], **_counts(rows, variants)}
    if progress:
        print(
            f"{mass:g} kg: {out['infeasible_without']} over a limit without reconfiguration; fixed "
            + ", ".join(f"{out[f'fixed_{k}']} ({k})" for k in variants)
        )
    return out


def _figure_start(rows) -> int:
    """The start drawn in Fig. 9: the first one that needs reconfiguration (else the first)."""
    return next((i for i, r in enumerate(rows) if not r["without"]["feasible"]), 0)


def _gradient_check(ours: DrillTask, paper: DrillTask, starts, repeats: int = 20) -> dict:
    """Exact (kinematic Hessian) against finite-difference gradients of u_f at the start grasps:
    the largest relative difference, and the time of each (median over the starts of the mean of
    ``repeats`` calls)."""
    out = {}
    for name, task in (("ours", ours), ("paper", paper)):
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
    opts = ChompOptions(iterations=100, min_iterations=100, tolerance=0.0)
    plain = Chomp(task.problem(False), 101, opts)
    cons = Chomp(task.problem(True, task.start_cost(q0, *VARIANTS["ours"])), 101, opts)
    return paired_timing(plain, cons, straight_line(q0, task.goal_q), repeats)


def _torque_field(task: DrillTask, q0, half, nx: int = 12, ny: int = 15, headings: int = 8):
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


def _sweep_figure(task: DrillTask, start, path: Path, field=(12, 15, 8)) -> Path:
    """Fig. 9: the drill's start pose through the optimization (one panel per weighting) over the
    torque-cost field u_f on the table (at each point the lowest over the drill's headings), with
    the feasibility boundary (a heading whose grasp has worst motor load 1)."""
    from ..viz.figures import new_figure, save_figure
    from ..viz.topview import draw_scene

    p0, q0 = start
    half = task.scene.table.size / 2
    U, L, xs, ys = _torque_field(task, q0, half, *field)
    T_wt = task.scene.table.T_world_table
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    WX, WY = T_wt[0, 0] * X + T_wt[0, 1] * Y + T_wt[0, 3], T_wt[1, 0] * X + T_wt[1, 1] * Y + T_wt[1, 3]
    fig, axes = new_figure(1, len(WEIGHTINGS), figsize=(4.4 * len(WEIGHTINGS), 5.4))
    for ax, (bf, bd) in zip(axes, WEIGHTINGS, strict=True):
        draw_scene(ax, task.scene, object_pose=p0, show_start=False)
        m = ax.pcolormesh(
            WX, WY, np.ma.masked_invalid(U), shading="nearest", cmap="magma", zorder=2, alpha=0.8
        )
        if np.nanmax(L) > 1.0:  # hatched: no heading holds the drill within the motor limits
            ax.contourf(
                WX,
                WY,
                np.nan_to_num(L, nan=0.0),
                levels=[1.0, np.inf],
                colors="none",
                hatches=["xx"],
                zorder=3,
            )
        poses: list = []

        def record(entry, xi, poses=poses):
            poses.append(task.planar_of(xi[0]))

        r = task.reconfigure(q0, bf, bd, record=record)
        P = np.array([p0] + poses)
        W = P[:, :2] @ T_wt[:2, :2].T + T_wt[:2, 3]
        ax.plot(W[:, 0], W[:, 1], ".-", color="orange", lw=1.2, ms=3, zorder=8)
        ax.plot(W[0, 0], W[0, 1], "o", color="limegreen", ms=8, zorder=9)
        for k, pose in ((0, P[0]), (-1, P[-1])):  # the drill's heading at the start and the end
            a = pose[2] + np.arctan2(T_wt[1, 0], T_wt[0, 0])
            ax.arrow(
                W[k, 0], W[k, 1], 0.06 * np.cos(a), 0.06 * np.sin(a), color="white", width=0.004, zorder=9
            )
        load = task.worst_load(r.xi)[1]
        turned = np.degrees(abs(wrap_angle(P[-1, 2] - P[0, 2])))
        ax.set_title(
            f"beta_f = {bf:g}, beta_d = {bd:g}\nslid {100 * np.linalg.norm(W[-1] - W[0]):.0f} cm, "
            f"turned {turned:.0f} deg\nworst motor load of the lift {load:.2f}",
            fontsize=8,
        )
        corners = np.array([[sx * half[0], sy * half[1]] for sx in (-1, 1) for sy in (-1, 1)])
        cw = corners @ T_wt[:2, :2].T + T_wt[:2, 3]
        ax.set_xlim(cw[:, 0].min() - 0.08, cw[:, 0].max() + 0.08)
        ax.set_ylim(cw[:, 1].min() - 0.08, cw[:, 1].max() + 0.08)
        ax.set_aspect("equal")
    fig.colorbar(m, ax=axes, shrink=0.7, label="u_f: sum of squared motor loads (best heading)")
    fig.suptitle(
        "The drill's start pose through the optimization (green: start, orange: iterations, arrows: "
        "heading); hatched: no heading's grasp within the motor limits",
        fontsize=10,
    )
    return save_figure(fig, path, dpi=100)


def _report(out: Path, stats: dict, fig: Path, rows: list) -> None:
    c, t, g = stats["counts"], stats["timing"], stats["gradients"]
    n = c["starts"]
    w = stats["weightings"]
    names = {
        "ours": "ours",
        "distance_only": "beta_f = 0 (u_d only)",
        "paper": "the paper's (17)",
        "ours_turn": "ours, turns priced",
        "distance_only_turn": "beta_f = 0, turns priced",
    }
    cols = list(VARIANTS)
    lines = [
        "# Drill lift: torque-aware reconfiguration (paper Sec. VI-B)",
        "",
        f"{n} random start poses of the {stats['mass']:g} kg drill ({stats['scene']}) on the far part "
        "of the table (x > 0.1 m in the table frame, heading within +-0.8 rad; each has a grasp IK), "
        "seeded. Every lift (101 waypoints, 100 CHOMP iterations) is checked at every waypoint: the "
        "joint torques holding the drill and the arm's own links (libbarrett's inertials) are mapped "
        "to motor torques through the WAM's cable transmissions (shoulder and wrist differentials, "
        "libbarrett's j2mp) and compared with each motor's continuous torque (Barrett's "
        "specification); a lift is feasible when every motor load is at most 1. Collisions are "
        "checked exactly (coal). The lift's goal holds the drill at load "
        f"{stats['goal_load']:.2f}. Sources: data/robots/wam_drives.yaml and data/robots/README.md.",
        "",
        "Reconfiguration frees the start on the table plane with the start cost (16), "
        "beta_f u_f + beta_d u_d: **ours**, u_f = the sum of squared motor loads with the arm's weight "
        f"(beta_f = {w['ours'][0]:g}, beta_d = {w['ours'][1]:g}); the same with **beta_f = 0** (an "
        "ablation: what the free start and the trajectory's smoothness do without any torque cost); "
        "**the paper's** (17), u_f = ||J^T F||^2, the drill's weight alone in raw joint torques "
        f"(beta_f = {w['paper'][0]:g}, beta_d = {w['paper'][1]:g}). The paper's u_d prices translation "
        "only, so the drill turns for free; the last two columns price a turn as well, u_d = "
        f"sqrt(|dp|^2 + (rho dtheta)^2) with rho = {w['ours_turn'][2]:g} m per rad (beta_f = "
        f"{w['ours_turn'][0]:g} or 0, beta_d = {w['ours_turn'][1]:g}).",
        "",
        "Without reconfiguration the drill stays where it lies and the lift starts from its grasp: "
        "from the least-loaded of 8 IK solutions (**as grasped**), or from the grasp posture CHOMP "
        "finds in the arm's null space with u_f as start cost and the drill's pose fixed "
        f"(**posture**). As grasped, {c['infeasible_as_grasped']} of {n} lifts exceed a motor's "
        f"continuous torque; from the optimized posture, {c['infeasible_posture']} (u_f sums squared "
        "loads, and the smoothness pulls the posture toward the goal's, so the worst motor can get "
        "worse). The baseline takes the better of the two for every start: "
        f"**{c['infeasible_without']} of {n}** lifts are over a limit without reconfiguration.",
        "",
        "| after reconfiguration | " + " | ".join(names[k] for k in cols) + " |",
        "|---|" + "---|" * len(cols),
        f"| feasible, of the {c['infeasible_without']} infeasible without | "
        + " | ".join(str(c[f"fixed_{k}"]) for k in cols)
        + " |",
        f"| over a limit, of the {n - c['infeasible_without']} feasible without | "
        + " | ".join(str(c[f"broken_{k}"]) for k in cols)
        + " |",
        f"| collision-free lifts, of {n} (without: {c['collision_free_without']}) | "
        + " | ".join(str(c[f"collision_free_{k}"]) for k in cols)
        + " |",
        "| median slide before the lift (cm) | "
        + " | ".join(f"{100 * stats['median_moved_m'][k]:.0f}" for k in cols)
        + " |",
        "| median turn (deg) | "
        + " | ".join(f"{np.degrees(stats['median_turned_rad'][k]):.0f}" for k in cols)
        + " |",
        f"| median worst motor load of the lift (without: {stats['median_load']['without']:.2f}) | "
        + " | ".join(f"{stats['median_load'][k]:.2f}" for k in cols)
        + " |",
        "",
        "What this shows. Freeing the start does most of the work: with beta_f = 0 (no torque "
        f"term) reconfiguration rescues {c['fixed_distance_only']} of {c['infeasible_without']} "
        f"(ours: {c['fixed_ours']}), because the trajectory's smoothness turns the drill (the paper's "
        "u_d prices translation only) and moves the arm toward the lightly loaded goal posture. "
        "Where turns are priced too (the last two columns), so that the smoothness cannot turn the "
        "drill for free, ours against beta_f = 0 rescues "
        + ", ".join(
            f"{h['fixed_ours_turn']} against {h['fixed_distance_only_turn']} of {h['infeasible_without']} "
            f"({h['mass']:g} kg)"
            for h in [{"mass": stats["mass"], **c}, *stats["heavier"]]
        )
        + ". The torque "
        "term also changes where the drill goes (Fig. 9). The paper's u_f (17) makes lifts worse: it "
        "sees raw "
        "joint torques, dominated by the shoulder, so it pulls the drill close and turns the wrist "
        "under the load, and the wrist motors (0.356 N m through a 9.7:1 differential) saturate first. "
        "Weighting each motor by its own limit fixes that. Per-start rows: results.jsonl.",
        "",
        "The same counts for heavier drills (the same seeded start poses; the goal's load in brackets): "
        "feasible after reconfiguration, of those over a limit without (made infeasible in brackets):",
        "",
        "| drill | over a limit without | " + " | ".join(names[k] for k in cols if k != "paper") + " |",
        "|---|---|" + "---|" * (len(cols) - 1),
        *(
            f"| {h['mass']:g} kg ({h['goal_load']:.2f}) | {h['infeasible_without']} of {n} | "
            + " | ".join(f"{h[f'fixed_{k}']} ({h[f'broken_{k}']})" for k in cols if k != "paper")
            + " |"
            for h in stats["heavier"]
        ),
        "",
        "The starts over a limit without reconfiguration (table frame; loads are the worst motor's "
        "over the whole lift):",
        "",
        "| start (x m, y m, theta rad) | load without | load after (ours) | end pose | slid | turned |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["without"]["feasible"]:
            continue
        o = r["ours"]
        lines.append(
            "| ({:.2f}, {:.2f}, {:.2f}) | {:.2f} (motor {}) | {:.2f} (motor {}) | ({:.2f}, {:.2f}, {:.2f}) "
            "| {:.0f} cm | {:.0f} deg |".format(
                *r["start"],
                r["without"]["load"],
                r["without"]["motor"] + 1,
                o["load"],
                o["motor"] + 1,
                *o["end_pose"],
                100 * o["moved_m"],
                np.degrees(o["turned_rad"]),
            )
        )
    lines += [
        "",
        "## Gradients of u_f: exact (kinematic Hessian) against finite differences",
        "",
        "| u_f | largest relative difference | exact (us) | finite differences (us) |",
        "|---|---|---|---|",
    ]
    for k, label in (("ours", "ours"), ("paper", "the paper's (17)")):
        lines.append(
            f"| {label} | {g[k]['max_rel_diff']:.1e} | {g[k]['exact_us']:.0f} | {g[k]['fd_us']:.0f} |"
        )
    lines += [
        "",
        f"## CHOMP timing (one run: {t['repeats']} interleaved pairs of 100-iteration runs, medians)",
        "",
        "| | per iteration (ms) | 100 iterations (ms) |",
        "|---|---|---|",
        f"| plain single-goal CHOMP | {t['iter_ms_plain']:.3f} | {t['hundred_ms_plain']:.1f} |",
        f"| with the table-plane constraint and the start cost (16) | {t['iter_ms_constrained']:.3f} | "
        f"{t['hundred_ms_constrained']:.1f} |",
        "| ratio (median of the pairs; quartiles "
        f"{t['ratio_quartiles'][0]:.2f}-{t['ratio_quartiles'][1]:.2f}) | {t['ratio']:.2f} | "
        f"{t['ratio']:.2f} |",
        "| the paper | 30 -> 38 (x1.27) | 3100 -> 3900 (x1.26) |",
        "",
        f"![weightings]({fig.name})",
        "",
        "The robot is `arms`: two WAMs on a fixed torso, not a faithful ARM-S (data/robots/README.md). "
        f"Wall time {stats['wall_s']:.0f} s.",
    ]
    write_text_atomic(out / "report.md", "\n".join(lines) + "\n")
