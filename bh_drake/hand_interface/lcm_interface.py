"""A hand's driver over LCM (Hand.lcm()): its messages, channels and the
wiring of both sides (bh_drake.hardware), and the stamp of its messages."""
from __future__ import annotations

import abc
from dataclasses import dataclass
from pathlib import Path

from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmPublisherSystem, LcmSubscriberSystem

from ..config import Config

def utime_of(t: float) -> int:
    """A hand's LCM message stamp (utime, us) for the context time ``t`` (s),
    as Drake's drivers stamp theirs: rounded, so the ticks k / rate of a loop
    map to distinct, increasing stamps."""
    return int(round(t * 1e6))


class HandLcm(abc.ABC):
    """A hand's driver over LCM (``Hand.lcm()``): its messages, its default
    channels and its two sides, each added in one step. bh_drake.hardware
    owns the processes, the URL and the pace, and asks only this.

    The driver's side (``AddDriver``) returns the ports its log keeps, by
    name; ``motor_torque`` (m, N m), ``motor_mode`` (m, 0 while an actuator
    is idle) and ``bookkeeping`` (5: [last applied command's utime (us),
    commands applied, malformed commands, watchdog trips, time of the first
    command (s, -1 before any)]) are what the driver's metrics read."""

    command_type: type
    status_type: type
    channels: tuple = ("", "")      # (command, status): lcm's when it names none
    # The channel of the fingertip forces, for a driver whose status has none
    # (published beside it; "": the status carries what the grip reads).
    sensor_default: str = ""
    # The experiments that run over it, and why the others do not.
    experiments: tuple = ("joints", "grasp")
    why_not: str = ""
    # The presets of driver-sim and loop-study (the first hand of the table with
    # an LCM driver is their default), and the one loop-study compares retuned.
    preset: str = ""
    retuned_preset: str | None = None

    def command_channel(self, cfg: Config) -> str:
        return cfg.lcm.command_channel or self.channels[0]

    def status_channel(self, cfg: Config) -> str:
        return cfg.lcm.status_channel or self.channels[1]

    def sensor_channel(self, cfg: Config) -> str:
        return cfg.lcm.sensor_channel or self.sensor_default

    def doc_blocks(self, root: Path) -> dict:
        """{block name: body} of docs/hardware.md's blocks that are this hand's
        own, from the measured JSON under ``root`` (the repository); {}: none."""
        return {}

    def echo(self, status) -> int | None:
        """The utime of the last command the driver applied, as ``status``
        echoes it, or None: none applied yet, or a status without an echo
        (then the loop's round trip is not measured)."""
        return None

    @abc.abstractmethod
    def AddDriver(self, builder, cfg: Config, station, lcm) -> dict:
        """The command subscriber -> the driver -> the station's actuation,
        the station's ports -> the status publisher; {name: output port}."""

    @abc.abstractmethod
    def AddInterface(self, builder, cfg: Config, lcm):
        """The Diagram ``hand_interface`` (input ``actuation``, the outputs
        the status carries by the station's port names), added to builder."""

    def AddCommandReceiver(self, builder, cfg: Config, station, lcm, receiver):
        """The command's subscriber -> ``receiver`` (inputs command and
        hand_state, output motor_torque) -> the station's actuation; returns it."""
        sub = builder.AddNamedSystem("command_subscriber", LcmSubscriberSystem.Make(
            self.command_channel(cfg), self.command_type, lcm))
        rx = builder.AddNamedSystem("command_receiver", receiver)
        builder.Connect(sub.get_output_port(), rx.GetInputPort("command"))
        builder.Connect(station.port("hand_state"), rx.GetInputPort("hand_state"))
        builder.Connect(rx.GetOutputPort("motor_torque"), station.torque_input())
        return rx

    def AddStatusPublisher(self, builder, cfg: Config, lcm, sender):
        """``sender`` (its output the status) -> the status published every
        1 / lcm.status_rate s; returns the sender."""
        tx = builder.AddNamedSystem("status_sender", sender)
        pub = builder.AddNamedSystem("status_publisher", LcmPublisherSystem.Make(
            self.status_channel(cfg), self.status_type, lcm,
            publish_period=1.0 / cfg.lcm.status_rate))
        builder.Connect(tx.get_output_port(), pub.get_input_port())
        return tx

    def AddInterfaceOf(self, builder, cfg: Config, lcm, subscriptions, sender):
        """The Diagram ``hand_interface``: each of ``subscriptions``
        (Subscription: the status first, waited for up to lcm.status_wait s at
        initialization) subscribed -> its receiver, whose outputs (names) it
        exports; input ``actuation`` -> ``sender`` -> the command published
        every 1 / lcm.control_rate s. Added to ``builder``, returned."""
        b = DiagramBuilder()
        for i, s in enumerate(subscriptions):
            sub = b.AddNamedSystem(f"{s.name}_subscriber", LcmSubscriberSystem.Make(
                s.channel, s.message_type, lcm,
                wait_for_message_on_initialization_timeout=cfg.lcm.status_wait if i == 0
                else 0.0))
            rx = b.AddNamedSystem(f"{s.name}_receiver", s.receiver)
            b.Connect(sub.get_output_port(), rx.get_input_port())
            for name in s.outputs:
                b.ExportOutput(rx.GetOutputPort(name), name)
        tx = b.AddNamedSystem("command_sender", sender)
        pub = b.AddNamedSystem("command_publisher", LcmPublisherSystem.Make(
            self.command_channel(cfg), self.command_type, lcm,
            publish_period=1.0 / cfg.lcm.control_rate))
        b.Connect(tx.get_output_port(), pub.get_input_port())
        b.ExportInput(tx.get_input_port(), "actuation")
        interface = b.Build()
        interface.set_name("hand_interface")
        return builder.AddSystem(interface)


@dataclass(frozen=True)
class Subscription:
    """One message the controller's side reads (HandLcm.AddInterfaceOf): its
    ``name`` (its systems' prefix), ``channel``, ``message_type``, the
    ``receiver`` that turns it into ports and the ``outputs`` it exports."""
    name: str
    channel: str
    message_type: type
    receiver: object
    outputs: tuple
