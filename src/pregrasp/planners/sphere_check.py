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
from numba import njit

from ..chomp.costs import grouped_min_self_kernel, pair_groups
from ..constants import MOTION_RESOLUTION
from ..robot.kinematics import fk_kernel, sphere_centers_kernel
from ..robot.model import ArmChain
from ..robot.motion import point_motion_bounds
from ..scene.collision import sphere_margin_kernel

COARSE = 0.05  # m of body-point motion between a motion's first check points


@dataclass
class PlaneRule:
    """Points fixed in the tool frame (``points`` (P, 3)) must stay at or above world z = ``z``."""

    points: np.ndarray
    z: float


@njit(cache=True)
def _margin(q, C, W, G, R, B) -> float:
    """The smallest margin of one configuration q (D,): sphere clearance to the world, self gap,
    the rule's height margin (see SphereChecker.clearance). C: the chain's kinematics and spheres,
    W: the world's shapes and ignore masks, G: self-collision pair groups, R: the plane rule,
    B: work buffers (frames (1, F, 4, 4), centres (1, S, 3), three (1,) outputs)."""
    T_root, parent, origin, joint, axis, jtype, s_frame, s_local, s_radius, tool = C
    members, mstart, bradius, body_ignore, ignore, kind, aR, at, ah = W
    pairs, start, bodies = G
    points, z0, has_rule = R
    frames, c, m, dmin, kmin = B
    Q = q.reshape(1, q.shape[0])
    fk_kernel(Q, T_root, parent, origin, joint, axis, jtype, frames)
    sphere_centers_kernel(frames, s_frame, s_local, c)
    sphere_margin_kernel(c, s_radius, members, mstart, bradius, body_ignore, ignore, kind, aR, at, ah, m)
    best = m[0]
    if pairs.shape[0]:
        grouped_min_self_kernel(c, s_radius, pairs, start, bodies, members, mstart, bradius, 0.0, dmin, kmin)
        best = min(best, dmin[0])
    if has_rule:
        T = frames[0, tool]
        for p in range(points.shape[0]):
            zp = T[2, 0] * points[p, 0] + T[2, 1] * points[p, 1] + T[2, 2] * points[p, 2] + T[2, 3]
            best = min(best, zp - z0)
    return best


@njit(cache=True)
def margins_kernel(Q, C, W, G, R, B, out):
    """_margin for every configuration of Q (M, D) into out (M,)."""
    for i in range(Q.shape[0]):
        out[i] = _margin(Q[i], C, W, G, R, B)


@njit(cache=True)
def path_valid_kernel(xi, bounds, resolution, coarse, C, W, G, R, B, count):
    """Whether the polyline xi (N, D) is valid (SphereChecker.path_valid): check points every
    ``coarse`` of body-point motion first (all of them, so a collision is found early), then each
    gap bisected depth-first until its ends' margins cover it or it is at most ``resolution``.
    count[0] is incremented by the states evaluated."""
    N, D = xi.shape
    seg = np.zeros(max(N - 1, 0))
    total = 0
    for i in range(N - 1):
        for d in range(D):
            seg[i] += abs(xi[i + 1, d] - xi[i, d]) * bounds[d]
        total += max(1, int(np.ceil(seg[i] / coarse)))
    total += 1
    ms = np.empty(total)  # margin of each coarse point
    si = np.empty(total, np.int64)  # its segment
    ts = np.empty(total)  # and its fraction there
    k = 0
    for i in range(N - 1):
        n = max(1, int(np.ceil(seg[i] / coarse)))
        for j in range(n):
            si[k] = i
            ts[k] = j / n
            k += 1
    si[k] = max(N - 2, 0)
    ts[k] = 1.0
    q = np.empty(D)
    for i in range(total):
        a = si[i]
        b = min(a + 1, N - 1)
        for d in range(D):
            q[d] = xi[a, d] + ts[i] * (xi[b, d] - xi[a, d])
        ms[i] = _margin(q, C, W, G, R, B)
        count[0] += 1
        if ms[i] < 0.0:
            return False
    # refinement: a stack of gaps (segment, t0, m0, t1, m1); a gap never spans two segments
    cap = 256
    st_seg = np.empty(cap, np.int64)
    st = np.empty((cap, 4))
    for i in range(total - 1):
        a = si[i]
        t1 = ts[i + 1] if si[i + 1] == a else 1.0
        top = 0
        st_seg[0] = a
        st[0, 0] = ts[i]
        st[0, 1] = ms[i]
        st[0, 2] = t1
        st[0, 3] = ms[i + 1]
        top = 1
        while top > 0:
            top -= 1
            g = (st[top, 2] - st[top, 0]) * seg[st_seg[top]]
            if g <= resolution or 0.5 * (st[top, 1] + st[top, 3]) >= g:
                continue
            sa = st_seg[top]
            ta, ma, tb, mb = st[top, 0], st[top, 1], st[top, 2], st[top, 3]
            tm = 0.5 * (ta + tb)
            for d in range(D):
                q[d] = xi[sa, d] + tm * (xi[sa + 1, d] - xi[sa, d])
            mm = _margin(q, C, W, G, R, B)
            count[0] += 1
            if mm < 0.0:
                return False
            if top + 2 > cap:
                return False  # unreachable for any sensible resolution: refuse rather than guess
            st_seg[top] = sa
            st[top, 0], st[top, 1], st[top, 2], st[top, 3] = tm, mm, tb, mb
            st_seg[top + 1] = sa
            st[top + 1, 0], st[top + 1, 1], st[top + 1, 2], st[top + 1, 3] = ta, ma, tm, mm
            top += 2
    return True


