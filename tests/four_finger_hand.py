"""A four-finger hand written from bh_drake's hand interface alone, as a new
user would: three fingers and an opposing thumb, each a spread, a proximal
and a distal joint (12 joints, one actuator each), its SDF generated here.
Nothing of the Barrett hand is imported. Selected as
``hand.model=tests.four_finger_hand:FourFingerHand``.

Frames: the palm frame is the model frame, z along the palm normal, palm top
at z = PALM_HEIGHT; each finger's links run along +z at zero angles, x is
its flexion axis. Units: SI."""
from __future__ import annotations

import numpy as np

from bh_drake.hands.base import Finger, Hand

try:                        # as tests.NAME (a dotted hand.model) or from tests/
    from tests.sdf_parts import inertial
except ImportError:
    from sdf_parts import inertial

PALM_HEIGHT = 0.04               # m
LINKS = (0.05, 0.04)             # m, proximal and distal lengths
LINK_MASS = (0.06, 0.04)         # kg
TIP_RADIUS = 0.009               # m
EFFORT = 2.0                     # N m
# (name, base x, base y, yaw about z: the thumb faces the fingers)
FINGERS = (("index", -0.03, 0.03, 0.0), ("middle", 0.0, 0.03, 0.0),
           ("ring", 0.03, 0.03, 0.0), ("thumb", 0.0, -0.03, np.pi))
LIMITS = {"spread": (-0.8, 0.8), "proximal": (0.0, 1.6), "distal": (0.0, 1.6)}


def _capsule(name: str, length: float) -> str:
    geometry = (f"<geometry><capsule><radius>{TIP_RADIUS}</radius><length>{length}</length>"
                f"</capsule></geometry>")
    return (f"<visual name='{name}_visual'><pose>0 0 {length / 2} 0 0 0</pose>{geometry}"
            f"</visual><collision name='{name}_collision'><pose>0 0 {length / 2} 0 0 0</pose>"
            f"{geometry}<drake:proximity_properties><drake:rigid_hydroelastic/>"
            f"<drake:mesh_resolution_hint>0.005</drake:mesh_resolution_hint>"
            f"<drake:mu_dynamic>1.0</drake:mu_dynamic><drake:mu_static>1.0</drake:mu_static>"
            f"</drake:proximity_properties></collision>")


def _joint(name: str, parent: str, child: str, axis: str, role: str) -> str:
    lo, hi = LIMITS[role]
    return (f"<joint name='{name}' type='revolute'><parent>{parent}</parent><child>{child}"
            f"</child><axis><xyz>{axis}</xyz><limit><lower>{lo}</lower><upper>{hi}</upper>"
            f"<effort>{EFFORT}</effort><velocity>10</velocity></limit>"
            f"<dynamics><damping>0.01</damping></dynamics></axis></joint>")


def _finger(name: str, x: float, y: float, yaw: float) -> str:
    z = PALM_HEIGHT
    out = [f"<link name='{name}_base_link'><pose>{x} {y} {z} 0 0 {yaw}</pose>"
           f"{inertial(0.02, 0.01)}</link>",
           _joint(f"{name}_spread", "palm", f"{name}_base_link", "0 1 0", "spread")]
    parent, height = f"{name}_base_link", z
    for part, length, mass in zip(("proximal", "distal"), LINKS, LINK_MASS):
        link = f"{name}_{part}_link"
        out += [f"<link name='{link}'><pose>{x} {y} {height} 0 0 {yaw}</pose>"
                f"{inertial(mass, length)}{_capsule(link, length)}</link>",
                _joint(f"{name}_{part}", parent, link, "1 0 0", part)]
        parent, height = link, height + length
    return "".join(out)


def sdf_text() -> str:
    palm = (f"<link name='palm'>{inertial(0.4, PALM_HEIGHT)}"
            f"<visual name='palm_visual'><pose>0 0 {PALM_HEIGHT / 2} 0 0 0</pose><geometry>"
            f"<box><size>0.1 0.1 {PALM_HEIGHT}</size></box></geometry></visual></link>")
    fingers = "".join(_finger(*f) for f in FINGERS)
    return (f"<?xml version='1.0'?><sdf version='1.9' xmlns:drake='http://drake.mit.edu'>"
            f"<model name='four_finger_hand'>{palm}{fingers}</model></sdf>")


class FourFingerHand(Hand):
    """Three fingers and a thumb, 12 joints, one actuator each."""

    name = "four_finger"
    experiments = ("joints",)

    def model_text(self) -> str:
        return sdf_text()

    def fingers(self) -> tuple[Finger, ...]:
        return tuple(Finger(name, f"{name}_distal_link", np.array([0.0, 0.0, LINKS[1]]),
                            TIP_RADIUS) for name, *_ in FINGERS)

    def joint_roles(self) -> tuple[int, ...]:
        # joints.target is [spread, proximal, distal]; each finger's joints take them in order.
        return (0, 1, 2) * len(FINGERS)
