"""Command line: ``bh-drake SUBCOMMAND --out DIR [--config F] [--set key=value]...``.

Bad input (unknown subcommand or key, wrong type, value out of range, an
object the hand cannot grasp, a controller that does not import or has the
wrong ports) exits with code 2 and one line naming the key, the value and what
is allowed, before anything is built or simulated.
"""
import argparse
import sys
from pathlib import Path

from .bench import run_bench
from .checks import check_out
from .config import ConfigError
from .experiments.common import ExperimentFailed
from .experiments.table import EXPERIMENTS
from .grasp_setup import make_grasp_setup
from .hand_interface.table import hand_names, own_experiments
from .hardware.cli import HELP as HARDWARE_HELP
from .hardware.cli import LCM_EXPERIMENTS, add_hardware_commands, add_lcm_flags, run_over_lcm
from .load import load_config
from .run_all import run_all
from .scenario import Scenario
from .simulation import set_quiet
from .sweep.cli import HELP as SWEEP_HELP
from .sweep.cli import add_sweep_commands
from .sweep.joint_studies import run_with_studies
from .tune.cli import HELP as TUNE_HELP
from .tune.cli import add_tune_commands
from .visualization import start_meshcat

# The experiments only some hands run (Hand.own_experiments), by name: each its
# first hand in the table's order, and its HandExperiment.
HAND_EXPERIMENTS = own_experiments()
HELP = {"joints": "free-space joint tracking, HOSM vs SMC vs CTC (Figs 3-5)",
        "grasp": "grasp force control, AFIM vs IMC (Fig 8)",
        "manipulate": "object manipulation, object-space HOSM vs CTC (Figs 6-7)",
        "run": "all experiments and the approach-grasp-manipulate pipeline",
        "bench": "real-time factors of the experiments (JSON)",
        **{name: exp.help for name, (_, exp) in HAND_EXPERIMENTS.items()}}
SUBCOMMANDS = tuple(HELP)
NEEDS_GRASP = ("grasp", "manipulate", "run")


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        # One line, no usage block: the message names what was wrong.
        if "invalid choice" in message:
            bad = message.split("invalid choice:")[1].split("(")[0].strip().strip("'")
            allowed = ", ".join(SUBCOMMANDS + tuple(SWEEP_HELP) + tuple(TUNE_HELP)
                                + tuple(HARDWARE_HELP))
            message = f"unknown subcommand {bad!r} (allowed: {allowed})"
        print(f"bh-drake: error: {message}", file=sys.stderr)
        sys.exit(2)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="bh-drake", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True, metavar="SUBCOMMAND",
                           parser_class=_Parser)
    for name in SUBCOMMANDS:
        s = sub.add_parser(name, help=HELP[name])
        s.add_argument("--out", type=Path, required=True, help="output folder")
        s.add_argument("--config", default=None,
                       help="YAML file or preset name (default, paper)")
        s.add_argument("--set", dest="overrides", action="append", default=[],
                       metavar="KEY=VALUE", help="override one config key (repeatable)")
        s.add_argument("--meshcat", action="store_true",
                       help="show the runs in Meshcat (localhost only) and write "
                            "DIR/replay*.html")
        s.add_argument("--quiet", action="store_true",
                       help="no progress bars (none are shown when stderr is not a TTY)")
        if name in LCM_EXPERIMENTS:
            add_lcm_flags(s)          # the hand over LCM (bh_drake.hardware)
    add_sweep_commands(sub)
    add_tune_commands(sub)
    add_hardware_commands(sub)
    return p


def _load(args) -> tuple[Scenario, Scenario | None]:
    """The checked config, resolved (and, for the grasp experiments, planned:
    an object it cannot grasp is refused now); for ``run`` also the paper
    preset with the same overrides (None if it is the config)."""
    # An experiment only some hands run selects the first of them first, so a
    # user's --set can only change it to another that runs it.
    needs = hand_names(lambda h: args.command in h.own_experiments()) \
        if args.command in HAND_EXPERIMENTS else []
    overrides = ([f"hand.model={needs[0]}"] if needs else []) + args.overrides
    cfg = load_config(args.config, overrides)
    scenario = Scenario.of(cfg)
    hand = scenario.hand
    if needs and args.command not in hand.own_experiments():
        raise ConfigError("hand.model", cfg.hand.model,
                          f"one of {', '.join(needs)} (the hands that run {args.command})")
    if args.command == "bench" and hand.actuator_map() is not None:
        direct = hand_names(lambda h: h.actuator_map() is None)
        raise ConfigError("hand.model", cfg.hand.model,
                          f"{' or '.join(direct)} for bench (a hand with one actuator per "
                          "joint: its torque-replay floor drives the joints directly)")
    paper = None
    if args.command == "run" and args.config != "paper":
        paper = Scenario.of(load_config("paper", args.overrides))
    if args.command in NEEDS_GRASP:
        experiments = EXPERIMENTS if args.command == "run" else (args.command,)
        for experiment in experiments:    # one it does not list: before any plan
            hand.check_runs(cfg, experiment)
        setup = make_grasp_setup(scenario)    # an ungraspable object is bad input, found now
        for experiment in experiments:
            hand.check_experiment(cfg, experiment, setup)    # what the hand cannot run
    return scenario, paper


def _run(command: str, scenario: Scenario, out: Path, meshcat, paper=None) -> None:
    if command in EXPERIMENTS:
        exp = EXPERIMENTS[command]
        exp.print_table({k: r.metrics for k, r in
                         run_with_studies(exp, scenario, out, meshcat).items()},
                        scenario.hand.effort_limit())
    elif command == "run":
        run_all(scenario, out, meshcat, paper)
    elif command == "bench":
        run_bench(scenario.cfg, out)
    elif command in HAND_EXPERIMENTS:
        exp = scenario.hand.own_experiments()[command]
        exp.report(exp.run(scenario.cfg, out, meshcat).metrics)


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    if hasattr(args, "handler"):          # the sweep and hardware subcommands
        return args.handler(args)
    if getattr(args, "lcm", None) is not None:      # grasp|joints --lcm (bh_drake/hardware)
        return run_over_lcm(args)
    if getattr(args, "rate", None) is not None or getattr(args, "allow_network", False):
        print("bh-drake: error: --rate and --allow-network need --lcm URL (allowed: a run "
              "over LCM, docs/hardware.md)", file=sys.stderr)
        return 2
    if args.meshcat and args.command == "bench":
        print("bh-drake: error: --meshcat is not available with bench (allowed: joints, "
              "grasp, manipulate, run; benchmarks run without visualization)", file=sys.stderr)
        return 2
    try:
        check_out(args.out)
        scenario, paper = _load(args)
    except ConfigError as e:
        print(f"bh-drake: error: {e}", file=sys.stderr)
        return 2
    set_quiet(args.quiet)
    meshcat = None
    if args.meshcat:
        meshcat = start_meshcat()
    try:
        _run(args.command, scenario, args.out, meshcat, paper)
    except ExperimentFailed as e:
        print(f"bh-drake: {args.command} stopped early: {e} (logs and metrics written "
              f"to {args.out})", file=sys.stderr)
        return 1
    print(f"outputs in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
