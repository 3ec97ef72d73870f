"""The ``sc-drake`` command line.

Subcommands: ``demo`` (the main job), ``teleop``, ``identify`` and, as the toolkit grows, more.
Bad input exits with code 2 and a one-line message; no traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

DEFAULT_OUT = Path("sc_drake_out")


class CliError(Exception):
    """A user-facing error: printed as one line, exit code 2."""


def _positive(kind: type = float) -> Callable[[str], float]:
    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
        if not value > 0:
            raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
        return value

    return parse


def _start_meshcat(port: int | None):
    from pydrake.geometry import Meshcat, MeshcatParams

    params = MeshcatParams()
    params.host = "localhost"
    if port is not None:
        params.port = port
    return Meshcat(params)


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

    return run_demo(out_dir=Path(args.out), config=DemoConfig(preset=args.preset))


# ----------------------------------------------------------------------------- identify
def cmd_identify(argv: list[str]) -> int:
    from sc_drake.identification.cli import main as identify_main

    return identify_main(argv)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="sc-drake",
        description="Blended shared control of a hydraulic excavator (Drake).",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("demo", help="the main job: demonstration → subgoals → assisted trials")
    p.add_argument("--out", default=str(DEFAULT_OUT / "demo"), help="output folder")
    add_preset_argument(p)
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("teleop", help="a person drives the excavator in Meshcat, in any mode")
    p.add_argument("--mode", choices=("manual", "bsc", "bsc_sa"), help="default: the scenario's")
    p.add_argument("--subgoals", default=None, help="SubgoalModel JSON (bsc, bsc_sa)")
    p.add_argument("--cycles", type=_positive(int), default=None, help="end after N cycles")
    p.add_argument("--log", default=None, help="CSV log (default: OUT/teleop_<mode>.csv)")
    p.add_argument("--out", default=str(DEFAULT_OUT / "teleop"), help="output folder")
    p.add_argument("--duration", type=_positive(float), default=None, help="seconds to run")
    p.add_argument("--port", type=int, default=None, help="Meshcat port (default: any free)")
    p.add_argument(
        "--scenario", default="manual", help="scenario YAML file or shipped scenario name"
    )
    p.add_argument("--realtime", type=_positive(float), default=1.0, help="target real-time rate")
    p.add_argument("--stale-timeout", type=_positive(float), default=0.25, help="link timeout, s")
    add_preset_argument(p)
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
        print(f"sc-drake {args.command}: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"sc-drake {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
