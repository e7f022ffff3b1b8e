"""The push lattice over planar object poses (paper Sec. V; Pivtoraiko & Kelly; SBPL's x-y-theta).

States are lattice poses (x, y, theta) of the object in the table frame: cell centres of a
``resolution`` grid over the table top and ``headings`` evenly spaced yaws. Every edge is one
motion primitive pushed on one side s: a forward straight or an arc of radius >= R_min(s), its
twist inside that side's motion cone (checked when the primitive is built).

The pushed side lives on the edges rather than as a fourth state coordinate. In the 4-D lattice
(x, y, theta, side), switching sides costs nothing and is allowed wherever the hand can be placed
on the new side; every primitive here checks exactly that placement at its start (and all along
it), so distances in this 3-D graph equal the 4-D lattice's minimum over sides, with a quarter of
the states. Paths still record the side of every segment and where it switches.

Each primitive is checked, for every start cell at once (array shifts of precomputed maps), for:
the object's footprint against obstacles (configuration-space maps from FFT correlation of the
rasterized footprint with the obstacle grid), stability (the centre of mass over the table top
with a margin; overhanging an edge is allowed), and the hand at its contact against obstacles.
Edge cost = distance the object's origin travels.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage, sparse
from scipy.signal import fftconvolve
from scipy.spatial import ConvexHull

from ..geometry import inverse
from ..scene.scene import Scene
from .mechanics import SIDE_DIRECTIONS, PushModel


@dataclass(frozen=True)
class PushOptions:
    """Lattice and hand settings. Units: m, rad."""

    resolution: float = 0.01  # cell size
    headings: int = 16  # yaw discretization (a multiple of 4)
    straight_steps: tuple[int, ...] = (1, 5)  # straight primitives, in lattice direction vectors
    arc_radius_factor: float = 1.25  # arcs use radius >= this x R_min(side)
    contact_halfwidth: float = 0.04  # the hand's contact spread on a face (two fingers at +-)
    hand_standoff: float = 0.03  # tool point distance outside the pushed face
    hand_radius: float = 0.06  # top-view clearance radius of the hand at its contact
    hand_height: float = 0.12  # obstacles lower than this above the table block the hand
    stability_margin: float = 0.02  # the centre of mass stays this far inside the table top
    push_pitch: float = 0.8  # the hand's tool axis points this much below horizontal while pushing

    def __post_init__(self):
        if self.headings % 4:
            raise ValueError("headings must be a multiple of 4 (so the four sides map onto each other)")


# Integer direction vectors for the 16 lattice headings in the first quadrant (SBPL style); others
# follow by 90 degree rotations, which map the grid onto itself.
_BASE_DIRS = {16: [(1, 0), (2, 1), (1, 1), (1, 2)], 8: [(1, 0), (1, 1)], 4: [(1, 0)]}


def lattice_direction(j: int, K: int) -> np.ndarray:
    """Integer cell step approximating heading j * 2 pi / K."""
    q, r = divmod(j % K, K // 4)
    if K in _BASE_DIRS:
        v = np.array(_BASE_DIRS[K][r])
    else:  # any other multiple of 4: the rounded direction scaled to about 4 cells
        a = r * 2 * np.pi / K
        v = np.round(4 * np.array([np.cos(a), np.sin(a)])).astype(int)
    for _ in range(q):
        v = np.array([-v[1], v[0]])
    return v


def se2_log(dx: float, dy: float, dth: float) -> np.ndarray:
    """Body twist (v_x, v_y, omega) whose unit-time flow from the identity reaches (dx, dy, dth)."""
    if abs(dth) < 1e-12:
        return np.array([dx, dy, 0.0])
    s, c = np.sin(dth), np.cos(dth)
    # exp: p = V v with V = [[s, -(1 - c)], [1 - c, s]] / dth
    V = np.array([[s, -(1 - c)], [1 - c, s]]) / dth
    v = np.linalg.solve(V, [dx, dy])
    return np.array([v[0], v[1], dth])


def se2_exp(twist: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Poses (len(t), 3) reached at times t by the constant body twist from the identity."""
    vx, vy, w = twist
    t = np.asarray(t, float)
    if abs(w) < 1e-12:
        return np.stack([vx * t, vy * t, 0 * t], 1)
    th = w * t
    s, c = np.sin(th), np.cos(th)
    x = (vx * s - vy * (1 - c)) / w
    y = (vx * (1 - c) + vy * s) / w
    return np.stack([x, y, th], 1)


