"""Plans in physics: a successful plan of every shipped scene run in MuJoCo (`pregrasp simulate`).

Per scene the first successful plan of Reconfiguration CHOMP over seeds 0-3 (the drill: fixed
start too), simulated without video twice: open loop (the pushes exactly as planned) and closed
loop (the default of `pregrasp simulate`: the rest of the push re-planned from the observed book
after each push run, sim.replan). Per scene: where the object ends against its goal, the push's
error at its end, the re-plans, unexpected contacts, and the time to simulate the whole plan.
Target: every simulated plan reaches its goal (closed loop); simulation faster than real time
(real_time_factor > 1).
"""

from __future__ import annotations

import os
import tempfile
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from pregrasp.io import dumps_json  # noqa: E402
from pregrasp.pipeline import plan  # noqa: E402
from pregrasp.planners.files import write_plan  # noqa: E402
from pregrasp.scene.scene import shipped_scenes  # noqa: E402
from pregrasp.sim.run import simulate  # noqa: E402
from pregrasp.tasks import TaskCache  # noqa: E402


def main() -> None:
    tasks = TaskCache()
    rows = {}
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as d:
        for path in shipped_scenes():
            name = path.stem
            try:
                task = tasks.get(name)
            except Exception as e:  # noqa: BLE001 -- a scene whose task cannot be built is reported
                rows[name] = {"planned": False, "reason": str(e)}
                continue
            r = None
            for seed in range(4):
                r = plan(task, "reconfiguration", seed=seed)
                if r.success:
                    break
            if not r.success:
                rows[name] = {"planned": False, "reason": f"{r.stage}: {r.reason[:120]}"}
                continue
            f = os.path.join(d, f"{name}.json")
            write_plan(r, f, scene=task.scene)
            ol = simulate(f, closed_loop=False)
            rep = simulate(f)
            push = [s["object_error_cm"] for s in ol["segments"] if s["label"] in ("push", "slide")]
            rows[name] = {
                "planned": True,
                "seed": seed,
                "in_goal_open_loop": ol["final"]["in_goal"],
                "final_error_cm_open_loop": ol["final"]["object_error_cm"],
                "in_goal": rep["final"]["in_goal"],
                "replans": len(rep["replans"]),
                "replans_failed": sum(r["status"] == "failed" for r in rep["replans"]),
                "final_error_cm": rep["final"]["object_error_cm"],
                "final_error_deg": rep["final"]["object_error_deg"],
                "last_push_error_cm_open_loop": push[-1] if push else None,
                "unexpected_contacts": rep["unexpected_contacts"],
                "simulated_s": rep["simulated_s"],
                "wall_s": rep["wall_s"],
                "real_time_factor": rep["real_time_factor"],
            }
    sim = [v for v in rows.values() if v.get("planned")]
    out = {
        "scenes": rows,
        "simulated": len(sim),
        "in_goal": sum(v["in_goal"] for v in sim),
        "in_goal_open_loop": sum(v["in_goal_open_loop"] for v in sim),
        # closed loop, the wall time of its re-plans included
        "median_real_time_factor": float(np.median([v["real_time_factor"] for v in sim])) if sim else None,
        "bench_simulate_s": round(time.perf_counter() - t0, 1),
        "targets": {"in_goal": "every simulated plan", "real_time_factor": "> 1"},
    }
    print(dumps_json(out))


if __name__ == "__main__":
    main()
