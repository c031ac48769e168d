"""The statistics a sweep's summary and figures share (a leaf: numpy only)."""
from __future__ import annotations

import math

import numpy as np

Z95 = 1.959963984540054          # the standard normal's 97.5 % quantile


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson's score interval of a binomial proportion (95 % by default);
    (0, 1) when n = 0."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == n else min(1.0, centre + half)
    return lo, hi


def numeric_values(series) -> np.ndarray:
    """The finite values of a metric column (true/false as 1/0, nulls dropped)."""
    vals = []
    for v in series:
        if isinstance(v, (bool, np.bool_)):
            vals.append(float(v))
        elif isinstance(v, (int, float, np.integer, np.floating)) and math.isfinite(v):
            vals.append(float(v))
    return np.asarray(vals, dtype=float)


def metric_stats(series) -> dict:
    """n, median, 5th and 95th percentiles of a metric column's finite values."""
    v = numeric_values(series)
    if v.size == 0:
        return {"n": 0, "median": None, "p5": None, "p95": None}
    p5, med, p95 = np.percentile(v, [5, 50, 95])
    return {"n": int(v.size), "median": float(med), "p5": float(p5), "p95": float(p95)}
