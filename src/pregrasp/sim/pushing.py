"""Pushing in physics, open loop and closed loop, with a bare two-finger pusher.

The pusher's two fingers sit at the hand's contact spread (+-h along the face, the lattice's
``contact_halfwidth``), on a carriage that moves in the table plane and lifts (x, y, theta, z).
It pushes a face at push speed; where the pushed side changes it backs off, lifts over the object,
moves to the new face and comes down and in (the pushing arm's retreat, transfer and engage).

- Open loop: the carriage follows the planned path's contact poses, wherever the object really is.
- Closed loop: a cost-to-go field to the target (one Dijkstra from the target node on the reversed
  lattice graph) is a feedback policy: from the *observed* pose, the primitive of the nearest
  lattice node that minimizes its cost plus the cost-to-go of where it ends, executed from the
  observed pose (the primitive's twist applied to it); near the target, one connector (a constant
  twist inside the side's motion cone) to exactly the target.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csgraph

from ..push.contact import face_frames
from ..push.lattice import se2_exp, se2_log
from .mjcf import (
    HULL,
    ROBOT,
    WORLD,
    _friction,
    _pose_attrs,
    _table_edges,
    header,
    object_body,
    soft,
    static_box,
)
from .params import PhysicsParams, load_physics

SPEED = 0.03  # m/s: pushes and engages
BACK, LIFT = 0.03, 0.06  # m: how far the fingers back off a face and rise to change sides
GAP = 0.0005  # m: the fingers' distance from the face at a contact pose (they press once moving)


def cost_to_go(lattice, target) -> tuple[np.ndarray, int]:
    """Every lattice node's push distance to the target's nearest node (m; inf: no push gets
    there), by one search from the target on the reversed graph."""
    t, _ = lattice.nearest_node(target)
    G = lattice.graph()
    d = csgraph.dijkstra(G.T.tocsr(), directed=True, indices=int(t))
    return d[: lattice.n_nodes], int(t)


class Pusher:
    """The scene's object on its table with the two-finger carriage (module docstring)."""

    def __init__(
        self,
        scene,
        halfwidth: float,
        radius: float = 0.006,
        object_pose=None,
        params: PhysicsParams | None = None,
        mu_table: float | None = None,
        support_grid=None,
        hand_offset: float = 0.0,
    ):
        import dataclasses

        import mujoco

        self.mj = mujoco
        params = params or load_physics()
        if support_grid is not None:
            params = dataclasses.replace(params, support_grid=support_grid)
        self.params, self.scene, self.r = params, scene, radius
        obj = scene.obj
        mu_t = mu_table if mu_table is not None else (params.table_friction or obj.mu_table)
        mu_h = params.hand_friction or obj.mu_finger
        T_tab = scene.table.T_world_table
        pose = obj.start if object_pose is None else np.asarray(object_pose, float)
        height = max(p.T_object_part[2, 3] + 0.5 * p.dims[2] for p in obj.parts if p.kind == "box")
        length = max(0.02, height - 0.004)
        fingers = [
            f'        <geom name="finger_{k}" type="cylinder" size="{radius:.6g} {length / 2:.6g}"'
            f' pos="0 {y:.9g} {0.004 + length / 2:.9g}" contype="{ROBOT}" conaffinity="{WORLD | HULL}"'
            f' {_friction(mu_h)} {soft(params)} rgba="0.3 0.3 0.35 1"/>'
            for k, y in enumerate((halfwidth + hand_offset, -halfwidth + hand_offset))
        ]
        table = scene.table.box()
        xml = f"""{header("pusher", params)}
  <worldbody>
{static_box("table", table.T_world_box, table.size, mu_t, "0.8 0.7 0.55 1")}
{_table_edges(scene, mu_t)}
    <body name="carriage" {_pose_attrs(T_tab)} gravcomp="1">
      <joint name="cx" type="slide" axis="1 0 0"/>
      <joint name="cy" type="slide" axis="0 1 0"/>
      <joint name="cth" type="hinge" axis="0 0 1"/>
      <joint name="cz" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
{chr(10).join(fingers)}
    </body>
{object_body(obj, params, scene.T_world_object(pose), mu_h, mu_t)}
  </worldbody>
  <contact><exclude body1="table" body2="object"/></contact>
</mujoco>
"""
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        self.qadr = np.array([self.model.joint(n).qposadr[0] for n in ("cx", "cy", "cth", "cz")])
        self.vadr = np.array([self.model.joint(n).dofadr[0] for n in ("cx", "cy", "cth", "cz")])
        self.obj = self.model.body("object").id
        self.T_tw = np.linalg.inv(T_tab)
        self.c = np.zeros(4)  # the carriage's pose (x, y, theta, z)
        self.side = None  # the face the fingers are on, None: off the object
        self.t = 0.0
        self._set(self.c, np.zeros(4))
        mujoco.mj_forward(self.model, self.data)

    # -- the carriage ------------------------------------------------------------------------------
    def _set(self, c, v) -> None:
        self.data.qpos[self.qadr] = c
        self.data.qvel[self.vadr] = v

    def object_pose(self) -> np.ndarray:
        T = np.eye(4)
        T[:3, :3] = self.data.xmat[self.obj].reshape(3, 3)
        T[:3, 3] = self.data.xpos[self.obj]
        L = self.T_tw @ T
        return np.array([L[0, 3], L[1, 3], np.arctan2(L[1, 0], L[0, 0])])

    def move(self, waypoints: np.ndarray, speed: float = SPEED) -> None:
        """The carriage through ``waypoints`` (M, 4), each leg at ``speed`` (m/s; 1 rad counts
        as 0.1 m), then the object left to settle for 0.1 s."""
        dt = self.params.timestep
        pts = np.vstack([self.c, np.atleast_2d(waypoints)])
        for a, b in zip(pts[:-1], pts[1:], strict=True):
            delta = b - a
            delta[2] = (delta[2] + np.pi) % (2 * np.pi) - np.pi
            dist = np.hypot(np.hypot(delta[0], delta[1]), np.hypot(0.1 * delta[2], delta[3]))
            n = max(1, int(np.ceil(dist / speed / dt)))
            v = delta / (n * dt)
            for k in range(1, n + 1):
                self._set(a + delta * k / n, v)
                self.mj.mj_step(self.model, self.data)
            self.c = a + delta
        for _ in range(int(0.1 / dt)):
            self._set(self.c, np.zeros(4))
            self.mj.mj_step(self.model, self.data)

    def contact(self, poses, side: int) -> np.ndarray:
        """Carriage poses (M, 4) with the fingers GAP behind face ``side`` of the object at ``poses``."""
        F = face_frames(
            self.scene.obj.footprint, np.atleast_2d(poses), np.full(len(np.atleast_2d(poses)), side)
        )
        x = F[:, :2, 3] - (self.r + GAP) * F[:, :2, 0]
        th = np.arctan2(F[:, 1, 0], F[:, 0, 0])
        return np.column_stack([x, th, np.zeros(len(th))])

    def engage(self, pose, side: int) -> None:
        """Onto face ``side`` of the object at ``pose`` (its observed or planned pose): back off and
        lift from the current face, over, down behind the new one, and in."""
        c = self.contact(pose, side)[0]
        x_face = np.array([np.cos(c[2]), np.sin(c[2])])
        pre = c.copy()
        pre[:2] -= BACK * x_face
        up = pre.copy()
        up[3] = LIFT
        if self.side is not None:
            back = self.c.copy()
            back[:2] -= BACK * np.array([np.cos(back[2]), np.sin(back[2])])
            lifted = back.copy()
            lifted[3] = LIFT
            self.move([back, lifted, up, pre, c], speed=3 * SPEED)
        else:
            self.c = up
            self._set(self.c, np.zeros(4))
            self.move([pre, c], speed=3 * SPEED)
        self.side = side

    def push(self, poses, side: int) -> None:
        """Push face ``side`` along the object poses ``poses`` (M, 3) (its contact poses)."""
        if self.side != side:
            self.engage(poses[0], side)
        self.move(self.contact(poses, side)[1:])


