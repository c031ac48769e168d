"""The Dask engine: worker deaths (once: the row still arrives; always:
status crashed), a Python error (status error), run_tasks against a serial
run, and every listening socket of a sweep's process tree on loopback."""
import json
import subprocess
import time

import pytest
from browser_util import all_listening_sockets, is_loopback
from sweep_util import (
    ROOT,
    bh_drake,
    descendants,
    joints_spec,
    kill_leftovers,
    subprocess_env,
    wait_gone,
    write_spec,
)

from bh_drake.parallel import ALLOWED_FAILURES, cluster_kwargs, has_dashboard_support
from bh_drake.sweep.results import load_results, results_dir

HOOK = "sweep_hooks:crashing_hosm"


@pytest.fixture
def crash_plan(tmp_path, monkeypatch):
    """Markers folder; the hook's plan by disturbance.frequency (Hz), in the
    environment the spawned worker processes inherit."""
    markers = tmp_path / "markers"
    markers.mkdir()
    plan = {"dir": str(markers), "once": [2.0], "always": [3.0], "error": [4.0]}
    monkeypatch.setenv("BH_DRAKE_TEST_CRASH", json.dumps(plan))
    monkeypatch.setenv("PYTHONPATH", subprocess_env()["PYTHONPATH"])
    return markers


def test_worker_deaths_and_errors(tmp_path, crash_plan):
    from bh_drake.sweep.run import SweepOptions, run_sweep
    spec = joints_spec(controllers=[HOOK, "ctc"], success={},
                       parameters={"disturbance.frequency": {"grid": [1.0, 2.0, 3.0, 4.0]}})
    out = tmp_path / "sweep"
    outcome = run_sweep(spec, out, SweepOptions(workers=2, quiet=True, report=False))
    df = load_results(out, dedupe=False)
    assert len(df) == 8 and not df.duplicated(["sample_id", "controller"]).any()
    assert outcome.unfinished == 0 and outcome.written == 8
    row = {(r["disturbance.frequency"], r["controller"]): r for r in df.to_dict("records")}
    # killed its worker on the first attempt, retried elsewhere: the row arrived, ok
    assert (crash_plan / "once-2.0").exists()
    assert row[2.0, HOOK]["status"] == "ok" and row[2.0, HOOK]["final_error_rad"] > 0
    # killed every worker it ran on: crashed after allowed-failures + 1 attempts
    assert row[3.0, HOOK]["status"] == "crashed" and not row[3.0, HOOK]["success"]
    assert "KilledWorker" in row[3.0, HOOK]["message"]
    assert len(list(crash_plan.glob("always-3.0-*"))) == ALLOWED_FAILURES + 1
    # a Python exception: status error with its one-line message
    assert row[4.0, HOOK]["status"] == "error"
    assert "RuntimeError: test error" in row[4.0, HOOK]["message"]
    assert "\n" not in row[4.0, HOOK]["message"]
    # every other run (the ones queued behind the deaths included) is ok
    others = [r for k, r in row.items() if k not in ((3.0, HOOK), (4.0, HOOK))]
    assert len(others) == 6 and all(r["status"] == "ok" for r in others)
    assert not list(results_dir(out).glob(".*.tmp"))


def test_retried_row_equals_a_run_in_this_process(tmp_path, crash_plan):
    """The row of the task whose first worker died equals the same run here."""
    from bh_drake.sweep.results import metric_names
    from bh_drake.sweep.run import SweepOptions, plan_sweep, run_sweep
    from bh_drake.sweep.task import run_task
    spec = joints_spec(controllers=[HOOK], success={}, samples=3,
                       parameters={"disturbance.frequency": {"grid": [1.0, 2.0]}})
    out = tmp_path / "sweep"
    run_sweep(spec, out, SweepOptions(workers=2, quiet=True, report=False))
    assert (crash_plan / "once-2.0").exists()
    plan = plan_sweep(spec, tmp_path / "fresh")
    df = load_results(out)
    sid = next(s.sample_id for s in plan.samples if s.params["disturbance.frequency"] == 2.0)
    stored = df[df["sample_id"] == sid].iloc[0]
    here = run_task("joints", plan.configs[sid], HOOK)      # not in a worker: no crash
    for m in metric_names("joints"):
        if m in here["values"]:
            assert stored[m] == here["values"][m], m


