"""Typed configuration: dataclasses loaded with pydrake's ``yaml_load_typed``.

Every number a user may want to change lives here (with its unit), never in a
system. Drake's own config types sit inside: ``plant`` is a
``MultibodyPlantConfig`` and ``simulator`` a ``SimulatorConfig``. A config is
resolved in three layers: the dataclass defaults, then a YAML file or preset
(``--config paper`` reads the package's ``configs/paper.yaml``), then
``--set dotted.key=value`` overrides, each parsed as YAML through the same
``yaml_load_typed`` (``read_config``). This module is a leaf: the checked
loader is ``bh_drake.load.load_config``, whose ``validate``
(bh_drake.validation) checks ranges before anything is built or simulated and
raises ``ConfigError`` naming the key, the value and what is allowed. Nothing downstream writes into a config: values
derived from it (the grasp plan, the resolved object size) are computed into
their own typed values (bh_drake.grasp_setup).
"""

import copy
import dataclasses as dc
import types
import typing
from pathlib import Path
from typing import Any

import yaml
from pydrake.common.yaml import yaml_dump, yaml_dump_typed, yaml_load_data, yaml_load_typed
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from . import resources


class ConfigError(ValueError):
    """A config key has a value outside what is allowed."""

    def __init__(self, key: str, value: Any, allowed: str, where: str = ""):
        # ``where``: FILE:LINE of a config file's key, when the problem is in one.
        self.key, self.value, self.allowed, self.where = key, value, allowed, where
        at = f" at {where}" if where else ""
        super().__init__(f"invalid config: {key}={value!r}{at} (allowed: {allowed})")


def default_plant_config() -> MultibodyPlantConfig:
    """Discrete (1 ms) SAP plant, hydroelastic contact with point fallback."""
    return MultibodyPlantConfig(time_step=1e-3, contact_model="hydroelastic_with_fallback",
                                discrete_contact_approximation="sap")


@dc.dataclass
class DirectDriver:
    """A hand whose actuators are its joints (the paper's): nothing of its own."""


@dc.dataclass
class HandConfig:
    # A name of bh_drake.hands.HANDS (the paper's hand, default; the others in
    # docs/hands.md) or a dotted path package.module:factory of a user's Hand.
    model: str = "paper"
    finger_resolution_hint: float = 0.005   # m, rigid hydroelastic meshes of tips and phalanges
    # The driver's parameters, typed by the kind of driver: DirectDriver or a
    # type a hand's module registers (register_driver_config). YAML gives the
    # type as a tag, ``driver: !TypeName {key: value}``; ``--set
    # hand.driver.KEY=VALUE`` selects the type that has the key. A hand takes its
    # own driver's type (Hand.driver_config_type) or DirectDriver (its driver's
    # defaults); another hand's is refused.
    driver: DirectDriver = dc.field(default_factory=DirectDriver)


def register_driver_config(cls: type) -> type:
    """Make the dataclass ``cls`` one of ``hand.driver``'s variants (its YAML
    tag is its class name). A hand's module calls this when it is imported;
    bh_drake.load.load_config imports the table's hands before it reads a
    config. The union is rebuilt in place: pydrake's typed loader reads a
    dataclass field's type, and the config's checks read its annotations."""
    field = HandConfig.__dataclass_fields__["driver"]
    variants = _variants(field.type) or (field.type,)
    if cls not in variants:
        field.type = typing.Union[variants + (cls,)]
        HandConfig.__annotations__["driver"] = field.type
    return cls


def driver_variants() -> tuple:
    """The types ``hand.driver`` may take, DirectDriver first."""
    ftype = HandConfig.__dataclass_fields__["driver"].type
    return _variants(ftype) or (ftype,)


