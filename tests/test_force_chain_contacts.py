"""The grasp's force laws per contact, for any number of contacts: AFIM's
trajectory (eq. 36-37), IMC's setpoint and the impedance filter (eq. 32)
closed on a spring at each contact, F_n = k X_r (the grasp's force loop
along each push direction, without the hand). Hand calculations: AFIM's
integral takes every contact to its F_d; IMC with X_d = 0 settles at
k F_d / (K_I + k). Four contacts are four independent loops: the first three
are the three-contact run's bits."""
import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain

from bh_drake.config import AfimConfig, ImpedanceConfig
from bh_drake.systems.adaptive_force_trajectory import AdaptiveForceTrajectory
from bh_drake.systems.impedance_filter import ImpedanceFilter
from bh_drake.systems.impedance_setpoint import ImpedanceSetpoint

DT = 1e-3
F_D = np.array([1.0, 1.5, 2.0, 0.5])             # N, per contact
K_TRUE = np.array([2000.0, 3000.0, 4000.0, 2500.0])   # N/m, each contact's stiffness
K_EST = 1.3 * K_TRUE                              # the law's estimate, 30% high


def _force_loop(law: str, n: int, t_end: float = 3.0) -> np.ndarray:
    """F_n (N) at t_end of the loop law -> impedance filter -> spring, n contacts."""
    imp, fd, k = ImpedanceConfig(), F_D[:n], K_TRUE[:n]
    b = DiagramBuilder()
    xd = b.AddSystem(AdaptiveForceTrajectory(fd, K_EST[:n], AfimConfig(), DT) if law == "afim"
                     else ImpedanceSetpoint(np.zeros(n)))
    filt = b.AddSystem(ImpedanceFilter(imp.mass, imp.damping, imp.stiffness, fd, DT, 0.0))
    spring = b.AddSystem(MatrixGain(np.diag(k)))
    b.Connect(xd.GetOutputPort("desired_position"), filt.get_input_port_desired_position())
    b.Connect(filt.GetOutputPort("regulated_position"), spring.get_input_port())
    b.Connect(spring.get_output_port(), filt.get_input_port_normal_forces())
    b.Connect(spring.get_output_port(), xd.GetInputPort("normal_forces"))
    log = LogVectorOutput(spring.get_output_port(), b, publish_period=DT)
    diagram = b.Build()
    sim = Simulator(diagram)
    sim.AdvanceTo(t_end)
    return log.FindLog(sim.get_context()).data().T


@pytest.mark.parametrize("n", [1, 2, 4])
def test_afim_takes_every_contact_to_its_desired_force(n):
    f = _force_loop("afim", n)
    np.testing.assert_allclose(f[-1], F_D[:n], rtol=1e-3)


def test_imc_at_the_surface_settles_where_the_hand_calculation_says():
    f = _force_loop("imc_surface", 4)
    K_I = ImpedanceConfig().stiffness
    np.testing.assert_allclose(f[-1], K_TRUE * F_D / (K_I + K_TRUE), rtol=1e-3)


@pytest.mark.parametrize("law", ["afim", "imc_surface"])
def test_a_fourth_contact_leaves_the_other_three_bit_for_bit(law):
    four, three = _force_loop(law, 4, 1.0), _force_loop(law, 3, 1.0)
    np.testing.assert_array_equal(four[:, :3], three)


def _rows(force, point):
    """One contact row of summarize_contacts: force on the object, point, no moment,
    the force's direction as the fallback normal."""
    return np.r_[force, point, np.zeros(3), force]


def test_the_contact_summary_has_a_slot_per_finger_and_a_fourth_leaves_three_alone():
    """A sphere of radius 0.03 m at the origin, pushed radially by each finger
    (and the rest, a pedestal from below): each finger's force, centroid,
    inward normal, normal force |f| and zero moment about the centroid."""
    from bh_drake.contact_summary import SHAPE_CODES, summarize_contacts, summary_parts
    r = 0.03
    dirs = np.array([[1.0, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]])
    rows = [_rows(-2.0 * (k + 1) * d, r * d) for k, d in enumerate(dirs)]
    rows.append(_rows(np.array([0, 0, 4.0]), np.array([0, 0, -r])))       # the pedestal
    q, half, sphere = np.array([1.0, 0, 0, 0]), np.full(3, r), SHAPE_CODES["sphere"]
    four = summarize_contacts(np.array([0, 1, 2, 3, -1]), np.array(rows), q, np.zeros(3),
                              sphere, half, 4)
    parts, at = {}, 0
    for name, size in summary_parts(4):
        parts[name], at = four[at:at + size], at + size
    assert at == four.size
    np.testing.assert_allclose(parts["normal_forces"], [2.0, 4.0, 6.0, 8.0])
    np.testing.assert_allclose(parts["contact_normals"].reshape(4, 3), -dirs)
    np.testing.assert_allclose(parts["contact_points"].reshape(4, 3), r * dirs)
    np.testing.assert_allclose(parts["contact_moments"], 0.0, atol=1e-15)
    np.testing.assert_allclose(parts["external_wrench"], [0, 0, 4.0, 0, 0, 0], atol=1e-15)
    # Three fingers, the fourth's contact left out: the same numbers in their slots.
    three = summarize_contacts(np.array([0, 1, 2, -1]), np.array(rows[:3] + rows[4:]), q,
                               np.zeros(3), sphere, half, 3)
    at3 = 0
    for name, size in summary_parts(3):
        k = size // 3 if name != "external_wrench" else None
        got = parts[name] if k is None else parts[name][:size]
        np.testing.assert_array_equal(three[at3:at3 + size], got, err_msg=name)
        at3 += size


@pytest.mark.parametrize("n", [2, 4])
def test_internal_forces_and_the_balanced_ratio_for_n_contacts(n):
    """Two antipodal contacts on a 4 cm box, or four (two a side, 1 cm either
    side of the centre line): the squeeze exerts no wrench, meets every
    normal's magnitude, needs no friction; two contacts leave G rank 5 (the
    twist about their line)."""
    from bh_drake.grasp_analysis import _internal_forces, grasp_matrix, internal_forces, null_rank
    from bh_drake.grasp_planning import balanced_force_ratio
    side = np.array([[0.02, 0.0, 0.0], [-0.02, 0.0, 0.0]]) if n == 2 else \
        np.array([[0.02, 0.01, 0], [0.02, -0.01, 0], [-0.02, 0.01, 0], [-0.02, -0.01, 0.0]])
    normals = -np.sign(side[:, :1]) * np.array([1.0, 0, 0])
    p_o = np.zeros(3)
    G = grasp_matrix(side, p_o)
    assert null_rank(np.linalg.svd(G)[1]) == (5 if n == 2 else 6)
    ratio, friction = balanced_force_ratio(side, p_o, normals)
    np.testing.assert_allclose(ratio, np.ones(n))
    assert friction < 1e-9
    m = np.linspace(1.0, 2.0, n) if n == 4 else np.ones(2)
    m[-1] = m[:n // 2].sum() - m[n // 2:-1].sum()    # the sides balance along x (friction
    # carries the couple their offsets leave)
    for f in (internal_forces(G, normals, m), _internal_forces(G, normals, m)):
        np.testing.assert_allclose(G @ f, 0.0, atol=1e-12)
        np.testing.assert_allclose(np.sum(f.reshape(n, 3) * normals, axis=1), m, atol=1e-12)
