"""Command line: ``bh-drake SUBCOMMAND --out DIR [--config F] [--set key=value]...``.

Bad input (unknown subcommand or key, wrong type, value out of range, an
object the hand cannot grasp, a controller that does not import or has the
wrong ports) exits with code 2 and one line naming the key, the value and what
is allowed, before anything is built or simulated.
"""
import argparse
import sys
from pathlib import Path

from . import report
from .bench import run_bench
from .config import ConfigError, load_config
from .experiments.breakaway import run_breakaway
from .experiments.joint_studies import run_with_studies
from .experiments.run_all import run_all
from .experiments.table import EXPERIMENTS
from .sweep.cli import add_sweep_commands

HELP = {"joints": "free-space joint tracking, HOSM vs SMC vs CTC (Figs 3-5)",
        "grasp": "grasp force control, AFIM vs IMC (Fig 8)",
        "manipulate": "object manipulation, object-space HOSM vs CTC (Figs 6-7)",
        "run": "all experiments and the approach-grasp-manipulate pipeline",
        "bench": "real-time factors of the experiments (JSON)",
        "breakaway": "the BH8-280 closing on a cylinder: breakaway clutches and their reset"}
SUBCOMMANDS = tuple(HELP)
NEEDS_GRASP = ("grasp", "manipulate", "run")


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        # One line, no usage block: the message names what was wrong.
        if "invalid choice" in message:
            bad = message.split("invalid choice:")[1].split("(")[0].strip().strip("'")
            from .sweep.cli import HELP as SWEEP_HELP
            allowed = ", ".join(SUBCOMMANDS + tuple(SWEEP_HELP))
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
    add_sweep_commands(sub)
    return p


def _load(args):
    """The checked config (and, for the grasp experiments, a grasp plan); for
    ``run`` also the paper preset with the same overrides (None if it is the config)."""
    # The breakaway demonstration is the real hand's: hand.model=bh8_280 comes
    # first, so a user's --set can only change it to something refused.
    overrides = (["hand.model=bh8_280"] if args.command == "breakaway" else []) + args.overrides
    cfg = load_config(args.config, overrides)
    if args.command == "breakaway" and cfg.hand.model != "bh8_280":
        raise ConfigError("hand.model", cfg.hand.model, "bh8_280 (breakaway is the real hand's)")
    if args.command == "bench" and cfg.hand.model != "paper":
        raise ConfigError("hand.model", cfg.hand.model,
                          "paper for bench (its torque-replay floor drives the 8 joints)")
    paper = None
    if args.command == "run" and args.config != "paper":
        paper = load_config("paper", args.overrides)
    if args.command in NEEDS_GRASP:
        from .grasp_setup import make_grasp_setup
        setup = make_grasp_setup(cfg)     # an ungraspable object is bad input, found now
        if cfg.hand.model == "bh8_280" and args.command in ("manipulate", "run"):
            from .bh8_grasp import check_motion
            check_motion(cfg, setup)      # what its 4 motors cannot move, refused now
    return cfg, paper


def _run(command: str, cfg, out: Path, meshcat, paper=None) -> None:
    if command in EXPERIMENTS:
        exp = EXPERIMENTS[command]
        exp.print_table({k: r.metrics for k, r in
                         run_with_studies(exp, cfg, out, meshcat).items()})
    elif command == "run":
        run_all(cfg, out, meshcat, paper)
    elif command == "bench":
        run_bench(cfg, out)
    elif command == "breakaway":
        report.print_breakaway_table(run_breakaway(cfg, out, meshcat).metrics)


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    if hasattr(args, "handler"):          # the sweep subcommands (bh_drake/sweep/cli.py)
        return args.handler(args)
    if args.meshcat and args.command == "bench":
        print("bh-drake: error: --meshcat is not available with bench (allowed: joints, "
              "grasp, manipulate, run; benchmarks run without visualization)", file=sys.stderr)
        return 2
    try:
        cfg, paper = _load(args)
    except ConfigError as e:
        print(f"bh-drake: error: {e}", file=sys.stderr)
        return 2
    from .experiments.common import ExperimentFailed
    from .simulation import set_quiet
    set_quiet(args.quiet)
    meshcat = None
    if args.meshcat:
        from .visualization import start_meshcat
        meshcat = start_meshcat()
    try:
        _run(args.command, cfg, args.out, meshcat, paper)
    except ExperimentFailed as e:
        print(f"bh-drake: {args.command} stopped early: {e} (logs and metrics written "
              f"to {args.out})", file=sys.stderr)
        return 1
    print(f"outputs in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
