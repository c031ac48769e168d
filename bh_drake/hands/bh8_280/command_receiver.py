"""The BH8-280 driver's command handling: the latest bh8_command -> 4 motor torques,
with the watchdog and the refusal of malformed commands."""
import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem

from . import transmission as bh8
from .lcmtypes import bh8_command

MODES = (bh8_command.MODE_IDLE, bh8_command.MODE_POSITION, bh8_command.MODE_VELOCITY,
         bh8_command.MODE_TORQUE)
_N = bh8.NUM_MOTORS
_ALL_TORQUE = [float(bh8_command.MODE_TORQUE)] * _N
# The discrete state: the command in effect [mode, position, velocity, torque] (4 each),
# then the bookkeeping below.
_T_LAST, _SEEN, _APPLIED, _COUNT, _BAD, _TRIPS, _T_FIRST = range(4 * _N, 4 * _N + 7)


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


class Bh8CommandReceiver(LeafSystem):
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

    Every ``time_step`` s a command whose utime differs from the last seen is
    checked (``malformed``; utime is the controller's context time, so a
    controller started anew, from t = 0, is heard, and the first command
    stamped 0 too; the subscriber's empty message before any is none): a malformed one is counted and ignored (the one in
    effect stays), a well-formed one takes effect. With no command applied for
    ``watchdog_timeout`` s every motor goes idle (a trip counted). Per motor:
    idle 0 N m (the worm gear holds, transmission.TransmissionSync); torque the
    commanded torque; position kp (w_d - w) + kd (w_d' - w'); velocity
    kd (w_d' - w'), clipped to ``max_torque``; w = P q, w' = P v (transmission).
    """

    def __init__(self, max_torque: float, kp: float, kd: float, watchdog_timeout: float,
                 time_step: float):
        super().__init__()
        self._max, self._kp, self._kd = float(max_torque), float(kp), float(kd)
        self._timeout = float(watchdog_timeout)
        self._P = bh8.motor_projection()
        self._cmd = self.DeclareAbstractInputPort("command", AbstractValue.Make(bh8_command()))
        self._x = self.DeclareVectorInputPort("hand_state", 16)
        initial = np.zeros(4 * _N + 7)
        initial[[_T_LAST, _SEEN, _T_FIRST]] = -np.inf, -1.0, -1.0
        self._state = self.DeclareDiscreteState(initial)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self.DeclareVectorOutputPort("motor_torque", _N, self._calc_torque,
                                     prerequisites_of_calc={self.xd_ticket(), self._x.ticket()})
        self.DeclareVectorOutputPort("motor_mode", _N,
                                     lambda c, o: o.SetFromVector(self._s(c)[:_N]),
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort("bookkeeping", 5,
                                     lambda c, o: o.SetFromVector(self._s(c)[_APPLIED:]),
                                     prerequisites_of_calc={self.xd_ticket()})

    def _s(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state).get_value()

    def _calc_torque(self, context, output: BasicVector):
        s = self._s(context)
        if s[:_N].tolist() == _ALL_TORQUE:      # a controller's usual command
            output.SetFromVector(s[3 * _N:4 * _N])
            return
        u, w = np.zeros(_N), None
        for k in range(_N):
            mode = s[k]
            if mode == bh8_command.MODE_TORQUE:
                u[k] = s[3 * _N + k]
            elif mode in (bh8_command.MODE_POSITION, bh8_command.MODE_VELOCITY):
                if w is None:
                    x = self._x.Eval(context)
                    w, wd = self._P @ x[:8], self._P @ x[8:]
                servo = self._kd * (s[2 * _N + k] - wd[k])
                if mode == bh8_command.MODE_POSITION:
                    servo += self._kp * (s[_N + k] - w[k])
                u[k] = min(max(servo, -self._max), self._max)
        output.SetFromVector(u)

    def _update(self, context, discrete_state):
        s, t = self._s(context), context.get_time()
        msg = self._cmd.EvalAbstract(context).get_value()     # not a copy
        tripped = t - s[_T_LAST] >= self._timeout and (s[:_N] != bh8_command.MODE_IDLE).any()
        new = msg.utime != s[_SEEN] and not _none_yet(msg)
        if not new and not tripped:
            return      # discrete_state holds the state as it is (Drake copies it in)
        s = s.copy()
        if new:
            s[_SEEN] = msg.utime
            if malformed(msg, self._max):
                s[_BAD] += 1
            else:
                for k, values in enumerate((msg.mode, msg.motor_position_rad,
                                            msg.motor_velocity_rad_per_s, msg.motor_torque_nm)):
                    s[k * _N:(k + 1) * _N] = values
                s[_T_LAST], s[_APPLIED], s[_COUNT] = t, msg.utime, s[_COUNT] + 1
                if s[_T_FIRST] < 0:
                    s[_T_FIRST] = t
        if (s[:_N] != bh8_command.MODE_IDLE).any() and t - s[_T_LAST] >= self._timeout:
            s[:_N], s[_TRIPS] = bh8_command.MODE_IDLE, s[_TRIPS] + 1
        discrete_state.set_value(self._state, s)
