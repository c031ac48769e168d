"""``bh-drake driver-sim``: the hand's station in real time behind its LCM
command and status, a simulator for the hardware (it only sends status and
listens for commands), writing the ground truth a real hand cannot send.

The world it simulates is the grasp experiment's: the object on its pedestal
where the grasp plan puts it. The pedestal is lowered on the grasp's schedule
counted from the first command applied (the controller's t = 0), as a lab
would take a support away once the hand holds the object.
"""
from __future__ import annotations

import json
import signal
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, EventStatus
from pydrake.systems.lcm import LcmInterfaceSystem

from ..hand_interface.table import warm_up
from ..config import Config
from ..diagrams import add_loggers
from ..grasp_setup import GraspSetup, make_grasp_setup
from ..scenario import Scenario
from ..station import AddHandStation, ObjectPlacement
from ..trajectories import quintic_rise
from .interface import hand_lcm
from .sockets import network_record

# The station's ports the driver's log keeps (with the hand driver's measured
# outputs and the LCM driver's own).
_SUCCEEDED = EventStatus.Succeeded()      # made once: the monitor returns it at every step
TRUTH = ("hand_state", "object_state", "normal_forces", "pedestal_state")


@dataclass
class DriverDiagram:
    diagram: object
    station: object
    setup: GraspSetup
    loggers: dict
    receiver: object          # the system behind the driver's ports (its bookkeeping)


WORLDS = ("grasp", "free")


def build_driver(scenario: Scenario | Config, lcm, world: str = "grasp") -> DriverDiagram:
    """The station, with the grasp experiment's object and pedestal (``world``
    "grasp") or the hand alone ("free", for the joints experiment), the
    hand's LCM driver (Hand.lcm().AddDriver) and an LcmInterfaceSystem on
    ``lcm``; every port of TRUTH it has and the driver's logged at the status
    period."""
    sc = Scenario.of(scenario)
    cfg = sc.cfg
    setup = make_grasp_setup(sc) if world == "grasp" else None   # free: no object, no plan
    builder = DiagramBuilder()
    builder.AddNamedSystem("lcm", LcmInterfaceSystem(lcm))
    placement = ObjectPlacement(setup.object_size, setup.plan.p_WO, setup.pedestal_height) \
        if world == "grasp" else None
    station = AddHandStation(builder, sc, placement)
    driver = hand_lcm(sc).AddDriver(builder, cfg, station, lcm)
    ports = {**{name: station.port(name) for name in TRUTH + station.measured()
                if station.has_port(name)}, **driver}
    loggers = add_loggers(builder, ports, ports, 1.0 / cfg.lcm.status_rate)
    receiver = next(iter(driver.values())).get_system()
    return DriverDiagram(builder.Build(), station, setup, loggers, receiver)


def pedestal_schedule(cfg: Config, setup: GraspSetup):
    """tau -> [z, z'] (m, m/s) of the pedestal tau s after the first command:
    raised, then lowered on the grasp experiment's schedule."""
    g = cfg.grasp
    start = setup.withdraw_start(False)
    traj = quintic_rise(np.zeros(1), [-g.withdraw_depth], g.withdraw_time, start + 10.0, start)
    rate = traj.derivative(1)

    def value(tau: float) -> np.ndarray:
        tau = min(max(tau, 0.0), traj.end_time())
        return np.array([traj.value(tau)[0, 0], rate.value(tau)[0, 0]])
    # Constant before the rise and after it (the driver asks every step): those
    # values once, from the trajectory itself.
    raised, lowered, rise_end = value(0.0), value(traj.end_time()), start + g.withdraw_time

    def at(tau: float) -> np.ndarray:
        if tau <= start:
            return raised.copy()
        return lowered.copy() if tau >= rise_end else value(tau)
    return at


