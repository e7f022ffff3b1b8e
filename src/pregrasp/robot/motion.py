"""How far the robot's bodies can move for a joint-space step: check points for motions.

For a straight joint-space step dq, a point p moved by the chain moves at most
``sum_j |dq_j| L_j``, where L_j bounds p's distance from joint j's axis. The bound here holds for
every configuration (triangle inequality along the chain): the distance from joint j's frame
origin (on its axis) to a sphere's frame origin is at most the sum of the fixed joint offsets
between them, plus the sphere's offset and radius. Every point of the chain's collision geometry
(and of an attached object) lies in its spheres, so the bound holds for the geometry too.

``checkpoints`` subdivides a trajectory so that no point moves more than ``resolution`` between
consecutive check points: the motion resolution of every validity check in the package.
"""

from __future__ import annotations

import numpy as np

from ..constants import MOTION_RESOLUTION
from .model import ArmChain


def frame_motion_bounds(chain: ArmChain, frame: int, reach: float) -> np.ndarray:
    """L (D,) for the points within ``reach`` of frame ``frame``'s origin (e.g. a held object)."""
    trans = np.linalg.norm(chain.frame_origin[:, :3, 3], axis=1)
    L = np.zeros(chain.dof)
    # walk up from the frame; at each group joint's frame the distance so far bounds the point's
    # distance from that joint's axis (which passes through that frame's origin)
    acc, a = reach, frame
    while a >= 0:
        d = chain.frame_joint[a]
        if d >= 0:
            L[d] = max(L[d], acc)
        acc += trans[a]
        a = int(chain.frame_parent[a])
    return L


def point_motion_bounds(chain: ArmChain) -> np.ndarray:
    """L (D,): m of motion per rad of joint d, for any point of any sphere of ``chain`` (kept in the
    chain's memo, re-derived for a copy with other spheres or frames)."""
    key = (chain.sphere_local, chain.sphere_radius, chain.frame_origin)
    hit = chain.memo.get("point_motion_bounds")
    if hit is None or any(a is not b for a, b in zip(hit[0], key, strict=True)):
        hit = chain.memo["point_motion_bounds"] = (key, _point_motion_bounds(chain))
    return hit[1].copy()


def _point_motion_bounds(chain: ArmChain) -> np.ndarray:
    L = np.zeros(chain.dof)
    for s in range(len(chain.sphere_names)):
        reach = np.linalg.norm(chain.sphere_local[s]) + chain.sphere_radius[s]
        L = np.maximum(L, frame_motion_bounds(chain, int(chain.sphere_frame[s]), reach))
    # prismatic joints move every downstream point by exactly |dq|
    L[chain.joint_type == 2] = np.maximum(L[chain.joint_type == 2], 1.0)
    return L


def checkpoints(
    xi: np.ndarray,
    L: np.ndarray,
    resolution: float = MOTION_RESOLUTION,
    extra: np.ndarray | None = None,
    thin: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """Configurations (M, D) along the piecewise-linear trajectory ``xi`` (N, D), every waypoint
    included, with no point moving more than ``resolution`` between consecutive ones; and their
    fractional waypoint indices (M,). ``extra`` (N-1,) bounds the motion of other moving things
    per segment (an object pushed along).

    ``thin``: for waypoints denser than the resolution (a timed motion's fixed-rate samples), only
    those that keep consecutive check points ``resolution`` apart along the trajectory are
    included (the first and the last always): a waypoint left out is no farther from a check
    point, along the trajectory, than consecutive check points are from each other. Their indices
    stay the waypoints' own."""
    xi = np.asarray(xi, float)
    if len(xi) == 1:
        return xi.copy(), np.zeros(1)
    motion = np.abs(np.diff(xi, axis=0)) @ L  # (N-1,) bound on any point's motion per segment
    if extra is not None:
        motion = np.maximum(motion, extra)
    keep = _thinned(motion, resolution) if thin else np.arange(len(xi))
    if len(keep) < len(xi):  # the steps between kept waypoints (the other things: along their way)
        motion = np.abs(np.diff(xi[keep], axis=0)) @ L
        if extra is not None:
            motion = np.maximum(motion, np.diff(np.concatenate([[0.0], np.cumsum(extra)])[keep]))
    n = np.maximum(1, np.ceil(motion / resolution - 1e-12).astype(int))
    qs, ws = [], []
    for i, k in enumerate(n):
        a, b = keep[i], keep[i + 1]
        s = np.arange(k) / k
        qs.append((1 - s)[:, None] * xi[a] + s[:, None] * xi[b])
        ws.append(a + s * (b - a))
    qs.append(xi[-1:])
    ws.append([len(xi) - 1.0])
    return np.concatenate(qs), np.concatenate(ws)


def _thinned(motion: np.ndarray, resolution: float) -> np.ndarray:
    """The waypoint indices :func:`checkpoints` keeps when thinning: from the first, each waypoint
    after which the motion since the last kept one would exceed ``resolution``, and the last."""
    cum = np.concatenate([[0.0], np.cumsum(motion)])
    keep, last, N = [0], 0.0, len(cum)
    for k in range(1, N - 1):
        if cum[k + 1] - last > resolution:
            keep.append(k)
            last = cum[k]
    keep.append(N - 1)
    return np.array(keep)
