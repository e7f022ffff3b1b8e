"""The static collision world: signed distance and gradient for batches of points.

Box primitives are exact (the closed-form box SDF). Any other geometry (cylinders, compound
objects) is rasterized into a voxel field whose signed distance comes from scipy's Euclidean
distance transform and is read by trilinear interpolation (its gradient is the interpolant's own,
so value and gradient agree to finite differences). The world's distance is the minimum of both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import ndimage

from ..interp import trilerp

BIG = 1e3  # distance reported when the world is empty


@njit(cache=True, inline="always")
def _box_eval(R, t, h, b, px, py, pz, out):
    """Exact signed distance of one point to box b; out = (d, gx, gy, gz) in world axes."""
    dx = px - t[b, 0]
    dy = py - t[b, 1]
    dz = pz - t[b, 2]
    lx = R[b, 0, 0] * dx + R[b, 1, 0] * dy + R[b, 2, 0] * dz
    ly = R[b, 0, 1] * dx + R[b, 1, 1] * dy + R[b, 2, 1] * dz
    lz = R[b, 0, 2] * dx + R[b, 1, 2] * dy + R[b, 2, 2] * dz
    sx = 1.0 if lx >= 0.0 else -1.0
    sy = 1.0 if ly >= 0.0 else -1.0
    sz = 1.0 if lz >= 0.0 else -1.0
    qx = abs(lx) - h[b, 0]
    qy = abs(ly) - h[b, 1]
    qz = abs(lz) - h[b, 2]
    ox = qx if qx > 0.0 else 0.0
    oy = qy if qy > 0.0 else 0.0
    oz = qz if qz > 0.0 else 0.0
    o2 = ox * ox + oy * oy + oz * oz
    if o2 > 0.0:  # outside: distance to the nearest surface point
        d = np.sqrt(o2)
        inv = 1.0 / d
        glx = sx * ox * inv
        gly = sy * oy * inv
        glz = sz * oz * inv
    elif qx >= qy and qx >= qz:  # inside: distance to the nearest face (negative)
        d = qx
        glx, gly, glz = sx, 0.0, 0.0
    elif qy >= qz:
        d = qy
        glx, gly, glz = 0.0, sy, 0.0
    else:
        d = qz
        glx, gly, glz = 0.0, 0.0, sz
    out[0] = d
    out[1] = R[b, 0, 0] * glx + R[b, 0, 1] * gly + R[b, 0, 2] * glz
    out[2] = R[b, 1, 0] * glx + R[b, 1, 1] * gly + R[b, 1, 2] * glz
    out[3] = R[b, 2, 0] * glx + R[b, 2, 1] * gly + R[b, 2, 2] * glz


@njit(cache=True, fastmath=True)
def box_sdf_kernel(points, R, t, h, d_out, g_out):
    """Signed distance (P,) and world gradient (P, 3) of points (P, 3) to the union of B boxes.

    Box b: centre t[b], axes R[b] (columns), half extents h[b]. Exact inside and outside.
    Two passes: a branch-free, box-major pass (which the compiler vectorizes) finds each point's
    nearest box; the gradient is then evaluated for that box only.
    """
    P = points.shape[0]
    B = R.shape[0]
    xs = np.ascontiguousarray(points[:, 0])
    ys = np.ascontiguousarray(points[:, 1])
    zs = np.ascontiguousarray(points[:, 2])
    arg = np.zeros(P, np.int64)
    for i in range(P):
        d_out[i] = BIG
    for b in range(B):
        r00, r01, r02 = R[b, 0, 0], R[b, 0, 1], R[b, 0, 2]
        r10, r11, r12 = R[b, 1, 0], R[b, 1, 1], R[b, 1, 2]
        r20, r21, r22 = R[b, 2, 0], R[b, 2, 1], R[b, 2, 2]
        tx, ty, tz = t[b, 0], t[b, 1], t[b, 2]
        hx, hy, hz = h[b, 0], h[b, 1], h[b, 2]
        for i in range(P):
            dx = xs[i] - tx
            dy = ys[i] - ty
            dz = zs[i] - tz
            qx = abs(r00 * dx + r10 * dy + r20 * dz) - hx
            qy = abs(r01 * dx + r11 * dy + r21 * dz) - hy
            qz = abs(r02 * dx + r12 * dy + r22 * dz) - hz
            ox = max(qx, 0.0)
            oy = max(qy, 0.0)
            oz = max(qz, 0.0)
            d = np.sqrt(ox * ox + oy * oy + oz * oz) + min(max(qx, max(qy, qz)), 0.0)
            if d < d_out[i]:
                d_out[i] = d
                arg[i] = b
    res = np.empty(4)
    for i in range(P):
        if B == 0:
            g_out[i, 0] = 0.0
            g_out[i, 1] = 0.0
            g_out[i, 2] = 1.0
            continue
        _box_eval(R, t, h, arg[i], xs[i], ys[i], zs[i], res)
        g_out[i, 0] = res[1]
        g_out[i, 1] = res[2]
        g_out[i, 2] = res[3]


@njit(cache=True)
def trilinear_kernel(points, origin, res, grid, d_out, g_out):
    """Trilinear interpolation of a voxel grid (value at voxel centres) and its gradient.

    Points outside the grid are clamped to it, with the distance to the box added so that the
    value keeps growing away from the field (gradient pointing out of the grid there).
    """
    nx, ny, nz = grid.shape
    n = np.array([nx, ny, nz], np.float64)
    u = np.empty(3)
    e = np.empty(3)
    for i in range(points.shape[0]):
        extra2 = 0.0
        for a in range(3):
            x = (points[i, a] - origin[a]) / res - 0.5
            hi = n[a] - 1.0
            e[a] = 0.0
            if x < 0.0:
                e[a] = x * res
                x = 0.0
            elif x > hi:
                e[a] = (x - hi) * res
                x = hi
            extra2 += e[a] * e[a]
            u[a] = x
        ex = e[0]
        ey = e[1]
        ez = e[2]
        i0 = min(int(u[0]), nx - 2) if nx > 1 else 0
        j0 = min(int(u[1]), ny - 2) if ny > 1 else 0
        k0 = min(int(u[2]), nz - 2) if nz > 1 else 0
        fx = u[0] - i0
        fy = u[1] - j0
        fz = u[2] - k0
        v, dvx, dvy, dvz = trilerp(grid, i0, i0 + 1, j0, j0 + 1, k0, k0 + 1, fx, fy, fz)
        gx = dvx / res if ex == 0.0 else 0.0
        gy = dvy / res if ey == 0.0 else 0.0
        gz = dvz / res if ez == 0.0 else 0.0
        if extra2 > 0.0:
            out_d = np.sqrt(extra2)
            v += out_d
            gx += ex / out_d
            gy += ey / out_d
            gz += ez / out_d
        d_out[i] = v
        g_out[i, 0] = gx
        g_out[i, 1] = gy
        g_out[i, 2] = gz


@dataclass(frozen=True)
class Box:
    """A box primitive: pose T_world_box (centre and axes) and full size (lx, ly, lz)."""

    name: str
    T_world_box: np.ndarray
    size: np.ndarray


@dataclass(frozen=True)
class Cylinder:
    """A cylinder primitive along its local z axis: pose T_world_cyl (centre), radius, length."""

    name: str
    T_world_cyl: np.ndarray
    radius: float
    length: float

    def signed_distance(self, pts: np.ndarray) -> np.ndarray:
        R, t = self.T_world_cyl[:3, :3], self.T_world_cyl[:3, 3]
        loc = (pts - t) @ R
        dr = np.hypot(loc[:, 0], loc[:, 1]) - self.radius
        dz = np.abs(loc[:, 2]) - self.length / 2
        out = np.hypot(np.maximum(dr, 0), np.maximum(dz, 0))
        return out + np.minimum(np.maximum(dr, dz), 0.0)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        r = np.array([self.radius, self.radius, self.length / 2])
        ext = np.abs(self.T_world_cyl[:3, :3]) @ r
        return self.T_world_cyl[:3, 3] - ext, self.T_world_cyl[:3, 3] + ext


class VoxelField:
    """Signed distance on a regular grid (voxel centres), from an exact EDT of an occupancy grid.

    ``origin`` is the grid's lower corner (m), ``resolution`` the voxel size (m).
    """

    def __init__(self, origin: np.ndarray, resolution: float, sdf: np.ndarray):
        self.origin = np.asarray(origin, float)
        self.resolution = float(resolution)
        self.sdf = np.ascontiguousarray(sdf, float)

    @classmethod
    def from_primitives(cls, shapes, resolution: float = 0.01, padding: float = 0.3) -> VoxelField:
        """Rasterize shapes having ``signed_distance(points)`` and ``bounds()`` (occupancy is the
        sign at voxel centres), then take the EDT inside and outside."""
        lo = np.min([s.bounds()[0] for s in shapes], axis=0) - padding
        hi = np.max([s.bounds()[1] for s in shapes], axis=0) + padding
        n = np.maximum(np.ceil((hi - lo) / resolution).astype(int), 2)
        axes = [lo[a] + (np.arange(n[a]) + 0.5) * resolution for a in range(3)]
        pts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        inside = np.zeros(len(pts), bool)
        for s in shapes:
            inside |= s.signed_distance(pts) <= 0.0
        occ = inside.reshape(tuple(n))
        # Distance from each voxel centre to the nearest centre of the other kind, minus half a
        # voxel so that the zero level set lies on the boundary between the two.
        d_out = ndimage.distance_transform_edt(~occ, sampling=resolution)
        d_in = ndimage.distance_transform_edt(occ, sampling=resolution)
        sdf = np.where(occ, -(d_in - 0.5 * resolution), d_out - 0.5 * resolution)
        return cls(lo, resolution, sdf)

    def query(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        points = np.ascontiguousarray(points, float).reshape(-1, 3)
        d = np.empty(len(points))
        g = np.empty((len(points), 3))
        trilinear_kernel(points, self.origin, self.resolution, self.sdf, d, g)
        return d, g


class CollisionWorld:
    """Signed distance of the static scene: exact boxes plus a voxel field for other shapes."""

    def __init__(self, boxes: list[Box] = (), others: list = (), resolution: float = 0.01):
        self.boxes = list(boxes)
        self.others = list(others)
        B = len(self.boxes)
        self._R = np.ascontiguousarray(np.array([b.T_world_box[:3, :3] for b in self.boxes]).reshape(B, 3, 3))
        self._t = np.ascontiguousarray(np.array([b.T_world_box[:3, 3] for b in self.boxes]).reshape(B, 3))
        self._h = np.ascontiguousarray(np.array([b.size / 2 for b in self.boxes]).reshape(B, 3))
        self.voxels = VoxelField.from_primitives(self.others, resolution) if self.others else None

    def distance(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Signed distance (P,) and its gradient (P, 3) at world points (..., 3)."""
        pts = np.ascontiguousarray(points, float).reshape(-1, 3)
        d = np.empty(len(pts))
        g = np.empty((len(pts), 3))
        box_sdf_kernel(pts, self._R, self._t, self._h, d, g)
        if self.voxels is not None:
            dv, gv = self.voxels.query(pts)
            use = dv < d
            d[use] = dv[use]
            g[use] = gv[use]
        return d, g

    def sphere_distances(self, centers: np.ndarray, radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Clearance d = sdf(centre) - r, shape (N, S), and its gradient wrt centres (N, S, 3)."""
        shp = centers.shape[:-1]
        d, g = self.distance(centers)
        return d.reshape(shp) - radii, g.reshape(*shp, 3)


def self_distances(centers: np.ndarray, radii: np.ndarray, pairs: np.ndarray):
    """Clearance between sphere pairs: (N, P) distances |c_a - c_b| - r_a - r_b, and the unit
    vector (N, P, 3) from b to a (the gradient wrt c_a; its negative is the gradient wrt c_b)."""
    diff = centers[:, pairs[:, 0]] - centers[:, pairs[:, 1]]
    dist = np.linalg.norm(diff, axis=-1)
    u = diff / np.maximum(dist, 1e-12)[..., None]
    return dist - radii[pairs[:, 0]] - radii[pairs[:, 1]], u
