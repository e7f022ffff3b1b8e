"""`pregrasp view PLAN.json`: a plan in the browser (viser, on localhost).

The scene's boxes, the robot's URDF collision primitives at the plan's configurations, the object
at its pose (resting, pushed or held), the push path on the table, and the push cost field u_R*
as coloured points on the table (book plans); a timeline slider runs over every segment of the
whole motion, and a label names the segment at that time.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from ..planners.files import plan_scene, read_plan
from ..planners.segments import sample


def _wxyz(R: np.ndarray) -> tuple:
    q = Rotation.from_matrix(R).as_quat()
    return (q[3], q[0], q[1], q[2])


class PlanTimeline:
    """The whole motion of a plan file as one function of time: every moving group's joint values
    and the object's pose."""

    def __init__(self, doc: dict):
        self.segs = doc["segments"]
        self.T_g = np.asarray(doc["object"]["T_tool_object"], float)
        self.times = [np.asarray(s["times"], float) for s in self.segs]
        self.q = [np.asarray(s["q"], float) for s in self.segs]
        self.t0, self.t1 = float(self.times[0][0]), float(self.times[-1][-1])
        planning = doc.get("planning_group", "")
        self.group = [s.get("group", planning) for s in self.segs]
        # each group's configuration when segment i starts: its start, then where it was left
        now = {g: np.asarray(v["start"], float) for g, v in (doc.get("groups") or {}).items()}
        for g, q in zip(self.group, self.q, strict=True):
            now.setdefault(g, q[0])
        self.before = []
        for g, q in zip(self.group, self.q, strict=True):
            self.before.append(dict(now))
            now[g] = q[-1]

    def at(self, t: float):
        """(segment index, {group: joint values}, T_world_object or None when held) at time t."""
        i = next((k for k, ts in enumerate(self.times) if t <= ts[-1]), len(self.segs) - 1)
        ts = self.times[i]
        qs = {**self.before[i], self.group[i]: sample(ts, self.q[i], t)[0]}
        seg = self.segs[i]
        if seg["object"] == "held":
            return i, qs, None
        T = np.asarray(seg["T_world_object"], float)
        return i, qs, T[0] if len(T) == 1 else T[int(np.argmin(np.abs(ts - t)))]  # the nearest waypoint's


