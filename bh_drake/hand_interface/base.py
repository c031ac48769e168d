"""The hand interface: everything that differs between hands, in one class
made of four jobs, each in its module of this package (a hand's module
imports it as bh_drake.hands.base; the hands themselves are bh_drake.hands).

- its model (bh_drake.hand_interface.model, above only a leaf): its SDF and
  fingers, how it is added to a plant (constraints included), its actuators
  and their map to the joints, and its tip kinematics, read from its plant by
  default;
- its driver (bh_drake.hand_interface.driving): what it adds inside the
  station between the actuation and the joint torques, its config type, its
  driver over LCM (bh_drake.hand_interface.lcm_interface);
- its grasp planner and grip (bh_drake.hand_interface.grasping): the plan, the
  grip's checks, the manipulable twists, the grip chain's fingertip reference;
- the experiments it supports (bh_drake.hand_interface.hand_experiments): its
  joint targets, its figures' joints, the experiments only it runs.

Code outside ``bh_drake/hands/`` asks the hand (the scenario's, or
its table's lookup, hand_interface.table) and never names one.

Sizes come from the hand: its fingers (``fingers()``, one contact each),
its joints (nq, the plant's revolute joints in the plant's order) and its
actuators (m). Coordinates: q (nq, rad); w (m, rad) the actuator coordinates.
A hand whose actuators are its joints (``actuator_map()`` None) has w = q;
otherwise v = T(state) w' and w = P q (``ActuatorMap``). Forces in N, torques
in N m, frames as in bh_drake.plant (W, palm-up: the hand's ``base_link``
welded to the world at its model frame).

``Hand`` is an abstract base: a hand must give ``name``, its model
(``model_text()``) and its fingers (``fingers()``); everything else has a
default computed from its plant (tip kinematics, joint names and limits,
joint targets) or is needed only by the experiments it lists
(``REQUIRED_BY``), checked when the hand is selected (``check_interface``).
The names a hand's module imports from here are this module's.
"""
from __future__ import annotations

from .driving import Driver, HandDriving
from .grasping import EFFORT_SHARE, HandGrasping
from .hand_experiments import (EXPERIMENTS, TARGET_ROLES, HandExperiment, HandExperiments,
                               check_targets)
from .lcm_interface import HandLcm, Subscription, utime_of
from ..actuator_map import MAP_STATE_INPUT, ActuatorMap
from .model import SDF_NS, Finger, HandModel, PlantKinematics, edit_sdf

__all__ = ["ActuatorMap", "Driver", "EFFORT_SHARE", "EXPERIMENTS", "Finger", "Hand",
           "HandExperiment", "HandLcm", "MAP_STATE_INPUT", "PlantKinematics",
           "REQUIRED_BY", "REQUIRED_ON_A_MAP", "SDF_NS", "Subscription", "TARGET_ROLES",
           "check_targets", "edit_sdf", "utime_of"]

# What each experiment asks of a hand beyond its model and fingers: the members
# a hand that lists the experiment must define (the base's raise NotImplementedError);
# and, on a hand with an actuator map, the members whose defaults (from the plant,
# one actuator per joint) do not apply.
REQUIRED_BY = {"grasp": ("plan_grasp",), "manipulate": ("plan_grasp",)}
REQUIRED_ON_A_MAP = {"grasp": ("grip_effort", "AddFingertipReference"),
                     "manipulate": ("grip_effort", "AddFingertipReference", "manipulable")}


class Hand(HandModel, HandDriving, HandGrasping, HandExperiments):
    """One hand. ``name`` is its hand.model value; ``experiments`` what it
    supports; ``object_space`` whether the object-space controllers
    (manipulate, grasp.hold_controller) drive it; ``base_link`` the link
    welded to the world."""

    def check_interface(self) -> None:
        """ValueError naming what this hand lacks for an experiment it lists,
        or a size that does not fit; bh_drake.hands turns it into one line."""
        if not self.name:
            raise ValueError("a name (the class attribute name)")
        mapped = self.actuator_map() is not None
        for experiment in self.experiments:
            for member in REQUIRED_BY.get(experiment, ()) + \
                    (REQUIRED_ON_A_MAP.get(experiment, ()) if mapped else ()):
                if getattr(type(self), member) is getattr(Hand, member):
                    raise ValueError(f"{member}() (its experiments list {experiment})")
        roles = self.joint_roles()
        if len(roles) != self.num_joints():
            raise ValueError(f"joint_roles() of {self.num_joints()} entries, one per joint "
                             f"(it gives {len(roles)})")
        names = {f.name for f in self.fingers()}
        if len(names) != len(self.fingers()):
            raise ValueError("fingers() with distinct names")
