"""The BH8-280 driver's command handling: the latest bh8_command -> 4 motor torques,
with the watchdog and the refusal of malformed commands."""
import math

import numpy as np
from ...hand_interface.driver_rules import WatchdogCommandReceiver
from . import transmission as bh8
from .lcmtypes import bh8_command

MODES = (bh8_command.MODE_IDLE, bh8_command.MODE_POSITION, bh8_command.MODE_VELOCITY,
         bh8_command.MODE_TORQUE)
_N = bh8.NUM_MOTORS
_ALL_TORQUE = [float(bh8_command.MODE_TORQUE)] * _N
# The command in effect (the state's command block): [mode, position, velocity,
# torque], 4 each.


def malformed(msg, max_torque: float) -> str:
    """Why ``msg`` (a bh8_command) is not applied ("" if it is well formed): a
    mode not in MODES, a value that is not finite, or a torque-mode torque
    beyond ``max_torque`` (N m)."""
    if len(msg.mode) != _N or any(m not in MODES for m in msg.mode):
        return f"mode {list(msg.mode)}"
    values = (*msg.motor_position_rad, *msg.motor_velocity_rad_per_s, *msg.motor_torque_nm)
    if not all(math.isfinite(v) for v in values):
        return "a value that is not finite"
    for m, tau in zip(msg.mode, msg.motor_torque_nm):
        if m == bh8_command.MODE_TORQUE and abs(tau) > max_torque:
            return f"torque {tau} N m beyond the effort limit {max_torque} N m"
    return ""


def _none_yet(msg) -> bool:
    """The LcmSubscriberSystem's message before any arrived, bh8_command()
    (utime 0, every field 0): no command. (An all-idle command stamped 0 is
    taken for it, and changes nothing: the motors start idle.)"""
    return msg.utime == 0 and not any(msg.mode) and not any(
        (*msg.motor_position_rad, *msg.motor_velocity_rad_per_s, *msg.motor_torque_nm))


class Bh8CommandReceiver(WatchdogCommandReceiver):
    r"""The driver's side of bh8_command: what each motor applies.

    @system
    name: Bh8CommandReceiver
    input_ports:
    - command        bh8_command (abstract), the latest received (LcmSubscriberSystem)
    - hand_state     [q; v] (16; rad, rad/s), plant order
    output_ports:
    - motor_torque   u (4, N m proximal-joint-equivalent): the station's actuation
    - motor_mode     (4), bh8_command.MODE_* in effect
    - bookkeeping    (5): [last applied command's utime (us), commands applied,
                     malformed commands, watchdog trips, time of the first
                     command (s, -1 before any)]
    @endsystem

    The rules of every hand's driver (driver_rules.WatchdogCommandReceiver),
    every ``time_step`` s: utime is the controller's context time, so a
    controller started anew, from t = 0, is heard, and the first command
    stamped 0 too; the subscriber's empty message before any is none. With no
    command applied for ``watchdog_timeout`` s every motor goes idle. Per
    motor: idle 0 N m (the worm gear holds, transmission.TransmissionSync);
    torque the commanded torque; position kp (w_d - w) + kd (w_d' - w');
    velocity kd (w_d' - w'), clipped to ``max_torque``; w = P q, w' = P v
    (transmission).
    """

    def __init__(self, max_torque: float, kp: float, kd: float, watchdog_timeout: float,
                 time_step: float):
        super().__init__(bh8_command, (4 * _N, 16, _N), watchdog_timeout, time_step)
        self._max, self._kp, self._kd = float(max_torque), float(kp), float(kd)
        self._P = bh8.motor_projection()

    def malformed(self, msg) -> str:
        return malformed(msg, self._max)

    def none_yet(self, msg) -> bool:
        return _none_yet(msg)

    def store(self, command: np.ndarray, msg) -> None:
        for k, values in enumerate((msg.mode, msg.motor_position_rad,
                                    msg.motor_velocity_rad_per_s, msg.motor_torque_nm)):
            command[k * _N:(k + 1) * _N] = values

    def active(self, command: np.ndarray) -> bool:
        return bool((command[:_N] != bh8_command.MODE_IDLE).any())

    def idle(self, command: np.ndarray) -> None:
        command[:_N] = bh8_command.MODE_IDLE

    def modes(self, command: np.ndarray) -> np.ndarray:
        return command[:_N]

    def torque(self, command: np.ndarray, hand_state) -> np.ndarray:
        if command[:_N].tolist() == _ALL_TORQUE:      # a controller's usual command
            return command[3 * _N:4 * _N]
        u, w = np.zeros(_N), None
        for k in range(_N):
            mode = command[k]
            if mode == bh8_command.MODE_TORQUE:
                u[k] = command[3 * _N + k]
            elif mode in (bh8_command.MODE_POSITION, bh8_command.MODE_VELOCITY):
                if w is None:
                    x = hand_state()
                    w, wd = self._P @ x[:8], self._P @ x[8:]
                servo = self._kd * (command[2 * _N + k] - wd[k])
                if mode == bh8_command.MODE_POSITION:
                    servo += self._kp * (command[_N + k] - w[k])
                u[k] = min(max(servo, -self._max), self._max)
        return u
