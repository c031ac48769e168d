"""Everything the grasp diagram needs that is computed from the config before wiring.

``make_grasp_setup(cfg)`` plans the grasp (geometry, object placement, contacts,
poses), resolves the values a config leaves open (the object's default size,
the automatic pedestal height, the ``auto`` geometry), and computes the
controllers' grip model: each finger's normal-force target, the true and
estimated contact stiffness at it, the force coefficient of the controller's
contact model, the internal-force basis, IMC's set-point and the phase times.
It reads ``cfg`` and never writes into it; the diagram builders take the value.

It also refuses, fast and with one line, what no simulation could do: an
object the hand cannot span, targets beyond the actuators' effort limits (on
the BH8-280: beyond what its breakaway clutches carry), and contact so stiff
for the object's mass that its time constant is below the plant's step.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import kinematics as kin
from .config import Config, ConfigError, to_dict
from .grasp_analysis import analyze_grasp, internal_forces
from .grasp_planning import (GEOMETRIES, PEDESTAL_HEIGHTS, GraspPlan,
                             contact_force_coefficient, effective_normal_stiffness,
                             object_size, penetration_at, plan_grasp, pressure_depth)

# The largest distance (m) across the object between opposing contacts: the
# proximal joints of opposing fingers are 2 (FINGER_Y + L_KNUCKLE) apart and the
# tips, curled inward, push from inside that span.
MAX_SPAN = 2 * (kin.FINGER_Y + kin.L_KNUCKLE) - 2 * kin.TIP_RADIUS
EFFORT_SHARE = 0.8     # of the effort limit, left for the grip; the rest for control


@dataclass(frozen=True)
class GraspSetup:
    object_size: tuple            # m, as configured or the shape's default
    pedestal_height: float        # m above the palm top, as configured or the automatic one
    plan: GraspPlan
    force_targets: np.ndarray     # (3,) N, each finger's normal-force target
    friction_margin: float        # N, min over fingers of mu F_i - |f_t,i| of the planned grip
    press_depth: float            # m, how deep the tips may go (the fingertip reference's clamp)
    stiffness_true: np.ndarray    # (3,) N/m, effective normal stiffness at each target
    stiffness_estimate: np.ndarray  # (3,) N/m, the controller's (true x grasp.stiffness_scale)
    force_coefficient_estimate: float   # N/m^2, c of the controller's F = c delta^2
    force_basis: np.ndarray       # (9, 3) internal forces per unit normal force, G B = 0
    imc_setpoint: np.ndarray      # (3,) m, the model's penetration at each target
    grip_projection: np.ndarray   # (3, 3) what of a normal-force error the grip law sees
    carried_load: np.ndarray      # (9,) N, contact forces carrying the estimated weight
    manipulable: np.ndarray       # (6, k) orthonormal basis of the object twists it can make
    t_grasp: float                # s, start of force control
    t_withdraw: float             # s, the pedestal starts down (grasp experiment)
    t_manip: float                # s, start of the manipulate phase
    t_end_grasp: float            # s, end of the grasp experiment
    t_end_manipulate: float       # s, end of the manipulate experiment
    t_withdraw_manipulate: float  # s, the pedestal starts down (manipulate experiment)
    takeover_lead: float          # s, the object controller takes over this early

    def t_end(self, manipulation: bool) -> float:
        return self.t_end_manipulate if manipulation else self.t_end_grasp

    def withdraw_start(self, manipulation: bool) -> float:
        return self.t_withdraw_manipulate if manipulation else self.t_withdraw

    def takeover(self, manipulation: bool) -> float:
        """When the object controller takes the object over (phase 2), if there is one."""
        return self.withdraw_start(manipulation) - self.takeover_lead


def press_depth(cfg: Config, size, force: float) -> float:
    """How deep (m) the tips must be able to go: 1.5 x the penetration at
    ``force`` (true modulus) + 2 mm. The fingertip reference is clamped to it."""
    o = cfg.object
    return 1.5 * penetration_at(o.hydroelastic_modulus, pressure_depth(o.shape, size),
                                force) + 0.002


def object_motion(cfg: Config):
    """The manipulate phase's final displacement: (dp (3) m, dr (3) rad), W frame."""
    m = cfg.manipulation
    axis = np.asarray(m.roll_axis, float)
    return np.array([0.0, 0.0, m.lift]), m.roll * axis / np.linalg.norm(axis)


def check_span(shape: str, size) -> None:
    """ConfigError at once if the object is wider, across every grasp of its
    shape, than opposing fingertips can close on (MAX_SPAN)."""
    across = min(size[:2]) if shape == "box" else 2 * size[0]
    if across > MAX_SPAN:
        raise ConfigError("object.size", list(size),
                          f"an object at most {MAX_SPAN:.2f} m across between opposing "
                          f"fingers (this {shape} is {across:.3f} m)")


