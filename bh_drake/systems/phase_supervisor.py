"""Which phase the experiment is in, and which torque/reference source is live."""
import bisect

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import InputPortIndex, LeafSystem


# The period of a one-shot event: longer than any run.
_NEVER_AGAIN = 1e9


def switch_ticks(start_times, time_step: float) -> list[int]:
    """The plant ticks n (times n * time_step) at which the phase changes:
    the first n with start_k <= n * time_step + 1e-9, per phase k >= 1."""
    ticks = set()
    for start in start_times[1:]:
        n = max(int(start / time_step) - 1, 0)
        while n > 0 and (n - 1) * time_step + 1e-9 >= start:
            n -= 1
        while n * time_step + 1e-9 < start:
            n += 1
        ticks.add(n)
    return sorted(ticks)


class PhaseSupervisor(LeafSystem):
    """Phase index k (discrete state) from the phases' start times.

    @system
    name: PhaseSupervisor
    output_ports:
    - phase            k as a float vector (for logging)
    - port_selector    InputPortIndex(k + 1), for Drake's PortSwitch
    @endsystem

    A PortSwitch's selector is its input 0; declare its data inputs in phase
    order after it, so phase k's input has index k + 1.

    Phase k begins at ``start_times[k]`` (start_times[0] = 0). The state changes
    in an update at the first of the plant's ticks n * time_step at or after
    it (1e-9 s of slack), so every system sees the switch at the same tick.
    There is one update event per switch, not one a step (a periodic event
    whose period outlasts any run, at that tick): between switches Drake calls
    no Python here, and the selector, a function of the state alone, is
    computed once a phase. The tick is the same double as the plant's own
    (Drake's periodic times are offset + k period, here 0 + n time_step).
    """

    def __init__(self, start_times, time_step: float):
        super().__init__()
        self._starts = np.asarray(start_times, float)
        self._starts_list = self._starts.tolist()      # bisect: numpy's call costs more
        self._selectors = [InputPortIndex(k + 1) for k in range(len(self._starts_list))]
        state = self.DeclareDiscreteState(1)
        for tick in switch_ticks(self._starts_list, time_step):
            self.DeclarePeriodicDiscreteUpdateEvent(_NEVER_AGAIN, tick * time_step, self._update)
        self.DeclareStateOutputPort("phase", state)     # a copy in C++, no Python call
        self.DeclareAbstractOutputPort(
            "port_selector", lambda: AbstractValue.Make(InputPortIndex(1)),
            self._calc_selector, prerequisites_of_calc={self.xd_ticket()})

    def _update(self, context, discrete_state):
        t = context.get_time()
        k = max(bisect.bisect_right(self._starts_list, t + 1e-9) - 1, 0)
        # ``discrete_state`` holds the state as it is: set only at a new phase.
        if k != context.get_discrete_state(0).get_value()[0]:
            discrete_state.set_value(0, [k])

    def _calc_selector(self, context, output):
        # The indices made once: constructing one costs more than the rest of the call.
        output.set_value(self._selectors[int(context.get_discrete_state(0).get_value()[0])])

    def num_phases(self) -> int:
        return len(self._starts)

    def get_output_port_phase(self):
        return self.get_output_port(0)

    def get_output_port_selector(self):
        return self.get_output_port(1)
