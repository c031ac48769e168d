"""The rules every hand's LCM driver keeps between the command it hears and
what its motors apply: a new command (its utime differs from the last seen)
is checked, a malformed one counted and ignored, a well-formed one takes
effect; with none applied for the watchdog's timeout every motor goes idle.
A hand's command receiver is a ``WatchdogCommandReceiver`` that says how its
message is checked and stored, and declares its own torque outputs."""
from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

# The bookkeeping after the command block of the state: the last applied
# command's time (s), the last utime seen, then the 5 entries of the
# ``bookkeeping`` output (HandLcm.AddDriver's contract).
_T_LAST, _SEEN, _APPLIED, _COUNT, _BAD, _TRIPS, _T_FIRST = range(7)


class WatchdogCommandReceiver(LeafSystem):
    r"""The driver's side of a hand's command message, the rules above (a
    subclass defines the seven hooks below; pybind's LeafSystem takes no abc).

    Its discrete state is the command in effect (``command_size`` entries, the
    subclass's layout) and the bookkeeping, updated every ``time_step`` s;
    ``sizes`` (command block, hand_state, motors). Its input ``command`` is
    the latest message (an LcmSubscriberSystem's, ``message_type``),
    ``hand_state`` [q; v] (rad, rad/s); its outputs ``motor_torque`` (N m,
    the hook ``torque``), ``motor_mode`` (0 idle, the hook ``modes``) and
    ``bookkeeping`` (5): [last applied command's utime (us), commands
    applied, malformed commands, watchdog trips, time of the first command
    (s, -1 before any)]. ``watchdog_timeout`` in s.
    """

    def __init__(self, message_type, sizes: tuple, watchdog_timeout: float, time_step: float):
        super().__init__()
        self._k, state_size, motors = (int(n) for n in sizes)
        self._timeout = float(watchdog_timeout)
        self._cmd = self.DeclareAbstractInputPort("command", AbstractValue.Make(message_type()))
        self._x = self.DeclareVectorInputPort("hand_state", state_size)
        initial = np.zeros(self._k + 7)
        initial[self._k + np.array([_T_LAST, _SEEN, _T_FIRST])] = -np.inf, -1.0, -1.0
        self._state = self.DeclareDiscreteState(initial)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        self.DeclareVectorOutputPort(
            "motor_torque", motors, lambda c, o: o.SetFromVector(
                self.torque(self._s(c)[:self._k], lambda: self._x.Eval(c))),
            prerequisites_of_calc={self.xd_ticket(), self._x.ticket()})
        self.DeclareVectorOutputPort(
            "motor_mode", motors, lambda c, o: o.SetFromVector(self.modes(self._s(c)[:self._k])),
            prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort(
            "bookkeeping", 5, lambda c, o: o.SetFromVector(self._s(c)[self._k + _APPLIED:]),
            prerequisites_of_calc={self.xd_ticket()})

    def _s(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state).get_value()

    def malformed(self, msg) -> str:
        """Why ``msg`` is not applied ("" if it is well formed)."""
        raise NotImplementedError

    def none_yet(self, msg) -> bool:
        """``msg`` is the subscriber's empty message before any arrived."""
        raise NotImplementedError

    def store(self, command: np.ndarray, msg) -> None:
        """Writes well-formed ``msg`` into ``command`` (the state's command block)."""
        raise NotImplementedError

    def active(self, command: np.ndarray) -> bool:
        """Any motor not idle under ``command``."""
        raise NotImplementedError

    def idle(self, command: np.ndarray) -> None:
        """Sets every motor of ``command`` idle."""
        raise NotImplementedError

    def torque(self, command: np.ndarray, hand_state) -> np.ndarray:
        """The motors' torques (N m) under ``command``; ``hand_state()`` gives
        [q; v] when a mode needs it (evaluated only then)."""
        raise NotImplementedError

    def modes(self, command: np.ndarray) -> np.ndarray:
        """Each motor's mode under ``command`` (0 idle)."""
        raise NotImplementedError

    def _update(self, context, discrete_state):
        s, t, k = self._s(context), context.get_time(), self._k
        msg = self._cmd.EvalAbstract(context).get_value()     # not a copy
        book = s[k:]
        tripped = t - book[_T_LAST] >= self._timeout and self.active(s[:k])
        new = msg.utime != book[_SEEN] and not self.none_yet(msg)
        if not new and not tripped:
            return      # discrete_state holds the state as it is (Drake copies it in)
        s = s.copy()
        command, book = s[:k], s[k:]          # views: writing them writes s
        if new:
            book[_SEEN] = msg.utime
            if self.malformed(msg):
                book[_BAD] += 1
            else:
                self.store(command, msg)
                book[_T_LAST], book[_APPLIED], book[_COUNT] = t, msg.utime, book[_COUNT] + 1
                if book[_T_FIRST] < 0:
                    book[_T_FIRST] = t
        if self.active(command) and t - book[_T_LAST] >= self._timeout:
            self.idle(command)
            book[_TRIPS] += 1
        discrete_state.set_value(self._state, s)
