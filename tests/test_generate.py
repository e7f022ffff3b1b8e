"""The scene generator: valid, reproducible scenes with the book's start reachable by a push."""

import coal
import pytest

from pregrasp.cli import main
from pregrasp.errors import PregraspInputError
from pregrasp.geometry import inverse
from pregrasp.planners.book import book_task
from pregrasp.scene.generate import SETTINGS, generate, load_settings
from pregrasp.scene.scene import load_scene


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
        pose, q = book_task(s).pregrasp_pose()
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
