"""Joint reference: a quintic rise from rest to the targets, then a hold."""
from __future__ import annotations

import numpy as np
from pydrake.polynomial import Polynomial
from pydrake.trajectories import PiecewisePolynomial


def quintic_rise(q0, q1, rise_time: float, hold_until: float,
                 start_time: float = 0.0) -> PiecewisePolynomial:
    """q(t) from q0 to q1 in ``rise_time`` s with zero rate and acceleration at
    both ends (minimum jerk), then constant q1 until ``hold_until`` s.

    With rise_time = 0 it is the paper's step: constant q1 from t = 0. With
    ``start_time`` > 0 it holds q0 until then and rises after.
    Feed it to ``TrajectorySource(traj, output_derivative_order=1)`` for
    [q_d; v_d] and to a second source of ``traj.derivative(2)`` for a_d.
    """
    q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
    n = q0.size
    if rise_time <= 0:
        return PiecewisePolynomial.ZeroOrderHold([0.0, hold_until],
                                                 np.column_stack([q1, q1]))
    T, dq = rise_time, q1 - q0
    # s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 with tau = t / T (local time of the segment).
    rise = np.empty((n, 1), dtype=object)
    hold = np.empty((n, 1), dtype=object)
    for i in range(n):
        c = dq[i]
        rise[i, 0] = Polynomial([q0[i], 0.0, 0.0, 10 * c / T**3, -15 * c / T**4,
                                 6 * c / T**5])
        hold[i, 0] = Polynomial([q1[i]])
    end = max(hold_until, start_time + 2 * T)
    if start_time <= 0:
        return PiecewisePolynomial([rise, hold], [0.0, T, end])
    before = np.empty((n, 1), dtype=object)
    for i in range(n):
        before[i, 0] = Polynomial([q0[i]])
    return PiecewisePolynomial([before, rise, hold],
                               [0.0, start_time, start_time + T, end])


def quintic_through(points, rise_time: float, hold_until: float) -> PiecewisePolynomial:
    """q(t) through ``points`` (k >= 2 vectors) in ``rise_time`` s: a minimum-jerk
    quintic from each to the next, at rest at each, the segments equally long,
    then constant at the last until ``hold_until`` s. Two points: quintic_rise."""
    points = [np.asarray(p, float) for p in points]
    if len(points) == 2:
        return quintic_rise(points[0], points[1], rise_time, hold_until)
    T = rise_time / (len(points) - 1)
    segments = []
    for q_start, q_end in zip(points[:-1], points[1:]):
        seg = np.empty((q_start.size, 1), dtype=object)
        for i, (a, c) in enumerate(zip(q_start, q_end - q_start)):
            seg[i, 0] = Polynomial([a, 0.0, 0.0, 10 * c / T**3, -15 * c / T**4, 6 * c / T**5])
        segments.append(seg)
    hold = np.empty((points[-1].size, 1), dtype=object)
    for i, a in enumerate(points[-1]):
        hold[i, 0] = Polynomial([a])
    breaks = [k * T for k in range(len(points))]
    return PiecewisePolynomial(segments + [hold],
                               breaks + [max(hold_until, breaks[-1] + T)])


def quintic_there_and_back(q1, rise_time: float, hold_time: float,
                           hold_until: float) -> PiecewisePolynomial:
    """q(t) from 0 to q1 in ``rise_time`` s (minimum jerk), held ``hold_time`` s,
    back to 0 in ``rise_time`` s, then 0 until ``hold_until`` s."""
    q1 = np.asarray(q1, float)
    T = rise_time
    segments = []
    for q_start, q_end in ((np.zeros_like(q1), q1), (q1, q1), (q1, np.zeros_like(q1)),
                           (np.zeros_like(q1), np.zeros_like(q1))):
        seg = np.empty((q1.size, 1), dtype=object)
        for i, (a, c) in enumerate(zip(q_start, q_end - q_start)):
            seg[i, 0] = Polynomial([a, 0.0, 0.0, 10 * c / T**3, -15 * c / T**4, 6 * c / T**5])
        segments.append(seg)
    t1, t2 = T + hold_time, 2 * T + hold_time
    return PiecewisePolynomial(segments, [0.0, T, t1, t2, max(hold_until, t2 + T)])
