"""Joint-space controllers: the nominal law equals Drake's IDC, signs, and the
closed-loop results of the paper's Figs 3-5 under uncertainty and disturbance."""
import numpy as np
import pytest
from pydrake.multibody.tree import MultibodyForces

from bh_drake.config import JointHosmConfig
from bh_drake.load import load_config
from bh_drake.experiments.joints import simulate_joint_controller
from bh_drake.metrics import all_finite
from bh_drake.plant import make_controller_plant
from bh_drake.registry import make
from bh_drake.systems.sliding_mode_joint_controller import SlidingModeJointController


def _eval(system, x, xd, ad):
    ctx = system.CreateDefaultContext()
    system.get_input_port_estimated_state().FixValue(ctx, x)
    system.get_input_port_desired_state().FixValue(ctx, xd)
    system.get_input_port_desired_acceleration().FixValue(ctx, ad)
    return system.get_output_port_generalized_force().Eval(ctx)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sliding_law_without_robust_term_equals_ctc(seed):
    """Same nominal error dynamics: with alpha = 0 HOSM's torque is IDC's."""
    cfg = load_config(overrides=["joint_hosm.alpha=0"])
    plant = make_controller_plant(cfg)
    rng = np.random.default_rng(seed)
    x, xd = rng.uniform(-1, 1, 16), rng.uniform(-1, 1, 16)
    ad = rng.uniform(-5, 5, 8)
    tau_ctc = _eval(make("joint", "ctc", plant, cfg), x, xd, ad)
    for name in ("hosm", "hosm_fixed", "smc", "smc_adaptive", "hosm_qc"):
        tau = _eval(make("joint", name, plant, cfg), x, xd, ad)
        np.testing.assert_allclose(tau, tau_ctc, atol=1e-12)


def test_ctc_integral_has_the_poles_lam_k_and_the_integral_pole():
    """kd = lam + k + c, kp = lam k + c (lam + k), ki = c lam k: at a zero
    integral its torque is CTC's plus M(q) (-(c (lam + k)) e - c de); an
    integral z adds M(q) ki z. With c = 0 it is CTC."""
    rng = np.random.default_rng(8)
    x, xd, ad = rng.uniform(-1, 1, 16), rng.uniform(-1, 1, 16), rng.uniform(-5, 5, 8)
    cfg0 = load_config(overrides=["joint_hosm.integral_pole=0"])
    plant = make_controller_plant(cfg0)
    np.testing.assert_allclose(_eval(make("joint", "ctc_integral", plant, cfg0), x, xd, ad),
                               _eval(make("joint", "ctc", plant, cfg0), x, xd, ad), atol=1e-12)
    cfg = load_config(overrides=["joint_hosm.integral_pole=7.0"])
    lam, k, c = cfg.joint_hosm.lam, cfg.joint_hosm.k, 7.0
    ctrl = make("joint", "ctc_integral", plant, cfg)
    ctx = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(ctx, x)
    M = plant.CalcMassMatrix(ctx)
    e, de = x[:8] - xd[:8], x[8:] - xd[8:]
    expected = _eval(make("joint", "ctc", plant, cfg), x, xd, ad) + \
        M @ (-c * (lam + k) * e - c * de)
    np.testing.assert_allclose(_eval(ctrl, x, xd, ad), expected, rtol=1e-9, atol=1e-12)
    cctx = ctrl.CreateDefaultContext()
    z = rng.uniform(-0.1, 0.1, 8)
    cctx.SetContinuousState(z)
    ctrl.get_input_port_estimated_state().FixValue(cctx, x)
    ctrl.get_input_port_desired_state().FixValue(cctx, xd)
    ctrl.get_input_port_desired_acceleration().FixValue(cctx, ad)
    np.testing.assert_allclose(ctrl.get_output_port_generalized_force().Eval(cctx),
                               expected + M @ (c * lam * k * z), rtol=1e-9, atol=1e-12)


def test_torque_is_inverse_dynamics_of_the_commanded_acceleration():
    cfg = load_config()
    plant = make_controller_plant(cfg)
    h = cfg.joint_hosm
    ctrl = SlidingModeJointController(plant, h, "first_order")
    rng = np.random.default_rng(3)
    x, xd, ad = rng.uniform(-1, 1, 16), rng.uniform(-1, 1, 16), rng.uniform(-5, 5, 8)
    e, de = x[:8] - xd[:8], x[8:] - xd[8:]
    s = de + h.lam * e
    a_cmd = ad - h.lam * de - h.k * s - h.alpha * np.sign(s)
    ctx = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(ctx, x)
    forces = MultibodyForces(plant)
    plant.CalcForceElementsContribution(ctx, forces)
    expected = plant.CalcInverseDynamics(ctx, a_cmd, forces)
    np.testing.assert_allclose(_eval(ctrl, x, xd, ad), expected, atol=1e-12)


