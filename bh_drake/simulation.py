"""Running a diagram with a monitor that stops on divergence, keeping the logs,
and shows a progress bar of simulated time on stderr."""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import EventStatus

_QUIET = [False]


def set_quiet(quiet: bool) -> None:
    """``--quiet``: no progress bars (they are off anyway when stderr is not a TTY)."""
    _QUIET[0] = bool(quiet)


def progress_bar(total: float, label: str):
    """A tqdm bar of simulated seconds on stderr, or None when it is not shown."""
    if _QUIET[0] or not sys.stderr.isatty():
        return None
    from tqdm import tqdm
    return tqdm(total=round(total, 3), desc=label, unit="sim s", file=sys.stderr,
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


def _monitor(plant, checks, check_every: int, bar, hooks=()):
    count = [0]

    def monitor(root_context):
        for hook in hooks:
            hook(root_context)
        pc = plant.GetMyContextFromRoot(root_context)
        x = plant.GetPositionsAndVelocities(pc)
        t = root_context.get_time()
        if not np.all(np.isfinite(x)):
            return EventStatus.Failed(plant, f"non-finite plant state at t={t:.4f} s")
        count[0] += 1
        if count[0] % check_every:
            return EventStatus.Succeeded()
        if bar is not None and count[0] % (5 * check_every) == 0:
            bar.update(round(t - bar.n, 3))
        for check in checks:
            why = check(plant, pc)
            if why:
                return EventStatus.Failed(plant, f"{why} at t={t:.4f} s")
        return EventStatus.Succeeded()
    return monitor


def simulate(diagram, duration: float, plant, checks: list[Callable] = (),
             context=None, check_every: int = 10,
             config: SimulatorConfig | None = None, label: str = "",
             hooks: list[Callable] = ()) -> SimResult:
    """Advances ``diagram`` to ``duration`` s.

    Every step the plant state must be finite, and every ``check_every`` steps
    each ``checks`` item, called as ``check(plant, plant_context)``, may return
    a string naming a failure (e.g. "object dropped"). The run then stops at
    that time with ``ok=False`` and the message; loggers keep what they
    recorded up to it. ``config`` (Drake's SimulatorConfig) is applied to the
    simulator; ``label`` names the progress bar (experiment and controller).
    ``hooks``, each called as ``hook(root_context)`` after every step (and at
    initialization) before the checks, may change the context's parameters and
    locks for the next step (bh8.TransmissionSync switches the BH8-280's clutches).
    """
    simulator = Simulator(diagram, context) if context is not None else Simulator(diagram)
    if config is not None:
        ApplySimulatorConfig(config, simulator)
    root = simulator.get_mutable_context()
    bar = progress_bar(duration, label)
    simulator.set_monitor(_monitor(plant, checks, check_every, bar, hooks))
    simulator.Initialize()
    start = time.perf_counter()
    try:
        simulator.AdvanceTo(duration)
        ok, msg = True, ""
    except RuntimeError as e:
        ok, msg = False, _monitor_message(str(e))
    finally:
        if bar is not None:
            bar.close()
    return SimResult(ok, root.get_time(), time.perf_counter() - start, msg, simulator)


def _monitor_message(text: str) -> str:
    # Drake wraps the monitor's message in its own sentence; keep ours.
    for marker in ("non-finite", "object"):
        i = text.find(marker)
        if i >= 0:
            return text[i:].splitlines()[0].rstrip(". \"'")
    return text.strip().splitlines()[0] if text.strip() else "simulation failed"
