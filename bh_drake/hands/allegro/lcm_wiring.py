"""The Allegro hand over LCM with Drake's own messages (lcmt_allegro_command,
lcmt_allegro_status, on Drake's channel names), in torque mode: its driver's
side (a station behind them) and its controller's side (the interface with
the station's port names), in Add* steps. bh_drake.hardware asks the hand
for these (``AllegroHand.lcm``). Drake's status has no fingertip forces: in
a world with an object the driver publishes them beside it, as Drake's
lcmt_scope on ALLEGRO_TIP_FORCES (``lcm.sensor_channel``), for the grasp."""
from __future__ import annotations

from drake import lcmt_allegro_command, lcmt_allegro_status, lcmt_scope
from pydrake.systems.lcm import LcmPublisherSystem

from ...config import Config
from ...hand_interface.base import HandLcm, Subscription
from .command_receiver import AllegroCommandReceiver, malformed
from .command_sender import AllegroCommandSender
from .geometry import EFFORT_LIMIT, FINGERS
from .status_receiver import OUTPUTS, AllegroStatusReceiver
from .status_sender import AllegroStatusSender
from .tip_force_receiver import TipForceReceiver
from .tip_force_sender import TipForceSender

# The driver's ports its log keeps (HandLcm.AddDriver's contract).
DRIVER_LOGS = ("motor_torque", "motor_mode", "bookkeeping")


class AllegroLcm(HandLcm):
    """Drake's Allegro messages and their wiring; the channels Drake's
    Allegro examples use."""

    command_type = lcmt_allegro_command
    status_type = lcmt_allegro_status
    channels = ("ALLEGRO_COMMAND", "ALLEGRO_STATUS")
    sensor_default = "ALLEGRO_TIP_FORCES"
    preset = "allegro_lcm"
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
        if station.has_port("normal_forces"):
            self.AddTipForcePublisher(builder, cfg, station, lcm)
        return {name: rx.GetOutputPort(name) for name in DRIVER_LOGS}

    def AddTipForcePublisher(self, builder, cfg: Config, station, lcm):
        """The station's fingertip normal forces -> TipForceSender -> lcmt_scope
        on the sensor channel, at the status's rate."""
        tx = builder.AddNamedSystem("tip_force_sender", TipForceSender(len(FINGERS)))
        pub = builder.AddNamedSystem("tip_force_publisher", LcmPublisherSystem.Make(
            self.sensor_channel(cfg), lcmt_scope, lcm,
            publish_period=1.0 / cfg.lcm.status_rate))
        builder.Connect(station.port("normal_forces"), tx.get_input_port())
        builder.Connect(tx.get_output_port(), pub.get_input_port())
        return tx

    def AddInterface(self, builder, cfg: Config, lcm):
        """The Diagram ``hand_interface``: input ``actuation`` (16 joint
        torques, published every 1 / lcm.control_rate s), outputs what the
        status carries (AllegroStatusReceiver's) and the fingertips'
        ``normal_forces`` (TipForceReceiver's: zeros before any message); its
        subscriber waits up to lcm.status_wait s for the driver's first status."""
        status = Subscription("status", self.status_channel(cfg), self.status_type,
                              AllegroStatusReceiver(), tuple(name for name, _, _ in OUTPUTS))
        forces = Subscription("tip_force", self.sensor_channel(cfg), lcmt_scope,
                              TipForceReceiver(len(FINGERS)), ("normal_forces",))
        return self.AddInterfaceOf(builder, cfg, lcm, [status, forces],
                                   AllegroCommandSender(self.max_torque))
