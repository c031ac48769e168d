"""The paper's hand's closed-form kinematics (bh_drake.hands.paper.kinematics) and the grasp maps against Drake's MultibodyPlant of models/barrett.sdf."""
from pathlib import Path

import numpy as np
import pytest
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.math import SpatialVelocity
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, SpatialInertia

from bh_drake import grasp_analysis as ga
from bh_drake.hands.paper import kinematics as kin

SDF = Path(__file__).resolve().parents[1] / "models" / "barrett.sdf"
N_SAMPLES = 60
TOL = 1e-9


@pytest.fixture(scope="module")
def hand():
    plant = MultibodyPlant(time_step=1e-3)
    Parser(plant).AddModels(str(SDF))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("palm"))
    plant.Finalize()
    return plant, plant.CreateDefaultContext()


def random_q(rng, n=N_SAMPLES):
    return rng.uniform(kin.JOINT_LOWER, kin.JOINT_UPPER, size=(n, kin.NUM_JOINTS))


def test_joint_order(hand):
    plant, _ = hand
    assert plant.num_positions() == plant.num_velocities() == kin.NUM_JOINTS
    names = [None] * kin.NUM_JOINTS
    for i in plant.GetJointIndices():
        j = plant.get_joint(i)
        if j.num_positions() == 1:
            names[j.position_start()] = j.name()
            k = kin.JOINT_NAMES.index(j.name())
            assert j.position_lower_limits()[0] == pytest.approx(kin.JOINT_LOWER[k])
            assert j.position_upper_limits()[0] == pytest.approx(kin.JOINT_UPPER[k])
    assert tuple(names) == kin.JOINT_NAMES
    for f, idx in kin.FINGER_JOINTS.items():
        assert all(kin.JOINT_NAMES[i].startswith(f) for i in idx)


@pytest.mark.parametrize("offset", [kin.L_DIST, kin.L_TIP_CENTER])
def test_fk_and_jacobian_match_plant(hand, offset):
    plant, ctx = hand
    W = plant.world_frame()
    p_B = np.array([0.0, offset, 0.0])
    err_p = err_J = 0.0
    for q in random_q(np.random.default_rng(0)):
        plant.SetPositions(ctx, q)
        for f in kin.FINGERS:
            frame = plant.GetFrameByName(f"{f}_distal_link")
            p_drake = plant.CalcPointsPositions(ctx, frame, p_B, W).ravel()
            J_drake = plant.CalcJacobianTranslationalVelocity(
                ctx, JacobianWrtVariable.kV, frame, p_B, W, W)
            err_p = max(err_p, np.abs(kin.fingertip_position(q, f, offset) - p_drake).max())
            err_J = max(err_J, np.abs(kin.fingertip_jacobian(q, f, offset) - J_drake).max())
            # The controllers' all-fingers-at-once form, against the plant too.
            p_all, J_all = kin.tip_kinematics(q, offset)
            i = kin.FINGERS.index(f)
            err_p = max(err_p, np.abs(p_all[i] - p_drake).max())
            err_J = max(err_J, np.abs(J_all[i] - J_drake).max())
        Jh = kin.hand_jacobian(q, offset)
        assert Jh.shape == (9, 8)
        np.testing.assert_allclose(kin.fingertip_positions(q, offset).ravel(),
                                   [c for f in kin.FINGERS
                                    for c in kin.fingertip_position(q, f, offset)])
    print(f"offset {offset}: max FK err {err_p:.3g} m, max J err {err_J:.3g}")
    assert err_p < TOL
    assert err_J < TOL


def test_jacobian_finite_differences():
    h, err = 1e-6, 0.0
    for q in random_q(np.random.default_rng(1), 20):
        for f in kin.FINGERS:
            J = kin.fingertip_jacobian(q, f)
            J_fd = np.column_stack([
                (kin.fingertip_position(q + h * e, f) - kin.fingertip_position(q - h * e, f))
                / (2 * h) for e in np.eye(kin.NUM_JOINTS)])
            err = max(err, np.abs(J - J_fd).max())
            other = [i for i in range(8) if i not in kin.FINGER_JOINTS[f]]
            assert not J[:, other].any()
    assert err < 1e-8


@pytest.mark.parametrize("offset", [kin.L_DIST, kin.L_TIP_CENTER])
def test_ik_round_trip(offset):
    err_p = err_q = 0.0
    for q in random_q(np.random.default_rng(2)):
        for f in kin.FINGERS:
            p = kin.fingertip_position(q, f, offset)
            sol = kin.inverse_kinematics(p, f, offset)
            q2 = q.copy()
            q2[list(kin.FINGER_JOINTS[f])] = sol
            err_p = max(err_p, np.abs(kin.fingertip_position(q2, f, offset) - p).max())
            # Unique within the limits (except spread exactly 0 / pi).
            err_q = max(err_q, np.abs(sol - q[list(kin.FINGER_JOINTS[f])]).max())
    print(f"offset {offset}: IK round trip max err {err_p:.3g} m, {err_q:.3g} rad")
    assert err_p < TOL
    assert err_q < 1e-7


