"""`pregrasp` (cli.main) with the book benchmark's cases replaced by quick fakes of the same row
shape, so that tests of the sweep machinery (a worker or the driver killed, the disk full, two runs
into one --out) run it for real in seconds: ``python tests/fault_harness.py bench book ...``.
FAKE_CASE_S (environment) is how long each case takes; the report's figures are skipped."""

from __future__ import annotations

import os
import sys
import time

from pregrasp import cli
from pregrasp.algorithms import PAPER
from pregrasp.experiments import book_bench, report
from pregrasp.planners.result import PlanResult


def fake_case(scene, seed, alpha=1.0, restart_budget=True, seed_planner="straight", budget="time") -> dict:
    time.sleep(float(os.environ.get("FAKE_CASE_S", "1")))
    sid = book_bench.scene_id(scene)
    r = PlanResult("failed", "transport", "a fake case (tests/fault_harness.py)", sid, "x", alpha, seed)
    s = book_bench._summary(r)
    s.update(single_run_s=0.0, equal_time_s=0.0, runs=1, distinct_seeds=0, candidates=0, verified=0)
    algorithms = {a: dict(s) for a in PAPER}
    return {
        "kind": "h1",
        "scene": sid,
        "seed": seed,
        "alpha": alpha,
        "algorithms": algorithms,
        "budget_s": 0.0,
    }


if __name__ == "__main__":  # imported (by tests/test_faults.py), it changes nothing
    book_bench.run_case = fake_case
    report._figures = lambda *a, **k: []
    sys.exit(cli.main(sys.argv[1:]))
