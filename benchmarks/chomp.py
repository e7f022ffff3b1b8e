"""CHOMP iteration speed: plain vs. constrained with a start cost, measured in one run.

HERB's right WAM, 101 waypoints, the full sphere model (16 spheres), shipped scene book_03
(table, one obstacle, bookshelf: 11 boxes). Both variants run a fixed number of iterations
(tolerance 0), in interleaved pairs, so the ratio (the median of the per-pair ratios of the
100-iteration times, with its quartiles) is measured under the same machine load.
The paper: 30 ms and 38 ms per iteration (+27 %), 3.1 s and 3.9 s for 100 iterations.
Targets: <= 0.5 ms, <= 0.65 ms, ratio <= 1.3, 100 iterations <= 65 ms.
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from pregrasp.chomp import (  # noqa: E402
    Chomp,
    ChompOptions,
    PlanarFieldStartCost,
    TablePlaneConstraint,
    TransportProblem,
    straight_line,
)
from pregrasp.experiments.timing import paired_timing  # noqa: E402
from pregrasp.geometry import inverse  # noqa: E402
from pregrasp.io import dumps_json
from pregrasp.robot.ik import solve_ik  # noqa: E402
from pregrasp.scene import load_scene  # noqa: E402


def main() -> None:
    scene = load_scene("book_03")
    chain, world = scene.chain(), scene.collision_world()
    Tg = scene.obj.T_tool_object
    goal = solve_ik(chain, scene.goal.T_world_object @ inverse(Tg), rng=0).q
    start = solve_ik(chain, scene.T_world_object((-0.1, -0.315, 0.0)) @ inverse(Tg), rng=0).q
    xi0 = straight_line(start, goal)

    def bowl(x, y, th):  # a smooth planar start cost standing in for the push cost field
        d = np.array([x + 0.05, y + 0.3])
        return float(d @ d), np.array([2 * d[0], 2 * d[1], 0.0])

    opts = ChompOptions(iterations=100, min_iterations=100, tolerance=0.0)
    plain = Chomp(TransportProblem(chain, world, goal), options=opts)
    cons = Chomp(
        TransportProblem(
            chain,
            world,
            goal,
            start_free=True,
            constraints=[TablePlaneConstraint(scene.table.T_world_table, Tg)],
            start_cost=PlanarFieldStartCost(bowl, scene.table.T_world_table, Tg),
        ),
        options=opts,
    )
    t = paired_timing(plain, cons, xi0, repeats=21)
    out = {
        "iter_ms_plain": round(t["iter_ms_plain"], 3),
        "iter_ms_constrained": round(t["iter_ms_constrained"], 3),
        "ratio": round(t["ratio"], 3),
        "ratio_quartiles": [round(x, 3) for x in t["ratio_quartiles"]],
        "hundred_iters_ms": round(t["hundred_ms_constrained"], 1),
        "hundred_iters_ms_plain": round(t["hundred_ms_plain"], 1),
        "paper": {"iter_ms_plain": 30, "iter_ms_constrained": 38, "hundred_iters_s": [3.1, 3.9]},
        "targets": {"iter_ms_plain": 0.5, "iter_ms_constrained": 0.65, "ratio": 1.3, "hundred_iters_ms": 65},
    }
    print(dumps_json(out))


if __name__ == "__main__":
    main()
