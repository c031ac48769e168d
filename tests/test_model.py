"""The hand model: parses cleanly, has the paper's parameters, contact set up."""
import numpy as np
import pytest
from pydrake.geometry import Role
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder

from bh_drake.hands.paper import kinematics as kin
from bh_drake.load import load_config
from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.hands import hand
from bh_drake.plant import make_controller_plant
from bh_drake.resources import model_text
from bh_drake.station import AddHandStation, ObjectPlacement


def _strict_plant(text=None):
    plant = MultibodyPlant(1e-3)
    parser = Parser(plant)
    parser.SetStrictParsing()      # any parser warning becomes an error
    if text is None:
        parser.AddModelsFromString(model_text("barrett.sdf"), "sdf")
    else:
        parser.AddModelsFromString(text, "sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("palm"))
    plant.Finalize()
    return plant


def test_sdf_parses_without_warnings_and_has_8_actuated_joints():
    plant = _strict_plant()
    assert plant.num_positions() == 8
    assert plant.num_actuators() == 8
    assert np.array_equal(plant.MakeActuationMatrix(), np.eye(8))
    names = [plant.get_joint_actuator(a).joint().name()
             for a in plant.GetJointActuatorIndices()]
    assert tuple(names) == kin.JOINT_NAMES


def test_rewritten_sdf_parses_strictly_too():
    _strict_plant(hand("bh8_280").sdf_text(1.3, friction=0.7))


def test_paper_masses_lengths_and_limits():
    plant = _strict_plant()
    for finger in ("f1", "f2", "f3"):
        masses = [plant.GetBodyByName(f"{finger}_{l}_link").default_mass()
                  for l in ("knuckle", "proximal", "distal")]
        assert masses == pytest.approx([0.03, 0.05, 0.03])
    ctx = plant.CreateDefaultContext()
    # Distal link length: distal joint to fingertip is l3; proximal to distal is l2.
    X_p = plant.GetFrameByName("f3_proximal_link").CalcPoseInWorld(ctx)
    X_d = plant.GetFrameByName("f3_distal_link").CalcPoseInWorld(ctx)
    assert np.linalg.norm(X_d.translation() - X_p.translation()) == pytest.approx(0.07)
    # Fixed offsets of eq. 14: proximal link pitched 2.46 deg, distal 40 deg more.
    y_p = X_p.rotation().matrix()[:, 1]
    y_d = X_d.rotation().matrix()[:, 1]
    assert np.degrees(np.arcsin(y_p[2])) == pytest.approx(2.46, abs=1e-9)
    assert np.degrees(np.arccos(np.dot(y_p, y_d))) == pytest.approx(40.0, abs=1e-9)
    lo, hi = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    assert lo == pytest.approx(np.zeros(8))
    assert hi == pytest.approx([np.pi, 2.44, 0.84, np.pi, 2.44, 0.84, 2.44, 0.84])


def test_effort_limits_allow_10N_at_the_fingertip_everywhere():
    plant = _strict_plant()
    limits = np.array([plant.get_joint_actuator(a).effort_limit()
                       for a in plant.GetJointActuatorIndices()])
    rng = np.random.default_rng(0)
    for _ in range(50):
        q = rng.uniform(kin.JOINT_LOWER, kin.JOINT_UPPER)
        for f in kin.FINGERS:
            J = kin.fingertip_jacobian(q, f)
            for d in np.eye(3):
                assert np.all(np.abs(J.T @ (10 * d)) < limits)


def test_controller_plant_is_scaled_by_mass_scale():
    cfg = load_config(overrides=["uncertainty.mass_scale=1.3"])
    nominal = make_controller_plant(load_config(overrides=["uncertainty.mass_scale=1.0"]))
    scaled = make_controller_plant(cfg)
    q = np.linspace(0.1, 0.5, 8)
    M0, M1 = [p.CalcMassMatrix(_ctx(p, q)) for p in (nominal, scaled)]
    np.testing.assert_allclose(M1, 1.3 * M0, rtol=1e-12, atol=1e-15)
    g0, g1 = [p.CalcGravityGeneralizedForces(_ctx(p, q)) for p in (nominal, scaled)]
    np.testing.assert_allclose(g1, 1.3 * g0, rtol=1e-12, atol=1e-15)


def _ctx(plant, q):
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    return ctx


def test_bh8_280_preset_uses_barretts_masses():
    plant = _strict_plant(hand("bh8_280").sdf_text())
    assert plant.GetBodyByName("f1_knuckle_link").default_mass() == pytest.approx(0.14109)
    assert plant.GetBodyByName("f2_distal_link").default_mass() == pytest.approx(0.041377)


def test_hydroelastic_fingers_and_hand_hand_filtered():
    cfg = load_config()
    setup = make_grasp_setup(cfg)       # resolves the automatic pedestal height
    builder = DiagramBuilder()
    h = AddHandStation(builder, cfg, ObjectPlacement(setup.object_size, setup.plan.p_WO,
                                                     setup.pedestal_height))
    inspector = h.scene_graph.model_inspector()
    hand_geoms = [g for b in h.plant.GetBodyIndices(h.hand)
                  for g in h.plant.GetCollisionGeometriesForBody(h.plant.get_body(b))]
    assert len(hand_geoms) >= 7     # palm + 2 capsules and a tip per finger
    for g in hand_geoms:
        props = inspector.GetProperties(g, Role.kProximity)
        assert props.HasProperty("hydroelastic", "compliance_type"), inspector.GetName(g)
    for a in hand_geoms:
        for b in hand_geoms:
            if a < b:
                assert inspector.CollisionFiltered(a, b)
    obj = h.plant.GetCollisionGeometriesForBody(h.object_body)[0]
    assert not inspector.CollisionFiltered(obj, hand_geoms[-1])
    assert h.plant.get_contact_model().name == "kHydroelasticWithFallback"
