"""Interruptions: SIGINT ends a benchmark with one line and exit 130, keeping every finished case;
resume repairs a cut last line and never runs a kept case again; a worker's exception ends the run
with that error instead of hanging; results are strict JSON."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

# A benchmark whose cases are fakes (the machinery under test is the runner's, not the planner's).
FAKE = r"""
import sys, time
from pregrasp.experiments import book_bench as bb
from pregrasp.errors import PregraspInputError
MODE = sys.argv[1]

def fake_case(scene, seed, alpha=1.0, restart_budget=True, seed_planner="straight", budget="time"):
    if MODE == "raise" and seed == 1:
        raise RuntimeError("boom in a worker")
    if MODE == "input" and seed == 1:
        raise PregraspInputError("some.yaml", "object.start", "is wrong", "a right one")
    time.sleep(0.25)
    return {"kind": "h1", "scene": bb.scene_id(scene), "seed": seed, "alpha": alpha,
            "algorithms": {}, "worst": float("inf")}

def fake_alpha(scene, alpha, seed_planner="straight"):
    time.sleep(0.25)
    return {"kind": "h2", "scene": bb.scene_id(scene), "alpha": alpha, "algorithms": {}}

bb.run_case, bb.run_alpha_case = fake_case, fake_alpha
from pregrasp.cli import main
sys.exit(main(sys.argv[2:]))
"""


def _start(tmp_path: Path, mode: str, *args) -> subprocess.Popen:
    return subprocess.Popen(
        # no artefact cache: the runner is under test, not the scenes' lattices
        [sys.executable, "-c", FAKE, mode, "bench", "book", "--jobs", "2", "--no-cache"]
        + ["--out", str(tmp_path / "b"), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _rows(path: Path) -> list[dict]:
    def refuse(c):
        raise AssertionError(f"{c} is not JSON")

    return [json.loads(line, parse_constant=refuse) for line in path.read_text().splitlines()]


def _interrupt_after(p: subprocess.Popen, results: Path, lines: int, timeout: float = 60) -> tuple:
    t = time.perf_counter()
    while time.perf_counter() - t < timeout:
        if results.exists() and results.read_text().count("\n") >= lines:
            break
        time.sleep(0.05)
    else:
        p.kill()
        pytest.fail("the benchmark wrote no results")
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=30)
    return p.returncode, out, err


def _key(r):
    return (r["kind"], r["scene"], r.get("seed", r.get("alpha")))


def test_sigint_keeps_finished_cases_and_resume_repairs_a_cut_line_and_runs_nothing_twice(tmp_path):
    results = tmp_path / "b" / "results.jsonl"
    code, out, err = _interrupt_after(_start(tmp_path, "ok", "--scenes", "book_01,book_02"), results, 3)
    assert code == 130, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    first = _rows(results)
    assert f"interrupted; {len(first)} of " in err and "resume with --resume" in err
    assert all(r.get("worst", None) is None for r in first)  # infinity written as null
    # a last line cut in half (a kill mid-write), then resume, interrupted again
    with open(results, "a") as f:
        f.write('{"kind": "h1", "scene": "book_0')
    code, out, err = _interrupt_after(
        _start(tmp_path, "ok", "--scenes", "book_01,book_02", "--resume"), results, len(first) + 3
    )
    assert code == 130, err
    rows = _rows(results)  # every line whole: the cut one was truncated away
    keys = [_key(r) for r in rows]
    assert len(keys) == len(set(keys)), "a kept case ran again"
    assert keys[: len(first)] == [_key(r) for r in first]


@pytest.mark.parametrize("mode,code,words", [("raise", 1, "boom in a worker"), ("input", 2, "object.start")])
def test_a_workers_exception_ends_the_run_with_that_error_not_a_hang(tmp_path, mode, code, words):
    p = _start(tmp_path, mode, "--scenes", "book_01")
    try:
        out, err = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()
        pytest.fail("the benchmark hung on a worker's exception")
    assert p.returncode == code, err
    assert words in err.splitlines()[0]
    results = tmp_path / "b" / "results.jsonl"
    rows = _rows(results) if results.exists() else []  # what finished before is kept
    assert all(_key(r) != ("h1", "book_01", 1) for r in rows)


@pytest.mark.parametrize("after", [0.7, 1.5])  # in the third-party imports; in loading or planning
def test_sigint_during_plan_is_one_line_and_leaves_no_partial_file(tmp_path, after):
    p = subprocess.Popen(
        [sys.executable, "-m", "pregrasp", "plan", "book_03", "--out", str(tmp_path / "p.json")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(after)  # inside start-up, loading or planning (book_03 alone takes longer to plan)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 130, (out, err)
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert "interrupted" in err
    assert os.listdir(tmp_path) == []


def test_a_ctrl_c_swallowed_on_the_way_still_interrupts_and_writes_nothing(tmp_path, monkeypatch):
    """A KeyboardInterrupt raised inside a callback from C is printed as "ignored" and the work goes
    on (seen: numba's object cache while it compiles, in a fresh clone's `make test`); the CLI's
    handler records it, so the command still ends interrupted (130) and writes nothing."""
    from pregrasp import cli
    from pregrasp.errors import on_sigint
    from pregrasp.io import write_text_atomic

    out = tmp_path / "p.json"

    def command(args):
        try:
            on_sigint()  # what the handler does when the Ctrl-C lands inside such a callback
        except KeyboardInterrupt:
            pass  # ... and the callback's caller swallows it
        write_text_atomic(out, "{}\n")  # the work goes on and tries to write its result
        return 0

    monkeypatch.setattr(cli, "_cmd_plan", command)  # `plan` runs the command above
    assert cli.main(["plan", "book_01", "--out", str(out)]) == 130
    assert list(tmp_path.iterdir()) == []
    assert cli.main(["scenes", "list"]) == 0  # the next command in this process is not interrupted


def test_an_interrupted_command_exits_130_even_where_python_would_exit_by_sigint(tmp_path):
    """A KeyboardInterrupt that escaped code the interpreter ran through its C API leaves a flag
    that makes `python -m` end by SIGINT (status -2) even after the CLI handled the interrupt and
    exited 130 (seen once in `make test`, the Ctrl-C 0.7 s into `python -m pregrasp plan`). The
    command's entry point exits 130 all the same; main() returned through sys.exit does not."""
    (tmp_path / "interrupted_cmd.py").write_text(
        "import ctypes, os, sys\n"
        "from pregrasp import cli\n"
        "def command(args):\n"
        "    ctypes.pythonapi.PyRun_SimpleString(b'raise KeyboardInterrupt')  # sets the flag\n"
        "    raise KeyboardInterrupt\n"
        "cli._cmd_plan = command\n"
        "sys.argv = ['pregrasp', 'plan', 'book_01', '--out', os.environ['OUT']]\n"
        "cli.run() if os.environ['ENTRY'] == 'run' else sys.exit(cli.main())\n"
    )
    out = tmp_path / "out" / "p.json"
    codes = {}
    for entry in ("run", "main"):
        p = subprocess.run(
            [sys.executable, "-m", "interrupted_cmd"],
            capture_output=True,
            text=True,
            cwd=tmp_path,
            env={**os.environ, "ENTRY": entry, "OUT": str(out)},
            timeout=120,
        )
        codes[entry] = p.returncode
        assert "interrupted" in p.stderr
    assert codes == {"run": 130, "main": -signal.SIGINT}
    assert not out.exists()


