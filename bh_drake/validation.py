"""Range checks of a Config, before anything is built or simulated.

Each check raises ``ConfigError`` naming the key, the value and what is
allowed; nothing here writes into the config.
"""
from __future__ import annotations

import dataclasses as dc
import math

from . import registry
from .checks import choice, positive
from .config import JOINT_STUDY_SPECS, Config, ConfigError, DirectDriver
from .grasp_planning import GEOMETRIES, object_size
from .grasp_setup import make_grasp_setup
from .hand_interface.table import hand_of

CONTACT_MODELS = ("hydroelastic", "point", "hydroelastic_with_fallback")
APPROXIMATIONS = ("sap", "tamsi", "similar", "lagged")
SHAPES = {"box": 3, "sphere": 1, "cylinder": 2}
GEOMETRY_CHOICES = ("auto", "two_against_one", "pinch", "radial")
HOSM_VARIANTS = ("adaptive_super_twisting", "super_twisting", "quasi_continuous")


def validate(cfg: Config) -> None:
    """All range checks, section by section; the controller lists last (a
    dotted path is imported and its system's ports checked)."""
    positive("duration", cfg.duration)
    _check_plant(cfg)
    _check_hand(cfg)
    _check_object(cfg, hand_of(cfg))
    positive("uncertainty.mass_scale", cfg.uncertainty.mass_scale)
    positive("disturbance.amplitude", cfg.disturbance.amplitude, True)
    positive("disturbance.frequency", cfg.disturbance.frequency, True)
    _check_joints(cfg)
    _check_grasp(cfg)
    _check_manipulation(cfg)
    _check_lcm(cfg)
    _check_loop(cfg)
    _check_controllers(cfg)


def _check_lcm(cfg: Config) -> None:
    c = cfg.lcm
    for name in ("status_rate", "control_rate", "watchdog_timeout", "status_wait"):
        positive(f"lcm.{name}", getattr(c, name))
    for name in ("position_kp", "position_kd"):
        positive(f"lcm.{name}", getattr(c, name), True)
    for name in ("status_rate", "control_rate"):
        if getattr(c, name) > 1.0 / cfg.plant.time_step:
            raise ConfigError(f"lcm.{name}", getattr(c, name),
                              f"a rate up to 1 / plant.time_step = {1 / cfg.plant.time_step:g} Hz")
    for name in ("command_channel", "status_channel"):
        value = getattr(c, name)
        if value != value.strip() or any(ch.isspace() for ch in value):
            raise ConfigError(f"lcm.{name}", value, "a channel name without spaces "
                              "('': the hand's own)")


def _check_loop(cfg: Config) -> None:
    period, delay, step = cfg.loop.period, cfg.loop.delay, cfg.plant.time_step
    positive("loop.period", period, True)
    positive("loop.delay", delay, True)
    if 0 < period < step:
        raise ConfigError("loop.period", period,
                          f"0 (the plant's step) or at least plant.time_step = {step:g} s")
    if abs(delay / step - round(delay / step)) > 1e-6:
        raise ConfigError("loop.delay", delay,
                          f"a whole number of plant steps (plant.time_step = {step:g} s)")


def _check_controllers(cfg: Config) -> None:
    """Every controller list; a dotted grasp or object controller is built, on
    the grasp setup (computed only then: it plans the grasp)."""
    dotted = any(registry.is_dotted(n) for space in ("grasp", "object")
                 for n in registry.names(cfg, space))
    setup = make_grasp_setup(cfg) if dotted else None
    for space in registry.SPACES:
        registry.check(cfg, space, setup)


def _check_plant(cfg: Config) -> None:
    p = cfg.plant
    positive("plant.time_step", p.time_step)
    if p.time_step > 0.01:
        raise ConfigError("plant.time_step", p.time_step, "a step in (0, 0.01] s")
    choice("plant.contact_model", p.contact_model, CONTACT_MODELS)
    choice("plant.discrete_contact_approximation", p.discrete_contact_approximation,
           APPROXIMATIONS)


def _check_hand(cfg: Config) -> None:
    h = cfg.hand
    hand = hand_of(cfg)           # ConfigError naming hand.model if there is none
    positive("hand.finger_resolution_hint", h.finger_resolution_hint)
    own = hand.driver_config_type
    if not isinstance(h.driver, (DirectDriver, own)):
        # Another hand's driver parameters would be ignored without a word.
        raise ConfigError("hand.driver", f"!{type(h.driver).__name__}",
                          f"!{own.__name__} for hand.model={h.model}"
                          + (" (or !DirectDriver {}: its defaults)" if own is not DirectDriver
                             else " (its actuators are its joints: no parameters)"))
    hand.check_config(cfg)


