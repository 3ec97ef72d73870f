"""``sc-drake study``: the virtual user study of the paper's protocol, on Dask.

``study`` has three options left out of its ``--help`` (for short test and smoke-test
studies): ``--manual-cycles N``, ``--assisted-cycles N`` and ``--demo-cycles N`` set the
study's ``manual_cycles``, ``assisted_cycles`` and ``demo_cycles`` (integers >= 1; the
protocol's 3, 9 and 3 by default).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from sc_drake.cli.checks import (
    parse_count,
    parse_input_file,
    parse_output_dir,
    parse_output_file,
    parse_seed,
)
from sc_drake.cli.common import (
    CliError,
    add_dask_arguments,
    add_dry_run_argument,
    add_out_argument,
    add_scenario_arguments,
    add_subgoal_rule_argument,
    dry_run_done,
    dump_scenario_done,
    replace_scenario,
    run_dask_job,
    with_preset,
    write_dump,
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
        "(default: the study document's, standard)"
    )


class _StudyHelpFormatter(argparse.HelpFormatter):
    """Writes the ``--arms`` help from the arm registry when the help is shown: the registry's
    module loads Drake, which building the parser does not."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if "--arms" in action.option_strings:
            return arms_help()
        return super()._get_help_string(action)


def _study_document(args: argparse.Namespace):
    """The study document of ``--study`` and its folder; without it the default document
    (:class:`~sc_drake.study.settings.StudyDocument`) and None.

    Raises:
        CliError: a document that does not load (one line naming ``--study`` and the file).
    """
    from sc_drake.study.settings import StudyDocument, load_study

    if args.study is None:
        return StudyDocument(), None
    try:
        return load_study(args.study), Path(args.study).parent
    except ValueError as err:
        raise CliError(
            f"--study: expected a study document YAML file, got {args.study!r} ({err})"
        ) from None


def _older_format(read, settings_given: bool) -> None:
    """Say (one warning line) that ``read`` is a scenario file of the older format, whether its
    study section is read, and that its operator sections (those of a single run) are not."""
    import warnings

    from sc_drake.sim.run_document import OPERATOR_SECTIONS
    from sc_drake.sim.scenario import LegacyScenarioWarning, legacy_note, older_format

    what = (
        "is not read (--study gives the study's settings)"
        if settings_given
        else "is read as the study's settings; give them as a study document instead "
        "(--study FILE; the study's OUT/study.yaml is one)"
    )
    study = f"its study section {what}" if "study" in read.legacy else ""
    warnings.warn(
        older_format(read, [study, legacy_note(read, OPERATOR_SECTIONS)]),
        LegacyScenarioWarning,
        stacklevel=2,
    )


def study_inputs(args: argparse.Namespace):
    """The settings and the scenario of a new study before its options: ``--study`` (default:
    every setting its default, the default study scenario), its scenario replaced by
    ``--scenario`` when given. The study section of an older-format ``--scenario`` file is
    read as the settings when ``--study`` is not given.

    Returns:
        ``(StudySettings, Scenario)``.

    Raises:
        CliError: a document or scenario that does not load, naming its option.
    """
    from sc_drake.cli.common import read_scenario_arg
    from sc_drake.study.settings import legacy_settings

    document, folder = _study_document(args)
    if args.scenario is None:
        try:
            read = document.scenario_file(folder)
        except ValueError as err:
            raise CliError(
                f"--study: expected a study document naming a scenario that loads, got "
                f"{args.study!r} ({err})"
            ) from None
    else:
        read = read_scenario_arg(args.scenario)
    settings = document.study
    if read.legacy:
        _older_format(read, settings_given=args.study is not None)
        if args.study is None and "study" in read.legacy:
            try:
                settings = legacy_settings(read)
            except ValueError as err:
                raise CliError(
                    f"--scenario: expected a scenario YAML file, got {args.scenario!r} ({err})"
                ) from None
    return settings, read.scenario


def study_scenario(args: argparse.Namespace):
    """The effective settings and scenario of a new study: :func:`study_inputs`, the settings
    changed by the options given, the scenario by ``--preset`` (a preset replaces the
    scenario's shared-control settings, overrides included).

    Returns:
        ``(StudySettings, Scenario)``.
    """
    settings, scenario = study_inputs(args)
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
    what = "--study" if args.study is not None else "--scenario"
    settings = replace_scenario(settings, what, **changes)
    return settings, with_preset(scenario, args.preset)


