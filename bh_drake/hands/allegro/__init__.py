"""The Wonik Allegro hand (bh_drake/hands/allegro/hand.py)."""
