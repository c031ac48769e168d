"""``bh-drake run``: every experiment implemented so far, one folder each."""
import json
from pathlib import Path

from ..config import Config
from ..report import print_grasp_table, print_joint_table
from .common import ExperimentFailed
from .grasp import run_grasp
from .joints import run_joints


def run_all(cfg: Config, out: Path, meshcat=None) -> dict:
    """Writes DIR/joints/, DIR/grasp/ and DIR/metrics.json holding each
    experiment's metrics under its name; an experiment that stops early does
    not stop the others (the failure is raised at the end). The manipulation
    experiment and the pipeline join here as they are built."""
    out = Path(out)
    results, failures = {}, []
    for name, title, run, table in (
            ("joints", "joints (Figs 3-5)", run_joints, print_joint_table),
            ("grasp", "grasp (Fig 8)", run_grasp, print_grasp_table)):
        try:
            runs = run(cfg, out / name, meshcat)
        except ExperimentFailed as e:
            failures.append(f"{name}: {e}")
            runs = None
        results[name] = json.loads((out / name / "metrics.json").read_text())
        print(f"== {title} ==")
        table(results[name]["controllers"] if runs is None
              else {k: r["metrics"] for k, r in runs.items()})
    (out / "metrics.json").write_text(json.dumps(results, indent=2) + "\n")
    if failures:
        raise ExperimentFailed("; ".join(failures))
    return results
