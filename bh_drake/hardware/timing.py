"""A real-time loop's figures from its records (pure numpy): the loop rate, the
jitter, the deadline misses and the command-to-status round trip."""
from __future__ import annotations

import numpy as np


def loop_metrics(ticks, period: float) -> dict:
    """From (t s, wall s) ticks of a loop of ``period`` s (LoopClock):

    - loop_rate_hz: ticks per wall second, (n - 1) / (wall_n - wall_1).
    - jitter_p50_ms, jitter_p99_ms: percentiles of |wall interval - period|.
    - deadline_misses: ticks later than one period behind their schedule
      wall_1 + (t - t_1) (the loop fell behind real time there).
    - max_lag_ms: the largest lag behind that schedule.
    """
    a = np.asarray(ticks, float).reshape(-1, 2)
    if len(a) < 3:
        nan = float("nan")
        return {"loop_rate_hz": nan, "jitter_p50_ms": nan, "jitter_p99_ms": nan,
                "deadline_misses": 0, "max_lag_ms": nan, "ticks": int(len(a))}
    t, wall = a[:, 0], a[:, 1]
    jitter = np.abs(np.diff(wall) - period) * 1e3
    lag = (wall - wall[0]) - (t - t[0])
    return {"loop_rate_hz": float((len(a) - 1) / (wall[-1] - wall[0])),
            "jitter_p50_ms": float(np.percentile(jitter, 50)),
            "jitter_p99_ms": float(np.percentile(jitter, 99)),
            "deadline_misses": int(np.sum(lag > period)),
            "max_lag_ms": float(lag.max() * 1e3), "ticks": int(len(a))}


def round_trip_metrics(receipts, sent_at) -> dict:
    """From (time s at receipt, the command utime it echoes, us) per status
    received and ``sent_at`` (utime -> the command's send time s, or None if
    unknown): for each command echoed, the time from its sending to the first
    status that echoes it. round_trip_p50_ms, _p99_ms, _max_ms and how many.
    The two times are on one clock: the wall clock in real time, or simulated
    time in lockstep."""
    first = {}
    for received, utime in receipts:
        if utime in first:
            continue
        sent = sent_at(utime)
        if sent is not None:
            first[utime] = received - sent
    rt = np.array(list(first.values())) * 1e3
    if rt.size == 0:
        nan = float("nan")
        return {"round_trip_p50_ms": nan, "round_trip_p99_ms": nan, "round_trip_max_ms": nan,
                "round_trips": 0}
    return {"round_trip_p50_ms": float(np.percentile(rt, 50)),
            "round_trip_p99_ms": float(np.percentile(rt, 99)),
            "round_trip_max_ms": float(rt.max()), "round_trips": int(rt.size)}
