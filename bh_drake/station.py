"""The hand station: what the controllers act on and read, as one Drake Diagram.

Modelled on the hardware stations of Drake's and MIT manipulation's examples:
the plant (hand, object, pedestal), the actuator limits, the disturbance and
the contact-force sensor live inside, and the outside world sees named ports.

    actuation (the hand's actuator space, N m) --> the hand's driver
        --> joint torques (nq) --> [saturation at the SDF's effort limits] --> plant
    disturbance sine (nq, N m) --> the plant's applied generalized force (hand joints)
    [pedestal_desired_state (2: z m, z' m/s) --> the pedestal's PD drive]
    outputs: hand_state [q; v] (2 nq), actuator_torque (nq, N m, what the joint
             actuators apply), the driver's own outputs (bh_drake.hands.base.Driver),
             contact_results (abstract) and, with an object: object_state
             (13, [q_wxyz, p_WO, w_WO, v_WO]), contact_forces, contact_points,
             contact_normals, contact_moments (9 each, W frame), normal_forces
             (3, N), external_wrench (6, the pedestal's on the object) and, with
             a pedestal, pedestal_state (2: z m, z' m/s)

The disturbance is an external torque on the joints, so the actuators do not
limit it; the controllers' torque is limited before it reaches the plant.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol, runtime_checkable

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import MatrixGain, Saturation, Sine

from .config import Config
from .hand_interface.base import Hand
from .plant import add_plant
from .scenario import Scenario
from .split import AddSplit
from .systems.contact_force_sensor import ContactForceSensor
from .visualization import add_visualizers



@dataclass(frozen=True)
class ObjectPlacement:
    """Where the object starts: its dimensions (m), centre p_WO (m, W) and the
    pedestal under it (height in m above the palm top, or None: no pedestal)."""
    size: tuple
    p_WO: np.ndarray
    pedestal_height: float | None


@runtime_checkable
class Station(Protocol):
    """What the experiments' wiring (bh_drake.diagrams) and the simulator
    (bh_drake.simulation) ask of a station, by port name. Three kinds have it:
    the simulated HandStation (AddHandStation), the SampledStation behind a
    sampled, delayed loop (bh_drake.sampled_station) and a hand's interface
    over LCM (bh_drake.hardware.interface.HandInterface)."""
    system: object                # the Diagram, as added to the outer builder
    model: Hand                   # the hand (bh_drake.hands)
    plant: object                 # the simulated plant, or None (a hand over LCM)

    def port(self, name: str):
        """The output port ``name``, as the controllers read it."""

    def log_port(self, name: str):
        """The output port ``name``, as the experiments log it."""

    def has_port(self, name: str) -> bool: ...

    def torque_input(self):
        """The actuation input, in the hand's actuator space."""

    def has_pedestal(self) -> bool: ...

    def measured(self) -> tuple:
        """The driver's outputs the controllers read (Hand.measured_outputs)."""

    def step_monitor(self) -> Callable | None:
        """What the simulator must do after every step, outside the diagram:
        a callable(root_context) returning '' or why the run must stop (None:
        nothing, this process simulates no plant)."""


@dataclass
class HandStation:
    system: object                # the station Diagram, as added to the outer builder
    plant: object
    scene_graph: object
    hand: object                  # the hand's model instance
    model: Hand = None            # the hand (bh_drake.hands)
    after_step: object = None     # the driver's after_step(root_context), or None
    object_body: object = None

    def port(self, name: str):
        """The output port ``name``, as the controllers read it."""
        return self.system.GetOutputPort(name)

    def log_port(self, name: str):
        """The output port ``name``, as the experiments log it (the same here; a
        sampled station's controllers read a held copy, bh_drake.hardware)."""
        return self.system.GetOutputPort(name)

    def has_port(self, name: str) -> bool:
        return self.system.HasOutputPort(name)

    def torque_input(self):
        """The actuation input, in the hand's actuator space."""
        return self.system.GetInputPort("actuation")

    def has_pedestal(self) -> bool:
        return self.system.HasInputPort("pedestal_desired_state")

    def measured(self) -> tuple:
        """The driver's outputs the controllers read (Hand.measured_outputs)."""
        return self.model.measured_outputs

    def step_monitor(self) -> Callable:
        """After every step (and at initialization): the driver's
        ``after_step(root_context)``, which may change the plant's locks and
        constraints for the next step (bh_drake.hands.base.Driver); then the
        plant's state must be finite. Returns '' or why the run must stop."""
        plant, after_step = self.plant, self.after_step

        def step(root_context) -> str:
            if after_step is not None:
                after_step(root_context)
            x = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(root_context))
            if not np.isfinite(x).all():     # the method: np.all costs ~10x more a step
                return f"non-finite plant state at t={root_context.get_time():.4f} s"
            return ""
        return step


