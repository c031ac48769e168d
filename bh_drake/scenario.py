"""The scenario: a checked config resolved once into what the builders need.

``Scenario.of(cfg)`` looks up the hand ``cfg.hand.model`` names (its
module, its cached kinematics and plant) and reads the control loop's period
and delay once. The value then passes down to every builder (the plant, the
station, the controllers' registry, the grasp planner, the diagrams), so none
of them looks the hand up again. The builders that users and notebooks call
accept a Config as well and resolve it here, at that one entry.
"""
from __future__ import annotations

from dataclasses import dataclass

from .config import Config
from .hands import hand_of
from .hands.base import Hand


@dataclass(frozen=True)
class Scenario:
    cfg: Config
    hand: Hand                    # the hand cfg.hand.model names (bh_drake.hands)
    period: float | None          # s, the control loop's period; None: no sampled loop
    delay: float                  # s, the command's latency (loop.delay)

    @classmethod
    def of(cls, cfg: Config | Scenario) -> Scenario:
        """``cfg`` resolved (a Scenario is returned as it is)."""
        if isinstance(cfg, Scenario):
            return cfg
        return cls(cfg, hand_of(cfg), loop_period(cfg), cfg.loop.delay)

    @property
    def driver(self):
        """The driver's config (its type is the hand's, bh_drake.validation)."""
        return self.cfg.hand.driver

    def with_config(self, cfg: Config) -> Scenario:
        """The same hand and loop on ``cfg`` (the controllers' copy of the
        config in a sampled loop, bh_drake.sampled_station)."""
        return Scenario(cfg, self.hand, self.period, self.delay)


def loop_period(cfg: Config) -> float | None:
    """cfg.loop's control period (s; 0 means the plant's step), or None for the
    default loop (0 and 0: no sampling, no delay)."""
    if cfg.loop.period == 0.0 and cfg.loop.delay == 0.0:
        return None
    return cfg.loop.period or cfg.plant.time_step
