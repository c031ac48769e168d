"""The hardware path in lockstep (bh_drake.hardware.lockstep): driver-sim and
the controller in one process on LCM's in-memory transport, advanced one
control period at a time. Every assertion is on simulated time: the same run
gives the same bits at any host speed. The claims are the ones the two-process
runs made in real time (docs/hardware.md lists each beside its old form); the
loop's real-time figures (rate, jitter, real-time fraction) are
benchmarks/lcm_loop.py's."""
import json

import numpy as np
import pytest

from bh_drake.cli import main
from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.hands.bh8_280.lcmtypes import bh8_command
from bh_drake.hardware.control import grasp_over_lcm
from bh_drake.hardware.interface import hand_lcm
from bh_drake.hardware.lockstep import LockstepPace
from bh_drake.load import load_config

PRESET = "bh8_280_lcm"


def _cli(out, *args) -> dict:
    assert main(["grasp", "--config", PRESET, "--lcm", "memq://", "--out", str(out),
                 "--quiet", *args]) == 0
    return json.loads((out / "metrics.json").read_text())


@pytest.fixture(scope="module")
def afim(tmp_path_factory):
    """The grasp (AFIM) in lockstep, by the command line: metrics.json."""
    return _cli(tmp_path_factory.mktemp("afim"))


def test_afim_holds_f_d_within_5_percent_over_lcm(afim):
    m, d = afim["controllers"]["afim"], afim["over_lcm"]["driver"]
    assert m["force_ss_error_rel"] <= 0.05, m
    assert d["object_displacement_mm"] < 5.0, d          # still held by the worm gears
    assert d["malformed_commands"] == 0 and d["commands_applied"] > 500, d


def test_the_loop_is_one_control_period_and_its_commands_are_all_heard(afim):
    """Each command is echoed by the next status: the round trip is one control
    period of simulated time, and the driver applied a command every period,
    from the first (t = 0) to the controller's last: none was lost."""
    m, d = afim["controllers"]["afim"], afim["over_lcm"]["driver"]
    period = 1.0 / afim["config"]["lcm"]["control_rate"]
    assert m["round_trip_p50_ms"] == pytest.approx(period * 1e3, abs=2e-3)
    assert m["round_trip_max_ms"] == pytest.approx(period * 1e3, abs=2e-3)
    # The first, stamped 0, taken at the driver's first command sample after it.
    assert d["first_command_s"] == load_config(PRESET).plant.time_step
    # Commands at 0, T, ..., nT; the driver's log samples at its status instants,
    # before that instant's update, so it sees the last applied at (n + 1) T.
    assert d["commands_applied"] == round(d["last_command_s"] / period), d
    assert afim["over_lcm"]["network"]["udp_sockets"] == []      # nothing left the process


def test_lockstep_is_deterministic(afim, tmp_path):
    again = _cli(tmp_path / "again")
    assert again["controllers"] == afim["controllers"]
    assert again["over_lcm"] == afim["over_lcm"]


def test_hosm_tracks_the_joint_targets_over_lcm(tmp_path):
    assert main(["joints", "--config", PRESET, "--lcm", "memq://", "--out", str(tmp_path),
                 "--quiet"]) == 0
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert doc["controllers"]["hosm"]["final_error_rad"] <= 0.01, doc["controllers"]
    assert doc["over_lcm"]["driver"]["malformed_commands"] == 0


@pytest.fixture(scope="module")
def killed(tmp_path_factory):
    """A grasp whose controller stops (as if killed) once the support is gone:
    (metrics.json, the driver's log, the config, the instant it stopped)."""
    cfg = load_config(PRESET)
    setup = make_grasp_setup(cfg)
    stop = setup.withdraw_start(False) + cfg.grasp.withdraw_time + 0.4    # unsupported
    out = tmp_path_factory.mktemp("killed")
    doc = _cli(out, "--stop-at", f"{stop!r}")
    return doc, np.load(out / "driver_log.npz"), cfg, stop


