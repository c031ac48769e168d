"""Fingertip inverse kinematics on any hand's tip kinematics (pure)."""
from __future__ import annotations

import numpy as np


def tip_ik(tip_centers, tip_jacobians, q0, targets, limits, rows=None, joints=None,
           steps: int = 80, tol: float = 1e-9) -> tuple[np.ndarray, bool]:
    """(q, converged): Gauss-Newton from ``q0`` putting the tip-sphere centres
    ``rows`` (default all) at ``targets`` (k x 3, m, W), moving only ``joints``
    (default all) and clipping them to ``limits`` (nq x 2, rad) each step;
    converged when every residual is below ``tol`` (m) within ``steps``.
    ``tip_centers(q)`` (n x 3) and ``tip_jacobians(q)`` (n x 3 x nq) are the hand's."""
    q = np.asarray(q0, float).copy()
    rows = slice(None) if rows is None else rows
    joints = np.arange(q.size) if joints is None else np.asarray(joints)
    lo, hi = np.asarray(limits, float)[joints].T
    for _ in range(steps):
        r = (targets - tip_centers(q)[rows]).ravel()
        if np.max(np.abs(r)) < tol:
            return q, True
        J = tip_jacobians(q)[rows][:, :, joints].reshape(-1, joints.size)
        q[joints] = np.clip(q[joints] + np.linalg.lstsq(J, r, rcond=None)[0], lo, hi)
    return q, False
