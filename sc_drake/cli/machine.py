"""``sc-drake machine``: the simulated excavator alone, speaking LCM, in real time; or the LCM
self-test (both ends in this process over ``memq://``)."""

from __future__ import annotations

import argparse
import signal
from pathlib import Path

from sc_drake.cli.checks import parse_lcm_url, parse_output_file, parse_port, parse_positive_float
from sc_drake.cli.common import (
    add_dry_run_argument,
    add_out_argument,
    dry_run_or_dump_done,
    load_scenario_arg,
    start_meshcat,
    with_station,
)
from sc_drake.machine.conventions import JOINT_NAMES, POSITION_COLUMNS

#: Simulated time per pass of the machine's loop, s (the latency of Ctrl-C and --duration).
STEP = 0.1
LOG_GROUPS = (
    ("state", POSITION_COLUMNS + tuple(f"v_{j}" for j in JOINT_NAMES)),
    ("valve_command", tuple(f"uv_{j}" for j in JOINT_NAMES)),
    ("command_status", ("command_live", "hold_reason", "command_age_s", "command_messages")),
    ("bucket_load", ("bucket_load_m3",)),
    ("truck_load", ("truck_load_m3",)),
    ("spilled", ("spilled_m3",)),
    ("cycle", ("cycle",)),
)


def cmd_self_test() -> int:
    from sc_drake.sim.lcm_selftest import run_self_test

    checks = run_self_test()
    for check in checks:
        print(f"{'PASS' if check.ok else 'FAIL'}  {check.name}: {check.text}")
    return 0 if all(c.ok for c in checks) else 1


def _build(scenario, meshcat, out: Path):
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder

    from sc_drake.sim.lcm_station import LcmExcavatorMachine
    from sc_drake.systems.teleop import StreamingCsvLogger

    builder = DiagramBuilder()
    machine = builder.AddSystem(LcmExcavatorMachine(scenario, meshcat=meshcat))
    logger = builder.AddNamedSystem(
        "machine_log", StreamingCsvLogger(list(LOG_GROUPS), scenario.control_period)
    )
    for name, _ in LOG_GROUPS:
        builder.Connect(machine.GetOutputPort(name), logger.GetInputPort(name))
    simulator = Simulator(builder.Build())
    logger.open(out / "machine_log.csv")
    return machine, logger, simulator


def cmd_machine(args: argparse.Namespace) -> int:
    """Run the simulated machine on LCM until ``--duration`` or Ctrl-C."""
    from sc_drake.sim.scenario import save_scenario

    if args.self_test:
        return cmd_self_test()
    scenario = load_scenario_arg(args.scenario, "manual")
    scenario = with_station(scenario, "lcm", args.lcm_url)
    if dry_run_or_dump_done(args, scenario):
        return 0
    cfg = scenario.station
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print(f"wrote {save_scenario(scenario, out / 'scenario.yaml')}")
    meshcat = start_meshcat(args.port) if args.meshcat else None
    if meshcat is not None:
        print(f"Meshcat: {meshcat.web_url()}")
    machine, logger, simulator = _build(scenario, meshcat, out)
    print(
        f"machine on {cfg.lcm_url}: state on {cfg.state_channel} every {cfg.state_period} s, "
        f"valve commands from {cfg.command_channel} (held after {cfg.timeout} s without one); "
        "Ctrl-C ends",
        flush=True,
    )
    stop = {"now": False}
    previous = signal.signal(signal.SIGTERM, lambda *_: stop.update(now=True))
    simulator.set_target_realtime_rate(args.realtime)
    try:
        simulator.Initialize()
        t = 0.0
        while not stop["now"] and (args.duration is None or t < args.duration - 1e-9):
            t += STEP if args.duration is None else min(STEP, args.duration - t)
            simulator.AdvanceTo(t)
    except KeyboardInterrupt:
        pass
    finally:
        logger.close()
        signal.signal(signal.SIGTERM, previous)
    ctx = machine.GetMyContextFromRoot(simulator.get_context())
    status = machine.GetOutputPort("command_status").Eval(ctx)
    print(
        f"{simulator.get_context().get_time():.1f} s simulated; {int(status[3])} commands "
        f"received; wrote {out / 'machine_log.csv'} ({logger.rows_written} rows)"
    )
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "machine",
        help="the simulated excavator alone, on LCM (or the LCM self-test)",
        description="Run the simulated excavator (plant, hydraulics, soil) as a machine on "
        "LCM, in real time: it publishes its joint state, soil volumes and terrain and obeys "
        "the valve commands it receives (`sc-drake simulate --station lcm` or `teleop "
        "--station lcm` drive it). --self-test checks the link instead, both ends in this "
        "process over memq:// (no network).",
    )
    p.add_argument("--self-test", action="store_true", help="run the LCM self-test and exit")
    p.add_argument(
        "--lcm-url",
        type=parse_lcm_url,
        default=None,
        metavar="URL",
        help="default: the scenario's, udpm://239.255.76.67:7667?ttl=0 (this computer only)",
    )
    p.add_argument(
        "--scenario",
        default=None,
        metavar="FILE",
        help="scenario YAML file or a shipped scenario's name (the machine, soil and station "
        "sections are used; default: manual)",
    )
    p.add_argument(
        "--dump-scenario",
        type=parse_output_file,
        default=None,
        metavar="FILE",
        help="write the effective scenario to FILE as YAML and exit",
    )
    p.add_argument(
        "--duration", type=parse_positive_float, default=None, help="s (default: until Ctrl-C)"
    )
    p.add_argument(
        "--realtime",
        type=parse_positive_float,
        default=1.0,
        help="target real-time rate (default 1: a controller in another process keeps pace)",
    )
    p.add_argument("--meshcat", action="store_true", help="show the machine in Meshcat")
    p.add_argument("--port", type=parse_port, default=None)
    add_out_argument(p, "machine")
    add_dry_run_argument(p)
    p.set_defaults(func=cmd_machine)
