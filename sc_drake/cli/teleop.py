"""``sc-drake teleop``: drive the excavator yourself in Meshcat, in any mode, in real time."""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
from pathlib import Path

from sc_drake.cli.checks import (
    parse_count,
    parse_input_file,
    parse_output_file,
    parse_port,
    parse_positive_float,
)
from sc_drake.cli.common import (
    CliError,
    add_dry_run_argument,
    add_out_argument,
    add_scenario_arguments,
    add_station_arguments,
    dry_run_or_dump_done,
    scenario_from_args,
    start_meshcat,
)
from sc_drake.control.subgoals import SubgoalSet
from sc_drake.machine.conventions import COMMAND_COLUMNS, LB_PER_KG, POSITION_COLUMNS
from sc_drake.sim.scenario import save_scenario
from sc_drake.sim.teleop_session import TeleopConfig, TeleopSession, TeleopSummary, load_subgoals
from sc_drake.teleop.devices import KEYBOARD_KEYS, LinkParams

#: The shipped scenario of ``teleop`` without ``--scenario``.
DEFAULT_SCENARIO = "manual"


def cmd_teleop(args: argparse.Namespace) -> int:
    """Drive the excavator by hand in Meshcat, in real time."""
    return run_teleop(args)


def _print(*args) -> None:
    print(*args, flush=True)


def print_summary(summary: TeleopSummary) -> None:
    """The cycle table and the session's figures."""
    _print(f"{'cycle':>5s} {'time [s]':>9s} {'dirt [kg]':>10s} {'dirt [lb]':>10s}")
    for c in summary.cycles:
        _print(f"{c.index:5d} {c.cycle_time:9.2f} {c.dirt_kg:10.3f} {c.dirt_kg * LB_PER_KG:10.3f}")
    _print(
        f"teleop: simulated {summary.sim_time:.1f} s in {summary.active_wall:.1f} s wall "
        f"(achieved real-time rate {summary.realtime_rate:.3f}; paused {summary.paused_wall:.1f}"
        f" s); {len(summary.cycles)} cycles scored; ended by {summary.ended_by}"
    )


def _load_subgoals_arg(args: argparse.Namespace, mode: str):
    """The ``--subgoals`` file, checked; ``None`` without it (only ``manual`` may go without)."""
    subgoals = None
    if getattr(args, "subgoals", None):
        try:
            subgoals = load_subgoals(args.subgoals)
            SubgoalSet.from_any(subgoals)
        except (OSError, ValueError, KeyError, TypeError, AttributeError, IndexError) as err:
            raise CliError(
                f"--subgoals: expected a subgoal JSON file (from sc-drake identify), got "
                f"{args.subgoals!r} ({err})"
            ) from None
    if mode != "manual" and subgoals is None:
        raise CliError(f"--mode {mode} needs --subgoals subgoals.json (from sc-drake identify)")
    return subgoals


def _teleop_config(args: argparse.Namespace) -> TeleopConfig:
    """The session's :class:`TeleopConfig` from ``--cycles``, ``--duration``, ``--realtime``
    and ``--stale-timeout``; a :class:`CliError` naming the argument when one is off."""
    stale = getattr(args, "stale_timeout", 0.25)
    try:
        link = LinkParams(stale_timeout=stale)
    except ValueError:
        low = 2 * LinkParams.heartbeat_period
        raise CliError(
            f"--stale-timeout: expected a finite number >= {low:g} s (twice the heartbeat "
            f"period), got {stale!r}"
        ) from None
    try:
        return TeleopConfig(
            cycles=getattr(args, "cycles", None),
            duration=args.duration,
            realtime=args.realtime,
            link=link,
        )
    except ValueError as err:
        raise CliError(str(err)) from None


def _print_instructions(meshcat, page, mode: str, log: Path, link: LinkParams) -> None:
    """Where to open the session, where it logs, and the gamepad, keyboard and safety rules."""
    _print(f"Meshcat: {meshcat.web_url()}")
    if page is not None:
        _print(f"Teleop page (open this one; it sends the link heartbeat): {page.url}")
    _print(f"mode {mode}; log {log} (written as it goes)")
    _print("Gamepad (ISO): left stick = swing / stick, right stick = boom / bucket; Start pauses.")
    keys = ", ".join(f"{j}: {a[-1]}/{b[-1]}" for j, (a, b) in KEYBOARD_KEYS.items())
    _print(f"Keyboard: {keys} (decrease/increase); Space stops; P pauses / resumes.")
    _print(
        f"Safety: no message from the browser for {link.stale_timeout:.2f} s, a lost gamepad "
        "or a closed browser holds the machine. Ctrl-C ends the session."
    )


