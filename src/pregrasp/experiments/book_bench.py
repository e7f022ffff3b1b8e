"""The book-to-shelf benchmark (paper Sec. VI-A): H1 and H2, faithfully to the protocol.

H1 protocol: per scene, 14 seeds; seed k's trajectory is the straight line in joint space from
the k-th start sampled uniformly on the constraint surface to the common goal (126 cases x 3
algorithms). Equal time: per case, every algorithm first runs once; the slowest single run sets
the budget; every algorithm then gets random restarts (new sampled starts; for Pre-Grasp, other
grasp configurations) until its own time reaches that budget; its best verified plan counts.
Measures: success rate; total cost (transport + alpha * reconfiguration) on cases where both
compared algorithms succeed; single-run time; paired t-tests.

H2: per scene, the case seeded at the optimal reconfiguration pose; total cost of each algorithm
for alpha on a log grid; Start-Set is the reconfiguration-informed variant (seeded there too);
"best of Pre-Grasp and Start-Set" is reported with the time both cost together.

Results: one JSON line per finished case (appended and flushed: an interrupted run resumes where
it stopped), then ``report.md`` and figures.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import time
from collections import Counter
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..algorithms import PAPER
from ..cache import ArtifactCache
from ..errors import BenchmarkError, BenchmarkInterrupted, PregraspInputError
from ..io import append_jsonl, dumps_json, write_text_atomic
from ..pipeline import complete, plan
from ..planners.result import PlanResult, StageError
from ..scene.scene import load_scene, shipped_scenes
from ..tasks import TaskCache

N_SEEDS = 14
TASKS = TaskCache()  # a worker's tasks: each scene built once per process (the pool's workers are processes)
ALPHAS = tuple(float(a) for a in np.logspace(-1, 1.5, 8))  # 0.1 ... 31.6


def book_scenes() -> list[str]:
    """The shipped scenes of the paper's book experiment: a book to put into a shelf slot."""
    out = []
    for p in shipped_scenes():
        s = load_scene(p)
        if s.obj.kind == "book" and s.goal.kind == "shelf_slot":
            out.append(p.stem)
    return out


def scene_id(scene: str) -> str:
    """How results name a scene: a shipped scene by its name, a scene file by its file name's stem."""
    return Path(scene).stem if str(scene).endswith((".yaml", ".yml")) else str(scene)


def scene_list(spec: str | None) -> list[str] | None:
    """Scenes from the CLI's --scenes: a directory (its *.yaml files, sorted) or a comma-separated
    list of names and paths; None for the shipped book scenes."""
    if not spec:
        return None
    if Path(spec).is_dir():
        files = sorted(str(p) for p in Path(spec).glob("*.yaml"))
        if not files:
            raise PregraspInputError(
                spec, "--scenes", "is a directory with no .yaml scene files", "scene files"
            )
        return files
    return [s for s in spec.split(",") if s]


def _summary(r: PlanResult) -> dict:
    def num(v):
        return float(v) if v is not None and np.isfinite(v) else None

    return {
        "success": r.success,
        "infeasible": r.status == "infeasible",  # no plan exists in the model (the evidence: the plan's)
        "stage": r.stage,
        "reason": r.reason,
        "total": num(r.costs.get("total")),
        "transport": num(r.costs.get("transport")),
        "reconfiguration_m": num(r.costs.get("reconfiguration_m")),
        "object_pose": None if r.object_pose is None else [float(v) for v in r.object_pose],
        "time_s": sum(r.timings.get(k, 0.0) for k in ("seed_s", "optimize_s", "validate_s", "push_s")),
        "arm_follow_s": r.timings.get("arm_follow_s", 0.0),
        "failure": r.failure,
        "seed_planner": r.info.get("seed_planner", ""),
        # the transport's length in joint space (rad): OMPL's "solution length"
        "transport_length_rad": None
        if r.transport is None or len(r.transport) < 2
        else float(np.linalg.norm(np.diff(np.asarray(r.transport, float), axis=0), axis=1).sum()),
    }


def _finite(x) -> float:
    return float(x) if x is not None and np.isfinite(x) else np.inf


BUDGETS = ("time", "iterations")


def _spent(r: PlanResult, budget: str) -> float:
    """What one run costs against the equal budget: its planning time (s), or its CHOMP
    iterations (at least 1: a run that fails before optimizing still counts)."""
    return _summary(r)["time_s"] if budget == "time" else float(max(1, r.iterations))


