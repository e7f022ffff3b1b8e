"""The scene generator: valid, reproducible scenes over the ranges users vary (the book, the table,
the shelf, the boxes), every valid one kept and the infeasible ones reported as such."""

import coal
import numpy as np
import pytest

from pin_oracle import start_clearance
from pregrasp.cli import main
from pregrasp.errors import PregraspInputError
from pregrasp.experiments.generate import SETTINGS, generate, load_settings
from pregrasp.geometry import inverse
from pregrasp.scene.scene import load_scene

# one test process runs this module: its module fixture is built once, not once per process
pytestmark = pytest.mark.xdist_group("generate")


@pytest.fixture(scope="module")
def scenes(tmp_path_factory):
    out = tmp_path_factory.mktemp("gen")
    return generate(out, 2, seed=0)


def test_generated_scenes_are_reproducible_and_differ_by_seed(tmp_path):
    a, b = (generate(tmp_path / d, 4, seed=7) for d in ("a", "b"))
    assert [p.read_bytes() for p in a] == [p.read_bytes() for p in b]
    other = generate(tmp_path / "other", 1, seed=8)
    assert other[0].read_bytes() != a[0].read_bytes()


def test_generated_scenes_are_valid_clear_and_within_the_ranges_users_vary(scenes):
    st = load_settings()
    t = load_scene(st["template"])
    L0, W0 = t.obj.parts[0].dims[:2]
    T_shelf0 = inverse(t.table.T_world_table) @ t.shelf.T_world_shelf  # the shelf beside the table
    for p in scenes:
        s = load_scene(p)  # valid
        # the robot at its start clear of the table, shelf, boxes and book (pinocchio and coal)
        assert start_clearance(s)[0] > -1e-4
        assert s.name == p.stem and st["count"][0] <= len(s.obstacles) <= st["count"][1]
        # the book, its mass, the grasp holding its spine as deep, the slot sized to it
        L, W, T = s.obj.parts[0].dims
        for v, key in ((L, "length"), (W, "width"), (T, "thickness")):
            lo, hi = st["book_size"][key]
            assert lo - 1e-4 <= v <= hi + 1e-4, key
        assert s.obj.mass == pytest.approx(st["book_size"]["density"] * L * W * T, abs=1e-3)
        assert s.obj.T_tool_object[2, 3] - W / 2 == pytest.approx(
            t.obj.T_tool_object[2, 3] - W0 / 2, abs=1e-4
        )
        slot, slot0 = ((inverse(x.shelf.T_world_shelf) @ x.shelf.T_world_slot)[:3, 3] for x in (s, t))
        assert slot[1] - W / 2 == pytest.approx(slot0[1] - W0 / 2, abs=1e-4)  # the spine as far inside
        assert slot[2] - L / 2 == pytest.approx(slot0[2] - L0 / 2, abs=1e-4)  # on the same board
        # the table: in front of the robot, its height and yaw in range
        c = s.table.T_world_table
        for v, key in ((c[0, 3], "distance"), (c[2, 3], "height"), (np.arctan2(c[1, 0], c[0, 0]), "yaw")):
            lo, hi = st["table"][key]
            assert lo - 1e-4 <= v <= hi + 1e-4, key
        # the shelf: beside the table as in the template, moved by the offsets in range (table frame)
        d = inverse(s.table.T_world_table) @ s.shelf.T_world_shelf
        off = d[:2, 3] - T_shelf0[:2, 3]
        assert st["shelf"]["offset_x"][0] - 1e-3 <= off[0] <= st["shelf"]["offset_x"][1] + 1e-3
        assert st["shelf"]["offset_y"][0] - 1e-3 <= -off[1] <= st["shelf"]["offset_y"][1] + 1e-3
        np.testing.assert_allclose(d[:3, :3], T_shelf0[:3, :3], atol=1e-5)  # turned with the table
        # boxes on the top, clear of the book's start footprint by the stated clearance (coal)
        book = s.obj.parts[0]
        T_book = s.T_world_object(s.obj.start) @ book.T_object_part
        for b in s.obstacles:
            T_tb = inverse(s.table.T_world_table) @ b.T_world_box
            assert abs(T_tb[2, 3] - 0.5 * b.size[2]) < 1e-3  # standing on the top
            d = coal.distance(
                coal.Box(*b.size),
                coal.Transform3s(b.T_world_box[:3, :3], b.T_world_box[:3, 3]),
                coal.Box(*book.dims),
                coal.Transform3s(T_book[:3, :3], T_book[:3, 3]),
                coal.DistanceRequest(),
                coal.DistanceResult(),
            )
            assert d >= st["clearance"] - 1e-3


