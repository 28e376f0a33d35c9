r"""What every baseline shares: the block interface, the robot's parameters, the reference's
inverse dynamics.

A baseline is a block like :class:`vdcpin.vdc.controller.VDCController`: ``update(t,
reference, state) -> u``, ``reset()``, ``dt``. It reads the full state by default (link
sensors); given an observer's estimate instead, it uses it the same way.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..config_file import positive_time
from ..robot import Robot
from ..state import JointState
from ..trajectories import Reference
from ..vdc.kernels import declare_input_types, require_inputs
from .gains import read_baseline_gains


class Baseline:
    """Shared parts: the robot's model and parameters, gains, period.

    A subclass names itself (``name``, its block in a baselines file), its gains (``Gains``,
    a dataclass of per-joint arrays, and ``default_gains(robot)``) and its law (``_torques``).

    Args:
        robot: The robot.
        gains: The gains; by default :func:`~vdcpin.baselines.gains.read_baseline_gains`.
        dt: Control period, s.
    """

    name = ""
    Gains: type

    def __init__(self, robot: Robot, gains: object | None = None, *, dt: float) -> None:
        declare_input_types()
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.gains = gains if gains is not None else read_baseline_gains(robot, type(self))
        self.dt = positive_time(dt, "dt")
        self.K = robot.stiffness
        self.J = robot.motor_inertia
        self.f = robot.motor_friction

    @classmethod
    def default_gains(cls, robot: Robot) -> object:
        """The gains for ``robot`` without a baselines file."""
        raise NotImplementedError

    def reset(self) -> None:
        """The baselines keep no state between ticks."""

    def update(self, t: float, reference: Reference, state: JointState) -> np.ndarray:
        """Motor torques for the coming control period, N·m (N), size ``nv``.

        Raises:
            ConfigError: An input is not a vector of the model's size or holds a value that is
                not finite (``key`` names it, ``joint`` the joint).
        """
        state, reference = require_inputs(self.model, state, reference)
        return self._torques(t, reference, state)

    def _torques(self, t: float, reference: Reference, state: JointState) -> np.ndarray:
        raise NotImplementedError

    def _error(self, q: np.ndarray, q_d: np.ndarray) -> np.ndarray:
        if self.model.nq == self.model.nv:
            return q_d - q
        target = pin.integrate(self.model, pin.neutral(self.model), q_d)
        return pin.difference(self.model, q, target)

    def _configuration(self, theta: np.ndarray) -> np.ndarray:
        if self.model.nq == self.model.nv:
            return theta
        return pin.integrate(self.model, pin.neutral(self.model), theta)


def desired_torque(baseline: Baseline, reference: Reference, h: float = 1e-4):
    r""":math:`\tau_d = \mathrm{RNEA}(q_d, \dot q_d, \ddot q_d) + D\dot q_d` (the torque the
    links need along the reference, their viscous friction included) and its two time
    derivatives,
    central differences of RNEA at :math:`t \pm h` on the Taylor expansion of the reference from
    its four derivatives (three RNEA calls; within 10⁻⁶ and 10⁻⁴ of the exact rates).

    Returns:
        ``(tau_d, dtau_d, ddtau_d)``, N·m, N·m/s, N·m/s².
    """
    r = reference

    def tau_d(s: float) -> np.ndarray:  # the reference at t + s, by Taylor expansion
        q = r.q + s * r.dq + s**2 / 2 * r.ddq + s**3 / 6 * r.dddq + s**4 / 24 * r.ddddq
        dq = r.dq + s * r.ddq + s**2 / 2 * r.dddq + s**3 / 6 * r.ddddq
        ddq = r.ddq + s * r.dddq + s**2 / 2 * r.ddddq
        return pin.rnea(baseline.model, baseline.data, baseline._configuration(q), dq, ddq)

    mid, plus, minus = tau_d(0.0), tau_d(h), tau_d(-h)
    D = baseline.robot.link_damping
    return (
        mid + D * r.dq,
        (plus - minus) / (2 * h) + D * r.ddq,
        (plus - 2 * mid + minus) / h**2 + D * r.dddq,
    )


def motor_reference(baseline: Baseline, reference: Reference):
    r"""The motor motion that transmits :math:`\tau_d` through the springs,
    :math:`\phi_d = q_d + K^{-1}\tau_d`, and its two rates (:func:`desired_torque`'s).

    Returns:
        ``(tau_d, dtau_d, phi_d, dphi_d, ddphi_d)``: N·m, N·m/s, rad, rad/s, rad/s².
    """
    tau_d, dtau_d, ddtau_d = desired_torque(baseline, reference)
    K = baseline.K
    phi_d = reference.q + tau_d / K
    return tau_d, dtau_d, phi_d, reference.dq + dtau_d / K, reference.ddq + ddtau_d / K
