"""The scenario: a checked config resolved once into what the builders need.

``Scenario.of(cfg)`` looks up the hand ``cfg.hand.model`` names (its
module, its cached kinematics and plant) and reads the control loop's period
and delay once. The value then passes down to every builder (the plant, the
station, the controllers' registry, the grasp planner, the diagrams), so none
of them looks the hand up again. The builders that users and notebooks call
accept a Config as well and resolve it here, at that one entry.

The controllers' discrete step is the scenario's ``control_step``, not a
config key: ``plant.time_step`` is the plant's step everywhere, also behind a
sampled loop or over LCM.

The grasp setup is planned once per scenario: bh_drake.grasp_setup's
``make_grasp_setup(scenario)`` keeps it in the scenario's ``memo``, so the
command line's check of the object before a run and the run itself share one
plan. A scenario is a resolved value: change its config and resolve again.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, field, replace

from .config import Config
from .hand_interface.base import Hand
from .hand_interface.table import hand_of


@dataclass(frozen=True)
class Scenario:
    cfg: Config
    hand: Hand                    # the hand cfg.hand.model names (bh_drake.hands)
    period: float | None          # s, the control loop's period; None: no sampled loop
    delay: float                  # s, the command's latency (loop.delay)
    # s, the controllers' discrete step (their updates and the logs): the loop's
    # period, 1 / lcm.control_rate over LCM (over_lcm), else the plant's step
    control_step: float
    # What is computed once from the scenario ({"grasp_setup": GraspSetup});
    # shared by over_lcm's copy, whose controllers grasp the same plan.
    memo: dict = field(default_factory=dict, compare=False, repr=False)

    @classmethod
    def of(cls, cfg: Config | Scenario) -> Scenario:
        """``cfg`` resolved (a Scenario is returned as it is)."""
        if isinstance(cfg, Scenario):
            return cfg
        period = loop_period(cfg)
        return cls(cfg, hand_of(cfg), period, cfg.loop.delay,
                   cfg.plant.time_step if period is None else period)

    def over_lcm(self) -> Scenario:
        """The controllers' side of a run over LCM: their step 1 / lcm.control_rate,
        as a real hand's controller runs (the plant is the driver's)."""
        return replace(self, control_step=1.0 / self.cfg.lcm.control_rate)

    def controllers_config(self) -> Config:
        """The config a user's controller factory is given
        (bh_drake.registry): plant.time_step is its step, ``control_step``
        (a copy when they differ; the built-in controllers read control_step)."""
        if self.control_step == self.cfg.plant.time_step:
            return self.cfg
        cfg = copy.deepcopy(self.cfg)
        cfg.plant.time_step = float(self.control_step)
        return cfg

    @property
    def driver(self):
        """The driver's config (its type is the hand's, bh_drake.validation)."""
        return self.cfg.hand.driver


def loop_period(cfg: Config) -> float | None:
    """cfg.loop's control period (s; 0 means the plant's step), or None for the
    default loop (0 and 0: no sampling, no delay)."""
    if cfg.loop.period == 0.0 and cfg.loop.delay == 0.0:
        return None
    return cfg.loop.period or cfg.plant.time_step
