"""Where a step of the default pipeline goes, phase by phase (cProfile).

    python benchmarks/profile_step.py [OUT_DIR] [TOP] [REPEATS]

Runs simulate_manipulation(load_config(), "hosm")'s diagram (approach -> AFIM
grasp -> object-space HOSM) in windows: approach [0, t_grasp), grasp
[t_grasp, takeover), hold [takeover, t_manip) (the object law holds the object
on its pedestal) and manipulation [t_manip, t_end]. Per window:

* ``python_us_per_step``: the closed loop's wall time per step (no profiler)
  less that of its floor, the same plant replaying the run's logged torques
  from a C++ TrajectorySource (bh_drake.bench.build_replay_diagram), over the
  same window: what the Python chain adds, as ``bh-drake bench``'s
  ``pipeline.python_us_per_step`` over the whole run. Each window's wall time
  is the least of REPEATS (default 1) runs of each, as other jobs on the
  cores only ever add to it. ``cpu_*``: the same from this process's CPU
  time (time.process_time), which other jobs on the cores disturb far less.
* ``callbacks``: the Python functions Drake calls from C++ (ports' calcs,
  updates, the monitor), as calls a step, and ``callbacks_per_step`` their
  sum: each call into Python costs its dispatch (pybind11, the ports' Evals)
  beside its body.
* ``top``: the TOP (default 25) functions by own time under cProfile, each as
  microseconds per step and share of the profiled step (the profiler slows the
  Python part, so shares of Python are over-stated against the plant's C++,
  which shows as the builtin ``AdvanceTo``).

Writes OUT_DIR/profile_step.json (default out/bench) and prints a table.
"""
import cProfile
import json
import pstats
import sys
import time
from pathlib import Path

from bh_drake.bench import build_replay_diagram
from bh_drake.diagrams import build_grasp_diagram
from bh_drake.experiments.grasp import grasp_run
from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.load import load_config
from bh_drake.simulation import _Run


def _windows(setup):
    ends = (setup.t_grasp, setup.takeover(True), setup.t_manip, setup.t_end(True))
    names = ("approach", "grasp", "hold", "manipulation")
    return list(zip(names, (0.0,) + ends[:-1], ends))


def _walls(run, windows, profile=False):
    """Per window: wall time (s), this process's CPU time (s) and, with
    ``profile``, its pstats.Stats."""
    out = {}
    for name, _start, end in windows:
        prof = cProfile.Profile() if profile else None
        if prof:
            prof.enable()
        start, cpu = time.perf_counter(), time.process_time()
        res = run.advance(end)
        wall, cpu = time.perf_counter() - start, time.process_time() - cpu
        if prof:
            prof.disable()
        if not res.ok:
            raise RuntimeError(f"{name}: {res.message}")
        out[name] = (wall, cpu, pstats.Stats(prof) if prof else None)
    return out


def _closed_loop(cfg, setup, profile):
    gd = build_grasp_diagram(cfg, setup, "afim", None, "hosm")
    run = _Run(gd.diagram, gd.station, [], 10, cfg.simulator)
    walls = _walls(run, _windows(setup), profile)
    res = run.advance(setup.t_end(True))
    return gd, res, walls


def _top(stats, wall, steps, top):
    rows = []
    for (path, line, func), (_cc, calls, tt, _ct, _callers) in stats.stats.items():
        rows.append({"function": f"{Path(path).name}:{line}({func})", "calls_per_step":
                     calls / steps, "us_per_step": 1e6 * tt / steps, "share": tt / wall})
    rows.sort(key=lambda r: -r["us_per_step"])
    return rows[:top]


def _callbacks(stats, steps) -> dict:
    """{function: calls a step} of the Python functions Drake calls from C++
    (their caller is the builtin AdvanceTo, or an Eval of a port from another
    Python function): each is one dispatch from the
    framework into Python, whatever its body costs. A count, so unlike the
    times it does not drift with the host."""
    rows = {}
    for (path, line, func), (_cc, _calls, _tt, _ct, callers) in stats.stats.items():
        n = sum(c[0] for key, c in callers.items()
                if key[0] == "~" and ("AdvanceTo" in key[2] or ".Eval>" in key[2]))
        if n:
            rows[f"{Path(path).name}:{line}({func})"] = n / steps
    return dict(sorted(rows.items(), key=lambda kv: -kv[1]))


def _least(runs):
    """Per window, the least wall and CPU times of ``runs`` (dicts of _walls)."""
    return {name: (min(r[name][0] for r in runs), min(r[name][1] for r in runs))
            for name in runs[0]}


def profile_step(top: int = 25, repeats: int = 1) -> dict:
    cfg = load_config()
    setup = make_grasp_setup(cfg)
    dt = cfg.plant.time_step
    plain, floor = [], []
    for _ in range(repeats):
        gd, res, walls = _closed_loop(cfg, setup, profile=False)
        plain.append(walls)
        g = grasp_run(cfg, gd, "afim", res)
        diagram, station = build_replay_diagram(cfg, setup, g.t, g.torque)
        floor.append(_walls(_Run(diagram, station, [], 10, cfg.simulator), _windows(setup)))
    plain, floor = _least(plain), _least(floor)
    _gd, _res, profiled = _closed_loop(cfg, setup, profile=True)
    doc = {}
    for name, start, end in _windows(setup):
        steps = round((end - start) / dt)
        (wall, cpu), (floor_wall, floor_cpu) = plain[name], floor[name]
        pwall, _pcpu, stats = profiled[name]
        doc[name] = {"t": [start, end], "steps": steps, "us_per_step": 1e6 * wall / steps,
                     "floor_us_per_step": 1e6 * floor_wall / steps,
                     "python_us_per_step": 1e6 * (wall - floor_wall) / steps,
                     "cpu_us_per_step": 1e6 * cpu / steps,
                     "cpu_floor_us_per_step": 1e6 * floor_cpu / steps,
                     "cpu_python_us_per_step": 1e6 * (cpu - floor_cpu) / steps,
                     "profiled_us_per_step": 1e6 * pwall / steps,
                     "callbacks": _callbacks(stats, steps),
                     "top": _top(stats, pwall, steps, top)}
        doc[name]["callbacks_per_step"] = sum(doc[name]["callbacks"].values())
    return doc


if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/bench")
    doc = profile_step(int(sys.argv[2]) if len(sys.argv) > 2 else 25,
                       int(sys.argv[3]) if len(sys.argv) > 3 else 1)
    out.mkdir(parents=True, exist_ok=True)
    (out / "profile_step.json").write_text(json.dumps(doc, indent=2) + "\n")
    for name, w in doc.items():
        print(f"{name} t={w['t'][0]:g}-{w['t'][1]:g} s: {w['us_per_step']:.0f} us/step, floor "
              f"{w['floor_us_per_step']:.0f}, Python {w['python_us_per_step']:.0f}; CPU "
              f"{w['cpu_us_per_step']:.0f}, floor {w['cpu_floor_us_per_step']:.0f}, Python "
              f"{w['cpu_python_us_per_step']:.0f} (profiled {w['profiled_us_per_step']:.0f}); "
              f"{w['callbacks_per_step']:.1f} calls into Python a step")
        for r in w["top"]:
            print(f"  {r['function'][:70]:70s} {r['us_per_step']:7.1f} us "
                  f"{100 * r['share']:5.1f}%  x{r['calls_per_step']:.1f}")
