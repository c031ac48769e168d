"""Barrett's BH8-280: the hand (``hand.Bh8Hand``), its geometry, its
transmission, its grasp planner and its breakaway experiment. Nothing is
imported here, so its geometry loads without the rest."""
