"""The ``sc-drake`` command line.

Subcommands: ``demo`` (the main job), ``teleop``, ``identify`` and, as the toolkit grows, more.
Bad input exits with code 2 and a one-line message; no traceback.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

DEFAULT_OUT = Path("sc_drake_out")


class CliError(Exception):
    """A user-facing error: printed as one line, exit code 2."""


def not_a_scheduler(scheduler: str, err: OSError) -> CliError:
    """The error for a ``--scheduler`` that accepted a TCP connection but is no Dask scheduler
    (or went away): one line naming the argument."""
    return CliError(
        f"--scheduler: expected a Dask scheduler, got {scheduler!r} ({type(err).__name__}: {err})"
    )


class OneLineParser(argparse.ArgumentParser):
    """argparse with one-line errors, ``sc-drake <cmd>: --arg: expected ..., got X`` (exit 2).

    Sub-parsers made by :meth:`add_subparsers` are of the same class.
    """

    def error(self, message: str):  # type: ignore[override]
        from sc_drake.cli_checks import format_parser_error

        self.exit(2, f"{self.prog}: {format_parser_error(message)}\n")


def add_dry_run_argument(p: argparse.ArgumentParser) -> None:
    """``--dry-run``: check the arguments, print ``arguments OK`` and exit 0 (no simulation)."""
    p.add_argument(
        "--dry-run",
        action="store_true",
        help="check the arguments (files, folders, ranges, scheduler), print 'arguments OK' "
        "and exit without running anything",
    )


def dry_run_done(args: argparse.Namespace) -> bool:
    """True (after printing ``arguments OK``) when ``--dry-run`` was given."""
    if getattr(args, "dry_run", False):
        print("arguments OK", flush=True)
        return True
    return False


def _start_meshcat(port: int | None):
    from pydrake.geometry import Meshcat, MeshcatParams

    params = MeshcatParams()
    params.host = "localhost"
    if port is not None:
        params.port = port
    try:
        return Meshcat(params)
    except RuntimeError as err:
        where = f"port {port}" if port is not None else "any port in 7000-7999"
        raise CliError(f"--port: expected a free port, got {where} ({err})") from None


def add_preset_argument(p: argparse.ArgumentParser) -> None:
    """``--preset paper|tuned``: the shared controller's named preset (default ``paper``)."""
    from sc_drake.control.presets import PRESET_NAMES

    p.add_argument(
        "--preset",
        choices=PRESET_NAMES,
        default=PRESET_NAMES[0],
        help="shared-control preset: 'paper' (the equations as written, default) or 'tuned'",
    )


# ----------------------------------------------------------------------------- teleop
def cmd_teleop(args: argparse.Namespace) -> int:
    """Drive the excavator by hand in Meshcat, in real time."""
    from sc_drake.teleop_app import run_teleop

    return run_teleop(args)


# ----------------------------------------------------------------------------- demo
def cmd_demo(args: argparse.Namespace) -> int:
    """Run the main job with embedded defaults."""
    from sc_drake.demo import DemoConfig, run_demo

    if dry_run_done(args):
        return 0
    return run_demo(out_dir=Path(args.out), config=DemoConfig(preset=args.preset))


# ----------------------------------------------------------------------------- identify
def cmd_identify(argv: list[str]) -> int:
    from sc_drake.identification.cli import main as identify_main

    return identify_main(argv)


def build_parser() -> argparse.ArgumentParser:
    from sc_drake.cli_checks import (
        parse_count,
        parse_input_file,
        parse_output_dir,
        parse_output_file,
        parse_port,
        parse_positive_float,
    )

    parser = OneLineParser(
        prog="sc-drake",
        description="Blended shared control of a hydraulic excavator (Drake).",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("demo", help="the main job: demonstration → subgoals → assisted trials")
    p.add_argument(
        "--out", type=parse_output_dir, default=str(DEFAULT_OUT / "demo"), help="output folder"
    )
    add_preset_argument(p)
    add_dry_run_argument(p)
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("teleop", help="a person drives the excavator in Meshcat, in any mode")
    p.add_argument("--mode", choices=("manual", "bsc", "bsc_sa"), help="default: the scenario's")
    p.add_argument(
        "--subgoals", type=parse_input_file, default=None, help="SubgoalModel JSON (bsc, bsc_sa)"
    )
    p.add_argument("--cycles", type=parse_count, default=None, help="end after N cycles")
    p.add_argument(
        "--log",
        type=parse_output_file,
        default=None,
        help="CSV log (default: OUT/teleop_<mode>.csv)",
    )
    p.add_argument(
        "--out", type=parse_output_dir, default=str(DEFAULT_OUT / "teleop"), help="output folder"
    )
    p.add_argument("--duration", type=parse_positive_float, default=None, help="seconds to run")
    p.add_argument("--port", type=parse_port, default=None, help="Meshcat port (default: any free)")
    p.add_argument(
        "--scenario", default="manual", help="scenario YAML file or shipped scenario name"
    )
    p.add_argument(
        "--realtime", type=parse_positive_float, default=1.0, help="target real-time rate"
    )
    p.add_argument(
        "--stale-timeout", type=parse_positive_float, default=0.25, help="link timeout, s"
    )
    add_preset_argument(p)
    add_dry_run_argument(p)
    p.set_defaults(func=cmd_teleop)

    sub.add_parser("identify", help="identify subgoals from a demonstration log", add_help=False)
    from sc_drake.cli_runs import add_parsers

    add_parsers(sub)
    from sc_drake.cli_calibrate import add_parser as add_calibrate_parser

    add_calibrate_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "identify":
        return cmd_identify(argv[1:])
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except CliError as err:
        print(f"sc-drake {args.command}: {' '.join(str(err).split())}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"sc-drake {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    # run the imported module's main: under ``python -m`` this file is also ``__main__``, whose
    # CliError would be another class than the one the subcommands raise
    from sc_drake.cli import main as _main

    sys.exit(_main())
