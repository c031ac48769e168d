"""The paper's hand (models/barrett.sdf): 8 independent joints, one actuator
each, its closed-form kinematics (kinematics.py) and its planner (planner.py)."""
from __future__ import annotations

import dataclasses as dc

import numpy as np

from . import compiled
from . import kinematics as kin
from ...config import Config, ConfigError
from ...grasp_analysis import grasp_matrix, internal_forces
from ...grasp_planning import GEOMETRIES, GraspPlan, penetration_at, pressure_depth
from ...grip import MIN_FRICTION_MARGIN, friction_margin, max_desired_force, object_motion, \
    press_depth
from ..barrett import BarrettFamilyHand
from ...hand_interface.base import EFFORT_SHARE
from .contacts import analyze_grasp, paper_object_contacts
from .fingertip_reference import FingertipReference
from .planner import PEDESTAL_HEIGHTS, MotionOutOfReach, plan_grasp

# N: a light grip, at which a grasp planned in vain at F_d is tried again, to
# tell a force the tips cannot press to from an object they cannot grasp.
LIGHT_GRIP = 1.0


class PaperHand(BarrettFamilyHand):
    """Hasan, Vepa and Shaheed's hand: the paper's lengths, masses and offsets."""

    name = "paper"
    model_file = "barrett.sdf"
    geometry = kin.PAPER

    # The paper's closed forms (kinematics.py): its plant's, checked in
    # tests/test_kinematics.py, without a plant evaluation a call.
    def tip_centers(self, q) -> np.ndarray:
        return np.array([kin.fingertip_position(q, f, kin.L_TIP_CENTER) for f in kin.FINGERS])

    def tip_jacobians(self, q) -> np.ndarray:
        return np.asarray(kin.tip_kinematics(q, offset=kin.L_TIP_CENTER)[1])

    def warm_up(self) -> None:
        compiled.warm_up()

    def check_motion(self, cfg: Config, setup) -> None:
        """Nothing more: its planner keeps only grasps that reach the moved
        object (grasp_planning; plan_grasp names manipulation.lift or .roll)."""

    def object_contacts(self, q, p_WC, n_W, m_W, n_plan):
        return paper_object_contacts(q, p_WC, n_W, m_W, n_plan)

    def plan_grasp(self, cfg: Config, size) -> tuple[GraspPlan, float]:
        """With ``grasp.geometry`` auto, the shape's geometry with the largest
        friction margin."""
        o = cfg.object
        geometries = GEOMETRIES[o.shape] if cfg.grasp.geometry == "auto" \
            else (cfg.grasp.geometry,)
        found, errors, slippery = [], [], []
        for geometry in geometries:
            plan, height = _first_height(cfg, size, geometry)
            if plan is None:
                errors.append(height)
            elif friction_margin(cfg, plan) > MIN_FRICTION_MARGIN:
                found.append((friction_margin(cfg, plan), plan, height))
            else:
                slippery.append(f"> {plan.friction_needed:.2f} for a {geometry} grasp of "
                                f"this {o.shape} (its balance leans on friction)")
        if found:
            _, plan, height = max(found, key=lambda x: x[0])
            return plan, height
        if slippery:
            raise ConfigError("object.friction", o.friction, "; ".join(slippery))
        moved = motion_error(cfg, errors)
        if moved is not None:
            raise moved
        if cfg.grasp.desired_force > LIGHT_GRIP:
            self._check_force_blamed(cfg, size)
        raise ConfigError("object.size", list(size),
                          f"a graspable object: {'; '.join(map(str, errors))}")

    def _check_force_blamed(self, cfg: Config, size) -> None:
        """ConfigError naming grasp.desired_force if the object's grasp is
        planned at a light grip: the plan at F_d failed on what F_d sets (the
        tips' press depth at 2 F_d, the contact patch at F_d), not on the object.
        The grip's effort check comes first: its message names the largest F_d."""
        f_d, best = cfg.grasp.desired_force, {}
        geometries = GEOMETRIES[cfg.object.shape] if cfg.grasp.geometry == "auto" \
            else (cfg.grasp.geometry,)
        for geometry in geometries:
            light = dc.replace(cfg, grasp=dc.replace(cfg.grasp, desired_force=LIGHT_GRIP,
                                                     geometry=geometry))
            try:
                plan, _ = self.plan_grasp(light, size)
            except ConfigError:
                continue
            best[geometry] = max_desired_force(self, cfg, plan)
        if not best:
            return                        # not graspable at any force: the object's
        geometry = max(best, key=best.get)
        if f_d > best[geometry]:
            raise ConfigError("grasp.desired_force", f_d, f"at most about {best[geometry]:.1f} "
                              f"N (the {geometry} grasp of this {cfg.object.shape}, planned at "
                              f"{LIGHT_GRIP} N: its joint torques within {EFFORT_SHARE:.0%} of "
                              f"the actuators' {self.geometry.effort_limit} N m)")
        depth = press_depth(cfg, size, 2 * f_d, kin.TIP_RADIUS)
        raise ConfigError("grasp.desired_force", f_d,
                          f"a force this object's grasp is planned at: it is at {LIGHT_GRIP} N, "
                          f"not at {f_d:.4g} N, where the tips must be able to press "
                          f"{1e3 * depth:.1f} mm into it (press depth at 2 F_d, object."
                          f"hydroelastic_modulus={cfg.object.hydroelastic_modulus:.3g} Pa) and "
                          "no such grasp is in reach; a smaller force or a stiffer object")

    def check_grip(self, cfg: Config, plan: GraspPlan, targets) -> None:
        """The grip's joint torques J^T f at the touch pose within EFFORT_SHARE of
        the effort limits (ConfigError naming the largest F_d that is)."""
        worst = _grip_torque(plan, targets)
        limit = self.geometry.effort_limit
        allowed = EFFORT_SHARE * limit
        if worst > allowed:
            f_max = cfg.grasp.desired_force * allowed / worst
            raise ConfigError("grasp.desired_force", cfg.grasp.desired_force,
                              f"at most {f_max:.1f} N for this grasp (its joint torques "
                              f"reach {worst:.2f} N m; the actuators give {limit} N m, "
                              f"{EFFORT_SHARE:.0%} of it for the grip)")

    def grip_effort(self, cfg: Config, plan: GraspPlan, forces) -> np.ndarray:
        """|J^T f| against EFFORT_SHARE of the effort limit (check_grip's bound)."""
        J = kin.hand_jacobian(plan.q_touch, offset=kin.L_TIP_CENTER)
        torques = np.atleast_2d(np.asarray(forces, float)) @ J
        return np.max(np.abs(torques), axis=1) / (EFFORT_SHARE * self.geometry.effort_limit)

    def manipulable(self, plan: GraspPlan) -> np.ndarray:
        """Of the 8 joints (analyze_grasp)."""
        return analyze_grasp(plan.q_touch, plan.p_WC, plan.p_WO).manipulable

    def AddFingertipReference(self, builder, cfg: Config, setup, station):
        g, plan = cfg.grasp, setup.plan
        return builder.AddNamedSystem("fingertip_reference", FingertipReference(
            plan.p_WT_touch, plan.n_W, (-2 * g.pregrasp_gap, setup.press_depth)))