def test_a_ctrl_c_while_the_parser_imports_is_one_line_and_exit_130(monkeypatch, capsys):
    """The parser imports the algorithms (numpy and more): a Ctrl-C arriving there (at 0.3-0.55 s
    after start on a loaded 2-core machine) once escaped with a traceback and status -2, and one
    that an import swallowed let the whole plan run. Raised inside the parser's build, and
    recorded as swallowed by one: both are the command's interrupt, one line, 130, nothing run."""
    from pregrasp import cli
    from pregrasp.errors import note_sigint

    real = cli.build_parser

    def main(argv):
        try:
            return cli.main(argv)
        except KeyboardInterrupt:  # not pytest's own: a regression fails this test, not the session
            pytest.fail("the Ctrl-C escaped main")

    def interrupted():
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "build_parser", interrupted)
    assert main(["plan", "book_01", "--out", "x.json"]) == 130
    assert capsys.readouterr().err.strip().splitlines() == [
        "pregrasp: interrupted; nothing half-written was kept"
    ]

    def swallowed():  # an import caught the KeyboardInterrupt; only the record is left
        parser = real()
        note_sigint()
        return parser

    monkeypatch.setattr(cli, "build_parser", swallowed)
    assert main(["scenes", "list"]) == 130
    out, err = capsys.readouterr()
    assert out == "" and err.strip().splitlines() == ["pregrasp: interrupted; nothing half-written was kept"]
    monkeypatch.setattr(cli, "build_parser", real)
    assert main(["scenes", "list"]) == 0 and "book_01" in capsys.readouterr().out