def open_loop(pusher: Pusher, path) -> np.ndarray:
    """The planned push path executed as planned: its runs of one side, each engaged at the
    planned pose. The object's final pose."""
    P, S = path.poses, path.sides
    cuts = [0, *[int(i) for i in path.switches], len(P)]
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        if b - a >= 1:
            pusher.push(P[max(a - 1, 0) : b], int(S[a]))
    return pusher.object_pose()


TOLERANCE = (0.01, float(np.radians(5.0)))  # m, rad: closed loop stops this close to the target


def closed_loop(pusher: Pusher, lattice, target, tol=TOLERANCE, max_steps: int = 60, log=None):
    """The push executed from the observed pose (module docstring): the object's final pose.
    ``log``: a list that gets one line per step (what was observed and done)."""
    dist, t_node = cost_to_go(lattice, target)
    G = lattice.graph()
    target = np.asarray(target, float)
    model = lattice.model
    for _ in range(max_steps):
        p = pusher.object_pose()
        err = _rel(p, target)
        if np.hypot(err[0], err[1]) <= tol[0] and abs(err[2]) <= tol[1]:
            break
        u = _policy_node(lattice, dist, p)
        if log is not None:
            log.append(f"observed {np.round(p, 3).tolist()}, node cost-to-go {dist[u]:.3f} m")
        if u == t_node or dist[u] < 0.03:  # near: one connector to exactly the target
            twist = se2_log(*err)
            side = next((s for s in range(4) if model.twist_feasible(s, twist)), None)
            if side is None:  # turn first: the part of an arc primitive that cancels the heading error
                arc = _heading_fix(lattice, p, target)
                if arc is None:
                    if log is not None:
                        log.append(f"no side pushes the connector {np.round(twist, 3).tolist()}")
                    break
                prim, f = arc
                pusher.push(_compose(p, se2_exp(prim.twist * f, np.linspace(0, 1, 12))), prim.side)
                continue
            pusher.push(_compose(p, se2_exp(twist, np.linspace(0, 1, 20))), side)
            continue
        node = lattice.node_pose(u)
        if abs((node[2] - p[2] + np.pi) % (2 * np.pi) - np.pi) > np.radians(3.0):
            # between lattice headings: first turn onto the node's heading (part of an arc)
            arc = _heading_fix(lattice, p, node)
            if arc is not None:
                prim, f = arc
                pusher.push(_compose(p, se2_exp(prim.twist * f, np.linspace(0, 1, 12))), prim.side)
                continue
        row = slice(G.indptr[u], G.indptr[u + 1])
        vs, cs = G.indices[row], G.data[row]
        if not len(vs):
            break
        best = int(np.argmin(cs + dist[vs]))
        if not np.isfinite(cs[best] + dist[vs[best]]):
            break
        e = lattice.edge_index(u, int(vs[best]))
        prim = lattice.primitives[int(lattice.edge_prim[e])]
        steps = max(4, int(np.ceil(prim.length / 0.005)))
        pusher.push(_compose(p, se2_exp(prim.twist, np.linspace(0, 1, steps + 1))), prim.side)
    return pusher.object_pose()


