"""The runs of a study as tasks: small, picklable inputs, each worker loading its robots once.

A task carries the robot's description (:class:`RobotSpec`), never a Pinocchio model: a worker
on another machine loads the robot from the same name or files, and keeps it for the tasks
that follow. A tuning trial is one task: its gains (and observer) on every plant of its
:class:`~vdcpin.studies.objective.Robustness`, drawn once per worker.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import lru_cache

from ..exceptions import DefaultElasticityWarning
from ..failures import error_text
from ..robot import Robot, load_robot
from .objective import (
    Objective,
    PlantsScore,
    Robustness,
    held_out_motion,
    score_plants,
    training_motion,
)

#: The runs a tuning trial can be scored on.
MOTIONS = {"training": training_motion, "held-out": held_out_motion}


@dataclass(frozen=True)
class RobotSpec:
    """How to load a robot: what :func:`vdcpin.load_robot` takes.

    Attributes:
        source: Robot name or URDF path.
        elastic: Elasticity sidecar; ``None``: found, else the defaults.
        tip: End link of the chain, for trees.
    """

    source: str
    elastic: str | None = None
    tip: str | None = None

    def load(self) -> Robot:
        """The robot, loaded once per process."""
        return _load(self)


@lru_cache(maxsize=16)
def _load(spec: RobotSpec) -> Robot:
    with warnings.catch_warnings():  # the study's start said it already
        warnings.simplefilter("ignore", DefaultElasticityWarning)
        return load_robot(spec.source, elastic=spec.elastic, tip=spec.tip)


@lru_cache(maxsize=16)
def _plants(spec: RobotSpec, robustness: Robustness, held_out: bool) -> list[tuple[Robot, int]]:
    return robustness.draw(spec.load(), held_out=held_out)


def score_gains(
    spec: RobotSpec,
    controller: str,
    gains: object,
    objective: Objective,
    motion: str,
    robustness: Robustness,
    observer_options: dict | None = None,
) -> PlantsScore:
    """A tuning trial: ``controller`` with ``gains`` (and its observer with
    ``observer_options``) on the ``motion`` run of :data:`MOTIONS`, on each training plant of
    ``robustness`` (the held-out plants for the held-out motion)."""
    robot = spec.load()
    return score_plants(
        robot,
        controller,
        gains,
        MOTIONS[motion](robot, objective.duration),
        objective,
        _plants(spec, robustness, motion == "held-out"),
        observer_options=observer_options,
    )


def try_score_gains(*args) -> PlantsScore | str:
    """:func:`score_gains`, or the :func:`error_text` of what it raised: a task's failure
    comes back as data, whatever its exception's class (not every one survives pickling)."""
    try:
        return score_gains(*args)
    except Exception as error:  # noqa: BLE001 - a failed trial is data
        return error_text(error)