def run_case(
    scene: str,
    seed: int,
    alpha: float = 1.0,
    restart_budget: bool = True,
    seed_planner: str = "straight",
    budget: str = "time",
) -> dict:
    """One H1 case: every algorithm once, then equal-budget restarts (each from its own seed); the
    candidates (transport and push checked) are then fully planned and checked in increasing total
    cost, and the first whose every segment passes counts (the arm's planning is not timed: it is
    the same for every algorithm). ``budget``: "time" (the paper's equal time: the restarts depend
    on this machine's speed) or "iterations" (equal CHOMP iterations: deterministic, the same rows
    on any machine and executor)."""
    out = {"kind": "h1", "scene": scene_id(scene), "seed": seed, "alpha": alpha, "algorithms": {}}
    if budget != "time":
        out["budget"] = budget
    first = {}
    for alg in PAPER:
        first[alg] = plan(
            scene, alg, alpha, seed=seed, follow_arm=False, seed_planner=seed_planner, cache=TASKS
        )
    single_s = {a: _summary(r)["time_s"] for a, r in first.items()}
    single = {a: _spent(r, budget) for a, r in first.items()}
    limit = max(single.values())
    for alg in PAPER:
        runs = [first[alg]]
        used = single[alg]
        k = 0
        while restart_budget and used < limit and k < 20:
            k += 1
            r = plan(
                scene,
                alg,
                alpha,
                seed=1000 + 37 * seed + k,
                follow_arm=False,
                seed_planner=seed_planner,
                cache=TASKS,
            )
            used += _spent(r, budget)
            runs.append(r)
        n_candidates = sum(r.status == "candidate" for r in runs)  # before verification promotes them
        spent_s = sum(_summary(r)["time_s"] for r in runs)  # before verification adds to their times
        final, tried = _best_verified(scene, runs, alpha)
        s = _summary(final)
        s.update(
            single_run_s=single_s[alg],
            equal_time_s=spent_s,
            runs=len(runs),
            distinct_seeds=len({r.seed_digest for r in runs if r.seed_digest}),
            candidates=n_candidates,
            verified=tried,
        )
        out["algorithms"][alg] = s
    out["budget_s"] = max(single_s.values()) if budget == "time" else None
    if budget != "time":
        out["budget_iterations"] = limit
    out["s_reachable"] = _s_reachable(scene)
    return out


def _s_reachable(scene: str) -> bool:
    """Whether S has a pose a push reaches; False where the scene's task cannot be built (its
    cases' plans then say why: every algorithm fails at the stage that could not be built)."""
    try:
        task = TASKS.get(scene)
    except StageError:
        return False
    return task.pregrasp_pose()[0] is not None


def _best_verified(scene: str, runs: list[PlanResult], alpha: float) -> tuple[PlanResult, int]:
    """The cheapest candidate whose whole plan passes (or the first run's failure), and how many
    candidates were planned in full."""
    cands = sorted((r for r in runs if r.status == "candidate"), key=lambda r: r.costs["total"])
    task = TASKS.get(scene) if cands else None  # a candidate's scene has a task (its plan ran on it)
    last = None
    for i, r in enumerate(cands):
        full = complete(task, r)
        if full.success:
            return full, i + 1
        last = full
    return (last if last is not None else runs[0]), len(cands)


def run_alpha_case(scene: str, alpha: float, seed_planner: str = "straight") -> dict:
    """One H2 case: the three algorithms seeded at the optimal reconfiguration pose, at one alpha,
    each plan fully planned and checked."""
    out = {"kind": "h2", "scene": scene_id(scene), "alpha": alpha, "algorithms": {}}
    for alg in PAPER:
        r = plan(scene, alg, alpha, seed=0, start="optimum", seed_planner=seed_planner, cache=TASKS)
        out["algorithms"][alg] = _summary(r)
    return out


# ------------------------------------------------------------------------------------------------
def read_done(path: Path, repair: bool = True) -> list[dict]:
    """The kept cases of a results file. A last line cut by an interruption (no newline, or not
    JSON) is truncated away, so the file again ends at its last complete case and that case runs
    again once; a damaged line before the last is an error (the file is not ours to repair)."""
    if not path.exists():
        return []
    data = path.read_bytes()
    keep = data.rfind(b"\n") + 1  # bytes up to the last complete line
    rows = []
    lines = data[:keep].splitlines()
    for i, line in enumerate(lines):
        try:
            rows.append(json.loads(line))
        except (json.JSONDecodeError, UnicodeDecodeError):
            if i == len(lines) - 1:  # a last line written without its end: drop it
                keep -= len(line) + 1
                break
            raise PregraspInputError(
                path, f"line {i + 1}", "is not a JSON object", "a results file this benchmark wrote"
            ) from None
    if keep != len(data) and repair:
        with open(path, "r+b") as f:
            f.truncate(keep)
    return rows


