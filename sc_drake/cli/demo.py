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
    add_dry_run_argument,
    add_out_argument,
    add_scenario_arguments,
    add_subgoal_rule_argument,
    dry_run_or_dump_done,
    replace_scenario,
    scenario_from_args,
)


def demo_scenario(args: argparse.Namespace):
    """The effective scenario of ``demo``: ``--scenario`` (default: the shipped ``demo``
    scenario), then ``--cycles``, ``--subgoal-rule`` (the scenario's ``study.subgoal_rule``)
    and ``--preset`` where given."""
    import dataclasses

    from sc_drake.study.demo import DEMO_SCENARIO, with_cycles

    def edit(scenario):
        if args.cycles is not None:
            scenario = with_cycles(scenario, args.cycles)
        if args.subgoal_rule is not None:
            study = replace_scenario(scenario.study, "--scenario", subgoal_rule=args.subgoal_rule)
            scenario = dataclasses.replace(scenario, study=study)
        return scenario

    return scenario_from_args(args, DEMO_SCENARIO, edit)


def cmd_demo(args: argparse.Namespace) -> int:
    """Run the main job."""
    from sc_drake.study.demo import run_demo

    scenario = demo_scenario(args)
    if dry_run_or_dump_done(args, scenario):
        return 0
    return run_demo(Path(args.out), scenario)


def add_parser(sub) -> None:
    p = sub.add_parser(
        "demo",
        help="the main job: demonstration → subgoals → assisted trials",
        description="The main job: a skilled demonstration, subgoals identified from it, one "
        "novice in manual, bsc and bsc_sa. The effective scenario is written to "
        "OUT/scenario.yaml (--scenario OUT/scenario.yaml runs it again).",
    )
    add_out_argument(p, "demo")
    add_scenario_arguments(p, "the shipped demo scenario")
    # a short demo (smoke tests); documented in the module docstring
    p.add_argument("--cycles", type=parse_count, default=None, help=argparse.SUPPRESS)
    add_subgoal_rule_argument(p, "the scenario's, recurrent")
    add_dry_run_argument(p)
    p.set_defaults(func=cmd_demo)