@dataclass(frozen=True)
class Primitive:
    """One motion primitive from heading k pushed on ``side``: cell step, heading step, the cells
    and headings it passes through (relative to the start cell), its body twist and length."""

    side: int
    k: int
    kind: str  # "straight" | "left" | "right"
    dcell: tuple[int, int]
    dk: int
    samples: np.ndarray  # (M, 3) int: (dix, diy, heading index) along the way, end included
    twist: np.ndarray  # body-frame (v_x, v_y, omega) over unit time, object frame at the start
    length: float  # m, path length of the object's origin


def build_primitives(model: PushModel, opts: PushOptions) -> list[Primitive]:
    K, res = opts.headings, opts.resolution
    dth = 2 * np.pi / K
    prims = []
    for side in range(4):
        side_angle = np.arctan2(SIDE_DIRECTIONS[side][1], SIDE_DIRECTIONS[side][0])
        j_side = int(round(side_angle / dth)) % K
        for k in range(K):
            th0 = k * dth
            cands = []
            d = lattice_direction(k + j_side, K)
            for n in opts.straight_steps:
                cands.append(("straight", n * d, 0))
            if np.isfinite(model.r_min[side]):
                for turn, kind in ((1, "left"), (-1, "right")):
                    R = opts.arc_radius_factor * model.r_min[side]
                    for _ in range(12):  # grow R until the snapped arc's twist is feasible
                        phi = th0 + side_angle
                        ex = R * np.sin(dth)
                        ey = turn * R * (1 - np.cos(dth))
                        w = np.array(
                            [ex * np.cos(phi) - ey * np.sin(phi), ex * np.sin(phi) + ey * np.cos(phi)]
                        )
                        cell = np.round(w / res).astype(int)
                        tw = _body_twist(cell * res, th0, turn * dth)
                        fwd = tw[:2] @ SIDE_DIRECTIONS[side]
                        # inside the motion cone, and (after snapping) no tighter than R_min
                        if (
                            model.twist_feasible(side, tw)
                            and fwd > 0
                            and abs(tw[2]) * model.r_min[side] <= fwd
                        ):
                            cands.append((kind, cell, turn))
                            break
                        R *= 1.15
            for kind, cell, turn in cands:
                tw = _body_twist(cell * res, th0, turn * dth)
                if not model.twist_feasible(side, tw):
                    continue
                length = float(np.hypot(tw[0], tw[1]))  # |v| is constant along a constant twist
                n_s = max(2, int(np.ceil(length / (0.5 * res))) + 1)
                poses = se2_exp(tw, np.linspace(0, 1, n_s)[1:])
                R0 = np.array([[np.cos(th0), -np.sin(th0)], [np.sin(th0), np.cos(th0)]])
                xy = poses[:, :2] @ R0.T / res
                samples = np.column_stack(
                    [np.round(xy[:, 0]), np.round(xy[:, 1]), np.round((th0 + poses[:, 2]) / dth) % K]
                ).astype(int)
                samples[-1] = [cell[0], cell[1], (k + turn) % K]
                samples = _dedupe_rows(samples)
                prims.append(
                    Primitive(side, k, kind, (int(cell[0]), int(cell[1])), turn, samples, tw, length)
                )
    return prims


def _dedupe_rows(a: np.ndarray) -> np.ndarray:
    keep = np.ones(len(a), bool)
    keep[1:] = np.any(a[1:] != a[:-1], axis=1)
    return a[keep]


def _body_twist(dxy_world: np.ndarray, th0: float, dth: float) -> np.ndarray:
    """Constant body twist from (0, 0, th0) to (dxy_world, th0 + dth)."""
    c, s = np.cos(th0), np.sin(th0)
    bx = c * dxy_world[0] + s * dxy_world[1]
    by = -s * dxy_world[0] + c * dxy_world[1]
    return se2_log(bx, by, dth)


def _convex_polygons_2d(shapes, T_table_world) -> list[tuple[np.ndarray, float, float]]:
    """Top-view convex hulls (table frame) of boxes / cylinders, with their z extents."""
    out = []
    for s in shapes:
        if hasattr(s, "size"):
            h = s.size / 2
            loc = np.array([[x, y, z] for x in (-h[0], h[0]) for y in (-h[1], h[1]) for z in (-h[2], h[2])])
            T = T_table_world @ s.T_world_box
        else:
            a = np.linspace(0, 2 * np.pi, 16, endpoint=False)
            ring = np.stack([s.radius * np.cos(a), s.radius * np.sin(a), np.zeros_like(a)], 1)
            loc = np.concatenate([ring + [0, 0, z] for z in (-s.length / 2, s.length / 2)])
            T = T_table_world @ s.T_world_cyl
        pts = loc @ T[:3, :3].T + T[:3, 3]
        hull = pts[ConvexHull(pts[:, :2]).vertices, :2]
        out.append((hull, float(pts[:, 2].min()), float(pts[:, 2].max())))
    return out