def test_killing_the_controller_idles_every_motor_within_100_ms(killed):
    doc, log, cfg, stop = killed
    d = doc["over_lcm"]["driver"]
    period = 1.0 / cfg.lcm.control_rate         # the log sees a command a status late
    assert stop < d["last_command_s"] <= stop + period + 1e-9 and d["watchdog_trips"] == 1, d
    assert d["idle_after_s"] is not None and d["idle_after_s"] < 0.1, d
    idle = np.all(log["motor_mode"] == 0, axis=1)
    after = log["t"] >= d["last_command_s"] + d["idle_after_s"]
    commanded = (log["t"] > d["first_command_s"]) & (log["t"] < d["last_command_s"])
    assert idle[after].all() and not idle[commanded].any()
    assert np.allclose(log["motor_torque"][after], 0.0)


def test_the_worm_gears_hold_the_object_once_the_controller_is_killed(killed):
    doc, log, cfg, _ = killed
    d = doc["over_lcm"]["driver"]
    t, p = log["t"], log["object_state"][:, 4:7]
    k = np.searchsorted(t, d["last_command_s"])
    assert t[-1] - t[k] >= 0.4                                      # it had time to fall
    assert log["pedestal_state"][-1, 0] < -0.9 * cfg.grasp.withdraw_depth   # no support
    assert np.linalg.norm(p[-1] - p[k]) < 2e-3, (p[k], p[-1])      # held since the kill
    assert d["object_displacement_mm"] < 5.0, d      # in the grip, not lying where it fell


def _malformed():
    """Commands the driver must refuse: an unknown mode, NaN, a torque past the
    effort limit, inf in position mode."""
    bad = []
    for mode, torque in (((3, 3, 7, 3), (0.0, 0.1, 0.1, 0.1)),
                         ((3, 3, 3, 3), (0.0, float("nan"), 0.1, 0.1)),
                         ((3, 3, 3, 3), (0.0, 0.1, 10.0, 0.1)),
                         ((1, 3, 3, 3), (0.0, float("inf"), 0.0, 0.0))):
        msg = bh8_command()
        msg.mode, msg.motor_torque_nm = list(mode), list(torque)
        bad.append(msg)
    return bad


def test_malformed_commands_on_the_bus_are_counted_and_never_applied(tmp_path):
    """Malformed commands published on the controller's channel mid-grasp (each
    in a period of its own, after the controller's) are each counted, none is
    applied: every motor stays in torque mode with finite torques within the
    limit, and AFIM still holds F_d."""
    cfg = load_config(PRESET)
    bad, sent = _malformed(), []
    at = {round(t / (1 / cfg.lcm.control_rate)): m for t, m in zip((1.5, 1.8, 2.1, 2.4), bad)}

    def inject(t, lcm):
        msg = at.get(round(t * cfg.lcm.control_rate))
        if msg is not None and msg not in sent:
            msg.utime = round(t * 1e6) + 1           # its own stamp, not the controller's
            lcm.Publish(hand_lcm(cfg).command_channel(cfg), msg.encode())
            sent.append(msg)
    m = grasp_over_lcm(cfg, LockstepPace(cfg, "grasp", each_period=inject), tmp_path)["afim"]
    d = json.loads((tmp_path / "metrics.json").read_text())["over_lcm"]["driver"]
    log = np.load(tmp_path / "driver_log.npz")
    assert len(sent) == len(bad) and d["malformed_commands"] == len(bad), d
    commanded = log["t"] <= d["last_command_s"]
    assert np.all(log["motor_mode"][commanded & (log["t"] > 0)] == 3)
    assert np.isfinite(log["motor_torque"]).all()
    assert np.abs(log["motor_torque"]).max() <= 3.0
    assert m["force_ss_error_rel"] <= 0.05, m


def test_lockstep_and_its_flags_are_refused_where_they_do_not_apply(tmp_path, capsys):
    for argv, key in ((["driver-sim", "--lcm", "memq://"], "--lcm"),
                      (["grasp", "--config", PRESET, "--lcm", "udpm://239.255.76.67:7667?ttl=0",
                        "--stop-at", "1"], "--stop-at"),
                      (["grasp", "--config", PRESET, "--lcm", "udpm://239.255.76.67:7667?ttl=1",
                        "--stop-at", "1"], "--allow-network")):
        assert main([*argv, "--out", str(tmp_path / "out")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and key in err[0], err
        assert not (tmp_path / "out").exists()