# N: a grip on the cone's edge (margin 0 up to rounding, e.g. the pinch at mu =
# 0.5, whose margin came out 4e-15) is not a grip that holds.
MIN_FRICTION_MARGIN = 1e-6


def _friction_margin(cfg: Config, plan: GraspPlan) -> float:
    """mu F_i - |f_t,i| (N, min over fingers) of the planned grip at its targets."""
    targets = cfg.grasp.desired_force * plan.force_ratio
    G = kin.grasp_matrix(plan.p_WC, plan.p_WO)
    f = internal_forces(G, plan.n_W, targets).reshape(3, 3)
    tangential = f - np.sum(f * plan.n_W, axis=1)[:, None] * plan.n_W
    return float(np.min(cfg.object.friction * targets - np.linalg.norm(tangential, axis=1)))


def _first_height(cfg: Config, size, geometry: str):
    """(plan, pedestal height) of the first pedestal height that works, or (None, why)."""
    o, g = cfg.object, cfg.grasp
    heights = PEDESTAL_HEIGHTS if o.pedestal_height == 0 else (o.pedestal_height,)
    depth = press_depth(cfg, size, 2 * g.desired_force)
    edge = np.sqrt(2 * kin.TIP_RADIUS * penetration_at(
        o.hydroelastic_modulus, pressure_depth(o.shape, size), g.desired_force))
    error = "no pedestal height"
    for height in heights:
        try:
            return plan_grasp(o.shape, size, height, g.pregrasp_gap, depth,
                              (object_motion(cfg),), geometry, edge), height
        except ValueError as e:
            error = str(e)
    return None, error


def plan_for(cfg: Config) -> tuple[GraspPlan, float]:
    """(plan, pedestal height) for cfg's object and grasp geometry; with
    ``grasp.geometry`` auto, the shape's geometry with the largest friction
    margin (the BH8-280: bh8_grasp.plan_bh8_grasp). ConfigError if it cannot be
    grasped."""
    o = cfg.object
    size = object_size(o.shape, o.size)
    check_span(o.shape, size)
    if cfg.hand.model == "bh8_280":
        from .bh8_grasp import plan_bh8_grasp
        return plan_bh8_grasp(cfg)
    geometries = GEOMETRIES[o.shape] if cfg.grasp.geometry == "auto" else (cfg.grasp.geometry,)
    found, errors, slippery = [], [], []
    for geometry in geometries:
        plan, height = _first_height(cfg, size, geometry)
        if plan is None:
            errors.append(height)
        elif _friction_margin(cfg, plan) > MIN_FRICTION_MARGIN:
            found.append((_friction_margin(cfg, plan), plan, height))
        else:
            slippery.append(f"> {plan.friction_needed:.2f} for a {geometry} grasp of this "
                            f"{o.shape} (its balance leans on friction)")
    if found:
        _, plan, height = max(found, key=lambda x: x[0])
        return plan, height
    if slippery:
        raise ConfigError("object.friction", o.friction, "; ".join(slippery))
    raise ConfigError("object.size", list(size), f"a graspable object: {'; '.join(errors)}")


def _check_effort(cfg: Config, plan: GraspPlan, targets) -> None:
    """The grip's joint torques J^T f at the touch pose within EFFORT_SHARE of
    the effort limits (ConfigError naming the largest F_d that is); the
    BH8-280's motor torques (bh8_grasp.check_effort)."""
    if cfg.hand.model == "bh8_280":
        from .bh8_grasp import check_effort
        return check_effort(cfg, plan, targets)
    G = kin.grasp_matrix(plan.p_WC, plan.p_WO)
    f = internal_forces(G, plan.n_W, targets)
    J = kin.hand_jacobian(plan.q_touch, offset=kin.L_TIP_CENTER)
    worst = float(np.max(np.abs(J.T @ f)))
    allowed = EFFORT_SHARE * kin.EFFORT_LIMIT
    if worst > allowed:
        f_max = cfg.grasp.desired_force * allowed / worst
        raise ConfigError("grasp.desired_force", cfg.grasp.desired_force,
                          f"at most {f_max:.1f} N for this grasp (its joint torques reach "
                          f"{worst:.2f} N m; the actuators give {kin.EFFORT_LIMIT} N m, "
                          f"{EFFORT_SHARE:.0%} of it for the grip)")


def _check_time_constant(cfg: Config, stiffness) -> None:
    """sqrt(m / k) of the object on its stiffest contact must exceed the step
    (the one-step-old force loop and the plant's step cannot follow faster
    contact). Names the mass if it is below 10 g, else the modulus."""
    o, dt = cfg.object, cfg.plant.time_step
    k = float(np.max(stiffness))
    tau = float(np.sqrt(o.mass / k))
    if tau >= dt:
        return
    why = f"a contact time constant sqrt(m/k) >= plant.time_step = {dt} s (here " \
          f"{tau * 1e3:.2f} ms with k = {k:.3g} N/m"
    if o.mass < 0.01:
        raise ConfigError("object.mass", o.mass, f"{why}; a mass >= {dt ** 2 * k:.3g} kg)")
    e_max = o.hydroelastic_modulus * (o.mass / (dt ** 2 * k)) ** 2     # k ~ sqrt(E)
    raise ConfigError("object.hydroelastic_modulus", o.hydroelastic_modulus,
                      f"{why}; a modulus <= {e_max:.3g} Pa for {o.mass} kg)")


