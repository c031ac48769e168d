"""Where the Python chain's time goes, system by system.

    python benchmarks/bench_python_chain.py [OUT_DIR] [TIMES...]

Builds the default pipeline (AFIM grasp, then object-space HOSM), advances it to
each of TIMES (s; default 2.0, in the grasp's hold, and 4.5, in the
manipulation), and times each Python system's own work there: every output's
calc and discrete update of the grasp and manipulation systems, called
directly on that context with their inputs already cached, so a system's
upstream is not counted. Microseconds per call, best of 5 rounds of 200 calls;
writes OUT_DIR/python_chain.json (default out/bench) and prints a table.

The sum is what one step costs in Python when each calc runs once per step;
the pipeline's ``python_us_per_step`` (``bh-drake bench``) adds the framework's
port evaluations and the calls a step makes twice.
"""
import json
import sys
import time
from pathlib import Path

from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector

from bh_drake.load import load_config
from bh_drake.diagrams import build_grasp_diagram
from bh_drake.grasp_setup import make_grasp_setup

# The calc and update methods of each system (name, output size; None: an update).
METHODS = {
    "ContactForceSensor": [("_calc_summary", 45)],
    "ObjectSlidingModeController": [("_calc", 8), ("_update", None)],
    "SlidingModeJointController": [("_calc_force", 8), ("_update_integral", None)],
    "FingertipReference": [("_calc", 24)],
    "ExpectedContactTorque": [("_calc", 8)],
    "AdaptiveForceTrajectory": [("_update", None)],
    "ImpedanceFilter": [("_update", None)],
    "PhaseSupervisor": [("_update", None)],
}


def _leaves(diagram):
    for system in diagram.GetSystems():
        if hasattr(system, "GetSystems"):
            yield from _leaves(system)
        else:
            yield system


def _cost_us(fn, context, arg, rounds=5, calls=200) -> float:
    best = float("inf")
    for _ in range(rounds):
        start = time.perf_counter()
        for _ in range(calls):
            fn(context, arg)
        best = min(best, (time.perf_counter() - start) / calls)
    return 1e6 * best


def chain_costs(times) -> dict:
    cfg = load_config()
    gd = build_grasp_diagram(cfg, make_grasp_setup(cfg), "afim", None, "hosm")
    simulator = Simulator(gd.diagram)
    simulator.Initialize()
    doc = {}
    for t in times:
        simulator.AdvanceTo(t)
        root = simulator.get_context()
        rows = {}
        for system in _leaves(gd.diagram):
            for name, size in METHODS.get(type(system).__name__, []):
                context = system.GetMyContextFromRoot(root)
                arg = BasicVector(size) if size else system.AllocateDiscreteVariables()
                getattr(system, name)(context, arg)       # its inputs now cached
                rows[f"{system.get_name()}.{name}"] = _cost_us(getattr(system, name),
                                                               context, arg)
        doc[f"t={t:g}"] = {"us": rows, "total_us": sum(rows.values())}
    return doc


if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/bench")
    times = [float(a) for a in sys.argv[2:]] or [2.0, 4.5]
    doc = chain_costs(times)
    out.mkdir(parents=True, exist_ok=True)
    (out / "python_chain.json").write_text(json.dumps(doc, indent=2) + "\n")
    for at, block in doc.items():
        print(f"{at} s")
        for key, us in block["us"].items():
            print(f"  {key:45s} {us:8.1f} us")
        print(f"  {'total':45s} {block['total_us']:8.1f} us")
