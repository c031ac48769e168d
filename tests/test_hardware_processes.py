"""driver-sim and the controller as two processes over loopback UDP multicast
(ttl=0), on the preset for the hardware path (configs/bh8_280_lcm.yaml). Each
test's channels are its own, so a run elsewhere on the host is not heard.

These run in real time (a few seconds each); what they assert is the
outcome (the grip, the watchdog's idle, the object held) and that the loop
figures are reported; the loop rate is asserted within 5% of the asked rate,
as the issue asks; docs/hardware.md has the measured figures."""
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
import numpy as np
import pytest

from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.hands.bh8_280.lcmtypes import bh8_status
from bh_drake.load import load_config

ROOT = Path(__file__).resolve().parent.parent
PRESET = "bh8_280_lcm"
# make test runs these alone (pyproject.toml's marker): a driver beside other jobs on
# 2 cores does not keep real time.
pytestmark = pytest.mark.realtime


def _channels():
    """(URL, --set overrides naming channels of their own, their tag)."""
    tag = uuid.uuid4().hex[:8].upper()
    url = f"udpm://239.255.76.67:{7700 + os.getpid() % 200}?ttl=0"
    return url, ["--set", f"lcm.command_channel=CMD_{tag}", "--set",
                 f"lcm.status_channel=STATUS_{tag}"], tag


@pytest.fixture
def link():
    return _channels()


def _start(args, log: Path):
    return subprocess.Popen([sys.executable, "-m", "bh_drake", *args], cwd=ROOT,
                            stdout=log.open("w"), stderr=subprocess.STDOUT)


def _driver(url, sets, out: Path):
    proc = _start(["driver-sim", "--config", PRESET, "--lcm", url, "--duration", "60",
                   "--out", str(out), *sets], out.parent / "driver.txt")
    deadline = time.time() + 60
    while "driver-sim:" not in (out.parent / "driver.txt").read_text():
        assert proc.poll() is None and time.time() < deadline, \
            (out.parent / "driver.txt").read_text()
        time.sleep(0.1)
    return proc


def _stop(proc):
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=60) == 0


def _kept_real_time(driver: dict, least: float = 0.8, most_lost: float = 1.0) -> None:
    """The driver kept (nearly) real time while the controller ran: otherwise
    what follows is the host's load, not the loop's (other jobs on the cores;
    docs/hardware.md). Paced, the commanded driver takes 0.65-0.75 s of CPU per
    simulated second on a quiet host (docs/hardware.md's run table). The bounds
    leave room: on 2026-12-22 AFIM held F_d within 5% in every run with the
    driver at 0.85 of real time or more, and in one at 0.70 with 1.6 s lost
    under a busy core."""
    rate, lost = driver["realtime_rate_commanded"], driver["time_lost_commanded_s"]
    assert rate is not None and rate >= least and lost < most_lost, (
        f"the host did not keep real time: while commanded the driver ran at {rate} of it "
        f"and lost {lost} s (load average {os.getloadavg()[0]:.1f})")


@pytest.fixture(scope="module")
def afim_run(tmp_path_factory):
    """One grasp (AFIM) by a controller process against driver-sim: (the
    driver's metrics, the controller's AFIM metrics)."""
    tmp = tmp_path_factory.mktemp("afim")
    url, sets, tag = _channels()
    driver = _driver(url, sets, tmp / "driver")
    try:
        ctl = _start(["grasp", "--config", PRESET, "--lcm", url, "--out",
                      str(tmp / "ctl"), "--quiet", *sets], tmp / "ctl.txt")
        assert ctl.wait(timeout=120) == 0, (tmp / "ctl.txt").read_text()
        time.sleep(0.5)                  # the watchdog idles the motors; the gears hold
    finally:
        _stop(driver)
    d = json.loads((tmp / "driver" / "driver_metrics.json").read_text())["driver"]
    m = json.loads((tmp / "ctl" / "metrics.json").read_text())["controllers"]["afim"]
    return d, m


def test_the_controller_loops_at_300_hz_over_lcm_and_reports_its_timing(afim_run):
    d, m = afim_run
    assert m["loop_rate_hz"] == pytest.approx(300.0, rel=0.05), m
    for key in ("jitter_p50_ms", "jitter_p99_ms", "deadline_misses", "round_trip_p50_ms"):
        assert np.isfinite(m[key]), key
    assert m["jitter_p50_ms"] <= m["jitter_p99_ms"] and m["round_trips"] > 100, m
    assert d["malformed_commands"] == 0 and d["commands_applied"] > 500
    assert d["network"]["udp_sockets"], "its sockets are recorded"


