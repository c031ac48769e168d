"""The compiled kernels, called once: numba compiles a kernel (or loads it from
its cache, bh_drake/__pycache__) on its first call, and a real-time loop or a
timed run must not pay that inside a step. ``warm_up`` is called before a
run over LCM starts its clock, and ``bh-drake bench`` times it cold and warm."""
import time

import numpy as np

from . import grasp_analysis as ga
from . import kinematics as kin
from . import object_kinematics as ok
from .afim_law import ROWS, afim_update
from .contact_summary import contact_summary
from .joint_law import LAW_CODES, commanded_acceleration, integral_update
from .object_law import integral_step, law_parameters, object_law

# Every compiled function a simulation calls from Python (the ones they call
# are compiled with them).
KERNELS = (kin._tip_kinematics, kin._tip_rates_along, kin._grasp_matrix, kin._hand_ik,
           kin._finger_ik, kin.tip_targets, kin.joint_reference, ga._contact_jacobian,
           ga.paper_object_contacts, ga._distal_angular_jacobians, ok._rotation_log,
           ok._rotation_exp, ok._quaternion_to_rotation, contact_summary, commanded_acceleration,
           integral_update, object_law, integral_step, afim_update)


def read_only(a):
    """A read-only copy: a discrete state's get_value() is read-only, and numba
    compiles a kernel apart for each array type it meets."""
    a = np.array(a, float)
    a.setflags(write=False)
    return a


def _joint_laws():
    P, x = np.eye(kin.NUM_JOINTS), np.zeros(2 * kin.NUM_JOINTS)
    # The integral and the gain are the controller's discrete state (read-only).
    z, gain = read_only(np.zeros(kin.NUM_JOINTS)), read_only(np.ones(kin.NUM_JOINTS))
    for code in LAW_CODES.values():
        commanded_acceleration(code, P, x, x, np.zeros(kin.NUM_JOINTS), z, gain, np.ones(4))
        integral_update(code, P, x, x, z, gain, np.ones(7))


def _object_law(p_tips):
    x = np.zeros(20 + 2 * kin.NUM_JOINTS)
    x[4:13] = np.eye(3).ravel()
    obj = np.zeros(13)
    obj[0] = 1.0
    # The sensor's ports as the controller reads them; one finger out of contact.
    normals = np.eye(3)
    normals[2] = 0.0
    contacts = ga.paper_object_contacts(np.full(kin.NUM_JOINTS, 0.5), p_tips.ravel(),
                                        normals.ravel(), np.zeros(9), np.eye(3))
    for super_twisting in (False, True):
        params = law_parameters(0.1, 10.0, 20.0, np.ones(6), np.eye(6), 1e-4 * np.eye(3),
                                super_twisting)
        integral_step(obj, np.zeros(18), x.copy(), 10.0, np.ones(6), np.eye(6), 1e-3)
        # The output and the update (at activation) read the state read-only.
        # The rates a slice of the hand's state, the posture a difference.
        rates = np.zeros(2 * kin.NUM_JOINTS)[kin.NUM_JOINTS:]
        object_law(obj, np.zeros(18), read_only(x), (rates, np.zeros(kin.NUM_JOINTS)),
                   contacts, np.ones(3), params)


def warm_up() -> float:
    """Calls every compiled kernel once; the seconds it took."""
    start = time.perf_counter()
    q = np.full(kin.NUM_JOINTS, 0.5)
    p, _ = kin.tip_kinematics(q, kin.L_TIP_CENTER)
    kin.tip_rates_along(q, np.eye(3), kin.L_TIP_CENTER)
    kin.hand_inverse_kinematics(p, kin.L_TIP_CENTER)
    # The fingertip reference's: its stroke's ends are floats, X_r a port's value.
    P, gate = kin.tip_targets(np.zeros(3), p, np.eye(3), -np.inf, np.inf)
    kin.joint_reference(q, np.eye(3), kin.L_TIP_CENTER, np.zeros(3), np.zeros(3), gate)
    kin.inverse_kinematics(p[0], "f1", kin.L_TIP_CENTER)
    ga.contact_jacobian(q, p, angular=True)
    ga.distal_angular_jacobians(q)
    ok.rotation_log(ok.rotation_exp(np.array([0.1, 0.2, 0.3])))
    ok.quaternion_to_rotation(np.array([1.0, 0.0, 0.0, 0.0]))
    for shape in (0, 1, 2):
        contact_summary(np.array([0, 1, 2, -1]), np.ones(2), np.ones((2, 6)), np.ones((2, 3)),
                        np.ones((2, 12)), np.r_[1.0, np.zeros(12)], shape, np.full(3, 0.02),
                        3)
    kin.grasp_matrix(p, np.zeros(3))
    _joint_laws()
    _object_law(p)
    # AFIM's state is its discrete state (read-only).
    afim_update(read_only(np.zeros(3 * ROWS)), np.ones(3), np.ones(3), np.ones(3), np.ones(3),
                np.ones(12), 1e-3)
    return time.perf_counter() - start
