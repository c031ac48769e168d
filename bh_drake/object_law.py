"""The object-space law's algebra, compiled: errors (eq. 23, 29), the commanded
object acceleration and wrench (eq. 9-11), the contact forces (eq. 35) and the
joint accelerations and torques beyond the hand's own dynamics (eq. 13, 17-20).

bh_drake.systems.object_sliding_mode_controller reads its inputs, calls
``object_law`` and adds the hand plant's inverse dynamics (M_f q_r'' + C_f v +
N_f, from the MultibodyPlant, which a compiled function cannot call). One
function with every small product inside it: numpy's per-call cost was most
of the controller's step (docs/performance.md). Frames and units as in that
controller's docstring: W frame, m, rad, N, N m.
"""
import numpy as np
from numba import njit

from .grasp_analysis import _grasp_matrix, _internal_forces
from .object_kinematics import _quaternion_to_rotation, _rotation_exp, _rotation_log

GRAVITY = np.array([0.0, 0.0, -9.81])

# Layout of the parameter vector (law_parameters): m_o, lam, k, 1.0 for the
# super-twisting term (0.0: none), alpha (6), k1 (6), P (6 x 6), I_O in body
# axes (3 x 3), the null-space posture's poles lam, k.
_SIZE = 4 + 6 + 6 + 36 + 9 + 2


def law_parameters(object_mass, lam, k, alpha, projection, inertia_B,
                   super_twisting: bool, posture=(0.0, 0.0)) -> np.ndarray:
    """The constants of ``object_law`` as one vector: masses kg, inertia kg m^2,
    poles lam, k (1/s), alpha (6, m/s^2 and rad/s^2: the robust term's
    amplitudes), the projection P (6 x 6) on the manipulable twists, the
    posture's poles (lam, k, 1/s) in the contact Jacobian's null space."""
    alpha = np.asarray(alpha, float).reshape(6)
    out = np.concatenate([[object_mass, lam, k, 1.0 if super_twisting else 0.0], alpha,
                          1.5 * np.sqrt(alpha), np.asarray(projection, float).ravel(),
                          np.asarray(inertia_B, float).ravel(), np.asarray(posture, float)])
    assert out.shape == (_SIZE,)
    return out


@njit(cache=True)
def object_errors(obj, des, x, lam):
    """(R_WO, e, de, s) of eq. 23, 29 for the object state ``obj`` (13), the
    desired motion ``des`` (18, relative to the latched pose in the
    controller's state ``x``)."""
    R = _quaternion_to_rotation(obj[:4])
    R_d = _rotation_exp(des[3:6]) @ np.ascontiguousarray(x[4:13]).reshape(3, 3)
    e = np.empty(6)
    e[:3] = obj[4:7] - (x[1:4] + des[0:3])
    e[3:] = _rotation_log(R @ R_d.T)
    de = np.empty(6)
    de[:3] = obj[10:13] - des[6:9]
    de[3:] = obj[7:10] - des[9:12]
    return R, e, de, de + lam * e


@njit(cache=True)
def integral_step(obj, des, x, lam, alpha, P, dt):
    """The super-twisting integral z (x[13:19]) one explicit-Euler step on:
    z' = -alpha sign(P s), s of object_errors."""
    s = object_errors(obj, des, x, lam)[3]
    return x[13:19] - alpha * np.sign(P @ s) * dt


@njit(cache=True)
def _object_wrench(params, R, w, a):
    """F_o = [m_o (a_lin - g); I_W a_ang + w x I_W w] (eq. 9-11)."""
    I_B = np.ascontiguousarray(params[52:61]).reshape(3, 3)
    I_W = R @ I_B @ R.T
    Iw = I_W @ w
    F_o = np.empty(6)
    F_o[:3] = params[0] * (a[:3] - GRAVITY)
    F_o[3:] = I_W @ a[3:] + np.cross(w, Iw)
    return F_o


@njit(cache=True)
def object_law(obj, des, x, joints, contacts, internal_force, params):
    """(q_r'' (nq, rad/s^2), tau_c (nq, N m)): the joint accelerations whose
    inverse dynamics the controller adds, and J_h^T F_c + sum_i J_wi^T m_i.
    ``joints``: (v, posture), the hand's joint rates (nq, rad/s) and q less
    its value when the law took over (nq, rad), which a hand with more joints
    than contact rows holds in its null space; ``contacts``: the hand's
    object_contacts, (p_c, n_c, m_c) (n x 3: each contact's point m, push
    direction and moment N m, W frame) and (J, J_w) (3n x nq: the points'
    Jacobian, each fixed on its tip body, and those bodies' angular-velocity
    Jacobians); ``internal_force``: the grip's normal-force magnitudes (n, N);
    ``params``: law_parameters."""
    v, posture = joints
    p_c, n_c, m_c, J, J_w = contacts
    lam, k = params[1], params[2]
    P = np.ascontiguousarray(params[16:52]).reshape(6, 6)
    R, _e, de, s = object_errors(obj, des, x, lam)
    w = obj[7:10].copy()
    feedback = -lam * de - k * s
    if params[3] != 0.0:
        s_m = P @ s
        feedback = feedback - params[10:16] * np.sqrt(np.abs(s_m)) * np.sign(s_m) + x[13:19]
    a = des[12:18] + P @ feedback
    F_o = _object_wrench(params, R, w, a)
    G = _grasp_matrix(p_c, obj[4:7].copy())
    # The measured wrench the commanded forces do not produce: the contacts'
    # moments about their points; minimum-norm G^+ = G^T (G G^T)^-1.
    moment = m_c[0].copy()
    for i in range(1, m_c.shape[0]):
        moment += m_c[i]
    F_o[3:] -= moment
    F_c = G.T @ np.linalg.solve(G @ G.T, F_o) + _internal_forces(G, n_c, internal_force)
    # J_h^+ G^T of the commanded acceleration and of the measured twist (the
    # joint rates that roll with the object); sliding away from them is
    # damped at rate k. J_h^+: least squares with no more joints than contact
    # rows (the paper's 9 x 8), else the minimum-norm joint motion (the
    # Allegro's 12 x 16). There the joints also move in J_h's null space
    # without moving a contact, and only damped they drift (the model's mass
    # error, the disturbance) into their limits: the posture they had when the
    # law took over is held there by q'' = -k_N (q' + lam_N q) beside the
    # damping at k, on poles of its own (manipulation.posture_k, posture_lam):
    # the object's are too soft for the disturbance on light links.
    twists = np.empty((6, 2))
    twists[:, 0] = a
    twists[:3, 1], twists[3:, 1] = obj[10:13], w
    if J.shape[0] >= J.shape[1]:
        both = np.linalg.solve(J.T @ J, J.T @ (G.T @ twists))
        qdd = both[:, 0] - k * (v - both[:, 1])
    else:
        JJt = J @ J.T
        both = J.T @ np.linalg.solve(JJt, G.T @ twists)
        lam_n, k_n = params[61], params[62]
        held = -k_n * (lam_n * posture + v)
        qdd = both[:, 0] - k * (v - both[:, 1])
        qdd += held - J.T @ np.linalg.solve(JJt, J @ held)
    tau_c = J.T @ F_c + J_w.T @ m_c.ravel()
    return qdd, tau_c
