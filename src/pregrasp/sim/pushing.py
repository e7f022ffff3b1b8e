"""Pushing in physics, open loop and closed loop, with a bare two-finger pusher
(:func:`~pregrasp.sim.pusher.two_finger`, at the hand's contact spread).

- Open loop: the carriage follows the planned path's contact poses, wherever the object really is.
- Closed loop: a cost-to-go field to the target (one Dijkstra from the target node on the reversed
  lattice graph) is a feedback policy: at the *observed* pose, the best lattice node around it;
  first a part of an arc primitive turning the object onto that node's heading where it is more
  than 3 deg off; then the node's primitive that minimizes its cost plus the cost-to-go of where it
  ends, executed from the observed pose (the primitive's twist applied to it); near the target, one
  connector (a constant twist inside a side's motion cone) to exactly the target, or a partial arc
  first where no side can push the connector; where the book is beside the target (no side pushes
  it there, no arc turns it there), lattice steps from the node the book is at, and after six of
  them a back-off: the policy to a pose 4 cm before the target along one side's push direction
  (the one it reaches most cheaply), then that side's straight push.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csgraph

from ..push.lattice import se2_exp, se2_log
from .pusher import Pusher


def cost_to_go(lattice, target) -> tuple[np.ndarray, int]:
    """Every lattice node's push distance to the target's nearest node (m; inf: no push gets
    there), by one search from the target on the reversed graph."""
    t, _ = lattice.nearest_node(target)
    G = lattice.graph()
    d = csgraph.dijkstra(G.T.tocsr(), directed=True, indices=int(t))
    return d[: lattice.n_nodes], int(t)


def open_loop(pusher: Pusher, path) -> np.ndarray:
    """The planned push path executed as planned: its runs of one side, each engaged at the
    planned pose. The object's final pose."""
    P, S = path.poses, path.sides
    cuts = [0, *[int(i) for i in path.switches], len(P)]
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        if b - a >= 1:
            pusher.push(P[max(a - 1, 0) : b], int(S[a]))
    return pusher.object_pose()


TOLERANCE = (0.01, float(np.radians(5.0)))  # m, rad: closed loop stops this close to the target


APPROACH_TOLERANCE = (0.004, float(np.radians(2.0)))  # m, rad: how close a back-off pose is reached
MAX_BACKOFFS = 2
NEAR = 0.03  # m of cost-to-go: from here, one connector to exactly the target
MAX_LATTICE_STEPS = 6  # lattice steps taken near the target where no connector works
BACKOFF = 0.04  # m: how far before the target a straight push on one side starts


def closed_loop(
    pusher: Pusher, lattice, target, tol=TOLERANCE, max_steps: int = 60, log=None, backoffs: int = 0
):
    """The push executed from the observed pose (module docstring): the object's final pose.
    ``log``: a list that gets one line per step (what was observed and done)."""
    dist, t_node = cost_to_go(lattice, target)
    G = lattice.graph()
    target = np.asarray(target, float)
    model = lattice.model
    lattice_steps = 0
    for _ in range(max_steps):
        p = pusher.object_pose()
        err = _rel(p, target)
        if np.hypot(err[0], err[1]) <= tol[0] and abs(err[2]) <= tol[1]:
            break
        u = _policy_node(lattice, dist, p)
        if log is not None:
            log.append(f"observed {np.round(p, 3).tolist()}, node cost-to-go {dist[u]:.3f} m")
        if u == t_node or dist[u] < NEAR:  # near: one connector to exactly the target
            if _near_step(pusher, lattice, p, target, err):
                continue
            if lattice_steps < MAX_LATTICE_STEPS:
                # no side pushes the book onto the target from here (e.g. it lies beside it): a step
                # along the lattice instead (below), after which a connector may work -- from the
                # node the book is at (the policy's node may be a neighbour nearer the target)
                lattice_steps += 1
                n = lattice.nearest_node(p)[0]
                if G.indptr[n + 1] > G.indptr[n]:  # (a node at the lattice's edge may have none)
                    u = n
            elif backoffs < MAX_BACKOFFS:
                # still none: back off to a pose from which one side's straight push ends on it
                backoffs += 1
                approach, s_ = _approach(lattice, p, target)
                if log is not None:
                    log.append(f"backing off to {np.round(approach, 3).tolist()} for side {s_}")
                closed_loop(pusher, lattice, approach, tol=APPROACH_TOLERANCE, max_steps=20, log=log,
                            backoffs=MAX_BACKOFFS)  # fmt: skip
                q = pusher.object_pose()
                d = se2_log(*_rel(q, target))
                if model.twist_feasible(s_, d):
                    pusher.push(_compose(q, se2_exp(d, np.linspace(0, 1, 20))), s_)
                continue
            else:
                if log is not None:
                    log.append(f"no side pushes the connector {np.round(se2_log(*err), 3).tolist()}")
                break
        node = lattice.node_pose(u)
        if abs((node[2] - p[2] + np.pi) % (2 * np.pi) - np.pi) > np.radians(3.0):
            # between lattice headings: first turn onto the node's heading (part of an arc)
            arc = _heading_fix(lattice, p, node)
            if arc is not None:
                prim, f = arc
                pusher.push(_compose(p, se2_exp(prim.twist * f, np.linspace(0, 1, 12))), prim.side)
                continue
        row = slice(G.indptr[u], G.indptr[u + 1])
        vs, cs = G.indices[row], G.data[row]
        if not len(vs):
            break
        best = int(np.argmin(cs + dist[vs]))
        if not np.isfinite(cs[best] + dist[vs[best]]):
            break
        e = lattice.edge_index(u, int(vs[best]))
        prim = lattice.primitives[int(lattice.edge_prim[e])]
        steps = max(4, int(np.ceil(prim.length / 0.005)))
        pusher.push(_compose(p, se2_exp(prim.twist, np.linspace(0, 1, steps + 1))), prim.side)
    return pusher.object_pose()


