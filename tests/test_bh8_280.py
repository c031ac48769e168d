"""The real BH8-280 (hand.model bh8_280): its generated model, its transmission
(1/3 coupling, symmetric spread, breakaway, worm gears) measured on the plant,
and the paper's controllers through its 4 motors."""
import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from bh_drake.experiments.grasp import simulate_grasp
from bh_drake.grasp_setup import plan_for
from bh_drake.hands import hand
from bh_drake.hands.bh8_280 import grasp as bh8_grasp
from bh_drake.hands.bh8_280 import transmission as bh8
from bh_drake.hands.bh8_280.breakaway import breakaway_figure, simulate_breakaway
from bh_drake.load import load_config
from bh_drake.resources import model_text
from bh_drake.simulation import simulate
from bh_drake.station import AddHandStation

BH8 = ["hand.model=bh8_280"]
# Its grasp has no object-space phase (hand.check_experiment refuses a hold controller).
BH8_GRASP = BH8 + ["grasp.hold_controller=none"]
FAST = ["breakaway.close_time=0.5"]      # close, hold, reopen in 1.5 s


def _plant(name):
    plant = MultibodyPlant(1e-3)
    parser = Parser(plant)
    parser.SetStrictParsing()
    parser.AddModelsFromString(model_text(name), "sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("palm"))
    plant.Finalize()
    return plant


def test_the_generator_writes_both_shipped_models():
    """models/*.sdf are what the generator writes today (barrett.sdf unchanged)."""
    from bh_drake.models import generate_barrett_sdf as gen
    for name, model in gen.MODELS.items():
        assert gen.sdf_text(model) == model_text(model.file), name


def test_bh8_280_has_barretts_masses_lengths_and_limits():
    plant = _plant("bh8_280.sdf")
    masses = {link: plant.GetBodyByName(f"f2_{link}_link").default_mass()
              for link in ("knuckle", "proximal", "distal")}
    assert masses == pytest.approx({"knuckle": 0.14109, "proximal": 0.062139,
                                    "distal": 0.041377}, rel=1e-9)
    assert plant.GetBodyByName("palm").default_mass() == pytest.approx(0.50573)
    ctx = plant.CreateDefaultContext()
    p = {n: plant.GetFrameByName(f"f1_{n}_link").CalcPoseInWorld(ctx).translation()
         for n in ("knuckle", "proximal", "distal")}
    assert p["knuckle"][0] == pytest.approx(-0.025)
    assert np.linalg.norm(p["proximal"] - p["knuckle"]) == pytest.approx(0.050)
    assert np.linalg.norm(p["distal"] - p["proximal"]) == pytest.approx(0.06994)
    # The fingertip is 50 mm out along the distal link: its tip sphere's centre at 40 mm.
    assert '<collision name="f1_tip_collision">\n        <pose>0 0.04 0' in \
        model_text("bh8_280.sdf")
    hi = plant.GetPositionUpperLimits()
    assert hi == pytest.approx([np.pi, 2.44, 0.84, np.pi, 2.44, 0.84, 2.44, 0.84])
    # Inertias are the solid box of each link, not the jhu-lcsr copy.
    I_p = plant.GetBodyByName("f1_proximal_link").default_rotational_inertia()
    I_k = plant.GetBodyByName("f1_knuckle_link").default_rotational_inertia()
    assert not np.allclose(I_p.get_moments() / 0.062139, I_k.get_moments() / 0.14109)


@pytest.fixture(scope="module")
def free_run():
    """Free closing with the spread moving too (no object)."""
    cfg = load_config(overrides=BH8 + FAST + ["breakaway.spread=0.6"])
    return simulate_breakaway(cfg, cylinder=False)


@pytest.fixture(scope="module")
def blocked_run():
    return simulate_breakaway(load_config(overrides=BH8 + FAST), cylinder=True)


def test_distal_follows_the_proximal_at_one_third_in_free_motion(free_run):
    assert free_run.status.ok, free_run.status.message
    for finger, m in free_run.metrics.items():
        assert m["coupling_error"] < 0.01, (finger, m)
    # ... over a real stroke, not a twitch.
    assert free_run.q[:, 1].max() > 2.0


def test_the_spread_is_symmetric(free_run):
    """Equal spread angles on the mirrored axes (F1 +z, F2 -z): the F1 and F2
    fingertips stay mirror images across the plane x = 0."""
    q = free_run.q
    assert q[:, 0].max() > 0.5
    assert np.max(np.abs(q[:, 0] - q[:, 3])) < 1e-4
    for k in range(0, len(q), 500):
        tips = hand("bh8_280").tip_centers(q[k])
        np.testing.assert_allclose(tips[1] * [-1, 1, 1], tips[0], atol=1e-4)


def test_no_breakaway_in_free_closing(free_run):
    assert np.all(free_run.engaged == 1.0)
    assert all(np.isnan(m["breakaway_time_s"]) for m in free_run.metrics.values())


def test_breakaway_when_the_proximal_link_is_blocked(blocked_run):
    """The cylinder stops the proximal links: each clutch breaks, its proximal
    holds (the worm) while its distal closes on, and reopening resets it."""
    assert blocked_run.status.ok, blocked_run.status.message
    for finger, m in blocked_run.metrics.items():
        assert np.isfinite(m["breakaway_time_s"]), (finger, m)
        assert m["proximal_motion_broken_rad"] < 1e-3, (finger, m)
        assert m["distal_closing_broken_rad"] > 0.1, (finger, m)
        assert m["engaged_at_end"], (finger, m)
        # It broke where the cylinder is, well short of the free finger's 2.4 rad.
        assert m["breakaway_proximal_rad"] < 2.0, (finger, m)
    # Before breakaway the coupling held there too.
    assert max(m["coupling_error"] for m in blocked_run.metrics.values()) < 0.01


def test_the_breakaway_figure_marks_the_breakaways(blocked_run, tmp_path):
    from matplotlib.image import imread
    path = breakaway_figure(blocked_run, tmp_path)
    assert path.name == "breakaway_joint_angles.png" and imread(path).shape[0] > 500
    # One breakaway and one reset per finger in the run the figure shows.
    changes = np.abs(np.diff(blocked_run.engaged, axis=0)).sum(axis=0)
    np.testing.assert_array_equal(changes, [2, 2, 2])


def _idle_hand(cfg, bh8_hand: bool, t_end=1.0):
    """Motors idle (zero command); the station's disturbance sine is an external
    joint torque (the plant's applied generalized force)."""
    builder = DiagramBuilder()
    station = AddHandStation(builder, cfg)
    # The station's actuation is in the hand's actuator space: 4 motors or 8 joints.
    motor_in = station.torque_input()
    assert motor_in.size() == (4 if bh8_hand else 8)
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(motor_in.size())))
    builder.Connect(zero.get_output_port(), motor_in)
    log = LogVectorOutput(station.port("hand_state"), builder, cfg.plant.time_step)
    diagram = builder.Build()
    res = simulate(diagram, t_end, station)
    assert res.ok, res.message
    return log.FindLog(res.context).data().T[:, :8]


