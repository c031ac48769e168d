"""One small sweep on a local cluster, then: sweep-replay reproduces a row's
metrics exactly, the report is rebuilt from the Parquet files (partial
results too), and the same sweep through ``--scheduler`` on a ``dask
scheduler`` with two ``dask worker`` processes gives the same rows."""
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from browser_util import all_listening_sockets, is_loopback
from sweep_util import (
    ROOT,
    bh_drake,
    descendants,
    joints_spec,
    kill_leftovers,
    stop,
    subprocess_env,
    wait_gone,
    write_spec,
)

from bh_drake.experiments.table import EXPERIMENTS
from bh_drake.sweep.results import columns, load_results, part_paths
from bh_drake.sweep.spec import parse_spec

SPEC = joints_spec(samples=2)         # 2 x 2 grid x 2 draws = 8 samples, 16 runs


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory):
    from bh_drake.sweep.run import SweepOptions, run_sweep
    out = tmp_path_factory.mktemp("sweep") / "local"
    outcome = run_sweep(SPEC, out, SweepOptions(workers=2, quiet=True))
    assert outcome.written == 16 and outcome.statuses == {"ok": 16}
    return out


def test_rows_and_columns(local_sweep):
    df = load_results(local_sweep)
    spec = parse_spec(SPEC)
    assert list(df.columns) == columns(spec)
    assert len(df) == 16 and set(df["status"]) == {"ok"}
    assert (df["success"] == (df["final_error_rad"] <= 1e-3)).all()
    assert (df["seed"] == 7).all() and set(df["controller"]) == {"hosm", "ctc"}
    assert (df["drake_version"] != "").all()


def test_replay_reproduces_the_stored_metrics_exactly(local_sweep):
    from bh_drake.sweep.replay import replay_sample
    df = load_results(local_sweep)
    stored = df[(df["sample_id"] == 5) & (df["controller"] == "ctc")].iloc[0]
    doc = replay_sample(local_sweep, 5, "ctc")
    assert doc["match"] and doc["differ"] == []
    compared = 0
    for m in EXPERIMENTS["joints"].metrics:
        if doc["replayed"][m] is not None:
            assert doc["replayed"][m] == stored[m], m          # bit for bit
            compared += 1
    assert compared >= 4
    dest = local_sweep / "replay" / "5"
    assert (dest / "fig3_joint_q2_sp1.png").is_file()
    assert json.loads((dest / "metrics.json").read_text())["controllers"]["ctc"]
    assert json.loads((dest / "replay.json").read_text())["match"] is True


def test_replay_cli_says_whether_it_matches(local_sweep):
    p = subprocess.run(bh_drake("sweep-replay", local_sweep, 2, "--controller", "hosm"),
                       cwd=ROOT, env=subprocess_env(), capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    assert "metrics match the stored row exactly" in p.stdout
    bad = subprocess.run(bh_drake("sweep-replay", local_sweep, 99), cwd=ROOT,
                         env=subprocess_env(), capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "0 to 7" in bad.stderr


def test_replay_in_meshcat_writes_replay_html(local_sweep, capsys):
    from bh_drake.sweep.replay import replay_sample
    from bh_drake.visualization import start_meshcat
    meshcat = start_meshcat()
    assert "http://localhost:" in capsys.readouterr().out
    doc = replay_sample(local_sweep, 3, "hosm", meshcat)
    assert doc["match"]
    html = (local_sweep / "replay" / "3" / "replay.html").read_text()
    assert "<html" in html.lower() and len(html) > 10_000


def test_report_from_the_parquet_files(local_sweep, tmp_path):
    from bh_drake.sweep.report import build_report
    doc = json.loads((local_sweep / "summary.json").read_text())
    df = load_results(local_sweep)
    for c in ("hosm", "ctc"):
        rows = df[df["controller"] == c]
        s = doc["controllers"][c]
        assert s["n"] == len(rows) == 8 and s["successes"] == int(rows["success"].sum())
        lo, hi = s["success_ci95"]
        assert lo <= s["success_rate"] <= hi
        assert s["metrics"]["final_error_rad"]["median"] == rows["final_error_rad"].median()
    assert doc["status"] == {"ok": 16, "error": 0, "crashed": 0} and doc["complete"]
    figures = {p.name for p in (local_sweep / "figures").glob("*.png")}
    assert {"success_rate.png", "metric_final_error_rad.png",
            "success_vs_disturbance_amplitude.png", "robustness_map_hosm.png",
            "robustness_map_ctc.png"} <= figures
    # a partial sweep: half the rows in a copy of the folder
    part = tmp_path / "partial"
    (part / "results").mkdir(parents=True)
    shutil.copy(local_sweep / "spec.yaml", part / "spec.yaml")
    table = pq.read_table(part_paths(local_sweep)[0])
    pq.write_table(table.slice(0, 6), part / "results" / "part-000000.parquet")
    partial = build_report(part)
    assert partial["rows"] == 6 and not partial["complete"]
    assert sum(c["n"] for c in partial["controllers"].values()) == 6
    assert (part / "figures" / "success_rate.png").is_file()


def _start(args, env, log: Path):
    return subprocess.Popen(args, cwd=ROOT, env=env, stdout=log.open("w"),
                            stderr=subprocess.STDOUT)


def _wait_for(path: Path, proc, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not path.exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.1)
    assert path.exists(), f"{path} was not written"


def test_scheduler_with_dask_worker_processes(local_sweep, tmp_path):
    dask = str(Path(sys.executable).parent / "dask")
    env = subprocess_env(DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES="2",
                         DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION="1.0")
    sched_file = tmp_path / "scheduler.json"
    procs = [_start([dask, "scheduler", "--host", "127.0.0.1", "--port", "0",
                     "--no-dashboard", "--dashboard-address", "127.0.0.1:0",
                     "--scheduler-file", sched_file], env, tmp_path / "scheduler.log")]
    tree = []
    try:
        _wait_for(sched_file, procs[0])
        for i in range(2):
            procs.append(_start([dask, "worker", "--scheduler-file", sched_file,
                                 "--host", "127.0.0.1", "--nthreads", "1", "--nworkers", "1",
                                 # without it the worker's HTTP server takes 0.0.0.0
                                 "--no-dashboard", "--dashboard-address", "127.0.0.1:0",
                                 "--death-timeout", "60"], env,
                                tmp_path / f"worker{i}.log"))
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        from distributed import Client
        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=120)
        tree = [p.pid for p in procs] + [d for p in procs for d in descendants(p.pid)]
        sockets = all_listening_sockets(tree)
        assert sockets and all(is_loopback(a) for _, a, _ in sockets), sockets
        spec = write_spec(tmp_path / "s.yaml", SPEC)
        p = subprocess.run(bh_drake("sweep", spec, "--out", tmp_path / "remote",
                                    "--scheduler", address, "--quiet"),
                           cwd=ROOT, env=subprocess_env(), capture_output=True, text=True,
                           timeout=300)
        assert p.returncode == 0, p.stderr
    finally:
        for proc in reversed(procs):
            stop(proc)
        leftovers = wait_gone(tree, 30)
        kill_leftovers(leftovers)
    assert leftovers == [], f"processes left running: {leftovers}"
    remote, local = load_results(tmp_path / "remote"), load_results(local_sweep)
    keep = [c for c in local.columns if c != "wall_s"]
    assert remote[keep].equals(local[keep])            # rows do not depend on the workers