class _Monitor:
    """The driver simulator's monitor: at each plant step (once) the driver's
    after_step and the pedestal's schedule (nothing they read changes between
    steps, and the plant reads the pedestal's input only at its steps), a stop
    on SIGTERM, and, ``paced`` (in real time), the lag behind the wall clock
    since the last anchor (in lockstep the wall clock is never read)."""

    def __init__(self, dd: DriverDiagram, cfg: Config, paced: bool = True):
        self.dd = dd
        self.schedule = pedestal_schedule(cfg, dd.setup) if dd.station.has_pedestal() else None
        self.dt = cfg.plant.time_step
        self.lags, self.stop, self.pedestal = [] if paced else None, False, np.zeros(2)
        self._bookkeeping = dd.receiver.GetOutputPort("bookkeeping")
        self._pedestal_port = dd.station.system.GetInputPort("pedestal_desired_state") \
            if dd.station.has_pedestal() else None
        self._t_first = -1.0      # the first command's time, once there is one (it stays)
        self._last_step = None
        self.anchor(0.0)

    def anchor(self, t: float) -> None:
        self.wall0, self.t0 = time.perf_counter(), t

    def lag(self, t: float) -> float:
        return (time.perf_counter() - self.wall0) - (t - self.t0)

    def __call__(self, root):
        # Called after every step, each in the real-time budget: what it reads is
        # kept across calls where it cannot change (ports, the first command's time).
        dd, t = self.dd, root.get_time()
        if self.lags is not None:
            self.lags.append((t, self.lag(t)))
        # Only a plant step changes what the rest reads or sets: the status
        # publishes between steps change nothing the plant sees until the next.
        step = round(t / self.dt)     # an AdvanceTo ending an ulp past a step: the same step
        if step == self._last_step or abs(t / self.dt - step) >= 1e-6:
            return self._stopped()
        self._last_step = step
        if dd.station.after_step is not None:
            dd.station.after_step(root)
        if self._pedestal_port is None:
            return self._stopped()
        if self._t_first < 0:
            self._t_first = self._bookkeeping.Eval(
                dd.receiver.GetMyContextFromRoot(root))[4]
        value = self.schedule(t - self._t_first) if self._t_first >= 0 else np.zeros(2)
        if (value != self.pedestal).any():
            self.pedestal = value
            self._pedestal_port.FixValue(dd.station.system.GetMyContextFromRoot(root), value)
        return self._stopped()

    def _stopped(self):
        if self.stop:
            return EventStatus.ReachedTermination(self.dd.diagram, "stopped")
        return _SUCCEEDED


def advance_in_real_time(simulator, monitor: _Monitor, duration: float,
                         chunk: float = 0.01, slack: float = 0.002) -> np.ndarray:
    """Advances to ``duration`` s at target_realtime_rate 1 in ``chunk`` s
    pieces. Behind the wall clock by more than ``slack`` s after a piece, the
    pacing is re-anchored (Simulator.ResetStatistics) rather than caught up:
    a driver that fell behind never runs its plant faster than real time, which
    would fast-forward the hand under its controller. Returns (t s, wall s,
    time lost so far s) after each piece."""
    context, lost, trace = simulator.get_context(), 0.0, []
    simulator.ResetStatistics()
    monitor.anchor(context.get_time())
    while context.get_time() < duration - 1e-9 and not monitor.stop:
        simulator.AdvanceTo(min(context.get_time() + chunk, duration))
        behind = monitor.lag(context.get_time())
        if behind > slack:
            lost += behind
            simulator.ResetStatistics()
            monitor.anchor(context.get_time())
        trace.append((context.get_time(), time.perf_counter(), lost))
    return np.asarray(trace).reshape(-1, 3)


def real_time_while_commanded(trace, first: float, last: float | None) -> dict:
    """The driver's real-time rate and time lost between its first and last
    command (the window a controller runs in), from advance_in_real_time's trace."""
    if first < 0 or last is None or trace.size == 0:
        return {"realtime_rate_commanded": None, "time_lost_commanded_s": None}
    i, j = np.searchsorted(trace[:, 0], [first, last])
    j = min(j, len(trace) - 1)
    if j <= i:
        return {"realtime_rate_commanded": None, "time_lost_commanded_s": None}
    return {"realtime_rate_commanded": float((trace[j, 0] - trace[i, 0])
                                             / (trace[j, 1] - trace[i, 1])),
            "time_lost_commanded_s": float(trace[j, 2] - trace[i, 2])}


@dataclass
class DriverSim:
    """The driver's diagram (build_driver) in its Simulator, the pedestal's
    input fixed raised; ``monitor`` (_Monitor) runs the plant's steps' work."""
    dd: DriverDiagram
    simulator: object
    monitor: _Monitor

    def initialize(self) -> None:
        """The kernels compiled (before any clock), then Simulator.Initialize:
        the first status goes out (heard by whoever has subscribed by then)."""
        warm_up()
        self.simulator.Initialize()

    def logs(self) -> dict:
        context = self.simulator.get_context()
        return {name: lg.FindLog(context) for name, lg in self.dd.loggers.items()}


def start_driver(cfg: Config, lcm, world: str = "grasp", paced: bool = True) -> DriverSim:
    """build_driver on ``lcm``, its Simulator and monitor (initialize() next)."""
    dd = build_driver(cfg, lcm, world)
    simulator = Simulator(dd.diagram)
    monitor = _Monitor(dd, cfg, paced)
    simulator.set_monitor(monitor)
    context = simulator.get_mutable_context()
    if dd.station.has_pedestal():
        dd.station.system.GetInputPort("pedestal_desired_state").FixValue(
            dd.station.system.GetMyContextFromRoot(context), np.zeros(2))
    return DriverSim(dd, simulator, monitor)


