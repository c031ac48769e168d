"""A hand's grasp planner and grip, the interface's third job
(bh_drake.hand_interface.base): the plan of an object, the grip's checks against the
actuators, the manipulable twists, the manipulate motion's check, and the grip
chain's fingertip reference and contact feed-forward (their defaults from the
hand's plant, one actuator per joint). Forces in N, torques in N m, W."""
from __future__ import annotations

import numpy as np

from ..config import Config, ConfigError
from ..grasp_analysis import coupled_manipulable_subspace, grasp_matrix, internal_forces
from ..grasp_planning import DEFAULT_SIZES, GraspPlan
from ..grip import describe_twists, motion_outside, reach_error
from ..systems.plant_fingertip_reference import PlantFingertipReference

# Of the effort limit, the share the grip's feed-forward may take; the rest is
# the controllers' while the force rises.
EFFORT_SHARE = 0.8


class HandGrasping:
    """A hand's grasping: ``object_space`` whether the object-space
    controllers (manipulate, grasp.hold_controller) drive it; ``plan_grasp``
    is required by the experiments that grasp (bh_drake.hand_interface.base.REQUIRED_BY)."""

    object_space = True

    def object_sizes(self) -> dict:
        """{shape: dimensions (m)} of the object an empty ``object.size``
        means (box [x, y, z], sphere [radius], cylinder [radius, length]): by
        default the Barrett hands' (grasp_planning.DEFAULT_SIZES)."""
        return DEFAULT_SIZES

    def check_span(self, shape: str, size) -> None:
        """ConfigError at once if the object cannot be grasped for its size
        (none here: the planner refuses what it cannot plan)."""

    def plan_grasp(self, cfg: Config, size) -> tuple[GraspPlan, float]:
        """(plan, pedestal height) of cfg's object of dimensions ``size``;
        ConfigError naming the key that makes it ungraspable."""
        raise NotImplementedError

    def check_grip(self, cfg: Config, plan: GraspPlan, targets) -> None:
        """ConfigError if the grip at ``targets`` (n_fingers, N) exceeds what
        the hand's actuators (and driver) carry. By default: grip_effort of the
        planned internal forces at the targets, naming the largest F_d within."""
        G = grasp_matrix(plan.p_WC, plan.p_WO)
        effort = float(self.grip_effort(cfg, plan, internal_forces(G, plan.n_W, targets))[0])
        if effort > 1.0:
            raise ConfigError("grasp.desired_force", cfg.grasp.desired_force,
                              f"at most {cfg.grasp.desired_force / effort:.3g} N for this "
                              f"grasp (its joint torques at the touch pose reach "
                              f"{effort:.2f} x {EFFORT_SHARE:.0%} of the effort limits)")

    def grip_effort(self, cfg: Config, plan: GraspPlan, forces) -> np.ndarray:
        """(k,) per row of contact forces ``forces`` (k x 3 n_fingers, N, W) at
        the touch pose: the largest of the actuators' torques as a share of
        what the grip may take of them (check_grip refuses above 1). By
        default J^T f on the tip Jacobians at q_touch, one actuator per joint."""
        self._direct("grip_effort")
        J = self.tip_jacobians(plan.q_touch).reshape(-1, self.num_joints())
        torques = np.atleast_2d(np.asarray(forces, float)) @ J
        return np.max(np.abs(torques) / (EFFORT_SHARE * self.effort_limits()), axis=1)

    def manipulable(self, plan: GraspPlan) -> np.ndarray:
        """(6, k) orthonormal basis of the object twists the grasp can produce.
        By default those its joints can make on the tip Jacobians at q_touch
        without breaking contact (grasp_analysis.coupled_manipulable_subspace)."""
        self._direct("manipulable")
        J = self.tip_jacobians(plan.q_touch).reshape(-1, self.num_joints())
        return coupled_manipulable_subspace(grasp_matrix(plan.p_WC, plan.p_WO), J)[0]

    def _direct(self, member: str) -> None:
        """NotImplementedError unless the actuators are the joints: a default
        below needs no actuator map."""
        if self.actuator_map() is not None:
            raise NotImplementedError(f"{member}() on a hand with an actuator map")

    def check_motion(self, cfg: Config, setup) -> None:
        """ConfigError naming manipulation.lift or .roll if the manipulate
        motion leaves the grasp's manipulable twists, or carries its tips out of
        the hand's joints (grip.reach_error: the largest part it reaches)."""
        missing = motion_outside(cfg, setup.manipulable)
        if missing:
            key, value, name = missing[0]
            raise ConfigError(key, value, f"0 for this {setup.plan.geometry} grasp: its "
                              f"manipulable twists {describe_twists(setup.manipulable)} "
                              f"(m/s, rad/s at the object's centre) leave out the {name}")
        error = reach_error(self, cfg, setup.plan)
        if error is not None:
            raise error

    def AddFingertipReference(self, builder, cfg: Config, setup, station):
        """The system that turns X_r (n_fingers, m along each push) into the
        joint controller's references in actuator space; returns it (its
        inputs regulated_position, regulated_rate, regulated_acceleration; its
        outputs desired_state [w; w'] and desired_acceleration w'', and, as
        output 0, their concatenation, which the diagram splits in C++). By
        default the tip IK on the hand's plant (PlantFingertipReference), one
        actuator per joint."""
        self._direct("AddFingertipReference")
        g, plan = cfg.grasp, setup.plan
        return builder.AddNamedSystem("fingertip_reference", PlantFingertipReference(
            self.tip_centers, self.tip_jacobians, plan.q_touch, plan.p_WT_touch, plan.n_W,
            (-2 * g.pregrasp_gap, setup.press_depth), self.joint_limits()))

    def contact_torque_model(self) -> dict:
        """Keyword arguments of ExpectedContactTorque for this hand: by default
        its tip Jacobians on its plant (tip_jacobians), joint torques."""
        return {"tip_jacobians": self.tip_jacobians}
