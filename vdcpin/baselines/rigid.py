r"""Baselines from Pinocchio's rigid-body algorithms: computed torque in some form.

:math:`e = q_d - q`, :math:`\tau_d`
is the rigid inverse dynamics along the reference, :math:`\phi_d = q_d + K^{-1}\tau_d` the motor
position that would transmit it.

- ``ct-pd`` (:class:`ComputedTorquePD`): the paper's eq. (60), from Khosravi & Taghirad,

  .. math:: u = M(q)\ddot q + C(q,\dot q)\dot q + g(q) + K_p e + K_v \dot e
      + K_d(\ddot q - \ddot\phi)

  implemented literally. The print does not say which accelerations :math:`\ddot q`,
  :math:`\ddot\phi` are; ``reading="actual"`` (default) takes the true ones at the current state,
  :math:`\ddot q = \mathrm{ABA}(q, \dot q, \tau)` and :math:`\ddot\phi = J^{-1}(u - f\dot\phi -
  \tau)`, solving the law for :math:`u` (it appears on both sides); ``reading="desired"`` puts
  :math:`\ddot q_d` for :math:`\ddot q` and keeps :math:`\ddot\phi` implicit.
- ``ct-pd-stable`` (:class:`StabilisedComputedTorquePD`): OURS, not the paper's. Eq. (60)'s
  ingredients rearranged so that the loop is stable on an elastic robot: the computed torque is
  taken along the reference through the flexible model (motor inertia and friction included),
  the PD acts on the motor side (collocated), and the corrective term damps the deflection rate
  relative to the desired one:

  .. math:: u = \tau_d + J\ddot\phi_d + f\dot\phi_d + K_p(\phi_d - \phi)
      + K_v(\dot\phi_d - \dot\phi) + K_d\big((\dot q - \dot\phi) - (\dot q_d - \dot\phi_d)\big)

- ``ct`` (:class:`RigidComputedTorque`): rigid computed torque as a rigid-robot controller on a
  geared arm runs it: the rigid model with the motor inertia as armature
  (``model.armature = J``) and motor friction, fed by the motor encoders (a rigid controller
  takes :math:`q = \phi`):

  .. math:: u = \mathrm{RNEA}_J(\phi, \dot\phi, \ddot q_d) + f\dot\phi + K_p(q_d - \phi)
      + K_v(\dot q_d - \dot\phi)

- ``pd-gravity`` (:class:`PDGravity`): motor PD with on-line gravity compensation (De Luca,
  Siciliano, Zollo 2005, the paper's ref. [4]), with the set point moving along the reference:

  .. math:: u = K_p(\phi_d - \phi) + K_v(\dot q_d - \dot\phi) + g(\tilde\theta), \quad
      \tilde\theta = \phi - K^{-1}g(q_d), \quad \phi_d = q_d + K^{-1}g(q_d)

The time derivatives of :math:`\tau_d` are those of :func:`~vdcpin.baselines.base.desired_torque`.
Each reads its own block of a baselines file; without one, its matched defaults
(:meth:`_Rigid.default_gains`).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..bandwidth import bandwidth, matched_pole
from ..exceptions import ConfigError
from ..robot import Robot, effective_inertia
from ..state import JointState
from ..trajectories import Reference
from .base import Baseline, motor_reference
from .gains import BaselineGains


class _Rigid(Baseline):
    """The four rigid baselines: :class:`~vdcpin.baselines.gains.BaselineGains`."""

    Gains = BaselineGains

    @classmethod
    def default_gains(cls, robot: Robot) -> BaselineGains:
        """Gains matched to the robot's bandwidth :math:`\\omega_b`
        (:func:`~vdcpin.bandwidth.bandwidth`), scaled to each joint's inertia :math:`I + J`.

        :math:`I` is the effective link inertia :math:`1/(M^{-1})_{ii}` at the neutral posture,
        :math:`J` the motor's. The error dynamics are critically damped at the matched pole
        :math:`p` of order 2 (:func:`~vdcpin.bandwidth.matched_pole`, 1.69 :math:`\\omega_b`):
        :math:`K_p = p^2 (I + J)`, :math:`K_v = 2 p (I + J)`, and :math:`K_d = \\omega_b (I +
        J)`.
        """
        return rigid_gains(robot, effective_inertia(robot.model) + robot.motor_inertia)


def rigid_gains(robot: Robot, inertia: np.ndarray) -> BaselineGains:
    """:math:`K_p = p^2 I`, :math:`K_v = 2 p I`, :math:`K_d = \\omega_b I` for the joint
    inertias ``inertia`` (kg·m²), :math:`p` the matched pole of order 2 at the robot's
    bandwidth :math:`\\omega_b` (:mod:`vdcpin.bandwidth`)."""
    omega_b = bandwidth(robot)
    p = matched_pole(omega_b, 2)
    return BaselineGains(p**2 * inertia, 2.0 * p * inertia, omega_b * inertia)


class ComputedTorquePD(_Rigid):
    """The paper's CT+PD, eq. (60), implemented literally (see the module docstring).

    Args:
        robot: The robot.
        gains: :math:`K_p, K_v, K_d`; the paper's for ``paper_2dof``.
        dt: Control period, s.
        reading: ``"actual"`` or ``"desired"`` accelerations in the law.
    """

    name = "ct-pd"

    def __init__(
        self,
        robot: Robot,
        gains: BaselineGains | None = None,
        *,
        dt: float,
        reading: str = "actual",
    ) -> None:
        if reading not in ("actual", "desired"):
            raise ConfigError(f"must be 'actual' or 'desired', got {reading!r}", key="reading")
        super().__init__(robot, gains, dt=dt)
        self.reading = reading

    def _torques(self, t: float, reference: Reference, state: JointState) -> np.ndarray:
        """Motor torques of eq. (60), N·m."""
        g = self.gains
        q, v, tau = state.q, state.v, state.tau
        if self.reading == "actual":
            ddq = pin.aba(self.model, self.data, q, v, tau)
        else:
            ddq = reference.ddq
        rigid = pin.rnea(self.model, self.data, q, v, ddq)  # M q'' + C q' + g
        pd = g.K_p * self._error(q, reference.q) + g.K_v * (reference.dq - v)
        # u = rigid + pd + K_d (q'' - J^-1 (u - f phi' - tau)), solved for u
        return (rigid + pd + g.K_d * (ddq + (self.f * state.dphi + tau) / self.J)) / (
            1.0 + g.K_d / self.J
        )


class StabilisedComputedTorquePD(_Rigid):
    """OUR stabilised variant of CT+PD (see the module docstring).

    Args:
        robot: The robot.
        gains: :math:`K_p, K_v, K_d`; those of ``ct-pd`` in the baselines file by default.
        dt: Control period, s.
    """

    name = "ct-pd-stable"

    def _torques(self, t: float, reference: Reference, state: JointState) -> np.ndarray:
        """Motor torques, N·m."""
        g = self.gains
        tau_d, _, phi_d, dphi_d, ddphi_d = motor_reference(self, reference)
        deflection_rate = (state.v - state.dphi) - (reference.dq - dphi_d)
        return (
            tau_d
            + self.J * ddphi_d
            + self.f * dphi_d
            + g.K_p * (phi_d - state.phi)
            + g.K_v * (dphi_d - state.dphi)
            + g.K_d * deflection_rate
        )


class RigidComputedTorque(_Rigid):
    """Rigid computed torque with the motor inertia as armature, on motor encoders.

    Args:
        robot: The robot.
        gains: :math:`K_p, K_v` (``K_d`` unused); those of ``ct-pd`` by default.
        dt: Control period, s.
    """

    name = "ct"

    def __init__(self, robot: Robot, gains: BaselineGains | None = None, *, dt: float) -> None:
        super().__init__(robot, gains, dt=dt)
        self.rigid = robot.model.copy()
        self.rigid.armature = robot.motor_inertia.copy()
        self.rigid_data = self.rigid.createData()

    def _torques(self, t: float, reference: Reference, state: JointState) -> np.ndarray:
        """Motor torques, N·m."""
        g = self.gains
        q = self._configuration(state.phi)  # a rigid controller sees the motor encoders
        feedforward = pin.rnea(self.rigid, self.rigid_data, q, state.dphi, reference.ddq)
        return (
            feedforward
            + self.f * state.dphi
            + g.K_p * self._error(q, reference.q)
            + g.K_v * (reference.dq - state.dphi)
        )


class PDGravity(_Rigid):
    """Motor PD with on-line gravity compensation (De Luca, Siciliano, Zollo 2005).

    Args:
        robot: The robot.
        gains: :math:`K_p, K_v` (``K_d`` unused); those of ``ct-pd`` by default.
        dt: Control period, s.
    """

    name = "pd-gravity"

    def _torques(self, t: float, reference: Reference, state: JointState) -> np.ndarray:
        """Motor torques, N·m."""
        g = self.gains
        q_d = self._configuration(reference.q)
        g_d = pin.computeGeneralizedGravity(self.model, self.data, q_d)
        theta = self._configuration(state.phi - g_d / self.K)  # link position, quasi-static
        compensation = pin.computeGeneralizedGravity(self.model, self.data, theta)
        phi_d = reference.q + g_d / self.K
        return g.K_p * (phi_d - state.phi) + g.K_v * (reference.dq - state.dphi) + compensation
