"""An independent replay of a plan file: nothing of the pregrasp package, only the plan JSON, the
robot's URDF (read by pinocchio, whose geometry model gives coal shapes) and the scene's YAML file
(read here with PyYAML). The oracle of the "every success is a plan that works" tests.

    python tools/replay_check.py plan.json [more.json ...]    # prints the problems; exit 1 if any

Needs pinocchio (`pip install pin`, a dev dependency of pregrasp).

It checks, with its own fine subdivision (no joint moves more than ``step`` rad between checks), the
waypoints and (schema 6) the timed motion of the CSV, row by row (a pushed object following the
tool), with the CSV's rate, limits (the URDF's velocities, the plan's declared accelerations and
position margin, each by finite differences too) and digest:
every robot link against every scene box and against every other link that can move relative to
it (minus the robot's disabled pairs and joint neighbours); the object against the scene and the
robot's links (held: the grasping fingers excepted), every group where its last segment left it (a
hand closed through the held segments); allowed contacts as the plan states them; the
segments joining without a jump; the push ending where the grasp begins; joint limits; time order.
A link's raw collision mesh is queried only where its convex hull (qhull's, through coal) is not
clear of the other shape: the hull contains the mesh, so its distance is a lower bound (the same
verdicts, 17x faster on the UR5's meshes).
"""

from __future__ import annotations

import json
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import yaml


def _rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _T(node):
    T = np.eye(4)
    if node:
        T[:3, :3] = _rpy(*node.get("rpy", [0, 0, 0]))
        T[:3, 3] = node.get("xyz", [0, 0, 0])
    return T


def scene_shapes(scene_file: str) -> list[tuple[str, object, np.ndarray]]:
    """(name, coal shape, world pose) of the table, obstacles and shelf boxes, from the YAML itself.
    A mesh obstacle is read by coal's own loader (scaled) and checked as the convex hull coal builds
    of it (qhull): the hull contains the mesh, and coal's distance to a hull is signed, where its
    distance to a BVH mesh is not (a link wholly inside the mesh would read as clear)."""
    doc = yaml.safe_load(Path(scene_file).read_text())
    t = doc["table"]
    T_table = np.eye(4)
    T_table[:3, :3] = _rpy(0, 0, t.get("yaw", 0.0))
    T_table[:3, 3] = [t["center"][0], t["center"][1], t["height"]]
    th = t.get("thickness", 0.04)
    Tb = T_table.copy()
    Tb[:3, 3] = T_table[:3, 3] + T_table[:3, :3] @ [0, 0, -th / 2]
    out = [("table", coal.Box(t["size"][0], t["size"][1], th), Tb)]
    for i, o in enumerate(doc.get("obstacles") or []):
        base = np.eye(4) if o.get("frame") == "world" else T_table
        name, T = o.get("name", f"obstacle {i}"), base @ _T(o.get("pose"))
        if "mesh" in o:
            path = Path(scene_file).parent / o["mesh"]
            scale = np.broadcast_to(np.asarray(o.get("scale", 1.0), float), (3,))
            bvh = coal.MeshLoader().load(str(path), scale)
            bvh.buildConvexHull(True, "Qt")
            out.append((name, bvh.convex, T))
        elif o.get("type") == "cylinder":
            out.append((name, coal.Cylinder(float(o["radius"]), float(o["length"])), T))
        elif o.get("type") == "capsule":
            out.append((name, coal.Capsule(float(o["radius"]), float(o["length"])), T))
        elif o.get("type") == "sphere":
            out.append((name, coal.Sphere(float(o["radius"])), T))
        else:
            out.append((name, coal.Box(*map(float, o["size"])), T))
    shelf = doc.get("bookshelf")
    if shelf:
        Ts = _T(shelf["pose"])
        for i, b in enumerate(shelf["boxes"]):
            box = coal.Box(*map(float, b["size"]))
            out.append((b.get("name", f"shelf {i}"), box, Ts @ _T(b.get("pose"))))
    return out


def _tf(T):
    return coal.Transform3s(T[:3, :3], T[:3, 3])