def _grip_torque(plan: GraspPlan, targets) -> float:
    """The largest |J^T f| (N m) of the grip at normal-force ``targets`` at the touch pose."""
    G = grasp_matrix(plan.p_WC, plan.p_WO)
    f = internal_forces(G, plan.n_W, targets)
    J = kin.hand_jacobian(plan.q_touch, offset=kin.L_TIP_CENTER)
    return float(np.max(np.abs(J.T @ f)))


def _first_height(cfg: Config, size, geometry: str):
    """(plan, pedestal height) of the first pedestal height that works, or (None, why)."""
    o, g = cfg.object, cfg.grasp
    heights = PEDESTAL_HEIGHTS if o.pedestal_height == 0 else (o.pedestal_height,)
    depth = press_depth(cfg, size, 2 * g.desired_force, kin.TIP_RADIUS)
    edge = np.sqrt(2 * kin.TIP_RADIUS * penetration_at(
        o.hydroelastic_modulus, pressure_depth(o.shape, size), g.desired_force, kin.TIP_RADIUS))
    error = "no pedestal height"
    for height in heights:
        try:
            return plan_grasp(o.shape, size, height, g.pregrasp_gap, depth,
                              (object_motion(cfg),), geometry, edge), height
        except MotionOutOfReach as e:
            error = e if not isinstance(error, MotionOutOfReach) else MotionOutOfReach(
                str(e), max(e.lift_scale, error.lift_scale), max(e.roll_scale, error.roll_scale))
        except ValueError as e:
            if not isinstance(error, MotionOutOfReach):
                error = str(e)
    return None, error


def motion_error(cfg: Config, errors) -> ConfigError | None:
    """The ConfigError naming manipulation.lift (or .roll) when the object is
    graspable still and only its manipulate motion leaves the hand's reach
    (the plan keeps the moved object in reach), or None: each part whose
    smaller value alone plans, the one that needs the smaller change first."""
    moved = [e for e in errors if isinstance(e, MotionOutOfReach)]
    if not moved or len(moved) < len(errors):
        return None
    m = cfg.manipulation
    lift = max(e.lift_scale for e in moved) * m.lift
    roll = max(e.roll_scale for e in moved) * m.roll
    bounds = {"manipulation.lift": (m.lift, lift, "m"), "manipulation.roll": (m.roll, roll, "rad")}
    # The key named first: the part that needs the smaller change (its share nearer 1).
    fixes = sorted((k for k, (asked, most, _) in bounds.items() if asked and most),
                   key=lambda k: -bounds[k][1] / bounds[k][0])
    key = fixes[0] if fixes else ("manipulation.lift" if m.lift else "manipulation.roll")
    said = [f"{k} at most about {bounds[k][1]:.3g} {bounds[k][2]} with the other as asked"
            for k in fixes]
    return ConfigError(key, bounds[key][0], f"{' or '.join(said) or 'a smaller lift and roll'}"
                       f" for this {cfg.object.shape}: its grasps reach it still, none keeps it "
                       f"in reach lifted {m.lift} m and rolled {m.roll} rad")
