"""bh-drake tune: bad specs refused before anything runs, a trial the config
refuses is a failed trial, the same spec and seed give the same trials one at
a time, a killed driver resumes with no trial lost or run twice, and the
report is rebuilt from the files alone."""
import copy
import json
import math
import subprocess
import time

import numpy as np
import pandas as pd
import pytest
from pydrake.systems.analysis import Simulator
from figure_capture import capture_saves
from sweep_util import (
    ROOT,
    SHORT_BASE,
    bh_drake,
    descendants,
    kill_leftovers,
    subprocess_env,
    wait_gone,
    write_spec,
)

from bh_drake.cli import main
from bh_drake.tune.files import load_trials, read_rows
from bh_drake.tune.objective import constraint_values, statistic, trials_to_fraction
from bh_drake.tune import plots as tune_plots
from bh_drake.tune.plots import pareto_front
from bh_drake.tune.report import best_record
from bh_drake.tune.spec import Constraint, parse_tune_spec

SPEC = {"experiment": "joints", "samples": 3, "seed": 5, "base": dict(SHORT_BASE),
        "parameters": {"uncertainty.mass_scale": {"uniform": [0.8, 1.5]},
                       "disturbance.frequency": {"uniform": [0.5, 5.0]}},
        "success": {"final_error_rad": {"max": 2.0e-2}},
        "tune": {"controller": "smc",
                 "gains": {"joint_hosm.alpha": {"loguniform": [10.0, 1.0e4]},
                           "joint_hosm.lam": {"uniform": [5.0, 60.0]}},
                 "objective": "success_lower_bound",
                 "constraints": {"torque_tv": {"p95": {"max": 3000.0}}},
                 "trials": 4, "sampler": "random"}}


def _spec(**tune_changes) -> dict:
    spec = copy.deepcopy(SPEC)
    spec["tune"].update(tune_changes)
    return spec


def _tune(tmp_path, spec, name="out", *extra):
    path = write_spec(tmp_path / f"{name}.yaml", spec)
    out = tmp_path / name
    return main(["tune", str(path), "--out", str(out), "--quiet", *map(str, extra)]), out


@pytest.mark.parametrize("change, needle", [
    ({"gains": {"joint_hosm.no_such_gain": {"uniform": [1.0, 2.0]}}},
     "tune gains joint_hosm.no_such_gain: unknown config key"),
    ({"gains": {"joint_hosm.alpha": {"uniform": [5.0, 5.0]}}},
     "tune gains joint_hosm.alpha uniform: [5.0, 5.0] is an empty range"),
    ({"objective": {"metric": "force_ss_error_n", "stat": "mean", "goal": "minimize"}},
     "tune objective metric: 'force_ss_error_n' is not a metric of this experiment"),
    ({"constraints": {"torque_tv": {"p99": {"max": 10.0}}}},
     "tune constraints torque_tv: unknown statistic 'p99'"),
    ({"sampler": "cmaes"}, "tune sampler: 'cmaes' (allowed: tpe, gp, random)"),
    ({"controller": "nope"}, "tune controller: 'nope'"),
])
def test_a_bad_spec_exits_2_with_one_line_before_anything_runs(tmp_path, capsys, monkeypatch,
                                                                change, needle):
    def simulated(*_):
        raise AssertionError("a refused spec simulated")
    monkeypatch.setattr(Simulator, "AdvanceTo", simulated)     # refused, not simulated
    code, out = _tune(tmp_path, _spec(**change))
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and needle in err, err
    assert not out.exists()                      # nothing was written, nothing ran


def test_a_trial_the_config_refuses_is_a_failed_trial_with_its_message(tmp_path):
    gains = {"joint_hosm.lam": {"uniform": [-40.0, 40.0]}}
    code, out = _tune(tmp_path, _spec(gains=gains, trials=5, constraints={}), "out",
                      "--workers", 1)
    assert code == 0
    trials = pd.read_parquet(out / "trials.parquet")
    failed, complete = trials[trials.state == "FAIL"], trials[trials.state == "COMPLETE"]
    assert len(trials) == 5 and len(failed) >= 1 and len(complete) >= 1, trials
    assert (failed["joint_hosm.lam"] <= 0).all() and (complete["joint_hosm.lam"] > 0).all()
    assert failed.message.str.contains("joint_hosm.lam").all()
    rows = read_rows(out)
    assert set(rows) == set(complete.trial)      # a failed trial ran no sample


