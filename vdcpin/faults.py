"""Faults beside the sensors and the actuators they spoil.

Sensor faults act on the motor encoders' readings :math:`y = [\\phi; \\dot\\phi]` after noise
and quantisation (:class:`vdcpin.sensors.Sensors` takes them as ``faults=``, in order); a
motor fault acts on the torque the drive delivers (:func:`vdcpin.simulation.simulate` takes
them as ``motor_faults=``). Each is a small block with its own state, cleared by ``reset()``
at the start of a run; times are the plant's, in s; joints are indices in ``0 .. nv - 1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .exceptions import ConfigError


def _check(condition: bool, key: str, message: str) -> None:
    if not condition:
        raise ConfigError(message, key=key)


def _check_start(start: float) -> None:
    _check(math.isfinite(start) and start >= 0.0, "start", f"must be a time >= 0 s, got {start}")


def _check_joint(joint: int) -> None:
    _check(int(joint) >= 0, "joint", f"must be a joint index >= 0, got {joint}")


@dataclass
class Dropout:
    """From ``start`` on, the readings freeze at the last one for ``ticks`` readings, then
    come back (every ``period`` s again, if given): a link that drops samples.

    Attributes:
        start: First instant of the first dropout, s.
        ticks: Readings held per dropout (at least 1).
        period: Time between the starts of two dropouts, s; ``None`` for one dropout.
    """

    start: float
    ticks: int
    period: float | None = None
    _held: np.ndarray | None = field(default=None, init=False, repr=False)  # the last reading
    _seen: bool = field(default=False, init=False, repr=False)
    _left: int = field(default=0, init=False, repr=False)
    _next: float = field(default=math.nan, init=False, repr=False)

    def __post_init__(self) -> None:
        _check_start(self.start)
        _check(int(self.ticks) >= 1, "ticks", f"must be at least 1, got {self.ticks}")
        if self.period is not None:
            _check(self.period > 0.0, "period", f"must be a positive time, got {self.period}")
        self.reset()

    def reset(self) -> None:
        """Back to before the first dropout."""
        self._seen, self._left, self._next = False, 0, float(self.start)

    def spoil(self, t: float, motors: np.ndarray) -> None:
        """Apply to the readings ``motors`` (shape ``(2, nv)``: :math:`\\phi`, :math:`\\dot
        \\phi`) taken at ``t``, in place."""
        if self._left == 0 and t >= self._next and self._seen:
            self._left = int(self.ticks)
            self._next = math.inf if self.period is None else self._next + self.period
        if self._left > 0:
            motors[...] = self._held
            self._left -= 1
            return
        if self._held is None or self._held.shape != motors.shape:
            self._held = np.empty_like(motors)  # once: no tick allocates
        self._held[...] = motors
        self._seen = True


@dataclass
class Delay:
    """Every reading arrives ``ticks`` readings late (the first ones repeat the first).

    Attributes:
        ticks: The delay, in readings (control ticks), at least 1.
    """

    ticks: int
    _past: np.ndarray | None = field(default=None, init=False, repr=False)  # a ring of them
    _count: int = field(default=0, init=False, repr=False)

    def __post_init__(self) -> None:
        _check(int(self.ticks) >= 1, "ticks", f"must be at least 1, got {self.ticks}")

    def reset(self) -> None:
        """Forget the readings in transit."""
        self._count = 0

    def spoil(self, t: float, motors: np.ndarray) -> None:
        """As :meth:`Dropout.spoil`."""
        size = int(self.ticks) + 1
        if self._past is None or self._past.shape[1:] != motors.shape:
            self._past = np.empty((size, *motors.shape))  # once: no tick allocates
        self._past[self._count % size] = motors
        self._count += 1
        motors[...] = self._past[max(self._count - size, 0) % size]


@dataclass
class StuckEncoder:
    """From ``start`` on, joint ``joint``'s encoder reads the angle it had then and no motion
    (:math:`\\dot\\phi` reads 0).

    Attributes:
        joint: Index of the joint.
        start: Instant the encoder sticks, s.
    """

    joint: int
    start: float
    _angle: float | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        _check_joint(self.joint)
        _check_start(self.start)

    def reset(self) -> None:
        """Unstick."""
        self._angle = None

    def spoil(self, t: float, motors: np.ndarray) -> None:
        """As :meth:`Dropout.spoil`."""
        if t < self.start:
            return
        if self._angle is None:
            self._angle = float(motors[0, self.joint])
        motors[0, self.joint], motors[1, self.joint] = self._angle, 0.0


@dataclass(frozen=True)
class MotorFault:
    """From ``start`` on, joint ``joint``'s motor delivers only ``fraction`` of the torque it
    is commanded (after the drive's limit).

    Attributes:
        joint: Index of the joint.
        start: Instant of the fault, s.
        fraction: Share of the torque delivered, in [0, 1].
    """

    joint: int
    start: float
    fraction: float

    def __post_init__(self) -> None:
        _check_joint(self.joint)
        _check_start(self.start)
        _check(0.0 <= self.fraction <= 1.0, "fraction", f"must be in [0, 1], got {self.fraction}")

    def spoil(self, t: float, u: np.ndarray) -> None:
        """Apply to the torques ``u`` the motors are to deliver from ``t`` on, in place."""
        if t >= self.start:
            u[self.joint] *= self.fraction
