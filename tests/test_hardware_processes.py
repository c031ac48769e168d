"""driver-sim and the controller as two processes over loopback UDP multicast
(ttl=0), on the preset for the hardware path (configs/bh8_280_lcm.yaml): one
smoke test of the real path. Its channels are its own, so a run elsewhere on
the host is not heard.

It asserts only what holds at any host speed: commands and status flow both
ways; a killed controller leaves every motor idle, by the driver's own log in
its simulated time; malformed commands are counted and not applied. No rate,
no real-time fraction, no force tolerance: the loop's claims are asserted in
lockstep (tests/test_lockstep.py), its real-time figures measured by
benchmarks/lcm_loop.py and benchmarks/lcm_tally.py (docs/hardware.md). The
waits below are deadlines against a hung process, not bounds on speed."""
import json
import os
import signal
import subprocess
import sys
import threading
import time
import uuid
from pathlib import Path

import lcm
import pytest

from bh_drake.hand_interface.table import warm_up
from bh_drake.hands.bh8_280.lcmtypes import bh8_command, bh8_status
from bh_drake.load import load_config

ROOT = Path(__file__).resolve().parent.parent
PRESET = "bh8_280_lcm"
HUNG_S = 300        # s: a process that has not got there by then is hung, not slow


@pytest.fixture(scope="module", autouse=True)
def compiled_kernels():
    """The compiled kernels in their cache before any process starts (each
    process would otherwise compile them itself before its ready line)."""
    warm_up()


def _start(args, log: Path):
    return subprocess.Popen([sys.executable, "-m", "bh_drake", *args], cwd=ROOT,
                            stdout=log.open("w"), stderr=subprocess.STDOUT)


def _until(done, what: str, *procs) -> None:
    """Waits for done(); fails naming ``what`` if a process ends or HUNG_S pass."""
    deadline = time.monotonic() + HUNG_S
    while not done():
        for proc, log in procs:
            assert proc.poll() is None, f"{what}: it exited: {log.read_text()}"
        assert time.monotonic() < deadline, f"{what}: not after {HUNG_S} s"
        time.sleep(0.05)


class _Bus:
    """The test's own view of the channels: the commands heard, the statuses
    (decoded), and a way to publish a command of its own."""

    def __init__(self, url: str, tag: str):
        self.lc, self.commands, self.status = lcm.LCM(url), [], []
        self.cmd, self.running = f"CMD_{tag}", True
        self.lc.subscribe(self.cmd, lambda c, d: self.commands.append(bh8_command.decode(d)))
        self.lc.subscribe(f"STATUS_{tag}", lambda c, d: self.status.append(
            bh8_status.decode(d)))
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self):
        while self.running:
            self.lc.handle_timeout(10)

    def last(self):
        return self.status[-1] if self.status else None


def _malformed(utime: int, kind: int):
    msg = bh8_command()
    msg.utime, msg.mode = utime, [3, 3, 3, 3]
    msg.motor_torque_nm = [0.0, 0.1, 0.1, 0.1]
    if kind == 0:
        msg.mode = [3, 3, 7, 3]                        # no such mode
    elif kind == 1:
        msg.motor_torque_nm = [0.0, float("nan"), 0.1, 0.1]
    else:
        msg.motor_torque_nm = [0.0, 0.1, 10.0, 0.1]   # beyond the 3 N m limit
    return msg


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    """driver-sim, a grasp controller killed once 50 commands were applied, then
    3 malformed commands from the test: (the bus, driver_metrics.json's driver)."""
    tmp = tmp_path_factory.mktemp("smoke")
    tag = uuid.uuid4().hex[:8].upper()
    url = f"udpm://239.255.76.67:{7700 + os.getpid() % 200}?ttl=0"
    sets = ["--set", f"lcm.command_channel=CMD_{tag}", "--set", f"lcm.status_channel=STATUS_{tag}"]
    bus = _Bus(url, tag)
    dlog, clog = tmp / "driver.txt", tmp / "ctl.txt"
    driver = _start(["driver-sim", "--config", PRESET, "--lcm", url, "--duration", "600",
                     "--out", str(tmp / "driver"), *sets], dlog)
    try:
        _until(lambda: "driver-sim:" in dlog.read_text(), "driver-sim ready", (driver, dlog))
        ctl = _start(["grasp", "--config", PRESET, "--lcm", url, "--out", str(tmp / "ctl"),
                      "--quiet", *sets], clog)
        _until(lambda: bus.last() is not None and bus.last().command_count >= 50,
               "50 commands applied", (driver, dlog), (ctl, clog))
        ctl.kill()
        ctl.wait(timeout=60)
        _until(lambda: not any(bus.last().motor_mode), "every motor idle", (driver, dlog))
        for kind in range(3):
            bus.lc.publish(bus.cmd, _malformed(10**12 + kind, kind).encode())
            _until(lambda: bus.last().malformed_command_count > kind, "malformed counted",
                   (driver, dlog))
        statuses = len(bus.status)
        _until(lambda: len(bus.status) > statuses + 30, "statuses after", (driver, dlog))
    finally:
        driver.send_signal(signal.SIGTERM)
        code = driver.wait(timeout=120)
        bus.running = False
    assert code == 0, dlog.read_text()
    return bus, json.loads((tmp / "driver" / "driver_metrics.json").read_text())["driver"]


def test_commands_and_status_flow_both_ways(smoke):
    bus, d = smoke
    assert len(bus.commands) >= 50 and all(list(c.mode) == [3] * 4 for c in bus.commands[:50])
    # Each status echoes the last command applied; how many a status period holds is
    # the host's pace, so: every echo is one of the controller's stamps, and some are.
    echoed = {s.last_command_utime for s in bus.status if s.command_count > 0}
    ours = {c.utime for c in bus.commands}
    assert echoed <= ours and len(echoed) >= 2, echoed
    assert d["commands_applied"] >= 50 and d["network"]["udp_sockets"], d


def test_a_killed_controller_leaves_every_motor_idle_in_the_drivers_time(smoke):
    bus, d = smoke
    timeout = load_config(PRESET).lcm.watchdog_timeout
    # At least the kill's trip: a controller stalled by a loaded host may trip it earlier.
    assert d["watchdog_trips"] >= 1 and d["idle_after_s"] is not None
    assert d["idle_after_s"] < 0.1, d               # the driver's simulated s
    assert d["idle_after_s"] >= timeout - 1e-9, d
    assert not any(bus.last().motor_mode)


def test_malformed_commands_are_counted_and_not_applied(smoke):
    bus, d = smoke
    assert d["malformed_commands"] == 3, d
    assert bus.last().command_count == d["commands_applied"]      # none applied after
    assert not any(bus.last().motor_mode) and not any(bus.last().motor_torque_nm)
