"""The one table of controllers: every name the configs, the CLI, the tables,
the plot legends and the sweeps accept.

Three spaces, each with its own ports (checked on every factory's system):

- ``joint`` (``joints.controllers``): Drake's InverseDynamicsController ports,
  inputs ``estimated_state`` [q; v] (16), ``desired_state`` [q_d; v_d] (16),
  ``desired_acceleration`` (8) -> output ``generalized_force`` (8, N m). With
  ``hand.model`` bh8_280 the references and the torque are the 4 motors'
  (``desired_state`` 8, ``desired_acceleration`` 4 -> 4 motor torques, N m at
  the proximal-joint-equivalent), with an optional ``clutch_engaged`` (3) input
  (``ports``; bh_drake.bh8).
- ``grasp`` (``grasp.controllers``): the X_d generator in front of the
  impedance filter (eq. 32): input ``normal_forces`` (3, N) -> output
  ``desired_position`` (3, m along each push direction, 0 = the surface).
- ``object`` (``manipulation.controllers``): inputs ``hand_state`` (16),
  ``object_state`` (13) and ``desired_motion`` (18), optionally
  ``contact_points``, ``contact_normals``, ``contact_moments`` (9),
  ``internal_force`` (3), ``previous_torque`` (8) and ``phase`` (1: it
  drives from phase 2 on) -> output ``generalized_force`` (8, N m).

Every factory is called as ``factory(controller_plant, cfg)``: the
controllers' own hand plant (masses scaled by uncertainty.mass_scale) and the
config. What a grasp or object controller needs from the grasp plan it gets
from ``bh_drake.grasp_setup.make_grasp_setup(cfg)``.

A user's own controller is named by a dotted path ``package.module:factory``
in any of the three lists; it runs in the same experiment as the built-in
ones and appears in metrics.json under that string.
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .config import Config, ConfigError

SPACES = {"joint": "joints.controllers", "grasp": "grasp.controllers",
          "object": "manipulation.controllers"}

# (required inputs, optional inputs, output) with their sizes.
PORTS = {
    "joint": ({"estimated_state": 16, "desired_state": 16, "desired_acceleration": 8}, {},
              ("generalized_force", 8)),
    "grasp": ({}, {"normal_forces": 3}, ("desired_position", 3)),
    "object": ({"hand_state": 16, "object_state": 13, "desired_motion": 18},
               {"contact_points": 9, "contact_normals": 9, "contact_moments": 9,
                "internal_force": 3, "previous_torque": 8, "phase": 1},
               ("generalized_force", 8)),
}


@dataclass(frozen=True)
class ControllerEntry:
    name: str
    space: str
    factory: Callable          # factory(controller_plant, cfg) -> System
    paper_name: str            # the label in tables and plot legends
    description: str
    color: str = "k"
    linestyle: str = "-"


def _motor_maps(cfg: Config) -> dict:
    """The BH8-280's motor coordinates (bh_drake.bh8) for a joint controller; {}
    for the paper's hand (8 independent joints)."""
    if cfg.hand.model != "bh8_280":
        return {}
    from . import bh8
    return {"motor_map_of": bh8.motor_map, "projection": bh8.motor_projection()}


def _sliding(law: str | None, alpha: float | None = None):
    def factory(controller_plant, cfg: Config):
        from .systems.sliding_mode_joint_controller import SlidingModeJointController
        h = cfg.joint_hosm
        return SlidingModeJointController(
            controller_plant, h.lam, h.k, h.alpha if alpha is None else alpha,
            law or h.variant, cfg.plant.time_step,
            adapt_boundary=h.adapt_boundary, adapt_rate=h.adapt_rate,
            adapt_decay=h.adapt_decay, alpha_max=h.alpha_max, **_motor_maps(cfg))
    return factory


