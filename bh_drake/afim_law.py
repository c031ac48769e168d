"""AFIM's adaptive trajectory update (eq. 36-37), one explicit-Euler step for
every contact, compiled. Pure: bh_drake.systems.adaptive_force_trajectory
holds the state and calls it every step. Scalar arithmetic in the order of
that system's vector form (numpy's elementwise operations round as these do)."""
import numpy as np
from numba import njit

# Discrete state layout (rows), one column per contact.
INT_Q, INT_QE, INT_QED, E_PREV, ED_FILT, XD_PREV, XD_RATE, CONTACT = range(8)
ROWS = 8
# The gains' order in the vector afim_update takes (bh_drake.config.AfimConfig).
GAIN_FIELDS = ("wp", "wd", "alpha1", "alpha2", "kp0", "beta1", "beta2", "kd0", "gamma1",
               "gamma2", "rate_filter_time", "integrate_above")


def gain_vector(gains) -> np.ndarray:
    """An AfimConfig's gains as afim_update's vector (GAIN_FIELDS)."""
    return np.array([float(getattr(gains, f)) for f in GAIN_FIELDS])


@njit(cache=True)
def afim_update(x, fn, fd, k, a0, g, dt):
    """The state (ROWS x n, flat) after one step of ``dt`` s with the measured
    normal forces ``fn`` (N, n); ``fd`` F_d (N), ``k`` k_est (N/m), ``a0``
    F_d / k_est (m), per contact; ``g``: gain_vector."""
    n = fd.shape[0]
    out = x.copy().reshape(ROWS, n)
    wp, wd, alpha1, alpha2, kp0, beta1, beta2, kd0, gamma1, gamma2 = (
        g[0], g[1], g[2], g[3], g[4], g[5], g[6], g[7], g[8], g[9])
    beta = dt / (g[10] + dt)
    for i in range(n):
        e = (fd[i] - fn[i]) / k[i]
        ed = out[ED_FILT, i] + beta * ((e - out[E_PREV, i]) / dt - out[ED_FILT, i])
        contact = max(out[CONTACT, i], 1.0 if fn[i] > g[11] * fd[i] else 0.0)
        q = wp * e + wd * ed
        out[INT_Q, i] += contact * q * dt
        out[INT_QE, i] += contact * q * e * dt
        out[INT_QED, i] += contact * q * ed * dt
        out[E_PREV, i], out[ED_FILT, i], out[CONTACT, i] = e, ed, contact
        xd = (a0[i] + alpha1 * out[INT_Q, i] + alpha2 * q
              + (kp0 + beta1 * out[INT_QE, i] + beta2 * q * e) * e
              + (kd0 + gamma1 * out[INT_QED, i] + gamma2 * q * ed) * ed)
        out[XD_RATE, i] = (xd - out[XD_PREV, i]) / dt
        out[XD_PREV, i] = xd
    return out.ravel()
