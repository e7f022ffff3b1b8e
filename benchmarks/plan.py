"""Planning speed. Prints one JSON object.

- plan_reconfiguration_s: one whole Reconfiguration CHOMP plan on book_01 from scratch (lattice,
  cost field, start set, placement, optimization, the push, the pushing arm with its transfers,
  the grasp approach, every segment checked exactly), the scene's task rebuilt for each plan;
  median over seeds. Target <= 1.5 s (the paper's comparable figure: 3.9 s, without any of the
  checks).
- plan_reconfiguration_cached_s: the same with the scene's work done once read from a warm
  artefact cache (lattice, cost field, start set: what every plan of a sweep after the first
  does); the task's other parts (goal IK, checkers) still built for each plan. Target <= 0.5 s.
- validate_ms_per_plan: the exact whole-robot check of every segment of one successful plan
  (median over repeats of the same plan).
- panda_validate: the same check of one Panda plan (panda_book_01: example-robot-data's collision
  meshes, checked as their hulls), its checkpoints, and its time per checkpoint against the WAM
  plan's above (the two plans differ in length; per checkpoint is the like-for-like figure).
  Target: ratio <= 2. Null without example-robot-data.
- timing_ms_per_plan: the time parametrization of a successful plan's segments (TOPP-RA through
  toppra, every sample verified; median over the seeds' plans), target <= 20 ms; timing_check_ms:
  the exact check of the timed motion; duration_before_s / duration_after_s: the plan's motion
  with every segment at the velocity limits (linear between waypoints, unbounded accelerations)
  and timed within velocity and acceleration limits x 0.9 (medians).
- cost_field_cache_hit_s / cost_field_build_s: a scene's push lattice and cost field (book_03)
  read from the artefact cache (pregrasp.cache) against built (median of 3 each).
- ray_speedup_2_workers: one scene (book_01) x 14 seeds through --executor ray with 1 and with 2
  Ray workers busy (one local Ray of 2 CPUs, started once and not timed; equal CHOMP iterations as
  the budget, so both do the same work), the ratio of the wall times, in one run. Target >= 1.7.
- bench_book_s: the full 126 x 3 equal-time benchmark plus the alpha sweep with 2 workers, from
  scratch. Set PREGRASP_BENCH_SKIP_FULL=1 to skip it (it takes minutes).
"""

from __future__ import annotations

import os
import tempfile
import time

import numpy as np

from pregrasp.io import dumps_json
from pregrasp.pipeline import plan
from pregrasp.tasks import TaskCache


def _cache_times() -> dict:
    from pregrasp.cache import ArtifactCache
    from pregrasp.push.planner import PushPlanner
    from pregrasp.scene import load_scene

    scene = load_scene("book_03")
    built, hit = [], []
    with tempfile.TemporaryDirectory() as d:
        for i in range(3):
            t = time.perf_counter()
            PushPlanner(scene).cost_field()
            built.append(time.perf_counter() - t)
            cache = ArtifactCache(os.path.join(d, str(i)))
            PushPlanner(scene, cache=cache).cost_field()  # build and store
            t = time.perf_counter()
            PushPlanner(scene, cache=ArtifactCache(cache.root)).cost_field()
            hit.append(time.perf_counter() - t)
    return {
        "cost_field_build_s": round(float(np.median(built)), 3),
        "cost_field_cache_hit_s": round(float(np.median(hit)), 4),
    }


def _ray_speedup() -> dict:
    """One local Ray of 2 CPUs for both sweeps (its start-up not timed): the cases submitted one
    at a time (1 worker busy), then two at a time."""
    import ray

    from pregrasp.experiments.book_bench import run_benchmark

    wall = {}
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             runtime_env={"env_vars": {"NUMBA_NUM_THREADS": "1"}})  # fmt: skip
    try:
        with tempfile.TemporaryDirectory() as d:
            for workers in (1, 2):
                t = time.perf_counter()
                run_benchmark(
                    os.path.join(d, str(workers)),
                    jobs=workers,
                    scenes=["book_01"],
                    seeds=14,
                    alphas=(),
                    progress=False,
                    executor="ray",
                    cache=os.path.join(d, "cache"),
                    budget="iterations",
                    max_in_flight=workers,
                )
                wall[workers] = time.perf_counter() - t
    finally:
        ray.shutdown()
    return {
        "ray_1_worker_s": round(wall[1], 1),
        "ray_2_workers_s": round(wall[2], 1),
        "ray_speedup_2_workers": round(wall[1] / wall[2], 2),
    }


