"""A bare pusher in physics: the object of a scene on its table, pushed by fingers (vertical
cylinders) that a planar carriage moves along a path. The simulator's validation against
quasi-static pushing theory (tests/test_sim.py), and the place to try a push without an arm.

The carriage has three joints (x, y, yaw, in the table frame), driven kinematically like the
robot; its fingers sit at ``fingers`` (carriage frame, m) with radius ``radius``, their bottoms
``clearance`` above the table. Poses are (x, y, theta) in the table frame.
"""

from __future__ import annotations

import numpy as np

from .mjcf import HULL, ROBOT, WORLD, _friction, _table_edges, header, object_body, soft, static_box
from .params import PhysicsParams, load_physics


class PusherSim:
    def __init__(
        self,
        scene,
        fingers,
        radius: float = 0.006,
        clearance: float = 0.004,
        object_pose=None,
        params: PhysicsParams | None = None,
        mu_table: float | None = None,
        support_grid: tuple[int, int] | None = None,
    ):
        import dataclasses

        import mujoco

        self.mj = mujoco
        params = params or load_physics()
        if support_grid is not None:
            params = dataclasses.replace(params, support_grid=support_grid)
        self.params = params
        self.scene = scene
        obj = scene.obj
        mu_t = mu_table if mu_table is not None else (params.table_friction or obj.mu_table)
        mu_h = params.hand_friction or obj.mu_finger
        T_tab = scene.table.T_world_table
        pose = obj.start if object_pose is None else np.asarray(object_pose, float)
        height = max(
            p.T_object_part[2, 3] + 0.5 * (p.dims[2] if p.kind == "box" else p.dims[1]) for p in obj.parts
        )
        length = max(0.02, height - clearance)
        geoms = [
            f'        <geom name="finger_{k}" type="cylinder" size="{radius:.6g} {length / 2:.6g}"'
            f' pos="{f[0]:.9g} {f[1]:.9g} {clearance + length / 2:.9g}" contype="{ROBOT}"'
            f' conaffinity="{WORLD | HULL}" {_friction(mu_h)} {soft(params)} rgba="0.3 0.3 0.35 1"/>'
            for k, f in enumerate(np.atleast_2d(fingers))
        ]
        table = scene.table.box()
        from .mjcf import _pose_attrs

        xml = f"""{header("pusher", params)}
  <worldbody>
{static_box("table", table.T_world_box, table.size, mu_t, "0.8 0.7 0.55 1")}
{_table_edges(scene, mu_t)}
    <body name="carriage" {_pose_attrs(T_tab)} gravcomp="1">
      <joint name="cx" type="slide" axis="1 0 0"/>
      <joint name="cy" type="slide" axis="0 1 0"/>
      <joint name="cth" type="hinge" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
{chr(10).join(geoms)}
    </body>
{object_body(obj, params, scene.T_world_object(pose), mu_h, mu_t)}
  </worldbody>
  <contact><exclude body1="table" body2="object"/></contact>
</mujoco>
"""
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        self.qadr = np.array([self.model.joint(n).qposadr[0] for n in ("cx", "cy", "cth")])
        self.vadr = np.array([self.model.joint(n).dofadr[0] for n in ("cx", "cy", "cth")])
        self.obj = self.model.body("object").id
        self.R_tw = T_tab[:3, :3]
        self.T_tw = np.linalg.inv(T_tab)

    def object_pose(self) -> np.ndarray:
        """The object's planar pose (x, y, theta), table frame."""
        T = np.eye(4)
        T[:3, :3] = self.data.xmat[self.obj].reshape(3, 3)
        T[:3, 3] = self.data.xpos[self.obj]
        L = self.T_tw @ T
        return np.array([L[0, 3], L[1, 3], np.arctan2(L[1, 0], L[0, 0])])

    def run(self, path: np.ndarray, times: np.ndarray, settle: float = 0.2, every: int = 10):
        """Drive the carriage along ``path`` (M, 3) table-frame poses at ``times`` (M,) s (linear
        between them); the object's pose (K, 3) and the time (K,) every ``every`` steps."""
        dt = self.params.timestep
        path, times = np.asarray(path, float), np.asarray(times, float)
        self._set(path[0], np.zeros(3))
        self.mj.mj_forward(self.model, self.data)
        for _ in range(int(settle / dt)):
            self._set(path[0], np.zeros(3))
            self.mj.mj_step(self.model, self.data)
        out, ts = [], []
        n = int(np.ceil((times[-1] - times[0]) / dt))
        for k in range(n + 1):
            t = times[0] + k * dt
            j = int(np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2))
            h = times[j + 1] - times[j]
            s = min(1.0, (t - times[j]) / h)
            self._set((1 - s) * path[j] + s * path[j + 1], (path[j + 1] - path[j]) / h)
            self.mj.mj_step(self.model, self.data)
            if k % every == 0:
                out.append(self.object_pose())
                ts.append(t)
        return np.array(out), np.array(ts)

    def _set(self, pose, vel) -> None:
        self.data.qpos[self.qadr] = pose
        self.data.qvel[self.vadr] = vel
