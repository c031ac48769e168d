"""Running a diagram with a monitor that stops on divergence, keeping the logs,
and shows a progress bar of simulated time on stderr."""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from typing import Callable

from pydrake.systems.analysis import (
    ApplySimulatorConfig,
    InitializeParams,
    Simulator,
    SimulatorConfig,
)
from pydrake.systems.framework import EventStatus
from tqdm import tqdm

_QUIET = [False]


def set_quiet(quiet: bool) -> None:
    """``--quiet``: no progress bars (they are off anyway when stderr is not a TTY)."""
    _QUIET[0] = bool(quiet)


def progress_bar(total: float, label: str, start: float = 0.0):
    """A tqdm bar of simulated seconds on stderr (from ``start`` to ``total``),
    or None when it is not shown."""
    if _QUIET[0] or not sys.stderr.isatty():
        return None
    return tqdm(total=round(total, 3), initial=round(start, 3), desc=label, unit="sim s",
                file=sys.stderr,
                leave=False, bar_format="{desc}: {n:.2f}/{total:.2f} sim s {bar} "
                                        "[{elapsed}<{remaining}]")


@dataclass
class SimResult:
    ok: bool
    t_end: float           # s, simulated time reached
    wall_time: float       # s
    message: str = ""
    simulator: object = None   # keeps the context (and the loggers' data) alive

    @property
    def context(self):
        return self.simulator.get_context()


_SUCCEEDED = EventStatus.Succeeded()      # made once: monitors return it at every step

def _monitor(station, checks, check_every: int, bar, count=None):
    # count: the monitor's calls so far, one per step and one at Initialize (a
    # branch carries its prefix's on, so the checks fall on the same steps).
    count = [0] if count is None else count
    plant, step = station.plant, station.step_monitor()

    def monitor(root_context):
        why = step(root_context)
        if why:
            return EventStatus.Failed(plant, why)
        count[0] += 1
        if count[0] % check_every:
            return _SUCCEEDED
        t = root_context.get_time()
        if bar is not None and count[0] % (5 * check_every) == 0:
            bar.update(round(t - bar.n, 3))
        pc = plant.GetMyContextFromRoot(root_context)
        for check in checks:
            why = check(plant, pc)
            if why:
                return EventStatus.Failed(plant, f"{why} at t={t:.4f} s")
        return _SUCCEEDED
    return monitor


def simulate(diagram, duration: float, station, checks: list[Callable] = (),
             context=None, check_every: int = 10,
             config: SimulatorConfig | None = None, label: str = "") -> SimResult:
    """Advances ``diagram``, which holds the hand ``station``
    (a bh_drake.station.Station with a plant), to ``duration`` s.

    Every step the plant state must be finite, and every ``check_every`` steps
    each ``checks`` item, called as ``check(plant, plant_context)``, may return
    a string naming a failure (e.g. "object dropped"). The run then stops at
    that time with ``ok=False`` and the message; loggers keep what they
    recorded up to it. ``config`` (Drake's SimulatorConfig) is applied to the
    simulator; ``label`` names the progress bar (experiment and controller).
    The station's ``step_monitor()`` runs after every step (and at
    initialization) before the checks: the driver's after_step, which may
    change the plant's locks and constraints for the next step
    (bh_drake.hands.base.Driver), and the finite-state check
    (bh_drake.station.Station).
    """
    run = _Run(diagram, station, checks, check_every, config, context)
    return run.advance(duration, label)


class SharedPrefix:
    """A simulation of ``diagram`` up to ``t_fork`` s (the monitor of
    ``simulate``; ``select(context)`` applied first), from which branches go on.

    A branch equals ``simulate`` of its own selection from t = 0 to the bit
    provided nothing the selection sets is read before ``t_fork``
    (tests/test_manipulation.py checks it on the manipulate experiment). Its
    monitor's count carries on, so the checks fall on the same steps. A prefix
    that stops early is every branch's result, and a branch's ``wall_time``
    counts the shared part too. ``result``: the prefix's SimResult. (A
    prefix's state cannot go on in another diagram: the plant's sampled
    contact results name its own SceneGraph's geometry ids.)"""

    def __init__(self, diagram, t_fork: float, station, select=None, checks=(),
                 check_every: int = 10, config: SimulatorConfig | None = None,
                 label: str = ""):
        context = diagram.CreateDefaultContext()
        if select is not None:
            select(context)
        self._diagram, self._station = diagram, station
        self._args = (checks, check_every, config)
        self._run = _Run(diagram, station, checks, check_every, config, context)
        self.result = self._run.advance(t_fork, f"{label} (shared)")

    def branch(self, duration: float, select=None, label: str = "") -> SimResult:
        """Goes on to ``duration`` from a clone of the prefix's context (the
        loggers' data with it), ``select`` applied."""
        if not self.result.ok:
            return self.result
        context = self._run.context.Clone()
        if select is not None:
            select(context)
        checks, check_every, config = self._args
        run = _Run(self._diagram, self._station, checks, check_every, config, context,
                   count=self._run.count[0] - 1)
        res = run.advance(duration, label)
        res.wall_time += self.result.wall_time
        return res


class _Run:
    """A Simulator with the monitor of ``simulate``, advanced in segments."""

    def __init__(self, diagram, station, checks, check_every, config, context=None,
                 count=None):
        self.simulator = Simulator(diagram, context) if context is not None \
            else Simulator(diagram)
        self.context = self.simulator.get_mutable_context()
        t = self.context.get_time()
        if config is not None:
            ApplySimulatorConfig(config, self.simulator)
        if count is not None:               # a branch: not back to config.start_time
            self.context.SetTime(t)
        self.count = [0 if count is None else count]
        self._monitor_args = (station, checks, check_every)
        # A branch's context is mid-run: its initialization events have run.
        self._branch, self._initialized, self._wall = count is not None, False, 0.0

    def advance(self, t: float, label: str = "") -> SimResult:
        station, checks, check_every = self._monitor_args
        bar = progress_bar(t, label, self.context.get_time())
        self.simulator.set_monitor(_monitor(station, checks, check_every, bar, self.count))
        if not self._initialized:
            self.simulator.Initialize(
                InitializeParams(suppress_initialization_events=self._branch))
            self._initialized = True
        start = time.perf_counter()
        try:
            self.simulator.AdvanceTo(t)
            ok, msg = True, ""
        except RuntimeError as e:
            ok, msg = False, _monitor_message(str(e))
        finally:
            if bar is not None:
                bar.close()
        self._wall += time.perf_counter() - start
        return SimResult(ok, self.context.get_time(), self._wall, msg, self.simulator)


def _monitor_message(text: str) -> str:
    # Drake wraps the monitor's message in its own sentence; keep ours.
    for marker in ("non-finite", "object"):
        i = text.find(marker)
        if i >= 0:
            return text[i:].splitlines()[0].rstrip(". \"'")
    return text.strip().splitlines()[0] if text.strip() else "simulation failed"
