"""The BH8-280's grasp diagram: the paper's grip chain through its 4 motors.

    station.normal_forces -> X_d law (afim | imc) -> ImpedanceFilter
        -> CoupledFingertipReference (X_r along each push -> flexion motor angle)
        -> [switch: approach | grasp] -> motor-space joint HOSM (+ (J T)^T f)
        -> Bh8Transmission -> station.hand_torque

Two phases: approach (HOSM on a quintic in motor angles to the pre-grasp pose),
then grasp (the grip chain) through the pedestal's withdrawal to the end. There
is no object-space phase: the 4 motors leave the planned grasps a 1-D
manipulable subspace (bh8_grasp.manipulable), so the grip chain alone holds
the object once its support is gone.
"""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder

from . import bh8, registry
from .config import Config
from .diagrams import (GRASP_LOGS, AddBh8Transmission, AddInternalForceProjection,
                       AddJointReference, AddJointServo, AddPedestalWithdrawal, AddPhaseSwitch,
                       GraspDiagram, add_loggers)
from .grasp_setup import GraspSetup
from .plant import make_controller_plant
from .station import AddHandStation, ObjectPlacement
from .trajectories import quintic_rise


def build_bh8_grasp_diagram(cfg: Config, setup: GraspSetup, grasp: str = "afim",
                            meshcat=None, log=GRASP_LOGS) -> GraspDiagram:
    """Approach -> grasp on the pedestal -> held without it, on the BH8-280."""
    from .systems.phase_supervisor import PhaseSupervisor
    builder = DiagramBuilder()
    plan = setup.plan
    station = AddHandStation(builder, cfg, ObjectPlacement(
        setup.object_size, plan.p_WO, setup.pedestal_height), meshcat)
    motor_in, tx, hook = AddBh8Transmission(builder, cfg, station)
    supervisor = builder.AddNamedSystem("phase_supervisor", PhaseSupervisor(
        [0.0, setup.t_grasp], cfg.plant.time_step))
    controller_plant = make_controller_plant(cfg)
    chain = _add_grip_chain(builder, cfg, setup, grasp, station, tx, controller_plant)
    traj = quintic_rise(np.zeros(4), bh8.motor_positions(plan.q_pregrasp),
                        cfg.grasp.approach_time, setup.t_end(False) + 1.0)
    approach, approach_acc = AddJointReference(builder, "approach_reference", traj)
    clutch = tx.get_output_port_clutch_engaged()
    servo = AddJointServo(
        builder, cfg, "hosm", controller_plant, station.port("hand_state"),
        AddPhaseSwitch(builder, supervisor, "desired_state", 8,
                       (approach, chain["desired_state"])),
        AddPhaseSwitch(builder, supervisor, "desired_acceleration", 4,
                       (approach_acc, chain["desired_acceleration"])), clutch)
    torque = servo
    if cfg.grasp.contact_feedforward:
        total = builder.AddNamedSystem("grip_torque", Adder(2, 4))
        builder.Connect(servo, total.get_input_port(0))
        builder.Connect(chain["feedforward"].GetOutputPort("generalized_force"),
                        total.get_input_port(1))
        torque = total.get_output_port()
    builder.Connect(torque, motor_in)
    AddPedestalWithdrawal(builder, cfg, setup, station, False, chain["feedforward"])
    ports = {"desired_position": chain["desired_position"],
             "regulated_position": chain["regulated_position"],
             "pedestal_state": station.port("pedestal_state"),
             "state": station.port("hand_state"), "torque": station.port("actuator_torque"),
             "phase": supervisor.get_output_port_phase(),
             "clutch_engaged": clutch, "motor_torque": torque,
             **{name: station.port(name) for name in
                ("object_state", "normal_forces", "contact_forces", "contact_normals")}}
    loggers = add_loggers(builder, ports, tuple(log) + ("clutch_engaged", "motor_torque"),
                          cfg.plant.time_step)
    return GraspDiagram(builder.Build(), station, controller_plant, setup, loggers, None,
                        [hook])


def _add_grip_chain(builder, cfg: Config, setup: GraspSetup, law: str, station, tx,
                    controller_plant) -> dict:
    """X_d law -> ImpedanceFilter -> CoupledFingertipReference, and the (J T)^T f
    feed-forward (systems/expected_contact_torque.py with the plant's Jacobians)."""
    from .bh8_grasp import kinematics
    from .systems.coupled_fingertip_reference import CoupledFingertipReference
    from .systems.expected_contact_torque import ExpectedContactTorque
    from .systems.impedance_filter import ImpedanceFilter
    g, imp, plan = cfg.grasp, cfg.impedance, setup.plan
    fn = AddInternalForceProjection(builder, setup, station.port("normal_forces"))
    xd_law = builder.AddNamedSystem(f"grasp_{law}", registry.make(
        "grasp", law, controller_plant, cfg))
    if xd_law.HasInputPort("normal_forces"):
        builder.Connect(fn, xd_law.GetInputPort("normal_forces"))
    ratio = plan.force_ratio
    filt = builder.AddNamedSystem("impedance_filter", ImpedanceFilter(
        imp.mass * ratio, imp.damping * ratio, imp.stiffness * ratio, setup.force_targets,
        cfg.plant.time_step, -g.pregrasp_gap, setup.t_grasp))
    builder.Connect(xd_law.GetOutputPort("desired_position"),
                    filt.get_input_port_desired_position())
    builder.Connect(fn, filt.get_input_port_normal_forces())
    tip = builder.AddNamedSystem("fingertip_reference", CoupledFingertipReference(
        kinematics(), plan.q_touch, plan.p_WT_touch, plan.n_W,
        (-2 * g.pregrasp_gap, setup.press_depth)))
    for name in ("regulated_position", "regulated_rate", "regulated_acceleration"):
        builder.Connect(filt.GetOutputPort(name), tip.GetInputPort(name))
    builder.Connect(tx.get_output_port_clutch_engaged(), tip.GetInputPort("clutch_engaged"))
    builder.Connect(tx.GetOutputPort("breakaway_angles"), tip.GetInputPort("breakaway_angles"))
    ff = builder.AddNamedSystem("expected_contact_torque", ExpectedContactTorque(
        setup.force_basis, setup.force_coefficient_estimate, 3.0 * setup.force_targets,
        load=setup.carried_load, tip_jacobians=kinematics().tip_jacobians,
        motor_map_of=bh8.motor_map))
    builder.Connect(station.port("hand_state"), ff.GetInputPort("estimated_state"))
    builder.Connect(filt.GetOutputPort("regulated_position"),
                    ff.GetInputPort("regulated_position"))
    builder.Connect(tx.get_output_port_clutch_engaged(), ff.GetInputPort("clutch_engaged"))
    return {"desired_position": xd_law.GetOutputPort("desired_position"),
            "regulated_position": filt.GetOutputPort("regulated_position"),
            "desired_state": tip.GetOutputPort("desired_state"),
            "desired_acceleration": tip.GetOutputPort("desired_acceleration"),
            "feedforward": ff}
