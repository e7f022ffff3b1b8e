"""The scene generator: valid, reproducible scenes with the book's start reachable by a push."""

import coal
import pytest

from pregrasp.cli import main
from pregrasp.errors import PregraspInputError
from pregrasp.experiments.generate import SETTINGS, generate, load_settings
from pregrasp.geometry import inverse
from pregrasp.scene.scene import load_scene
from shared_tasks import TASKS

# one test process runs this module: its module fixture is built once, not once per process
pytestmark = pytest.mark.xdist_group("generate")


@pytest.fixture(scope="module")
def scenes(tmp_path_factory):
    out = tmp_path_factory.mktemp("gen")
    return generate(out, 2, seed=7)


def test_generated_scenes_are_reproducible_and_differ_by_seed(tmp_path):
    a, b = (generate(tmp_path / d, 4, seed=7, reachable=False) for d in ("a", "b"))
    assert [p.read_bytes() for p in a] == [p.read_bytes() for p in b]
    other = generate(tmp_path / "other", 1, seed=8, reachable=False)
    assert other[0].read_bytes() != a[0].read_bytes()


def test_generated_scenes_are_valid_clear_and_reachable(scenes):
    st = load_settings()
    for p in scenes:
        s = load_scene(p)
        assert s.name == p.stem and st["count"][0] <= len(s.obstacles) <= st["count"][1]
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
        pose, q = TASKS.get(s).pregrasp_pose()
        assert pose is not None and q is not None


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