def _check_object(cfg: Config, hand) -> None:
    o = cfg.object
    choice("object.shape", o.shape, tuple(SHAPES))
    if not o.size and o.shape not in hand.object_sizes():
        raise ConfigError("object.size", o.size, f"the {o.shape}'s dimensions: hand.model="
                          f"{cfg.hand.model} has no {o.shape} of its own (Hand.object_sizes)")
    size = object_size(o.shape, o.size, hand.object_sizes())
    if len(size) != SHAPES[o.shape]:
        raise ConfigError("object.size", o.size,
                          f"{SHAPES[o.shape]} numbers for a {o.shape} "
                          "(box [x,y,z], sphere [radius], cylinder [radius,length])")
    for i, s in enumerate(size):
        positive(f"object.size[{i}]", s)
    positive("object.mass", o.mass)
    positive("object.hydroelastic_modulus", o.hydroelastic_modulus)
    positive("object.friction", o.friction)
    positive("object.hunt_crossley_dissipation", o.hunt_crossley_dissipation, True)
    positive("object.relaxation_time", o.relaxation_time, True)
    positive("object.pedestal_height", o.pedestal_height, True)
    positive("object.resolution_hint", o.resolution_hint)


def _check_joints(cfg: Config) -> None:
    h = cfg.joint_hosm
    choice("joint_hosm.variant", h.variant, HOSM_VARIANTS)
    positive("joint_hosm.lam", h.lam)
    positive("joint_hosm.k", h.k, True)
    positive("joint_hosm.alpha", h.alpha, True)
    positive("joint_hosm.adapt_boundary", h.adapt_boundary)
    for name in ("adapt_rate", "adapt_decay", "alpha_max", "integral_pole"):
        positive(f"joint_hosm.{name}", getattr(h, name), True)

    j = cfg.joints
    if len(j.target) != 3:
        raise ConfigError("joints.target", j.target, "3 angles [sp, q2, q3] in rad")
    for i, t in enumerate(j.target):
        if not math.isfinite(t):
            raise ConfigError(f"joints.target[{i}]", t, "a finite angle in rad")
    hand_of(cfg).check_joint_targets(cfg)
    positive("joints.ramp_time", j.ramp_time, True)
    for study in j.studies:
        choice("joints.studies", study, tuple(JOINT_STUDY_SPECS))
    if j.ramp_time >= cfg.duration:
        raise ConfigError("joints.ramp_time", j.ramp_time, f"less than duration={cfg.duration}")


def _check_grasp(cfg: Config) -> None:
    g = cfg.grasp
    for name in ("desired_force", "pregrasp_gap", "approach_time", "hold_time",
                 "stiffness_scale", "drop_distance", "withdraw_time"):
        positive(f"grasp.{name}", getattr(g, name))
    for name in ("settle_time", "withdraw_depth", "unsupported_time", "takeover_time"):
        positive(f"grasp.{name}", getattr(g, name), True)
    if g.takeover_time >= min(g.hold_time, cfg.manipulation.grasp_time):
        raise ConfigError("grasp.takeover_time", g.takeover_time,
                          "less than grasp.hold_time and manipulation.grasp_time")
    choice("grasp.geometry", g.geometry, GEOMETRY_CHOICES)
    if g.geometry != "auto" and g.geometry not in GEOMETRIES[cfg.object.shape]:
        raise ConfigError("grasp.geometry", g.geometry, f"auto or one of "
                          f"{', '.join(GEOMETRIES[cfg.object.shape])} for a {cfg.object.shape}")
    if g.hold_controller != "none":
        registry.entry("object", g.hold_controller)
    if not 0 <= g.rigid_mode_gain <= 1:
        raise ConfigError("grasp.rigid_mode_gain", g.rigid_mode_gain, "a number in [0, 1]")
    positive("impedance.mass", cfg.impedance.mass)
    positive("impedance.damping", cfg.impedance.damping, True)
    positive("impedance.stiffness", cfg.impedance.stiffness, True)
    for f in dc.fields(cfg.afim):
        positive(f"afim.{f.name}", getattr(cfg.afim, f.name), f.name != "rate_filter_time")
    if cfg.afim.integrate_above >= 1:
        raise ConfigError("afim.integrate_above", cfg.afim.integrate_above, "a fraction < 1")


def _check_manipulation(cfg: Config) -> None:
    m = cfg.manipulation
    for name in ("grasp_time", "move_time", "hold_time", "lam", "object_mass_scale"):
        positive(f"manipulation.{name}", getattr(m, name))
    positive("manipulation.settle_time", m.settle_time, True)
    for name in ("k", "alpha", "alpha_rotation", "posture_lam", "posture_k"):
        positive(f"manipulation.{name}", getattr(m, name), True)
    for name in ("lift", "roll"):
        if not math.isfinite(getattr(m, name)):
            raise ConfigError(f"manipulation.{name}", getattr(m, name), "a finite number")
    if len(m.roll_axis) != 3 or math.hypot(*m.roll_axis) < 1e-9:
        raise ConfigError("manipulation.roll_axis", m.roll_axis, "a non-zero 3-vector")
