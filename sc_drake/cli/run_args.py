"""The run document's options of ``simulate`` and ``demo``: ``--run FILE|NAME`` (the run's
simulated operators and the scenario it names) and ``--dump-run FILE``, and the effective run
they give with ``--scenario`` (:mod:`sc_drake.sim.run_document`)."""

from __future__ import annotations

import argparse
import dataclasses

from sc_drake.cli.common import CliError, read_scenario_arg, write_dump


def add_run_arguments(p: argparse.ArgumentParser, default: str) -> None:
    """``--run FILE|NAME`` (``default`` names the document used without it) and
    ``--dump-run FILE`` (write the effective run document and exit 0)."""
    from sc_drake.cli.checks import parse_output_file

    p.add_argument(
        "--run",
        default=None,
        metavar="FILE",
        help="run document YAML (e.g. a run's OUT/run.yaml) or the name of a shipped one: "
        "the simulated operators and the scenario it names; the options given override it "
        f"(default: {default})",
    )
    p.add_argument(
        "--dump-run",
        type=parse_output_file,
        default=None,
        metavar="FILE",
        help="write the effective run document (every value, the scenario inline) to FILE as "
        "YAML and exit",
    )


def read_run_arg(spec: str):
    """The run document of ``--run`` and its folder (for the scenario file it names).

    Raises:
        CliError: a document that does not load (one line naming ``--run`` and the file).
    """
    from sc_drake.sim.run_document import load_run, run_path

    try:
        return load_run(spec), run_path(spec).parent
    except ValueError as err:
        raise CliError(
            f"--run: expected a run document YAML file or a shipped run document's name, got "
            f"{spec!r} ({err})"
        ) from None


def run_inputs(args: argparse.Namespace, default_run: str | None, default_scenario: str):
    """The run document and the scenario of a single run before its options: ``--run``
    (default: the shipped ``default_run``; None: every value its default), its scenario
    replaced by ``--scenario`` when given (an empty one: the shipped ``default_scenario``).
    The operators of an older-format scenario file are read as the run's when ``--run`` is
    not given (:func:`operators_note` says so).

    Returns:
        ``(RunDocument, ScenarioFile)``: the document with its scenario inline, and the
        scenario file read (with the older format's sections it carried).

    Raises:
        CliError: a document or scenario that does not load, naming its option.
    """
    from sc_drake.sim.run_document import RunDocument, legacy_operators

    spec = args.run if args.run is not None else default_run
    document, folder = (RunDocument(), None) if spec is None else read_run_arg(spec)
    if args.scenario is not None:
        read = read_scenario_arg(args.scenario)
    elif document.scenario:
        try:
            read = document.scenario_file(folder)
        except ValueError as err:
            raise CliError(
                f"--run: expected a run document naming a scenario that loads, got {spec!r} ({err})"
            ) from None
    else:
        read = read_scenario_arg(default_scenario)
    if args.run is None and operator_sections(read):
        try:
            document = legacy_operators(read)
        except ValueError as err:
            raise CliError(
                f"--scenario: expected a scenario YAML file, got {args.scenario!r} ({err})"
            ) from None
    return dataclasses.replace(document, scenario=read.scenario), read


def operator_sections(read) -> list[str]:
    """The operator sections an older-format scenario file ``read`` carried."""
    from sc_drake.sim.run_document import OPERATOR_SECTIONS

    return [name for name in OPERATOR_SECTIONS if name in read.legacy]


def operators_note(read, run_given: bool) -> str:
    """What a single run does with the operator sections of an older-format scenario file
    ``read`` (empty: it has none): read as the run's operators, or not read when ``--run``
    gives them."""
    names = operator_sections(read)
    if not names:
        return ""
    what = f"its {', '.join(names)} " + ("sections are" if len(names) > 1 else "section is")
    if run_given:
        return f"{what} not read (--run gives the operators)"
    return (
        f"{what} read as the run's operators; give them as a run document instead (--run "
        "FILE; the run's OUT/run.yaml is one)"
    )


def warn_older_format(read, notes: list[str]) -> None:
    """One warning line for an older-format scenario file ``read``: ``notes`` (what each of its
    sections does; empty ones left out). Nothing when ``read`` is of the current format."""
    import warnings

    from sc_drake.sim.scenario import LegacyScenarioWarning, older_format

    if read.legacy:
        warnings.warn(older_format(read, notes), LegacyScenarioWarning, stacklevel=3)


def dump_run_done(args: argparse.Namespace, document) -> bool:
    """True (after writing the effective run document, its scenario inline, and printing
    where) when ``--dump-run`` was given."""
    from sc_drake.sim.run_document import save_run

    return write_dump("--dump-run", args.dump_run, save_run, document)
