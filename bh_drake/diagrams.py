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
    d = cfg.disturbance
    sine = builder.AddNamedSystem("disturbance", Sine(
        np.full(n, d.amplitude), np.full(n, 2 * np.pi * d.frequency), np.zeros(n)))
    adder = builder.AddNamedSystem("actuation_sum", Adder(2, n))
    builder.Connect(torque_port, adder.get_input_port(0))
    builder.Connect(sine.get_output_port(0), adder.get_input_port(1))
    # B = I (one actuator per joint, in joint order), so tau is the actuation.
    builder.Connect(adder.get_output_port(), plant.get_actuation_input_port())
    _visualize(builder, h, meshcat)
    return JointDiagram(builder.Build(), h, controller_plant, loggers, q_target)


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
    systems: dict = field(default_factory=dict)


def press_depth(cfg: Config) -> float:
    """How deep (m) the tips must be able to go: 1.5 x the penetration at F_d
    (true modulus) + 2 mm. The fingertip reference is clamped to it."""
    from .grasp_planning import penetration_at, pressure_depth
    o = cfg.object
    return 1.5 * penetration_at(o.hydroelastic_modulus, pressure_depth(o.shape, o.size),
                                cfg.grasp.desired_force) + 0.002


def grasp_plan(cfg: Config):
    """The contact plan for cfg's object; ConfigError if it cannot be grasped."""
    from .config import ConfigError
    from .grasp_planning import plan_grasp
    o = cfg.object
    press = press_depth(cfg)
    try:
        plan = plan_grasp(o.shape, o.size, o.pedestal_height, cfg.grasp.pregrasp_gap, press)
    except ValueError as e:
        raise ConfigError("object.size", o.size, f"a graspable object: {e}") from None
    if o.friction <= 1.1 * plan.friction_needed:
        raise ConfigError(
            "object.friction", o.friction,
            f"> {1.1 * plan.friction_needed:.2f} for a {o.shape}: F3's push is carried "
            f"by F1's and F2's friction ({plan.friction_needed:.2f} F_d each); a sphere "
            "or cylinder needs none")
    return plan


def build_grasp_diagram(cfg: Config, mode: str = "afim", meshcat=None) -> GraspDiagram:
    """Approach -> grasp on the pedestal (Fig 8).

    Phase 0 (approach): joint HOSM tracks a quintic from rest at 0 to the
    pre-grasp pose (tips ``pregrasp_gap`` off the surface). Phase 1 (grasp, from
    approach_time + settle_time): the force chain

        ContactForceSensor -> AdaptiveForceTrajectory (afim) or X_d = 0 (imc)
        -> ImpedanceFilter -> FingertipReference -> joint HOSM (+ J^T f) -> plant

    PortSwitches pick the joint reference by phase. Disturbance and
    ``uncertainty.mass_scale`` apply as in the joint experiment.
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
    plan = grasp_plan(cfg)
    k_true = effective_normal_stiffness(o.hydroelastic_modulus, plan.pressure_depth,
                                        g.desired_force)
    k_est = k_true * g.stiffness_scale
    t_grasp = g.approach_time + g.settle_time
    t_end = t_grasp + g.hold_time

    builder = DiagramBuilder()
    h = build_plant(builder, cfg, with_object=True, p_WO=plan.p_WO)
    plant = h.plant
    n = plant.num_velocities(h.hand)
    hand_state = plant.get_state_output_port(h.hand)

    supervisor = builder.AddNamedSystem("phase_supervisor", PhaseSupervisor([0.0, t_grasp], dt))
    traj = quintic_rise(np.zeros(8), plan.q_pregrasp, g.approach_time, t_end + 1.0)
    approach = builder.AddNamedSystem("approach_reference", TrajectorySource(traj, 1))
    approach_acc = builder.AddNamedSystem("approach_reference_acceleration",
                                          TrajectorySource(traj.derivative(2)))

    sensor = builder.AddNamedSystem("contact_force_sensor",
                                    ContactForceSensor(plant, h.scene_graph, h.object_body))
    builder.Connect(plant.get_contact_results_output_port(),
                    sensor.get_input_port_contact_results())
    builder.Connect(plant.get_body_poses_output_port(), sensor.get_input_port_body_poses())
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

    switches = {}
    for name, size, sources in (
            ("desired_state", 16, (approach.get_output_port(),
                                   tip_ref.GetOutputPort("desired_state"))),
            ("desired_acceleration", 8, (approach_acc.get_output_port(),
                                         tip_ref.GetOutputPort("desired_acceleration")))):
        sw = builder.AddNamedSystem(f"{name}_switch", PortSwitch(size))
        for k, (phase, src) in enumerate(zip(("approach", "grasp"), sources)):
            port = sw.DeclareInputPort(phase)
            assert port.get_index() == k + 1     # PhaseSupervisor's selector layout
            builder.Connect(src, port)
        builder.Connect(supervisor.get_output_port_selector(), sw.get_port_selector_input_port())
        switches[name] = sw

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
    ff = builder.AddNamedSystem("expected_contact_torque",
                                ExpectedContactTorque(plan.n_W, c_est))
    builder.Connect(hand_state, ff.GetInputPort("estimated_state"))
    builder.Connect(filt.GetOutputPort("regulated_position"),
                    ff.GetInputPort("regulated_position"))

    d = cfg.disturbance
    sine = builder.AddNamedSystem("disturbance", Sine(
        np.full(n, d.amplitude), np.full(n, 2 * np.pi * d.frequency), np.zeros(n)))
    adder = builder.AddNamedSystem("actuation_sum", Adder(3, n))
    builder.Connect(ctrl.get_output_port_generalized_force(), adder.get_input_port(0))
    builder.Connect(ff.get_output_port(), adder.get_input_port(1))
    builder.Connect(sine.get_output_port(0), adder.get_input_port(2))
    builder.Connect(adder.get_output_port(), plant.get_actuation_input_port(h.hand))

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
    }
    _visualize(builder, h, meshcat)
    return GraspDiagram(builder.Build(), h, controller_plant, plan, loggers, t_grasp,
                        k_true, k_est)
