"""Barrett's BH8-280 as a ``Hand``: 4 motors through a transmission (1/3
coupled distals, breakaway clutches, worm gears), its kinematics evaluated on
a plant of its SDF, the coupled-finger planner and the clutch checks."""
from __future__ import annotations

import numpy as np

from ...checks import positive
from ...config import Config, ConfigError
from ..barrett import BarrettFamilyHand
from ...hand_interface.base import ActuatorMap, Driver, HandExperiment, check_targets
from . import claims_doc, grasp
from . import transmission as bh8
from .breakaway import check_breakaway, print_breakaway_table, run_breakaway
from .clutch_transmission import Bh8Transmission
from .coupled_fingertip_reference import CoupledFingertipReference
from .driver_config import ClutchDriver
from .geometry import BH8_280
from .lcm_wiring import Bh8Lcm

OBJECT_SPACE_WHY = ("its 4 motors leave the planned grasps a 1-D manipulable subspace "
                    "and no object-space controller is built for them")


class Bh8Hand(BarrettFamilyHand):
    """The BH8-280 (models/bh8_280.sdf): Barrett's masses and lengths."""

    name = "bh8_280"
    model_file = "bh8_280.sdf"
    geometry = BH8_280
    experiments = ("joints", "grasp", "breakaway")
    object_space = False
    measured_outputs = ("clutch_engaged", "breakaway_angles")
    driver_config_type = ClutchDriver

    def add_constraints(self, plant, hand) -> None:
        bh8.add_couplers(plant, hand)

    @staticmethod
    def driver_config(cfg: Config) -> ClutchDriver:
        """cfg.hand.driver, or a ClutchDriver's defaults if it is another type."""
        d = cfg.hand.driver
        return d if isinstance(d, ClutchDriver) else ClutchDriver()

    def check_config(self, cfg: Config) -> None:
        d = self.driver_config(cfg)
        for name in ("breakaway_torque", "stall_speed", "stall_time", "idle_torque"):
            positive(f"hand.driver.{name}", getattr(d, name))
        check_breakaway(cfg)
        if cfg.plant.discrete_contact_approximation != "sap":
            # Its couplings are SAP coupler constraints and its worm gears joint locks.
            raise ConfigError("plant.discrete_contact_approximation",
                              cfg.plant.discrete_contact_approximation,
                              f"sap with hand.model={cfg.hand.model} (its transmission is "
                              "SAP constraints)")

    # --- actuation ---
    def actuator_map(self) -> ActuatorMap:
        """T selected by the transmission's clutch state (1 engaged)."""
        return ActuatorMap(_motor_map_of_clutches, bh8.motor_projection(), "clutch_engaged",
                           len(bh8.FLEX_JOINTS))

    def AddDriver(self, builder, cfg: Config, plant, hand, joint_torque) -> Driver:
        """Bh8Transmission between the 4 motor torques and the joints, and the
        TransmissionSync that applies its clutch state to the plant."""
        d = self.driver_config(cfg)
        tx = builder.AddNamedSystem("bh8_transmission", Bh8Transmission(
            d.breakaway_torque, d.stall_speed, d.stall_time, d.idle_torque,
            cfg.plant.time_step))
        builder.Connect(plant.get_state_output_port(hand), tx.get_input_port_hand_state())
        builder.Connect(tx.get_output_port_generalized_force(), joint_torque)
        outputs = {"motor_idle": tx.get_output_port_motor_idle(),
                   "breakaway_angles": tx.GetOutputPort("breakaway_angles")}
        outputs["clutch_engaged"] = tx.get_output_port_clutch_engaged()
        return Driver(tx.get_input_port_motor_torque(), outputs,
                      bh8.TransmissionSync(plant, tx, hand))

    def joint_targets(self, cfg: Config):
        """The spread and each flexion motor at the proximal target q2 (the distal
        then sits at q2 / 3; the paper's own q3 is out of the coupled finger's
        reach)."""
        sp, q2, _ = cfg.joints.target
        w = np.array([sp, q2, q2, q2])
        return w, bh8.joint_positions(w)

    def check_joint_targets(self, cfg: Config) -> None:
        """The spread and the flexion motor's proximal q2 against their limits;
        q3 is not used (joint_targets), and the distal's q2 / 3 is within its
        limit wherever q2 is within the proximal's."""
        g = self.geometry
        check_targets(self.name, cfg.joints.target,
                      (("spread", g.lim_spread), ("proximal", g.lim_prox), None))

    # --- grasping ---
    def plan_grasp(self, cfg: Config, size):
        return grasp.plan_coupled_grasp(self, cfg, size)

    def check_grip(self, cfg: Config, plan, targets) -> None:
        """The motors' effort limit, then the clutches' breakaway torque."""
        grasp.check_effort(self, cfg, plan, targets)
        grasp.check_clutch(self, cfg, plan)

    def grip_effort(self, cfg: Config, plan, forces) -> np.ndarray:
        return grasp.grip_effort(self, cfg, plan, forces)

    def manipulable(self, plan) -> np.ndarray:
        return grasp.manipulable(self, plan)[0]

    def check_runs(self, cfg: Config, experiment: str) -> None:
        # manipulate is refused after the plan instead, by the grasp's manipulable
        # subspace: that names the motion its motors cannot make, not only the hand
        if experiment != "manipulate":
            super().check_runs(cfg, experiment)

    def check_experiment(self, cfg: Config, experiment: str, setup) -> None:
        if experiment == "manipulate":
            grasp.check_motion(cfg, setup)       # names what its motors cannot move
        if experiment == "grasp" and cfg.grasp.hold_controller != "none":
            raise ConfigError("grasp.hold_controller", cfg.grasp.hold_controller,
                              f"none on hand.model={cfg.hand.model}: {OBJECT_SPACE_WHY}")
        super().check_experiment(cfg, experiment, setup)

    def AddFingertipReference(self, builder, cfg: Config, setup, station):
        g, plan = cfg.grasp, setup.plan
        tip = builder.AddNamedSystem("fingertip_reference", CoupledFingertipReference(
            self, plan.q_touch, plan.p_WT_touch, plan.n_W,
            (-2 * g.pregrasp_gap, setup.press_depth)))
        builder.Connect(station.port("clutch_engaged"), tip.GetInputPort("clutch_engaged"))
        builder.Connect(station.port("breakaway_angles"), tip.GetInputPort("breakaway_angles"))
        return tip

    def own_experiments(self) -> dict:
        return {"breakaway": HandExperiment(
            "the BH8-280 model closing on a cylinder: breakaway clutches and their reset",
            run_breakaway, print_breakaway_table)}

    def claims_block(self, doc: dict) -> str:
        return claims_doc.claims_block(doc)

    def lcm(self) -> Bh8Lcm:
        return Bh8Lcm()

    def contact_torque_model(self) -> dict:
        return {"tip_jacobians": self.tip_jacobians, "coordinates": self.actuator_map()}


def _motor_map_of_clutches(engaged=None):
    """bh8.motor_map of the clutch_engaged output's value (None: all engaged)."""
    return bh8.motor_map(None if engaged is None else np.asarray(engaged) > 0.5)
