"""The joint-space sliding-mode laws' algebra, compiled (eq. 24-28 in joint or
motor coordinates): errors, the robust term w of each law, the commanded
acceleration and the integral's update. Pure functions of arrays (rad, rad/s,
rad/s^2); bh_drake.systems.sliding_mode_joint_controller adds the plant's
inverse dynamics. Compiled because numpy's per-call cost on 8-vectors was
most of that controller's step (docs/performance.md)."""
import numpy as np
from numba import njit

# The laws (bh_drake.systems.sliding_mode_joint_controller.LAWS) as the codes
# the compiled functions take.
LAW_CODES = {"first_order": 0, "adaptive_first_order": 1, "super_twisting": 2,
             "adaptive_super_twisting": 3, "quasi_continuous": 4}


@njit(cache=True)
def joint_errors(P, x, xd, lam):
    """(e, de, s) in the m coordinates w = P q of the state x = [q; v] (2 nq)
    against xd = [w_d; w_d'] (2 m): e, de and s = de + lam e."""
    n, nq = P.shape[0], P.shape[1]
    e = P @ x[:nq] - xd[:n]
    de = P @ x[nq:] - xd[n:]
    return e, de, de + lam * e


@njit(cache=True)
def robust_term(law, e, de, s, z, gain, alpha, k1):
    """w (rad/s^2) of law ``law`` (LAW_CODES), given the errors, the integral
    z and the gain L per coordinate (rad/s^3; the adaptive laws')."""
    if law == 0:
        return -alpha * np.sign(s)
    if law == 1:
        return -gain * np.sign(s)
    if law == 2:
        return -k1 * np.sqrt(np.abs(s)) * np.sign(s) + z
    if law == 3:
        return -1.5 * np.sqrt(gain) * np.sqrt(np.abs(s)) * np.sign(s) + z
    root = np.sqrt(np.abs(e))
    den = np.abs(de) + root
    w = np.zeros(e.shape[0])
    for i in range(e.shape[0]):
        if den[i] > 0:
            w[i] = -alpha * (de[i] + root[i] * np.sign(e[i])) / den[i]
    return w


@njit(cache=True)
def commanded_acceleration(law, P, x, xd, a_d, z, gain, gains):
    """a_cmd = a_d - lam de - k s + w (rad/s^2, m coordinates); ``gains``:
    (lam, k, alpha, k1)."""
    lam, k, alpha, k1 = gains[0], gains[1], gains[2], gains[3]
    e, de, s = joint_errors(P, x, xd, lam)
    return a_d - lam * de - k * s + robust_term(law, e, de, s, z, gain, alpha, k1)


@njit(cache=True)
def integral_update(law, P, x, xd, z, gain, params):
    """(z, L) one explicit-Euler step on: z' = -L sign(s) (every law with an
    integral), and the adaptive laws' gain L' = adapt_rate where |s| >
    adapt_boundary, else -adapt_decay, held in [alpha, alpha_max].
    ``params``: (lam, time step s, adapt_boundary, adapt_rate, adapt_decay,
    alpha, alpha_max)."""
    lam, dt, mu, up, down, lo, hi = (params[0], params[1], params[2], params[3], params[4],
                                     params[5], params[6])
    s = joint_errors(P, x, xd, lam)[2]
    z_new = z - gain * np.sign(s) * dt if law != 1 else z.copy()
    gain_new = gain.copy()
    if law == 1 or law == 3:
        rate = np.where(np.abs(s) > mu, up, -down)
        gain_new = np.minimum(np.maximum(gain + rate * dt, lo), hi)
    return z_new, gain_new
