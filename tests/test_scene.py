"""Scenes: every shipped scene is valid; every kind of bad input gets one precise message."""

import copy
import subprocess
import sys

import numpy as np
import pytest
import yaml

from pregrasp.cli import main
from pregrasp.errors import PregraspInputError
from pregrasp.scene import load_scene, shipped_scenes
from pregrasp.scene.scene import scenes_dir


def test_ships_nine_book_scenes_and_a_drill_scene():
    kinds = [load_scene(p).obj.kind for p in shipped_scenes()]
    assert kinds.count("book") >= 9
    assert kinds.count("drill") >= 1


@pytest.mark.parametrize("path", shipped_scenes(), ids=lambda p: p.stem)
def test_shipped_scene_is_consistent(path):
    s = load_scene(path)
    chain = s.chain()
    assert chain.within_limits(s.start_q)[0]
    # the arm's start configuration is clear of the static world
    c, _ = chain.spheres(s.start_q)
    d, _ = s.collision_world().sphere_distances(c, chain.sphere_radius)
    assert d.min() > 0
    # the object rests on the table, clear of obstacles
    pts = s.obj.sample_points(s.T_world_object_start)
    assert pts[:, 2].min() >= s.table.height - 1e-9
    if s.obstacles:
        from pregrasp.scene.collision import CollisionWorld

        assert CollisionWorld(list(s.obstacles)).distance(pts)[0].min() > 0


def test_name_and_path_load_the_same_scene():
    a = load_scene("book_03")
    b = load_scene(scenes_dir() / "book_03.yaml")
    np.testing.assert_array_equal(a.T_world_object_start, b.T_world_object_start)


BASE = yaml.safe_load((scenes_dir() / "book_03.yaml").read_text())


