"""What the two Barrett hands (the paper's and the BH8-280) share: three
fingers F1, F2 (spread) and F3 on a palm, their lengths and limits in a
kinematics.HandGeometry, a model file in bh_drake.models, the span between
opposing fingertips and the joint-target check by joint kind."""
from __future__ import annotations

import numpy as np

from .paper import kinematics as kin
from ..config import Config, ConfigError
from ..resources import model_text
from ..hand_interface.base import Finger, Hand, check_targets


class BarrettFamilyHand(Hand):
    """A Barrett-shaped hand: ``model_file`` its SDF in bh_drake.models,
    ``geometry`` its lengths and limits."""

    model_file = ""
    geometry = kin.PAPER

    @property
    def palm_top(self) -> float:
        return self.geometry.h_base

    def model_text(self) -> str:
        return model_text(self.model_file)

    def fingers(self) -> tuple[Finger, ...]:
        """Each finger's tip sphere on its distal link, l_tip_center along the
        link's y axis."""
        g = self.geometry
        return tuple(Finger(f, f"{f}_distal_link", np.array([0.0, g.l_tip_center, 0.0]),
                            g.tip_radius) for f in kin.FINGERS)

    def check_joint_targets(self, cfg: Config) -> None:
        """[sp, q2, q3] against the spread, proximal and distal limits."""
        g = self.geometry
        limits = (("spread", g.lim_spread), ("proximal", g.lim_prox), ("distal", g.lim_dist))
        check_targets(self.name, cfg.joints.target, limits)

    def max_span(self) -> float:
        """The largest distance (m) across the object between opposing contacts:
        the proximal joints of opposing fingers are 2 (finger_y + l_knuckle)
        apart and the tips, curled inward, push from inside that span."""
        g = self.geometry
        return 2 * (g.finger_y + g.l_knuckle) - 2 * g.tip_radius

    def check_span(self, shape: str, size) -> None:
        """ConfigError at once if the object is wider, across every grasp of its
        shape, than opposing fingertips can close on."""
        across = min(size[:2]) if shape == "box" else 2 * size[0]
        if across > self.max_span():
            raise ConfigError("object.size", list(size),
                              f"an object at most {self.max_span():.2f} m across between "
                              f"opposing fingers (this {shape} is {across:.3f} m)")
