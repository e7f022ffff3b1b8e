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

Each primitive is checked, for every start cell at once, for:

- the object against obstacles over its whole motion, in continuous terms: the primitive's swept
  footprint (the top-view footprint at samples no more than ``sweep_step`` apart, each grown by
  half that step and by the stated ``clearance``) is rasterized as every cell whose square it
  touches (a separating-axis test), the obstacles as every cell their top view touches, and an FFT
  correlation of the two marks the start cells where they share a cell. A shared cell is
  necessary for the object to come within ``clearance`` of an obstacle, so the correlation is a
  broad phase: the start cells it marks are then tested exactly (:func:`_sat_blocked`: the
  footprint at every sample against every obstacle's top view by the separating-axis gap, which
  never exceeds their distance). Every edge kept is at least ``clearance`` clear (``clearance``
  is the pushing model's stated error budget), and no edge is lost to the rasterization's up to
  two cells of padding (a 21 cm book fits a 23.5 cm gap);
- stability: the centre of mass at every sample over the table top with a margin (overhanging
  an edge is allowed), exactly;
- the hand at its contact against obstacles (a top-view disk), and its reach (necessary test).

Edge cost = distance the object's origin travels, times 1 + ``other_arm_cost`` where only another
pushing arm than the first can take the hand placements (the path's length stays its metres).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit
from scipy import ndimage, sparse
from scipy.spatial import ConvexHull

from ..cache import storable
from ..constants import STABILITY_MARGIN
from ..geometry import inverse
from ..scene.scene import Scene
from .mechanics import SIDE_DIRECTIONS, PushModel


@storable
@dataclass(frozen=True)
class PushOptions:
    """Lattice and hand settings. Units: m, rad."""

    resolution: float = 0.01  # cell size
    headings: int = 16  # yaw discretization (a multiple of 4)
    straight_steps: tuple[int, ...] = (1, 5)  # straight primitives, in lattice direction vectors
    arc_radius_factor: float = 1.25  # arcs use radius >= this x R_min(side)
    # the hand's contact spread on a face (two finger groups at +-); None: the hand's own, from
    # its collision geometry (pregrasp.push.contact), no wider than the face
    contact_halfwidth: float | None = None
    hand_radius: float = 0.06  # a quick top-view clearance radius at a contact point (connectors)
    hand_height: float = 0.12  # ... against obstacles lower than this above the table
    stability_margin: float = STABILITY_MARGIN  # the centre of mass stays this far inside the table top
    clearance: float = 0.005  # the object stays this far from obstacles: the pushing model's error budget
    sweep_step: float = 0.002  # m: footprint samples along a motion are at most this far apart
    # an edge whose hand placements only another pushing arm reaches (not the first of the
    # lattice's arms) costs this much more per metre: the search prefers the planning arm and
    # hands over where that is cheaper (a path's length, PushPath.cost, stays its metres)
    other_arm_cost: float = 1.0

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


@storable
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
    """Top-view convex hulls (table frame) of placed shapes (their
    :meth:`~pregrasp.shapes.Shape.hull_points`), with their z extents."""
    out = []
    for s in shapes:
        T = T_table_world @ s.pose
        pts = s.shape.hull_points() @ T[:3, :3].T + T[:3, 3]
        hull = pts[ConvexHull(pts[:, :2]).vertices, :2]
        out.append((hull, float(pts[:, 2].min()), float(pts[:, 2].max())))
    return out


def cells_touching(poly: np.ndarray, centers: np.ndarray, half: float, grow: float = 0.0) -> np.ndarray:
    """Which grid cells (squares of half side ``half`` at ``centers`` (..., 2)) touch a CCW convex
    polygon whose edges are pushed out by ``grow``: the separating-axis test over the polygon's
    edge normals and the square's two axes (exact for convex shapes; the pushed-out polygon
    contains the polygon grown by ``grow`` in every direction)."""
    ok = np.ones(centers.shape[:-1], bool)
    lo, hi = poly.min(axis=0) - grow, poly.max(axis=0) + grow
    for a in range(2):
        ok &= (centers[..., a] + half >= lo[a]) & (centers[..., a] - half <= hi[a])
    n = len(poly)
    for i in range(n):
        e = poly[(i + 1) % n] - poly[i]
        nrm = np.array([e[1], -e[0]]) / np.linalg.norm(e)  # outward for CCW
        ok &= (centers - poly[i]) @ nrm - half * (abs(nrm[0]) + abs(nrm[1])) <= grow
    return ok


def swept_samples(twist: np.ndarray, reach: float, step: float) -> np.ndarray:
    """Poses (M, 3) along a constant body twist over unit time from the identity, end included,
    spaced so that no point within ``reach`` of the origin moves more than ``step`` between them."""
    motion = float(np.hypot(twist[0], twist[1]) + abs(twist[2]) * reach)
    n = max(1, int(np.ceil(motion / step)))
    return se2_exp(twist, np.linspace(0.0, 1.0, n + 1))


def swept_kernel(polys, samples: np.ndarray, th0: float, res: float, P: int, grow: float) -> np.ndarray:
    """Cells (2P+1, 2P+1), relative to the start cell, touched by the object's top-view polygons
    ``polys`` (object frame, CCW) at poses ``samples`` (relative to a start at the origin with
    heading th0), each grown by ``grow`` (:func:`cells_touching`'s test, in one numba kernel)."""
    return _swept_packed(_packed(polys), np.ascontiguousarray(samples, float), th0, res, P, grow)


def _swept_packed(packed, samples: np.ndarray, th0: float, res: float, P: int, grow: float) -> np.ndarray:
    """:func:`swept_kernel` of polygons already packed (:func:`_packed`)."""
    ker = np.zeros((2 * P + 1, 2 * P + 1), np.bool_)
    _swept_kernel(*packed, samples, th0, res, P, grow, ker)
    return ker


@njit(cache=True)
def _swept_kernel(polys, nv, samples, th0, res, P, grow, ker):
    half = 0.5 * res
    c0, s0 = np.cos(th0), np.sin(th0)
    W = np.empty((polys.shape[1], 2))
    for m in range(samples.shape[0]):
        x, y, th = samples[m, 0], samples[m, 1], samples[m, 2]
        c, s = np.cos(th0 + th), np.sin(th0 + th)
        tx = c0 * x - s0 * y
        ty = s0 * x + c0 * y
        for q in range(polys.shape[0]):
            n = nv[q]
            lox, loy, hix, hiy = 1e9, 1e9, -1e9, -1e9
            for v in range(n):
                px, py = polys[q, v, 0], polys[q, v, 1]
                W[v, 0] = c * px - s * py + tx
                W[v, 1] = s * px + c * py + ty
                lox = min(lox, W[v, 0])
                hix = max(hix, W[v, 0])
                loy = min(loy, W[v, 1])
                hiy = max(hiy, W[v, 1])
            i0 = max(0, int(np.floor((lox - grow - half) / res)) + P)
            i1 = min(2 * P, int(np.ceil((hix + grow + half) / res)) + P)
            j0 = max(0, int(np.floor((loy - grow - half) / res)) + P)
            j1 = min(2 * P, int(np.ceil((hiy + grow + half) / res)) + P)
            for i in range(i0, i1 + 1):
                cx = (i - P) * res
                if cx + half < lox - grow or cx - half > hix + grow:
                    continue
                for j in range(j0, j1 + 1):
                    if ker[i, j]:
                        continue
                    cy = (j - P) * res
                    if cy + half < loy - grow or cy - half > hiy + grow:
                        continue
                    ok = True
                    for v in range(n):
                        ex = W[(v + 1) % n, 0] - W[v, 0]
                        ey = W[(v + 1) % n, 1] - W[v, 1]
                        ln = np.sqrt(ex * ex + ey * ey)
                        nx, ny = ey / ln, -ex / ln  # outward for CCW
                        if (cx - W[v, 0]) * nx + (cy - W[v, 1]) * ny - half * (abs(nx) + abs(ny)) > grow:
                            ok = False
                            break
                    if ok:
                        ker[i, j] = True


def _packed(polys) -> tuple[np.ndarray, np.ndarray]:
    """Convex polygons as one zero-padded array (Q, V, 2) and their vertex counts (Q,)."""
    V = max((len(p) for p in polys), default=1)
    arr = np.zeros((len(polys), V, 2))
    nv = np.zeros(len(polys), np.int64)
    for i, p in enumerate(polys):
        arr[i, : len(p)] = p
        nv[i] = len(p)
    return arr, nv


def _obstacles(polys) -> tuple:
    """Obstacle polygons for :func:`_sat_blocked`: packed (:func:`_packed`) with their edges'
    outward normals and supports (:func:`_edge_supports`), and the centres (O, 2) and radii (O,) of
    circles about their vertices' mean that contain them."""
    arr, nv = _packed(polys)
    centres = np.array([p.mean(axis=0) for p in polys]).reshape(-1, 2)
    radii = np.array([np.linalg.norm(p - c, axis=1).max() for p, c in zip(polys, centres, strict=True)])
    return (arr, nv, *_edge_supports(arr, nv), centres, radii.reshape(-1))


def _edge_supports(arr: np.ndarray, nv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Of packed CCW convex polygons (Q, V, 2): each edge's unit outward normal (Q, V, 2) and the
    polygon's support along it (its largest vertex projection), (Q, V). A degenerate edge (shorter
    than 1e-12) gets a zero normal and an infinite support, so that it never separates anything."""
    normals = np.zeros_like(arr)
    tops = np.full(arr.shape[:2], np.inf)
    for q, n in enumerate(nv):
        P = arr[q, :n]
        e = np.roll(P, -1, axis=0) - P
        ln = np.linalg.norm(e, axis=1)
        ok = ln >= 1e-12
        nrm = np.zeros_like(e)
        nrm[ok] = np.column_stack([e[ok, 1], -e[ok, 0]]) / ln[ok, None]
        normals[q, :n] = nrm
        tops[q, :n] = np.where(ok, (nrm @ P.T).max(axis=1), np.inf)
    return normals, tops


TIE = 1e-9  # m: a gap from supports this close to the clearance is measured again vertex by vertex


@njit(cache=True)
def _sat_gap(A, na, An, At, B, nb, Bn, Bt) -> float:
    """The largest separation of CCW convex polygons A and B along their edge normals (negative
    where they overlap along every one), given each one's edge normals and supports along them
    (An, At; Bn, Bt: :func:`_edge_supports`, in the same frame as the vertices). It never exceeds
    their Euclidean distance: a projection shortens every segment between them."""
    best = -1e18
    for flip in range(2):
        N, T, Q, nq, npn = (An, At, B, nb, na) if flip == 0 else (Bn, Bt, A, na, nb)
        for i in range(npn):
            nx, ny = N[i, 0], N[i, 1]
            low = 1e18
            for v in range(nq):
                low = min(low, Q[v, 0] * nx + Q[v, 1] * ny)
            best = max(best, low - T[i])
    return best


@njit(cache=True)
def _sat_gap_vertices(A, na, B, nb) -> float:
    """:func:`_sat_gap` from the placed vertices alone, each support their largest projection (a
    pair of polygons whose gap is within TIE of the clearance: a distance exactly at it, on the
    lattice's grid, decided by this arithmetic's rounding as ever)."""
    best = -1e18
    for flip in range(2):
        P, npn, Q, nq = (A, na, B, nb) if flip == 0 else (B, nb, A, na)
        for i in range(npn):
            ex = P[(i + 1) % npn, 0] - P[i, 0]
            ey = P[(i + 1) % npn, 1] - P[i, 1]
            ln = np.sqrt(ex * ex + ey * ey)
            if ln < 1e-12:
                continue
            nx, ny = ey / ln, -ex / ln  # outward for CCW
            top = -1e18
            for v in range(npn):
                top = max(top, P[v, 0] * nx + P[v, 1] * ny)
            low = 1e18
            for v in range(nq):
                low = min(low, Q[v, 0] * nx + Q[v, 1] * ny)
            best = max(best, low - top)
    return best


@njit(cache=True)
def _sat_blocked(nodes, polys, nv, pn, pt, samples, th0, obst, ov, on, ot, oc, orad, grow):
    """For each start node (N, 2): whether the polygons ``polys`` (Q, V, 2; object frame, CCW;
    their edge normals ``pn`` and supports ``pt``), at any of the poses ``samples`` (relative to the
    node with heading th0), have a separating-axis gap of at most ``grow`` to any obstacle polygon
    ``obst`` (O, W, 2; table frame, CCW; normals ``on``, supports ``ot``): the exact test behind the
    lattice's cell correlation (a gap above ``grow`` proves the distance is). The obstacles'
    bounding circles (centres ``oc``, radii ``orad``) reject most pairs before it. A polygon's
    normals turn with it and its supports shift by the normal's projection of its translation."""
    out = np.zeros(nodes.shape[0], np.bool_)
    c0, s0 = np.cos(th0), np.sin(th0)
    Q = polys.shape[0]
    W = np.empty((polys.shape[1], 2))
    Wn = np.empty((polys.shape[1], 2))
    Wt = np.empty(polys.shape[1])
    # each polygon's bounding circle about its vertices' mean (turning and shifting with it)
    mid = np.zeros((Q, 2))
    rad = np.zeros(Q)
    for q in range(Q):
        k = nv[q]
        for v in range(k):
            mid[q, 0] += polys[q, v, 0] / k
            mid[q, 1] += polys[q, v, 1] / k
        for v in range(k):
            rad[q] = max(rad[q], np.hypot(polys[q, v, 0] - mid[q, 0], polys[q, v, 1] - mid[q, 1]))
    for n in range(nodes.shape[0]):
        hit = False
        for m in range(samples.shape[0]):
            x, y, th = samples[m, 0], samples[m, 1], samples[m, 2]
            c, s = np.cos(th0 + th), np.sin(th0 + th)
            tx = nodes[n, 0] + c0 * x - s0 * y
            ty = nodes[n, 1] + s0 * x + c0 * y
            for q in range(Q):
                k = nv[q]
                cx = c * mid[q, 0] - s * mid[q, 1] + tx
                cy = s * mid[q, 0] + c * mid[q, 1] + ty
                placed = False
                for o in range(obst.shape[0]):
                    if np.hypot(cx - oc[o, 0], cy - oc[o, 1]) > rad[q] + orad[o] + grow + TIE:
                        continue
                    if not placed:  # this pose's vertices, normals and supports, once
                        for v in range(k):
                            px, py = polys[q, v, 0], polys[q, v, 1]
                            W[v, 0] = c * px - s * py + tx
                            W[v, 1] = s * px + c * py + ty
                            ux, uy = pn[q, v, 0], pn[q, v, 1]
                            Wn[v, 0] = c * ux - s * uy
                            Wn[v, 1] = s * ux + c * uy
                            Wt[v] = pt[q, v] + Wn[v, 0] * tx + Wn[v, 1] * ty
                        placed = True
                    gap = _sat_gap(W, k, Wn, Wt, obst[o], ov[o], on[o], ot[o])
                    if abs(gap - grow) <= TIE:  # a tie up to rounding: decided as the vertices give it
                        gap = _sat_gap_vertices(W, k, obst[o], ov[o])
                    if gap <= grow:
                        hit = True
                        break
                if hit:
                    break
            if hit:
                break
        out[n] = hit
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


@storable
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
    contact: object = None  # the hand's PushContact (pregrasp.push.contact)
    hand_clear: np.ndarray | None = None  # (nx + 2 pad, ny + 2 pad) top view: the hand fits here
    pad: int = 0
    removed: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    # derived data shared by the lattice and its edge-removed copies (the object checks)
    memo: dict = field(default_factory=dict, compare=False, repr=False)
    _graph: sparse.csr_matrix | None = None
    _order: np.ndarray | None = None  # edges sorted by (u, v), for lookups
    _keys: np.ndarray | None = None

    def __getstate__(self) -> dict:
        """Pickled without its derived data (the memo's object checks, the graph and lookups: each
        rebuilt on first use), as the artefact cache stores it."""
        st = dict(self.__dict__)
        st.update(memo={}, _graph=None, _order=None, _keys=None)
        return st

    def consistent(self) -> bool:
        """Whether the arrays have the shapes the lattice's own sizes give (a stored lattice is
        tested so before it is used: :mod:`pregrasp.cache`)."""
        K, nx, ny = self.K, self.nx, self.ny
        E = len(self.edge_u)
        return (
            isinstance(self.options, PushOptions)
            and isinstance(self.model, PushModel)
            and all(isinstance(p, Primitive) for p in self.primitives)
            and all(len(a) == E and a.ndim == 1 for a in (self.edge_v, self.edge_cost, self.edge_prim))
            and self.free_object.shape == (K, nx, ny)
            and self.hand_free.shape == (K, 4, nx, ny)
            and np.shape(self.T_world_table) == (4, 4)
            and (
                E == 0
                or (
                    0 <= min(self.edge_u.min(), self.edge_v.min())
                    and max(self.edge_u.max(), self.edge_v.max()) < self.n_nodes
                    and 0 <= self.edge_prim.min()
                    and self.edge_prim.max() < len(self.primitives)
                )
            )
        )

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

    def graph(self, extra_node: bool = True) -> sparse.csr_matrix:
        """The lattice as a sparse matrix of edge costs (the cheapest edge per node pair), with one
        more node (index n_nodes, no edges yet) for a virtual source."""
        if self._graph is None:
            # the edges sorted by (u, v, cost) once, shared with the edge-removed copies
            order = self.memo.get("edge_order")
            if order is None:
                order = self.memo["edge_order"] = np.lexsort((self.edge_cost, self.edge_v, self.edge_u))
            keep = np.ones(len(self.edge_u), bool)
            keep[self.removed] = False
            order = order[keep[order]]
            u, v, c = self.edge_u[order], self.edge_v[order], self.edge_cost[order]
            first = np.ones(len(u), bool)
            first[1:] = (u[1:] != u[:-1]) | (v[1:] != v[:-1])
            n = self.n_nodes + 1
            indptr = np.concatenate([[0], np.cumsum(np.bincount(u[first], minlength=n))])
            self._graph = sparse.csr_matrix((c[first], v[first], indptr), shape=(n, n))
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
    """Reach of a hand pose for an arm with a spherical wrist: the wrist centre sits at a fixed point
    of the tool frame, and its distance r from the shoulder centre lies in a range set by the
    joints before the wrist.

    :meth:`necessary` is a necessary condition (a pose it rejects has no IK solution): r within
    [r_lo, r_hi], the extremes of r found by sampling the joint limits and then refining the best
    samples by bounded local optimization, widened by ``SLACK``. :meth:`reachable` is the
    lattice's *preference*, deliberately stricter: r at least ``margin`` inside the sampled range,
    so pushes are not planned at the very edge of the arm's reach, where IK is poorly conditioned
    and the arm cannot follow a push."""

    SLACK = 1e-3  # m: beyond the refined extremes of r

    p_tool_wrist: np.ndarray  # wrist centre in the tool frame
    shoulder: np.ndarray  # world
    r_min: float  # sampled extremes of r
    r_max: float
    r_lo: float = 0.0  # bounds of r (refined extremes, widened by SLACK)
    r_hi: float = np.inf

    @classmethod
    def of(cls, chain, samples: int = 4000, seed: int = 0) -> WristReach | None:
        from scipy.optimize import minimize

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

        def dist(x):
            Fx = chain.link_poses(x[None])[0]
            return float(np.linalg.norm(Fx[chain.joint_frame[-1], :3, 3] - shoulder))

        bounds = list(zip(chain.lower, chain.upper, strict=True))
        extremes = []
        for sign, order in ((1.0, np.argsort(r)), (-1.0, np.argsort(-r))):
            best = sign * r[order[0]]
            for i in order[:4]:  # refine from the best samples
                res = minimize(lambda x, s=sign: s * dist(x), q[i], bounds=bounds, method="L-BFGS-B")
                best = min(best, float(res.fun))
            extremes.append(sign * best)
        r_lo, r_hi = extremes
        return cls(
            local[0], shoulder, float(r.min()), float(r.max()), max(0.0, r_lo - cls.SLACK), r_hi + cls.SLACK
        )

    def radius(self, T_world_tool: np.ndarray) -> np.ndarray:
        w = T_world_tool[..., :3, :3] @ self.p_tool_wrist + T_world_tool[..., :3, 3]
        return np.linalg.norm(w - self.shoulder, axis=-1)

    def necessary(self, T_world_tool: np.ndarray) -> np.ndarray:
        """False only for hand poses no configuration reaches (r outside [r_lo, r_hi])."""
        r = self.radius(T_world_tool)
        return (r >= self.r_lo) & (r <= self.r_hi)

    def reachable(self, T_world_tool: np.ndarray, margin: float = 0.02) -> np.ndarray:
        """The lattice's preference: r at least ``margin`` inside the sampled range (see the class)."""
        r = self.radius(T_world_tool)
        return (r >= self.r_min + margin) & (r <= self.r_max - margin)


def _correlator(occ: np.ndarray, P: int, nx: int, ny: int):
    """A function mapping a (2P+1, 2P+1) kernel to the (nx, ny) map of node cells where the kernel,
    centred on the node, shares a cell with ``occ`` (the occupancy grid padded by P on each side).
    The occupancy's FFT is computed once."""
    from scipy import fft

    shape = (occ.shape[0] + 2 * P, occ.shape[1] + 2 * P)
    shape = (fft.next_fast_len(shape[0], real=True), fft.next_fast_len(shape[1], real=True))
    # single precision: the correlation counts shared cells (integers), and float32's FFT error,
    # about eps * log2(n) * |occ| |ker| < 1e-2 for these grids (2e-4 seen on the shipped scenes),
    # cannot move a count across 0.5
    F = fft.rfft2(occ.astype(np.float32), shape)

    def hits(ker: np.ndarray) -> np.ndarray:
        # correlation = convolution with the flipped kernel; node (i, j) sits at padded (P+i, P+j)
        full = fft.irfft2(F * fft.rfft2(ker[::-1, ::-1].astype(np.float32), shape), shape)
        return full[2 * P : 2 * P + nx, 2 * P : 2 * P + ny] > 0.5

    return hits


def hand_footprints(contact, robot, arm, obj) -> list[tuple[np.ndarray, float, float]]:
    """Per pushed side, the pushing hand's top view at its contact, in the object frame: the
    convex hull of every hand body (boxes' corners, hulls' vertices, cylinders' rims, spheres'
    equators, widened to circumscribe them), and the hand's lowest and highest z above the table."""
    from .contact import face_frames, hand_bodies

    n = 16
    ring = np.stack(
        [
            np.cos(np.linspace(0, 2 * np.pi, n, endpoint=False)),
            np.sin(np.linspace(0, 2 * np.pi, n, endpoint=False)),
        ],
        1,
    )
    ring /= np.cos(np.pi / n)  # the polygon circumscribes the circle
    out = []
    for side in range(4):
        T_obj_tool = face_frames(obj.footprint, np.zeros((1, 3)), [side])[0] @ contact.T_face_tool
        pts = []
        for _, g, T_tool_body in hand_bodies(robot, arm):
            T = T_obj_tool @ T_tool_body
            if hasattr(g, "halfSide"):
                h = np.asarray(g.halfSide)
                loc = np.array(
                    [[x, y, z] for x in (-h[0], h[0]) for y in (-h[1], h[1]) for z in (-h[2], h[2])]
                )
            elif hasattr(g, "points"):  # a mesh's hull: its vertices
                loc = np.asarray(g.points())
            elif hasattr(g, "halfLength"):
                rim = np.column_stack([g.radius * ring, np.zeros(n)])
                loc = np.concatenate([rim + [0, 0, -g.halfLength], rim + [0, 0, g.halfLength]])
            else:
                r = g.radius
                loc = np.concatenate([np.column_stack([r * ring, np.zeros(n)]), [[0, 0, -r], [0, 0, r]]])
            # a rotated circle's top view is an ellipse inside its rim polygon's hull; the rim's
            # points, circumscribed, bound it in every direction
            pts.append(loc @ T[:3, :3].T + T[:3, 3])
        P = np.concatenate(pts)
        hull = P[ConvexHull(P[:, :2]).vertices, :2]
        out.append((hull, float(P[:, 2].min()), float(P[:, 2].max())))
    return out


def build_lattice(scene: Scene, options: PushOptions | None = None, chains=()) -> PushLattice:
    """Build the push lattice of a scene's object on its table (obstacles and shelf included).

    The hand's contact is the scene arm's own (:func:`~pregrasp.push.contact.derive_push_contact`);
    the hand's top view at that contact (:func:`hand_footprints`) sweeps with the object and is
    checked like it, against every obstacle it could meet at its height. With ``chains`` (the
    pushing arms, placed, each carrying the scene arm's hand), hand placements no one of them can
    reach by the :class:`WristReach` test are excluded too, so that u_R* only counts pushes some
    arm can make (a bimanual robot's edge is usable when either arm's hand can take its contact)."""
    from .contact import push_contact

    opts = options or PushOptions()
    obj = scene.obj
    res = opts.resolution
    arm = scene.chain()
    contact = push_contact(scene.robot, arm, obj)
    h = contact.halfwidth if opts.contact_halfwidth is None else opts.contact_halfwidth
    model = PushModel.for_rectangle(obj.footprint, obj.mu_finger, h)
    prims = build_primitives(model, opts)
    g = _Grid.over(scene, opts, prims, hand_footprints(contact, scene.robot, arm, obj))
    hand_clear = ndimage.distance_transform_edt(~g.occ_disk, sampling=res) > opts.hand_radius
    free_object, hand_free, hand_own = _free_poses(scene, opts, g, contact, chains)
    us, vs, cs, ps = _edges(prims, opts, g, free_object, hand_free, hand_own)
    return PushLattice(
        scene.name,
        opts,
        model,
        g.x0,
        g.y0,
        g.nx,
        g.ny,
        prims,
        us,
        vs,
        cs,
        ps,
        free_object,
        hand_free,
        scene.table.T_world_table,
        contact=contact,
        hand_clear=hand_clear,
        pad=g.pad,
    )


@dataclass
class _Grid:
    """The lattice's node grid over the table top (nx x ny nodes from (x0, y0), table frame), the
    padded cell grid around it where obstacles are rasterized (occupancy of the object's, the
    hand's and the hand's contact disk's heights), the correlators that find the swept shapes'
    hits, the object's and the hands' top views, and the table's stable inset."""

    x0: float
    y0: float
    res: float
    nx: int
    ny: int
    pad: int
    NX: np.ndarray  # (nx, ny) node x, table frame
    NY: np.ndarray
    occ_disk: np.ndarray
    hits: object  # kernel -> (nx, ny) bool: the swept object's cells meet an obstacle's (broad phase)
    hits_hand: object
    # the obstacles the object can meet: polygons (O, W, 2), vertex counts (O,), their edges'
    # normals (O, W, 2) and supports (O, W), and their bounding circles' centres (O, 2) and radii
    # (O,) (:func:`_obstacles`)
    obst_obj: tuple
    obst_hand: tuple  # ... and the hand
    # the top views that move: "object" its polygons, each side's index the hand's there; packed
    # (:func:`_packed`) with their edges' normals and supports (:func:`_edge_supports`), once
    moving: dict
    reach: float  # the object's farthest point from its origin
    hands: list  # hand_footprints: per side (polygon, z low, z high)
    half_top: np.ndarray
    com: np.ndarray

    @classmethod
    def over(cls, scene: Scene, opts: PushOptions, prims, hands) -> _Grid:
        res = opts.resolution
        Lx, Ly = scene.table.size
        nx, ny = int(np.floor(Lx / res)), int(np.floor(Ly / res))
        x0, y0 = -Lx / 2 + res / 2, -Ly / 2 + res / 2
        polys_info = _convex_polygons_2d(scene.obj.shapes(np.eye(4)), np.eye(4))
        polys_obj = [p[0] for p in polys_info]
        obj_height = max(p[2] for p in polys_info)
        reach = max(np.linalg.norm(p, axis=1).max() for p in polys_obj)
        longest = max((pr.length for pr in prims), default=0.0)
        grow = opts.clearance + 0.5 * opts.sweep_step
        hand_reach = max(np.linalg.norm(h[0], axis=1).max() for h in hands)
        P = int(np.ceil((max(reach, hand_reach) + longest + grow + 2 * res) / res))
        gx = x0 + (np.arange(nx + 2 * P) - P) * res
        gy = y0 + (np.arange(ny + 2 * P) - P) * res
        GX, GY = np.meshgrid(gx, gy, indexing="ij")
        G = np.stack([GX, GY], -1)
        static = list(scene.obstacles) + (list(scene.shelf.boxes) if scene.shelf else [])
        occ_obj, occ_hand, occ_disk = (np.zeros(GX.shape, bool) for _ in range(3))
        hand_lo, hand_hi = min(h[1] for h in hands), max(h[2] for h in hands)
        near_obj, near_hand = [], []
        for poly, zlo, zhi in _convex_polygons_2d(static, inverse(scene.table.T_world_table)):
            if zhi <= 1e-6:
                continue  # entirely below the table top
            if zlo < obj_height:
                occ_obj |= cells_touching(poly, G, res / 2)
                near_obj.append(poly)
            if zhi > hand_lo and zlo < hand_hi:  # the hand meets it at some height
                occ_hand |= cells_touching(poly, G, res / 2)
                near_hand.append(poly)
            if zlo < opts.hand_height:
                occ_disk |= _inside_convex(poly, G, res / 2)
        NX, NY = np.meshgrid(x0 + np.arange(nx) * res, y0 + np.arange(ny) * res, indexing="ij")
        return cls(
            x0,
            y0,
            res,
            nx,
            ny,
            P,
            NX,
            NY,
            occ_disk,
            _correlator(occ_obj, P, nx, ny),
            _correlator(occ_hand, P, nx, ny),
            _obstacles(near_obj),
            _obstacles(near_hand),
            {
                key: (*packed, *_edge_supports(*packed))
                for key, packed in [("object", _packed(polys_obj))]
                + [(side, _packed([h[0]])) for side, h in enumerate(hands)]
            },
            reach,
            hands,
            np.asarray(scene.table.size) / 2 - opts.stability_margin,
            np.asarray(scene.obj.com, float),
        )

    def blocked(self, shape, samples: np.ndarray, th0: float, grow: float, where=None):
        """The start nodes (nx, ny) from which the top view ``shape`` (:attr:`moving`'s key:
        "object", or a side's index for the hand pushing there), at poses ``samples`` relative to
        (0, 0, th0), comes within ``grow`` of an obstacle it can meet: the cell correlation's hits,
        each then tested exactly (:func:`_sat_blocked`). ``where``: only these nodes matter
        (others are returned False)."""
        hand = shape != "object"
        polys, nv, normals, supports = self.moving[shape]
        samples = np.ascontiguousarray(samples, float)
        hit = (self.hits_hand if hand else self.hits)(
            _swept_packed((polys, nv), samples, th0, self.res, self.pad, grow)
        )
        if where is not None:
            hit &= where
        ix, iy = np.nonzero(hit)
        if len(ix):
            nodes = np.column_stack([self.NX[ix, iy], self.NY[ix, iy]])
            hit[ix, iy] = _sat_blocked(
                nodes,
                polys,
                nv,
                normals,
                supports,
                samples,
                th0,
                *(self.obst_hand if hand else self.obst_obj),
                grow,
            )
        return hit

    def stable(self, offsets: np.ndarray) -> np.ndarray:
        """Start nodes from which every centre-of-mass offset (M, 2) stays over the table's inset."""
        lo, hi = offsets.min(axis=0), offsets.max(axis=0)
        h = self.half_top
        return (
            (self.NX + lo[0] >= -h[0])
            & (self.NX + hi[0] <= h[0])
            & (self.NY + lo[1] >= -h[1])
            & (self.NY + hi[1] <= h[1])
        )

    def com_offsets(self, samples: np.ndarray, th0: float) -> np.ndarray:
        """The centre of mass's offsets (M, 2) from a node over poses ``samples`` relative to (0, 0, th0)."""
        c0, s0 = np.cos(th0), np.sin(th0)
        c, s = np.cos(th0 + samples[:, 2]), np.sin(th0 + samples[:, 2])
        com = self.com
        cx = samples[:, 0] * c0 - samples[:, 1] * s0 + c * com[0] - s * com[1]
        cy = samples[:, 0] * s0 + samples[:, 1] * c0 + s * com[0] + c * com[1]
        return np.stack([cx, cy], 1)


def _free_poses(scene: Scene, opts: PushOptions, g: _Grid, contact, chains) -> tuple[np.ndarray, ...]:
    """Per heading and node: the object fits (clearance included) and is stable, (K, nx, ny); per
    side the hand at its contact is clear (and, with ``chains``, within one arm's reach), (K, 4,
    nx, ny); and the same within the first arm's reach."""
    from .contact import push_hand_frames

    K = opts.headings
    free_object = np.zeros((K, g.nx, g.ny), bool)
    hand_free = np.zeros((K, 4, g.nx, g.ny), bool)
    hand_own = np.zeros_like(hand_free)
    reach_tests = [r for r in (WristReach.of(c) for c in chains) if r is not None]
    rest = np.zeros((1, 3))
    for k in range(K):
        th = 2 * np.pi * k / K
        free_object[k] = ~g.blocked("object", rest, th, opts.clearance) & g.stable(g.com_offsets(rest, th))
        for side in range(4):
            hand_free[k, side] = ~g.blocked(side, rest, th, opts.clearance)
            if reach_tests:
                cells = np.stack([g.NX.ravel(), g.NY.ravel(), np.full(g.NX.size, th)], 1)
                T = scene.table.T_world_table @ push_hand_frames(
                    contact, cells, np.full(g.NX.size, side), scene.obj
                )
                reached = np.stack([r.reachable(T).reshape(g.nx, g.ny) for r in reach_tests])
                hand_own[k, side] = hand_free[k, side] & reached[0]
                hand_free[k, side] &= reached.any(axis=0)
            else:
                hand_own[k, side] = hand_free[k, side]
    return free_object, hand_free, hand_own


def _edges(prims, opts: PushOptions, g: _Grid, free_object, hand_free, hand_own):
    """Every primitive from every start node at once: the edges (u, v, cost, primitive) whose
    object and hand sweep clear of obstacles, stable, the hand clear at every sample, ending on
    the grid. An edge the first arm cannot take at every sample (``hand_own``) costs
    ``other_arm_cost`` more per metre."""
    K = opts.headings
    nx, ny = g.nx, g.ny
    grow = opts.clearance + 0.5 * opts.sweep_step
    us, vs, cs, ps = [], [], [], []
    IX, IY = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    for pi, pr in enumerate(prims):
        th0 = pr.k * 2 * np.pi / K
        samples = swept_samples(pr.twist, g.reach, opts.sweep_step)
        valid = free_object[pr.k] & hand_free[pr.k, pr.side] & g.stable(g.com_offsets(samples, th0))
        if not valid.any():
            continue
        valid &= ~g.blocked("object", samples, th0, grow, where=valid)
        if not valid.any():
            continue
        valid &= ~g.blocked(pr.side, samples, th0, grow, where=valid)
        own = hand_own[pr.k, pr.side]
        for dx, dy, kk in pr.samples:
            valid = valid & _shifted(hand_free[kk, pr.side], dx, dy)
            own = own & _shifted(hand_own[kk, pr.side], dx, dy)
        ix, iy = IX[valid], IY[valid]
        end_ok = (
            (ix + pr.dcell[0] >= 0)
            & (ix + pr.dcell[0] < nx)
            & (iy + pr.dcell[1] >= 0)
            & (iy + pr.dcell[1] < ny)
        )
        ix, iy = ix[end_ok], iy[end_ok]
        if not len(ix):
            continue
        us.append((ix * ny + iy) * K + pr.k)
        vs.append(((ix + pr.dcell[0]) * ny + (iy + pr.dcell[1])) * K + (pr.k + pr.dk) % K)
        cs.append(pr.length * (1.0 + opts.other_arm_cost * ~own[ix, iy]))
        ps.append(np.full(len(ix), pi))

    def cat(a, dt):
        return np.concatenate(a) if a else np.zeros(0, dt)

    return cat(us, np.int64), cat(vs, np.int64), cat(cs, float), cat(ps, np.int64)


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
