"""The runs of a study as tasks: small, picklable inputs, each worker loading its robots once.

A task carries the robot's description (:class:`RobotSpec`), never a Pinocchio model: a worker
on another machine loads the robot from the same name or files, and keeps it for the tasks
that follow as long as the files it was read from (its URDF, its sidecar) hold the same
bytes. A tuning trial is one task: its gains (and observer) on every plant of its
:class:`~vdcpin.studies.objective.Robustness`, drawn once per worker.
"""

from __future__ import annotations

import hashlib
import warnings
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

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
        """The robot, loaded once per process, and again when a file it was read from has
        changed since (a worker that outlives an edit runs the edited robot)."""
        kept = _LOADED.get(self)
        if kept is not None and _contents(kept.robot) == kept.contents:
            return kept.robot
        with warnings.catch_warnings():  # the study's start said it already
            warnings.simplefilter("ignore", DefaultElasticityWarning)
            robot = load_robot(self.source, elastic=self.elastic, tip=self.tip)
        _LOADED[self] = _Loaded(robot, _contents(robot))
        return robot


@dataclass(frozen=True)
class _Loaded:
    robot: Robot
    contents: tuple[bytes, ...]  # the SHA-256 of each file the robot was read from


#: The robots this process loaded, by spec.
_LOADED: dict[RobotSpec, _Loaded] = {}


def _contents(robot: Robot) -> tuple[bytes, ...]:
    files = [robot.urdf_path]
    if robot.elasticity.source != "defaults":
        files.append(Path(robot.elasticity.source))
    return tuple(hashlib.sha256(Path(f).read_bytes()).digest() for f in files)


@lru_cache(maxsize=16)
def _plants(robot: Robot, robustness: Robustness, held_out: bool) -> list[tuple[Robot, int]]:
    return robustness.draw(robot, held_out=held_out)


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
        _plants(robot, robustness, motion == "held-out"),
        observer_options=observer_options,
    )


def try_score_gains(*args) -> PlantsScore | str:
    """:func:`score_gains`, or the :func:`error_text` of what it raised: a task's failure
    comes back as data, whatever its exception's class (not every one survives pickling)."""
    try:
        return score_gains(*args)
    except Exception as error:  # noqa: BLE001 - a failed trial is data
        return error_text(error)
