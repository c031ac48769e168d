"""What one call from Drake into Python costs inside the pipeline's step.

    python benchmarks/callback_cost.py [OUT_DIR] [K] [REPEATS]

Two copies of the default pipeline (approach -> AFIM grasp -> object-space
HOSM) in one process, advanced alternately in 20 ms pieces over its grasp
phase (as benchmarks/ab_step.py); the second has K (default 20) more trivial
Python systems, each copying the 3-vector X_r (a C++ state port) to its
output, which a VectorLogSink reads every step: one Python output calc, one
Eval and one SetFromVector each a step, the least a Python LeafSystem costs.
Their CPU time a step over K is what one such call costs where the
controllers' calls run: between plant steps, with the caches cold. A second
pair adds K loggers of X_r alone, with no Python system: what the loggers
cost. The least of REPEATS (default 3) pairs.

Writes OUT_DIR/callback_cost.json (default out/bench) and prints it.
"""
import json
import sys
from pathlib import Path

from pydrake.systems.framework import LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from bh_drake import diagrams
from bh_drake.bench import advance_paired, phase_ends
from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.load import load_config
from bh_drake.simulation import _Run

class Copy(LeafSystem):
    """y = u (3): a Python system with nothing in its body."""

    def __init__(self):
        super().__init__()
        self._u = self.DeclareVectorInputPort("u", 3)
        self.DeclareVectorOutputPort("y", 3, self._calc,
                                     prerequisites_of_calc={self._u.ticket()})

    def _calc(self, context, output):
        output.SetFromVector(self._u.Eval(context))


def _build(cfg, setup, extra: int, python: bool):
    """The pipeline's _Run with ``extra`` loggers of X_r, each behind a Copy
    (``python``) or reading it directly. They are added where the diagram adds
    its loggers (diagrams.add_loggers, wrapped for this build only)."""
    add_loggers = diagrams.add_loggers

    def with_extra(builder, ports, names, period):
        source = ports["regulated_position"]
        for _ in range(extra):
            port = source
            if python:
                copy = builder.AddSystem(Copy())
                builder.Connect(source, copy.get_input_port())
                port = copy.get_output_port()
            LogVectorOutput(port, builder, period)
        return add_loggers(builder, ports, names, period)
    diagrams.add_loggers = with_extra
    try:
        gd = diagrams.build_grasp_diagram(cfg, setup, "afim", None, "hosm")
    finally:
        diagrams.add_loggers = add_loggers
    return _Run(gd.diagram, gd.station, [], 10, cfg.simulator)


def paired(cfg, setup, k: int, python: bool) -> float:
    """CPU s a step the ``k`` extra systems (or loggers) add, over the grasp phase."""
    runs = {"plain": _build(cfg, setup, 0, python), "more": _build(cfg, setup, k, python)}
    ends = phase_ends(setup)
    cpu = advance_paired(runs, {"approach": ends["approach"], "grasp": ends["grasp"]})
    steps = round((ends["grasp"] - ends["approach"]) / cfg.plant.time_step)
    return (cpu["more"]["grasp"] - cpu["plain"]["grasp"]) / steps


def callback_cost(k: int = 20, repeats: int = 3) -> dict:
    cfg = load_config()
    setup = make_grasp_setup(cfg)
    python = [paired(cfg, setup, k, True) for _ in range(repeats)]
    logger = [paired(cfg, setup, k, False) for _ in range(repeats)]
    return {"k": k, "repeats": repeats, "window": "grasp",
            "python_call_us": 1e6 * min(python) / k, "python_call_us_all": [
                1e6 * p / k for p in python],
            "logger_us": 1e6 * min(logger) / k, "logger_us_all": [1e6 * p / k for p in logger]}


if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/bench")
    doc = callback_cost(int(sys.argv[2]) if len(sys.argv) > 2 else 20,
                        int(sys.argv[3]) if len(sys.argv) > 3 else 3)
    out.mkdir(parents=True, exist_ok=True)
    (out / "callback_cost.json").write_text(json.dumps(doc, indent=2) + "\n")
    print(json.dumps(doc, indent=2))
