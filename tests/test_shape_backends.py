"""Every shape kind (box, cylinder, sphere, mesh) through every backend, against coal: a URDF link
carrying one of each is loaded, and at probe points around each shape the exact check's
distance (coal, on the shape or the mesh's hull), MuJoCo's (the MJCF the simulator builds,
mj_geomDistance), the optimizer's sphere world (exact for primitives, the cover for a mesh: never
above coal's) and the broad phase's bound (never above) are compared; the sphere cover contains
the shape. A scene's mesh obstacle goes the same way through tests/test_mesh_obstacles.py."""

import coal
import mujoco
import numpy as np
import pytest

from pregrasp import load_robot
from pregrasp.broad_phase import pair_bound, shape_arrays
from pregrasp.exact import coal_tf
from pregrasp.geometry import make_transform
from pregrasp.robot.spheres import cover_geometry, primitive_samples
from pregrasp.scene.arm_world import robot_shapes
from pregrasp.scene.collision import CollisionWorld
from pregrasp.scene.scene import scenes_dir
from pregrasp.sim.mjcf import mesh_assets, robot_bodies

URDF = """<robot name="shapes">
  <link name="base"/>
  <link name="l1">
    <collision><origin xyz="0.3 0 0" rpy="0.2 0 0"/>
      <geometry><box size="0.1 0.2 0.05"/></geometry></collision>
    <collision><origin xyz="0 0.3 0" rpy="0 0.4 0"/>
      <geometry><cylinder radius="0.04" length="0.2"/></geometry></collision>
    <collision><origin xyz="-0.3 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><origin xyz="0 -0.3 0" rpy="0.3 0 0.5"/>
      <geometry><mesh filename="{mesh}" scale="1.2 1.2 0.8"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>
"""
PROBE = 0.01  # m: the probe sphere's radius


@pytest.fixture(scope="module")
def robot(tmp_path_factory):
    d = tmp_path_factory.mktemp("shapes")
    (d / "shapes.urdf").write_text(URDF.replace("{mesh}", str(scenes_dir() / "meshes" / "bottle.stl")))
    return load_robot(d / "shapes.urdf", tool="l1")


def _coal(a, Ta, b, Tb) -> float:
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    req.enable_signed_distance = True
    return float(coal.distance(a, coal_tf(Ta), b, coal_tf(Tb), req, res))


