"""The paper's hand's contact Jacobians and grasp analysis, in its closed forms
(pure numpy and numba): what a three-finger grasp of its 8 joints can do to
the object.

Eq. 5 (G^T x_o' = J_h q') with 8 joints and 9 contact-velocity components:
eq. 12's inverse does not exist, so the object twists the fingers can produce
without breaking contact are those whose contact velocities G^T V lie in the
range of J_h. Frames: W (palm); twists V = [v_WO; w_WO] at the object's COM.
Any other hand takes these from its plant (bh_drake.hands.base.Hand).
"""
import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from ...grasp_analysis import grasp_matrix
from . import kinematics as kin


@dataclass
class GraspAnalysis:
    G: np.ndarray               # (6, 9) grasp matrix, eq. 1-2
    J_h: np.ndarray             # (9, 8) stacked contact-point Jacobians
    rank_G: int
    rank_J_h: int
    manipulable: np.ndarray     # (6, k) orthonormal basis of producible object twists
    blocked: np.ndarray         # (6, 6 - k) the twists the grasp cannot produce
    singular_values: np.ndarray  # of (I - J_h J_h^+) G^T, ascending; ~0 = manipulable


def contact_jacobian(q, p_WC, angular: bool = False):
    """(9, 8) Jacobian of the contact points p_WC (3 x 3, rows f1..f3), each
    taken as fixed on its distal link: J_WTc + the shift from the tip-sphere
    centre to the contact point (p_WC - p_WTc). With ``angular`` also the three
    distal links' angular-velocity Jacobians (3, 3, 8) it was built from."""
    J, J_w = _contact_jacobian(kin._check_q(q), np.asarray(p_WC, float).reshape(3, 3))
    return (J, J_w) if angular else J


@njit(cache=True)
def _contact_jacobian(q, p_WC):
    p_Tc, J = kin._tip_kinematics(q, kin.L_TIP_CENTER)
    J_w = _distal_angular_jacobians(q)
    for i in range(3):
        # A point on the distal link off its axis: v = v_Tc + w_distal x r, i.e.
        # J_i -= [r x] J_w,i.
        x, y, z = p_WC[i, 0] - p_Tc[i, 0], p_WC[i, 1] - p_Tc[i, 1], p_WC[i, 2] - p_Tc[i, 2]
        for col in range(kin.NUM_JOINTS):
            a, b, c = J_w[i, 0, col], J_w[i, 1, col], J_w[i, 2, col]
            J[i, 0, col] -= -z * b + y * c
            J[i, 1, col] -= z * a - x * c
            J[i, 2, col] -= -y * a + x * b
    return J.reshape(9, kin.NUM_JOINTS), J_w


@njit(cache=True)
def paper_object_contacts(q, p_WC, n_W, m_W, n_plan):
    """The paper's hand's object contacts (Hand.object_contacts), its closed
    forms: p_WC, n, m (3 x 3 each) from the sensor's (9 each), a finger with no
    contact this step at its planned push n_plan (3 x 3) on its tip sphere
    with no moment; then _contact_jacobian of those points: J (9, 8) and the
    distal links' angular-velocity Jacobians J_w (9, 8)."""
    p_c, n_c, m_c = p_WC.copy().reshape(3, 3), n_W.copy().reshape(3, 3), \
        m_W.copy().reshape(3, 3)
    tips = np.empty((0, 3))
    for i in range(3):
        if n_c[i, 0] == 0.0 and n_c[i, 1] == 0.0 and n_c[i, 2] == 0.0:
            if tips.shape[0] == 0:
                tips = kin._tip_kinematics(q, kin.L_TIP_CENTER)[0]
            n_c[i] = n_plan[i]
            p_c[i] = tips[i] + kin.TIP_RADIUS * n_c[i]
            m_c[i] = 0.0
    J, J_w = _contact_jacobian(q, p_c)
    return p_c, n_c, m_c, J, np.ascontiguousarray(J_w).reshape(9, kin.NUM_JOINTS)


def distal_angular_jacobians(q) -> np.ndarray:
    """(3, 3, 8): distal_angular_jacobian of f1, f2, f3 at once."""
    return _distal_angular_jacobians(kin._check_q(q))


# Per finger (f1, f2, f3): the spread's sign, its column (-1: none), the flexion
# columns.
_SIGN_A = np.array([1.0, -1.0, 0.0])
_SPREAD_A = np.array([kin.FINGER_JOINTS["f1"][0], kin.FINGER_JOINTS["f2"][0], -1])
_FLEX_A = np.array([kin.FINGER_JOINTS[f][-2:] for f in kin.FINGERS])


@njit(cache=True)
def _distal_angular_jacobians(q):
    J = np.zeros((3, 3, kin.NUM_JOINTS))
    for i in range(2):
        sign, spread = _SIGN_A[i], _SPREAD_A[i]
        J[i, 2, spread] = sign
        # Both flexion axes are the knuckle's x axis, turned by the spread.
        cx, sx = math.cos(sign * q[spread]), math.sin(sign * q[spread])
        for col in _FLEX_A[i]:
            J[i, 0, col], J[i, 1, col] = cx, sx
    for col in _FLEX_A[2]:
        J[2, 0, col] = -1.0                         # F3's knuckle is yawed by pi
    return J


def distal_angular_jacobian(q, finger: str) -> np.ndarray:
    """(3, 8) angular-velocity Jacobian of ``finger``'s distal link in W."""
    return distal_angular_jacobians(q)[kin.FINGERS.index(finger)]


def analyze_grasp(q, p_WC, p_WO, tol: float = 1e-8) -> GraspAnalysis:
    G = grasp_matrix(np.asarray(p_WC), np.asarray(p_WO))
    J = contact_jacobian(q, p_WC)
    P_perp = np.eye(9) - J @ np.linalg.pinv(J)
    _, sv, Vt = np.linalg.svd(P_perp @ G.T)
    order = np.argsort(sv)
    sv, Vt = sv[order], Vt[order]
    scale = max(1.0, np.linalg.norm(G))
    k = int(np.sum(sv < tol * scale))
    return GraspAnalysis(G, J, int(np.linalg.matrix_rank(G)), int(np.linalg.matrix_rank(J)),
                         Vt[:k].T, Vt[k:].T, sv)
