"""A MuJoCo model (MJCF) of a scene: the robot from its URDF's collision primitives, the scene's
boxes, and the object as a free body on a support of many contacts.

- The robot: one body per URDF link, nested as the URDF's joints; the planning group's joints are
  hinges (or slides), every other joint is frozen at the scene's value for it (the other arm
  stowed). Its geoms are the URDF's collision primitives. It is driven kinematically (the
  simulator writes the planned joint positions and velocities every step: an ideal stiff servo),
  so its link inertias matter only through contact within a step. (A large joint armature, which
  makes the links heavy within the step, made the engaging hand kick the book on two scenes.)
- The object: a free body with the scene's mass (spread over its parts by volume) and friction
  with the hand (``mu_finger``); under its footprint a grid of small spheres (the support) carries
  its contact with the table and the shelf (``mu_table``). The object's hull does not touch the
  table (an ``exclude``): the support grid is its one contact with the table, evenly spread, as the
  quasi-static pushing model assumes.
- Contact filtering (contype / conaffinity bits): static world 1, robot 2, object hull 4, object
  support 8; the robot touches the world and the hull, the hull the robot and the world (but the
  table), the support the world. The robot does not touch itself (the plan's exact check did that).
- The grasp: by a hand's fingers (plan schema 8: its finger joints hinges with position servos,
  pressing onto the object with the hand's force; friction holds it), or a weld between the tool's
  body and the object, inactive until the simulator switches it on at the grasp (with the relative
  pose the object then has: no jump): ``--weld``, and a hand whose fingers do not move.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ..robot.model import RobotModel, joint_motion
from .params import PhysicsParams

WORLD, ROBOT, HULL, SUPPORT = 1, 2, 4, 8
FINGER_DAMPING = 0.05  # N m s/rad: the finger servos' joints, damped (integrated implicitly)


def finger_gain(robot, joint: str, pair) -> float:
    """Of a (turning, sliding) pair of physics parameters, the one for this finger joint's kind."""
    return float(pair[0] if robot.joints[joint].turns else pair[1])


def _servo(joint: str, kp: float, cap: float) -> str:
    return (
        f'\n    <position name="finger.{joint}" joint="{joint}" kp="{kp:.9g}" forcelimited="true"'
        f' forcerange="{-cap:.9g} {cap:.9g}"/>'
    )


def body_name(name: str, scene: bool = False) -> str:
    """The MJCF body of a robot link or a scene box ("world" is MuJoCo's own; scene boxes other
    than the table are prefixed "scene.", so that no box shares a robot link's name)."""
    if scene:
        return "table" if name == "table" else f"scene.{name}"
    return "robot.world" if name == "world" else name


def pose_attrs(T: np.ndarray) -> str:
    q = Rotation.from_matrix(T[:3, :3]).as_quat()  # x, y, z, w
    p = T[:3, 3]
    return f'pos="{p[0]:.9g} {p[1]:.9g} {p[2]:.9g}" quat="{q[3]:.12g} {q[0]:.12g} {q[1]:.12g} {q[2]:.12g}"'


def friction_attr(mu: float) -> str:
    return f'friction="{mu:.6g} 0.005 0.0001"'


def soft(params: PhysicsParams) -> str:
    """The hand's and the object hull's contact softness (physics.yaml: hand_solref)."""
    return f'solref="{params.hand_solref[0]:.9g} {params.hand_solref[1]:.9g}"'


def body_pose(data, body: int) -> np.ndarray:
    """T_world_body of a body of a MuJoCo model's data."""
    T = np.eye(4)
    T[:3, :3] = data.xmat[body].reshape(3, 3)
    T[:3, 3] = data.xpos[body]
    return T


def _link_geoms(robot: RobotModel) -> dict:
    """Each link's collision shapes, in the URDF's order (the k of a geom's name ``link#k``)."""
    out: dict = {}
    for g in robot.geometry:
        out.setdefault(g.link, []).append(g)
    return out


