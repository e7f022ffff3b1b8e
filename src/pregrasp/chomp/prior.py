"""The smoothness prior of CHOMP and its metric A (paper Sec. IV-A).

A trajectory xi has N waypoints (rows) over time [0, 1], dt = 1 / (N - 1). The goal waypoint is
fixed; the start is fixed or free. With D_v the velocity finite-difference operator scaled by
1/sqrt(dt) (and D_a the acceleration one scaled by sqrt(dt) / dt^2),

    f_prior = 1/2 ||K xi + e||^2 = w_v/2 sum |q'|^2 dt + w_a/2 sum |q''|^2 dt,        (9)

K = D[:, free], e = D[:, fixed] xi_fixed, and A = K^T K (7). A is banded (tri- or penta-diagonal)
and positive definite whenever at least one waypoint is fixed; it is factored once with a banded
Cholesky and applied through banded solves, never a dense inverse.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import cho_solve_banded, cholesky_banded


def difference_operator(N: int, velocity_weight: float = 1.0, acceleration_weight: float = 0.0) -> np.ndarray:
    """Stacked, weighted finite-difference operator D over all N waypoints, shape (M, N)."""
    dt = 1.0 / (N - 1)
    rows = []
    if velocity_weight > 0:
        Dv = (np.eye(N, k=1) - np.eye(N))[:-1] / np.sqrt(dt)
        rows.append(np.sqrt(velocity_weight) * Dv)
    if acceleration_weight > 0:
        Da = (np.eye(N, k=2) - 2 * np.eye(N, k=1) + np.eye(N))[:-2] * np.sqrt(dt) / dt**2
        rows.append(np.sqrt(acceleration_weight) * Da)
    return np.vstack(rows)


@dataclass(frozen=True)
class SmoothnessPrior:
    """The prior's operators for a trajectory whose waypoints ``free`` are variables."""

    N: int
    free: np.ndarray  # indices of the free waypoints (sorted)
    M: np.ndarray  # D^T D over all waypoints, (N, N) -- the prior's Hessian
    chol: np.ndarray  # banded Cholesky factor of A = M[free][:, free] (upper form)
    bandwidth: int
    a_first: np.ndarray  # A^-1 e_0: the first column of A^-1 (the start waypoint), (n,)

    @classmethod
    def build(cls, N: int, start_free: bool, velocity_weight: float = 1.0, acceleration_weight: float = 0.0):
        if N < 3:
            raise ValueError("a trajectory needs at least 3 waypoints")
        D = difference_operator(N, velocity_weight, acceleration_weight)
        M = D.T @ D
        free = np.arange(0 if start_free else 1, N - 1)
        A = M[np.ix_(free, free)]
        u = 2 if acceleration_weight > 0 else 1
        ab = np.zeros((u + 1, len(free)))
        for k in range(u + 1):  # upper banded storage: ab[u - k, j] = A[j - k, j]
            ab[u - k, k:] = np.diagonal(A, k)
        chol = cholesky_banded(ab)
        e0 = np.zeros(len(free))
        e0[0] = 1.0
        a_first = cho_solve_banded((chol, False), e0)
        return cls(N, free, M, chol, u, a_first)

    @property
    def start_free(self) -> bool:
        return self.free[0] == 0

    def value_and_gradient(self, xi: np.ndarray) -> tuple[float, np.ndarray]:
        """f_prior and its gradient over all waypoints, (N, D) (rows of fixed waypoints included)."""
        g = self.M @ xi
        return 0.5 * float(np.sum(xi * g)), g

    def solve(self, g_free: np.ndarray) -> np.ndarray:
        """A^-1 g for g over the free waypoints, (n, D)."""
        return cho_solve_banded((self.chol, False), g_free, check_finite=False)
