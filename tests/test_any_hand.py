"""A hand that is not a Barrett, written from bh_drake.hands.base.Hand alone
(tests/four_finger_hand.py: three fingers and a thumb, 12 joints): its sizes
come from its model, it runs joints with HOSM to the end from the command
line, and a hand that lacks a member or whose sizes do not fit is refused
when it is selected, in one line naming what is missing."""
import ast
import io
import json
import os
import re
import subprocess
import sys
import tokenize
from pathlib import Path

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant

import four_finger_hand as ffh
from bh_drake.config import ConfigError
from bh_drake.hands import hand
from bh_drake.hands.base import Finger, Hand
from bh_drake.load import load_config

ROOT = Path(__file__).resolve().parent.parent
FOUR = "tests.four_finger_hand:FourFingerHand"


@pytest.fixture
def on_path(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT))


def test_its_sizes_come_from_its_model(on_path):
    four = hand(FOUR)
    assert four.num_joints() == 12 and four.num_fingers() == 4 and four.num_actuators() == 12
    assert four.finger_joints()["thumb"] == (9, 10, 11)
    assert four.joint_roles() == (0, 1, 2) * 4
    assert four.effort_limit() == ffh.EFFORT
    q = np.full(12, 0.3)
    assert four.tip_centers(q).shape == (4, 3) and four.tip_jacobians(q).shape == (4, 3, 12)


def test_its_plant_tip_kinematics_match_a_hand_calculation(on_path):
    """The index finger bent by its proximal and distal joints alone (no
    spread): the tip centre moves in the finger's y-z plane by the two links'
    planar chain, and the Jacobian is that chain's derivative."""
    four = hand(FOUR)
    q = np.zeros(12)
    q[1], q[2] = 0.4, 0.7
    l1, l2 = ffh.LINKS
    x0, y0 = ffh.FINGERS[0][1:3]
    # Flexion about +x turns +z toward -y.
    want = np.array([x0, y0 - l1 * np.sin(0.4) - l2 * np.sin(1.1),
                     ffh.PALM_HEIGHT + l1 * np.cos(0.4) + l2 * np.cos(1.1)])
    assert np.allclose(four.tip_centers(q)[0], want, atol=1e-12)
    J = four.tip_jacobians(q)[0]
    assert np.allclose(J[:, 2], [0.0, -l2 * np.cos(1.1), -l2 * np.sin(1.1)], atol=1e-12)
    assert np.allclose(J[:, 3:], 0.0)        # the other fingers do not move it


def test_the_paper_hand_s_closed_forms_are_its_plant_s():
    paper = hand("paper")
    rng = np.random.default_rng(0)
    lo, hi = paper.joint_limits().T
    for q in rng.uniform(lo, hi, size=(5, 8)):
        assert np.allclose(paper.tip_centers(q), Hand.tip_centers(paper, q), atol=1e-12)
        assert np.allclose(paper.tip_jacobians(q), Hand.tip_jacobians(paper, q), atol=1e-12)