def test_every_generated_scene_is_kept_and_the_infeasible_ones_are_reported(scenes):
    """Seed 0's first two scenes, kept whether or not a plan exists (the second's S is empty,
    every edge pose refused by the arm's reach, an obstacle or stability): each one's claim, and
    the scene claimed infeasible plans as infeasible, with the same claim."""
    from pregrasp.experiments.generate import claims
    from pregrasp.pipeline import plan

    said = claims(scenes)
    assert set(said) == {str(p) for p in scenes}
    assert all(v == "no claim" or v.startswith(("infeasible: ", "no task: ")) for v in said.values())
    assert any(v.startswith("infeasible: ") for v in said.values())
    for p, v in said.items():
        if v.startswith("infeasible: "):
            r = plan(p, "reconfiguration")
            assert r.status == "infeasible" and r.info["evidence"]["claim"] == v.removeprefix("infeasible: ")


def test_bad_settings_and_counts_are_refused_by_field(tmp_path, capsys):
    bad = tmp_path / "g.yaml"
    bad.write_text(SETTINGS.read_text().replace("count: [0, 3]", "count: [3, 1]"))
    with pytest.raises(PregraspInputError, match=r"obstacles\.count"):
        load_settings(bad)
    with pytest.raises(SystemExit) as e:  # argparse's refusal: one line, exit 2
        main(["scenes", "generate", "--count", "0", "--out", str(tmp_path / "o")])
    assert e.value.code == 2
    assert "--count" in capsys.readouterr().err and not (tmp_path / "o").exists()
    assert (
        main(["scenes", "generate", "--count", "1", "--settings", str(bad), "--out", str(tmp_path / "o")])
        == 2
    )
    assert "obstacles.count" in capsys.readouterr().err


def test_a_benchmark_over_scene_files_writes_its_report_and_figures(scenes, tmp_path, monkeypatch):
    """Rows name a scene file by its stem; the report's figures must still load it (they once
    looked the stem up among the shipped scenes and failed after the whole run)."""
    from pregrasp.algorithms import PAPER
    from pregrasp.experiments import book_bench

    def fake_job(args):
        kind, scene, x = args[:3]
        alg = {"success": True, "stage": "done", "reason": "", "total": 1.0, "transport": 1.0,
               "reconfiguration_m": 0.1, "object_pose": None, "time_s": 0.1, "arm_follow_s": 0.0,
               "single_run_s": 0.1, "equal_time_s": 0.1, "runs": 1}  # fmt: skip
        row = {
            "kind": kind,
            "scene": book_bench.scene_id(scene),
            "algorithms": {a: dict(alg) for a in PAPER},
        }
        row["seed" if kind == "h1" else "alpha"] = x
        return row

    monkeypatch.setattr(book_bench, "_job", fake_job)
    out = tmp_path / "b"
    book_bench.run_benchmark(
        out, jobs=1, scenes=[str(p) for p in scenes], seeds=1, alphas=(1.0,), progress=False, cache=False
    )
    assert (out / "fig4_scenes.png").stat().st_size > 10_000
    assert scenes[0].stem in (out / "report.md").read_text()
