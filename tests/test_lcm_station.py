"""The station over LCM, both ends in one process over ``memq://`` (no network traffic).

The checks of :mod:`sc_drake.sim.lcm_selftest` (what ``sc-drake machine --self-test`` runs),
and what they do not cover:

- the chain controller → interface → LCM → simulated machine → LCM → interface adds exactly
  one control period (open-loop lever script, manual mode: every station signal equals the
  direct diagram's one period later, bit for bit; cycles end one period later with the
  same dirt);
- a stalled state channel holds the machine (zero command) within the timeout; a stalled
  command channel holds the valves at the machine;
- a malformed message gives one error line naming the channel and a zero command, and the
  command goes through again once valid states arrive (the machine moves again).
"""

from __future__ import annotations

import numpy as np
import pytest

from sc_drake.cli import main
from sc_drake.operators.params import novice
from sc_drake.sim.lcm_selftest import (
    equivalence,
    loopback_parts,
    malformed_and_restart,
    scripted_run,
    sent_command,
    stall,
    time_to_zero,
)
from sc_drake.sim.runs import TrialHook, TrialSpec, run_trial
from sc_drake.sim.scenario import Scenario, StationConfig
from sc_drake.systems.lcm_io import HOLD_MALFORMED, HOLD_STALE, decode_signal, encode_signal
from sc_drake.viz.meshcat import start_meshcat


@pytest.fixture(scope="module")
def runs():
    return scripted_run("sim"), scripted_run("lcm_loopback")


def test_loopback_is_the_direct_diagram_one_period_later(runs):
    (direct, sim_d), loopback = runs
    check = equivalence(runs[0], loopback)
    assert check.ok, check.text
    assert set(check.figures["max_difference"].values()) == {0.0}
    ctx = sim_d.get_context()
    assert np.ptp(direct.log(ctx, "state")[1][:, 1]) > 0.5, "the boom moved"
    assert direct.log(ctx, "bucket_load")[1].max() > 1e-4, "the bucket filled"
    assert len(direct.cycles(ctx)) == 2


def test_the_link_is_live_after_the_first_state(runs):
    loop, sim = runs[1]
    _, status = loop.log(sim.get_context(), "station_link")
    assert status[0, 0] == 0.0 and np.all(status[1:, 0] == 1.0)
    assert status[1:, 2].max() <= loop.scenario.control_period + 1e-9


@pytest.mark.parametrize("which", ["state", "command"])
def test_a_stalled_channel_holds_the_machine_within_the_timeout(which):
    check = stall(which)
    assert check.ok, check.text
    assert check.figures["hold_latency_s"] >= check.figures["bound_s"] - 0.04 - 1e-9


def test_a_stalled_state_holds_then_restarts_and_the_machine_moves():
    sc, _, machine, interface, simulator = loopback_parts()
    context = simulator.get_context()
    simulator.AdvanceTo(1.0)
    machine.publishers["state"].enabled = False
    assert time_to_zero(simulator, lambda c: sent_command(interface, c), sc.control_period)
    status = interface.GetOutputPort("link_status").Eval(interface.GetMyContextFromRoot(context))
    assert status[0] == 0.0 and status[1] == HOLD_STALE
    q_held = interface.GetOutputPort("state").Eval(interface.GetMyContextFromRoot(context))
    machine.publishers["state"].enabled = True
    simulator.AdvanceTo(context.get_time() + 1.0)
    q_now = interface.GetOutputPort("state").Eval(interface.GetMyContextFromRoot(context))
    assert np.abs(q_now[:4] - q_held[:4]).max() > 1e-3, "the machine moves again"


def test_a_malformed_state_gives_one_error_line_and_a_zero_command(capfd):
    check = malformed_and_restart()
    assert check.ok, check.text
    assert "expected the names" in check.figures["error_lines"][0]
    sc, lcm, machine, interface, simulator = loopback_parts()
    context = simulator.get_context()
    simulator.AdvanceTo(1.0)
    machine.publishers["state"].enabled = False
    capfd.readouterr()
    for _ in range(3):
        lcm.Publish(sc.station.state_channel, b"\x00not lcm")
        simulator.AdvanceTo(context.get_time() + sc.control_period)
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not an lcmt_drake_signal" in err[0], err
    status = interface.GetOutputPort("link_status").Eval(interface.GetMyContextFromRoot(context))
    assert status[1] == HOLD_MALFORMED and not np.any(sent_command(interface, context))


@pytest.mark.parametrize(
    ("data", "match"),
    [
        (b"junk", "not an lcmt_drake_signal"),
        (encode_signal(["a", "b"], [1.0, 2.0], 0.0), "expected 3 values"),
        (encode_signal(["a", "b", "x"], [1.0, 2.0, 3.0], 0.0), "expected the names"),
        (encode_signal(["a", "b", "c"], [1.0, np.nan, 3.0], 0.0), "not finite"),
    ],
)
def test_decode_signal_refuses(data, match):
    with pytest.raises(ValueError, match=match):
        decode_signal(data, ("a", "b", "c"), 3)


