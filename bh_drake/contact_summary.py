"""Per-finger contact summary of the object's contacts (compiled, pure): what
bh_drake.systems.contact_force_sensor reports. W frame, m, N, N m.

Scalar arithmetic in compiled functions: a step has a handful of contacts,
and numpy's per-call cost dominated on arrays that small.
"""
import math

import numpy as np
from numba import njit

from .object_kinematics import _quaternion_to_rotation

# The summary's parts for n fingers, in its order: (name, size).
def summary_parts(n: int) -> tuple:
    """Forces, points, normals (3n each), normal forces (n), moments (3n), the
    external wrench (6): ContactForceSensor's ports."""
    return (("contact_forces", 3 * n), ("contact_points", 3 * n), ("contact_normals", 3 * n),
            ("normal_forces", n), ("contact_moments", 3 * n), ("external_wrench", 6))


def summary_size(n: int) -> int:
    return 13 * n + 6


# The object shapes the inward normal knows (ContactForceSensor's ``shape``).
SHAPE_CODES = {"box": 0, "sphere": 1, "cylinder": 2}


@njit(cache=True)
def _sign(x):
    return 1.0 if x > 0 else (-1.0 if x < 0 else 0.0)


@njit(cache=True)
def inward_normal(R, p_o, P, fallback, shape, half):
    """Inward unit normal (W, 3) of the object's surface nearest the point P:
    box (``half``: half sizes): the face P lies on; sphere: radial; cylinder
    (``half``: radius, half length): radial on its side or a cap's. R: R_WO;
    ``fallback`` where that is undefined (at the centre)."""
    d0, d1, d2 = P[0] - p_o[0], P[1] - p_o[1], P[2] - p_o[2]
    p = np.empty(3)                                   # P in the object frame
    for j in range(3):
        p[j] = R[0, j] * d0 + R[1, j] * d1 + R[2, j] * d2
    n_O = np.zeros(3)
    if shape == 0:
        k, best = 0, abs(p[0]) / half[0]
        for j in range(1, 3):
            ratio = abs(p[j]) / half[j]
            if ratio > best:
                k, best = j, ratio
        n_O[k] = -_sign(p[k])
    elif shape == 1:
        n_O[0], n_O[1], n_O[2] = -p[0], -p[1], -p[2]
    elif math.hypot(p[0], p[1]) / half[0] >= abs(p[2]) / half[1]:
        n_O[0], n_O[1] = -p[0], -p[1]                 # the cylinder's side
    else:
        n_O[2] = -_sign(p[2])                         # a cap
    n = np.empty(3)
    for i in range(3):
        n[i] = R[i, 0] * n_O[0] + R[i, 1] * n_O[1] + R[i, 2] * n_O[2]
    norm = math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
    if norm < 1e-12:
        n = fallback.copy()
        norm = math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
    return n / norm if norm > 1e-12 else np.zeros(3)


@njit(cache=True)
def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


@njit(cache=True)
def _finger_summary(out, i, n_fingers, f, pw, nw, m_O, wsum, p_o):
    """Finger i's (of n_fingers) force, force-weighted centroid, unit normal,
    normal force and moment about the centroid (from m_O, about p_o) into its
    summary slots."""
    pt = pw / wsum
    norm = math.sqrt(nw[0] * nw[0] + nw[1] * nw[1] + nw[2] * nw[2])
    n = nw / norm if norm > 0 else np.zeros(3)
    m = m_O - _cross(pt - p_o, f)
    k = 3 * n_fingers
    out[3 * i:3 * i + 3] = f
    out[k + 3 * i:k + 3 * i + 3] = pt
    out[2 * k + 3 * i:2 * k + 3 * i + 3] = n
    out[3 * k + i] = f[0] * n[0] + f[1] * n[1] + f[2] * n[2]
    out[3 * k + n_fingers + 3 * i:3 * k + n_fingers + 3 * i + 3] = m


@njit(cache=True)
def hydroelastic_rows(signs, wrenches, points):
    """summarize_contacts' rows (k, 12) of k hydroelastic contacts: each one's
    F_Ac_W coefficients ([moment; force] on geometry M, 6) times ``signs``
    (+1: M is the object's, -1: N is), its centroid; the fallback normal is
    the force's direction."""
    rows = np.empty((signs.shape[0], 12))
    for c in range(signs.shape[0]):
        for j in range(3):
            rows[c, j] = signs[c] * wrenches[c, 3 + j]
            rows[c, 3 + j] = points[c, j]
            rows[c, 6 + j] = signs[c] * wrenches[c, j]
            rows[c, 9 + j] = rows[c, j]
    return rows


@njit(cache=True)
def summarize_contacts(fingers, rows, q_WO, p_o, shape, half, n_fingers):
    """ContactForceSensor's summary (summary_size(n_fingers), summary_parts'
    layout) from its contacts: ``fingers`` (k, the finger index or -1),
    ``rows`` (k, 12: force on the object, point, moment about the point,
    fallback normal), the object's quaternion q_WO (wxyz) and origin p_o. Per
    finger (and, in row n_fingers, the rest): force, w p, w n, moment about
    p_o, with w = |force|."""
    R = _quaternion_to_rotation(q_WO)
    rest = n_fingers
    f, pw = np.zeros((rest + 1, 3)), np.zeros((rest + 1, 3))
    nw, mom = np.zeros((rest + 1, 3)), np.zeros((rest + 1, 3))
    wsum = np.zeros(rest)
    for c in range(fingers.shape[0]):
        i = fingers[c] if fingers[c] >= 0 else rest
        F, P, M = rows[c, 0:3], rows[c, 3:6], rows[c, 6:9]
        f[i] += F
        mom[i] += _cross(P - p_o, F) + M
        if i == rest:
            continue
        w = math.sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2])
        wsum[i] += w
        pw[i] += w * P
        nw[i] += w * inward_normal(R, p_o, P, rows[c, 9:12], shape, half)
    out = np.zeros(13 * rest + 6)
    end = 13 * rest                                   # every contact not a finger's
    out[end:end + 3], out[end + 3:end + 6] = f[rest], mom[rest]
    for i in range(rest):
        if wsum[i] > 0:
            _finger_summary(out, i, rest, f[i], pw[i], nw[i], mom[i], wsum[i], p_o)
    return out


@njit(cache=True)
def contact_summary(fingers, signs, wrenches, points, point_rows, x_obj, shape, half,
                    n_fingers):
    """ContactForceSensor's summary for ``n_fingers`` in one call: the hydroelastic
    contacts (``signs``, ``wrenches``, ``points`` as hydroelastic_rows takes
    them), then the point pairs' ``point_rows`` (m, 12), ``fingers`` the finger
    of each in that order, ``x_obj`` the object's free-body state (13). One
    call: each from Python costs more than its arithmetic."""
    k = signs.shape[0]
    rows = np.empty((k + point_rows.shape[0], 12))
    rows[:k] = hydroelastic_rows(signs, wrenches, points)
    rows[k:] = point_rows
    return summarize_contacts(fingers, rows, x_obj[:4].copy(), x_obj[4:7].copy(), shape, half,
                              n_fingers)
