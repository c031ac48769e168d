"""Grasp analysis against the plant: Jacobians, finite differences, internal forces;
Z-Y-Z angles of eq. 6-8."""
import numpy as np
import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

from bh_drake import grasp_analysis as ga
from bh_drake.hands.paper import kinematics as kin
from bh_drake.load import load_config
from bh_drake.grasp_analysis import in_subspace_residual, internal_forces
from bh_drake.hands.paper.contacts import (
    analyze_grasp,
    contact_jacobian,
    distal_angular_jacobian,
    distal_angular_jacobians,
)
from bh_drake.grasp_setup import object_motion, plan_for
from bh_drake.object_kinematics import Pi, rotation_from_zyz, zyz_from_rotation
from bh_drake.resources import model_text


@pytest.fixture(scope="module")
def plant():
    p = MultibodyPlant(0.0)
    Parser(p).AddModelsFromString(model_text("barrett.sdf"), "sdf")
    p.WeldFrames(p.world_frame(), p.GetFrameByName("palm"))
    p.Finalize()
    return p


def _points_on_distal(plant, ctx, q, p_WC):
    """The plant's positions of points fixed on the distal links, placed at
    p_WC in configuration q; and a function of q' giving them at q'."""
    plant.SetPositions(ctx, q)
    frames = [plant.GetFrameByName(f"{f}_distal_link") for f in kin.FINGERS]
    p_D = [plant.CalcPointsPositions(ctx, plant.world_frame(), p_WC[i].reshape(3, 1), F)
           for i, F in enumerate(frames)]

    def at(q2):
        plant.SetPositions(ctx, q2)
        return np.array([plant.CalcPointsPositions(ctx, F, p_D[i], plant.world_frame()).ravel()
                         for i, F in enumerate(frames)])
    return at


def test_distal_angular_jacobian_matches_plant(plant):
    ctx = plant.CreateDefaultContext()
    rng = np.random.default_rng(4)
    for _ in range(20):
        q = rng.uniform(kin.JOINT_LOWER, kin.JOINT_UPPER)
        plant.SetPositions(ctx, q)
        for f in kin.FINGERS:
            J = plant.CalcJacobianSpatialVelocity(
                ctx, JacobianWrtVariable.kV, plant.GetFrameByName(f"{f}_distal_link"),
                np.zeros(3), plant.world_frame(), plant.world_frame())[:3]
            np.testing.assert_allclose(distal_angular_jacobian(q, f), J, atol=1e-12)
            np.testing.assert_allclose(distal_angular_jacobians(q)[kin.FINGERS.index(f)], J,
                                       atol=1e-12)


def test_contact_jacobian_matches_plant_points(plant):
    ctx = plant.CreateDefaultContext()
    rng = np.random.default_rng(5)
    q = rng.uniform(kin.JOINT_LOWER, kin.JOINT_UPPER)
    p_WC = kin.fingertip_positions(q, kin.L_TIP_CENTER) + rng.normal(0, 0.01, (3, 3))
    plant.SetPositions(ctx, q)
    for i, f in enumerate(kin.FINGERS):
        F = plant.GetFrameByName(f"{f}_distal_link")
        p_F = plant.CalcPointsPositions(ctx, plant.world_frame(), p_WC[i].reshape(3, 1), F)
        J = plant.CalcJacobianTranslationalVelocity(
            ctx, JacobianWrtVariable.kV, F, p_F, plant.world_frame(), plant.world_frame())
        np.testing.assert_allclose(contact_jacobian(q, p_WC)[3 * i:3 * i + 3], J, atol=1e-12)


PLANNED = {"box": ["object.shape=box"], "box_pinch": ["grasp.geometry=pinch"],
           "sphere": ["object.shape=sphere"]}


@pytest.fixture(scope="module", params=list(PLANNED))
def planned(request):
    cfg = load_config(overrides=PLANNED[request.param])
    plan, _ = plan_for(cfg)
    return cfg, plan, analyze_grasp(plan.q_touch, plan.p_WC, plan.p_WO)


def test_ranks_and_the_manipulable_subspace(planned):
    cfg, plan, a = planned
    assert a.G.shape == (6, 9) and a.J_h.shape == (9, 8)
    assert a.rank_G == 6 and a.rank_J_h == 8
    # 9 contact-velocity components, 8 joints: one object direction is blocked.
    assert a.manipulable.shape == (6, 5) and a.blocked.shape == (6, 1)
    dp, dr = object_motion(cfg)
    assert in_subspace_residual(a, np.concatenate([dp, [0, 0, 0]])) < 1e-6     # the lift
    assert in_subspace_residual(a, np.concatenate([[0, 0, 0], dr])) < 1e-6     # the roll
    # F3 moves in its plane x = 0: a pure x translation of the object is blocked.
    assert in_subspace_residual(a, [1, 0, 0, 0, 0, 0]) > 0.5


