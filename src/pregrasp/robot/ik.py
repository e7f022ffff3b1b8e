"""Inverse kinematics: damped least squares within joint limits, with seeded random restarts."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry import rotation_log
from .model import ArmChain


@dataclass(frozen=True)
class IKResult:
    """``status`` is "success", "not_converged" (best residual returned) or "invalid_target"."""

    status: str
    q: np.ndarray
    position_error: float  # m
    rotation_error: float  # rad (about the non-free axes)
    iterations: int
    restarts: int

    @property
    def success(self) -> bool:
        return self.status == "success"


def pose_error(T: np.ndarray, T_target: np.ndarray, free_axis: np.ndarray | None) -> np.ndarray:
    """6-vector (position; rotation) from T to T_target in world axes; with ``free_axis``
    (a world unit vector) the rotation component about it is removed: a zero error then means
    T equals T_target rotated about that axis (yaw left free)."""
    e = np.empty(6)
    e[:3] = T_target[:3, 3] - T[:3, 3]
    w = rotation_log(T_target[:3, :3] @ T[:3, :3].T)
    if free_axis is not None:
        w = w - free_axis * (free_axis @ w)
    e[3:] = w
    return e


def solve_ik(
    chain: ArmChain,
    T_world_target: np.ndarray,
    *,
    frame: int | None = None,
    T_frame_point: np.ndarray | None = None,
    free_axis=None,
    seed_q: np.ndarray | None = None,
    restarts: int = 20,
    max_iters: int = 150,
    pos_tol: float = 1e-4,
    rot_tol: float = 1e-3,
    damping: float = 0.05,
    rng: np.random.Generator | int | None = 0,
    accept=None,
    candidates: int = 1,
    prefer=None,
) -> IKResult:
    """Find q with FK(q) (the tool frame, or ``frame``, times ``T_frame_point``) = T_world_target.

    The first attempt starts at ``seed_q`` (default: the chain's home), then restarts from
    uniformly random configurations within limits (``rng`` makes them reproducible). Each
    iteration is a damped least-squares step ``dq = J^T (J J^T + damping^2 I)^-1 e``, clipped to
    the joint limits. ``accept(q) -> bool`` may reject converged solutions (e.g. in collision).
    With ``candidates > 1`` up to that many solutions are collected and the best is returned: the
    one farthest from the joint limits (smallest margin over range, maximized), or the one with the
    largest ``prefer(q)``.
    """
    if not np.all(np.isfinite(T_world_target)):
        return IKResult("invalid_target", np.full(chain.dof, np.nan), np.inf, np.inf, 0, 0)
    rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    fa = None if free_axis is None else np.asarray(free_axis, float) / np.linalg.norm(free_axis)
    f = chain.tool_frame if frame is None else frame
    T_fp = np.eye(4) if T_frame_point is None else T_frame_point
    lo, hi = chain.lower, chain.upper
    best = (np.inf, None, 0.0, 0.0)
    total = 0
    found = []
    for attempt in range(restarts + 1):
        if attempt == 0:
            q = np.clip(chain.home if seed_q is None else np.asarray(seed_q, float), lo, hi)
        else:
            q = rng.uniform(lo, hi)
        for _ in range(max_iters):
            total += 1
            frames = chain.link_poses(q)
            T = frames[0, f] @ T_fp
            e = pose_error(T, T_world_target, fa)
            pe, re = np.linalg.norm(e[:3]), np.linalg.norm(e[3:])
            score = pe + 0.2 * re
            if score < best[0]:
                best = (score, q.copy(), pe, re)
            if pe < pos_tol and re < rot_tol:
                break
            J = chain.frame_jacobian(q, f, frames)[0]
            # Jacobian of the offset point: v_p = v_f + omega x r  ->  J_v -= [r]x J_w
            r = T[:3, 3] - frames[0, f][:3, 3]
            Jv = J[:3] - np.cross(r[:, None], J[3:], axis=0)
            Jw = J[3:]
            if fa is not None:
                Jw = Jw - np.outer(fa, fa @ Jw)
            Jf = np.vstack([Jv, Jw])
            dq = Jf.T @ np.linalg.solve(Jf @ Jf.T + damping**2 * np.eye(6), e)
            step = np.linalg.norm(dq)
            if step > 0.5:
                dq *= 0.5 / step
            q = np.clip(q + dq, lo, hi)
        if pe < pos_tol and re < rot_tol and (accept is None or accept(q)):
            margin = np.min(np.minimum(q - lo, hi - q) / (hi - lo)) if prefer is None else prefer(q)
            found.append((float(margin), q, pe, re, attempt))
            if len(found) >= candidates:
                break
    if found:
        _, q, pe, re, attempt = max(found, key=lambda f: f[0])
        return IKResult("success", q, pe, re, total, attempt)
    _, qb, pe, re = best
    return IKResult("not_converged", qb, pe, re, total, restarts)
