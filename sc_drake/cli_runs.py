"""``sc-drake record-demo``, ``sc-drake simulate`` and ``sc-drake study``.

Every argument is checked before any simulation starts (:mod:`sc_drake.cli_checks`); a bad
one ends the command with one line ``sc-drake <cmd>: --arg: expected ..., got X`` and exit code
2. ``--dry-run`` stops after the checks (prints ``arguments OK``, exit 0).

``study`` has three options left out of its ``--help`` (for short test and smoke-test
studies): ``--manual-cycles N``, ``--assisted-cycles N`` and ``--demo-cycles N`` set
:class:`~sc_drake.study.protocol.StudyConfig`'s ``manual_cycles``, ``assisted_cycles`` and
``demo_cycles`` (integers >= 1; the protocol's 3, 9 and 3 by default).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from sc_drake.cli import (
    CliError,
    add_dry_run_argument,
    add_preset_argument,
    dry_run_done,
    not_a_scheduler,
)
from sc_drake.cli_checks import (
    parse_count,
    parse_input_file,
    parse_operator,
    parse_output_dir,
    parse_output_file,
    parse_port,
    parse_scheduler,
    parse_seed,
    parse_workers,
)

#: Log formats of ``record-demo --out`` (by extension; see ``identification.logio.write_log``).
LOG_SUFFIXES = (".csv", ".txt", ".tsv", ".npz")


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
        raise CliError(f"--subgoals: expected an existing file, got {path!r} (no such file)")
    try:
        model = SubgoalModel.load(p)
        return SubgoalSet.from_any(model)
    except (OSError, ValueError, KeyError, TypeError, AttributeError, IndexError) as err:
        raise CliError(
            f"--subgoals: expected a subgoal JSON file (from sc-drake identify), got {path!r} "
            f"({err})"
        ) from None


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
    if Path(args.out).suffix.lower() not in LOG_SUFFIXES:
        raise CliError(
            f"--out: expected a log file ending in {', '.join(LOG_SUFFIXES)}, got {args.out!r}"
        )
    if dry_run_done(args):
        return 0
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
    from sc_drake.control.presets import preset

    shared = preset(args.preset)
    if dry_run_done(args):
        return 0
    meshcat = _start_meshcat(args.port) if (args.meshcat or args.record) else None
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


def add_parsers(sub) -> None:
    p = sub.add_parser("record-demo", help="record a demonstration by a simulated operator")
    p.add_argument(
        "--operator", type=parse_operator, default="skilled", help="skilled | novice:SEED"
    )
    p.add_argument("--cycles", type=parse_count, default=3)
    p.add_argument("--seed", type=parse_seed, default=0, help="operator's random seed")
    p.add_argument("--out", type=parse_output_file, required=True, help="log file (.csv or .npz)")
    add_dry_run_argument(p)
    p.set_defaults(func=cmd_record_demo)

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
    add_study_parser(sub)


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


def add_study_parser(sub) -> None:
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
