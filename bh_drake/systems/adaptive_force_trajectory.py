"""AFIM's online desired fingertip position along each contact normal (eq. 36-37)."""
import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from ..afim_law import E_PREV, INT_Q, INT_QE, INT_QED, ROWS, XD_PREV, XD_RATE, afim_update, \
    gain_vector


class AdaptiveForceTrajectory(LeafSystem):
    r"""X_d(t) = a(t) + k_p(t) e(t) + k_d(t) de(t)   (eq. 36), per finger.

    @system
    name: AdaptiveForceTrajectory
    input_ports:
    - normal_forces      F_n (N), n: measured push force of each contact
    output_ports:
    - desired_position   X_d (m), n: along each push direction, 0 = nominal surface
    - desired_rate       dX_d/dt (m/s), n
    @endsystem

    X is the fingertip's coordinate along the push direction n_i (into the
    object). ``desired_force`` F_d is per contact (N, n: its size is the
    number of contacts) and ``stiffness_estimate`` k_est per contact or one
    for all (N/m). The force error e_F = F_d - F_n
    enters normalised by the
    controller's stiffness estimate, e = e_F / k_est (m), so the gains are
    dimensionless loop gains (the paper leaves their units open). With
    q = w_p e + w_d de (eq. 37):

        a   = a(0) + alpha1 int q + alpha2 q,      a(0) = F_d / k_est
        k_p = k_p(0) + beta1 int q e + beta2 q e
        k_d = k_d(0) + gamma1 int q de + gamma2 q de

    de is the force-error rate through a first-order low-pass (the hydroelastic
    force is piecewise smooth in the mesh). The integrals start once the force
    first exceeds ``integrate_above`` x F_d (latched): before, the finger closes
    on X_d with frozen adaptation, so the free approach and the rise through
    contact do not wind them up (the overshoot this removes is measured in the
    grasp experiment's note). Nothing changes
    before ``start_time``. Discrete state, updated every ``time_step`` by
    explicit Euler. With a one-step-old force, k_p(0) + alpha2 w_p must stay
    well below ~0.7 (docs/design.md, 3.5); the paper's k_p(0) = 1.4 oscillates.
    """

    def __init__(self, desired_force: float, stiffness_estimate, gains, time_step: float,
                 start_time: float = 0.0):
        super().__init__()
        self._fd = np.atleast_1d(np.asarray(desired_force, float)).copy()
        n = self._n = self._fd.size
        self._k = np.broadcast_to(np.asarray(stiffness_estimate, float), (n,)).copy()
        self._g = gains
        self._dt = float(time_step)
        self._t0 = float(start_time)
        self._a0 = self._fd / self._k
        self._gains = gain_vector(gains)
        self._force = self.DeclareVectorInputPort("normal_forces", n)
        x0 = np.zeros((ROWS, n))
        x0[E_PREV] = self._fd / self._k
        x0[XD_PREV] = self._law(x0, x0[E_PREV], 0.0)
        self._state = self.DeclareDiscreteState(x0.ravel())
        # X_d again, as its own group: Drake's state output port copies it, with
        # no Python call a step (the port every step reads).
        self._xd = self.DeclareDiscreteState(x0[XD_PREV].copy())
        self.DeclarePeriodicDiscreteUpdateEvent(self._dt, 0.0, self._update)
        self.DeclareStateOutputPort("desired_position", self._xd)
        self.DeclareVectorOutputPort("desired_rate", n, self._calc_rate,
                                     prerequisites_of_calc={self.xd_ticket()})

    def get_input_port_normal_forces(self):
        return self._force

    def _law(self, x, e, ed):
        g = self._g
        q = g.wp * e + g.wd * ed
        a = self._a0 + g.alpha1 * x[INT_Q] + g.alpha2 * q
        kp = g.kp0 + g.beta1 * x[INT_QE] + g.beta2 * q * e
        kd = g.kd0 + g.gamma1 * x[INT_QED] + g.gamma2 * q * ed
        return a + kp * e + kd * ed

    def _update(self, context, discrete_state):
        if context.get_time() < self._t0 - 0.5 * self._dt:
            return
        x = afim_update(context.get_discrete_state(self._state).get_value(),
                        self._force.Eval(context), self._fd, self._k, self._a0, self._gains,
                        self._dt)
        discrete_state.set_value(self._state, x)
        n = self._n
        discrete_state.set_value(self._xd, x[n * XD_PREV:n * XD_PREV + n])

    def _calc_rate(self, context, output: BasicVector):
        x = context.get_discrete_state(self._state).get_value().reshape(ROWS, self._n)
        output.SetFromVector(x[XD_RATE])
