"""The experiments a hand supports, the interface's fourth job
(bh_drake.hand_interface.base): which it lists, its joint targets by role, the joints
its figures show, what it refuses of a config, and the experiments only it
runs (HandExperiment)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..config import Config, ConfigError

EXPERIMENTS = ("joints", "grasp", "manipulate")
# joints.target's entries: what a joint of each role is sent to (Hand.joint_roles).
TARGET_ROLES = ("spread", "proximal", "distal")


@dataclass(frozen=True)
class HandExperiment:
    """An experiment only some hands run (Hand.own_experiments): its command
    line's ``help``, ``run(cfg, out, meshcat)`` returning a run with
    ``metrics``, and ``report(metrics)``, which prints its table."""
    help: str
    run: Callable
    report: Callable


def check_targets(hand: str, targets, limits) -> None:
    """ConfigError naming the first joints.target[i] outside ``limits`` ((name,
    (low, high)) per target, rad; None: the hand ignores that target)."""
    for i, (t, limit) in enumerate(zip(targets, limits)):
        if limit is None:
            continue
        name, (lo, hi) = limit
        if not lo <= t <= hi:
            raise ConfigError(f"joints.target[{i}]", t, f"the {hand} hand's {name} joint "
                              f"limits [{lo:g}, {hi:g}] rad")


class HandExperiments:
    """The experiments a hand supports (``experiments``) and what they read of it."""

    experiments = EXPERIMENTS

    def check_config(self, cfg: Config) -> None:
        """What this hand refuses of a config (ConfigError), before any build."""

    def joint_roles(self) -> tuple[int | None, ...]:
        """Per joint, the entry of joints.target ([spread, proximal, distal],
        TARGET_ROLES) it is sent to, None for 0. By default along each finger
        from the base: the last joint distal, the first spread when the finger
        has three or more, the others proximal."""
        roles = [None] * self.num_joints()
        for joints in self.finger_joints().values():
            n = len(joints)
            for i, j in enumerate(joints):
                roles[j] = 2 if i == n - 1 else 1 if i == n - 2 or n > 3 and i > 0 else 0
        return tuple(roles)

    def figure_joints(self) -> dict:
        """The joints the paper's Figs 3-5 show, as (index into q, name) lists:
        ``fig3`` the first finger's spread and each finger's proximal joint,
        ``fig4`` the second finger's spread and each finger's distal joint,
        ``fig5`` the last finger's joints (its torques), with ``fig5_finger``
        its name; ``fig3_spread``, ``fig4_spread`` whether a spread is shown.
        By joint_roles; a finger without a spread adds none."""
        names, roles = self.joint_names(), self.joint_roles()
        chains = list(self.finger_joints().values())

        def first(chain, role):
            return [(j, names[j]) for j in chain if roles[j] == role][:1]
        spread = [first(c, 0) for c in chains[:2]] + [[], []]
        return {"fig3": spread[0] + [p for c in chains for p in first(c, 1)],
                "fig4": spread[1] + [p for c in chains for p in first(c, 2)],
                "fig3_spread": bool(spread[0]), "fig4_spread": bool(spread[1]),
                "fig5": [(j, names[j]) for j in chains[-1]],
                "fig5_finger": self.fingers()[-1].name}

    def joint_targets(self, cfg: Config) -> tuple[np.ndarray, np.ndarray]:
        """(w target, q target (nq)) of joints.target: each joint at the
        entry of its role (joint_roles)."""
        target = np.asarray(cfg.joints.target, float)
        q = np.array([0.0 if r is None else target[r] for r in self.joint_roles()])
        return self.actuator_positions(q), q

    def check_joint_targets(self, cfg: Config) -> None:
        """ConfigError naming joints.target[i] if a joint of its role would go
        beyond that joint's limits (the model's)."""
        roles, limits = self.joint_roles(), self.joint_limits()
        names = self.joint_names()
        for i, t in enumerate(cfg.joints.target):
            for j in (j for j, r in enumerate(roles) if r == i):
                lo, hi = limits[j]
                if not lo <= t <= hi:
                    raise ConfigError(f"joints.target[{i}]", t, f"the {self.name} hand's "
                                      f"{names[j]} limits [{lo:g}, {hi:g}] rad")

    def check_experiment(self, cfg: Config, experiment: str, setup) -> None:
        """ConfigError if this hand cannot run ``experiment`` with cfg: one it
        does not list, or an object-space hold on a hand without object-space
        control."""
        self.check_runs(cfg, experiment)
        if experiment == "manipulate":
            self.check_motion(cfg, setup)
        if experiment == "grasp" and not self.object_space and \
                cfg.grasp.hold_controller != "none":
            raise ConfigError("grasp.hold_controller", cfg.grasp.hold_controller,
                              f"none on hand.model={cfg.hand.model}: it has no "
                              "object-space controller")

    def check_runs(self, cfg: Config, experiment: str) -> None:
        """ConfigError naming hand.model if ``experiment`` is not one it lists
        (checked before any grasp is planned)."""
        if experiment not in self.experiments:
            raise ConfigError("hand.model", cfg.hand.model,
                              f"a hand that runs {experiment} (this one runs "
                              f"{', '.join(self.experiments)})")

    def own_experiments(self) -> dict:
        """{name: HandExperiment} of the experiments only this hand runs (its
        ``experiments`` beyond EXPERIMENTS); the command line gives each a
        subcommand, run on the first hand of the table that has it."""
        return {}

    def claims_block(self, doc: dict) -> str | None:
        """docs/hands.md's table of the paper's claims on this hand, from ``doc``
        (docs/hands/MODEL_claims.json, a benchmarks/ script's output); None: no
        table of its own."""
        return None
