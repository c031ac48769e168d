"""The Wonik Allegro hand as a ``Hand``, written from the interface alone:
16 joints (four fingers of four, the thumb opposed), one torque-controlled
motor each (no transmission: B = I), its model models/allegro.sdf. Its tip
kinematics, joint names, limits and figure panels come from its plant (the
base's defaults). It runs ``joints`` for now; the grasp chain is still
three-contact."""
from __future__ import annotations

import numpy as np

from ...resources import model_text
from ..base import Finger, Hand
from . import geometry
from .lcm_wiring import AllegroLcm


class AllegroHand(Hand):
    """The Allegro hand (v4, right), welded at its palm link with the fingers up (+z)."""

    name = "allegro"
    experiments = ("joints",)
    base_link = "palm_link"

    def model_text(self) -> str:
        return model_text("allegro.sdf")

    def fingers(self) -> tuple[Finger, ...]:
        """Each fingertip sphere, on its own link welded to the distal one."""
        return tuple(Finger(name, f"link_{chain[-1]}_tip", np.zeros(3), geometry.TIP_RADIUS)
                     for name, chain in geometry.FINGERS.items())

    def lcm(self) -> AllegroLcm:
        return AllegroLcm()
