"""The PhaseSupervisor's phase: one update event per switch, at the tick the
per-step rule (phase k from the first tick at or after start_k, 1e-9 s of
slack) switches at."""
import bisect

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from bh_drake.systems.phase_supervisor import PhaseSupervisor, switch_ticks

DT = 1e-3


class PerStepPhase(LeafSystem):
    """The rule as a per-step update: the reference the one-shot events must equal."""

    def __init__(self, starts, time_step):
        super().__init__()
        self._starts = list(starts)
        state = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self.DeclareStateOutputPort("phase", state)

    def _update(self, context, discrete_state):
        k = bisect.bisect_right(self._starts, context.get_time() + 1e-9) - 1
        discrete_state.set_value(0, [max(k, 0)])


class SelectorCalls(PhaseSupervisor):
    """Counts the selector's computations."""

    def __init__(self, *args):
        super().__init__(*args)
        self.calls = 0

    def _calc_selector(self, context, output):
        self.calls += 1
        super()._calc_selector(context, output)


# Starts on a tick, just below one (inside the slack), between two, two at one tick.
STARTS = [0.0, 0.05, 0.1 - 5e-10, 0.1234, 0.1234 + 1e-4, 0.2]


def _logs(starts, t_end=0.3):
    builder = DiagramBuilder()
    new = builder.AddSystem(SelectorCalls(starts, DT))
    old = builder.AddSystem(PerStepPhase(starts, DT))
    logs = [LogVectorOutput(s.get_output_port(0), builder, DT) for s in (new, old)]
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = sim.get_mutable_context()
    sub = new.GetMyContextFromRoot(ctx)
    for t in np.arange(DT, t_end + DT / 2, DT):
        sim.AdvanceTo(t)
        new.get_output_port_selector().Eval(sub)    # read every step, as a PortSwitch does
    return new, [lg.FindLog(ctx) for lg in logs]


def test_the_phase_switches_at_the_per_step_rules_ticks():
    new, (log_new, log_old) = _logs(STARTS)
    assert np.array_equal(log_new.sample_times(), log_old.sample_times())
    assert np.array_equal(log_new.data(), log_old.data())
    # Every phase is reached (the two at one tick: the later one).
    assert set(np.unique(log_new.data())) == {0.0, 1.0, 2.0, 4.0, 5.0}


def test_the_selector_is_computed_once_a_phase_not_once_a_step():
    new, (log_new, _) = _logs(STARTS)
    phases = len(np.unique(log_new.data()))
    # One computation at each value of the state (300 steps read it).
    assert new.calls == phases


@pytest.mark.parametrize("start, tick", [(0.05, 50), (0.1 - 5e-10, 100), (0.1234, 124),
                                         (1e-10, 0), (2.4, 2400)])
def test_switch_ticks(start, tick):
    assert switch_ticks([0.0, start], DT) == [tick]
