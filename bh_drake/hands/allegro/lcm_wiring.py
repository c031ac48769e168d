"""The Allegro hand over LCM with Drake's own messages (lcmt_allegro_command,
lcmt_allegro_status, on Drake's channel names), in torque mode: its driver's
side (a station behind them) and its controller's side (the interface with
the station's port names), in Add* steps. bh_drake.hardware asks the hand
for these (``AllegroHand.lcm``)."""
from __future__ import annotations

from drake import lcmt_allegro_command, lcmt_allegro_status

from ...config import Config
from ..base import HandLcm
from .command_receiver import AllegroCommandReceiver, malformed
from .command_sender import AllegroCommandSender
from .geometry import EFFORT_LIMIT
from .status_receiver import OUTPUTS, AllegroStatusReceiver
from .status_sender import AllegroStatusSender

# The driver's ports its log keeps (HandLcm.AddDriver's contract).
DRIVER_LOGS = ("motor_torque", "motor_mode", "bookkeeping")


class AllegroLcm(HandLcm):
    """Drake's Allegro messages and their wiring; the channels Drake's
    Allegro examples use."""

    command_type = lcmt_allegro_command
    status_type = lcmt_allegro_status
    channels = ("ALLEGRO_COMMAND", "ALLEGRO_STATUS")
    preset = "allegro_lcm"
    experiments = ("joints",)
    why_not = "Drake's lcmt_allegro_status carries no fingertip forces for the grip to read"
    max_torque = EFFORT_LIMIT
    malformed = staticmethod(malformed)

    def AddDriver(self, builder, cfg: Config, station, lcm) -> dict:
        """lcmt_allegro_command (subscribed) -> AllegroCommandReceiver -> the
        station's actuation; the station's state and the receiver's torques ->
        AllegroStatusSender -> lcmt_allegro_status every 1 / lcm.status_rate s."""
        c = cfg.lcm
        rx = self.AddCommandReceiver(builder, cfg, station, lcm, AllegroCommandReceiver(
            self.max_torque, c.position_kp, c.position_kd, c.watchdog_timeout,
            cfg.plant.time_step))
        tx = self.AddStatusPublisher(builder, cfg, lcm, AllegroStatusSender())
        builder.Connect(station.port("hand_state"), tx.GetInputPort("hand_state"))
        for name in ("motor_torque", "position_commanded"):
            builder.Connect(rx.GetOutputPort(name), tx.GetInputPort(name))
        return {name: rx.GetOutputPort(name) for name in DRIVER_LOGS}

    def AddInterface(self, builder, cfg: Config, lcm):
        """The Diagram ``hand_interface``: input ``actuation`` (16 joint
        torques, published every 1 / lcm.control_rate s), outputs what the
        status carries (AllegroStatusReceiver's); its subscriber waits up to
        lcm.status_wait s for the driver's first status."""
        return self.AddInterfaceOf(builder, cfg, lcm, AllegroStatusReceiver(),
                                   [name for name, _, _ in OUTPUTS],
                                   AllegroCommandSender(self.max_torque))
