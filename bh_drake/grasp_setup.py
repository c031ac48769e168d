"""Everything the grasp diagram needs that is computed from the config before wiring.

``make_grasp_setup(cfg)`` plans the grasp (geometry, object placement, contacts,
poses), resolves the values a config leaves open (the object's default size,
the automatic pedestal height, the ``auto`` geometry), and computes the
controllers' grip model: each finger's normal-force target, the true and
estimated contact stiffness at it, the force coefficient of the controller's
contact model, the internal-force basis, IMC's set-point and the phase times.
It reads ``cfg`` and never writes into it; the diagram builders take the value.

It also refuses, fast and with one line, what no simulation could do: an
object the hand cannot span, targets beyond what the hand's actuators (and
clutches) carry (``Hand.check_grip``), an object whose weight no grip within
them and the friction carries (``check_carry``), and contact so stiff
for the object's mass that its time constant is below the plant's step.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .config import Config, ConfigError, ObjectConfig
from .grasp_analysis import grasp_matrix, internal_forces
from .grasp_planning import GraspPlan, contact_force_coefficient, \
    effective_normal_stiffness, object_size
from .grip import MIN_FRICTION_MARGIN, carried_forces, carry_margins, friction_margin, \
    load_forces, max_desired_force, object_motion, press_depth
from .scenario import Scenario

# F_d values (0, the hand's largest] at which a grip that cannot carry the
# object is tried; a friction coefficient above which none is looked for.
CARRY_GRID = 400
MAX_FRICTION = 10.0

__all__ = ["GraspSetup", "make_grasp_setup", "plan_for", "grip_projection", "object_motion",
           "press_depth"]

@dataclass(frozen=True)
class GraspSetup:
    object_size: tuple            # m, as configured or the shape's default
    pedestal_height: float        # m above the palm top, as configured or the automatic one
    plan: GraspPlan
    force_targets: np.ndarray     # (n,) N, each finger's normal-force target
    friction_margin: float        # N, min over fingers of mu F_i - |f_t,i| of the planned grip
    press_depth: float            # m, how deep the tips may go (the fingertip reference's clamp)
    stiffness_true: np.ndarray    # (n,) N/m, effective normal stiffness at each target
    stiffness_estimate: np.ndarray  # (n,) N/m, the controller's (true x grasp.stiffness_scale)
    force_coefficient_estimate: np.ndarray  # (n,) N/m^2, c of the controller's F = c delta^2
    force_basis: np.ndarray       # (3n, n) internal forces per unit normal force, G B = 0
    imc_setpoint: np.ndarray      # (n,) m, the model's penetration at each target
    grip_projection: np.ndarray   # (n, n) what of a normal-force error the grip law sees
    carried_load: np.ndarray      # (3n,) N, contact forces carrying the estimated weight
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


def plan_for(scenario: Scenario | Config) -> tuple[GraspPlan, float]:
    """(plan, pedestal height) for cfg's object, planned by the hand
    (bh_drake.hands); ConfigError if it cannot be grasped."""
    sc = Scenario.of(scenario)
    cfg, hand = sc.cfg, sc.hand
    o = cfg.object
    size = object_size(o.shape, o.size, hand.object_sizes())
    hand.check_span(o.shape, size)
    return hand.plan_grasp(cfg, size)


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


@dataclass(frozen=True)
class _Grip:
    """The grip of ``plan`` by ``hand`` on cfg's object (check_carry's)."""
    hand: object
    cfg: Config
    plan: GraspPlan

    def carried(self, forces, mass: float, mu: float) -> np.ndarray:
        """Per F_d of ``forces``, whether the grip carrying ``mass`` keeps every
        finger inside its friction cone and the actuators within the grip's share."""
        f = carried_forces(self.plan, forces, mass)
        return (carry_margins(self.plan, f, mu).min(axis=1) > MIN_FRICTION_MARGIN) \
            & (self.hand.grip_effort(self.cfg, self.plan, f) <= 1.0)


def _bisect(ok, good: float, bad: float, steps: int = 50) -> float:
    """The boundary between ``good`` (ok) and ``bad`` (not ok), on the good side."""
    for _ in range(steps):
        mid = 0.5 * (good + bad)
        good, bad = (mid, bad) if ok(mid) else (good, mid)
    return good


def _at_this_force(grip: _Grip) -> str:
    """The other keys that fix a grip F_d cannot carry, at F_d as asked: the
    largest object.mass it carries, and the least object.friction (if any)."""
    o, f_d = grip.cfg.object, [grip.cfg.grasp.desired_force]
    m_max = _bisect(lambda m: grip.carried(f_d, m, o.friction).all(), 0.0, o.mass)
    out = f"or, at grasp.desired_force={f_d[0]:g} N, object.mass at most {m_max:.3g} kg"
    if grip.carried(f_d, o.mass, MAX_FRICTION).all():
        mu = _bisect(lambda mu: grip.carried(f_d, o.mass, mu).all(), MAX_FRICTION,
                     o.friction)
        out += f" or object.friction at least {mu:.3g}"
    return out


