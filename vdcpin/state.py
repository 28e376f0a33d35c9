"""The state a controller sees: what sensors or an observer give about the flexible joints."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class JointState:
    """Link and motor state of a flexible-joint robot, measured or estimated.

    Attributes:
        q: Link configuration, size ``nq`` (rad, m).
        v: Link velocity :math:`\\dot q`, rad/s (m/s).
        phi: Motor position after the gear, rad (m).
        dphi: Motor velocity after the gear, rad/s (m/s).
        tau: Spring torque :math:`\\tau = K(\\phi - q)`, N·m (N).
        dtau: Its rate :math:`\\dot\\tau = K(\\dot\\phi - \\dot q)`, N·m/s (N/s).
    """

    q: np.ndarray
    v: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray
    tau: np.ndarray
    dtau: np.ndarray
