"""Joint torques that carry the contact force the reference should produce."""
import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from ..actuator_map import MAP_STATE_INPUT


class ExpectedContactTorque(LeafSystem):
    r"""tau_ff = sum_i J_i(q)^T f_i, f = B F_model(X_r) + s f_load, F_model(X) = c max(X, 0)^2.

    @system
    name: ExpectedContactTorque
    input_ports:
    - estimated_state      [q; v] (rad, rad/s), 2 nq
    - regulated_position   X_r (m), n: fingertip references along the push directions
    - load_share           s (1): how much of the object's weight the hand carries,
                           0 on the support, 1 once it is withdrawn
    output_ports:
    - generalized_force    tau_ff (N m), nq (or the actuator map's m)
    - expected_forces      F_model(X_r) (N), n: the grip AFIM asks for
    @endsystem

    The finger dynamics in contact are M a + C v + G + J^T f = tau (eq. 17 with
    the contact force). These fingers are light (about 0.014 kg at the tip),
    so a joint servo with poles at tens of 1/s is ~10 N/m along the normal,
    against ~8e3 N/m of contact: tracking X_r in contact needs the contact
    force in the torque. This system supplies the force the *model* says the
    object returns at X_r (the known stiffness; ``c`` from
    ``grasp_planning.contact_force_coefficient``), not the measured one: fed
    back, a one-step-old measured force makes the finger neutrally stable
    against the object (measured here: it drifts to 3x F_d, and chatters with
    the sliding-mode term). The sliding-mode controller's integral absorbs
    what the model gets wrong, so the tip ends at X_r. J_i is the tip-sphere
    centre's Jacobian (the normal force's line passes through it).

    ``force_basis`` B (3n x n, n contacts) maps the normal-force magnitudes
    to the contact forces: the internal-force basis of the planned grasp (G B = 0,
    normal parts of B m = m), so the grip fed forward is balanced. For the box
    pinch it carries F3's push on F1's and F2's friction, which the weak joint
    servo could not hold laterally (with mass_scale 0.7 the box slid 23 mm off
    the pedestal). The model force is capped at ``max_force`` (N, per finger:
    3 x its target in the diagrams): with a stiffness estimate 2x too high the
    model asks 4x the force, and the cap keeps that tug of war with the
    sliding-mode integral from jolting the grip (per contact, or one for all;
    ``coefficient`` c too).

    ``load`` f_load (3n, N, W) are the contact forces that carry the object's
    weight as the controller estimates it (G f_load = [m g z; 0], minimum norm:
    eq. 35's G^+ F_o for the object at rest), in the share the ``load_share``
    input gives: the support's withdrawal is a known event, and the weight is
    fed forward as it goes. Without it the weak joint servo lets the object sink
    ~4 mm when the support is withdrawn, until the sliding-mode integral has
    caught up; fed forward all along, the integral cancels it on the support.

    ``tip_jacobians``: a function q -> the tip-centre Jacobians (n x 3 x nq,
    nq = ``num_joints``), the hand's (Hand.contact_torque_model). A hand on an actuator
    map (``coordinates``, bh_drake.hands.base.ActuatorMap): the output is its
    motor torques T^T tau_ff, the normal force through the coupled Jacobian
    J T, T selected by an input ``actuator_map_state`` when the map has a state.
    """

    def __init__(self, force_basis, coefficient, max_force=np.inf, load=None, *,
                 tip_jacobians, num_joints: int, coordinates=None):
        super().__init__()
        self._B = np.asarray(force_basis, float)
        n, nq = self._B.shape[1], int(num_joints)
        self._B = self._B.reshape(3 * n, n)
        self._nq = nq
        self._jacobians = tip_jacobians
        self._map_of = None if coordinates is None else coordinates.map_of
        self._map_state = (self.DeclareVectorInputPort(MAP_STATE_INPUT, coordinates.state_size)
                           if coordinates is not None and coordinates.state_size else None)
        self._load = np.zeros(3 * n) if load is None else np.asarray(load, float).reshape(3 * n)
        self._fmax = np.broadcast_to(np.asarray(max_force, float), (n,)).copy()
        self._c = np.broadcast_to(np.asarray(coefficient, float), (n,)).copy()
        self._x = self.DeclareVectorInputPort("estimated_state", 2 * nq)
        self._xr = self.DeclareVectorInputPort("regulated_position", n)
        self._share = self.DeclareVectorInputPort("load_share", 1)
        size = nq if self._map_of is None else self._map_of(None).shape[1]
        self.DeclareVectorOutputPort("generalized_force", size, self._calc,
                                     prerequisites_of_calc={self.all_input_ports_ticket()})
        self.DeclareVectorOutputPort(
            "expected_forces", n,
            lambda context, out: out.SetFromVector(self.expected_forces(self._xr.Eval(context))),
            prerequisites_of_calc={self._xr.ticket()})

    def expected_forces(self, x_r) -> np.ndarray:
        """F_model (N) per finger for references X_r (m)."""
        return np.minimum(self._c * np.maximum(np.asarray(x_r, float), 0.0) ** 2, self._fmax)

    def _calc(self, context, output: BasicVector):
        forces = self.expected_forces(self._xr.Eval(context))
        nq = self._nq
        tau = np.zeros(nq)
        if forces.any():
            q = self._x.Eval(context)[:nq]
            share = min(max(float(self._share.Eval(context)[0]), 0.0), 1.0)
            f = self._B @ forces + share * self._load
            tau = np.reshape(self._jacobians(q), (f.size, nq)).T @ f
        if self._map_of is not None:
            state = None if self._map_state is None else self._map_state.Eval(context)
            tau = self._map_of(state).T @ tau
        output.SetFromVector(tau)