def _dist(g1, tf1, g2, tf2):
    """coal's distance between two shapes at coal transforms (negative: penetration)."""
    return coal.distance(g1, tf1, g2, tf2, coal.DistanceRequest(), coal.DistanceResult())


HULL_SLACK = 1e-5  # m: GJK's precision; a hull's distance exceeds its mesh's by at most 3e-7 (tested)


def _hull(g):
    """A raw mesh's convex hull (coal's own), else the shape itself. The hull contains the mesh, so
    its distance to anything is at most the mesh's (and its penetration at least as deep): where
    the hulls are clear, so are the meshes, and the slow mesh query is needed only where they are
    not."""
    if isinstance(g, coal.BVHModelBase):
        g.buildConvexHull(True, "Qt")  # qhull's hull (buildConvexRepresentation only reuses the
        return g.convex  # mesh's own vertices and faces as if it were convex: not a bound)
    return g


def _radius(g):
    """A bound on the distance of the shape's points from its frame's origin."""
    if isinstance(g, coal.Box):
        return float(np.linalg.norm(g.halfSide))
    if isinstance(g, coal.Cylinder):
        return float(np.hypot(g.radius, g.halfLength))
    if isinstance(g, coal.Sphere):
        return float(g.radius)
    g.computeLocalAABB()  # a mesh (pinocchio's BVH model, a scene mesh's hull): its box's farthest corner
    lo, hi = np.asarray(g.aabb_local.min_), np.asarray(g.aabb_local.max_)
    return float(np.linalg.norm(np.maximum(np.abs(lo), np.abs(hi))))


def _box(g):
    """The shape's bounding box in its own frame: (centre (3,), half sides (3,)) (coal's)."""
    g.computeLocalAABB()
    lo, hi = np.asarray(g.aabb_local.min_), np.asarray(g.aabb_local.max_)
    return 0.5 * (lo + hi), 0.5 * (hi - lo)


NEAR = 0.01  # m: pairs whose bounds are farther apart than this are not asked of coal


SCHEMA_VERSIONS = (2, 3, 4, 5, 6, 7, 8, 9, 10)
# docs/plan_schema.md: 3 differs from 2 only in how `checks` is filled; 4 names each segment's
# moving `group` (one of `groups`; 2 and 3 move the planning group only); 5 adds `package_dirs`
# (where pinocchio finds the URDF's package:// meshes); 6 adds `timing` and a motion CSV on a
# fixed-rate grid with velocities and accelerations, which is replayed too; 7 holds the object by
# one of a grasp set (`T_tool_object` the plan's) and states where it leaves the object
# (`T_world_object_goal`), which is checked against the scene file's goal; 8 moves a hand's finger
# joints as a group of their own (`close`, `open`): replayed as any group, each group where its
# last segment left it (the fingers closed through the held segments); 9 may slow a held segment
# for its grip (informational fields only: its timed motion is replayed, within the limits, as
# any); 10 may hold the object farther out from the spine (`object.grasp.depth_m`): the stated
# grasp (offset, turned over, depth) is checked to be the plan's `T_tool_object`, from the scene's
# grasp


