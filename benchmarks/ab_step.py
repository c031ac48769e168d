"""What a change saves a step, measured against a git ref in the same process.

    python benchmarks/ab_step.py REF [OUT_DIR] [CONFIG] [REPEATS]

The measuring host's speed drifts by tens of percent within seconds, more
than most changes save, so two timings run one after the other (or two
processes side by side) cannot tell a 5% cut from noise. Here both versions
run in one process: REF's ``bh_drake`` (``git archive``, imported as
``bh_drake_ref``) and the working tree's, each building the default pipeline
(approach -> AFIM grasp -> object-space HOSM, as benchmarks/profile_step.py)
and advancing it alternately in 20 ms pieces (who goes first alternating), so
a slow spell of the host falls on both. Per phase (approach, grasp, hold,
manipulate): the CPU time a step of each, and REF's less the tree's, the
least of REPEATS (default 2) runs. The first run of a fresh REF compiles its
numba kernels (about a minute), before anything is timed.

Writes OUT_DIR/ab_step.json (default out/bench) and prints it.
"""
import importlib
import json
import subprocess
import sys
import tempfile
from pathlib import Path

from bh_drake.bench import advance_paired, phase_ends

REPO = Path(__file__).resolve().parents[1]


def export_ref(ref: str, where: Path) -> str:
    """REF's package under ``where`` as bh_drake_ref; returns the package name.
    The hand registry names its hands by dotted path: those point at the copy."""
    archive = subprocess.run(["git", "-C", str(REPO), "archive", ref, "bh_drake"],
                             check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(where)], input=archive, check=True)
    (where / "bh_drake").rename(where / "bh_drake_ref")
    hands = where / "bh_drake_ref" / "hands" / "__init__.py"
    hands.write_text(hands.read_text().replace('"bh_drake.hands.', '"bh_drake_ref.hands.'))
    return "bh_drake_ref"


def pipeline(package: str, config):
    """(the pipeline's _Run, its setup, the plant step) of ``package``."""
    mod = {name: importlib.import_module(f"{package}.{name}")
           for name in ("diagrams", "grasp_setup", "load", "simulation")}
    cfg = mod["load"].load_config(config)
    setup = mod["grasp_setup"].make_grasp_setup(cfg)
    gd = mod["diagrams"].build_grasp_diagram(cfg, setup, "afim", None, "hosm")
    return mod["simulation"]._Run(gd.diagram, gd.station, [], 10, cfg.simulator), setup, \
        cfg.plant.time_step


def paired_run(packages, config) -> dict:
    """{package: {phase: CPU s}} of one paired run of each package's pipeline."""
    runs = {p: pipeline(p, config) for p in packages}
    ends = {p: phase_ends(setup) for p, (_, setup, _) in runs.items()}
    if len({tuple(e.values()) for e in ends.values()}) != 1:
        raise RuntimeError("the two versions' phases differ: not the same experiment")
    return {"cpu": advance_paired({p: run for p, (run, _, _) in runs.items()},
                                  ends[packages[0]]),
            "ends": ends[packages[0]], "dt": runs[packages[0]][2]}


def ab_step(ref: str, config=None, repeats: int = 2) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        sys.path.insert(0, tmp)
        packages = (export_ref(ref, Path(tmp)), "bh_drake")
        runs = [paired_run(packages, config) for _ in range(repeats + 1)][1:]  # 1st: compile
    ends, dt = runs[0]["ends"], runs[0]["dt"]
    doc, start = {"ref": ref, "config": config or "default", "repeats": repeats}, 0.0
    for window, end in ends.items():
        steps = round((end - start) / dt)
        ref_us, new_us = (min(1e6 * r["cpu"][p][window] / steps for r in runs)
                          for p in packages)
        doc[window] = {"t": [start, end], "steps": steps, "ref_us_per_step": ref_us,
                       "tree_us_per_step": new_us, "saved_us_per_step": ref_us - new_us}
        start = end
    return doc


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    out = Path(sys.argv[2] if len(sys.argv) > 2 else "out/bench")
    doc = ab_step(sys.argv[1], sys.argv[3] if len(sys.argv) > 3 else None,
                  int(sys.argv[4]) if len(sys.argv) > 4 else 2)
    out.mkdir(parents=True, exist_ok=True)
    (out / "ab_step.json").write_text(json.dumps(doc, indent=2) + "\n")
    print(json.dumps(doc, indent=2))