def test_the_four_finger_hand_runs_joints_with_hosm_to_the_end(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    p = subprocess.run([sys.executable, "-m", "bh_drake", "joints", "--out", str(tmp_path),
                        "--set", f"hand.model={FOUR}", "--set", "duration=1.5",
                        "--set", "joints.controllers=[hosm, ctc]", "--quiet"], cwd=ROOT,
                       env=env, capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stderr
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["status"] == {"hosm": "ok", "ctc": "ok"}
    assert metrics["controllers"]["hosm"]["final_error_rad"] < 1e-3
    assert metrics["controllers"]["hosm"]["final_error_rad"] \
        < metrics["controllers"]["ctc"]["final_error_rad"]
    log = np.load(tmp_path / "log.npz")
    assert log["hosm_q"].shape[1] == 12 and log["q_target"].shape == (12,)
    cfg = load_config()
    assert np.allclose(log["q_target"], np.tile(cfg.joints.target, 4))
    for fig in ("fig3_joint_q2_sp1.png", "fig4_joint_q3_sp2.png",
                "fig5_f3_torque_smc_vs_hosm.png"):
        assert (tmp_path / fig).stat().st_size > 0


class NoFingers(Hand):
    name = "no_fingers"

    def model_text(self):
        return ffh.sdf_text()


class GraspWithoutPlanner(ffh.FourFingerHand):
    experiments = ("joints", "grasp")


class WrongRoles(ffh.FourFingerHand):
    def joint_roles(self):
        return (0, 1, 2)


class NoSuchTip(ffh.FourFingerHand):
    def fingers(self):
        return (Finger("index", "index_nail_link", np.zeros(3), 0.01),)


@pytest.mark.parametrize("cls, said", [
    ("NoFingers", "a Hand that defines fingers()"),
    ("GraspWithoutPlanner", "a Hand that defines plan_grasp() (its experiments list grasp)"),
    ("WrongRoles", "joint_roles() of 12 entries, one per joint (it gives 3)"),
    ("NoSuchTip", "index_nail_link")])
def test_a_hand_that_lacks_a_member_is_refused_when_selected(on_path, cls, said):
    with pytest.raises(ConfigError) as e:
        hand(f"test_any_hand:{cls}")
    assert e.value.key == "hand.model" and said in str(e.value)
    assert "\n" not in str(e.value)


def test_a_missing_member_exits_2_with_one_line_before_anything_runs(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(ROOT / "tests")
    p = subprocess.run([sys.executable, "-m", "bh_drake", "joints", "--out", str(tmp_path),
                        "--set", "hand.model=test_any_hand:NoFingers"], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and "fingers()" in p.stderr
    assert not (tmp_path / "metrics.json").exists()


def test_the_controllers_plant_has_the_hand_s_joints(on_path):
    plant = MultibodyPlant(0.0)
    hand(FOUR).add_to_plant(plant)
    plant.Finalize()
    assert plant.num_velocities() == 12 and plant.num_actuators() == 12


def test_the_interface_is_four_jobs_and_the_model_is_a_leaf():
    """Hand is its model, its driver, its grasp planner and its experiments,
    each job's defaults in its own module of bh_drake.hand_interface; the model
    imports nothing of bh_drake but the actuator map (a leaf), and no module of
    the interface imports a hand: the interface sits below the builders that
    ask a hand, the hands above them."""
    import ast
    import inspect

    from bh_drake.hand_interface import model
    from bh_drake.hands import base

    jobs = [c.__module__ for c in Hand.__mro__[1:] if c.__module__.startswith("bh_drake")]
    assert jobs == ["bh_drake.hand_interface.model", "bh_drake.hand_interface.driving",
                    "bh_drake.hand_interface.grasping",
                    "bh_drake.hand_interface.hand_experiments"]
    own = {name for name in vars(Hand) if not name.startswith("__")}
    assert own <= {"check_interface", "_abc_impl"}, own
    imports = [n for n in ast.walk(ast.parse(inspect.getsource(model)))
               if isinstance(n, (ast.Import, ast.ImportFrom))]
    roots = {"." * n.level + (n.module or "") if isinstance(n, ast.ImportFrom) and n.level
             else (n.module if isinstance(n, ast.ImportFrom) else n.names[0].name).split(".")[0]
             for n in imports}
    assert roots <= {"__future__", "abc", "functools", "xml", "dataclasses", "numpy",
                     "pydrake", "..actuator_map"}, roots
    assert set(base.__all__) <= set(vars(base))
    hands_imported = [f"{p.name}:{n.lineno}"
                      for p in (ROOT / "bh_drake" / "hand_interface").glob("*.py")
                      for n in ast.walk(ast.parse(p.read_text()))
                      if isinstance(n, ast.ImportFrom) and "hands" in (n.module or "").split(".")]
    assert hands_imported == []


# A hand's name or part (case-insensitive), or the paper's hand's constant.
# The word "paper" alone names the publication (a claim, the `paper` preset of
# its gains, the default `hand.model`), so only the constant's spelling counts.
HAND_NAMES = re.compile(r"bh8|clutch|breakaway|barrett|allegro|(?-i:\bPAPER\b)", re.I)


def _code_lines_naming_a_hand(path: Path) -> list[int]:
    """Lines of ``path`` whose code tokens (strings included, comments and
    docstrings not) match HAND_NAMES."""
    src = path.read_text()
    docs = {line for n in ast.walk(ast.parse(src))
            if isinstance(n, ast.Expr) and isinstance(n.value, ast.Constant)
            and isinstance(n.value.value, str)
            for line in range(n.lineno, n.end_lineno + 1)}
    return sorted({t.start[0] for t in tokenize.generate_tokens(io.StringIO(src).readline)
                   if t.type != tokenize.COMMENT and t.start[0] not in docs
                   and HAND_NAMES.search(t.string)})


def test_no_code_outside_the_hands_names_a_hand():
    """Outside bh_drake/hands/ and the table of hands, no code line names a
    hand or a hand's part (issue 35): what differs between hands is asked of
    the hand. The rule itself is checked on a line it must catch."""
    pkg = ROOT / "bh_drake"
    table = pkg / "hand_interface" / "table.py"
    found = [f"{p.relative_to(pkg)}:{n}" for p in sorted(pkg.rglob("*.py"))
             if p.relative_to(pkg).parts[0] != "hands" and p != table
             for n in _code_lines_naming_a_hand(p)]
    assert found == []
    assert _code_lines_naming_a_hand(table)                       # the rule sees the table's names


def test_an_empty_object_size_is_the_hand_s_and_a_shape_it_has_none_of_is_refused(on_path):
    """object.size empty: the hand's object of the shape (Hand.object_sizes),
    the Allegro's its own, the Barretts' grasp_planning's; a hand without one
    for the shape is refused naming object.size, before anything is built."""
    from bh_drake.grasp_planning import DEFAULT_SIZES, object_size
    allegro = hand("allegro")
    assert object_size("box", [], allegro.object_sizes()) == (0.03, 0.03, 0.05)
    assert object_size("box", [0.04, 0.04, 0.06], allegro.object_sizes()) == (0.04, 0.04, 0.06)
    assert hand("paper").object_sizes() is DEFAULT_SIZES
    assert load_config("allegro", ["object.shape=cylinder"]).object.size == []

    class NoCylinder(ffh.FourFingerHand):
        def object_sizes(self):
            return {"sphere": [0.02]}

    ffh.NoCylinder = NoCylinder
    try:
        with pytest.raises(ConfigError, match=r"object\.size.*no cylinder of its own"):
            load_config(overrides=["hand.model=four_finger_hand:NoCylinder",
                                   "object.shape=cylinder"])
    finally:
        del ffh.NoCylinder
