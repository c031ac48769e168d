"""Grasp force control (Fig 8): AFIM vs the fair IMC (X_d at the model's
penetration) and the paper's reading (X_d at the surface), on the diagram's
logged outputs; holding the object once its support is withdrawn."""
import json

import numpy as np
import pytest

from bh_drake.load import load_config
from bh_drake.experiments.grasp import simulate_grasp

CASES = {
    "default_box": [],
    "sphere": ["object.shape=sphere"],
    "cylinder_stiff": ["object.shape=cylinder", "object.hydroelastic_modulus=1e7"],
    "soft_heavy_box": ["object.hydroelastic_modulus=1e5", "object.mass=0.3"],
    "sphere_low_force_low_friction": ["object.shape=sphere", "grasp.desired_force=2",
                                      "object.friction=0.5"],
    "stiffness_estimate_x2": ["grasp.stiffness_scale=2"],
}


@pytest.fixture(scope="module", params=list(CASES))
def grasp_runs(request):
    cfg = load_config(overrides=CASES[request.param])
    return request.param, cfg, {m: simulate_grasp(cfg, m) for m in ("afim", "imc")}


def test_runs_complete_and_hold_the_object(grasp_runs):
    name, cfg, runs = grasp_runs
    for mode, run in runs.items():
        assert run.status.ok, (name, mode, run.status.message)
        assert run.metrics["object_dropped"] is False
        assert all(np.isfinite(v) for v in run.metrics.values()), (name, mode, run.metrics)


def test_afim_tracks_every_finger_within_1_percent_and_beats_the_fair_imc(grasp_runs):
    """Each finger against its own target (1:1:2 for the two-against-one box)."""
    name, cfg, runs = grasp_runs
    afim, imc = runs["afim"].metrics, runs["imc"].metrics
    assert afim["force_ss_error_n"] < 0.01 * cfg.grasp.desired_force, name
    assert afim["force_ss_error_n"] < imc["force_ss_error_n"], name


def test_the_papers_imc_keeps_the_steady_state_error_of_plain_impedance():
    """imc_surface (X_d at the nominal surface, the paper's reading), default box:
    F = F_d k / (k + K_I) at best; worse than the fair IMC, far worse than AFIM."""
    cfg = load_config()
    surface = simulate_grasp(cfg, "imc_surface").metrics["force_ss_error_n"]
    assert surface > 0.03 * cfg.grasp.desired_force
    assert surface > simulate_grasp(cfg, "imc").metrics["force_ss_error_n"]


def test_afim_grip_stays_inside_the_friction_cone(grasp_runs):
    name, cfg, runs = grasp_runs
    assert runs["afim"].metrics["min_friction_margin_n"] > 0, name


def test_the_object_is_still_on_its_support_and_without_it(grasp_runs):
    """The hold: drift under 0.2 mm while the pedestal carries it; under 1 mm
    from the pedestal's withdrawal to the end (the hand alone holds it)."""
    name, cfg, runs = grasp_runs
    m = runs["afim"].metrics
    assert m["object_drift_mm"] < 0.2, (name, m)
    assert m["support_removed_drift_mm"] < 1.0, (name, m)
    run = runs["afim"]
    assert run.pedestal_state[-1, 0] == pytest.approx(-cfg.grasp.withdraw_depth, abs=1e-3)


def test_actuators_stay_within_their_effort_limits(grasp_runs):
    name, cfg, runs = grasp_runs
    for mode, run in runs.items():
        assert 0 < run.metrics["peak_torque_nm"] <= 3.0 + 1e-12, (name, mode)


def test_contact_normals_are_the_planned_ones(grasp_runs):
    """The sensor's geometric normals agree with the plan's push directions."""
    name, cfg, runs = grasp_runs
    run = runs["afim"]
    late = run.t > run.t[-1] - 0.5
    n_meas = run.contact_normals[late].mean(axis=0)
    n_meas /= np.linalg.norm(n_meas, axis=1, keepdims=True)
    cos = np.sum(n_meas * run.setup.plan.n_W, axis=1)
    assert np.all(cos > np.cos(np.radians(10))), (name, cos)


BAD = [
    ("grasp.desired_force=0", "grasp.desired_force"),
    ("grasp.desired_force=-3", "grasp.desired_force"),
    ("object.friction=0", "object.friction"),
    ("object.friction=-0.2", "object.friction"),
    ("object.shape=cone", "object.shape"),
    ("object.mass=0", "object.mass"),
    ("object.mass=-1", "object.mass"),
    ("object.size=[0.3, 0.3, 0.3]", "object.size"),       # wider than the hand spans
    ("grasp.desired_force=60", "grasp.desired_force"),    # beyond the effort limits
    ("object.mass=1e-5", "object.mass"),                  # contact faster than the step
    ("object.hydroelastic_modulus=1e11", "object.hydroelastic_modulus"),
    ("grasp.geometry=radial", "grasp.geometry"),          # not a box's
]


@pytest.mark.parametrize("setting,key", BAD, ids=[b[0] for b in BAD])
def test_bad_grasp_input_exits_2_with_one_line(cli, tmp_path, setting, key):
    p = cli("grasp", "--out", str(tmp_path / "out"), "--set", setting, timeout=120)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and "Traceback" not in p.stderr, p.stderr
    assert "allowed" in lines[0]
    assert not (tmp_path / "out").exists()


def test_a_pinch_needs_friction_a_two_against_one_does_not(cli, tmp_path):
    """mu = 0.5 is too little for the pinch (F3's push rides on F1's and F2's
    friction) and is refused there; the two-against-one grasp needs none."""
    p = cli("grasp", "--out", str(tmp_path / "out"), "--set", "grasp.geometry=pinch",
            "--set", "object.friction=0.5", timeout=120)
    assert p.returncode == 2 and "object.friction" in p.stderr, p.stderr
    from bh_drake.grasp_setup import make_grasp_setup
    setup = make_grasp_setup(load_config(overrides=["object.friction=0.5"]))
    assert setup.plan.geometry == "two_against_one" and setup.plan.friction_needed < 1e-9
    np.testing.assert_allclose(setup.force_targets, [10.0, 10.0, 20.0])


def test_a_dropped_object_stops_the_run_and_keeps_its_outputs(cli, tmp_path):
    """A drop threshold of 0.2 mm trips during the grasp: the run stops there."""
    p = cli("grasp", "--out", str(tmp_path), "--set", "grasp.drop_distance=0.0002",
            "--set", "grasp.controllers=[afim]")
    assert p.returncode == 1, p.stderr
    assert "object dropped" in p.stderr and "at t=" in p.stderr
    doc = json.loads((tmp_path / "metrics.json").read_text())
    assert doc["controllers"]["afim"]["object_dropped"] is True
    assert doc["status"]["afim"].startswith("object dropped")
    log = np.load(tmp_path / "log.npz")
    t = log["afim_t"]
    assert 0 < t[-1] < 5.5                           # stopped before the end
    assert (tmp_path / "fig8_normal_forces_afim_vs_imc.png").exists()


def test_without_the_contact_feedforward_the_grip_loses_the_object():
    """grasp.contact_feedforward=false removes the J^T f term the paper does not
    have: the joint servo alone is too soft against the contact (measured: the
    object is dropped); with it the same run holds."""
    cfg = load_config(overrides=["grasp.contact_feedforward=false", "grasp.controllers=[afim]",
                                 "grasp.hold_time=1.5"])
    run = simulate_grasp(cfg, "afim")
    assert run.metrics["force_ss_error_n"] > 10 * 0.01 * cfg.grasp.desired_force \
        or run.metrics["object_dropped"], run.metrics
