"""Start costs (12): a cost on the trajectory's first configuration, lifted into joint space.

``value_and_gradient(state) -> (value, grad (D,), hess (D, D) or None)`` for a
:class:`~pregrasp.chomp.constraints.WaypointState`. The optional Hessian (Gauss-Newton is enough)
lets the optimizer take a Newton step on the start cost (see the optimizer's metric), which keeps
it stable for stiff start costs (large weights alpha). The optimizer adds the gradient
to the start waypoint's; (11b) then removes its component along the constraint normals.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numba import njit

from ..geometry import inverse
from .constraints import held_object_pose_and_jacobian

# field(x, y, theta) -> (value, (d/dx, d/dy, d/dtheta)) or (value, gradient, 3 x 3 Hessian),
# all in the table frame
PlanarField = Callable[[float, float, float], tuple[float, np.ndarray]]


def project_to_table(T_table_object: np.ndarray) -> np.ndarray:
    """The workspace projection of (12): the object pose onto the table plane, (x, y, theta),
    theta the yaw of the object's x axis projected onto the plane."""
    return np.array(
        [T_table_object[0, 3], T_table_object[1, 3], np.arctan2(T_table_object[1, 0], T_table_object[0, 0])]
    )


def planar_object_pose(
    chain, q: np.ndarray, T_tool_object: np.ndarray, T_world_table: np.ndarray
) -> np.ndarray:
    """(x, y, theta) in the table frame of an object held with T_g = T_tool_object at q (12)."""
    T, _ = held_object_pose_and_jacobian(chain, chain.link_poses(q)[0], T_tool_object, inverse(T_world_table))
    return project_to_table(T)


@njit(cache=True)
def planar_jacobian_kernel(T, J, Jp):
    """Jacobian (3, D) of the projection (x, y, theta) of (12), from the object's pose T and
    Jacobian J (6, D) in the table frame: theta = atan2(r10, r00) and d(col0)/dq = omega x col0
    (exact also off the table plane)."""
    ax, ay, az = T[0, 0], T[1, 0], T[2, 0]
    inv = 1.0 / max(ax * ax + ay * ay, 1e-12)
    for d in range(J.shape[1]):
        wx, wy, wz = J[3, d], J[4, d], J[5, d]
        dax = wy * az - wz * ay
        day = wz * ax - wx * az
        Jp[0, d] = J[0, d]
        Jp[1, d] = J[1, d]
        Jp[2, d] = (ax * day - ay * dax) * inv


@dataclass(frozen=True)
class PlanarFieldStartCost:
    """u_R*(q) = u_R*(proj(FK(q) T_g)) (12) for a cost given over the object's planar pose."""

    field: PlanarField
    T_world_table: np.ndarray
    T_tool_object: np.ndarray

    @cached_property
    def T_table_world(self) -> np.ndarray:
        return inverse(self.T_world_table)

    def planar_pose(self, chain, q) -> np.ndarray:
        """(x, y, theta) of the held object's projection at configuration q."""
        return planar_object_pose(chain, q, self.T_tool_object, self.T_world_table)

    def value_and_gradient(self, state):
        T, J = state.held_object(self.T_tool_object, self.T_table_world)
        x, y, th = project_to_table(T)
        out = self.field(x, y, th)
        Jp = np.empty((3, J.shape[1]))
        planar_jacobian_kernel(T, J, Jp)
        grad = Jp.T @ np.asarray(out[1], np.float64)
        hess = Jp.T @ np.asarray(out[2]) @ Jp if len(out) > 2 and out[2] is not None else None
        return float(out[0]), grad, hess


@dataclass(frozen=True)
class JointStartCost:
    """A start cost given directly over joint space, fn(q) -> (value, grad (D,)[, hess (D, D)])
    (the drill's torque and distance costs)."""

    fn: Callable

    def value_and_gradient(self, state):
        out = self.fn(state.q)
        return float(out[0]), np.asarray(out[1], float), (out[2] if len(out) > 2 else None)