def test_an_external_torque_does_not_backdrive_an_idle_motor():
    """0.05 N m at 2 Hz on every joint (and gravity): the idle BH8-280 moves
    less than 1 mrad; the paper's hand, with no worm, is swung around."""
    over = ["disturbance.amplitude=0.05", "disturbance.frequency=2"]
    q_bh8 = _idle_hand(load_config(overrides=BH8 + over), True)
    assert np.max(np.abs(q_bh8)) < 1e-3
    q_paper = _idle_hand(load_config(overrides=over), False)
    assert np.max(np.abs(q_paper)) > 0.1


def test_motor_maps_are_consistent():
    """P T = I engaged and broken; T^T of joint_torques(u) is u (power balance)."""
    P = bh8.motor_projection()
    rng = np.random.default_rng(0)
    for engaged in ((True, True, True), (False, True, False)):
        T = bh8.motor_map(engaged)
        np.testing.assert_allclose(P @ T, np.eye(4), atol=1e-15)
        u = rng.normal(size=4)
        np.testing.assert_allclose(T.T @ bh8.joint_torques(u, engaged), u, atol=1e-12)


def test_joint_hosm_on_the_motors_tracks_and_beats_ctc():
    """HOSM, SMC and CTC in motor coordinates (M_m = T^T M T), with the model
    error and disturbance of the default config: HOSM ends under 1 mrad (joint
    space, against the motors' target), below CTC, without SMC's chattering."""
    from bh_drake.experiments.joints import simulate_joint_controller
    cfg = load_config(overrides=BH8 + ["duration=1.5"])
    runs = {c: simulate_joint_controller(cfg, c) for c in ("hosm", "smc", "ctc")}
    for name, run in runs.items():
        assert run.status.ok, (name, run.status.message)
    hosm, ctc, smc = (runs[c].metrics for c in ("hosm", "ctc", "smc"))
    assert hosm["final_error_rad"] < 1e-3 < ctc["final_error_rad"], (hosm, ctc)
    assert hosm["torque_tv"] < 0.05 * smc["torque_tv"]
    # The distal follows at 1/3 of the proximal throughout.
    q = runs["hosm"].q
    late = q[:, 1] > 0.1
    np.testing.assert_allclose(q[late, 2], q[late, 1] / 3, rtol=0.01)


