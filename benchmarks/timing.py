"""The time parametrization on every shipped scene. Prints one JSON object.

For each shipped scene, one Reconfiguration plan (seed 0; the drill's and the others' tasks as
they plan): its status, and for a success the motion's duration before (every segment at the
velocity limits, linear between waypoints: unbounded accelerations) and after the time
parametrization (velocity and acceleration limits x 0.9), the parametrization's time
(timing_ms; target <= 20 ms per plan) and the exact check of the timed motion's
(timing_check_ms), the worst ratios of the motion to the limits x scale, and the worst
finite-difference jerk. Medians over the successes.
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from pregrasp.errors import PregraspInputError  # noqa: E402
from pregrasp.io import dumps_json  # noqa: E402
from pregrasp.pipeline import plan  # noqa: E402
from pregrasp.scene.scene import shipped_scenes  # noqa: E402
from pregrasp.tasks import TaskCache  # noqa: E402


def main() -> None:
    cache = TaskCache(1)
    rows = {}
    plan("book_01", "reconfiguration", seed=0)  # compile kernels, import toppra
    for path in shipped_scenes():
        try:
            task = cache.get(str(path))
        except PregraspInputError as e:  # a published robot that is not installed
            rows[path.stem] = {"status": "skipped", "reason": e.problem}
            continue
        r = plan(task, "reconfiguration", seed=0)
        row = {"status": str(r.status), "stage": str(r.stage)}
        if r.success:
            t = r.timing
            row.update(
                duration_before_s=round(t.duration_before_s, 2),
                duration_after_s=round(t.duration_after_s, 2),
                timing_ms=round(1e3 * t.seconds, 1),
                timing_check_ms=round(1e3 * r.timings["timing_check_s"], 1),
                worst_velocity_ratio=round(t.worst_velocity_ratio, 4),
                worst_acceleration_ratio=round(t.worst_acceleration_ratio, 4),
                worst_jerk=round(t.worst_jerk, 1),
            )
        else:
            row["reason"] = r.reason[:160]
        rows[path.stem] = row
    ok = [v for v in rows.values() if v["status"] == "success"]
    out = {
        "scenes": rows,
        "successes": f"{len(ok)}/{len(rows)}",
        "timing_failures": sorted(k for k, v in rows.items() if v.get("stage") == "timing"),
        "timing_ms_median": float(np.median([v["timing_ms"] for v in ok])) if ok else None,
        "timing_check_ms_median": float(np.median([v["timing_check_ms"] for v in ok])) if ok else None,
        "duration_ratio_median": float(
            np.median([v["duration_after_s"] / v["duration_before_s"] for v in ok])
        )
        if ok
        else None,
        "targets": {"timing_ms_median": 20},
    }
    print(dumps_json(out))


if __name__ == "__main__":
    main()