def run_driver_sim(cfg: Config, url: str, duration: float, out: Path,
                   world: str = "grasp") -> dict:
    """Runs the driver (``world``: build_driver's) for ``duration`` s (or
    until SIGTERM/SIGINT) in real time (advance_in_real_time), then writes
    DIR/driver_log.npz and DIR/driver_metrics.json; returns the metrics."""
    ds = start_driver(cfg, DrakeLcm(url), world)
    ds.initialize()
    ds.simulator.set_target_realtime_rate(1.0)
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda *_: setattr(ds.monitor, "stop", True))
    wiring = hand_lcm(cfg)
    print(f"driver-sim: {cfg.hand.model} on {url}, status at {cfg.lcm.status_rate:g} Hz on "
          f"{wiring.status_channel(cfg)}, commands on {wiring.command_channel(cfg)}",
          flush=True)
    start, cpu = time.perf_counter(), time.process_time()
    trace = advance_in_real_time(ds.simulator, ds.monitor, duration)
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    logs, t_end = ds.logs(), ds.simulator.get_context().get_time()
    lags = np.asarray(ds.monitor.lags).reshape(-1, 2)
    metrics = driver_metrics(cfg, ds.dd.setup, logs, t_end)
    metrics.update(real_time_metrics(lags[:, 1], t_end, wall),
                   time_lost_s=float(trace[-1, 2]) if trace.size else 0.0,
                   cpu_s_per_sim_s=cpu / max(t_end, 1e-9),
                   **real_time_while_commanded(trace, metrics["first_command_s"],
                                               metrics["last_command_s"]))
    metrics["network"] = network_record(url)       # its sockets, while they are open
    write_driver_outputs(out, cfg, logs, metrics, lags)
    return metrics


def real_time_metrics(lags, t_end: float, wall: float) -> dict:
    """A paced driver's pace: its real-time rate and its lag behind the wall
    clock since the last re-anchoring (advance_in_real_time)."""
    return {"wall_time_s": wall, "realtime_rate": t_end / wall if wall > 0 else float("nan"),
            "lag_p99_ms": float(np.percentile(lags, 99) * 1e3) if lags.size else float("nan"),
            "lag_max_ms": float(lags.max() * 1e3) if lags.size else float("nan")}


def driver_metrics(cfg: Config, setup: GraspSetup | None, logs: dict, t_end: float) -> dict:
    """The driver's run from its logs (simulated time only): the commands'
    counts, the watchdog's response and where the object ended and where it
    was at the last command applied (ground truth; None in a world without
    one, setup None): a hand with no gear that holds lets it go once idle."""
    t = logs["bookkeeping"].sample_times()
    book, mode = logs["bookkeeping"].data().T, logs["motor_mode"].data().T
    m = {"sim_time_s": t_end,
         "commands_applied": int(book[-1, 1]), "malformed_commands": int(book[-1, 2]),
         "watchdog_trips": int(book[-1, 3]),
         "first_command_s": float(book[-1, 4]),
         "object_displacement_mm": float(1e3 * np.linalg.norm(
             logs["object_state"].data()[4:7, -1] - setup.plan.p_WO))
         if "object_state" in logs else None,
         "status_rate_hz": cfg.lcm.status_rate}
    m.update(watchdog_response(t, book[:, 1], mode))
    if "object_state" in logs:
        m["object_displacement_at_last_command_mm"] = _displacement_at(
            logs["object_state"], setup, m["last_command_s"])
    return m


def _displacement_at(log, setup: GraspSetup, time: float | None) -> float | None:
    """|p_WO - the plan's p_WO| (mm) at the last logged instant <= ``time`` s."""
    if time is None:
        return None
    i = max(int(np.searchsorted(log.sample_times(), time, side="right")) - 1, 0)
    return float(1e3 * np.linalg.norm(log.data()[4:7, i] - setup.plan.p_WO))


def watchdog_response(t, count, mode) -> dict:
    """The time from the last command applied (the last rise of the count) to
    every motor idle (mode 0), and the object's state then (None if it never
    went idle after a command)."""
    rises = np.nonzero(np.diff(count) > 0)[0]
    if rises.size == 0:
        return {"last_command_s": None, "idle_after_s": None}
    k = rises[-1] + 1
    idle = np.nonzero(np.all(mode[k:] == 0, axis=1))[0]
    return {"last_command_s": float(t[k]),
            "idle_after_s": float(t[k + idle[0]] - t[k]) if idle.size else None}


def write_driver_outputs(out: Path, cfg: Config, logs: dict, metrics: dict,
                         lags=None) -> None:
    """DIR/driver_log.npz (every logged port, t, and, paced, ``lag``: (t s,
    wall lag behind real time s) per step) and DIR/driver_metrics.json."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    arrays = {"t": logs["hand_state"].sample_times()}
    if lags is not None:
        arrays["lag"] = lags
    arrays.update({name: log.data().T for name, log in logs.items()})
    np.savez_compressed(out / "driver_log.npz", **arrays)
    wiring = hand_lcm(cfg)
    (out / "driver_metrics.json").write_text(json.dumps(
        {"driver": metrics, "hand": cfg.hand.model,
         "channels": [wiring.command_channel(cfg), wiring.status_channel(cfg)]},
        indent=2) + "\n")
