"""The ``sc-drake`` command line: one module per subcommand, plus their shared helpers.

Subcommands: ``demo`` (the main job), ``record-demo``, ``identify``, ``simulate``, ``study``,
``calibrate``, ``teleop`` and ``machine``. Bad input exits with code 2 and a one-line message;
no traceback. A scenario file of the older format (one that carries a study's settings or a
single run's operators) is said in one warning line.
Nothing below this layer imports it; lower layers raise ``ValueError``, turned here into
exit 2.
"""

from __future__ import annotations

import argparse
import sys
import warnings

from sc_drake.cli.common import CliError, OneLineParser

__all__ = ["CliError", "build_parser", "main"]


def cmd_identify(argv: list[str]) -> int:
    from sc_drake.cli.identify import main as identify_main

    return identify_main(argv)


def _one_line_warnings(command: str, show):
    """``warnings.showwarning`` that writes the package's own warnings (an older-format
    scenario file) as one line, ``sc-drake <command>: warning: ...``, and others as ``show``
    does."""

    def showwarning(message, category, filename, lineno, file=None, line=None):
        from sc_drake.sim.scenario import LegacyScenarioWarning  # loaded by then: it warned

        if issubclass(category, LegacyScenarioWarning):
            text = " ".join(str(message).split())
            print(f"sc-drake {command}: warning: {text}", file=sys.stderr if file is None else file)
        else:
            show(message, category, filename, lineno, file, line)

    return showwarning


def build_parser() -> argparse.ArgumentParser:
    from sc_drake.cli import calibrate, demo, machine, record_demo, simulate, study, teleop

    parser = OneLineParser(
        prog="sc-drake",
        description="Blended shared control of a hydraulic excavator (Drake).",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    demo.add_parser(sub)
    teleop.add_parser(sub)
    sub.add_parser("identify", help="identify subgoals from a demonstration log", add_help=False)
    record_demo.add_parser(sub)
    simulate.add_parser(sub)
    study.add_parser(sub)
    calibrate.add_parser(sub)
    machine.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "identify":
        return cmd_identify(argv[1:])
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with warnings.catch_warnings():  # restores showwarning on the way out
            warnings.showwarning = _one_line_warnings(args.command, warnings.showwarning)
            return int(args.func(args) or 0)
    except CliError as err:
        print(f"sc-drake {args.command}: {' '.join(str(err).split())}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"sc-drake {args.command}: interrupted", file=sys.stderr)
        return 130
