"""``sc-drake calibrate``: fit the novice population to the paper's manual and BSC arms.

Its settings are those of a calibration document (``--config FILE``; every setting its
default without it), changed by the options given; its trials run the scenario the document
names, or ``--scenario``. The output folder keeps the two documents it runs with
(``OUT/calibration.yaml``, ``OUT/scenario.yaml``): ``--resume --out OUT`` continues with them,
``--config OUT/calibration.yaml`` runs the same calibration again.
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

from sc_drake.cli.common import CliError, run_dask_job, write_dump

#: ``sc_drake.study.calibrate.OPTIMIZERS``, spelled out so that building the parser does not
#: import the calibration (and Drake); a test checks that the two agree.
OPTIMIZER_CHOICES = ("tpe", "tpe_median", "cmaes")


def _calibration_document(args: argparse.Namespace):
    """The calibration document of ``--config`` and its folder; with ``--resume`` and no
    ``--config``, the one the calibration in ``--out`` runs with (when it holds one); else the
    default document.

    Raises:
        CliError: a document that does not load (one line naming ``--config`` and the file).
    """
    from sc_drake.study.calibrate import CalibrationDocument, load_calibration

    path = args.config
    if path is None and args.resume and (Path(args.out) / "calibration.yaml").is_file():
        path = str(Path(args.out) / "calibration.yaml")
    if path is None:
        return CalibrationDocument(), None
    try:
        return load_calibration(path), Path(path).parent
    except ValueError as err:
        raise CliError(
            f"--config: expected a calibration document YAML file, got {path!r} ({err})"
        ) from None


def calibration_inputs(args: argparse.Namespace):
    """The effective calibration: the document (:func:`_calibration_document`), its settings
    changed by the options given (``--cycles N`` also caps the manual and demonstration
    cycles at N), and the scenario it names or ``--scenario``.

    Returns:
        ``(CalibrationConfig, Scenario)``: the scenario before the preset (the calibration
        applies it, :meth:`~sc_drake.study.calibrate.CalibrationConfig.scenario`).

    Raises:
        CliError: a document or scenario that does not load, or a rejected value.
    """
    from sc_drake.cli.common import load_scenario_arg, replace_scenario

    document, folder = _calibration_document(args)
    if args.scenario is not None:
        scenario = load_scenario_arg(args.scenario, None)
    else:
        try:
            scenario = document.scenario_file(folder).scenario
        except ValueError as err:
            raise CliError(
                f"--config: expected a calibration document naming a scenario that loads ({err})"
            ) from None
    config = document.calibration
    changes = {
        name: getattr(args, name)
        for name in ("trials", "novices", "seed", "preset", "optimizer", "novice_batch")
        if getattr(args, name) is not None
    }
    if args.subgoal_rule is not None:
        changes["subgoal_rule"] = args.subgoal_rule
    if args.cycles is not None:
        changes["cycles"] = args.cycles
        changes["manual_cycles"] = min(config.manual_cycles, args.cycles)
        changes["demo_cycles"] = min(config.demo_cycles, args.cycles)
    what = "--config" if args.config is not None else "the options"
    return replace_scenario(config, what, **changes), scenario


def _dump_config_done(args: argparse.Namespace, config, scenario) -> bool:
    """True (after writing the effective calibration document, its scenario inline, and
    printing where) when ``--dump-config`` was given."""
    from sc_drake.study.calibrate import CalibrationDocument, save_calibration

    if args.dump_config is None:
        return False
    document = CalibrationDocument(scenario=scenario, calibration=config)
    return write_dump("--dump-config", args.dump_config, save_calibration, document)


def cmd_calibrate(args: argparse.Namespace) -> int:
    from sc_drake.study.calibrate import CalibrationDocument, calibrate
    from sc_drake.study.population import SHIPPED_POPULATION

    config, scenario = calibration_inputs(args)
    if _dump_config_done(args, config, scenario):
        return 0
    try:
        budget = None if args.budget_minutes is None else 60.0 * args.budget_minutes
        result = run_dask_job(
            args,
            lambda: calibrate(
                CalibrationDocument(scenario=scenario, calibration=config),
                Path(args.out),
                workers=args.workers,
                scheduler=args.scheduler,
                resume=args.resume,
                budget_s=budget,
            ),
            f"sc-drake calibrate: interrupted; the finished trials are kept in "
            f"{Path(args.out) / 'calibration.db'}; continue with: sc-drake calibrate --resume "
            f"--out {args.out}",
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
    print(result.cost_line())
    for name, path in result.files.items():
        print(f"{name}: {path}")
    if args.install:
        shutil.copyfile(result.files["population"], SHIPPED_POPULATION)
        print(f"installed as the study's default population: {SHIPPED_POPULATION}")
    return 0


def _add_document_arguments(p: argparse.ArgumentParser) -> None:
    """``--config FILE``, ``--scenario FILE`` and ``--dump-config FILE``."""
    from sc_drake.cli.checks import parse_output_file

    p.add_argument(
        "--config",
        default=None,
        metavar="FILE",
        help="calibration document YAML (e.g. a calibration's OUT/calibration.yaml): the "
        "calibration's settings and the scenario it names; the options given override it "
        "(default: every setting its default, the default scenario; with --resume, the one "
        "in --out)",
    )
    p.add_argument(
        "--scenario",
        default=None,
        metavar="FILE",
        help="scenario YAML file or the name of a shipped scenario, in place of the one the "
        "document names (the preset replaces its shared controller)",
    )
    p.add_argument(
        "--dump-config",
        type=parse_output_file,
        default=None,
        metavar="FILE",
        help="write the effective calibration document (every value, the scenario inline) to "
        "FILE as YAML and exit",
    )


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
    _add_document_arguments(p)
    p.add_argument(
        "--trials",
        type=parse_count,
        default=None,
        help="Optuna trials (in all, with --resume; default: the document's, 30)",
    )
    p.add_argument(
        "--novices",
        type=parse_count,
        default=None,
        help="calibration novices per trial (default: the document's, 10)",
    )
    p.add_argument(
        "--cycles",
        type=parse_count,
        default=None,
        help="BSC cycles; the manual and demonstration cycles are at most as many (default: "
        "the document's, 9, with 3 manual and 3 demonstration cycles)",
    )
    add_dask_arguments(p, "address of an existing Dask cluster (probed first, 5 s timeout)")
    p.add_argument(
        "--seed",
        type=parse_seed,
        default=None,
        help="calibration novices' master seed (default: the document's, 31337)",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue the calibration in --out (with the documents it keeps there)",
    )
    p.add_argument(
        "--optimizer",
        choices=OPTIMIZER_CHOICES,
        default=None,
        help="tpe (every trial runs all novices), tpe_median (TPE; a trial whose partial loss "
        "after a batch of novices is worse than the median of earlier trials there is "
        "stopped) or cmaes (default: the document's, tpe)",
    )
    p.add_argument(
        "--novice-batch",
        type=parse_count,
        default=None,
        help="novices per batch; the partial loss is reported after each (default: the "
        "document's, 5)",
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
    add_preset_argument(p, default_text="the document's, paper")
    add_subgoal_rule_argument(p, "the document's, recurrent")
    p.set_defaults(func=cmd_calibrate)
