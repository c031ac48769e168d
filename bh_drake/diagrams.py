"""The one place that knows the wiring: scenario config -> Drake diagram."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.controllers import InverseDynamicsController
from pydrake.trajectories import PiecewisePolynomial
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (Adder, ConstantVectorSource, LogVectorOutput,
                                        Sine, TrajectorySource)

from .config import Config
from . import kinematics as kin
from .kinematics import FINGER_JOINTS
from .plant import Handles, build_plant, make_controller_plant
from .systems.sliding_mode_joint_controller import SlidingModeJointController
from .trajectories import quintic_rise

# Controller names of the joint experiment -> the law of SlidingModeJointController.
SLIDING_LAWS = {"hosm": None, "hosm_qc": "quasi_continuous", "smc": "first_order"}


def joint_target(cfg: Config) -> np.ndarray:
    """The paper's [sp, q2, q3] per finger -> the 8-vector in plant order (rad)."""
    sp, q2, q3 = cfg.joints.target
    q = np.zeros(8)
    q[list(FINGER_JOINTS["f1"])] = [sp, q2, q3]
    q[list(FINGER_JOINTS["f2"])] = [sp, q2, q3]
    q[list(FINGER_JOINTS["f3"])] = [q2, q3]
    return q


def make_joint_controller(name: str, controller_plant, cfg: Config):
    """A joint-space controller with InverseDynamicsController's ports.

    ``ctc`` is Drake's InverseDynamicsController (computed torque, no integral)
    with kp = lam k and kd = lam + k: the poles -lam, -k of the sliding-mode
    controllers' nominal error dynamics, so the only difference is the robust term.
    """
    h = cfg.joint_hosm
    n = controller_plant.num_velocities()
    if name == "ctc":
        return InverseDynamicsController(
            controller_plant, kp=np.full(n, h.lam * h.k), ki=np.zeros(n),
            kd=np.full(n, h.lam + h.k), has_reference_acceleration=True)
    if name not in SLIDING_LAWS:
        raise ValueError(f"controller {name!r}: allowed ctc, {', '.join(SLIDING_LAWS)}")
    law = SLIDING_LAWS[name] or h.variant
    return SlidingModeJointController(controller_plant, h.lam, h.k, h.alpha, law,
                                      cfg.plant.time_step)


@dataclass
class JointDiagram:
    diagram: object
    handles: Handles
    controller_plant: object
    loggers: dict = field(default_factory=dict)
    q_target: np.ndarray = None


def build_joint_tracking_diagram(cfg: Config, controller: str | None,
                                 replay: tuple | None = None, meshcat=None) -> JointDiagram:
    """Free-space joint tracking (Figs 3-5): reference -> controller -> (+ disturbance) -> plant.

    ``controller=None`` applies zero torque, or with ``replay=(t, tau)`` the
    logged torques from a C++ ``TrajectorySource`` (zero-order hold): the same
    motion without the controller, the benchmark's floor. Logged
    every plant step: ``state`` [q; v], ``torque`` (the controller's output, N m,
    without the disturbance), ``desired_state``.
    """
    builder = DiagramBuilder()
    h = build_plant(builder, cfg)
    plant = h.plant
    n = plant.num_velocities()
    dt = cfg.plant.time_step
    q_target = joint_target(cfg)
    traj = quintic_rise(np.zeros(n), q_target, cfg.joints.ramp_time, cfg.duration + 1.0)
    ref = builder.AddNamedSystem("joint_reference", TrajectorySource(traj, 1))
    acc = builder.AddNamedSystem("joint_reference_acceleration",
                                 TrajectorySource(traj.derivative(2)))
    loggers = {"state": LogVectorOutput(plant.get_state_output_port(), builder, dt),
               "desired_state": LogVectorOutput(ref.get_output_port(), builder, dt)}
    controller_plant = None
    if controller is None and replay is not None:
        t_log, tau_log = replay
        torque = builder.AddNamedSystem("torque_replay", TrajectorySource(
            PiecewisePolynomial.ZeroOrderHold(t_log, np.asarray(tau_log).T)))
        torque_port = torque.get_output_port()
    elif controller is None:
        torque = builder.AddNamedSystem("zero_torque", ConstantVectorSource(np.zeros(n)))
        torque_port = torque.get_output_port()
    else:
        controller_plant = make_controller_plant(cfg)
        ctrl = builder.AddNamedSystem(controller, make_joint_controller(
            controller, controller_plant, cfg))
        builder.Connect(plant.get_state_output_port(),
                        ctrl.get_input_port_estimated_state())
        builder.Connect(ref.get_output_port(), ctrl.get_input_port_desired_state())
        builder.Connect(acc.get_output_port(), ctrl.get_input_port_desired_acceleration())
        torque_port = ctrl.get_output_port_generalized_force()
        loggers["torque"] = LogVectorOutput(torque_port, builder, dt)
    _add_disturbed_actuation(builder, cfg, torque_port, h)
    _visualize(builder, h, meshcat)
    return JointDiagram(builder.Build(), h, controller_plant, loggers, q_target)


