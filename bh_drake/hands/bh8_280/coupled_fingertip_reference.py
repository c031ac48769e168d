"""Fingertip references along the contact normals -> the BH8-280's motor references."""
import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from . import transmission as bh8
from .grasp import finger_angles

NEWTON_STEPS = 3


class CoupledFingertipReference(LeafSystem):
    r"""X_r per finger -> (w_r, w_r', w_r'') of the BH8-280's 4 motors.

    @system
    name: CoupledFingertipReference
    input_ports:
    - regulated_position      X_r (m), 3: tip-sphere centres along the push directions
    - regulated_rate          dX_r/dt (m/s), 3
    - regulated_acceleration  d2X_r/dt2 (m/s^2), 3
    - clutch_engaged          (3), from Bh8Transmission
    - breakaway_angles        (6, rad), per finger the latched proximal and distal
    output_ports:
    - motor_reference         [w_r; w_r'; w_r''], 12 (the two below in one;
                              the diagram splits it in C++)
    - desired_state           [w_r; w_r'] (rad, rad/s), 8
    - desired_acceleration    w_r'' (rad/s^2), 4
    @endsystem

    A flexion motor moves its tip along one curve, so only the tip's advance
    along the push n_i can be asked for: X(theta) = n_i . (p_i(q(theta)) -
    p_touch_i), q(theta) = grasp.finger_angles (a broken clutch's proximal at
    its latched angle, the curve then the distal's arc; X stays continuous).
    theta_r solves X(theta_r) = X_r by Newton's method from the touch pose
    (NEWTON_STEPS steps, the tip-centre Jacobian from ``kinematics``, a
    grasp.Bh8Kinematics); theta_r' = X_r' / X'(theta_r) and theta_r'' =
    X_r'' / X' (the curvature term X'' theta'^2 is dropped: at the grasp's mm/s
    speeds it is negligible). The spread motor is held at the plan's spread.
    X_r is clamped to ``stroke`` (m) like FingertipReference's.
    """

    def __init__(self, kinematics, q_touch, p_touch, normals, stroke=(-np.inf, np.inf)):
        super().__init__()
        self._kin, self._lo, self._hi = kinematics, *stroke
        self._w_touch = bh8.motor_positions(q_touch)
        self._p = np.asarray(p_touch, float).reshape(3, 3)
        self._n = np.asarray(normals, float).reshape(3, 3)
        self._x = self.DeclareVectorInputPort("regulated_position", 3)
        self._v = self.DeclareVectorInputPort("regulated_rate", 3)
        self._a = self.DeclareVectorInputPort("regulated_acceleration", 3)
        self._clutch = self.DeclareVectorInputPort("clutch_engaged", 3)
        self._latched = self.DeclareVectorInputPort("breakaway_angles", 6)
        refs = self.DeclareVectorOutputPort(
            "motor_reference", 12, self._calc,
            prerequisites_of_calc={self.all_input_ports_ticket()})
        self._refs = refs
        for name, lo, hi in (("desired_state", 0, 8), ("desired_acceleration", 8, 12)):
            self.DeclareVectorOutputPort(
                name, hi - lo, self._slicer(lo, hi),
                prerequisites_of_calc={refs.cache_entry().ticket()})

    def _slicer(self, lo, hi):
        def calc(context, output: BasicVector):
            output.SetFromVector(self._refs.Eval(context)[lo:hi])
        return calc

    def advance(self, w, engaged, latched):
        """(X (3, m), dX/dtheta (3, m/rad)) of the motor angles w (4)."""
        q = finger_angles(w, engaged, latched)
        T = bh8.motor_map(engaged)
        X = np.sum((self._kin.tip_centers(q) - self._p) * self._n, axis=1)
        J = self._kin.tip_jacobians(q)                      # (3, 3, 8)
        dX = np.array([self._n[i] @ J[i] @ T[:, i + 1] for i in range(3)])
        return X, dX

    def _calc(self, context, output: BasicVector):
        xr, vr, ar = self._x.Eval(context), self._v.Eval(context), self._a.Eval(context)
        inside = (xr > self._lo) & (xr < self._hi)
        xr = np.minimum(np.maximum(xr, self._lo), self._hi)      # np.clip, cheaper
        engaged = self._clutch.Eval(context) > 0.5
        latched = self._latched.Eval(context).reshape(3, 2)[:, 0]
        w = self._w_touch.copy()
        for _ in range(NEWTON_STEPS):
            X, dX = self.advance(w, engaged, latched)
            w[1:] -= (X - xr) / dX
        _, dX = self.advance(w, engaged, latched)
        rate, acc = np.zeros(4), np.zeros(4)
        rate[1:], acc[1:] = vr * inside / dX, ar * inside / dX
        output.SetFromVector(np.concatenate([w, rate, acc]))
