"""AFIM's update (eq. 36-37) as a SymbolicVectorSystem against the Python system.

    python benchmarks/symbolic_afim.py [STEPS]

Would Drake's C++ evaluate AFIM's step cheaper than the call into Python? The
update written as Drake symbolic expressions (the latch and the start time as
``if_then_else``, the state and its X_d and rate rows as one vector), in a
SymbolicVectorSystem of period dt, against AdaptiveForceTrajectory (its numba
kernel), each alone in a Simulator under the same random normal forces held
a step each: microseconds a step (the least of 3 runs after a warm-up) and
the largest difference of X_d relative to its scale. Prints JSON.
"""
import json
import sys
import time

import numpy as np
from pydrake.symbolic import MakeVectorVariable, Variable, if_then_else
from pydrake.symbolic import max as sym_max
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, SymbolicVectorSystem, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from bh_drake.afim_law import (CONTACT, E_PREV, ED_FILT, INT_Q, INT_QE, INT_QED, ROWS, XD_PREV,
                               XD_RATE, gain_vector)
from bh_drake.config import Config
from bh_drake.systems.adaptive_force_trajectory import AdaptiveForceTrajectory

DT, T0 = 1e-3, 0.2
FD, K = np.array([10.0, 10.0, 20.0]), np.array([2000.0, 2000.0, 4000.0])


def _finger(x, fn, i, g):
    """Finger i's next rows {row: expression} (afim_law.afim_update's step)."""
    wp, wd, alpha1, alpha2, kp0, beta1, beta2, kd0, gamma1, gamma2 = g[:10]
    beta = DT / (g[10] + DT)
    row = {r: x[3 * r + i] for r in range(ROWS)}
    e = (FD[i] - fn[i]) / K[i]
    ed = row[ED_FILT] + beta * ((e - row[E_PREV]) / DT - row[ED_FILT])
    contact = sym_max(row[CONTACT], if_then_else(fn[i] > g[11] * FD[i], 1.0, 0.0))
    q = wp * e + wd * ed
    iq, iqe = row[INT_Q] + contact * q * DT, row[INT_QE] + contact * q * e * DT
    iqed = row[INT_QED] + contact * q * ed * DT
    xd = (FD[i] / K[i] + alpha1 * iq + alpha2 * q + (kp0 + beta1 * iqe + beta2 * q * e) * e
          + (kd0 + gamma1 * iqed + gamma2 * q * ed) * ed)
    return {INT_Q: iq, INT_QE: iqe, INT_QED: iqed, E_PREV: e, ED_FILT: ed, XD_PREV: xd,
            XD_RATE: (xd - row[XD_PREV]) / DT, CONTACT: contact}


def symbolic_afim(gains) -> SymbolicVectorSystem:
    x, fn, t = MakeVectorVariable(3 * ROWS, "x"), MakeVectorVariable(3, "fn"), Variable("t")
    g = gain_vector(gains)
    dynamics = [None] * (3 * ROWS)
    for i in range(3):
        for r, value in _finger(x, fn, i, g).items():
            dynamics[3 * r + i] = if_then_else(t >= T0 - DT / 2, value, x[3 * r + i])
    output = [x[3 * XD_PREV + i] for i in range(3)] + [x[3 * XD_RATE + i] for i in range(3)]
    return SymbolicVectorSystem(time=t, state=x, input=fn, dynamics=dynamics, output=output,
                                time_period=DT)


def run(kind: str, steps: int, gains, x0):
    """(us a step, X_d log (steps + 1, 3))."""
    times = DT * np.arange(steps + 2)
    u = np.random.default_rng(1).uniform(0.0, 25.0, (3, times.size))
    b = DiagramBuilder()
    src = b.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(times, u)))
    system = b.AddSystem(AdaptiveForceTrajectory(FD, K, gains, DT, T0) if kind == "python"
                         else symbolic_afim(gains))
    b.Connect(src.get_output_port(), system.get_input_port(0))
    log = LogVectorOutput(system.get_output_port(0), b, DT)
    simulator = Simulator(b.Build())
    if kind != "python":
        system.GetMyMutableContextFromRoot(simulator.get_mutable_context()).SetDiscreteState(x0)
    simulator.Initialize()
    start = time.perf_counter()
    simulator.AdvanceTo(steps * DT)
    wall = time.perf_counter() - start
    return wall / steps * 1e6, log.FindLog(simulator.get_context()).data().T[:, :3]


if __name__ == "__main__":
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 2000
    gains = Config().afim
    x0 = AdaptiveForceTrajectory(FD, K, gains, DT, T0).CreateDefaultContext() \
        .get_discrete_state(0).get_value().copy()
    run("python", 300, gains, x0)           # past T0: the numba kernel's first call
    times = {k: [run(k, steps, gains, x0)[0] for _ in range(3)] for k in ("python", "symbolic")}
    xd_py, xd_sym = run("python", steps, gains, x0)[1], run("symbolic", steps, gains, x0)[1]
    scale = np.abs(xd_py).max(axis=0)
    print(json.dumps({"steps": steps, "us_per_step": {k: min(v) for k, v in times.items()},
                      "us_per_step_all": times,
                      "max_xd_difference_over_scale": float((np.abs(xd_py - xd_sym) / scale).max())},
                     indent=1))
