"""The wall-clock times of a control loop's ticks, for its rate and jitter."""
import time

from pydrake.systems.framework import EventStatus, LeafSystem


class LoopClock(LeafSystem):
    r"""Records (simulated time s, wall time s) at every tick of a periodic loop.

    @system
    name: LoopClock
    @endsystem

    A periodic publish event every ``period`` s from 0, the period of the
    loop it times (an LcmPublisherSystem's): Drake runs the publish events
    due at one time together, so each record is within microseconds of that
    loop's publish. ``ticks`` is a list of (t, wall) pairs, wall from
    ``time.time()`` (the clock a message's utime is stamped with). No ports.
    """

    def __init__(self, period: float):
        super().__init__()
        self.period = float(period)
        self.ticks: list[tuple[float, float]] = []
        self.DeclarePeriodicPublishEvent(self.period, 0.0, self._tick)

    def _tick(self, context):
        self.ticks.append((context.get_time(), time.time()))
        return EventStatus.Succeeded()