def _add_disturbed_actuation(builder, cfg: Config, torque_port, h: Handles):
    """torque + the disturbance sine (disturbance.amplitude N m at .frequency Hz on
    every joint) -> the hand's actuation (B = I: one actuator per joint, in
    joint order, so the generalized force is the actuation). Returns the sum."""
    n = h.plant.num_velocities(h.hand)
    d = cfg.disturbance
    sine = builder.AddNamedSystem("disturbance", Sine(
        np.full(n, d.amplitude), np.full(n, 2 * np.pi * d.frequency), np.zeros(n)))
    adder = builder.AddNamedSystem("actuation_sum", Adder(2, n))
    builder.Connect(torque_port, adder.get_input_port(0))
    builder.Connect(sine.get_output_port(0), adder.get_input_port(1))
    builder.Connect(adder.get_output_port(), h.plant.get_actuation_input_port(h.hand))
    return adder


def _visualize(builder, h: Handles, meshcat) -> None:
    """Only with a Meshcat: without one nothing visual is built (benchmarks stay clean)."""
    if meshcat is not None:
        from .visualization import add_visualizers
        add_visualizers(builder, h.plant, h.scene_graph, meshcat)


@dataclass
class GraspDiagram:
    diagram: object
    handles: Handles
    controller_plant: object
    plan: object
    loggers: dict
    t_grasp: float                # s, start of force control
    stiffness_true: float         # N/m, effective normal stiffness at F_d
    stiffness_estimate: float     # N/m, the controller's (true x stiffness_scale)
    t_manip: float | None = None  # s, start of the manipulate phase (None: no such phase)
    t_end: float = 0.0            # s, end of the run


def press_depth(cfg: Config) -> float:
    """How deep (m) the tips must be able to go: 1.5 x the penetration at F_d
    (true modulus) + 2 mm. The fingertip reference is clamped to it."""
    from .grasp_planning import penetration_at, pressure_depth
    o = cfg.object
    return 1.5 * penetration_at(o.hydroelastic_modulus, pressure_depth(o.shape, o.size),
                                cfg.grasp.desired_force) + 0.002


def object_motion(cfg: Config):
    """The manipulate phase's final displacement: (dp (3) m, dr (3) rad), W frame."""
    m = cfg.manipulation
    axis = np.asarray(m.roll_axis, float)
    return np.array([0.0, 0.0, m.lift]), m.roll * axis / np.linalg.norm(axis)


