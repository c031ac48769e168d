"""The one table of controllers: every name the configs, the CLI, the tables,
the plot legends and the sweeps accept.

Three spaces, each with its own ports (checked on every factory's system):

- ``joint`` (``joints.controllers``): Drake's InverseDynamicsController ports,
  inputs ``estimated_state`` [q; v] (2 nq = 16), ``desired_state`` (2 m),
  ``desired_acceleration`` (m) -> output ``generalized_force`` (m, N m), m the
  hand's actuators (``ports``): its nq joints, or on a hand with an actuator
  map its motors (bh_drake.hands), with an optional ``actuator_map_state``
  input when the map has a state (ActuatorMap.state_size).
- ``grasp`` (``grasp.controllers``): the X_d generator in front of the
  impedance filter (eq. 32): input ``normal_forces`` (n, N, one per finger)
  -> output ``desired_position`` (n, m along each push direction, 0 = the
  surface).
- ``object`` (``manipulation.controllers``): inputs ``hand_state`` (2 nq),
  ``object_state`` (13) and ``desired_motion`` (18), optionally
  ``contact_points``, ``contact_normals``, ``contact_moments`` (3n),
  ``internal_force`` (n), ``previous_torque`` (m) and ``phase`` (1: it
  drives from phase 2 on) -> output ``generalized_force`` (m, N m).

A user's factory is called as ``factory(controller_plant, cfg, setup)``: the
controllers' own hand plant (masses scaled by uncertainty.mass_scale), the
config (its plant.time_step the controllers' step: behind a sampled loop its
period, over LCM 1 / lcm.control_rate; Scenario.controllers_config) and the
grasp setup (bh_drake.grasp_setup.GraspSetup, computed once before wiring;
None in the joints experiment). The built-in ones are built from the
scenario itself (bh_drake.scenario.Scenario: the hand, ``control_step``). A factory of the old form
``factory(controller_plant, cfg)`` is refused with one line.

A user's own controller is named by a dotted path ``package.module:factory``
in any of the three lists; it runs in the same experiment as the built-in
ones and appears in metrics.json under that string.
"""
from __future__ import annotations

import importlib
import inspect
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np
from pydrake.systems.controllers import InverseDynamicsController

from .config import Config, ConfigError
from .grasp_setup import GraspSetup
from .actuator_map import MAP_STATE_INPUT
from .hand_interface.base import Hand
from .plant import make_controller_plant, object_inertia
from .scenario import Scenario
from .systems.adaptive_force_trajectory import AdaptiveForceTrajectory
from .systems.impedance_setpoint import ImpedanceSetpoint
from .systems.inverse_dynamics_servo import InverseDynamicsServo
from .systems.object_sliding_mode_controller import ObjectSlidingModeController
from .systems.sliding_mode_joint_controller import SlidingModeJointController

SPACES = {"joint": "joints.controllers", "grasp": "grasp.controllers",
          "object": "manipulation.controllers"}


def ports(space: str, hand: Hand):
    """(required inputs, optional inputs, output) of ``space`` with their sizes,
    on ``hand``: nq joints, m actuators (a joint controller's references and
    torque are in the actuator space)."""
    nq, m, n = hand.num_joints(), hand.num_actuators(), hand.num_fingers()
    if space == "joint":
        coordinates = hand.actuator_map()
        optional = {MAP_STATE_INPUT: coordinates.state_size} \
            if coordinates is not None and coordinates.state_size else {}
        return ({"estimated_state": 2 * nq, "desired_state": 2 * m,
                 "desired_acceleration": m}, optional, ("generalized_force", m))
    if space == "grasp":
        return ({}, {"normal_forces": n}, ("desired_position", n))
    return ({"hand_state": 2 * nq, "object_state": 13, "desired_motion": 18},
            {"contact_points": 3 * n, "contact_normals": 3 * n, "contact_moments": 3 * n,
             "internal_force": n, "previous_torque": m, "phase": 1},
            ("generalized_force", m))


@dataclass(frozen=True)
class ControllerEntry:
    name: str
    space: str
    factory: Callable          # factory(controller_plant, cfg, setup) -> System
    paper_name: str            # the label in tables and plot legends
    description: str
    color: str = "k"
    linestyle: str = "-"
    one_actuator_per_joint: bool = False   # only on a hand without an actuator map
    build: Callable | None = None          # a built-in's build(controller_plant, scenario, setup)


