"""The sweep spec: every distribution kind drawn as specified and
reproducibly, the grid crossed, and bad specs refused with exit code 2 and
one line before anything runs (no Dask cluster is started here)."""
import math
import subprocess

import numpy as np
import pytest
import yaml
from sweep_util import ROOT, bh_drake, joints_spec, subprocess_env, write_spec

from bh_drake import cli
from bh_drake.experiments.table import EXPERIMENTS
from bh_drake.sweep.stats import wilson_interval
from bh_drake.sweep.sampling import draw_samples, grid_cells, sample_configs
from bh_drake.sweep.spec import SpecError, load_spec, parse_spec, success_of

ALL_KINDS = {
    "experiment": "joints", "controllers": ["hosm", "smc"], "samples": 40, "seed": 11,
    "base": {"duration": 0.3, "joints.ramp_time": 0.1},
    "parameters": {
        "uncertainty.mass_scale": {"normal": [1.0, 0.5], "clip": [0.7, 1.4]},
        "disturbance.amplitude": {"uniform": [0.001, 0.01]},
        "joint_hosm.alpha": {"loguniform": [100.0, "3e4"]},     # YAML 1.1: 3e4 is a string
        "joint_hosm.variant": {"choice": ["super_twisting", "quasi_continuous"]},
        "disturbance.frequency": {"grid": [0.5, 2, 5]},
        "joint_hosm.lam": {"grid": {"geomspace": [10, 40, 3]}},
    },
    "success": {"final_error_rad": {"max": 1e-3}, "overshoot_rad": {"min": 0.0}},
}


def test_every_distribution_kind():
    spec = parse_spec(ALL_KINDS)
    samples = draw_samples(spec)
    assert len(grid_cells(spec)) == 9 and len(samples) == 40 * 9
    cols = {k: [s.params[k] for s in samples] for k in spec.parameter_keys}
    scale = np.array(cols["uncertainty.mass_scale"])
    assert scale.min() == 0.7 and scale.max() == 1.4          # clipped, and clipping happens
    assert 0.9 < np.median(scale) < 1.1
    amp = np.array(cols["disturbance.amplitude"])
    assert amp.min() >= 0.001 and amp.max() <= 0.01
    alpha = np.array(cols["joint_hosm.alpha"])
    assert alpha.min() >= 100 and alpha.max() <= 3e4
    # log-uniform: the median of log(alpha) sits mid-way in log space
    assert abs(np.median(np.log(alpha)) - (math.log(100) + math.log(3e4)) / 2) < 0.6
    assert set(cols["joint_hosm.variant"]) == {"super_twisting", "quasi_continuous"}
    lam = sorted(set(cols["joint_hosm.lam"]))
    assert np.allclose(lam, [10, 20, 40])
    # the grid crossed: every cell holds `samples` draws
    cells = [(s.params["disturbance.frequency"], s.params["joint_hosm.lam"]) for s in samples]
    assert {cells.count(c) for c in set(cells)} == {40} and len(set(cells)) == 9


def test_draws_depend_only_on_seed_and_sample_id():
    spec = parse_spec(ALL_KINDS)
    a, b = draw_samples(spec), draw_samples(spec)
    assert [s.params for s in a] == [s.params for s in b]
    # a smaller sweep is a prefix of a larger one (draw-major ids)
    small = draw_samples(spec.with_samples(3))
    assert [s.params for s in small] == [s.params for s in a[:len(small)]]
    # sample i's random draws come from SeedSequence(seed, spawn_key=(i,))
    i = 17
    rng = np.random.default_rng(np.random.SeedSequence(11, spawn_key=(i,)))
    mean, std = 1.0, 0.5
    assert a[i].params["uncertainty.mass_scale"] == min(max(rng.normal(mean, std), 0.7), 1.4)
    other = parse_spec({**ALL_KINDS, "seed": 12})
    assert draw_samples(other)[i].params != a[i].params


def test_sample_configs_carry_the_drawn_values():
    spec = parse_spec(ALL_KINDS).with_samples(2)
    samples = draw_samples(spec)
    configs = sample_configs(spec, samples, "spec")
    for s, c in zip(samples, configs):
        assert c["uncertainty"]["mass_scale"] == s.params["uncertainty.mass_scale"]
        assert c["joint_hosm"]["alpha"] == s.params["joint_hosm.alpha"]
        assert c["joint_hosm"]["variant"] == s.params["joint_hosm.variant"]
        assert c["duration"] == 0.3


