"""``sc-drake calibrate``: fit the novice population to the paper's manual and BSC arms."""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

from sc_drake.cli.common import CliError, run_dask_job

#: ``sc_drake.study.calibrate.OPTIMIZERS``, spelled out so that building the parser does not
#: import the calibration (and Drake); a test checks that the two agree.
OPTIMIZER_CHOICES = ("tpe", "tpe_median", "cmaes")


def cmd_calibrate(args: argparse.Namespace) -> int:
    from sc_drake.study.calibrate import CalibrationConfig, calibrate
    from sc_drake.study.population import SHIPPED_POPULATION

    try:
        config = CalibrationConfig.of_cycles(
            args.cycles,
            trials=args.trials,
            novices=args.novices,
            seed=args.seed,
            preset=args.preset,
            optimizer=args.optimizer,
            novice_batch=args.novice_batch,
            **({} if args.subgoal_rule is None else {"subgoal_rule": args.subgoal_rule}),
        )
        budget = None if args.budget_minutes is None else 60.0 * args.budget_minutes
        result = run_dask_job(
            args,
            lambda: calibrate(
                config,
                Path(args.out),
                workers=args.workers,
                scheduler=args.scheduler,
                resume=args.resume,
                budget_s=budget,
            ),
            f"sc-drake calibrate: interrupted; the finished trials are kept in "
            f"{Path(args.out) / 'calibration.db'}; continue with: sc-drake calibrate --resume "
            f"--trials {args.trials} --novices {args.novices} --out {args.out}",
        )
    except ValueError as err:
        raise CliError(str(err)) from None
    if result is None:
        return 130
    print(
        f"{result.n_trials} trials ({args.optimizer}), best loss {result.best_loss:.3f} "
        "(mean squared z)"
    )
    for k, v in result.best_params.items():
        print(f"  {k} = {v:.4g}")
    print(f"{'quantity':28s} {'simulated':>9s} {'95% CI':>18s} {'paper':>12s} {'z':>6s}")
    for k, f in result.fitted.items():
        print(
            f"{k:28s} {f['mean']:9.2f} [{f['ci95_low']:7.2f}, {f['ci95_high']:7.2f}] "
            f"{f['paper']:6.2f} ± {f['paper_half_width']:4.2f} {f['z']:6.2f}"
        )
    print(f"wall time {result.wall_time:.0f} s")
    for name, path in result.files.items():
        print(f"{name}: {path}")
    if args.install:
        shutil.copyfile(result.files["population"], SHIPPED_POPULATION)
        print(f"installed as the study's default population: {SHIPPED_POPULATION}")
    return 0


def add_parser(sub) -> None:
    from sc_drake.cli.checks import (
        parse_count,
        parse_output_dir,
        parse_positive_float,
        parse_seed,
    )
    from sc_drake.cli.common import (
        add_dask_arguments,
        add_preset_argument,
        add_subgoal_rule_argument,
    )

    p = sub.add_parser(
        "calibrate", help="fit the novice population to the paper's manual and BSC arms"
    )
    p.add_argument(
        "--trials", type=parse_count, default=30, help="Optuna trials (in all, with --resume)"
    )
    p.add_argument("--novices", type=parse_count, default=10, help="calibration novices per trial")
    p.add_argument("--cycles", type=parse_count, default=9, help="BSC cycles (3 manual, 3 demo)")
    add_dask_arguments(p, "address of an existing Dask cluster (probed first, 5 s timeout)")
    p.add_argument(
        "--seed", type=parse_seed, default=31337, help="calibration novices' master seed"
    )
    p.add_argument("--resume", action="store_true", help="continue the calibration in --out")
    p.add_argument(
        "--optimizer",
        choices=OPTIMIZER_CHOICES,
        default="tpe",
        help="tpe (every trial runs all novices), tpe_median (TPE; a trial whose partial loss "
        "after a batch of novices is worse than the median of earlier trials there is "
        "stopped) or cmaes (default: tpe)",
    )
    p.add_argument(
        "--novice-batch",
        type=parse_count,
        default=5,
        help="novices per batch; the partial loss is reported after each (default 5)",
    )
    p.add_argument(
        "--budget-minutes",
        type=parse_positive_float,
        default=None,
        help="ask no new trial after this much wall time (default: none; --trials bounds it)",
    )
    p.add_argument(
        "--install",
        action="store_true",
        help="copy the fitted population over the package's shipped default",
    )
    p.add_argument(
        "--out", type=parse_output_dir, required=True, help="output folder (holds the storage)"
    )
    add_preset_argument(p, default="paper")
    add_subgoal_rule_argument(p, "recurrent")
    p.set_defaults(func=cmd_calibrate)
