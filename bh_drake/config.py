"""Typed configuration: dataclasses loaded with pydrake's ``yaml_load_typed``.

Every number a user may want to change lives here (with its unit), never in a
system. A config is resolved in three layers: the dataclass defaults, then a
YAML file or preset (``--config paper`` reads ``configs/paper.yaml``), then
``--set dotted.key=value`` overrides. ``validate`` checks ranges before any
simulation starts and raises ``ConfigError`` naming the key, the value and
what is allowed.
"""
import dataclasses as dc
import math
from pathlib import Path
from typing import Any

from pydrake.common.yaml import yaml_load_typed, yaml_load_data

CONFIG_DIR = Path(__file__).resolve().parent.parent / "configs"


class ConfigError(ValueError):
    """A config key has a value outside what is allowed."""

    def __init__(self, key: str, value: Any, allowed: str):
        self.key, self.value, self.allowed = key, value, allowed
        super().__init__(f"invalid config: {key}={value!r} (allowed: {allowed})")


@dc.dataclass
class PlantConfig:
    time_step: float = 1e-3                 # s, discrete MultibodyPlant period
    contact_model: str = "hydroelastic_with_fallback"
    discrete_contact_approximation: str = "sap"
    finger_resolution_hint: float = 0.005   # m, rigid hydroelastic meshes of tips and phalanges


@dc.dataclass
class HandConfig:
    # "paper": the paper's link masses; "bh8_280": Barrett's published masses.
    model: str = "paper"


@dc.dataclass
class ObjectConfig:
    shape: str = "box"                      # box | sphere | cylinder
    # box: [x, y, z] edge lengths; sphere: [radius]; cylinder: [radius, length] (m).
    # Empty: the shape's default (grasp_planning.DEFAULT_SIZES).
    size: list[float] = dc.field(default_factory=list)
    mass: float = 0.1                       # kg
    hydroelastic_modulus: float = 1e6       # Pa
    friction: float = 0.8                   # dynamic Coulomb coefficient (pair value)
    hunt_crossley_dissipation: float = 5.0  # s/m
    relaxation_time: float = 0.01           # s, SAP's dissipation time scale
    # m, top of the pedestal above the palm top; 0 = the first of
    # grasp_planning.PEDESTAL_HEIGHTS at which the grasp (and its manipulation) is reachable.
    pedestal_height: float = 0.0
    resolution_hint: float = 0.008          # m, compliant mesh of spheres and cylinders


@dc.dataclass
class UncertaintyConfig:
    # The controllers' own hand plant has every link mass and inertia scaled by
    # this factor: 1.3 means the controller believes the hand 30% heavier.
    mass_scale: float = 1.3


@dc.dataclass
class DisturbanceConfig:
    amplitude: float = 0.005                # N m, sine torque added to every joint
    frequency: float = 2.0                  # Hz


@dc.dataclass
class JointHosmConfig:
    """Joint-space sliding-mode gains (eq. 23-31), all in acceleration units.

    s = de + lam e (eq. 23), u_c = M(q)(a_d - lam de - k s) + C v + G (eq. 31),
    robust term of amplitude alpha (rad/s^2) scaled by M(q).
    """
    variant: str = "super_twisting"         # super_twisting | quasi_continuous
    lam: float = 20.0                       # 1/s, lambda of eq. 23
    k: float = 40.0                         # 1/s, K of eq. 31
    alpha: float = 3000.0                   # rad/s^2, robust-term amplitude


@dc.dataclass
class JointsExperimentConfig:
    # Paper's targets [sp, q2, q3] (rad); F3 takes [q2, q3].
    target: list[float] = dc.field(default_factory=lambda: [0.7854, 0.6109, 0.4363])
    ramp_time: float = 0.5                  # s, quintic rise from 0; 0 = the paper's step
    controllers: list[str] = dc.field(default_factory=lambda: ["hosm", "smc", "ctc"])


@dc.dataclass
class GraspConfig:
    desired_force: float = 10.0             # N, F_d per finger (normal component)
    pregrasp_gap: float = 0.005             # m, tip-to-surface distance of the pre-grasp
    approach_time: float = 1.0              # s, quintic joint motion to the pre-grasp
    settle_time: float = 0.2                # s, at the pre-grasp before force control
    hold_time: float = 3.0                  # s, force control (rise + hold)
    # Controller's estimate of the contact stiffness = true estimate x this
    # (1.0: known stiffness; 2.0 or 0.5: the mismatch case).
    stiffness_scale: float = 1.0
    drop_distance: float = 0.02             # m, object COM motion that counts as dropped
    controllers: list[str] = dc.field(default_factory=lambda: ["afim", "imc"])


