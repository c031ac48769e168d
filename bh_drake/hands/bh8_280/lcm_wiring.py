"""The BH8-280 over LCM: its driver's side (a station behind bh8_command and
bh8_status) and its controller's side (the interface with the station's
ports), in Add* steps. bh_drake.hardware asks the hand for these
(``Bh8Hand.lcm``) and owns the processes, the URL and the timing."""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmPublisherSystem, LcmSubscriberSystem
from pydrake.systems.primitives import ConstantVectorSource

from ...config import Config
from .command_receiver import Bh8CommandReceiver, malformed
from .command_sender import Bh8CommandSender
from .geometry import BH8_280
from .lcmtypes import bh8_command, bh8_status
from .status_receiver import OUTPUTS, Bh8StatusReceiver
from .status_sender import Bh8StatusSender

# The driver's ports that the status carries, besides the station's own.
DRIVER_LOGS = ("motor_torque", "motor_mode", "bookkeeping")


class Bh8Lcm:
    """The BH8-280's messages (``command_type``, ``status_type``) and their wiring."""

    command_type = bh8_command
    status_type = bh8_status
    max_torque = BH8_280.effort_limit        # N m per motor, proximal-joint-equivalent
    malformed = staticmethod(malformed)

    def AddDriver(self, builder, cfg: Config, station, lcm) -> dict:
        """bh8_command (subscribed) -> Bh8CommandReceiver -> the station's
        actuation; the station's ports -> Bh8StatusSender -> bh8_status,
        published every 1 / lcm.status_rate s. Returns the receiver's output
        ports by name (DRIVER_LOGS)."""
        c = cfg.lcm
        sub = builder.AddNamedSystem("command_subscriber", LcmSubscriberSystem.Make(
            c.command_channel, bh8_command, lcm))
        rx = builder.AddNamedSystem("command_receiver", Bh8CommandReceiver(
            self.max_torque, c.position_kp, c.position_kd, c.watchdog_timeout,
            cfg.plant.time_step))
        builder.Connect(sub.get_output_port(), rx.GetInputPort("command"))
        builder.Connect(station.port("hand_state"), rx.GetInputPort("hand_state"))
        builder.Connect(rx.GetOutputPort("motor_torque"), station.torque_input())
        tx = builder.AddNamedSystem("status_sender", Bh8StatusSender())
        for name in ("hand_state", "clutch_engaged", "breakaway_angles"):
            builder.Connect(station.port(name), tx.GetInputPort(name))
        if station.has_port("normal_forces"):
            builder.Connect(station.port("normal_forces"), tx.GetInputPort("normal_forces"))
        else:                     # no object in the world: nothing to touch
            zero = builder.AddNamedSystem("no_contact", ConstantVectorSource(np.zeros(3)))
            builder.Connect(zero.get_output_port(), tx.GetInputPort("normal_forces"))
        for name in DRIVER_LOGS:
            builder.Connect(rx.GetOutputPort(name), tx.GetInputPort(name))
        pub = builder.AddNamedSystem("status_publisher", LcmPublisherSystem.Make(
            c.status_channel, bh8_status, lcm, publish_period=1.0 / c.status_rate))
        builder.Connect(tx.get_output_port(), pub.get_input_port())
        return {name: rx.GetOutputPort(name) for name in DRIVER_LOGS}

    def AddInterface(self, builder, cfg: Config, lcm):
        """The hand as its controllers see it over LCM: a Diagram
        ``hand_interface`` with the input ``actuation`` (4 motor torques,
        published as bh8_command every 1 / lcm.control_rate s) and the
        station's outputs that a real hand measures (Bh8StatusReceiver's:
        no object_state, no contact points); added to ``builder``, returned.
        Its subscriber waits up to lcm.status_wait s for the driver's first
        status at initialization."""
        c, b = cfg.lcm, DiagramBuilder()
        sub = b.AddNamedSystem("status_subscriber", LcmSubscriberSystem.Make(
            c.status_channel, bh8_status, lcm,
            wait_for_message_on_initialization_timeout=c.status_wait))
        rx = b.AddNamedSystem("status_receiver", Bh8StatusReceiver())
        b.Connect(sub.get_output_port(), rx.get_input_port())
        for name, _, _ in OUTPUTS:
            b.ExportOutput(rx.GetOutputPort(name), name)
        tx = b.AddNamedSystem("command_sender", Bh8CommandSender(self.max_torque))
        pub = b.AddNamedSystem("command_publisher", LcmPublisherSystem.Make(
            c.command_channel, bh8_command, lcm, publish_period=1.0 / c.control_rate))
        b.Connect(tx.get_output_port(), pub.get_input_port())
        b.ExportInput(tx.get_input_port(), "actuation")
        interface = b.Build()
        interface.set_name("hand_interface")
        return builder.AddSystem(interface)
