"""The transport sub-problem side by side (issue: a transport that finds its way). Prints a table
and one JSON object.

90 sub-problems (9 book scenes x 10 distinct grasp IK branches at the Pre-Grasp pose -> the
common goal, the book held), each planned by straight-seeded CHOMP, OMPL RRTConnect alone (1 s and
5 s limits, simplified) and RRTConnect-seeded CHOMP ("hybrid"; and "auto", the product's default),
all judged by the same exact whole-robot check (pregrasp.experiments.transport_bench). Keys:
success_<method> (fractions), median_s_<method>, p90_s_<method>, state_check_us (the fast
sphere-model checker, per state in a batch of 1000 random states of the book task's robot with
the held book), state_check_single_us (one state per call, as OMPL calls it), motion_check_us
(one 0.3 rad motion at 1 cm resolution), unsolved (the branches no method solves, with their
start's joint-space distance to the goal), start_set (S's own start per scene, the one the
planners take: the methods that solve it, its goal distance, the branch it coincides with).
Set PREGRASP_BENCH_TRANSPORT_SCENES=book_01,book_02 to run fewer scenes,
PREGRASP_BENCH_TRANSPORT_ROWS=FILE to keep every run as JSON lines.

Targets: success_hybrid >= 1.5 x success_rrtconnect_1s; median_s_hybrid <= 0.5 s; the hybrid's
path length and smoothness within 1.2 x straight CHOMP's on the cases both solve;
state_check_us <= 5.
"""

from __future__ import annotations

import os
import sys

import numpy as np
from rich.console import Console
from rich.table import Table

from _util import median_us
from pregrasp.experiments.book_bench import book_scenes
from pregrasp.experiments.transport_bench import METHODS, run
from pregrasp.io import dumps_json
from pregrasp.tasks import TaskCache


def checker_speed() -> dict:
    task = TaskCache(1).get("book_01")
    checker, chain = task.rrt_checker(), task.chain
    rng = np.random.default_rng(0)
    Q = rng.uniform(chain.lower, chain.upper, (1000, chain.dof))
    batch = median_us(lambda: checker.clearance(Q), repeats=30, warmup=3) / len(Q)
    single = median_us(lambda: checker.states_valid(Q[:1]), repeats=300)
    d = rng.normal(size=chain.dof)
    qb = np.clip(task.goal_q + 0.3 * d / np.linalg.norm(d), chain.lower, chain.upper)
    motion = median_us(lambda: checker.motion_valid(task.goal_q, qb), repeats=200)
    return {
        "state_check_us": round(batch, 2),
        "state_check_single_us": round(single, 1),
        "motion_check_us": round(motion, 1),
    }


def main() -> None:
    env = os.environ.get("PREGRASP_BENCH_TRANSPORT_SCENES")
    scenes = env.split(",") if env else book_scenes()
    res = run(scenes, progress=lambda r: print(".", end="", file=sys.stderr, flush=True))
    print(file=sys.stderr)
    if os.environ.get("PREGRASP_BENCH_TRANSPORT_ROWS"):  # every run, one JSON line each
        with open(os.environ["PREGRASP_BENCH_TRANSPORT_ROWS"], "w") as f:
            f.writelines(dumps_json(r) + "\n" for r in res["rows"])
    out = {"subproblems": res["subproblems"]}
    t = Table(title=f"transport: {res['subproblems']} sub-problems, one exact check judging all")
    for col in ("method", "success", "median s", "p90 s", "path length rad", "smoothness", "only this"):
        t.add_column(col)
    for m in METHODS:
        s = res["methods"][m]
        out[f"success_{m}"] = round(s["success"], 3)
        out[f"median_s_{m}"] = round(s["median_s"], 3)
        out[f"p90_s_{m}"] = round(s["p90_s"], 3)
        out[f"length_rad_{m}"] = None if s["median_length_rad"] is None else round(s["median_length_rad"], 2)
        out[f"smoothness_{m}"] = None if s["median_smoothness"] is None else round(s["median_smoothness"], 4)
        out[f"claimed_but_failed_exact_{m}"] = s["claimed_but_failed_exact"]
        t.add_row(
            m,
            f"{s['solved']}/{res['subproblems']}",
            f"{s['median_s']:.2f}",
            f"{s['p90_s']:.2f}",
            "-" if s["median_length_rad"] is None else f"{s['median_length_rad']:.2f}",
            "-" if s["median_smoothness"] is None else f"{s['median_smoothness']:.4f}",
            str(len(s["only_this"])),
        )
    for m in ("hybrid", "auto"):
        if "vs_chomp_on_both" in res["methods"][m]:
            v = res["methods"][m]["vs_chomp_on_both"]
            out[f"{m}_vs_chomp"] = {k: round(x, 3) if isinstance(x, float) else x for k, x in v.items()}
    out["unsolved"] = res["unsolved"]
    out["start_set"] = res["start_set"]  # S's own start per scene (the goal's IK branch), apart
    out["notes"] = res["notes"]
    out.update(checker_speed())
    out["targets"] = {
        "success_hybrid_over_rrtconnect_1s": 1.5,
        "median_s_hybrid": 0.5,
        "hybrid_vs_chomp_length_and_smoothness": 1.2,
        "state_check_us": 5.0,
    }
    Console(stderr=True).print(t)
    print(dumps_json(out))


if __name__ == "__main__":
    main()
