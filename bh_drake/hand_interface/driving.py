"""A hand's driver, the interface's second job (bh_drake.hand_interface.base): what
it adds inside the station between the actuation and the plant's joint
torques, its config type, the outputs the controllers read, and its driver
over LCM."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from pydrake.systems.primitives import MatrixGain

from ..config import Config, DirectDriver
from .lcm_interface import HandLcm

@dataclass
class Driver:
    """What a hand's driver adds inside the station: the input port the
    station exports as ``actuation`` (the hand's actuator space), its own
    state outputs the station exports by name (e.g. a transmission's state;
    Hand.measured_outputs names those the controllers read), and
    ``after_step(root_context)``, called after every simulator step, for a
    change of state Drake cannot make from inside the diagram (None if the
    driver needs none)."""
    actuation: object
    outputs: dict = field(default_factory=dict)
    after_step: Callable | None = None


class HandDriving:
    """A hand's driver: ``driver_config_type`` the hand.driver type it reads,
    ``measured_outputs`` its outputs the controllers read; by default the
    actuation is the joint torque (no state) and no driver over LCM."""

    # The hand.driver type whose parameters this hand's driver reads (a hand's
    # module registers its own, config.register_driver_config).
    driver_config_type = DirectDriver
    # The driver's outputs the controllers read (held at a sampled loop's
    # instants like the hand's state) and the grasp logs keep, by port name.
    measured_outputs: tuple = ()

    def AddDriver(self, builder, cfg: Config, plant, hand, joint_torque) -> Driver:
        """The driver inside the station (``builder``): actuation -> the joint
        torques into the input port ``joint_torque`` (nq, N m, before the
        effort limits). Here the actuation is the joint torque; no state."""
        return Driver(joint_torque)

    def AddJointStateOfActuators(self, builder, actuator_state):
        """[q; v] (2 nq) of an actuator-space state port [w; w'] (the same port
        when the actuators are the joints)."""
        m = self.actuator_map()
        if m is None:
            return actuator_state
        gain = builder.AddNamedSystem("joint_state_of_actuators", MatrixGain(
            np.kron(np.eye(2), m.map_of(None))))
        builder.Connect(actuator_state, gain.get_input_port())
        return gain.get_output_port()

    def lcm(self) -> HandLcm | None:
        """The hand's LCM messages and their wiring (bh_drake.hardware: its
        driver's command and status), or None: this hand has no driver over LCM."""
        return None
