"""A hand's actuator coordinates, when its actuators are not its joints: the
map a driver's state gives (bh_drake.hand_interface.model, a hand's
``actuator_map()``), and the input a system on such a map declares for that
state. A leaf, below the systems that read it and the hands that give it."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

# The input a system on an actuator map with a state declares for that state
# (ActuatorMap.state_port's value; ConnectActuatorMapState wires it).
MAP_STATE_INPUT = "actuator_map_state"


@dataclass(frozen=True)
class ActuatorMap:
    """Actuator coordinates w of a hand whose actuators are not its joints:
    ``map_of(state)`` -> T (nq x m), v = T w', for the value of the driver's
    output ``state_port`` (``state_size`` entries; None: the map at the
    driver's reset; no state_port: T constant), and ``projection`` P (m x nq),
    w = P q, with P T = I."""
    map_of: Callable
    projection: np.ndarray
    state_port: str = ""
    state_size: int = 0

    @property
    def size(self) -> int:
        return self.projection.shape[0]