@dc.dataclass
class ObjectConfig:
    shape: str = "box"                      # box | sphere | cylinder
    # box: [x, y, z] edge lengths; sphere: [radius]; cylinder: [radius, length] (m).
    # Empty: the hand's for the shape (Hand.object_sizes; the Barretts': 70 x 40 x 40 mm
    # box, 35 mm sphere, 35 mm x 60 mm cylinder).
    size: list[float] = dc.field(default_factory=list)
    mass: float = 0.1                       # kg
    hydroelastic_modulus: float = 1e6       # Pa
    friction: float = 0.8                   # dynamic Coulomb coefficient (pair value)
    hunt_crossley_dissipation: float = 5.0  # s/m
    relaxation_time: float = 0.01           # s, SAP's dissipation time scale
    # m, top of the pedestal above the palm top; 0 = the first of the hand's
    # planner's heights (the paper's hand's: hands/paper/planner.PEDESTAL_HEIGHTS)
    # at which the grasp (and its manipulation) is reachable.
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
    # adaptive_super_twisting (default) | super_twisting | quasi_continuous
    variant: str = "adaptive_super_twisting"
    lam: float = 20.0                       # 1/s, lambda of eq. 23
    k: float = 40.0                         # 1/s, K of eq. 31
    # rad/s^2: robust-term amplitude; the integral gain of the super-twisting laws
    # (rad/s^3), and for the adaptive one its floor and starting value.
    alpha: float = 3000.0
    # adaptive_super_twisting only: the integral gain L rises at adapt_rate while
    # |s| > adapt_boundary and falls at adapt_decay inside it, up to alpha_max.
    adapt_boundary: float = 0.03            # rad/s, boundary layer on |s|
    adapt_rate: float = 3e4                 # rad/s^4, dL/dt outside the layer
    adapt_decay: float = 3e3                # rad/s^4, -dL/dt inside the layer
    alpha_max: float = 3e4                  # rad/s^3, ceiling of L
    # 1/s, ctc_integral's third pole -c (its integral term; ctc is c = 0).
    integral_pole: float = 5.0


# The studies joints.studies may name, and the sweep spec (sweeps/) each runs.
JOINT_STUDY_SPECS = {"envelope": "joints_envelope.yaml", "gains": "gain_pareto.yaml"}


@dc.dataclass
class JointsExperimentConfig:
    # Paper's targets [sp, q2, q3] (rad); F3 takes [q2, q3].
    target: list[float] = dc.field(default_factory=lambda: [0.7854, 0.6109, 0.4363])
    ramp_time: float = 0.5                  # s, quintic rise from 0; 0 = the paper's step
    # Registry names (bh_drake.registry) or dotted paths package.module:factory.
    controllers: list[str] = dc.field(default_factory=lambda: ["hosm", "smc", "ctc"])
    # Studies written beside the experiment's outputs: envelope (model error x
    # disturbance frequency grid), gains (final error against chattering).
    studies: list[str] = dc.field(default_factory=list)


@dc.dataclass
class GraspConfig:
    # N, the smallest finger's normal-force target F_d; the others follow from the
    # grasp's balance (G f = 0): 1:1:1 for radial and pinch, 1:1:2 for two_against_one.
    desired_force: float = 10.0
    # auto (the grasp with the largest friction margin) | two_against_one | pinch
    # (boxes) | radial (spheres, cylinders)
    geometry: str = "auto"
    # The J^T f feed-forward of the grip's model force and of the estimated weight
    # (not in the paper; see README).
    contact_feedforward: bool = True
    # The share of a normal-force error that would move the object (rather than
    # squeeze it) that the grip law sees (grasp_setup.grip_projection).
    rigid_mode_gain: float = 0.1
    pregrasp_gap: float = 0.005             # m, tip-to-surface distance of the pre-grasp
    approach_time: float = 1.0              # s, quintic joint motion to the pre-grasp
    settle_time: float = 0.2                # s, at the pre-grasp before force control
    hold_time: float = 3.0                  # s, force control on the pedestal (rise + hold)
    withdraw_depth: float = 0.03            # m, the pedestal is lowered this far ...
    withdraw_time: float = 0.3              # s, ... in this time after the hold
    unsupported_time: float = 1.0           # s, the hand alone holds the object
    # takeover_time s before the withdrawal the object is held in place by this
    # object-space controller (the paper's step 3, with the grasp law's internal
    # force), or by the grip chain alone with "none".
    hold_controller: str = "hosm"
    takeover_time: float = 0.3              # s, the object controller's lead on the withdrawal
    # Controller's estimate of the contact stiffness = true estimate x this
    # (1.0: known stiffness; 2.0 or 0.5: the mismatch case).
    stiffness_scale: float = 1.0
    drop_distance: float = 0.02             # m, object COM motion that counts as dropped
    controllers: list[str] = dc.field(default_factory=lambda: ["afim", "imc", "imc_surface"])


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
    """The manipulate phase: after ``grasp_time`` s of force control the pedestal
    is withdrawn (grasp.withdraw_depth, grasp.withdraw_time), and ``settle_time``
    s later the object is lifted ``lift`` m (W z) and rolled ``roll`` rad about
    ``roll_axis`` (W) by a quintic of ``move_time`` s, then held ``hold_time`` s.
    Both motions lie in the grasp's manipulable subspace (grasp_analysis).
    Object-space gains in acceleration units like the joint ones (lam, k 1/s;
    alpha 1/s^2)."""
    grasp_time: float = 1.5
    settle_time: float = 0.2                # s, unsupported, before the motion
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
    # 1/s, the poles of the joints' posture in the null space of the contact
    # Jacobian, on a hand with more joints than contact rows (the Allegro's 16 to
    # 12; the paper's hand has none): q'' = -posture_k (q' + posture_lam q) there.
    # Stiffer than the object's poles: the joints' disturbance on the Allegro's
    # light distal links (docs/hands.md) swung them through their range at those.
    posture_lam: float = 30.0
    posture_k: float = 100.0
    controllers: list[str] = dc.field(default_factory=lambda: ["hosm", "ctc"])


