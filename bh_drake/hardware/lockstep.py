"""The hardware path in lockstep: driver-sim and the controller in one
process, on one in-memory DrakeLcm (``memq://``), advanced alternately one
control period at a time. No clock is read and nothing is paced, so a run is
deterministic and its figures are the loop's, whatever the host's speed
(Drake tests its LCM drivers the same way: a message carries its sender's
context time, and a diagram steps when it has one to read).

Each period [t, t + T] the driver advances first: it steps its plant and
publishes its status at t + T. Then the controller advances over the same
period; its subscriber takes the status the driver has just sent (its
LcmInterfaceSystem handles the queue at each step), its controllers update,
and its command goes out at t + T, stamped t + T; the driver applies it at
its next command sample. ``stop_at`` is a controller killed: from then on
only the driver advances, and its watchdog idles the motors.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from pydrake.lcm import DrakeLcm

from ..hand_interface.table import warm_up
from ..config import Config
from .driver_sim import driver_metrics, start_driver, write_driver_outputs
from .timing import round_trip_metrics

URL = "memq://"


def is_lockstep(url: str) -> bool:
    """A URL whose loop runs in lockstep (LCM's in-memory transport)."""
    return url.startswith(URL)


@dataclass
class LockstepPace:
    """The controller's side of a lockstep run: ``lcm`` its DrakeLcm, and
    ``run`` its simulator's advance alongside the driver's.

    world: build_driver's ("grasp" or "free"); stop_at: the controller's last
    instant (s; None: it runs to its end); driver_after: s the driver runs on
    past the controller's last instant (the watchdog's idle, the gears' hold);
    each_period: called (t, lcm) once each period after both have advanced
    to t, for a third party on the bus (a test injecting messages)."""
    cfg: Config
    world: str
    stop_at: float | None = None
    driver_after: float = 0.5
    each_period: Callable[[float, object], None] | None = None

    def __post_init__(self):
        self.lcm, self.period = DrakeLcm(URL), 1.0 / self.cfg.lcm.control_rate
        self.driver = start_driver(self.cfg, self.lcm, self.world, paced=False)
        self.receipts = []

    def listen(self, channel: str, wiring) -> None:
        """Records (status utime s, the command utime it echoes) per status of
        ``wiring`` (a HandLcm): the round trip in simulated time (both stamps
        are context times)."""
        def heard(data):
            msg = wiring.status_type.decode(data)
            self.receipts.extend(echo(wiring, msg, msg.utime * 1e-6))
        self.lcm.Subscribe(channel, heard)

    def run(self, simulator, duration: float) -> dict:
        """Initializes the controller (it reads the driver's first status) and
        advances both to ``duration`` (the controller stopping at stop_at),
        then the driver driver_after s more; the loop's metrics."""
        self.driver.initialize()          # its first status, to the controller's subscriber
        warm_up()
        simulator.Initialize()
        end = duration if self.stop_at is None else min(self.stop_at, duration)
        advance_in_lockstep(self.driver.simulator, simulator, self.lcm, self.period, end,
                            self.each_period)
        advance_in_lockstep(self.driver.simulator, None, self.lcm, self.period,
                            end + self.driver_after, self.each_period)
        return round_trip_metrics(self.receipts, lambda utime: utime * 1e-6)

    def driver_outcome(self, out) -> dict:
        """The driver's metrics (driver_sim.driver_metrics: simulated time
        only), its log and driver_metrics.json written to ``out``."""
        logs = self.driver.logs()
        t_end = self.driver.simulator.get_context().get_time()
        m = driver_metrics(self.cfg, self.driver.dd.setup, logs, t_end)
        write_driver_outputs(out, self.cfg, logs, m)
        return m


def echo(wiring, msg, received: float) -> list:
    """[(``received`` s, the command utime the status ``msg`` echoes)], or []
    for a status that echoes none (wiring.echo: a HandLcm's)."""
    utime = wiring.echo(msg)
    return [] if utime is None else [(received, utime)]


def advance_in_lockstep(driver, controller, lcm, period: float, end: float,
                        each_period=None) -> None:
    """Advances the simulators ``driver`` and ``controller`` (both on ``lcm``;
    controller None: the driver alone) to ``end`` s, one ``period`` s at a
    time, the driver first each period; ``lcm``'s queue handled after each
    (every subscriber has what was sent), then each_period(t, lcm)."""
    lead = controller if controller is not None else driver
    k = math.floor(lead.get_context().get_time() / period + 1e-9)
    while lead.get_context().get_time() < end - 1e-9:
        k += 1
        t = min(k * period, end)
        for simulator in (driver, controller):
            if simulator is not None:
                simulator.AdvanceTo(t)
                lcm.HandleSubscriptions(0)
        if each_period is not None:
            each_period(t, lcm)
