"""The slip criteria (bh_drake.metrics.contact_slip, object_motion_in_hand)
against hand calculations: a fingertip that stays where it is on a moving
object has not slipped; one sliding 3 mm over a still object has slipped 3 mm;
one pressing deeper along its normal has not; a turning object's rotation is
its angle. They read the hand's and the object's motion only, so a point
contact and a hydroelastic patch are judged alike; on the nominal grasp the two
contact models agree to a fraction of the bounds (the last test)."""
import numpy as np
import pytest
from pydrake.common.eigen_geometry import Quaternion
from pydrake.math import RotationMatrix

from bh_drake.experiments.grasp import simulate_grasp
from bh_drake.load import load_config
from bh_drake.metrics import IN_CONTACT_N, contact_slip, object_motion_in_hand
from bh_drake.sweep.spec import load_spec

T = np.linspace(0.0, 2.0, 201)
P_O = np.array([[0.03, 0.0, 0.0], [-0.03, 0.01, 0.0], [0.0, -0.03, 0.01]])
N_O = np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])   # into the object
FN = np.full((T.size, 3), 5.0)


def _object_turning(rate_rad_s: float, p0=(0.0, 0.0, 0.1), v=(0.0, 0.0, 0.0)):
    """(N, 13) states of an object turning about z at ``rate`` and moving at v."""
    x = np.zeros((T.size, 13))
    for k, t in enumerate(T):
        x[k, :4] = RotationMatrix.MakeZRotation(rate_rad_s * t).ToQuaternion().wxyz()
        x[k, 4:7] = np.asarray(p0) + np.asarray(v) * t
    return x


def _carried(x, p_O):
    """(N, 3, 3) points fixed at p_O (3, 3) on the object, in W; and the normals
    N_O carried along, (N, 9)."""
    out, n = np.zeros((len(x), 3, 3)), np.zeros((len(x), 3, 3))
    for k, s in enumerate(x):
        R = RotationMatrix(Quaternion(s[:4])).matrix()
        out[k], n[k] = s[4:7] + p_O @ R.T, N_O @ R.T
    return out, n.reshape(len(x), 9)


def test_tips_carried_by_a_moving_object_have_not_slipped():
    x = _object_turning(0.2, v=(0.001, 0.0, 0.0))
    tips, n = _carried(x, P_O)
    assert contact_slip(T, x, tips, n, FN, 0.0)["contact_slip_mm"] == pytest.approx(0, abs=1e-9)
    m = object_motion_in_hand(T, x, 0.0)
    assert m["object_rotation_deg"] == pytest.approx(np.degrees(0.4), rel=1e-9)
    assert m["object_translation_mm"] == pytest.approx(2.0, rel=1e-9)      # 1 mm/s x 2 s


def test_a_tip_sliding_over_a_still_object_has_slipped_as_far():
    x = _object_turning(0.0)
    tips, n = _carried(x, P_O)
    tips[:, 1, 1] += 0.003 * T / T[-1]            # finger 2 slides 3 mm along y
    assert contact_slip(T, x, tips, n, FN, 0.0)["contact_slip_mm"] == pytest.approx(3.0)
    assert contact_slip(T, x, tips, n, FN, 0.0, 1.0)["contact_slip_mm"] == \
        pytest.approx(1.5, rel=1e-2)               # the window ends at 1 s
    m = object_motion_in_hand(T, x, 0.0)
    assert m["object_rotation_deg"] == 0.0 and m["object_translation_mm"] == 0.0


def test_pressing_deeper_is_not_slip_and_a_finger_counts_only_while_it_touches():
    x = _object_turning(0.0)
    tips, n = _carried(x, P_O)
    tips[:, 0, 0] -= 0.001 * T / T[-1]             # finger 1 presses 1 mm deeper (-x)
    tips[:100, 2] += [0.01, 0.0, 0.0]              # finger 3 elsewhere before it touches
    fn = FN.copy()
    fn[:100, 2] = 0.5 * IN_CONTACT_N
    assert contact_slip(T, x, tips, n, fn, 0.0)["contact_slip_mm"] == pytest.approx(0, abs=1e-9)
    assert contact_slip(T, x, tips, n, 0 * fn, 0.0)["contact_slip_mm"] == 0.0
    assert np.isnan(contact_slip(T, x, tips, n, fn, 5.0)["contact_slip_mm"])


def test_the_two_contact_models_agree_on_the_nominal_box_grasp():
    """The default preset (hydroelastic) and the fast one (point contact) on the
    nominal grasp: both hold the box still in the hand, within the bounds of
    sweeps/grasp_robustness.yaml, and their slip differs by under a millimetre."""
    bounds = load_spec("sweeps/grasp_robustness.yaml").success
    runs = {p: simulate_grasp(load_config(p), "afim").metrics for p in ("default", "fast")}
    for m in runs.values():
        assert m["contact_slip_mm"] <= bounds["contact_slip_mm"]["max"], runs
        assert m["object_rotation_deg"] <= bounds["object_rotation_deg"]["max"], runs
    assert abs(runs["default"]["contact_slip_mm"] - runs["fast"]["contact_slip_mm"]) < 1.0, runs
