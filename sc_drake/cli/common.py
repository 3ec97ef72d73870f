"""Helpers shared by the ``sc-drake`` subcommands: the one-line error, the parser class,
``--dry-run``, ``--preset``, ``--scenario`` and ``--dump-scenario`` (and the effective scenario
they give), ``--out``, ``--workers``/``--scheduler`` and a Dask job's errors, Meshcat start-up,
operator and subgoal arguments."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

T = TypeVar("T")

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


def add_dask_arguments(p: argparse.ArgumentParser, scheduler_help: str) -> None:
    """``--workers N`` (local Dask worker processes, default 2) or ``--scheduler ADDRESS`` (an
    existing Dask cluster; ``scheduler_help`` is its help text), one of the two."""
    from sc_drake.cli.checks import parse_scheduler, parse_workers

    group = p.add_mutually_exclusive_group()
    group.add_argument(
        "--workers", type=parse_workers, default=2, help="local Dask worker processes"
    )
    group.add_argument("--scheduler", type=parse_scheduler, default=None, help=scheduler_help)


def run_dask_job(args: argparse.Namespace, job: Callable[[], T], interrupted: str) -> T | None:
    """``job()`` (a run on ``--workers`` or ``--scheduler``).

    Returns:
        What ``job`` returns; None after Ctrl-C, having printed ``interrupted`` (where the
        finished work is kept and how to continue) to stderr.

    Raises:
        CliError: an OSError with ``--scheduler`` given (:func:`not_a_scheduler`); without it
            the OSError itself.
    """
    try:
        return job()
    except OSError as err:
        if args.scheduler is None:
            raise
        raise not_a_scheduler(args.scheduler, err) from None
    except KeyboardInterrupt:
        print(interrupted, file=sys.stderr)
        return None


def add_out_argument(p: argparse.ArgumentParser, name: str) -> None:
    """``--out DIR``, the output folder (default ``sc_drake_out/<name>``)."""
    from sc_drake.cli.checks import parse_output_dir

    p.add_argument(
        "--out", type=parse_output_dir, default=str(DEFAULT_OUT / name), help="output folder"
    )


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
    """:func:`sc_drake.viz.meshcat.start_meshcat` on localhost; a taken port is a ``--port``
    error (one line)."""
    from sc_drake.viz.meshcat import start_meshcat as start

    try:
        return start(port)
    except ValueError as err:
        raise CliError(f"--port: {err}") from None


def add_preset_argument(
    p: argparse.ArgumentParser, default: str | None = None, default_text: str | None = None
) -> None:
    """``--preset paper|tuned``: the shared controller's named preset.

    Args:
        p: the subcommand's parser.
        default: the value when the option is not given; None (for the subcommands that run
            a scenario): the scenario's preset (:func:`with_preset`).
        default_text: what the help says the default is (None: ``default``, or the
            scenario's preset).
    """
    from sc_drake.control.presets import PRESET_NAMES

    if default_text is None:
        default_text = default or "the scenario's, paper in the shipped ones"
    p.add_argument(
        "--preset",
        choices=PRESET_NAMES,
        default=default,
        help="shared-control preset: 'paper' (the equations as written) or 'tuned' (default: "
        f"{default_text})",
    )


def add_scenario_arguments(p: argparse.ArgumentParser, default: str) -> None:
    """``--scenario FILE|NAME`` (the run's scenario; ``default`` names the one used without
    it), ``--dump-scenario FILE`` (write the effective scenario and exit 0) and ``--preset``
    (default: the scenario's)."""
    from sc_drake.cli.checks import parse_output_file

    p.add_argument(
        "--scenario",
        default=None,
        metavar="FILE",
        help="scenario YAML file (e.g. a run's scenario.yaml) or the name of a shipped "
        f"scenario; the options given override it (default: {default})",
    )
    p.add_argument(
        "--dump-scenario",
        type=parse_output_file,
        default=None,
        metavar="FILE",
        help="write the effective scenario (every value) to FILE as YAML and exit",
    )
    add_preset_argument(p)


def read_scenario_arg(spec: str):
    """The scenario file of ``--scenario`` (a :class:`~sc_drake.sim.scenario.ScenarioFile`:
    the scenario, and the sections of the older format it carried).

    Raises:
        CliError: a missing file, or one that is not a scenario (one line naming it).
    """
    from sc_drake.sim.scenario import read_scenario

    try:
        return read_scenario(spec)
    except ValueError as err:
        raise CliError(
            f"--scenario: expected a scenario YAML file or a shipped scenario name, got "
            f"{spec!r} ({err})"
        ) from None


def load_scenario_arg(spec: str | None, default):
    """The scenario of ``--scenario``; without it ``default``, a shipped scenario's name or a
    :class:`~sc_drake.sim.scenario.Scenario` (returned as it is). An older-format file loads,
    with a warning that its study section is not read
    (:func:`~sc_drake.sim.scenario.load_scenario`).

    Raises:
        CliError: a missing file, or one that is not a scenario (one line naming it).
    """
    from sc_drake.sim.scenario import load_scenario

    if spec is None and not isinstance(default, str):
        return default
    try:
        return load_scenario(spec if spec is not None else default)
    except ValueError as err:
        raise CliError(
            f"--scenario: expected a scenario YAML file or a shipped scenario name, got "
            f"{spec if spec is not None else default!r} ({err})"
        ) from None


def add_station_arguments(p: argparse.ArgumentParser) -> None:
    """``--station sim|lcm|lcm_loopback`` and ``--lcm-url URL`` (default: the scenario's)."""
    from sc_drake.cli.checks import parse_lcm_url
    from sc_drake.sim.scenario import STATION_KINDS

    p.add_argument(
        "--station",
        choices=STATION_KINDS,
        default=None,
        help="what the controller drives: the simulated station (sim), a machine over LCM "
        "(lcm: run `sc-drake machine` or a real machine), or both in this process over "
        "memq:// (lcm_loopback) (default: the scenario's, sim)",
    )
    p.add_argument(
        "--lcm-url",
        type=parse_lcm_url,
        default=None,
        metavar="URL",
        help="the LCM URL of --station lcm (default: the scenario's, "
        "udpm://239.255.76.67:7667?ttl=0, this computer only)",
    )


def with_station(scenario, kind: str | None, url: str | None):
    """``scenario`` with the station kind and LCM URL given (None: unchanged)."""
    changes = {k: v for k, v in (("kind", kind), ("lcm_url", url)) if v is not None}
    if not changes:
        return scenario
    station = replace_scenario(scenario.station, "--station/--lcm-url", **changes)
    return replace_scenario(scenario, "--station/--lcm-url", station=station)


def with_preset(scenario, name: str | None):
    """``scenario`` with the shared-control preset ``name`` (None: unchanged); the preset
    replaces the scenario's shared-control settings, overrides included."""
    import dataclasses

    from sc_drake.sim.scenario import SharedControlConfig

    if name is None:
        return scenario
    return dataclasses.replace(scenario, shared_control=SharedControlConfig(preset=name))


def replace_scenario(scenario, what: str, **changes):
    """``dataclasses.replace(scenario, **changes)``, a rejected value a one-line error naming
    ``what`` (the options that made the changes)."""
    import dataclasses

    try:
        return dataclasses.replace(scenario, **changes)
    except ValueError as err:
        raise CliError(f"{what}: {err}") from None


def scenario_from_args(args: argparse.Namespace, default, edit: Callable | None = None):
    """The effective scenario of a subcommand: ``--scenario`` (``default`` without it: see
    :func:`load_scenario_arg`), then its options (:func:`with_scenario_options`)."""
    scenario = load_scenario_arg(getattr(args, "scenario", None), default)
    return with_scenario_options(args, scenario, edit)


def with_scenario_options(args: argparse.Namespace, scenario, edit: Callable | None = None):
    """``scenario`` changed by a subcommand's options: ``--mode`` where the subcommand has it
    and it is given, then ``edit`` (the subcommand's other options; None: none), then
    ``--station``/``--lcm-url`` and ``--preset``."""
    mode = getattr(args, "mode", None)
    if mode:
        scenario = replace_scenario(scenario, "--mode", mode=mode)
    if edit is not None:
        scenario = edit(scenario)
    scenario = with_station(
        scenario, getattr(args, "station", None), getattr(args, "lcm_url", None)
    )
    return with_preset(scenario, getattr(args, "preset", None))


def dry_run_or_dump_done(args: argparse.Namespace, scenario) -> bool:
    """True when ``--dry-run`` (:func:`dry_run_done`) or ``--dump-scenario``
    (:func:`dump_scenario_done`) was given and has been done."""
    return dry_run_done(args) or dump_scenario_done(args, scenario)


def write_dump(flag: str, path: str | None, save, value) -> bool:
    """The ``--dump-*`` options: False when ``path`` is None; otherwise ``save(value, path)``,
    print where it wrote, and True. A file that cannot be written is a one-line
    :class:`CliError` naming ``flag``."""
    if path is None:
        return False
    try:
        print(f"wrote {save(value, Path(path))}", flush=True)
    except OSError as err:
        raise CliError(f"{flag}: cannot write {path!r} ({err})") from None
    return True


def dump_scenario_done(args: argparse.Namespace, scenario) -> bool:
    """True (after writing the scenario and printing where) when ``--dump-scenario`` was given."""
    from sc_drake.sim.scenario import save_scenario

    return write_dump(
        "--dump-scenario", getattr(args, "dump_scenario", None), save_scenario, scenario
    )


#: Log formats of ``record-demo --out`` (by extension; see ``identification.logio.write_log``).
LOG_SUFFIXES = (".csv", ".txt", ".tsv", ".npz")


def parse_skill(spec: str):
    from sc_drake.operators.specs import operator_from_spec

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


def add_subgoal_rule_argument(p, default_text: str) -> None:
    """``--subgoal-rule recurrent|paper``: how the demonstration's subgoals are formed."""
    from sc_drake.identification.identify import SUBGOAL_RULES

    p.add_argument(
        "--subgoal-rule",
        choices=SUBGOAL_RULES,
        default=None,
        help="how the demonstration's subgoals are formed: 'recurrent' (switching events that "
        "recur over the cycles; a departure from the paper, which clusters every state of "
        "eq. 8's distribution) or 'paper' (the paper's rule, with its own default window "
        f"alignment); default: {default_text}",
    )
