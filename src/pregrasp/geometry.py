"""Rigid transforms. Conventions, used everywhere in the package:

- Homogeneous transforms are (4, 4) arrays; ``T_a_b`` maps points in frame b to frame a.
- Roll-pitch-yaw ``rpy = (r, p, y)`` means ``R = Rz(y) @ Ry(p) @ Rx(r)`` (the URDF convention).
- Quaternions are ``(w, x, y, z)`` (scalar first), only at file boundaries.
- A planar pose on a table is ``(x, y, theta)`` in the table frame (z up, theta about z).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation


def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_to_matrix(rpy) -> np.ndarray:
    r, p, y = rpy
    return rot_z(y) @ rot_y(p) @ rot_x(r)


def matrix_to_rpy(R: np.ndarray) -> np.ndarray:
    """Inverse of :func:`rpy_to_matrix` (pitch in [-pi/2, pi/2])."""
    pitch = np.arcsin(np.clip(-R[2, 0], -1.0, 1.0))
    if abs(np.cos(pitch)) < 1e-9:  # gimbal lock: put everything in yaw
        return np.array([0.0, pitch, np.arctan2(-R[0, 1], R[1, 1])])
    return np.array([np.arctan2(R[2, 1], R[2, 2]), pitch, np.arctan2(R[1, 0], R[0, 0])])


def make_transform(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = rpy_to_matrix(rpy)
    T[:3, 3] = xyz
    return T


def inverse(T: np.ndarray) -> np.ndarray:
    """Inverse of a rigid transform (or a batch (..., 4, 4))."""
    R = T[..., :3, :3]
    t = T[..., :3, 3]
    Ti = np.zeros_like(T)
    Rt = np.swapaxes(R, -1, -2)
    Ti[..., :3, :3] = Rt
    Ti[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, t)
    Ti[..., 3, 3] = 1.0
    return Ti


def planar_to_transform(x: float, y: float, theta: float, z: float = 0.0) -> np.ndarray:
    """Table-frame pose of an object lying on the table: translation (x, y, z), yaw theta."""
    T = np.eye(4)
    T[:3, :3] = rot_z(theta)
    T[:3, 3] = (x, y, z)
    return T


def transform_to_planar(T: np.ndarray) -> np.ndarray:
    """(x, y, theta) of a table-frame pose: its translation in the plane and its yaw."""
    return np.array([T[0, 3], T[1, 3], np.arctan2(T[1, 0], T[0, 0])])


def rotation_log(R: np.ndarray) -> np.ndarray:
    """Axis-angle vector w with exp([w]x) = R (angle in [0, pi]). Below 2 pi / 3 from the
    antisymmetric part, (R - R^T) / 2 = sin(angle) [axis]x, with the angle atan2(sin, cos) (well
    conditioned there, and ~25x faster than scipy for one matrix: the straight tool lines take one
    each); from there to pi, scipy's rotation vector, which goes through the quaternion and stays
    accurate near pi (where the antisymmetric part vanishes)."""
    R = np.asarray(R, float)
    c = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    if c > -0.5:
        v = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
        s = float(np.sqrt(v @ v))
        return v * (np.arctan2(s, c) / s) if s > 1e-300 else v
    return Rotation.from_matrix(R).as_rotvec()


def wrap_angle(a):
    """Wrap angles to [-pi, pi)."""
    return (np.asarray(a) + np.pi) % (2.0 * np.pi) - np.pi