def _heading_fix(lattice, p, target):
    """(primitive, fraction) of the arc primitive whose part turning the object by its heading
    error leaves it nearest the target, or None."""
    err = _rel(p, target)[2]
    best, arg = np.inf, None
    for prim in lattice.primitives:
        w = prim.twist[2]
        if prim.k != lattice.primitives[0].k or abs(w) < 1e-9:
            continue  # one heading's primitives: the twists are in the object's frame, the same for all
        f = err / w
        if not 0.05 <= f <= 1.0:
            continue
        end = _compose(p, se2_exp(prim.twist * f, np.array([1.0])))[0]
        gap = np.hypot(*(end[:2] - np.asarray(target)[:2]))
        if gap < best:
            best, arg = gap, (prim, f)
    return arg


def _policy_node(lattice, dist: np.ndarray, p) -> int:
    """The lattice node the policy acts from at the observed pose p: of the nodes around it (the
    cell and its 8 neighbours, the two nearest headings), the one with the least cost-to-go plus
    its distance from p (a heading step counted as 5 cm), so that a pose between nodes is not
    judged by one unreachable neighbour."""
    res, dth = lattice.options.resolution, 2 * np.pi / lattice.K
    fx, fy, fk = (p[0] - lattice.x0) / res, (p[1] - lattice.y0) / res, p[2] / dth
    best, arg = np.inf, lattice.nearest_node(p)[0]
    for ix in range(int(np.floor(fx)) - 1, int(np.ceil(fx)) + 2):
        for iy in range(int(np.floor(fy)) - 1, int(np.ceil(fy)) + 2):
            if not (0 <= ix < lattice.nx and 0 <= iy < lattice.ny):
                continue
            for k in (int(np.floor(fk)), int(np.ceil(fk))):
                n = int(lattice.node(ix, iy, k))
                gap = res * np.hypot(ix - fx, iy - fy) + 0.05 * abs(k - fk)
                if dist[n] + gap < best:
                    best, arg = dist[n] + gap, n
    return arg


def _rel(a, b) -> np.ndarray:
    """b in a's frame: (dx, dy, dtheta)."""
    c, s = np.cos(a[2]), np.sin(a[2])
    d = np.asarray(b[:2]) - a[:2]
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], (b[2] - a[2] + np.pi) % (2 * np.pi) - np.pi])


def _compose(p, rel: np.ndarray) -> np.ndarray:
    """Poses rel (M, 3) given in p's frame, in the table frame."""
    c, s = np.cos(p[2]), np.sin(p[2])
    return np.column_stack(
        [p[0] + c * rel[:, 0] - s * rel[:, 1], p[1] + s * rel[:, 0] + c * rel[:, 1], p[2] + rel[:, 2]]
    )


def pose_error(a, b) -> tuple[float, float]:
    """(m, rad) between two planar poses."""
    return float(np.hypot(a[0] - b[0], a[1] - b[1])), float(abs((a[2] - b[2] + np.pi) % (2 * np.pi) - np.pi))