@dc.dataclass
class ImpedanceConfig:
    """Eq. 32 per contact normal: M_I (kg), B_I (N s/m), K_I (N/m).

    The paper's M_I = 23, B_I = 70 ring (damping ratio ~0.08 against ~8e3 N/m
    of contact); M_I = 0.5 with B_I = 300 is overdamped over moduli 1e5-1e7 Pa
    and closes the pre-grasp gap at F_d / B_I = 3 cm/s."""
    mass: float = 0.5
    damping: float = 300.0
    stiffness: float = 450.0


@dc.dataclass
class AfimConfig:
    """Eq. 36-37. Force errors enter divided by the stiffness estimate k_est
    (N/m), so kp and the alpha/beta/gamma gains are dimensionless loop gains
    (kd in s); w_p, w_d weight the error and its rate in q(t)."""
    kp0: float = 0.2                        # k_p(0) x k_est, dimensionless
    kd0: float = 0.002                      # k_d(0) x k_est, s
    wp: float = 0.02                        # w_p
    wd: float = 0.001                       # w_d, s
    alpha1: float = 10000.0                 # 1/s, integral gain of a(t)
    alpha2: float = 5.0                     # proportional gain of a(t)
    beta1: float = 0.0                      # integral gain of k_p(t), 1/(m^2 s)
    beta2: float = 0.0                      # proportional gain of k_p(t), 1/m^2
    gamma1: float = 0.0                     # integral gain of k_d(t), 1/m^2
    gamma2: float = 0.0                     # proportional gain of k_d(t), s/m^2
    rate_filter_time: float = 0.005         # s, low-pass of the force-error rate
    integrate_above: float = 0.5            # integrals start when F_n > this x F_d


@dc.dataclass
class ManipulationConfig:
    """The manipulate phase: after ``grasp_time`` s of force control, the object
    is lifted ``lift`` m (W z) and rolled ``roll`` rad about ``roll_axis`` (W)
    by a quintic of ``move_time`` s, then held ``hold_time`` s. Both motions lie
    in the grasp's manipulable subspace (grasp_analysis). Object-space gains
    in acceleration units like the joint ones (lam, k 1/s; alpha 1/s^2)."""
    grasp_time: float = 1.5
    lift: float = 0.015                     # m
    roll: float = 0.1                       # rad
    roll_axis: list[float] = dc.field(default_factory=lambda: [1.0, 0.0, 0.0])
    move_time: float = 1.5                  # s
    hold_time: float = 1.0                  # s
    lam: float = 10.0                       # 1/s
    k: float = 20.0                         # 1/s
    alpha: float = 2000.0                   # m/s^2, robust term of the position rows
    alpha_rotation: float = 5000.0          # rad/s^2, robust term of the orientation rows
    object_mass_scale: float = 1.2          # controller's object mass & inertia = true x this
    controllers: list[str] = dc.field(default_factory=lambda: ["hosm", "ctc"])


@dc.dataclass
class Config:
    preset: str = "default"
    duration: float = 3.0                   # s, joints experiment
    plant: PlantConfig = dc.field(default_factory=PlantConfig)
    hand: HandConfig = dc.field(default_factory=HandConfig)
    object: ObjectConfig = dc.field(default_factory=ObjectConfig)
    uncertainty: UncertaintyConfig = dc.field(default_factory=UncertaintyConfig)
    disturbance: DisturbanceConfig = dc.field(default_factory=DisturbanceConfig)
    joint_hosm: JointHosmConfig = dc.field(default_factory=JointHosmConfig)
    joints: JointsExperimentConfig = dc.field(default_factory=JointsExperimentConfig)
    grasp: GraspConfig = dc.field(default_factory=GraspConfig)
    impedance: ImpedanceConfig = dc.field(default_factory=ImpedanceConfig)
    afim: AfimConfig = dc.field(default_factory=AfimConfig)
    manipulation: ManipulationConfig = dc.field(default_factory=ManipulationConfig)


CONTACT_MODELS = ("hydroelastic", "point", "hydroelastic_with_fallback")
APPROXIMATIONS = ("sap", "tamsi", "similar", "lagged")
SHAPES = {"box": 3, "sphere": 1, "cylinder": 2}
HAND_MODELS = ("paper", "bh8_280")
HOSM_VARIANTS = ("super_twisting", "quasi_continuous")
JOINT_CONTROLLERS = ("hosm", "hosm_qc", "smc", "ctc")
GRASP_CONTROLLERS = ("afim", "imc")
MANIPULATION_CONTROLLERS = ("hosm", "ctc")