def replay(plan_file: str, step: float = 0.005, tolerance: float = 1e-4) -> list[str]:
    """Every violation found in a plan file (an empty list: the plan works)."""
    doc = json.loads(Path(plan_file).read_text())
    if doc.get("schema_version") not in SCHEMA_VERSIONS:
        return [
            f"schema_version {doc.get('schema_version')!r}: this checker reads versions {SCHEMA_VERSIONS}"
        ]
    problems = []
    model = pin.buildModelFromUrdf(doc["urdf"])
    # collision meshes are read by pinocchio (coal BVH models of the raw meshes, not their hulls)
    gmodel = pin.buildGeomFromUrdf(
        model, doc["urdf"], pin.GeometryType.COLLISION, package_dirs=doc.get("package_dirs") or []
    )
    data, gdata = model.createData(), None
    gdata = pin.GeometryData(gmodel)
    T_root = np.asarray(doc["T_world_robot"])
    links = [model.frames[o.parentFrame].name for o in gmodel.geometryObjects]
    geoms = [o.geometry for o in gmodel.geometryObjects]
    hulls = [_hull(g) for g in geoms]  # a lower bound on each mesh's distances, to skip most
    radii = np.array([_radius(g) for g in geoms])
    q_base = pin.neutral(model)
    for name, v in doc["other_joints"].items():
        q_base[model.joints[model.getJointId(name)].idx_q] = v
    cols = [model.joints[model.getJointId(j)].idx_q for j in doc["joint_names"]]
    tool = model.getFrameId(doc["tool_frame"])
    # the groups the segments move (schema 4; before it, the planning group only): each group's
    # columns in the full configuration, and the links its joints move
    planning_group = doc.get("planning_group")
    groups = doc.get("groups") or {planning_group: {"joint_names": doc["joint_names"], "start": None}}
    group_cols, group_moved = {}, {}
    for g, spec in groups.items():
        group_cols[g] = [model.joints[model.getJointId(j)].idx_q for j in spec["joint_names"]]
        ids = {model.getJointId(j) for j in spec["joint_names"]}
        group_moved[g] = set()
        for fr in model.frames:
            j = fr.parentJoint
            while j > 0:
                if j in ids:
                    group_moved[g].add(fr.name)
                    break
                j = model.parents[j]
        if spec["start"] is not None:
            q_base[group_cols[g]] = spec["start"]
    # disabled pairs: the robot's list and joint neighbours
    excl = {frozenset(p) for p in doc["self_collision_exclude"]}
    parent = {}
    for fr in model.frames:
        if fr.type == pin.FrameType.BODY and fr.parentFrame < len(model.frames):
            parent[fr.name] = model.frames[fr.parentFrame].name
    # a body frame's parent frame is its joint frame; that joint frame's parent is the parent body

    def parent_link(name):
        f = model.frames[model.getFrameId(name)]
        jf = model.frames[f.parentFrame]
        return model.frames[jf.parentFrame].name if jf.parentFrame < len(model.frames) else None

    def disabled(a, b):
        return a == b or frozenset((a, b)) in excl or parent_link(a) == b or parent_link(b) == a

    boxes = [(n, g, T, _radius(g)) for n, g, T in scene_shapes(doc["scene_file"])]
    obj = doc["object"]
    parts = []
    for p in obj["parts"]:
        g = coal.Box(*p["dims"]) if p["type"] == "box" else coal.Cylinder(p["dims"][0], p["dims"][1])
        parts.append((f"object.{p['name']}", g, np.asarray(p["T_object_part"]), _radius(g)))
    T_tool_object = np.asarray(obj["T_tool_object"])
    fingers = set(obj["grasping_fingers"])
    segs = doc["segments"]
    if doc["status"] == "success" and not segs:
        problems.append("a success without a motion")
    state = q_base.copy()  # the whole robot's configuration: each segment moves its group's joints
    last_q = {
        g: (None if spec["start"] is None else np.asarray(spec["start"], float)) for g, spec in groups.items()
    }
    last_t = -np.inf
    motion, timed_problems = None, set()
    if doc["schema_version"] >= 6 and doc["status"] == "success":
        motion, found = read_motion(plan_file, doc, model, groups)
        problems += found
    for si, seg in enumerate(segs):
        g = seg.get("group", planning_group)
        if g not in groups:
            problems.append(f"segment {si} ({seg['label']}): group {g!r} is not one of the plan's groups")
            continue
        gcols, moved = group_cols[g], group_moved[g]
        # the tool of the moving group (schema 6 names each group's; before it, the planning arm's)
        gtool = model.getFrameId(groups[g].get("tool_frame", doc["tool_frame"]))
        tool_pose = _tool_pose(model, data, state, gcols, gtool, T_root)
        Q = np.asarray(seg["q"], float)
        times = np.asarray(seg["times"], float)
        if np.any(np.diff(times) <= 0) or times[0] <= last_t:
            problems.append(f"segment {si} ({seg['label']}): times not strictly increasing")
        last_t = times[-1]
        if last_q[g] is not None and np.abs(Q[0] - last_q[g]).max() > 1e-6:
            problems.append(
                f"segment {si} ({seg['label']}) starts {np.abs(Q[0] - last_q[g]).max():.4f} rad from where "
                f"{g}'s last motion left it"
            )
        last_q[g] = Q[-1]
        lo, hi = model.lowerPositionLimit[gcols], model.upperPositionLimit[gcols]
        if np.any(Q < lo - 1e-9) or np.any(Q > hi + 1e-9):
            problems.append(f"segment {si} ({seg['label']}): outside the joint limits")
        allowed = seg["allowed_contacts"]
        obj_T = None if seg["object"] == "held" else np.asarray(seg["T_world_object"], float)
        n = max(1, int(np.ceil(np.abs(np.diff(Q, axis=0)).max() / step))) if len(Q) > 1 else 1
        # the pairs to check, as index lists into one body list: robot links 0..G-1, scene boxes
        # G..G+B-1, object parts after
        G, B = len(geoms), len(boxes)
        names = links + [b[0] for b in boxes] + [p[0] for p in parts]
        gg = geoms + [b[1] for b in boxes] + [p[1] for p in parts]
        hh = hulls + gg[G:]
        rr = np.concatenate([radii, [b[3] for b in boxes], [p[3] for p in parts]])
        box_c, box_h = (np.array(a) for a in zip(*(_box(g) for g in gg), strict=True))
        held = seg["object"] == "held"
        pairs = []
        for i in range(G):
            if links[i] not in moved:
                continue
            pairs += [(i, G + j) for j in range(B)]
            pairs += [
                (i, j)
                for j in range(G)
                if (links[j] not in moved or j > i) and not disabled(links[i], links[j])
            ]
        for k in range(len(parts)):
            pairs += [(G + B + k, G + j) for j in range(B)]
            pairs += [(G + B + k, j) for j in range(G) if not (held and links[j] in fingers)]
        I, J = np.array(pairs).T
        moving = [k for k in range(G) if links[k] in moved]

        def collisions(configs):
            """The deepest penetration per pair beyond what is allowed, over (q, waypoint w) pairs
            (w: the fractional waypoint index the configuration is at, which places the object)."""
            worst = {}
            tool_obj, Tg_rest = None, None
            if seg["object"] == "pushed" and len(obj_T) > 1 and timed_rows:
                # a pushed object follows the hand between waypoints (its pose relative to the tool
                # interpolated, in the table's plane: x, y and yaw; docs/plan_schema.md)
                tool_obj = np.array([np.linalg.inv(tool_pose(q)) @ T for q, T in zip(Q, obj_T, strict=True)])
            for q, w in configs:
                frac = w / max(len(Q) - 1, 1)
                qf = state.copy()
                qf[gcols] = q
                pin.framesForwardKinematics(model, data, qf)
                pin.updateGeometryPlacements(model, data, gmodel, gdata, qf)
                if Tg_rest is None:  # the links the group does not move stay where they are
                    Tg_rest = [T_root @ gdata.oMg[k].homogeneous for k in range(G)]
                Tg = list(Tg_rest)
                for k in moving:
                    Tg[k] = T_root @ gdata.oMg[k].homogeneous
                if held:
                    T_obj = T_root @ data.oMf[tool].homogeneous @ T_tool_object
                elif len(obj_T) == 1:
                    T_obj = obj_T[0]
                elif tool_obj is not None:  # following the tool in the table's plane
                    W = _interp(obj_T, w)
                    F = T_root @ data.oMf[gtool].homogeneous @ _interp(tool_obj, w)
                    dyaw = np.arctan2(F[1, 0], F[0, 0]) - np.arctan2(W[1, 0], W[0, 0])
                    c, s_ = np.cos(dyaw), np.sin(dyaw)
                    T_obj = W.copy()
                    T_obj[:3, :3] = np.array([[c, -s_, 0], [s_, c, 0], [0, 0, 1]]) @ W[:3, :3]
                    T_obj[:2, 3] = F[:2, 3]
                else:
                    T_obj = _interp(obj_T, w)
                Ts = Tg + [b[2] for b in boxes] + [T_obj @ p[2] for p in parts]
                A = np.array(Ts)
                C = A[:, :3, 3]
                near = np.linalg.norm(C[I] - C[J], axis=1) - rr[I] - rr[J] < NEAR
                # and their world-aligned bounding boxes (each shape's own box turned with it): a
                # gap between them along any axis is at most the shapes' distance
                Cb = np.einsum("sij,sj->si", A[:, :3, :3], box_c) + C
                Hb = np.einsum("sij,sj->si", np.abs(A[:, :3, :3]), box_h)
                near &= (np.abs(Cb[I] - Cb[J]) - Hb[I] - Hb[J]).max(axis=1) < NEAR
                tfs = {k: _tf(Ts[k]) for k in {*I[near].tolist(), *J[near].tolist()}}  # one per shape
                for a, b in zip(I[near], J[near], strict=True):
                    if (hh[a] is not gg[a] or hh[b] is not gg[b]) and _dist(
                        hh[a], tfs[a], hh[b], tfs[b]
                    ) >= -tolerance + HULL_SLACK:
                        continue  # the hulls are clear: so are the meshes
                    d = _dist(gg[a], tfs[a], gg[b], tfs[b])
                    if d >= -tolerance:
                        continue
                    limit = tolerance
                    for c in allowed:
                        if c["first"] - 1e-9 <= frac <= c["last"] + 1e-9 and _match(names[a], names[b], c):
                            limit = max(limit, c["max_depth_m"])
                    if d < -limit - 1e-9:
                        key = (names[a], names[b])
                        worst[key] = min(worst.get(key, 0.0), d)
            return worst

        grid = [(i, s_) for i in range(max(1, len(Q) - 1)) for s_ in np.arange(n) / n] + [(len(Q) - 1, 0.0)]
        timed_rows = False
        worst_by_pair = collisions(
            ((1 - s_) * Q[i] + s_ * Q[min(i + 1, len(Q) - 1)], i + s_) for i, s_ in grid
        )
        if motion is not None:  # schema 6: the timed motion a controller is sent, row by row
            rows = motion[si]
            timed_rows = True
            w = np.interp(rows["t"], times, np.arange(len(times)))
            R = rows["q"]
            keep = [0]  # rows at least a step apart (and the last), then subdivided to the step
            for k in range(1, len(R)):
                if np.abs(R[k] - R[keep[-1]]).max() >= step or k == len(R) - 1:
                    keep.append(k)
            sub = [(R[0], w[0])]
            for a_, b_ in zip(keep[:-1], keep[1:], strict=True):
                m = max(1, int(np.ceil(np.abs(R[b_] - R[a_]).max() / step)))
                sub += [
                    ((1 - f) * R[a_] + f * R[b_], (1 - f) * w[a_] + f * w[b_])
                    for f in np.arange(1, m + 1) / m
                ]
            for key, d in collisions(sub).items():
                if d < worst_by_pair.get(key, 0.0):
                    worst_by_pair[key] = d
                    timed_problems.add(key)
        for (a, b), d in worst_by_pair.items():
            where = " (the timed motion)" if (a, b) in timed_problems else ""
            problems.append(f"segment {si} ({seg['label']}){where}: {a} into {b} by {-d * 1000:.1f} mm")
        state[gcols] = Q[-1]
    problems += _object_continuity(doc, segs, _tool_pose(model, data, q_base, cols, tool, T_root))
    if doc["schema_version"] >= 7 and doc["status"] == "success" and segs:
        problems += _goal_problems(doc, segs, _tool_pose(model, data, q_base, cols, tool, T_root))
    if doc["schema_version"] >= 10 and doc["status"] == "success":
        problems += _grasp_problems(doc)
    # the push ends where the grasp begins
    push = doc.get("push_path")
    grasp = [s for s in segs if s["label"] == "transport"]
    if push and grasp:
        q = np.asarray(grasp[0]["q"][0])
        qf = q_base.copy()
        qf[cols] = q
        pin.framesForwardKinematics(model, data, qf)
        T_held = T_root @ data.oMf[tool].homogeneous @ T_tool_object
        T_table = np.asarray(obj["T_world_table"])
        x, y, th = push["poses"][-1]
        T_end = T_table @ np.array(
            [[np.cos(th), -np.sin(th), 0, x], [np.sin(th), np.cos(th), 0, y], [0, 0, 1, 0], [0, 0, 0, 1]]
        )
        dp = np.linalg.norm(T_held[:3, 3] - T_end[:3, 3])
        ang = np.arccos(np.clip((np.trace(T_end[:3, :3].T @ T_held[:3, :3]) - 1) / 2, -1, 1))
        if dp > 0.005 or ang > np.radians(1.0):
            problems.append(f"the push ends {dp * 1000:.1f} mm / {np.degrees(ang):.2f} deg from the grasp")
        x0, y0, th0 = push["poses"][0]
        if np.abs(np.array([x0, y0, th0]) - np.asarray(obj["start_pose_table"])).max() > 1e-9:
            problems.append("the push does not start at the object's start pose")
    return problems