def _computed_torque(controller_plant, cfg: Config):
    """Drake's InverseDynamicsController (computed torque, no integral) with
    kp = lam k and kd = lam + k: the poles -lam, -k of the sliding-mode
    controllers' nominal error dynamics, so the only difference is the robust term.
    On the BH8-280's motors (which Drake's controller cannot express) it is the
    sliding-mode controller's nominal law, the same poles, alpha = 0."""
    if cfg.hand.model == "bh8_280":
        return _sliding("first_order", alpha=0.0)(controller_plant, cfg)
    from pydrake.systems.controllers import InverseDynamicsController
    h = cfg.joint_hosm
    n = controller_plant.num_velocities()
    return InverseDynamicsController(
        controller_plant, kp=np.full(n, h.lam * h.k), ki=np.zeros(n),
        kd=np.full(n, h.lam + h.k), has_reference_acceleration=True)


def _afim(controller_plant, cfg: Config):
    from .grasp_setup import make_grasp_setup
    from .systems.adaptive_force_trajectory import AdaptiveForceTrajectory
    s = make_grasp_setup(cfg)
    return AdaptiveForceTrajectory(s.force_targets, s.stiffness_estimate, cfg.afim,
                                   cfg.plant.time_step, s.t_grasp)


def _imc(controller_plant, cfg: Config):
    """X_d at the controller's model penetration at each target: the same
    knowledge of the stiffness that AFIM's a(0) = F_d / k_est starts from."""
    from .grasp_setup import make_grasp_setup
    from .systems.impedance_setpoint import ImpedanceSetpoint
    return ImpedanceSetpoint(make_grasp_setup(cfg).imc_setpoint)


def _imc_surface(controller_plant, cfg: Config):
    from .systems.impedance_setpoint import ImpedanceSetpoint
    return ImpedanceSetpoint(np.zeros(3))


def _object_law(law: str | None):
    def factory(controller_plant, cfg: Config):
        from .grasp_setup import make_grasp_setup
        from .plant import object_inertia
        from .systems.object_sliding_mode_controller import ObjectSlidingModeController
        s = make_grasp_setup(cfg)
        m, scale = cfg.manipulation, cfg.manipulation.object_mass_scale
        inertia = object_inertia(cfg.object, s.object_size).CalcRotationalInertia()
        return ObjectSlidingModeController(
            controller_plant, scale * cfg.object.mass, scale * inertia.CopyToFullMatrix3(),
            m.lam, m.k, m.alpha, law, cfg.plant.time_step, s.plan.n_W,
            alpha_rotation=m.alpha_rotation, manipulable=s.manipulable)
    return factory


def _entries(space, rows):
    return {r[0]: ControllerEntry(r[0], space, *r[1:]) for r in rows}


REGISTRY: dict[str, dict[str, ControllerEntry]] = {
    "joint": _entries("joint", [
        ("hosm", _sliding(None), "HOSM",
         "gain-adaptive super-twisting sliding mode on s = de + lam e (eq. 23-31; "
         "joint_hosm.variant)", "tab:blue", "-"),
        ("hosm_fixed", _sliding("super_twisting"), "HOSM (fixed gain)",
         "super-twisting with the fixed integral gain alpha", "tab:cyan", "-"),
        ("hosm_qc", _sliding("quasi_continuous"), "HOSM (quasi-continuous)",
         "Levant's quasi-continuous law on e, eq. 28 as read here", "tab:purple", "-"),
        ("smc", _sliding("first_order"), "SMC",
         "first-order sliding mode, alpha sign(s)", "tab:orange", "-"),
        ("ctc", _computed_torque, "CTC",
         "computed torque with the same poles, no robust term", "tab:red", "--"),
    ]),
    "grasp": _entries("grasp", [
        ("afim", _afim, "AFIM", "adaptive X_d (eq. 36-37) into the impedance filter",
         "tab:blue", "-"),
        ("imc", _imc, "IMC",
         "impedance filter with X_d at the model's penetration at F_d (fair baseline)",
         "tab:red", "--"),
        ("imc_surface", _imc_surface, "IMC (X_d at the surface)",
         "impedance filter with X_d at the nominal surface (the paper's reading)",
         "tab:orange", ":"),
    ]),
    "object": _entries("object", [
        ("hosm", _object_law("super_twisting"), "HOSM",
         "object-space super-twisting sliding mode (eq. 23-31, 35, 9-20)", "tab:blue", "-"),
        ("ctc", _object_law(None), "CTC",
         "object-space computed torque, the same poles, no robust term", "tab:red", "--"),
    ]),
}