def case_key(row: dict) -> tuple:
    """What names a case in a results file: (kind, scene, seed or alpha)."""
    return row["kind"], row["scene"], row.get("seed", row.get("alpha"))


class Job(NamedTuple):
    """One case as a worker gets it."""

    kind: str  # "h1" or "h2"
    scene: str  # a shipped scene's name or a scene file
    x: float  # the seed (h1) or alpha (h2)
    seed_planner: str
    budget: str
    cache_dir: str | None  # the artefact cache's directory (None: no cache)
    trust_cache: bool = False  # the user's --trust-cache (a directory others can write to)
    shipped: dict | None = None  # {file name: bytes}: artefacts that came through Ray's object store

    @property
    def key(self) -> tuple:
        """The case's key in a results file (:func:`case_key` of its row)."""
        return self.kind, scene_id(self.scene), self.x


def _job(job: Job):
    """One case in a worker: its row, or the exception it raised as a value (raised again by the
    parent, which ends the run): an input error as it is (it pickles), anything else as a
    BenchmarkError naming the case, with the worker's traceback -- an arbitrary exception might
    not pickle, and one that fails to cross the process boundary hangs the pool."""
    kind, scene, x, seed_planner, budget = job[:5]
    try:
        _use_cache(job.cache_dir, job.shipped, job.trust_cache)
        before = Counter(TASKS.artifacts.events) if TASKS.artifacts is not None else Counter()
        t0 = time.perf_counter()
        if kind == "h1":
            row = run_case(scene, int(x), seed_planner=seed_planner, budget=budget)
        else:
            row = run_alpha_case(scene, float(x), seed_planner=seed_planner)
        # how the case ran (not what it found): the worker and what it took from the cache
        events = Counter(TASKS.artifacts.events) - before if TASKS.artifacts is not None else {}
        row["run"] = {
            "worker": os.getpid(),
            "cache": dict(events),
            "wall_s": round(time.perf_counter() - t0, 3),
        }
        return row
    except PregraspInputError as e:
        return e
    except Exception as e:  # noqa: BLE001 -- reported by the parent with the case named
        import traceback

        return BenchmarkError(
            f"{kind} case {scene_id(scene)} {x}: {type(e).__name__}: {e}\n{traceback.format_exc()}"
        )


MAX_ATTEMPTS = 3  # a case whose worker dies this many times stops the run (it kills its worker)


def _worker_init() -> None:
    """Workers leave SIGINT to the parent, which stops them and keeps what finished, and die with
    it (Linux: a driver killed by SIGKILL leaves no orphan computing a case nobody will record)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _use_cache(cache_dir, shipped=None, trust: bool = False) -> None:
    """The worker's tasks build through the artefact cache in ``cache_dir`` (None: no cache);
    ``shipped``: {file name: bytes} of artefacts the driver built (a remote worker's disk does not
    have them: they came through Ray's object store), written where absent (and verified when
    read, like every entry). ``trust``: the user's --trust-cache."""
    if cache_dir is None:
        TASKS.artifacts = None
        return
    if TASKS.artifacts is None or str(TASKS.artifacts.root) != str(cache_dir):
        TASKS.clear()
        TASKS.artifacts = ArtifactCache(cache_dir, trust=trust)
    for name, data in (shipped or {}).items():
        TASKS.artifacts.install(name, data)


# numba compiles a kernel where it first runs (and caches it beside its source). Without a warm-up
# in the driver, each worker's first case compiled CHOMP's kernels inside its timed run: in a fresh
# clone at 287770d, 6.7 s of a single run that takes 0.25 s warm, and the equal-time protocol gave
# the other algorithms that long too (22.5 s of wall for the case against 2-4 s). Forked workers
# inherit the compiled kernels; the others load them from the cache.


def prebuild(scenes, cache: ArtifactCache) -> dict:
    """Each scene's work done once (a book's lattice, cost field and start set) built into
    ``cache`` by the driver before any case runs, so that every worker reads it; {scene id:
    [artefact file names]} (what Ray ships to remote workers). The first scene's task also plans
    once, untimed, to compile the kernels of a timed run (the comment above)."""
    tasks = TaskCache(size=1, artifacts=cache)
    out, warmed = {}, False
    for s in scenes:
        try:
            task = tasks.get(s)
        except StageError:  # no task (e.g. no push leaves the start): the cases say so, one by one
            continue
        out[scene_id(s)] = [cache.path(k).name for k in task.artifact_keys if cache.path(k).exists()]
        if not warmed:  # the kernels a timed run uses, compiled once here
            plan(task, "reconfiguration", seed=0, follow_arm=False)
            warmed = True
    return out