def test_the_same_spec_and_seed_give_the_same_trials_one_at_a_time(tmp_path):
    code_a, a = _tune(tmp_path, SPEC, "a", "--workers", 1)
    code_b, b = _tune(tmp_path, SPEC, "b", "--workers", 1)
    assert code_a == code_b == 0
    ta, tb = pd.read_parquet(a / "trials.parquet"), pd.read_parquet(b / "trials.parquet")
    pd.testing.assert_frame_equal(ta, tb)
    assert len(ta) == SPEC["tune"]["trials"] and (ta.state == "COMPLETE").all()
    # trial 0 is the preset's own gains (they lie in the ranges)
    assert ta.loc[0, "joint_hosm.alpha"] == 3000.0 and ta.loc[0, "joint_hosm.lam"] == 20.0
    # every trial ran the same draws: the sampled parameters agree across trials
    rows = read_rows(a)
    draws = {t: sorted((s, r["uncertainty.mass_scale"]) for s, r in by.items())
             for t, by in rows.items()}
    assert len({tuple(d) for d in draws.values()}) == 1
    summary = json.loads((a / "summary.json").read_text())
    best = summary["best"]
    assert best is not None
    assert best["objective"] == ta[ta.feasible].objective.max()
    lo, hi = best["interval"]
    assert lo <= best["success_rate"] <= hi
    assert {"history.png", "gains.png", "pareto.png"} <= \
        {p.name for p in (a / "figures").iterdir()}


def test_the_report_is_rebuilt_from_the_files_alone(tmp_path, capsys):
    code, out = _tune(tmp_path, SPEC, "out", "--workers", 1)
    assert code == 0
    before = {n: (out / n).read_bytes() for n in ("summary.json", "best.yaml")}
    trials = pd.read_parquet(out / "trials.parquet")
    for n in ("summary.json", "best.yaml", "trials.parquet"):
        (out / n).unlink()
    for p in (out / "figures").iterdir():
        p.unlink()
    assert main(["tune-report", str(out)]) == 0
    assert {n: (out / n).read_bytes() for n in before} == before
    pd.testing.assert_frame_equal(pd.read_parquet(out / "trials.parquet"), trials)
    assert (out / "figures" / "history.png").is_file()
    # best.yaml is a preset: the tuned gains are what --config DIR/best.yaml loads
    from bh_drake.load import load_config
    best = json.loads(before["summary.json"])["best"]["gains"]
    cfg = load_config(str(out / "best.yaml"))
    assert cfg.joint_hosm.alpha == best["joint_hosm.alpha"]
    assert cfg.joint_hosm.lam == best["joint_hosm.lam"]