def _near_step(pusher: Pusher, lattice, p, target, err) -> bool:
    """Near the target: the connector to exactly the target where a side can push it, else the part
    of an arc that cancels the heading error; whether it pushed."""
    twist = se2_log(*err)
    side = next((s for s in range(4) if lattice.model.twist_feasible(s, twist)), None)
    if side is not None:
        pusher.push(_compose(p, se2_exp(twist, np.linspace(0, 1, 20))), side)
        return True
    if abs(err[2]) > np.radians(1.0):
        arc = _heading_fix(lattice, p, target)
        if arc is not None:
            prim, f = arc
            pusher.push(_compose(p, se2_exp(prim.twist * f, np.linspace(0, 1, 12))), prim.side)
            return True
    return False


def _approach(lattice, p, target):
    """(pose, side): of the poses BACKOFF before the target along each side's push direction (a
    straight push on that side then ends on the target), the one the policy reaches most cheaply
    from p (its cost-to-go field read at p, plus the distance from p)."""
    from ..push.mechanics import SIDE_DIRECTIONS

    back = np.column_stack([-BACKOFF * SIDE_DIRECTIONS, np.zeros(len(SIDE_DIRECTIONS))])
    poses = _compose(np.asarray(target, float), back)  # side s's back-off pose, s = 0..3
    best, arg = np.inf, (poses[0], 0)  # every one off the lattice: side 0's
    for s_, a in enumerate(poses):
        if not lattice.nearest_node(a)[1]:
            continue
        dist, _ = cost_to_go(lattice, a)
        c = dist[_policy_node(lattice, dist, p)] + float(np.hypot(*(a[:2] - p[:2])))
        if c < best:
            best, arg = c, (a, s_)
    return arg


def _heading_fix(lattice, p, target):
    """(primitive, fraction) of the arc primitive whose part turning the object by its heading
    error leaves it nearest the target, or None."""
    err = _rel(p, target)[2]
    best, arg = np.inf, None
    for prim in lattice.primitives:
        w = prim.twist[2]
        if prim.k != lattice.primitives[0].k or abs(w) < 1e-9:
            continue  # one heading's primitives: the twists are in the object's frame, the same for all
        f = err / w
        if not 0.05 <= f <= 1.0:
            continue
        end = _compose(p, se2_exp(prim.twist * f, np.array([1.0])))[0]
        gap = np.hypot(*(end[:2] - np.asarray(target)[:2]))
        if gap < best:
            best, arg = gap, (prim, f)
    return arg


def _policy_node(lattice, dist: np.ndarray, p) -> int:
    """The lattice node the policy acts from at the observed pose p: of the nodes around it (the
    cell and its 8 neighbours, the two nearest headings), the one with the least cost-to-go plus
    its distance from p (a heading step counted as 5 cm), so that a pose between nodes is not
    judged by one unreachable neighbour."""
    res, dth = lattice.options.resolution, 2 * np.pi / lattice.K
    fx, fy, fk = (p[0] - lattice.x0) / res, (p[1] - lattice.y0) / res, p[2] / dth
    best, arg = np.inf, lattice.nearest_node(p)[0]
    for ix in range(int(np.floor(fx)) - 1, int(np.ceil(fx)) + 2):
        for iy in range(int(np.floor(fy)) - 1, int(np.ceil(fy)) + 2):
            if not (0 <= ix < lattice.nx and 0 <= iy < lattice.ny):
                continue
            for k in (int(np.floor(fk)), int(np.ceil(fk))):
                n = int(lattice.node(ix, iy, k))
                gap = res * np.hypot(ix - fx, iy - fy) + 0.05 * abs(k - fk)
                if dist[n] + gap < best:
                    best, arg = dist[n] + gap, n
    return arg


def _rel(a, b) -> np.ndarray:
    """b in a's frame: (dx, dy, dtheta)."""
    c, s = np.cos(a[2]), np.sin(a[2])
    d = np.asarray(b[:2]) - a[:2]
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1], (b[2] - a[2] + np.pi) % (2 * np.pi) - np.pi])


def _compose(p, rel: np.ndarray) -> np.ndarray:
    """Poses rel (M, 3) given in p's frame, in the table frame."""
    c, s = np.cos(p[2]), np.sin(p[2])
    return np.column_stack(
        [p[0] + c * rel[:, 0] - s * rel[:, 1], p[1] + s * rel[:, 0] + c * rel[:, 1], p[2] + rel[:, 2]]
    )


def pose_error(a, b) -> tuple[float, float]:
    """(m, rad) between two planar poses."""
    return float(np.hypot(a[0] - b[0], a[1] - b[1])), float(abs((a[2] - b[2] + np.pi) % (2 * np.pi) - np.pi))