def grasp_plan(cfg: Config, manipulation: bool = True):
    """The contact plan for cfg's object (reaching the manipulate phase's motion
    too, unless ``manipulation`` is False); ConfigError if it cannot be grasped.
    With ``object.pedestal_height`` = 0 (auto) the first height of
    PEDESTAL_HEIGHTS that works is chosen and written into ``cfg``."""
    from .config import ConfigError
    from .grasp_planning import PEDESTAL_HEIGHTS, plan_grasp
    o = cfg.object
    press = press_depth(cfg)
    motions = (object_motion(cfg),) if manipulation else ()
    heights = PEDESTAL_HEIGHTS if o.pedestal_height == 0 else (o.pedestal_height,)
    plan, error = None, None
    for height in heights:
        try:
            plan = plan_grasp(o.shape, o.size, height, cfg.grasp.pregrasp_gap, press, motions)
            o.pedestal_height = height
            break
        except ValueError as e:
            error = e
    if plan is None:
        tried = "" if len(heights) == 1 else f" at any pedestal height {list(heights)} m"
        raise ConfigError("object.size", o.size,
                          f"a graspable object{tried}: {error}") from None
    if o.friction <= 1.1 * plan.friction_needed:
        raise ConfigError(
            "object.friction", o.friction,
            f"> {1.1 * plan.friction_needed:.2f} for a {o.shape}: F3's push is carried "
            f"by F1's and F2's friction ({plan.friction_needed:.2f} F_d each); a sphere "
            "or cylinder needs none")
    return plan