def robot_bodies(
    robot: RobotModel,
    group_joints,
    frozen: dict,
    T_world_root: np.ndarray,
    mu: float,
    solref: str = "",
    joint_attrs: dict | None = None,
) -> str:
    """The robot's body tree (MJCF), the group's joints movable, every other joint frozen at its
    value in ``frozen``, else at home as the checkers place it (:meth:`RobotModel.link_poses`: a
    hand the robot file holds open, held so)."""
    frozen = {**robot.home_positions(), **frozen}
    children: dict = {}
    for j in robot.joints.values():
        children.setdefault(j.parent, []).append(j)
    geoms = _link_geoms(robot)

    def body(link: str, T_parent_link: np.ndarray, joint=None, indent="    ") -> str:
        lines = [f'{indent}<body name="{body_name(link)}" {pose_attrs(T_parent_link)} gravcomp="1">']
        if joint is not None:
            kind = "hinge" if joint.turns else "slide"
            ax = joint.axis
            extra = (joint_attrs or {}).get(joint.name, "")
            lines.append(
                f'{indent}  <joint name="{joint.name}" type="{kind}"'
                f' axis="{ax[0]:.9g} {ax[1]:.9g} {ax[2]:.9g}" limited="false" {extra}/>'
            )
        m, com = robot.inertials.get(link, (0.05, np.zeros(3)))
        m = max(float(m), 0.01)
        c = np.asarray(com, float)
        lines.append(
            f'{indent}  <inertial pos="{c[0]:.9g} {c[1]:.9g} {c[2]:.9g}" mass="{m:.9g}"'
            f' diaginertia="{1e-3 * m:.9g} {1e-3 * m:.9g} {1e-3 * m:.9g}"/>'
        )
        for k, g in enumerate(geoms.get(link, [])):
            lines.append(
                f'{indent}  <geom name="{link}#{k}" {g.shape.mjcf(f"{link}#{k}")} {pose_attrs(g.T_link_geom)}'
                f' contype="{ROBOT}" conaffinity="{WORLD | HULL}" {friction_attr(mu)} {solref}'
                f' rgba="0.55 0.6 0.7 1"/>'
            )
        for j in children.get(link, []):
            if j.name in group_joints:
                lines.append(body(j.child, j.origin, j, indent + "  "))
            else:
                T = j.origin @ joint_motion(j, frozen.get(j.name, 0.0))
                lines.append(body(j.child, T, None, indent + "  "))
        lines.append(f"{indent}</body>")
        return "\n".join(lines)

    return body(robot.root, T_world_root)


def _mesh_asset(name: str, mesh) -> str:
    v = " ".join(f"{x:.9g}" for x in mesh.hull_vertices.reshape(-1))
    f = " ".join(str(int(i)) for i in mesh.hull_faces.reshape(-1))
    return f'    <mesh name="{name}" vertex="{v}" face="{f}"/>'


def mesh_assets(robot: RobotModel, shapes=()) -> str:
    """The robot's collision meshes and the scene's mesh obstacles (``shapes``: the static shapes)
    as MJCF mesh assets: each mesh's convex hull (what MuJoCo collides with anyway, and what the
    checkers use: :mod:`pregrasp.shapes`), centred as its geom."""
    out = []
    for link, gs in _link_geoms(robot).items():
        for k, g in enumerate(gs):  # named as robot_bodies names their geoms
            if g.kind == "mesh":
                out.append(_mesh_asset(f"{link}#{k}", g.mesh))
    out += [_mesh_asset(f"scene:{s.name}", s.mesh) for s in shapes if hasattr(s, "mesh")]
    return "  <asset>\n" + "\n".join(out) + "\n  </asset>" if out else ""


def table_edges_body(scene, mu: float, r: float = 0.002) -> str:
    """Thin capsules along the table top's four edges (their tops level with it), touching the
    object's hull: where the object overhangs the edge, the table supports it along the edge line
    (the support grid is discrete and would miss that line)."""
    T = scene.table.T_world_table
    lx, ly = np.asarray(scene.table.size, float) / 2
    lines = [f'    <body name="table_edges" {pose_attrs(T)}>']
    ex, ey = lx - r, ly - r  # the capsules' axes r inside the edges
    corners = ((-ex, -ey), (ex, -ey), (ex, ey), (-ex, ey))
    for k in range(4):
        a, b = corners[k], corners[(k + 1) % 4]
        lines.append(
            f'      <geom name="table_edge_{k}" type="capsule" size="{r:.6g}"'
            f' fromto="{a[0]:.9g} {a[1]:.9g} {-r:.6g} {b[0]:.9g} {b[1]:.9g} {-r:.6g}"'
            f' contype="{WORLD}" conaffinity="{HULL}" {friction_attr(mu)} group="3"/>'
        )
    lines.append("    </body>")
    return "\n".join(lines)


def static_shape(name: str, s, mu: float, rgba: str = "0.6 0.5 0.4 1") -> str:
    """A static body of one of the scene's placed shapes (the table, an obstacle, a shelf board; a
    mesh: its hull, the asset ``scene:<its name>`` of :func:`mesh_assets`)."""
    return _static_body(name, s.pose, s.shape.mjcf(f"scene:{s.name}"), mu, rgba)


def _static_body(name: str, T: np.ndarray, shape: str, mu: float, rgba: str) -> str:
    return (
        f'    <body name="{name}" {pose_attrs(np.asarray(T))}>\n'
        f'      <geom name="{name}" {shape}'
        f' contype="{WORLD}" conaffinity="{ROBOT | HULL | SUPPORT}" {friction_attr(mu)} rgba="{rgba}"/>\n'
        "    </body>"
    )


