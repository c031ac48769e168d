"""``bh-drake grasp|joints --lcm URL``: the experiments' controllers against the
hand's interface over LCM: paced in real time against a driver in another
process (udpm://), or in lockstep with one in this process (memq://,
bh_drake.hardware.lockstep: deterministic, no clock read).

The diagram is the experiment's own (bh_drake.diagrams), built with the hand's
interface in the station's place (interface.interface_adder): the same
controllers, their commands published every 1 / lcm.control_rate s, the
status they read the driver's latest. What a hand does not measure is not
here: the object's pose and the contact points are the driver's ground truth
(``driver-sim --out``, driver_metrics.json). metrics.json holds the loop's
figures (timing.loop_metrics, timing.round_trip_metrics; in lockstep the round
trip in simulated time and the driver's metrics beside) and the metrics the
status allows: the grip forces against F_d, the joints' tracking.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator

from ..hand_interface.table import warm_up
from ..config import Config
from ..diagrams import build_grasp_diagram, build_joint_tracking_diagram
from ..experiments.common import write_metrics
from ..experiments.grasp import grip_window_end
from ..grasp_setup import make_grasp_setup
from ..metrics import finger_force_errors, grasp_metrics, joint_metrics
from ..scenario import Scenario
from ..hand_interface.lcm_interface import utime_of
from ..systems.loop_clock import LoopClock
from .interface import hand_lcm, interface_adder
from .lockstep import LockstepPace, echo, is_lockstep
from .sockets import network_record
from .timing import loop_metrics, round_trip_metrics

GRASP_LOGS = ("state", "normal_forces", "actuation", "phase")


class RealTimePace:
    """The controller's side of a run against a driver in another process:
    ``lcm`` its DrakeLcm (from outside), ``run`` its simulator paced at real
    time (set_target_realtime_rate 1), timed by the wall clock."""

    def __init__(self, lcm):
        self.lcm, self.receipts, self.clock = lcm, [], None

    def listen(self, channel: str, wiring) -> None:
        """Records (wall s at receipt, the command utime it echoes) per status
        of ``wiring`` (a HandLcm)."""
        self.lcm.Subscribe(channel, lambda data: self.receipts.extend(
            echo(wiring, wiring.status_type.decode(data), time.time())))

    def run(self, simulator, duration: float) -> dict:
        """Advances ``simulator`` to ``duration`` s in real time; the loop's
        timing (timing.loop_metrics, round_trip_metrics: wall clock)."""
        simulator.set_target_realtime_rate(1.0)
        warm_up()                         # no kernel compiles inside a tick
        simulator.Initialize()            # waits for the driver's first status
        cpu = time.process_time()
        simulator.AdvanceTo(duration)
        cpu = time.process_time() - cpu
        sent = {utime_of(t): wall for t, wall in self.clock.ticks}
        return {**loop_metrics(self.clock.ticks, self.clock.period),
                **round_trip_metrics(self.receipts, sent.get),
                "asked_rate_hz": 1.0 / self.clock.period, "cpu_s_per_s": cpu / duration}

    def driver_outcome(self, out) -> None:
        """The driver is another process's (its own driver_metrics.json)."""
        return None


def pace_for(cfg: Config, url: str, world: str, stop_at: float | None = None):
    """The loop a run over ``url`` has: in lockstep with a driver in this
    process (memq://, lockstep.LockstepPace) or in real time against one
    elsewhere (RealTimePace)."""
    if is_lockstep(url):
        return LockstepPace(cfg, world, stop_at)
    return RealTimePace(DrakeLcm(url))


class _Loop:
    """The controller's side of the loop: its pace (and LCM), its LoopClock
    and a listener to the status's echo of the commands (the round trip)."""

    def __init__(self, scenario: Scenario, pace):
        cfg = scenario.cfg
        self.pace, self.period = pace, 1.0 / cfg.lcm.control_rate
        wiring = hand_lcm(scenario)
        pace.listen(wiring.status_channel(cfg), wiring)
        self._add = interface_adder(pace.lcm)

    def add_station(self, builder, cfg, placement=None, meshcat=None):
        self.pace.clock = builder.AddNamedSystem("loop_clock", LoopClock(self.period))
        return self._add(builder, cfg, placement, meshcat)

    def run(self, diagram, duration: float, out: Path) -> tuple:
        """Advances ``diagram`` to ``duration`` s at the pace's loop; (its
        context, the loop's metrics, the driver's metrics or None)."""
        simulator = Simulator(diagram)
        metrics = self.pace.run(simulator, duration)
        self.network = network_record(self.pace.lcm.get_lcm_url())   # its sockets, open
        return simulator.get_context(), metrics, self.pace.driver_outcome(out)