def build_grasp_diagram(cfg: Config, mode: str = "afim", meshcat=None,
                        manipulation: str | None = None) -> GraspDiagram:
    """Approach -> grasp on the pedestal (Fig 8) [-> manipulate (Figs 6-7)].

    Phase 0 (approach): joint HOSM tracks a quintic from rest at 0 to the
    pre-grasp pose (tips ``pregrasp_gap`` off the surface). Phase 1 (grasp, from
    approach_time + settle_time): the force chain

        ContactForceSensor -> AdaptiveForceTrajectory (afim) or X_d = 0 (imc)
        -> ImpedanceFilter -> FingertipReference -> joint HOSM (+ J^T f) -> plant

    Phase 2 (only with ``manipulation`` = 'hosm' or 'ctc', from
    t_grasp + manipulation.grasp_time): ObjectSlidingModeController moves the
    object along X_do(t), its internal force from the same AFIM chain; a
    PortSwitch hands it the torque. The PhaseSupervisor (discrete state) picks
    every switch. Disturbance and ``uncertainty.mass_scale`` apply throughout.
    """
    from pydrake.systems.primitives import PortSwitch

    from .grasp_planning import contact_force_coefficient, effective_normal_stiffness
    from .systems.adaptive_force_trajectory import AdaptiveForceTrajectory
    from .systems.contact_force_sensor import ContactForceSensor
    from .systems.expected_contact_torque import ExpectedContactTorque
    from .systems.fingertip_reference import FingertipReference
    from .systems.impedance_filter import ImpedanceFilter
    from .systems.phase_supervisor import PhaseSupervisor

    if mode not in ("afim", "imc"):
        raise ValueError(f"grasp mode {mode!r}: allowed afim, imc")
    g, o, dt = cfg.grasp, cfg.object, cfg.plant.time_step
    plan = grasp_plan(cfg)     # the same placement with or without a manipulate phase
    k_true = effective_normal_stiffness(o.hydroelastic_modulus, plan.pressure_depth,
                                        g.desired_force)
    k_est = k_true * g.stiffness_scale
    t_grasp = g.approach_time + g.settle_time
    m = cfg.manipulation
    t_manip = t_grasp + m.grasp_time
    t_end = t_manip + m.move_time + m.hold_time if manipulation else t_grasp + g.hold_time
    starts = [0.0, t_grasp] + ([t_manip] if manipulation else [])

    builder = DiagramBuilder()
    h = build_plant(builder, cfg, with_object=True, p_WO=plan.p_WO)
    plant = h.plant
    n = plant.num_velocities(h.hand)
    hand_state = plant.get_state_output_port(h.hand)

    supervisor = builder.AddNamedSystem("phase_supervisor", PhaseSupervisor(starts, dt))
    traj = quintic_rise(np.zeros(8), plan.q_pregrasp, g.approach_time, t_end + 1.0)
    approach = builder.AddNamedSystem("approach_reference", TrajectorySource(traj, 1))
    approach_acc = builder.AddNamedSystem("approach_reference_acceleration",
                                          TrajectorySource(traj.derivative(2)))

    sensor = builder.AddNamedSystem("contact_force_sensor", ContactForceSensor(
        plant, h.scene_graph, h.object_body, o.shape, o.size))
    builder.Connect(plant.get_contact_results_output_port(),
                    sensor.get_input_port_contact_results())
    object_state = plant.get_state_output_port(plant.GetModelInstanceByName("object"))
    builder.Connect(object_state, sensor.get_input_port_object_state())
    fn_port = sensor.GetOutputPort("normal_forces")

    imp = cfg.impedance
    filt = builder.AddNamedSystem("impedance_filter", ImpedanceFilter(
        imp.mass, imp.damping, imp.stiffness, g.desired_force, dt, -g.pregrasp_gap, t_grasp))
    if mode == "afim":
        gen = builder.AddNamedSystem("adaptive_force_trajectory", AdaptiveForceTrajectory(
            g.desired_force, k_est, cfg.afim, dt, t_grasp))
        builder.Connect(fn_port, gen.get_input_port_normal_forces())
        xd_port = gen.GetOutputPort("desired_position")
    else:
        xd = builder.AddNamedSystem("nominal_surface", ConstantVectorSource(np.zeros(3)))
        xd_port = xd.get_output_port()
    builder.Connect(xd_port, filt.get_input_port_desired_position())
    builder.Connect(fn_port, filt.get_input_port_normal_forces())

    tip_ref = builder.AddNamedSystem("fingertip_reference", FingertipReference(
        plan.p_WT_touch, plan.n_W, (-2 * g.pregrasp_gap, press_depth(cfg))))
    for name in ("regulated_position", "regulated_rate", "regulated_acceleration"):
        builder.Connect(filt.GetOutputPort(name), tip_ref.GetInputPort(name))

    phases = ("approach", "grasp", "manipulate")[:len(starts)]

    def add_switch(name, size, sources):
        """A PortSwitch with one input per phase, in phase order (the selector layout
        PhaseSupervisor assumes)."""
        sw = builder.AddNamedSystem(f"{name}_switch", PortSwitch(size))
        for k, (phase, src) in enumerate(zip(phases, sources)):
            port = sw.DeclareInputPort(phase)
            assert port.get_index() == k + 1
            builder.Connect(src, port)
        builder.Connect(supervisor.get_output_port_selector(), sw.get_port_selector_input_port())
        return sw

    tip_state, tip_acc = (tip_ref.GetOutputPort("desired_state"),
                          tip_ref.GetOutputPort("desired_acceleration"))
    # In the manipulate phase the joint controller's torque is not used: it is
    # given its own state as reference (zero error, its integral frozen), which
    # also spares the fingertip reference's IK every step.
    zero_acc = builder.AddNamedSystem("zero_acceleration", ConstantVectorSource(np.zeros(8)))
    switches = {
        "desired_state": add_switch("desired_state", 16,
                                    (approach.get_output_port(), tip_state, hand_state)),
        "desired_acceleration": add_switch("desired_acceleration", 8,
                                           (approach_acc.get_output_port(), tip_acc,
                                            zero_acc.get_output_port())),
    }

    controller_plant = make_controller_plant(cfg)
    ctrl = builder.AddNamedSystem("hosm", make_joint_controller("hosm", controller_plant, cfg))
    builder.Connect(hand_state, ctrl.get_input_port_estimated_state())
    builder.Connect(switches["desired_state"].get_output_port(),
                    ctrl.get_input_port_desired_state())
    builder.Connect(switches["desired_acceleration"].get_output_port(),
                    ctrl.get_input_port_desired_acceleration())
    # The controller's contact model: F = c delta^2 with c scaled so that its
    # stiffness at F_d is stiffness_scale x the true one (k ~ sqrt(c F)).
    c_est = contact_force_coefficient(o.hydroelastic_modulus, plan.pressure_depth) \
        * g.stiffness_scale ** 2
    from .grasp_analysis import internal_forces
    G_plan = kin.grasp_matrix(plan.p_WC, plan.p_WO)
    basis = np.column_stack([internal_forces(G_plan, plan.n_W, e) for e in np.eye(3)])
    ff = builder.AddNamedSystem("expected_contact_torque", ExpectedContactTorque(
        plan.n_W, c_est, 3.0 * g.desired_force, force_basis=basis))
    builder.Connect(hand_state, ff.GetInputPort("estimated_state"))
    builder.Connect(filt.GetOutputPort("regulated_position"),
                    ff.GetInputPort("regulated_position"))

    grip = builder.AddNamedSystem("grip_torque", Adder(2, n))
    builder.Connect(ctrl.get_output_port_generalized_force(), grip.get_input_port(0))
    builder.Connect(ff.GetOutputPort("generalized_force"), grip.get_input_port(1))
    torque_port = grip.get_output_port()
    extra_loggers = {}
    if manipulation:
        obj_ctrl, desired = _add_object_controller(builder, cfg, manipulation, plan, h,
                                                    hand_state, sensor, ff, t_manip, t_end)
        builder.Connect(torque_port, obj_ctrl.GetInputPort("previous_torque"))
        torque_port = add_switch("torque", n, (torque_port, torque_port,
                                                obj_ctrl.get_output_port_generalized_force())
                                 ).get_output_port()
        extra_loggers["desired_motion"] = LogVectorOutput(desired, builder, dt)

    adder = _add_disturbed_actuation(builder, cfg, torque_port, h)

    loggers = {
        "state": LogVectorOutput(hand_state, builder, dt),
        "object_state": LogVectorOutput(plant.get_state_output_port(
            plant.GetModelInstanceByName("object")), builder, dt),
        "normal_forces": LogVectorOutput(fn_port, builder, dt),
        "contact_forces": LogVectorOutput(sensor.GetOutputPort("contact_forces"), builder, dt),
        "contact_normals": LogVectorOutput(sensor.GetOutputPort("contact_normals"), builder, dt),
        "desired_position": LogVectorOutput(xd_port, builder, dt),
        "regulated_position": LogVectorOutput(filt.GetOutputPort("regulated_position"),
                                              builder, dt),
        "torque": LogVectorOutput(adder.get_output_port(), builder, dt),
        "phase": LogVectorOutput(supervisor.get_output_port_phase(), builder, dt),
        **extra_loggers,
    }
    _visualize(builder, h, meshcat)
    return GraspDiagram(builder.Build(), h, controller_plant, plan, loggers, t_grasp,
                        k_true, k_est, t_manip=t_manip if manipulation else None, t_end=t_end)


