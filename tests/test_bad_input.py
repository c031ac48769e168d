"""Bad input refused before anything is simulated (issue 20): config files
that do not parse or have the wrong shape, an --out that is a file, targets
beyond the joint limits, grips that cannot carry the object; and a run whose
contact forces left the friction cone is reported so (left_friction_cone, a
diagnostic; the success criteria read the slip itself: tests/test_slip.py)."""
import numpy as np
import pytest

from bh_drake.config import ConfigError
from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.load import load_config
from bh_drake.metrics import grasp_metrics, manipulation_metrics

FILES = {"syntax.yaml": "object:\n  mass: [1\n", "scalar.yaml": "object: 5\n",
         "empty.yaml": "", "unknown.yaml": "object:\n  mass: 0.2\n  sise: [1]\n"}

# (arguments, what the one line must contain); FILE:NAME is tmp_path / NAME.
BAD = [
    (["grasp", "--config", "FILE:syntax.yaml"], ["syntax.yaml:3", "YAML syntax"]),
    (["grasp", "--config", "FILE:scalar.yaml"], ["object='5'", "scalar.yaml:1"]),
    (["grasp", "--config", "FILE:empty.yaml"], ["empty.yaml", "empty"]),
    (["grasp", "--config", "FILE:unknown.yaml"], ["object.sise", "unknown.yaml:3"]),
    (["grasp", "--out", "FILE:a_file"], ["--out", "a_file", "is a file"]),
    (["grasp", "--set", "grasp.desired_force=500"], ["grasp.desired_force=500.0", "at most"]),
    (["grasp", "--set", "grasp.desired_force=1000"], ["grasp.desired_force=1000.0"]),
    (["joints", "--set", "joints.target=[10,10,10]"], ["joints.target[0]=10.0", "limits"]),
    (["joints", "--set", "joints.target=[0.5,3,0.4]"], ["joints.target[1]=3.0", "2.44"]),
    (["grasp", "--set", "object.friction=0.01"], ["object.friction=0.01", "at least"]),
    (["grasp", "--set", "object.mass=5"], ["object.mass=5.0", "at most"]),
    # F_d can carry it, and so can a lighter object or more friction: each key named.
    (["grasp", "--set", "object.mass=4"], ["grasp.desired_force=10.0", "12.3 to 13 N",
                                           "object.mass at most 3.26 kg",
                                           "object.friction at least 0.981"]),
    # The box is graspable; its lift (or roll) takes it out of reach, not its size.
    (["manipulate", "--set", "manipulation.lift=0.5"],
     ["manipulation.lift=0.5", "manipulation.lift at most about 0.0156 m"]),
    (["manipulate", "--set", "manipulation.roll=3"],
     ["manipulation.roll=3.0", "manipulation.roll at most about 1.5 rad"]),
]


@pytest.mark.parametrize("args,expected", BAD, ids=[" ".join(b[0][1:]) for b in BAD])
def test_refused_in_one_line_before_simulating(cli, tmp_path, args, expected):
    for name, text in FILES.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "a_file").write_text("")
    out = tmp_path / "out"
    args = [str(tmp_path / a[5:]) if a.startswith("FILE:") else a for a in args]
    if "--out" not in args:
        args = [args[0], "--out", str(out), *args[1:]]
    p = cli(*args, timeout=60)
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert lines[0].startswith("bh-drake: error: invalid config: ") and "allowed" in lines[0]
    for part in expected:
        assert part in lines[0], lines[0]
    assert "Traceback" not in p.stderr and not out.exists()
    assert (tmp_path / "a_file").is_file()


@pytest.mark.parametrize("overrides,key,bound", [
    (["object.friction=0.01"], "object.friction", "a friction of at least 0.0188"),
    (["object.mass=5"], "object.mass", "a mass of at most 4.25 kg"),
    (["object.mass=0.5", "object.friction=0.1"], "grasp.desired_force", "12.3 to 13 N"),
])
def test_the_planner_refuses_what_no_grip_carries(overrides, key, bound):
    with pytest.raises(ConfigError) as e:
        make_grasp_setup(load_config(None, overrides))
    assert e.value.key == key and bound in str(e.value), e.value


@pytest.mark.parametrize("preset", ["default", "paper", "fast", "bh8_280"])
def test_the_presets_carry_their_object(preset):
    make_grasp_setup(load_config(preset))


def test_leaving_the_friction_cone_is_a_margin_below_zero():
    t = np.linspace(0.0, 1.0, 1001)
    fn = np.full((t.size, 3), 10.0)
    ft = np.full((t.size, 3), 2.0)
    held = grasp_metrics(t, fn, ft, 0.8, 10.0, 0.0, False)
    assert held["left_friction_cone"] is False and held["min_friction_margin_n"] == pytest.approx(6.0)
    ft[700, 1] = 8.5                      # one sample of one finger outside mu F_n = 8 N
    slid = grasp_metrics(t, fn, ft, 0.8, 10.0, 0.0, False)
    assert slid["left_friction_cone"] is True and slid["min_friction_margin_n"] == pytest.approx(-0.5)
    assert np.isnan(grasp_metrics(t[:5], fn[:5], ft[:5], 0.8, 10.0, 0.0, False)["left_friction_cone"])
    e = np.zeros((t.size, 3))
    assert manipulation_metrics(t, e, e, fn, ft, 0.8, 10.0, False)["left_friction_cone"] is True
    ft[700, 1] = 2.0
    assert manipulation_metrics(t, e, e, fn, ft, 0.8, 10.0, False)["left_friction_cone"] is False