def preset_path(name_or_path: str) -> Path:
    """A preset name (``paper``) or a YAML path -> an existing file."""
    p = Path(name_or_path)
    if p.suffix not in (".yaml", ".yml"):
        p = CONFIG_DIR / f"{name_or_path}.yaml"
    if not p.is_file():
        names = sorted(x.stem for x in CONFIG_DIR.glob("*.yaml"))
        raise ConfigError("--config", name_or_path,
                          f"a YAML file or one of the presets {names}")
    return p


def load_config(config: str | None = None, overrides: list[str] = ()) -> Config:
    """Defaults, then the YAML file or preset, then ``key=value`` overrides."""
    cfg = Config()
    if config:
        path = preset_path(config)
        try:
            cfg = yaml_load_typed(schema=Config, filename=str(path), defaults=cfg)
        except RuntimeError as e:
            raise ConfigError(f"--config {path.name}", _first_line(e),
                              "keys and types of bh_drake.config.Config") from None
    for item in overrides:
        apply_override(cfg, item)
    validate(cfg)
    return cfg


def _first_line(e: Exception) -> str:
    return str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__


def apply_override(cfg: Config, item: str) -> None:
    """Set one ``dotted.key=value``; the value is parsed as YAML and type-checked."""
    if "=" not in item:
        raise ConfigError(item, "", "dotted.key=value")
    key, text = item.split("=", 1)
    key = key.strip()
    node, parts = cfg, key.split(".")
    for i, part in enumerate(parts):
        names = [f.name for f in dc.fields(node)]
        if part not in names:
            where = ".".join(parts[:i]) or "the top level"
            raise ConfigError(key, text, f"known keys at {where}: {', '.join(names)}")
        if i < len(parts) - 1:
            node = getattr(node, part)
            if not dc.is_dataclass(node):
                raise ConfigError(key, text, f"{'.'.join(parts[:i + 1])} has no sub-keys")
    field = parts[-1]
    old = getattr(node, field)
    if dc.is_dataclass(old):
        raise ConfigError(key, text, f"a sub-key of {key}: "
                          + ", ".join(f.name for f in dc.fields(old)))
    try:
        value = yaml_load_data(f"v: {text}")["v"] if text.strip() else None
    except RuntimeError:
        value = text
    ftype = {f.name: f.type for f in dc.fields(node)}[field]
    setattr(node, field, _coerce(key, text, value, old, ftype))


def _number_or_text(v):
    if isinstance(v, str):
        try:
            return float(v)
        except ValueError:
            return v
    return v


def _coerce(key: str, text: str, value: Any, old: Any, ftype=None) -> Any:
    if isinstance(old, bool):
        if isinstance(value, bool):
            return value
        raise ConfigError(key, text, "true or false")
    if isinstance(old, float):
        if isinstance(value, str):      # YAML 1.1 reads 1e5 (no dot) as a string
            try:
                value = float(value)
            except ValueError:
                pass
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        raise ConfigError(key, text, "a number")
    if isinstance(old, int):
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise ConfigError(key, text, "an integer")
    if isinstance(old, str):
        if isinstance(value, (str, int, float)) and not isinstance(value, bool):
            return str(value)
        raise ConfigError(key, text, "a string")
    if isinstance(old, list):
        if not isinstance(value, list):
            value = [value]
        if ftype == list[float]:
            value = [_number_or_text(v) for v in value]
            if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
                raise ConfigError(key, text, "a list of numbers, e.g. [0.04, 0.04, 0.04]")
            return [float(v) for v in value]
        return [str(v) for v in value]
    raise ConfigError(key, text, f"a value of type {type(old).__name__}")


def _positive(key: str, v: float, allow_zero: bool = False) -> None:
    ok = math.isfinite(v) and (v >= 0 if allow_zero else v > 0)
    if not ok:
        raise ConfigError(key, v, "a finite number >= 0" if allow_zero else "a finite number > 0")


def _choice(key: str, v: str, allowed) -> None:
    if v not in allowed:
        raise ConfigError(key, v, "one of " + ", ".join(allowed))


