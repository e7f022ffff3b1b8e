"""The reconfiguration cost field u_R*(x, y, theta) and push paths (paper Sec. III eq. (4), Sec. V).

One single-source Dijkstra from the start pose over the push lattice gives u_R* at every lattice
pose (the minimum over pushed sides, see lattice.py). Continuous evaluation is trilinear
interpolation over (x, y, theta), theta periodic, with the interpolant's own gradient; the paper's
numerical-difference gradient is available as :meth:`CostField.numerical_gradient`.

Unreachable poses (u_R* = inf) get a finite extension so that an optimizer always has a gradient
leading back: u_ext(p) = u_R*(n(p)) + kappa * dist(p, n(p)), where n(p) is the nearest reachable
lattice pose in the metric sqrt(dx^2 + dy^2 + (rho dtheta)^2), rho = 0.1 m/rad, and kappa = 50
(cost units per metre: fifty times the push cost's own rate, so an optimizer is held firmly inside
the reachable set, against the obstacle terms that favour grasps far over the table's edge).
Points off the grid continue the same growth.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import ndimage
from scipy.sparse import csgraph

from ..interp import trilerp
from .lattice import PushLattice, se2_exp

EXTENSION_SLOPE = 50.0  # kappa
THETA_SCALE = 0.1  # rho, m per rad


@njit(cache=True)
def field_kernel(x, y, th, x0, y0, res, dth, grid, slope, out_grad):
    """Trilinear interpolation of grid (nx, ny, K) at (x, y, th), theta periodic; returns the
    value and writes d/dx, d/dy, d/dtheta. Outside the x-y extent, clamp and add slope * distance."""
    nx, ny, K = grid.shape
    u = (x - x0) / res
    v = (y - y0) / res
    ex = 0.0
    ey = 0.0
    if u < 0.0:
        ex = u * res
        u = 0.0
    elif u > nx - 1:
        ex = (u - (nx - 1)) * res
        u = nx - 1.0
    if v < 0.0:
        ey = v * res
        v = 0.0
    elif v > ny - 1:
        ey = (v - (ny - 1)) * res
        v = ny - 1.0
    w = th / dth
    w = w - np.floor(w / K) * K
    i0 = min(int(u), nx - 2)
    j0 = min(int(v), ny - 2)
    k0 = int(w) % K
    k1 = (k0 + 1) % K
    fx = u - i0
    fy = v - j0
    fz = w - np.floor(w)
    val, dvx, dvy, dvz = trilerp(grid, i0, i0 + 1, j0, j0 + 1, k0, k1, fx, fy, fz)
    gx = dvx / res
    gy = dvy / res
    gz = dvz / dth
    if ex != 0.0:
        gx = 0.0
    if ey != 0.0:
        gy = 0.0
    e = np.sqrt(ex * ex + ey * ey)
    if e > 0.0:
        val += slope * e
        gx += slope * ex / e
        gy += slope * ey / e
    out_grad[0] = gx
    out_grad[1] = gy
    out_grad[2] = gz
    return val


@dataclass(frozen=True)
class PushPath:
    """A push path: object poses (table frame), the side pushed on each step, hand poses (world)."""

    poses: np.ndarray  # (M, 3) table-frame (x, y, theta), from the start to the target
    sides: np.ndarray  # (M,) side pushed to reach pose i (sides[0] = sides[1])
    edges: np.ndarray  # (E,) lattice edge of every segment
    segment: np.ndarray  # (M,) index of the segment (edge) pose i belongs to (-1 for the start)
    switches: np.ndarray  # indices of poses where the pushed side changes
    hand_poses: np.ndarray  # (M, 4, 4) T_world_tool at the contact for that pose's side
    cost: float  # m travelled

    def to_dict(self) -> dict:
        return {
            "poses": self.poses.tolist(),
            "sides": self.sides.tolist(),
            "switches": self.switches.tolist(),
            "hand_poses": self.hand_poses.tolist(),
            "length_m": float(self.cost),
        }


class CostField:
    """u_R* from one start over a push lattice, with continuous evaluation and paths."""

    def __init__(self, lattice: PushLattice, start_node: int, dist: np.ndarray, pred: np.ndarray):
        self.lattice = lattice
        self.start_node = int(start_node)
        self.dist = dist.reshape(lattice.nx, lattice.ny, lattice.K)
        self.pred = pred
        self.reachable_any = bool(np.isfinite(dist).sum() > 1)
        self.grid = self._extend(self.dist)

    @classmethod
    def from_start(cls, lattice: PushLattice, start_node: int) -> CostField:
        d, pred = csgraph.dijkstra(
            lattice.graph(), directed=True, indices=start_node, return_predecessors=True
        )
        return cls(lattice, start_node, d, pred)

    def _extend(self, D: np.ndarray) -> np.ndarray:
        finite = np.isfinite(D)
        if finite.all() or not finite.any():
            return np.where(finite, D, 0.0)
        L = self.lattice
        res = L.options.resolution
        dth = 2 * np.pi / L.K
        tiled = np.concatenate([~finite, ~finite, ~finite], axis=2)  # theta is periodic
        dd, idx = ndimage.distance_transform_edt(
            tiled, sampling=(res, res, THETA_SCALE * dth), return_indices=True
        )
        K = L.K
        mid = slice(K, 2 * K)
        ii, jj, kk = idx[0][:, :, mid], idx[1][:, :, mid], idx[2][:, :, mid] % K
        return np.where(finite, D, D[ii, jj, kk] + EXTENSION_SLOPE * dd[:, :, mid])

    def restricted(self, mask: np.ndarray) -> CostField:
        """The same field with only the lattice poses in ``mask`` (nx, ny, K) counted as reachable:
        elsewhere the finite extension takes over and leads back to the masked set."""
        d = np.where(mask, self.dist, np.inf).reshape(-1)
        return CostField(self.lattice, self.start_node, d, self.pred)

    # -- evaluation -----------------------------------------------------------------------------
    def __call__(self, x: float, y: float, theta: float) -> tuple[float, np.ndarray]:
        """u_R*(x, y, theta) (extended) and its gradient (d/dx, d/dy, d/dtheta), table frame."""
        L = self.lattice
        g = np.empty(3)
        v = field_kernel(
            float(x),
            float(y),
            float(theta),
            L.x0,
            L.y0,
            L.options.resolution,
            2 * np.pi / L.K,
            self.grid,
            EXTENSION_SLOPE,
            g,
        )
        return v, g

    def with_curvature(self, x: float, y: float, theta: float):
        """(value, gradient, Hessian) where the Hessian is a trust-region curvature, |g| / one
        cell per axis: a Newton step on it moves the pose about one lattice cell along the
        gradient. The field is piecewise linear (no useful exact Hessian); this keeps an
        optimizer's start step proportionate to the lattice, whatever the weight on it."""
        v, g = self(x, y, theta)
        L = self.lattice
        step = np.array([L.options.resolution, L.options.resolution, 2 * np.pi / L.K])
        gxy = np.hypot(g[0], g[1])
        h = np.array([gxy / step[0], gxy / step[1], abs(g[2]) / step[2]]) + 1e-9
        return v, g, np.diag(h)

    def numerical_gradient(self, x: float, y: float, theta: float) -> np.ndarray:
        """The paper's gradient: central differences of the interpolated field, one cell apart."""
        L = self.lattice
        h = np.array([L.options.resolution, L.options.resolution, 2 * np.pi / L.K]) / 2
        p = np.array([x, y, theta], float)
        out = np.empty(3)
        for a in range(3):
            e = np.zeros(3)
            e[a] = h[a]
            out[a] = (self(*(p + e))[0] - self(*(p - e))[0]) / (2 * h[a])
        return out

    def is_reachable(self, pose) -> bool:
        n, on_grid = self.lattice.nearest_node(pose)
        return on_grid and bool(np.isfinite(self.dist.reshape(-1)[n]))

    def value_at_node(self, n: int) -> float:
        return float(self.dist.reshape(-1)[n])

    # -- paths ----------------------------------------------------------------------------------
    def path_to(self, pose, scene=None) -> PushPath | None:
        """The cheapest push path to the lattice pose nearest ``pose``; None if unreachable."""
        L = self.lattice
        target, on_grid = L.nearest_node(pose)
        if not on_grid or not np.isfinite(self.dist.reshape(-1)[target]):
            return None
        nodes = [target]
        while nodes[-1] != self.start_node:
            p = self.pred[nodes[-1]]
            if p < 0:
                return None
            nodes.append(int(p))
        nodes.reverse()
        return self._path_from_nodes(nodes, scene)

    def _path_from_nodes(self, nodes: list[int], scene) -> PushPath:
        L = self.lattice
        res = L.options.resolution
        poses = [L.node_pose(nodes[0])]
        sides, segment, edges = [-1], [-1], []
        for e_i, (u, v) in enumerate(zip(nodes[:-1], nodes[1:], strict=True)):
            e = L.edge_index(u, v)
            edges.append(e)
            pr = L.primitives[L.edge_prim[e]]
            start = L.node_pose(u)
            n_s = max(2, int(np.ceil(pr.length / res)) + 1)
            local = se2_exp(pr.twist, np.linspace(0, 1, n_s)[1:])
            c, s = np.cos(start[2]), np.sin(start[2])
            pts = np.column_stack(
                [
                    start[0] + c * local[:, 0] - s * local[:, 1],
                    start[1] + s * local[:, 0] + c * local[:, 1],
                    start[2] + local[:, 2],
                ]
            )
            pts[-1] = L.node_pose(v)  # snap the end onto the lattice pose
            pts[-1, 2] = start[2] + pr.dk * 2 * np.pi / L.K
            poses.extend(pts)
            sides.extend([pr.side] * len(pts))
            segment.extend([e_i] * len(pts))
        poses = np.array(poses)
        sides = np.array(sides)
        if len(sides) > 1:
            sides[0] = sides[1]
        switches = np.flatnonzero(np.diff(sides) != 0) + 1
        hand = hand_poses(L, poses, sides, scene) if scene is not None else np.zeros((len(poses), 4, 4))
        return PushPath(
            poses,
            sides,
            np.array(edges, np.int64),
            np.array(segment),
            switches,
            hand,
            float(sum(L.edge_cost[e] for e in edges)),
        )