def test_manipulable_twists_by_finite_differences_of_the_plant(plant, planned):
    """Joint motion q' = J_h^+ G^T V moves the contact points (fixed on the distal
    links, per the plant) as the rigid object would: G^T V, to O(eps^2)."""
    cfg, plan, a = planned
    ctx = plant.CreateDefaultContext()
    at = _points_on_distal(plant, ctx, plan.q_touch, plan.p_WC)
    eps = 1e-6
    for k in range(a.manipulable.shape[1]):
        V = a.manipulable[:, k]
        qd = np.linalg.pinv(a.J_h) @ (a.G.T @ V)
        dp = (at(plan.q_touch + eps * qd) - at(plan.q_touch - eps * qd)) / (2 * eps)
        np.testing.assert_allclose(dp.ravel(), a.G.T @ V, atol=1e-7)
    V = a.blocked[:, 0]
    qd = np.linalg.pinv(a.J_h) @ (a.G.T @ V)
    dp = (at(plan.q_touch + eps * qd) - at(plan.q_touch - eps * qd)) / (2 * eps)
    assert np.linalg.norm(dp.ravel() - a.G.T @ V) > 0.1 * np.linalg.norm(a.G.T @ V)


def test_internal_forces_exert_no_wrench_and_hold_each_normal(planned):
    """At the planned targets (10 N x the grasp's force ratio: 1:1:1, or 1:1:2
    for two-against-one) the internal forces exert no wrench, meet each normal,
    and need the friction the plan says (the pinch: F_d / 2 on F1 and F2)."""
    cfg, plan, a = planned
    targets = 10.0 * plan.force_ratio
    expected_ratio = [1, 1, 2] if plan.geometry == "two_against_one" else [1, 1, 1]
    np.testing.assert_allclose(plan.force_ratio, expected_ratio, atol=1e-9)
    f = internal_forces(a.G, plan.n_W, targets)
    np.testing.assert_allclose(a.G @ f, 0.0, atol=1e-9)
    np.testing.assert_allclose([f[3 * i:3 * i + 3] @ plan.n_W[i] for i in range(3)], targets)
    assert plan.friction_needed == pytest.approx(0.5 if plan.geometry == "pinch" else 0.0,
                                                 abs=1e-9)
    tangential = [np.linalg.norm(f[3 * i:3 * i + 3] - targets[i] * plan.n_W[i])
                  for i in range(3)]
    assert max(tangential) == pytest.approx(10.0 * plan.friction_needed, abs=1e-6)


# Two against one on a box face pair (the default box's planned contacts, m, W):
# F1 and F2 side by side on one face, F3 opposite; the F1-F2 line lies in both
# faces, so that squeeze has no normal component.
TWO_AGAINST_ONE = (np.array([[-0.026, 0.028, 0.142], [0.026, 0.028, 0.142], [0.0, -0.012, 0.142]]),
                   np.array([0.0, 0.008, 0.142]),
                   np.array([[0.0, -1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 1.0, 0.0]]))


def test_internal_forces_drop_the_squeeze_no_normal_can_carry():
    """Two against one at targets it cannot balance (1:1:1): the F1-F2
    squeeze carries no normal force, so its singular value is noise and must be
    dropped, not inverted (inverting it gave 6e15 N), even a little above
    rounding. F_I is then the balanced pattern nearest the targets, (a, b, a + b)
    fitted to (10, 10, 10) by least squares: 20/3, 20/3, 40/3 N, with no wrench
    and no squeeze."""
    p_WC, p_WO, n_W = TWO_AGAINST_ONE
    G = ga.grasp_matrix(p_WC, p_WO)
    # F1's normal tilted by 1e-9 rad: the squeeze's singular value is then ~1e-9,
    # above a default cutoff (~1e-15) and still meaningless.
    n_W = n_W.copy()
    n_W[0] = [1e-9, -1.0, 0.0]
    f = internal_forces(G, n_W, np.array([10.0, 10.0, 10.0])).reshape(3, 3)
    np.testing.assert_allclose(G @ f.ravel(), 0.0, atol=1e-9)
    np.testing.assert_allclose([f[i] @ n_W[i] for i in range(3)], [20 / 3, 20 / 3, 40 / 3],
                               atol=1e-9)
    np.testing.assert_allclose(f[:, 0], 0.0, atol=1e-6)      # no F1-F2 squeeze along x


def test_zyz_angles_and_Pi_of_eq_8():
    rng = np.random.default_rng(6)
    for _ in range(20):
        xi = np.array([rng.uniform(-3, 3), rng.uniform(0.2, 2.9), rng.uniform(-3, 3)])
        R = rotation_from_zyz(xi)
        np.testing.assert_allclose(rotation_from_zyz(zyz_from_rotation(R)), R, atol=1e-12)
        xid = rng.normal(size=3)
        h = 1e-6
        Rd = (rotation_from_zyz(xi + h * xid) - rotation_from_zyz(xi - h * xid)) / (2 * h)
        W = R.T @ Rd                                  # [w_B x]
        w_B = np.array([W[2, 1], W[0, 2], W[1, 0]])
        np.testing.assert_allclose(Pi(xi) @ xid, w_B, atol=1e-8)
    assert abs(np.linalg.det(Pi([0.3, 0.0, 0.2]))) < 1e-12     # singular upright


def test_T_o_of_eq_7_maps_pose_rates_to_the_body_twist():
    from bh_drake.object_kinematics import T_o
    xi = np.array([0.4, 1.1, -0.7])
    rates = np.array([0.01, -0.02, 0.03, 0.5, -0.2, 0.1])      # [p'; xi']
    np.testing.assert_allclose(T_o(xi) @ rates, np.concatenate([rates[:3], Pi(xi) @ rates[3:]]))
