"""The Allegro hand over LCM with Drake's own messages (lcmt_allegro_command /
lcmt_allegro_status on ALLEGRO_COMMAND / ALLEGRO_STATUS, torque mode): its
driver's rules (those of the BH8-280's: malformed commands counted and never
applied, the watchdog), and the joints and grasp experiments driving it in
lockstep, the fingertip forces as Drake's lcmt_scope beside the status.
Every assertion is on simulated time."""
import json

import numpy as np
import pytest
from drake import lcmt_allegro_command, lcmt_allegro_status
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator

from bh_drake.cli import main
from bh_drake.hands import hand
from bh_drake.hands.allegro import geometry as g
from bh_drake.hardware.driver_sim import build_driver
from bh_drake.hardware.interface import hand_lcm
from bh_drake.load import load_config

N = g.NUM_JOINTS
PRESET = "allegro_lcm"
SHORT = ["--set", "duration=2.0"]       # s: the targets reached 1.5 s after the ramp


class _Driver:
    """The Allegro's driver alone (world free) on memq://, stepped without a clock."""

    def __init__(self, overrides=()):
        self.cfg = load_config(PRESET, list(overrides))
        self.wiring = hand_lcm(self.cfg)
        self.lcm = DrakeLcm("memq://")
        self.dd = build_driver(self.cfg, self.lcm, "free")
        self.status = []
        self.lcm.Subscribe(self.wiring.status_channel(self.cfg),
                           lambda data: self.status.append(lcmt_allegro_status.decode(data)))
        self.sim = Simulator(self.dd.diagram)
        self.sim.Initialize()
        self.utime = 0

    def send(self, torque=None, position=None):
        self.utime += 1000
        msg = lcmt_allegro_command()
        msg.utime = self.utime
        msg.joint_torque = [] if torque is None else list(torque)
        msg.joint_position = [] if position is None else list(position)
        msg.num_torques, msg.num_joints = len(msg.joint_torque), len(msg.joint_position)
        self.lcm.Publish(self.wiring.command_channel(self.cfg), msg.encode())

    def advance(self, dt: float):
        self.sim.AdvanceTo(self.sim.get_context().get_time() + dt)
        self.lcm.HandleSubscriptions(0)

    def port(self, name: str) -> np.ndarray:
        rx = self.dd.receiver
        return rx.GetOutputPort(name).Eval(rx.GetMyContextFromRoot(self.sim.get_context()))

    def q(self) -> np.ndarray:
        plant, station = self.dd.station.plant, self.dd.station
        return plant.GetPositions(plant.GetMyContextFromRoot(self.sim.get_context()),
                                  station.hand).copy()


def test_drakes_channels_and_the_message_order_is_the_plants():
    cfg = load_config(PRESET)
    wiring = hand_lcm(cfg)
    assert (wiring.command_channel(cfg), wiring.status_channel(cfg)) == \
        ("ALLEGRO_COMMAND", "ALLEGRO_STATUS")
    assert wiring.command_channel(load_config(PRESET, ["lcm.command_channel=MINE"])) == "MINE"
    # The message's joint k is the plant's joint k and actuator k (B = I).
    from pydrake.multibody.plant import MultibodyPlant
    plant = MultibodyPlant(0.001)
    hand("allegro").add_to_plant(plant)
    plant.Finalize()
    assert plant.num_actuators() == plant.num_positions() == N
    for k in range(N):
        joint = plant.get_joint_actuator(plant.GetJointActuatorIndices()[k]).joint()
        assert joint.position_start() == k


def test_torque_mode_applies_and_malformed_commands_are_counted_not_applied():
    d = _Driver()
    good = np.linspace(-0.05, 0.05, N)
    d.send(torque=good)
    d.advance(0.003)
    np.testing.assert_allclose(d.port("motor_torque"), good)
    bad = [dict(torque=good[:-1]),                                   # 15 torques
           dict(torque=np.r_[good[:-1], np.nan]),                    # NaN
           dict(torque=np.r_[good[:-1], 2 * g.EFFORT_LIMIT]),        # beyond 0.7 N m
           dict(position=np.zeros(N - 2))]                           # 14 positions
    for kwargs in bad:
        d.send(**kwargs)
        d.advance(0.003)
        np.testing.assert_allclose(d.port("motor_torque"), good)     # nothing applied
    book = d.port("bookkeeping")
    assert book[1] == 1 and book[2] == len(bad)                      # applied, malformed
    s = d.status[-1]
    assert s.num_joints == N and np.allclose(s.joint_torque_commanded, good)


def test_the_watchdog_idles_every_motor_within_its_timeout():
    d = _Driver()
    timeout = d.cfg.lcm.watchdog_timeout
    for _ in range(5):
        d.send(torque=np.full(N, 0.05))
        d.advance(0.003)
    assert np.all(d.port("motor_mode") != 0)
    d.advance(timeout - 0.005)                                       # within the timeout
    assert np.all(d.port("motor_mode") != 0)
    d.advance(0.01)                                                  # past it
    assert np.all(d.port("motor_mode") == 0) and d.port("bookkeeping")[3] == 1
    np.testing.assert_array_equal(d.port("motor_torque"), np.zeros(N))
    assert np.allclose(d.status[-1].joint_torque_commanded, 0.0)