@pytest.mark.parametrize("law", ["first_order", "super_twisting", "adaptive_super_twisting",
                                 "quasi_continuous", "adaptive_first_order"])
def test_robust_term_opposes_the_sliding_variable(law):
    cfg = load_config()
    plant = make_controller_plant(cfg)
    ctrl = SlidingModeJointController(plant, JointHosmConfig(lam=20.0, k=40.0, alpha=100.0),
                                      law)
    e = np.array([0.1, -0.1, 0.05, -0.2, 0.3, -0.01, 0.02, -0.4])
    de = 0.5 * e
    s = de + 20.0 * e
    w = ctrl.robust_term(e, de, s, np.zeros(8))
    assert np.all(np.sign(w) == -np.sign(s))


SCENARIOS = {
    "default": [],
    "mass_scale_0.7": ["uncertainty.mass_scale=0.7"],
    "mass_scale_1.5": ["uncertainty.mass_scale=1.5"],
    "twice_disturbance": ["disturbance.amplitude=0.01"],
}


@pytest.fixture(scope="module", params=list(SCENARIOS))
def joint_runs(request):
    cfg = load_config(overrides=SCENARIOS[request.param])
    return {c: simulate_joint_controller(cfg, c)
            for c in ("hosm", "hosm_fixed", "smc", "ctc", "hosm_qc")}


def test_every_run_completes_with_finite_metrics(joint_runs):
    for name, run in joint_runs.items():
        assert run.status.ok, (name, run.status.message)
        assert set(run.metrics) == {"settling_time_s", "settled", "overshoot_rad",
                                       "final_error_rad", "rms_error_rad", "torque_tv",
                                       "peak_torque_nm", "saturated_fraction"}
        assert all_finite(run.metrics), (name, run.metrics)


@pytest.mark.parametrize("name", ["hosm", "hosm_fixed"])
def test_hosm_tracks_below_1mrad_and_beats_ctc(joint_runs, name):
    hosm, ctc = joint_runs[name].metrics, joint_runs["ctc"].metrics
    assert hosm["final_error_rad"] < 1e-3
    assert hosm["final_error_rad"] < ctc["final_error_rad"]
    assert hosm["overshoot_rad"] <= ctc["overshoot_rad"]


@pytest.mark.parametrize("name", ["hosm", "hosm_fixed"])
def test_hosm_removes_chattering_at_equal_amplitude(joint_runs, name):
    assert joint_runs[name].metrics["torque_tv"] <= \
        0.2 * joint_runs["smc"].metrics["torque_tv"]


def test_paper_preset_runs_and_reports_finite_metrics():
    cfg = load_config("paper")
    assert (cfg.joint_hosm.lam, cfg.joint_hosm.k, cfg.joint_hosm.alpha) == (0.04, 18.0, 1.8)
    run = simulate_joint_controller(cfg, "hosm")
    assert run.status.ok and all_finite(run.metrics)
    # lambda = 0.04 1/s is a 25 s surface time constant: far from converged in 3 s.
    assert run.metrics["final_error_rad"] > 1e-3


def test_adaptive_gain_rises_outside_the_boundary_and_falls_inside():
    """One discrete update: L + dt adapt_rate where |s| > mu, L - dt adapt_decay
    inside, clipped to [alpha, alpha_max]; z integrates -L sign(s)."""
    cfg = load_config()
    plant = make_controller_plant(cfg)
    dt, mu, up, down = 1e-3, 0.03, 3e4, 3e3
    gains = JointHosmConfig(lam=20.0, k=40.0, alpha=1000.0, adapt_boundary=mu,
                            adapt_rate=up, adapt_decay=down, alpha_max=1020.0)
    ctrl = SlidingModeJointController(plant, gains, "adaptive_super_twisting", dt)
    ctx = ctrl.CreateDefaultContext()
    L0 = np.array([1000, 1000, 1010, 1010, 1019, 1019, 1500, 1500.0])
    ctx.SetDiscreteState(1, L0)
    s = np.array([0.1, 0.01, 0.1, -0.01, 0.1, 0.0, -0.1, 0.02])   # lam = 20, e = 0
    ctrl.get_input_port_estimated_state().FixValue(ctx, np.r_[np.zeros(8), s])
    ctrl.get_input_port_desired_state().FixValue(ctx, np.zeros(16))
    ctrl.get_input_port_desired_acceleration().FixValue(ctx, np.zeros(8))
    update = ctrl.EvalUniquePeriodicDiscreteUpdate(ctx)
    outside = np.abs(s) > mu
    expected = np.clip(L0 + dt * np.where(outside, up, -down), 1000.0, 1020.0)
    np.testing.assert_allclose(update.get_vector(1).get_value(), expected)
    np.testing.assert_allclose(update.get_vector(0).get_value(), -L0 * np.sign(s) * dt)


