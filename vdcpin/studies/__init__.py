"""Studies that repeat the comparison many times: tuning every controller with the same budget
(:mod:`~vdcpin.studies.tuning`, Optuna) and Monte-Carlo robustness sweeps over model error and
faults (:mod:`~vdcpin.studies.sweep`), their runs tasks on Dask distributed
(:mod:`~vdcpin.studies.cluster`).

- :mod:`~vdcpin.studies.space`: what each controller lets a study tune, and the gains a point
  of that space gives.
- :mod:`~vdcpin.studies.objective`: the one score every controller is tuned on, and the
  training and held-out trajectories.
- :mod:`~vdcpin.studies.perturbation`: a plant that differs from the model the controllers
  know.
"""
