"""The Allegro hand (bh_drake/hands/allegro/), written from the hand interface:
its model is its published facts, its tip kinematics match a hand
calculation, it starts inside its limits, and it runs joints with HOSM on
all 16 joints to the end from the command line."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant

from bh_drake.hands import hand
from bh_drake.hands.allegro import geometry as g
from bh_drake.models import generate_allegro_sdf as gen
from bh_drake.resources import model_text

ROOT = Path(__file__).resolve().parent.parent


def test_the_generator_writes_the_shipped_model():
    assert gen.sdf_text() == model_text("allegro.sdf")


def test_its_model_has_the_published_limits_masses_and_efforts():
    plant = MultibodyPlant(0.0)
    hand("allegro").add_to_plant(plant)
    plant.Finalize()
    for i, fact in enumerate(g.JOINTS):
        joint = plant.GetJointByName(f"joint_{i}")
        assert (joint.position_lower_limits()[0], joint.position_upper_limits()[0]) \
            == fact.limits
        assert joint.child_body().default_mass() == fact.mass
        assert plant.get_joint_actuator(plant.GetJointActuatorIndices()[i]).effort_limit() \
            == g.EFFORT_LIMIT
    assert plant.num_actuators() == 16 and plant.num_velocities() == 16


def test_a_finger_s_tip_matches_a_hand_calculation():
    """The middle finger (no base roll) flexed at its proximal joint by theta:
    its tip turns about y through the joint at 0.0007 + 0.0164 m above the
    palm link's origin (mounted at base_position)."""
    allegro = hand("allegro")
    theta = 0.7
    q = np.zeros(16)
    q[5] = theta
    base = allegro.base_position[2] + g.JOINTS[4].xyz[2] + g.JOINTS[5].xyz[2]
    reach = g.JOINTS[6].xyz[2] + g.JOINTS[7].xyz[2] + g.FINGER_TIP
    got = allegro.tip_centers(q)[1]
    assert np.allclose(got, [reach * np.sin(theta), 0.0, base + reach * np.cos(theta)],
                       atol=1e-12)
    J = allegro.tip_jacobians(q)[1]
    assert np.allclose(J[:, 5], [reach * np.cos(theta), 0.0, -reach * np.sin(theta)],
                       atol=1e-12)
    assert np.allclose(J[:, :4], 0.0) and np.allclose(J[:, 8:], 0.0)


def test_it_starts_inside_its_limits():
    """The thumb's rotation joint cannot be at 0 (its limits are [0.263,
    1.396] rad): the home posture and the plant's default put it at 0.263."""
    allegro = hand("allegro")
    home = allegro.home_positions()
    assert home[12] == g.JOINTS[12].limits[0] and np.count_nonzero(home) == 1
    plant = MultibodyPlant(0.0)
    allegro.add_to_plant(plant)
    plant.Finalize()
    assert np.array_equal(plant.GetPositions(plant.CreateDefaultContext()), home)


