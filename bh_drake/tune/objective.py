"""A trial's score from its per-sample rows (pure: numpy and the sweep's stats).

A trial ran the same ``samples`` draws of the uncertainty as every other
trial (common random numbers), so two trials' scores differ only by their
gains. Its rows are the sweep's (``bh_drake.sweep.results``): ``status``,
``success`` and one column per metric.

- ``success_lower_bound``: Wilson's 95 % lower bound of the success rate; a
  sample whose run failed (status error or crashed) counts as a failure.
- a metric's ``mean``, ``median``, ``p95`` (95th percentile) or ``cvar90``
  (the mean of the worst 10 % of samples: the largest for a quantity kept
  small, the smallest for one kept large) over the samples where it is finite.
- a constraint's value is ``stat - max`` (or ``min - stat``): feasible at <= 0,
  Optuna's convention.
"""
from __future__ import annotations

import math

import numpy as np

from ..sweep.stats import numeric_values, wilson_interval


def statistic(values, stat: str, worst_high: bool = True) -> float:
    """``stat`` of the finite ``values`` (NaN if there are none)."""
    v = numeric_values(values)
    if v.size == 0:
        return math.nan
    if stat == "mean":
        return float(np.mean(v))
    if stat == "median":
        return float(np.median(v))
    if stat == "p95":
        return float(np.percentile(v, 95))
    if stat == "cvar90":
        k = max(1, math.ceil(0.1 * v.size))
        tail = np.sort(v)[-k:] if worst_high else np.sort(v)[:k]
        return float(np.mean(tail))
    raise ValueError(f"stat {stat!r}")


def success_counts(rows) -> tuple[int, int]:
    """(successes, samples) of a trial's rows (a list of dicts)."""
    return sum(bool(r["success"]) for r in rows), len(rows)


def objective_value(objective, rows) -> float:
    """The trial's objective (NaN when its metric has no finite value)."""
    k, n = success_counts(rows)
    if objective.kind == "success_lower_bound":
        return wilson_interval(k, n)[0]
    if objective.kind == "success_rate":
        return k / n if n else math.nan
    values = [r[objective.metric] for r in rows if r["status"] == "ok"]
    return statistic(values, objective.stat, worst_high=objective.goal == "minimize")


def constraint_values(constraints, rows) -> list[float]:
    """Each constraint's violation (<= 0: feasible; +inf when its metric has
    no finite value, which no bound can be said to hold for)."""
    out = []
    for c in constraints:
        values = [r[c.metric] for r in rows if r["status"] == "ok"]
        v = statistic(values, c.stat, worst_high=c.bound == "max")
        if math.isnan(v):
            out.append(math.inf)
        else:
            out.append(v - c.value if c.bound == "max" else c.value - v)
    return out


def metric_summary(rows, metrics) -> dict:
    """``{metric:median, metric:p95}`` of each metric over the ok rows."""
    out = {}
    for m in metrics:
        values = [r[m] for r in rows if r["status"] == "ok"]
        out[f"{m}:median"] = statistic(values, "median")
        out[f"{m}:p95"] = statistic(values, "p95")
    return out


def trial_scores(spec, rows) -> dict:
    """Everything a trial's rows give: objective, success counts and interval,
    constraint values and feasibility, and the metric summary."""
    k, n = success_counts(rows)
    lo, hi = wilson_interval(k, n)
    constraints = constraint_values(spec.constraints, rows)
    metrics = list(dict.fromkeys([*spec.sweep.success, *(c.metric for c in spec.constraints),
                                  *([spec.objective.metric] if spec.objective.metric else [])]))
    return {"objective": objective_value(spec.objective, rows), "n_samples": n,
            "n_success": k, "success_rate": k / n if n else math.nan,
            "success_low": lo, "success_high": hi,
            "n_error": sum(r["status"] != "ok" for r in rows),
            "constraints": constraints, "feasible": all(c <= 0 for c in constraints),
            "summary": metric_summary(rows, metrics)}


def is_better(a: float, b: float, goal: str) -> bool:
    return a > b if goal == "maximize" else a < b


def trials_to_fraction(values, goal: str, fraction: float = 0.95) -> int | None:
    """The number of trials (in order) after which the running best first
    reached ``fraction`` of the final best: at least fraction x best when
    maximizing, at most best / fraction when minimizing (None without a value)."""
    finite = [(i, v) for i, v in enumerate(values) if v is not None and math.isfinite(v)]
    if not finite:
        return None
    best = max(v for _, v in finite) if goal == "maximize" else min(v for _, v in finite)
    if goal == "maximize" and best <= 0:
        return None                      # nothing was reached: no fraction of it either
    target = fraction * best if goal == "maximize" else (best / fraction if best >= 0
                                                         else best * fraction)
    for i, v in finite:
        if (v >= target) if goal == "maximize" else (v <= target):
            return i + 1
    return None
