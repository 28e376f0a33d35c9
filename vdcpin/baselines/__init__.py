"""Baseline controllers to compare VDC against, each a block beside the others.

- :mod:`~vdcpin.baselines.rigid`: computed torque in some form, from Pinocchio's rigid-body
  algorithms (the paper's CT+PD and its stabilised variant, rigid computed torque, PD with
  gravity compensation).
- :mod:`~vdcpin.baselines.flexible`: the standard flexible-joint controllers (exact feedback
  linearisation, singular-perturbation composite control, motor PD with joint-torque
  feedback).
- :mod:`~vdcpin.baselines.gains`: their gains, from a baselines file or defaults.
"""

from __future__ import annotations

from pathlib import Path

from ..exceptions import ConfigError
from ..robot import Robot
from .base import Baseline, desired_torque
from .flexible import (
    FeedbackLinearisation,
    FLGains,
    SingularPerturbation,
    SPGains,
    TorqueFeedbackPD,
    TorquePDGains,
)
from .gains import BASELINES, BaselineGains, baselines_template, read_baseline_gains
from .rigid import ComputedTorquePD, PDGravity, RigidComputedTorque, StabilisedComputedTorquePD

#: Each baseline's class by its name (:data:`~vdcpin.baselines.gains.BASELINES`).
BASELINE_CLASSES: dict[str, type[Baseline]] = {
    cls.name: cls
    for cls in (
        ComputedTorquePD,
        StabilisedComputedTorquePD,
        RigidComputedTorque,
        PDGravity,
        FeedbackLinearisation,
        SingularPerturbation,
        TorqueFeedbackPD,
    )
}


def load_baseline_gains(robot: Robot, name: str, path: str | Path | None = None):
    """The gains of the baseline called ``name`` (:func:`read_baseline_gains`)."""
    if name not in BASELINE_CLASSES:
        raise ConfigError(f"unknown baseline {name!r}; choose from {', '.join(BASELINES)}")
    return read_baseline_gains(robot, BASELINE_CLASSES[name], path)


__all__ = [
    "BASELINES",
    "BASELINE_CLASSES",
    "Baseline",
    "BaselineGains",
    "ComputedTorquePD",
    "FLGains",
    "FeedbackLinearisation",
    "PDGravity",
    "RigidComputedTorque",
    "SPGains",
    "SingularPerturbation",
    "StabilisedComputedTorquePD",
    "TorqueFeedbackPD",
    "TorquePDGains",
    "baselines_template",
    "desired_torque",
    "load_baseline_gains",
    "read_baseline_gains",
]
