"""What each call from Drake into Python takes inside the pipeline's step.

    python benchmarks/callback_times.py [OUT_DIR] [REPEATS]

cProfile (benchmarks/profile_step.py) slows every Python call it sees, and a
body timed alone, its inputs cached, runs several times faster than in the
step, where the plant's contact step has just gone through the caches. Here
every callback the pipeline's systems give Drake (each output port's calc,
each update event's handler, lambdas too, and the simulator's monitor) is
wrapped, as it is declared, in a timer; a callback's time is its own, less
the callbacks it causes through Evals (an output computed inside another's
Eval counts for its own system). The default pipeline
(simulate_manipulation's: approach -> AFIM grasp -> object-space HOSM) runs
in the windows of profile_step; per window, per callback: microseconds a
step (the least of REPEATS runs, default 2) and calls a step, and the
closed loop's own time a step. What the wrapped callbacks do not hold is
Drake's C++ (the plant's step, the C++ systems, the Evals' dispatch).

Writes OUT_DIR/callback_times.json (default out/bench) and prints it.
"""
import functools
import json
import sys
import time
from collections import defaultdict
from pathlib import Path

from pydrake.systems.framework import LeafSystem

from bh_drake import simulation
from bh_drake.diagrams import build_grasp_diagram
from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.load import load_config

_CLOCK = time.perf_counter
_TIMES, _CALLS, _STACK = defaultdict(float), defaultdict(int), []

# (declaration, the position of its callback among the positional arguments,
# the callback's keyword, where its name is).
_DECLARATIONS = (("DeclareVectorOutputPort", 2, "calc", 0),
                 ("DeclareAbstractOutputPort", 2, "calc", 0),
                 ("DeclarePeriodicDiscreteUpdateEvent", 2, "update", None))


def _timed(name, fn):
    @functools.wraps(fn)
    def call(*args, **kwargs):
        start = _CLOCK()
        _STACK.append(0.0)
        try:
            return fn(*args, **kwargs)
        finally:
            spent, inner = _CLOCK() - start, _STACK.pop()
            _TIMES[name] += spent - inner
            _CALLS[name] += 1
            if _STACK:
                _STACK[-1] += spent
    return call


def _wrap_declaration(method, position, keyword, name_at):
    original = getattr(LeafSystem, method)

    def declare(self, *args, **kwargs):
        what = str(args[name_at]) if name_at is not None else "update"
        name = f"{type(self).__name__}.{what}"
        if keyword in kwargs:
            kwargs[keyword] = _timed(name, kwargs[keyword])
        else:
            args = list(args)
            args[position] = _timed(name, args[position])
        return original(self, *args, **kwargs)
    setattr(LeafSystem, method, declare)


def _wrap_monitor():
    original = simulation._monitor

    def monitor(*args, **kwargs):
        return _timed("Simulator.monitor", original(*args, **kwargs))
    simulation._monitor = monitor


def _windows(setup):
    ends = (setup.t_grasp, setup.takeover(True), setup.t_manip, setup.t_end(True))
    return list(zip(("approach", "grasp", "hold", "manipulation"), (0.0,) + ends[:-1], ends))


def _one_run(cfg, setup) -> dict:
    gd = build_grasp_diagram(cfg, setup, "afim", None, "hosm", log=())
    run = simulation._Run(gd.diagram, gd.station, [], 10, cfg.simulator)
    out = {}
    for name, start, end in _windows(setup):
        _TIMES.clear()
        _CALLS.clear()
        wall = _CLOCK()
        res = run.advance(end)
        wall = _CLOCK() - wall
        if not res.ok:
            raise RuntimeError(f"{name}: {res.message}")
        steps = round((end - start) / cfg.plant.time_step)
        out[name] = {"t": [start, end], "steps": steps, "us_per_step": 1e6 * wall / steps,
                     "callbacks": {k: {"us_per_step": 1e6 * t / steps,
                                       "calls_per_step": _CALLS[k] / steps}
                                   for k, t in _TIMES.items()}}
    return out


def callback_times(repeats: int = 2) -> dict:
    for declaration in _DECLARATIONS:
        _wrap_declaration(*declaration)
    _wrap_monitor()
    cfg = load_config()
    setup = make_grasp_setup(cfg)
    _one_run(cfg, setup)           # the kernels' first calls (numba's cache) out of the times
    runs = [_one_run(cfg, setup) for _ in range(repeats)]
    doc = {"repeats": repeats}
    for name in runs[0]:
        best = min(runs, key=lambda r: r[name]["us_per_step"])[name]
        rows = {k: {"us_per_step": min(r[name]["callbacks"].get(k, c)["us_per_step"]
                                       for r in runs), "calls_per_step": c["calls_per_step"]}
                for k, c in best["callbacks"].items()}
        rows = dict(sorted(rows.items(), key=lambda kv: -kv[1]["us_per_step"]))
        doc[name] = {"t": best["t"], "us_per_step": best["us_per_step"], "callbacks": rows,
                     "python_us_per_step": sum(r["us_per_step"] for r in rows.values()),
                     "calls_per_step": sum(r["calls_per_step"] for r in rows.values())}
    return doc


if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/bench")
    doc = callback_times(int(sys.argv[2]) if len(sys.argv) > 2 else 2)
    out.mkdir(parents=True, exist_ok=True)
    (out / "callback_times.json").write_text(json.dumps(doc, indent=2) + "\n")
    for name, w in doc.items():
        if not isinstance(w, dict):
            continue
        print(f"{name}: {w['us_per_step']:.0f} us a step, {w['python_us_per_step']:.0f} in "
              f"{w['calls_per_step']:.1f} Python calls")
        for k, r in w["callbacks"].items():
            print(f"  {k:50s} {r['us_per_step']:7.1f} us  {r['calls_per_step']:.2f} a step")
