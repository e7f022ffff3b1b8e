"""Sweeps: the same cases through Ray and the local pool give the same rows; the cached lattice is
the built one and is built once; OMPL's own statistics script reads our logs."""

from __future__ import annotations

import json
import multiprocessing as mp
import shutil
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from pregrasp.algorithms import PAPER
from pregrasp.cache import ArtifactCache
from pregrasp.experiments import book_bench
from shared_tasks import TASKS


def _descends_from(pid: int, ancestor: int) -> bool:
    while pid > 1:
        if pid == ancestor:
            return True
        pid = int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
    return False


def _kill_first_ray_case(killed: list) -> None:
    """SIGKILL the first worker of this process's Ray seen running a case (its process title is
    ray::_ray_job; another test process's Ray is not ours), half a second into it; its pid goes
    into ``killed``."""
    import glob
    import os
    import signal

    t0 = time.monotonic()
    while time.monotonic() - t0 < 120:
        for f in glob.glob("/proc/[0-9]*/cmdline"):
            try:
                pid = int(f.split("/")[2])
                if Path(f).read_bytes().startswith(b"ray::_ray_job") and _descends_from(pid, os.getpid()):
                    time.sleep(0.5)
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
                    return
            except (OSError, ValueError):
                continue
        time.sleep(0.05)


# one test process runs this module: its module fixture is built once, not once per process
pytestmark = pytest.mark.xdist_group("sweeps")


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory):
    """One scene, one seed and one alpha, with equal CHOMP iterations as the budget (the
    deterministic rule), run by the local pool and by a local 2-CPU Ray, one cache shared. Under
    Ray, the first worker to run a case is killed (SIGKILL) half a second into it."""
    import threading

    from pregrasp.experiments import report as report_module

    root = tmp_path_factory.mktemp("sweeps")
    figures = report_module._figures
    report_module._figures = lambda *a, **k: []  # the figures are test_generate.py's
    killed: list = []
    try:
        runs = {}
        for executor in ("local", "ray"):
            killer = threading.Thread(target=_kill_first_ray_case, args=(killed,), daemon=True)
            if executor == "ray":
                killer.start()
            stats = book_bench.run_benchmark(
                root / executor,
                jobs=2,
                scenes=["book_01"],
                seeds=1,
                alphas=(1.0,),
                progress=False,
                executor=executor,
                cache=root / "cache",
                budget="iterations",
                ompl_log=root / executor / "ompl",
            )
            rows = [json.loads(x) for x in (root / executor / "results.jsonl").read_text().splitlines()]
            runs[executor] = (stats, sorted(rows, key=book_bench.case_key))
    finally:
        report_module._figures = figures
    runs["killed"] = killed
    return root, runs


def test_ray_and_the_local_pool_give_identical_rows(sweeps):
    """... although Ray lost a worker mid-case: the driver ran that case again and counted it."""
    _, runs = sweeps
    local, ray = runs["local"][1], runs["ray"][1]
    assert len(local) == len(ray) == 2  # one H1 seed, one H2 alpha
    assert [book_bench.comparable(r) for r in local] == [book_bench.comparable(r) for r in ray]
    assert len(runs["killed"]) == 1
    assert runs["ray"][0]["reruns"]["cases"] == 1 and runs["local"][0]["reruns"]["cases"] == 0
    assert sorted(r["run"]["attempts"] for r in ray) == [1, 2]
    # and the rows are real plans, not empty ones: Reconfiguration CHOMP solves book_01
    assert all(r["algorithms"]["reconfiguration"]["success"] for r in local)
    assert runs["ray"][0]["executor"] == "ray"
    # the rows came from worker processes, none of them the driver: the local pool's two (it
    # gives each of its workers a case at once)
    for executor in ("local", "ray"):
        assert all(r["run"]["worker"] != __import__("os").getpid() for r in runs[executor][1])
    assert len({r["run"]["worker"] for r in local}) == 2


def test_the_cache_is_built_once_and_every_worker_reads_it(sweeps):
    root, runs = sweeps
    first, second = runs["local"][0]["cache"], runs["ray"][0]["cache"]
    assert first["driver"]["lattice_build"] == 1 and first["driver"]["cost_field_build"] == 1
    assert second["driver"].get("lattice_build", 0) == 0 and second["driver"]["lattice_hit"] == 1
    for c in (first, second):
        assert c["every_worker_hit"] and c["worker_lattice_builds"] == 0, c
        assert c["worker_lattice_hits"] == c["workers"] >= 1
    # the cached lattice and field are the ones a fresh build gives
    task = TASKS.get("book_01")  # built without a cache
    from pregrasp.push.planner import PushPlanner

    cached = PushPlanner(task.scene, cache=ArtifactCache(root / "cache"))
    L0, L1 = task.push.lattice, cached.lattice
    for name in ("edge_u", "edge_v", "edge_cost", "edge_prim", "free_object", "hand_free"):
        np.testing.assert_array_equal(getattr(L0, name), getattr(L1, name), err_msg=name)
    f1, status, _ = cached.cost_field()
    assert status == "success"
    np.testing.assert_array_equal(task.field.dist, f1.dist)
    assert cached.cache.events["lattice_hit"] == 1 and cached.cache.events["cost_field_hit"] == 1
    # and so is the start set (IK on every edge pose: the rest of a book task's work done once)
    from pregrasp.tasks import TaskCache

    store = ArtifactCache(root / "cache")
    again = TaskCache(artifacts=store).get("book_01")
    assert store.events["start_set_hit"] == 1 and not store.events["start_set_build"]
    np.testing.assert_array_equal(again.start_set.poses, task.start_set.poses)
    np.testing.assert_array_equal(again.start_set.q, task.start_set.q)