def read_motion(plan_file: str, doc: dict, model, groups: dict) -> tuple[list | None, list[str]]:
    """Schema 6's motion CSV: its rows per segment ({"t", "q"} of the segment's group), and the
    problems found in it: a digest that differs, a header that is not the groups' joints, a grid
    that is not fixed-rate, positions outside the URDF's limits or the plan's declared margin,
    velocities (stated, and by finite differences) above the URDF's limits x the plan's scale,
    accelerations (stated, and by finite differences) above the plan's declared limits x scale,
    a segment whose rows do not begin and end at its first and last waypoints."""
    import csv
    import hashlib

    timing = doc.get("timing") or {}
    mc = doc.get("motion_csv")
    if not mc or not timing:
        return None, ["schema 6 without its motion CSV or its timing"]
    path = Path(plan_file).parent / mc["file"]
    if not path.is_file():
        return None, [f"{mc['file']}: the motion CSV is not beside the plan"]
    raw = path.read_bytes()
    text = raw.decode("utf-8")
    if hashlib.sha256(raw).hexdigest() != mc["sha256"]:
        return None, [f"{mc['file']}: its SHA-256 is not the plan's"]
    rows = list(csv.reader(text.splitlines()))
    names = [j for spec in groups.values() for j in spec["joint_names"]]
    want = ["time_s", "segment", "group", *names, *(f"{j}.vel" for j in names), *(f"{j}.acc" for j in names)]
    if rows[0] != want:
        return None, [f"{mc['file']}: header is not time_s, segment, group, the joints, .vel, .acc"]
    t = np.array([float(r[0]) for r in rows[1:]])
    X = np.array([[float(v) for v in r[3:]] for r in rows[1:]])
    n = len(names)
    q, qd, qdd = X[:, :n], X[:, n : 2 * n], X[:, 2 * n :]
    out = []
    dt = 1.0 / timing["rate_hz"]
    if np.abs(np.diff(t) - dt).max() > 2e-6:
        out.append(f"{mc['file']}: the rows are not {timing['rate_hz']:g} Hz apart")
    scale = timing["limit_scale"]
    idx = [model.joints[model.getJointId(j)].idx_q for j in names]
    vel = np.asarray(model.velocityLimit)[idx] * scale
    acc = np.concatenate([np.asarray(timing["limits"][g]["acceleration"]) for g in groups]) * scale
    lo = np.concatenate([np.asarray(timing["limits"][g]["position_lower"]) for g in groups])
    hi = np.concatenate([np.asarray(timing["limits"][g]["position_upper"]) for g in groups])
    ulo, uhi = np.asarray(model.lowerPositionLimit)[idx], np.asarray(model.upperPositionLimit)[idx]
    tol = 1e-6
    checks = [
        ("a position outside the URDF's limits", np.any(q < ulo - 1e-9) or np.any(q > uhi + 1e-9)),
        ("a position inside the plan's margin", np.any(q < lo - 1e-9) or np.any(q > hi + 1e-9)),
        ("a stated velocity above the URDF's limit x scale", np.any(np.abs(qd) > vel * (1 + tol))),
        ("a stated acceleration above the limit x scale", np.any(np.abs(qdd) > acc * (1 + tol))),
        (
            "a velocity (finite differences) above the limit x scale",
            np.any(np.abs(np.diff(q, axis=0)) / dt > vel * (1 + 1e-4)),
        ),
        (
            "an acceleration (finite differences) above the limit x scale",
            len(q) > 2 and np.any(np.abs(np.diff(q, 2, axis=0)) / dt**2 > acc * (1 + 1e-3)),
        ),
    ]
    out += [f"{mc['file']}: {what}" for what, bad in checks if bad]
    per_seg = []
    segs = doc["segments"]
    col = {g: [names.index(j) for j in spec["joint_names"]] for g, spec in groups.items()}
    for si, seg in enumerate(segs):
        t0 = seg["times"][0]
        t1 = segs[si + 1]["times"][0] if si + 1 < len(segs) else np.inf
        m = (t >= t0 - 1e-7) & (t < t1 - 1e-7)
        g = seg.get("group", doc.get("planning_group"))
        Qs = q[m][:, col[g]]
        per_seg.append({"t": t[m], "q": Qs})
        W = np.asarray(seg["q"], float)
        if not m.any() or np.abs(Qs[0] - W[0]).max() > 1e-6 or np.abs(Qs - W[-1]).max(axis=1).min() > 1e-6:
            out.append(f"segment {si} ({seg['label']}): the timed rows do not begin and end at its waypoints")
    return per_seg, out


