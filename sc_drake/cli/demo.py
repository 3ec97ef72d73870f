"""``sc-drake demo``: the main job (demonstration, identification, three assisted modes).

``demo`` has one option left out of its ``--help`` (for smoke tests): ``--cycles N`` (an
integer >= 1, default the run document's 9) sets the cycles of each novice trial to N and
those of the skilled demonstration to min(3, N).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from sc_drake.cli.checks import parse_count
from sc_drake.cli.common import (
    CliError,
    add_dry_run_argument,
    add_out_argument,
    add_scenario_arguments,
    add_subgoal_rule_argument,
    dry_run_done,
    dump_scenario_done,
    with_preset,
)
from sc_drake.cli.run_args import (
    add_run_arguments,
    dump_run_done,
    operators_note,
    run_inputs,
    warn_older_format,
)


def demo_inputs(args: argparse.Namespace):
    """The effective run document of ``demo`` (its scenario inline) and its subgoal rule:
    ``--run`` (default: the shipped ``demo`` run document), its scenario replaced by
    ``--scenario`` when given, then ``--cycles`` and ``--preset`` where given; the rule of
    :func:`demo_subgoal_rule`. An older-format scenario file is said in one warning line.

    Returns:
        ``(RunDocument, subgoal rule)``.
    """
    import dataclasses

    from sc_drake.study.demo import DEMO_RUN, DEMO_SCENARIO

    run, read = run_inputs(args, DEMO_RUN, DEMO_SCENARIO)
    rule, note = demo_subgoal_rule(args, read)
    warn_older_format(read, [operators_note(read, args.run is not None), note])
    if args.cycles is not None:
        run = run.with_cycles(args.cycles)
    return dataclasses.replace(run, scenario=with_preset(run.scenario, args.preset)), rule


def demo_subgoal_rule(args: argparse.Namespace, read=None) -> tuple[str, str]:
    """The demo's subgoal rule: ``--subgoal-rule``; without it the one an older-format
    scenario file's study section gives (``read``), else the study's default,
    ``recurrent``; and what the warning line says of that section (empty: ``read`` has
    none)."""
    from sc_drake.identification.identify import DEFAULT_SUBGOAL_RULE
    from sc_drake.study.settings import legacy_settings

    rule, note = args.subgoal_rule, ""
    if read is not None and "study" in read.legacy:
        note = "its study section is not read (--subgoal-rule gives the rule)"
        if rule is None:
            try:
                rule = legacy_settings(read).subgoal_rule
            except ValueError as err:
                raise CliError(
                    f"--scenario: expected a scenario YAML file, got {args.scenario!r} ({err})"
                ) from None
            note = (
                f"its study section gives the demo's subgoal rule ({rule}); give it as "
                "--subgoal-rule instead"
            )
    return rule or DEFAULT_SUBGOAL_RULE, note


def cmd_demo(args: argparse.Namespace) -> int:
    """Run the main job."""
    from sc_drake.study.demo import run_demo

    run, rule = demo_inputs(args)
    if dry_run_done(args):
        return 0
    dumped = dump_scenario_done(args, run.scenario)
    if dump_run_done(args, run) or dumped:
        return 0
    return run_demo(Path(args.out), run, subgoal_rule=rule)


def add_parser(sub) -> None:
    p = sub.add_parser(
        "demo",
        help="the main job: demonstration → subgoals → assisted trials",
        description="The main job: a skilled demonstration, subgoals identified from it, one "
        "novice in manual, bsc and bsc_sa; the operators are those of the run document "
        "(--run, the shipped demo one by default), in the scenario it names or --scenario. "
        "The two documents it runs with are written to OUT/run.yaml and OUT/scenario.yaml, "
        "the subgoal rule to OUT/demo.json (--run OUT/run.yaml with that --subgoal-rule runs "
        "it again).",
    )
    add_out_argument(p, "demo")
    add_run_arguments(p, "the shipped demo run document")
    add_scenario_arguments(p, "the one --run names, the shipped demo scenario")
    # a short demo (smoke tests); documented in the module docstring
    p.add_argument("--cycles", type=parse_count, default=None, help=argparse.SUPPRESS)
    add_subgoal_rule_argument(p, "recurrent")
    add_dry_run_argument(p)
    p.set_defaults(func=cmd_demo)