def check_carry(cfg: Config, plan: GraspPlan, hand) -> None:
    """ConfigError if the grip at F_d = grasp.desired_force cannot carry the
    object's weight within the friction and the actuators' effort (_carried):
    naming grasp.desired_force and the range that can, if some F_d can; else
    object.friction or object.mass (the one further, as a ratio, from its
    default), with the smallest friction and the largest mass some F_d carries."""
    o, f_d, grip = cfg.object, cfg.grasp.desired_force, _Grip(hand, cfg, plan)
    if grip.carried([f_d], o.mass, o.friction).all():
        return
    f_max = max_desired_force(hand, cfg, plan)
    forces = np.linspace(f_max / CARRY_GRID, f_max, CARRY_GRID)
    why = (f"the grip must carry the object's weight ({o.mass} kg) by friction "
           f"(object.friction={o.friction}) within the actuators' effort, on the "
           f"{plan.geometry} grasp's normals")
    ok = grip.carried(forces, o.mass, o.friction)
    if ok.any():
        raise ConfigError("grasp.desired_force", f_d,
                          f"{forces[ok][0]:.3g} to {forces[ok][-1]:.3g} N: {why}; "
                          f"{_at_this_force(grip)}")

    def carries(mass, mu):
        return grip.carried(forces, mass, mu).any()
    m_max = _bisect(lambda m: carries(m, o.friction), 0.0, o.mass)
    mu_min = _bisect(lambda mu: carries(o.mass, mu), MAX_FRICTION, o.friction) \
        if carries(o.mass, MAX_FRICTION) else None
    friction = f"a friction of at least {mu_min:.3g}" if mu_min else "no friction"
    mass = f"a mass of at most {m_max:.3g} kg"
    default = ObjectConfig()
    upto = f"with grasp.desired_force up to {f_max:.3g} N: {why}"
    if mu_min and (m_max == 0.0 or default.friction / o.friction > o.mass / default.mass):
        raise ConfigError("object.friction", o.friction,
                          f"{friction} for this object ({mass} at this friction) {upto}")
    raise ConfigError("object.mass", o.mass,
                      f"{mass} at this friction ({friction} for this mass) {upto}")


def make_grasp_setup(scenario: Scenario | Config) -> GraspSetup:
    """The typed value the grasp diagram is built from (see the module
    docstring). Computed once per scenario, before wiring (kept in its
    ``memo``: a Config is resolved, and planned, anew), and handed to whatever
    needs it (the diagram builders, the controllers' factories)."""
    sc = Scenario.of(scenario)
    if "grasp_setup" not in sc.memo:
        sc.memo["grasp_setup"] = _grasp_setup(sc)
    return sc.memo["grasp_setup"]


def _grasp_setup(sc: Scenario) -> GraspSetup:
    cfg, hand = sc.cfg, sc.hand
    o, g = cfg.object, cfg.grasp
    size = object_size(o.shape, o.size, hand.object_sizes())
    plan, height = plan_for(sc)
    targets = g.desired_force * plan.force_ratio
    hand.check_grip(cfg, plan, targets)
    check_carry(cfg, plan, hand)
    radii = hand.tip_radii()
    k_true = effective_normal_stiffness(o.hydroelastic_modulus, plan.pressure_depth, targets,
                                        radii)
    _check_time_constant(cfg, k_true)
    # The controller's contact model F = c delta^2, c scaled so that its stiffness
    # at F_d is stiffness_scale x the true one (k ~ sqrt(c F)).
    c_est = contact_force_coefficient(o.hydroelastic_modulus, plan.pressure_depth, radii) \
        * g.stiffness_scale ** 2
    G = grasp_matrix(plan.p_WC, plan.p_WO)
    basis = np.column_stack([internal_forces(G, plan.n_W, e) for e in np.eye(len(targets))])
    return GraspSetup(
        object_size=size, pedestal_height=height, plan=plan, force_targets=targets,
        friction_margin=friction_margin(cfg, plan),
        press_depth=press_depth(cfg, size, float(targets.max()), float(radii.min())), stiffness_true=k_true,
        stiffness_estimate=k_true * g.stiffness_scale, force_coefficient_estimate=c_est,
        force_basis=basis, imc_setpoint=np.sqrt(targets / c_est),
        grip_projection=grip_projection(plan, g.rigid_mode_gain),
        carried_load=_carried_load(cfg, G),
        manipulable=hand.manipulable(plan),
        **_timeline(cfg))


def grip_projection(plan: GraspPlan, rigid_gain: float) -> np.ndarray:
    """D = P + rigid_gain (I - P), P (n x n) the projector onto the normal-force
    pattern that exerts no wrench (G N m = 0, the squeeze m = force_ratio).
    Errors in the rest of the space move the object rather than the grip; the
    grip law sees them at ``rigid_gain`` (grasp.rigid_mode_gain), so they are
    corrected slowly enough for the support's friction to hold the object.
    D = I when the normals alone cannot balance (the pinch leans on friction)."""
    eye = np.eye(len(plan.force_ratio))
    if plan.friction_needed > 1e-9:
        return eye
    m = plan.force_ratio / np.linalg.norm(plan.force_ratio)
    P = np.outer(m, m)
    return P + rigid_gain * (eye - P)


def _carried_load(cfg: Config, G) -> np.ndarray:
    """Contact forces (3n, N, W) that hold the object, as the controller
    estimates its mass (manipulation.object_mass_scale), against gravity:
    G f = [m g z; 0], minimum norm."""
    return load_forces(G, cfg.manipulation.object_mass_scale * cfg.object.mass)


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