def _inside_convex(poly: np.ndarray, pts: np.ndarray, inflate: float) -> np.ndarray:
    """Points (..., 2) within ``inflate`` of a CCW convex polygon (its edges pushed out)."""
    inside = np.ones(pts.shape[:-1], bool)
    n = len(poly)
    for i in range(n):
        a, b = poly[i], poly[(i + 1) % n]
        e = b - a
        nrm = np.array([e[1], -e[0]]) / np.linalg.norm(e)  # outward for CCW
        inside &= (pts - a) @ nrm <= inflate
    return inside


@dataclass
class PushLattice:
    """The scene's push graph: nodes (ix, iy, k), edges with side and primitive, the maps used."""

    scene_name: str
    options: PushOptions
    model: PushModel
    x0: float  # table-frame x of cell 0's centre
    y0: float
    nx: int
    ny: int
    primitives: list[Primitive]
    edge_u: np.ndarray
    edge_v: np.ndarray
    edge_cost: np.ndarray
    edge_prim: np.ndarray  # index into primitives
    free_object: np.ndarray  # (K, nx, ny) bool: the object fits, stable, at this pose
    hand_free: np.ndarray  # (K, 4, nx, ny) bool: the hand fits at its contact on that side
    T_world_table: np.ndarray
    removed: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    _graph: sparse.csr_matrix | None = None
    _order: np.ndarray | None = None  # edges sorted by (u, v), for lookups
    _keys: np.ndarray | None = None

    @property
    def K(self) -> int:
        return self.options.headings

    @property
    def n_nodes(self) -> int:
        return self.nx * self.ny * self.K

    def node(self, ix, iy, k):
        return (np.asarray(ix) * self.ny + np.asarray(iy)) * self.K + np.asarray(k) % self.K

    def node_coords(self, n):
        n = np.asarray(n)
        k = n % self.K
        c = n // self.K
        return c // self.ny, c % self.ny, k

    def node_pose(self, n) -> np.ndarray:
        ix, iy, k = self.node_coords(n)
        res = self.options.resolution
        return np.stack([self.x0 + ix * res, self.y0 + iy * res, k * 2 * np.pi / self.K], -1)

    def nearest_node(self, pose) -> tuple[int, bool]:
        """Nearest lattice node to a table-frame pose, and whether the pose lies on the grid."""
        res = self.options.resolution
        ix = int(round((pose[0] - self.x0) / res))
        iy = int(round((pose[1] - self.y0) / res))
        k = int(round(pose[2] / (2 * np.pi / self.K))) % self.K
        ok = 0 <= ix < self.nx and 0 <= iy < self.ny
        return int(self.node(np.clip(ix, 0, self.nx - 1), np.clip(iy, 0, self.ny - 1), k)), ok

    def graph(self) -> sparse.csr_matrix:
        if self._graph is None:
            keep = np.ones(len(self.edge_u), bool)
            keep[self.removed] = False
            self._graph = sparse.csr_matrix(
                (self.edge_cost[keep], (self.edge_u[keep], self.edge_v[keep])),
                shape=(self.n_nodes, self.n_nodes),
            )
        return self._graph

    def edge_index(self, u: int, v: int) -> int:
        """Index of the (cheapest, not removed) edge from node u to node v, -1 if none."""
        if self._order is None:
            self._order = np.lexsort((self.edge_cost, self.edge_u * self.n_nodes + self.edge_v))
            self._keys = (self.edge_u * self.n_nodes + self.edge_v)[self._order]
        key = u * self.n_nodes + v
        lo, hi = np.searchsorted(self._keys, [key, key + 1])
        for e in self._order[lo:hi]:  # sorted by cost within a key
            if not len(self.removed) or e not in self.removed:
                return int(e)
        return -1

    def edges_through(self, pose, side: int) -> np.ndarray:
        """Every edge pushed on ``side`` whose swept lattice poses include the one nearest ``pose``:
        the edges an arm that cannot place the hand there cannot follow."""
        n, on_grid = self.nearest_node(pose)
        if not on_grid:
            return np.zeros(0, np.int64)
        fx, fy, fk = self.node_coords(n)
        out = []
        for pr in self.primitives:
            if pr.side != side:
                continue
            for dx, dy, kk in np.vstack([[0, 0, pr.k], pr.samples]):
                if kk != fk:
                    continue
                ix, iy = fx - dx, fy - dy
                if not (0 <= ix < self.nx and 0 <= iy < self.ny):
                    continue
                u = int(self.node(ix, iy, pr.k))
                v = int(self.node(ix + pr.dcell[0], iy + pr.dcell[1], pr.k + pr.dk))
                if 0 <= ix + pr.dcell[0] < self.nx and 0 <= iy + pr.dcell[1] < self.ny:
                    e = self.edge_index(u, v)
                    if e >= 0:
                        out.append(e)
        return np.unique(np.array(out, np.int64))

    def without_edges(self, edges) -> PushLattice:
        """The same lattice with some edges removed (for the arm-follow loop)."""
        import dataclasses

        removed = np.union1d(self.removed, np.asarray(edges, np.int64))
        return dataclasses.replace(self, removed=removed, _graph=None)


