"""Metrics computed from logs only (pure numpy), so CLI, notebooks and tests agree.

Names and units follow design.md section 4; the suffix gives the unit.
"""
from __future__ import annotations

import numpy as np


def joint_metrics(t, q, q_target, q_desired, tau) -> dict:
    """Joint-tracking metrics.

    t: (N,) s; q: (N, n) rad; q_target: (n,) the step's final value;
    q_desired: (N, n) the reference the controller tracked; tau: (N, n) N m.

    - settling_time_s: last time any joint is outside 2% of its step (from q(0)).
    - overshoot_rad: largest excursion past any target, in the step's direction.
    - final_error_rad: max over joints of mean |q - q_target| over the last 10%.
    - rms_error_rad: RMS of q - q_desired over all joints and samples.
    - torque_tv: total variation of tau per second, summed over joints (N m/s).
    """
    t, q, tau = np.asarray(t), np.asarray(q), np.asarray(tau)
    q_target = np.asarray(q_target)
    step = q_target - q[0]
    err = q - q_target
    band = 0.02 * np.maximum(np.abs(step), 1e-12)
    outside = np.any(np.abs(err) > band, axis=1)
    settling = float(t[np.nonzero(outside)[0][-1]]) if outside.any() else 0.0
    past = np.sign(step) * err
    overshoot = float(max(0.0, past.max()))
    tail = t >= t[0] + 0.9 * (t[-1] - t[0])
    final = float(np.max(np.mean(np.abs(err[tail]), axis=0)))
    rms = float(np.sqrt(np.mean((q - q_desired) ** 2)))
    span = max(t[-1] - t[0], 1e-12)
    tv = float(np.sum(np.abs(np.diff(tau, axis=0))) / span)
    return {"settling_time_s": settling, "overshoot_rad": overshoot,
            "final_error_rad": final, "rms_error_rad": rms, "torque_tv": tv}


def all_finite(metrics: dict) -> bool:
    return all(np.isfinite(v) for v in metrics.values() if isinstance(v, (int, float)))
