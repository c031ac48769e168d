"""Joint references that put each fingertip at its regulated place along its
push direction, by the hand's own tip kinematics (any hand, no closed form)."""
import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from ..tip_ik import tip_ik

# Gauss-Newton steps of the tip IK from the touch pose each evaluation, and the
# tip residual (m) it stops at.
IK_STEPS, IK_TOL = 8, 1e-9


class PlantFingertipReference(LeafSystem):
    r"""q_d, q_d', q_d'' from X_r along each finger's push direction (eq. 32's
    output as joint references), on the hand's plant.

    @system
    name: PlantFingertipReference
    input_ports:
    - regulated_position      X_r (m), n: along each push direction from the touch
    - regulated_rate          X_r' (m/s), n
    - regulated_acceleration  X_r'' (m/s^2), n
    output_ports:
    - reference               [q_d; q_d'; q_d''] (3 nq; rad, rad/s, rad/s^2)
    - desired_state           [q_d; q_d'] (2 nq)
    - desired_acceleration    q_d'' (nq)
    @endsystem

    Each tip-sphere centre's target is p_i = p_touch_i + X_i n_i (W, m), X_r
    clipped to ``stroke`` (lo, hi: the pre-grasp's side to the deepest press).
    q_d is the least-squares solution of tip_centers(q) = p (Gauss-Newton from
    ``q_touch``, within the joint limits ``limits`` (nq, 2)); q_d' = J^+ N X_r',
    q_d'' = J^+ N X_r'' with J the tip Jacobians (3n x nq) at q_d and N the
    push directions (3n x n); J' q' is left out (the joint servo's feedback
    takes it). ``tip_centers(q)`` (n x 3) and ``tip_jacobians(q)`` (n x 3 x nq)
    are the hand's (Hand's plant-based defaults or its own).
    """

    def __init__(self, tip_centers, tip_jacobians, q_touch, p_touch, normals, stroke, limits):
        super().__init__()
        self._tips, self._jac = tip_centers, tip_jacobians
        self._q0 = np.asarray(q_touch, float).copy()
        self._p = np.asarray(p_touch, float)
        self._n = np.asarray(normals, float)
        n, nq = self._p.shape[0], self._q0.size
        self._N = np.zeros((3 * n, n))
        for i in range(n):
            self._N[3 * i:3 * i + 3, i] = self._n[i]
        self._lo, self._hi = (float(s) for s in stroke)
        self._limits = np.asarray(limits, float)
        self._nq = nq
        inputs = [self.DeclareVectorInputPort(name, n) for name in
                  ("regulated_position", "regulated_rate", "regulated_acceleration")]
        self._x, self._v, self._a = inputs
        ref = self.DeclareVectorOutputPort("reference", 3 * nq, self._calc,
                                           prerequisites_of_calc={self.all_input_ports_ticket()})
        for name, lo, hi in (("desired_state", 0, 2 * nq), ("desired_acceleration", 2 * nq,
                                                             3 * nq)):
            self.DeclareVectorOutputPort(
                name, hi - lo, lambda c, o, lo=lo, hi=hi: o.SetFromVector(ref.Eval(c)[lo:hi]),
                prerequisites_of_calc={ref.cache_entry().ticket()})

    def solve(self, x_r) -> np.ndarray:
        """q_d (nq, rad) for X_r (n, m)."""
        x = np.clip(np.asarray(x_r, float), self._lo, self._hi)
        return tip_ik(self._tips, self._jac, self._q0, self._p + x[:, None] * self._n,
                      self._limits, steps=IK_STEPS, tol=IK_TOL)[0]

    def _calc(self, context, output: BasicVector):
        q = self.solve(self._x.Eval(context))
        J_pinv = np.linalg.pinv(self._jac(q).reshape(-1, self._nq))
        qd = J_pinv @ (self._N @ self._v.Eval(context))
        qdd = J_pinv @ (self._N @ self._a.Eval(context))
        output.SetFromVector(np.r_[q, qd, qdd])