@dc.dataclass
class LcmConfig:
    """The hand over LCM (``bh-drake driver-sim``, ``grasp --lcm``, ``joints
    --lcm``; docs/hardware.md): the channels, the rates, the driver's watchdog
    and the servo of its position and velocity modes (motor coordinates)."""
    # "": the hand's own channels (its HandLcm.channels)
    command_channel: str = ""
    status_channel: str = ""
    # The fingertip forces' channel, for a hand whose status carries none (the
    # Allegro's: Drake's lcmt_scope beside lcmt_allegro_status); "": the hand's own.
    sensor_channel: str = ""
    status_rate: float = 300.0              # Hz, the driver's status (--rate)
    control_rate: float = 300.0             # Hz, the controller's command (--rate)
    # s without a command after which every motor goes idle (the worm gears hold).
    # Well under 100 ms: the last command's torque, held open-loop, moves a
    # squeezing finger within tens of ms (docs/hardware.md, the watchdog).
    watchdog_timeout: float = 0.02
    position_kp: float = 2.0                # N m/rad, position mode
    position_kd: float = 0.05               # N m s/rad, position and velocity modes
    # s the controller waits at start for the driver's first status
    status_wait: float = 20.0


@dc.dataclass
class LoopConfig:
    """A sampled, delayed control loop in one process, deterministic
    (bh_drake.sampled_station; docs/hardware.md, the period x delay map):
    the controllers update every ``period`` s on the measurements held at
    those instants, and their command reaches the plant ``delay`` s later, in
    whole plant steps. 0 and 0: the controllers at the plant's own step, no
    delay (every experiment's default). Over LCM the loop is the real one
    (lcm.control_rate), and these must stay 0."""
    period: float = 0.0                     # s, 0: the plant's step
    delay: float = 0.0                      # s, a whole number of plant steps


@dc.dataclass
class Config:
    preset: str = "default"
    duration: float = 3.0                   # s, joints experiment
    plant: MultibodyPlantConfig = dc.field(default_factory=default_plant_config)
    simulator: SimulatorConfig = dc.field(default_factory=SimulatorConfig)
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
    lcm: LcmConfig = dc.field(default_factory=LcmConfig)
    loop: LoopConfig = dc.field(default_factory=LoopConfig)


# What dataclass generates from the fields, and keeps if already present.
_GENERATED = ("__init__", "__repr__", "__eq__", "__match_args__")


