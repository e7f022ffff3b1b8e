"""Mesh obstacles in scenes (``mesh: file``, ``scale``, ``pose``): read where the scene says, checked
as their convex hull by coal, held by the optimizer as a sphere cover that contains them, drawn
and simulated; the shipped ``mesh_book_01`` plans around its bottle and replays clean."""

import json

import coal
import mujoco
import numpy as np
import pytest
import trimesh
import yaml

from pregrasp.errors import PregraspInputError
from pregrasp.exact import coal_static, coal_tf
from pregrasp.geometry import make_transform
from pregrasp.scene.collision import CollisionWorld, MeshShape
from pregrasp.scene.scene import load_scene, scenes_dir
from pregrasp.shapes import mesh_bvh

SCENE = scenes_dir() / "mesh_book_01.yaml"
BOTTLE = scenes_dir() / "meshes" / "bottle.stl"


def _signed(a, Ta, b, Tb) -> float:
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    req.enable_signed_distance = True
    return float(coal.distance(a, coal_tf(Ta), b, coal_tf(Tb), req, res))


@pytest.fixture(scope="module")
def bottle() -> MeshShape:
    (o,) = load_scene("mesh_book_01").obstacles
    return o


def test_the_mesh_is_placed_where_the_scene_puts_its_file_frame(bottle):
    """trimesh reads the file itself: its vertices, moved by the table pose and the obstacle's pose,
    are the obstacle's hull's extent (the loader's centring is only internal)."""
    s = load_scene("mesh_book_01")
    doc = yaml.safe_load(SCENE.read_text())["obstacles"][0]
    V = np.asarray(trimesh.load(BOTTLE).vertices) * doc["scale"]
    T = s.table.T_world_table @ make_transform(doc["pose"]["xyz"])
    W = V @ T[:3, :3].T + T[:3, 3]
    lo, hi = bottle.bounds()
    np.testing.assert_allclose(lo, W.min(axis=0), atol=1e-9)
    np.testing.assert_allclose(hi, W.max(axis=0), atol=1e-9)
    assert abs(lo[2] - s.table.height) < 1e-9  # it stands on the table


def test_the_optimizers_cover_and_the_hull_distance_never_exceed_coals(bottle, rng):
    """Conservative, against coal on the raw mesh (a BVH: outside points only, where its distance
    is the true one): the optimizer's world (the sphere cover) and MeshShape.signed_distance (the
    hull's planes) give at most coal's distance; inside the hull the planes are exact (coal's hull)."""
    world = CollisionWorld([bottle])
    lo, hi = bottle.bounds()
    P = rng.uniform(lo - 0.08, hi + 0.08, size=(3000, 3))
    probe = coal.Sphere(1e-9)
    raw = mesh_bvh(bottle.mesh)
    hull, T = coal_static(bottle)
    d_cover, _ = world.distance(P)
    d_planes = bottle.signed_distance(P)
    d_hull = np.array([_signed(hull, T, probe, make_transform(p)) for p in P])
    outside = d_hull > 0.002
    d_raw = np.array([_signed(raw, T, probe, make_transform(p)) for p in P[outside]])
    assert np.all(d_cover[outside] <= d_raw + 1e-6)
    assert np.all(d_planes[outside] <= d_raw + 1e-6)
    assert np.all(d_planes <= d_hull + 1e-6)
    inside = d_hull < -0.002
    assert inside.sum() > 20
    np.testing.assert_allclose(d_planes[inside], d_hull[inside], atol=1e-6)
    # the cover protrudes at most its tolerance (1 cm) beyond the hull
    on = np.abs(d_hull) < 0.002
    assert np.all(d_cover[~inside] >= d_hull[~inside] - 0.0101)
    assert on.sum() > 0


