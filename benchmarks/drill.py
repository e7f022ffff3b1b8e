"""Drill task speed: the start cost (16) and CHOMP with it, against plain CHOMP, in one run.

The arms robot's right WAM, 101 waypoints, scene drill_01, the first seeded start of
`pregrasp bench drill`. CHOMP runs 100 iterations (tolerance 0) plain and with the table-plane
constraint and our start cost (u_f over motor loads with the arm's weight, u_d, the table walls),
in interleaved pairs; the ratio is the median of the per-pair ratios.
The paper: 30 -> 38 ms per iteration (x1.27), 3.1 -> 3.9 s for 100 iterations.
Targets: ratio <= 1.3; start cost with exact gradient and Gauss-Newton Hessian <= 30 us; the
exact gradient of u_f at least 5x faster than the paper's finite differences.
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from _util import median_us  # noqa: E402
from pregrasp.drill.torque import torque_cost, torque_cost_fd  # noqa: E402
from pregrasp.experiments.drill_bench import chomp_timing, drill_tasks, start_poses  # noqa: E402
from pregrasp.io import dumps_json


def main() -> None:
    task = drill_tasks()["ours"]
    q0 = start_poses(task, 1, 0)[0][1]
    fn = task.with_rest(q0).start_cost(*task.weights).fn
    exact = median_us(lambda: torque_cost(task.load, q0, task.W))
    fd = median_us(lambda: torque_cost_fd(task.load, q0, task.W), repeats=100)
    t = chomp_timing(task, q0, repeats=21)
    out = {
        "start_cost_us": round(median_us(lambda: fn(q0)), 1),
        "u_f_exact_gradient_us": round(exact, 1),
        "u_f_fd_gradient_us": round(fd, 1),
        "iter_ms_plain": round(t["iter_ms_plain"], 3),
        "iter_ms_constrained": round(t["iter_ms_constrained"], 3),
        "ratio": round(t["ratio"], 3),
        "ratio_quartiles": [round(x, 3) for x in t["ratio_quartiles"]],
        "hundred_iters_ms": round(t["hundred_ms_constrained"], 1),
        "paper": {"iter_ms_plain": 30, "iter_ms_constrained": 38, "hundred_iters_s": [3.1, 3.9]},
        "targets": {"ratio": 1.3, "start_cost_us": 30, "fd_over_exact": 5},
    }
    print(dumps_json(out))


if __name__ == "__main__":
    main()
