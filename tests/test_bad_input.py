"""Hostile but fair input: every case is refused with one line naming the file (or option) and the
field, the CLI exits 2 without a traceback and writes nothing; nothing crashes, hangs or allocates
by the input's say-so; a modified Scene plans as modified."""

from __future__ import annotations

import dataclasses
import json
import os
import stat
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pregrasp.errors import PregraspInputError
from pregrasp.io import parse_yaml
from pregrasp.robot.loading import RobotCache, load_robot
from pregrasp.scene.scene import Table, load_scene, scenes_dir

BOOK_01 = (scenes_dir() / "book_01.yaml").read_text()
BOOK_03 = (scenes_dir() / "book_03.yaml").read_text()
ROBOTS = Path(load_robot("herb").urdf_path).parent


def cli(*args, cwd=None, timeout=60):
    """Run ``python -m pregrasp ARGS``; (exit code, stdout, stderr)."""
    env = dict(os.environ, PYTHONHASHSEED="0")
    p = subprocess.run(
        [sys.executable, "-m", "pregrasp", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=timeout,
        env=env,
    )
    return p.returncode, p.stdout, p.stderr


def assert_refused(code, out, err, *words):
    assert code == 2, (code, out, err)
    assert "Traceback" not in err and "Traceback" not in out
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    for w in words:
        assert w in lines[0], (w, lines[0])


def scene_file(tmp_path, text: str | bytes, name="s.yaml") -> Path:
    p = tmp_path / name
    p.write_bytes(text if isinstance(text, bytes) else text.encode())
    # the scene names its robot by name: no relative paths to fix
    return p


def refused(path, *words):
    with pytest.raises(PregraspInputError) as e:
        load_scene(path)
    msg = str(e.value)
    assert msg.startswith(str(path)), msg
    for w in words:
        assert w in msg, (w, msg)
    return msg


# ----------------------------------------------------------------------------------------------
# The loader


def test_bytes_that_are_not_utf8_are_refused_naming_the_file(tmp_path):
    refused(scene_file(tmp_path, os.urandom(64) + b"\xff\xfe\xfa"), "not UTF-8")
    refused(scene_file(tmp_path, BOOK_01.encode().replace(b"Open table", b"Open \xe9table")), "not UTF-8")
    code, out, err = cli("scenes", "show", str(scene_file(tmp_path, b"\x89PNG\r\n\x1a\n\x00\x00\xff")))
    assert_refused(code, out, err, "s.yaml", "<file>")


def test_deep_nesting_and_alias_bombs_are_refused_quickly(tmp_path):
    refused(scene_file(tmp_path, "name: " + "[" * 100000), "nests deeper")
    refused(scene_file(tmp_path, "a:\n" + "".join("  " * i + "b:\n" for i in range(1, 200))), "nests deeper")
    bomb = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    bomb += [
        f"{c}: &{c} [" + ",".join([f"*{p}"] * 9) + "]" for p, c in zip("abcdefgh", "bcdefghi", strict=True)
    ]
    t = time.perf_counter()
    refused(scene_file(tmp_path, "\n".join(bomb) + "\n"), "alias")
    assert time.perf_counter() - t < 5


def test_duplicate_keys_are_refused_and_yaml12_numbers_are_numbers(tmp_path):
    dup = BOOK_01.replace("  mass: 0.8 ", "  mass: 0.8\n  mass: 80 ", 1)
    refused(scene_file(tmp_path, dup), "'mass' twice")
    s = load_scene(scene_file(tmp_path, BOOK_01.replace("  mass: 0.8 ", "  mass: 8e-1 ", 1)))
    assert s.obj.mass == 0.8
    assert parse_yaml("a: 1e3\nb: -2.5E-2\nc: 3", "x") == {"a": 1000.0, "b": -0.025, "c": 3}


def test_the_pure_python_parser_reads_and_refuses_as_libyaml_s_does():
    """The strict loader runs over libyaml's parser where PyYAML has it, else over PyYAML's own
    pure-Python one: both give the same data for every shipped data file and the same refusals
    (an alias, a key twice, nesting too deep)."""
    from importlib import resources

    from pregrasp.errors import PregraspInputError
    from pregrasp.io import PyParser, _loader

    pure = _loader(PyParser)
    files = sorted(Path(str(resources.files("pregrasp") / "data")).rglob("*.yaml"))
    assert len(files) > 20
    for f in files:
        text = f.read_bytes()
        assert parse_yaml(text, f, loader=pure) == parse_yaml(text, f), f.name
    for text, words in (
        ("a: &x [1]\nb: *x\n", "alias"),
        ("a: 1\na: 2\n", "'a' twice"),
        ("a: " + "[" * 40 + "]" * 40 + "\n", "nests deeper"),
        ("a: " + "[" * 100000, "nests deeper"),
    ):
        for loader in (pure, None):
            with pytest.raises(PregraspInputError, match=words):
                parse_yaml(text, "x.yaml", loader=loader)


@pytest.mark.parametrize(
    "old,new,field",
    [
        ("size: [0.28, 0.21, 0.03]", "size: [280000.0, 0.21, 0.03]", "object.size[0]"),  # a 280 km book
        ("size: [0.60, 0.70]", "size: [1e308, 0.70]", "table.size[0]"),
        ("height: 0.74 ", "height: 1e308 ", "table.height"),
        ("mass: 0.8 ", "mass: 1e5 ", "object.mass"),
        ("mass: 0.8 ", "mass: -1 ", "object.mass"),
        ("mu_table: 0.35", "mu_table: 1e300", "object.mu_table"),
        ("start: [0.0, 0.10, 0.0]", "start: [0.0, 0.10, 1e308]", "object.start[2]"),
        ("size: [0.60, 0.70]", f"size: [0.60, {'9' * 400}]", "table.size[1]"),  # beyond a float
    ],
)
def test_sizes_outside_physical_bounds_are_refused_before_allocation(tmp_path, old, new, field):
    assert old in BOOK_01
    tracemalloc.start()
    try:
        msg = refused(scene_file(tmp_path, BOOK_01.replace(old, new, 1)), field)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 64 * 2**20, peak
    assert "expected" in msg


def test_a_table_built_through_the_api_is_held_to_the_bounds():
    s = load_scene("book_01")
    with pytest.raises(PregraspInputError, match="size"):
        dataclasses.replace(s.table, size=np.array([-0.6, 0.7]))
    with pytest.raises(PregraspInputError, match="size"):
        Table(np.eye(4), np.array([np.nan, 1.0]), 0.04)


URDF_HEAD = '<?xml version="1.0"?>\n<robot name="r">\n'
BOX = '<collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>'


def _urdf(tmp_path, links, joints) -> Path:
    body = "".join(f'<link name="{n}">{BOX}</link>\n' for n in links)
    for name, kind, parent, child in joints:
        lim = '<limit lower="-1" upper="1" effort="1" velocity="1"/>' if kind == "revolute" else ""
        body += (
            f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<axis xyz="0 0 1"/>{lim}</joint>\n'
        )
    p = tmp_path / "r.urdf"
    p.write_text(URDF_HEAD + body + "</robot>\n")
    return p


@pytest.mark.parametrize(
    "links,joints,words",
    [
        (["a", "b"], [("j1", "revolute", "a", "b"), ("j2", "revolute", "b", "a")], ["cycle"]),
        (
            ["r", "a", "b"],
            [("j0", "revolute", "r", "a"), ("j1", "revolute", "a", "b"), ("j2", "revolute", "b", "a")],
            ["second joint"],
        ),
        (["a", "b"], [("j1", "revolute", "a", "ghost")], ["ghost", "does not define"]),
        (["a", "b"], [("j1", "fixed", "a", "b")], ["no movable joint"]),
    ],
)
def test_urdfs_with_cycles_missing_links_or_no_joints_are_refused(tmp_path, links, joints, words):
    p = _urdf(tmp_path, links, joints)
    t = time.perf_counter()
    with pytest.raises(PregraspInputError) as e:
        load_robot(p)
    assert time.perf_counter() - t < 5
    assert str(e.value).startswith(str(p))
    for w in words:
        assert w in str(e.value)


_NASTY = [
    "1e308",
    "-1",
    "0",
    "nan",
    ".inf",
    "[",
    "{",
    "]",
    "&x 1",
    "*x",
    "8e-1",
    "1e3",
    "~",
    "''",
    "[1, 2]",
    "{a: 1}",
    "yes",
    "'" + "x" * 300 + "'",
    "[" * 40 + "]" * 40,
    "!!python/object:os.system 'x'",
    "123456789012345678901234567890",
    "\t",
]


@st.composite
def _mutated_scene(draw):
    lines = BOOK_03.splitlines()
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(lines) - 1))
        how = draw(st.sampled_from(["value", "delete", "duplicate", "swap", "indent"]))
        line = lines[i]
        if how == "value" and ":" in line:
            key = line.split(":", 1)[0]
            lines[i] = f"{key}: {draw(st.sampled_from(_NASTY))}"
        elif how == "value" and "[" in line:
            lines[i] = line.replace("[", "[" + draw(st.sampled_from(_NASTY)) + ", ", 1)
        elif how == "delete":
            del lines[i]
        elif how == "duplicate":
            lines.insert(i, line)
        elif how == "swap":
            j = draw(st.integers(0, len(lines) - 1))
            lines[i], lines[j] = lines[j], lines[i]
        else:
            lines[i] = "  " + line
    text = "\n".join(lines).encode()
    if draw(st.booleans()) and draw(st.integers(0, 9)) == 0:
        k = draw(st.integers(0, len(text) - 1))
        text = text[:k] + bytes([draw(st.integers(128, 255))]) + text[k:]
    return text


