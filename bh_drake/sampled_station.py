"""The station behind a sampled, delayed control loop, in one process and
deterministic: what the hardware imposes (a control period, a latency),
without the network.

    station --[ZeroOrderHold, period T]--> the controllers (their discrete
    updates every T s) --actuation--> [DiscreteTimeDelay, d s] --> station

The controllers read the measurements held at the loop's instants; their
command reaches the station d s later (a delay line updated every plant step,
so d is a whole number of plant steps). The experiments log the station's own
ports (``log_port``), not the held copies.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from pydrake.systems.primitives import DiscreteTimeDelay, ZeroOrderHold

from .config import Config
from .scenario import Scenario, loop_period
from .station import AddHandStation, HandStation

# The station's ports that controllers read (held at the loop's instants), with
# those its hand's driver names (HandStation.measured()).
MEASURED = ("hand_state", "normal_forces")


@dataclass
class SampledStation:
    """A HandStation as a loop of period ``period`` s and ``delay`` s sees it:
    ``port`` the held measurement, ``log_port`` the station's own, and
    ``torque_input`` the delay line's input."""
    station: HandStation
    held: dict
    actuation: object
    period: float
    delay: float
    plant: object = field(init=False)
    model: object = field(init=False)
    hand: object = field(init=False)
    after_step: object = field(init=False)
    system: object = field(init=False)

    def __post_init__(self):
        s = self.station
        self.plant, self.model, self.hand, self.after_step, self.system = \
            s.plant, s.model, s.hand, s.after_step, s.system

    def port(self, name: str):
        return self.held[name] if name in self.held else self.station.port(name)

    def log_port(self, name: str):
        return self.station.port(name)

    def has_port(self, name: str) -> bool:
        return self.station.has_port(name)

    def torque_input(self):
        return self.actuation

    def has_pedestal(self) -> bool:
        return self.station.has_pedestal()

    def measured(self) -> tuple:
        return self.station.measured()

    def step_monitor(self):
        return self.station.step_monitor()


def AddSampledStation(builder, scenario: Scenario | Config, placement, meshcat,
                      period: float, delay: float) -> SampledStation:
    """AddHandStation (``cfg``: the plant's own step), a ZeroOrderHold of
    ``period`` s on each MEASURED port, and a DiscreteTimeDelay of ``delay``
    s (rounded to plant steps; none at 0) before the actuation."""
    sc = Scenario.of(scenario)
    cfg = sc.cfg
    station = AddHandStation(builder, sc, placement, meshcat)
    held = {}
    for name in MEASURED + station.measured():
        if station.has_port(name):
            port = station.port(name)
            zoh = builder.AddNamedSystem(f"held_{name}", ZeroOrderHold(period, port.size()))
            builder.Connect(port, zoh.get_input_port())
            held[name] = zoh.get_output_port()
    actuation = station.torque_input()
    steps = int(round(delay / cfg.plant.time_step))
    if steps > 0:
        line = builder.AddNamedSystem("command_delay", DiscreteTimeDelay(
            cfg.plant.time_step, steps, actuation.size()))
        builder.Connect(line.get_output_port(), actuation)
        actuation = line.get_input_port()
    return SampledStation(station, held, actuation, period, steps * cfg.plant.time_step)


def sampled_adder(scenario: Scenario | Config, period: float, delay: float):
    """An ``add_station`` for bh_drake.diagrams' builders: AddSampledStation
    on ``scenario`` (the station's, whatever scenario the builder is given)."""
    sc = Scenario.of(scenario)

    def add(builder, _scenario, placement=None, meshcat=None):
        return AddSampledStation(builder, sc, placement, meshcat, period, delay)
    return add


def loop_adder(scenario: Scenario | Config):
    """The ``add_station`` of the scenario's loop (its controllers step at
    ``control_step``, the period), or None for the default loop, so that a run
    without a loop builds the diagram it always has."""
    sc = Scenario.of(scenario)
    return None if sc.period is None else sampled_adder(sc, sc.period, sc.delay)


def loop_label(cfg: Config) -> str:
    """' T=3.3 ms d=3 ms' for a run's progress label ('' for the default loop)."""
    period = loop_period(cfg)
    return "" if period is None else f" T={period * 1e3:g} ms d={cfg.loop.delay * 1e3:g} ms"

