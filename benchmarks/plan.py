"""Planning speed. Prints one JSON object.

- plan_reconfiguration_s: one whole Reconfiguration CHOMP plan on book_01 from scratch (lattice,
  cost field, start set, placement, optimization, the push, the pushing arm with its transfers,
  the grasp approach, every segment checked exactly), the scene's task rebuilt for each plan;
  median over seeds. Target <= 1.5 s (the paper's comparable figure: 3.9 s, without any of the
  checks).
- validate_ms_per_plan: the exact whole-robot check of every segment of one successful plan
  (median over repeats of the same plan).
- bench_book_s: the full 126 x 3 equal-time benchmark plus the alpha sweep with 2 workers, from
  scratch. Set PREGRASP_BENCH_SKIP_FULL=1 to skip it (it takes minutes).
"""

from __future__ import annotations

import os
import tempfile
import time

import numpy as np

from pregrasp.io import dumps_json
from pregrasp.planners.algorithms import plan
from pregrasp.planners.segments import check_segment
from pregrasp.tasks import TaskCache


def main() -> None:
    plan("book_01", "reconfiguration", seed=0)  # compile kernels
    ts, ok, last = [], 0, None
    for seed in range(5):
        t = time.perf_counter()
        r = plan("book_01", "reconfiguration", seed=seed)  # no cache: building the task is part of it
        ts.append(time.perf_counter() - t)
        ok += r.success
        last = r if r.success else last
    out = {
        "plan_reconfiguration_s": round(float(np.median(ts)), 3),
        "plan_reconfiguration_successes": f"{ok}/5",
    }
    if last is not None:
        task = TaskCache(1).get("book_01")
        vs = []
        for _ in range(5):
            t = time.perf_counter()
            for seg in last.segments:
                check_segment(task.checker, seg, task.T_g, task.free_chain.fingers)
            vs.append(time.perf_counter() - t)
        out["validate_ms_per_plan"] = round(1e3 * float(np.median(vs)), 1)
        out["validate_checkpoints_per_plan"] = int(sum(s.validation.checkpoints for s in last.segments))
    if not os.environ.get("PREGRASP_BENCH_SKIP_FULL"):
        from pregrasp.experiments.book_bench import run_benchmark

        with tempfile.TemporaryDirectory() as d:
            t = time.perf_counter()
            run_benchmark(d, jobs=2, progress=False)
            out["bench_book_s"] = round(time.perf_counter() - t, 1)
    out["targets"] = {"plan_reconfiguration_s": 1.5, "bench_book_s": 360}
    print(dumps_json(out))


if __name__ == "__main__":
    main()