_ROBOTS = RobotCache()


@settings(
    max_examples=300,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(text=_mutated_scene())
def test_the_loader_returns_a_scene_or_an_input_error_never_anything_else(tmp_path, text):
    p = tmp_path / "fuzz.yaml"
    p.write_bytes(text)
    tracemalloc.start()
    try:
        try:
            load_scene(p, _ROBOTS)  # the robot parsed once for all examples (it is not what is fuzzed)
        except PregraspInputError as e:
            assert str(e).startswith(str(p))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 256 * 2**20  # the stated bound (the lattice's inputs are bounded too)


# ----------------------------------------------------------------------------------------------
# The command line: every refusal one line, exit 2, nothing written


@pytest.mark.parametrize(
    "args,words",
    [
        (["plan", "book_01", "--alpha", "-1"], ["--alpha", "-1"]),
        (["plan", "book_01", "--alpha", "nan"], ["--alpha", "nan"]),
        (["plan", "book_01", "--alpha", "inf"], ["--alpha", "inf"]),
        (["plan", "book_01", "--seed", "-5"], ["--seed", "-5"]),
        (["demo", "--seeds", "0"], ["--seeds", "0"]),
        (["bench", "book", "--seeds", "-1"], ["--seeds", "-1"]),
        (["bench", "book", "--jobs", "0"], ["--jobs"]),
        (["scenes", "generate", "--count", "0"], ["--count"]),
        (["push", "book_01", "--to", "nan", "0", "0"], ["--to"]),
    ],
)
def test_cli_argument_ranges_are_checked_before_any_work(tmp_path, args, words):
    out = tmp_path / "o"
    full = [*args, "--out", str(out / "p.json" if args[0] == "plan" else out)]
    if args[0] == "push":
        full = args
    code, so, se = cli(*full, cwd=tmp_path)
    assert_refused(code, so, se, *words)
    assert not out.exists() and sorted(os.listdir(tmp_path)) == []


@pytest.mark.parametrize("target", ["/proc/x.json", "DIR", ""])
def test_an_unwritable_out_names_the_users_path_and_writes_nothing(tmp_path, target):
    (tmp_path / "DIR").mkdir()
    code, so, se = cli("plan", "book_01", "--out", target, cwd=tmp_path)
    assert_refused(code, so, se, "--out")
    assert repr(target) in se or f"{target}:" in se
    assert ".tmp" not in se
    assert sorted(os.listdir(tmp_path)) == ["DIR"] and os.listdir(tmp_path / "DIR") == []


def test_bench_with_a_missing_scene_exits_2_within_seconds(tmp_path):
    t = time.perf_counter()
    code, so, se = cli("bench", "book", "--scenes", "NOPE", "--jobs", "2", "--out", str(tmp_path / "b"))
    assert time.perf_counter() - t < 30
    assert_refused(code, so, se, "NOPE")
    assert not (tmp_path / "b").exists()


# ----------------------------------------------------------------------------------------------
# No stale answers


def test_a_modified_scene_plans_as_modified_and_as_in_a_fresh_process():
    from pregrasp.pipeline import plan
    from pregrasp.tasks import TaskCache
    from shared_tasks import TASKS as cache

    s = load_scene("book_01")
    base = plan(s, "pregrasp", follow_arm=False, cache=cache)
    assert base.status == "candidate", base.reason
    # start moved off the table / into nothing: refused as the loader would, not the cached answer
    off = dataclasses.replace(s, obj=dataclasses.replace(s.obj, start=np.array([0.0, -0.9, 0.0])))
    r = plan(off, "pregrasp", follow_arm=False, cache=cache)
    assert (r.status, r.stage) == ("failed", "input") and "off the" in r.reason
    # the start edited in place in an equal object: first the cached task, then a new one
    s2 = load_scene("book_01")
    assert plan(s2, "pregrasp", follow_arm=False, cache=cache).costs == base.costs
    s2.obj.start[1] -= 0.05
    b = plan(s2, "pregrasp", follow_arm=False, cache=cache)
    c = plan(s2, "pregrasp", follow_arm=False, cache=TaskCache())  # a fresh process: no task cached
    assert (b.status, b.stage, b.costs.get("total")) == (c.status, c.stage, c.costs.get("total"))
    assert b.costs != base.costs
    # the shelf removed: the task reads the modified scene
    r = plan(dataclasses.replace(s, shelf=None), "pregrasp", follow_arm=False, cache=cache)
    assert (r.status, r.stage) == ("failed", "input") and "bookshelf" in r.reason


# ----------------------------------------------------------------------------------------------
# Files


def test_plan_files_are_a_set_follow_the_umask_and_leave_no_stale_csv(tmp_path):
    import hashlib

    from pregrasp.pipeline import plan
    from pregrasp.planners.files import write_plan

    out = tmp_path / "a.json"
    for legacy in ("a_push_arm.csv", "a_transport.csv"):
        (tmp_path / legacy).write_text("old\n")
    s = load_scene("book_01")
    ok = plan(s, "pregrasp")
    assert ok.success and ok.segments, ok.reason
    old = os.umask(0o022)
    try:
        write_plan(ok, out, scene=s)
        assert sorted(os.listdir(tmp_path)) == ["a.json", "a_motion.csv"]
        for f in ("a.json", "a_motion.csv"):
            assert stat.S_IMODE((tmp_path / f).stat().st_mode) == 0o644
        data = json.loads(out.read_text(), parse_constant=lambda c: pytest.fail(f"{c} in JSON"))
        m = data["motion_csv"]
        assert m["file"] == "a_motion.csv"
        assert hashlib.sha256((tmp_path / m["file"]).read_bytes()).hexdigest() == m["sha256"]
        # a failed plan of the same name: its JSON alone, the earlier motion CSV removed
        failed = dataclasses.replace(ok, status="failed", stage="transport", segments=[])
        write_plan(failed, out, scene=s)
        assert sorted(os.listdir(tmp_path)) == ["a.json"]
        assert json.loads(out.read_text())["motion_csv"] is None
    finally:
        os.umask(old)


def test_an_interrupted_set_write_keeps_the_old_set_and_no_temp_files(tmp_path, monkeypatch):
    from pregrasp import io

    a, b = tmp_path / "a.csv", tmp_path / "a.json"
    io.write_texts_atomic([(a, "old csv"), (b, "old json")])
    real = os.fdopen

    def failing_fdopen(fd, *args, **kw):
        f = real(fd, *args, **kw)
        if failing_fdopen.calls == 1:  # the second file's write fails (a full disk, a signal)
            f.close()
            raise OSError(28, "No space left on device")
        failing_fdopen.calls += 1
        return f

    failing_fdopen.calls = 0
    monkeypatch.setattr(io.os, "fdopen", failing_fdopen)
    with pytest.raises(OSError, match="No space left") as e:  # the CLI says the disk is full
        io.write_texts_atomic([(a, "new csv"), (b, "new json")])
    assert e.value.filename == str(b)
    assert (a.read_text(), b.read_text()) == ("old csv", "old json")
    assert sorted(os.listdir(tmp_path)) == ["a.csv", "a.json"]


def test_plan_refuses_an_algorithm_the_task_does_not_offer(tmp_path):
    code, so, se = cli("plan", "drill_01", "--algorithm", "pregrasp", "--out", "p.json", cwd=tmp_path)
    assert_refused(code, so, se, "drill.yaml", "algorithms", "'pregrasp'", "reconfiguration")
    assert os.listdir(tmp_path) == []
