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
                                 replay: tuple | None = None) -> JointDiagram:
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
    return JointDiagram(builder.Build(), h, controller_plant, loggers, q_target)
