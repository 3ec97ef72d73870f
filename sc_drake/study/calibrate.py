"""Calibrate the novice population to the paper's manual and BSC arms (Optuna on Dask).

Calibrate-then-predict: the population's free parameters are fitted to the arms that do not
involve subgoal adjustment — the manual stage (MSt) and BSC (BSC-St) — and the BSC/SA arm is
then run as an out-of-sample prediction (``sc-drake study``). The BSC/SA arm never enters the
loss: :func:`loss_inputs` lists every quantity the loss reads, and a test checks it.

This module re-exports the public names of the calibration's parts, in
:mod:`sc_drake.study.calibration`:

- :mod:`~sc_drake.study.calibration.space`: the free parameters and their bounds, the
  targets and the loss;
- :mod:`~sc_drake.study.calibration.config`: :class:`CalibrationConfig`, the seeds, and the
  calibration document (:class:`CalibrationDocument`, a scenario and the configuration);
- :mod:`~sc_drake.study.calibration.scheduler`: :class:`TrialScheduler` (ask, report, prune
  and tell over an Optuna study and an executor);
- :mod:`~sc_drake.study.calibration.report`: ``calibration.json``, ``population.json`` and
  the figures;
- :mod:`~sc_drake.study.calibration.run`: :func:`calibrate`, the Dask jobs, the Optuna
  sampler, pruner and storage.
"""

from __future__ import annotations

from sc_drake.study.calibration.config import (
    OPTIMIZERS,
    CalibrationConfig,
    CalibrationDocument,
    calibration_seeds,
    dump_calibration,
    load_calibration,
    save_calibration,
)
from sc_drake.study.calibration.report import CalibrationResult, trial_records, write_outputs
from sc_drake.study.calibration.run import DaskExecutor, calibrate, make_pruner, make_sampler
from sc_drake.study.calibration.scheduler import STARTUP_TRIALS, PendingTrial, TrialScheduler
from sc_drake.study.calibration.space import (
    CALIBRATION_ARMS,
    MISSING_PENALTY,
    PARAMETERS,
    TARGETS,
    Parameter,
    group_stats,
    loss,
    loss_inputs,
    per_operator,
    population_from,
)

__all__ = [
    "CALIBRATION_ARMS",
    "MISSING_PENALTY",
    "OPTIMIZERS",
    "PARAMETERS",
    "STARTUP_TRIALS",
    "TARGETS",
    "CalibrationConfig",
    "CalibrationDocument",
    "CalibrationResult",
    "DaskExecutor",
    "Parameter",
    "PendingTrial",
    "TrialScheduler",
    "calibrate",
    "calibration_seeds",
    "dump_calibration",
    "group_stats",
    "load_calibration",
    "loss",
    "loss_inputs",
    "make_pruner",
    "make_sampler",
    "per_operator",
    "population_from",
    "save_calibration",
    "trial_records",
    "write_outputs",
]
