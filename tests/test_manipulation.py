"""Object manipulation (Figs 6-7): object-space HOSM vs CTC, on the diagram's logs."""
import numpy as np
import pytest

from bh_drake.load import load_config
from bh_drake.experiments.manipulate import simulate_manipulation, simulate_manipulations

CASES = {
    "default_box": [],                                    # mass_scale 1.3, 0.1 kg
    "sphere": ["object.shape=sphere"],
    "light_box": ["object.mass=0.05"],
    "heavy_box": ["object.mass=0.3"],
    "mass_scale_0.7": ["uncertainty.mass_scale=0.7"],
}


@pytest.fixture(scope="module", params=list(CASES))
def manip_runs(request):
    cfg = load_config(overrides=CASES[request.param])
    return request.param, cfg, simulate_manipulations(cfg, ("hosm", "ctc"))


def test_hosm_reaches_the_target_pose(manip_runs):
    name, cfg, runs = manip_runs
    m = runs["hosm"].metrics
    assert runs["hosm"].status.ok, runs["hosm"].status.message
    assert m["pos_final_mm"] < 1.0, (name, m)
    assert m["ori_final_rad"] < 0.01, (name, m)


def test_hosm_tracks_better_than_ctc(manip_runs):
    name, cfg, runs = manip_runs
    h, c = runs["hosm"].metrics, runs["ctc"].metrics
    assert h["pos_rms_mm"] < c["pos_rms_mm"], (name, h, c)
    assert h["ori_rms_rad"] < c["ori_rms_rad"], (name, h, c)


def test_hosm_holds_the_object_inside_the_friction_cone(manip_runs):
    name, cfg, runs = manip_runs
    m = runs["hosm"].metrics
    assert m["object_dropped"] is False
    assert m["min_friction_margin_n"] > 0, (name, m)
    assert m["force_ss_error_n"] < 0.5, (name, m)


def test_the_object_really_left_the_pedestal(manip_runs):
    """The lift is tracked in the plant's state, not just in the error signal."""
    name, cfg, runs = manip_runs
    run = runs["hosm"].grasp
    z = run.object_state[:, 6]
    i0 = np.searchsorted(run.t, run.setup.t_manip)
    assert z[-1] - z[i0] == pytest.approx(cfg.manipulation.lift, abs=1e-3)
    assert set(np.unique(run.phase)) == {0.0, 1.0, 2.0}


@pytest.mark.parametrize("loop", [[], ["loop.period=0.002", "loop.delay=0.001"]])
def test_the_shared_prefix_runs_equal_each_laws_own_diagram(loop):
    """simulate_manipulations (one diagram with both laws behind a switch, one
    simulation until just before the hand-over, then one per law) gives each
    law's simulate_manipulation run to the bit: every log, metric and status,
    also in a sampled, delayed loop (cfg.loop; it once ran the shared diagram
    without it). The fast preset with a short motion keeps it cheap; the fork
    is the same."""
    import dataclasses
    cfg = load_config("fast", overrides=["manipulation.move_time=0.3",
                                         "manipulation.hold_time=0.1", *loop])
    shared = simulate_manipulations(cfg, ("hosm", "ctc"))
    for law in ("hosm", "ctc"):
        own = simulate_manipulation(cfg, law)
        got = shared[law]
        assert got.status.ok and got.status.t_end == own.status.t_end
        assert got.metrics == own.metrics, law
        for f in dataclasses.fields(own.grasp):
            mine, theirs = getattr(got.grasp, f.name), getattr(own.grasp, f.name)
            if isinstance(theirs, np.ndarray):
                assert mine.shape == theirs.shape and np.array_equal(mine, theirs), (law, f.name)
        assert np.array_equal(got.e_p, own.e_p) and np.array_equal(got.e_R, own.e_R)
    # The laws did part after the fork.
    assert shared["hosm"].metrics["pos_final_mm"] != shared["ctc"].metrics["pos_final_mm"]


def test_ctc_converges_with_exact_models():
    """Computed torque with the exact hand and object models and no disturbance
    must converge: the object model holds every wrench the fingers apply
    (the fingertip patches' moments included). Before that it ended
    15.6 mm / 0.32 rad off (REPORT_object.md)."""
    cfg = load_config(overrides=["uncertainty.mass_scale=1", "manipulation.object_mass_scale=1",
                                 "disturbance.amplitude=0"])
    run = simulate_manipulation(cfg, "ctc")
    m = run.metrics
    assert run.status.ok, run.status.message
    assert m["pos_final_mm"] < 1.0, m
    assert m["ori_final_rad"] < 0.01, m
    assert m["min_friction_margin_n"] > 0, m


def test_the_bumpless_transfer_decays_with_time_alone():
    """After the latch the output is the law plus the switch's torque jump times
    exp(-(t - t_latch) / BLEND_TIME): with every input held, advancing the
    context's time alone must move the output (time is among its prerequisites)."""
    import dataclasses

    from bh_drake.config import ManipulationConfig
    from bh_drake.grasp_setup import make_grasp_setup
    from bh_drake.hands import hand_of
    from bh_drake.plant import make_controller_plant
    from bh_drake.systems.object_sliding_mode_controller import ObjectSlidingModeController
    cfg = load_config()
    s = make_grasp_setup(cfg)
    gains = ManipulationConfig(lam=10.0, k=10.0, alpha=1.0, alpha_rotation=1.0)
    ctrl = ObjectSlidingModeController(
        make_controller_plant(cfg), (cfg.object.mass, 1e-4 * np.eye(3)), gains, None,
        cfg.plant.time_step, dataclasses.replace(s, manipulable=np.eye(6)),
        hand_of(cfg).object_contacts)
    ctx = ctrl.CreateDefaultContext()
    inputs = {"hand_state": np.concatenate([s.plan.q_touch, np.zeros(8)]),
              "object_state": np.concatenate([[1, 0, 0, 0], s.plan.p_WO, np.zeros(6)]),
              "desired_motion": np.zeros(18), "contact_points": s.plan.p_WC.ravel(),
              "contact_normals": s.plan.n_W.ravel(), "contact_moments": np.zeros(9),
              "internal_force": s.force_targets, "previous_torque": np.zeros(8),
              "phase": [2.0]}
    for name, value in inputs.items():
        ctrl.GetInputPort(name).FixValue(ctx, value)
    jump = np.linspace(-0.5, 0.5, 8)
    x = np.zeros(36)
    x[0], x[1:4], x[4:13], x[19:27] = 1.0, s.plan.p_WO, np.eye(3).ravel(), jump
    ctx.SetDiscreteState(x)
    port = ctrl.get_output_port_generalized_force()
    at_latch = port.Eval(ctx).copy()
    ctx.SetTime(ctrl.BLEND_TIME)
    np.testing.assert_allclose(at_latch - port.Eval(ctx), jump * (1 - np.exp(-1.0)), atol=1e-12)
