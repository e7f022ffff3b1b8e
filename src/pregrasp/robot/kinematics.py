"""Kinematics kernels over batches of configurations (numba, ``cache=True``).

All kernels take plain arrays so that they can be called from any chain description; the
:class:`~pregrasp.robot.model.ArmChain` wrappers below give them names and shapes.

Shapes: N configurations, D group joints, F frames (links) of the chain, S spheres.
Frames are stored in topological order, so a parent always precedes its children.
Joint types: 0 fixed (or frozen), 1 revolute, 2 prismatic.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def fk_kernel(q, T_base, parent, origin, joint, axis, jtype, out):
    """World poses of every frame: out[n, f] = T_world_f, shape (N, F, 4, 4)."""
    N = q.shape[0]
    F = parent.shape[0]
    for n in range(N):
        for f in range(F):
            p = parent[f]
            P = T_base if p < 0 else out[n, p]
            O = origin[f]
            M = out[n, f]
            for i in range(3):
                a0 = P[i, 0]
                a1 = P[i, 1]
                a2 = P[i, 2]
                for j in range(3):
                    M[i, j] = a0 * O[0, j] + a1 * O[1, j] + a2 * O[2, j]
                M[i, 3] = a0 * O[0, 3] + a1 * O[1, 3] + a2 * O[2, 3] + P[i, 3]
            M[3, 0] = 0.0
            M[3, 1] = 0.0
            M[3, 2] = 0.0
            M[3, 3] = 1.0
            t = jtype[f]
            if t == 1:
                th = q[n, joint[f]]
                c = np.cos(th)
                s = np.sin(th)
                ux = axis[f, 0]
                uy = axis[f, 1]
                uz = axis[f, 2]
                C = 1.0 - c
                r00 = c + ux * ux * C
                r01 = ux * uy * C - uz * s
                r02 = ux * uz * C + uy * s
                r10 = uy * ux * C + uz * s
                r11 = c + uy * uy * C
                r12 = uy * uz * C - ux * s
                r20 = uz * ux * C - uy * s
                r21 = uz * uy * C + ux * s
                r22 = c + uz * uz * C
                for i in range(3):
                    m0 = M[i, 0]
                    m1 = M[i, 1]
                    m2 = M[i, 2]
                    M[i, 0] = m0 * r00 + m1 * r10 + m2 * r20
                    M[i, 1] = m0 * r01 + m1 * r11 + m2 * r21
                    M[i, 2] = m0 * r02 + m1 * r12 + m2 * r22
            elif t == 2:
                d = q[n, joint[f]]
                for i in range(3):
                    M[i, 3] += d * (M[i, 0] * axis[f, 0] + M[i, 1] * axis[f, 1] + M[i, 2] * axis[f, 2])


@njit(cache=True)
def joint_axes(frames, n, joint_frame, joint_axis, z, p):
    """World axis z[d] and origin p[d] of every group joint d at configuration n."""
    D = joint_frame.shape[0]
    for d in range(D):
        T = frames[n, joint_frame[d]]
        for i in range(3):
            z[d, i] = T[i, 0] * joint_axis[d, 0] + T[i, 1] * joint_axis[d, 1] + T[i, 2] * joint_axis[d, 2]
            p[d, i] = T[i, 3]


@njit(cache=True)
def spheres_kernel(
    frames, sphere_frame, sphere_local, moved_by, joint_frame, joint_axis, joint_type, centers, jac
):
    """Sphere centres (N, S, 3) and their positional Jacobians (N, S, 3, D), world frame."""
    N = frames.shape[0]
    S = sphere_frame.shape[0]
    D = joint_frame.shape[0]
    z = np.empty((D, 3))
    p = np.empty((D, 3))
    for n in range(N):
        joint_axes(frames, n, joint_frame, joint_axis, z, p)
        for s in range(S):
            T = frames[n, sphere_frame[s]]
            lx = sphere_local[s, 0]
            ly = sphere_local[s, 1]
            lz = sphere_local[s, 2]
            cx = T[0, 0] * lx + T[0, 1] * ly + T[0, 2] * lz + T[0, 3]
            cy = T[1, 0] * lx + T[1, 1] * ly + T[1, 2] * lz + T[1, 3]
            cz = T[2, 0] * lx + T[2, 1] * ly + T[2, 2] * lz + T[2, 3]
            centers[n, s, 0] = cx
            centers[n, s, 1] = cy
            centers[n, s, 2] = cz
            for d in range(D):
                if not moved_by[s, d]:
                    jac[n, s, 0, d] = 0.0
                    jac[n, s, 1, d] = 0.0
                    jac[n, s, 2, d] = 0.0
                elif joint_type[d] == 1:
                    rx = cx - p[d, 0]
                    ry = cy - p[d, 1]
                    rz = cz - p[d, 2]
                    jac[n, s, 0, d] = z[d, 1] * rz - z[d, 2] * ry
                    jac[n, s, 1, d] = z[d, 2] * rx - z[d, 0] * rz
                    jac[n, s, 2, d] = z[d, 0] * ry - z[d, 1] * rx
                else:
                    jac[n, s, 0, d] = z[d, 0]
                    jac[n, s, 1, d] = z[d, 1]
                    jac[n, s, 2, d] = z[d, 2]


@njit(cache=True)
def frame_jacobian_kernel(frames, frame, moved_by_frame, joint_frame, joint_axis, joint_type, out):
    """Geometric Jacobian (N, 6, D) of one frame's origin: rows (v; omega), world-aligned."""
    N = frames.shape[0]
    D = joint_frame.shape[0]
    z = np.empty((D, 3))
    p = np.empty((D, 3))
    for n in range(N):
        joint_axes(frames, n, joint_frame, joint_axis, z, p)
        T = frames[n, frame]
        for d in range(D):
            for i in range(6):
                out[n, i, d] = 0.0
            if not moved_by_frame[d]:
                continue
            if joint_type[d] == 1:
                rx = T[0, 3] - p[d, 0]
                ry = T[1, 3] - p[d, 1]
                rz = T[2, 3] - p[d, 2]
                out[n, 0, d] = z[d, 1] * rz - z[d, 2] * ry
                out[n, 1, d] = z[d, 2] * rx - z[d, 0] * rz
                out[n, 2, d] = z[d, 0] * ry - z[d, 1] * rx
                out[n, 3, d] = z[d, 0]
                out[n, 4, d] = z[d, 1]
                out[n, 5, d] = z[d, 2]
            else:
                out[n, 0, d] = z[d, 0]
                out[n, 1, d] = z[d, 1]
                out[n, 2, d] = z[d, 2]