@dataclass(frozen=True)
class WristReach:
    """A necessary reachability test for a hand pose: for an arm with a spherical wrist, the wrist
    centre sits at a fixed point of the tool frame, and its distance from the shoulder centre lies in
    [r_min, r_max] (sampled over the joint limits). Poses outside are unreachable for sure."""

    p_tool_wrist: np.ndarray  # wrist centre in the tool frame
    shoulder: np.ndarray  # world
    r_min: float
    r_max: float

    @classmethod
    def of(cls, chain, samples: int = 4000, seed: int = 0) -> WristReach | None:
        rng = np.random.default_rng(seed)
        q = rng.uniform(chain.lower, chain.upper, size=(samples, chain.dof))
        F = chain.link_poses(q)
        wrist = F[:, chain.joint_frame[-1], :3, 3]  # on the last joint's axis
        Tt = F[:, chain.tool_frame]
        local = np.einsum("nji,nj->ni", Tt[:, :3, :3], wrist - Tt[:, :3, 3])
        if np.ptp(local, axis=0).max() > 1e-6:
            return None  # the wrist point moves in the tool frame: not a spherical wrist
        shoulder = F[0, chain.joint_frame[0], :3, 3]
        r = np.linalg.norm(wrist - shoulder, axis=1)
        return cls(local[0], shoulder, float(r.min()), float(r.max()))

    def reachable(self, T_world_tool: np.ndarray, margin: float = 0.02) -> np.ndarray:
        w = T_world_tool[..., :3, :3] @ self.p_tool_wrist + T_world_tool[..., :3, 3]
        r = np.linalg.norm(w - self.shoulder, axis=-1)
        return (r >= self.r_min + margin) & (r <= self.r_max - margin)


