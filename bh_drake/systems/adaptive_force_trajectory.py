"""AFIM's online desired fingertip position along each contact normal (eq. 36-37)."""
import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

# Discrete state layout, 3 fingers each.
INT_Q, INT_QE, INT_QED, E_PREV, ED_FILT, XD_PREV, XD_RATE, CONTACT = range(8)
ROWS = 8


class AdaptiveForceTrajectory(LeafSystem):
    r"""X_d(t) = a(t) + k_p(t) e(t) + k_d(t) de(t)   (eq. 36), per finger.

    @system
    name: AdaptiveForceTrajectory
    input_ports:
    - normal_forces      F_n (N), 3: measured push force of each finger
    output_ports:
    - desired_position   X_d (m), 3: along each push direction, 0 = nominal surface
    - desired_rate       dX_d/dt (m/s), 3
    @endsystem

    X is the fingertip's coordinate along the push direction n_i (into the
    object). ``desired_force`` F_d is per finger (N, 3, or one for all) and
    ``stiffness_estimate`` k_est per finger (N/m). The force error e_F = F_d - F_n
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
        self._fd = np.broadcast_to(np.asarray(desired_force, float), (3,)).copy()
        self._k = np.broadcast_to(np.asarray(stiffness_estimate, float), (3,)).copy()
        self._g = gains
        self._dt = float(time_step)
        self._t0 = float(start_time)
        self._a0 = self._fd / self._k
        self._fd_list, self._k_list, self._a0_list = (
            v.tolist() for v in (self._fd, self._k, self._a0))
        self._force = self.DeclareVectorInputPort("normal_forces", 3)
        x0 = np.zeros((ROWS, 3))
        x0[E_PREV] = self._fd / self._k
        x0[XD_PREV] = self._law(x0, x0[E_PREV], 0.0)
        self._state = self.DeclareDiscreteState(x0.ravel())
        self.DeclarePeriodicDiscreteUpdateEvent(self._dt, 0.0, self._update)
        self.DeclareVectorOutputPort("desired_position", 3, self._calc_xd,
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort("desired_rate", 3, self._calc_rate,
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
        # Scalar arithmetic per finger, each operation in _law's order (the same
        # floats as the arrays': numpy's elementwise ops round as Python's), as
        # numpy's per-call cost dominates on 3-vectors.
        if context.get_time() < self._t0 - 0.5 * self._dt:
            return
        x = context.get_discrete_state(0).get_value().reshape(ROWS, 3).T.tolist()
        g, dt = self._g, self._dt
        beta = dt / (g.rate_filter_time + dt)
        for xi, fn, fd, k, a0 in zip(x, self._force.Eval(context).tolist(), self._fd_list,
                                     self._k_list, self._a0_list):
            e = (fd - fn) / k
            ed = xi[ED_FILT] + beta * ((e - xi[E_PREV]) / dt - xi[ED_FILT])
            contact = max(xi[CONTACT], 1.0 if fn > g.integrate_above * fd else 0.0)
            q = g.wp * e + g.wd * ed
            xi[INT_Q] += contact * q * dt
            xi[INT_QE] += contact * q * e * dt
            xi[INT_QED] += contact * q * ed * dt
            xi[E_PREV], xi[ED_FILT], xi[CONTACT] = e, ed, contact
            xd = (a0 + g.alpha1 * xi[INT_Q] + g.alpha2 * q
                  + (g.kp0 + g.beta1 * xi[INT_QE] + g.beta2 * q * e) * e
                  + (g.kd0 + g.gamma1 * xi[INT_QED] + g.gamma2 * q * ed) * ed)
            xi[XD_RATE] = (xd - xi[XD_PREV]) / dt
            xi[XD_PREV] = xd
        discrete_state.set_value(0, np.array(x).T.ravel())

    def _calc_xd(self, context, output: BasicVector):
        x = context.get_discrete_state(0).get_value().reshape(ROWS, 3)
        output.SetFromVector(x[XD_PREV])

    def _calc_rate(self, context, output: BasicVector):
        x = context.get_discrete_state(0).get_value().reshape(ROWS, 3)
        output.SetFromVector(x[XD_RATE])