def register_section(name: str, cls: type) -> type:
    """Add ``name`` (keys ``name.*``, defaults ``cls()``) to Config's sections:
    the parameters of an experiment only some hands run, registered by that
    hand's module when it is imported (as register_driver_config; load_config
    imports the table's hands first). Config is re-decorated in place, so every
    reference to it sees the section; a Config made before the registration
    has none. A name taken by another type is refused."""
    fields = Config.__dataclass_fields__
    if name in fields:
        if fields[name].type is not cls:
            raise ValueError(f"config section {name!r} is already {fields[name].type!r}")
        return cls
    for f in fields.values():
        setattr(Config, f.name, f)      # the field, defaults and all, as dataclass reads it
    for attr in _GENERATED:
        if attr in Config.__dict__:
            delattr(Config, attr)
    Config.__annotations__[name] = cls
    setattr(Config, name, dc.field(default_factory=cls))
    dc.dataclass(Config)
    return cls


def preset_yaml(name_or_path: str) -> tuple[str, str]:
    """A preset name (``paper``) or a YAML path -> (label, YAML text); the label
    is the path as given, so a message about the file names the file."""
    if name_or_path.endswith((".yaml", ".yml")):
        p = Path(name_or_path)
        if p.is_file():
            return name_or_path, p.read_text()
    elif name_or_path in resources.preset_names():
        return f"{name_or_path}.yaml", resources.preset_text(name_or_path)
    raise ConfigError("--config", name_or_path,
                      f"a YAML file or one of the presets {resources.preset_names()}")


def read_config(config: str | None = None, overrides: list[str] = (),
                base: Config | None = None) -> Config:
    """Defaults (or ``base``), then the YAML file or preset, then ``key=value``
    overrides; unchecked (bh_drake.load.load_config checks ranges too)."""
    cfg = Config() if base is None else copy.deepcopy(base)
    if config:
        label, text = preset_yaml(config)
        check_yaml_shape(label, text, cfg)
        try:
            cfg = yaml_load_typed(schema=Config, data=text, defaults=cfg)
        except (RuntimeError, ValueError, TypeError) as e:
            raise ConfigError(f"--config {label}", _first_line(e),
                              "keys and types of bh_drake.config.Config") from None
    for item in overrides:
        cfg = apply_override(cfg, item)
    return cfg


