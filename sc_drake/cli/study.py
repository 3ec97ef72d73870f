"""``sc-drake study``: the virtual user study of the paper's protocol, on Dask.

``study`` has three options left out of its ``--help`` (for short test and smoke-test
studies): ``--manual-cycles N``, ``--assisted-cycles N`` and ``--demo-cycles N`` set the
scenario's ``study.manual_cycles``, ``study.assisted_cycles`` and ``study.demo_cycles``
(integers >= 1; the protocol's 3, 9 and 3 by default).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from sc_drake.cli.checks import parse_count, parse_input_file, parse_output_dir, parse_seed
from sc_drake.cli.common import (
    CliError,
    add_dask_arguments,
    add_dry_run_argument,
    add_out_argument,
    add_scenario_arguments,
    add_subgoal_rule_argument,
    dry_run_or_dump_done,
    replace_scenario,
    run_dask_job,
    scenario_from_args,
)
from sc_drake.machine.conventions import DEFAULT_POPULATION, POPULATION_NAMES, SKILLED_SPECS


def _parse_arms(text: str) -> tuple[str, ...]:
    """The arms ``--arms`` names: a group of the registry or a comma-separated list of arms
    (:data:`~sc_drake.study.protocol.ARM_REGISTRY`)."""
    from sc_drake.study.protocol import ARM_GROUPS, ARM_REGISTRY, group_arms

    if text in ARM_GROUPS:
        return group_arms(text)
    arms = tuple(a.strip() for a in text.split(",") if a.strip())
    bad = [a for a in arms if a not in ARM_REGISTRY]
    if not arms or bad:
        groups = ", ".join(f"'{g}'" for g in ARM_GROUPS)
        raise CliError(
            f"--arms: expected a comma-separated list of {', '.join(ARM_REGISTRY)} (or "
            f"{groups}), got {text!r}"
        )
    if len(set(arms)) != len(arms):
        raise CliError(f"--arms: an arm is repeated in {text!r}")
    return arms


def arms_help() -> str:
    """The help of ``--arms``: the registry's groups, each with its arms, and every arm."""
    from sc_drake.study.protocol import ARM_GROUPS, ARM_REGISTRY, group_arms

    groups = ", ".join(
        f"'{group}' ({what}: {', '.join(group_arms(group))})" for group, what in ARM_GROUPS.items()
    )
    return (
        f"arms to run: {groups}, or a comma-separated list of {', '.join(ARM_REGISTRY)} "
        "(default: the scenario's, standard)"
    )


