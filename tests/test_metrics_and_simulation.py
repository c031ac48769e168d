"""Metric definitions on synthetic signals, and stopping a run that fails."""
import numpy as np
import pytest

from bh_drake.load import load_config
from bh_drake.diagrams import build_joint_tracking_diagram
from bh_drake.metrics import joint_metrics
from bh_drake.simulation import SharedPrefix, simulate


def test_joint_metrics_on_a_known_response():
    t = np.linspace(0, 2, 2001)
    target = np.array([1.0, -0.5])
    q = np.column_stack([1 - np.exp(-3 * t) * np.cos(10 * t),
                         -0.5 * (1 - np.exp(-5 * t))])
    tau = np.column_stack([np.sign(np.sin(100 * t)), np.zeros_like(t)])
    m = joint_metrics(t, q, target, np.tile(target, (t.size, 1)), tau)
    # 2% of the step 1.0: the envelope exp(-3 t) = 0.02 at t = 1.30 s
    assert m["settling_time_s"] > 1.0 and m["settling_time_s"] < 1.31 and m["settled"]
    # A response still outside the band at the end: its "settling time" is the
    # run's length, flagged not settled (the table shows "> 2 (not settled)").
    late = joint_metrics(t, q * (t < 1.99)[:, None], target, q, tau)
    assert late["settling_time_s"] == t[-1] and late["settled"] is False
    assert m["overshoot_rad"] == pytest.approx(np.max(q[:, 0] - 1.0), rel=1e-12)
    assert m["overshoot_rad"] > 0.3
    assert 1e-4 < m["final_error_rad"] < 5e-3
    # sign(sin(100 t)) flips 2/step each ~31.4 ms: TV ~ 2 * 100/pi per second
    assert m["torque_tv"] == pytest.approx(2 * 100 / np.pi, rel=0.05)


def test_a_failing_check_stops_the_run_and_keeps_the_logs():
    cfg = load_config(overrides=["duration=1.0"])
    jd = build_joint_tracking_diagram(cfg, "hosm")

    def drop_after(plant, ctx):
        return "object dropped" if ctx.get_time() >= 0.25 else ""

    res = simulate(jd.diagram, cfg.duration, jd.station, checks=[drop_after])
    assert not res.ok
    assert res.message.startswith("object dropped at t=0.25")
    assert 0.25 <= res.t_end < 0.3
    log = jd.loggers["state"].FindLog(res.context)
    assert 200 < log.num_samples() < 300
    assert np.all(np.isfinite(log.data()))


def test_a_branch_goes_on_as_the_unbroken_run_would():
    """SharedPrefix: each branch, forked at 0.2 s, stops on the same step
    as one unbroken run (the monitor's count carries on: the checks fall on
    every 10th step), with the same logs (a branch's hold the fork's sample
    twice, equal)."""
    cfg = load_config(overrides=["duration=0.6"])
    jd = build_joint_tracking_diagram(cfg, "hosm")

    def late(plant, ctx):
        return "object dropped" if ctx.get_time() >= 0.2537 else ""

    whole = simulate(jd.diagram, cfg.duration, jd.station, checks=[late])
    selected = []
    prefix = SharedPrefix(jd.diagram, 0.2, jd.station, selected.append, checks=[late])
    runs = {name: prefix.branch(cfg.duration, selected.append) for name in ("a", "b")}
    assert len({id(c) for c in selected}) == 3     # the prefix's, then a clone each
    log = jd.loggers["state"]
    want = log.FindLog(whole.context)
    assert not whole.ok and whole.t_end == pytest.approx(0.259)
    for name, res in runs.items():
        assert (res.ok, res.message, res.t_end) == (whole.ok, whole.message, whole.t_end)
        got = log.FindLog(res.context)
        t = got.sample_times()
        keep = np.r_[True, np.diff(t) > 0]
        assert len(t) - keep.sum() == 1, name
        assert np.array_equal(t[keep], want.sample_times())
        assert np.array_equal(got.data()[:, keep], want.data())
