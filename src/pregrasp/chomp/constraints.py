"""Waypoint constraints h(q) = 0 for GSCHOMP (11a-c), and the table-plane start constraint.

A constraint acts on one waypoint: ``evaluate(state)`` returns h (m,) and its Jacobian C (m, D)
at that waypoint's configuration, given a :class:`WaypointState` (the configuration, its frames,
and a per-iteration cache shared with the start cost). The optimizer stacks them into the trajectory-wide
(h, C) of (11b)-(11c).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numba import njit

from ..geometry import inverse, wrap_angle
from ..robot import kinematics as K
from ..robot.model import ArmChain


def held_object_pose_and_jacobian(
    chain: ArmChain, frames: np.ndarray, T_tool_object: np.ndarray, T_ref_world: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Pose of a held object in a reference frame, T_ref_object = T_ref_world FK(q) T_g (13),
    and the geometric Jacobian (6, D) of the object frame's origin, rows (v; omega) in ref axes.

    ``frames`` are one configuration's chain frames, (F, 4, 4).
    """
    T = np.empty((4, 4))
    J = np.empty((6, chain.dof))
    K.attached_frame_kernel(
        frames,
        chain.tool_frame,
        chain.frame_moved_by[chain.tool_frame],
        chain.joint_frame,
        chain.joint_axis,
        chain.joint_type,
        T_tool_object,
        T_ref_world,
        T,
        J,
    )
    return T, J


class WaypointState:
    """One waypoint's configuration and chain frames, with a cache for quantities that several
    constraints and costs need in the same iteration (the held object's pose and Jacobian)."""

    def __init__(self, chain: ArmChain, q: np.ndarray, frames: np.ndarray):
        self.chain = chain
        self.q = q
        self.frames = frames
        self._cache: dict = {}

    def held_object(self, T_tool_object: np.ndarray, T_ref_world: np.ndarray):
        key = (id(T_tool_object), id(T_ref_world))  # both are kept alive by their owners
        if key not in self._cache:
            self._cache[key] = held_object_pose_and_jacobian(
                self.chain, self.frames, T_tool_object, T_ref_world
            )
        return self._cache[key]

    def held_planar(self, T_tool_object: np.ndarray, T_table_world: np.ndarray):
        """The held object's planar pose (x, y, theta) of (12) and its Jacobian (3, D)."""
        key = ("planar", id(T_tool_object), id(T_table_world))
        if key not in self._cache:
            self._cache[key] = planar_pose_and_jacobian(*self.held_object(T_tool_object, T_table_world))
        return self._cache[key]


@njit(cache=True)
def table_plane_kernel(T, J, height, h, C):
    """h = (z - height, -n_y, n_x) and its exact Jacobian C (3, D) from the object's pose T and
    Jacobian J (6, D) in the table frame; n = T[:3, 2], dn/dq = omega x n."""
    nx, ny, nz = T[0, 2], T[1, 2], T[2, 2]
    h[0] = T[2, 3] - height
    h[1] = -ny
    h[2] = nx
    for d in range(J.shape[1]):
        wx, wy, wz = J[3, d], J[4, d], J[5, d]
        C[0, d] = J[2, d]
        C[1, d] = -(wz * nx - wx * nz)
        C[2, d] = wy * nz - wz * ny


def project_to_table(T_table_object: np.ndarray) -> np.ndarray:
    """The workspace projection of (12): the object pose onto the table plane, (x, y, theta),
    theta the yaw of the object's x axis projected onto the plane."""
    return np.array(
        [T_table_object[0, 3], T_table_object[1, 3], np.arctan2(T_table_object[1, 0], T_table_object[0, 0])]
    )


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


def planar_pose_and_jacobian(T: np.ndarray, J: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(x, y, theta) of (12) and its Jacobian (3, D), from the object's table-frame pose T and its
    Jacobian J (6, D) (:func:`held_object_pose_and_jacobian`)."""
    Jp = np.empty((3, J.shape[1]))
    planar_jacobian_kernel(T, J, Jp)
    return project_to_table(T), Jp


@dataclass(frozen=True)
class TablePlaneConstraint:
    """(13)-(15): the grasped object lies flat on the table at the grasp waypoint.

    h = S T_t^-1 FK(q) T_g selects the object's height above the table plane and its rotations
    about the table's x and y axes. We write the rotations as (-n_y, n_x), n the object's z axis
    in the table frame: equal to (rot_x, rot_y) to first order and zero exactly when the object is
    flat (n_z > 0 is checked at validation). C is the exact derivative, which on the constraint
    equals rows (v_z, omega_x, omega_y) of the object Jacobian in table axes (15).
    Units: m, rad.
    """

    T_world_table: np.ndarray
    T_tool_object: np.ndarray
    waypoint: int = 0
    height: float = 0.0  # resting height of the object frame above the table plane
    dim: int = 3

    @cached_property
    def T_table_world(self) -> np.ndarray:
        return inverse(self.T_world_table)

    def evaluate(self, state: WaypointState):
        T, J = state.held_object(self.T_tool_object, self.T_table_world)
        h, C = np.empty(3), np.empty((3, J.shape[1]))
        table_plane_kernel(T, J, self.height, h, C)
        return h, C


@dataclass(frozen=True)
class TablePoseConstraint(TablePlaneConstraint):
    """The held object stays where it lies: flat on the table (as :class:`TablePlaneConstraint`)
    and at the planar pose ``planar`` = (x, y, theta) of (12). With it the start waypoint can only
    move in the arm's null space: the grasp posture is optimized, the object is not moved."""

    planar: tuple = (0.0, 0.0, 0.0)
    dim: int = 6

    def evaluate(self, state: WaypointState):
        T, J = state.held_object(self.T_tool_object, self.T_table_world)
        D = J.shape[1]
        h, C = np.empty(6), np.empty((6, D))
        table_plane_kernel(T, J, self.height, h[:3], C[:3])
        (x, y, th), C[3:] = state.held_planar(self.T_tool_object, self.T_table_world)
        h[3:] = x - self.planar[0], y - self.planar[1], wrap_angle(th - self.planar[2])
        return h, C
