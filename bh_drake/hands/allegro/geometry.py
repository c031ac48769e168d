"""The Wonik Allegro hand (v4, right), as published: its joints' frames, axes
and limits, its links' masses and the fingertip spheres. Facts only, read for
their numbers from:

- simlabrobotics/allegro_hand_ros_v4 (b19b18e),
  src/allegro_hand_description/allegro_hand_description_right.urdf and .xacro:
  joint origins and axes, position limits (the xacro's raw limits less its
  0.1 rad margin), link masses, the collision primitives, the fingertip
  spheres (radius 0.012 m, 0.0267 m beyond the distal joint, 0.0423 m on the
  thumb);
- RobotLocomotion/models (4723170), allegro_hand_description: the same
  kinematics and limits; the effort limit (0.7 N m, which the v4 controller's
  own source gives as its maxTorque) and the joint damping (0.015 N m s/rad).
  The simlab URDF's 15 N m effort and damping of 3 to 10 N m s/rad are not
  used: they are an order of magnitude beyond the motors.

The inertias are not taken from either (the simlab ones break the triangle
inequality; Drake's are of its meshes): each link is a solid cylinder of its
mass along the segment between its joint and the next, the palm a solid box,
each tip a solid sphere (bh_drake/hands/allegro/model.py).

Frames: the palm link's, as the URDF's: the fingers along +z at zero angles,
the index at +y, the ring at -y, the palm box below z = 0 on the -x side of
the fingers' flexion axes (they curl towards +x). Units: SI.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

EFFORT_LIMIT = 0.7        # N m, every joint (Drake's model; the v4 controller's maxTorque)
DAMPING = 0.015           # N m s / rad, every joint (Drake's model)
VELOCITY_LIMIT = 7.0      # rad/s (the URDFs')
TIP_RADIUS = 0.012        # m
TIP_MASS = 0.0168         # kg
LINK_RADIUS = 0.0098      # m: half the phalanges' 0.0196 m width
PALM_MASS = 0.4154        # kg
PALM_BOX = ((0.0408, 0.113, 0.095), (-0.0093, 0.0, -0.0475))   # size, centre (m)


@dataclass(frozen=True)
class JointFact:
    """One revolute joint: its frame in its parent link's (origin m, roll-pitch-
    yaw rad), its axis in its own frame, its limits (rad), and the mass (kg) of
    the link it moves."""
    parent: int | None        # the index of the parent joint's link; None: the palm
    xyz: tuple
    rpy: tuple
    axis: tuple
    limits: tuple
    mass: float


_FLEX = ((-0.196, 1.61), (-0.174, 1.709), (-0.227, 1.618))
_FINGER_MASSES = (0.0119, 0.065, 0.0355, 0.0096)
_FINGER_LINKS = (0.0164, 0.054, 0.0384)     # m, along z from each joint to the next
FINGER_TIP = 0.0267                          # m, distal joint to the tip centre
THUMB_TIP = 0.0423


def _finger(first: int, xyz, roll: float) -> list[JointFact]:
    joints = [JointFact(None, xyz, (roll, 0.0, 0.0), (0, 0, 1), (-0.47, 0.47),
                        _FINGER_MASSES[0])]
    for k, (length, limits, mass) in enumerate(zip(_FINGER_LINKS, _FLEX, _FINGER_MASSES[1:])):
        joints.append(JointFact(first + k, (0.0, 0.0, length), (0.0, 0.0, 0.0), (0, 1, 0),
                                limits, mass))
    return joints


# Joint i moves link i (the URDF's joint_i, link_i), fingers in the order index,
# middle, ring, thumb.
JOINTS = (
    _finger(0, (0.0, 0.0435, -0.001542), -np.deg2rad(5.0))
    + _finger(4, (0.0, 0.0, 0.0007), 0.0)
    + _finger(8, (0.0, -0.0435, -0.001542), np.deg2rad(5.0))
    + [JointFact(None, (-0.0182, 0.019333, -0.045987), (0.0, -1.658063, -1.570796),
                 (-1, 0, 0), (0.263, 1.396), 0.0176),
       JointFact(12, (-0.027, 0.005, 0.0399), (0.0, 0.0, 0.0), (0, 0, 1), (-0.105, 1.163),
                 0.0119),
       JointFact(13, (0.0, 0.0, 0.0177), (0.0, 0.0, 0.0), (0, 1, 0), (-0.189, 1.644), 0.038),
       JointFact(14, (0.0, 0.0, 0.0514), (0.0, 0.0, 0.0), (0, 1, 0), (-0.162, 1.719), 0.0388)]
)
FINGERS = {"index": (0, 1, 2, 3), "middle": (4, 5, 6, 7), "ring": (8, 9, 10, 11),
           "thumb": (12, 13, 14, 15)}
TIPS = {"index": FINGER_TIP, "middle": FINGER_TIP, "ring": FINGER_TIP, "thumb": THUMB_TIP}
NUM_JOINTS = len(JOINTS)     # one motor each, in this order (the message's order too)