def test_smc_adaptive_is_smc_with_the_adaptive_gain_as_its_amplitude():
    """adaptive_first_order: w = -L sign(s), L moved by the same rule as HOSM's
    (one update checked), and no integral state (z stays 0)."""
    cfg = load_config()
    plant = make_controller_plant(cfg)
    dt, mu, up, down = 1e-3, 0.03, 3e4, 3e3
    gains = JointHosmConfig(lam=20.0, k=40.0, alpha=100.0, adapt_boundary=mu,
                            adapt_rate=up, adapt_decay=down, alpha_max=1e4)
    ctrl = SlidingModeJointController(plant, gains, "adaptive_first_order", dt)
    fixed = SlidingModeJointController(plant, gains, "first_order", dt, alpha=250.0)
    ctx = ctrl.CreateDefaultContext()
    L0 = np.full(8, 250.0)
    ctx.SetDiscreteState(1, L0)
    rng = np.random.default_rng(4)
    x, xd, ad = rng.uniform(-1, 1, 16), rng.uniform(-1, 1, 16), rng.uniform(-5, 5, 8)
    ctrl.get_input_port_estimated_state().FixValue(ctx, x)
    ctrl.get_input_port_desired_state().FixValue(ctx, xd)
    ctrl.get_input_port_desired_acceleration().FixValue(ctx, ad)
    # at L = 250 everywhere it is the fixed-amplitude SMC at alpha = 250
    np.testing.assert_allclose(ctrl.get_output_port_generalized_force().Eval(ctx),
                               _eval(fixed, x, xd, ad), atol=1e-12)
    s = (x[8:] - xd[8:]) + 20.0 * (x[:8] - xd[:8])
    update = ctrl.EvalUniquePeriodicDiscreteUpdate(ctx)
    expected = np.clip(L0 + dt * np.where(np.abs(s) > mu, up, -down), 100.0, 1e4)
    np.testing.assert_allclose(update.get_vector(1).get_value(), expected)
    np.testing.assert_array_equal(update.get_vector(0).get_value(), np.zeros(8))


def test_no_gain_drives_an_actuator_past_its_effort_limit():
    """joint_hosm.alpha = 1e12 asks for ~1e9 N m; the station's saturation
    passes at most the SDF's 3 N m, and the run stays finite."""
    cfg = load_config(overrides=["joint_hosm.alpha=1e12", "duration=0.5",
                                 "joints.ramp_time=0.2"])
    for name in ("hosm", "smc", "hosm_qc"):
        run = simulate_joint_controller(cfg, name)
        assert run.status.ok, run.status.message
        assert run.metrics["peak_torque_nm"] <= 3.0
        assert run.metrics["saturated_fraction"] > 0.1, (name, run.metrics)
        assert np.all(np.isfinite(run.q))


def test_the_joint_envelope_holds_over_model_error_and_disturbance_frequency(tmp_path):
    """Envelopes, not points: HOSM's final error < 1e-3 rad with its torque TV
    <= 0.05 x SMC's at every point of mass_scale {0.5..2} x {0.5..10} Hz."""
    from bh_drake.sweep import joint_studies as js
    cfg = load_config()
    doc = js.envelope(cfg, tmp_path, workers=2, controllers=("hosm", "hosm_fixed", "smc"))
    err = np.array(doc["final_error_rad"]["hosm"])
    ratio = np.array(doc["torque_tv"]["hosm"]) / np.array(doc["torque_tv"]["smc"])
    assert err.shape == (5, 5)
    assert err.max() < 1e-3, err
    assert ratio.max() <= 0.05, ratio
    # The fixed gain is what the adaptation is for: it loses the surface somewhere.
    assert np.array(doc["final_error_rad"]["hosm_fixed"]).max() > 1e-3


@pytest.mark.parametrize("name", ["hosm", "smc", "hosm_qc"])
def test_the_inverse_dynamics_servo_is_the_laws_own_torque_to_the_bit(name):
    """The registry's joint laws in joint coordinates are an InverseDynamicsServo
    (a_cmd -> Drake's InverseDynamics in C++): its torque equals the law's own
    generalized_force, whose plant calls are made from Python."""
    cfg = load_config()
    plant = make_controller_plant(cfg)
    servo = make("joint", name, plant, cfg)
    assert servo.law is not None
    rng = np.random.default_rng(7)
    for _ in range(20):
        x, xd, ad = rng.uniform(-1, 1, 16), rng.uniform(-1, 1, 16), rng.uniform(-50, 50, 8)
        assert np.array_equal(_eval(servo, x, xd, ad), _eval(servo.law, x, xd, ad))
