"""The compiled kernels, called once: numba compiles a kernel (or loads it from
its cache, bh_drake/__pycache__) on its first call, and a real-time loop or a
timed run must not pay that inside a step. ``warm_up`` (of the core and
every hand: bh_drake.hand_interface.table.warm_up) is called before a
run over LCM starts its clock, and ``bh-drake bench`` times it cold and warm.
The sizes of the arrays here are any: numba compiles a kernel for its
arguments' types (float64, C-contiguous, read-only or not), not their shapes."""
import time

import numpy as np

from . import object_kinematics as ok
from .afim_law import ROWS, afim_update
from .contact_summary import contact_summary
from .grasp_analysis import _grasp_matrix, grasp_matrix
from .joint_law import LAW_CODES, commanded_acceleration, integral_update
from .object_law import integral_step, law_parameters, object_law

# Every compiled function of the core a simulation calls from Python (the ones
# they call are compiled with them); each hand warms its own (Hand.warm_up).
KERNELS = (_grasp_matrix, ok._rotation_log, ok._rotation_exp,
           ok._quaternion_to_rotation, contact_summary, commanded_acceleration,
           integral_update, object_law, integral_step, afim_update)
# Joints and contacts of the warm-up's arrays.
_NQ, _N = 4, 3


def read_only(a):
    """A read-only copy: a discrete state's get_value() is read-only, and numba
    compiles a kernel apart for each array type it meets."""
    a = np.array(a, float)
    a.setflags(write=False)
    return a


def _joint_laws():
    P, x = np.eye(_NQ), np.zeros(2 * _NQ)
    # The integral and the gain are the controller's discrete state (read-only).
    z, gain = read_only(np.zeros(_NQ)), read_only(np.ones(_NQ))
    for code in LAW_CODES.values():
        commanded_acceleration(code, P, x, x, np.zeros(_NQ), z, gain, np.ones(4))
        integral_update(code, P, x, x, z, gain, np.ones(7))


def _object_law(p_tips):
    x = np.zeros(20 + 2 * _NQ)
    x[4:13] = np.eye(3).ravel()
    obj = np.zeros(13)
    obj[0] = 1.0
    # A hand's object_contacts: p_c, n_c, m_c (n x 3), J and J_w (3n x nq).
    contacts = (p_tips.copy(), np.eye(_N), np.zeros((_N, 3)), np.eye(3 * _N, _NQ),
                np.eye(3 * _N, _NQ))
    for super_twisting in (False, True):
        params = law_parameters(0.1, 10.0, 20.0, np.ones(6), np.eye(6), 1e-4 * np.eye(3),
                                super_twisting)
        integral_step(obj, np.zeros(18), x.copy(), 10.0, np.ones(6), np.eye(6), 1e-3)
        # The output and the update (at activation) read the state read-only.
        # The rates a slice of the hand's state, the posture a difference.
        rates = np.zeros(2 * _NQ)[_NQ:]
        object_law(obj, np.zeros(18), read_only(x), (rates, np.zeros(_NQ)),
                   contacts, np.ones(_N), params)


def warm_up(hands=()) -> float:
    """Calls every compiled kernel once, the core's and each of ``hands``'s
    own (Hand.warm_up; every hand of the table's: hand_interface.table.warm_up);
    the seconds it took."""
    start = time.perf_counter()
    p = np.array([[0.05, 0.0, 0.1], [-0.05, 0.0, 0.1], [0.0, 0.05, 0.1]])
    ok.rotation_log(ok.rotation_exp(np.array([0.1, 0.2, 0.3])))
    ok.quaternion_to_rotation(np.array([1.0, 0.0, 0.0, 0.0]))
    for shape in (0, 1, 2):
        contact_summary(np.array([0, 1, 2, -1]), np.ones(2), np.ones((2, 6)), np.ones((2, 3)),
                        np.ones((2, 12)), np.r_[1.0, np.zeros(12)], shape, np.full(3, 0.02),
                        3)
    grasp_matrix(p, np.zeros(3))
    _joint_laws()
    _object_law(p)
    # AFIM's state is its discrete state (read-only).
    afim_update(read_only(np.zeros(3 * ROWS)), np.ones(3), np.ones(3), np.ones(3), np.ones(3),
                np.ones(12), 1e-3)
    for made in hands:
        made.warm_up()
    return time.perf_counter() - start
