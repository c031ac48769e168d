"""A two-finger gripper written from the hand interface alone (tests/gripper_hand.py:
two fingers of two joints facing each other, its SDF generated there, its own
planner and nothing else): it runs joints with HOSM and grasps a box with
AFIM to the end from the command line by dotted path, on the interface's
plant-based defaults (tip kinematics, the fingertip IK reference, the
contact-torque Jacobians, the grip checks)."""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.hands import hand
from bh_drake.load import load_config

ROOT = Path(__file__).resolve().parent.parent
GRIPPER = "tests.gripper_hand:GripperHand"
# The paper's joint targets close the two fingers into each other; these keep them apart.
TARGET = "joints.target=[0.0, 0.2, 0.3]"


@pytest.fixture
def on_path(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT))


def _cli(*args, out: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    p = subprocess.run([sys.executable, "-m", "bh_drake", *args, "--set",
                        f"hand.model={GRIPPER}", "--out", str(out), "--quiet"],
                       capture_output=True, text=True, cwd=ROOT, env=env, timeout=1800)
    assert p.returncode == 0, p.stderr[-3000:]
    return json.loads((out / "metrics.json").read_text())


def test_the_gripper_grasps_a_box_with_afim_to_the_end(tmp_path):
    doc = _cli("grasp", "--set", "grasp.controllers=[afim, imc]", "--set",
               "grasp.hold_controller=none", out=tmp_path)
    afim, imc = doc["controllers"]["afim"], doc["controllers"]["imc"]
    f_d = doc["config"]["grasp"]["desired_force"]
    assert doc["status"] == {"afim": "ok", "imc": "ok"}
    assert afim["force_ss_error_n"] < 0.01 * f_d, afim
    assert afim["force_ss_error_n"] < imc["force_ss_error_n"], (afim, imc)
    assert not afim["object_dropped"] and afim["support_removed_drift_mm"] < 20.0, afim
    assert (tmp_path / "fig8_normal_forces_afim_vs_imc.png").exists()


def test_the_gripper_tracks_its_joints_with_hosm(tmp_path):
    doc = _cli("joints", "--set", TARGET, "--set", "joints.controllers=[hosm]", out=tmp_path)
    assert doc["controllers"]["hosm"]["final_error_rad"] < 2e-3, doc["controllers"]


def test_its_plan_and_the_plant_based_fingertip_reference_put_the_tips_on_target(on_path):
    """At X_r = 0 the reference's joints put each tip-sphere centre where the
    plan touches; at X_r = d each tip moves d along its push direction."""
    from bh_drake.systems.plant_fingertip_reference import PlantFingertipReference
    gripper = hand(GRIPPER)
    cfg = load_config(None, [f"hand.model={GRIPPER}"])
    plan = make_grasp_setup(cfg).plan
    assert plan.p_WC.shape == (2, 3) and plan.force_ratio.tolist() == [1.0, 1.0]
    ref = PlantFingertipReference(gripper.tip_centers, gripper.tip_jacobians, plan.q_touch,
                                  plan.p_WT_touch, plan.n_W, (-0.02, 0.01),
                                  gripper.joint_limits())
    for d in (np.zeros(2), np.array([0.004, -0.006])):
        q = ref.solve(d)
        np.testing.assert_allclose(gripper.tip_centers(q),
                                   plan.p_WT_touch + d[:, None] * plan.n_W, atol=1e-9)
