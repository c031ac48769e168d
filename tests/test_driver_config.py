"""hand.driver's variants come from the hands: a hand's module registers its
driver's dataclass (config.register_driver_config), and a YAML tag or a --set
key then selects it."""
import subprocess
import sys
import textwrap

import pytest

from bh_drake.config import ConfigError, DirectDriver, driver_variants
from bh_drake.load import load_config


def test_the_bh8_280s_driver_type_is_registered_by_its_module():
    cfg = load_config("bh8_280")
    assert [t.__name__ for t in driver_variants()][:1] == ["DirectDriver"]
    assert type(cfg.hand.driver).__name__ == "ClutchDriver"
    assert type(cfg.hand.driver).__module__ == "bh_drake.hands.bh8_280.driver_config"
    assert type(load_config().hand.driver) is DirectDriver
    assert load_config(overrides=["hand.model=bh8_280", "hand.driver.breakaway_torque=0.7"]) \
        .hand.driver.breakaway_torque == 0.7


def test_a_users_driver_type_is_read_by_its_tag_and_by_its_key(tmp_path):
    # In a process of its own: the registration is global to the process.
    (tmp_path / "my_driver.py").write_text(textwrap.dedent("""
        import dataclasses as dc
        from bh_drake.config import register_driver_config

        @register_driver_config
        @dc.dataclass
        class SpringDriver:
            stiffness: float = 1.0          # N m/rad
    """))
    (tmp_path / "spring.yaml").write_text("hand:\n  driver: !SpringDriver {stiffness: 3.5}\n")
    script = textwrap.dedent(f"""
        import my_driver
        from bh_drake.load import load_config
        # Unchecked: the type is read; no hand of the table takes it.
        a = load_config({str(tmp_path / 'spring.yaml')!r}, check=False).hand.driver
        b = load_config(overrides=["hand.driver.stiffness=2.5"], check=False).hand.driver
        print(type(a).__name__, a.stiffness, type(b).__name__, b.stiffness)
    """)
    out = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["SpringDriver", "3.5", "SpringDriver", "2.5"]


def test_another_hands_driver_parameters_are_refused_not_ignored():
    with pytest.raises(ConfigError) as e:
        load_config(overrides=["hand.driver.breakaway_torque=0.6"])      # the paper's hand
    assert e.value.key == "hand.driver" and "!DirectDriver" in e.value.allowed
    # The BH8-280 takes its own type, or DirectDriver's: its driver's defaults.
    assert load_config(overrides=["hand.model=bh8_280"]).hand.model == "bh8_280"


def test_a_hands_own_section_is_registered_by_its_module_not_written_in_config():
    import dataclasses as dc
    from pathlib import Path

    import bh_drake.config as config
    from bh_drake.config import Config, register_section, to_dict
    from bh_drake.hands.bh8_280.breakaway_config import BreakawayConfig

    assert "breakaway" not in Path(config.__file__).read_text().lower()
    assert Config.__dataclass_fields__["breakaway"].type is BreakawayConfig
    cfg = load_config(overrides=["breakaway.close_time=0.5"])
    assert cfg.breakaway.close_time == 0.5 and to_dict(cfg)["breakaway"]["close_time"] == 0.5
    assert dc.replace(cfg, duration=1.0).breakaway.close_time == 0.5   # __init__ knows it
    assert register_section("breakaway", BreakawayConfig) is BreakawayConfig
    with pytest.raises(ValueError, match="'breakaway' is already"):
        register_section("breakaway", DirectDriver)
    with pytest.raises(ConfigError, match="breakaway.radius"):
        load_config(overrides=["breakaway.radius=a"])


def test_a_fresh_worker_reads_a_config_with_the_hands_own_section_and_driver(tmp_path):
    """A sweep's worker process gets the config as plain data, its hands'
    sections (breakaway) and driver types (ClutchDriver) in it, before it has
    imported any hand: run_plain registers them first (the CI of 12-25 saw
    every sweep row fail on "fields ['breakaway'] unknown to the schema")."""
    import json

    from bh_drake.config import to_dict

    data = to_dict(load_config("bh8_280", ["duration=0.05", "joints.ramp_time=0.02",
                                           "joints.controllers=[ctc]"]))
    (tmp_path / "cfg.json").write_text(json.dumps(data))
    code = textwrap.dedent(f"""
        import json, sys
        from bh_drake.experiments.table import run_plain
        assert not any(m.startswith("bh_drake.hands.bh8_280") for m in sys.modules)
        runs = run_plain("joints", json.load(open({str(tmp_path / 'cfg.json')!r})), quiet=True)
        print(sorted(runs), runs["ctc"].status.ok)
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["['ctc']", "True"]
