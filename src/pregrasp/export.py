"""Plans to ROS 2 without ROS: a rosbag2 directory (MCAP storage) written with ``rosbags``.

``pregrasp export PLAN --ros2-bag DIR`` reads a plan file and its motion CSV (schema 6: the timed
motion on its fixed-rate grid) and writes, with every message stamped at its time in the plan
(the bag starts at t = 0 s):

- ``/pregrasp/<group>/joint_trajectory`` (trajectory_msgs/JointTrajectory): one message per
  segment, at the segment's start, listing the joints of the group that moves (the planning
  arm's are the plan's ``joint_names``), a point per CSV row with positions, velocities,
  accelerations and ``time_from_start`` from the segment's start. Remapped onto a ros2_control
  joint_trajectory_controller's ``~/joint_trajectory`` topic, ``ros2 bag play`` sends each segment
  when the plan starts it (README: "ROS 2").
- ``/pregrasp/scene`` (visualization_msgs/MarkerArray), once at 0: the table, the obstacles (a
  mesh as its hull's triangles), the shelf and the object at its start, in frame ``world``.
- ``/tf`` (tf2_msgs/TFMessage): ``world`` -> ``object``, the object's pose at every CSV row
  (resting, pushed: following the pushing hand as the planner's timed check has it, held: the
  tool's pose times the grasp transform).

The plan file stays the reference; the bag is a view of it a ROS 2 user can play.
"""

from __future__ import annotations

import csv
import shutil
import tempfile
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from .errors import PregraspInputError
from .planners.files import plan_scene, read_plan
from .planners.timing import follow_tool

TRAJECTORY_TOPIC = "/pregrasp/{group}/joint_trajectory"
SCENE_TOPIC = "/pregrasp/scene"
TF_TOPIC = "/tf"
JT, MA, TF = (
    "trajectory_msgs/msg/JointTrajectory",
    "visualization_msgs/msg/MarkerArray",
    "tf2_msgs/msg/TFMessage",
)


def read_motion(plan_path: Path, doc: dict, labels: bool = False) -> tuple:
    """The plan's motion CSV: joint names, times (K,), positions, velocities, accelerations (K, n);
    with ``labels`` also each row's segment label and group (K,). PregraspInputError where the
    plan has none, or the file is not the one the plan names (its SHA-256)."""
    import hashlib

    mc = doc.get("motion_csv")
    if doc.get("schema_version", 0) < 6 or not mc:
        raise PregraspInputError(
            plan_path,
            "schema_version",
            f"is {doc.get('schema_version')}",
            "a plan of schema 6 (a timed motion)",
        )
    path = plan_path.parent / mc["file"]
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise PregraspInputError(
            plan_path,
            "motion_csv.file",
            f"names {path}, which cannot be read ({e.strerror})",
            "the plan's CSV beside it",
        ) from None
    if hashlib.sha256(raw).hexdigest() != mc.get("sha256"):
        raise PregraspInputError(
            plan_path, "motion_csv.sha256", f"does not match {path}", "the CSV written with this plan"
        )
    rows = list(csv.reader(raw.decode("utf-8").splitlines()))
    head = rows[0]
    n = (len(head) - 3) // 3
    X = np.array([[float(v) for v in r[3:]] for r in rows[1:]])
    t = np.array([float(r[0]) for r in rows[1:]])
    out = (head[3 : 3 + n], t, X[:, :n], X[:, n : 2 * n], X[:, 2 * n :])
    if labels:
        out += (np.array([r[1] for r in rows[1:]]), np.array([r[2] for r in rows[1:]]))
    return out


def _stamp(typestore, kind: str, seconds: float):
    """A builtin_interfaces Time or Duration (``kind``) of ``seconds``."""
    ns = int(round(seconds * 1e9))
    return typestore.types[f"builtin_interfaces/msg/{kind}"](
        sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000
    )


def _header(ts, seconds: float, frame: str):
    return ts.types["std_msgs/msg/Header"](stamp=_stamp(ts, "Time", seconds), frame_id=frame)