def test_ik_errors():
    far = np.array([0.0, 0.5, 0.1])
    for f in ("f1", "f2"):
        with pytest.raises(ValueError, match=f"'{f}'.*unreachable"):
            kin.inverse_kinematics(far, f)
    with pytest.raises(ValueError, match="'f3'.*unreachable"):
        kin.inverse_kinematics([0.0, -0.5, 0.1], "f3")
    with pytest.raises(ValueError, match="'f3'.*plane"):
        kin.inverse_kinematics([0.01, -0.1, 0.1], "f3")
    # Below the palm: reachable geometrically (q2 < 0) but outside the limits.
    q = np.zeros(8)
    q[kin.FINGER_JOINTS["f1"][1]] = -0.3
    p = kin.fingertip_position(q, "f1")
    with pytest.raises(ValueError, match="'f1'.*limits"):
        kin.inverse_kinematics(p, "f1")
    sol = kin.inverse_kinematics(p, "f1", check_limits=False)
    np.testing.assert_allclose(sol, [0.0, -0.3, 0.0], atol=1e-12)
    # The extended elbow reaches the same point (outside the distal limit).
    q = np.array([0.4, 1.0, 0.3, 0, 0, 0, 0, 0])
    p = kin.fingertip_position(q, "f1")
    sol = kin.inverse_kinematics(p, "f1", elbow="extended", check_limits=False)
    q[:3] = sol
    np.testing.assert_allclose(kin.fingertip_position(q, "f1"), p, atol=1e-12)
    assert sol[2] + kin.Q_OFF_DIST < 0


def test_grasp_matrix_velocities_and_wrench():
    plant = MultibodyPlant(0.0)
    body = plant.AddRigidBody("box", SpatialInertia.SolidBoxWithMass(0.2, 0.1, 0.06, 0.04))
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    W = plant.world_frame()
    rng = np.random.default_rng(3)
    err_v = err_w = 0.0
    for _ in range(10):
        quat = rng.normal(size=4)
        X_WB = RigidTransform(RotationMatrix(Quaternion(quat / np.linalg.norm(quat))),
                              rng.uniform(-0.2, 0.2, 3))
        w, v = rng.normal(size=3), rng.normal(size=3)
        plant.SetFreeBodyPose(ctx, body, X_WB)
        plant.SetFreeBodySpatialVelocity(ctx, body, SpatialVelocity(w, v))
        p_BQ = rng.uniform(-0.05, 0.05, size=(3, 3))          # columns = points
        p_WQ = X_WB.multiply(p_BQ).T                           # (3, 3) rows
        J = plant.CalcJacobianTranslationalVelocity(
            ctx, JacobianWrtVariable.kV, body.body_frame(), p_BQ, W, W)
        v_drake = J @ plant.GetVelocities(ctx)                 # (9,)
        # Body origin = COM for SolidBoxWithMass.
        G = ga.grasp_matrix(p_WQ, X_WB.translation())
        assert G.shape == (6, 9)
        err_v = max(err_v, np.abs(G.T @ np.concatenate([v, w]) - v_drake).max())
        f = rng.normal(size=(3, 3))
        r = p_WQ - X_WB.translation()
        wrench = np.concatenate([f.sum(0), np.cross(r, f).sum(0)])
        err_w = max(err_w, np.abs(G @ f.ravel() - wrench).max())
    print(f"grasp map: max velocity err {err_v:.3g} m/s, wrench err {err_w:.3g}")
    assert err_v < TOL
    assert err_w < 1e-12
    r = np.array([0.1, -0.2, 0.3])
    np.testing.assert_allclose(ga.skew(r) @ [1.0, 2.0, 3.0], np.cross(r, [1, 2, 3]),
                               atol=1e-15)
    np.testing.assert_array_equal(ga.contact_map_A(r), ga.grasp_matrix([r], np.zeros(3)))


def test_distal_axis_points_match_fingertip_position():
    rng = np.random.default_rng(11)
    for _ in range(20):
        q = rng.uniform(kin.JOINT_LOWER, kin.JOINT_UPPER)
        for f in kin.FINGERS:
            offsets = (0.0, kin.L_TIP_CENTER, kin.L_DIST)
            P = kin.distal_axis_points(q, f, offsets)
            for p, off in zip(P[1:], offsets[1:]):
                np.testing.assert_allclose(p, kin.fingertip_position(q, f, off), atol=1e-12)


