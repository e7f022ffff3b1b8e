"""Shared timing helper for the benchmark scripts (each prints one JSON object)."""

from __future__ import annotations

import time

import numpy as np


def median_us(fn, repeats: int = 300, warmup: int = 20) -> float:
    """Median wall time of fn() in microseconds (after warm-up, so JIT compilation is excluded)."""
    for _ in range(warmup):
        fn()
    ts = np.empty(repeats)
    for i in range(repeats):
        t = time.perf_counter()
        fn()
        ts[i] = time.perf_counter() - t
    return float(np.median(ts) * 1e6)