@njit(cache=True)
def attached_frame_kernel(
    frames, tool, moved_by_tool, joint_frame, joint_axis, joint_type, T_tool_body, T_ref_world, T_out, J_out
):
    """Pose of a body rigidly attached to frame ``tool`` (one configuration's frames (F, 4, 4)),
    in a reference frame: T_out = T_ref_world T_world_tool T_tool_body, and the geometric
    Jacobian (6, D) of the body origin, rows (v; omega) in reference axes."""
    D = joint_frame.shape[0]
    Tt = frames[tool]
    for i in range(3):
        for j in range(4):
            s = 0.0
            for k in range(4):
                s += Tt[i, k] * T_tool_body[k, j]
            T_out[i, j] = s  # T_world_body, rows 0..2
    px = T_out[0, 3]
    py = T_out[1, 3]
    pz = T_out[2, 3]
    Rr = T_ref_world
    for d in range(D):
        vx = 0.0
        vy = 0.0
        vz = 0.0
        wx = 0.0
        wy = 0.0
        wz = 0.0
        if moved_by_tool[d]:
            Tj = frames[joint_frame[d]]
            zx = Tj[0, 0] * joint_axis[d, 0] + Tj[0, 1] * joint_axis[d, 1] + Tj[0, 2] * joint_axis[d, 2]
            zy = Tj[1, 0] * joint_axis[d, 0] + Tj[1, 1] * joint_axis[d, 1] + Tj[1, 2] * joint_axis[d, 2]
            zz = Tj[2, 0] * joint_axis[d, 0] + Tj[2, 1] * joint_axis[d, 1] + Tj[2, 2] * joint_axis[d, 2]
            if joint_type[d] == 1:
                rx = px - Tj[0, 3]
                ry = py - Tj[1, 3]
                rz = pz - Tj[2, 3]
                vx = zy * rz - zz * ry
                vy = zz * rx - zx * rz
                vz = zx * ry - zy * rx
                wx = zx
                wy = zy
                wz = zz
            else:
                vx = zx
                vy = zy
                vz = zz
        for i in range(3):
            J_out[i, d] = Rr[i, 0] * vx + Rr[i, 1] * vy + Rr[i, 2] * vz
            J_out[3 + i, d] = Rr[i, 0] * wx + Rr[i, 1] * wy + Rr[i, 2] * wz
    # T_out = T_ref_world @ T_world_body
    W = T_out.copy()
    for i in range(3):
        for j in range(4):
            s = Rr[i, 0] * W[0, j] + Rr[i, 1] * W[1, j] + Rr[i, 2] * W[2, j]
            if j == 3:
                s += Rr[i, 3]
            T_out[i, j] = s
    T_out[3, 0] = 0.0
    T_out[3, 1] = 0.0
    T_out[3, 2] = 0.0
    T_out[3, 3] = 1.0


