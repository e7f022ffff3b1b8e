"""Plans in physics: a successful plan of every shipped scene run in MuJoCo (`pregrasp simulate`).

Per scene the first successful plan of Reconfiguration CHOMP over seeds 0-3 (the drill: fixed
start too), simulated without video three times: with the object welded to the hand while held
(`--weld`), open loop (the pushes exactly as planned) and closed loop (the rest of the push
re-planned from the observed book after each push run, sim.replan); and closed loop as
`pregrasp simulate` runs by default, the object held by the grasp as it is: a hand that closes
by its fingers' friction (plan schema 8), a fixed gripper by its contacts alone. Per scene: where
the object ends against its goal, the push's error at its end, the re-plans, unexpected contacts,
the time to simulate the whole plan, and for the grasp as it is, whether it reached the goal, the
slip in the hand and the friction the grasp's quality says it needs (the plan's).
Targets: every simulated plan reaches its goal, welded and by its fingers alone; simulation faster
than real time (real_time_factor > 1).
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
            ol = simulate(f, closed_loop=False, weld=True)
            rep = simulate(f, weld=True)
            own = simulate(f)  # the grasp as it is: the fingers' friction, or a fixed gripper
            quality = (r.grasp or {}).get("hand") or {}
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
                "grasp": own["grasp"],
                "in_goal_own_grasp": own["final"]["in_goal"],
                "final_error_cm_own_grasp": own["final"]["object_error_cm"],
                "slip_mm_own_grasp": None if own["slip"] is None else own["slip"]["mm"],
                "slip_deg_own_grasp": None if own["slip"] is None else own["slip"]["deg"],
                "friction_needed": quality.get("friction_needed"),
                "mu_finger": quality.get("mu_finger"),
            }
    sim = [v for v in rows.values() if v.get("planned")]
    out = {
        "scenes": rows,
        "simulated": len(sim),
        "in_goal": sum(v["in_goal"] for v in sim),
        "in_goal_open_loop": sum(v["in_goal_open_loop"] for v in sim),
        # the grasp as it is, no weld: by the fingers' friction where the hand closes
        "goal_reached_friction": sum(v["in_goal_own_grasp"] for v in sim if v["grasp"] == "friction"),
        "simulated_friction": sum(v["grasp"] == "friction" for v in sim),
        "goal_reached_fixed_gripper": sum(v["in_goal_own_grasp"] for v in sim if v["grasp"] == "fixed"),
        "simulated_fixed_gripper": sum(v["grasp"] == "fixed" for v in sim),
        "slip_mm_median": _median([v["slip_mm_own_grasp"] for v in sim if v["grasp"] == "friction"]),
        # closed loop, the wall time of its re-plans included
        "median_real_time_factor": float(np.median([v["real_time_factor"] for v in sim])) if sim else None,
        "bench_simulate_s": round(time.perf_counter() - t0, 1),
        "targets": {
            "in_goal": "every simulated plan",
            "goal_reached_friction": "every plan whose hand closes",
            "real_time_factor": "> 1",
        },
    }
    print(dumps_json(out))


def _median(values):
    values = [v for v in values if v is not None]
    return float(np.median(values)) if values else None


if __name__ == "__main__":
    main()
