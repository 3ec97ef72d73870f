"""Ask, run, report, prune and tell the calibration's trials: :class:`TrialScheduler`.

The scheduler works over an Optuna study and an executor: any object with ``submit(fn, *args,
pure=..., priority=...)`` returning a future (``key``, ``result()``, ``done()``, ``cancel()``,
``cancelled()``) and ``as_completed(futures)`` yielding each future once it has finished or
been cancelled (:class:`Executor`). The calibration passes a Dask client behind
:class:`~sc_drake.study.calibration.run.DaskExecutor`; a test passes an in-process fake. This
module imports no Dask, and Optuna only once it runs (for the trial states).

While the sampler is still drawing at random (the first :data:`STARTUP_TRIALS`), the values it
draws do not depend on earlier results, so those trials are asked together and their tasks
share the workers; each is told as soon as its novices are done, so an interruption keeps
every finished trial. After that, trials run one after the other. Within a trial, the novices
run batch by batch (``CalibrationConfig.novice_batch``), the longer BSC tasks first
(:data:`~sc_drake.study.calibration.space.CALIBRATION_ARMS`); after each batch but the last
the partial loss is reported, and the study's pruner may stop the trial there (its remaining
tasks are cancelled). None of this changes a result: every task's inputs are the same as in a
one-by-one run.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

from sc_drake.study.calibration.space import (
    CALIBRATION_ARMS,
    PARAMETERS,
    loss,
    per_operator,
    population_from,
)
from sc_drake.study.population import population_to_json

if TYPE_CHECKING:
    from sc_drake.study.calibration.config import CalibrationConfig

#: Trials the TPE sampler draws at random before it models the results (Optuna's default,
#: given explicitly because the scheduler asks these trials together).
STARTUP_TRIALS = 10
#: Priority step between trials asked together: every task of the ``order``-th trial of a
#: batch of asks comes before every task of the next (fewer than this many tasks per trial).
TRIAL_PRIORITY_STEP = 10_000

#: ``job(novice, arm, population_json, model_json, config)`` ->
#: ``(cycle_times_s, dirt_kg, sim_time_s)`` of one arm of one novice.
ArmJob = Callable[[int, str, dict, str, "CalibrationConfig"], tuple[list, list, float]]


class Future(Protocol):
    """What the scheduler uses of a future (a ``dask.distributed.Future`` has it)."""

    key: Any

    def result(self) -> Any: ...

    def done(self) -> bool: ...

    def cancel(self) -> Any: ...

    def cancelled(self) -> bool: ...


class Executor(Protocol):
    """What the scheduler uses of an executor: ``submit`` and ``as_completed``."""

    def submit(self, fn: Callable, *args: Any, pure: bool, priority: int) -> Future: ...

    def as_completed(self, futures: Sequence[Future]) -> Iterable[Future]: ...


def task_priority(order: int, rank: int) -> int:
    """The priority of the ``rank``-th task (from 1) of the ``order``-th trial (from 0) asked
    together: higher runs first, so trial by trial and, within a trial, in queue order."""
    return -(order * TRIAL_PRIORITY_STEP + rank)


def _trial_state():
    """``optuna.trial.TrialState``, imported when first needed (Optuna is slow to import)."""
    from optuna.trial import TrialState

    return TrialState


@dataclass
class PendingTrial:
    """A trial whose novices are running.

    Attributes:
        trial: the asked ``optuna.trial.Trial``.
        values: parameter name -> the value the trial drew.
        futures: (novice, arm) -> the future of that task.
        left: novice -> tasks of the novice not finished.
        reported: batches of novices done (reported, or the last one).
        stopped: told (complete or pruned): later futures of the trial are ignored.
    """

    trial: Any
    values: dict[str, float]
    futures: dict[tuple[int, str], Future]
    left: dict[int, int]
    reported: int = 0
    stopped: bool = False


class TrialScheduler:
    """The calibration's ask / report / prune / tell loop over ``study`` and ``client``.

    Args:
        study: the Optuna study (its sampler draws, its pruner stops trials).
        client: the executor the arm tasks run on (:class:`Executor`).
        config: the calibration (``trials``, ``novices``, ``batches()``; passed to ``job``).
        models: per calibration novice, its demonstration's subgoal model (JSON).
        job: the task of one arm of one novice (:data:`ArmJob`).
        progress: print a line per trial told.
    """

    def __init__(
        self,
        study: Any,
        client: Executor,
        config: CalibrationConfig,
        models: Sequence[str],
        job: ArmJob,
        progress: bool = False,
    ) -> None:
        self.study = study
        self.client = client
        self.config = config
        self.models = models
        self.job = job
        self.progress = progress

    def run(self, deadline: float | None = None) -> None:
        """Ask, run and tell the trials still missing from the study (until ``deadline``, a
        ``time.perf_counter()`` value, when given: no trial is asked after it).

        Trials left running by an interrupted run are first told failed (and drawn again).
        """
        self.fail_stale()
        while True:
            done = self.finished()
            missing = self.config.trials - done
            if missing <= 0 or (deadline is not None and time.perf_counter() >= deadline):
                return
            self.run_together(min(missing, max(STARTUP_TRIALS - done, 1)))

    def fail_stale(self) -> list[int]:
        """Tell every trial still running (never told by an interrupted run) failed.

        Returns:
            Their numbers.
        """
        state = _trial_state()
        stale = [t for t in self.study.trials if t.state == state.RUNNING]
        for t in stale:
            self.study.tell(t.number, state=state.FAIL)
        return [t.number for t in stale]

    def finished(self) -> int:
        """Trials that count as finished: complete or pruned (a pruned trial used its share)."""
        state = _trial_state()
        done = (state.COMPLETE, state.PRUNED)
        return len([t for t in self.study.trials if t.state in done])

    def run_together(self, count: int) -> None:
        """Ask ``count`` trials, queue all their tasks and tell each as its tasks finish."""
        pending = {}
        for order in range(count):
            p = self.ask(order)
            pending[p.trial.number] = p
        owner = {f.key: (n, i) for n, p in pending.items() for (i, _), f in p.futures.items()}
        futures = [f for p in pending.values() for f in p.futures.values()]
        for future in self.client.as_completed(futures):
            number, novice = owner[future.key]
            p = pending[number]
            if p.stopped or future.cancelled():
                continue
            p.left[novice] -= 1
            if not p.left[novice]:
                p.stopped = self.advance(p)

    def ask(self, order: int) -> PendingTrial:
        """Ask a trial and queue its tasks: batch by batch, the BSC arm first within a batch,
        at :func:`task_priority` ``(order, rank)``."""
        trial = self.study.ask()
        values = {p.name: trial.suggest_float(p.name, p.low, p.high) for p in PARAMETERS}
        pop = population_to_json(population_from(values))
        futures = {}
        rank = 0
        for batch in self.config.batches():
            for arm in CALIBRATION_ARMS:
                for i in batch:
                    rank += 1
                    futures[(i, arm)] = self.client.submit(
                        self.job, i, arm, pop, self.models[i], self.config, pure=False,
                        priority=task_priority(order, rank),
                    )  # fmt: skip
        left = {i: len(CALIBRATION_ARMS) for i in range(self.config.novices)}
        return PendingTrial(trial, values, futures, left)

    def advance(self, pending: PendingTrial) -> bool:
        """Report every batch now complete (but the last); prune or tell the trial when it
        ends. True when it ended."""
        batches, trial = self.config.batches(), pending.trial
        while pending.reported < len(batches) and not any(
            pending.left[i] for i in batches[pending.reported]
        ):
            pending.reported += 1
            if pending.reported == len(batches):
                break
            novices = range(batches[pending.reported - 1].stop)
            per_op = self._per_ops(pending, novices)
            partial, _ = loss(per_op)
            trial.report(partial, step=len(novices))
            if trial.should_prune():
                self._prune(pending, per_op, partial)
                return True
        if pending.reported < len(batches):
            return False
        self._complete(pending)
        return True

    def _per_ops(self, pending: PendingTrial, novices: Iterable[int]) -> list[dict]:
        return [
            per_operator({arm: pending.futures[(i, arm)].result() for arm in CALIBRATION_ARMS})
            for i in novices
        ]

    def _prune(self, pending: PendingTrial, per_op: list[dict], partial: float) -> None:
        """Cancel the trial's unfinished tasks and tell it pruned after ``len(per_op)``
        novices (their simulated s recorded)."""
        trial = pending.trial
        for future in pending.futures.values():
            if not future.done():
                future.cancel()
        trial.set_user_attr("novices_run", len(per_op))
        trial.set_user_attr("sim_time_s", float(sum(o["sim_time"] for o in per_op)))
        self.study.tell(trial, state=_trial_state().PRUNED)
        if self.progress:
            print(f"trial {trial.number + 1}: pruned after {len(per_op)} novices "
                  f"(partial loss {partial:.3f})", flush=True)  # fmt: skip

    def _complete(self, pending: PendingTrial) -> None:
        """Tell the trial its loss over every novice (fitted values and simulated s kept)."""
        trial = pending.trial
        per_op = self._per_ops(pending, range(self.config.novices))
        value, fitted = loss(per_op)
        sim_time = float(sum(op["sim_time"] for op in per_op))
        trial.set_user_attr("fitted", fitted)
        trial.set_user_attr("sim_time_s", sim_time)
        trial.set_user_attr("novices_run", self.config.novices)
        self.study.tell(trial, value)
        if self.progress:
            print(
                f"trial {trial.number + 1}/{self.config.trials}: loss {value:.3f} "
                f"(best {self.study.best_value:.3f}), {sim_time:.0f} s simulated; "
                + ", ".join(f"{k} {v:.3g}" for k, v in pending.values.items()),
                flush=True,
            )