def build_lattice(scene: Scene, options: PushOptions | None = None, chain=None) -> PushLattice:
    """Build the push lattice of a scene's object on its table (obstacles and shelf included).

    With ``chain`` (the pushing arm, placed), hand placements the arm cannot reach by the
    :class:`WristReach` test are excluded too, so that u_R* only counts pushes the arm can make."""
    opts = options or PushOptions()
    obj = scene.obj
    res, K = opts.resolution, opts.headings
    model = PushModel.for_rectangle(obj.footprint, obj.mu_finger, opts.contact_halfwidth)
    prims = build_primitives(model, opts)

    # node grid over the table top
    Lx, Ly = scene.table.size
    nx, ny = int(np.floor(Lx / res)), int(np.floor(Ly / res))
    x0, y0 = -Lx / 2 + res / 2, -Ly / 2 + res / 2

    T_tw = inverse(scene.table.T_world_table)
    polys_obj = _convex_polygons_2d(obj.shapes(np.eye(4)), np.eye(4))
    obj_height = max(p[2] for p in polys_obj)
    reach = max(np.linalg.norm(p[0], axis=1).max() for p in polys_obj)
    depth_max = 0.5 * max(obj.footprint)
    margin = max(reach, depth_max + opts.hand_standoff + opts.hand_radius) + 2 * res
    P = int(np.ceil(margin / res))
    gx = x0 + (np.arange(nx + 2 * P) - P) * res
    gy = y0 + (np.arange(ny + 2 * P) - P) * res
    GX, GY = np.meshgrid(gx, gy, indexing="ij")
    G = np.stack([GX, GY], -1)
    static = list(scene.obstacles) + (list(scene.shelf.boxes) if scene.shelf else [])
    occ_obj = np.zeros(GX.shape, bool)
    occ_hand = np.zeros(GX.shape, bool)
    for poly, zlo, zhi in _convex_polygons_2d(static, T_tw):
        if zhi <= 1e-6:
            continue  # entirely below the table top
        cells = _inside_convex(poly, G, res / 2)
        if zlo < obj_height:
            occ_obj |= cells
        if zlo < opts.hand_height:
            occ_hand |= cells
    hand_clear = ndimage.distance_transform_edt(~occ_hand, sampling=res) > opts.hand_radius

    # per heading: the object fits (C-space map from FFT correlation) and is stable
    free_object = np.zeros((K, nx, ny), bool)
    hand_free = np.zeros((K, 4, nx, ny), bool)
    ker_r = np.arange(-P, P + 1) * res
    KX, KY = np.meshgrid(ker_r, ker_r, indexing="ij")
    kpts = np.stack([KX, KY], -1)
    node_x = x0 + np.arange(nx) * res
    node_y = y0 + np.arange(ny) * res
    NX, NY = np.meshgrid(node_x, node_y, indexing="ij")
    reach = WristReach.of(chain) if chain is not None else None
    for k in range(K):
        th = 2 * np.pi * k / K
        c, s = np.cos(th), np.sin(th)
        R = np.array([[c, -s], [s, c]])
        ker = np.zeros(KX.shape, bool)
        for poly, _, _ in polys_obj:
            ker |= _inside_convex(poly @ R.T, kpts, res / 2)
        hits = fftconvolve(occ_obj.astype(float), ker[::-1, ::-1].astype(float), mode="same") > 0.5
        com = R @ obj.com[:2]
        stable = scene.table.contains_xy(np.stack([NX + com[0], NY + com[1]], -1), opts.stability_margin)
        free_object[k] = ~hits[P : P + nx, P : P + ny] & stable
        for side in range(4):
            d = SIDE_DIRECTIONS[side]
            depth = 0.5 * (obj.footprint[0] if side % 2 == 0 else obj.footprint[1])
            off = R @ (-d * (depth + opts.hand_standoff))
            ox, oy = int(round(off[0] / res)), int(round(off[1] / res))
            hand_free[k, side] = hand_clear[P + ox : P + ox + nx, P + oy : P + oy + ny]
            if reach is not None:
                from .field import push_hand_frames

                cells = np.stack([NX.ravel(), NY.ravel(), np.full(NX.size, th)], 1)
                T = scene.table.T_world_table @ push_hand_frames(opts, cells, np.full(NX.size, side), obj)
                hand_free[k, side] &= reach.reachable(T).reshape(nx, ny)

    # edges: every primitive from every start cell at once
    us, vs, cs, ps = [], [], [], []
    IX, IY = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    for pi, pr in enumerate(prims):
        valid = free_object[pr.k] & hand_free[pr.k, pr.side]
        for dx, dy, kk in pr.samples:
            valid = valid & _shifted(free_object[kk] & hand_free[kk, pr.side], dx, dy)
        ix, iy = IX[valid], IY[valid]
        if not len(ix):
            continue
        us.append((ix * ny + iy) * K + pr.k)
        vs.append(((ix + pr.dcell[0]) * ny + (iy + pr.dcell[1])) * K + (pr.k + pr.dk) % K)
        cs.append(np.full(len(ix), pr.length))
        ps.append(np.full(len(ix), pi))

    def cat(a, dt):
        return np.concatenate(a) if a else np.zeros(0, dt)

    return PushLattice(
        scene.name,
        opts,
        model,
        x0,
        y0,
        nx,
        ny,
        prims,
        cat(us, np.int64),
        cat(vs, np.int64),
        cat(cs, float),
        cat(ps, np.int64),
        free_object,
        hand_free,
        scene.table.T_world_table,
    )


def _shifted(a: np.ndarray, dx: int, dy: int) -> np.ndarray:
    """out[i, j] = a[i + dx, j + dy], False outside."""
    out = np.zeros_like(a)
    nx, ny = a.shape
    xs = slice(max(0, -dx), min(nx, nx - dx))
    ys = slice(max(0, -dy), min(ny, ny - dy))
    xd = slice(max(0, dx), min(nx, nx + dx))
    yd = slice(max(0, dy), min(ny, ny + dy))
    out[xs, ys] = a[xd, yd]
    return out
