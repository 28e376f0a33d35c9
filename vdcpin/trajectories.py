"""Desired joint trajectories and the reference a controller tracks at one instant."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Reference:
    """Desired joint motion at one instant and its time derivatives up to the fourth.

    VDC for flexible joints needs :math:`q_d \\in C^3` (paper section 3.1); its model-based
    derivatives of :math:`\\tau_r` also use the fourth derivative.

    Attributes:
        q: Desired position :math:`q_d`, rad (m); joint coordinates, size ``nv``.
        dq: :math:`\\dot q_d`, rad/s.
        ddq: :math:`\\ddot q_d`, rad/s².
        dddq: :math:`q_d^{(3)}`, rad/s³.
        ddddq: :math:`q_d^{(4)}`, rad/s⁴.
    """

    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    dddq: np.ndarray
    ddddq: np.ndarray


@dataclass(frozen=True)
class Sinusoid:
    """Per-joint sinusoids :math:`q_d = c + a \\sin(2\\pi f t + p)`.

    Attributes:
        offset: :math:`c`, rad (m), size ``nv``.
        amplitude: :math:`a`, rad (m).
        frequency: :math:`f`, Hz.
        phase: :math:`p`, rad.
    """

    offset: np.ndarray
    amplitude: np.ndarray
    frequency: np.ndarray
    phase: np.ndarray

    def __call__(self, t: float) -> Reference:
        """The reference at time ``t`` (s)."""
        w = 2.0 * math.pi * np.asarray(self.frequency, dtype=float)
        angle = w * t + self.phase
        s, c = self.amplitude * np.sin(angle), self.amplitude * np.cos(angle)
        return Reference(self.offset + s, w * c, -(w**2) * s, -(w**3) * c, w**4 * s)


def paper_trajectory(nv: int = 2) -> Sinusoid:
    """The paper's eq. (59): :math:`q_{d,i}(t) = (\\sin(2\\pi t) + 0.088) / (2\\pi)` rad.

    Args:
        nv: Number of joints (the paper has two), each with the same desired motion.
    """
    ones = np.ones(nv)
    return Sinusoid(
        offset=0.088 / (2.0 * math.pi) * ones,
        amplitude=ones / (2.0 * math.pi),
        frequency=ones,
        phase=np.zeros(nv),
    )