def _study_config(args: argparse.Namespace, settings, scenario):
    """The study of ``settings`` and ``scenario``, resolved (a
    :class:`~sc_drake.study.protocol.ResolvedStudy`); a population that does not load is a
    one-line error naming ``--population`` (or ``--study`` / ``--scenario``, whose population
    it is), any other rejected value one naming ``--study`` or ``--scenario`` and its file."""
    from sc_drake.study.population import resolve_population
    from sc_drake.study.protocol import StudyConfig

    source = "--study" if args.study is not None else "--scenario"
    given = args.study if args.study is not None else args.scenario
    spec = settings.population
    try:
        resolve_population(spec)
    except ValueError as err:
        name = "--population" if args.population is not None else source
        raise CliError(f"{name}: expected a population JSON, got {spec!r} ({err})") from None
    try:
        return StudyConfig.from_settings(settings, scenario).resolved()
    except ValueError as err:
        raise CliError(f"{source}: {'' if given is None else f'{given}: '}{err}") from None


def _dump_study_done(args: argparse.Namespace, config) -> bool:
    """True (after writing the study document, its scenario inline, and printing where) when
    ``--dump-study`` was given."""
    from sc_drake.study.settings import StudyDocument, save_study

    if args.dump_study is None:
        return False
    document = StudyDocument(scenario=config.scenario, study=config.settings)
    return write_dump("--dump-study", args.dump_study, save_study, document)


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
        config = _study_config(args, *study_scenario(args))
        out = Path(args.out)
    if dry_run_done(args):
        return 0
    dumped = dump_scenario_done(args, config.scenario)
    if _dump_study_done(args, config) or dumped:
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


def _add_document_arguments(p: argparse.ArgumentParser) -> None:
    """``--study FILE``, ``--dump-study FILE`` and the scenario arguments (``--scenario``,
    ``--dump-scenario``, ``--preset``)."""
    p.add_argument(
        "--study",
        default=None,
        metavar="FILE",
        help="study document YAML (e.g. a study's OUT/study.yaml): the study's settings and "
        "the scenario it names; the options given override it (default: every setting its "
        "default, the default study scenario)",
    )
    p.add_argument(
        "--dump-study",
        type=parse_output_file,
        default=None,
        metavar="FILE",
        help="write the effective study document (every value, the scenario inline) to FILE "
        "as YAML and exit",
    )
    add_scenario_arguments(p, "the one --study names, or every value its default")


def add_parser(sub) -> None:
    p = sub.add_parser(
        "study",
        help="the virtual user study of the paper's protocol",
        description="The virtual user study of the paper's protocol. Its settings are those "
        "of the study document (--study), changed by the options given; its trials run the "
        "scenario the document names, or --scenario. The two documents it runs with are "
        "written to OUT/study.yaml and OUT/scenario.yaml (--study OUT/study.yaml runs the "
        "same study).",
        formatter_class=_StudyHelpFormatter,
    )
    p.add_argument(
        "--operators",
        type=parse_count,
        default=None,
        help="number of novice operators (default: the study document's, 10)",
    )
    add_dask_arguments(
        p,
        "address of an existing Dask cluster, tcp://HOST:PORT (checked to accept a "
        "connection within 5 s before the study starts)",
    )
    p.add_argument(
        "--seed",
        type=parse_seed,
        default=None,
        help="master seed (default: the study document's, 2024)",
    )
    add_out_argument(p, "study")
    # short studies (tests, smoke runs); documented in the module docstring
    for flag in ("--manual-cycles", "--assisted-cycles", "--demo-cycles"):
        p.add_argument(flag, type=parse_count, default=None, help=argparse.SUPPRESS)
    _add_document_arguments(p)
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
        "curled) (default: the study document's, skilled_practice)",
    )
    p.add_argument(
        "--demo-trench",
        choices=("deepening", "reset"),
        default=None,
        help="the skilled demonstration digs a deepening trench or one reset each cycle "
        "(default: the study document's, deepening)",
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
        "shipped with the package) or 'hand' (the hand-set ranges); default: the study "
        f"document's, {DEFAULT_POPULATION}",
    )
    add_subgoal_rule_argument(p, "the study document's, recurrent")
    p.add_argument(
        "--resume",
        default=None,
        metavar="OUT",
        help="continue the study in OUT, running only the operators it lacks",
    )
    add_dry_run_argument(p)
    p.set_defaults(func=cmd_study)
