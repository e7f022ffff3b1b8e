"""Faults: cache entries that hold data, never code, and are verified on every read; a private
cache directory; sweeps that survive a killed worker or driver, a full disk and a second run into
their --out. The sweep tests run the real CLI and its real pool (tests/fault_harness.py fakes only
the cases' planning), and kill real processes."""

from __future__ import annotations

import contextlib
import json
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from pregrasp import cli
from pregrasp.cache import ArtifactCache, decode_entry, encode_entry
from pregrasp.errors import PregraspInputError
from pregrasp.experiments import book_bench

HARNESS = Path(__file__).with_name("fault_harness.py")


# -- the cache ------------------------------------------------------------------------------------
class _Payload:
    """A pickle that runs a shell command when loaded (the issue's exploit)."""

    def __init__(self, marker: Path):
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def _thing(n=5):
    return {"xs": np.arange(n, dtype=float), "name": "thing", "shape": (n,), "inf": float("inf")}


def _fits(obj):
    return isinstance(obj, dict) and np.shape(obj.get("xs")) == (5,)


def test_a_pickled_entry_is_never_executed_but_set_aside_and_rebuilt(tmp_path, capsys):
    root = tmp_path / "cache"
    store = ArtifactCache(root)
    key = store.key("thing", "a")
    marker = tmp_path / "PWNED"
    root.mkdir(mode=0o700)
    evil = pickle.dumps(_Payload(marker))
    store.path(key).write_bytes(evil)  # under the entry's own name
    (root / f"{key}.pkl").write_bytes(evil)  # and under the old format's name
    got = store.get_or_build("thing", key, _thing, fits=_fits)
    assert not marker.exists()
    np.testing.assert_array_equal(got["xs"], np.arange(5.0))
    assert store.events["thing_bad"] == 1 and store.events["thing_build"] == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(store.path(key)) in err[0] and "rebuilding" in err[0]
    assert len(list((root / "set-aside").iterdir())) == 1
    # what was rebuilt reads back, verified
    again = ArtifactCache(root)
    assert again.get_or_build("thing", key, lambda: pytest.fail("rebuilt"), fits=_fits)["name"] == "thing"
    assert again.events["thing_hit"] == 1