class _StudyHelpFormatter(argparse.HelpFormatter):
    """Writes the ``--arms`` help from the arm registry when the help is shown: the registry's
    module loads Drake, which building the parser does not."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if "--arms" in action.option_strings:
            return arms_help()
        return super()._get_help_string(action)


def study_scenario(args: argparse.Namespace):
    """The effective scenario of a new study: ``--scenario`` (default: ``Scenario(name=
    "study")``, every value its default), its ``study`` section changed by the options given,
    then ``--preset``."""
    import dataclasses

    from sc_drake.sim.scenario import Scenario

    changes = {
        name: value
        for name, value in (
            ("n_operators", args.operators),
            ("seed", args.seed),
            ("manual_cycles", args.manual_cycles),
            ("assisted_cycles", args.assisted_cycles),
            ("demo_cycles", args.demo_cycles),
            ("arms", None if args.arms is None else _parse_arms(args.arms)),
            ("demo_trench", args.demo_trench),
            ("record", args.record),
            ("population", args.population),
            ("demonstrator", args.demonstrator),
            ("subgoal_rule", args.subgoal_rule),
        )
        if value is not None
    }

    def edit(scenario):
        study = replace_scenario(scenario.study, "--scenario", **changes)
        return dataclasses.replace(scenario, study=study)

    return scenario_from_args(args, Scenario(name="study"), edit)


def _study_config(args: argparse.Namespace, scenario):
    """The study of ``scenario``, resolved (a :class:`~sc_drake.study.protocol.ResolvedStudy`:
    its ``scenario`` is the effective one); a population that does not load is a one-line
    error naming ``--population`` (or ``--scenario``, whose population it is), any other
    rejected value one naming ``--scenario``."""
    from sc_drake.study.population import resolve_population
    from sc_drake.study.protocol import StudyConfig

    spec = scenario.study.population
    try:
        resolve_population(spec)
    except ValueError as err:
        name = "--population" if args.population is not None else "--scenario"
        raise CliError(f"{name}: expected a population JSON, got {spec!r} ({err})") from None
    try:
        return StudyConfig.from_scenario(scenario).resolved()
    except ValueError as err:
        raise CliError(f"--scenario: {err}") from None


def cmd_study(args: argparse.Namespace) -> int:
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
        config = _study_config(args, study_scenario(args))
        out = Path(args.out)
    if dry_run_or_dump_done(args, config.scenario):
        return 0
    result = run_dask_job(
        args,
        lambda: run_study(
            config,
            out,
            workers=args.workers,
            scheduler=args.scheduler,
            resume=args.resume is not None,
        ),
        f"sc-drake study: interrupted; the finished operators are kept in "
        f"{out / 'operators'}; continue with: sc-drake study --resume {out}",
    )
    if result is None:
        return 130
    print_study(result)
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "study",
        help="the virtual user study of the paper's protocol",
        description="The virtual user study of the paper's protocol. Its settings are the "
        "scenario's study section, changed by the options given; the effective scenario is "
        "written to OUT/scenario.yaml (--scenario OUT/scenario.yaml runs the same study).",
        formatter_class=_StudyHelpFormatter,
    )
    p.add_argument(
        "--operators",
        type=parse_count,
        default=None,
        help="number of novice operators (default: the scenario's, 10)",
    )
    add_dask_arguments(
        p,
        "address of an existing Dask cluster, tcp://HOST:PORT (checked to accept a "
        "connection within 5 s before the study starts)",
    )
    p.add_argument(
        "--seed", type=parse_seed, default=None, help="master seed (default: the scenario's, 2024)"
    )
    add_out_argument(p, "study")
    # short studies (tests, smoke runs); documented in the module docstring
    for flag in ("--manual-cycles", "--assisted-cycles", "--demo-cycles"):
        p.add_argument(flag, type=parse_count, default=None, help=argparse.SUPPRESS)
    add_scenario_arguments(p, "every value its default")
    p.add_argument(
        "--arms",
        default=None,
        help="arms to run (listed from the arm registry when the help is shown)",
    )
    p.add_argument(
        "--demonstrator",
        choices=SKILLED_SPECS,
        default=None,
        help="the demonstrating skilled operator: 'skilled' (a fixed 0.03 m cut) or "
        "'skilled_practice' (a cut that fills the bucket at a handbook fill factor, carried "
        "curled) (default: the scenario's, skilled_practice)",
    )
    p.add_argument(
        "--demo-trench",
        choices=("deepening", "reset"),
        default=None,
        help="the skilled demonstration digs a deepening trench or one reset each cycle "
        "(default: the scenario's, deepening)",
    )
    p.add_argument(
        "--no-record",
        dest="record",
        action="store_false",
        default=None,
        help="no Meshcat recording",
    )
    p.add_argument(
        "--population",
        type=lambda text: text if text in POPULATION_NAMES else parse_input_file(text),
        default=None,
        help="novice population JSON (from sc-drake calibrate), 'calibrated' (the population "
        "shipped with the package) or 'hand' (the hand-set ranges); default: the scenario's, "
        f"{DEFAULT_POPULATION}",
    )
    add_subgoal_rule_argument(p, "the scenario's, recurrent")
    p.add_argument(
        "--resume",
        default=None,
        metavar="OUT",
        help="continue the study in OUT, running only the operators it lacks",
    )
    add_dry_run_argument(p)
    p.set_defaults(func=cmd_study)