def _execute(
    todo: list, jobs: int, executor: str, address: str | None, shipped_by_scene=None, max_in_flight=None
):
    """Each job's row as it finishes (any order), by the executor: "local" (this process, or a
    pool of ``jobs`` forked workers) or "ray" (one Ray task per case: a local Ray of ``jobs`` CPUs
    started for the run, or the cluster at ``address``). Rows come back to the caller (the driver),
    which alone writes the results file. A case whose worker died (killed, out of memory) runs
    again, up to :data:`MAX_ATTEMPTS` times; its row's ``run.attempts`` counts the runs."""
    if executor == "ray":
        yield from _execute_ray(todo, jobs, address, shipped_by_scene or {}, max_in_flight)
    elif jobs > 1 and len(todo) > 1:
        yield from _execute_pool(todo, jobs)
    else:
        for job in todo:
            yield _attempted(_job(job), 1)


def _attempted(row, attempts: int):
    if isinstance(row, dict):
        row.setdefault("run", {})["attempts"] = attempts
    return row


def _worker_died(job: Job, attempts: int, how: str):
    """The case again (None), or the error that stops the run once it has killed its worker
    :data:`MAX_ATTEMPTS` times."""
    if attempts < MAX_ATTEMPTS:
        return None
    return BenchmarkError(
        f"{job.kind} case {scene_id(job.scene)} {job.x}: its worker died {attempts} times ({how})"
    )


def _pool_worker(conn) -> None:
    """A local pool's worker: cases from the driver, rows back, each as JSON (no pickles: nothing a
    worker sends is executed by the driver), until the driver closes the pipe."""
    _worker_init()
    while True:
        try:
            job = Job(*json.loads(conn.recv_bytes()))
        except (EOFError, OSError):
            return
        row = _job(job)
        if isinstance(row, PregraspInputError):
            msg = {"input_error": [row.source, row.field, row.problem, row.expected]}
        elif isinstance(row, Exception):
            msg = {"error": str(row)}
        else:
            msg = {"row": row}
        try:
            conn.send_bytes(dumps_json(msg).encode())
        except (BrokenPipeError, OSError):
            return


def _from_worker(data: bytes):
    msg = json.loads(data)
    if "row" in msg:
        return msg["row"]
    if "input_error" in msg:
        return PregraspInputError(*msg["input_error"])
    return BenchmarkError(msg["error"])


def _execute_pool(todo: list, jobs: int):
    """The local executor's pool (:func:`_execute`): ``jobs`` forked workers, each given one case
    at a time, so that the driver knows which case a worker that dies was running. A dead worker's
    case is queued again and a new worker started; a worker keeps its tasks between cases."""
    import multiprocessing as mp
    from multiprocessing.connection import wait

    ctx = mp.get_context("fork")
    waiting = list(todo)
    attempts: Counter = Counter()
    workers: dict = {}  # connection -> [process, the job it runs or None]
    try:
        while waiting or any(w[1] is not None for w in workers.values()):
            idle = [c for c, w in workers.items() if w[1] is None]
            while waiting and (idle or len(workers) < jobs):
                if idle:
                    conn = idle.pop()
                else:
                    conn, child = ctx.Pipe()
                    proc = ctx.Process(target=_pool_worker, args=(child,), daemon=True)
                    proc.start()
                    child.close()
                    workers[conn] = [proc, None]
                job = waiting.pop(0)
                try:
                    conn.send_bytes(dumps_json(list(job)).encode())
                except OSError:  # an idle worker that died: the case goes to another
                    workers.pop(conn)[0].join()
                    conn.close()
                    waiting.insert(0, job)
                    continue
                attempts[job.key] += 1
                workers[conn][1] = job
            # a worker's pipe and its process's sentinel both name it: whichever is ready first
            of = {c: c for c, w in workers.items() if w[1] is not None}
            of.update({w[0].sentinel: c for c, w in workers.items() if w[1] is not None})
            for ready in wait(list(of)):
                conn = of[ready]
                if conn not in workers or workers[conn][1] is None:  # handled by its other handle
                    continue
                proc, job = workers[conn]
                try:
                    data = conn.recv_bytes() if conn.poll() else None
                except (EOFError, OSError):
                    data = None
                if data is not None:
                    workers[conn][1] = None
                    yield _attempted(_from_worker(data), attempts[job.key])
                    continue
                proc.join()  # the worker died with its case: start another, run the case again
                del workers[conn]
                conn.close()
                err = _worker_died(job, attempts[job.key], f"exit code {proc.exitcode}")
                if err is not None:
                    yield err
                    return
                waiting.insert(0, job)
    finally:
        for conn, (proc, _) in workers.items():
            conn.close()
            proc.kill()
            proc.join()