def _wait_for_a_complete_trial(proc, out, timeout_s: float = 180.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and proc.poll() is None:
        if (out / "journal.log").is_file() and \
                any(t.state.name == "COMPLETE" for t in load_trials(out)):
            return True
        time.sleep(0.05)
    return False


def test_a_killed_driver_resumes_with_no_trial_lost_or_run_twice(tmp_path):
    spec = _spec(trials=6)
    spec["samples"] = 4
    path = write_spec(tmp_path / "s.yaml", spec)
    out = tmp_path / "out"
    proc = subprocess.Popen(bh_drake("tune", path, "--out", out, "--workers", 2, "--quiet"),
                            cwd=ROOT, env=subprocess_env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    tree = []
    try:
        assert _wait_for_a_complete_trial(proc, out), \
            proc.stderr.read() if proc.poll() is not None else "no trial completed"
        tree = [proc.pid] + descendants(proc.pid)
        proc.kill()                                    # SIGKILL: no cleanup at all
        proc.wait(30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(30)
        kill_leftovers(wait_gone(tree, 30))
    before = {t.number: (t.state.name, t.params) for t in load_trials(out)}
    rows_before = read_rows(out)
    assert 1 <= sum(s == "COMPLETE" for s, _ in before.values()) < 6, before

    p = subprocess.run(bh_drake("tune", "--out", out, "--resume", "--workers", 2, "--quiet"),
                       cwd=ROOT, env=subprocess_env(), capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    after = load_trials(out)
    assert [t.number for t in after] == list(range(6))            # none lost, none extra
    assert all(t.state.name == "COMPLETE" for t in after)
    for t in after:                                # a resumed trial kept its gains
        if t.number in before:
            assert t.params == before[t.number][1]
    parts = pd.concat([pd.read_parquet(f) for f in sorted((out / "results").glob("*.parquet"))])
    assert len(parts) == 6 * 4 and not parts.duplicated(["trial", "sample_id"]).any()
    rows = read_rows(out)
    for t, by in rows_before.items():               # rows from before the kill unchanged
        for sid, row in by.items():
            assert rows[t][sid]["final_error_rad"] == row["final_error_rad"]


def test_statistics_and_constraints_by_hand():
    v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, math.nan]
    assert statistic(v, "mean") == 6.0 and statistic(v, "median") == 6.0
    assert statistic(v, "cvar90") == 10.5          # the worst 10 % of 11: two values
    assert statistic(v, "cvar90", worst_high=False) == 1.5
    assert math.isnan(statistic([math.nan], "p95"))
    rows = [{"status": "ok", "torque_tv": x} for x in (100.0, 200.0, 300.0)] + \
        [{"status": "error", "torque_tv": 1e9}]     # a failed run's metric is not counted
    c = [Constraint("torque_tv", "mean", "max", 150.0), Constraint("torque_tv", "median",
                                                                   "min", 250.0)]
    assert constraint_values(c, rows) == [50.0, 50.0]
    assert trials_to_fraction([0.1, None, 0.5, 0.96, 1.0], "maximize") == 4
    assert trials_to_fraction([5.0, 1.02, 1.0], "minimize") == 2
    assert trials_to_fraction([0.0, 0.0], "maximize") is None
    assert sorted(pareto_front([(1.0, 0.5), (2.0, 0.9), (3.0, 0.8), (0.5, 0.1)],
                               "maximize")) == [0, 1, 3]


def test_a_tie_goes_to_the_most_margin_then_the_first_trial():
    spec = parse_tune_spec(copy.deepcopy(SPEC))        # torque_tv p95 at most 3000
    def rec(n, objective, tv, feasible=True):
        return {"trial": n, "state": "COMPLETE", "objective": objective, "feasible": feasible,
                "constraint:torque_tv:p95": tv}
    records = [rec(0, 0.7, 2900.0), rec(1, 0.7, 100.0), rec(2, 0.7, 100.0),
               rec(3, 0.9, 4000.0, feasible=False), rec(4, 0.5, 1.0)]
    assert best_record(spec, records)["trial"] == 1
    records.append(rec(5, 0.75, 2999.0))
    assert best_record(spec, records)["trial"] == 5     # a better objective wins outright


def test_without_constraints_a_tie_goes_to_the_most_margin_to_the_success_bounds():
    """Every draw a success in several trials: the one whose draws' 95th
    percentile lies furthest inside the bound (final_error_rad at most 0.02)."""
    data = copy.deepcopy(SPEC)
    del data["tune"]["constraints"]
    spec = parse_tune_spec(data)
    def rec(n, objective, p95):
        return {"trial": n, "state": "COMPLETE", "objective": objective, "feasible": True,
                "final_error_rad:p95": p95}
    records = [rec(0, 0.6, 0.019), rec(1, 0.6, 0.004), rec(2, 0.6, math.nan), rec(3, 0.6, 0.01)]
    assert best_record(spec, records)["trial"] == 1
    assert best_record(spec, [rec(0, 0.6, 0.01), rec(1, 0.6, 0.01)])["trial"] == 0


def test_held_out_rates_of_the_preset_and_of_the_tuned_gains(tmp_path):
    """One trial is the preset's gains: its held-out rows serve as the tuned
    ones (no second sweep); with more trials best.yaml's gains get their own."""
    spec = _spec(trials=1, constraints={}, heldout={"seed": 11, "samples": 2})
    code, out = _tune(tmp_path, spec, "one", "--workers", 1)
    assert code == 0
    h = json.loads((out / "summary.json").read_text())["heldout"]
    assert h["tuned"] == {**h["default"], "same_as_default": True} and h["default"]["n"] == 2
    assert not (out / "heldout" / "tuned").exists()
    code, out = _tune(tmp_path, _spec(trials=3, heldout={"seed": 11, "samples": 2}), "three",
                      "--workers", 1)
    summary = json.loads((out / "summary.json").read_text())
    assert code == 0 and summary["best"]["trial"] != 0, summary["best"]
    tuned = pd.read_parquet(out / "heldout" / "tuned" / "results")
    default = pd.read_parquet(out / "heldout" / "default" / "results")
    assert list(tuned.sample_id) == list(default.sample_id) == [0, 1]      # the same draws
    assert (tuned["uncertainty.mass_scale"] == default["uncertainty.mass_scale"]).all()
    assert summary["heldout"]["tuned"]["n"] == 2 and "same_as_default" not in \
        summary["heldout"]["tuned"]


def test_the_tuned_column_says_whether_the_method_is_ahead_of_every_tuned_baseline():
    from bh_drake.docs_tuning import tuned_cell

    def entry(k, n=100):
        from bh_drake.sweep.stats import wilson_interval
        cell = {"n": n, "successes": k, "rate": k / n, "interval": list(wilson_interval(k, n))}
        # "success": the criterion it ran on, recorded (an entry without it ran before
        # the spec's slip bounds, and the cell says so).
        return {"heldout": {"seed": 2, "samples": n, "default": cell, "tuned": cell},
                "success": {}}
    tuning = {"grasp/afim": entry(90), "grasp/imc": entry(20)}
    assert tuned_cell(tuning, "grasp").endswith("afim ahead of every tuned baseline (imc)")
    del tuning["grasp/imc"]["success"]
    assert "on the criterion of its day, with the friction cone's `slipped`: imc" in \
        tuned_cell(tuning, "grasp")
    tuning["grasp/imc"]["success"] = {}
    tuning["grasp/imc"] = entry(97)
    assert "afim's interval overlaps imc's" in tuned_cell(tuning, "grasp")    # [.83,.94] vs [.92,.99]
    tuning["grasp/afim"] = entry(60)
    assert "imc ahead of afim: the claim does not hold tuned" in tuned_cell(tuning, "grasp")
    tuning["grasp/afim"] = entry(90)
    tuning["grasp/imc"] = entry(88)
    assert "afim's interval overlaps imc's" in tuned_cell(tuning, "grasp")
    assert tuned_cell({}, "manipulate").startswith("not run")
    assert "not run: ctc" in tuned_cell({"manipulate/hosm": entry(50)}, "manipulate")
    # A comparison whose studies ran at different budgets says so.
    assert "budgets differ" not in tuned_cell(tuning, "grasp")
    tuning["grasp/afim"]["budget"] = {"trials": 12, "samples": 8}
    tuning["grasp/imc"]["budget"] = {"trials": 24, "samples": 12}
    assert "(the budgets differ, afim 12 x 8, imc 24 x 12: not on equal terms" in \
        tuned_cell(tuning, "grasp")
    # Each law's held-out median of the claim's metric, where its study recorded it.
    tuning["grasp/afim"]["heldout"]["tuned_metrics"] = {
        "force_ss_error_n": {"median": 0.25, "p95": 1.0}}
    cell = tuned_cell(tuning, "grasp", "force_ss_error_n")
    assert "afim 90/100 [0.83, 0.94], median `force_ss_error_n` 0.25; imc 88/100" in cell
    assert "median" not in tuned_cell(tuning, "grasp")


def _records(rows):
    return [{"trial": n, "state": "COMPLETE", "objective": obj, "feasible": ok,
             "constraint:torque_tv:p95": tv, "joint_hosm.alpha": 10.0, "joint_hosm.lam": 5.0}
            for n, (obj, tv, ok) in enumerate(rows)]


def test_the_pareto_figure_joins_only_feasible_trials(tmp_path, monkeypatch):
    """A trial past the chattering bound is drawn hollow and left off the front."""
    spec = parse_tune_spec(copy.deepcopy(SPEC))        # torque_tv p95 at most 3000
    drawn = capture_saves(monkeypatch, tune_plots, "_save")
    tune_plots.plot_pareto(spec, _records([(0.0, 1.0, True), (0.4, 4000.0, False)]),
                           tmp_path / "pareto.png")
    ax = drawn["pareto.png"].axes[0]
    front = next(line for line in ax.lines if line.get_label().startswith("non-dominated"))
    np.testing.assert_array_equal(front.get_xdata(), [1.0])
    hollow = next(line for line in ax.lines if "violates" in line.get_label())
    np.testing.assert_array_equal(hollow.get_xdata(), [4000.0])


def test_a_history_of_zeros_sits_on_a_rate_axis_that_starts_at_zero(tmp_path, monkeypatch):
    spec = parse_tune_spec(copy.deepcopy(SPEC))
    drawn = capture_saves(monkeypatch, tune_plots, "_save")
    tune_plots.plot_history(spec, _records([(0.0, 1.0, True), (0.0, 2.0, True)]),
                            tmp_path / "history.png")
    ax = drawn["history.png"].axes[0]
    assert ax.get_ylim() == (0.0, 1.0)
    assert "every feasible trial scored 0" in [t.get_text() for t in ax.texts]