def serve(plan_path: str | Path, host: str = "127.0.0.1", port: int = 8080, block: bool = True):
    """Serve the plan's view; with ``block`` until interrupted, else return the server."""
    import viser

    from ..robot.hand import finger_poses

    plan_path = Path(plan_path)
    doc = read_plan(plan_path)  # a successful plan: only it has a whole motion to show
    scene = plan_scene(doc)
    chain = scene.chain()
    timeline = PlanTimeline(doc)
    # the arm groups that move; a hand's fingers (plan schema 8) are placed on their arm's tool
    chains = {g: scene.for_arm(g).chain() for g in dict.fromkeys(timeline.group) if g in scene.robot.groups}
    hand = next((g for g, v in (doc.get("groups") or {}).items() if "hand_of" in v), None)
    hand_arm = None if hand is None else doc["groups"][hand]["hand_of"]
    field = _cost_field_points(scene)  # before the server listens: a page never sees a half-built scene
    server = viser.ViserServer(host=host, port=port, verbose=False)
    sc = server.scene
    sc.set_up_direction("+z")
    for b in scene.static_shapes():
        color = (205, 180, 140) if b.name == "table" else (150, 120, 95)
        T = b.pose
        _primitive(sc, f"/scene/{b.name}", b.shape, color, wxyz=_wxyz(T[:3, :3]), position=T[:3, 3])
    # the robot: one node per collision primitive, placed by forward kinematics; links no group of
    # the plan moves (the torso, an arm that stays stowed) once, where they stay
    robot = scene.robot
    mover = {
        c.frame_names[f]: g
        for g, c in chains.items()
        for f in range(len(c.frame_names))
        if c.frame_moved_by[f].any()
    }
    static = robot.link_poses(scene.q_other, scene.T_world_robot)
    for k, g in enumerate(robot.geometry):
        if g.link in mover:
            continue
        T = static[g.link] @ g.T_link_geom
        _primitive(sc, f"/robot/static/{g.link}_{k}", g.shape, wxyz=_wxyz(T[:3, :3]), position=T[:3, 3])
    nodes = [
        (
            _primitive(sc, f"/robot/{g.link}_{k}", g.shape),
            mover[g.link],
            chains[mover[g.link]].frame_index(g.link),
            g.T_link_geom,
        )
        for k, g in enumerate(robot.geometry)
        if g.link in mover
    ]
    node_links = [g.link for g in robot.geometry if g.link in mover]
    obj_nodes = [
        (_primitive(sc, f"/object/{p.name}", p.shape, (190, 50, 40)), p.T_object_part)
        for p in scene.obj.parts
    ]
    T_tab = scene.table.T_world_table
    push = doc.get("push_path")
    if push and len(push.get("poses", [])) > 1:
        P = np.asarray(push["poses"], float)
        pts = np.column_stack([P[:, :2], np.full(len(P), 0.002)]) @ T_tab[:3, :3].T + T_tab[:3, 3]
        segs = np.stack([pts[:-1], pts[1:]], 1)
        sc.add_line_segments("/push_path", segs, colors=(255, 140, 0), thickness=0.006)
    if field is not None:
        sc.add_point_cloud("/cost_field", points=field[0], colors=field[1], point_size=0.008)
    label = server.gui.add_markdown("")
    slider = server.gui.add_slider(
        "time (s)", min=timeline.t0, max=timeline.t1, step=0.05, initial_value=timeline.t0
    )

    def show(t: float) -> None:
        i, qs, T_obj = timeline.at(t)
        F = {g: c.link_poses(qs[g])[0] for g, c in chains.items()}
        fingers = {}
        if hand is not None and hand_arm in F:  # the fingers where the hand's joints have them
            tool = F[hand_arm][chains[hand_arm].tool_frame]
            fingers = {lk: tool @ T for lk, T in finger_poses(robot, hand_arm, qs[hand]).items()}
        for (h, g, f, T_lg), link in zip(nodes, node_links, strict=True):
            T = (fingers[link] if link in fingers else F[g][f]) @ T_lg
            h.position, h.wxyz = T[:3, 3], _wxyz(T[:3, :3])
        if T_obj is None:
            T_obj = F[doc.get("planning_group", scene.arm)][chain.tool_frame] @ timeline.T_g
        for h, T_op in obj_nodes:
            T = T_obj @ T_op
            h.position, h.wxyz = T[:3, 3], _wxyz(T[:3, :3])
        label.content = (
            f"**{timeline.segs[i]['label']}** (segment {i + 1} of {len(timeline.segs)}), t = {t:.2f} s"
        )

    slider.on_update(lambda _: show(float(slider.value)))
    show(timeline.t0)
    if block:
        print(f"viewing {plan_path} at http://{host}:{server.get_port()} (Ctrl-C to stop)", flush=True)
        try:
            server.sleep_forever()
        finally:
            server.stop()
    return server


def _primitive(sc, name: str, shape, color=(140, 150, 175), **pose):
    """A collision shape (:class:`pregrasp.shapes.Shape`) as a viser node (a mesh as itself)."""
    d = shape.dims
    if shape.kind == "box":
        return sc.add_box(name, color=color, dimensions=tuple(d), **pose)
    if shape.kind == "cylinder":
        return sc.add_cylinder(name, radius=float(d[0]), height=float(d[1]), color=color, **pose)
    if shape.kind == "mesh":
        return sc.add_mesh_simple(name, shape.mesh.vertices, shape.mesh.faces, color=color, **pose)
    if shape.kind == "capsule":
        import trimesh

        m = trimesh.creation.capsule(height=float(d[1]), radius=float(d[0]))
        return sc.add_mesh_simple(name, m.vertices, m.faces, color=color, **pose)
    return sc.add_icosphere(name, radius=float(d[0]), color=color, **pose)


def _cost_field_points(scene):
    """u_R* (the push distance from the book's start) as points on the table, blue (near) to yellow
    (far): (points (P, 3), colours (P, 3) uint8), or None (no push field for this object)."""
    if scene.obj.kind != "book":
        return None
    from ..push.planner import PushPlanner

    field, status, _ = PushPlanner(scene).cost_field()
    if status != "success":
        return None
    L = field.lattice
    d = np.min(field.dist, axis=2)  # (nx, ny): the cheapest heading per cell
    ok = np.isfinite(d)
    if not ok.any():
        return None
    ix, iy = np.nonzero(ok)
    res = L.options.resolution
    xy = np.column_stack([L.x0 + ix * res, L.y0 + iy * res])
    T = scene.table.T_world_table
    pts = np.column_stack([xy, np.full(len(xy), 0.001)]) @ T[:3, :3].T + T[:3, 3]
    v = d[ok] / max(float(d[ok].max()), 1e-9)
    colors = (np.column_stack([v, 0.3 + 0.5 * v, 1.0 - v]) * 255).astype(np.uint8)
    return pts.astype(np.float32), colors