def _reachable(address: str, timeout: float = 5.0) -> None:
    """A host:port (or ray://host:port) cluster address must accept a connection (Ray itself
    retries for minutes before it gives up): PregraspInputError naming --address otherwise."""
    import socket

    hostport = address.removeprefix("ray://")
    if ":" not in hostport:
        return  # "auto", "local": Ray finds (or refuses) those itself, at once
    host, _, port = hostport.rpartition(":")
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except (OSError, ValueError) as e:
        raise PregraspInputError(
            None,
            "--address",
            f"is {address!r}: nothing answers there ({e})",
            "the address of a running Ray cluster (ray start --head), e.g. auto or ray://host:10001",
        ) from None


def _ray_job(job: Job, shipped: dict | None):
    """A case as a Ray task: ``shipped`` (the scene's artefacts from the object store) in place."""
    return _job(job._replace(shipped=shipped))


def _execute_ray(
    todo: list, jobs: int, address: str | None, shipped_by_scene: dict, max_in_flight: int | None = None
):
    """Ray's executor (:func:`_execute`); ``max_in_flight``: at most this many cases submitted at
    once (None: all, Ray schedules them by their CPUs)."""
    try:
        import ray
    except ImportError:
        raise PregraspInputError(
            None, "--executor", "is ray, but Ray is not installed", "pip install 'pregrasp[cluster]'"
        ) from None
    started = not ray.is_initialized()
    if started:
        env = {"env_vars": {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}}
        if address is None:  # a local Ray for this run, as many CPUs as jobs
            ray.init(num_cpus=jobs, include_dashboard=False, log_to_driver=False, runtime_env=env)
        else:
            _reachable(address)
            try:
                ray.init(address=address, log_to_driver=False, runtime_env=env)
            except (ConnectionError, RuntimeError, ValueError) as e:
                raise PregraspInputError(
                    None,
                    "--address",
                    f"is {address!r}: no Ray cluster answers there ({type(e).__name__}: {e})",
                    "the address of a running cluster (ray start --head; e.g. auto or ray://host:10001)",
                ) from None
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(_ray_job)
        # each scene's artefacts once into the object store, shared by every task of that scene
        root = Path(todo[0].cache_dir) if todo and todo[0].cache_dir else None
        refs = {
            sid: ray.put({f: (root / f).read_bytes() for f in files})
            for sid, files in shipped_by_scene.items()
            if root is not None
        }
        waiting = list(todo)
        pending: list = []
        job_of: dict = {}
        attempts: Counter = Counter()
        # a worker process (or its node) that died mid-case: Ray's own retries are off, the driver
        # runs the case again and counts it, as the local pool does
        died = tuple(
            getattr(ray.exceptions, n)
            for n in ("WorkerCrashedError", "NodeDiedError", "LocalRayletDiedError")
            if hasattr(ray.exceptions, n)
        )

        def submit():
            while waiting and (max_in_flight is None or len(pending) < max_in_flight):
                job = waiting.pop(0)
                attempts[job.key] += 1
                # the reference a top-level argument: Ray hands the task its value
                ref = remote.remote(job, refs.get(scene_id(job.scene)))
                job_of[ref] = job
                pending.append(ref)

        try:
            submit()
            while pending:
                ready, pending = ray.wait(pending, num_returns=1)
                job = job_of.pop(ready[0])
                try:
                    row = ray.get(ready[0])
                except died as e:
                    err = _worker_died(job, attempts[job.key], type(e).__name__)
                    if err is not None:
                        yield err
                        return
                    waiting.insert(0, job)
                    submit()
                    continue
                submit()
                yield _attempted(row, attempts[job.key])
        finally:
            for p in pending:
                ray.cancel(p, force=True)
    finally:
        if started:
            ray.shutdown()


def _take(row, results: Path, done: list) -> None:
    if isinstance(row, Exception):
        raise row
    append_jsonl(results, row)
    done.append(row)


def check_scenes(scenes) -> None:
    """Every scene of a benchmark loads (PregraspInputError naming the first that does not), before
    any case runs."""
    for s in scenes:
        load_scene(s)