def _add_object_controller(builder, cfg, law_name, plan, h, hand_state, sensor, ff,
                           t_manip, t_end):
    """The object-space controller and its desired motion X_do(t) (relative to
    the pose latched at t_manip): a quintic lift and roll."""
    from .plant import object_inertia
    from .systems.object_sliding_mode_controller import ObjectSlidingModeController
    m, dt = cfg.manipulation, cfg.plant.time_step
    target = np.concatenate(object_motion(cfg))
    traj = quintic_rise(np.zeros(6), target, m.move_time, t_end + 1.0, start_time=t_manip)
    desired = builder.AddNamedSystem("desired_object_motion", TrajectorySource(traj, 2))
    inertia = object_inertia(cfg.object)
    scale = m.object_mass_scale
    ctrl = builder.AddNamedSystem(f"object_{law_name}", ObjectSlidingModeController(
        make_controller_plant(cfg), scale * cfg.object.mass,
        scale * inertia.CalcRotationalInertia().CopyToFullMatrix3(), m.lam, m.k, m.alpha,
        "super_twisting" if law_name == "hosm" else None, dt, t_manip, plan.n_W,
        alpha_rotation=m.alpha_rotation))
    plant = h.plant
    obj_model = plant.GetModelInstanceByName("object")
    builder.Connect(hand_state, ctrl.GetInputPort("hand_state"))
    builder.Connect(plant.get_state_output_port(obj_model), ctrl.GetInputPort("object_state"))
    builder.Connect(desired.get_output_port(), ctrl.GetInputPort("desired_motion"))
    builder.Connect(sensor.GetOutputPort("contact_points"), ctrl.GetInputPort("contact_points"))
    builder.Connect(sensor.GetOutputPort("contact_normals"),
                    ctrl.GetInputPort("contact_normals"))
    builder.Connect(ff.GetOutputPort("expected_forces"), ctrl.GetInputPort("internal_force"))
    return ctrl, desired.get_output_port()