def test_decode_signal_round_trip():
    data = encode_signal(("a", "b"), [0.25, -1.5], 1.234567)
    np.testing.assert_array_equal(decode_signal(data, ("a", "b"), 2), [0.25, -1.5])


def test_machine_command_runs_writes_its_log_and_scenario(tmp_path, capsys):
    out = tmp_path / "machine"
    args = ["machine", "--lcm-url", "memq://", "--duration", "0.3", "--realtime", "100"]
    assert main([*args, "--out", str(out)]) == 0
    assert (out / "scenario.yaml").is_file()
    rows = (out / "machine_log.csv").read_text().splitlines()
    assert rows[0].startswith("time,q_swing") and len(rows) >= 15
    assert "kind: lcm" in (out / "scenario.yaml").read_text()


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["machine", "--lcm-url", "tcp://x"], "--lcm-url: expected an LCM URL"),
        (["machine", "--duration", "-1"], "--duration: expected a finite number > 0"),
        (["simulate", "--station", "lcm", "--lcm-url", "udpm://nohost"], "--lcm-url"),
        (["simulate", "--station", "wire"], "--station: expected one of sim, lcm, lcm_loopback"),
    ],
)
def test_bad_station_arguments_are_one_line_errors(args, match, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(args)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and match in err[0], err


@pytest.mark.slow
def test_self_test_command_passes(capsys):
    assert main(["machine", "--self-test"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 4 and all(line.startswith("PASS") for line in lines)


@pytest.mark.slow
def test_simulate_over_the_loopback_writes_the_link_in_its_log(tmp_path):
    """`simulate --station lcm_loopback`: the run's log carries the station link's status."""
    import csv

    out = tmp_path / "sim"
    args = ["simulate", "--mode", "manual", "--station", "lcm_loopback", "--cycles", "1"]
    assert main([*args, "--out", str(out)]) == 0
    rows = list(csv.DictReader(open(out / "manual_log.csv")))
    live = np.array([float(r["link_live"]) for r in rows])
    assert live[0] == 0.0 and live[1:].min() == 1.0  # held only until the first state
    assert "kind: lcm_loopback" in (out / "scenario.yaml").read_text()


def test_a_teleop_session_drives_the_loopback_machine(tmp_path):
    """The person's session against the interface: it runs, and logs the station link."""
    import csv

    from sc_drake.sim.teleop_session import TeleopConfig, TeleopSession

    scenario = Scenario(mode="manual", station=StationConfig(kind="lcm_loopback"))
    session = TeleopSession(
        start_meshcat(),
        TeleopConfig(duration=0.5, realtime=100.0),
        scenario,
        log_path=tmp_path / "t.csv",
    )
    summary = session.run()
    assert summary.ended_by == "duration" and summary.rows >= 20
    rows = list(csv.DictReader(open(tmp_path / "t.csv")))
    assert float(rows[-1]["station_live"]) == 1.0 and float(rows[-1]["station_messages"]) >= 20


class _LoopSeen(TrialHook):
    """Keeps the trial's closed loop (to look at its soil, monitor and visualizer)."""

    def on_start(self, run) -> None:
        self.loop = run.loop


def _recorded_trial(kind: str, record: bool):
    """A 1 s manual trial on station ``kind`` with a Meshcat on localhost: (result, loop,
    length of the saved Meshcat page)."""
    meshcat = start_meshcat()
    seen = _LoopSeen()
    scenario = Scenario(mode="manual", station=StationConfig(kind=kind, lcm_url="memq://"))
    spec = TrialSpec(novice(1), 0, 1, time_limit=1.0)
    result = run_trial(scenario, spec, meshcat=meshcat, record=record, hooks=[seen])
    return result, seen.loop, len(meshcat.StaticHtml())


@pytest.mark.parametrize("kind", ["sim", "lcm_loopback", "lcm"])
def test_a_recorded_trial_runs_on_every_station_kind(kind):
    """record=True works on every station kind: the machine's drawing is recorded where the
    loop has one (the station's, or the loopback machine's), and over a machine in another
    process (``lcm``, here nobody answers on ``memq://``) there is none and the trial runs."""
    result, loop, page = _recorded_trial(kind, record=True)
    assert result.sim_time == 1.0 and loop.monitor is not None
    assert (loop.soil is not None) == (kind == "sim")
    if kind == "lcm":
        assert loop.visualizer is None
        assert not result.logs["station_link"][1][:, 0].any(), "no machine: never live"
        return
    _, _, plain = _recorded_trial(kind, record=False)
    assert loop.visualizer is not None
    assert page > plain + 20_000, "the recorded animation is in the saved page"
