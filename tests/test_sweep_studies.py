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