def run_grasp_lcm(cfg: Config, url: str, out: Path, law: str | None = None,
                  stop_at: float | None = None) -> dict:
    """The grasp experiment's approach and grip (law: the first of
    grasp.controllers) against the hand over LCM (stop_at: the controller's
    last instant, s, in lockstep); writes DIR/metrics.json and DIR/log.npz
    (in lockstep also the driver's outputs); returns {law: metrics}."""
    return grasp_over_lcm(cfg, pace_for(cfg, url, "grasp", stop_at), out, law)


def grasp_over_lcm(cfg: Config, pace, out: Path, law: str | None = None) -> dict:
    """run_grasp_lcm at ``pace`` (RealTimePace, lockstep.LockstepPace)."""
    # The controllers' discrete updates (and the logs) once per command, as a
    # real hand's controller runs; the plant, and its step, are the driver's.
    sc = Scenario.of(cfg).over_lcm()
    law = law or cfg.grasp.controllers[0]
    setup = make_grasp_setup(sc)
    loop = _Loop(sc, pace)
    gd = build_grasp_diagram(sc, setup, law, log=GRASP_LOGS, add_station=loop.add_station)
    context, timing, driver = loop.run(gd.diagram, gd.t_end, out)
    logs = {name: lg.FindLog(context) for name, lg in gd.loggers.items()}
    t, fn = logs["normal_forces"].sample_times(), logs["normal_forces"].data().T
    hold = t < grip_window_end(cfg, setup, False)
    m = grasp_metrics(t[hold], fn[hold], np.zeros_like(fn[hold]), np.nan,
                      setup.force_targets, setup.t_grasp, False)
    rel = finger_force_errors(t[hold], fn[hold], setup.force_targets, setup.t_grasp) \
        / setup.force_targets
    m = {k: v for k, v in m.items() if k in ("force_ss_error_n", "force_overshoot_n",
                                              "force_rise_time_s")}
    m.update(force_ss_error_rel=float(np.max(rel)), **timing)
    _write(out, "grasp", cfg, {law: m}, logs, {"force_targets_n": setup.force_targets.tolist(),
                                               "t_grasp_s": setup.t_grasp,
                                               "network": loop.network}, driver)
    return {law: m}


def run_joints_lcm(cfg: Config, url: str, out: Path, controller: str | None = None,
                   stop_at: float | None = None) -> dict:
    """The joints experiment's tracking (the first of joints.controllers)
    against the hand over LCM, from where the hand is at the start (stop_at:
    as run_grasp_lcm's); writes DIR/metrics.json and DIR/log.npz; returns
    {controller: metrics}."""
    return joints_over_lcm(cfg, pace_for(cfg, url, "free", stop_at), out, controller)


def joints_over_lcm(cfg: Config, pace, out: Path, controller: str | None = None) -> dict:
    """run_joints_lcm at ``pace`` (RealTimePace, lockstep.LockstepPace)."""
    sc = Scenario.of(cfg).over_lcm()       # as grasp_over_lcm's
    controller = controller or cfg.joints.controllers[0]
    loop = _Loop(sc, pace)
    jd = build_joint_tracking_diagram(sc, controller, log=("state", "desired_state"),
                                      add_station=loop.add_station)
    context, timing, driver = loop.run(jd.diagram, cfg.duration, out)
    logs = {name: lg.FindLog(context) for name, lg in jd.loggers.items()}
    t, x = logs["state"].sample_times(), logs["state"].data().T
    n = x.shape[1] // 2
    q_des = logs["desired_state"].data().T[:, :n]
    m = joint_metrics(t, x[:, :n], jd.q_target, q_des, np.zeros((t.size, n)))
    m.pop("torque_tv")
    m.update(timing)
    _write(out, "joints", cfg, {controller: m}, logs, {"network": loop.network}, driver)
    return {controller: m}


def _write(out: Path, experiment: str, cfg: Config, metrics: dict, logs: dict,
           extra: dict, driver: dict | None) -> None:
    """metrics.json (the driver's metrics beside the controller's, when the
    driver ran in this process) and log.npz."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if driver is not None:
        extra = {**extra, "driver": driver}
    write_metrics(out, experiment, cfg, metrics, {"over_lcm": extra})
    arrays = {"t": next(iter(logs.values())).sample_times()}
    arrays.update({name: log.data().T for name, log in logs.items()})
    np.savez_compressed(out / "log.npz", **arrays)
