"""``sc-drake demo``: the main job (demonstration, identification, three assisted modes).

``demo`` has one option left out of its ``--help`` (for smoke tests): ``--cycles N`` (an
integer >= 1, default the scenario's 9) sets the cycles of each novice trial to N and those of
the skilled demonstration to min(3, N).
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
    dry_run_or_dump_done,
    load_scenario_arg,
    read_scenario_arg,
    with_preset,
)


def demo_scenario(args: argparse.Namespace, read=None):
    """The effective scenario of ``demo``: the ``--scenario`` file ``read`` (default: the
    shipped ``demo`` scenario), then ``--cycles`` and ``--preset`` where given."""
    from sc_drake.study.demo import DEMO_SCENARIO, with_cycles

    scenario = load_scenario_arg(None, DEMO_SCENARIO) if read is None else read.scenario
    if args.cycles is not None:
        scenario = with_cycles(scenario, args.cycles)
    return with_preset(scenario, args.preset)


def demo_subgoal_rule(args: argparse.Namespace, read=None) -> str:
    """The demo's subgoal rule: ``--subgoal-rule``; without it the one an older-format
    ``--scenario`` file's study section gives (``read``; said in one warning line), else the
    study's default, ``recurrent``."""
    import warnings

    from sc_drake.identification.identify import DEFAULT_SUBGOAL_RULE
    from sc_drake.sim.scenario import LegacyScenarioWarning
    from sc_drake.study.settings import legacy_settings

    rule = args.subgoal_rule
    if read is not None and read.legacy:
        what = "is not read (--subgoal-rule gives the rule)"
        if rule is None:
            try:
                rule = legacy_settings(read).subgoal_rule
            except ValueError as err:
                raise CliError(
                    f"--scenario: expected a scenario YAML file, got {args.scenario!r} ({err})"
                ) from None
            what = f"gives the demo's subgoal rule ({rule}); give it as --subgoal-rule instead"
        warnings.warn(
            f"{read.source}: a scenario file of the older format: its study section {what}",
            LegacyScenarioWarning,
            stacklevel=2,
        )
    return rule or DEFAULT_SUBGOAL_RULE


def cmd_demo(args: argparse.Namespace) -> int:
    """Run the main job."""
    from sc_drake.study.demo import run_demo

    read = None if args.scenario is None else read_scenario_arg(args.scenario)
    scenario = demo_scenario(args, read)
    rule = demo_subgoal_rule(args, read)
    if dry_run_or_dump_done(args, scenario):
        return 0
    return run_demo(Path(args.out), scenario, subgoal_rule=rule)


def add_parser(sub) -> None:
    p = sub.add_parser(
        "demo",
        help="the main job: demonstration → subgoals → assisted trials",
        description="The main job: a skilled demonstration, subgoals identified from it, one "
        "novice in manual, bsc and bsc_sa. The effective scenario is written to "
        "OUT/scenario.yaml and the subgoal rule to OUT/demo.json (--scenario "
        "OUT/scenario.yaml with that --subgoal-rule runs it again).",
    )
    add_out_argument(p, "demo")
    add_scenario_arguments(p, "the shipped demo scenario")
    # a short demo (smoke tests); documented in the module docstring
    p.add_argument("--cycles", type=parse_count, default=None, help=argparse.SUPPRESS)
    add_subgoal_rule_argument(p, "recurrent")
    add_dry_run_argument(p)
    p.set_defaults(func=cmd_demo)
