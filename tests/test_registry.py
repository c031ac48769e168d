"""The controller registry: a user's controller by dotted path runs in the same
experiment as the built-in ones, and a bad one is refused before simulating."""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pd_controller
import pytest
from pydrake.systems.controllers import PidController
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from bh_drake import registry
from bh_drake.config import ConfigError
from bh_drake.load import load_config
from bh_drake.diagrams import AddJointReference
from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.hands import hand_of
from bh_drake.plant import make_controller_plant
from bh_drake.metrics import joint_metrics
from bh_drake.simulation import simulate
from bh_drake.station import AddHandStation
from bh_drake.trajectories import quintic_rise

ROOT = Path(__file__).resolve().parent.parent
PLUGIN = "pd_controller:make_pd"
SHORT = ["duration=1.0", "joints.ramp_time=0.3"]


def cli(*args, cwd=ROOT):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "tests"))
    return subprocess.run([sys.executable, "-m", "bh_drake", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)


def reference_metrics(cfg):
    """The same plant under Drake's own PidController (ki = 0) with the plug-in's
    gains: an independent computation of what the plug-in must produce."""
    builder = DiagramBuilder()
    station = AddHandStation(builder, cfg)
    q_target = hand_of(cfg).joint_targets(cfg)[1]
    traj = quintic_rise(np.zeros(8), q_target, cfg.joints.ramp_time, cfg.duration + 1.0)
    ref, _ = AddJointReference(builder, "joint_reference", traj)
    pid = builder.AddSystem(PidController(np.full(8, pd_controller.KP), np.zeros(8),
                                          np.full(8, pd_controller.KD)))
    builder.Connect(station.port("hand_state"), pid.get_input_port_estimated_state())
    builder.Connect(ref, pid.get_input_port_desired_state())
    builder.Connect(pid.get_output_port_control(), station.torque_input())
    logs = [LogVectorOutput(p, builder, cfg.plant.time_step) for p in
            (station.port("hand_state"), ref, pid.get_output_port_control())]
    diagram = builder.Build()
    res = simulate(diagram, cfg.duration, station)
    x, xd, tau = (lg.FindLog(res.context) for lg in logs)
    return joint_metrics(x.sample_times(), x.data().T[:, :8], q_target, xd.data().T[:, :8],
                         tau.data().T)


def test_a_user_controller_runs_beside_the_built_in_ones(tmp_path):
    p = cli("joints", "--out", str(tmp_path), *sum((["--set", s] for s in SHORT), []),
            "--set", f"joints.controllers=[hosm, {PLUGIN}]")
    assert p.returncode == 0, p.stderr
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert list(doc["controllers"]) == ["hosm", PLUGIN]
    assert PLUGIN in p.stdout                          # in the console table
    ref = reference_metrics(load_config(overrides=SHORT))
    got = doc["controllers"][PLUGIN]
    for key, value in ref.items():
        assert got[key] == pytest.approx(value, rel=1e-9, abs=1e-12), key
    # A PD without a model tracks far worse than the HOSM: the numbers are its own.
    assert got["final_error_rad"] > 10 * doc["controllers"]["hosm"]["final_error_rad"]
    assert (tmp_path / "fig3_joint_q2_sp1.png").exists()


@pytest.mark.parametrize("name,words", [
    ("no_such_module:make", "importable"),
    ("pd_controller:no_such_factory", "callable"),
    ("pd_controller:make_wrong_ports", "desired_state"),
    ("pd_controller:make_pd_two_arguments", "factory(controller_plant, cfg, setup)"),
    ("nope", "dotted path"),
])
def test_a_bad_controller_is_refused_with_one_line(tmp_path, name, words):
    p = cli("joints", "--out", str(tmp_path / "out"), "--set", f"joints.controllers=[{name}]")
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "joints.controllers" in lines[0] and name in lines[0], p.stderr
    assert words in lines[0] and "Traceback" not in p.stderr
    assert not (tmp_path / "out").exists()


def test_every_registry_entry_has_its_space_ports():
    cfg = load_config()
    plant = make_controller_plant(cfg)
    setup = make_grasp_setup(cfg)
    for space, entries in registry.REGISTRY.items():
        for name, e in entries.items():
            assert e.paper_name and e.description, (space, name)
            assert registry.port_problem(e.factory(plant, cfg, setup), space,
                                          hand_of(cfg)) == "", \
                (space, name)


def test_a_controller_needing_one_actuator_per_joint_is_refused_on_the_motors():
    with pytest.raises(ConfigError, match="ctc_integral needs one actuator per joint"):
        load_config("bh8_280", ["joints.controllers=[hosm, ctc_integral]"])
    assert load_config(None, ["joints.controllers=[ctc_integral]"]).joints.controllers == \
        ["ctc_integral"]