def run_benchmark(
    out: str | Path,
    jobs: int = 2,
    resume: bool = False,
    scenes=None,
    seeds: int = N_SEEDS,
    alphas=ALPHAS,
    progress: bool = True,
    seed_planner: str = "straight",
    executor: str = "local",
    address: str | None = None,
    cache: str | Path | None | bool = None,
    budget: str = "time",
    ompl_log: str | Path | None = None,
    max_in_flight: int | None = None,
    trust_cache: bool = False,
) -> dict:
    """Run (or resume) the whole benchmark into ``out``; returns the aggregated statistics.
    ``executor``/``address``: who runs the cases (:func:`_execute`); ``cache``: the artefact
    cache's directory (None: the default, ``~/.cache/pregrasp``; False: none); ``budget``: the
    equal-budget rule (:func:`run_case`); ``ompl_log``: a directory for the results in OMPL's
    benchmark log format as well (:mod:`pregrasp.experiments.ompl_log`); ``trust_cache``: use a
    cache directory that other users can write to (:func:`pregrasp.cache.check_private`). ``out``
    is locked for the run (:func:`lock_out`): a second run into it is refused. Raises
    BenchmarkInterrupted on SIGINT (the finished cases kept), BenchmarkError or PregraspInputError
    when a case fails to run (the run stops, the finished cases kept)."""
    from rich.progress import Progress

    if seeds < 1 or jobs < 1:
        raise PregraspInputError(None, "seeds" if seeds < 1 else "jobs", "is below 1", "a whole number >= 1")
    if executor not in ("local", "ray"):
        raise PregraspInputError(None, "--executor", f"is {executor!r}", "local or ray")
    if budget not in BUDGETS:
        raise PregraspInputError(None, "--budget", f"is {budget!r}", " or ".join(BUDGETS))
    scenes = scenes or book_scenes()
    check_scenes(scenes)
    store = None if cache is False else ArtifactCache(None if cache is None else cache, trust=trust_cache)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with lock_out(out):  # before any work: a second run into out is refused
        results = out / "results.jsonl"
        if not resume and results.exists():
            results.unlink()
        done = read_done(results)
        have = {case_key(r) for r in done}
        cdir = None if store is None else str(store.root)
        jobs_all = [
            Job("h1", s, k, seed_planner, budget, cdir, trust_cache) for s in scenes for k in range(seeds)
        ]
        jobs_all += [Job("h2", s, a, seed_planner, budget, cdir, trust_cache) for s in scenes for a in alphas]
        todo = [j for j in jobs_all if j.key not in have]
        total = len(done) + len(todo)
        t0 = time.perf_counter()
        built = {}
        if todo:
            try:
                t_pre = time.perf_counter()
                files = prebuild(sorted({j.scene for j in todo}), store) if store is not None else {}
                built = {"prebuild_s": time.perf_counter() - t_pre, **dict(store.events if store else {})}
                _use_cache(cdir, trust=trust_cache)  # the in-process and forked workers' tasks use it too
                with Progress(disable=not progress) as bar:
                    task = bar.add_task("book benchmark", total=len(todo))
                    for row in _execute(todo, jobs, executor, address, files, max_in_flight):
                        _take(row, results, done)
                        bar.advance(task)
            except KeyboardInterrupt:  # what the file holds is what is kept (a row may be mid-append)
                raise BenchmarkInterrupted(len(read_done(results)), total, results) from None
        stats = aggregate(done)
        stats["wall_s"] = time.perf_counter() - t0
        stats["ran_now"] = len(todo)
        stats["seed_planner"] = seed_planner
        stats["executor"] = executor if address is None else f"{executor} at {address}"
        stats["budget"] = budget
        stats["cache"] = cache_summary(done, built, cdir)
        stats["reruns"] = rerun_summary(done[len(done) - len(todo) :] if todo else [])
        from .report import write_report

        write_report(out, done, stats, sources={scene_id(x): x for x in scenes})
        write_text_atomic(out / "stats.json", dumps_json(stats, indent=1) + "\n")
        if ompl_log is not None:
            from .ompl_log import write_ompl_logs

            stats["ompl_logs"] = [str(p) for p in write_ompl_logs(done, ompl_log)]
        return stats


