"""Self-test of the LCM station: both ends in one process over ``memq://`` (no network).

:func:`run_self_test` runs four checks and returns their figures (``sc-drake machine
--self-test`` prints them):

1. **Equivalence.** An open-loop lever script (manual mode, two dig-and-dump cycles) through
   controller → interface → LCM → simulated machine → LCM → interface, against the same
   script in the direct diagram. The chain adds one control period, so every station signal
   the interface reports must equal the direct one a period later, bit for bit; the cycles
   then end one period later, and carry the same dirt.
2. **State stall.** The machine stops publishing its state: the interface must send a zero
   command within the timeout plus two periods (the last message's own period, and the tick
   that sees it stale).
3. **Command stall.** The interface stops publishing commands: the machine must apply zero
   within the same bound.
4. **Malformed state and restart.** Messages with the wrong names: one error line naming the
   channel, a zero command; valid states again: the command goes through again.
"""

from __future__ import annotations

import dataclasses
import io
from contextlib import redirect_stderr
from dataclasses import dataclass, field

import numpy as np
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from sc_drake.sim.closed_loop import build_closed_loop
from sc_drake.sim.lcm_station import ExcavatorStationInterface, LcmExcavatorMachine
from sc_drake.sim.scenario import Scenario, StationConfig
from sc_drake.sim.scripted import dig_and_dump_script, scripted_levers
from sc_drake.systems.lcm_io import encode_signal

SCRIPT = dig_and_dump_script(2)
LEAD_IN = 0.2  # s of neutral levers before the script
STATION_SIGNALS = ("state", "bucket_load", "truck_load", "spilled")


@dataclass
class Check:
    """One check's verdict and figures."""

    name: str
    ok: bool
    text: str
    figures: dict = field(default_factory=dict)


def scripted_run(kind: str, scenario: Scenario | None = None):
    """(closed loop, simulator) of the lever script in manual mode on station ``kind``."""
    sc = scenario or Scenario()
    sc = dataclasses.replace(sc, mode="manual", station=dataclasses.replace(sc.station, kind=kind))
    loop = build_closed_loop(sc, scripted_levers(SCRIPT, sc.control_period, LEAD_IN))
    simulator = Simulator(loop.diagram)
    simulator.AdvanceTo(LEAD_IN + SCRIPT.total_time + 1.0)
    return loop, simulator


def equivalence(direct=None, loopback=None) -> Check:
    """Check 1 (the runs may be given, as :func:`scripted_run` makes them)."""
    direct_loop, sim_d = direct or scripted_run("sim")
    loop, sim_l = loopback or scripted_run("lcm_loopback")
    worst = {}
    for name in STATION_SIGNALS:
        _, x_d = direct_loop.log(sim_d.get_context(), name)
        _, x_l = loop.log(sim_l.get_context(), name)
        worst[name] = float(np.max(np.abs(x_l[1:] - x_d[:-1])))
    cd, cl = direct_loop.cycles(sim_d.get_context()), loop.cycles(sim_l.get_context())
    period = direct_loop.scenario.control_period
    shifts = [b.t_end - a.t_end for a, b in zip(cd, cl, strict=False)]
    dirt = [b.dirt_kg - a.dirt_kg for a, b in zip(cd, cl, strict=False)]
    ok = (
        all(v == 0.0 for v in worst.values())
        and len(cd) == len(cl) > 0
        and all(abs(s - period) < 1e-9 for s in shifts)
        and all(d == 0.0 for d in dirt)
    )
    text = (
        f"{len(cl)} cycles each; signals one period ({period} s) later differ by at most "
        f"{max(worst.values()):.3g}; cycle ends later by {[round(s, 6) for s in shifts]} s; "
        f"dirt differs by {dirt} kg"
    )
    return Check("equivalence", ok, text, {"max_difference": worst, "end_shift_s": shifts})


