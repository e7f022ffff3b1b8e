"""The static collision world: signed distance and gradient for batches of points.

Boxes, balls (spheres) and cylinders are exact (closed-form signed distances). Any other geometry
is rasterized into a voxel field whose signed distance comes from scipy's Euclidean distance
transform and is read by trilinear interpolation (its gradient is the interpolant's own, so value
and gradient agree to finite differences). The world's distance is the minimum over its shapes:
exact outside every shape, and inside the deepest one's (a lower bound where shapes overlap).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import ndimage

from ..interp import trilerp
from ..robot.spheres import SPHERE_TOLERANCE
from ..shapes import BOX, CYLINDER, SPHERE, Mesh, Shape, box_sdf, cylinder_sdf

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


@njit(cache=True, inline="always")
def _box_at(r00, r01, r02, r10, r11, r12, r20, r21, r22, tx, ty, tz, hx, hy, hz, px, py, pz):
    """:func:`pregrasp.shapes.box_sdf` of a world point, the box's axes (columns r.0, r.1, r.2),
    centre and half extents given as scalars (the kernels hoist them out of their point loops)."""
    dx = px - tx
    dy = py - ty
    dz = pz - tz
    return box_sdf(
        r00 * dx + r10 * dy + r20 * dz,
        r01 * dx + r11 * dy + r21 * dz,
        r02 * dx + r12 * dy + r22 * dz,
        hx,
        hy,
        hz,
    )


@njit(cache=True, fastmath=True)
def box_sdf_kernel(points, R, t, h, d_out, g_out):
    """Lower d_out (P,) and g_out (P, 3) to the signed distance and world gradient of points (P, 3)
    to the union of B boxes where that is smaller (initialize d_out to BIG for the boxes alone).

    Box b: centre t[b], axes R[b] (columns), half extents h[b]. Exact inside and outside.
    Two passes: a branch-free, box-major pass (which the compiler vectorizes) finds each point's
    nearest box; the gradient is then evaluated for that box only.
    """
    P = points.shape[0]
    B = R.shape[0]
    if B == 0:
        return
    xs = np.ascontiguousarray(points[:, 0])
    ys = np.ascontiguousarray(points[:, 1])
    zs = np.ascontiguousarray(points[:, 2])
    arg = np.full(P, -1, np.int64)
    best = d_out.copy()
    for b in range(B):
        r00, r01, r02 = R[b, 0, 0], R[b, 0, 1], R[b, 0, 2]
        r10, r11, r12 = R[b, 1, 0], R[b, 1, 1], R[b, 1, 2]
        r20, r21, r22 = R[b, 2, 0], R[b, 2, 1], R[b, 2, 2]
        tx, ty, tz = t[b, 0], t[b, 1], t[b, 2]
        hx, hy, hz = h[b, 0], h[b, 1], h[b, 2]
        for i in range(P):
            d = _box_at(
                r00, r01, r02, r10, r11, r12, r20, r21, r22, tx, ty, tz, hx, hy, hz, xs[i], ys[i], zs[i]
            )
            if d < best[i]:
                best[i] = d
                arg[i] = b
    res = np.empty(4)
    for i in range(P):
        if arg[i] < 0:
            continue
        _box_eval(R, t, h, arg[i], xs[i], ys[i], zs[i], res)
        d_out[i] = res[0]
        g_out[i, 0] = res[1]
        g_out[i, 1] = res[2]
        g_out[i, 2] = res[3]


@njit(cache=True, fastmath=True)
def ball_sdf_kernel(points, c, r, d_out, g_out):
    """Lower d_out, g_out to the exact signed distance to the union of balls (centres c (B, 3),
    radii r (B,)) where that is smaller."""
    P = points.shape[0]
    for b in range(c.shape[0]):
        cx, cy, cz, rb = c[b, 0], c[b, 1], c[b, 2], r[b]
        for i in range(P):
            dx = points[i, 0] - cx
            dy = points[i, 1] - cy
            dz = points[i, 2] - cz
            n = np.sqrt(dx * dx + dy * dy + dz * dz)
            d = n - rb
            if d < d_out[i]:
                d_out[i] = d
                if n > 1e-12:
                    g_out[i, 0] = dx / n
                    g_out[i, 1] = dy / n
                    g_out[i, 2] = dz / n
                else:
                    g_out[i, 0] = 0.0
                    g_out[i, 1] = 0.0
                    g_out[i, 2] = 1.0


@njit(cache=True, fastmath=True)
def cylinder_sdf_kernel(points, R, t, rl, d_out, g_out):
    """Lower d_out, g_out to the exact signed distance to the union of cylinders (axis R[b][:, 2]
    through centre t[b], radius rl[b, 0], half length rl[b, 1]) where that is smaller. A cylinder
    whose bounding sphere is farther than the current d_out is skipped (it cannot be nearer)."""
    P = points.shape[0]
    for b in range(R.shape[0]):
        rad, hl = rl[b, 0], rl[b, 1]
        bound = np.sqrt(rad * rad + hl * hl)
        for i in range(P):
            dx = points[i, 0] - t[b, 0]
            dy = points[i, 1] - t[b, 1]
            dz = points[i, 2] - t[b, 2]
            lb = np.sqrt(dx * dx + dy * dy + dz * dz) - bound
            if lb >= d_out[i]:
                continue
            lx = R[b, 0, 0] * dx + R[b, 1, 0] * dy + R[b, 2, 0] * dz
            ly = R[b, 0, 1] * dx + R[b, 1, 1] * dy + R[b, 2, 1] * dz
            lz = R[b, 0, 2] * dx + R[b, 1, 2] * dy + R[b, 2, 2] * dz
            rho = np.sqrt(lx * lx + ly * ly)
            dr = rho - rad
            sz = 1.0 if lz >= 0.0 else -1.0
            dzz = abs(lz) - hl
            if dr > 0.0 and dzz > 0.0:
                d = np.sqrt(dr * dr + dzz * dzz)
            elif dr > dzz:
                d = dr
            else:
                d = dzz
            if d >= d_out[i]:
                continue
            d_out[i] = d
            ux = lx / rho if rho > 1e-12 else 1.0
            uy = ly / rho if rho > 1e-12 else 0.0
            if dr > 0.0 and dzz > 0.0:
                gx, gy, gz = ux * dr / d, uy * dr / d, sz * dzz / d
            elif dr > dzz:
                gx, gy, gz = ux, uy, 0.0
            else:
                gx, gy, gz = 0.0, 0.0, sz
            g_out[i, 0] = R[b, 0, 0] * gx + R[b, 0, 1] * gy + R[b, 0, 2] * gz
            g_out[i, 1] = R[b, 1, 0] * gx + R[b, 1, 1] * gy + R[b, 1, 2] * gz
            g_out[i, 2] = R[b, 2, 0] * gx + R[b, 2, 1] * gy + R[b, 2, 2] * gz


@njit(cache=True, fastmath=True)
def shapes_sdf_kernel(points, chunk, cap, kind, R, t, h, d_out, g_out):
    """Signed distance (P,) and world gradient (P, 3) of points (P, 3) to the union of S shapes,
    exact where it is below ``cap`` and ``cap`` (gradient +z) elsewhere.

    Shape s: ``kind[s]`` BOX (half extents h[s]), SPHERE: a ball (radius h[s, 0]), CYLINDER along its
    z axis (radius h[s, 0], half length h[s, 1]); centre t[s], axes R[s] (columns). Points are
    taken ``chunk`` at a time (pass neighbouring points together: one sphere over consecutive
    waypoints): a shape whose bounding sphere is farther from the chunk's bounding box than the
    chunk's current largest distance cannot be nearer to any of its points and is skipped. Within
    a chunk, a branch-free pass per shape finds each point's nearest shape; the gradient is then
    evaluated for that shape alone."""
    P = points.shape[0]
    S = kind.shape[0]
    bound = np.empty(S)
    for s in range(S):
        if kind[s] == BOX:
            bound[s] = np.sqrt(h[s, 0] ** 2 + h[s, 1] ** 2 + h[s, 2] ** 2)
        elif kind[s] == SPHERE:
            bound[s] = h[s, 0]
        else:
            bound[s] = np.sqrt(h[s, 0] ** 2 + h[s, 1] ** 2)
    arg = np.full(P, -1, np.int64)
    for i in range(P):
        d_out[i] = cap
    lo = np.empty(3)
    hi = np.empty(3)
    for c0 in range(0, P, chunk):
        c1 = min(P, c0 + chunk)
        for a in range(3):
            lo[a] = points[c0, a]
            hi[a] = points[c0, a]
        for i in range(c0 + 1, c1):
            for a in range(3):
                lo[a] = min(lo[a], points[i, a])
                hi[a] = max(hi[a], points[i, a])
        cmax = cap
        for s in range(S):
            e2 = 0.0
            for a in range(3):
                v = max(lo[a] - t[s, a], 0.0, t[s, a] - hi[a])
                e2 += v * v
            if np.sqrt(e2) - bound[s] >= cmax:
                continue
            r00, r01, r02 = R[s, 0, 0], R[s, 0, 1], R[s, 0, 2]
            r10, r11, r12 = R[s, 1, 0], R[s, 1, 1], R[s, 1, 2]
            r20, r21, r22 = R[s, 2, 0], R[s, 2, 1], R[s, 2, 2]
            tx, ty, tz = t[s, 0], t[s, 1], t[s, 2]
            hx, hy, hz = h[s, 0], h[s, 1], h[s, 2]
            if kind[s] == BOX:
                for i in range(c0, c1):
                    # fmt: off
                    d = _box_at(r00, r01, r02, r10, r11, r12, r20, r21, r22,
                                tx, ty, tz, hx, hy, hz, points[i, 0], points[i, 1], points[i, 2])
                    # fmt: on
                    if d < d_out[i]:
                        d_out[i] = d
                        arg[i] = s
            elif kind[s] == SPHERE:
                for i in range(c0, c1):
                    dx = points[i, 0] - tx
                    dy = points[i, 1] - ty
                    dz = points[i, 2] - tz
                    d = np.sqrt(dx * dx + dy * dy + dz * dz) - hx
                    if d < d_out[i]:
                        d_out[i] = d
                        arg[i] = s
            else:
                for i in range(c0, c1):
                    dx = points[i, 0] - tx
                    dy = points[i, 1] - ty
                    dz = points[i, 2] - tz
                    lx = r00 * dx + r10 * dy + r20 * dz
                    ly = r01 * dx + r11 * dy + r21 * dz
                    lz = r02 * dx + r12 * dy + r22 * dz
                    d = cylinder_sdf(lx, ly, lz, hx, hy)
                    if d < d_out[i]:
                        d_out[i] = d
                        arg[i] = s
            cmax = d_out[c0]
            for i in range(c0 + 1, c1):
                cmax = max(cmax, d_out[i])
    res = np.empty(4)
    for i in range(P):
        s = arg[i]
        if s < 0:
            g_out[i, 0] = 0.0
            g_out[i, 1] = 0.0
            g_out[i, 2] = 1.0
            continue
        if kind[s] == BOX:
            _box_eval(R, t, h, s, points[i, 0], points[i, 1], points[i, 2], res)
        elif kind[s] == SPHERE:
            dx = points[i, 0] - t[s, 0]
            dy = points[i, 1] - t[s, 1]
            dz = points[i, 2] - t[s, 2]
            n = max(np.sqrt(dx * dx + dy * dy + dz * dz), 1e-12)
            res[1] = dx / n
            res[2] = dy / n
            res[3] = dz / n if n > 1e-12 else 1.0
        else:
            _cylinder_grad(R, t, h, s, points[i, 0], points[i, 1], points[i, 2], res)
        g_out[i, 0] = res[1]
        g_out[i, 1] = res[2]
        g_out[i, 2] = res[3]


@njit(cache=True, inline="always")
def _shape_sdf(kind, R, t, h, s, px, py, pz):
    """Exact signed distance of one point to shape s (kinds as in :func:`shapes_sdf_kernel`)."""
    dx = px - t[s, 0]
    dy = py - t[s, 1]
    dz = pz - t[s, 2]
    if kind[s] == SPHERE:
        return np.sqrt(dx * dx + dy * dy + dz * dz) - h[s, 0]
    lx = R[s, 0, 0] * dx + R[s, 1, 0] * dy + R[s, 2, 0] * dz
    ly = R[s, 0, 1] * dx + R[s, 1, 1] * dy + R[s, 2, 1] * dz
    lz = R[s, 0, 2] * dx + R[s, 1, 2] * dy + R[s, 2, 2] * dz
    if kind[s] == BOX:
        return box_sdf(lx, ly, lz, h[s, 0], h[s, 1], h[s, 2])
    return cylinder_sdf(lx, ly, lz, h[s, 0], h[s, 1])


@njit(cache=True, fastmath=True)
def sphere_field_kernel(centers, cut, ignore, chunk, kind, R, t, h, d_out, g_out):
    """Signed distance of sphere centres to the union of shapes, sphere by sphere.

    centers (N, S, 3): S spheres over N configurations; cut (S,): exact below this; ignore (S, B):
    shapes a sphere is not checked against. d_out (N, S) gets the exact distance where it is below
    cut[s], else a lower bound that is at least cut[s]; g_out (N, S, 3) its gradient (+z where the
    value is a bound). Consecutive configurations are taken ``chunk`` at a time: a shape whose
    lower bound over the chunk (its bounding sphere's distance from the chunk's bounding box, then
    its own distance from the box's centre minus the box's half diagonal: distances are 1-Lipschitz)
    is at least cut[s] is skipped for the chunk."""
    N, S = centers.shape[0], centers.shape[1]
    B = kind.shape[0]
    arg = np.full(N, -1, np.int64)
    dd = np.empty(N)
    res = np.empty(4)
    bound = np.empty(B)
    for b in range(B):
        if kind[b] == BOX:
            bound[b] = np.sqrt(h[b, 0] ** 2 + h[b, 1] ** 2 + h[b, 2] ** 2)
        elif kind[b] == SPHERE:
            bound[b] = h[b, 0]
        else:
            bound[b] = np.sqrt(h[b, 0] ** 2 + h[b, 1] ** 2)
    for s in range(S):
        c = centers[:, s]
        for i in range(N):
            dd[i] = 1e3
            arg[i] = -1
        for c0 in range(0, N, chunk):
            c1 = min(N, c0 + chunk)
            lox, loy, loz = c[c0, 0], c[c0, 1], c[c0, 2]
            hix, hiy, hiz = lox, loy, loz
            for i in range(c0 + 1, c1):
                lox = min(lox, c[i, 0])
                loy = min(loy, c[i, 1])
                loz = min(loz, c[i, 2])
                hix = max(hix, c[i, 0])
                hiy = max(hiy, c[i, 1])
                hiz = max(hiz, c[i, 2])
            mx, my, mz = 0.5 * (lox + hix), 0.5 * (loy + hiy), 0.5 * (loz + hiz)
            half = 0.5 * np.sqrt((hix - lox) ** 2 + (hiy - loy) ** 2 + (hiz - loz) ** 2)
            culled = 1e3  # the smallest lower bound among skipped shapes
            cs = cut[s]
            for b in range(B):
                if ignore[s, b]:
                    continue
                ex = mx - t[b, 0]
                ey = my - t[b, 1]
                ez = mz - t[b, 2]
                lb = np.sqrt(ex * ex + ey * ey + ez * ez) - bound[b] - half
                if lb < cs:
                    lb = _shape_sdf(kind, R, t, h, b, mx, my, mz) - half
                if lb >= cs:
                    culled = min(culled, lb)
                    continue
                k = kind[b]
                tx, ty, tz = t[b, 0], t[b, 1], t[b, 2]
                hx, hy, hz = h[b, 0], h[b, 1], h[b, 2]
                r00, r01, r02 = R[b, 0, 0], R[b, 0, 1], R[b, 0, 2]
                r10, r11, r12 = R[b, 1, 0], R[b, 1, 1], R[b, 1, 2]
                r20, r21, r22 = R[b, 2, 0], R[b, 2, 1], R[b, 2, 2]
                if k == BOX:
                    for i in range(c0, c1):
                        # fmt: off
                        d = _box_at(r00, r01, r02, r10, r11, r12, r20, r21, r22,
                                    tx, ty, tz, hx, hy, hz, c[i, 0], c[i, 1], c[i, 2])
                        # fmt: on
                        if d < dd[i]:
                            dd[i] = d
                            arg[i] = b
                elif k == SPHERE:
                    for i in range(c0, c1):
                        dx = c[i, 0] - tx
                        dy = c[i, 1] - ty
                        dz = c[i, 2] - tz
                        d = np.sqrt(dx * dx + dy * dy + dz * dz) - hx
                        if d < dd[i]:
                            dd[i] = d
                            arg[i] = b
                else:
                    for i in range(c0, c1):
                        dx = c[i, 0] - tx
                        dy = c[i, 1] - ty
                        dz = c[i, 2] - tz
                        lx = r00 * dx + r10 * dy + r20 * dz
                        ly = r01 * dx + r11 * dy + r21 * dz
                        lz = r02 * dx + r12 * dy + r22 * dz
                        d = cylinder_sdf(lx, ly, lz, hx, hy)
                        if d < dd[i]:
                            dd[i] = d
                            arg[i] = b
            for i in range(c0, c1):
                if culled < dd[i]:
                    dd[i] = culled
                    arg[i] = -1
        for i in range(N):
            d_out[i, s] = dd[i]
            b = arg[i]
            if b < 0:
                g_out[i, s, 0] = 0.0
                g_out[i, s, 1] = 0.0
                g_out[i, s, 2] = 1.0
                continue
            if kind[b] == BOX:
                _box_eval(R, t, h, b, c[i, 0], c[i, 1], c[i, 2], res)
            elif kind[b] == SPHERE:
                dx = c[i, 0] - t[b, 0]
                dy = c[i, 1] - t[b, 1]
                dz = c[i, 2] - t[b, 2]
                n = max(np.sqrt(dx * dx + dy * dy + dz * dz), 1e-12)
                res[1] = dx / n
                res[2] = dy / n
                res[3] = dz / n
            else:
                _cylinder_grad(R, t, h, b, c[i, 0], c[i, 1], c[i, 2], res)
            g_out[i, s, 0] = res[1]
            g_out[i, s, 1] = res[2]
            g_out[i, s, 2] = res[3]


@njit(cache=True, inline="always")
def _cylinder_grad(R, t, h, b, px, py, pz, out):
    """World gradient of the exact cylinder distance of one point (out[1:4])."""
    dx = px - t[b, 0]
    dy = py - t[b, 1]
    dz = pz - t[b, 2]
    lx = R[b, 0, 0] * dx + R[b, 1, 0] * dy + R[b, 2, 0] * dz
    ly = R[b, 0, 1] * dx + R[b, 1, 1] * dy + R[b, 2, 1] * dz
    lz = R[b, 0, 2] * dx + R[b, 1, 2] * dy + R[b, 2, 2] * dz
    rho = np.sqrt(lx * lx + ly * ly)
    dr = rho - h[b, 0]
    dzz = abs(lz) - h[b, 1]
    sz = 1.0 if lz >= 0.0 else -1.0
    ux = lx / rho if rho > 1e-12 else 1.0
    uy = ly / rho if rho > 1e-12 else 0.0
    if dr > 0.0 and dzz > 0.0:
        n = np.sqrt(dr * dr + dzz * dzz)
        gx, gy, gz = ux * dr / n, uy * dr / n, sz * dzz / n
    elif dr > dzz:
        gx, gy, gz = ux, uy, 0.0
    else:
        gx, gy, gz = 0.0, 0.0, sz
    out[0] = 0.0
    out[1] = R[b, 0, 0] * gx + R[b, 0, 1] * gy + R[b, 0, 2] * gz
    out[2] = R[b, 1, 0] * gx + R[b, 1, 1] * gy + R[b, 1, 2] * gz
    out[3] = R[b, 2, 0] * gx + R[b, 2, 1] * gy + R[b, 2, 2] * gz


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


class _Placed:
    """What every placed shape derives from its ``shape`` (:class:`pregrasp.shapes.Shape`) and its
    ``pose``: its signed distance (the collision world's: exact for a box or a cylinder; a mesh
    and a capsule define their own), its world bounding box and its sphere cover as balls of its
    name."""

    def signed_distance(self, pts: np.ndarray) -> np.ndarray:
        """Exact signed distance of points (..., 3) (the kernels' one formula)."""
        return CollisionWorld([self]).distance(pts)[0]

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        T = self.pose
        ext = np.abs(T[:3, :3]) @ self.shape.half
        return T[:3, 3] - ext, T[:3, 3] + ext

    def balls(self, tolerance: float = SPHERE_TOLERANCE) -> list[Ball]:
        """Its sphere cover (:meth:`pregrasp.shapes.Shape.cover`) as balls of its name: they
        contain it and protrude at most ``tolerance`` beyond it."""
        c = self.shape.cover(tolerance)
        T = self.pose
        return [
            Ball(self.name, p, float(r))
            for p, r in zip(c.centers @ T[:3, :3].T + T[:3, 3], c.radii, strict=True)
        ]


@dataclass(frozen=True)
class Box(_Placed):
    """A box primitive: pose T_world_box (centre and axes) and full size (lx, ly, lz)."""

    name: str
    T_world_box: np.ndarray
    size: np.ndarray

    @property
    def shape(self) -> Shape:
        return Shape("box", tuple(float(v) for v in self.size))

    @property
    def pose(self) -> np.ndarray:
        return np.asarray(self.T_world_box, float)


@dataclass(frozen=True)
class MeshShape(_Placed):
    """A static collision mesh (:class:`pregrasp.shapes.Mesh`, checked as its convex hull) with its
    centred frame at T_world_mesh. The exact checkers use the hull itself (coal's GJK/EPA); the
    optimizer's world holds it as its sphere cover (:meth:`balls`), which contains the hull."""

    name: str
    T_world_mesh: np.ndarray
    mesh: Mesh

    def hull_points(self) -> np.ndarray:
        """The hull's vertices in the world (H, 3)."""
        T = self.T_world_mesh
        return self.mesh.hull_vertices @ T[:3, :3].T + T[:3, 3]

    def signed_distance(self, pts: np.ndarray) -> np.ndarray:
        """Signed distance to the hull of points (..., 3): exact inside, a lower bound outside
        (exact off the hull's edges and corners), so a point it calls clear is clear."""
        T = self.T_world_mesh
        loc = (np.asarray(pts, float).reshape(-1, 3) - T[:3, 3]) @ T[:3, :3]
        return -self.mesh.depth(loc)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        P = self.hull_points()
        return P.min(axis=0), P.max(axis=0)

    @property
    def shape(self) -> Shape:
        return Shape("mesh", tuple(self.mesh.scale), self.mesh)

    @property
    def pose(self) -> np.ndarray:
        return np.asarray(self.T_world_mesh, float)


@dataclass(frozen=True)
class Ball:
    """A sphere primitive (called a ball here: "sphere" means a robot's collision sphere)."""

    name: str
    center: np.ndarray  # world, (3,)
    radius: float

    def signed_distance(self, pts: np.ndarray) -> np.ndarray:
        return np.linalg.norm(pts - self.center, axis=-1) - self.radius

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.center - self.radius, self.center + self.radius

    @property
    def shape(self) -> Shape:
        return Shape("sphere", (float(self.radius),))

    @property
    def pose(self) -> np.ndarray:
        T = np.eye(4)
        T[:3, 3] = self.center
        return T


@dataclass(frozen=True)
class Cylinder(_Placed):
    """A cylinder primitive along its local z axis: pose T_world_cyl (centre), radius, length."""

    name: str
    T_world_cyl: np.ndarray
    radius: float
    length: float

    @property
    def shape(self) -> Shape:
        return Shape("cylinder", (float(self.radius), float(self.length)))

    @property
    def pose(self) -> np.ndarray:
        return np.asarray(self.T_world_cyl, float)


@dataclass(frozen=True)
class Capsule(_Placed):
    """A capsule along its local z axis: the points within ``radius`` of the segment of
    ``length`` through its centre, at pose T_world_capsule. The optimizer's world holds it as its
    sphere cover (:meth:`balls`, which contains it); the exact checks use coal's capsule."""

    name: str
    T_world_capsule: np.ndarray
    radius: float
    length: float

    def signed_distance(self, pts: np.ndarray) -> np.ndarray:
        T = self.T_world_capsule
        loc = (np.asarray(pts, float).reshape(-1, 3) - T[:3, 3]) @ T[:3, :3]
        z = np.clip(loc[:, 2], -self.length / 2, self.length / 2)
        return (
            np.linalg.norm(loc - np.column_stack([np.zeros_like(z), np.zeros_like(z), z]), axis=1)
            - self.radius
        )

    @property
    def shape(self) -> Shape:
        return Shape("capsule", (float(self.radius), float(self.length)))

    @property
    def pose(self) -> np.ndarray:
        return np.asarray(self.T_world_capsule, float)


def placed(name: str, shape: Shape, T: np.ndarray):
    """A shape placed in the world as the collision world's primitive of its kind (a mesh: a
    MeshShape, which the world holds as its sphere cover)."""
    d = shape.dims
    if shape.kind == "box":
        return Box(name, T, np.asarray(d, float))
    if shape.kind == "cylinder":
        return Cylinder(name, T, float(d[0]), float(d[1]))
    if shape.kind == "sphere":
        return Ball(name, T[:3, 3].copy(), float(d[0]))
    if shape.kind == "capsule":
        return Capsule(name, T, float(d[0]), float(d[1]))
    return MeshShape(name, T, shape.mesh)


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
    """Signed distance of static shapes: exact boxes, balls and cylinders, a mesh or a capsule as
    the balls of its sphere cover (:meth:`MeshShape.balls`: they contain it), and a voxel field for
    ``voxelized`` shapes of any other kind (anything with ``signed_distance`` and ``bounds``)."""

    def __init__(self, shapes=(), voxelized=(), resolution: float = 0.01):
        self.shapes = [b for s in shapes for b in (s.balls() if isinstance(s, MeshShape | Capsule) else (s,))]
        self.voxelized = list(voxelized)
        self.resolution = resolution
        self.boxes = [s for s in self.shapes if isinstance(s, Box)]
        self.balls = [s for s in self.shapes if isinstance(s, Ball)]
        self.cylinders = [s for s in self.shapes if isinstance(s, Cylinder)]
        other = [s for s in self.shapes if not isinstance(s, Box | Ball | Cylinder)]
        if other:
            raise TypeError(
                f"exact shapes are Box, Ball, Cylinder or MeshShape, not {type(other[0]).__name__}"
            )
        B, L, C = len(self.boxes), len(self.balls), len(self.cylinders)
        self._R = np.ascontiguousarray(np.array([b.T_world_box[:3, :3] for b in self.boxes]).reshape(B, 3, 3))
        self._t = np.ascontiguousarray(np.array([b.T_world_box[:3, 3] for b in self.boxes]).reshape(B, 3))
        self._h = np.ascontiguousarray(np.array([b.size / 2 for b in self.boxes]).reshape(B, 3))
        self._bc = np.ascontiguousarray(np.array([b.center for b in self.balls], float).reshape(L, 3))
        self._br = np.array([b.radius for b in self.balls], float)
        self._cR = np.ascontiguousarray(
            np.array([c.T_world_cyl[:3, :3] for c in self.cylinders]).reshape(C, 3, 3)
        )
        self._ct = np.ascontiguousarray(
            np.array([c.T_world_cyl[:3, 3] for c in self.cylinders]).reshape(C, 3)
        )
        self._crl = np.array([[c.radius, c.length / 2] for c in self.cylinders], float).reshape(C, 2)
        # all exact shapes in one table for the chunked kernel
        n = B + L + C
        self._kind = np.array([BOX] * B + [SPHERE] * L + [CYLINDER] * C, np.int64)
        self._aR = np.ascontiguousarray(
            np.concatenate([self._R, np.tile(np.eye(3), (L, 1, 1)), self._cR]).reshape(n, 3, 3)
        )
        self._at = np.ascontiguousarray(np.concatenate([self._t, self._bc, self._ct]).reshape(n, 3))
        hh = np.zeros((n, 3))
        hh[:B] = self._h
        hh[B : B + L, 0] = self._br
        hh[B + L :, :2] = self._crl
        self._ah = hh
        self.voxels = VoxelField.from_primitives(self.voxelized, resolution) if self.voxelized else None

    @property
    def names(self) -> list[str]:
        return [s.name for s in self.shapes] + [s.name for s in self.voxelized]

    def without(self, names) -> CollisionWorld:
        """The same world without the shapes of the given names (exact shapes only are dropped)."""
        names = set(names)
        if not names & {s.name for s in self.shapes}:
            return self
        return CollisionWorld(
            [s for s in self.shapes if s.name not in names], self.voxelized, self.resolution
        )

    def distance(self, points: np.ndarray, cap: float = BIG, chunk: int = 8) -> tuple[np.ndarray, np.ndarray]:
        """Signed distance (P,) and its gradient (P, 3) at world points (..., 3), exact below
        ``cap`` and ``cap`` (gradient +z) where the world is farther (BIG for an empty world).
        ``chunk``: how many neighbouring points share one culling test."""
        pts = np.ascontiguousarray(points, float).reshape(-1, 3)
        d = np.empty(len(pts))
        g = np.empty((len(pts), 3))
        if len(self._kind) and np.all(self._kind == BOX):
            # boxes only: the box-major kernel, which the compiler vectorizes, beats culling by
            # chunks (2.4x on a trajectory's sphere centres, 3.8x on scattered points, 10 boxes);
            # exact everywhere, then held at ``cap`` as the contract says
            d.fill(BIG)
            box_sdf_kernel(pts, self._aR, self._at, self._ah, d, g)
            far = d >= cap
            d[far] = cap
            g[far] = (0.0, 0.0, 1.0)
        else:
            shapes_sdf_kernel(pts, chunk, cap, self._kind, self._aR, self._at, self._ah, d, g)
        if self.voxels is not None:
            dv, gv = self.voxels.query(pts)
            use = dv < d
            d[use] = dv[use]
            g[use] = gv[use]
        return d, g

    def sphere_field(
        self, centers: np.ndarray, cut: np.ndarray, ignore: np.ndarray | None = None, chunk: int = 16
    ) -> tuple[np.ndarray, np.ndarray]:
        """Signed distances (N, S) of sphere centres (N, S, 3) and gradients (N, S, 3), exact below
        ``cut`` (S,) and lower bounds of at least ``cut`` elsewhere; ``ignore`` (S, shapes) masks
        shapes per sphere (shape order: :attr:`shape_order`). See :func:`sphere_field_kernel`."""
        N, S = centers.shape[:2]
        if ignore is None:
            ignore = np.zeros((S, len(self._kind)), bool)
        d = np.empty((N, S))
        g = np.empty((N, S, 3))
        sphere_field_kernel(
            np.ascontiguousarray(centers, float),
            np.ascontiguousarray(cut, float),
            np.ascontiguousarray(ignore, bool),
            chunk,
            self._kind,
            self._aR,
            self._at,
            self._ah,
            d,
            g,
        )
        if self.voxels is not None:  # voxelized shapes: exact interpolation everywhere
            dv, gv = self.voxels.query(centers.reshape(-1, 3))
            dv, gv = dv.reshape(N, S), gv.reshape(N, S, 3)
            use = dv < d
            d[use], g[use] = dv[use], gv[use]
        return d, g

    @property
    def shape_order(self) -> list[str]:
        """Names of the exact shapes in the order of the kernels' shape index."""
        return [s.name for s in self.boxes] + [s.name for s in self.balls] + [s.name for s in self.cylinders]

    def nearest_name(self, point: np.ndarray) -> str:
        """The name of the shape nearest to (or deepest around) one point (for reports)."""
        best, name = np.inf, "nothing"
        for s in self.shapes:
            d, _ = CollisionWorld([s]).distance(np.asarray(point, float)[None])
            if d[0] < best:
                best, name = d[0], s.name
        return name

    def sphere_distances(
        self, centers: np.ndarray, radii: np.ndarray, cap: float = BIG
    ) -> tuple[np.ndarray, np.ndarray]:
        """Clearance d = sdf(centre) - r, shape (N, S), and its gradient wrt centres (N, S, 3);
        exact while sdf < ``cap``."""
        return _sphere_major(self, centers, radii, cap)


def self_distances(centers: np.ndarray, radii: np.ndarray, pairs: np.ndarray):
    """Clearance between sphere pairs: (N, P) distances |c_a - c_b| - r_a - r_b, and the unit
    vector (N, P, 3) from b to a (the gradient wrt c_a; its negative is the gradient wrt c_b)."""
    diff = centers[:, pairs[:, 0]] - centers[:, pairs[:, 1]]
    dist = np.linalg.norm(diff, axis=-1)
    u = diff / np.maximum(dist, 1e-12)[..., None]
    return dist - radii[pairs[:, 0]] - radii[pairs[:, 1]], u


def _sphere_major(world: CollisionWorld, centers: np.ndarray, radii: np.ndarray, cap: float):
    """Clearances of spheres (N, S, 3) computed sphere-major, so that each chunk of the kernel is
    one sphere over consecutive waypoints (a tight bounding box: far shapes are culled)."""
    if centers.ndim < 3:
        d, g = world.distance(centers, cap)
        return d.reshape(centers.shape[:-1]) - radii, g.reshape(centers.shape)
    N, S = centers.shape[:2]
    d, g = world.distance(np.ascontiguousarray(centers.transpose(1, 0, 2)), cap)
    return d.reshape(S, N).T - radii, np.ascontiguousarray(g.reshape(S, N, 3).transpose(1, 0, 2))


@njit(cache=True, fastmath=True)
def sphere_margin_kernel(centers, radii, members, mstart, bradius, body_ignore, ignore, kind, R, t, h, out):
    """The smallest clearance sdf(c) - r over a chain's spheres per configuration, out (M,), exact
    where it is negative and a positive lower bound otherwise (enough to call a state valid).

    centers (M, S, 3); bodies (a link's spheres) are ``members[mstart[b]:mstart[b+1]]`` with a
    bounding sphere of radius bradius[b] about their centres' centroid; a body whose bounding
    sphere is clear of a shape (its distance minus the radius >= 0: distances are 1-Lipschitz)
    skips that shape for all its spheres. ``body_ignore`` (B, K): every member ignores shape k;
    ``ignore`` (S, K): per sphere."""
    M = centers.shape[0]
    K = kind.shape[0]
    for m in range(M):
        best = 1e3
        for b in range(mstart.shape[0] - 1):
            n = mstart[b + 1] - mstart[b]
            cx = 0.0
            cy = 0.0
            cz = 0.0
            for j in range(mstart[b], mstart[b + 1]):
                s = members[j]
                cx += centers[m, s, 0]
                cy += centers[m, s, 1]
                cz += centers[m, s, 2]
            cx /= n
            cy /= n
            cz /= n
            for k in range(K):
                if body_ignore[b, k]:
                    continue
                lb = _shape_sdf(kind, R, t, h, k, cx, cy, cz) - bradius[b]
                if lb >= 0.0:
                    if lb < best:
                        best = lb
                    continue
                for j in range(mstart[b], mstart[b + 1]):
                    s = members[j]
                    if ignore[s, k]:
                        continue
                    d = (
                        _shape_sdf(kind, R, t, h, k, centers[m, s, 0], centers[m, s, 1], centers[m, s, 2])
                        - radii[s]
                    )
                    if d < best:
                        best = d
        out[m] = best
