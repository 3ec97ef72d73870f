"""How a trial ends: the simulator's monitor alone stops it, and the run reads why from the
status ``Simulator.AdvanceTo`` returns (:class:`sc_drake.sim.runs.TrialRun`)."""

from __future__ import annotations

from pydrake.systems.analysis import SimulatorStatus

from sc_drake.operators.params import SKILLED, novice
from sc_drake.sim.runs import CHECK_PERIOD, CYCLES_DONE, TrialHook, TrialRun, TrialSpec
from sc_drake.sim.scenario import Scenario

REASON = SimulatorStatus.ReturnReason


class _Times(TrialHook):
    """The simulated times of the stopping points, s, and the cycles seen there."""

    def __init__(self) -> None:
        self.checks: list[tuple[float, int]] = []

    def on_check(self, run: TrialRun, cycles_done: int) -> None:
        self.checks.append((run.context.get_time(), cycles_done))


def _run(spec: TrialSpec) -> tuple[TrialRun, _Times]:
    trial = TrialRun(Scenario(mode="manual"), spec, None, None)
    times = _Times()
    trial.run([times])
    return trial, times


def test_a_trial_whose_operator_finishes_ends_through_the_monitor():
    """The monitor terminates the run naming the operator; the run then adds CHECK_PERIOD."""
    trial, times = _run(TrialSpec(SKILLED, 11, 1))
    status = trial.status
    assert trial.finished and status.reason() == REASON.kReachedTerminationCondition
    assert status.system() is trial.operator
    assert status.message() == CYCLES_DONE and CYCLES_DONE in status.FormatMessage()
    end = status.return_time()
    assert end < trial.spec.limit and times.checks[-1] == (end, 1)
    assert all(done == 0 for _, done in times.checks[:-1]), "it stops at the first check"
    assert trial.context.get_time() == end + CHECK_PERIOD
    assert trial.cycles_done() == 1


def test_a_trial_at_its_time_limit_reaches_the_boundary_with_checks_on_the_grid():
    """No termination at the limit; the checks come every CHECK_PERIOD s exactly, and at the
    limit itself."""
    trial, times = _run(TrialSpec(novice(1), 0, 3, time_limit=1.7))
    assert not trial.finished and trial.status.reason() == REASON.kReachedBoundaryTime
    assert trial.context.get_time() == 1.7
    assert [t for t, _ in times.checks] == [0.5, 1.0, 1.5, 1.7]


def test_a_trial_not_run_has_no_status():
    trial = TrialRun(Scenario(mode="manual"), TrialSpec(novice(1), 0, 1), None, None)
    assert trial.status is None and not trial.finished