def test_the_joint_controllers_have_the_motor_ports():
    from bh_drake import registry
    from bh_drake.plant import make_controller_plant
    cfg = load_config(overrides=BH8)
    plant = make_controller_plant(cfg)
    for name, e in registry.REGISTRY["joint"].items():
        if e.one_actuator_per_joint:        # refused on the motors at load (test_registry)
            continue
        system = registry.make("joint", name, plant, cfg)
        assert system.GetOutputPort("generalized_force").size() == 4, name
    assert registry.port_problem(registry.make("joint", "ctc", plant, load_config()),
                                 "joint", hand("bh8_280")) != ""


def _clutch_safe_force(overrides):
    """The largest F_d the setup allows with the default clutches (bh8_grasp)."""
    cfg = load_config(overrides=BH8_GRASP + overrides + ["grasp.desired_force=1"])
    return np.floor(100 * bh8_grasp.max_clutch_force(hand("bh8_280"), cfg,
                                                     plan_for(cfg)[0])) / 100


@pytest.mark.parametrize("shape", ["box", "sphere"])
def test_afim_holds_fd_within_2_percent_through_the_flexion_motors(shape):
    """AFIM through one flexion motor per finger (the normal force through J T),
    the object held on its pedestal and after its withdrawal, clutches engaged."""
    from bh_drake.experiments.grasp import simulate_grasp
    over = [f"object.shape={shape}", "grasp.controllers=[afim]"]
    force = _clutch_safe_force(over)
    cfg = load_config(overrides=BH8_GRASP + over + [f"grasp.desired_force={force}"])
    run = simulate_grasp(cfg, "afim")
    assert run.status.ok, run.status.message
    m = run.metrics
    assert m["force_ss_error_n"] < 0.02 * force, (force, m)
    assert not m["object_dropped"] and m["support_removed_drift_mm"] < 1.0, m
    assert np.all(run.driver_state["clutch_engaged"] == 1.0)
    # The distal stayed at 1/3 of the proximal: the fingers moved as the motors say.
    q = run.hand_state[-1, :8]
    np.testing.assert_allclose(q[[2, 5, 7]], q[[1, 4, 6]] / 3, rtol=0.01)


def test_the_coupled_subspace_is_the_joint_one_with_independent_joints():
    """coupled_manipulable_subspace with J T = J_h (T = I) is analyze_grasp's
    (the paper's hand: 5-D); with the BH8-280's 4 motors it is 1-D, and lift
    along the palm normal is not in it."""
    from bh_drake.grasp_analysis import coupled_manipulable_subspace
    from bh_drake.hands.paper.contacts import analyze_grasp
    from bh_drake.grasp_setup import make_grasp_setup
    plan = make_grasp_setup(load_config()).plan
    a = analyze_grasp(plan.q_touch, plan.p_WC, plan.p_WO)
    basis, blocked = coupled_manipulable_subspace(a.G, a.J_h)
    assert basis.shape == (6, 5) and blocked.shape == (6, 1)
    np.testing.assert_allclose(basis @ basis.T, a.manipulable @ a.manipulable.T, atol=1e-8)
    for shape in ("box", "sphere"):
        plan8, _ = plan_for(load_config(overrides=BH8 + [f"object.shape={shape}"]))
        basis8, _ = bh8_grasp.manipulable(hand("bh8_280"), plan8)
        assert basis8.shape[1] == 1, shape
        lift = np.r_[0, 0, 1.0, 0, 0, 0]
        assert np.linalg.norm(lift - basis8 @ (basis8.T @ lift)) > 0.99, shape


