"""A sweep of each joint through its range, one joint after another, for checking a model."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..exceptions import ConfigError
from ..result import Result
from ..robot import Robot
from ..trajectories import joint_limits


def joint_ranges(robot: Robot) -> np.ndarray:
    """Lower and upper value of each joint, shape (nv, 2), rad (m for a prismatic joint).

    The URDF limits (:func:`vdcpin.trajectories.joint_limits`); ±π for a continuous joint or
    one without limits.
    """
    lower, upper = joint_limits(robot.model)
    limited = np.isfinite(lower)
    return np.column_stack([np.where(limited, lower, -np.pi), np.where(limited, upper, np.pi)])


def _home(ranges: np.ndarray) -> np.ndarray:
    """Where each joint rests while the others move: 0 if inside its range, else the middle."""
    inside = (ranges[:, 0] <= 0.0) & (ranges[:, 1] >= 0.0)
    return np.where(inside, 0.0, ranges.mean(axis=1))


def _one_joint(home: float, lower: float, upper: float, phase: np.ndarray) -> np.ndarray:
    """``home`` → ``upper`` → ``lower`` → ``home`` as ``phase`` goes from 0 to 1.

    Each leg lasts in proportion to its length and follows a raised cosine: the joint starts
    and stops each leg at rest, so the motion is smooth and never leaves [lower, upper].
    """
    waypoints = np.array([home, upper, lower, home])
    legs = np.abs(np.diff(waypoints))
    if legs.sum() == 0.0:
        return np.full_like(phase, home)
    breaks = np.concatenate([[0.0], np.cumsum(legs) / legs.sum()])
    leg = np.clip(np.searchsorted(breaks, phase, side="right") - 1, 0, len(legs) - 1)
    span = np.where(legs[leg] > 0.0, breaks[leg + 1] - breaks[leg], 1.0)
    progress = np.clip((phase - breaks[leg]) / span, 0.0, 1.0)
    blend = 0.5 * (1.0 - np.cos(np.pi * progress))
    return waypoints[leg] + blend * (waypoints[leg + 1] - waypoints[leg])


def joint_sweep(robot: Robot, duration: float, *, rate: float = 60.0) -> Result:
    """Each joint in turn, over an equal share of ``duration``, through its whole range.

    Joint ``j`` goes from its rest value (0, or the middle of its range if 0 is outside it)
    to its upper limit, to its lower limit and back (:func:`joint_ranges`); the other joints
    rest meanwhile.

    Args:
        robot: The robot.
        duration: Length of the whole sweep, s.
        rate: Samples per second, 1/s.

    Returns:
        A run with signals ``t`` (s) and ``q`` (N, nq).
    """
    if not (np.isfinite(duration) and duration > 0):
        raise ConfigError(f"the sweep's duration must be a positive number of s, got {duration}")
    if not (np.isfinite(rate) and rate > 0):
        raise ConfigError(f"the sweep's rate must be a positive number of 1/s, got {rate}")
    model = robot.model
    ranges = joint_ranges(robot)
    home = _home(ranges)
    t = np.linspace(0.0, duration, max(2, int(round(duration * rate)) + 1))
    slot = duration / model.nv
    coordinates = np.tile(home, (len(t), 1))
    for j, (lower, upper) in enumerate(ranges):
        active = (t >= j * slot) & (t <= (j + 1) * slot)
        phase = (t[active] - j * slot) / slot
        coordinates[active, j] = _one_joint(home[j], lower, upper, phase)
    neutral = pin.neutral(model)
    q = np.array([pin.integrate(model, neutral, x) for x in coordinates])
    return Result({"t": t, "q": q}, {"controller": "joint sweep", "robot": robot.name})
