"""The studies in sweeps/: each is a valid spec whose every parameter and
drawn sample the config accepts (controllers the registry does not have yet
are left out here, and named in the study's comment), and the smoke study
runs as it is."""
from pathlib import Path

import pytest
import yaml

from bh_drake.experiments.table import EXPERIMENTS
from bh_drake.registry import REGISTRY, is_dotted
from bh_drake.sweep.sampling import check_controllers, check_spec_config, draw_samples, \
    sample_configs
from bh_drake.sweep.spec import parse_spec
from bh_drake.tune.spec import parse_tune_spec

SWEEPS = Path(__file__).resolve().parent.parent / "sweeps"
STUDIES = ("joints_envelope", "grasp_robustness", "manipulation_robustness", "gain_pareto",
           "smoke")


def test_all_studies_exist():
    assert {p.stem for p in SWEEPS.glob("*.yaml")} >= set(STUDIES)


@pytest.mark.parametrize("name", STUDIES)
def test_study_is_a_valid_spec(name):
    data = yaml.safe_load((SWEEPS / f"{name}.yaml").read_text())
    known = [c for c in data["controllers"]
             if c in REGISTRY[EXPERIMENTS[data["experiment"]].space] or is_dotted(c)]
    assert known, f"{name}: none of {data['controllers']} is in the registry"
    spec = parse_spec({**data, "controllers": known}, name)
    check_spec_config(spec, name)
    samples = draw_samples(spec)
    few = samples[:: max(1, len(samples) // 6)]            # spread over the grid cells
    assert len(sample_configs(spec, few, name)) == len(few)
    check_controllers(spec, samples[0], name)


def test_joints_envelope_grid():
    spec = yaml.safe_load((SWEEPS / "joints_envelope.yaml").read_text())
    p = spec["parameters"]
    assert p["uncertainty.mass_scale"]["grid"] == [0.5, 0.7, 1, 1.5, 2]
    assert p["disturbance.frequency"]["grid"] == [0.5, 2, 5, 7.5, 10]
    assert spec["success"] == {"final_error_rad": {"max": 1e-3}}


def test_smoke_runs_as_it_is():
    data = yaml.safe_load((SWEEPS / "smoke.yaml").read_text())
    parse_spec(data, "smoke")                 # every controller exists at this commit


@pytest.mark.parametrize("path", sorted((SWEEPS / "tune").glob("*.yaml")), ids=lambda p: p.stem)
def test_tune_spec_is_valid_and_its_draws_are_accepted(path):
    spec = parse_tune_spec(yaml.safe_load(path.read_text()), path.stem)
    check_spec_config(spec.sweep, path.stem)
    samples = draw_samples(spec.sweep)
    assert len(samples) == spec.sweep.samples
    assert len(sample_configs(spec.sweep, samples, path.stem)) == len(samples)


def test_the_laws_of_a_comparison_share_its_budget_draws_and_bounds():
    """Fair tuning: every law of a comparison (sweeps/tune/EXPERIMENT_LAW.yaml,
    on a hand's preset CONFIG_EXPERIMENT_LAW.yaml) searches on the same
    trials, draws (seed, parameters, base), config, success bounds and
    held-out draws; only its gains differ. A hand's comparison runs on the
    Barrett studies' budget."""
    from bh_drake.docs_tuning import COMPARISONS, hand_configs, stem
    tune = SWEEPS / "tune"
    shared = ("experiment", "config", "samples", "seed", "base", "parameters", "success")
    groups = [(e, "") for e in COMPARISONS] + [(e, c) for c in hand_configs({}, tune)
                                              for e in COMPARISONS]
    assert ("joints", "allegro") in groups
    for experiment, config in groups:
        specs = {p.stem: yaml.safe_load(p.read_text())
                 for p in sorted(tune.glob(f"{stem(experiment, config)}_*.yaml"))
                 if p.stem.rsplit("_", 1)[0] == stem(experiment, config)
                 or p.stem[len(stem(experiment, config)) + 1:] in COMPARISONS[experiment][2]
                 + COMPARISONS[experiment][1] + (COMPARISONS[experiment][0],)}
        assert len(specs) >= 2, (experiment, config)
        first = next(iter(specs.values()))
        for name, s in specs.items():
            assert {k: s.get(k) for k in shared} == {k: first.get(k) for k in shared}, name
            assert {k: s["tune"][k] for k in ("trials", "heldout", "objective")} == \
                {k: first["tune"][k] for k in ("trials", "heldout", "objective")}, name
            if config:        # a hand's study at the default hand's budget
                base = yaml.safe_load((tune / f"{experiment}_{s['tune']['controller']}.yaml")
                                      .read_text())
                assert (s["samples"], s["tune"]["trials"]) == \
                    (base["samples"], base["tune"]["trials"]), name
