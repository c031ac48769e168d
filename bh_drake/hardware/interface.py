"""The hand over LCM as its controllers see it: an object with the station's
port names (bh_drake.station.HandStation's), so the experiments' wiring
(bh_drake.diagrams) connects to it unchanged. Modelled on the idea of a
hardware station interface: the same ports, LCM behind them."""
from __future__ import annotations

from dataclasses import dataclass

from pydrake.systems.lcm import LcmInterfaceSystem

from ..config import Config, ConfigError
from ..hand_interface.table import hand_names
from ..scenario import Scenario
from ..hand_interface.base import Hand


@dataclass
class HandInterface:
    """The ``hand_interface`` Diagram (its ``actuation`` input and what the
    hand's status carries), duck-typed as a HandStation: no plant, no
    after_step, no pedestal (the support is the driver's world)."""
    system: object
    model: Hand
    plant: object = None
    after_step: object = None

    def port(self, name: str):
        return self.system.GetOutputPort(name)

    log_port = port

    def has_port(self, name: str) -> bool:
        return self.system.HasOutputPort(name)

    def torque_input(self):
        return self.system.GetInputPort("actuation")

    def has_pedestal(self) -> bool:
        return False

    def measured(self) -> tuple:
        return tuple(n for n in self.model.measured_outputs if self.has_port(n))

    def step_monitor(self):
        """None: the plant is the driver's, and so is its monitor."""
        return None


def hand_lcm(scenario: Scenario | Config):
    """The hand's LCM wiring (Hand.lcm); ConfigError (hand.model) if it has none."""
    sc = Scenario.of(scenario)
    wiring = sc.hand.lcm()
    if wiring is None:
        raise ConfigError("hand.model", sc.cfg.hand.model,
                          "a hand with a driver over LCM: "
                          + ", ".join(hand_names(lambda h: h.lcm() is not None)))
    return wiring


def interface_adder(lcm):
    """An ``add_station`` for bh_drake.diagrams' builders: the LcmInterfaceSystem
    on ``lcm`` (a DrakeLcm) and the hand's interface, as a HandInterface."""
    def add(builder, scenario: Scenario | Config, placement=None,
            meshcat=None) -> HandInterface:
        sc = Scenario.of(scenario)
        builder.AddNamedSystem("lcm", LcmInterfaceSystem(lcm))
        system = hand_lcm(sc).AddInterface(builder, sc.cfg, lcm)
        return HandInterface(system, sc.hand)
    return add
