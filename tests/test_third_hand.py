"""A third hand through the public interface only (tests/third_hand.py): the
BH8-280's transmission on longer fingers, its SDF generated in the test,
selected by a dotted hand.model. It runs joints and a grasp with AFIM to the
end, from the command line, and its numbers are its own."""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bh_drake.grasp_setup import plan_for
from bh_drake.hands import hand
from bh_drake.hands.bh8_280 import grasp as coupled
from bh_drake.load import load_config

ROOT = Path(__file__).resolve().parent.parent
THIRD = "tests.third_hand:LongFingerHand"
GRASP = [f"hand.model={THIRD}", "grasp.hold_controller=none", "grasp.controllers=[afim]"]


def cli(*args):
    # python -m puts the working directory (the repository) first on sys.path,
    # so tests.third_hand imports as a user's own module would.
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    return subprocess.run([sys.executable, "-m", "bh_drake", *args, "--quiet"], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=600)


@pytest.fixture
def on_path(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT))


def test_the_third_hand_plans_its_own_grasp(on_path):
    """Its longer fingers meet the box higher up than the BH8-280's."""
    cfg = load_config(overrides=GRASP + ["grasp.desired_force=1"])
    third, bh8 = hand(THIRD), hand("bh8_280")
    assert third.geometry.l_prox == 0.080 and third.num_actuators() == 4
    q = np.array([0.0, 1.0, 1 / 3, 0.0, 1.0, 1 / 3, 1.0, 1 / 3])
    assert np.linalg.norm(third.tip_centers(q) - bh8.tip_centers(q)) > 0.01
    plan, height = plan_for(cfg)
    plan8, height8 = plan_for(load_config(overrides=["hand.model=bh8_280",
                                                     "grasp.desired_force=1"]))
    assert plan.p_WO[2] > plan8.p_WO[2] + 0.01 and height > height8


def test_the_third_hand_runs_joints_and_an_afim_grasp_to_the_end(on_path, tmp_path):
    p = cli("joints", "--out", str(tmp_path / "joints"), "--set", f"hand.model={THIRD}",
            "--set", "duration=1.5", "--set", "joints.controllers=[hosm, ctc]")
    assert p.returncode == 0, p.stderr
    joints = json.loads((tmp_path / "joints" / "metrics.json").read_text())
    assert joints["status"] == {"hosm": "ok", "ctc": "ok"}
    assert joints["controllers"]["hosm"]["final_error_rad"] < 1e-3
    # A grip its clutches carry (bh8_280 grasp.max_clutch_force on its own plan).
    cfg = load_config(overrides=GRASP + ["grasp.desired_force=1"])
    force = np.floor(100 * coupled.max_clutch_force(hand(THIRD), cfg, plan_for(cfg)[0])) / 100
    p = cli("grasp", "--out", str(tmp_path / "grasp"), *sum((["--set", s] for s in GRASP), []),
            "--set", f"grasp.desired_force={force}")
    assert p.returncode == 0, p.stderr
    doc = json.loads((tmp_path / "grasp" / "metrics.json").read_text())
    m = doc["controllers"]["afim"]
    assert doc["status"] == {"afim": "ok"} and doc["config"]["hand"]["model"] == THIRD
    assert m["force_ss_error_n"] < 0.02 * force and not m["object_dropped"], m
    assert doc["object_position_m"][2] > 0.14       # its own plan, not the BH8-280's
