"""Does the fast preset agree with the default contact model?

    python benchmarks/bench_fast_agreement.py [OUT_DIR] [SAMPLES] [DEFAULT_DIR] [CONTROLLERS]

Runs sweeps/grasp_robustness.yaml with SAMPLES draws (default 60) on the fast
preset into OUT_DIR/agreement/fast, and on the default preset into
OUT_DIR/agreement/default unless DEFAULT_DIR, a default-preset sweep of the same
spec with at least as many samples, is given (same seed, same draws: its first
SAMPLES samples are the pairs). CONTROLLERS (comma-separated, default the
spec's) narrows the fast sweep. Writes OUT_DIR/fast_agreement.json (success
agreement, rank correlations, the disagreeing cases; `bh-drake bench` reads its
success_agreement) and prints the comparison. Both sweeps resume if rerun.
"""
import json
import shutil
import sys
from pathlib import Path

import yaml

from bh_drake.sweep.compare import compare_sweeps, format_comparison
from bh_drake.sweep.run import SweepOptions, run_sweep

SPEC = Path(__file__).resolve().parent.parent / "sweeps" / "grasp_robustness.yaml"

if __name__ == "__main__":
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "out/bench")
    samples = int(sys.argv[2]) if len(sys.argv) > 2 else 60
    default = Path(sys.argv[3]) if len(sys.argv) > 3 else out / "agreement" / "default"
    fast = out / "agreement" / "fast"
    spec = yaml.safe_load(SPEC.read_text())
    if len(sys.argv) > 4:
        spec["controllers"] = sys.argv[4].split(",")
    if len(sys.argv) <= 3:
        run_sweep(spec, default, SweepOptions(samples=samples, resume=True, quiet=True))
    run_sweep(spec, fast, SweepOptions(samples=samples, resume=True, quiet=True, config="fast"))
    doc = compare_sweeps(default, fast)
    (out / "fast_agreement.json").write_text(json.dumps(doc, indent=2, default=float) + "\n")
    shutil.copy(out / "fast_agreement.json", fast / "compare_default.json")
    print(format_comparison(doc))