def _write_results(summary: TeleopSummary, out: Path, mode: str, log: Path, subgoals, shared):
    """The summary JSON, the adjusted subgoals (when the session adjusted them) and, after a
    ``manual`` session, the ``sc-drake identify`` command for its log."""
    spath = out / f"teleop_{mode}_summary.json"
    spath.write_text(
        json.dumps({**summary.to_dict(), "preset": shared.describe()}, indent=1, default=float)
    )
    _print(f"wrote {log} ({summary.rows} rows)\nwrote {spath}")
    if summary.subgoals_final is not None and hasattr(subgoals, "to_json"):
        fpath = out / f"teleop_{mode}_subgoals_final.json"
        with contextlib.suppress(ValueError):
            dataclasses.replace(subgoals, subgoals=summary.subgoals_final.subgoals).save(fpath)
            _print(f"wrote {fpath} (the adjusted subgoals; --subgoals of a next trial)")
    if mode == "manual":
        _print(
            "identify subgoals from this demonstration:\n  sc-drake identify "
            f"{log} --time-col time --command-cols {','.join(COMMAND_COLUMNS)} "
            f"--state-cols {','.join(POSITION_COLUMNS)} --out subgoals.json"
        )


def run_teleop(args: argparse.Namespace) -> int:
    """``sc-drake teleop`` (arguments: see :func:`add_parser`)."""
    from sc_drake.viz.hud import TeleopPageServer, teleop_page_html

    scenario = scenario_from_args(args, DEFAULT_SCENARIO)
    mode = scenario.mode
    subgoals = _load_subgoals_arg(args, mode)
    config = _teleop_config(args)
    link = config.link
    out = Path(getattr(args, "out", None) or "sc_drake_out/teleop")
    log = Path(args.log) if getattr(args, "log", None) else out / f"teleop_{mode}.csv"
    shared = scenario.shared_control.to_params()
    if dry_run_or_dump_done(args, scenario):
        return 0
    try:
        out.mkdir(parents=True, exist_ok=True)
        log.parent.mkdir(parents=True, exist_ok=True)
        log.touch()
        save_scenario(scenario, out / "scenario.yaml")
    except OSError as err:
        raise CliError(f"cannot write the log or the output folder: {err}") from None
    meshcat = start_meshcat(args.port)
    session = TeleopSession(meshcat, config, scenario, subgoals, log)
    page = None
    try:
        page = TeleopPageServer(teleop_page_html(meshcat, link.heartbeat_period))
    except (OSError, ValueError) as err:
        _print(f"teleop: no teleop page ({err}); use Drake's page (no heartbeat)")
    _print_instructions(meshcat, page, mode, log, link)
    try:
        summary = session.run()
    finally:
        if page is not None:
            page.close()
    print_summary(summary)
    _write_results(summary, out, mode, log, subgoals, shared)
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser("teleop", help="a person drives the excavator in Meshcat, in any mode")
    p.add_argument("--mode", choices=("manual", "bsc", "bsc_sa"), help="default: the scenario's")
    p.add_argument(
        "--subgoals", type=parse_input_file, default=None, help="SubgoalModel JSON (bsc, bsc_sa)"
    )
    p.add_argument("--cycles", type=parse_count, default=None, help="end after N cycles")
    p.add_argument(
        "--log",
        type=parse_output_file,
        default=None,
        help="CSV log (default: OUT/teleop_<mode>.csv)",
    )
    add_out_argument(p, "teleop")
    p.add_argument("--duration", type=parse_positive_float, default=None, help="seconds to run")
    p.add_argument("--port", type=parse_port, default=None, help="Meshcat port (default: any free)")
    p.add_argument(
        "--realtime", type=parse_positive_float, default=1.0, help="target real-time rate"
    )
    p.add_argument(
        "--stale-timeout", type=parse_positive_float, default=0.25, help="link timeout, s"
    )
    add_scenario_arguments(p, f"the shipped {DEFAULT_SCENARIO} scenario")
    add_station_arguments(p)
    add_dry_run_argument(p)
    p.set_defaults(func=cmd_teleop)
