"""The BH8-280's driver config, one of ``hand.driver``'s variants
(``driver: !ClutchDriver {breakaway_torque: 0.6}``)."""
import dataclasses as dc

from ...config import register_driver_config


@register_driver_config
@dc.dataclass
class ClutchDriver:
    """A transmission with breakaway clutches and worm gears (a coupled hand's,
    bh_drake/hands): a clutch breaks when its flexion motor pushes
    closed harder than ``breakaway_torque`` (N m at the proximal joint) while
    the proximal moves slower than ``stall_speed`` (rad/s) for ``stall_time``
    (s); a motor commanded less than ``idle_torque`` (N m) is idle and its worm
    gear holds its joints."""
    # GraspIt's Barrett.xml breakAwayTorque 0.5 (its units are not stated; read as N m).
    breakaway_torque: float = 0.5
    stall_speed: float = 0.05
    stall_time: float = 0.01
    idle_torque: float = 1e-4
