"""Benchmark of the joint experiment: python benchmarks/bench_joints.py [OUT_DIR].

Writes OUT_DIR/bench.json (default out/bench); same as ``bh-drake bench``.
"""
import sys
from pathlib import Path

from bh_drake.bench import run_bench
from bh_drake.load import load_config

if __name__ == "__main__":
    run_bench(load_config(), Path(sys.argv[1] if len(sys.argv) > 1 else "out/bench"))
