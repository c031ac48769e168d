"""The Wonik Allegro hand as a ``Hand``, written from the interface alone:
16 joints (four fingers of four, the thumb opposed), one torque-controlled
motor each (no transmission: B = I), its model models/allegro.sdf. Its tip
kinematics, contact Jacobians, joint names, limits and figure panels come
from its plant (the base's defaults). It runs ``joints``, ``grasp`` (its four
tips on a sphere, an upright cylinder or an upright box, grasp.plan_tips; the grip chain's
plant-based defaults)
and ``manipulate`` (the object-space laws on its plant's contact Jacobians,
the motion checked against its joints' reach by the base's check_motion)."""
from __future__ import annotations

import numpy as np

from ...resources import model_text
from ...hand_interface.base import Finger, Hand
from . import claims_doc, geometry
from .grasp import OBJECT_SIZES, plan_tips
from .lcm_wiring import AllegroLcm


class AllegroHand(Hand):
    """The Allegro hand (v4, right), welded at its palm link with the fingers up (+z)."""

    name = "allegro"
    experiments = ("joints", "grasp", "manipulate")
    base_link = "palm_link"
    # m: the palm link this high above the world's origin, so that the station's
    # pedestal (its base at palm_top, bh_drake.plant) brings the
    # object to where the thumb and the fingers meet, in front of the palm at
    # about the knuckles' height (the thumb's tip never reaches above them).
    base_position = (0.0, 0.0, 0.1)
    # m: the pedestal's base, below the palm link (its box is on the -x side).
    palm_top = 0.05

    def model_text(self) -> str:
        return model_text("allegro.sdf")

    def fingers(self) -> tuple[Finger, ...]:
        """Each fingertip sphere, on its own link welded to the distal one."""
        return tuple(Finger(name, f"link_{chain[-1]}_tip", np.zeros(3), geometry.TIP_RADIUS)
                     for name, chain in geometry.FINGERS.items())

    def object_sizes(self) -> dict:
        """Objects its four tips reach around (m): grasp.OBJECT_SIZES."""
        return OBJECT_SIZES

    def plan_grasp(self, cfg, size):
        """A fingertip grasp of a sphere, an upright cylinder or an upright box
        by the four tips (grasp.plan_tips)."""
        return plan_tips(self, cfg, size, self.palm_top)

    def claims_block(self, doc: dict) -> str:
        return claims_doc.claims_block(doc)

    def lcm(self) -> AllegroLcm:
        return AllegroLcm()