def _tool_pose(model, data, q_base, cols, tool, T_root):
    def f(q):
        qf = q_base.copy()
        qf[cols] = q
        pin.framesForwardKinematics(model, data, qf)
        return T_root @ data.oMf[tool].homogeneous

    return f


def _pose_gap(A, B):
    dp = float(np.linalg.norm(A[:3, 3] - B[:3, 3]))
    ang = float(np.arccos(np.clip((np.trace(A[:3, :3].T @ B[:3, :3]) - 1) / 2, -1, 1)))
    return dp, ang


REST_GAP = (5e-4, float(np.radians(0.1)))  # m, rad: an object at rest or pushed, between motions
GRASP_GAP = (0.005, float(np.radians(1.0)))  # where the grasp closes or opens (the push's end tolerance)


def _object_continuity(doc, segs, tool_pose, rest=REST_GAP, grasp=GRASP_GAP):
    """The object where each motion assumes it is: at its start pose first, then where the last
    motion left it (at rest or pushed: within ``rest``; where the grasp closes or opens, the held
    pose against the resting one: within ``grasp``, the tolerance of the push's end)."""
    obj = doc["object"]
    T_g = np.asarray(obj["T_tool_object"])
    x, y, th = obj["start_pose_table"]
    T_prev = np.asarray(obj["T_world_table"]) @ np.array(
        [[np.cos(th), -np.sin(th), 0, x], [np.sin(th), np.cos(th), 0, y], [0, 0, 1, 0], [0, 0, 0, 1]]
    )
    held_prev = False
    out = []
    for si, seg in enumerate(segs):
        held = seg["object"] == "held"
        if held:
            first, last = (tool_pose(np.asarray(seg["q"][k], float)) @ T_g for k in (0, -1))
        else:
            T = np.asarray(seg["T_world_object"], float)
            first, last = T[0], T[-1]
        tol = grasp if held != held_prev else rest
        dp, ang = _pose_gap(T_prev, first)
        if dp > tol[0] or ang > tol[1]:
            out.append(
                f"segment {si} ({seg['label']}) has the object {dp * 1000:.1f} mm / "
                f"{np.degrees(ang):.2f} deg from where the motion before left it"
            )
        T_prev, held_prev = last, held
    return out


