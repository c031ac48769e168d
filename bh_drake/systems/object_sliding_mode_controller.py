"""Object-space sliding-mode control of the held object (eq. 23-31, 35, 17-20)."""
import numpy as np
from pydrake.multibody.tree import MultibodyForces
from pydrake.systems.framework import BasicVector, LeafSystem

from ..compiled import read_only
from ..object_kinematics import quaternion_to_rotation
from ..object_law import integral_step, law_parameters, object_law


class ObjectSlidingModeController(LeafSystem):
    r"""Finger torques that move the grasped object along X_do(t).

    @system
    name: ObjectSlidingModeController
    input_ports:
    - hand_state            [q; v] (rad, rad/s), 2 nq
    - object_state          the object's free-body state [q_wxyz, p_WO, w_WO, v_WO], 13
    - desired_motion        [dp, dr, v_d, w_d, a_d, alpha_d], 18: the desired object
                            motion relative to its pose when it took over (dp m,
                            dr rotation vector rad, W frame) and its rates
    - contact_points        p_WC (m), 3n (n contacts, one a finger), from the
                            ContactForceSensor
    - contact_normals       push directions, 3n
    - contact_moments       m_i (N m), 3n: each finger's contact moment about its
                            p_WC_i (W frame), from the ContactForceSensor
    - internal_force        normal-force magnitudes for F_I (N), n (AFIM's grip)
    - previous_torque       the torque the hand receives until this law takes over (N m), nq
    - phase                 the PhaseSupervisor's phase: this law drives from phase
                            ``ACTIVE_PHASE`` on
    output_ports:
    - generalized_force     tau (N m), nq
    @endsystem

    Errors (W frame; orientation on SO(3), see below): e = [p - p_d;
    log(R R_d^T)], de = [v - v_d; w - w_d], s = de + lam e (eq. 23, 29). The
    commanded object acceleration is a = a_d - lam de - k s + u_h with the
    robust term u_h of the joint controller (super-twisting, amplitude alpha;
    ``law=None`` drops it: object-space CTC, the same poles -lam, -k). Then

        F_o = [m_o (a_lin - g); I_W a_ang + w x I_W w]     (eq. 9-11)
        F_c = G^+ (F_o - sum_i [0; m_i]) + F_I              (eq. 35)
        q_r'' = J_h^+ G^T a                                 (eq. 13, J_h' terms dropped)
        tau = M_f q_r'' + C_f v + N_f + J_h^T F_c
              + sum_i J_wi^T m_i                            (eq. 17-20)

    The object model is the wrench the fingers really apply (an exact model
    with no disturbance must converge under CTC; REPORT_object.md has the
    wrench budget). G and J_h are taken at the same points, the sensor's
    p_WC_i (J_h: each point fixed on its distal link,
    Hand.object_contacts), so the force F_c,i the joints push is
    the force the object receives there. (J_h of the tip-sphere centres with G
    at p_WC put each fingertip's ~5 N of friction 8.5 mm off: 40-49 mN m of
    joint torque the model did not know, and CTC ended 15.6 mm / 0.32 rad
    off.) The contacts are patches, not points: a fingertip touches with two
    overlapping patches (tip sphere, distal capsule) that carry friction
    couples, so finger i's contact also has a moment m_i about p_WC_i
    (|sum m_i| ~15 mN m in the exact-model run, against the ~1.7 mN m of
    moment the controller commands). It is measured (one step old) and enters
    as a known wrench on the object and a known load J_wi^T m_i on the distal
    link (J_wi: its angular-velocity Jacobian, grasp_analysis); both halves
    are needed (either alone left CTC 0.04-0.11 rad off), and without it CTC
    ended 1.2 mm / 0.081 rad off. The pedestal's reaction (sensor port
    external_wrench, up to 4.4 N at the hand-over, gone after 0.3-0.4 s) is
    deliberately left out: it is a constraint reaction, so feeding it back
    integrates the commanded acceleration while the object is blocked (an
    integral term), and with HOSM's super-twisting integral it rang at ~9 Hz
    with 12 N of friction.

    F_I is the internal force (G F_I = 0) whose normal components are the
    ``internal_force`` input, so AFIM keeps the grip at F_d while the object
    moves. m_o, I_O are the controller's estimates; M_f, C_f, N_f come from the
    controller's hand plant (mass_scale). The pseudo-inverses are least
    squares: J_h is 3n x nq (9 x 8 on the paper's hand: eq. 12 has no inverse) and X_do must lie in the
    manipulable subspace (grasp_analysis). Orientation is tracked on SO(3)
    rather than with Z-Y-Z angles because the object's upright rest
    orientation is the Z-Y-Z singularity (theta = 0, det Pi = 0).
    The desired pose is latched from the measured object pose at the first
    update in phase ``ACTIVE_PHASE``; until then the output is
    ``previous_torque`` (a switch to this output one step before the latch
    hands over nothing new). Bumpless transfer: the jump between
    ``previous_torque`` and this law at the latch decays as
    exp(-(t - t_latch) / BLEND_TIME) (a hard switch jolted the grip to 17 N
    and out of the friction cone for 5 ms). The super-twisting integral is a
    discrete state updated every ``time_step``.
    """

    # The PhaseSupervisor's phase this law drives from (the wiring's: hold, then
    # the hand-over), and the bumpless transfer's time constant (s).
    ACTIVE_PHASE, BLEND_TIME = 2, 0.1

    def __init__(self, hand_plant, object_model, gains, law, time_step, grasp,
                 object_contacts):
        """``object_model``: (m_o kg, I_O 3 x 3 kg m^2 about its COM, body
        axes), the controller's estimates; ``gains``: a
        bh_drake.config.ManipulationConfig (lam, k, alpha, alpha_rotation);
        ``grasp``: the grasp setup (its plan's push directions ``plan.n_W`` and
        the ``manipulable`` twists, bh_drake.grasp_setup); ``object_contacts``:
        the hand's (Hand.object_contacts: the contacts and their Jacobians)."""
        super().__init__()
        object_mass, object_inertia_B = object_model
        lam, k, alpha, alpha_rotation = gains.lam, gains.k, gains.alpha, gains.alpha_rotation
        # Feedback only acts on the object twists the grasp can produce (6 x k
        # orthonormal basis): a blocked direction (F3 cannot move in x) would
        # wind the robust term up against the grip's friction.
        B = np.asarray(grasp.manipulable, float)
        self._P = B @ B.T
        self._n_plan = np.array(grasp.plan.n_W, float).reshape(-1, 3)
        if law not in (None, "super_twisting"):
            raise ValueError(f"law={law!r}: allowed None (CTC) or 'super_twisting'")
        self._plant, self._contacts = hand_plant, object_contacts
        self._ctx = hand_plant.CreateDefaultContext()
        self._forces = MultibodyForces(hand_plant)
        self._lam = float(lam)
        self._alpha = np.array([alpha] * 3 + [alpha_rotation] * 3, float)
        self._law = law
        self._params = law_parameters(float(object_mass), self._lam, float(k), self._alpha,
                                      self._P, object_inertia_B, law == "super_twisting",
                                      (gains.posture_lam, gains.posture_k))
        self._dt, self._active = float(time_step), float(self.ACTIVE_PHASE)
        nq, n = hand_plant.num_positions(), len(self._n_plan)
        self._nq = nq
        self._hand = self.DeclareVectorInputPort("hand_state", 2 * nq)
        self._obj = self.DeclareVectorInputPort("object_state", 13)
        self._des = self.DeclareVectorInputPort("desired_motion", 18)
        self._pc = self.DeclareVectorInputPort("contact_points", 3 * n)
        self._nc = self.DeclareVectorInputPort("contact_normals", 3 * n)
        self._mc = self.DeclareVectorInputPort("contact_moments", 3 * n)
        self._fi = self.DeclareVectorInputPort("internal_force", n)
        self._prev = self.DeclareVectorInputPort("previous_torque", nq)
        self._phase = self.DeclareVectorInputPort("phase", 1)
        # State: [latched (1), p0 (3), R0 (9), z (6), torque jump at the switch (nq),
        # the latch time (1, s), q at the latch (nq, rad)]
        self._jump = slice(19, 19 + nq)
        self._t_latch = 19 + nq
        self._q0 = slice(20 + nq, 20 + 2 * nq)
        self.DeclareDiscreteState(np.zeros(20 + 2 * nq))
        self.DeclarePeriodicDiscreteUpdateEvent(self._dt, 0.0, self._update)
        # Time too: the bumpless transfer's decay reads it.
        self.DeclareVectorOutputPort("generalized_force", nq, self._calc,
                                     prerequisites_of_calc={self.all_input_ports_ticket(),
                                                            self.xd_ticket(),
                                                            self.time_ticket()})

    def get_output_port_generalized_force(self):
        return self.get_output_port(0)

    def _update(self, context, state):
        x = context.get_discrete_state(0).get_value()
        if x[0] == 0.0 and self._phase.Eval(context)[0] < self._active - 0.5:
            return      # not yet active: ``state`` holds the state as it is
        x = x.copy()
        if x[0] == 0.0:
            obj = self._obj.Eval(context)
            x[0], x[1:4], x[self._t_latch] = 1.0, obj[4:7], context.get_time()
            x[self._q0] = self._hand.Eval(context)[:self._nq]
            x[4:13] = quaternion_to_rotation(obj[:4]).ravel()
            # The law read-only, as the output reads the state: numba compiles a
            # kernel apart for each array type (bh_drake.compiled).
            x[self._jump] = self._prev.Eval(context) - self._law_torque(context, read_only(x))
        elif self._law == "super_twisting":
            x[13:19] = integral_step(self._obj.Eval(context), self._des.Eval(context), x,
                                     self._lam, self._alpha, self._P, self._dt)
        else:
            return      # an active law without an integral: nothing of the state moves
        state.set_value(0, x)

    def _calc(self, context, output: BasicVector):
        x = context.get_discrete_state(0).get_value()
        if x[0] == 0.0:
            output.SetFromVector(self._prev.Eval(context))
            return
        decay = np.exp(-max(context.get_time() - x[self._t_latch], 0.0) / self.BLEND_TIME)
        output.SetFromVector(self._law_torque(context, x) + decay * x[self._jump])

    def _law_torque(self, context, x):
        hand = self._hand.Eval(context)
        q, v = hand[:self._nq], hand[self._nq:]
        contacts = self._contacts(q, self._pc.Eval(context), self._nc.Eval(context),
                                  self._mc.Eval(context), self._n_plan)
        qdd, tau_c = object_law(self._obj.Eval(context), self._des.Eval(context), x,
                                (v, q - x[self._q0]), contacts, self._fi.Eval(context),
                                self._params)
        self._plant.SetPositionsAndVelocities(self._ctx, hand)
        self._plant.CalcForceElementsContribution(self._ctx, self._forces)
        return self._plant.CalcInverseDynamics(self._ctx, qdd, self._forces) + tau_c