def _write(tmp_path, doc, name="bad.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(doc) if not isinstance(doc, str) else doc)
    return p


def _expect_error(tmp_path, doc, field, words):
    p = _write(tmp_path, doc)
    with pytest.raises(PregraspInputError) as ei:
        load_scene(p)
    e = ei.value
    msg = str(e)
    assert str(p) in msg, msg
    assert field in e.field, msg
    assert "expected" in msg, msg
    for w in words:
        assert w in msg, msg
    return msg


def test_missing_field(tmp_path):
    doc = copy.deepcopy(BASE)
    del doc["table"]["height"]
    _expect_error(tmp_path, doc, "table.height", ["missing"])


def test_wrong_type(tmp_path):
    doc = copy.deepcopy(BASE)
    doc["object"]["mass"] = "heavy"
    _expect_error(tmp_path, doc, "object.mass", ["a number"])


def test_nan(tmp_path):
    doc = copy.deepcopy(BASE)
    doc["object"]["start"][0] = float("nan")
    _expect_error(tmp_path, doc, "object.start[0]", ["finite"])


def test_negative_size(tmp_path):
    doc = copy.deepcopy(BASE)
    doc["obstacles"][0]["size"][1] = -0.1
    _expect_error(tmp_path, doc, "obstacles[0].size[1]", ["positive"])


def test_object_intersecting_an_obstacle(tmp_path):
    doc = copy.deepcopy(BASE)
    ob = doc["obstacles"][0]["pose"]["xyz"]
    doc["object"]["start"] = [ob[0], ob[1], 0.0]
    _expect_error(tmp_path, doc, "object.start", ["inside box_a"])


def test_object_off_the_table(tmp_path):
    doc = copy.deepcopy(BASE)
    doc["object"]["start"] = [0.0, -0.6, 0.0]
    _expect_error(tmp_path, doc, "object.start", ["off the"])


def test_unknown_robot(tmp_path):
    doc = copy.deepcopy(BASE)
    doc["robot"]["name"] = "r2d2"
    _expect_error(tmp_path, doc, "robot.name", ["r2d2", "herb"])


def test_unreadable_urdf(tmp_path):
    (tmp_path / "broken.urdf").write_text("<robot name='x'><link name='a'></robot")
    doc = copy.deepcopy(BASE)
    doc["robot"]["name"] = "broken.urdf"
    msg = _expect_error(tmp_path, doc, "robot.name", ["broken.urdf", "not a readable URDF"])
    assert "Traceback" not in msg


def test_malformed_yaml(tmp_path):
    p = _write(tmp_path, "table: [unclosed\n")
    with pytest.raises(PregraspInputError, match="not valid YAML at line"):
        load_scene(p)


def test_unknown_field_is_named(tmp_path):
    doc = copy.deepcopy(BASE)
    doc["table"]["colour"] = "red"
    _expect_error(tmp_path, doc, "table.colour", ["not a known field"])


def test_start_outside_joint_limits(tmp_path):
    doc = copy.deepcopy(BASE)
    doc["robot"]["start"] = [0.0] * 7  # j1 of HERB's right arm must lie in [0.54, 5.74]
    _expect_error(tmp_path, doc, "robot.start[0]", ["limits"])


def test_cli_exits_2_with_one_line_and_no_traceback(tmp_path, capsys):
    doc = copy.deepcopy(BASE)
    doc["object"]["mu_table"] = -1
    p = _write(tmp_path, doc)
    assert main(["scenes", "show", str(p)]) == 2
    err = capsys.readouterr().err
    assert "object.mu_table" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_cli_subprocess_bad_scene_name():
    r = subprocess.run(
        [sys.executable, "-m", "pregrasp.cli", "scenes", "show", "no_such_scene"],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    assert "no_such_scene" in r.stderr and "Traceback" not in r.stderr


def test_cli_lists_scenes_name_first(capsys):
    assert main(["scenes", "list"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    names = [ln.split("\t")[0] for ln in lines]
    assert names == [p.stem for p in shipped_scenes()]


def test_cli_show_draws_a_figure(tmp_path):
    out = tmp_path / "top.png"
    assert main(["scenes", "show", "book_06", "--figure", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_drawing_figures_never_switches_the_users_backend(tmp_path):
    """The figures use matplotlib's object API: importing and drawing leave pyplot untouched."""
    import subprocess
    import sys

    code = (
        "import matplotlib; matplotlib.use('svg'); import sys\n"
        "from pregrasp.viz.topview import scene_figure\n"
        "from pregrasp.scene import load_scene\n"
        f"scene_figure(load_scene('book_03'), {str(tmp_path / 't.png')!r})\n"
        "assert matplotlib.get_backend() == 'svg', matplotlib.get_backend()\n"
        "assert 'matplotlib.pyplot' not in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
    assert (tmp_path / "t.png").stat().st_size > 1000


def _geometry_centre(scene, link):
    """World centre of ``link``'s first collision geometry at the scene's start (pinocchio's FK)."""
    from pin_oracle import StartGeometry

    g = StartGeometry(scene)
    g.place()
    k = next(i for i in range(len(g.geom.geometryObjects)) if g.link_of(i) == link)
    return g.T_world(k)[:3, 3]


@pytest.mark.parametrize(
    ("link", "field"), [("right_wam4", "robot.start"), ("left_wam4", "robot.other_arms")]
)
def test_a_robot_that_starts_in_an_obstacle_is_refused_naming_the_link(tmp_path, link, field):
    """A 6 cm cube put where pinocchio places a link's collision geometry at the start (the
    planning arm's forearm, or the stowed other arm's) is refused by the field that sets that
    link's joints, naming the link and the box; the scene as shipped is clear by pinocchio and
    coal (the oracle)."""
    from pin_oracle import start_clearance

    s = load_scene("book_03")
    assert start_clearance(s)[0] > 0
    doc = copy.deepcopy(BASE)
    c = _geometry_centre(s, link)
    doc["obstacles"].append(
        {"name": "in_the_way", "size": [0.06, 0.06, 0.06], "pose": {"xyz": c.tolist()}, "frame": "world"}
    )
    _expect_error(tmp_path, doc, field, [link, "into in_the_way"])
