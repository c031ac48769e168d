"""The impedance filter of eq. 32 along each contact normal."""
import numpy as np
from pydrake.systems.framework import LeafSystem


class ImpedanceFilter(LeafSystem):
    r"""Regulated fingertip reference X_r from X_d and the force error.

    @system
    name: ImpedanceFilter
    input_ports:
    - desired_position     X_d (m), n
    - normal_forces        F_n (N), n
    output_ports:
    - regulated_position     X_r (m), n
    - regulated_rate         dX_r/dt (m/s), n
    - regulated_acceleration d2X_r/dt2 (m/s^2), n
    @endsystem

    Per contact (n: the size of ``desired_force``), with X along the push direction into the object::

        M_I X_r'' + B_I X_r' + K_I (X_r - X_d) = F_d - F_n

    which is eq. 32 with X measured the other way (the paper's X_d - X_r: a
    force below F_d drives X_r deeper than X_d) and X_d's rates set to zero.
    The rates matter: AFIM's X_d moves with the force error, and its rate,
    passed through B_I / M_I (~600 1/s), closes a derivative loop on a
    one-step-old force that diverged in every run measured; with X_d entering
    through K_I alone the filter low-passes it. For IMC (X_d constant) the two
    forms are the same. Units: M_I kg, B_I N s/m, K_I N/m, each per contact
    or one for all; F_d N, per contact.
    State X_r, X_r', X_r'' (three groups, each copied to its port by Drake)
    starts at ``x0`` (the pre-grasp, -gap) and is held until ``start_time``;
    discrete, semi-implicit Euler every ``time_step``.
    IMC, the paper's baseline, is this filter with X_d fixed at the nominal
    surface (X_d = 0, no adaptation).
    """

    def __init__(self, mass, damping, stiffness, desired_force, time_step, x0,
                 start_time: float = 0.0):
        super().__init__()
        self._fd = np.atleast_1d(np.asarray(desired_force, float)).copy()
        n = self._fd.size
        self._m, self._b, self._k = (np.broadcast_to(np.asarray(v, float), (n,)).copy()
                                     for v in (mass, damping, stiffness))
        self._fd_list = self._fd.tolist()
        self._mbk = list(zip(self._m.tolist(), self._b.tolist(), self._k.tolist()))
        self._dt = float(time_step)
        self._t0 = float(start_time)
        self._xd = self.DeclareVectorInputPort("desired_position", n)
        self._fn = self.DeclareVectorInputPort("normal_forces", n)
        x0 = np.broadcast_to(np.asarray(x0, float), (n,))
        # One state group per output: Drake's own state output ports copy them,
        # with no Python call a step.
        self._groups = [self.DeclareDiscreteState(v) for v in (x0, np.zeros(n), np.zeros(n))]
        self.DeclarePeriodicDiscreteUpdateEvent(self._dt, 0.0, self._update)
        for name, group in zip(("regulated_position", "regulated_rate",
                                "regulated_acceleration"), self._groups):
            self.DeclareStateOutputPort(name, group)

    def get_input_port_desired_position(self):
        return self._xd

    def get_input_port_normal_forces(self):
        return self._fn

    def _update(self, context, discrete_state):
        # Scalar arithmetic per contact in the vector form's order (the same
        # floats: numpy's elementwise ops round as Python's), as numpy's
        # per-call cost dominates on vectors this short.
        if context.get_time() < self._t0 - 0.5 * self._dt:
            return
        dt, acc = self._dt, [0.0] * len(self._mbk)
        xr, vr = (context.get_discrete_state(g).get_value().tolist() for g in self._groups[:2])
        for i, (fn, xd) in enumerate(zip(self._fn.Eval(context).tolist(),
                                         self._xd.Eval(context).tolist())):
            m, b, k = self._mbk[i]
            acc[i] = ((self._fd_list[i] - fn) - b * vr[i] - k * (xr[i] - xd)) / m
            vr[i] = vr[i] + dt * acc[i]
            xr[i] = xr[i] + dt * vr[i]
        for group, value in zip(self._groups, (xr, vr, acc)):
            discrete_state.set_value(group, value)