def plain(results) -> list:
    """Each run_plain result's metrics and status, as plain data."""
    return [{"metrics": {k: r.metrics for k, r in runs.items()},
             "status": {k: r.status.message for k, r in runs.items()}} for runs in results]


def test_run_tasks_equals_a_serial_run(tmp_path):
    from bh_drake.config import to_dict
    from bh_drake.load import load_config
    from bh_drake.parallel import run_tasks
    from bh_drake.experiments.table import run_plain
    calls = [("joints", to_dict(load_config(None, ["duration=0.3", "joints.ramp_time=0.1",
                                                   f"uncertainty.mass_scale={s}"])),
              None, str(tmp_path / f"{where}{s}"))
             for s in (0.9, 1.4) for where in ("parallel", "serial")]
    parallel = plain(run_tasks("bh_drake.experiments.table:run_plain", calls[0::2],
                               workers=2))
    serial = plain([run_plain(*c) for c in calls[1::2]])
    assert parallel == serial
    assert all(set(r["metrics"]) == {"hosm", "smc", "ctc"} for r in parallel)
    assert (tmp_path / "parallel0.9" / "fig5_f3_torque_smc_vs_hosm.png").is_file()
    # a callable (pickled by reference), and a plain argument that is not a tuple
    assert run_tasks(abs, [-1, -2.5, 3], workers=2) == [1, 2.5, 3]


def test_cluster_binds_loopback_and_no_dashboard_unless_asked():
    off, on = cluster_kwargs(2), cluster_kwargs(2, dashboard=True)
    assert off["host"] == "127.0.0.1" and off["dashboard_address"] is None
    assert off["scheduler_kwargs"]["dashboard"] is False
    assert off["scheduler_kwargs"]["dashboard_address"].startswith("127.0.0.1:")
    assert on["dashboard_address"].startswith("127.0.0.1:")
    assert off["threads_per_worker"] == 1 and off["processes"] is True


def _wait_for_tree(proc, min_pids: int, timeout_s: float = 90.0):
    """Polls the process tree of ``proc`` until ``min_pids`` of its processes
    listen; {pid: [(address, port)]} of every listening socket seen."""
    seen = {}
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and proc.poll() is None:
        pids = [proc.pid] + descendants(proc.pid)
        for pid, addr, port in all_listening_sockets(pids):
            seen.setdefault(pid, set()).add((addr, port))
        if len(seen) >= min_pids:
            break
        time.sleep(0.1)
    return seen


def test_every_listening_socket_of_a_sweep_is_loopback(tmp_path):
    spec = write_spec(tmp_path / "s.yaml", joints_spec(samples=8))
    args = ["sweep", spec, "--out", tmp_path / "out", "--workers", 2, "--quiet"]
    if has_dashboard_support():
        args.append("--dashboard")
    proc = subprocess.Popen(bh_drake(*args), cwd=ROOT, env=subprocess_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    tree = []
    try:
        seen = _wait_for_tree(proc, min_pids=3)        # the driver and two workers
        tree = [proc.pid] + descendants(proc.pid)
    finally:
        proc.kill()
        proc.communicate(timeout=30)
        kill_leftovers(wait_gone(tree, 30))
    sockets = [(pid, a, p) for pid, s in seen.items() for a, p in s]
    assert len(seen) >= 3, f"listening processes seen: {seen}"
    assert len(seen[proc.pid]) >= 2               # scheduler and nannies, in the driver
    assert all(is_loopback(a) for _, a, _ in sockets), sockets
