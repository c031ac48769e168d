"""The Allegro hand over LCM with Drake's own messages (lcmt_allegro_command /
lcmt_allegro_status on ALLEGRO_COMMAND / ALLEGRO_STATUS, torque mode): its
driver's rules (those of the BH8-280's: malformed commands counted and never
applied, the watchdog), and the joints experiment driving it in lockstep.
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


def test_what_the_allegro_does_not_run_over_lcm_is_refused_in_one_line(tmp_path, capsys):
    assert main(["grasp", "--config", PRESET, "--lcm", "memq://", "--out",
                 str(tmp_path / "g")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "hand.model" in err[0] and "grasp" in err[0], err
    assert main(["driver-sim", "--config", PRESET, "--out", str(tmp_path / "d")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "hand.model" in err[0], err
    assert not (tmp_path / "g").exists() and not (tmp_path / "d").exists()
