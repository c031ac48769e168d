"""The hands, one subpackage (or module) each: the paper's hand
(``paper``), Barrett's BH8-280 (``bh8_280``), the Wonik Allegro hand
(``allegro``), and what the Barrett hands share (``barrett``). Each is a
``bh_drake.hands.base.Hand`` (the interface, bh_drake.hand_interface). The
table of hands and its lookups (``hand``, ``hand_of``) are
bh_drake.hand_interface.table's, named here too, where a user looks for them."""
from ..hand_interface.table import (HANDS, hand, hand_names, hand_of, import_hands,
                                    lcm_preset, own_experiments, unchecked_hands)

__all__ = ["HANDS", "hand", "hand_names", "hand_of", "import_hands", "lcm_preset",
           "own_experiments", "unchecked_hands"]