def _damaged(data: bytes, key: str, other: bytes) -> dict:
    flipped = bytearray(data)
    flipped[-3] ^= 0xFF
    return {
        "truncated": data[: len(data) // 2],
        "a byte flipped": bytes(flipped),
        "empty": b"",
        "foreign (another key's entry)": other,
        "an older format": data.replace(b'"format": 2', b'"format": 1', 1),
        "wrong-shaped": encode_entry(key, _thing(7)),
        "wrong type": encode_entry(key, [1, 2, 3]),
        "not an entry": b"PK\x03\x04 a zip, or anything else",
    }


@pytest.mark.parametrize("case", list(_damaged(b"x" * 100, "k", b"").keys()))
def test_a_bad_entry_is_set_aside_with_one_warning_and_rebuilt(tmp_path, capsys, case):
    root = tmp_path / "cache"
    store = ArtifactCache(root)
    key, other = store.key("thing", "a"), store.key("thing", "b")
    store.store(key, _thing())
    bad = _damaged(store.path(key).read_bytes(), key, encode_entry(other, _thing()))[case]
    store.path(key).write_bytes(bad)
    got = store.get_or_build("thing", key, _thing, fits=_fits)
    np.testing.assert_array_equal(got["xs"], np.arange(5.0))
    assert store.events["thing_bad"] == 1 and store.events["thing_build"] == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("pregrasp: warning: cache entry ") and key in err[0]
    assert decode_entry(bytearray(store.path(key).read_bytes()), key)["name"] == "thing"


def test_an_entry_holds_only_registered_types_and_numeric_arrays():
    with pytest.raises(ValueError, match="cannot be stored"):
        encode_entry("k", {"f": os.system})
    with pytest.raises(ValueError, match="dtype object"):
        encode_entry("k", np.array([None, 1], dtype=object))
    # a forged entry naming a type outside the registry, its hash right, is refused on read
    import pregrasp.cache as c

    structure = {"$obj": "Popen", "fields": {"args": ["touch", "PWNED"]}}
    header = {
        "format": c.FORMAT,
        "key": "k",
        "sha256": c._digest(structure, [], b""),
        "arrays": [],
        "data": structure,
    }
    text = json.dumps(header).encode()
    with pytest.raises(c.EntryError, match="not one a cache entry may hold"):
        decode_entry(c.MAGIC + len(text).to_bytes(8, "little") + text, "k")


def test_the_cache_directory_is_private_and_one_others_can_write_is_refused(tmp_path, capsys):
    root = tmp_path / "new" / "cache"
    store = ArtifactCache(root)
    store.store(store.key("thing", "a"), _thing())
    assert root.stat().st_mode & 0o777 == 0o700
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o777)
    with pytest.raises(PregraspInputError, match="writable by others"):
        ArtifactCache(shared)
    ArtifactCache(shared, trust=True)  # opted in
    out = tmp_path / "out"
    argv = ["bench", "book", "--scenes", "book_01", "--seeds", "1", "--alphas", "", "--out", str(out)]
    assert cli.main([*argv, "--cache", str(shared)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(shared) in err[0] and "--trust-cache" in err[0]
    assert not out.exists()  # refused before any work


# -- sweeps -----------------------------------------------------------------------------------------
ARGS = ["bench", "book", "--scenes", "book_01", "--alphas", "", "--no-cache"]


def _bench(out: Path, *extra: str, seeds: int = 4) -> list[str]:
    """The harness's command line (a separate process: the driver that a test kills)."""
    return [sys.executable, str(HARNESS), *ARGS, "--seeds", str(seeds), "--out", str(out), *extra]


@pytest.fixture
def fake_cases(monkeypatch):
    """This process's (and its forked workers') cases are the harness's fakes, ``case_s`` long."""
    import fault_harness

    monkeypatch.setattr(book_bench, "run_case", fault_harness.fake_case)
    from pregrasp.experiments import report

    monkeypatch.setattr(report, "_figures", lambda *a, **k: [])

    def set_case_s(s: float):
        monkeypatch.setenv("FAKE_CASE_S", str(s))

    return set_case_s


def _in_process(out: Path, *extra: str, seeds: int = 4) -> int:
    return cli.main([*ARGS, "--seeds", str(seeds), "--out", str(out), *extra])


def _children(pid: int) -> list[int]:
    try:
        return [int(x) for x in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except OSError:
        return []


def _until(what, timeout: float = 60.0, step: float = 0.05):
    t = time.monotonic()
    while not (v := what()):
        assert time.monotonic() - t < timeout, "timed out"
        time.sleep(step)
    return v


def _rows(out: Path) -> list[dict]:
    f = out / "results.jsonl"
    return [json.loads(x) for x in f.read_text().splitlines()] if f.exists() else []


def _keys(rows) -> list:
    return sorted(book_bench.case_key(r) for r in rows)


def _want(n: int) -> list:
    return [("h1", "book_01", k) for k in range(n)]


@contextlib.contextmanager
def _deadline(seconds: int):
    """Fail (not hang) when the block has not ended within ``seconds``."""

    def expire(*_):
        raise TimeoutError(f"still running after {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def _in_thread(fn, *args):
    import threading

    box: dict = {}
    t = threading.Thread(target=lambda: box.setdefault("v", fn(*args)), daemon=True)
    t.start()
    return t, box


def test_a_worker_killed_mid_case_has_its_case_run_again(tmp_path, fake_cases):
    fake_cases(1.5)
    out = tmp_path / "o"
    me = os.getpid()

    def kill_one():
        workers = _until(lambda: len(_children(me)) == 2 and _children(me))
        time.sleep(0.5)  # both in their first case
        os.kill(workers[0], signal.SIGKILL)

    killer, _ = _in_thread(kill_one)
    with _deadline(60):  # the old pool waited forever for the lost case
        assert _in_process(out, "--jobs", "2") == 0
    killer.join(1)
    rows = _rows(out)
    assert _keys(rows) == _want(4)  # every case once
    stats = json.loads((out / "stats.json").read_text())
    assert stats["reruns"]["cases"] == 1 and stats["reruns"]["runs_lost"] == 1
    assert sorted(r["run"]["attempts"] for r in rows) == [1, 1, 1, 2]


def test_a_case_that_kills_every_worker_it_gets_stops_the_run_after_three(
    tmp_path, fake_cases, monkeypatch, capsys
):
    import fault_harness

    fake_cases(0.0)

    def deadly(scene, seed, *a, **k):
        if seed == 1:
            os.kill(os.getpid(), signal.SIGKILL)
        return fault_harness.fake_case(scene, seed)

    monkeypatch.setattr(book_bench, "run_case", deadly)
    out = tmp_path / "o"
    with _deadline(60):
        assert _in_process(out, "--jobs", "2") == 1
    err = capsys.readouterr().err
    assert "h1 case book_01 1: its worker died 3 times (exit code -9)" in err
    assert ("h1", "book_01", 1) not in _keys(_rows(out))  # the others that finished are kept


def test_a_killed_driver_s_run_is_completed_by_resume_with_no_case_lost_or_run_twice(tmp_path, fake_cases):
    out = tmp_path / "o"
    p = subprocess.Popen(_bench(out, "--jobs", "2", seeds=6), env={**os.environ, "FAKE_CASE_S": "0.8"})
    _until(lambda: len(_rows(out)) >= 2)
    workers = _children(p.pid)
    p.kill()
    p.wait()
    kept = _rows(out)
    # the workers die with their driver (no orphan computing a case nobody records)
    _until(lambda: not any(Path(f"/proc/{w}").exists() for w in workers), timeout=10)
    fake_cases(0.0)
    assert _in_process(out, "--jobs", "2", "--resume", seeds=6) == 0  # the killed run's lock died with it
    rows = _rows(out)
    assert _keys(rows) == _want(6)
    assert rows[: len(kept)] == kept


def test_a_second_run_into_the_same_out_is_refused_before_any_work(tmp_path, fake_cases, capsys):
    out = tmp_path / "o"
    first = subprocess.Popen(_bench(out, "--jobs", "1"), env={**os.environ, "FAKE_CASE_S": "0.5"})
    _until(lambda: (out / ".lock").exists() and (out / ".lock").read_text().strip() == str(first.pid))
    fake_cases(0.0)
    capsys.readouterr()
    assert _in_process(out, "--jobs", "1") == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "in use by another run" in err[0] and str(first.pid) in err[0]
    assert first.wait(timeout=60) == 0
    assert _keys(_rows(out)) == _want(4)


@pytest.fixture
def small_disk(tmp_path):
    """A 256 KiB tmpfs (root can mount one: the tests run as root here and in CI)."""
    d = tmp_path / "disk"
    d.mkdir()
    r = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(d)], capture_output=True, text=True
    )
    if r.returncode != 0:
        pytest.skip(
            f"a small tmpfs cannot be mounted here ({r.stderr.strip()}): the disk-full tests need one"
        )
    try:
        yield d
    finally:
        subprocess.run(["umount", "-l", str(d)], check=False)


def _fill(disk: Path) -> Path:
    """Fill ``disk`` to the last byte."""
    f = disk / "filler"
    with open(f, "wb", buffering=0) as h:
        for chunk in (4096, 64, 1):
            try:
                while True:
                    h.write(b"\0" * chunk)
            except OSError:
                pass
    return f


def test_a_full_disk_while_results_are_written_keeps_every_complete_row(small_disk, fake_cases, capsys):
    fake_cases(0.3)
    out = small_disk / "o"

    def fill_after_two_rows():
        _until(lambda: len(_rows(out)) >= 2)
        return _fill(small_disk)

    filling, filler = _in_thread(fill_after_two_rows)
    assert _in_process(out, "--jobs", "1", seeds=8) == 1
    filling.join(10)
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "disk is full" in lines[0] and "results.jsonl" in lines[0]
    assert (out / "results.jsonl").read_bytes().endswith(b"\n")
    kept = _rows(out)  # every line a whole row
    assert 2 <= len(kept) < 8
    filler["v"].unlink()
    fake_cases(0.0)
    assert _in_process(out, "--jobs", "1", "--resume", seeds=8) == 0
    assert _keys(_rows(out)) == _want(8)


def test_a_full_disk_while_a_plan_is_written_leaves_the_old_plan(small_disk):
    from pregrasp.pipeline import plan
    from pregrasp.planners.files import write_plan

    r = plan("book_01", seed=-1)  # a failed plan: written all the same, as the CLI does
    target = small_disk / "p.json"
    write_plan(r, target)
    old = target.read_bytes()
    _fill(small_disk)
    r.reason = r.reason + " " + "x" * 20000  # a bigger file than the disk has room for
    with pytest.raises(OSError) as e:
        write_plan(r, target)
    assert e.value.errno in (28, 122) and e.value.filename == str(target)
    assert target.read_bytes() == old
    assert sorted(p.name for p in small_disk.iterdir()) == ["filler", "p.json"]  # no temporary file


# -- bad input --------------------------------------------------------------------------------------
@pytest.mark.parametrize("argv", [[], ["bench"], ["scenes"]])
def test_a_command_without_its_subcommand_prints_its_usage_and_commands(argv, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(argv)
    assert e.value.code == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    assert cap.err.startswith("usage: pregrasp")
    import argparse

    def commands(parser):
        return next(x for x in parser._actions if isinstance(x, argparse._SubParsersAction)).choices

    parser = cli.build_parser()
    for a in argv:
        parser = commands(parser)[a]
    assert all(n in cap.err for n in commands(parser))


@pytest.mark.parametrize("seed", [-1, 1.5, "3", True])
def test_a_bad_seed_is_an_input_failure_before_any_work(seed):
    from pregrasp.pipeline import plan

    t = time.perf_counter()
    r = plan("book_01", seed=seed)
    assert not r.success and r.stage == "input" and "seed" in r.reason and repr(seed) in r.reason
    assert time.perf_counter() - t < 0.5  # no task was built
