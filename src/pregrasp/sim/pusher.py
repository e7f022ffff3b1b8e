"""A bare pusher in physics: the object of a scene on its table, pushed by fingers (vertical
cylinders, radius ``radius``, their bottoms 4 mm above the table) on a carriage that moves in the
table plane and lifts (x, y, theta, z; driven kinematically like the robot). The simulator's
validation against quasi-static pushing theory (tests/test_sim.py), and the open- and closed-loop
pushes of :mod:`.pushing`.

- :meth:`Pusher.run`: the carriage along a timed path of (x, y, theta) poses, on the table.
- :meth:`Pusher.push`: a face of the object pushed along its contact poses at SPEED; where the
  pushed side changes it backs off, lifts over the object, moves to the new face and comes down
  and in (the pushing arm's retreat, transfer and engage).

Poses are (x, y, theta) in the table frame; fingers (M, 2) in the carriage frame (x toward the
pushed face).
"""

from __future__ import annotations

import numpy as np

from ..constants import PUSH_SPEED
from ..geometry import transform_to_planar
from ..planners.segments import sample
from ..push.contact import face_frames
from .mjcf import (
    HULL,
    ROBOT,
    WORLD,
    body_pose,
    friction_attr,
    header,
    object_body,
    pose_attrs,
    soft,
    static_shape,
    table_edges_body,
)
from .params import PhysicsParams, load_physics

SPEED = PUSH_SPEED  # m/s: pushes and engages
BACK, LIFT = 0.03, 0.06  # m: how far the fingers back off a face and rise to change sides
GAP = 0.0005  # m: the fingers' distance from the face at a contact pose (they press once moving)


def two_finger(scene, halfwidth: float, hand_offset: float = 0.0, **kw) -> Pusher:
    """A pusher with the hand's two contacts, +-``halfwidth`` along the face (shifted by
    ``hand_offset``)."""
    return Pusher(scene, [[0.0, halfwidth + hand_offset], [0.0, -halfwidth + hand_offset]], **kw)


class Pusher:
    """The scene's object on its table and the carriage with its fingers (module docstring)."""

    def __init__(
        self,
        scene,
        fingers,
        radius: float = 0.006,
        object_pose=None,
        params: PhysicsParams | None = None,
        mu_table: float | None = None,
        support_grid=None,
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
            f' pos="{f[0]:.9g} {f[1]:.9g} {0.004 + length / 2:.9g}" contype="{ROBOT}"'
            f' conaffinity="{WORLD | HULL}" {friction_attr(mu_h)} {soft(params)} rgba="0.3 0.3 0.35 1"/>'
            for k, f in enumerate(np.atleast_2d(fingers))
        ]
        table = scene.table.box()
        xml = f"""{header("pusher", params)}
  <worldbody>
{static_shape("table", table, mu_t, "0.8 0.7 0.55 1")}
{table_edges_body(scene, mu_t)}
    <body name="carriage" {pose_attrs(T_tab)} gravcomp="1">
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
        self._set(self.c, np.zeros(4))
        mujoco.mj_forward(self.model, self.data)

    # -- the carriage ------------------------------------------------------------------------------
    def _set(self, c, v) -> None:
        self.data.qpos[self.qadr] = c
        self.data.qvel[self.vadr] = v

    def object_pose(self) -> np.ndarray:
        """The object's planar pose (x, y, theta), table frame."""
        return transform_to_planar(self.T_tw @ body_pose(self.data, self.obj))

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

    def run(self, path: np.ndarray, times: np.ndarray, settle: float = 0.2, every: int = 10):
        """Drive the carriage (on the table) along ``path`` (M, 3) table-frame poses at ``times``
        (M,) s, linearly between them, after ``settle`` s at the first; the object's pose (K, 3)
        and the time (K,) every ``every`` steps."""
        dt = self.params.timestep
        path = np.column_stack([np.asarray(path, float), np.zeros(len(path))])
        times = np.asarray(times, float)
        for _ in range(int(settle / dt)):
            self._set(path[0], np.zeros(4))
            self.mj.mj_step(self.model, self.data)
        out, ts = [], []
        n = int(np.ceil((times[-1] - times[0]) / dt))
        for k in range(n + 1):
            t = times[0] + k * dt
            self._set(*sample(times, path, t))
            self.mj.mj_step(self.model, self.data)
            if k % every == 0:
                out.append(self.object_pose())
                ts.append(t)
        self.c = path[-1]
        return np.array(out), np.array(ts)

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
