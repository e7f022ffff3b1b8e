"""Kinematics of a held object: its pose T_ref_object = T_ref_world FK(q) T_g (13) with the
geometric Jacobian of its frame, the projection of (12) onto the table plane and its Jacobian, and
the tool pose that holds an object at a given pose (the inverse of (13))."""

from __future__ import annotations

import numpy as np
from numba import njit

from ..geometry import inverse
from . import kinematics as K
from .model import ArmChain


def grasp_tool_pose(T_world_object: np.ndarray, T_tool_object: np.ndarray) -> np.ndarray:
    """T_world_tool of the hand holding an object at T_world_object with the grasp T_g =
    T_tool_object: T_world_object T_g^-1 (13 inverted)."""
    return np.asarray(T_world_object) @ inverse(T_tool_object)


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


def planar_object_pose(
    chain, q: np.ndarray, T_tool_object: np.ndarray, T_world_table: np.ndarray
) -> np.ndarray:
    """(x, y, theta) in the table frame of an object held with T_g = T_tool_object at q (12)."""
    T, _ = held_object_pose_and_jacobian(chain, chain.link_poses(q)[0], T_tool_object, inverse(T_world_table))
    return project_to_table(T)
