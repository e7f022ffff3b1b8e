"""Plan every shipped book scene with every algorithm and seeds 0..N-1, write the plan files, and
replay every success with the independent checker (tools/replay_check.py). Prints one JSON object
and writes it to OUT/summary.json (with OUT/<scene>_<algorithm>_<seed>.json plan files).

    python tools/plan_grid.py OUT [--seeds 4] [--seed-planner auto] [--scenes book_01,...]
"""

from __future__ import annotations

import argparse
import time
from collections import Counter
from pathlib import Path

from pregrasp.algorithms import PAPER
from pregrasp.experiments.book_bench import book_scenes
from pregrasp.io import dumps_json, write_text_atomic
from pregrasp.pipeline import plan
from pregrasp.planners.files import write_plan
from pregrasp.tasks import TaskCache
from replay_check import replay


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--seed-planner", default="auto")
    ap.add_argument("--scenes")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    scenes = a.scenes.split(",") if a.scenes else book_scenes()
    rows = []
    t0 = time.perf_counter()
    tasks = TaskCache()
    for sc in scenes:
        task = tasks.get(sc)
        for alg in PAPER:
            for seed in range(a.seeds):
                t = time.perf_counter()
                r = plan(task, alg, seed=seed, seed_planner=a.seed_planner)
                dt = time.perf_counter() - t
                f = out / f"{sc}_{alg}_{seed}.json"
                write_plan(r, f, scene=task.scene)
                problems = replay(str(f)) if r.success else []
                rows.append(
                    {
                        "scene": sc,
                        "algorithm": alg,
                        "seed": seed,
                        "status": r.status,
                        "stage": r.stage,
                        "reason": r.reason,
                        "seed_planner": r.info.get("seed_planner", ""),
                        "time_s": round(dt, 2),
                        "replay_problems": problems,
                    }
                )
                verdict = (problems or "ok") if r.success else "-"
                print(
                    f"{sc} {alg:15s} {seed} {r.status:7s} {r.stage:12s} {dt:5.1f}s replay: {verdict}",
                    flush=True,
                )
    succ = [r for r in rows if r["status"] == "success"]
    summary = {
        "plans": len(rows),
        "successes": len(succ),
        "successes_by_algorithm": {alg: sum(r["algorithm"] == alg for r in succ) for alg in PAPER},
        "successes_by_scene": {sc: sum(r["scene"] == sc for r in succ) for sc in scenes},
        "successes_failing_the_independent_replay": sum(bool(r["replay_problems"]) for r in succ),
        "failures_by_stage": dict(Counter(r["stage"] for r in rows if r["status"] != "success")),
        "seed_planner": a.seed_planner,
        "seeds": a.seeds,
        "wall_s": round(time.perf_counter() - t0, 1),
        "rows": rows,
    }
    write_text_atomic(out / "summary.json", dumps_json(summary, indent=1))
    print(dumps_json({k: v for k, v in summary.items() if k != "rows"}))


if __name__ == "__main__":
    main()
