"""The BH8-280's 4-motor transmission, as the plant and the controllers see it.

Motor coordinates (4): w = [spread, f1 flexion, f2 flexion, f3 flexion], each in
*proximal-joint-equivalent* units: rad of the spread joints or of the proximal
joint, and torques in N m at those joints (a motor's own angle is 125 x this,
libbarrett's J2_RATIO; Barrett's ratios are folded in, so no rotor inertia is
modelled). Joint coordinates are the 8 joints of bh_drake.hands.paper.kinematics.JOINT_NAMES.

- The spread motor turns F1's and F2's spread joints equally; their axes are
  mirrored in the SDF (+z, -z), so equal angles are a mirrored motion.
- A flexion motor turns the proximal joint 1:1 and the distal at
  J2_RATIO / J3_RATIO = 1/3 of it (distal joint angle = proximal / 3: both are 0
  at the start pose, so the coupling needs no offset) until breakaway; after it
  the proximal is held where it stopped and the motor turns the distal alone,
  still at 1/3 of the motor coordinate, with 3 x the motor torque.

In the plant (discrete SAP) the couplings are coupler constraints
(``add_couplers``); ``TransmissionSync`` switches them, and locks the joints of
an idle motor (the worm gear is not backdrivable), from the Bh8Transmission
system's clutch state after every step.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

J2_RATIO = 125.0          # motor : proximal joint (libbarrett)
J3_RATIO = 375.0          # motor : distal joint
COUPLING = J2_RATIO / J3_RATIO      # distal / proximal before breakaway, 1/3
MOTORS = ("spread", "f1", "f2", "f3")
SPREAD_JOINTS = (0, 3)                                  # f1_spread, f2_spread
FLEX_JOINTS = ((1, 2), (4, 5), (6, 7))                  # (proximal, distal) per finger
NUM_MOTORS = 4


def motor_map(engaged=None) -> np.ndarray:
    """T (8 x 4): joint velocities v = T w of motor velocities w (the Jacobian of
    the joint angles in the motor coordinates). A broken clutch (``engaged`` False
    for that finger) holds its proximal still: its column drives the distal alone.
    ``engaged`` None: every clutch engaged."""
    engaged = (True,) * len(FLEX_JOINTS) if engaged is None else engaged
    T = np.zeros((8, NUM_MOTORS))
    T[list(SPREAD_JOINTS), 0] = 1.0
    for k, (p, d) in enumerate(FLEX_JOINTS):
        T[p, k + 1] = 1.0 if engaged[k] else 0.0
        T[d, k + 1] = COUPLING
    return T


# w = P q: the mean spread, and 3 x each distal angle. The distal is driven at
# 1/3 of the motor coordinate before breakaway and after it (it has 1/3 of the
# proximal's angle when the clutch breaks), so 3 q_distal is the motor's angle
# either way; with the clutch engaged it equals the proximal angle.
_P = np.zeros((NUM_MOTORS, 8))
_P[0, list(SPREAD_JOINTS)] = 0.5
for _k, (_, _d) in enumerate(FLEX_JOINTS):
    _P[_k + 1, _d] = 1.0 / COUPLING


def motor_projection() -> np.ndarray:
    """P (4 x 8): motor angles w = P q (and rates w' = P v) of the joints'; P T = I."""
    return _P.copy()


def motor_positions(q) -> np.ndarray:
    """w (4, rad) = P q (motor_projection)."""
    return _P @ np.asarray(q, float)


def joint_positions(w) -> np.ndarray:
    """q (8, rad) of motor angles w (4), the clutches engaged."""
    return motor_map() @ np.asarray(w, float)


def joint_torques(u, engaged=(True, True, True)) -> np.ndarray:
    """The actuation (8, N m) of motor torques u (4, N m proximal-equivalent)
    with the coupler constraints carrying the coupling: the spread torque split
    over the two spread joints, a flexion torque on the proximal joint while the
    clutch is engaged (the constraint passes the distal its share), on the distal
    x 1 / COUPLING (= 3) once it has broken away. T^T tau = u either way."""
    u = np.asarray(u, float).tolist()     # Python floats: it runs every step
    tau = [0.0] * 8
    for j in SPREAD_JOINTS:
        tau[j] = 0.5 * u[0]
    for k, (p, d) in enumerate(FLEX_JOINTS):
        if engaged[k]:
            tau[p] = u[k + 1]
        else:
            tau[d] = u[k + 1] / COUPLING
    return np.array(tau)


@dataclass(frozen=True)
class Couplers:
    """The hand's coupler constraint ids: F2's spread = F1's, distal = proximal / 3."""
    spread: object
    distal: tuple


def add_couplers(plant, hand) -> None:
    """Adds the BH8-280's coupler constraints to ``plant`` (discrete SAP, not yet
    finalized): F2's spread = F1's, then each distal = proximal / 3. They are its
    only constraints; ``couplers`` finds them by that, in this order."""
    def joint(name):
        return plant.GetJointByName(name, hand)
    assert plant.num_constraints() == 0
    plant.AddCouplerConstraint(joint("f2_spread"), joint("f1_spread"), 1.0, 0.0)
    for f in ("f1", "f2", "f3"):
        plant.AddCouplerConstraint(joint(f"{f}_distal"), joint(f"{f}_proximal"), COUPLING, 0.0)


def couplers(plant) -> Couplers:
    """The ids ``add_couplers`` created, in its order (ids grow as they are made)."""
    ids = sorted(plant.GetConstraintIds(), key=lambda i: int(i.get_value()))
    assert len(ids) == 4, "the BH8-280's plant has its 4 coupler constraints"
    return Couplers(ids[0], tuple(ids[1:]))


def _sync_targets(engaged, idle) -> tuple:
    """(locked (8), active (4): the spread coupler, then each distal's) that
    TransmissionSync sets for the clutches ``engaged`` (3) and motors ``idle`` (4)."""
    locked = np.zeros(8, bool)
    locked[list(SPREAD_JOINTS)] = idle[0]
    active = [not idle[0]]
    for k, (p, d) in enumerate(FLEX_JOINTS):
        locked[p] = idle[k + 1] or not engaged[k]
        locked[d] = idle[k + 1]
        active.append(bool(engaged[k] and not idle[k + 1]))
    return tuple(bool(v) for v in locked), tuple(bool(v) for v in active)


class TransmissionSync:
    """Applies a Bh8Transmission's clutch state to the plant's context after
    every step (the driver's ``after_step``): couplers on or off, joints locked
    or free.

    Why outside the diagram: a joint's lock and a constraint's active status
    are the plant's context state, and a Drake system's events may change only
    its own context; no port carries them. So the simulator's monitor (the one
    place bh_drake.simulation calls it) applies them between steps, from the
    transmission's discrete state, which is in the context: a cloned context
    (simulation.SharedPrefix) carries the clutches, and the next step's sync
    restores the locks they imply.

    - An idle motor (|u| below the transmission's idle torque) locks its joints:
      the worm gear holds them against any external torque. Its couplers are
      switched off while its joints are locked (nothing moves them).
    - A broken clutch locks its proximal joint where it stopped (the worm) and
      switches its distal coupler off; the distal is driven alone.

    It runs after every step of a real-time driver, so it does nothing when the
    clutch state is the one it last applied to the same plant context: only it
    changes the locks and the couplers' status (nothing in bh_drake copies a
    context's parameters in place; a clone is a new context). It holds the last
    root context it saw, so that identity is not a freed one's reused.
    """

    def __init__(self, plant, transmission, hand):
        self._plant, self._tx = plant, transmission
        self._couplers = couplers(plant)
        j = [plant.get_joint(i) for i in plant.GetJointIndices(hand)]
        self._joints = [x for x in j if x.num_velocities() == 1]
        self._coupler_ids = (self._couplers.spread, *self._couplers.distal)
        self._targets = {}
        self._root = self._contexts = self._applied = None

    def __call__(self, root_context) -> None:
        if root_context is not self._root:
            self._root, self._applied = root_context, None
            self._contexts = (self._plant.GetMyContextFromRoot(root_context),
                              self._tx.GetMyContextFromRoot(root_context))
        pc, tc = self._contexts
        engaged, idle = self._tx.engaged_and_idle(tc)
        key = (engaged.tobytes(), idle.tobytes())
        if key == self._applied:
            return
        if key not in self._targets:      # 2^7 keys at most, each worked out once
            self._targets[key] = _sync_targets(np.frombuffer(key[0], bool),
                                               np.frombuffer(key[1], bool))
        self._applied = key
        locked, active = self._targets[key]
        for cid, on in zip(self._coupler_ids, active):
            self._set(pc, cid, on)
        for joint, lock in zip(self._joints, locked):
            if lock and not joint.is_locked(pc):
                joint.Lock(pc)
            elif not lock and joint.is_locked(pc):
                joint.Unlock(pc)

    def _set(self, pc, cid, active: bool) -> None:
        if self._plant.GetConstraintActiveStatus(pc, cid) != active:
            self._plant.SetConstraintActiveStatus(pc, cid, active)