def check_yaml_shape(label: str, text: str, cfg: Config) -> None:
    """ConfigError naming the file and line of what pydrake's loader would
    report without either (a traceback, an AssertionError or a TypeError): a
    YAML syntax error, an empty file, a document that is not a mapping, an
    unknown key, a section given a scalar. The YAML is composed, not
    constructed, so the config's tags (``!DirectDriver``) need no loader."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        where = f"{label}:{mark.line + 1}" if mark else label
        context = f" {e.context} from line {e.context_mark.line + 1}" if e.context_mark \
            and e.context else ""
        raise ConfigError("--config", label, f"YAML syntax: {e.problem}{context}",
                          where) from None
    except yaml.YAMLError as e:
        raise ConfigError("--config", label, f"YAML syntax: {_first_line(e)}") from None
    if root is None:
        raise ConfigError("--config", label, "a YAML mapping of config sections, e.g. "
                          "'object: {mass: 0.2}'; the file is empty")
    _check_node(label, root, cfg, "")


def _check_node(label: str, node, target, prefix: str) -> None:
    """``node`` (a composed YAML node) against the config struct ``target``."""
    fields = _fields(target)
    where = f"{label}:{node.start_mark.line + 1}"
    if not isinstance(node, yaml.MappingNode):
        raise ConfigError(prefix[:-1] or "--config", _node_text(node) if prefix else label,
                          f"a mapping of its keys: {', '.join(fields)}", where)
    for key_node, value_node in node.value:
        key = f"{prefix}{key_node.value}"
        if key_node.value not in fields:
            raise ConfigError(key, _node_text(value_node), f"known keys at "
                              f"{prefix[:-1] or 'the top level'}: {', '.join(fields)}",
                              f"{label}:{key_node.start_mark.line + 1}")
        child = getattr(target, key_node.value)
        # A variant field (hand.driver) is checked by the typed loader: its tag picks the type.
        if _fields(child) and not _variants(_fields(target)[key_node.value]):
            _check_node(label, value_node, child, key + ".")


def _node_text(node) -> str:
    return node.value if isinstance(node, yaml.ScalarNode) else f"a {node.id}"


def _first_line(e: Exception) -> str:
    return str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__


def _fields(node) -> dict:
    """{name: type} of a dataclass or a pydrake config struct (``__fields__``)."""
    if dc.is_dataclass(node):
        hints = typing.get_type_hints(type(node))
        return {f.name: hints[f.name] for f in dc.fields(node)}
    if hasattr(type(node), "__fields__"):
        return {f.name: f.type for f in type(node).__fields__}
    return {}


def _variants(ftype) -> tuple:
    """The alternatives of a Union field type (() if it is not one)."""
    if typing.get_origin(ftype) in (typing.Union, types.UnionType):
        return typing.get_args(ftype)
    return ()


def _field_type(cfg: Config, key: str, text: str):
    """(the type of the leaf ``key`` names, {prefix: YAML tag} of the variant
    fields on its way); ConfigError naming the known keys if none. At a variant
    field the next part of the key picks the alternative: the current one if
    it has that key, else the first that does."""
    node, parts, tags, variants = cfg, key.split("."), {}, ()
    for i, part in enumerate(parts):
        fields = _fields(node)
        if part not in fields:
            where = ".".join(parts[:i]) or "the top level"
            known = dict.fromkeys(k for v in variants for k in _fields(v())) or fields
            raise ConfigError(key, text, f"known keys at {where}: {', '.join(known) or 'none'}")
        child = getattr(node, part)
        variants = _variants(fields[part])
        if variants and i < len(parts) - 1:
            having = [v for v in variants if parts[i + 1] in _fields(v())]
            if having and parts[i + 1] not in _fields(child):
                child = having[0]()
            tags[".".join(parts[:i + 1])] = "!" + type(child).__name__
        node = child
        if i < len(parts) - 1 and not _fields(node) and not variants:
            raise ConfigError(key, text, f"{'.'.join(parts[:i + 1])} has no sub-keys")
    if _fields(node):
        raise ConfigError(key, text, f"a sub-key of {key}: {', '.join(_fields(node))}")
    return fields[parts[-1]], tags


def allowed_for(ftype) -> str:
    """What a value of type ``ftype`` may be, in words."""
    if ftype is bool:
        return "true or false"
    if ftype is float:
        return "a number"
    if ftype is int:
        return "an integer"
    if ftype is str:
        return "a string"
    if typing.get_origin(ftype) is list:
        inner = typing.get_args(ftype)[0]
        return ("a list of numbers, e.g. [0.04, 0.04, 0.04]" if inner is float
                else "a list of names, e.g. [hosm, ctc]")
    return f"a value of type {getattr(ftype, '__name__', ftype)}"


def apply_override(cfg: Config, item: str) -> Config:
    """``dotted.key=value``: the value is read as YAML and loaded through
    ``yaml_load_typed`` (the same path as a config file), onto ``cfg``."""
    if "=" not in item:
        raise ConfigError(item, "", "dotted.key=value")
    key, text = (s.strip() for s in item.split("=", 1))
    ftype, tags = _field_type(cfg, key, text)
    try:
        value = yaml_load_data(f"v: {text}")["v"] if text else None
    except RuntimeError:
        value = text
    if ftype is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if typing.get_origin(ftype) is list and not isinstance(value, list):
        value = [value]             # a single name or number: a list of one
    parts = key.split(".")
    for i in reversed(range(len(parts))):
        tag = tags.get(".".join(parts[:i + 1]))
        value = {parts[i]: value if tag is None else {**value, "_tag": tag}}
    try:
        return yaml_load_typed(schema=Config, data=yaml_dump(value), defaults=cfg)
    except (RuntimeError, ValueError, TypeError):
        raise ConfigError(key, text, allowed_for(ftype)) from None


def to_dict(cfg: Config) -> dict:
    """The config as plain data (Drake's config types included), for JSON."""
    return yaml_load_data(yaml_dump_typed(cfg))


def from_dict(data: dict) -> Config:
    """The inverse of ``to_dict``: a Config from plain data (unchecked)."""
    return yaml_load_typed(schema=Config, data=yaml_dump(data), defaults=Config())
