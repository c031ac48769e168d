"""``bh-drake run``: every experiment with the tuned preset and with the paper's,
one folder each, and the summary tables side by side."""
import json
import sys
import time
from pathlib import Path

from .config import Config, to_dict
from .experiments.common import ExperimentFailed
from .experiments.pipeline import run_pipeline
from .experiments.table import EXPERIMENTS
from .parallel import run_tasks
from .report import print_side_by_side
from .scenario import Scenario
from .sweep.joint_studies import run_with_studies

# The longest tasks go first.
ORDER = ("manipulate", "grasp", "joints")


def _finished(name: str, start: float, out: Path, error: str = "",
              done: str = "done") -> None:
    """The line ``run`` prints as each experiment finishes (stderr, with the bars);
    ``done`` says what the time measured ("written": the write-up of runs
    simulated before, so a reader does not take it for the simulation's time)."""
    what = f"stopped early: {error}" if error else done
    print(f"[run] {name} {what} in {time.perf_counter() - start:.1f} s -> {out}",
          file=sys.stderr, flush=True)


def simulate_all(presets: dict, workers: int | None = None) -> dict:
    """Every (preset, experiment, controller) run at once on the local Dask
    cluster (bh_drake.parallel.run_tasks; each builds its own diagram from
    plain data, so the runs equal a serial loop's): {(preset, experiment):
    {controller: run}}. A preset's manipulate runs are one task, which
    simulates their shared part (until the hand-over) once (the table's
    ``simulate_group``)."""
    tasks = []
    for name in ORDER:
        exp = EXPERIMENTS[name]
        for label, sc in presets.items():
            names = exp.controllers(sc.cfg)
            groups = [names] if exp.simulate_group is not None else [[c] for c in names]
            tasks += [(label, name, group, to_dict(sc.cfg)) for group in groups]
    results = run_tasks("bh_drake.experiments.table:run_plain",
                        [(name, config, group, None, None, True)
                         for _, name, group, config in tasks], workers)
    runs = {}
    for (label, name, _, _), group_runs in zip(tasks, results):
        runs.setdefault((label, name), {}).update(group_runs)
    return runs


def _run_preset(scenario: Scenario, out: Path, meshcat, label: str,
                simulated: dict | None) -> tuple[dict, dict, list]:
    """The three experiments of one preset, written (from ``simulated`` runs if
    given): (metrics docs, runs, failures)."""
    docs, runs, failures = {}, {}, []
    done = "done" if simulated is None else "written"
    for name, exp in EXPERIMENTS.items():
        start = time.perf_counter()
        given = None if simulated is None else simulated[(label, name)]
        try:
            runs[name] = run_with_studies(exp, scenario, out / name, meshcat, runs=given)
            _finished(f"{label} {name}", start, out / name, done=done)
        except ExperimentFailed as e:
            failures.append(f"{name}: {e}")
            _finished(f"{label} {name}", start, out / name, str(e), done)
        docs[name] = json.loads((out / name / "metrics.json").read_text())
    return docs, runs, failures


def run_all(cfg: Scenario | Config, out: Path, meshcat=None,
            paper: Scenario | Config | None = None,
            workers: int | None = None) -> dict:
    """Writes DIR/{joints,grasp,manipulate,pipeline}/ for ``cfg`` and, with
    ``paper`` (the paper preset), DIR/paper/{joints,grasp,manipulate}/; then
    DIR/metrics.json holding each experiment's metrics under its name and the
    paper preset's under "paper", and prints the tables (both presets side by
    side). Without a Meshcat every run is simulated at once on the local
    cluster (``workers`` processes, default: the cores); with one they run
    here, in order, to be shown. An experiment that stops early does not stop
    the others; only the tuned preset's failures are raised at the end: the
    paper preset dropping the object is one of its results."""
    out = Path(out)
    presets = {"tuned": Scenario.of(cfg),
               **({"paper": Scenario.of(paper)} if paper is not None else {})}
    simulated = None
    if meshcat is None:
        start = time.perf_counter()
        simulated = simulate_all(presets, workers)
        _finished(f"{sum(len(r) for r in simulated.values())} runs", start, out)
    results, runs, failures = _run_preset(presets["tuned"], out, meshcat, "tuned", simulated)
    results["pipeline"] = _pipeline(presets["tuned"], out, meshcat, runs, failures)
    paper_docs = None
    if paper is not None:
        paper_docs, _, paper_failures = _run_preset(presets["paper"], out / "paper", meshcat,
                                                    "paper",
                                                    simulated)
        results["paper"] = paper_docs
        results["paper_status"] = paper_failures or "ok"
    # The peak torque's note names the hands' effort limit only when both presets share it.
    limits = {sc.hand.effort_limit() for sc in presets.values()}
    limit = limits.pop() if len(limits) == 1 else None
    for name, exp in EXPERIMENTS.items():
        print(f"== {exp.title} ==")
        print_side_by_side(name, results[name]["controllers"],
                           paper_docs[name]["controllers"] if paper_docs else None, limit)
    print("== pipeline: approach -> grasp -> manipulate (one diagram) ==")
    print_side_by_side("pipeline", results["pipeline"]["controllers"]["hosm+afim"], None,
                       limit)
    (out / "metrics.json").write_text(json.dumps(results, indent=2) + "\n")
    if paper is not None and results["paper_status"] != "ok":
        print("[run] the paper preset stopped early (a result, not a failure): "
              + "; ".join(results["paper_status"]), file=sys.stderr)
    if failures:
        raise ExperimentFailed("; ".join(failures))
    return results


def _pipeline(scenario: Scenario, out, meshcat, all_runs, failures) -> dict:
    """The pipeline is the manipulate experiment's HOSM diagram: that run is reused."""
    hosm = all_runs.get("manipulate", {}).get("hosm")
    start = time.perf_counter()
    done = "done" if hosm is None else "written"
    try:
        run_pipeline(scenario, out / "pipeline", meshcat, run=hosm)
        _finished("tuned pipeline", start, out / "pipeline", done=done)
    except ExperimentFailed as e:
        failures.append(f"pipeline: {e}")
        _finished("tuned pipeline", start, out / "pipeline", str(e), done)
    if hosm is not None and (out / "manipulate" / "replay_hosm.html").exists():
        (out / "pipeline" / "replay.html").write_text(
            (out / "manipulate" / "replay_hosm.html").read_text())
    return json.loads((out / "pipeline" / "metrics.json").read_text())