def test_afim_holds_f_d_within_5_percent_over_lcm(afim_run):
    d, m = afim_run
    _kept_real_time(d)
    assert m["force_ss_error_rel"] <= 0.05, m
    assert d["object_displacement_mm"] < 5.0, d          # still held by the worm gears


class _Listener:
    """A third process's view of the channels: when each command and status
    arrived (wall s), the status's motor modes, and the driver's clock (s)
    since its first command."""

    def __init__(self, url, tag):
        self.lc, self.commands, self.status = lcm.LCM(url), [], []
        self.first_command_utime, self.driver_s = None, 0.0
        self.lc.subscribe(f"CMD_{tag}", lambda c, d: self.commands.append(time.time()))
        self.lc.subscribe(f"STATUS_{tag}", self._on_status)
        self.running = True
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _on_status(self, channel, data):
        msg = bh8_status.decode(data)
        self.status.append((time.time(), tuple(msg.motor_mode)))
        if self.first_command_utime is None and msg.command_count > 0:
            self.first_command_utime = msg.utime
        if self.first_command_utime is not None:
            self.driver_s = (msg.utime - self.first_command_utime) * 1e-6

    def _spin(self):
        while self.running:
            self.lc.handle_timeout(10)


@pytest.fixture(scope="module")
def killed_run(tmp_path_factory):
    """A grasp whose controller is killed once the support is gone: (the
    listener, the driver's metrics, its log, the config)."""
    tmp = tmp_path_factory.mktemp("killed")
    url, sets, tag = _channels()
    setup = make_grasp_setup(load_config(PRESET))
    cfg = load_config(PRESET)
    kill_after = setup.withdraw_start(False) + cfg.grasp.withdraw_time + 0.4   # unsupported
    listener = _Listener(url, tag)
    driver = _driver(url, sets, tmp / "driver")
    try:
        ctl = _start(["grasp", "--config", PRESET, "--lcm", url, "--out",
                      str(tmp / "ctl"), "--quiet", *sets], tmp / "ctl.txt")
        deadline = time.time() + 90
        # On the driver's clock: a driver behind the wall clock has not withdrawn the
        # support yet when the wall clock says it has.
        while listener.driver_s < kill_after:
            assert ctl.poll() is None and time.time() < deadline, \
                (tmp / "ctl.txt").read_text()
            time.sleep(0.01)
        ctl.kill()
        ctl.wait(timeout=10)
        time.sleep(1.0)
    finally:
        _stop(driver)
        listener.running = False
    d = json.loads((tmp / "driver" / "driver_metrics.json").read_text())["driver"]
    return listener, d, np.load(tmp / "driver" / "driver_log.npz"), cfg


def test_killing_the_controller_idles_every_motor_within_100_ms(killed_run):
    listener, d, _, _ = killed_run
    _kept_real_time(d, least=0.5, most_lost=2.0)   # the watchdog's 20 ms need no more
    t_last = listener.commands[-1]
    idle = [t for t, modes in listener.status if t > t_last and all(m == 0 for m in modes)]
    assert idle and idle[0] - t_last < 0.1, (idle[:1], t_last)
    assert d["idle_after_s"] is not None and d["idle_after_s"] < 0.1


def test_the_worm_gears_hold_the_object_once_the_controller_is_killed(killed_run):
    _, d, log, cfg = killed_run
    _kept_real_time(d, least=0.5, most_lost=2.0)     # the grip that held it first
    t, p = log["t"], log["object_state"][:, 4:7]
    k = np.searchsorted(t, d["last_command_s"])
    assert log["pedestal_state"][-1, 0] < -0.9 * cfg.grasp.withdraw_depth   # no support
    assert np.linalg.norm(p[-1] - p[k]) < 2e-3, (p[k], p[-1])    # held since the kill
    assert d["object_displacement_mm"] < 5.0, d      # in the grip, not lying where it fell


def test_hosm_tracks_the_joint_targets_over_lcm(link, tmp_path):
    url, sets, _ = link
    driver = _driver(url, [*sets, "--world", "free"], tmp_path / "driver")
    try:
        ctl = _start(["joints", "--config", PRESET, "--lcm", url, "--out",
                      str(tmp_path / "ctl"), "--quiet", *sets], tmp_path / "ctl.txt")
        assert ctl.wait(timeout=120) == 0, (tmp_path / "ctl.txt").read_text()
    finally:
        _stop(driver)
    _kept_real_time(json.loads((tmp_path / "driver" / "driver_metrics.json").read_text())
                    ["driver"])
    m = json.loads((tmp_path / "ctl" / "metrics.json").read_text())["controllers"]["hosm"]
    assert m["final_error_rad"] <= 0.01, m           # the claim: it ends at its targets
    assert m["loop_rate_hz"] == pytest.approx(300.0, rel=0.05), m