def test_the_allegro_runs_joints_with_hosm_on_its_16_joints(tmp_path):
    p = subprocess.run([sys.executable, "-m", "bh_drake", "joints", "--config", "allegro",
                        "--out", str(tmp_path), "--set", "duration=1.5",
                        "--set", "joints.controllers=[hosm, ctc]", "--quiet"], cwd=ROOT,
                       capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stderr
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["status"] == {"hosm": "ok", "ctc": "ok"}
    hosm, ctc = (metrics["controllers"][c] for c in ("hosm", "ctc"))
    assert hosm["final_error_rad"] < 1e-3 < ctc["final_error_rad"]
    assert hosm["saturated_fraction"] == 0.0
    log = np.load(tmp_path / "log.npz")
    assert log["hosm_q"].shape[1] == 16


def test_a_sphere_its_tips_cannot_open_from_is_refused_before_it_is_knocked_off(tmp_path):
    """A 60 mm sphere: the plan reaches around it with joints at its margin, but
    no pre-grasp pose opens from it by grasp.pregrasp_gap (run, it fell)."""
    p = subprocess.run([sys.executable, "-m", "bh_drake", "grasp", "--config", "allegro",
                        "--set", "object.size=[0.06]", "--out", str(tmp_path)], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 2, p.stderr[-2000:]
    line = p.stderr.strip()
    assert len(line.splitlines()) == 1 and "object.size=[0.06]" in line
    assert "grasp.pregrasp_gap" in line and not (tmp_path / "metrics.json").exists()


def test_a_lift_beyond_the_thumbs_reach_is_refused_in_one_line_naming_the_lift(tmp_path):
    p = subprocess.run([sys.executable, "-m", "bh_drake", "manipulate", "--config", "allegro",
                        "--set", "manipulation.lift=0.05", "--out", str(tmp_path)], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 2, p.stderr[-2000:]
    line = p.stderr.strip()
    assert len(line.splitlines()) == 1 and "manipulation.lift=0.05" in line
    assert "at most about" in line and not (tmp_path / "metrics.json").exists()


@pytest.mark.parametrize("objects", [
    (), ("object.shape=box",), ("object.shape=cylinder", "manipulation.roll=0.1"),
    pytest.param(("object.shape=cylinder",), marks=pytest.mark.xfail(strict=True, reason=(
        "issue 36: HOSM drops the 20 x 60 mm cylinder at the preset's 0.2 rad roll: the "
        "index slips along it near the roll's middle, then the thumb swings to its limit")))],
    ids=["sphere", "box", "cylinder_half_roll", "cylinder"])
def test_object_space_hosm_lifts_and_rolls_the_object_in_its_four_tips(tmp_path, objects):
    """To the end on the preset's motion (the cylinder at half its roll), its
    sphere, an upright box or an upright cylinder: the object tracked within
    the manipulation study's bounds, and really lifted and rolled (its pose at
    the motion's end against its pose when the motion began)."""
    from bh_drake.object_kinematics import quaternion_to_rotation, rotation_log
    sets = [a for kv in objects for a in ("--set", kv)]
    p = subprocess.run([sys.executable, "-m", "bh_drake", "manipulate", "--config", "allegro",
                        *sets, "--set", "manipulation.controllers=[hosm]", "--out",
                        str(tmp_path), "--quiet"], cwd=ROOT, capture_output=True, text=True,
                       timeout=1800)
    assert p.returncode == 0, p.stderr[-2000:]
    doc = json.loads((tmp_path / "metrics.json").read_text())
    m, c = doc["controllers"]["hosm"], doc["config"]["manipulation"]
    assert doc["status"]["hosm"] == "ok" and not m["object_dropped"], m
    assert m["pos_final_mm"] < 1.0 and m["ori_final_rad"] < 0.01, m
    log = np.load(tmp_path / "log.npz")
    t, x = log["hosm_t"], log["hosm_object_state"]
    start = np.searchsorted(t, doc["t_manipulate_s"])
    lift = x[-1, 6] - x[start, 6]
    roll = rotation_log(quaternion_to_rotation(x[-1, :4])
                        @ quaternion_to_rotation(x[start, :4]).T)
    assert abs(lift - c["lift"]) < 1e-3, lift
    np.testing.assert_allclose(roll, c["roll"] * np.array(c["roll_axis"]), atol=0.01)


def test_the_allegros_table_in_hands_md_is_what_the_code_measures_today():
    """docs/hands/allegro_claims.json (docs/hands.md's Allegro table) against a
    fresh run of its joints and LCM rows (a few seconds of simulated time each)."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("allegro_claims",
                                                  ROOT / "benchmarks/allegro_claims.py")
    claims = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(claims)
    stored = json.loads((ROOT / "docs/hands/allegro_claims.json").read_text())
    fresh = {"joints": claims.joints(stored["preset"]),
             "lcm": {"preset": stored["lcm"]["preset"],
                     "hosm": claims.over_lcm(stored["lcm"]["preset"])}}
    for part in ("joints", "lcm"):
        np.testing.assert_allclose(
            [x for law in fresh[part].values() if isinstance(law, dict) for x in law.values()],
            [x for law in stored[part].values() if isinstance(law, dict) for x in law.values()],
            rtol=1e-9)


def test_its_grasp_plan_puts_four_balanced_tips_on_the_sphere():
    from bh_drake.grasp_setup import make_grasp_setup
    from bh_drake.load import load_config
    cfg = load_config("allegro")
    setup = make_grasp_setup(cfg)
    plan, radius = setup.plan, setup.object_size[0]
    assert setup.object_size == (0.025,) and cfg.object.size == []      # the hand's sphere
    tips = hand("allegro").tip_centers(plan.q_touch)
    np.testing.assert_allclose(tips, plan.p_WT_touch, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(plan.p_WC - plan.p_WO, axis=1), radius,
                               atol=1e-9)
    np.testing.assert_allclose(plan.n_W.sum(axis=0), 0.0, atol=1e-7)   # balanced pushes
    np.testing.assert_allclose(plan.force_ratio, 1.0, rtol=1e-7)
    assert plan.friction_needed < 1e-7
    # The pedestal's top is the sphere's bottom (its base at the station's palm top).
    assert setup.pedestal_height > 0.0


def test_its_contact_stiffness_is_its_own_tips_not_the_paper_hands():
    """k = 2 sqrt(pi R E F / h) at F_d (a rigid sphere in a hydroelastic field;
    grasp_planning), with R the Allegro's 12 mm tip, h the sphere's radius."""
    from bh_drake.grasp_setup import make_grasp_setup
    from bh_drake.load import load_config
    cfg = load_config("allegro")
    setup, o = make_grasp_setup(cfg), cfg.object
    R, h, F = g.TIP_RADIUS, setup.object_size[0], setup.force_targets
    assert R == 0.012
    np.testing.assert_allclose(setup.stiffness_true,
                               2 * np.sqrt(np.pi * R * o.hydroelastic_modulus * F / h), rtol=1e-12)
    c = setup.force_coefficient_estimate          # F = c delta^2, c = pi R E / h x scale^2
    np.testing.assert_allclose(c * h / (np.pi * o.hydroelastic_modulus),
                               R * cfg.grasp.stiffness_scale ** 2, rtol=1e-12)


def _afim_grasp(tmp_path, overrides=()) -> dict:
    """AFIM's grasp metrics from the command line on the allegro preset (with
    ``overrides``), after checking it ran to the end, held the object, and
    held F_d within 5% with the hand alone holding it within 5 mm."""
    sets = [a for kv in overrides for a in ("--set", kv)]
    p = subprocess.run([sys.executable, "-m", "bh_drake", "grasp", "--config", "allegro",
                        *sets, "--set", "grasp.controllers=[afim]", "--out", str(tmp_path),
                        "--quiet"], cwd=ROOT, capture_output=True, text=True, timeout=1800)
    assert p.returncode == 0, p.stderr[-2000:]
    doc = json.loads((tmp_path / "metrics.json").read_text())
    m, f_d = doc["controllers"]["afim"], doc["config"]["grasp"]["desired_force"]
    assert doc["status"]["afim"] == "ok" and not m["object_dropped"], m
    assert m["force_ss_error_n"] < 0.05 * f_d and m["support_removed_drift_mm"] < 5.0, m
    return m


def test_the_allegro_grasps_a_sphere_with_afim_to_the_end(tmp_path):
    _afim_grasp(tmp_path)


CYLINDER = ["object.shape=cylinder"]      # the hand's: 20 mm x 60 mm (Hand.object_sizes)


def test_its_grasp_plan_puts_four_balanced_tips_on_an_upright_cylinder():
    """Every tip on the cylinder's side (its radius from the axis, clear of
    the ends), each push horizontal along its radius, the pushes and their
    moments balanced at equal magnitudes, the COM between the tips' heights."""
    from bh_drake.grasp_setup import make_grasp_setup
    from bh_drake.load import load_config
    cfg = load_config("allegro", CYLINDER)
    setup = make_grasp_setup(cfg)
    plan, (radius, length) = setup.plan, setup.object_size
    assert (radius, length) == (0.02, 0.06)
    d = plan.p_WC - plan.p_WO
    np.testing.assert_allclose(np.linalg.norm(d[:, :2], axis=1), radius, atol=1e-9)
    tip = hand("allegro").tip_radii()
    assert np.all(np.abs(d[:, 2]) <= length / 2 - tip + 1e-9)
    assert d[:, 2].min() < 0.0 < d[:, 2].max()
    np.testing.assert_allclose(plan.n_W[:, 2], 0.0, atol=1e-12)
    np.testing.assert_allclose(plan.n_W[:, :2], -d[:, :2] / radius, atol=1e-9)
    np.testing.assert_allclose(plan.force_ratio, 1.0, rtol=1e-7)
    assert plan.friction_needed < 1e-7            # no moment left for friction either
    # Its pushes span the plane (not two pinches along one line).
    assert np.linalg.svd(plan.n_W[:, :2].T, compute_uv=False).min() > 0.5


@pytest.mark.parametrize("shape, size, said", [
    ("cylinder", "[0.025,0.1]", "[0.025, 0.1]"),        # held below its COM, or beyond reach
    ("box", "[0.06,0.06,0.05]", "[0.06, 0.06, 0.05]")])  # its fingers do not reach around
def test_an_object_it_cannot_hold_or_reach_is_refused_naming_its_size(tmp_path, shape, size,
                                                                     said):
    p = subprocess.run([sys.executable, "-m", "bh_drake", "grasp", "--config", "allegro",
                        "--set", f"object.shape={shape}", "--set", f"object.size={size}",
                        "--out", str(tmp_path / "out")], cwd=ROOT, capture_output=True,
                       text=True, timeout=300)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2 and len(lines) == 1 and f"object.size={said}" in lines[0]
    assert not (tmp_path / "out").exists()


def test_the_allegro_grasps_an_upright_cylinder_with_afim_to_the_end(tmp_path):
    m = _afim_grasp(tmp_path, CYLINDER)
    assert m["contact_slip_mm"] < 2.0 and m["object_rotation_deg"] < 2.0, m


BOX = ["object.shape=box"]      # the hand's: 30 mm x 30 mm x 50 mm (Hand.object_sizes)


def test_its_box_plan_puts_each_tip_on_a_side_face_with_its_links_clear():
    """Each tip sphere touching its face (BOX_FACES) near the face's vertical
    midline and inside its top and bottom edges, each push into its face, the
    pairs opposed at equal magnitudes; at the touch no link is within
    BOX_CLEARANCE of the box (signed distances on a plant of both), and on the
    approach (through its via pose) no link and no tip enters it."""
    from bh_drake.grasp_setup import make_grasp_setup
    from bh_drake.hands.allegro.box_grasp import (BOX_CENTRING, BOX_CLEARANCE, BOX_FACES,
                                                  BoxScene)
    from bh_drake.load import load_config
    cfg = load_config("allegro", BOX)
    setup, h = make_grasp_setup(cfg), hand("allegro")
    plan, size = setup.plan, setup.object_size
    assert size == (0.03, 0.03, 0.05)
    half, tip = np.array(size) / 2, h.fingers()[0].tip_radius
    names = [f.name for f in h.fingers()]
    N = np.array([BOX_FACES[f] for f in names], float)
    r = plan.p_WT_touch - plan.p_WO
    np.testing.assert_allclose(np.sum(r * N, axis=1), np.abs(N) @ half + tip, atol=1e-5)
    assert np.all(np.abs(np.sum(r * (1 - np.abs(N)) * [1, 1, 0], axis=1)) <= BOX_CENTRING + 1e-5)
    assert np.all(np.abs(r[:, 2]) <= half[2] - tip + 1e-5)
    np.testing.assert_allclose(plan.n_W, -N)
    np.testing.assert_allclose(plan.force_ratio, 1.0, rtol=1e-7)
    scene = BoxScene(h, size)
    assert scene.link_clearance(plan.q_touch, plan.p_WO) >= BOX_CLEARANCE - 1e-6
    assert len(plan.approach_via) == 1
    poses = plan.approach(h.home_positions())
    for a, b in zip(poses[:-1], poses[1:]):
        for s in np.linspace(0, 1, 41):
            q = (1 - s) * a + s * b
            assert min(scene.link_clearance(q, plan.p_WO), scene.tip_clearance(q, plan.p_WO)) > 0


def test_the_allegro_grasps_an_upright_box_with_afim_to_the_end(tmp_path):
    m = _afim_grasp(tmp_path, BOX)
    assert m["contact_slip_mm"] < 2.0 and m["object_rotation_deg"] < 2.0, m