@njit(cache=True)
def sphere_centers_kernel(frames, sphere_frame, sphere_local, centers):
    """Sphere centres only (N, S, 3), world frame: what a validity check needs (no Jacobians)."""
    N = frames.shape[0]
    S = sphere_frame.shape[0]
    for n in range(N):
        for s in range(S):
            T = frames[n, sphere_frame[s]]
            lx = sphere_local[s, 0]
            ly = sphere_local[s, 1]
            lz = sphere_local[s, 2]
            centers[n, s, 0] = T[0, 0] * lx + T[0, 1] * ly + T[0, 2] * lz + T[0, 3]
            centers[n, s, 1] = T[1, 0] * lx + T[1, 1] * ly + T[1, 2] * lz + T[1, 3]
            centers[n, s, 2] = T[2, 0] * lx + T[2, 1] * ly + T[2, 2] * lz + T[2, 3]


@njit(cache=True, inline="always")
def rotvec_of(R, out):
    """Rotation vector (axis * angle, angle in [0, pi]) of a rotation matrix, via its unit
    quaternion (Shepperd's method): accurate near 0 and near pi."""
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > R[0, 0] and tr > R[1, 1] and tr > R[2, 2]:
        s = np.sqrt(1.0 + tr) * 2.0
        w = 0.25 * s
        x = (R[2, 1] - R[1, 2]) / s
        y = (R[0, 2] - R[2, 0]) / s
        z = (R[1, 0] - R[0, 1]) / s
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2]) * 2.0
        w = (R[2, 1] - R[1, 2]) / s
        x = 0.25 * s
        y = (R[0, 1] + R[1, 0]) / s
        z = (R[0, 2] + R[2, 0]) / s
    elif R[1, 1] > R[2, 2]:
        s = np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2]) * 2.0
        w = (R[0, 2] - R[2, 0]) / s
        x = (R[0, 1] + R[1, 0]) / s
        y = 0.25 * s
        z = (R[1, 2] + R[2, 1]) / s
    else:
        s = np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1]) * 2.0
        w = (R[1, 0] - R[0, 1]) / s
        x = (R[0, 2] + R[2, 0]) / s
        y = (R[1, 2] + R[2, 1]) / s
        z = 0.25 * s
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    n = np.sqrt(x * x + y * y + z * z)
    if n < 1e-12:
        out[0] = 2.0 * x
        out[1] = 2.0 * y
        out[2] = 2.0 * z
        return
    a = 2.0 * np.arctan2(n, w) / n
    out[0] = a * x
    out[1] = a * y
    out[2] = a * z


@njit(cache=True)
def cholesky_in_place(A):
    """A = L L^T for a small symmetric positive definite A: L overwrites A's lower triangle (the
    upper one is left as it was). Plain loops: numba's LAPACK bindings take seconds to compile."""
    n = A.shape[0]
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= A[j, k] * A[j, k]
        A[j, j] = np.sqrt(s)
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= A[i, k] * A[j, k]
            A[i, j] = s / A[j, j]


