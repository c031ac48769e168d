"""``bh-drake run``: every experiment implemented so far, one folder each."""
import json
from pathlib import Path

from ..config import Config
from ..report import (print_grasp_table, print_joint_table, print_manipulation_table,
                      print_pipeline_table)
from .common import ExperimentFailed
from .grasp import run_grasp
from .joints import run_joints
from .manipulate import run_manipulate
from .pipeline import run_pipeline


def run_all(cfg: Config, out: Path, meshcat=None) -> dict:
    """Writes DIR/joints/, DIR/grasp/, DIR/manipulate/, DIR/pipeline/ and
    DIR/metrics.json holding each one's metrics under its name, and prints the
    summary tables; an experiment that stops early does not stop the others
    (the failure is raised at the end)."""
    out = Path(out)
    results, failures, all_runs = {}, [], {}
    for name, title, run, table in (
            ("joints", "joints (Figs 3-5)", run_joints, print_joint_table),
            ("grasp", "grasp (Fig 8)", run_grasp, print_grasp_table),
            ("manipulate", "manipulate (Figs 6-7)", run_manipulate,
             print_manipulation_table)):
        try:
            all_runs[name] = run(cfg, out / name, meshcat)
        except ExperimentFailed as e:
            failures.append(f"{name}: {e}")
        results[name] = json.loads((out / name / "metrics.json").read_text())
        print(f"== {title} ==")
        table(results[name]["controllers"])
    # The pipeline is the manipulate experiment's HOSM diagram: reuse that run.
    hosm = all_runs.get("manipulate", {}).get("hosm")
    try:
        run_pipeline(cfg, out / "pipeline", meshcat, run=hosm)
    except ExperimentFailed as e:
        failures.append(f"pipeline: {e}")
    if hosm is not None and (out / "manipulate" / "replay_hosm.html").exists():
        (out / "pipeline" / "replay.html").write_text(
            (out / "manipulate" / "replay_hosm.html").read_text())
    results["pipeline"] = json.loads((out / "pipeline" / "metrics.json").read_text())
    print("== pipeline: approach -> grasp -> manipulate (one diagram) ==")
    print_pipeline_table(results["pipeline"]["controllers"]["hosm+afim"])
    (out / "metrics.json").write_text(json.dumps(results, indent=2) + "\n")
    if failures:
        raise ExperimentFailed("; ".join(failures))
    return results