REFUSED = [
    (["grasp", "--set", "hand.model=bh8_280"], "grasp.desired_force", "breakaway"),
    (["grasp", "--config", "bh8_280", "--set", "object.shape=sphere", "--set",
      "grasp.desired_force=3"], "grasp.desired_force", "at most 2.7"),
    (["manipulate", "--config", "bh8_280"], "manipulation.lift", "lift along z"),
    (["joints", "--set", "hand.model=bh8_280", "--set",
      "plant.discrete_contact_approximation=tamsi"], "plant.discrete_contact_approximation",
     "sap"),
    (["breakaway", "--set", "hand.driver.breakaway_torque=0"], "hand.driver.breakaway_torque",
     "> 0"),
    (["breakaway", "--set", "hand.model=paper"], "hand.model", "bh8_280"),
    (["grasp", "--config", "bh8_280", "--set", "grasp.hold_controller=hosm"],
     "grasp.hold_controller", "none"),
    (["bench", "--set", "hand.model=bh8_280"], "hand.model", "paper"),
]


@pytest.mark.parametrize("args,key,why", REFUSED, ids=[r[1] + "-" + r[0][0] for r in REFUSED])
def test_bad_bh8_input_is_refused_with_one_line(cli, tmp_path, args, key, why):
    p = cli(*args, "--out", str(tmp_path / "out"), timeout=120)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and why in lines[0], p.stderr
    assert "allowed" in lines[0] and not (tmp_path / "out").exists()


def test_a_shared_prefix_branch_carries_the_clutches_and_locks():
    """SharedPrefix on the BH8-280 (its driver's after_step switches the plant's
    locks and couplers between steps): forked before the clutches break, a
    branch equals the unbroken run to the bit through breakaway and reset."""
    from bh_drake.hands.bh8_280.breakaway import build_breakaway_diagram
    from bh_drake.simulation import SharedPrefix
    cfg = load_config(overrides=BH8 + FAST)
    diagram, station, logs = build_breakaway_diagram(cfg)
    t_end = 3 * cfg.breakaway.close_time
    whole = simulate(diagram, t_end, station)
    branch = SharedPrefix(diagram, 0.2, station).branch(t_end)
    assert whole.ok and branch.ok, (whole.message, branch.message)
    for name, log in logs.items():
        want, got = log.FindLog(whole.context), log.FindLog(branch.context)
        t = got.sample_times()
        keep = np.r_[True, np.diff(t) > 0]         # the fork's sample is logged twice
        assert np.array_equal(t[keep], want.sample_times()), name
        assert np.array_equal(got.data()[:, keep], want.data()), name
    engaged = logs["engaged"].FindLog(whole.context).data()
    assert engaged[:, :2000].min() == 1.0 and engaged.min() == 0.0   # broke after the fork


def test_a_diverged_state_stops_the_run_with_a_message_not_the_process():
    """An impedance filter whose gains diverge at a 5 ms / 5 ms loop (a tuning
    trial's) fed non-finite motor angles to the fingertip reference, and the
    kinematics plant aborted the process (a dead sweep worker). Now NaN reaches
    the plant and the run stops with Drake's message, its logs kept."""
    k = hand("bh8_280")
    assert np.isnan(k.tip_centers(np.full(8, np.nan))).all()
    assert k.tip_jacobians(np.r_[np.zeros(7), np.inf]).shape == (3, 3, 8)
    cfg = load_config("bh8_280_lcm", [
        "loop.period=0.005", "loop.delay=0.005", "impedance.mass=0.58",
        "impedance.damping=637.5", "impedance.stiffness=2034.2", "object.mass=0.155",
        "object.friction=0.67", "grasp.stiffness_scale=1.22"])
    with np.errstate(over="ignore", invalid="ignore"):
        run = simulate_grasp(cfg, "imc")
    assert not run.status.ok and "NaN" in run.status.message, run.status
    assert run.t[-1] > 3.0 and run.t[-1] >= run.status.t_end - 0.006   # logged to the stop
