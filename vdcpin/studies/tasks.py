"""The runs of a study as tasks: small, picklable inputs, each worker loading its robots once.

A task carries the robot's description (:class:`RobotSpec`), never a Pinocchio model: a worker
on another machine loads the robot from the same name or files, and keeps it for the tasks
that follow.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import lru_cache

from ..exceptions import DefaultElasticityWarning
from ..failures import error_text
from ..robot import Robot, load_robot
from .objective import Objective, Score, held_out_motion, score_run, training_motion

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


def score_gains(
    spec: RobotSpec, controller: str, gains: object, objective: Objective, motion: str
) -> Score:
    """A tuning trial: ``controller`` with ``gains`` on the ``motion`` run of :data:`MOTIONS`."""
    robot = spec.load()
    return score_run(
        robot, controller, gains, MOTIONS[motion](robot, objective.duration), objective
    )


def try_score_gains(
    spec: RobotSpec, controller: str, gains: object, objective: Objective, motion: str
) -> Score | str:
    """:func:`score_gains`, or the :func:`error_text` of what it raised: a task's failure
    comes back as data, whatever its exception's class (not every one survives pickling)."""
    try:
        return score_gains(spec, controller, gains, objective, motion)
    except Exception as error:  # noqa: BLE001 - a failed trial is data
        return error_text(error)