def test_config_is_the_layer_under_base(tmp_path):
    # The preset's values reach every sample's config; base and the drawn values
    # still win over it, and the spec round-trips with it.
    spec = parse_spec(ALL_KINDS).with_samples(2).with_config("fast")
    configs = sample_configs(spec, draw_samples(spec), "spec")
    assert all(c["plant"]["contact_model"] == "point" for c in configs)
    assert all(c["duration"] == 0.3 for c in configs)
    plain = sample_configs(parse_spec(ALL_KINDS).with_samples(2),
                           draw_samples(spec), "spec")
    assert all(c["plant"]["contact_model"] == "hydroelastic_with_fallback" for c in plain)
    path = write_spec(tmp_path / "s.yaml", spec.to_yaml())
    assert load_spec(path) == spec and load_spec(path).config == "fast"


def test_fast_flag_and_resume_on_another_config_is_refused(tmp_path, capsys):
    path = write_spec(tmp_path / "s.yaml", joints_spec(samples=1))
    out = tmp_path / "out"
    from bh_drake.sweep.run import plan_sweep
    assert plan_sweep(path, out, config="fast").spec.config == "fast"
    args = cli._parser().parse_args(["sweep", str(path), "--out", str(out), "--fast"])
    assert args.config == "fast"
    out.mkdir()
    write_spec(out / "spec.yaml", parse_spec(joints_spec(samples=1)).to_yaml())
    code = cli.main(["sweep", str(path), "--out", str(out), "--resume", "--fast", "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "differs from" in err and "config" in err, err


def test_success_bounds():
    spec = parse_spec(joints_spec(success={"final_error_rad": {"max": 1e-3},
                                           "overshoot_rad": {"min": 0.0, "max": 0.1}}))
    assert success_of(spec, {"final_error_rad": 5e-4, "overshoot_rad": 0.05})
    assert not success_of(spec, {"final_error_rad": 2e-3, "overshoot_rad": 0.05})
    assert not success_of(spec, {"final_error_rad": 5e-4, "overshoot_rad": 0.2})
    assert not success_of(spec, {"final_error_rad": float("nan"), "overshoot_rad": 0.05})
    assert not success_of(spec, {"overshoot_rad": 0.05})
    drop = parse_spec({"experiment": "grasp", "controllers": ["afim"],
                       "success": {"object_dropped": {"equals": False}}})
    assert success_of(drop, {"object_dropped": False})
    assert not success_of(drop, {"object_dropped": True})


def test_wilson_interval():
    # Reference values of the Wilson score interval (z = 1.96).
    assert wilson_interval(0, 10) == (0.0, pytest.approx(0.27753, abs=1e-5))
    lo, hi = wilson_interval(5, 10)
    assert lo == pytest.approx(0.23659, abs=1e-5) and hi == pytest.approx(0.76341, abs=1e-5)
    assert wilson_interval(10, 10)[1] == 1.0
    assert wilson_interval(0, 0) == (0.0, 1.0)


def test_spec_round_trips_through_yaml(tmp_path):
    spec = parse_spec(ALL_KINDS)
    path = write_spec(tmp_path / "s.yaml", spec.to_yaml())
    assert load_spec(path) == spec


BAD = [
    ({"colour": "red"}, "unknown key 'colour'"),
    ({"experiment": "juggle"}, "experiment: 'juggle'"),
    ({"controllers": ["hosm", "warp_drive"]}, "warp_drive"),
    ({"controllers": ["afim"]}, "'afim' is not a joints controller"),
    ({"controllers": ["no_such_module_xyz:make"]}, "no_such_module_xyz"),
    ({"samples": 0}, "samples: 0"),
    ({"seed": -1}, "seed: -1"),
    ({"parameters": {"object.mass": {"gaussian": [1, 2]}}}, "unknown distribution 'gaussian'"),
    ({"parameters": {"object.mass": {"uniform": [0.3, 0.05]}}}, "low < high"),
    ({"parameters": {"object.mass": {"uniform": [0.1]}}}, "object.mass uniform"),
    ({"parameters": {"object.mass": {"loguniform": [0, 1]}}}, "0 < low"),
    ({"parameters": {"object.mass": {"normal": [0.1, -1]}}}, "std"),
    ({"parameters": {"object.mass": {"normal": [0.1, 0.1], "clip": [1, 0]}}}, "clip"),
    ({"parameters": {"object.mass": {"uniform": [0.1, 0.2], "clip": [0, 1]}}}, "clip"),
    ({"parameters": {"object.mass": {"choice": []}}}, "non-empty"),
    ({"parameters": {"object.mas": {"uniform": [0.1, 0.2]}}}, "object.mas"),
    ({"parameters": {"object.shape": {"choice": ["box", "cone"]}}}, "cone"),
    ({"parameters": {"object.mass": {"grid": [0.1, -0.2]}}}, "object.mass"),
    ({"parameters": {"joints.controllers": {"choice": ["hosm"]}}}, "joints.controllers"),
    ({"base": {"grasp.hold_tim": 2.0}}, "grasp.hold_tim"),
    ({"base": {"duration": "long"}}, "duration"),
    ({"success": {"force_ss_error_n": {"max": 0.2}}}, "unknown metric 'force_ss_error_n'"),
    ({"success": {"final_error_rad": {"below": 0.2}}}, "final_error_rad"),
    ({"config": "turbo"}, "config: 'turbo'"),
    # each value valid alone, one combination refused (ramp_time < duration)
    ({"base": {}, "parameters": {"duration": {"grid": [0.6, 1.0]},
                                 "joints.ramp_time": {"grid": [0.1, 0.8]}}},
     "sample 1 (duration=0.6, joints.ramp_time=0.8)"),
]


@pytest.mark.parametrize("change,fragment", BAD, ids=[b[1] for b in BAD])
def test_bad_spec_exits_2_with_one_line(tmp_path, capsys, change, fragment):
    spec = joints_spec(**change)
    path = write_spec(tmp_path / "bad.yaml", spec)
    out = tmp_path / "out"
    code = cli.main(["sweep", str(path), "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("bh-drake: error: ") and fragment in lines[0], lines[0]
    assert not out.exists()                  # nothing ran, nothing was written


def test_values_valid_only_together_are_accepted():
    # duration 0.2 alone clashes with the default ramp_time 0.5; with the
    # sampled ramp_time every sample is valid, so the spec is.
    spec = parse_spec(joints_spec(base={}, parameters={
        "duration": {"uniform": [0.2, 0.4]}, "joints.ramp_time": {"uniform": [0.05, 0.1]}}))
    from bh_drake.sweep.sampling import check_spec_config
    check_spec_config(spec, "spec")
    assert len(sample_configs(spec, draw_samples(spec.with_samples(5)), "spec")) == 5


def test_unknown_metric_names_the_experiments_metrics(tmp_path, capsys):
    path = write_spec(tmp_path / "bad.yaml", joints_spec(success={"nope": {"max": 1}}))
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert all(m in err for m in EXPERIMENTS["joints"].metrics)


def test_bad_arguments_exit_2(tmp_path, capsys):
    path = write_spec(tmp_path / "s.yaml", joints_spec())
    for args in (["sweep", str(tmp_path / "missing.yaml"), "--out", str(tmp_path / "o")],
                 ["sweep", "--out", str(tmp_path / "o")],
                 ["sweep", str(path), "--out", str(tmp_path / "o"), "--scheduler", "nowhere"],
                 ["sweep-report", str(tmp_path / "nothing")]):
        assert cli.main(args) == 2, args
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("bh-drake: error: "), err


def test_dashboard_without_bokeh_is_refused(tmp_path, capsys, monkeypatch):
    """bokeh is the opt-in extra bh_drake[dashboard]; without it --dashboard is one line."""
    import bh_drake.parallel as parallel
    monkeypatch.setattr(parallel, "has_dashboard_support", lambda: False)
    path = write_spec(tmp_path / "s.yaml", joints_spec())
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "o"), "--dashboard"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bokeh" in err[0] and not (tmp_path / "o").exists()


def test_cli_exit_code_and_one_line_in_a_subprocess(tmp_path):
    path = write_spec(tmp_path / "bad.yaml", yaml.safe_load("experiment: joints\n"
                                                            "controllers: [hosm]\n"
                                                            "parameters: {x.y: {uniform: [1, 2]}}"))
    p = subprocess.run(bh_drake("sweep", path, "--out", tmp_path / "out"), cwd=ROOT,
                       env=subprocess_env(), capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    assert len(p.stderr.strip().splitlines()) == 1 and "x.y" in p.stderr
    assert "Traceback" not in p.stderr and not (tmp_path / "out").exists()


def test_bad_yaml_is_one_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("experiment: [joints\n")
    with pytest.raises(SpecError) as e:
        load_spec(path)
    assert "not valid YAML" in str(e.value) and "\n" not in str(e.value)


def test_a_grid_range_is_the_same_numbers_on_every_host():
    """geomspace's values rounded to GRID_DIGITS significant digits: numpy's
    vectorised exp and log move an ulp between CPUs (13281.489698569587 on one
    host, ...585 on another, the sixth of gain_pareto.yaml's alphas)."""
    from bh_drake.sweep.spec import GRID_DIGITS
    spec = parse_spec({**ALL_KINDS, "parameters": {
        "joint_hosm.alpha": {"grid": {"geomspace": [100, 30000, 8]}}}})
    values = spec.grid[0].values
    assert values[0] == 100.0 and values[-1] == 30000.0 and len(values) == 8
    for v, exact in zip(values, np.geomspace(100, 30000, 8)):
        assert v == float(f"{exact:.{GRID_DIGITS}g}")
        assert abs(v - exact) <= 1e-11 * exact
    for ulp in (-1, 1):     # a neighbour an ulp away rounds to the same value
        moved = np.nextafter(np.geomspace(100, 30000, 8)[6], np.inf * ulp)
        assert float(f"{moved:.{GRID_DIGITS}g}") == values[6]
