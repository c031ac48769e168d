"""The package installs from its wheel and runs from anywhere: the model and the
presets travel as package data."""
import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """A wheel built from a copy of the sources git knows (the checkout stays clean)."""
    src = tmp_path_factory.mktemp("src")
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"],
                           cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    for f in files:
        if (ROOT / f).is_file():
            (src / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / f, src / f)
    dist = tmp_path_factory.mktemp("dist")
    p = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                        "-q", "-w", str(dist), str(src)], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr[-3000:]
    (whl,) = dist.glob("bh_drake-*.whl")
    return whl


def test_wheel_carries_the_model_and_the_presets(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    for f in ("bh_drake/models/barrett.sdf", "bh_drake/models/bh8_280.sdf",
              "bh_drake/configs/default.yaml",
              "bh_drake/configs/paper.yaml", "bh_drake/cli.py", "bh_drake/registry.py",
              "bh_drake/systems/sliding_mode_joint_controller.py",
              "bh_drake/experiments/joints.py", "bh_drake/configs/bh8_280_lcm.yaml",
              "bh_drake/hardware/driver_sim.py",
              "bh_drake/hands/bh8_280/lcmtypes/bh8_command.lcm",
              "bh_drake/hands/bh8_280/lcmtypes/bh8_status.lcm",
              "bh_drake/hands/bh8_280/lcmtypes/bh8_status.py",
              "bh_drake/sweeps/joints_envelope.yaml", "bh_drake/sweeps/gain_pareto.yaml",
              "bh_drake/sweeps/tune/joints_hosm.yaml"):
        assert f in names, f
    assert not [n for n in names if n.startswith(("tests/", "notebooks/"))]


def test_the_wheel_carries_every_module_of_the_package(wheel):
    """Each .py under bh_drake/ (a subpackage left out of pyproject's list is
    missing from the wheel, and an installed run fails on its import)."""
    names = set(zipfile.ZipFile(wheel).namelist())
    sources = {p.relative_to(ROOT).as_posix() for p in (ROOT / "bh_drake").rglob("*.py")
               if "__pycache__" not in p.parts}
    assert sorted(sources - names) == []


def test_installed_wheel_runs_the_paper_preset_from_elsewhere(wheel, tmp_path):
    target = tmp_path / "site"
    p = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target",
                        str(target), str(wheel)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-3000:]
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = dict(os.environ, PYTHONPATH=str(target))
    where = subprocess.run([sys.executable, "-c", "import bh_drake; print(bh_drake.__file__)"],
                           cwd=elsewhere, env=env, capture_output=True, text=True, timeout=60)
    assert where.stdout.strip().startswith(str(target)), where.stdout + where.stderr
    p = subprocess.run([sys.executable, "-m", "bh_drake", "joints", "--config", "paper",
                        "--out", "out"], cwd=elsewhere, env=env, capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    doc = json.loads((elsewhere / "out" / "metrics.json").read_text())
    assert doc["config"]["preset"] == "paper"
    # The joint studies' sweep specs travel too (not looked up in a checkout).
    study = subprocess.run([sys.executable, "-c", "from bh_drake.sweep.joint_studies "
                            "import study_spec; from bh_drake.load import load_config; "
                            "print(study_spec('envelope', load_config()).samples)"],
                           cwd=elsewhere, env=env, capture_output=True, text=True, timeout=120)
    assert study.returncode == 0 and study.stdout.strip() == "1", study.stderr[-2000:]
    assert doc["config"]["joint_hosm"]["lam"] == 0.04
    assert set(doc["controllers"]) == set(doc["config"]["joints"]["controllers"])