def _half_turn(parts):
    """A half turn about the y axis through the centre of the object's parts (the middle of their
    boxes' corners), which maps a box onto itself."""
    pts = []
    for p in parts:
        d = np.asarray(p["dims"], float)
        half = d / 2 if p["type"] == "box" else np.array([d[0], d[0], d[1] / 2])
        c = np.array([[x, y, z, 1.0] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * np.append(
            half, 1.0
        )
        pts.append((np.asarray(p["T_object_part"], float) @ c.T).T[:, :3])
    pts = np.concatenate(pts)
    c = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    H = np.diag([-1.0, 1.0, -1.0, 1.0])
    H[:3, 3] = c - H[:3, :3] @ c
    return H


def _goal_problems(doc, segs, tool_pose, gap=GRASP_GAP):
    """Schema 7: where the last segment leaves the object against the scene file's goal (the
    slot's pose, or that pose turned over about the y axis through the object's centre where the
    slot's `turned_over` is not false; or `task.pose`), and against the plan's own
    `T_world_object_goal`."""
    sc = yaml.safe_load(Path(doc["scene_file"]).read_text())
    task = sc.get("task") or {}
    if task.get("goal", "shelf_slot") == "shelf_slot":
        shelf = sc["bookshelf"]
        T = _T(shelf["pose"]) @ _T(shelf["slot"]["pose"])
        turned = shelf["slot"].get("turned_over", True) is not False
        goals = [T] + ([T @ _half_turn(doc["object"]["parts"])] if turned else [])
    else:
        goals = [_T(task["pose"])]
    last = segs[-1]
    if last["object"] == "held":
        final = tool_pose(np.asarray(last["q"][-1], float)) @ np.asarray(doc["object"]["T_tool_object"])
    else:
        final = np.asarray(last["T_world_object"][-1], float)
    out = []
    if not any(_pose_gap(final, G)[0] <= gap[0] and _pose_gap(final, G)[1] <= gap[1] for G in goals):
        dp, ang = min((_pose_gap(final, G) for G in goals), key=lambda d: d[0] + d[1])
        out.append(f"the plan leaves the object {dp * 1000:.1f} mm / {np.degrees(ang):.2f} deg from the goal")
    stated = doc["object"].get("T_world_object_goal")
    if stated is not None:
        dp, ang = _pose_gap(final, np.asarray(stated, float))
        if dp > gap[0] or ang > gap[1]:
            out.append(
                f"the plan's T_world_object_goal is {dp * 1000:.1f} mm / {np.degrees(ang):.2f} deg from "
                "where its last segment leaves the object"
            )
    return out


def _grasp_problems(doc, tol=1e-6):
    """Schema 10: the plan's `T_tool_object` is the member of the grasp set its `object.grasp`
    states, from the scene file's `object.grasp` T_0: T_z(depth_m) T_0 H T_x(-offset_m), H the half
    turn about the y axis through the object's centre where `turned_over` (the identity else)."""
    g = doc["object"].get("grasp")
    if not g:
        return []
    sc = yaml.safe_load(Path(doc["scene_file"]).read_text())
    T0 = _T(sc["object"]["grasp"])
    Tx, Tz = np.eye(4), np.eye(4)
    Tx[0, 3], Tz[2, 3] = -float(g["offset_m"]), float(g["depth_m"])
    H = _half_turn(doc["object"]["parts"]) if g["turned_over"] else np.eye(4)
    T = Tz @ T0 @ H @ Tx
    err = np.abs(T - np.asarray(doc["object"]["T_tool_object"], float)).max()
    if err > tol:
        return [
            f"the plan's T_tool_object is not the grasp its object.grasp states (offset "
            f"{g['offset_m']} m, turned over {g['turned_over']}, depth {g['depth_m']} m): off by {err:.2e}"
        ]
    return []


def _match(a, b, c):
    def m(name, pat):
        return name == pat or (pat == "object" and name.startswith("object."))

    return (any(m(a, p) for p in c["a"]) and m(b, c["b"])) or (any(m(b, p) for p in c["a"]) and m(a, c["b"]))


def _interp(T, w):
    i = min(int(np.floor(w)), len(T) - 2)
    s = w - i
    A, B = T[i], T[i + 1]
    out = (1 - s) * A + s * B  # planar motions between close samples: re-orthonormalize
    U, _, Vt = np.linalg.svd(out[:3, :3])
    out[:3, :3] = U @ Vt
    return out


def main(argv=None) -> int:
    import sys

    files = sys.argv[1:] if argv is None else argv
    bad = 0
    for f in files:
        problems = replay(f)
        status = json.loads(Path(f).read_text()).get("status")
        # a plan that claims no success has no whole motion to replay: say what "ok" covers
        note = "" if status == "success" else f" (status {status}: it claims no motion: nothing to replay)"
        print(f"{f}: {'ok' + note if not problems else f'{len(problems)} problem(s)'}")
        for p in problems:
            print(f"  {p}")
        bad += bool(problems)
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
