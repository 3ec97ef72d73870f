"""Helpers shared by the ``sc-drake`` subcommands: the one-line error, the parser class,
``--dry-run`` and ``--preset``, Meshcat start-up, operator and subgoal arguments."""

from __future__ import annotations

import argparse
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
        from sc_drake.cli.checks import format_parser_error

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


def start_meshcat(port: int | None):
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


#: Log formats of ``record-demo --out`` (by extension; see ``identification.logio.write_log``).
LOG_SUFFIXES = (".csv", ".txt", ".tsv", ".npz")


def parse_skill(spec: str):
    from sc_drake.operators.params import operator_from_spec

    try:
        return operator_from_spec(spec)
    except ValueError as err:
        raise CliError(str(err)) from None


def load_subgoals_arg(path: str | None):
    from sc_drake.control.subgoals import SubgoalSet
    from sc_drake.identification.model import SubgoalModel

    if path is None:
        return None
    p = Path(path)
    if not p.exists():
        raise CliError(f"--subgoals: expected an existing file, got {path!r} (no such file)")
    try:
        model = SubgoalModel.load(p)
        return SubgoalSet.from_any(model)
    except (OSError, ValueError, KeyError, TypeError, AttributeError, IndexError) as err:
        raise CliError(
            f"--subgoals: expected a subgoal JSON file (from sc-drake identify), got {path!r} "
            f"({err})"
        ) from None


def print_cycles(result) -> None:
    from sc_drake.machine.conventions import LB_PER_KG

    print(f"{'cycle':>5s} {'time [s]':>9s} {'dirt [kg]':>10s} {'dirt [lb]':>10s}")
    for c in result.cycles:
        print(f"{c.index:5d} {c.cycle_time:9.2f} {c.dirt_kg:10.3f} {c.dirt_kg * LB_PER_KG:10.3f}")
    outcomes = [r.outcome for r in result.operator_cycles]
    print(
        f"operator {result.operator} (seed {result.seed}), mode {result.mode}: "
        f"{len(result.cycles)} cycles scored; operator outcomes {outcomes}; "
        f"{result.sim_time:.1f} s simulated at {result.real_time_factor:.1f}x real time"
    )
