"""The BH8-280's transmission: 4 motor torques -> the 8 joints' actuation, and the
breakaway clutches' state."""
import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from . import transmission as bh8

# rad: the distal must reopen this far below its angle at breakaway before the
# clutch engages again (without it a finger still pressing at that angle would
# re-engage at once and break again every few steps).
RESET_HYSTERESIS = 0.002


class Bh8Transmission(LeafSystem):
    r"""Spread and flexion motors, TorqueSwitch clutches and worm gears.

    @system
    name: Bh8Transmission
    input_ports:
    - motor_torque       u (4, N m at the proximal-joint-equivalent; bh_drake.bh8):
                         [spread, f1, f2, f3 flexion], positive closes
    - hand_state         [q; v] (16; rad, rad/s), plant order
    output_ports:
    - generalized_force  tau (8, N m): the hand's actuation, bh8.joint_torques(u)
    - clutch_engaged     (3): 1 while finger k's clutch drives its proximal, 0 broken
    - motor_idle         (4): 1 while |u_m| < idle_torque (its joints are held)
    - breakaway_angles   (6, rad): per finger the proximal and distal angles
                         latched at its last breakaway (0 before any)
    @endsystem

    The coupling itself (distal = proximal / 3, F2's spread = F1's) and the holds
    are the plant's (coupler constraints, joint locks), switched from this
    system's state by transmission.TransmissionSync after every step (the
    driver's after_step).

    Breakaway (discrete state, updated every ``time_step`` s): finger k's clutch
    breaks once its motor has pushed closed with u_k > ``breakaway_torque`` (N m)
    while its proximal joint moved slower than ``stall_speed`` (rad/s) for
    ``stall_time`` s: the proximal link is blocked. In free motion a finger
    pushed that hard accelerates (|v| exceeds the stall speed within a few ms),
    so it never breaks. The proximal and distal angles are latched; the
    proximal is then held and the motor's torque goes to the distal (x 3). The
    clutch resets (engages again) once the motor has reopened the distal to
    the angle it had at breakaway (less RESET_HYSTERESIS), where the 1/3
    coupling holds again.
    """

    def __init__(self, breakaway_torque: float, stall_speed: float, stall_time: float,
                 idle_torque: float, time_step: float):
        super().__init__()
        self._tau_b, self._v_stall = float(breakaway_torque), float(stall_speed)
        self._t_stall, self._idle, self._dt = float(stall_time), float(idle_torque), time_step
        # A zero stall time breaks a clutch on the first step it pushes: never skipped.
        self._skippable = self._t_stall > 1e-12
        self._u = self.DeclareVectorInputPort("motor_torque", bh8.NUM_MOTORS)
        self._x = self.DeclareVectorInputPort("hand_state", 16)
        # [engaged (3), stalled time (3, s), latched proximal (3), latched distal (3)]
        self._state = self.DeclareDiscreteState(np.r_[np.ones(3), np.zeros(9)])
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)
        state_ticket = {self.xd_ticket()}
        self.DeclareVectorOutputPort(
            "generalized_force", 8, self._calc_torque,
            prerequisites_of_calc={self._u.ticket(), self.xd_ticket()})
        self.DeclareVectorOutputPort(
            "clutch_engaged", 3, lambda c, o: o.SetFromVector(self._engaged(c)),
            prerequisites_of_calc=state_ticket)
        self.DeclareVectorOutputPort(
            "motor_idle", bh8.NUM_MOTORS,
            lambda c, o: o.SetFromVector((np.abs(self._u.Eval(c)) < self._idle).astype(float)),
            prerequisites_of_calc={self._u.ticket()})
        self.DeclareVectorOutputPort(
            "breakaway_angles", 6,
            lambda c, o: o.SetFromVector(self._s(c)[6:12].reshape(2, 3).T.ravel()),
            prerequisites_of_calc=state_ticket)

    def get_input_port_motor_torque(self):
        return self._u

    def get_input_port_hand_state(self):
        return self._x

    def get_output_port_generalized_force(self):
        return self.get_output_port(0)

    def get_output_port_clutch_engaged(self):
        return self.get_output_port(1)

    def get_output_port_motor_idle(self):
        return self.get_output_port(2)

    def engaged_and_idle(self, context) -> tuple:
        """(engaged (3, bool), idle (4, bool)): the clutch_engaged and motor_idle
        ports' values > 0.5, worked out here rather than through the ports (the
        driver's TransmissionSync reads them after every step)."""
        return self._engaged(context) > 0.5, np.abs(self._u.Eval(context)) < self._idle

    def _s(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state).get_value()

    def _engaged(self, context) -> np.ndarray:
        return self._s(context)[:3]

    def _unchanged(self, s: list, u: list) -> bool:
        """Every clutch engaged, no stall time counted and no motor pushing
        past breakaway: the update would leave the state as it is (most
        steps; a real-time driver makes this call every step)."""
        return (s[0] > 0.5 and s[1] > 0.5 and s[2] > 0.5 and s[3] == s[4] == s[5] == 0.0
                and not (u[1] > self._tau_b or u[2] > self._tau_b or u[3] > self._tau_b)
                and self._skippable)

    def _calc_torque(self, context, output: BasicVector):
        u = self._u.Eval(context)
        output.SetFromVector(bh8.joint_torques(u, self._engaged(context) > 0.5))

    def _update(self, context, discrete_state):
        s, u = self._s(context), self._u.Eval(context).tolist()
        if self._unchanged(s[:6].tolist(), u):
            return      # discrete_state holds the state as it is (Drake copies it in)
        s, x = s.copy(), self._x.Eval(context).tolist()
        for k, (p, d) in enumerate(bh8.FLEX_JOINTS):
            if s[k] > 0.5:
                pushing = u[k + 1] > self._tau_b and abs(x[8 + p]) < self._v_stall
                s[3 + k] = s[3 + k] + self._dt if pushing else 0.0
                if s[3 + k] >= self._t_stall - 1e-12:
                    s[k], s[6 + k], s[9 + k] = 0.0, x[p], x[d]
            elif x[d] < s[9 + k] - RESET_HYSTERESIS:
                s[k], s[3 + k] = 1.0, 0.0
        discrete_state.set_value(self._state, s)
