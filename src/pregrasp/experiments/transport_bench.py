"""The transport sub-problem, side by side: CHOMP, OMPL's RRTConnect, and RRTConnect-seeded CHOMP.

Sub-problems: on each book scene, the Pre-Grasp pose (argmin u_R* over S, reached by a push; where
no push reaches S, the pose of S where the cost field's finite extension is least) and up to
``per_scene`` distinct grasp IK branches there (:meth:`Task.grasp_branches`), each a
start; the common goal is the scene's pre-place configuration; the book is held throughout.
Besides those, one sub-problem per scene starts from S's own configuration at that pose (branch
``S``, index -1: the start the planners take, on the goal's IK branch): it is summarized apart
(``start_set``), so the branch figures compare with earlier runs. Every sub-problem records its
start's joint-space distance to the goal (``goal_distance_rad``).

Methods (every one judged by the same exact whole-robot check of its path, with the held book and
the book's lift-off contact with the table allowed over the first LIFTOFF of the motion):

- ``chomp``: CHOMP from the straight line (300 iterations; the paper's protocol);
- ``rrtconnect_1s`` / ``rrtconnect_5s``: OMPL RRTConnect alone (range 0.3 rad, OMPL's
  simplification), after the same straight lift of the book, with 1 s and 5 s limits, on the
  fast sphere-model checker;
- ``hybrid``: CHOMP seeded by the 1 s RRTConnect path (the sampled path unoptimized where CHOMP
  from it ends in collision in its own model): ``seed_planner="rrtconnect"``;
- ``auto``: the product's default, straight-seeded CHOMP and the hybrid where that ends in
  collision: ``seed_planner="auto"``.

Measures per run: success (the planner claims a path and the exact check passes), wall time of
the planner (the exact check excluded), joint path length (rad) and smoothness: the sum of squared
second differences of the path resampled to 101 configurations evenly by joint arc length (rad^2;
lower is smoother; a polyline's corners count). Runs are interleaved (the method order rotates per
sub-problem); one warm-up run per method (JIT compilation, OMPL's first load) is excluded.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..chomp import straight_line
from ..pipeline import rrt_transport, transport
from ..planners.motion import resample, rrt_connect
from ..planners.segments import Segment, check_segment
from ..planners.sphere_check import SphereChecker
from ..tasks import TaskCache

METHODS = ("chomp", "rrtconnect_1s", "rrtconnect_5s", "hybrid", "auto")
N_WAYPOINTS = 101
ITERATIONS = 300
TASKS = TaskCache()  # a worker's tasks, each scene built once per process


@dataclass
class SubProblem:
    scene: str
    branch: int
    q_start: np.ndarray
    grasp: int = 0  # the grasp of the task's set it holds (the Pre-Grasp pose's)

    def task(self):
        return TASKS.get(self.scene).view(self.grasp)

    @property
    def case(self) -> str:
        return f"{self.scene}#{'S' if self.branch < 0 else self.branch}"

    @property
    def goal_distance(self) -> float:
        return float(np.linalg.norm(self.q_start - self.task().goal_q))


def subproblems(scenes: list[str], per_scene: int = 10) -> tuple[list[SubProblem], dict]:
    """The sub-problems of ``scenes`` (each scene's branches, then its S start: branch -1) and,
    per scene, why it has fewer than ``per_scene`` branches."""
    out, notes = [], {}
    for name in scenes:
        task = TASKS.get(name)
        S = task.start_set
        pose, _ = task.pregrasp_pose()
        i = task.pregrasp_index()
        if pose is None:  # no push reaches S: the pose of S the cost field (its extension) ranks first
            if not len(S.poses):
                notes[name] = "S is empty: no edge pose has a clear, liftable grasp"
                continue
            i = int(np.argmin([task.field(*p)[0] for p in S.poses]))
            pose = S.poses[i]
            notes[name] = "no push reaches S: the start is argmin of the cost field's extension over S"
        task = task.view(int(S.grasp[i]))  # the grasp that holds the book there
        branches = task.grasp_branches(pose, count=per_scene)
        if len(branches) < per_scene:
            notes[name] = f"{len(branches)} distinct clear grasp IK branches at the start pose"
        out += [SubProblem(name, k, q, task.grasp.index) for k, q in enumerate(branches)]
        out.append(SubProblem(name, -1, S.q[i], task.grasp.index))
    return out, notes


def path_length(q: np.ndarray) -> float:
    return float(np.linalg.norm(np.diff(q, axis=0), axis=1).sum())


def smoothness(q: np.ndarray, n: int = N_WAYPOINTS) -> float:
    """Sum of squared second differences of ``q`` resampled evenly by arc length to ``n`` points."""
    r = resample(q, n)
    return float((np.diff(r, 2, axis=0) ** 2).sum())


def exact_check(task, q: np.ndarray):
    """The plan's exact whole-robot check of a transport path (the book held)."""
    seg = Segment("transport", q, "held", None, task.transport_contacts)
    return check_segment(task.checker, seg, task.T_g, task.free_chain.fingers)


def run_method(sp: SubProblem, method: str, seed: int = 0) -> dict:
    """One run of ``method`` on ``sp``: a dict of the measures (module docstring)."""
    task = sp.task()
    xi0 = straight_line(sp.q_start, task.goal_q, N_WAYPOINTS)
    t = time.perf_counter()
    if method.startswith("rrtconnect_"):
        limit = float(method.split("_")[1].rstrip("s"))
        path, why = rrt_transport(task, sp.q_start, seed, time_limit=limit, wall_clock=True)  # a time race
        used = "rrtconnect"
    else:
        planner = {"chomp": "straight", "hybrid": "rrtconnect", "auto": "auto"}[method]
        r, info = transport(task, "pregrasp", 0.0, xi0, seed, ITERATIONS, planner)
        used = info.get("seed_planner", "")
        if r is None:
            path, why = None, info["reason"]
        elif not r.success:
            path, why = None, f"CHOMP {r.status}: {r.reason}"
        else:
            path, why = r.xi, ""
    elapsed = time.perf_counter() - t
    out = {
        "scene": sp.scene,
        "branch": sp.branch,
        "method": method,
        "time_s": elapsed,
        "used": used,
        "goal_distance_rad": sp.goal_distance,
    }
    if path is None:
        return {**out, "success": False, "claimed": False, "reason": why}
    rep = exact_check(task, path)
    return {
        **out,
        "success": bool(rep.ok),
        "claimed": True,
        "reason": "" if rep.ok else f"exact check: {rep.reason}",
        "length_rad": path_length(path),
        "smoothness": smoothness(path),
    }


def diagnose(sp: SubProblem) -> str:
    """Why a sub-problem may be unsolvable: its start or goal in collision, the lift blocked."""
    task = sp.task()
    checker = task.rrt_checker()
    if not exact_check(task, sp.q_start[None]).ok:
        return "the grasp configuration itself is in collision (exact check)"
    if not checker.states_valid(sp.q_start[None])[0]:
        return "the grasp configuration is in collision in the sphere model (not in the exact one)"
    if not checker.states_valid(task.goal_q[None])[0]:
        return "the goal is in collision in the sphere model"
    up = task.lift(sp.q_start)
    if up is None:
        return "the book cannot be lifted straight up clear of the table and the arm's surroundings"
    # the arm alone (no book) from the lifted configuration: does the book block the way?
    free = SphereChecker(task.free_chain, task.scene.arm_world(task.free_chain))
    if rrt_connect(free, up[-1], task.goal_q, time_limit=2.0, seed=0, wall_clock=True) is not None:
        return "start, lift and goal clear; without the held book RRTConnect finds a way: the book blocks it"
    return "start, lift and goal clear; even the arm alone finds no way in 2 s from this branch"


def run(scenes: list[str], per_scene: int = 10, methods=METHODS, progress=None) -> dict:
    """Every method on every sub-problem of ``scenes``, interleaved; the summary and the rows."""
    sps, notes = subproblems(scenes, per_scene)
    for m in methods:  # warm-up, excluded
        run_method(sps[0], m)
    rows = []
    for i, sp in enumerate(sps):
        order = list(methods[i % len(methods) :]) + list(methods[: i % len(methods)])
        for m in order:
            rows.append(run_method(sp, m, seed=i))
            if progress:
                progress(rows[-1])
    return summarize(sps, rows, methods, notes)


def summarize(sps: list[SubProblem], rows: list[dict], methods, notes: dict) -> dict:
    """The branches' figures per method (as before S's starts were added), ``unsolved`` (the
    branches no method solves, with their goal distance and a diagnosis) and ``start_set``: per
    method, how many of the scenes' S starts it solves, and per scene, the S start's goal distance,
    the branch it coincides with (every joint within 0.3 rad, the branches' merge distance; None
    if none) and the methods that solve it."""
    starts = [sp for sp in sps if sp.branch < 0]
    out = _summarize_branches(
        [sp for sp in sps if sp.branch >= 0], [r for r in rows if r["branch"] >= 0], methods, notes
    )
    s_rows = [r for r in rows if r["branch"] < 0]
    by_case = {}
    for r in s_rows:
        by_case.setdefault(r["scene"], []).append(r)
    cases = []
    for sp in starts:
        same = [
            b
            for b in sps
            if b.scene == sp.scene and b.branch >= 0 and np.all(np.abs(b.q_start - sp.q_start) < 0.3)
        ]
        cases.append(
            {
                "case": sp.case,
                "goal_distance_rad": round(sp.goal_distance, 3),
                "same_as_branch": same[0].branch if same else None,
                "solved_by": sorted(r["method"] for r in by_case.get(sp.scene, []) if r["success"]),
            }
        )
    out["start_set"] = {
        "cases": cases,
        **{f"solved_{m}": sum(r["success"] for r in s_rows if r["method"] == m) for m in methods},
        "of": len(starts),
    }
    return out


def _summarize_branches(sps: list[SubProblem], rows: list[dict], methods, notes: dict) -> dict:
    by = {m: [r for r in rows if r["method"] == m] for m in methods}
    solved = {m: {(r["scene"], r["branch"]) for r in by[m] if r["success"]} for m in methods}
    n = len(sps)
    out: dict = {"subproblems": n, "notes": notes, "methods": {}}
    for m in methods:
        rs = by[m]
        ts = np.array([r["time_s"] for r in rs])
        ok = [r for r in rs if r["success"]]
        out["methods"][m] = {
            "success": len(ok) / n if n else 0.0,
            "solved": len(ok),
            "claimed_but_failed_exact": sum(r["claimed"] and not r["success"] for r in rs),
            "median_s": float(np.median(ts)),
            "p90_s": float(np.percentile(ts, 90)),
            "median_length_rad": float(np.median([r["length_rad"] for r in ok])) if ok else None,
            "median_smoothness": float(np.median([r["smoothness"] for r in ok])) if ok else None,
            "only_this": sorted(
                f"{s}#{b}" for s, b in solved[m] - set().union(*(solved[o] for o in methods if o != m))
            ),
        }
    # on the cases both solve: the hybrid's path length and smoothness against straight CHOMP's
    for m in ("hybrid", "auto"):
        if m in methods and "chomp" in methods:
            both = solved[m] & solved["chomp"]
            key = {(r["scene"], r["branch"]): r for r in by[m]}
            ref = {(r["scene"], r["branch"]): r for r in by["chomp"]}
            if both:
                out["methods"][m]["vs_chomp_on_both"] = {
                    "cases": len(both),
                    "length_ratio": float(
                        np.median([key[c]["length_rad"] / ref[c]["length_rad"] for c in both])
                    ),
                    "smoothness_ratio": float(
                        np.median([key[c]["smoothness"] / max(ref[c]["smoothness"], 1e-12) for c in both])
                    ),
                }
    anyone = set().union(*solved.values())
    unsolved = [sp for sp in sps if (sp.scene, sp.branch) not in anyone]
    out["unsolved"] = [
        {"case": sp.case, "goal_distance_rad": round(sp.goal_distance, 3), "why": diagnose(sp)}
        for sp in unsolved
    ]
    out["rows"] = rows
    return out
