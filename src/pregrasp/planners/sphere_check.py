"""A fast, conservative validity checker for states and motions, usable by any planner.

It judges in the optimizer's sphere model (spheres that contain the URDF's collision geometry and
the held object; the world's exact shapes): a state is valid when every sphere is clear of the
world (its exclusions and time windows honoured) and every self-collision pair is apart, and an
optional rule on points attached to the tool holds (a held object's lowest points above a plane).
A motion (a straight joint-space segment) is valid when every check point is, at the package's
motion resolution (no point moves more than 1 cm between check points). Conservative: valid here
implies clear of the exact geometry at the same configurations; the exact whole-robot checker
(:mod:`.validate`) stays the final judge of a plan.

Everything per call is batched: forward kinematics, sphere centres and the world's distances run
in numba kernels over all states at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..chomp.costs import min_self_gap, pair_groups
from ..robot.model import ArmChain
from ..robot.motion import checkpoints, point_motion_bounds
from ..scene.collision import sphere_margin_kernel


@dataclass
class PlaneRule:
    """Points fixed in the tool frame (``points`` (P, 3)) must stay at or above world z = ``z``."""

    points: np.ndarray
    z: float


class SphereChecker:
    """States and motions of ``chain`` against ``world`` (see the module docstring)."""

    def __init__(self, chain: ArmChain, world, rule: PlaneRule | None = None, resolution: float = 0.01):
        self.chain = chain
        self.world = world
        self.rule = rule
        self.resolution = resolution
        self.bounds = point_motion_bounds(chain)
        self.states_checked = 0
        g = pair_groups(chain)  # bodies: one per link frame
        self._bodies = (g.members, g.mstart, g.radius)
        shapes = getattr(world, "world", world)
        S, Kn = len(chain.sphere_names), len(shapes.shape_order)
        ignore = getattr(world, "ignore", None)
        self._ignore = np.zeros((S, Kn), bool) if ignore is None else np.ascontiguousarray(ignore)
        B = len(g.mstart) - 1
        self._body_ignore = np.array(
            [self._ignore[g.members[g.mstart[b] : g.mstart[b + 1]]].all(axis=0) for b in range(B)]
        ).reshape(B, Kn)
        self._shapes = shapes
        if shapes.voxels is not None:
            raise ValueError("the fast checker handles exact shapes only (boxes, balls, cylinders)")

    def clearance(self, Q: np.ndarray) -> np.ndarray:
        """The smallest margin per state (M,): sphere clearance, self-collision gap, or the rule's
        height margin, whichever is least (m; a state is valid when it is >= 0). Exact where it is
        below 0, a lower bound above."""
        Q = np.atleast_2d(np.asarray(Q, float))
        chain = self.chain
        frames = chain.link_poses(Q)
        c = chain.sphere_centers(Q, frames)
        W = self._shapes
        m = np.empty(len(Q))
        members, mstart, radius = self._bodies
        sphere_margin_kernel(
            c,
            chain.sphere_radius,
            members,
            mstart,
            radius,
            self._body_ignore,
            self._ignore,
            W._kind,
            W._aR,
            W._at,
            W._ah,
            m,
        )
        m = np.minimum(m, min_self_gap(chain, c, threshold=0.0)[0])
        if self.rule is not None:
            T = frames[:, chain.tool_frame]
            z = np.einsum("mj,pj->mp", T[:, 2, :3], self.rule.points) + T[:, 2, 3][:, None]
            m = np.minimum(m, z.min(axis=1) - self.rule.z)
        self.states_checked += len(Q)
        return m

    def states_valid(self, Q: np.ndarray) -> np.ndarray:
        return self.clearance(Q) >= 0.0

    def motion_valid(self, q_a: np.ndarray, q_b: np.ndarray) -> bool:
        """Whether the straight joint-space motion from q_a to q_b is valid at every check point."""
        qs, _ = checkpoints(np.stack([q_a, q_b]), self.bounds, self.resolution)
        return bool(self.states_valid(qs).all())

    def path_valid(self, path: np.ndarray) -> bool:
        qs, _ = checkpoints(np.asarray(path, float), self.bounds, self.resolution)
        return bool(self.states_valid(qs).all())