_PLUGIN_COLORS = ("tab:green", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray")


def is_dotted(name: str) -> bool:
    return ":" in name


def _import_factory(space: str, name: str) -> Callable:
    module_name, _, attr = name.partition(":")
    key = SPACES[space]
    try:
        module = importlib.import_module(module_name)
    except Exception as e:          # a user's module may fail in any way
        raise ConfigError(key, name, f"an importable package.module:factory "
                          f"({type(e).__name__}: {e})") from None
    factory = getattr(module, attr, None)
    if not callable(factory):
        raise ConfigError(key, name, f"a callable {attr!r} in module {module_name}")
    return factory


def entry(space: str, name: str) -> ControllerEntry:
    """The registry's entry, or one made for a dotted path (imported now)."""
    if name in REGISTRY[space]:
        return REGISTRY[space][name]
    if not is_dotted(name):
        raise ConfigError(SPACES[space], name, "one of " + ", ".join(REGISTRY[space])
                          + " or a dotted path package.module:factory")
    color = _PLUGIN_COLORS[sum(map(ord, name)) % len(_PLUGIN_COLORS)]
    return ControllerEntry(name, space, _import_factory(space, name), name,
                           "user controller", color, "-.")


def label(space: str, name: str) -> str:
    e = REGISTRY[space].get(name)
    return e.paper_name if e else name


def style(space: str, name: str) -> tuple[str, str]:
    e = REGISTRY[space].get(name)
    return (e.color, e.linestyle) if e else ("tab:green", "-.")


def ports(space: str, hand_model: str = "paper"):
    """PORTS[space]; on the BH8-280 a joint controller's references and torque
    are in its 4 motor coordinates ([w_d; w_d'] 8, a_d 4 -> 4 motor torques, N m)."""
    if space != "joint" or hand_model != "bh8_280":
        return PORTS[space]
    from .bh8 import NUM_MOTORS as m
    return ({"estimated_state": 16, "desired_state": 2 * m, "desired_acceleration": m},
            {"clutch_engaged": 3}, ("generalized_force", m))


def port_problem(system, space: str, hand_model: str = "paper") -> str:
    """Why ``system`` lacks the ports of ``space`` ('' if it has them)."""
    required, optional, (out, out_size) = ports(space, hand_model)
    inputs = {system.get_input_port(i).get_name(): system.get_input_port(i).size()
              for i in range(system.num_input_ports())}
    outputs = {system.get_output_port(i).get_name(): system.get_output_port(i).size()
               for i in range(system.num_output_ports())}
    for port, size in {**required, **optional}.items():
        if port in required and port not in inputs:
            return f"no input port {port!r} ({size})"
        if port in inputs and inputs[port] != size:
            return f"input port {port!r} has size {inputs[port]}, not {size}"
    if outputs.get(out) != out_size:
        return f"no output port {out!r} of size {out_size}"
    return ""


def make(space: str, name: str, controller_plant, cfg: Config):
    """The controller ``name`` of ``space`` as a Drake System (ports checked)."""
    e = entry(space, name)
    try:
        system = e.factory(controller_plant, cfg)
    except ConfigError:
        raise
    except Exception as err:
        if not is_dotted(name):
            raise
        raise ConfigError(SPACES[space], name,
                          f"a factory that builds ({type(err).__name__}: {err})") from None
    problem = port_problem(system, space, cfg.hand.model)
    if problem:
        raise ConfigError(SPACES[space], name, f"a System with the {space} ports: {problem}")
    return system


def check(cfg: Config, space: str) -> None:
    """Every name of ``space``'s list is known; dotted paths import and build a
    system with the right ports (ConfigError otherwise)."""
    names = _names(cfg, space)
    if not names:
        raise ConfigError(SPACES[space], names, "a non-empty list")
    dotted = [n for n in names if is_dotted(n)]
    for n in names:
        entry(space, n)
    if dotted:
        from .plant import make_controller_plant
        plant = make_controller_plant(cfg)
        for n in dotted:
            make(space, n, plant, cfg)


def _names(cfg: Config, space: str) -> list[str]:
    section, field = SPACES[space].split(".")
    return list(getattr(getattr(cfg, section), field))