@contextlib.contextmanager
def lock_out(out: Path):
    """An exclusive lock on ``out`` for one run, taken before any work (PregraspInputError, the
    CLI's exit 2, when another run holds it). A POSIX record lock: it dies with the process that
    holds it (a killed run never blocks --resume), and forked workers do not inherit it."""
    fd = os.open(out / ".lock", os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
    try:
        try:
            fcntl.lockf(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            other = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
            raise PregraspInputError(
                out,
                "--out",
                f"is in use by another run of this benchmark (pid {other})",
                "another --out, or that run's end (then --resume continues it)",
            ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield
    finally:
        os.close(fd)  # releases the lock


def _timing(key: str) -> bool:
    """Whether a row's field is a time: every one is named in seconds, ``*_s`` (time_s,
    arm_follow_s, single_run_s, equal_time_s, budget_s), and nothing else is."""
    return key.endswith("_s")


def comparable(row: dict) -> dict:
    """A results row without what depends on the run rather than the case (its timings, the
    worker and the cache it used): two runs of the same cases agree on this exactly."""
    out = {k: v for k, v in row.items() if k != "run" and not _timing(k)}
    out["algorithms"] = {
        a: {k: v for k, v in s.items() if not _timing(k)} for a, s in row["algorithms"].items()
    }
    return out


def rerun_summary(rows: list[dict]) -> dict:
    """The cases of a run that ran again because their worker died (``run.attempts`` > 1)."""
    again = [r for r in rows if (r.get("run") or {}).get("attempts", 1) > 1]
    return {
        "cases": len(again),
        "runs_lost": sum(r["run"]["attempts"] - 1 for r in again),
        "keys": [list(case_key(r)) for r in again],
    }


def cache_summary(rows: list[dict], built: dict, cache_dir) -> dict:
    """What the artefact cache did in a run: the driver's builds (and the time they took), and per
    worker the cases that read a lattice and cost field from disk against those that built one."""
    workers: dict = {}
    for r in rows:
        run = r.get("run") or {}
        c = run.get("cache") or {}
        w = workers.setdefault(str(run.get("worker", "?")), {"lattice_hit": 0, "lattice_build": 0})
        for k in w:
            w[k] += int(c.get(k, 0))
    return {
        "dir": cache_dir,
        "driver": built,
        "workers": len(workers),
        "worker_lattice_hits": sum(w["lattice_hit"] for w in workers.values()),
        "worker_lattice_builds": sum(w["lattice_build"] for w in workers.values()),
        "every_worker_hit": bool(workers) and all(w["lattice_build"] == 0 for w in workers.values()),
    }


def _paired_t(name: str, a: np.ndarray, b: np.ndarray) -> dict:
    """Means and the paired t-test of Reconfiguration CHOMP's ``a`` against another's ``b``, keys
    prefixed by ``name``; empty with fewer than two pairs."""
    from scipy import stats

    if len(a) < 2:
        return {}
    t = stats.ttest_rel(a, b)
    return {
        f"{name}_reconfiguration": float(a.mean()),
        f"{name}_other": float(b.mean()),
        f"{name}_t": float(t.statistic),
        f"{name}_dof": len(a) - 1,
        f"{name}_p": float(t.pvalue),
    }


def aggregate(rows: list[dict]) -> dict:
    """Success rates, paired costs and times with t-tests, and the H1 / H2 verdicts."""
    h1 = [r for r in rows if r["kind"] == "h1"]
    out = {"cases": len(h1), "success": {}, "single_run_s": {}, "pairs": {}}
    for a in PAPER:
        ok = [r["algorithms"][a]["success"] for r in h1]
        out["success"][a] = float(np.mean(ok)) if ok else float("nan")
        out["single_run_s"][a] = (
            float(np.median([r["algorithms"][a]["single_run_s"] for r in h1])) if h1 else np.nan
        )
    for other in ("pregrasp", "startset"):
        both = [
            r
            for r in h1
            if r["algorithms"]["reconfiguration"]["success"] and r["algorithms"][other]["success"]
        ]
        c_r = np.array([_finite(r["algorithms"]["reconfiguration"]["total"]) for r in both])
        c_o = np.array([_finite(r["algorithms"][other]["total"]) for r in both])
        t_r = np.array([r["algorithms"]["reconfiguration"]["single_run_s"] for r in h1])
        t_o = np.array([r["algorithms"][other]["single_run_s"] for r in h1])
        out["pairs"][other] = (
            {"n_both": len(both)} | _paired_t("cost", c_r, c_o) | _paired_t("time", t_r, t_o)
        )
    # Pre-Grasp where it can succeed at all: cases whose S has a pose a push reaches
    reach = [r for r in h1 if r.get("s_reachable")]
    out["s_reachable_cases"] = len(reach)
    out["pregrasp_success_where_s_reachable"] = (
        float(np.mean([r["algorithms"]["pregrasp"]["success"] for r in reach])) if reach else None
    )
    # failures per stage, and for pushes that could not reach the optimizer's pose, why
    out["failures"] = {}
    for a in PAPER:
        fails = [r["algorithms"][a] for r in h1 if not r["algorithms"][a]["success"]]
        stages: dict = {}
        for f in fails:
            stages[f["stage"]] = stages.get(f["stage"], 0) + 1
        targets: dict = {}
        for f in fails:
            if f["stage"] == "push_lattice" and (f.get("failure") or {}).get("target"):
                targets[f["failure"]["target"]] = targets.get(f["failure"]["target"], 0) + 1
        out["failures"][a] = {"stages": stages, "push_targets": targets}
    # cases with a certified claim that no plan exists, apart from those where none was found
    out["infeasible"] = {a: sum(bool(r["algorithms"][a].get("infeasible")) for r in h1) for a in PAPER}
    out["infeasible_cases"] = sum(all(r["algorithms"][a].get("infeasible") for a in PAPER) for r in h1)
    # beside the paper: success difference, relative cost difference where both succeed, time ratio
    out["vs_paper"] = {}
    for o in ("pregrasp", "startset"):
        p = out["pairs"][o]
        out["vs_paper"][o] = {
            "success_difference": out["success"]["reconfiguration"] - out["success"][o],
            "cost_lower_fraction": (
                (p["cost_other"] - p["cost_reconfiguration"]) / p["cost_other"]
                if p.get("cost_other")
                else None
            ),
            "time_ratio": (p["time_reconfiguration"] / p["time_other"] if p.get("time_other") else None),
        }
    s = out["success"]
    higher = all(s["reconfiguration"] > s[o] for o in ("pregrasp", "startset"))
    lower = all(
        out["pairs"][o].get("cost_p", 1.0) < 0.05
        and out["pairs"][o]["cost_reconfiguration"] < out["pairs"][o]["cost_other"]
        for o in ("pregrasp", "startset")
    )
    out["h1_verdict"] = (
        "supported"
        if higher and lower
        else "partly supported (higher success, cost difference not significant or not lower)"
        if higher
        else "not supported"
    )
    out.update(aggregate_h2(rows))
    return out


def aggregate_h2(rows: list[dict]) -> dict:
    """H2 (the alpha trade-off) of the rows: per alpha the success rates, costs and times of
    Reconfiguration CHOMP and of the best of the other two, and the verdict."""
    out: dict = {}
    h2 = [r for r in rows if r["kind"] == "h2"]
    curve = {}
    for r in h2:
        a = r["alpha"]
        c = curve.setdefault(
            a,
            {
                "reconfiguration": [],
                "pregrasp": [],
                "startset": [],
                "best_other": [],
                "best_other_time": [],
                "reconfiguration_time": [],
            },
        )
        al = r["algorithms"]
        tot = {k: (_finite(al[k]["total"]) if al[k]["success"] else np.inf) for k in PAPER}
        for k in PAPER:
            c[k].append(tot[k])
        c["best_other"].append(min(tot["pregrasp"], tot["startset"]))
        c["best_other_time"].append(al["pregrasp"]["time_s"] + al["startset"]["time_s"])
        c["reconfiguration_time"].append(al["reconfiguration"]["time_s"])
    h2s = {}
    wins = []
    for a in sorted(curve):
        c = curve[a]
        rec, best = np.array(c["reconfiguration"]), np.array(c["best_other"])
        fin = np.isfinite(rec) & np.isfinite(best)
        h2s[a] = {
            "reconfiguration_success": float(np.isfinite(rec).mean()),
            "best_other_success": float(np.isfinite(best).mean()),
            "reconfiguration_cost": float(rec[fin].mean()) if fin.any() else None,
            "best_other_cost": float(best[fin].mean()) if fin.any() else None,
            "pregrasp_cost": _mean_finite(c["pregrasp"]),
            "startset_cost": _mean_finite(c["startset"]),
            "reconfiguration_time_s": float(np.mean(c["reconfiguration_time"])),
            "best_other_time_s": float(np.mean(c["best_other_time"])),
        }
        if fin.any():
            wins.append(float(np.mean(rec[fin] <= best[fin] + 1e-9)))
    out["h2"] = h2s
    n_pairs = sum(
        int(
            np.sum(
                np.isfinite(np.array(curve[a]["reconfiguration"]))
                & np.isfinite(np.array(curve[a]["best_other"]))
            )
        )
        for a in curve
    )
    rate = [h2s[a]["reconfiguration_success"] - h2s[a]["best_other_success"] for a in h2s]
    if n_pairs < 5:
        gap = f"{np.mean(rate):+.0%}" if rate else "n/a"
        out["h2_verdict"] = (
            f"inconclusive: only {n_pairs} (alpha, scene) pairs where both succeed; Reconfiguration "
            f"CHOMP's success rate minus the best other's averages {gap} over alpha"
        )
    else:
        gap = f"{np.mean(rate):+.0%}" if rate else "n/a"
        on_cost = "supported on cost" if np.mean(wins) >= 0.5 else "not supported on cost"
        out["h2_verdict"] = (
            f"{on_cost} over the {n_pairs} (alpha, scene) pairs where both succeed; Reconfiguration "
            f"CHOMP's success rate minus the best other's averages {gap} over alpha"
        )
    out["h2_pairs"] = n_pairs
    out["h2_reconfiguration_no_worse_fraction"] = float(np.mean(wins)) if wins else None
    return out


def _mean_finite(v):
    v = np.array(v, float)
    v = v[np.isfinite(v)]
    return float(v.mean()) if len(v) else None
