"""The experiments, one table: what the CLI, ``bh-drake run`` and the sweeps
know of each (its controllers' registry space and config key, the metrics its
runs report, its title, how it simulates, runs and prints), and ``run_plain``,
the one way to run an experiment from plain data (a sweep's worker, a
``bh-drake run`` task, a replayed row).

An experiment only one hand runs (``bh-drake breakaway``) is not here: it is
that hand's (``Hand.own_experiments``, bh_drake/hands), one fixed closing with
no controller list, registry space or sweepable metrics.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Callable

from .. import report
from ..config import Config, from_dict
from ..hand_interface.table import import_hands
from ..registry import SPACES
from ..scenario import Scenario
from ..simulation import set_quiet
from ..validation import validate
from .common import ExperimentFailed, replay_path
from .grasp import run_grasp, simulate_grasp
from .joints import run_joints, simulate_joint_controller
from .manipulate import run_manipulate, simulate_manipulation, simulate_manipulations


@dataclass(frozen=True)
class Experiment:
    name: str
    title: str                  # the heading of its summary table in ``bh-drake run``
    space: str                  # the registry space of its controllers
    metrics: tuple[str, ...]    # metrics.json's per-controller keys (a sweep's columns)
    # (scenario or cfg, controller, meshcat=None, replay_path=None) -> its typed run
    simulate: Callable
    # (scenario or cfg, out=None, meshcat=None, runs=None) -> {controller: run}, written
    run: Callable
    # ({controller: metrics}, effort_limit=None) -> None: the console table
    print_table: Callable
    # (scenario or cfg, controllers) -> {controller: run}, each equal to its ``simulate``
    # (None: one ``simulate`` each)
    simulate_group: Callable | None = None

    @property
    def controllers_key(self) -> str:
        """The dotted config key of its controller list ("joints.controllers")."""
        return SPACES[self.space]

    def controllers(self, cfg: Config) -> list[str]:
        section, field = self.controllers_key.split(".")
        return list(getattr(getattr(cfg, section), field))

    def with_controllers(self, cfg: Config, controllers) -> Config:
        """A copy of ``cfg`` whose controller list is ``controllers``."""
        cfg = copy.deepcopy(cfg)
        section, field = self.controllers_key.split(".")
        setattr(getattr(cfg, section), field, list(controllers))
        return cfg

    def simulate_all(self, scenario: Scenario | Config, controllers, meshcat=None,
                     out=None) -> dict:
        """{controller: run}; with a Meshcat each is shown and its replay written
        where ``run`` would write it."""
        sc = Scenario.of(scenario)
        if meshcat is None and self.simulate_group is not None:
            return self.simulate_group(sc, list(controllers))
        return {c: self.simulate(sc, c, meshcat, replay_path(out, meshcat, c))
                for c in controllers}


TORQUE_METRICS = ("peak_torque_nm", "saturated_fraction")

EXPERIMENTS = {e.name: e for e in (
    Experiment("joints", "joints (Figs 3-5)", "joint",
               ("settling_time_s", "overshoot_rad", "final_error_rad", "rms_error_rad",
                "torque_tv", *TORQUE_METRICS),
               simulate_joint_controller, run_joints, report.print_joint_table),
    Experiment("grasp", "grasp (Fig 8)", "grasp",
               ("force_ss_error_n", "force_overshoot_n", "force_rise_time_s",
                "object_dropped", "object_translation_mm", "object_rotation_deg",
                "contact_slip_mm", "min_friction_margin_n", "left_friction_cone",
                "object_drift_mm", "support_removed_drift_mm", *TORQUE_METRICS),
               simulate_grasp, run_grasp, report.print_grasp_table),
    Experiment("manipulate", "manipulate (Figs 6-7)", "object",
               ("pos_rms_mm", "pos_final_mm", "ori_rms_rad", "ori_final_rad",
                "object_dropped", "contact_slip_mm", "min_friction_margin_n",
                "left_friction_cone", "force_ss_error_n", *TORQUE_METRICS),
               simulate_manipulation, run_manipulate, report.print_manipulation_table,
               simulate_manipulations),
)}


def run_plain(experiment: str, config: dict, controllers=None, out=None, meshcat=None,
              quiet: bool = False) -> dict:
    """{controller: typed run} of ``controllers`` (default: the config's list)
    in ``experiment``, from ``config`` as plain data (``config.to_dict``),
    checked here with only those controllers in its list. With ``out`` the
    experiment's figures and metrics.json are written there too (also when a
    run stopped early: that is in its run's status). ``quiet``: no progress
    bars in this process (a worker's)."""
    if quiet:
        set_quiet(True)
    exp = EXPERIMENTS[experiment]
    import_hands()      # the sections and driver types the hands register, in a worker too
    cfg = from_dict(config)
    cfg = exp.with_controllers(cfg, exp.controllers(cfg) if controllers is None
                               else controllers)
    validate(cfg)
    sc = Scenario.of(cfg)
    runs = exp.simulate_all(sc, exp.controllers(cfg), meshcat, out)
    if out is not None:
        try:
            exp.run(sc, out, meshcat, runs=runs)
        except ExperimentFailed:      # its outputs are written; the runs say why
            pass
    return runs


def outcome(run) -> dict:
    """{"ok", "message", "wall_s", **metrics} of one typed run."""
    return {"ok": run.status.ok, "message": run.status.message,
            "wall_s": run.status.wall_time, **run.metrics}
