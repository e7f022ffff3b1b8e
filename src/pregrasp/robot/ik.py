"""Inverse kinematics: damped least squares within joint limits, with seeded random restarts."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from .model import ArmChain


class IKStatus(StrEnum):
    """How an IK solve ended (equal to its string)."""

    SUCCESS = "success"
    NOT_CONVERGED = "not_converged"
    INVALID_TARGET = "invalid_target"


@dataclass(frozen=True)
class IKResult:
    """``status`` is an IKStatus: "success", "not_converged" (best residual returned) or
    "invalid_target"."""

    status: str
    q: np.ndarray
    position_error: float  # m
    rotation_error: float  # rad (about the non-free axes)
    iterations: int
    restarts: int

    @property
    def success(self) -> bool:
        return self.status == "success"


def _converge(chain, T_target, q0, f, T_fp, fa, damping, max_iters, pos_tol, rot_tol):
    """Damped least squares from every start of q0 (M, D) in one kernel: (q (M, D), err (M, 2))."""
    from . import kinematics as K

    qs = np.ascontiguousarray(np.clip(q0, chain.lower, chain.upper))
    err = np.empty((len(qs), 2))
    K.ik_batch_kernel(
        qs,
        chain.lower,
        chain.upper,
        *chain.fk_arrays,
        f,
        np.ascontiguousarray(T_fp, float),
        np.ascontiguousarray(T_target, float),
        np.zeros(3) if fa is None else fa,
        fa is not None,
        np.ascontiguousarray(chain.frame_moved_by[f]),
        chain.joint_frame,
        chain.joint_axis,
        chain.joint_type,
        float(damping),
        int(max_iters),
        float(pos_tol),
        float(rot_tol),
        err,
    )
    return qs, err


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

    The first attempt starts at ``seed_q`` (default: the chain's home); if it does not give an
    accepted solution, ``restarts`` uniformly random configurations within limits (``rng`` makes
    them reproducible) iterate together, in one batch. Each iteration is a damped least-squares
    step ``dq = J^T (J J^T + damping^2 I)^-1 e``, clipped to the joint limits. ``accept(q) ->
    bool`` may reject converged solutions (e.g. in collision). With ``candidates > 1`` up to that
    many solutions are collected and the best is returned: the one farthest from the joint limits
    (smallest margin over range, maximized), or the one with the largest ``prefer(q)``.
    """
    if not np.all(np.isfinite(T_world_target)):
        return IKResult(IKStatus.INVALID_TARGET, np.full(chain.dof, np.nan), np.inf, np.inf, 0, 0)
    rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    fa = None if free_axis is None else np.asarray(free_axis, float) / np.linalg.norm(free_axis)
    f = chain.tool_frame if frame is None else frame
    T_fp = np.eye(4) if T_frame_point is None else T_frame_point
    lo, hi = chain.lower, chain.upper
    best = (np.inf, None, 0.0, 0.0)
    total = 0
    found = []

    def run(q0: np.ndarray, first_attempt: int):
        """Iterate a batch from q0 (M, D) in one kernel; record converged (accepted) solutions in
        order."""
        nonlocal best, total
        qs, err = _converge(chain, T_world_target, q0, f, T_fp, fa, damping, max_iters, pos_tol, rot_tol)
        total += len(qs)
        score = err[:, 0] + 0.2 * err[:, 1]
        k = int(np.argmin(score))
        if score[k] < best[0]:
            best = (float(score[k]), qs[k].copy(), float(err[k, 0]), float(err[k, 1]))
        for i in range(len(qs)):
            pe, re = err[i]
            if pe < pos_tol and re < rot_tol and (accept is None or accept(qs[i])):
                margin = (
                    np.min(np.minimum(qs[i] - lo, hi - qs[i]) / (hi - lo))
                    if prefer is None
                    else prefer(qs[i])
                )
                found.append((float(margin), qs[i].copy(), pe, re, first_attempt + i))
                if len(found) >= candidates:
                    return

    run(np.asarray(chain.home if seed_q is None else seed_q, float)[None], 0)
    if len(found) < candidates and restarts > 0:
        run(rng.uniform(lo, hi, size=(restarts, chain.dof)), 1)
    if found:
        _, q, pe, re, attempt = max(found, key=lambda x: x[0])
        return IKResult(IKStatus.SUCCESS, q, pe, re, total, attempt)
    _, qb, pe, re = best
    return IKResult(IKStatus.NOT_CONVERGED, qb, pe, re, total, restarts)


def ik_path(
    chain: ArmChain,
    q_start: np.ndarray,
    T_targets: np.ndarray,
    max_joint_step: float,
    *,
    max_iters: int = 300,
    pos_tol: float = 1e-4,
    rot_tol: float = 1e-3,
    damping: float = 0.05,
) -> tuple[np.ndarray, int, bool]:
    """The tool through targets (S, 4, 4) in order, each IK (as :func:`solve_ik` from one seed, no
    restarts) seeded with the previous solution, from ``q_start``; in one kernel. Returns the
    solutions (S, D), how many steps converged with no joint moving more than ``max_joint_step``
    (the rest are not computed), and whether the step after them converged (it then failed by its
    joint step; True when all did)."""
    from . import kinematics as K

    T_targets = np.ascontiguousarray(np.asarray(T_targets, float).reshape(-1, 4, 4))
    S = len(T_targets)
    out, err = np.zeros((S, chain.dof)), np.full((S, 2), np.inf)
    f = chain.tool_frame
    n = K.ik_path_kernel(
        np.asarray(q_start, float), T_targets, chain.lower, chain.upper, *chain.fk_arrays, f,
        np.eye(4), np.ascontiguousarray(chain.frame_moved_by[f]), chain.joint_frame, chain.joint_axis,
        chain.joint_type, float(damping), int(max_iters), float(pos_tol), float(rot_tol),
        float(max_joint_step), out, err,
    )  # fmt: skip
    n = int(n)
    return out, n, n == S or bool(err[n, 0] < pos_tol and err[n, 1] < rot_tol)


def ik_branches(
    chain: ArmChain,
    T_world_target: np.ndarray,
    count: int = 10,
    *,
    starts: int = 64,
    rng: np.random.Generator | int | None = 0,
    accept=None,
    distinct: float = 0.3,
    max_iters: int = 150,
) -> list[np.ndarray]:
    """Up to ``count`` distinct IK solutions of the tool at T_world_target: ``starts`` random
    configurations within the limits iterate together (as in :func:`solve_ik`); converged
    solutions are deduplicated (two are the same branch when no joint differs by more than
    ``distinct`` rad), screened by ``accept(q) -> bool`` and returned farthest from the joint
    limits first. A redundant arm has a continuum of solutions: these are samples of it at least
    ``distinct`` apart, over every branch the random starts reached."""
    rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
    lo, hi = chain.lower, chain.upper
    q0 = rng.uniform(lo, hi, size=(starts, chain.dof))
    T_fp = np.eye(4)
    qs, err = _converge(chain, T_world_target, q0, chain.tool_frame, T_fp, None, 0.05, max_iters, 1e-4, 1e-3)
    sols: list[np.ndarray] = []
    for q, (pe, re) in zip(qs, err, strict=True):
        if pe >= 1e-4 or re >= 1e-3 or any(np.abs(q - f).max() <= distinct for f in sols):
            continue
        if accept is None or accept(q):
            sols.append(q.copy())
    margin = [float(np.min(np.minimum(q - lo, hi - q) / (hi - lo))) for q in sols]
    return [sols[i] for i in np.argsort(margin)[::-1][:count]]
