"""Pushing in physics, open loop against closed loop, under perturbations (pregrasp.sim.pushing).

For every shipped book scene with a pregrasp target (argmin u_R* over S that a push reaches), the
planned push from the book's start to that target is executed in MuJoCo by a two-finger pusher at
the hand's contact spread: open loop (the planned contact poses as planned) and closed loop (the
cost-to-go policy from the observed pose), nominally and under each perturbation: the book's
start 1 cm / 10 deg off, table friction x0.5 and x1.5, the hand 1 cm off along the face, the book
resting on its four corners only. Success: the book within 1 cm and 5 deg of the target. The
bare pusher's world is the table (no obstacles, no arm). Prints a table (stderr) and one JSON
object with ``open_loop_success`` and ``closed_loop_success`` over all scene x perturbation runs.
"""

from __future__ import annotations

import os
import sys
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from pregrasp.io import dumps_json  # noqa: E402
from pregrasp.scene.scene import shipped_scenes  # noqa: E402
from pregrasp.sim.pusher import two_finger  # noqa: E402
from pregrasp.sim.pushing import closed_loop, open_loop, pose_error  # noqa: E402
from pregrasp.tasks import TaskCache  # noqa: E402

TOL = (0.01, np.radians(5.0))


def perturbations(scene):
    mu = scene.obj.mu_table
    s = np.asarray(scene.obj.start, float)
    return {
        "none": {},
        "start 1 cm / 10 deg": {"object_pose": s + [0.01, 0.0, np.radians(10.0)]},
        "mu_table x0.5": {"mu_table": 0.5 * mu},
        "mu_table x1.5": {"mu_table": 1.5 * mu},
        "hand 1 cm along the face": {"hand_offset": 0.01},
        "corners only": {"support_grid": (2, 2)},
    }


def main() -> None:
    tasks = TaskCache()
    rows = []
    t0 = time.perf_counter()
    for path in shipped_scenes():
        try:
            task = tasks.get(path.stem)
        except Exception:  # noqa: BLE001 -- a scene without a book task or a reachable target is skipped
            continue
        if task.kind != "book":
            continue
        target = task.pregrasp_pose()[0]
        if target is None:
            continue
        pr = task.push_to(target)
        lattice = task.push.lattice
        for name, kw in perturbations(task.scene).items():
            row = {"scene": path.stem, "perturbation": name}
            for mode in ("open", "closed"):
                pusher = two_finger(task.scene, lattice.contact.halfwidth, **kw)
                final = open_loop(pusher, pr.path) if mode == "open" else closed_loop(pusher, lattice, target)
                d, a = pose_error(final, target)
                row[mode] = {
                    "error_cm": round(100 * d, 2),
                    "error_deg": round(float(np.degrees(a)), 2),
                    "success": bool(d <= TOL[0] and a <= TOL[1]),
                    "simulated_s": round(pusher.data.time, 1),
                }
            rows.append(row)
            o, c = row["open"], row["closed"]
            print(
                f"{row['scene']:>14} {name:>26}: open {o['error_cm']:7.2f} cm {o['error_deg']:6.1f} deg"
                f" {'ok' if o['success'] else '--'} | closed {c['error_cm']:7.2f} cm"
                f" {c['error_deg']:6.1f} deg {'ok' if c['success'] else '--'}",
                file=sys.stderr,
                flush=True,
            )
    n = len(rows)
    out = {
        "runs": n,
        "open_loop_success": sum(r["open"]["success"] for r in rows) / n if n else None,
        "closed_loop_success": sum(r["closed"]["success"] for r in rows) / n if n else None,
        "per_perturbation": {
            p: {
                "open": sum(r["open"]["success"] for r in rows if r["perturbation"] == p),
                "closed": sum(r["closed"]["success"] for r in rows if r["perturbation"] == p),
                "of": sum(r["perturbation"] == p for r in rows),
            }
            for p in dict.fromkeys(r["perturbation"] for r in rows)
        },
        "rows": rows,
        "tolerance": {"distance_m": TOL[0], "angle_deg": 5.0},
        "bench_push_physics_s": round(time.perf_counter() - t0, 1),
    }
    print(dumps_json(out))


if __name__ == "__main__":
    main()