def test_an_entry_of_the_wrong_type_under_a_key_is_set_aside_and_rebuilt(sweeps, tmp_path, capsys):
    """A valid entry (its hash right) that holds another artefact than its key names: the start
    set written under the cost field's key is set aside with one warning and the field rebuilt."""
    from pregrasp.cache import encode_entry
    from pregrasp.tasks import TaskCache

    root, _ = sweeps
    cache = tmp_path / "cache"
    shutil.copytree(root / "cache", cache)
    cache.chmod(0o700)
    task = TASKS.get("book_01")
    (fpath,) = cache.glob("cost_field-*.entry")
    fpath.write_bytes(encode_entry(fpath.name.removesuffix(".entry"), task.start_set))
    capsys.readouterr()
    store = ArtifactCache(cache)
    again = TaskCache(artifacts=store).get("book_01")
    assert store.events["cost_field_bad"] == 1 and store.events["cost_field_build"] == 1
    assert store.events["lattice_hit"] == 1 and store.events["start_set_hit"] == 1
    np.testing.assert_array_equal(again.field.dist, task.field.dist)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and fpath.name in err[0] and "does not hold what this run needs" in err[0]


def test_a_changed_scene_gets_a_new_key(sweeps):
    from pregrasp.push.lattice import PushOptions
    from pregrasp.push.planner import _lattice_key

    s = TASKS.get("book_01").scene
    c = ArtifactCache("/nonexistent")
    arms = ("right_arm", "left_arm")
    k0 = _lattice_key(c, s, PushOptions(), arms)
    import dataclasses

    moved = dataclasses.replace(s.obj, start=s.obj.start + np.array([0.01, 0.0, 0.0]))
    assert _lattice_key(c, dataclasses.replace(s, obj=moved), PushOptions(), arms) != k0
    assert _lattice_key(c, dataclasses.replace(s), PushOptions(), arms) == k0  # a copy: the same
    assert _lattice_key(c, s, PushOptions(resolution=0.02), arms) != k0
    assert _lattice_key(c, s, PushOptions(), ()) != k0  # the arms' reach ignored
    assert _lattice_key(c, s, PushOptions(), arms[:1]) != k0  # one arm's reach only


def _build_slowly(root, log):
    def build():
        with open(log, "a") as f:
            f.write("built\n")
        time.sleep(0.5)
        return {"value": 42}

    return ArtifactCache(root).get_or_build("thing", "thing-key", build)


def test_concurrent_processes_build_an_artefact_once(tmp_path):
    log = tmp_path / "log.txt"
    ctx = mp.get_context("fork")
    with ctx.Pool(2) as pool:
        got = pool.starmap(_build_slowly, [(tmp_path / "c", log), (tmp_path / "c", log)])
    assert got == [{"value": 42}, {"value": 42}]
    assert log.read_text().count("built") == 1


def test_ompl_s_statistics_script_reads_our_logs(sweeps, tmp_path):
    """OMPL's own `ompl_benchmark_statistics` turns the log into its SQLite database; the solved
    counts read back from it are the results' success counts, per algorithm and alpha."""
    root, runs = sweeps
    rows = runs["local"][1]
    logs = sorted((root / "local" / "ompl").glob("*.log"))
    assert [p.stem for p in logs] == ["book_01"]
    script = shutil.which("ompl_benchmark_statistics", path=str(Path(sys.executable).parent))
    assert script, "OMPL's ompl_benchmark_statistics (the ompl package's console script) is missing"
    db = tmp_path / "benchmark.db"
    subprocess.run([script, *map(str, logs), "-d", str(db)], check=True, capture_output=True, timeout=120)
    con = sqlite3.connect(db)
    got = {
        (name, settings): (n, solved)
        for name, settings, n, solved in con.execute(
            "SELECT p.name, p.settings, COUNT(*), SUM(r.solved) FROM runs r "
            "JOIN plannerConfigs p ON r.plannerid = p.id GROUP BY p.id"
        )
    }
    (exp,) = con.execute("SELECT name FROM experiments").fetchall()
    assert exp[0] == "book_01"
    for alg in PAPER:
        want = sum(r["algorithms"][alg]["success"] for r in rows)
        n, solved = got[(alg, "alpha = 1\n;")]
        assert (n, solved) == (len(rows), want), (alg, got)
    # the converter writes the same log from the results file
    from pregrasp.experiments.ompl_log import convert_jsonl

    (p,) = convert_jsonl(root / "local" / "results.jsonl", tmp_path / "conv")
    strip = [line for line in p.read_text().splitlines() if not line.startswith(("Starting", "Running"))]
    want = [line for line in logs[0].read_text().splitlines() if not line.startswith(("Starting", "Running"))]
    assert strip == want


def test_a_scene_s_content_address_is_the_same_in_every_process():
    """The cache's keys must not depend on the process: a scene's fingerprint once did (a set of
    frozensets ordered by repr, which follows per-process string hashing), and no run ever hit."""
    import os

    code = "from pregrasp.scene.scene import load_scene; print(load_scene('book_01').fingerprint())"
    out = {
        subprocess.run(
            [sys.executable, "-c", code],
            env={**os.environ, "PYTHONHASHSEED": str(seed)},
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        for seed in (1, 2)
    }
    assert len(out) == 1 and len(out.pop().strip()) == 64