@njit(cache=True)
def cholesky_solve(L, b, y):
    """y = (L L^T)^-1 b for the factor L of :func:`cholesky_in_place` (its lower triangle)."""
    n = L.shape[0]
    for i in range(n):  # L z = b
        s = b[i]
        for k in range(i):
            s -= L[i, k] * y[k]
        y[i] = s / L[i, i]
    for i in range(n - 1, -1, -1):  # L^T y = z
        s = y[i]
        for k in range(i + 1, n):
            s -= L[k, i] * y[k]
        y[i] = s / L[i, i]


@njit(cache=True)
def spd_solve_in_place(A, b, y):
    """y = A^-1 b for a small symmetric positive definite A (e.g. J J^T + damping^2 I), by
    Cholesky; A is overwritten by its factor."""
    cholesky_in_place(A)
    cholesky_solve(A, b, y)


@njit(cache=True)
def ik_step_kernel(
    frames, f, T_fp, T_target, fa, use_fa, moved_by_f, joint_frame, joint_axis, joint_type, damping, err, dq
):
    """One damped least-squares IK step for a batch: for configurations with frames (M, F, 4, 4),
    the pose error err (M, 6) of the point T_fp on frame f against T_target (position; rotation
    vector, its component about the unit axis fa removed when use_fa), and the step
    dq = J^T (J J^T + damping^2 I)^-1 err (M, D), scaled to at most 0.5 rad."""
    M = frames.shape[0]
    D = joint_frame.shape[0]
    Jf = np.empty((6, D))
    Rerr = np.empty((3, 3))
    w = np.empty(3)
    A = np.empty((6, 6))
    y = np.empty(6)
    for m in range(M):
        Tf = frames[m, f]
        T = Tf @ T_fp
        for i in range(3):
            err[m, i] = T_target[i, 3] - T[i, 3]
        for i in range(3):
            for j in range(3):
                Rerr[i, j] = T_target[i, 0] * T[j, 0] + T_target[i, 1] * T[j, 1] + T_target[i, 2] * T[j, 2]
        rotvec_of(Rerr, w)
        if use_fa:
            c = w[0] * fa[0] + w[1] * fa[1] + w[2] * fa[2]
            for i in range(3):
                w[i] -= c * fa[i]
        for i in range(3):
            err[m, 3 + i] = w[i]
        px, py, pz = T[0, 3], T[1, 3], T[2, 3]
        for d in range(D):
            for i in range(6):
                Jf[i, d] = 0.0
            if not moved_by_f[d]:
                continue
            Tj = frames[m, joint_frame[d]]
            zx = Tj[0, 0] * joint_axis[d, 0] + Tj[0, 1] * joint_axis[d, 1] + Tj[0, 2] * joint_axis[d, 2]
            zy = Tj[1, 0] * joint_axis[d, 0] + Tj[1, 1] * joint_axis[d, 1] + Tj[1, 2] * joint_axis[d, 2]
            zz = Tj[2, 0] * joint_axis[d, 0] + Tj[2, 1] * joint_axis[d, 1] + Tj[2, 2] * joint_axis[d, 2]
            if joint_type[d] == 1:
                rx = px - Tj[0, 3]
                ry = py - Tj[1, 3]
                rz = pz - Tj[2, 3]
                Jf[0, d] = zy * rz - zz * ry
                Jf[1, d] = zz * rx - zx * rz
                Jf[2, d] = zx * ry - zy * rx
                wx, wy, wz = zx, zy, zz
                if use_fa:
                    c = wx * fa[0] + wy * fa[1] + wz * fa[2]
                    wx -= c * fa[0]
                    wy -= c * fa[1]
                    wz -= c * fa[2]
                Jf[3, d] = wx
                Jf[4, d] = wy
                Jf[5, d] = wz
            else:
                Jf[0, d] = zx
                Jf[1, d] = zy
                Jf[2, d] = zz
        for i in range(6):
            for j in range(6):
                s = 0.0
                for d in range(D):
                    s += Jf[i, d] * Jf[j, d]
                A[i, j] = s + (damping * damping if i == j else 0.0)
        spd_solve_in_place(A, err[m], y)
        n2 = 0.0
        for d in range(D):
            s = 0.0
            for i in range(6):
                s += Jf[i, d] * y[i]
            dq[m, d] = s
            n2 += s * s
        n = np.sqrt(n2)
        if n > 0.5:
            for d in range(D):
                dq[m, d] *= 0.5 / n


