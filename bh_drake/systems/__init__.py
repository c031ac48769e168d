"""Drake LeafSystems of bh_drake, one per module."""