def AddHandStation(builder, scenario: Scenario | Config, placement: ObjectPlacement | None = None,
                   meshcat=None, fixture=None) -> HandStation:
    """Builds the station Diagram and adds it to ``builder`` as ``hand_station``.
    With a Meshcat the visualizers are inside it; without, nothing visual is built.
    ``fixture`` = (size, X_WF): cfg.object welded to the world there (no sensor)."""
    sc = Scenario.of(scenario)
    cfg, model = sc.cfg, sc.hand
    b = DiagramBuilder()
    pose = None if placement is None else (placement.size, placement.p_WO,
                                           placement.pedestal_height)
    plant, scene_graph, hand, body = add_plant(b, sc, pose, fixture)
    plant.set_name("plant")
    driver = _add_actuation(b, cfg, model, plant, hand)
    b.ExportOutput(plant.get_state_output_port(hand), "hand_state")
    b.ExportOutput(plant.get_contact_results_output_port(), "contact_results")
    if body is not None:
        _add_sensor(b, cfg, model, plant, body, placement.size)
    if plant.HasModelInstanceNamed("pedestal"):
        pedestal = plant.GetModelInstanceByName("pedestal")
        b.ExportInput(plant.get_desired_state_input_port(pedestal), "pedestal_desired_state")
        b.ExportOutput(plant.get_state_output_port(pedestal), "pedestal_state")
    if meshcat is not None:
        add_visualizers(b, plant, scene_graph, meshcat)
    station = b.Build()
    station.set_name("hand_station")
    builder.AddSystem(station)
    return HandStation(station, plant, scene_graph, hand, model, driver.after_step,
                       body)


def effort_limits(plant, hand) -> np.ndarray:
    """Each hand actuator's effort limit (N m), in actuator (= joint) order."""
    return np.array([plant.get_joint_actuator(a).effort_limit()
                     for a in plant.GetJointActuatorIndices(hand)])


def _add_actuation(b, cfg: Config, model: Hand, plant, hand):
    """actuation -> the hand's driver -> Saturation (the SDF's effort limits) ->
    the plant's actuation (B = I: one actuator per joint, in joint order),
    exported as actuator_torque; the disturbance sine (disturbance.amplitude N m
    at .frequency Hz on every hand joint) into the plant's applied generalized
    force. Returns the driver."""
    n = plant.num_velocities(hand)
    limit = effort_limits(plant, hand)
    sat = b.AddNamedSystem("effort_limit", Saturation(-limit, limit))
    b.Connect(sat.get_output_port(), plant.get_actuation_input_port(hand))
    driver = model.AddDriver(b, cfg, plant, hand, sat.get_input_port())
    b.ExportInput(driver.actuation, "actuation")
    b.ExportOutput(sat.get_output_port(), "actuator_torque")
    for name, port in driver.outputs.items():
        b.ExportOutput(port, name)
    d = cfg.disturbance
    sine = b.AddNamedSystem("disturbance", Sine(
        np.full(n, d.amplitude), np.full(n, 2 * np.pi * d.frequency), np.zeros(n)))
    select = np.zeros((plant.num_velocities(), n))
    joints = [plant.get_joint(j) for j in plant.GetJointIndices(hand)]
    for i, joint in enumerate(j for j in joints if j.num_velocities() == 1):
        select[joint.velocity_start(), i] = 1.0
    to_joints = b.AddNamedSystem("disturbance_on_joints", MatrixGain(select))
    b.Connect(sine.get_output_port(0), to_joints.get_input_port())
    b.Connect(to_joints.get_output_port(), plant.get_applied_generalized_force_input_port())
    return driver


def _add_sensor(b, cfg: Config, model: Hand, plant, body, size) -> None:
    object_state = plant.get_state_output_port(plant.GetModelInstanceByName("object"))
    sensor = b.AddNamedSystem("contact_force_sensor", ContactForceSensor(
        plant, body, cfg.object.shape, size, list(model.finger_bodies().values())))
    b.Connect(plant.get_contact_results_output_port(), sensor.get_input_port_contact_results())
    b.Connect(object_state, sensor.get_input_port_object_state())
    b.ExportOutput(object_state, "object_state")
    # The named parts of the summary split in C++ (the sensor's own slicing
    # ports are Python calls, one a port a step).
    parts = AddSplit(b, "contact_summary_split", sensor.GetOutputPort("contact_summary"),
                     sensor.parts)
    for name, port in parts.items():
        b.ExportOutput(port, name)
