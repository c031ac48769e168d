"""What the LCM driver's step costs, as fast as it can run (no pacing).

    python benchmarks/bench_driver.py [OUT_DIR] [CONFIG] [OVERRIDE ...]

(the least of 3 runs per window)

Builds `bh-drake driver-sim`'s diagram (bh_drake.hardware.driver_sim.build_driver,
default config bh8_280_lcm) on an in-process LCM (``memq://``), with the driver's
own monitor, and feeds it what the controller would: a torque-mode bh8_command
every 1 / lcm.control_rate s (the flexion motors at 0.25 N m, so the fingers
close on the box and press it). Per window (``settle`` 0-1 s: the first
command, the hand free; ``closing`` 1-3 s; ``pressing`` 3-5 s):

* ``us_per_step``: wall time per plant step, unpaced; real time needs < 1e6 *
  plant.time_step, with room for the controller on the other core.
* ``cpu_us_per_step``: the same in this process's CPU time.
* ``python_us_per_step`` and ``top``: each Python callback's own time (a
  perf_counter pair around it, less the Python callbacks it evaluates), per
  plant step, the monitor and its after_step included; the rest of a step is
  the plant (C++) and the framework.

Writes OUT_DIR/driver_step.json (default out/bench) and prints a table;
docs/hardware.md's driver-step block is rendered from a copy in docs/hardware/
(python -m bh_drake.docs render).
"""
import collections
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import LeafSystem

from bh_drake.hand_interface.table import warm_up
from bh_drake.hardware.driver_sim import _Monitor, build_driver
from bh_drake.hardware.interface import hand_lcm
from bh_drake.load import load_config

WINDOWS = (("settle", 1.0), ("closing", 3.0), ("pressing", 5.0))
DECLARES = ("DeclareVectorOutputPort", "DeclareAbstractOutputPort",
            "DeclarePeriodicDiscreteUpdateEvent", "DeclarePeriodicPublishEvent",
            "DeclarePeriodicUnrestrictedUpdateEvent")


class CallbackTimer:
    """Own time per named callback (children subtracted)."""

    def __init__(self):
        self.own, self.calls, self._stack = collections.Counter(), collections.Counter(), []

    def wrap(self, name, fn):
        def timed(*args):
            start = time.perf_counter()
            self._stack.append(0.0)
            try:
                return fn(*args)
            finally:
                spent, children = time.perf_counter() - start, self._stack.pop()
                self.own[name] += spent - children
                self.calls[name] += 1
                if self._stack:
                    self._stack[-1] += spent
        return timed

    def patch_leaf_system(self):
        """Times every Python callback a LeafSystem declares from here on."""
        for method in DECLARES:
            original = getattr(LeafSystem, method)

            def declare(system, *args, _original=original, _method=method, **kwargs):
                args = list(args)
                if len(args) > 2 and callable(args[2]):
                    label = f"{type(system).__name__}.{getattr(args[2], '__name__', '?')}"
                    args[2] = self.wrap(label, args[2])
                return _original(system, *args, **kwargs)
            setattr(LeafSystem, method, declare)


def _command(msg_type):
    msg = msg_type()
    msg.mode = [msg_type.MODE_TORQUE] * 4
    msg.motor_torque_nm = [0.0, 0.25, 0.25, 0.25]
    msg.motor_position_rad, msg.motor_velocity_rad_per_s = [0.0] * 4, [0.0] * 4
    return msg


def main(out: Path, config: str, overrides: list, repeats: int = 3) -> dict:
    """The least of ``repeats`` runs per window (other jobs, and this host's
    neighbours, only ever add time), into OUT/driver_step.json."""
    timer = CallbackTimer()
    timer.patch_leaf_system()
    runs = [run_once(timer, config, overrides) for _ in range(repeats)]
    doc = runs[0]
    doc["repeats"] = repeats
    for name in doc["windows"]:
        doc["windows"][name] = min((r["windows"][name] for r in runs),
                                   key=lambda w: w["us_per_step"])
    out.mkdir(parents=True, exist_ok=True)
    (out / "driver_step.json").write_text(json.dumps(doc, indent=2) + "\n")
    return doc


def run_once(timer: CallbackTimer, config: str, overrides: list) -> dict:
    """One run of the driver's diagram through WINDOWS: its figures per window."""
    cfg = load_config(config, overrides)
    lcm = DrakeLcm("memq://")
    dd = build_driver(cfg, lcm)
    monitor = _Monitor(dd, cfg)
    if dd.station.after_step is not None:
        object.__setattr__(dd.station, "after_step",
                           timer.wrap("monitor.after_step", dd.station.after_step))
    simulator = Simulator(dd.diagram)
    simulator.set_monitor(timer.wrap("monitor", monitor))
    context = simulator.get_mutable_context()
    dd.station.system.GetInputPort("pedestal_desired_state").FixValue(
        dd.station.system.GetMyContextFromRoot(context), np.zeros(2))
    warm_up()
    simulator.Initialize()
    msg, period = _command(hand_lcm(cfg).command_type), 1.0 / cfg.lcm.control_rate
    doc = {"config": config, "overrides": overrides, "time_step_s": cfg.plant.time_step,
           "cpus": os.cpu_count(), "load_average_1min": os.getloadavg()[0], "windows": {}}
    for name, end in WINDOWS:
        timer.own.clear()
        timer.calls.clear()
        t0, wall, cpu = context.get_time(), time.perf_counter(), time.process_time()
        while context.get_time() < end - 1e-9:
            msg.utime = int(context.get_time() * 1e6)
            lcm.Publish(cfg.lcm.command_channel, msg.encode())
            simulator.AdvanceTo(min(context.get_time() + period, end))
        steps = round((context.get_time() - t0) / cfg.plant.time_step)
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        doc["windows"][name] = {
            "t": [t0, context.get_time()], "us_per_step": 1e6 * wall / steps,
            "cpu_us_per_step": 1e6 * cpu / steps,
            "python_us_per_step": 1e6 * sum(timer.own.values()) / steps,
            "top": [{"callback": k, "us_per_step": 1e6 * v / steps,
                     "calls_per_step": timer.calls[k] / steps}
                    for k, v in timer.own.most_common(12)]}
    return doc


if __name__ == "__main__":
    out_dir = Path(sys.argv[1] if len(sys.argv) > 1 else "out/bench")
    result = main(out_dir, sys.argv[2] if len(sys.argv) > 2 else "bh8_280_lcm", sys.argv[3:])
    for window, w in result["windows"].items():
        print(f"== {window}: {w['us_per_step']:.0f} us a step (CPU {w['cpu_us_per_step']:.0f}), "
              f"Python {w['python_us_per_step']:.0f}")
        for e in w["top"]:
            print(f"  {e['callback']:60s} {e['us_per_step']:7.1f} us  x{e['calls_per_step']:.2f}")
