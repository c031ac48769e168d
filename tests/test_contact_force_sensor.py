"""ContactForceSensor on a plate resting on three upturned fingertips."""
import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from bh_drake.hands.paper import kinematics as kin
from bh_drake.load import load_config
from bh_drake.plant import make_controller_plant
from bh_drake.registry import make
from bh_drake.simulation import simulate
from bh_drake.station import AddHandStation, ObjectPlacement

PLATE_MASS = 0.12


@pytest.fixture(scope="module")
def resting_plate():
    """Proximal links vertical, distal links bent 40 deg inward, a plate dropped
    3 mm onto the three tips; no pedestal."""
    cfg = load_config(overrides=["object.shape=box", "object.size=[0.12, 0.12, 0.02]",
                                 f"object.mass={PLATE_MASS}", "uncertainty.mass_scale=1.0",
                                 "disturbance.amplitude=0"])
    q_hold = np.zeros(8)
    for f in kin.FINGERS:
        q_hold[kin.FINGER_JOINTS[f][-2]] = np.pi / 2 - kin.Q_OFF_PROX
    top = max(kin.fingertip_position(q_hold, f, kin.L_TIP_CENTER)[2] for f in kin.FINGERS)
    p_WO = [0.0, 0.0, top + kin.TIP_RADIUS + 0.01 + 0.003]
    builder = DiagramBuilder()
    h = AddHandStation(builder, cfg, ObjectPlacement((0.12, 0.12, 0.02), np.array(p_WO), None))
    ctrl = builder.AddSystem(make("joint", "ctc", make_controller_plant(cfg), cfg))
    des = builder.AddSystem(ConstantVectorSource(np.concatenate([q_hold, np.zeros(8)])))
    acc = builder.AddSystem(ConstantVectorSource(np.zeros(8)))
    builder.Connect(h.port("hand_state"), ctrl.get_input_port_estimated_state())
    builder.Connect(des.get_output_port(), ctrl.get_input_port_desired_state())
    builder.Connect(acc.get_output_port(), ctrl.get_input_port_desired_acceleration())
    builder.Connect(ctrl.get_output_port_generalized_force(), h.torque_input())
    log = LogVectorOutput(h.port("contact_forces"), builder, 1e-3)
    nlog = LogVectorOutput(h.port("normal_forces"), builder, 1e-3)
    others = {name: LogVectorOutput(h.port(name), builder, 1e-3)
              for name in ("contact_points", "contact_moments", "external_wrench")}
    xlog = LogVectorOutput(h.port("object_state"), builder, 1e-3)
    diagram = builder.Build()
    # The hand must start at the hold pose, not at zero.
    context = diagram.CreateDefaultContext()
    h.plant.SetPositions(h.plant.GetMyMutableContextFromRoot(context), h.hand, q_hold)
    res = simulate(diagram, 1.0, h, context=context)
    assert res.ok, res.message
    RESTING_WRENCH_LOGS.update({k: lg.FindLog(res.context).data().T.copy()
                                for k, lg in {**others, "object_state": xlog}.items()})
    return (log.FindLog(res.context).sample_times(), log.FindLog(res.context).data().T,
            nlog.FindLog(res.context).data().T)


RESTING_WRENCH_LOGS = {}


def test_finger_forces_balance_gravity(resting_plate):
    t, f, _ = resting_plate
    total = f[t > 0.8].reshape(-1, 3, 3).sum(axis=1).mean(axis=0)
    assert total[2] == pytest.approx(PLATE_MASS * 9.81, rel=0.01)
    assert np.linalg.norm(total[:2]) < 0.01 * PLATE_MASS * 9.81


def test_every_finger_carries_load_and_pushes_along_its_normal(resting_plate):
    t, f, fn = resting_plate
    late = t > 0.8
    assert np.all(fn[late].mean(axis=0) > 0.2)          # ~0.39 N each
    assert np.all(f[late].reshape(-1, 3, 3)[:, :, 2] > 0)


def test_forces_are_zero_before_touching(resting_plate):
    t, f, fn = resting_plate
    early = t < 0.01        # the plate starts 3 mm above the tips
    assert np.all(f[early] == 0.0) and np.all(fn[early] == 0.0)


def test_finger_wrenches_about_the_com_balance_gravity(resting_plate):
    """The reported wrench (force at p_WC_i plus the moment m_i about it, and the
    non-finger contacts) is the whole contact wrench: on the plate at rest it
    cancels gravity, moments about the COM included."""
    t, f, _ = resting_plate
    logs = RESTING_WRENCH_LOGS
    late = t > 0.8
    f = f[late].reshape(-1, 3, 3)
    p = logs["contact_points"][late].reshape(-1, 3, 3)
    m = logs["contact_moments"][late].reshape(-1, 3, 3)
    p_WO = logs["object_state"][late, 4:7]
    moment = (np.cross(p - p_WO[:, None, :], f) + m).sum(axis=1) \
        + logs["external_wrench"][late, 3:]
    weight_lever = PLATE_MASS * 9.81 * 0.05       # N m: the weight 5 cm off the COM, for scale
    assert np.abs(moment.mean(axis=0)).max() < 1e-3 * weight_lever
    assert np.all(logs["external_wrench"][late] == 0.0)      # no pedestal here
