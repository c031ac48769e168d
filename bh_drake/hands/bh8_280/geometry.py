"""The BH8-280's lengths, offsets and limits: what models/generate_barrett_sdf.py
writes into models/bh8_280.sdf and what its planner reads."""
from ..paper.kinematics import (EFFORT_LIMIT, FINGER_X, FINGER_Y, H_BASE, LIM_DIST, LIM_PROX,
                           LIM_SPREAD, LINK_RADIUS, Q_OFF_DIST, Q_OFF_PROX, TIP_RADIUS,
                           HandGeometry)

# The real BH8-280 (jhu-lcsr barrett_model hand.urdf.xacro, docs/design.md 8): knuckle
# to proximal joint 50 mm, proximal link 69.94 mm, fingertip 50 mm, the same limits.
# The fixed offsets are the paper's (its 2.46 deg and 40 deg are the BH8's; GraspIt's
# Barrett.xml has distal = proximal / 3 + 40 deg); the palm layout is the paper's.
BH8_280 = HandGeometry("bh8_280", 0.050, 0.06994, 0.050, TIP_RADIUS, LINK_RADIUS, Q_OFF_PROX,
                       Q_OFF_DIST, FINGER_X, FINGER_Y, H_BASE, LIM_SPREAD, LIM_PROX, LIM_DIST,
                       EFFORT_LIMIT)
