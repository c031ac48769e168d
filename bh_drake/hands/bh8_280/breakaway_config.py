"""The breakaway experiment's parameters, the config's ``breakaway`` section
(``--set breakaway.close_time=0.5``): the BH8-280's own, registered with the
config when this module is imported (config.register_section)."""
import dataclasses as dc

from ...config import register_section


@dc.dataclass
class BreakawayConfig:
    """The BH8-280's breakaway demonstration (its clutches): the three flexion motors
    close on a cylinder welded across the palm (axis along x, cfg.object's contact
    material), hold, and reopen, the motors on a joint controller in motor coordinates."""
    radius: float = 0.045                   # m
    length: float = 0.12                    # m, along x
    gap: float = 0.005                      # m, from the palm top to the cylinder
    target: float = 2.4                     # rad, the flexion motors' closed angle
    spread: float = 0.0                     # rad, the spread motor's, on the same schedule
    close_time: float = 1.0                 # s, quintic close, hold, quintic reopen: 3x this
    # The motors' PD in motor angles (the hand's firmware servos its motors; no
    # model). After breakaway a motor drives the distal alone, ~1/130 of the
    # coupled finger's inertia in motor angles (no rotor inertia is modelled), and
    # an explicit PD stiff enough to squeeze needs a 0.1 ms plant step there.
    kp: float = 2.0                         # N m/rad, at the proximal-joint-equivalent
    kd: float = 0.05                        # N m s/rad
    time_step: float = 1e-4                 # s, the plant's step in this experiment
    # N m, the motors' limit: x 3 at the distal after breakaway is the 3 N m effort limit.
    max_torque: float = 1.0


register_section("breakaway", BreakawayConfig)
