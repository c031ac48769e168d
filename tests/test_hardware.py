"""The BH8-280 over LCM (bh_drake.hardware, docs/hardware.md): the messages as
lcm-gen writes them, the URL kept on the host, the driver's refusal of
malformed commands and its watchdog (in one process, over LCM's in-memory
transport: deterministic), and the sampled, delayed loop of the study. The
two-process runs over loopback UDP are in tests/test_hardware_processes.py."""
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from bh_drake import docs
from bh_drake.cli import main
from bh_drake.config import ConfigError, to_dict
from bh_drake.experiments.joints import simulate_joint_controller
from bh_drake.hands.bh8_280 import lcmtypes
from bh_drake.hands.bh8_280.lcmtypes import bh8_command, bh8_status
from bh_drake.hardware.driver_sim import _Monitor, build_driver
from bh_drake.hardware.interface import hand_lcm
from bh_drake.hardware.network import DEFAULT_URL, check_url
from bh_drake.hardware.report import hardware_blocks, study_block
from bh_drake.sampled_station import AddSampledStation, loop_adder
from bh_drake.scenario import Scenario
from bh_drake.hardware.timing import loop_metrics, round_trip_metrics
from bh_drake.load import load_config

LCMTYPES = Path(lcmtypes.__file__).parent
ROOT = Path(__file__).resolve().parent.parent


def test_the_generated_python_is_what_lcm_gen_writes(tmp_path):
    """Regenerating the messages from their .lcm sources changes nothing."""
    lcm_gen = shutil.which("lcm-gen", path=str(Path(sys.executable).parent)) \
        or shutil.which("lcm-gen")
    assert lcm_gen, "lcm-gen ships in the lcm wheel (bin/lcm-gen)"
    sources = sorted(LCMTYPES.glob("*.lcm"))
    assert [p.stem for p in sources] == ["bh8_command", "bh8_status"]
    subprocess.run([lcm_gen, "-p", "--ppath", str(tmp_path), *map(str, sources)], check=True)
    for src in sources:
        fresh = (tmp_path / f"{src.stem}.py").read_text()
        assert fresh == (LCMTYPES / f"{src.stem}.py").read_text(), src.stem


def test_every_field_names_its_unit_or_is_a_count():
    units = ("_rad", "_rad_per_s", "_nm", "_n", "utime", "mode", "engaged", "_count")
    for msg in (bh8_command, bh8_status):
        for field in msg.__slots__:
            assert field.endswith(units) or field == "utime", (msg.__name__, field)


def test_the_default_url_stays_on_the_host_and_ttl_above_0_needs_allow_network():
    check_url(DEFAULT_URL, allow_network=False)
    check_url("udpm://239.255.76.67:7667?ttl=1", allow_network=True)
    for url in ("udpm://239.255.76.67:7667?ttl=1", "udpm://239.255.76.67:7667?ttl=32"):
        with pytest.raises(ConfigError, match="--allow-network"):
            check_url(url, allow_network=False)
    with pytest.raises(ConfigError, match="--lcm"):
        check_url("tcpq://localhost:7700", allow_network=True)


@pytest.mark.parametrize("argv", [["driver-sim"], ["grasp", "--config", "bh8_280"],
                                  ["joints", "--config", "bh8_280"]])
