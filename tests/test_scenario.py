"""The scenario is resolved once (issue 35 item 4): the builders take the
resolved value and never look the hand up again."""
import re
from pathlib import Path

import pytest

import bh_drake.scenario as scenario_module
from bh_drake.diagrams import build_grasp_diagram, build_joint_tracking_diagram
from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.hands import hand_of
from bh_drake.load import load_config
from bh_drake.scenario import Scenario

PACKAGE = Path(__file__).resolve().parents[1] / "bh_drake"
# Where a config may be resolved: the table of hands, the scenario itself and
# the config's checks (bh_drake.validation, part of loading it).
RESOLVERS = {"hand_interface/table.py", "scenario.py", "validation.py"}


@pytest.fixture
def lookups(monkeypatch):
    """The number of hand lookups Scenario.of makes from here on."""
    calls = []

    def counted(cfg):
        calls.append(cfg.hand.model)
        return hand_of(cfg)
    monkeypatch.setattr(scenario_module, "hand_of", counted)
    return calls


def test_no_builder_looks_the_hand_up():
    """``hand_of(`` appears in no module outside bh_drake/hands/ but the resolvers."""
    found = [f"{p.relative_to(PACKAGE)}:{i}" for p in PACKAGE.rglob("*.py")
             if "hands" not in p.relative_to(PACKAGE).parts
             and p.relative_to(PACKAGE).as_posix() not in RESOLVERS
             for i, line in enumerate(p.read_text().splitlines(), 1)
             if re.search(r"\bhand_of\(", line.split("#")[0])]
    assert found == []


def test_a_grasp_diagram_built_from_a_scenario_resolves_nothing(lookups):
    cfg = load_config()                      # its checks resolve it (the load layer)
    lookups.clear()
    sc = Scenario.of(cfg)
    assert lookups == ["paper"]
    setup = make_grasp_setup(sc)
    gd = build_grasp_diagram(sc, setup, "afim", manipulation="hosm", log=())
    assert lookups == ["paper"]              # the planner and every builder took sc's hand
    assert gd.station.model is sc.hand


def test_a_config_is_resolved_once_at_the_builder_it_is_given_to(lookups):
    cfg = load_config("allegro", ["duration=1.0"])
    lookups.clear()
    jd = build_joint_tracking_diagram(cfg, "hosm", log=())
    assert lookups == ["allegro"]
    assert jd.station.model is hand_of(cfg)


def test_the_loop_is_read_once_into_the_scenario():
    cfg = load_config("bh8_280", ["loop.period=0.005", "loop.delay=0.003"])
    sc = Scenario.of(cfg)
    assert (sc.period, sc.delay) == (0.005, 0.003) and sc.driver is cfg.hand.driver
    assert Scenario.of(sc) is sc
    default = Scenario.of(load_config())
    assert default.period is None and default.delay == 0.0


def test_the_grasp_is_planned_once_per_scenario(monkeypatch):
    """The command line's check of the object and the run share one plan: the
    scenario keeps its grasp setup (and over_lcm's copy shares it); a Config is
    resolved, and planned, anew."""
    cfg = load_config()
    sc = Scenario.of(cfg)
    plans = []
    real = type(sc.hand).plan_grasp

    def counted(self, *args):
        plans.append(1)
        return real(self, *args)
    monkeypatch.setattr(type(sc.hand), "plan_grasp", counted)
    setup = make_grasp_setup(sc)
    assert make_grasp_setup(sc) is setup and make_grasp_setup(sc.over_lcm()) is setup
    assert len(plans) == 1
    build_grasp_diagram(sc, make_grasp_setup(sc), "afim")
    assert len(plans) == 1
    other = make_grasp_setup(cfg)
    assert len(plans) == 2 and other is not setup
    assert (other.plan.q_touch == setup.plan.q_touch).all()
