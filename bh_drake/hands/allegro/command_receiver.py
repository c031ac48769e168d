"""The Allegro driver's command handling: the latest lcmt_allegro_command -> 16
joint torques, with the BH8-280 driver's watchdog and refusal of malformed
commands."""
import math

import numpy as np
from drake import lcmt_allegro_command
from ...hand_interface.driver_rules import WatchdogCommandReceiver
from .geometry import NUM_JOINTS

# motor_mode's values (0 idle is what the hardware path's driver metrics read).
IDLE, POSITION, TORQUE = 0.0, 1.0, 3.0
_N = NUM_JOINTS
# The command in effect (the state's command block): [mode, position (16), torque (16)].
_MODE, _POS, _TAU = 0, 1, 1 + _N


def mode_of(msg) -> float | None:
    """TORQUE for a command with 16 torques (its positions, 0 or 16, are not
    used), POSITION for 16 positions and no torque, None for any other shape."""
    if msg.num_torques != len(msg.joint_torque) or msg.num_joints != len(msg.joint_position):
        return None
    if msg.num_torques == _N and msg.num_joints in (0, _N):
        return TORQUE
    if msg.num_torques == 0 and msg.num_joints == _N:
        return POSITION
    return None


def malformed(msg, max_torque: float) -> str:
    """Why ``msg`` (an lcmt_allegro_command) is not applied ("" if it is well
    formed): a shape mode_of refuses, a value that is not finite, or a torque
    beyond ``max_torque`` (N m)."""
    if mode_of(msg) is None:
        return (f"num_joints {msg.num_joints}, num_torques {msg.num_torques} "
                f"(allowed: 16 torques, or 16 positions and no torque)")
    if not all(math.isfinite(v) for v in (*msg.joint_position, *msg.joint_torque)):
        return "a value that is not finite"
    for tau in msg.joint_torque:
        if abs(tau) > max_torque:
            return f"torque {tau} N m beyond the effort limit {max_torque} N m"
    return ""


def _none_yet(msg) -> bool:
    """The subscriber's message before any arrived: lcmt_allegro_command()
    (utime 0, nothing in it)."""
    return msg.utime == 0 and msg.num_joints == 0 and msg.num_torques == 0


class AllegroCommandReceiver(WatchdogCommandReceiver):
    r"""The driver's side of lcmt_allegro_command: what each joint's motor applies.

    @system
    name: AllegroCommandReceiver
    input_ports:
    - command        lcmt_allegro_command (abstract), the latest received
    - hand_state     [q; v] (32; rad, rad/s), plant order
    output_ports:
    - motor_torque   u (16, N m), one per joint in plant order: the station's actuation
    - motor_mode     (16), IDLE, POSITION or TORQUE in effect
    - bookkeeping    (5): [last applied command's utime (us), commands applied,
                     malformed commands, watchdog trips, time of the first
                     command (s, -1 before any)]
    - position_commanded  (16, rad), the last position command applied (0 before any)
    @endsystem

    The rules of every hand's driver (driver_rules.WatchdogCommandReceiver,
    those of the BH8-280's), every ``time_step`` s, for Drake's Allegro
    message: with no command applied for ``watchdog_timeout`` s every motor
    goes idle, 0 N m; the Allegro has no gear that holds, so an idle finger is
    limp. Torque mode applies the commanded torque; position mode
    kp (q_d - q) - kd q', clipped to ``max_torque``.
    """

    def __init__(self, max_torque: float, kp: float, kd: float, watchdog_timeout: float,
                 time_step: float):
        super().__init__(lcmt_allegro_command, (1 + 2 * _N, 2 * _N, _N), watchdog_timeout,
                         time_step)
        self._max, self._kp, self._kd = float(max_torque), float(kp), float(kd)
        self.DeclareVectorOutputPort("position_commanded", _N,
                                     lambda c, o: o.SetFromVector(self._s(c)[_POS:_POS + _N]),
                                     prerequisites_of_calc={self.xd_ticket()})

    def malformed(self, msg) -> str:
        return malformed(msg, self._max)

    def none_yet(self, msg) -> bool:
        return _none_yet(msg)

    def store(self, command: np.ndarray, msg) -> None:
        command[_MODE] = mode_of(msg)
        if command[_MODE] == TORQUE:
            command[_TAU:_TAU + _N] = msg.joint_torque
        else:
            command[_POS:_POS + _N] = msg.joint_position

    def active(self, command: np.ndarray) -> bool:
        return bool(command[_MODE] != IDLE)

    def idle(self, command: np.ndarray) -> None:
        command[_MODE] = IDLE

    def modes(self, command: np.ndarray) -> np.ndarray:
        return np.full(_N, command[_MODE])

    def torque(self, command: np.ndarray, hand_state) -> np.ndarray:
        if command[_MODE] == TORQUE:
            return command[_TAU:_TAU + _N]
        if command[_MODE] == POSITION:
            x = hand_state()
            u = self._kp * (command[_POS:_POS + _N] - x[:_N]) - self._kd * x[_N:]
            return np.clip(u, -self._max, self._max)
        return np.zeros(_N)
