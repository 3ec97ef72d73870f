"""``sc-drake study``: the virtual user study of the paper's protocol, on Dask.

``study`` has three options left out of its ``--help`` (for short test and smoke-test
studies): ``--manual-cycles N``, ``--assisted-cycles N`` and ``--demo-cycles N`` set
:class:`~sc_drake.study.protocol.StudyConfig`'s ``manual_cycles``, ``assisted_cycles`` and
``demo_cycles`` (integers >= 1; the protocol's 3, 9 and 3 by default).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sc_drake.cli.checks import (
    parse_count,
    parse_input_file,
    parse_output_dir,
    parse_scheduler,
    parse_seed,
    parse_workers,
)
from sc_drake.cli.common import (
    CliError,
    add_dry_run_argument,
    add_preset_argument,
    dry_run_done,
    not_a_scheduler,
)


def _parse_arms(text: str) -> tuple[str, ...]:
    from sc_drake.study.protocol import ABLATION_ARMS, ARMS, STAGES

    if text == "standard":
        return STAGES
    if text == "ablation":
        return ("manual", *ABLATION_ARMS)
    arms = tuple(a.strip() for a in text.split(",") if a.strip())
    bad = [a for a in arms if a not in ARMS]
    if not arms or bad:
        raise CliError(
            f"--arms: expected a comma-separated list of {', '.join(ARMS)} (or 'standard', "
            f"'ablation'), got {text!r}"
        )
    if len(set(arms)) != len(arms):
        raise CliError(f"--arms: an arm is repeated in {text!r}")
    return arms


def _study_population(spec: str | None):
    """(population, source) of ``--population``: a file, ``hand``, or the shipped default."""
    from sc_drake.operators.params import NOVICE_POPULATION
    from sc_drake.study.calibrate import SHIPPED_POPULATION, load_population

    if spec == "hand":
        return NOVICE_POPULATION, "hand"
    path = Path(spec) if spec is not None else SHIPPED_POPULATION
    if spec is None and not path.is_file():
        return NOVICE_POPULATION, "hand"
    try:
        return load_population(path), ("calibrated" if spec is None else str(path))
    except ValueError as err:
        raise CliError(
            f"--population: expected a population JSON, got {str(path)!r} ({err})"
        ) from None


def cmd_study(args: argparse.Namespace) -> int:
    from sc_drake.control.presets import preset
    from sc_drake.study.protocol import StudyConfig
    from sc_drake.study.runner import load_config, print_study, run_study

    if args.resume is not None:
        try:
            parse_output_dir(args.resume)
            parse_input_file(str(Path(args.resume) / "config.pickle"))
            config = load_config(Path(args.resume))
        except (argparse.ArgumentTypeError, ValueError) as err:
            raise CliError(
                f"--resume: expected a study folder holding a config.pickle, got "
                f"{args.resume!r} ({err})"
            ) from None
        except Exception as err:  # unpickling a damaged file raises many kinds of errors
            raise CliError(
                f"--resume: expected a readable study configuration in {args.resume!r}, got "
                f"{type(err).__name__}: {err}"
            ) from None
        out = Path(args.resume)
    else:
        cycles = {
            name: value
            for name, value in (
                ("manual_cycles", args.manual_cycles),
                ("assisted_cycles", args.assisted_cycles),
                ("demo_cycles", args.demo_cycles),
            )
            if value is not None
        }
        population, source = _study_population(args.population)
        try:
            config = StudyConfig(
                n_operators=args.operators,
                seed=args.seed,
                population=population,
                population_source=source,
                shared=preset(args.preset),
                arms=_parse_arms(args.arms),
                demo_trench=args.demo_trench,
                record_operator=0 if args.record else None,
                **cycles,
            )
        except ValueError as err:
            raise CliError(str(err)) from None
        out = Path(args.out)
    if dry_run_done(args):
        return 0
    try:
        result = run_study(
            config,
            out,
            workers=args.workers,
            scheduler=args.scheduler,
            resume=args.resume is not None,
        )
    except OSError as err:
        if args.scheduler is None:
            raise
        raise not_a_scheduler(args.scheduler, err) from None
    except KeyboardInterrupt:
        print(
            f"sc-drake study: interrupted; the finished operators are kept in "
            f"{out / 'operators'}; continue with: sc-drake study --resume {out}",
            file=sys.stderr,
        )
        return 130
    print_study(result)
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("study", help="the virtual user study of the paper's protocol")
    p.add_argument("--operators", type=parse_count, default=10, help="number of novice operators")
    group = p.add_mutually_exclusive_group()
    group.add_argument(
        "--workers", type=parse_workers, default=2, help="local Dask worker processes"
    )
    group.add_argument(
        "--scheduler",
        type=parse_scheduler,
        default=None,
        help="address of an existing Dask cluster, tcp://HOST:PORT (checked to accept a "
        "connection within 5 s before the study starts)",
    )
    p.add_argument("--seed", type=parse_seed, default=2024, help="master seed")
    p.add_argument(
        "--out", type=parse_output_dir, default="sc_drake_out/study", help="output folder"
    )
    # short studies (tests, smoke runs); documented in the module docstring
    for flag in ("--manual-cycles", "--assisted-cycles", "--demo-cycles"):
        p.add_argument(flag, type=parse_count, default=None, help=argparse.SUPPRESS)
    add_preset_argument(p)
    p.add_argument(
        "--arms",
        default="standard",
        help="arms to run: 'standard' (manual,bsc,bsc_sa), 'ablation' (manual and every "
        "ablation arm) or a comma-separated list of manual, bsc, bsc_sa, bsc_sa_no_swai, "
        "bsc_sa_deviation, bsc_tuned, bsc_sa_tuned",
    )
    p.add_argument(
        "--demo-trench",
        choices=("deepening", "reset"),
        default="deepening",
        help="the skilled demonstration digs a deepening trench (default) or one reset each cycle",
    )
    p.add_argument("--no-record", dest="record", action="store_false", help="no Meshcat recording")
    p.add_argument(
        "--population",
        type=lambda text: text if text == "hand" else parse_input_file(text),
        default=None,
        help="novice population JSON (from sc-drake calibrate); default: the calibrated "
        "population shipped with the package, or 'hand' for the hand-set ranges",
    )
    p.add_argument(
        "--resume",
        default=None,
        metavar="OUT",
        help="continue the study in OUT, running only the operators it lacks",
    )
    add_dry_run_argument(p)
    p.set_defaults(func=cmd_study)
