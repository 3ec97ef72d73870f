"""``sc-drake demo``: the main job (demonstration, identification, three assisted modes)."""

from __future__ import annotations

import argparse
from pathlib import Path

from sc_drake.cli.checks import parse_output_dir
from sc_drake.cli.common import DEFAULT_OUT, add_dry_run_argument, add_preset_argument, dry_run_done


def cmd_demo(args: argparse.Namespace) -> int:
    """Run the main job with embedded defaults."""
    from sc_drake.study.demo import DemoConfig, run_demo

    if dry_run_done(args):
        return 0
    return run_demo(out_dir=Path(args.out), config=DemoConfig(preset=args.preset))


def add_parser(sub) -> None:
    p = sub.add_parser("demo", help="the main job: demonstration → subgoals → assisted trials")
    p.add_argument(
        "--out", type=parse_output_dir, default=str(DEFAULT_OUT / "demo"), help="output folder"
    )
    add_preset_argument(p)
    add_dry_run_argument(p)
    p.set_defaults(func=cmd_demo)
