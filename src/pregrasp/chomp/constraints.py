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

from ..cache import storable
from ..geometry import inverse, wrap_angle
from ..robot.held import held_object_pose_and_jacobian, planar_pose_and_jacobian
from ..robot.model import ArmChain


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


@storable
@dataclass(frozen=True)
class TableEdge:
    """One edge of the table top, in the table frame: the points p with n . p = offset, n the unit
    normal pointing into the top; ``lo``, ``hi`` bound the position along it, t . p, t = (-n_y,
    n_x). An object whose spine faces out over this edge has yaw ``theta`` (its -y face, the spine,
    pointing along -n)."""

    name: str
    normal: tuple[float, float]
    offset: float
    lo: float
    hi: float

    @property
    def theta(self) -> float:
        nx, ny = self.normal
        # object -y axis = (sin theta, -cos theta) = -n  ->  theta = atan2(-n_x, n_y)
        return float(np.arctan2(-nx, ny))

    @property
    def tangent(self) -> np.ndarray:
        return np.array([-self.normal[1], self.normal[0]])

    def pose_at(self, s: float, overhang: float, half_width: float) -> np.ndarray:
        """The planar pose (x, y, theta) of the object with its spine ``overhang`` beyond this edge
        at position s along it (half_width: the spine's distance from the object's origin)."""
        n = np.asarray(self.normal)
        c = (self.offset + half_width - overhang) * n + s * self.tangent
        return np.array([c[0], c[1], self.theta])


def table_edges(size) -> list[TableEdge]:
    """The four edges of a table top of size (Lx, Ly) centred at the table frame's origin."""
    Lx, Ly = float(size[0]), float(size[1])
    return [
        TableEdge("-y", (0.0, 1.0), -Ly / 2, -Lx / 2, Lx / 2),
        TableEdge("+x", (-1.0, 0.0), -Lx / 2, -Ly / 2, Ly / 2),
        TableEdge("+y", (0.0, -1.0), -Ly / 2, -Lx / 2, Lx / 2),
        TableEdge("-x", (1.0, 0.0), -Lx / 2, -Ly / 2, Ly / 2),
    ]


@dataclass(frozen=True)
class TableEdgeConstraint(TablePlaneConstraint):
    """The start set S of the book experiment (paper Sec. VI-A; docs/design.md §3): the held
    object flat on the table (14), its spine parallel to the table edge ``edge`` and ``overhang``
    beyond it. h = (z, -n_y, n_x) of (14), then

        n_e . p_spine - offset_e + overhang        (the spine's line on the overhang)
        sin(theta - theta_e)                       (the spine parallel to the edge)

    p_spine = (x, y) + half_width (sin theta, -cos theta): the spine's point on the object's y axis
    (the object's -y face). C is exact: rows of the object's planar Jacobian (x, y, theta) of (12)
    (exact off the plane too) through these expressions. What is left free: the slide along the
    edge, and the arm's null space. Units: m, rad."""

    edge: TableEdge = TableEdge("-y", (0.0, 1.0), -0.35, -0.3, 0.3)
    overhang: float = 0.08
    half_width: float = 0.105
    dim: int = 5

    def residual(self, planar) -> np.ndarray:
        """The edge rows of h at a planar pose (x, y, theta)."""
        x, y, th = planar
        n = self.edge.normal
        ps = np.array([x + self.half_width * np.sin(th), y - self.half_width * np.cos(th)])
        return np.array(
            [n[0] * ps[0] + n[1] * ps[1] - self.edge.offset + self.overhang, np.sin(th - self.edge.theta)]
        )

    def evaluate(self, state: WaypointState):
        T, J = state.held_object(self.T_tool_object, self.T_table_world)
        D = J.shape[1]
        h, C = np.empty(5), np.empty((5, D))
        table_plane_kernel(T, J, self.height, h[:3], C[:3])
        (x, y, th), Jp = state.held_planar(self.T_tool_object, self.T_table_world)
        n = self.edge.normal
        h[3:] = self.residual((x, y, th))
        w = self.half_width
        C[3] = n[0] * (Jp[0] + w * np.cos(th) * Jp[2]) + n[1] * (Jp[1] + w * np.sin(th) * Jp[2])
        C[4] = np.cos(th - self.edge.theta) * Jp[2]
        return h, C

    def slide(self, planar) -> float:
        """The object's position along the edge, t . (x, y)."""
        return float(self.edge.tangent @ np.asarray(planar[:2]))
