"""Sweep throughput on this machine (measured, never asserted in tests).

``bench_sweep`` runs the same small joints sweep serially in this process
and on local Dask clusters of 1 and 2 worker processes, and reports for each
the runs and samples per minute over the whole call (cluster start
included) and in steady state (first result to last).
"""
from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ..parallel import open_client, token_of
from .engine import finished, submit_runs
from .run import plan_sweep
from .task import run_task

# The bench's sweep: joints, 3 controllers, a 2 x 2 grid, 0.6 s simulated a run.
BENCH_SPEC = {"experiment": "joints", "controllers": ["hosm", "smc", "ctc"], "samples": 4,
              "seed": 1, "base": {"duration": 0.6, "joints.ramp_time": 0.2},
              "parameters": {"uncertainty.mass_scale": {"grid": [0.8, 1.3]},
                             "disturbance.frequency": {"grid": [1.0, 5.0]},
                             "disturbance.amplitude": {"uniform": [0.002, 0.01]}},
              "success": {"final_error_rad": {"max": 1.0e-3}}}


_SPIN = "x = 0\nfor i in range(8_000_000):\n    x += i\n"


def parallel_capacity() -> dict:
    """How many cores this process tree gets now: the wall time of one
    CPU-bound Python process, and of two at once (2 free cores: ratio ~1;
    one core taken by another job: ~2)."""

    def spin(n: int) -> float:
        start = time.perf_counter()
        procs = [subprocess.Popen([sys.executable, "-c", _SPIN]) for _ in range(n)]
        for p in procs:
            p.wait()
        return time.perf_counter() - start
    one, two = spin(1), spin(2)
    return {"one_process_s": one, "two_processes_s": two, "ratio": two / one,
            "effective_cores": min(2.0, 2 * one / two)}


def _rates(n_runs: int, n_controllers: int, total_s: float, arrivals: list[float]) -> dict:
    steady = arrivals[-1] - arrivals[0] if len(arrivals) > 1 else float("nan")
    per_min = 60.0 / total_s
    doc = {"runs": n_runs, "wall_s": total_s, "runs_per_min": n_runs * per_min,
           "samples_per_min": n_runs / n_controllers * per_min}
    if steady == steady and steady > 0:
        doc["steady_runs_per_min"] = (len(arrivals) - 1) * 60.0 / steady
        doc["steady_samples_per_min"] = doc["steady_runs_per_min"] / n_controllers
    return doc


def _serial(plan) -> dict:
    runs, start, arrivals = plan.todo(), time.perf_counter(), []
    for _, ctrl, cfg in runs:
        run_task(plan.spec.experiment, cfg, ctrl)
        arrivals.append(time.perf_counter() - start)
    return _rates(len(runs), len(plan.spec.controllers), time.perf_counter() - start,
                  arrivals)


def _on_cluster(plan, workers: int) -> dict:
    runs, start, arrivals = plan.todo(), time.perf_counter(), []
    with open_client(workers, quiet=True) as client:
        client.wait_for_workers(workers, timeout=120)
        ready = time.perf_counter() - start
        futures, _ = submit_runs(client, plan.spec.experiment, runs,
                                 token_of(f"bench{workers}{time.time_ns()}"))
        for _fut, result, error in finished(futures):
            if error is not None or result["status"] != "ok":
                raise RuntimeError(f"bench run failed: {error or result['message']}")
            arrivals.append(time.perf_counter() - start)
    doc = _rates(len(runs), len(plan.spec.controllers), time.perf_counter() - start,
                 arrivals)
    doc["cluster_start_s"] = ready
    return doc


def bench_sweep(out=None, workers=(1, 2), samples: int | None = None,
                serial: bool = True) -> dict:
    """Throughput of BENCH_SPEC (``samples`` draws per grid cell) serially
    and on each worker count; written to OUT/bench_sweep.json if ``out``."""
    with tempfile.TemporaryDirectory() as tmp:
        plan = plan_sweep(BENCH_SPEC, Path(tmp) / "bench", samples)
    doc = {"machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                       "platform": platform.platform(),
                       "load_average_1min": os.getloadavg()[0],
                       "parallel_capacity": parallel_capacity()},
           "spec": plan.spec.to_yaml(), "samples": len(plan.samples),
           "controllers": list(plan.spec.controllers), "results": {}}
    if serial:
        doc["results"]["serial_in_process"] = _serial(plan)
    for w in workers:
        doc["results"][f"workers_{w}"] = _on_cluster(plan, w)
    if out is not None:
        out = Path(out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "bench_sweep.json").write_text(json.dumps(doc, indent=2) + "\n")
    return doc


def format_bench(doc: dict) -> str:
    cap = doc["machine"]["parallel_capacity"]
    lines = [f"sweep bench: {doc['samples']} samples x {len(doc['controllers'])} controllers "
             f"(joints, 0.6 s simulated a run); cores free at the start: "
             f"{cap['effective_cores']:.2f} of {doc['machine']['cpus']}",
             f"{'engine':<20} {'wall s':>7} {'samples/min':>12} {'steady samples/min':>19}"]
    for name, r in doc["results"].items():
        steady = r.get("steady_samples_per_min", float("nan"))
        lines.append(f"{name:<20} {r['wall_s']:>7.1f} {r['samples_per_min']:>12.1f} "
                     f"{steady:>19.1f}")
    return "\n".join(lines)