def _sliding(law: str | None, alpha: float | None = None):
    def build(controller_plant, sc: Scenario, setup):
        coordinates = sc.hand.actuator_map()
        ctrl = SlidingModeJointController(controller_plant, sc.cfg.joint_hosm, law,
                                          sc.control_step, alpha=alpha,
                                          coordinates=coordinates)
        # In joint coordinates its torque is Drake's inverse dynamics, in C++.
        return ctrl if coordinates is not None else InverseDynamicsServo(ctrl, controller_plant)
    return build


def _computed_torque(controller_plant, sc: Scenario, setup):
    """Drake's InverseDynamicsController (computed torque, no integral) with
    kp = lam k and kd = lam + k: the poles -lam, -k of the sliding-mode
    controllers' nominal error dynamics, so the only difference is the robust term.
    On a hand's motors (an actuator map, which Drake's controller cannot
    express) it is the sliding-mode controller's nominal law, the same poles,
    alpha = 0."""
    if sc.hand.actuator_map() is not None:
        return _sliding("first_order", alpha=0.0)(controller_plant, sc, setup)
    h = sc.cfg.joint_hosm
    n = controller_plant.num_velocities()
    return InverseDynamicsController(
        controller_plant, kp=np.full(n, h.lam * h.k), ki=np.zeros(n),
        kd=np.full(n, h.lam + h.k), has_reference_acceleration=True)


def _computed_torque_integral(controller_plant, sc: Scenario, setup):
    """Drake's InverseDynamicsController with its integral term: the error
    dynamics e''' + kd e'' + kp e' + ki e = 0 (e' = de/dt) have the poles -lam, -k
    and -c (c = joint_hosm.integral_pole): kd = lam + k + c, kp = lam k + c (lam
    + k), ki = c lam k. The baseline that has an integral, as the super-twisting's
    z is, and no robust term; with c = 0 it is ``ctc``."""
    h = sc.cfg.joint_hosm
    lam, k, c = h.lam, h.k, h.integral_pole
    n = controller_plant.num_velocities()
    return InverseDynamicsController(
        controller_plant, kp=np.full(n, lam * k + c * (lam + k)), ki=np.full(n, c * lam * k),
        kd=np.full(n, lam + k + c), has_reference_acceleration=True)


def _afim(controller_plant, sc: Scenario, setup: GraspSetup):
    return AdaptiveForceTrajectory(setup.force_targets, setup.stiffness_estimate, sc.cfg.afim,
                                   sc.control_step, setup.t_grasp)


def _imc(controller_plant, sc: Scenario, setup: GraspSetup):
    """X_d at the controller's model penetration at each target: the same
    knowledge of the stiffness that AFIM's a(0) = F_d / k_est starts from."""
    return ImpedanceSetpoint(setup.imc_setpoint)


def _imc_surface(controller_plant, sc: Scenario, setup: GraspSetup):
    return ImpedanceSetpoint(np.zeros_like(setup.force_targets))


def _object_law(law: str | None):
    def build(controller_plant, sc: Scenario, setup: GraspSetup):
        cfg = sc.cfg
        scale = cfg.manipulation.object_mass_scale
        inertia = object_inertia(cfg.object, setup.object_size).CalcRotationalInertia()
        model = (scale * cfg.object.mass, scale * inertia.CopyToFullMatrix3())
        return ObjectSlidingModeController(controller_plant, model, cfg.manipulation, law,
                                           sc.control_step, setup,
                                           sc.hand.object_contacts)
    return build


def _public(build):
    """A built-in's ``factory(controller_plant, cfg, setup=None)``, the users'
    form (a plug-in may wrap a built-in), on the scenario of cfg (its
    plant.time_step the controllers' step, as a user's factory is given it)."""
    def factory(controller_plant, cfg, setup=None):
        sc = Scenario.of(cfg)
        return build(controller_plant, replace(sc, control_step=cfg.plant.time_step), setup)
    return factory


