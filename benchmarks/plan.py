"""Planning speed. Prints one JSON object.

- plan_reconfiguration_s: one Reconfiguration CHOMP plan on book_01 (cost field + optimization +
  validation + arm follow), median over seeds, the scene's lattice and field rebuilt for each plan.
  Target <= 1 s (the paper's comparable figure: 3.9 s).
- bench_book_s: the full 126 x 3 equal-time benchmark plus the alpha sweep with 2 workers, from
  scratch. Target <= 10 min. Set PREGRASP_BENCH_SKIP_FULL=1 to skip it (it takes minutes).
"""

from __future__ import annotations

import json
import os
import tempfile
import time

import numpy as np

from pregrasp.planners import book as B


def main() -> None:
    B.plan("book_01", "reconfiguration", seed=0)  # compile kernels
    ts, ok = [], 0
    for seed in range(5):
        B._TASKS.clear()  # rebuild the lattice and cost field: part of the plan's cost
        t = time.perf_counter()
        r = B.plan("book_01", "reconfiguration", seed=seed)
        ts.append(time.perf_counter() - t)
        ok += r.success
    out = {
        "plan_reconfiguration_s": round(float(np.median(ts)), 3),
        "plan_reconfiguration_successes": f"{ok}/5",
    }
    if not os.environ.get("PREGRASP_BENCH_SKIP_FULL"):
        from pregrasp.experiments.book_bench import run_benchmark

        with tempfile.TemporaryDirectory() as d:
            t = time.perf_counter()
            run_benchmark(d, jobs=2, progress=False)
            out["bench_book_s"] = round(time.perf_counter() - t, 1)
    out["targets"] = {"plan_reconfiguration_s": 1.0, "bench_book_s": 600}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
