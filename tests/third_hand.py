"""A third hand, defined outside bh_drake through its public interface only
(bh_drake.hands.base.Hand and the BH8-280's hand class, the SDF generator):
the BH8-280's transmission on longer fingers, 80 mm proximal links and 60 mm
fingertips, its SDF generated here. Selected as
``hand.model=tests.third_hand:LongFingerHand``."""
import dataclasses

from bh_drake.hands.bh8_280.geometry import BH8_280
from bh_drake.hands.bh8_280.hand import Bh8Hand
from bh_drake.models import generate_barrett_sdf as generator

GEOMETRY = dataclasses.replace(BH8_280, name="long_finger", l_prox=0.080, l_dist=0.060)


class LongFingerHand(Bh8Hand):
    """The BH8-280 with longer fingers (masses unchanged)."""

    name = "long_finger"
    geometry = GEOMETRY

    def model_text(self) -> str:
        model = dataclasses.replace(generator.MODELS["bh8_280"], geometry=GEOMETRY,
                                    file="long_finger.sdf",
                                    title="The BH8-280 with longer fingers (a test's hand).")
        return generator.sdf_text(model)