class SphereChecker:
    """States and motions of ``chain`` against ``world`` (see the module docstring)."""

    def __init__(
        self, chain: ArmChain, world, rule: PlaneRule | None = None, resolution: float = MOTION_RESOLUTION
    ):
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
        rule = self.rule
        self._args = (
            (
                *chain.fk_arrays,
                chain.sphere_frame,
                chain.sphere_local,
                chain.sphere_radius,
                int(chain.tool_frame),
            ),
            (g.members, g.mstart, g.radius, self._body_ignore, self._ignore)
            + (shapes._kind, shapes._aR, shapes._at, shapes._ah),
            (g.pairs, g.start, g.bodies),
            (
                np.zeros((0, 3)) if rule is None else np.ascontiguousarray(rule.points, float),
                0.0 if rule is None else float(rule.z),
                rule is not None,
            ),
            (  # work buffers: one checker is not to be shared between threads
                np.empty((1, len(chain.frame_names), 4, 4)),
                np.empty((1, S, 3)),
                np.empty(1),
                np.empty(1),
                np.empty(1, np.int64),
            ),
        )
        if shapes.voxels is not None:
            raise ValueError("the fast checker handles exact shapes only (boxes, balls, cylinders)")

    def clearance(self, Q: np.ndarray) -> np.ndarray:
        """The smallest margin per state (M,): sphere clearance, self-collision gap, or the rule's
        height margin, whichever is least (m; a state is valid when it is >= 0). Exact where it is
        below 0, a lower bound above."""
        Q = np.ascontiguousarray(np.atleast_2d(np.asarray(Q, float)))
        out = np.empty(len(Q))
        margins_kernel(Q, *self._args, out)
        self.states_checked += len(Q)
        return out

    def states_valid(self, Q: np.ndarray) -> np.ndarray:
        return self.clearance(Q) >= 0.0

    def motion_valid(self, q_a: np.ndarray, q_b: np.ndarray) -> bool:
        """Whether the straight joint-space motion from q_a to q_b is valid (see path_valid)."""
        return self.path_valid(np.stack([q_a, q_b]))

    def path_valid(self, path: np.ndarray) -> bool:
        """Whether the piecewise-linear motion through ``path`` (M, D) is valid: every check point
        valid, and between consecutive check points either no body point moves more than the
        resolution, or their margins certify the whole stretch (a state with margin m stays valid
        while no point moves more than m / 2: sphere-to-world clearances fall by at most the
        motion, self-collision gaps by at most twice it). Check points start every COARSE of
        motion and are halved only where the margins do not cover a gap: in free space a motion
        costs a few states, and near obstacles never fewer than the 1 cm rule would check."""
        xi = np.ascontiguousarray(np.atleast_2d(np.asarray(path, float)))
        count = np.zeros(1, np.int64)
        if len(xi) == 1:
            return bool(self.states_valid(xi)[0])
        ok = path_valid_kernel(xi, self.bounds, self.resolution, COARSE, *self._args, count)
        self.states_checked += int(count[0])
        return bool(ok)