def test_the_mujoco_model_holds_the_meshs_hull_where_the_checkers_do(bottle):
    from pregrasp.sim.mjcf import body_name, scene_mjcf
    from pregrasp.sim.params import load_physics

    s = load_scene("mesh_book_01")
    m = mujoco.MjModel.from_xml_string(scene_mjcf(s, load_physics()))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, body_name("bottle", scene=True))
    mid = m.geom_dataid[gid]
    V = m.mesh_vert[m.mesh_vertadr[mid] : m.mesh_vertadr[mid] + m.mesh_vertnum[mid]]
    W = V @ d.geom_xmat[gid].reshape(3, 3).T + d.geom_xpos[gid]
    lo, hi = bottle.bounds()
    np.testing.assert_allclose(W.min(axis=0), lo, atol=1e-6)
    np.testing.assert_allclose(W.max(axis=0), hi, atol=1e-6)


def _scene_with(tmp_path, **obstacle):
    doc = yaml.safe_load(SCENE.read_text())
    doc["obstacles"] = [{**doc["obstacles"][0], **obstacle}]
    (tmp_path / "meshes").mkdir(exist_ok=True)
    (tmp_path / "meshes" / "bottle.stl").write_bytes(BOTTLE.read_bytes())
    p = tmp_path / "scene.yaml"
    p.write_text(yaml.safe_dump(doc))
    return p


@pytest.mark.parametrize(
    "change, field, words",
    [
        ({"mesh": "meshes/nothing.stl"}, "obstacles[0].mesh", "not a file"),
        ({"scale": 0.0}, "obstacles[0].scale", ""),
        ({"scale": [1.0, 2.0]}, "obstacles[0].scale", "3 numbers"),
        ({"colour": "red"}, "obstacles[0].colour", "not a known field"),
        ({"pose": {"xyz": [0.0, 0.1, 0.0]}}, "object.start", "inside bottle"),
    ],
)
def test_a_bad_mesh_obstacle_is_named_in_one_line(tmp_path, change, field, words):
    p = _scene_with(tmp_path, **change)
    with pytest.raises(PregraspInputError) as ei:
        load_scene(p)
    e = ei.value
    assert e.field == field and words in str(e) and "\n" not in str(e), str(e)


def test_a_file_that_is_no_mesh_is_refused(tmp_path):
    p = _scene_with(tmp_path)
    (tmp_path / "meshes" / "bottle.stl").write_text("solid nothing\nendsolid nothing\n")
    with pytest.raises(PregraspInputError) as ei:
        load_scene(p)
    assert ei.value.field == "obstacles[0].mesh" and "\n" not in str(ei.value)


