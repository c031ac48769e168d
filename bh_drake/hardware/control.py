"""``bh-drake grasp|joints --lcm URL``: the experiments' controllers against the
hand's interface over LCM, paced in real time.

The diagram is the experiment's own (bh_drake.diagrams), built with the hand's
interface in the station's place (interface.interface_adder): the same
controllers, their commands published every 1 / lcm.control_rate s, the
status they read the driver's latest. What a hand does not measure is not
here: the object's pose and the contact points are the driver's ground truth
(``driver-sim --out``, driver_metrics.json). metrics.json holds the loop's
figures (timing.loop_metrics, timing.round_trip_metrics) and the metrics the
status allows: the grip forces against F_d, the joints' tracking.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator

from ..compiled import warm_up
from ..config import Config
from ..diagrams import build_grasp_diagram, build_joint_tracking_diagram
from ..experiments.common import write_metrics
from ..experiments.grasp import grip_window_end
from ..grasp_setup import make_grasp_setup
from ..metrics import finger_force_errors, grasp_metrics, joint_metrics
from ..systems.loop_clock import LoopClock
from .interface import hand_lcm, interface_adder
from .sampling import loop_config
from .sockets import network_record
from .timing import loop_metrics, round_trip_metrics

GRASP_LOGS = ("state", "normal_forces", "clutch_engaged", "actuation", "phase")


class _Loop:
    """The controller's LCM, its LoopClock and a listener to the status's echo
    of the commands (the round trip)."""

    def __init__(self, cfg: Config, url: str):
        self.lcm, self.period = DrakeLcm(url), 1.0 / cfg.lcm.control_rate
        self.receipts = []
        status_type = hand_lcm(cfg).status_type

        def heard(data):
            self.receipts.append((time.time(), status_type.decode(data).last_command_utime))
        self.lcm.Subscribe(cfg.lcm.status_channel, heard)
        self.clock = None
        self._add = interface_adder(self.lcm)

    def add_station(self, builder, cfg, placement=None, meshcat=None):
        self.clock = builder.AddNamedSystem("loop_clock", LoopClock(self.period))
        return self._add(builder, cfg, placement, meshcat)

    def run(self, diagram, duration: float) -> tuple:
        """Advances ``diagram`` to ``duration`` s in real time; (its context, the
        loop's metrics)."""
        simulator = Simulator(diagram)
        simulator.set_target_realtime_rate(1.0)
        warm_up()                         # no kernel compiles inside a tick
        simulator.Initialize()            # waits for the driver's first status
        cpu = time.process_time()
        simulator.AdvanceTo(duration)
        cpu = time.process_time() - cpu
        metrics = {**loop_metrics(self.clock.ticks, self.period),
                   **round_trip_metrics(self.receipts),
                   "asked_rate_hz": 1.0 / self.period, "cpu_s_per_s": cpu / duration}
        self.network = network_record(self.lcm.get_lcm_url())   # while its sockets are open
        return simulator.get_context(), metrics


def controller_config(cfg: Config) -> Config:
    """The controllers' config: their discrete updates (and the logs) once per
    command, every 1 / lcm.control_rate s, as a real hand's controller runs
    (sampling.loop_config; there is no plant on this side, the driver's keeps
    its own step)."""
    return loop_config(cfg, 1.0 / cfg.lcm.control_rate)


def run_grasp_lcm(cfg: Config, url: str, out: Path, law: str | None = None) -> dict:
    """The grasp experiment's approach and grip (law: the first of
    grasp.controllers) against the hand over LCM; writes DIR/metrics.json and
    DIR/log.npz; returns {law: metrics}."""
    law = law or cfg.grasp.controllers[0]
    setup = make_grasp_setup(cfg)
    loop, cfg = _Loop(cfg, url), controller_config(cfg)
    gd = build_grasp_diagram(cfg, setup, law, log=GRASP_LOGS, add_station=loop.add_station)
    context, timing = loop.run(gd.diagram, gd.t_end)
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
                                               "network": loop.network})
    return {law: m}


def run_joints_lcm(cfg: Config, url: str, out: Path, controller: str | None = None) -> dict:
    """The joints experiment's tracking (the first of joints.controllers)
    against the hand over LCM, from where the hand is at the start; writes
    DIR/metrics.json and DIR/log.npz; returns {controller: metrics}."""
    controller = controller or cfg.joints.controllers[0]
    loop, cfg = _Loop(cfg, url), controller_config(cfg)
    jd = build_joint_tracking_diagram(cfg, controller, log=("state", "desired_state"),
                                      add_station=loop.add_station)
    context, timing = loop.run(jd.diagram, cfg.duration)
    logs = {name: lg.FindLog(context) for name, lg in jd.loggers.items()}
    t, x = logs["state"].sample_times(), logs["state"].data().T
    n = x.shape[1] // 2
    q_des = logs["desired_state"].data().T[:, :n]
    m = joint_metrics(t, x[:, :n], jd.q_target, q_des, np.zeros((t.size, n)))
    m.pop("torque_tv")
    m.update(timing)
    _write(out, "joints", cfg, {controller: m}, logs, {"network": loop.network})
    return {controller: m}


def _write(out: Path, experiment: str, cfg: Config, metrics: dict, logs: dict,
           extra: dict) -> None:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_metrics(out, experiment, cfg, metrics, {"over_lcm": extra})
    arrays = {"t": next(iter(logs.values())).sample_times()}
    arrays.update({name: log.data().T for name, log in logs.items()})
    np.savez_compressed(out / "log.npz", **arrays)
