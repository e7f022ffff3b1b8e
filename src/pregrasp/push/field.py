"""The reconfiguration cost field u_R*(x, y, theta) and push paths (paper Sec. III eq. (4), Sec. V).

One single-source Dijkstra from the start pose over the push lattice gives u_R* at every lattice
pose (the minimum over pushed sides, see lattice.py). The source is the object's real start pose,
not the nearest lattice pose: a virtual node joined to nearby lattice poses by *connectors*, single
constant-twist pushes inside a side's motion cone, each checked in continuous terms (stable, at
least the lattice's clearance from every obstacle over its whole sweep, the hand clear and in
reach). A path to a continuous target ends with a connector from a lattice pose to the target
itself, so a path starts exactly at the start and ends exactly at the target. Continuous
evaluation is trilinear interpolation over (x, y, theta), theta periodic, with the interpolant's
own gradient; the paper's numerical-difference gradient is available as
:meth:`CostField.numerical_gradient`.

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

from ..broad_phase import closest_to_static, shape_arrays
from ..cache import storable
from ..geometry import wrap_angle
from ..interp import trilerp
from .contact import push_hand_frames
from .lattice import PushLattice, se2_exp, se2_log, swept_samples
from .mechanics import SIDE_DIRECTIONS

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
    edges: np.ndarray  # (E,) lattice edge of every segment (-1: a connector at either end)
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


@storable
@dataclass(frozen=True)
class Connector:
    """One constant-twist push between a continuous pose and a lattice pose (or the reverse)."""

    side: int
    twist: np.ndarray  # body twist over unit time, in the start pose's frame
    length: float  # m travelled by the object's origin
    poses: np.ndarray  # (M, 3) table frame, start and end included


@storable(fields=("start_node", "start_pose", "connectors", "dist", "pred", "reachable_any", "_grid"))
class CostField:
    """u_R* from one start pose over a push lattice, with continuous evaluation and paths."""

    def __init__(
        self,
        lattice: PushLattice,
        start_node: int,
        dist: np.ndarray,
        pred: np.ndarray,
        start_pose=None,
        connectors: dict | None = None,
        scene=None,
    ):
        self.lattice = lattice
        self.start_node = int(start_node)  # the virtual source when start_pose is given
        self.start_pose = None if start_pose is None else np.asarray(start_pose, float)
        self.connectors = connectors or {}  # lattice node -> Connector from the start pose
        self.scene = scene
        self.dist = dist[: lattice.n_nodes].reshape(lattice.nx, lattice.ny, lattice.K)
        self.pred = pred
        self.reachable_any = bool(np.isfinite(self.dist).sum() > 1)
        self._grid = None

    @property
    def grid(self) -> np.ndarray:
        """The field over the whole lattice, finitely extended (built on first evaluation: a
        re-plan's field is only searched for a path)."""
        return self.extended()._grid

    def extended(self) -> CostField:
        """The field with its extension built now (as stored in the artefact cache: every plan
        that reads it evaluates it)."""
        if self._grid is None:
            self._grid = self._extend(self.dist)
        return self

    @classmethod
    def from_start(cls, lattice: PushLattice, start, scene=None, banned=()) -> CostField:
        """The field from a start: a lattice node index, or a continuous pose (x, y, theta) joined to
        the lattice by connectors (then ``scene`` is needed; ``banned`` lists connector target
        nodes and ("side", s) sides not to use)."""
        if np.ndim(start) == 0:
            d, pred = csgraph.dijkstra(
                lattice.graph(), directed=True, indices=int(start), return_predecessors=True
            )
            return cls(lattice, int(start), d, pred, scene=scene)
        start = np.asarray(start, float)
        conns = start_connectors(lattice, scene, start, banned)
        n = lattice.n_nodes
        G = lattice.graph()
        targets = np.array(sorted(conns), np.int64)
        costs = np.array([conns[t].length for t in targets])
        G = _with_source_edges(G, n, targets, costs)
        d, pred = csgraph.dijkstra(G, directed=True, indices=n, return_predecessors=True)
        return cls(lattice, n, d, pred, start, conns, scene)

    def __getstate__(self) -> dict:
        """Pickled without its lattice and scene (the artefact cache stores those by their own
        keys): :meth:`attach` gives them back."""
        return {k: v for k, v in self.__dict__.items() if k not in ("lattice", "scene")}

    def fits(self, lattice: PushLattice) -> bool:
        """Whether a stored field has the shapes of ``lattice`` (:mod:`pregrasp.cache`)."""
        shape = (lattice.nx, lattice.ny, lattice.K)
        return (
            isinstance(self.dist, np.ndarray)
            and self.dist.shape == shape
            and (self._grid is None or np.shape(self._grid) == shape)
            and np.ndim(self.pred) == 1
            and len(self.pred) >= lattice.n_nodes
            and all(isinstance(c, Connector) for c in self.connectors.values())
        )

    def attach(self, lattice: PushLattice, scene) -> CostField:
        self.lattice, self.scene = lattice, scene
        return self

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
    def path_to(self, pose, scene=None, exact: bool = True) -> PushPath | None:
        """The cheapest push path to ``pose``: ending exactly there through an end connector when
        ``exact`` (None if no connector from a reachable lattice pose reaches it), else at the
        lattice pose nearest to it. None if unreachable."""
        scene = scene if scene is not None else self.scene
        L = self.lattice
        pose = np.asarray(pose, float)
        target, on_grid = L.nearest_node(pose)
        end = None
        if (
            exact
            and scene is not None
            and np.abs(L.node_pose(target) - pose)[:2].max() + _ang(pose[2] - L.node_pose(target)[2]) > 1e-9
        ):
            found = self._end_connector(pose, scene)
            if found is None:
                return None
            target, end = found
        elif not on_grid or not np.isfinite(self.dist.reshape(-1)[target]):
            return None
        nodes = [target]
        while nodes[-1] != self.start_node:
            p = self.pred[nodes[-1]]
            if p < 0:
                return None
            nodes.append(int(p))
        nodes.reverse()
        return self._path_from_nodes(nodes, scene, end)

    def _end_connector(self, pose, scene):
        """(lattice node, Connector to ``pose``) of least total cost, or None."""
        L = self.lattice
        res = L.options.resolution
        dist = self.dist.reshape(-1)
        best = None
        w = int(np.ceil(END_REACH / res))
        ix0 = int(round((pose[0] - L.x0) / res))
        iy0 = int(round((pose[1] - L.y0) / res))
        kf = (pose[2] - 0.0) / (2 * np.pi / L.K)
        ks = sorted({int(np.floor(kf)) % L.K, int(np.ceil(kf)) % L.K})
        grid = np.meshgrid(
            np.arange(max(0, ix0 - w), min(L.nx, ix0 + w + 1)),
            np.arange(max(0, iy0 - w), min(L.ny, iy0 + w + 1)),
            ks,
            indexing="ij",
        )
        nodes = L.node(*grid).ravel()
        nodes = nodes[np.isfinite(dist[nodes])]
        xy = L.node_pose(nodes)[:, :2]
        lbs = dist[nodes] + np.hypot(xy[:, 0] - pose[0], xy[:, 1] - pose[1])
        order = np.lexsort((nodes, lbs))  # by bound, then node
        for lb, n in zip(lbs[order].tolist(), nodes[order].tolist(), strict=True):
            if best is not None and lb >= best[0]:
                break
            c = _shortest_connector(L, scene, n, pose)
            if c is not None and (best is None or dist[n] + c.length < best[0]):
                best = (dist[n] + c.length, n, c)
        return None if best is None else (best[1], best[2])

    def _path_from_nodes(self, nodes: list[int], scene, end=None) -> PushPath:
        L = self.lattice
        res = L.options.resolution
        poses, sides, segment, edges, cost = [], [], [], [], 0.0
        walk = nodes
        if self.start_pose is not None:  # the first step is the start connector
            c = self.connectors[nodes[1]]
            poses.extend(c.poses)
            sides.extend([c.side] * len(c.poses))
            segment.extend([-1] + [0] * (len(c.poses) - 1))
            edges.append(-1)
            cost += c.length
            walk = nodes[1:]
        else:
            poses.append(L.node_pose(nodes[0]))
            sides.append(-1)
            segment.append(-1)
        for u, v in zip(walk[:-1], walk[1:], strict=True):
            e = L.edge_index(u, v)
            pr = L.primitives[L.edge_prim[e]]
            start = L.node_pose(u)
            n_s = max(2, int(np.ceil(pr.length / res)) + 1)
            local = se2_exp(pr.twist, np.linspace(0, 1, n_s)[1:])
            pts = _compose(start, local)
            pts[-1] = L.node_pose(v)  # snap the end onto the lattice pose
            pts[-1, 2] = start[2] + pr.dk * 2 * np.pi / L.K
            e_i = len(edges)
            edges.append(e)
            cost += pr.length  # metres (an edge's search cost may weigh another arm's more)
            poses.extend(pts)
            sides.extend([pr.side] * len(pts))
            segment.extend([e_i] * len(pts))
        if end is not None:
            e_i = len(edges)
            edges.append(-1)
            cost += end.length
            poses.extend(end.poses[1:])
            sides.extend([end.side] * (len(end.poses) - 1))
            segment.extend([e_i] * (len(end.poses) - 1))
        poses = np.array(poses)
        sides = np.array(sides)
        if len(sides) > 1:
            sides[0] = sides[1]
        switches = np.flatnonzero(np.diff(sides) != 0) + 1
        hand = hand_poses(L, poses, sides, scene) if scene is not None else np.zeros((len(poses), 4, 4))
        return PushPath(
            poses, sides, np.array(edges, np.int64), np.array(segment), switches, hand, float(cost)
        )


END_REACH = 0.06  # m: end connectors start from lattice poses this close to the target
START_REACH = 0.05  # m: start connectors end at lattice poses this close to the start


def _ang(a: float) -> float:
    return abs((a + np.pi) % (2 * np.pi) - np.pi)


def _compose(start: np.ndarray, local: np.ndarray) -> np.ndarray:
    """Table-frame poses of body-frame offsets ``local`` (M, 3) from pose ``start``."""
    c, s = np.cos(start[2]), np.sin(start[2])
    return np.column_stack(
        [
            start[0] + c * local[:, 0] - s * local[:, 1],
            start[1] + s * local[:, 0] + c * local[:, 1],
            start[2] + local[:, 2],
        ]
    )


def _with_source_edges(G, n: int, targets: np.ndarray, costs: np.ndarray):
    """G ((n+1) x (n+1) CSR, its last row empty) with edges from node n to ``targets``."""
    from scipy import sparse

    indptr = G.indptr.copy()
    indptr[n + 1] = indptr[n] + len(targets)
    return sparse.csr_matrix(
        (np.concatenate([G.data, costs]), np.concatenate([G.indices, targets]), indptr), shape=G.shape
    )


def _shortest_connector(lattice: PushLattice, scene, n: int, pose: np.ndarray) -> Connector | None:
    """The shortest of the four sides' connectors from lattice node ``n`` to ``pose`` (the first
    side of the shortest length), or None: what an end connector needs of a node, remembered (as
    the connectors are) with the object's checks, since every re-plan to one pose asks again."""
    checks = object_checks(lattice, scene)
    key = (n, np.asarray(pose, float).tobytes())
    if key not in checks.end_connectors:
        best = None
        for side in range(4):
            c = make_connector(lattice, scene, lattice.node_pose(n), pose, side)
            if c is not None and (best is None or c.length < best.length):
                best = c
        checks.end_connectors[key] = best
    return checks.end_connectors[key]


def make_connector(lattice: PushLattice, scene, a, b, side: int) -> Connector | None:
    """The constant-twist push of ``side`` from pose a to pose b (table frame), if it lies in that
    side's motion cone, moves forward, keeps the object stable and at least the lattice's clearance
    from every obstacle over its whole sweep (exactly: coal), and the hand clear at every sample."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    ca, sa = np.cos(a[2]), np.sin(a[2])
    dx, dy = b[0] - a[0], b[1] - a[1]
    rel = np.array([ca * dx + sa * dy, -sa * dx + ca * dy, (b[2] - a[2] + np.pi) % (2 * np.pi) - np.pi])
    tw = se2_log(*rel)
    model = lattice.model
    if tw[:2] @ SIDE_DIRECTIONS[side] <= 1e-9 or not model.twist_feasible(side, tw):
        return None
    checks = object_checks(lattice, scene)
    key = (a.tobytes(), b.tobytes(), side)
    if key in checks.connectors:  # the same connector is asked for by every re-plan
        return checks.connectors[key]
    samples = _compose(a, swept_samples(tw, checks.reach, lattice.options.sweep_step))
    samples[-1] = b
    out = None
    if (
        checks.stable(samples)
        and checks.hand_ok(samples, side)
        and checks.clearance(samples, below=lattice.options.clearance)[0] >= lattice.options.clearance
    ):
        out = Connector(side, tw, float(np.hypot(tw[0], tw[1])), samples)
    checks.connectors[key] = out
    return out


def start_connectors(lattice: PushLattice, scene, start: np.ndarray, banned=()) -> dict:
    """Connectors from the start pose to nearby lattice poses: per side and neighbouring heading,
    the shortest feasible one, keyed by the lattice node they reach."""
    checks = object_checks(lattice, scene)
    key = (np.asarray(start, float).tobytes(), frozenset(banned))
    if key not in checks.start_connectors:  # every re-plan from the same start asks again
        checks.start_connectors[key] = _start_connectors(lattice, scene, start, banned)
    return checks.start_connectors[key]


def _start_connectors(lattice: PushLattice, scene, start: np.ndarray, banned) -> dict:
    L = lattice
    res = L.options.resolution
    w = int(np.ceil(START_REACH / res))
    ix0 = int(round((start[0] - L.x0) / res))
    iy0 = int(round((start[1] - L.y0) / res))
    kf = start[2] / (2 * np.pi / L.K)
    ks = sorted({int(np.floor(kf)) % L.K, int(np.ceil(kf)) % L.K})
    out = {}
    banned = set(banned)  # lattice nodes, and ("side", s) for sides the hand cannot take here
    for side in range(4):
        if ("side", side) in banned:
            continue
        for k in ks:
            cands = []
            for ix in range(max(0, ix0 - w), min(L.nx, ix0 + w + 1)):
                for iy in range(max(0, iy0 - w), min(L.ny, iy0 + w + 1)):
                    n = int(L.node(ix, iy, k))
                    if n in banned or not L.free_object[k, ix, iy]:
                        continue
                    q = L.node_pose(n)
                    fwd = (q[:2] - start[:2]) @ _world_dir(start[2], side)
                    if fwd > 0:
                        cands.append((float(np.hypot(*(q[:2] - start[:2]))), n))
            for _, n in sorted(cands):
                c = make_connector(L, scene, start, L.node_pose(n), side)
                if c is not None:
                    if n not in out or c.length < out[n].length:
                        out[n] = c
                    break
    return out


def _world_dir(theta: float, side: int) -> np.ndarray:
    d = SIDE_DIRECTIONS[side]
    c, s = np.cos(theta), np.sin(theta)
    return np.array([c * d[0] - s * d[1], s * d[0] + c * d[1]])


class _ObjectChecks:
    """Exact per-pose checks of the object on a scene's table (cached per lattice)."""

    def __init__(self, lattice: PushLattice, scene):
        from ..exact import coal_static, coal_tf

        self.lattice, self.scene = lattice, scene
        obj = scene.obj
        self.parts = [(p.shape.coal(), p.T_object_part) for p in obj.parts]
        others = list(scene.obstacles) + (list(scene.shelf.boxes) if scene.shelf else [])
        self.boxes = [(b.name, *coal_static(b)) for b in others]  # obstacles, meshes included
        self.reach = max(
            np.linalg.norm(p.T_object_part[:2, 3]) + 0.5 * np.linalg.norm(p.dims[:2]) for p in obj.parts
        )
        from .contact import hand_bodies
        from .lattice import WristReach

        arm = scene.chain()
        self.hand = [(g, T) for _, g, T in hand_bodies(scene.robot, arm)]
        self.reach_test = WristReach.of(arm)
        # the boxes as closest_to_static takes them, and the parts' and the hand's frames
        self._box_geoms = [g for _, g, _ in self.boxes]
        self._box_T = np.ascontiguousarray(np.array([T for _, _, T in self.boxes]).reshape(-1, 4, 4))
        self._box_tf = [coal_tf(T) for _, _, T in self.boxes]
        self._part_T = np.array([T for _, T in self.parts]).reshape(-1, 4, 4)
        self._hand_T = np.array([T for _, T in self.hand]).reshape(-1, 4, 4)
        self._part_geoms = [g for g, _ in self.parts]
        self._hand_geoms = [g for g, _ in self.hand]
        self._part_shapes = shape_arrays(self._part_geoms + self._box_geoms)
        self._hand_shapes = shape_arrays(self._hand_geoms + self._box_geoms)
        self.connectors: dict = {}  # make_connector's results, by (a, b, side)
        self.start_connectors: dict = {}  # start_connectors' results, by (start, banned)
        self.end_connectors: dict = {}  # _shortest_connector's results, by (node, pose)

    def stable(self, poses: np.ndarray) -> bool:
        obj, table = self.scene.obj, self.scene.table
        c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
        com = poses[:, :2] + np.stack([c * obj.com[0] - s * obj.com[1], s * obj.com[0] + c * obj.com[1]], 1)
        return bool(table.contains_xy(com, self.lattice.options.stability_margin).all())

    def hand_ok(self, poses: np.ndarray, side: int) -> bool:
        """The pushing hand at its contact on ``side`` at every pose: within the arm's reach (the
        necessary wrist test) and at least the lattice's clearance from every obstacle and shelf box
        (exact, coal; the table excepted: the contact keeps the hand above it)."""
        L = self.lattice
        T_tools = self.scene.table.T_world_table @ push_hand_frames(
            L.contact, poses, np.full(len(poses), side), self.scene.obj
        )
        if self.reach_test is not None and not self.reach_test.reachable(T_tools).all():
            return False
        need = L.options.clearance
        Tg = np.einsum("mij,hjk->mhik", T_tools, self._hand_T)  # (M, H, 4, 4)
        return self._closest(self._hand_geoms, Tg, self._hand_shapes, need)[0] >= need

    def clearance(self, poses: np.ndarray, below: float = np.inf) -> tuple[float, int, str]:
        """Smallest distance of the object, at table-frame poses (M, 3), to any obstacle or shelf
        box (the table excluded: the object rests on it), the pose index and the box's name;
        with ``below``, only where it is below that (else (inf, -1, "")): coal computes only the
        pairs the broad phase (:func:`pregrasp.broad_phase.closest_to_static`) cannot put at
        least that far."""
        if not len(poses):
            return np.inf, -1, ""
        Tw = self.scene.T_world_object_batch(np.asarray(poses, float))
        Tg = np.einsum("mij,pjk->mpik", Tw, self._part_T)  # (M, P, 4, 4)
        d, i, _, b = self._closest(self._part_geoms, Tg, self._part_shapes, below)
        return d, i, self.boxes[b][0] if b >= 0 else ""

    def _closest(self, geoms, T, shapes, below):
        return closest_to_static(geoms, T, self._box_geoms, self._box_T, self._box_tf, shapes, below)


def validate_path(path: PushPath, scene, lattice: PushLattice) -> tuple[bool, str, int]:
    """The push path in continuous terms: at poses no more than the lattice's sweep step apart,
    the object is stable and at least the lattice's clearance from every obstacle (exact
    distances, coal; the start pose itself may be closer, if it is). (ok, reason, index of the
    first failing path pose)."""
    checks = object_checks(lattice, scene)
    P = path.poses
    if not checks.stable(P):
        return False, "the object leaves the table's stable region", int(np.argmax(~_stable_each(checks, P)))
    dense, owner = [], []
    for i in range(len(P) - 1):
        a = P[i]
        d = np.append(P[i + 1, :2] - a[:2], wrap_angle(P[i + 1, 2] - a[2]))  # headings turn the short way
        step = np.hypot(*d[:2]) + abs(d[2]) * checks.reach
        n = max(1, int(np.ceil(step / lattice.options.sweep_step)))
        t = np.arange(n) / n
        dense.append(a + t[:, None] * d)
        owner.extend([i + 1] * n)
    dense.append(P[-1:])
    owner.append(len(P) - 1)
    dense = np.concatenate(dense)
    start_c = checks.clearance(P[:1], below=lattice.options.clearance)[0]
    need = min(lattice.options.clearance, start_c) - 1e-6
    d, i, name = checks.clearance(dense, below=need)
    if d < need:
        return (
            False,
            f"the object comes {d * 1000:.1f} mm from {name} "
            f"(the clearance is {lattice.options.clearance * 1000:g} mm)",
            int(owner[i]),
        )
    return True, "", -1


TARGET_CLASSES = ("unstable", "occupied", "no_hand_contact", "unreachable")


def classify_target(lattice: PushLattice, scene, pose) -> str:
    """Why no push ends at table pose (x, y, theta), for failure reports: "unstable" (the object's
    centre of mass off the table's stable region), "occupied" (an obstacle within the lattice's
    clearance of the object there: the paper's pose "occupied by an obstacle"), "no_hand_contact"
    (on no side can the hand touch the object there, clear and within reach) or "unreachable" (a
    free pose the push graph does not reach from the start)."""
    checks = object_checks(lattice, scene)
    P = np.asarray(pose, float)[None]
    if not checks.stable(P):
        return "unstable"
    if checks.clearance(P, below=lattice.options.clearance)[0] < lattice.options.clearance:
        return "occupied"
    if not any(checks.hand_ok(P, side) for side in range(4)):
        return "no_hand_contact"
    return "unreachable"


def _stable_each(checks, P):
    return np.array([checks.stable(p[None]) for p in P])


def object_checks(lattice: PushLattice, scene) -> _ObjectChecks:
    """The object's stability and clearance checks at a lattice's poses, kept in the lattice's
    memo (shared with its edge-removed copies, whose object maps are the same)."""
    hit = lattice.memo.get("object_checks")
    if hit is None or hit[0] is not lattice.free_object:
        hit = (lattice.free_object, _ObjectChecks(lattice, scene))
        lattice.memo["object_checks"] = hit
    return hit[1]


def hand_poses(lattice: PushLattice, poses: np.ndarray, sides: np.ndarray, scene) -> np.ndarray:
    """T_world_tool of the pushing hand (see :func:`push_hand_frames`), (M, 4, 4)."""
    return lattice.T_world_table @ push_hand_frames(lattice.contact, poses, sides, scene.obj)