def object_body(
    obj, params: PhysicsParams, T_world_object: np.ndarray, mu_hand: float, mu_table: float
) -> str:
    """The object: a free body, its parts (mass spread by volume) and its support grid."""
    vols = [p.shape.volume for p in obj.parts]
    parts = [
        f'      <geom name="object.{p.name}" {p.shape.mjcf()} {pose_attrs(p.T_object_part)}'
        f' mass="{obj.mass * v / sum(vols):.9g}" contype="{HULL}" conaffinity="{ROBOT | WORLD}"'
        f' {friction_attr(mu_hand)} {soft(params)} rgba="0.75 0.2 0.15 1"/>'
        for p, v in zip(obj.parts, vols, strict=True)
    ]
    nx, ny = params.support_grid
    r = params.support_radius
    fx, fy = np.asarray(obj.footprint, float) / 2 - r
    support = [
        f'        <geom name="support_{i}_{j}" type="sphere" size="{r:.9g}" pos="{x:.9g} {y:.9g} {r:.9g}"'
        f' mass="1e-6" contype="{SUPPORT}" conaffinity="{WORLD}" {friction_attr(mu_table)} group="3"/>'
        for i, x in enumerate(np.linspace(-fx, fx, nx))
        for j, y in enumerate(np.linspace(-fy, fy, ny))
    ]
    return "\n".join(
        [
            f'    <body name="object" {pose_attrs(T_world_object)}>',
            '      <freejoint name="object"/>',
            *parts,
            '      <body name="object_support">',
            *support,
            "      </body>",
            "    </body>",
        ]
    )


def header(name: str, params: PhysicsParams) -> str:
    """The model's options (the physics parameters), defaults and the headless render buffer."""
    return f"""<mujoco model="{name}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{params.timestep:.9g}" integrator="{params.integrator}" cone="{params.cone}"
          solver="{params.solver}" iterations="{params.iterations}" impratio="{params.impratio:.9g}"/>
  <default><geom margin="{params.contact_margin:.9g}" condim="3"
                 solref="{params.contact_solref[0]:.9g} {params.contact_solref[1]:.9g}"/></default>
  <visual>
    <global offwidth="1280" offheight="720"/>
    <quality shadowsize="0" offsamples="0"/>  <!-- no shadow maps, no MSAA: 9 ms a frame on a CPU -->
  </visual>"""


def scene_mjcf(
    scene, params: PhysicsParams, object_pose: np.ndarray | None = None, moving=None, fingers=()
) -> str:
    """The MJCF of a scene (module docstring); the object at ``object_pose`` (T_world_object,
    default its start); ``moving``: the joints that move (default the planning arm's), every
    other one frozen where the scene holds it; ``fingers``: joints of ``moving`` that are a hand's
    (plan schema 8), each with a position servo ``finger.<joint>`` capped at the URDF's effort,
    damped, their armature the rigid one of physics.yaml (the simulator lowers it to grasp); a dict
    gives each joint's share of the gain and the cap (its finger's grip share: the squeeze balanced)."""
    obj = scene.obj
    mu_table = params.table_friction or obj.mu_table
    mu_hand = params.hand_friction or obj.mu_finger
    chain = scene.chain()
    T_obj = scene.T_world_object_start if object_pose is None else object_pose
    world = [
        static_shape(body_name(b.name, scene=True), b, mu_table, rgba)
        for b in scene.static_shapes()
        for rgba in ["0.8 0.7 0.55 1" if b.name == "table" else "0.6 0.5 0.4 1"]
    ]
    world.append(table_edges_body(scene, mu_table))
    rigid = params.finger_armature[1]
    attrs = {j: f'armature="{rigid:.9g}" damping="{FINGER_DAMPING:.9g}"' for j in fingers}
    robot = robot_bodies(
        scene.robot,
        set(chain.joint_names if moving is None else moving),
        scene.q_other,
        scene.T_world_robot,
        mu_hand,
        soft(params),
        attrs,
    )
    shares = fingers if isinstance(fingers, dict) else dict.fromkeys(fingers, 1.0)
    servos = "".join(
        _servo(j, finger_gain(scene.robot, j, params.finger_kp) * w, scene.robot.joints[j].effort * w)
        for j, w in shares.items()
    )
    actuators = f"\n  <actuator>{servos}\n  </actuator>" if fingers else ""
    tool = body_name(chain.frame_names[chain.tool_frame])
    sr = params.weld_solref
    return f"""{header(scene.name, params)}
{mesh_assets(scene.robot, scene.static_shapes())}
  <worldbody>
    <light pos="0.5 0 3" dir="0 0 -1" diffuse="0.8 0.8 0.8"/>
    <geom name="floor" type="plane" size="4 4 0.1" rgba="0.92 0.92 0.9 1"
          contype="{WORLD}" conaffinity="{HULL | SUPPORT}"/>
{chr(10).join(world)}
{robot}
{object_body(obj, params, T_obj, mu_hand, mu_table)}
  </worldbody>
  <contact><exclude body1="table" body2="object"/></contact>
  <equality>
    <weld name="grasp" body1="{tool}" body2="object" active="false" solref="{sr[0]:.9g} {sr[1]:.9g}"/>
  </equality>{actuators}
</mujoco>
"""