def test_position_mode_servos_the_joints():
    d = _Driver(["disturbance.amplitude=0"])    # its 2 Hz torque moves a servoed joint
    target = hand("allegro").home_positions() + 0.3
    for _ in range(300):
        d.send(position=target)
        d.advance(0.003)
    s = d.status[-1]
    assert d.sim.get_context().get_time() - s.utime * 1e-6 < 1.0 / d.cfg.lcm.status_rate
    np.testing.assert_allclose(s.joint_position_measured, d.q(), atol=1e-3)   # the plant's
    assert np.abs(s.joint_velocity_estimated).max() < 0.05                    # at rest
    # kp 0.5 N m/rad without gravity compensation: the thumb's two last joints,
    # which carry most of its weight off the vertical, sag by up to 0.1 rad.
    np.testing.assert_allclose(s.joint_position_measured, target, atol=0.1)
    np.testing.assert_allclose(d.status[-1].joint_position_commanded, target)


@pytest.fixture(scope="module")
def joints(tmp_path_factory):
    """HOSM's joint tracking in lockstep with the driver, by the command line."""
    out = tmp_path_factory.mktemp("allegro_joints")
    assert main(["joints", "--config", PRESET, "--lcm", "memq://", "--out", str(out),
                 "--quiet", *SHORT]) == 0
    return out, json.loads((out / "metrics.json").read_text())


def test_hosm_tracks_the_allegros_16_joints_over_lcm(joints):
    _, doc = joints
    m, d = doc["controllers"]["hosm"], doc["over_lcm"]["driver"]
    assert m["final_error_rad"] <= 0.03, m
    period = 1.0 / doc["config"]["lcm"]["control_rate"]
    assert d["malformed_commands"] == 0
    assert d["commands_applied"] == round(d["last_command_s"] / period), d   # none lost
    assert d["watchdog_trips"] == 1 and d["idle_after_s"] < 0.1, d           # its end: idle
    assert m["round_trips"] == 0          # Drake's status echoes no command: not measured


def test_the_allegro_in_lockstep_is_deterministic(joints, tmp_path):
    out, doc = joints
    assert main(["joints", "--config", PRESET, "--lcm", "memq://", "--out", str(tmp_path),
                 "--quiet", *SHORT]) == 0
    again = json.loads((tmp_path / "metrics.json").read_text())
    assert json.dumps(again["controllers"]) == json.dumps(doc["controllers"])
    a, b = np.load(out / "log.npz"), np.load(tmp_path / "log.npz")
    np.testing.assert_array_equal(a["state"], b["state"])


@pytest.fixture(scope="module")
def grasp(tmp_path_factory):
    """AFIM's grip of the preset's sphere in lockstep with the driver, by the
    command line: the tip forces reach the controller beside the status."""
    out = tmp_path_factory.mktemp("allegro_grasp")
    assert main(["grasp", "--config", PRESET, "--lcm", "memq://", "--out", str(out),
                 "--quiet"]) == 0
    return out, json.loads((out / "metrics.json").read_text())


def test_the_controller_reads_the_drivers_tip_forces_over_lcm(grasp):
    """lcmt_scope on ALLEGRO_TIP_FORCES: at every control instant the forces the
    grip reads are the driver's station's at that instant, bit for bit."""
    out, doc = grasp
    c, d = np.load(out / "log.npz"), np.load(out / "driver_log.npz")
    i = np.searchsorted(d["t"], c["t"] - 1e-9)
    np.testing.assert_array_equal(d["t"][i], c["t"])
    fc = c["normal_forces"]
    touched = np.any(fc != 0.0, axis=1)
    assert touched.sum() > 0.5 * len(fc)               # the grip's forces, not zeros
    np.testing.assert_array_equal(fc[touched], d["normal_forces"][i][touched])
    assert hand_lcm(load_config(PRESET)).sensor_channel(load_config(PRESET)) \
        == "ALLEGRO_TIP_FORCES"


def test_afim_holds_the_sphere_over_lcm_until_its_motors_idle(grasp):
    """The sphere stays in the grip while commanded (the pedestal withdrawn at
    t_withdraw); once the controller stops, the idle motors hold nothing (the
    Allegro has no gear that holds, unlike the BH8-280) and it falls."""
    _, doc = grasp
    m, d = doc["controllers"]["afim"], doc["over_lcm"]["driver"]
    assert d["malformed_commands"] == 0 and d["commands_applied"] > 1000, d
    assert d["object_displacement_at_last_command_mm"] < 5.0, d
    assert d["object_displacement_mm"] > d["object_displacement_at_last_command_mm"] + 10.0, d
    assert m["force_ss_error_rel"] < 0.5, m              # a grip, not the touch's zeros


def test_at_the_plants_rate_afim_over_lcm_holds_f_d_within_5_percent(tmp_path):
    """At 1 kHz (the in-process loop's, the plant's step) AFIM holds F_d as in
    process; at the preset's 300 Hz the Allegro's light fingers swing (docs/hands.md)."""
    assert main(["grasp", "--config", PRESET, "--lcm", "memq://", "--out", str(tmp_path),
                 "--quiet", "--set", "lcm.control_rate=1000", "--set",
                 "lcm.status_rate=1000"]) == 0
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert doc["controllers"]["afim"]["force_ss_error_rel"] <= 0.05, doc["controllers"]
    assert doc["over_lcm"]["driver"]["object_displacement_at_last_command_mm"] < 5.0