def push_hand_frames(o, poses: np.ndarray, sides: np.ndarray, obj) -> np.ndarray:
    """T_table_tool of the pushing hand for object poses (M, 3) and sides (M,), given the
    lattice's :class:`~pregrasp.push.lattice.PushOptions` ``o``: the tool point
    ``hand_standoff`` outside the centre of the pushed face, ``obj_height + 2 cm`` above the table,
    its z axis along the push direction pitched down by ``push_pitch`` (so the fingertips reach the
    face's top edge), its y axis along the face (the fingers' spread)."""
    from .mechanics import SIDE_DIRECTIONS

    poses = np.atleast_2d(poses)
    sides = np.asarray(sides).reshape(-1)
    heights = [
        p.T_object_part[2, 3] + (p.dims[2] / 2 if p.kind == "box" else p.dims[1] / 2) for p in obj.parts
    ]
    z = max(heights) + 0.02
    d = SIDE_DIRECTIONS[sides]  # (M, 2) body push directions
    depth = 0.5 * np.where(sides % 2 == 0, obj.footprint[0], obj.footprint[1])
    c, sn = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    dw = np.stack([c * d[:, 0] - sn * d[:, 1], sn * d[:, 0] + c * d[:, 1]], 1)
    p = poses[:, :2] - dw * (depth + o.hand_standoff)[:, None]
    cp, sp = np.cos(o.push_pitch), np.sin(o.push_pitch)
    zt = np.column_stack([cp * dw, np.full(len(dw), -sp)])
    xt = np.column_stack([sp * dw, np.full(len(dw), cp)])
    yt = np.cross(zt, xt)
    T = np.zeros((len(poses), 4, 4))
    T[:, :3, 0], T[:, :3, 1], T[:, :3, 2] = xt, yt, zt
    T[:, :2, 3] = p
    T[:, 2, 3] = z
    T[:, 3, 3] = 1.0
    return T


def hand_poses(lattice: PushLattice, poses: np.ndarray, sides: np.ndarray, scene) -> np.ndarray:
    """T_world_tool of the pushing hand (see :func:`push_hand_frames`), (M, 4, 4)."""
    return lattice.T_world_table @ push_hand_frames(lattice.options, poses, sides, scene.obj)
