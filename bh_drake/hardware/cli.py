"""The hardware path's command line: ``bh-drake driver-sim``, ``bh-drake
loop-study`` and the ``--lcm`` flags of ``grasp`` and ``joints``.

Bad input (a URL that would leave the host without --allow-network, a hand
without an LCM driver, a rate the plant cannot step) exits with code 2 and
one line naming the key, the value and what is allowed, before any socket is
opened or anything is built."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..checks import check_out
from ..config import ConfigError
from ..hand_interface.table import lcm_preset
from ..load import load_config
from ..scenario import Scenario
from .control import run_grasp_lcm, run_joints_lcm
from .driver_sim import WORLDS, run_driver_sim
from .interface import hand_lcm
from .lockstep import is_lockstep
from .network import DEFAULT_URL, check_url
from .study import run_study

HELP = {"driver-sim": "the hand's station in real time behind its LCM command and status",
        "loop-study": "grasp and joints under a control period x delay grid (JSON, figure)"}
LCM_EXPERIMENTS = ("grasp", "joints")


def _positive(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a number > 0, not {text!r}") from None
    if not v > 0:
        raise argparse.ArgumentTypeError(f"a number > 0, not {text!r}")
    return v


def _world(text: str) -> str:
    if text not in WORLDS:
        raise argparse.ArgumentTypeError(f"{text!r} (allowed: {', '.join(WORLDS)})")
    return text


def add_lcm_flags(parser, driver: bool = False) -> None:
    """--lcm, --allow-network and --rate on ``parser`` (a run over LCM)."""
    parser.add_argument("--lcm", metavar="URL", default=DEFAULT_URL if driver else None,
                        help="run against the hand over LCM at URL (udpm://GROUP:PORT?ttl=0)"
                        + (f"; default {DEFAULT_URL}" if driver else
                           "; memq://: in lockstep with a driver in this process"))
    parser.add_argument("--allow-network", action="store_true",
                        help="allow a URL with ttl > 0 (its messages leave the host)")
    parser.add_argument("--rate", type=_positive, metavar="HZ",
                        help=("the status rate (lcm.status_rate, default 300)" if driver
                              else "the control loop's rate (lcm.control_rate, default 300)"))
    if not driver:
        parser.add_argument("--stop-at", type=_positive, metavar="S",
                            help="with --lcm memq://: the controller stops at S s of "
                                 "simulated time, as if killed; the driver runs on 0.5 s")


def add_hardware_commands(sub) -> None:
    """Adds ``driver-sim`` and ``loop-study`` to the subparsers ``sub``; each
    sets ``handler`` (args -> exit code)."""
    d = sub.add_parser("driver-sim", help=HELP["driver-sim"])
    add_lcm_flags(d, driver=True)
    d.add_argument("--duration", type=_positive, default=30.0, metavar="S",
                   help="seconds to run (default 30; SIGTERM or Ctrl-C stops it sooner)")
    d.add_argument("--world", type=_world, default="grasp",
                   help="grasp: the grasp experiment's box on its pedestal (default); "
                        "free: the hand alone (joints)")
    _common(d, lcm_preset())
    d.set_defaults(handler=driver_main)
    s = sub.add_parser("loop-study", help=HELP["loop-study"])
    s.add_argument("--periods", type=_positive, nargs="+", metavar="MS",
                   default=[1.0, 2.0, 3.3, 5.0], help="control periods (ms)")
    s.add_argument("--delays", type=float, nargs="+", metavar="MS",
                   default=[0.0, 1.0, 3.0, 5.0], help="delays (ms, whole plant steps)")
    _common(s, lcm_preset())
    s.set_defaults(handler=study_main)


def _common(p, config: str) -> None:
    p.add_argument("--out", type=Path, required=True, help="output folder")
    p.add_argument("--config", default=config, help=f"YAML file or preset (default {config})")
    p.add_argument("--set", dest="overrides", action="append", default=[],
                   metavar="KEY=VALUE", help="override one config key (repeatable)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")


def _error(message) -> int:
    print(f"bh-drake: error: {message}", file=sys.stderr)
    return 2


def lcm_config(args, rate_key: str, experiment: str):
    """The checked config of a run over LCM: the URL first (no socket is
    opened for a refused one), then --rate as lcm.<rate_key>, then the hand
    (its LCM driver, and ``experiment``: the one the run is, or its driver's
    world is set for)."""
    check_url(args.lcm, args.allow_network)
    if getattr(args, "stop_at", None) is not None and not is_lockstep(args.lcm):
        raise ConfigError("--stop-at", args.stop_at, "only with --lcm memq:// (lockstep)")
    overrides = list(args.overrides)
    if args.rate is not None:
        overrides.append(f"lcm.{rate_key}={args.rate!r}")
    cfg = load_config(args.config, overrides)
    for key in ("period", "delay"):
        if getattr(cfg.loop, key) != 0.0:
            raise ConfigError(f"loop.{key}", getattr(cfg.loop, key),
                              "0 with --lcm (the loop over LCM is the real one: lcm.control_rate)")
    scenario = Scenario.of(cfg)
    wiring = hand_lcm(scenario)
    scenario.hand.check_runs(cfg, experiment)
    if experiment not in wiring.experiments:
        raise ConfigError("hand.model", cfg.hand.model,
                          f"a hand whose driver over LCM runs {experiment} (this one's runs "
                          f"{', '.join(wiring.experiments)}: {wiring.why_not})")
    return cfg


def driver_main(args) -> int:
    try:
        check_out(args.out)
        if is_lockstep(args.lcm):
            raise ConfigError("--lcm", args.lcm, "udpm://GROUP:PORT?ttl=0 (memq:// runs the "
                              "driver in the controller's process: grasp --lcm memq://)")
        cfg = lcm_config(args, "status_rate", "grasp" if args.world == "grasp" else "joints")
    except ConfigError as e:
        return _error(e)
    metrics = run_driver_sim(cfg, args.lcm, args.duration, args.out, args.world)
    print(json.dumps(metrics, indent=2))
    print(f"outputs in {args.out}")
    return 0


def run_over_lcm(args) -> int:
    """``bh-drake grasp|joints --lcm URL``: the experiment's first controller
    against the hand over LCM (a driver must be running: driver-sim)."""
    if args.command not in LCM_EXPERIMENTS:
        return _error(f"--lcm is not available with {args.command} (allowed: "
                      f"{', '.join(LCM_EXPERIMENTS)})")
    if args.meshcat:
        return _error("--meshcat is not available with --lcm (the driver owns the plant; "
                      "allowed: a run without --lcm)")
    try:
        check_out(args.out)
        cfg = lcm_config(args, "control_rate", args.command)
    except ConfigError as e:
        return _error(e)
    run = run_grasp_lcm if args.command == "grasp" else run_joints_lcm
    metrics = run(cfg, args.lcm, args.out, stop_at=args.stop_at)
    print(json.dumps(metrics, indent=2))
    print(f"outputs in {args.out}")
    return 0


def study_main(args) -> int:
    try:
        cfg = load_config(args.config, args.overrides)
        for d in args.delays:
            if d < 0:
                raise ConfigError("--delays", d, "delays >= 0 ms")
    except ConfigError as e:
        return _error(e)
    lcm = Scenario.of(cfg).hand.lcm()
    run_study(cfg, [p * 1e-3 for p in args.periods], [d * 1e-3 for d in args.delays],
              args.out, lcm.retuned_preset if lcm is not None else None)
    print(f"outputs in {args.out}")
    return 0
