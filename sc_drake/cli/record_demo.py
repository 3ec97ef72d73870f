"""``sc-drake record-demo``: a simulated operator's manual demonstration, as a log."""

from __future__ import annotations

import argparse
from pathlib import Path

from sc_drake.cli.checks import parse_count, parse_operator, parse_output_file, parse_seed
from sc_drake.cli.common import (
    LOG_SUFFIXES,
    CliError,
    add_dry_run_argument,
    dry_run_done,
    parse_skill,
    print_cycles,
)


def cmd_record_demo(args: argparse.Namespace) -> int:
    from sc_drake.sim.runs import TrialSpec, run_trial, write_demo_log
    from sc_drake.sim.scenario import Scenario

    skill = parse_skill(args.operator)
    if Path(args.out).suffix.lower() not in LOG_SUFFIXES:
        raise CliError(
            f"--out: expected a log file ending in {', '.join(LOG_SUFFIXES)}, got {args.out!r}"
        )
    if dry_run_done(args):
        return 0
    result = run_trial(Scenario(mode="manual"), TrialSpec(skill, args.seed, args.cycles))
    print_cycles(result)
    log, targets = write_demo_log(result, Path(args.out))
    print(f"wrote {log}\nwrote {targets}")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("record-demo", help="record a demonstration by a simulated operator")
    p.add_argument(
        "--operator",
        type=parse_operator,
        default="skilled",
        help="skilled | skilled_practice | novice:SEED",
    )
    p.add_argument("--cycles", type=parse_count, default=3)
    p.add_argument("--seed", type=parse_seed, default=0, help="operator's random seed")
    p.add_argument("--out", type=parse_output_file, required=True, help="log file (.csv or .npz)")
    add_dry_run_argument(p)
    p.set_defaults(func=cmd_record_demo)