def validate(cfg: Config) -> None:
    """Range checks, before anything is built or simulated."""
    _positive("duration", cfg.duration)
    _positive("plant.time_step", cfg.plant.time_step)
    if cfg.plant.time_step > 0.01:
        raise ConfigError("plant.time_step", cfg.plant.time_step, "a step in (0, 0.01] s")
    _choice("plant.contact_model", cfg.plant.contact_model, CONTACT_MODELS)
    _positive("plant.finger_resolution_hint", cfg.plant.finger_resolution_hint)
    _choice("plant.discrete_contact_approximation",
            cfg.plant.discrete_contact_approximation, APPROXIMATIONS)
    _choice("hand.model", cfg.hand.model, HAND_MODELS)
    o = cfg.object
    _choice("object.shape", o.shape, tuple(SHAPES))
    if not o.size:
        from .grasp_planning import DEFAULT_SIZES
        o.size = list(DEFAULT_SIZES[o.shape])
    if len(o.size) != SHAPES[o.shape]:
        raise ConfigError("object.size", o.size,
                          f"{SHAPES[o.shape]} numbers for a {o.shape} "
                          "(box [x,y,z], sphere [radius], cylinder [radius,length])")
    for i, s in enumerate(o.size):
        _positive(f"object.size[{i}]", s)
    _positive("object.mass", o.mass)
    _positive("object.hydroelastic_modulus", o.hydroelastic_modulus)
    _positive("object.friction", o.friction)
    _positive("object.hunt_crossley_dissipation", o.hunt_crossley_dissipation, True)
    _positive("object.relaxation_time", o.relaxation_time, True)
    _positive("object.pedestal_height", o.pedestal_height, True)
    _positive("object.resolution_hint", o.resolution_hint)
    _positive("uncertainty.mass_scale", cfg.uncertainty.mass_scale)
    _positive("disturbance.amplitude", cfg.disturbance.amplitude, True)
    _positive("disturbance.frequency", cfg.disturbance.frequency, True)
    h = cfg.joint_hosm
    _choice("joint_hosm.variant", h.variant, HOSM_VARIANTS)
    _positive("joint_hosm.lam", h.lam)
    _positive("joint_hosm.k", h.k, True)
    _positive("joint_hosm.alpha", h.alpha, True)
    j = cfg.joints
    if len(j.target) != 3:
        raise ConfigError("joints.target", j.target, "3 angles [sp, q2, q3] in rad")
    for i, t in enumerate(j.target):
        if not math.isfinite(t):
            raise ConfigError(f"joints.target[{i}]", t, "a finite angle in rad")
    _positive("joints.ramp_time", j.ramp_time, True)
    if j.ramp_time >= cfg.duration:
        raise ConfigError("joints.ramp_time", j.ramp_time, f"less than duration={cfg.duration}")
    if not j.controllers:
        raise ConfigError("joints.controllers", j.controllers, "a non-empty list")
    for c in j.controllers:
        _choice("joints.controllers", c, JOINT_CONTROLLERS)
    g = cfg.grasp
    _positive("grasp.desired_force", g.desired_force)
    _positive("grasp.pregrasp_gap", g.pregrasp_gap)
    _positive("grasp.approach_time", g.approach_time)
    _positive("grasp.settle_time", g.settle_time, True)
    _positive("grasp.hold_time", g.hold_time)
    _positive("grasp.stiffness_scale", g.stiffness_scale)
    _positive("grasp.drop_distance", g.drop_distance)
    if not g.controllers:
        raise ConfigError("grasp.controllers", g.controllers, "a non-empty list")
    for c in g.controllers:
        _choice("grasp.controllers", c, GRASP_CONTROLLERS)
    _positive("impedance.mass", cfg.impedance.mass)
    _positive("impedance.damping", cfg.impedance.damping, True)
    _positive("impedance.stiffness", cfg.impedance.stiffness, True)
    for f in dc.fields(cfg.afim):
        _positive(f"afim.{f.name}", getattr(cfg.afim, f.name), f.name != "rate_filter_time")
    m = cfg.manipulation
    for name in ("grasp_time", "move_time", "hold_time", "lam", "object_mass_scale"):
        _positive(f"manipulation.{name}", getattr(m, name))
    for name in ("k", "alpha", "alpha_rotation"):
        _positive(f"manipulation.{name}", getattr(m, name), True)
    for name in ("lift", "roll"):
        if not math.isfinite(getattr(m, name)):
            raise ConfigError(f"manipulation.{name}", getattr(m, name), "a finite number")
    if len(m.roll_axis) != 3 or math.hypot(*m.roll_axis) < 1e-9:
        raise ConfigError("manipulation.roll_axis", m.roll_axis, "a non-zero 3-vector")
    if not m.controllers:
        raise ConfigError("manipulation.controllers", m.controllers, "a non-empty list")
    for c in m.controllers:
        _choice("manipulation.controllers", c, MANIPULATION_CONTROLLERS)
    if cfg.afim.integrate_above >= 1:
        raise ConfigError("afim.integrate_above", cfg.afim.integrate_above, "a fraction < 1")


def to_dict(cfg: Config) -> dict:
    return dc.asdict(cfg)