def test_small_vector_helpers_match_numpy_and_drake():
    """The per-step scalar forms: cross against numpy's, the quaternion's and the
    rotation vector's matrices and the rotation log against Drake's."""
    from pydrake.common.eigen_geometry import AngleAxis

    from bh_drake.object_kinematics import quaternion_to_rotation, rotation_exp, rotation_log
    rng = np.random.default_rng(7)
    for _ in range(200):
        a, b = rng.normal(size=3), rng.normal(size=3)
        np.testing.assert_allclose(ga.cross(a, b), np.cross(a, b), atol=1e-14)
        np.testing.assert_allclose(ga.cross(a[None], b[None]), np.cross(a, b)[None], atol=1e-14)
        wxyz = rng.normal(size=4) * rng.uniform(0.1, 3.0)     # not unit: it normalises
        R = RotationMatrix(Quaternion(wxyz / np.linalg.norm(wxyz))).matrix()
        np.testing.assert_allclose(quaternion_to_rotation(wxyz), R, atol=1e-14)
        r = rng.normal(size=3) * 10.0 ** rng.uniform(-9, 0.5)
        angle = np.linalg.norm(r)
        R = RotationMatrix(AngleAxis(angle, r / angle)).matrix()
        np.testing.assert_allclose(rotation_exp(r), R, atol=1e-14)
        aa = RotationMatrix(R).ToAngleAxis()
        np.testing.assert_allclose(rotation_log(R), aa.angle() * aa.axis(), atol=1e-14)
    for angle in (1e-10, 1.0, np.pi - 1e-3):       # Shepperd's branches, near 0 and pi
        for axis in np.eye(3):
            R = RotationMatrix(AngleAxis(angle, axis)).matrix()
            np.testing.assert_allclose(rotation_log(R), angle * axis, atol=1e-14)
    np.testing.assert_array_equal(rotation_exp(np.zeros(3)), np.eye(3))


def test_hand_ik_equals_the_per_finger_ik():
    """The fingertip reference's one-call IK gives inverse_kinematics' values
    bit for bit, and the first failing finger's error."""
    rng = np.random.default_rng(5)
    for q in random_q(rng):
        P = kin.tip_kinematics(q, kin.L_TIP_CENTER)[0]
        got = kin.hand_inverse_kinematics(P, kin.L_TIP_CENTER)
        want = np.concatenate([kin.inverse_kinematics(P[i], f, kin.L_TIP_CENTER)
                               for i, f in enumerate(kin.FINGERS)])
        assert got.tobytes() == want.tobytes()
    P = kin.tip_kinematics(np.full(8, 0.5), kin.L_TIP_CENTER)[0]
    far, off_plane = P.copy(), P.copy()
    far[1] = [0.0, 0.5, 0.1]
    off_plane[2, 0] = 0.01
    with pytest.raises(ValueError, match="'f2'.*unreachable"):
        kin.hand_inverse_kinematics(far, kin.L_TIP_CENTER)
    with pytest.raises(ValueError, match="'f3'.*plane"):
        kin.hand_inverse_kinematics(off_plane, kin.L_TIP_CENTER)


@pytest.mark.parametrize("x_r", [[0.001, -0.002, 0.0005], [0.02, -0.02, 0.0]])
def test_the_fingertip_references_kernels_equal_their_numpy_form(x_r):
    """tip_targets + joint_reference, to the bit, against the same algebra in
    numpy (the clamped finger of the second case gets zero rates)."""
    rng = np.random.default_rng(3)
    p_touch = kin.tip_kinematics(np.full(8, 0.4), kin.L_TIP_CENTER)[0]
    normals = rng.normal(size=(3, 3))
    normals[2, 0] = 0.0                     # f3 moves in its plane
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    lo, hi = -0.01, 0.01
    xr, vr, ar = np.array(x_r), rng.normal(size=3), rng.normal(size=3)
    P, gate = kin.tip_targets(xr, p_touch, normals, lo, hi)
    inside = (xr > lo) & (xr < hi)
    assert np.array_equal(P, p_touch + np.minimum(np.maximum(xr, lo), hi)[:, None] * normals)
    assert np.array_equal(gate, inside.astype(float))
    q = np.full(8, 0.4)
    sol = kin.tip_rates_along(q, normals, kin.L_TIP_CENTER)
    finger_of = np.array([i for i, f in enumerate(kin.FINGERS) for _ in kin.FINGER_JOINTS[f]])
    want = np.concatenate([q, sol * (vr * inside)[finger_of], sol * (ar * inside)[finger_of]])
    assert np.array_equal(kin.joint_reference(q, normals, kin.L_TIP_CENTER, vr, ar, gate), want)