def _entries(space, rows):
    return {r[0]: ControllerEntry(r[0], space, _public(r[1]), *r[2:], build=r[1])
            for r in rows}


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
        ("smc_adaptive", _sliding("adaptive_first_order"), "SMC (adaptive gain)",
         "first-order sliding mode with HOSM's gain adaptation", "sienna", "-."),
        ("ctc", _computed_torque, "CTC",
         "computed torque with the same poles, no robust term", "tab:red", "--"),
        ("ctc_integral", _computed_torque_integral, "CTC (integral)",
         "computed torque with an integral term: poles -lam, -k, -integral_pole",
         "darkred", ":", True),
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

# Colours no built-in controller uses, so a plug-in's line stands apart from them.
_PLUGIN_COLORS = ("tab:green", "tab:brown", "tab:pink", "tab:olive", "tab:gray", "gold")


def _plugin_color(name: str) -> str:
    """A user controller's colour: fixed by its name, the same in every figure."""
    return _PLUGIN_COLORS[sum(map(ord, name)) % len(_PLUGIN_COLORS)]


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
    return ControllerEntry(name, space, _import_factory(space, name), name,
                           "user controller", _plugin_color(name), "-.")


def label(space: str, name: str) -> str:
    e = REGISTRY[space].get(name)
    return e.paper_name if e else name


def style(space: str, name: str) -> tuple[str, str]:
    e = REGISTRY[space].get(name)
    return (e.color, e.linestyle) if e else (_plugin_color(name), "-.")


def port_problem(system, space: str, hand: Hand) -> str:
    """Why ``system`` lacks the ports of ``space`` on ``hand`` ('' if it has them)."""
    required, optional, (out, out_size) = ports(space, hand)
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


def _takes_setup(factory) -> bool:
    """Whether ``factory`` accepts (controller_plant, cfg, setup)."""
    try:
        params = inspect.signature(factory).parameters.values()
    except (TypeError, ValueError):         # a builtin or C++ callable: trust it
        return True
    positional = [p for p in params if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    return len(positional) >= 3 or any(p.kind == p.VAR_POSITIONAL for p in params)


def make(space: str, name: str, controller_plant, scenario: Scenario | Config,
         setup: GraspSetup | None = None):
    """The controller ``name`` of ``space`` as a Drake System (ports checked),
    from ``factory(controller_plant, cfg, setup)`` (a built-in's
    ``build(controller_plant, scenario, setup)``)."""
    sc = Scenario.of(scenario)
    e = entry(space, name)
    if e.build is not None:
        system = e.build(controller_plant, sc, setup)
    elif not _takes_setup(e.factory):
        raise ConfigError(SPACES[space], name, "a factory(controller_plant, cfg, setup): "
                          "this one takes 2 arguments, the form before bh_drake 0.3")
    else:
        system = _make_plugin(space, name, e.factory,
                              (controller_plant, sc.controllers_config(), setup))
    problem = port_problem(system, space, sc.hand)
    if problem:
        raise ConfigError(SPACES[space], name, f"a System with the {space} ports: {problem}")
    return system


def _make_plugin(space: str, name: str, factory, args):
    """A user's factory called on ``args``; whatever it raises (but a
    ConfigError) named in one line against its key."""
    try:
        return factory(*args)
    except ConfigError:
        raise
    except Exception as err:
        raise ConfigError(SPACES[space], name,
                          f"a factory that builds ({type(err).__name__}: {err})") from None


def check(scenario: Scenario | Config, space: str, setup: GraspSetup | None = None) -> None:
    """Every name of ``space``'s list is known; dotted paths import and build a
    system with the right ports, given ``setup`` (ConfigError otherwise)."""
    sc = Scenario.of(scenario)
    listed = names(sc.cfg, space)
    if not listed:
        raise ConfigError(SPACES[space], listed, "a non-empty list")
    dotted = [n for n in listed if is_dotted(n)]
    for n in listed:
        if entry(space, n).one_actuator_per_joint and sc.hand.actuator_map() is not None:
            direct = [m for m, e in REGISTRY[space].items() if not e.one_actuator_per_joint]
            raise ConfigError(SPACES[space], n, f"one of {', '.join(direct)} on this hand "
                              f"({n} needs one actuator per joint; its motors have none)")
    if dotted:
        plant = make_controller_plant(sc)
        for n in dotted:
            make(space, n, plant, sc, setup)


def names(cfg: Config, space: str) -> list[str]:
    """The controller names cfg lists for ``space``."""
    section, field = SPACES[space].split(".")
    return list(getattr(getattr(cfg, section), field))
