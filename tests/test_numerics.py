"""The numerics that carry the method, against dense and independent oracles: the Woodbury metric
step of (11a)-(11c), the multi-waypoint constraint path, and the joint-limit projection as the
smallest A-metric correction (a bounded least-squares solve)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.optimize import lsq_linear

from pregrasp.chomp.optimizer import Chomp, metric_step_kernel, start_metric_kernel
from pregrasp.chomp.prior import SmoothnessPrior

N, D, LAM = 12, 3, 7.0


def _dense_step(Minv, G, Cfull, h):
    """(11a)+(11b) and (11c) in the dense metric: the oracle."""
    mg = Minv @ G
    if Cfull.shape[0] == 0:
        return -mg, np.zeros_like(mg)
    S = Cfull @ Minv @ Cfull.T
    step = -mg + Minv @ Cfull.T @ np.linalg.solve(S, Cfull @ mg)
    offset = -Minv @ Cfull.T @ np.linalg.solve(S, h)
    return step, offset


def _psd(rng, d):
    B = rng.normal(size=(d, d))
    return B @ B.T + 0.1 * np.eye(d)


@pytest.mark.parametrize("case", ["start_cost_and_start_constraint", "constraint_at_k", "start_cost_only"])
@pytest.mark.parametrize("acc", [0.0, 0.5])
def test_the_woodbury_metric_step_equals_the_dense_solve(case, acc, rng):
    prior = SmoothnessPrior.build(N, start_free=True, acceleration_weight=acc)
    n = len(prior.free)
    A = prior.M[np.ix_(prior.free, prior.free)]
    G = rng.normal(size=(n, D))
    H0 = _psd(rng, D) if case != "constraint_at_k" else None
    k = 0 if case == "start_cost_and_start_constraint" else 5
    m = 0 if case == "start_cost_only" else 2
    C, h = rng.normal(size=(m, D)), rng.normal(size=m)
    # the metric: lam A (x) I, plus the start cost's Hessian on the start waypoint's block
    M = LAM * np.kron(A, np.eye(D))
    if H0 is not None:
        M[:D, :D] += H0
    Cfull = np.zeros((m, n * D))
    Cfull[:, k * D : (k + 1) * D] = C
    step_d, off_d = _dense_step(np.linalg.inv(M), G.reshape(-1), Cfull, h)
    # the kernel, fed as Chomp._step feeds it
    u = prior.solve(G)
    a0 = prior.a_first
    if H0 is not None:
        P, w = start_metric_kernel(LAM, a0[0], H0, np.ascontiguousarray(u[0]))
    else:
        P, w = np.eye(D) / LAM, np.zeros(D)
    e = np.zeros(n)
    e[k] = 1.0
    col = prior.solve(e)
    step, offset = np.empty_like(u), np.empty_like(u)
    metric_step_kernel(u, a0, col, k, C, h, P, w, LAM, step, offset)
    np.testing.assert_allclose(step.reshape(-1), step_d, rtol=1e-9, atol=1e-11)
    np.testing.assert_allclose(offset.reshape(-1), off_d, rtol=1e-9, atol=1e-11)
    if m:  # and the step keeps the linearized constraint: C (x + step + offset)_k changes by -h
        np.testing.assert_allclose(C @ (step[k] + offset[k]), -h, atol=1e-9)


def test_the_multi_waypoint_constraint_path_equals_the_dense_solve(rng):
    """Constraints at several waypoints take the general path, in the metric A alone (the start
    cost's Hessian is not part of it: documented in Chomp._step)."""
    prior = SmoothnessPrior.build(N, start_free=True)
    n = len(prior.free)
    A = prior.M[np.ix_(prior.free, prior.free)]
    wps = [0, 4, 9]
    Cs = [rng.normal(size=(m, D)) for m in (2, 1, 2)]
    hs = [rng.normal(size=C.shape[0]) for C in Cs]
    pos = {int(w): i for i, w in enumerate(prior.free)}
    cols = {}
    for w in wps:
        e = np.zeros(n)
        e[pos[w]] = 1.0
        cols[pos[w]] = prior.solve(e)
    fake = SimpleNamespace(
        problem=SimpleNamespace(constraints=[SimpleNamespace(waypoint=w) for w in wps]),
        _pos=pos,
        _ainv_cols=cols,
    )
    fake._constraint_terms = lambda Cs_: Chomp._constraint_terms(fake, Cs_)
    G = rng.normal(size=(n, D))
    u = prior.solve(G)
    proj, offs = Chomp._apply_constraints_general(fake, u, hs, Cs)
    # Chomp._step returns (-proj / lam, -offs); the oracle in the metric lam A (x) I
    Cfull = np.zeros((sum(C.shape[0] for C in Cs), n * D))
    r = 0
    for w, C in zip(wps, Cs, strict=True):
        Cfull[r : r + C.shape[0], pos[w] * D : (pos[w] + 1) * D] = C
        r += C.shape[0]
    Minv = np.linalg.inv(LAM * np.kron(A, np.eye(D)))
    step_d, off_d = _dense_step(Minv, G.reshape(-1), Cfull, np.concatenate(hs))
    np.testing.assert_allclose((-proj / LAM).reshape(-1), step_d, rtol=1e-9, atol=1e-11)
    np.testing.assert_allclose((-offs).reshape(-1), off_d, rtol=1e-9, atol=1e-11)


@pytest.mark.parametrize("trial", range(6))
def test_the_limit_projections_against_a_qp_solver(trial):
    """ "exact" is the smallest A-metric correction: min (x - x0)^T A (x - x0) subject to
    lo <= x <= hi, checked against scipy's bounded least squares on the Cholesky factor of A (an
    independent QP solver). "pinned" (the default) is feasible and costs at least as much."""
    from pregrasp.chomp.optimizer import _box_projection, _pinned_projection

    rng = np.random.default_rng(100 + trial)
    prior = SmoothnessPrior.build(40, start_free=trial % 2 == 0, acceleration_weight=0.3 * (trial % 3))
    A = prior.M[np.ix_(prior.free, prior.free)]
    n = len(prior.free)
    L = np.linalg.cholesky(A).T  # A = L^T L
    t = np.linspace(0, 1, n)
    lo, hi = -1.0, 0.8
    x0 = 1.4 * np.sin(2 * np.pi * (t + rng.uniform())) + rng.normal(0, 0.2, n)
    qp = lsq_linear(L, L @ x0, bounds=(lo, hi), method="bvls", tol=1e-14).x

    def cost(x):
        return (x - x0) @ A @ (x - x0)

    exact, pinned = _box_projection(prior, x0, lo, hi), _pinned_projection(prior, x0, lo, hi)
    for x in (exact, pinned):
        assert np.all(x >= lo - 1e-12) and np.all(x <= hi + 1e-12)
    assert cost(exact) <= cost(qp) * (1 + 1e-9) + 1e-12, (cost(exact), cost(qp))
    assert cost(pinned) >= cost(qp) * (1 - 1e-9)


def test_chomp_uses_the_projection_its_options_name():
    fake = SimpleNamespace(
        problem=SimpleNamespace(chain=SimpleNamespace(lower=np.array([-1.0]), upper=np.array([1.0]))),
        prior=SmoothnessPrior.build(20, start_free=True),
        options=SimpleNamespace(limit_projection="exact"),
    )
    x0 = (1.5 * np.sin(np.linspace(0, 6, 19)))[:, None]
    from pregrasp.chomp.optimizer import _box_projection, _pinned_projection

    np.testing.assert_allclose(
        Chomp._project_limits(fake, x0)[:, 0], _box_projection(fake.prior, x0[:, 0], -1, 1)
    )
    fake.options.limit_projection = "pinned"
    np.testing.assert_allclose(
        Chomp._project_limits(fake, x0)[:, 0], _pinned_projection(fake.prior, x0[:, 0], -1, 1)
    )
