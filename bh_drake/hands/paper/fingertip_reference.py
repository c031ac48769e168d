"""Fingertip references along the contact normals -> joint references."""
import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from . import kinematics as kin


class FingertipReference(LeafSystem):
    r"""X_r per finger -> (q_r, v_r, a_r) for the joint-space controller.

    @system
    name: FingertipReference
    input_ports:
    - regulated_position      X_r (m), 3
    - regulated_rate          dX_r/dt (m/s), 3
    - regulated_acceleration  d2X_r/dt2 (m/s^2), 3
    output_ports:
    - joint_reference         [q_r; v_r; a_r], 24 (the two below in one; the
                              diagram splits it in C++)
    - desired_state           [q_r; v_r] (rad, rad/s), 16
    - desired_acceleration    a_r (rad/s^2), 8
    @endsystem

    The tip-sphere centre of finger i is placed at p_i = p_touch_i + X_r,i n_i
    (W frame): closed-form inverse kinematics gives q_r; v_r = J_i^+ n_i X_r'
    and a_r = J_i^+ n_i X_r'' with the tip-centre Jacobian (J_i' v is dropped:
    at the grasp's mm/s speeds it is below 1e-4 of the term kept). X_r is
    clamped to ``stroke`` = (min, max) (m), the range the grasp plan checked
    for reachability within joint limits; a clamped reference has zero rate.
    """

    def __init__(self, p_touch, normals, stroke=(-np.inf, np.inf)):
        super().__init__()
        self._lo, self._hi = float(stroke[0]), float(stroke[1])
        self._p = np.asarray(p_touch, float).reshape(3, 3)
        self._n = np.asarray(normals, float).reshape(3, 3)
        self._x = self.DeclareVectorInputPort("regulated_position", 3)
        self._v = self.DeclareVectorInputPort("regulated_rate", 3)
        self._a = self.DeclareVectorInputPort("regulated_acceleration", 3)
        refs = self.DeclareVectorOutputPort(
            "joint_reference", 24, self._calc,
            prerequisites_of_calc={self.all_input_ports_ticket()})
        self._refs = refs
        self.DeclareVectorOutputPort("desired_state", 16, self._slice(0, 16),
                                     prerequisites_of_calc={refs.cache_entry().ticket()})
        self.DeclareVectorOutputPort("desired_acceleration", 8, self._slice(16, 24),
                                     prerequisites_of_calc={refs.cache_entry().ticket()})

    def _slice(self, lo, hi):
        def calc(context, output: BasicVector):
            output.SetFromVector(self._refs.Eval(context)[lo:hi])
        return calc

    def _calc(self, context, output: BasicVector):
        P, gate = kin.tip_targets(self._x.Eval(context), self._p, self._n, self._lo, self._hi)
        # Within the planned stroke the in-limit branch exists (the plan
        # checked it); the limits also pick that branch of the spread.
        q = kin.hand_inverse_kinematics(P, kin.L_TIP_CENTER)
        output.SetFromVector(kin.joint_reference(q, self._n, kin.L_TIP_CENTER,
                                                 self._v.Eval(context), self._a.Eval(context),
                                                 gate))