def _pose(ts, T: np.ndarray):
    g = ts.types
    x, y, z, w = Rotation.from_matrix(T[:3, :3]).as_quat()
    return g["geometry_msgs/msg/Pose"](
        position=g["geometry_msgs/msg/Point"](x=float(T[0, 3]), y=float(T[1, 3]), z=float(T[2, 3])),
        orientation=g["geometry_msgs/msg/Quaternion"](x=float(x), y=float(y), z=float(z), w=float(w)),
    )


def scene_markers(ts, scene) -> object:
    """The scene as a MarkerArray (frame ``world``)."""
    g = ts.types
    Marker = g["visualization_msgs/msg/Marker"]
    Vec, Col, Pt = g["geometry_msgs/msg/Vector3"], g["std_msgs/msg/ColorRGBA"], g["geometry_msgs/msg/Point"]
    Dur = _stamp(ts, "Duration", 0.0)
    out = []

    def marker(ns, kind, T, scale, rgba, points=()):
        return Marker(
            header=_header(ts, 0.0, "world"),
            ns=ns,
            id=len(out),
            type=kind,
            action=Marker.ADD,
            pose=_pose(ts, T),
            scale=Vec(x=float(scale[0]), y=float(scale[1]), z=float(scale[2])),
            color=Col(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3]),
            lifetime=Dur,
            frame_locked=False,
            points=list(points),
            colors=[],
            texture_resource="",
            texture=g["sensor_msgs/msg/CompressedImage"](
                header=_header(ts, 0.0, ""), format="", data=np.zeros(0, np.uint8)
            ),
            uv_coordinates=[],
            text="",
            mesh_resource="",
            mesh_file=g["visualization_msgs/msg/MeshFile"](filename="", data=np.zeros(0, np.uint8)),
            mesh_use_embedded_materials=False,
        )

    def shape_marker(ns, shape, T, rgba):
        d = shape.dims
        if shape.kind == "mesh":
            tri = shape.mesh.hull_vertices[shape.mesh.hull_faces.reshape(-1)]
            pts = [Pt(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in tri]
            return marker(ns, Marker.TRIANGLE_LIST, T, (1, 1, 1), rgba, pts)
        if shape.kind == "box":
            return marker(ns, Marker.CUBE, T, d, rgba)
        if shape.kind == "cylinder":
            return marker(ns, Marker.CYLINDER, T, (2 * d[0], 2 * d[0], d[1]), rgba)
        if shape.kind == "capsule":  # no capsule marker in ROS: its triangles
            import trimesh

            m = trimesh.creation.capsule(height=float(d[1]), radius=float(d[0]))
            pts = [Pt(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in m.vertices[m.faces.reshape(-1)]]
            return marker(ns, Marker.TRIANGLE_LIST, T, (1, 1, 1), rgba, pts)
        return marker(ns, Marker.SPHERE, T, (2 * d[0],) * 3, rgba)

    for s in scene.static_shapes():
        rgba = (0.8, 0.7, 0.55, 1.0) if s.name == "table" else (0.6, 0.5, 0.4, 1.0)
        out.append(shape_marker(s.name, s.shape, s.pose, rgba))
    T0 = scene.T_world_object_start
    for p in scene.obj.parts:
        out.append(shape_marker(f"object.{p.name}", p.shape, T0 @ p.T_object_part, (0.75, 0.2, 0.15, 1.0)))
    return g["visualization_msgs/msg/MarkerArray"](markers=out)


def object_poses(doc: dict, scene, t: np.ndarray, q: np.ndarray, names: list[str]) -> np.ndarray:
    """The object's world pose (K, 4, 4) at each CSV row: at rest where its segment says, pushed
    following the tool (planners.timing.follow_tool), held on the tool."""
    T_g = np.asarray(doc["object"]["T_tool_object"], float)
    out = np.tile(np.eye(4), (len(t), 1, 1))
    segs = doc["segments"]
    for si, seg in enumerate(segs):
        t1 = segs[si + 1]["times"][0] if si + 1 < len(segs) else np.inf
        m = (t >= seg["times"][0] - 1e-7) & (t < t1 - 1e-7)
        P = None if seg["object"] == "held" else np.asarray(seg["T_world_object"], float)
        if P is not None and len(P) == 1:  # at rest (a hand's closing and opening too)
            out[m] = P[0]
            continue
        chain = scene.for_arm(seg["group"]).chain()
        cols = [names.index(j) for j in chain.joint_names]
        Q = q[m][:, cols]
        if P is None:
            out[m] = chain.tool_pose(Q) @ T_g
            continue
        times, W = np.asarray(seg["times"]), np.asarray(seg["q"], float)
        out[m] = follow_tool(times, chain.tool_pose(W), P, t[m], chain.tool_pose(Q))
    return out


def write_ros2_bag(plan_path: str | Path, out_dir: str | Path) -> Path:
    """Write the plan's rosbag2 directory (MCAP) at ``out_dir`` (which must not exist: rosbag2's
    rule), built in a temporary directory beside it and moved into place when whole."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    plan_path, out_dir = Path(plan_path), Path(out_dir)
    if out_dir.exists():
        raise PregraspInputError(out_dir, "--ros2-bag", "exists", "a directory that does not exist yet")
    if not out_dir.parent.is_dir():
        raise PregraspInputError(
            out_dir, "--ros2-bag", "is in a folder that does not exist", "an existing folder"
        )
    doc = read_plan(plan_path)
    names, t, q, qd, qdd = read_motion(plan_path, doc)
    scene = plan_scene(doc)
    ts = get_typestore(Stores.ROS2_HUMBLE)
    g = ts.types
    JTP = g["trajectory_msgs/msg/JointTrajectoryPoint"]
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    bag = tmp / "bag"
    try:
        with Writer(bag, version=8, storage_plugin=StoragePlugin.MCAP) as w:
            conns = {}

            def conn(topic, msgtype):
                if topic not in conns:
                    conns[topic] = w.add_connection(topic, msgtype, typestore=ts)
                return conns[topic]

            w.write(conn(SCENE_TOPIC, MA), 0, ts.serialize_cdr(scene_markers(ts, scene), MA))
            segs = doc["segments"]
            for si, seg in enumerate(segs):
                t0 = seg["times"][0]
                t1 = segs[si + 1]["times"][0] if si + 1 < len(segs) else np.inf
                m = np.flatnonzero((t >= t0 - 1e-7) & (t < t1 - 1e-7))
                joints = doc["groups"][seg["group"]]["joint_names"]
                cols = [names.index(j) for j in joints]
                points = [
                    JTP(
                        positions=q[k, cols].astype(float),
                        velocities=qd[k, cols].astype(float),
                        accelerations=qdd[k, cols].astype(float),
                        effort=np.zeros(0),
                        time_from_start=_stamp(ts, "Duration", float(t[k] - t[m[0]])),
                    )
                    for k in m
                ]
                msg = g[JT](
                    header=_header(ts, float(t[m[0]]), "world"), joint_names=list(joints), points=points
                )
                topic = TRAJECTORY_TOPIC.format(group=seg["group"])
                w.write(conn(topic, JT), int(round(t[m[0]] * 1e9)), ts.serialize_cdr(msg, JT))
            poses = object_poses(doc, scene, t, q, names)
            TS, Tr = g["geometry_msgs/msg/TransformStamped"], g["geometry_msgs/msg/Transform"]
            V3, Qt = g["geometry_msgs/msg/Vector3"], g["geometry_msgs/msg/Quaternion"]
            for k, T in enumerate(poses):
                x, y, z, ww = Rotation.from_matrix(T[:3, :3]).as_quat()
                tf = TS(
                    header=_header(ts, float(t[k]), "world"),
                    child_frame_id="object",
                    transform=Tr(
                        translation=V3(x=float(T[0, 3]), y=float(T[1, 3]), z=float(T[2, 3])),
                        rotation=Qt(x=float(x), y=float(y), z=float(z), w=float(ww)),
                    ),
                )
                msg = g[TF](transforms=[tf])
                w.write(conn(TF_TOPIC, TF), int(round(t[k] * 1e9)), ts.serialize_cdr(msg, TF))
        bag.rename(out_dir)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return out_dir
