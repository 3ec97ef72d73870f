"""``sc-drake simulate``: the closed loop of a scenario with the simulated operator of a run
document, its logs and figures."""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import numpy as np

from sc_drake.cli.checks import (
    parse_count,
    parse_input_file,
    parse_operator,
    parse_output_file,
    parse_port,
    parse_seed,
)
from sc_drake.cli.common import (
    CliError,
    add_dry_run_argument,
    add_out_argument,
    add_scenario_arguments,
    add_station_arguments,
    dry_run_done,
    dump_scenario_done,
    load_subgoals_arg,
    print_cycles,
    replace_scenario,
    start_meshcat,
    with_scenario_options,
)
from sc_drake.cli.run_args import (
    add_run_arguments,
    dump_run_done,
    operators_note,
    run_inputs,
    warn_older_format,
)

#: The mode (and shipped scenario) of ``simulate`` without ``--mode`` or ``--scenario``.
DEFAULT_MODE = "bsc_sa"


def simulate_run(args: argparse.Namespace):
    """The effective run document of ``simulate``, its scenario inline: ``--run`` (default:
    every value its default), its scenario replaced by ``--scenario`` (a run document that
    names none: the shipped scenario of ``--mode``, ``bsc_sa`` without it), then ``--mode``,
    ``--station``, ``--lcm-url`` and ``--preset`` on the scenario and ``--operator``,
    ``--seed``, ``--cycles`` on the operator, where given. An older-format scenario file is
    said in one warning line."""
    from sc_drake.sim.scenario import legacy_note

    run, read = run_inputs(args, None, args.mode or DEFAULT_MODE)
    warn_older_format(
        read, [operators_note(read, args.run is not None), legacy_note(read, ("study",))]
    )
    changes = {
        key: value
        for key, value in (("spec", args.operator), ("seed", args.seed), ("cycles", args.cycles))
        if value is not None
    }
    operator = replace_scenario(run.operator, "--operator/--seed/--cycles", **changes)
    scenario = with_scenario_options(args, run.scenario)
    return dataclasses.replace(run, scenario=scenario, operator=operator)


def cmd_simulate(args: argparse.Namespace) -> int:
    from sc_drake.sim.run_document import save_run
    from sc_drake.sim.runs import TrialSpec, run_trial, write_demo_log
    from sc_drake.sim.scenario import save_scenario
    from sc_drake.viz.figures import plot_blending_signals, plot_subgoal_adjustment
    from sc_drake.viz.recording import save_static_html

    run = simulate_run(args)
    scenario, mode, op = run.scenario, run.scenario.mode, run.operator
    subgoals = load_subgoals_arg(args.subgoals)
    needs_subgoals = mode != "manual" and subgoals is None
    dumping = args.dump_scenario is not None or args.dump_run is not None
    if needs_subgoals and (not dumping or args.dry_run):
        raise CliError(f"--mode {mode} needs --subgoals subgoals.json")
    if dry_run_done(args):
        return 0
    dumped = dump_scenario_done(args, scenario)
    if dump_run_done(args, run) or dumped:
        return 0
    meshcat = start_meshcat(args.port) if (args.meshcat or args.record) else None
    if meshcat is not None:
        print(f"Meshcat: {meshcat.web_url()}")
    result = run_trial(
        scenario,
        TrialSpec.from_operator(op),
        subgoals,
        meshcat=meshcat,
        record=args.record is not None,
    )
    print_cycles(result)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"wrote {save_scenario(scenario, out / 'scenario.yaml')}")
    print(f"wrote {save_run(dataclasses.replace(run, scenario='scenario.yaml'), out / 'run.yaml')}")
    run_json = out / f"{mode}_run.json"
    shared = scenario.shared_control.to_params()
    run_json.write_text(
        json.dumps(
            {
                "mode": mode,
                "scenario": "scenario.yaml",
                "subgoals": args.subgoals,
                "operator": result.operator,
                "seed": result.seed,
                "preset": shared.describe() if mode != "manual" else None,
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
    log, _ = write_demo_log(result, out / f"{mode}_log.csv")
    print(f"wrote {log}")
    if mode != "manual":
        fig = plot_blending_signals(result, out / f"{mode}_blending.png")
        print(f"wrote {fig}")
        fig = plot_subgoal_adjustment(result, out / f"{mode}_subgoals.png")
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
    p = sub.add_parser(
        "simulate",
        help="run the closed loop with a simulated operator",
        description="Run the closed loop of a scenario with a simulated operator: those of "
        "the run document (--run), or --scenario; the options given override their values. "
        "The two documents it runs with are written to OUT/run.yaml and OUT/scenario.yaml "
        "(--run OUT/run.yaml --subgoals FILE runs it again).",
    )
    p.add_argument(
        "--mode",
        choices=("manual", "bsc", "bsc_sa"),
        default=None,
        help=f"default: the scenario's ({DEFAULT_MODE} without --scenario)",
    )
    p.add_argument(
        "--operator",
        type=parse_operator,
        default=None,
        help="skilled | skilled_practice | novice:SEED (default: the run document's, novice:1)",
    )
    p.add_argument(
        "--subgoals", type=parse_input_file, default=None, help="SubgoalModel JSON (from identify)"
    )
    p.add_argument(
        "--cycles", type=parse_count, default=None, help="default: the run document's (9)"
    )
    p.add_argument(
        "--seed",
        type=parse_seed,
        default=None,
        help="operator's behaviour seed (default: the run document's, 0)",
    )
    p.add_argument("--meshcat", action="store_true", help="show the run in Meshcat")
    p.add_argument(
        "--record", type=parse_output_file, default=None, help="save a Meshcat HTML recording here"
    )
    p.add_argument("--port", type=parse_port, default=None)
    add_out_argument(p, "simulate")
    add_run_arguments(p, "every value its default")
    add_scenario_arguments(
        p, f"the one --run names, or the shipped scenario of --mode, {DEFAULT_MODE} without it"
    )
    add_station_arguments(p)
    add_dry_run_argument(p)
    p.set_defaults(func=cmd_simulate)
