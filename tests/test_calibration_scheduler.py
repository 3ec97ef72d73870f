"""The calibration's TrialScheduler, driven by an in-process fake executor over a real
in-memory Optuna study: no Dask, no closed-loop trials (the arm job is a cheap formula)."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import optuna
import pytest

from sc_drake.machine.conventions import LB_PER_KG
from sc_drake.study.calibration.config import CalibrationConfig
from sc_drake.study.calibration.scheduler import STARTUP_TRIALS, TrialScheduler, task_priority
from sc_drake.study.calibration.space import PARAMETERS, loss, per_operator

REPO = Path(__file__).resolve().parent.parent
optuna.logging.set_verbosity(optuna.logging.WARNING)


def fake_arm(index, arm, pop_json, model_json, config):
    """One arm's (cycle_times_s, dirt_kg, sim_time_s): times from the trial's reaction-time
    centre and the novice, sand from the novice; ``config.cycles_of(arm)`` cycles."""
    centre = sum(pop_json["reaction_time"]) / 2
    n = config.cycles_of(arm)
    base = 45.0 if arm == "manual" else 31.0
    times = [base + 40.0 * (centre - 0.45) + index for _ in range(n)]
    dirt = [(1.2 + 0.1 * index) / LB_PER_KG for _ in range(n)]
    return times, dirt, 10.0 * n + index


class FakeFuture:
    """A future the fake client completes when ``as_completed`` reaches it."""

    def __init__(self, key, fn, args, priority):
        self.key, self.fn, self.args, self.priority = key, fn, args, priority
        self.value, self.finished, self.was_cancelled = None, False, False

    def result(self):
        assert self.finished and not self.was_cancelled, f"{self.key} read before it finished"
        self.client.reads.append(self.key)
        return self.value

    def done(self):
        return self.finished

    def cancel(self):
        self.client.cancel_calls.append(self.key)
        if self.client.cancel_works:
            self.was_cancelled = True

    def cancelled(self):
        return self.was_cancelled


class FakeClient:
    """Runs each task when ``as_completed`` yields it, highest priority first (reversed with
    ``reverse``). With ``cancel_works=False`` a cancel comes too late (the task runs anyway)."""

    def __init__(self, reverse=False, cancel_works=True):
        self.reverse, self.cancel_works = reverse, cancel_works
        self.submits, self.cancel_calls, self.batches, self.runs, self.reads = [], [], [], [], []

    def submit(self, fn, *args, pure, priority):
        assert pure is False
        future = FakeFuture(f"task-{len(self.submits)}", fn, args, priority)
        future.client = self
        index, arm, _, model, _ = args
        self.submits.append((index, arm, model, priority))
        return future

    def as_completed(self, futures):
        self.batches.append(len(futures))
        for future in sorted(futures, key=lambda f: f.priority, reverse=not self.reverse):
            if not future.was_cancelled:
                future.value = future.fn(*future.args)
                future.finished = True
                self.runs.append(future.key)
            yield future


class RecordingStudy:
    """An Optuna study that logs its asks and tells (everything else goes to the study)."""

    def __init__(self, study, events):
        self.study, self.events = study, events

    @property
    def trials(self):
        return self.study.trials

    @property
    def best_value(self):
        return self.study.best_value

    def ask(self):
        trial = self.study.ask()
        self.events.append(("ask", trial.number))
        return trial

    def tell(self, trial, value=None, state=None):
        number = trial if isinstance(trial, int) else trial.number
        self.events.append(("tell", number, value, None if state is None else state.name))
        return self.study.tell(trial, value, state=state)


class PruneTrialOne(optuna.pruners.BasePruner):
    """Stops trial 1 at its first report, no other."""

    def prune(self, study, trial):
        return trial.number == 1


def make_study(pruner=None, seed=3):
    """An in-memory study as the calibration makes it for ``tpe`` (no pruner by default)."""
    sampler = optuna.samplers.TPESampler(seed=seed, n_startup_trials=STARTUP_TRIALS)
    pruner = optuna.pruners.NopPruner() if pruner is None else pruner
    return optuna.create_study(direction="minimize", sampler=sampler, pruner=pruner)


def expected(trial_values, novices, config):
    """(loss, fitted, sim s) of a trial that drew ``trial_values``, on ``novices``."""
    from sc_drake.study.calibration.space import population_from
    from sc_drake.study.population import population_to_json

    pop = population_to_json(population_from(trial_values))
    per_op = [
        per_operator({arm: fake_arm(i, arm, pop, "", config) for arm in ("bsc", "manual")})
        for i in novices
    ]
    value, fitted = loss(per_op)
    return value, fitted, float(sum(op["sim_time"] for op in per_op))


def tells(events):
    return [e for e in events if e[0] == "tell"]


def test_task_priority_orders_trials_then_tasks():
    assert [task_priority(0, 1), task_priority(0, 2), task_priority(1, 1)] == [-1, -2, -10_001]
    assert task_priority(9, 40) == -90_040


def test_startup_trials_are_asked_together_then_one_at_a_time():
    """12 trials: the 10 random-start trials are asked before any is told, their tasks go to
    the executor together; trials 11 and 12 are each asked after the previous one is told."""
    config = CalibrationConfig(trials=12, novices=2, novice_batch=2)
    events, client = [], FakeClient()
    scheduler = TrialScheduler(
        RecordingStudy(make_study(), events), client, config, ["m0", "m1"], fake_arm
    )
    scheduler.run()
    order = [(e[0], e[1]) for e in events]
    assert order == (
        [("ask", n) for n in range(10)]
        + [("tell", n) for n in range(10)]
        + [("ask", 10), ("tell", 10), ("ask", 11), ("tell", 11)]
    )
    assert client.batches == [40, 4, 4]
    # trial 0 first, batch by batch, the BSC arm first, each novice with its own model
    assert client.submits[:4] == [
        (0, "bsc", "m0", -1),
        (1, "bsc", "m1", -2),
        (0, "manual", "m0", -3),
        (1, "manual", "m1", -4),
    ]
    assert client.submits[36] == (0, "bsc", "m0", -90_001)
    assert client.submits[40] == (0, "bsc", "m0", -1)  # trial 10 asked alone: order 0
    assert scheduler.finished() == 12


@pytest.mark.parametrize("reverse", [False, True])
def test_each_trial_is_told_once_with_the_loss_of_all_its_novices(reverse):
    """3 novices in batches of 2 and 1: one report (step 2, the first two novices' loss),
    then one tell with the loss over the three; the same when the tasks finish in reverse."""
    config = CalibrationConfig(trials=3, novices=3, novice_batch=2)
    events, client = [], FakeClient(reverse=reverse)
    study = make_study()
    TrialScheduler(RecordingStudy(study, events), client, config, ["a", "b", "c"], fake_arm).run()
    told = tells(events)
    assert sorted(e[1] for e in told) == [0, 1, 2]
    assert [e[1] for e in told] == ([2, 1, 0] if reverse else [0, 1, 2])
    for t in study.trials:
        value, fitted, sim = expected(t.params, range(3), config)
        partial, _, _ = expected(t.params, range(2), config)
        assert t.state == optuna.trial.TrialState.COMPLETE
        assert t.value == value
        assert [e[2] for e in told if e[1] == t.number] == [value]
        assert t.intermediate_values == {2: partial}
        assert partial != value
        assert t.user_attrs == {"fitted": fitted, "sim_time_s": sim, "novices_run": 3}
    assert sim == pytest.approx(3 * (10 * 9 + 10 * 3) + 2 * (0 + 1 + 2))
    assert len(client.runs) == 3 * 3 * 2 and not client.cancel_calls


def test_a_pruned_trial_stops_its_tasks_and_is_told_pruned_once(capsys):
    """Batches of one novice: trial 1 is pruned at its first report (step 1): its other four
    tasks are cancelled and never run, it is told once, as pruned, with novice 0's simulated
    time; it counts as finished, so no fourth trial is asked."""
    config = CalibrationConfig(trials=3, novices=3, novice_batch=1)
    events, client = [], FakeClient()
    study = make_study(PruneTrialOne())
    scheduler = TrialScheduler(
        RecordingStudy(study, events), client, config, ["a", "b", "c"], fake_arm, progress=True
    )
    scheduler.run()
    states = [t.state.name for t in study.trials]
    assert states == ["COMPLETE", "PRUNED", "COMPLETE"]
    assert [(e[1], e[3]) for e in tells(events)] == [(0, None), (1, "PRUNED"), (2, None)]
    pruned = study.trials[1]
    partial, _, sim = expected(pruned.params, range(1), config)
    assert pruned.intermediate_values == {1: partial}
    assert pruned.user_attrs == {"novices_run": 1, "sim_time_s": sim}
    trial_one_keys = [f"task-{k}" for k in range(6, 12)]  # (novice, arm) in queue order
    assert client.cancel_calls == trial_one_keys[2:]
    assert [k for k in client.runs if k in trial_one_keys] == trial_one_keys[:2]
    for t in (study.trials[0], study.trials[2]):
        assert set(t.intermediate_values) == {1, 2}  # every batch but the last reported
    out = capsys.readouterr().out.splitlines()
    assert out[1] == f"trial 2: pruned after 1 novices (partial loss {partial:.3f})"
    assert out[0].startswith(f"trial 1/3: loss {study.trials[0].value:.3f} (best ")
    assert len(out) == 3


def test_a_task_that_finishes_after_its_trial_was_pruned_is_ignored():
    """A cancel that comes too late (the task runs anyway) changes nothing: the pruned trial
    is not told again and its late results are not read."""
    config = CalibrationConfig(trials=3, novices=3, novice_batch=1)
    events, client = [], FakeClient(cancel_works=False)
    study = make_study(PruneTrialOne())
    TrialScheduler(RecordingStudy(study, events), client, config, ["a", "b", "c"], fake_arm).run()
    assert [(e[1], e[3]) for e in tells(events)] == [(0, None), (1, "PRUNED"), (2, None)]
    assert len(client.cancel_calls) == 4 and len(client.runs) == 18
    late = [f"task-{k}" for k in range(8, 12)]  # trial 1's novices 1 and 2
    assert not set(late) & set(client.reads)
    assert "task-6" in client.reads  # novice 0's results were read for the report
    assert study.trials[1].user_attrs["novices_run"] == 1


def test_trials_left_running_are_failed_first_and_drawn_again():
    """A trial an interrupted run never told is told failed before anything is asked; it does
    not count, so two new trials are asked for trials=2."""
    config = CalibrationConfig(trials=2, novices=1, novice_batch=1)
    events, study = [], make_study()
    study.ask()  # left running
    scheduler = TrialScheduler(RecordingStudy(study, events), FakeClient(), config, ["a"], fake_arm)
    scheduler.run()
    assert [(e[0], e[1]) for e in events] == [
        ("tell", 0),
        ("ask", 1),
        ("ask", 2),
        ("tell", 1),
        ("tell", 2),
    ]
    assert events[0] == ("tell", 0, None, "FAIL")
    assert [t.state.name for t in study.trials] == ["FAIL", "COMPLETE", "COMPLETE"]
    assert scheduler.finished() == 2 and scheduler.fail_stale() == []


def test_nothing_is_asked_after_the_deadline_or_when_enough_trials_are_done():
    config = CalibrationConfig(trials=2, novices=1, novice_batch=1)
    events, client = [], FakeClient()
    study = RecordingStudy(make_study(), events)
    TrialScheduler(study, client, config, ["a"], fake_arm).run(deadline=time.perf_counter())
    assert events == [] and client.submits == []
    TrialScheduler(study, client, config, ["a"], fake_arm).run()
    assert len(tells(events)) == 2
    TrialScheduler(study, client, config, ["a"], fake_arm).run()  # resumed: already done
    assert len(tells(events)) == 2 and len(client.submits) == 4


def test_each_trial_draws_every_free_parameter_within_its_bounds():
    config = CalibrationConfig(trials=1, novices=1, novice_batch=1)
    study = make_study()
    TrialScheduler(study, FakeClient(), config, ["a"], fake_arm).run()
    params = study.trials[0].params
    assert list(params) == [p.name for p in PARAMETERS]
    assert all(p.low <= params[p.name] <= p.high for p in PARAMETERS)


def test_the_scheduler_and_the_space_load_no_dask_optuna_or_drake():
    code = (
        "import sys\n"
        "import sc_drake.study.calibration.scheduler, sc_drake.study.calibration.space\n"
        "roots = ('dask', 'distributed', 'optuna', 'pydrake')\n"
        "print(sorted({m.split('.')[0] for m in sys.modules if m.split('.')[0] in roots}))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, env=env, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"