_CACHE: dict = {}


def make_grasp_setup(cfg: Config) -> GraspSetup:
    """The typed value the grasp diagram is built from (see the module docstring);
    computed once per config contents (equal configs share it)."""
    key = repr(to_dict(cfg))
    if key not in _CACHE:
        if len(_CACHE) >= 32:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = _compute_setup(cfg)
    return _CACHE[key]


def _compute_setup(cfg: Config) -> GraspSetup:
    o, g = cfg.object, cfg.grasp
    size = object_size(o.shape, o.size)
    plan, height = plan_for(cfg)
    targets = g.desired_force * plan.force_ratio
    _check_effort(cfg, plan, targets)
    if cfg.hand.model == "bh8_280":
        from .bh8_grasp import check_clutch
        check_clutch(cfg, plan)
    k_true = effective_normal_stiffness(o.hydroelastic_modulus, plan.pressure_depth, targets)
    _check_time_constant(cfg, k_true)
    # The controller's contact model F = c delta^2, c scaled so that its stiffness
    # at F_d is stiffness_scale x the true one (k ~ sqrt(c F)).
    c_est = contact_force_coefficient(o.hydroelastic_modulus, plan.pressure_depth) \
        * g.stiffness_scale ** 2
    G = kin.grasp_matrix(plan.p_WC, plan.p_WO)
    basis = np.column_stack([internal_forces(G, plan.n_W, e) for e in np.eye(3)])
    return GraspSetup(
        object_size=size, pedestal_height=height, plan=plan, force_targets=targets,
        friction_margin=_friction_margin(cfg, plan),
        press_depth=press_depth(cfg, size, float(targets.max())), stiffness_true=k_true,
        stiffness_estimate=k_true * g.stiffness_scale, force_coefficient_estimate=c_est,
        force_basis=basis, imc_setpoint=np.sqrt(targets / c_est),
        grip_projection=grip_projection(plan, g.rigid_mode_gain),
        carried_load=_carried_load(cfg, G),
        manipulable=_manipulable(cfg, plan),
        **_timeline(cfg))


def _manipulable(cfg: Config, plan: GraspPlan) -> np.ndarray:
    """(6, k) orthonormal basis of the object twists the grasp can produce: of
    the 8 joints (analyze_grasp), or of the BH8-280's 4 motors."""
    if cfg.hand.model == "bh8_280":
        from .bh8_grasp import manipulable
        return manipulable(plan)[0]
    return analyze_grasp(plan.q_touch, plan.p_WC, plan.p_WO).manipulable


def grip_projection(plan: GraspPlan, rigid_gain: float) -> np.ndarray:
    """D = P + rigid_gain (I - P), P (3 x 3) the projector onto the normal-force
    pattern that exerts no wrench (G N m = 0, the squeeze m = force_ratio).
    Errors in the rest of the space move the object rather than the grip; the
    grip law sees them at ``rigid_gain`` (grasp.rigid_mode_gain), so they are
    corrected slowly enough for the support's friction to hold the object.
    D = I when the normals alone cannot balance (the pinch leans on friction)."""
    if plan.friction_needed > 1e-9:
        return np.eye(3)
    m = plan.force_ratio / np.linalg.norm(plan.force_ratio)
    P = np.outer(m, m)
    return P + rigid_gain * (np.eye(3) - P)


def _carried_load(cfg: Config, G) -> np.ndarray:
    """Contact forces (9, N, W) that hold the object, as the controller
    estimates its mass (manipulation.object_mass_scale), against gravity:
    G f = [m g z; 0], minimum norm."""
    m_est = cfg.manipulation.object_mass_scale * cfg.object.mass
    wrench = np.array([0.0, 0.0, m_est * 9.81, 0.0, 0.0, 0.0])
    return np.linalg.lstsq(G, wrench, rcond=None)[0]


def _timeline(cfg: Config) -> dict:
    g, m = cfg.grasp, cfg.manipulation
    t_grasp = g.approach_time + g.settle_time
    t_withdraw_m = t_grasp + m.grasp_time
    t_manip = t_withdraw_m + g.withdraw_time + m.settle_time
    return {"t_grasp": t_grasp, "t_withdraw": t_grasp + g.hold_time,
            "t_end_grasp": t_grasp + g.hold_time + g.withdraw_time + g.unsupported_time,
            "t_withdraw_manipulate": t_withdraw_m, "t_manip": t_manip,
            "takeover_lead": g.takeover_time,
            "t_end_manipulate": t_manip + m.move_time + m.hold_time}