def test_every_kind_agrees_across_coal_mujoco_the_sphere_world_and_the_broad_phase(robot, rng):
    kinds = [g.kind for g in robot.geometry]
    assert kinds == ["box", "cylinder", "sphere", "mesh"]
    poses = robot.link_poses({"j1": 0.0})
    xml = f"""<mujoco><compiler angle="radian"/>{mesh_assets(robot)}<worldbody>
{robot_bodies(robot, {"j1"}, {}, np.eye(4), 1.0)}
<body name="probe" mocap="true"><geom name="probe" type="sphere" size="{PROBE}"/></body>
</worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    shapes = robot_shapes(robot, ["l1"], poses)  # what the optimizer's world holds
    probe = coal.Sphere(PROBE)
    kind_p, half_p, rad_p = shape_arrays([probe])
    for k, g in enumerate(robot.geometry):
        T = poses["l1"] @ g.T_link_geom
        geom = g.shape.coal()
        kind_g, half_g, rad_g = shape_arrays([geom])
        mine = [s for s in shapes if s.name == f"l1#{k}"]
        world = CollisionWorld(mine)
        gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"l1#{k}")
        pid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "probe")
        centre = T[:3, 3]
        pts = centre + rng.uniform(-0.18, 0.18, size=(60, 3))
        for p in pts:
            Tp = make_transform(p)
            exact = _coal(geom, T, probe, Tp)
            d.mocap_pos[0] = p
            mujoco.mj_forward(m, d)
            fromto = np.zeros(6)
            mj = mujoco.mj_geomDistance(m, d, gid, pid, 1.0, fromto)
            if exact > 0:  # MuJoCo's penetration depth is its own (and bounded by its margin): clear only
                assert abs(mj - exact) < 2e-4, (g.kind, p, mj, exact)
            sw = float(world.distance(p[None])[0][0]) - PROBE
            assert sw <= exact + 1e-6, (g.kind, sw, exact)
            if g.kind != "mesh" and exact > -0.005:  # primitives are exact in the sphere world
                assert abs(sw - exact) < 1e-6, (g.kind, sw, exact)
            bound = pair_bound(T, kind_g[0], half_g[0], rad_g[0], Tp, kind_p[0], half_p[0], rad_p[0], np.inf)
            assert bound <= exact + 1e-9, (g.kind, bound, exact)
        # the optimizer's spheres of the link contain the shape
        cover = cover_geometry(g, 0.01)
        S = primitive_samples(g.shape, 0.01) @ g.T_link_geom[:3, :3].T + g.T_link_geom[:3, 3]
        inside = np.linalg.norm(S[:, None] - cover.centers[None], axis=2) <= cover.radii[None] + 1e-9
        assert inside.any(axis=1).all(), g.kind


def test_a_shape_round_trips_through_the_plan_files_entry(robot):
    """Shape.to_dict (what plan files carry: type and dims, a mesh's file and scale) read back
    gives the same shape: the same coal distances, a mesh the same hull from its file."""
    from pregrasp.shapes import Shape, load_mesh

    probe, Tp = coal.Sphere(PROBE), make_transform((0.07, 0.05, 0.06))
    for g in robot.geometry:
        d = g.shape.to_dict()
        mesh = load_mesh(d["file"], d["scale"]) if d["type"] == "mesh" else None
        back = Shape(d["type"], tuple(d["dims"]), mesh)
        assert _coal(back.coal(), np.eye(4), probe, Tp) == pytest.approx(
            _coal(g.shape.coal(), np.eye(4), probe, Tp)
        )
        np.testing.assert_allclose(back.half, g.shape.half)


def test_a_capsule_agrees_across_coal_mujoco_its_cover_and_the_broad_phase(rng):
    """The one kind no URDF reader of ours yields (a scene's obstacle): coal's capsule, MuJoCo's
    (a static body of the simulator's MJCF), its sphere cover (containing it, protruding at most
    the tolerance) and the broad phase's box bound."""
    from pregrasp.scene.collision import Capsule
    from pregrasp.sim.mjcf import static_shape

    T = make_transform((0.1, -0.2, 0.3), (0.4, 1.1, -0.3))
    cap = Capsule("pin", T, 0.03, 0.25)
    xml = f"""<mujoco><worldbody>{static_shape("pin", cap, 1.0)}
<body name="probe" mocap="true"><geom name="probe" type="sphere" size="{PROBE}"/></body>
</worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "pin")
    probe = coal.Sphere(PROBE)
    geom = cap.shape.coal()
    kc, hc, rc = shape_arrays([geom])
    kp, hp, rp = shape_arrays([probe])
    world = CollisionWorld([cap])
    for p in T[:3, 3] + rng.uniform(-0.2, 0.2, size=(80, 3)):
        exact = _coal(geom, T, probe, make_transform(p))
        d.mocap_pos[0] = p
        mujoco.mj_forward(m, d)
        if exact > 0:
            assert abs(mujoco.mj_geomDistance(m, d, gid, 1, 1.0, np.zeros(6)) - exact) < 2e-4
            sw = float(world.distance(p[None])[0][0]) - PROBE
            assert exact - 0.0101 <= sw <= exact + 1e-6
        assert (
            pair_bound(T, kc[0], hc[0], rc[0], make_transform(p), kp[0], hp[0], rp[0], np.inf) <= exact + 1e-9
        )
    cover = cap.shape.cover(0.01)
    S = primitive_samples(cap.shape, 0.005)
    inside = np.linalg.norm(S[:, None] - cover.centers[None], axis=2) <= cover.radii[None] + 1e-9
    assert inside.any(axis=1).all()
