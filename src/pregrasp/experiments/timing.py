"""Timing two CHOMP set-ups against each other on a shared, noisy machine."""

from __future__ import annotations

import time

import numpy as np

from ..chomp import Chomp


def paired_timing(plain: Chomp, constrained: Chomp, xi0: np.ndarray, repeats: int = 15) -> dict:
    """Runs both optimizers from ``xi0`` in interleaved pairs (after one warm-up run each, which
    also compiles the kernels), so each pair sees the same machine load. Both should run a fixed
    number of iterations (tolerance 0). Returns the median times per run and per iteration, and
    the median and quartiles of the per-pair ratio constrained / plain."""
    plain.optimize(xi0), constrained.optimize(xi0)
    tp, tc = [], []
    for _ in range(repeats):
        for opt, acc in ((plain, tp), (constrained, tc)):
            t = time.perf_counter()
            opt.optimize(xi0)
            acc.append(time.perf_counter() - t)
    ratios = np.array(tc) / np.array(tp)
    n_p, n_c = plain.options.iterations, constrained.options.iterations
    return {
        "iter_ms_plain": 1e3 * float(np.median(tp)) / n_p,
        "iter_ms_constrained": 1e3 * float(np.median(tc)) / n_c,
        "hundred_ms_plain": 1e5 * float(np.median(tp)) / n_p,
        "hundred_ms_constrained": 1e5 * float(np.median(tc)) / n_c,
        "ratio": float(np.median(ratios)),
        "ratio_quartiles": [float(x) for x in np.percentile(ratios, [25, 75])],
        "repeats": repeats,
    }
