"""``sc-drake simulate``: the closed loop with a simulated operator, its logs and figures."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from sc_drake.cli.checks import (
    parse_count,
    parse_input_file,
    parse_operator,
    parse_output_dir,
    parse_output_file,
    parse_port,
    parse_seed,
)
from sc_drake.cli.common import (
    CliError,
    add_dry_run_argument,
    add_preset_argument,
    dry_run_done,
    load_subgoals_arg,
    parse_skill,
    print_cycles,
    start_meshcat,
)


def cmd_simulate(args: argparse.Namespace) -> int:
    from sc_drake.sim.runs import run_trial, write_demo_log
    from sc_drake.viz.figures import plot_blending_signals, plot_subgoal_adjustment
    from sc_drake.viz.recording import save_static_html

    skill = parse_skill(args.operator)
    subgoals = load_subgoals_arg(args.subgoals)
    if args.mode != "manual" and subgoals is None:
        raise CliError(f"--mode {args.mode} needs --subgoals subgoals.json")
    from sc_drake.control.presets import preset

    shared = preset(args.preset)
    if dry_run_done(args):
        return 0
    meshcat = start_meshcat(args.port) if (args.meshcat or args.record) else None
    if meshcat is not None:
        print(f"Meshcat: {meshcat.web_url()}")
    result = run_trial(
        args.mode,
        skill,
        args.seed,
        args.cycles,
        subgoals,
        shared=shared,
        meshcat=meshcat,
        record=args.record is not None,
    )
    print_cycles(result)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    run_json = out / f"{args.mode}_run.json"
    run_json.write_text(
        json.dumps(
            {
                "mode": args.mode,
                "operator": result.operator,
                "seed": result.seed,
                "preset": shared.describe() if args.mode != "manual" else None,
                "cycle_times": [c.cycle_time for c in result.cycles],
                "dirt_kg": [c.dirt_kg for c in result.cycles],
                "outcomes": [r.outcome for r in result.operator_cycles],
                "sim_time_s": result.sim_time,
                "wall_time_s": result.wall_time,
            },
            indent=1,
            default=float,
        )
    )
    print(f"wrote {run_json}")
    log, _ = write_demo_log(result, out / f"{args.mode}_log.csv")
    print(f"wrote {log}")
    if args.mode != "manual":
        fig = plot_blending_signals(result, out / f"{args.mode}_blending.png")
        print(f"wrote {fig}")
        fig = plot_subgoal_adjustment(result, out / f"{args.mode}_subgoals.png")
        print(f"wrote {fig}")
        if result.subgoals_final is not None and result.subgoals_initial is not None:
            d = result.subgoals_final.subgoals - result.subgoals_initial.subgoals
            print("subgoal displacement after the trial [rad] (swing, boom, stick, bucket):")
            for i, row in enumerate(d):
                print(
                    f"  {i}: "
                    + " ".join(f"{v:+.4f}" for v in row)
                    + f"  |d|={np.linalg.norm(row):.4f}"
                )
    if args.record:
        html = save_static_html(meshcat, Path(args.record))
        print(f"wrote {html}")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("simulate", help="run the closed loop with a simulated operator")
    p.add_argument("--mode", choices=("manual", "bsc", "bsc_sa"), default="bsc_sa")
    p.add_argument(
        "--operator", type=parse_operator, default="novice:1", help="skilled | novice:SEED"
    )
    p.add_argument(
        "--subgoals", type=parse_input_file, default=None, help="SubgoalModel JSON (from identify)"
    )
    p.add_argument("--cycles", type=parse_count, default=9)
    p.add_argument("--seed", type=parse_seed, default=0)
    p.add_argument("--meshcat", action="store_true", help="show the run in Meshcat")
    p.add_argument(
        "--record", type=parse_output_file, default=None, help="save a Meshcat HTML recording here"
    )
    p.add_argument("--port", type=parse_port, default=None)
    p.add_argument(
        "--out", type=parse_output_dir, default="sc_drake_out/simulate", help="output folder"
    )
    add_preset_argument(p)
    add_dry_run_argument(p)
    p.set_defaults(func=cmd_simulate)
