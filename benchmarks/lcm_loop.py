"""The hardware path's figures, measured: driver-sim and the controller as two
processes over loopback UDP multicast (ttl=0), as a lab would run them.

    python benchmarks/lcm_loop.py OUT_DIR [PRESET]

Three runs on PRESET (default bh8_280_lcm): ``grasp --lcm`` (AFIM) to its end,
``joints --lcm`` (HOSM) to its end, and a grasp whose controller is killed
(SIGKILL) once the support is gone, timed by a third process listening to
both channels (the last command's arrival to the first status with every
motor idle). Writes OUT_DIR/lcm_loop.json: each run's controller metrics
(loop rate, jitter, deadline misses, round trip, the grip or tracking) and
the driver's (real-time rate, lag, commands, watchdog, sockets), the
machine's load average; docs/hardware.md is rendered from a copy in
docs/hardware/ (python -m bh_drake.docs render).
"""
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import lcm
import numpy as np

from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.hands.bh8_280.lcmtypes import bh8_status
from bh_drake.load import load_config

URL = "udpm://239.255.76.67:7667?ttl=0"


def start(args, log: Path):
    log.parent.mkdir(parents=True, exist_ok=True)
    return subprocess.Popen([sys.executable, "-m", "bh_drake", *args],
                            stdout=log.open("w"), stderr=subprocess.STDOUT)


def driver(out: Path, preset: str, world: str, sets=()):
    proc = start(["driver-sim", "--config", preset, "--lcm", URL, "--duration", "120",
                  "--world", world, "--out", str(out), *sets], out.with_suffix(".txt"))
    while "driver-sim:" not in out.with_suffix(".txt").read_text():
        assert proc.poll() is None, out.with_suffix(".txt").read_text()
        time.sleep(0.1)
    return proc


def finish(proc, out: Path) -> dict:
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=60)
    return json.loads((out / "driver_metrics.json").read_text())["driver"]


class Listener:
    """Each command's and status's arrival (wall s), and the driver's clock: its
    statuses come every 1 / status_rate s of simulated time stamped with the
    wall clock, so the count since the first echoing a command is its time."""

    def __init__(self, cfg):
        self.lc, self.commands, self.status, self.running = lcm.LCM(URL), [], [], True
        self.rate, self.commanded_statuses = cfg.lcm.status_rate, 0
        self.lc.subscribe(cfg.lcm.command_channel, lambda c, d: self.commands.append(time.time()))
        self.lc.subscribe(cfg.lcm.status_channel, self.on_status)
        threading.Thread(target=self.spin, daemon=True).start()

    def on_status(self, channel, data):
        msg = bh8_status.decode(data)
        self.status.append((time.time(), all(m == 0 for m in msg.motor_mode)))
        self.commanded_statuses += msg.command_count > 0

    def driver_s(self):
        """The driver's simulated s since its first command."""
        return max(self.commanded_statuses - 1, 0) / self.rate

    def spin(self):
        while self.running:
            self.lc.handle_timeout(10)

    def command_rate(self):
        c = self.commands
        return (len(c) - 1) / (c[-1] - c[0]) if len(c) > 2 else None

    def status_rate(self):
        """Statuses per second while commands were coming (the driver's own rate)."""
        c, s = self.commands, [w for w, _ in self.status]
        s = [w for w in s if c and c[0] <= w <= c[-1]]
        return (len(s) - 1) / (s[-1] - s[0]) if len(s) > 2 else None

    def idle_after_ms(self):
        t = self.commands[-1]
        idle = [w for w, all_idle in self.status if w > t and all_idle]
        return (idle[0] - t) * 1e3 if idle else None


def run(out: Path, preset: str, experiment: str, kill_after=None, sets=()) -> dict:
    """One two-process run; sets: ["--set", "KEY=VALUE", ...] for both processes."""
    cfg = load_config(preset)
    listener = Listener(cfg)
    d = driver(out / f"{experiment}_driver", preset,
               "grasp" if experiment == "grasp" else "free", sets)
    # Killed on the driver's clock (a driver behind the wall clock withdraws the support
    # later), the controller outliving the kill on a driver at half real time or more.
    longer = ["--set", f"grasp.unsupported_time={2 * kill_after:g}"] if kill_after else []
    ctl = start([experiment, "--config", preset, "--lcm", URL, "--out",
                 str(out / experiment), "--quiet", *sets, *longer], out / f"{experiment}.txt")
    if kill_after is not None:
        while listener.driver_s() < kill_after:
            assert ctl.poll() is None, (out / f"{experiment}.txt").read_text()
            time.sleep(0.01)
        ctl.kill()
    ctl.wait(timeout=120)
    time.sleep(1.0)
    result = {"driver": finish(d, out / f"{experiment}_driver"),
              "listener_idle_after_last_command_ms": listener.idle_after_ms(),
              "listener_status_rate_hz": listener.status_rate(),
              "listener_command_rate_hz": listener.command_rate()}
    listener.running = False
    log = np.load(out / f"{experiment}_driver" / "driver_log.npz")
    if "object_state" in log:
        t, p = log["t"], log["object_state"][:, 4:7]
        k = np.searchsorted(t, result["driver"]["last_command_s"])
        result["object_moved_after_last_command_mm"] = float(1e3 * np.linalg.norm(p[-1] - p[k]))
    if kill_after is None:
        doc = json.loads((out / experiment / "metrics.json").read_text())
        result["controller"] = next(iter(doc["controllers"].values()))
        result["controller_network"] = doc["over_lcm"]["network"]
    return result


def main(argv):
    out = Path(argv[0])
    preset = argv[1] if len(argv) > 1 else "bh8_280_lcm"
    out.mkdir(parents=True, exist_ok=True)
    cfg = load_config(preset)
    setup = make_grasp_setup(cfg)
    kill_after = setup.withdraw_start(False) + cfg.grasp.withdraw_time + 0.4
    doc = {"preset": preset, "url": URL, "cpus": os.cpu_count(),
           "load_average_1min_before": os.getloadavg()[0],
           "grasp": run(out / "runs", preset, "grasp"),
           "joints": run(out / "runs", preset, "joints")}
    doc["kill"] = run(out / "runs_kill", preset, "grasp", kill_after)
    doc["kill"]["killed_after_first_command_s"] = kill_after
    doc["load_average_1min_after"] = os.getloadavg()[0]
    (out / "lcm_loop.json").write_text(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {out / 'lcm_loop.json'}")


if __name__ == "__main__":
    main(sys.argv[1:])
