"""The paper's hand's compiled kernels, each called once (PaperHand.warm_up;
bh_drake.compiled says why)."""
import numpy as np

from . import contacts as pc
from . import kinematics as kin

KERNELS = (kin._tip_kinematics, kin._tip_rates_along, kin._hand_ik, kin._finger_ik,
           kin.tip_targets, kin.joint_reference, pc._contact_jacobian,
           pc.paper_object_contacts, pc._distal_angular_jacobians)


def warm_up() -> None:
    q = np.full(kin.NUM_JOINTS, 0.5)
    p, _ = kin.tip_kinematics(q, kin.L_TIP_CENTER)
    kin.tip_rates_along(q, np.eye(3), kin.L_TIP_CENTER)
    kin.hand_inverse_kinematics(p, kin.L_TIP_CENTER)
    # The fingertip reference's: its stroke's ends are floats, X_r a port's value.
    P, gate = kin.tip_targets(np.zeros(3), p, np.eye(3), -np.inf, np.inf)
    kin.joint_reference(q, np.eye(3), kin.L_TIP_CENTER, np.zeros(3), np.zeros(3), gate)
    kin.inverse_kinematics(p[0], "f1", kin.L_TIP_CENTER)
    pc.contact_jacobian(q, p, angular=True)
    pc.distal_angular_jacobians(q)
    # The sensor's ports as the object law reads them; one finger out of contact.
    normals = np.eye(3)
    normals[2] = 0.0
    pc.paper_object_contacts(q, p.ravel(), normals.ravel(), np.zeros(9), np.eye(3))
