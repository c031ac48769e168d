"""Barrett's BH8-280: the hand (``Bh8Hand``), its transmission, its grasp
planner and its breakaway demonstration."""
from .hand import Bh8Hand

__all__ = ["Bh8Hand"]