def _validate_ms(task, result) -> float:
    task = task.view(result.grasp["index"]) if result.grasp else task  # the plan's grasp
    vs = []
    for _ in range(5):
        t = time.perf_counter()
        for seg in result.segments:  # each by the task's own check (a held one with the hand closed)
            task.check(seg)
        vs.append(time.perf_counter() - t)
    return 1e3 * float(np.median(vs))


def _panda_validate(wam_ms_per_checkpoint: float) -> dict | None:
    from pregrasp.errors import PregraspInputError

    try:
        task = TaskCache(1).get("panda_book_01")
    except PregraspInputError:  # example-robot-data is not installed
        return None
    r = plan(task, "reconfiguration", seed=0)
    if not r.success:
        return {"plan": r.status}
    ms = _validate_ms(task, r)
    n = int(sum(s.validation.checkpoints for s in r.segments))
    return {
        "validate_ms_per_plan": round(ms, 1),
        "checkpoints": n,
        "ms_per_checkpoint_ratio_to_wam": round(ms / n / wam_ms_per_checkpoint, 2),
    }


def main() -> None:
    plan("book_01", "reconfiguration", seed=0)  # compile kernels
    ts, ok, last, timed = [], 0, None, []
    for seed in range(5):
        t = time.perf_counter()
        r = plan("book_01", "reconfiguration", seed=seed)  # no cache: building the task is part of it
        ts.append(time.perf_counter() - t)
        ok += r.success
        last = r if r.success else last
        if r.success:
            rep = r.timing
            timed.append(
                (rep.seconds, r.timings["timing_check_s"], rep.duration_before_s, rep.duration_after_s)
            )
    out = {
        "plan_reconfiguration_s": round(float(np.median(ts)), 3),
        "plan_reconfiguration_successes": f"{ok}/5",
    }
    if timed:
        med = np.median(np.array(timed), axis=0)
        out.update(
            timing_ms_per_plan=round(1e3 * float(med[0]), 1),
            timing_check_ms=round(1e3 * float(med[1]), 1),
            duration_before_s=round(float(med[2]), 2),
            duration_after_s=round(float(med[3]), 2),
        )
    from pregrasp.cache import ArtifactCache

    with tempfile.TemporaryDirectory() as d:
        plan("book_01", "reconfiguration", seed=0, cache=TaskCache(artifacts=ArtifactCache(d)))  # warm
        tc = []
        for seed in range(5):
            t = time.perf_counter()
            plan("book_01", "reconfiguration", seed=seed, cache=TaskCache(artifacts=ArtifactCache(d)))
            tc.append(time.perf_counter() - t)
    out["plan_reconfiguration_cached_s"] = round(float(np.median(tc)), 3)
    if last is not None:
        task = TaskCache(1).get("book_01")
        wam_ms = _validate_ms(task, last)
        out["validate_ms_per_plan"] = round(wam_ms, 1)
        out["validate_checkpoints_per_plan"] = int(sum(s.validation.checkpoints for s in last.segments))
        out["panda_validate"] = _panda_validate(wam_ms / out["validate_checkpoints_per_plan"])
    out.update(_cache_times())
    out.update(_ray_speedup())
    if not os.environ.get("PREGRASP_BENCH_SKIP_FULL"):
        from pregrasp.experiments.book_bench import run_benchmark

        with tempfile.TemporaryDirectory() as d:
            t = time.perf_counter()
            run_benchmark(d, jobs=2, progress=False)
            out["bench_book_s"] = round(time.perf_counter() - t, 1)
    out["targets"] = {
        "plan_reconfiguration_cached_s": 0.5,
        "validate_ms_per_plan": 20,
        "timing_ms_per_plan": 20,
        "panda_validate.ms_per_checkpoint_ratio_to_wam": 2,
        "ray_speedup_2_workers": 1.7,
        "bench_book_s": 180,
    }
    print(dumps_json(out))


if __name__ == "__main__":
    main()
