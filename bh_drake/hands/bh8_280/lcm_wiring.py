"""The BH8-280 over LCM: its driver's side (a station behind bh8_command and
bh8_status) and its controller's side (the interface with the station's
ports), in Add* steps. bh_drake.hardware asks the hand for these
(``Bh8Hand.lcm``) and owns the processes, the URL and the timing."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from pydrake.systems.primitives import ConstantVectorSource

from ...config import Config
from ...hand_interface.base import HandLcm, Subscription
from .command_receiver import Bh8CommandReceiver, malformed
from .command_sender import Bh8CommandSender
from .geometry import BH8_280
from .lcmtypes import bh8_command, bh8_status
from .status_receiver import OUTPUTS, Bh8StatusReceiver
from .status_sender import Bh8StatusSender
from .tally_doc import tally_blocks

# The driver's ports that the status carries, besides the station's own.
DRIVER_LOGS = ("motor_torque", "motor_mode", "bookkeeping")


class Bh8Lcm(HandLcm):
    """The BH8-280's messages (``command_type``, ``status_type``), its
    channels and their wiring."""

    command_type = bh8_command
    status_type = bh8_status
    channels = ("BH8_COMMAND", "BH8_STATUS")
    preset, retuned_preset = "bh8_280", "bh8_280_lcm"
    max_torque = BH8_280.effort_limit        # N m per motor, proximal-joint-equivalent
    malformed = staticmethod(malformed)

    def doc_blocks(self, root: Path) -> dict:
        return tally_blocks(root)

    def echo(self, status) -> int | None:
        return status.last_command_utime if status.command_count > 0 else None

    def AddDriver(self, builder, cfg: Config, station, lcm) -> dict:
        """bh8_command (subscribed) -> Bh8CommandReceiver -> the station's
        actuation; the station's ports -> Bh8StatusSender -> bh8_status,
        published every 1 / lcm.status_rate s. Returns the receiver's output
        ports by name (DRIVER_LOGS)."""
        c = cfg.lcm
        rx = self.AddCommandReceiver(builder, cfg, station, lcm, Bh8CommandReceiver(
            self.max_torque, c.position_kp, c.position_kd, c.watchdog_timeout,
            cfg.plant.time_step))
        tx = self.AddStatusPublisher(builder, cfg, lcm, Bh8StatusSender())
        for name in ("hand_state", "clutch_engaged", "breakaway_angles"):
            builder.Connect(station.port(name), tx.GetInputPort(name))
        if station.has_port("normal_forces"):
            builder.Connect(station.port("normal_forces"), tx.GetInputPort("normal_forces"))
        else:                     # no object in the world: nothing to touch
            zero = builder.AddNamedSystem("no_contact", ConstantVectorSource(np.zeros(3)))
            builder.Connect(zero.get_output_port(), tx.GetInputPort("normal_forces"))
        for name in DRIVER_LOGS:
            builder.Connect(rx.GetOutputPort(name), tx.GetInputPort(name))
        return {name: rx.GetOutputPort(name) for name in DRIVER_LOGS}

    def AddInterface(self, builder, cfg: Config, lcm):
        """The hand as its controllers see it over LCM: a Diagram
        ``hand_interface`` with the input ``actuation`` (4 motor torques,
        published as bh8_command every 1 / lcm.control_rate s) and the
        station's outputs that a real hand measures (Bh8StatusReceiver's:
        no object_state, no contact points); added to ``builder``, returned.
        Its subscriber waits up to lcm.status_wait s for the driver's first
        status at initialization."""
        status = Subscription("status", self.status_channel(cfg), self.status_type,
                              Bh8StatusReceiver(), tuple(name for name, _, _ in OUTPUTS))
        return self.AddInterfaceOf(builder, cfg, lcm, [status],
                                   Bh8CommandSender(self.max_torque))
