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

from ..geometry import inverse
from ..robot.held import planar_object_pose

# field(x, y, theta) -> (value, (d/dx, d/dy, d/dtheta)) or (value, gradient, 3 x 3 Hessian),
# all in the table frame
PlanarField = Callable[[float, float, float], tuple[float, np.ndarray]]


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
        (x, y, th), Jp = state.held_planar(self.T_tool_object, self.T_table_world)
        out = self.field(x, y, th)
        grad = Jp.T @ np.asarray(out[1], np.float64)
        hess = Jp.T @ np.asarray(out[2]) @ Jp if len(out) > 2 and out[2] is not None else None
        return float(out[0]), grad, hess


@dataclass(frozen=True)
class JointStartCost:
    """A start cost given directly over joint space, fn(q) -> (value, grad (D,)[, hess (D, D)])
    (the drill's torque and distance costs). With ``uses_frames``, fn(q, frames) also gets the
    waypoint's chain frames (1, F, 4, 4), already computed by the optimizer; ``psd`` declares the
    Hessian positive semi-definite (a Gauss-Newton one), so the optimizer need not clip it."""

    fn: Callable
    uses_frames: bool = False
    psd: bool = False

    def value_and_gradient(self, state):
        out = self.fn(state.q, state.frames[None]) if self.uses_frames else self.fn(state.q)
        return float(out[0]), np.asarray(out[1], float), (out[2] if len(out) > 2 else None)


@dataclass(frozen=True)
class EdgeSlideWall:
    """Keeps a start sliding along a table edge (:class:`TableEdgeConstraint`) within the edge's
    usable stretch [lo, hi]: weight * max(0, lo - s, s - hi)^2 of the slide s, with its gradient
    through the planar Jacobian and a Gauss-Newton Hessian (zero inside the stretch). Optionally
    added to another start cost (``base``)."""

    constraint: object  # TableEdgeConstraint
    lo: float
    hi: float
    weight: float = 1e4
    base: object | None = None

    @cached_property
    def T_table_world(self) -> np.ndarray:
        return inverse(self.constraint.T_world_table)

    def value_and_gradient(self, state):
        (x, y, th), Jp = state.held_planar(self.constraint.T_tool_object, self.T_table_world)
        t = self.constraint.edge.tangent
        s = float(t[0] * x + t[1] * y)
        e = max(0.0, self.lo - s, s - self.hi)
        sign = -1.0 if s < self.lo else 1.0
        js = t[0] * Jp[0] + t[1] * Jp[1]  # ds/dq
        v = self.weight * e * e
        g = 2.0 * self.weight * e * sign * js
        H = 2.0 * self.weight * np.outer(js, js) if e > 0 else np.zeros((len(js), len(js)))
        if self.base is None:
            return v, g, H
        bv, bg, bh = self.base.value_and_gradient(state)
        return bv + v, bg + g, H if bh is None else bh + H
