"""``bh-drake run``: every experiment implemented so far, one folder each."""
import json
from pathlib import Path

from ..config import Config
from ..report import print_joint_table
from .joints import run_joints


def run_all(cfg: Config, out: Path) -> dict:
    """Writes DIR/joints/ and DIR/metrics.json holding each experiment's metrics
    under its name. The grasp, manipulation and pipeline experiments join here
    as they are built."""
    out = Path(out)
    results = {}
    runs = run_joints(cfg, out / "joints")
    results["joints"] = json.loads((out / "joints" / "metrics.json").read_text())
    print("== joints (Figs 3-5) ==")
    print_joint_table({k: r["metrics"] for k, r in runs.items()})
    (out / "metrics.json").write_text(json.dumps(results, indent=2) + "\n")
    return results