def loopback_parts(timeout: float = 0.1):
    """(scenario, lcm, machine, interface, simulator): the lever script driving the interface
    directly (no controller), the simulated machine at the other end of a ``memq://`` LCM."""
    lcm = DrakeLcm("memq://")
    sc = Scenario(mode="manual", station=StationConfig(kind="lcm", timeout=timeout))
    builder = DiagramBuilder()
    machine = builder.AddSystem(LcmExcavatorMachine(sc, lcm))
    interface = builder.AddSystem(ExcavatorStationInterface(sc, lcm))
    levers = builder.AddSystem(scripted_levers(SCRIPT, sc.control_period, LEAD_IN))
    builder.Connect(levers.get_output_port(), interface.GetInputPort("valve_command"))
    return sc, lcm, machine, interface, Simulator(builder.Build())


def sent_command(interface, context) -> np.ndarray:
    """The valve command the interface sends now (after its hold gate), (4,)."""
    gate = interface.gate
    return gate.GetOutputPort("valve_command").Eval(gate.GetMyContextFromRoot(context))


def applied_command(machine, context) -> np.ndarray:
    """The valve command the machine applies now (after its own hold gate), (4,)."""
    return machine.GetOutputPort("valve_command").Eval(machine.GetMyContextFromRoot(context))


def time_to_zero(simulator, read, period: float, limit: float = 1.0) -> float | None:
    """Simulated time, s, until ``read(context)`` is all zero (None: not within ``limit``)."""
    context = simulator.get_context()
    start = t = context.get_time()
    while t < start + limit:
        t += period
        simulator.AdvanceTo(t)
        if not np.any(read(context)):
            return t - start
    return None


def stall(which: str) -> Check:
    """Check 2 (``which`` = ``state``) or 3 (``command``)."""
    sc, _, machine, interface, simulator = loopback_parts()
    period, bound = sc.control_period, sc.station.timeout + 2 * sc.control_period
    simulator.AdvanceTo(1.0)  # the levers are moving the boom down
    if which == "state":
        machine.publishers["state"].enabled = False
        latency = time_to_zero(simulator, lambda c: sent_command(interface, c), period)
    else:
        interface.command_publisher.enabled = False
        latency = time_to_zero(simulator, lambda c: applied_command(machine, c), period)
    ok = latency is not None and latency <= bound + 1e-9
    text = f"zero command {latency} s after the {which} channel stalled (bound {bound:.3f} s)"
    return Check(f"{which} stall", ok, text, {"hold_latency_s": latency, "bound_s": bound})


def malformed_and_restart() -> Check:
    """Check 4."""
    sc, lcm, machine, interface, simulator = loopback_parts()
    context, period = simulator.get_context(), sc.control_period
    simulator.AdvanceTo(1.0)
    machine.publishers["state"].enabled = False
    errors = io.StringIO()
    with redirect_stderr(errors):
        for k in range(5):
            names = [f"q{i}" for i in range(8)]  # the wrong names
            lcm.Publish(sc.station.state_channel, encode_signal(names, np.zeros(8), 1.0))
            simulator.AdvanceTo(1.0 + (k + 1) * period)
    lines = errors.getvalue().strip().splitlines()
    held = not np.any(sent_command(interface, context))
    machine.publishers["state"].enabled = True
    simulator.AdvanceTo(context.get_time() + 3 * period)
    restarted = bool(np.abs(sent_command(interface, context)).max() > 0.1)
    ok = len(lines) == 1 and sc.station.state_channel in lines[0] and held and restarted
    text = (
        f"{len(lines)} error line(s) ({lines[0] if lines else 'none'}); zero command: {held}; "
        f"commands again 3 periods after valid states: {restarted}"
    )
    return Check("malformed state, restart", ok, text, {"error_lines": lines})


def run_self_test() -> list[Check]:
    """The four checks, in order."""
    return [equivalence(), stall("state"), stall("command"), malformed_and_restart()]
