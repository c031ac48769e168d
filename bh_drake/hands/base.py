"""The hand interface under the name a hand's module imports it by
(``from bh_drake.hands.base import Finger, Hand``): bh_drake.hand_interface.base's
names, which the interface's modules define."""
from ..hand_interface.base import (EFFORT_SHARE, EXPERIMENTS, MAP_STATE_INPUT, REQUIRED_BY,
                                   REQUIRED_ON_A_MAP, SDF_NS, TARGET_ROLES, ActuatorMap, Driver,
                                   Finger, Hand, HandExperiment, HandLcm, PlantKinematics,
                                   Subscription, check_targets, edit_sdf, utime_of)

__all__ = ["ActuatorMap", "Driver", "EFFORT_SHARE", "EXPERIMENTS", "Finger", "Hand",
           "HandExperiment", "HandLcm", "MAP_STATE_INPUT", "PlantKinematics", "REQUIRED_BY",
           "REQUIRED_ON_A_MAP", "SDF_NS", "Subscription", "TARGET_ROLES", "check_targets",
           "edit_sdf", "utime_of"]