def test_the_cli_refuses_ttl_above_0_in_one_line(argv, tmp_path, capsys):
    code = main([*argv, "--lcm", "udpm://239.255.76.67:7667?ttl=1", "--out", str(tmp_path)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert "--lcm" in err[0] and "ttl=1" in err[0] and "--allow-network" in err[0]
    assert not list(tmp_path.iterdir())


def test_a_hand_without_an_lcm_driver_is_refused(tmp_path, capsys):
    assert main(["driver-sim", "--config", "paper", "--out", str(tmp_path)]) == 2
    assert "hand.model" in capsys.readouterr().err


class _Driver:
    """The driver's diagram on LCM's in-memory transport, stepped without a clock."""

    def __init__(self, overrides=()):
        self.cfg = load_config("bh8_280_lcm", list(overrides))
        self.lcm = DrakeLcm("memq://")
        self.dd = build_driver(self.cfg, self.lcm)
        self.status = []
        self.lcm.Subscribe(hand_lcm(self.cfg).status_channel(self.cfg),
                           lambda data: self.status.append(bh8_status.decode(data)))
        self.sim = Simulator(self.dd.diagram)
        station = self.dd.station.system
        station.GetInputPort("pedestal_desired_state").FixValue(
            station.GetMyContextFromRoot(self.sim.get_mutable_context()), np.zeros(2))
        self.sim.set_monitor(lambda c: self.dd.station.after_step(c))
        self.sim.Initialize()
        self.utime = 0

    def send(self, mode=(3, 3, 3, 3), torque=(0.0, 0.02, 0.02, 0.02)):
        self.utime += 1000
        msg = bh8_command()
        msg.utime, msg.mode, msg.motor_torque_nm = self.utime, list(mode), list(torque)
        self.lcm.Publish(hand_lcm(self.cfg).command_channel(self.cfg), msg.encode())

    def advance(self, dt: float):
        self.sim.AdvanceTo(self.sim.get_context().get_time() + dt)
        self.lcm.HandleSubscriptions(0)

    def port(self, name: str) -> np.ndarray:
        rx = self.dd.receiver
        return rx.GetOutputPort(name).Eval(rx.GetMyContextFromRoot(self.sim.get_context()))


def test_the_driver_monitor_works_once_per_plant_step():
    """The driver's monitor runs the clutch sync (after_step) once at each plant
    step: the status publishes between steps, and an AdvanceTo ending on a step,
    call the monitor again, and only add a lag record."""
    cfg = load_config("bh8_280_lcm")
    dd = build_driver(cfg, DrakeLcm("memq://"))
    times, sync = [], dd.station.after_step
    object.__setattr__(dd.station, "after_step",
                       lambda context: (times.append(context.get_time()), sync(context)))
    monitor = _Monitor(dd, cfg)
    sim = Simulator(dd.diagram)
    sim.set_monitor(monitor)
    station = dd.station.system
    station.GetInputPort("pedestal_desired_state").FixValue(
        station.GetMyContextFromRoot(sim.get_mutable_context()), np.zeros(2))
    sim.Initialize()
    for _ in range(10):     # 0.03 is reached twice: the step, and 0.02 + 3/300 an ulp past it
        sim.AdvanceTo(sim.get_context().get_time() + (0.005 if len(times) < 20 else 1 / 300))
    assert np.round(np.array(times) / cfg.plant.time_step).tolist() == list(range(41))
    assert len(monitor.lags) > len(times) + 8        # the publishes between steps too


def test_malformed_commands_are_counted_and_not_applied():
    d = _Driver()
    d.send(torque=(0.0, 0.02, 0.03, 0.04))
    d.advance(0.005)
    good = d.port("motor_torque").copy()
    np.testing.assert_allclose(good, [0.0, 0.02, 0.03, 0.04])
    bad = [dict(mode=(3, 3, 7, 3)),                                 # no such mode
           dict(torque=(0.0, float("nan"), 0.02, 0.02)),            # NaN
           dict(torque=(0.0, 0.02, 10.0, 0.02)),                    # beyond the 3 N m limit
           dict(mode=(1, 3, 3, 3), torque=(0.0, float("inf"), 0.0, 0.0))]
    for kwargs in bad:              # within the watchdog's time (malformed ones do not count)
        d.send(**kwargs)
        d.advance(0.003)
        np.testing.assert_array_equal(d.port("motor_torque"), good)   # nothing applied
    book = d.port("bookkeeping")
    assert book[1] == 1 and book[2] == len(bad)          # applied, malformed
    status = d.status[-1]
    assert status.command_count == 1 and status.malformed_command_count == len(bad)
    assert list(status.motor_mode) == [3, 3, 3, 3]
    np.testing.assert_allclose(status.motor_torque_nm, good)


def test_the_watchdog_idles_every_motor_and_the_worm_gears_hold():
    d = _Driver()
    timeout = d.cfg.lcm.watchdog_timeout
    for _ in range(10):
        d.send(torque=(0.0, 0.3, 0.3, 0.3))
        d.advance(0.005)
    assert list(d.status[-1].motor_mode) == [3, 3, 3, 3]
    t_last = d.sim.get_context().get_time()
    d.advance(timeout - 0.006)                              # still within the timeout
    assert np.all(d.port("motor_mode") == 3)
    d.advance(0.012)                                        # past it
    assert np.all(d.port("motor_mode") == 0) and d.port("bookkeeping")[3] == 1
    idle = [s for s in d.status if s.utime and all(m == 0 for m in s.motor_mode)]
    assert idle and np.allclose(idle[-1].motor_torque_nm, 0.0)
    assert d.sim.get_context().get_time() - t_last < 0.1
    plant = d.dd.station.plant
    pc = plant.GetMyContextFromRoot(d.sim.get_context())
    q_idle = plant.GetPositions(pc, d.dd.station.hand).copy()
    assert q_idle[1] > 0.01                                 # the fingers had closed
    d.advance(0.2)                                          # gravity, disturbance: held
    np.testing.assert_allclose(plant.GetPositions(pc, d.dd.station.hand), q_idle, atol=1e-9)


def test_position_and_velocity_modes_servo_the_motors():
    d = _Driver(["lcm.position_kd=0.5"])
    for _ in range(200):
        msg = bh8_command()
        d.utime += 1000
        msg.utime, msg.mode = d.utime, [1, 1, 1, 2]
        msg.motor_position_rad = [0.3, 0.5, 0.5, 0.0]
        msg.motor_velocity_rad_per_s = [0.0, 0.0, 0.0, 0.5]
        d.lcm.Publish(hand_lcm(d.cfg).command_channel(d.cfg), msg.encode())
        d.advance(0.005)
    w = np.asarray(d.status[-1].motor_position_rad)
    np.testing.assert_allclose(w[:3], [0.3, 0.5, 0.5], atol=0.05)
    assert d.status[-1].joint_velocity_rad_per_s[6] > 0.1     # F3 closing at its rate


def test_the_sampled_station_holds_the_measurements_and_delays_the_command():
    cfg = load_config("bh8_280", [])
    b = DiagramBuilder()
    s = AddSampledStation(b, cfg, None, None, period=0.005, delay=0.003)
    step = b.AddSystem(ConstantVectorSource(np.array([0.0, 0.2, 0.0, 0.0])))
    b.Connect(step.get_output_port(), s.torque_input())
    held = LogVectorOutput(s.port("hand_state"), b, 0.001)
    true = LogVectorOutput(s.log_port("hand_state"), b, 0.001)
    diagram = b.Build()
    sim = Simulator(diagram)
    sim.set_monitor(lambda c: s.after_step(c))
    sim.AdvanceTo(0.03)
    ctx = sim.get_context()
    t, qt = true.FindLog(ctx).sample_times(), true.FindLog(ctx).data()[8 + 1]
    qh = held.FindLog(ctx).data()[8 + 1]
    moved = t[np.nonzero(np.abs(qt) > 1e-9)[0][0]]
    assert moved >= 0.003 - 1e-9                     # the command arrives 3 ms late
    assert len(set(np.round(qh[t < 0.02], 12))) <= 5   # held: one value per 5 ms


def test_loop_and_round_trip_metrics():
    ticks = [(k / 300, 100.0 + k / 300 + (0.002 if k == 50 else 0.0)) for k in range(301)]
    m = loop_metrics(ticks, 1 / 300)
    assert m["loop_rate_hz"] == pytest.approx(300, rel=1e-3)
    assert m["jitter_p99_ms"] > m["jitter_p50_ms"] and m["deadline_misses"] == 0
    late = loop_metrics([(k / 300, k / 300 + (0.01 if k > 100 else 0)) for k in range(200)],
                        1 / 300)
    assert late["deadline_misses"] == 99
    # Commands stamped with the controller's time (us), sent at wall 100 + t; the
    # second status echoing a command, and one echoing an unknown stamp, are ignored.
    sent = {0: 100.0, 10_000: 100.01}.get
    rt = round_trip_metrics([(100.004, 0), (100.006, 0), (100.0133, 10_000), (100.02, 5)],
                            sent)
    assert rt["round_trips"] == 2
    assert rt["round_trip_p50_ms"] == pytest.approx(3.65, abs=1e-6)


def test_the_lcm_preset_is_the_bh8_280_preset_retuned_with_point_contact():
    a, b = to_dict(load_config("bh8_280_lcm")), to_dict(load_config("bh8_280"))
    flat = {}
    for key in ("plant", "impedance", "joint_hosm"):
        flat.update({f"{key}.{k}": (a[key][k], b[key][k]) for k in a[key]
                     if a[key][k] != b[key][k]})
    assert flat == {"plant.contact_model": ("point", "hydroelastic_with_fallback"),
                    "impedance.mass": (5.0, 0.5), "joint_hosm.alpha_max": (3000.0, 3e4),
                    "joint_hosm.adapt_rate": (0.0, 3e4)}
    assert a["grasp"]["desired_force"] == 1.2 and b["grasp"]["desired_force"] == 1.8
    assert {k for k in a["grasp"] if a["grasp"][k] != b["grasp"][k]} == {"desired_force"}
    assert {k for k in a if a[k] != b[k]} == {"preset", "plant", "impedance", "joint_hosm",
                                               "grasp"}


def test_hardware_md_is_what_its_json_renders(monkeypatch):
    monkeypatch.chdir(ROOT)
    text = docs.HARDWARE_MD.read_text()
    assert text == docs.apply_blocks(text, hardware_blocks())
    assert "http" not in text                         # no links outside the repository


def test_the_map_names_where_each_claim_breaks():
    def row(controller, p, d, holds):
        return {"config": "c", "experiment": "grasp", "controller": controller,
                "period_ms": p, "delay_ms": d, "holds": holds, "force_ss_error_rel": 0.01,
                "object_dropped": not holds}
    doc = {"configs": ["c"], "periods_ms": [1.0, 5.0], "delays_ms": [0.0, 3.0],
           "rows": [row("afim", 1.0, 0.0, True), row("afim", 1.0, 3.0, True),
                    row("afim", 5.0, 0.0, True), row("afim", 5.0, 3.0, False),
                    *(row("imc", p, d, False) for p in (1.0, 5.0) for d in (0.0, 3.0))]}
    text = study_block(doc)
    afim, imc = text.split("**grasp imc**")
    assert "Fails in 1 of 4 cells (period/delay, ms): 5/3." in afim
    assert "**fails** (dropped)" in afim and "the baseline itself" not in afim
    assert "Fails in 4 of 4 cells" in imc and "the baseline itself" in imc


@pytest.mark.parametrize("override, key", [
    ("loop.delay=0.0015", "loop.delay"),            # not a whole number of 1 ms steps
    ("loop.period=0.0005", "loop.period"),          # under the plant's step
    ("loop.period=-0.005", "loop.period")])
def test_a_loop_the_plant_cannot_run_is_refused_in_one_line(override, key, tmp_path, capsys):
    assert main(["grasp", "--config", "bh8_280", "--set", override,
                 "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and key in err[0] and "allowed" in err[0], err
    assert not (tmp_path / "out").exists()               # refused before any simulation


def test_a_loop_is_refused_over_lcm(tmp_path, capsys):
    code = main(["grasp", "--config", "bh8_280_lcm", "--set", "loop.period=0.005", "--lcm",
                 "udpm://239.255.76.67:7667?ttl=0", "--out", str(tmp_path)])
    assert code == 2 and "loop.period" in capsys.readouterr().err


def test_the_default_loop_builds_the_experiments_own_diagram():
    cfg = load_config("bh8_280", [])
    assert loop_adder(cfg) is None
    delayed = Scenario.of(load_config("bh8_280", ["loop.delay=0.003"]))
    assert loop_adder(delayed) is not None
    assert delayed.control_step == delayed.cfg.plant.time_step == cfg.plant.time_step  # T = step
    assert delayed.controllers_config() is delayed.cfg           # no copy: nothing differs
    sampled = Scenario.of(load_config("bh8_280", ["loop.period=0.005"]))
    assert sampled.control_step == 0.005 and sampled.cfg.plant.time_step == cfg.plant.time_step
    # A user's factory is given its step as plant.time_step (a copy), the run's config not.
    assert sampled.controllers_config().plant.time_step == 0.005


def test_a_loop_in_the_config_is_the_sampled_station(tmp_path):
    """cfg.loop runs the experiment behind AddSampledStation: HOSM's joints
    at a 5 ms period with 5 ms of delay track worse than at the plant's step."""
    base = load_config("bh8_280", ["duration=1.0"])
    fast = simulate_joint_controller(base, "hosm")
    slow = simulate_joint_controller(
        load_config("bh8_280", ["duration=1.0", "loop.period=0.005", "loop.delay=0.005"]),
        "hosm")
    assert slow.status.ok and fast.status.ok
    assert slow.metrics["rms_error_rad"] > 1.5 * fast.metrics["rms_error_rad"], \
        (slow.metrics, fast.metrics)
