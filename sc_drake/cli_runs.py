"""``sc-drake record-demo`` and ``sc-drake simulate``."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from sc_drake.cli import CliError


def _skill(spec: str):
    from sc_drake.operators.params import operator_from_spec

    try:
        return operator_from_spec(spec)
    except ValueError as err:
        raise CliError(str(err)) from None


def _load_subgoals(path: str | None):
    from sc_drake.control.subgoals import SubgoalSet
    from sc_drake.identification.model import SubgoalModel

    if path is None:
        return None
    p = Path(path)
    if not p.exists():
        raise CliError(f"--subgoals: no such file {path!r}")
    try:
        model = SubgoalModel.load(p)
        return SubgoalSet.from_any(model)
    except (ValueError, KeyError) as err:
        raise CliError(f"--subgoals {path!r}: {err}") from None


def print_cycles(result) -> None:
    from sc_drake.conventions import LB_PER_KG

    print(f"{'cycle':>5s} {'time [s]':>9s} {'dirt [kg]':>10s} {'dirt [lb]':>10s}")
    for c in result.cycles:
        print(f"{c.index:5d} {c.cycle_time:9.2f} {c.dirt_kg:10.3f} {c.dirt_kg * LB_PER_KG:10.3f}")
    outcomes = [r.outcome for r in result.operator_cycles]
    print(
        f"operator {result.operator} (seed {result.seed}), mode {result.mode}: "
        f"{len(result.cycles)} cycles scored; operator outcomes {outcomes}; "
        f"{result.sim_time:.1f} s simulated at {result.real_time_factor:.1f}x real time"
    )


def cmd_record_demo(args: argparse.Namespace) -> int:
    from sc_drake.runs import run_trial, write_demo_log

    skill = _skill(args.operator)
    result = run_trial("manual", skill, args.seed, args.cycles)
    print_cycles(result)
    log, targets = write_demo_log(result, Path(args.out))
    print(f"wrote {log}\nwrote {targets}")
    return 0


def cmd_simulate(args: argparse.Namespace) -> int:
    from sc_drake.cli import _start_meshcat
    from sc_drake.recording import save_static_html
    from sc_drake.runs import run_trial, write_demo_log
    from sc_drake.viz.figures import plot_blending_signals, plot_subgoal_adjustment

    skill = _skill(args.operator)
    subgoals = _load_subgoals(args.subgoals)
    if args.mode != "manual" and subgoals is None:
        raise CliError(f"--mode {args.mode} needs --subgoals subgoals.json")
    meshcat = _start_meshcat(args.port) if (args.meshcat or args.record) else None
    if meshcat is not None:
        print(f"Meshcat: {meshcat.web_url()}")
    result = run_trial(
        args.mode,
        skill,
        args.seed,
        args.cycles,
        subgoals,
        meshcat=meshcat,
        record=args.record is not None,
    )
    print_cycles(result)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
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


def add_parsers(sub) -> None:
    p = sub.add_parser("record-demo", help="record a demonstration by a simulated operator")
    p.add_argument("--operator", default="skilled", help="skilled | novice:SEED")
    p.add_argument("--cycles", type=int, default=3)
    p.add_argument("--seed", type=int, default=0, help="operator's random seed")
    p.add_argument("--out", required=True, help="log file (.csv or .npz)")
    p.set_defaults(func=cmd_record_demo)

    p = sub.add_parser("simulate", help="run the closed loop with a simulated operator")
    p.add_argument("--mode", choices=("manual", "bsc", "bsc_sa"), default="bsc_sa")
    p.add_argument("--operator", default="novice:1", help="skilled | novice:SEED")
    p.add_argument("--subgoals", default=None, help="SubgoalModel JSON (from identify)")
    p.add_argument("--cycles", type=int, default=9)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--meshcat", action="store_true", help="show the run in Meshcat")
    p.add_argument("--record", default=None, help="save a Meshcat HTML recording here")
    p.add_argument("--port", type=int, default=None)
    p.add_argument("--out", default="sc_drake_out/simulate", help="output folder")
    p.set_defaults(func=cmd_simulate)
    add_study_parser(sub)


def cmd_study(args: argparse.Namespace) -> int:
    from sc_drake.study.protocol import StudyConfig
    from sc_drake.study.runner import print_study, run_study

    if args.operators < 1:
        raise CliError(f"--operators must be >= 1, got {args.operators}")
    if args.workers < 1:
        raise CliError(f"--workers must be >= 1, got {args.workers}")
    config = StudyConfig(n_operators=args.operators, seed=args.seed)
    result = run_study(config, Path(args.out), workers=args.workers, scheduler=args.scheduler)
    print_study(result)
    return 0


def add_study_parser(sub) -> None:
    p = sub.add_parser("study", help="the virtual user study of the paper's protocol")
    p.add_argument("--operators", type=int, default=10, help="number of novice operators")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--workers", type=int, default=2, help="local Dask worker processes")
    group.add_argument("--scheduler", default=None, help="address of an existing Dask cluster")
    p.add_argument("--seed", type=int, default=2024, help="master seed")
    p.add_argument("--out", default="sc_drake_out/study", help="output folder")
    p.set_defaults(func=cmd_study)
