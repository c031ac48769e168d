"""The object-space law on any hand (bh_drake.object_law, Hand.object_contacts):
the plant-based contact Jacobians are the paper's closed forms on the paper's
hand, and on a hand with more joints than contact rows (the Allegro's 16
against 12) the law's joint accelerations move every contact with the object."""
import numpy as np

from bh_drake.compiled import read_only
from bh_drake.grasp_analysis import grasp_matrix
from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.hands import hand
from bh_drake.hands.base import Hand
from bh_drake.load import load_config
from bh_drake.object_law import law_parameters, object_law


def _contacts(h, q, rng, idle: int):
    n = h.num_fingers()
    p = h.tip_centers(q) + rng.normal(0.0, 0.005, (n, 3))
    normals = rng.normal(size=(n, 3))
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    normals[idle] = 0.0                  # this finger touches nothing this step
    plan = rng.normal(size=(n, 3))
    plan /= np.linalg.norm(plan, axis=1)[:, None]
    return p.ravel(), normals.ravel(), rng.normal(0.0, 1e-3, 3 * n), plan


def test_the_plant_based_contacts_are_the_paper_hands_closed_forms():
    paper, rng = hand("paper"), np.random.default_rng(0)
    for trial in range(5):
        q = rng.uniform(0.1, 1.2, paper.num_joints())
        args = _contacts(paper, q, rng, idle=trial % 3)
        closed, plant = paper.object_contacts(q, *args), Hand.object_contacts(paper, q, *args)
        for a, b in zip(closed, plant):
            np.testing.assert_allclose(a, b, atol=1e-11)
    # The idle finger sits at its planned push on its tip sphere, with no moment.
    p_c, n_c, m_c, _, _ = closed
    idle = (trial % 3)
    np.testing.assert_allclose(n_c[idle], args[3][idle])
    np.testing.assert_allclose(p_c[idle], paper.tip_centers(q)[idle]
                               + paper.tip_radii()[idle] * args[3][idle], atol=1e-12)
    assert not m_c[idle].any()


def test_on_a_redundant_hand_the_joints_move_every_contact_with_the_object():
    """J q_r'' = G^T a: each contact point's acceleration (its Jacobian's
    part) is the commanded object twist's at that point, 12 rows from 16 joints."""
    cfg = load_config("allegro")
    setup, h = make_grasp_setup(cfg), hand("allegro")
    plan, nq = setup.plan, h.num_joints()
    q = plan.q_touch
    p_c, n_c, m_c, J, J_w = h.object_contacts(q, plan.p_WC.ravel(), plan.n_W.ravel(),
                                              np.zeros(12), plan.n_W)
    assert J.shape == (12, nq) and J_w.shape == (12, nq)
    obj = np.r_[1.0, 0, 0, 0, plan.p_WO, np.zeros(6)]
    x = np.zeros(20 + 2 * nq)
    x[1:4], x[4:13] = plan.p_WO, np.eye(3).ravel()
    des = np.zeros(18)
    des[12:18] = [0.1, -0.2, 0.3, 1.0, -0.5, 0.2]          # a_d: m/s^2, rad/s^2
    params = law_parameters(0.05, 10.0, 20.0, np.zeros(6), np.eye(6), 1e-6 * np.eye(3),
                            False, (30.0, 100.0))
    contacts = (p_c, n_c, m_c, J, J_w)
    qdd, tau = object_law(obj, des, read_only(x), (np.zeros(nq), np.zeros(nq)), contacts,
                          np.ones(4), params)
    assert qdd.shape == (nq,) and tau.shape == (nq,)
    along = grasp_matrix(p_c, plan.p_WO).T @ des[12:18]
    np.testing.assert_allclose(J @ qdd, along, atol=1e-9)
    # A posture away from the latched one is pulled back in J's null space only:
    # the contacts' accelerations are the same, the joints' are not.
    posture = np.linspace(-0.1, 0.1, nq)
    qdd_back, tau_back = object_law(obj, des, read_only(x), (np.zeros(nq), posture),
                                    contacts, np.ones(4), params)
    np.testing.assert_allclose(J @ qdd_back, along, atol=1e-9)
    null = qdd_back - qdd
    assert null @ posture < 0 and np.linalg.norm(null) > 1.0
    np.testing.assert_array_equal(tau_back, tau)