@pytest.mark.xdist_group("mesh_book")
def test_mesh_book_01_plans_around_the_bottle_and_replays_clean(tmp_path):
    """The push keeps the lattice's clearance from the bottle (coal on its hull) and the arm clears
    it; the independent replay reads the mesh with coal's own loader and finds nothing. The same
    plan against the bottle moved onto the push's way is a collision the replay names."""
    from pregrasp import TaskCache, plan, write_plan
    from replay_check import replay

    task = TaskCache().get("mesh_book_01")
    r = plan(task, "reconfiguration", seed=0)
    assert r.success, r.reason
    path = tmp_path / "p.json"
    write_plan(r, path, scene=task.scene)
    assert replay(str(path)) == []
    s = task.scene
    (bottle,) = s.obstacles
    hull, T = coal_static(bottle)
    part = s.obj.parts[0]
    book = coal.Box(*part.dims)
    poses = np.asarray(json.loads(path.read_text())["push_path"]["poses"])
    gaps = [_signed(book, s.T_world_object(q) @ part.T_object_part, hull, T) for q in poses]
    assert min(gaps) >= 0.005 - 1e-4
    # the bottle on the book's way, halfway along the push: the replay sees the mesh
    mid = poses[len(poses) // 2]
    moved = _scene_with(tmp_path, pose={"xyz": [float(mid[0]), float(mid[1]), 0.0]})
    doc = json.loads(path.read_text())
    # only the push segments, where the moved obstacles are (the whole plan was replayed above)
    doc["segments"] = [g for g in doc["segments"] if g["label"] == "push"]
    doc["scene_file"] = str(moved)
    other = tmp_path / "moved.json"
    other.write_text(json.dumps(doc))
    problems = replay(str(other))
    assert any("into bottle" in p for p in problems), problems
    # a can and a ball there instead (obstacles of the other kinds): the replay sees them too
    for kind, extra in (
        ("cylinder", {"radius": 0.03, "length": 0.2}),
        ("capsule", {"radius": 0.03, "length": 0.15}),
        ("sphere", {"radius": 0.04}),
    ):
        doc_s = yaml.safe_load(SCENE.read_text())
        doc_s["obstacles"] = [
            {"name": kind, "type": kind, **extra, "pose": {"xyz": [float(mid[0]), float(mid[1]), 0.03]}}
        ]
        (tmp_path / f"{kind}.yaml").write_text(yaml.safe_dump(doc_s))
        doc["scene_file"] = str(tmp_path / f"{kind}.yaml")
        other.write_text(json.dumps(doc))
        assert any(f"into {kind}" in p for p in replay(str(other))), kind


def test_obstacles_of_every_kind_load_and_agree_across_backends(tmp_path, rng):
    """A box, a cylinder (a can), a sphere (a ball), a capsule (a rolling pin) and the bottle in one
    scene: each is the world
    primitive of its kind, the optimizer's distance outside it never exceeds coal's (equal for
    primitives),
    MuJoCo compiles them, and a start inside the can is refused in one line."""
    from pregrasp.scene.collision import Ball, Box, Capsule, Cylinder
    from pregrasp.sim.mjcf import scene_mjcf
    from pregrasp.sim.params import load_physics

    doc = yaml.safe_load(SCENE.read_text())
    doc["obstacles"] += [
        {"name": "crate", "size": [0.1, 0.1, 0.1], "pose": {"xyz": [-0.2, 0.25, 0.05]}},
        {
            "name": "can",
            "type": "cylinder",
            "radius": 0.033,
            "length": 0.12,
            "pose": {"xyz": [0.2, -0.1, 0.06]},
        },
        {"name": "ball", "type": "sphere", "radius": 0.05, "pose": {"xyz": [0.18, 0.25, 0.05]}},
        {
            "name": "pin",
            "type": "capsule",
            "radius": 0.025,
            "length": 0.2,
            "pose": {"xyz": [-0.2, -0.25, 0.025], "rpy": [0.0, 1.5707963267948966, 0.3]},
        },
    ]
    p = _scene_with(tmp_path)
    doc["obstacles"][0]["mesh"] = "meshes/bottle.stl"
    p.write_text(yaml.safe_dump(doc))
    s = load_scene(p)
    kinds = {o.name: type(o) for o in s.obstacles}
    assert kinds == {"bottle": MeshShape, "crate": Box, "can": Cylinder, "ball": Ball, "pin": Capsule}
    probe = coal.Sphere(1e-9)
    for o in s.obstacles:
        lo, hi = o.bounds()
        P = rng.uniform(lo - 0.05, hi + 0.05, size=(300, 3))
        g, T = coal_static(o)
        exact = np.array([_signed(g, T, probe, make_transform(q)) for q in P])
        mine = CollisionWorld([o]).distance(P)[0]
        out = exact > 0  # inside a cylinder coal's penetration depth is its own (broad_phase)
        assert out.sum() > 100 and np.all(mine[out] <= exact[out] + 1e-6), o.name
        if not isinstance(o, MeshShape | Capsule):  # those two: their sphere cover (<= 1 cm more)
            np.testing.assert_allclose(mine[out], exact[out], atol=1e-6)
        else:
            assert np.all(mine[out] >= exact[out] - 0.0101), o.name
        if not isinstance(o, MeshShape):  # the start check's distance: exact outside
            np.testing.assert_allclose(o.signed_distance(P)[out], exact[out], atol=1e-6)
    mujoco.MjModel.from_xml_string(scene_mjcf(s, load_physics()))
    doc["obstacles"][2]["pose"] = {"xyz": [0.0, 0.1, 0.06]}  # the can where the book starts
    p.write_text(yaml.safe_dump(doc))
    with pytest.raises(PregraspInputError) as ei:
        load_scene(p)
    assert ei.value.field == "object.start" and "inside can" in ei.value.problem