@njit(cache=True)
def ik_batch_kernel(
    q,
    lo,
    hi,
    T_base,
    parent,
    origin,
    joint,
    axis,
    jtype,
    f,
    T_fp,
    T_target,
    fa,
    use_fa,
    moved_by_f,
    joint_frame,
    joint_axis,
    joint_type,
    damping,
    max_iters,
    pos_tol,
    rot_tol,
    err,
):
    """Damped least-squares IK for a batch of starts q (M, D), in place: every configuration
    iterates (:func:`ik_step_kernel`'s step, clipped to [lo, hi]) until its position error is below
    pos_tol and its rotation error below rot_tol, or max_iters; err (M, 2) gets the final (position,
    rotation) errors."""
    M, D = q.shape
    F = parent.shape[0]
    frames = np.empty((1, F, 4, 4))
    e = np.empty((1, 6))
    dq = np.empty((1, D))
    qm = np.empty((1, D))
    for m in range(M):
        for d in range(D):
            qm[0, d] = q[m, d]
        pe = 1e9
        re = 1e9
        for _ in range(max_iters):
            fk_kernel(qm, T_base, parent, origin, joint, axis, jtype, frames)
            ik_step_kernel(
                frames,
                f,
                T_fp,
                T_target,
                fa,
                use_fa,
                moved_by_f,
                joint_frame,
                joint_axis,
                joint_type,
                damping,
                e,
                dq,
            )
            pe = np.sqrt(e[0, 0] ** 2 + e[0, 1] ** 2 + e[0, 2] ** 2)
            re = np.sqrt(e[0, 3] ** 2 + e[0, 4] ** 2 + e[0, 5] ** 2)
            if pe < pos_tol and re < rot_tol:
                break
            for d in range(D):
                qm[0, d] = min(max(qm[0, d] + dq[0, d], lo[d]), hi[d])
        for d in range(D):
            q[m, d] = qm[0, d]
        err[m, 0] = pe
        err[m, 1] = re


@njit(cache=True)
def ik_path_kernel(
    q0,
    T_targets,
    lo,
    hi,
    T_base,
    parent,
    origin,
    joint,
    axis,
    jtype,
    f,
    T_fp,
    moved_by_f,
    joint_frame,
    joint_axis,
    joint_type,
    damping,
    max_iters,
    pos_tol,
    rot_tol,
    max_joint_step,
    out,
    err,
) -> int:
    """IK along a sequence of targets T_targets (S, 4, 4), each solve (:func:`ik_batch_kernel`'s,
    one start) seeded with the previous solution, from q0 (D,). out (S, D) and err (S, 2) get each
    step's solution and errors. Returns how many steps converged with every joint moving at most
    ``max_joint_step`` from the previous solution (S: all of them); it stops at the first that
    does not."""
    S = T_targets.shape[0]
    D = q0.shape[0]
    qm = np.empty((1, D))
    e = np.empty((1, 2))
    fa = np.zeros(3)
    use_fa = fa[0] != 0.0  # False, typed bool: a literal False would compile ik_batch_kernel anew
    for d in range(D):
        qm[0, d] = min(max(q0[d], lo[d]), hi[d])
    prev = qm[0].copy()
    for s in range(S):
        ik_batch_kernel(
            qm, lo, hi, T_base, parent, origin, joint, axis, jtype, f, T_fp, T_targets[s], fa, use_fa,
            moved_by_f, joint_frame, joint_axis, joint_type, damping, max_iters, pos_tol, rot_tol, e,
        )  # fmt: skip
        err[s, 0] = e[0, 0]
        err[s, 1] = e[0, 1]
        step = 0.0
        for d in range(D):
            out[s, d] = qm[0, d]
            step = max(step, abs(qm[0, d] - prev[d]))
        if not (e[0, 0] < pos_tol and e[0, 1] < rot_tol) or step > max_joint_step:
            return s
        for d in range(D):
            prev[d] = qm[0, d]
    return S
