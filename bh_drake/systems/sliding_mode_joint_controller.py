"""Joint-space sliding-mode torque controller: HOSM (eq. 28-31) and first-order SMC."""
from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import MultibodyForces
from pydrake.systems.framework import BasicVector, LeafSystem

from ..actuator_map import MAP_STATE_INPUT
from ..joint_law import LAW_CODES, commanded_acceleration, integral_update, robust_term

LAWS = ("super_twisting", "adaptive_super_twisting", "quasi_continuous", "first_order",
        "adaptive_first_order")
ADAPTIVE = ("adaptive_super_twisting", "adaptive_first_order")


class SlidingModeJointController(LeafSystem):
    r"""Sliding-mode joint tracking on the controller's own plant model.

    @system
    name: SlidingModeJointController
    input_ports:
    - estimated_state      [q; v] (rad, rad/s), plant order
    - desired_state        [q_d; v_d]
    - desired_acceleration a_d (rad/s^2)
    output_ports:
    - generalized_force    tau (N m), plant velocity order
    - commanded_acceleration  a_cmd (rad/s^2, the law's coordinates): tau's
                           acceleration, for Drake's InverseDynamics in C++
    - robust_gain          L (rad/s^3) per coordinate
    @endsystem

    With e = q - q_d and s = de + lam e (eq. 23, 29)::

        a_cmd = a_d - lam de - k s + w          (eq. 31 with v_r = v_d - lam e)
        tau   = M(q) a_cmd + C(q, v) v + G(q)   (Drake's inverse dynamics, eq. 30)

    The gains lam, k (1/s) and alpha (rad/s^2) act in acceleration units and are
    scaled by the model's M(q): a joint-torque K of 18 N m s/rad (the paper's
    number read as a torque gain) would put the pole of a 5e-5 kg m^2 distal
    joint at -3.6e5 1/s, unstable at a 1 ms step. With w = 0 the nominal error
    dynamics are (d/dt + lam)(d/dt + k) e = 0, the poles -lam and -k that the
    computed-torque baseline is given. The robust term w (acceleration) is

    - ``super_twisting`` (fixed-gain HOSM): w = -1.5 sqrt(alpha) |s|^(1/2) sign(s) + z,
      dz/dt = -alpha sign(s). The discontinuity is integrated, so tau is continuous.
    - ``adaptive_super_twisting`` (HOSM, the default; after Shtessel, Taleb and
      Plestan, Automatica 48 (2012) 759-769; written here from the idea): the
      super-twisting law above with a time-varying gain L_i(t) per joint,

          w = -1.5 sqrt(L) |s|^(1/2) sign(s) + z,   dz/dt = -L sign(s),
          dL/dt = +adapt_rate   if |s| > adapt_boundary,
                  -adapt_decay  otherwise,          L in [alpha, alpha_max],

      so k1 = 1.5 sqrt(k2) stays tied to k2 = L (Levant's ratio, the fixed law's).
      The gain grows only while the surface is lost (|s| outside the boundary
      layer) and relaxes back to the floor alpha inside it: it settles near
      the smallest gain that keeps |s| <= adapt_boundary (L must exceed the
      bound of the perturbation's rate, d/dt of the acceleration it causes in
      the model's units), instead of a fixed worst-case gain whose discrete-time
      chattering (|s| ~ L dt^2) grows with it. With |s| <= mu the error obeys
      |e| <= mu / lam. Units: alpha, alpha_max (rad/s^3, integral gain, floor and
      ceiling; alpha is also L(0)), adapt_boundary mu (rad/s, units of s),
      adapt_rate, adapt_decay (rad/s^4, how fast L rises and falls). L is a
      discrete state updated every step like z (explicit Euler, clipped), so
      tau stays continuous: per step L moves by at most adapt_rate dt.
    - ``quasi_continuous`` (HOSM, docs/design.md 3.2: eq. 28 read as Levant's law on
      the relative-degree-2 variable e): w = -alpha (de + |e|^(1/2) sign e) /
      (|de| + |e|^(1/2)).
    - ``first_order`` (SMC baseline): w = -alpha sign(s).
    - ``adaptive_first_order`` (SMC with HOSM's adaptation, so that a comparison
      can tell the law from the adaptation): w = -L sign(s), with L moved by the
      adaptive super-twisting's rule above (the same adapt_boundary, adapt_rate,
      adapt_decay, floor alpha and ceiling alpha_max), here an amplitude (rad/s^2;
      its rates rad/s^3).

    **Motor coordinates** (``coordinates``, a bh_drake.hands.base.ActuatorMap:
    ``map_of``, the driver's state -> T (n x m), and ``projection`` P (m x n)
    with P T = I): an input ``actuator_map_state`` (its state_size) selects T
    every step (on the BH8-280 a broken clutch's motor moves the distal alone,
    whose inertia is far smaller), and the errors, s and the
    robust term live in the m motor coordinates w = P q, the references are
    motor-sized ([w_d; w_d'] 2m, a_d m), and the output is the m motor torques

        u = T^T tau(q, v, T a_cmd),  i.e.  u = M_m a_cmd + T^T (C v + G),  M_m = T^T M T,

    the motor-space model of joints that move as q' = T w'. Without a map, T = I.

    The same alpha is the amplitude of the discontinuous term in every law, so a
    comparison of chattering is at equal robust-term amplitude. The integral z
    is a discrete state updated every ``time_step`` (explicit Euler), on the
    plant's sample times. The controller's model has the simulated plant's joint
    damping; its masses are whatever ``plant`` was built with (mass_scale).
    """

    def __init__(self, plant, gains, law: str | None = None, time_step: float = 1e-3, *,
                 alpha: float | None = None, coordinates=None):
        """``gains``: a bh_drake.config.JointHosmConfig (lam, k, alpha, the
        adaptation's parameters; ``law`` None: its variant); ``alpha`` replaces
        its alpha; ``coordinates`` a bh_drake.hands.base.ActuatorMap (motor
        coordinates) or None (the joints)."""
        super().__init__()
        law = gains.variant if law is None else law
        if law not in LAWS:
            raise ValueError(f"law={law!r}: allowed {LAWS}")
        lam, k = gains.lam, gains.k
        alpha = gains.alpha if alpha is None else alpha
        self._plant = plant
        self._context = plant.CreateDefaultContext()
        self._forces = MultibodyForces(plant)
        nq = plant.num_velocities()
        motor_map_of = None if coordinates is None else coordinates.map_of
        self._map_of = motor_map_of
        self._T = np.eye(nq) if motor_map_of is None else motor_map_of(None)
        self._P = np.eye(nq) if coordinates is None else np.asarray(coordinates.projection,
                                                                     float)
        self._n = n = self._T.shape[1]
        self._lam, self._k, self._alpha = float(lam), float(k), float(alpha)
        self._k1 = 1.5 * np.sqrt(self._alpha)
        self._law, self._code = law, LAW_CODES[law]
        self._gains = np.array([self._lam, self._k, self._alpha, self._k1])
        self._dt = float(time_step)
        self._x = self.DeclareVectorInputPort("estimated_state", 2 * nq)
        self._xd = self.DeclareVectorInputPort("desired_state", 2 * n)
        self._ad = self.DeclareVectorInputPort("desired_acceleration", n)
        self._map_state = (self.DeclareVectorInputPort(MAP_STATE_INPUT, coordinates.state_size)
                           if coordinates is not None and coordinates.state_size else None)
        self._mu, self._rate_up = float(gains.adapt_boundary), float(gains.adapt_rate)
        # The ceiling is never below the floor: alpha_max < alpha fixes the gain at alpha.
        self._rate_down = float(gains.adapt_decay)
        self._alpha_max = max(float(gains.alpha_max), alpha)
        self._adapt = np.array([self._lam, self._dt, self._mu, self._rate_up, self._rate_down,
                                self._alpha, self._alpha_max])
        self._z = self.DeclareDiscreteState(n)
        # The integral gain L (rad/s^3) per joint: constant alpha except for the
        # adaptive law, whose update event moves it.
        self._gain = self.DeclareDiscreteState(np.full(n, self._alpha))
        if law in ("super_twisting", *ADAPTIVE):
            self.DeclarePeriodicDiscreteUpdateEvent(self._dt, 0.0, self._update_integral)
        self.DeclareVectorOutputPort(
            "generalized_force", n, self._calc_force,
            prerequisites_of_calc={self.all_input_ports_ticket(),
                                   self.xd_ticket()})
        # a_cmd alone, for Drake's InverseDynamics (C++) to turn into tau in joint
        # coordinates (InverseDynamicsServo): generalized_force's bits.
        self.DeclareVectorOutputPort(
            "commanded_acceleration", n, self._calc_acceleration,
            prerequisites_of_calc={self.all_input_ports_ticket(), self.xd_ticket()})
        self.DeclareVectorOutputPort(
            "robust_gain", n,
            lambda context, out: out.SetFromVector(
                context.get_discrete_state(self._gain).get_value()),
            prerequisites_of_calc={self.xd_ticket()})

    def get_input_port_estimated_state(self):
        return self._x

    def get_input_port_desired_state(self):
        return self._xd

    def get_input_port_desired_acceleration(self):
        return self._ad

    def get_output_port_generalized_force(self):
        return self.get_output_port(0)

    def get_output_port_robust_gain(self):
        """L (rad/s^3) per joint: alpha, or the adaptive law's current gain."""
        return self.get_output_port(1)

    def _update_integral(self, context, discrete_state):
        z, L = integral_update(
            self._code, self._P, self._x.Eval(context), self._xd.Eval(context),
            context.get_discrete_state(self._z).get_value(),
            context.get_discrete_state(self._gain).get_value(), self._adapt)
        discrete_state.set_value(self._z, z)
        discrete_state.set_value(self._gain, L)

    def robust_term(self, e, de, s, z, gain=None):
        """w of the chosen law (rad/s^2), given errors, the integral state and
        (adaptive law) the gain L per joint (rad/s^3; default alpha)."""
        gain = np.full(self._n, self._alpha) if gain is None else gain
        return robust_term(self._code, *(np.asarray(v, float) for v in (e, de, s, z, gain)),
                           self._alpha, self._k1)

    def _acceleration(self, context, x):
        return commanded_acceleration(
            self._code, self._P, x, self._xd.Eval(context), self._ad.Eval(context),
            context.get_discrete_state(self._z).get_value(),
            context.get_discrete_state(self._gain).get_value(), self._gains)

    def _calc_acceleration(self, context, output: BasicVector):
        output.SetFromVector(self._acceleration(context, self._x.Eval(context)))

    def _calc_force(self, context, output: BasicVector):
        x = self._x.Eval(context)
        a_cmd = self._acceleration(context, x)
        self._plant.SetPositionsAndVelocities(self._context, x)
        self._plant.CalcForceElementsContribution(self._context, self._forces)
        if self._map_of is None:       # joint coordinates: T = I, and I a is a to the bit
            output.SetFromVector(self._plant.CalcInverseDynamics(
                self._context, a_cmd, self._forces))
            return
        T = self._T if self._map_state is None else self._map_of(self._map_state.Eval(context))
        output.SetFromVector(T.T @ self._plant.CalcInverseDynamics(
            self._context, T @ a_cmd, self._forces))
