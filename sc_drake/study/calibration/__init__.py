"""The calibration of the novice population, in its parts (``sc_drake.study.calibrate``
re-exports the public names):

- :mod:`~sc_drake.study.calibration.space`: the free parameters, the targets and the loss
  (pure: no Dask, no Optuna, no Drake);
- :mod:`~sc_drake.study.calibration.config`: :class:`CalibrationConfig` and the seeds;
- :mod:`~sc_drake.study.calibration.scheduler`: :class:`TrialScheduler`, which asks, reports,
  prunes and tells the trials of an Optuna study over an executor (no Dask);
- :mod:`~sc_drake.study.calibration.report`: ``calibration.json``, ``population.json`` and
  the two figures;
- :mod:`~sc_drake.study.calibration.run`: :func:`calibrate`, the Dask jobs and the Optuna
  study, sampler and pruner.

This package's ``__init__`` imports none of them, so that importing one part does not load
the others.
"""
