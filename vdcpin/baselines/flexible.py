r"""The standard flexible-joint controllers: what VDC must be compared with on an elastic robot.

The robot, as all three know it (Spong's reduced model; :mod:`vdcpin.plant`):

.. math::

    M(q)\ddot q + n(q, \dot q) + D\dot q = \tau = K(\phi - q), \qquad
    J\ddot\phi + f\dot\phi + \tau = u

with :math:`e = q_d - q` and :math:`\tau_d, \dot\tau_d, \ddot\tau_d` the rigid inverse dynamics
along the reference and its rates (:func:`~vdcpin.baselines.base.desired_torque`).

- ``fl`` (:class:`FeedbackLinearisation`): exact feedback linearisation (Spong 1987, "Modeling
  and control of elastic joint robots", *J. Dyn. Sys. Meas. Control* 109; De Luca & Book,
  "Robots with flexible elements", *Springer Handbook of Robotics*, 2016, sec. 11.2.3). The
  link acceleration and jerk follow from the state (:func:`~vdcpin.dynamics_rates.flow_rates`);
  differentiating the link equation twice, :math:`\ddot\tau = M(q) q^{(4)} + h(q, \dot q,
  \ddot q, q^{(3)})` (:class:`~vdcpin.dynamics_rates.RneaRates`, exact), so the motor torque

  .. math::

      u = J\Big(\ddot q + K^{-1}\big(M(q)\, w + h\big)\Big) + f\dot\phi + \tau, \quad
      w = q_d^{(4)} + k_3 (q_d^{(3)} - q^{(3)}) + k_2 (\ddot q_d - \ddot q)
          + k_1 (\dot q_d - \dot q) + k_0 e

  makes the link snap :math:`w`, and the error obeys :math:`e^{(4)} + k_3 e^{(3)} + k_2 \ddot
  e + k_1 \dot e + k_0 e = 0`. The gains put its four poles at :math:`-p` (``poles``):
  :math:`k = (4p, 6p^2, 4p^3, p^4)` for :math:`(k_3, k_2, k_1, k_0)`.
- ``sp`` (:class:`SingularPerturbation`): composite control (Spong, Khorasani & Kokotović
  1987, "An integral manifold approach to the feedback control of flexible joint robots",
  *IEEE J. Robotics and Automation* 3(4)): computed torque on the slow, rigid model (link
  and motor inertia together, :math:`M + J`, with the motor friction) plus a fast damping of
  the spring torque's departure from the slow manifold, whose rate is taken as the
  reference's :math:`\dot\tau_d`. It is the composite law of order :math:`\varepsilon^0`
  (the rigid model's manifold, :math:`\varepsilon^2 = 1/K` in the paper's scaling), without
  the integral-manifold correction of order :math:`\varepsilon^2` that the paper adds:

  .. math::

      u = \mathrm{RNEA}_J(q, \dot q, \ddot q_d) + f\dot q + K_p e + K_v \dot e
          + K_f(\dot\tau_d - \dot\tau)

- ``torque-pd`` (:class:`TorqueFeedbackPD`): motor-side PD with joint-torque feedback (Tomei
  1991, "A simple PD controller for robots with elastic joints", *IEEE Trans. Automatic
  Control* 36(10), for regulation with gravity compensation; Albu-Schäffer, Ott & Hirzinger
  2007, "A unified passivity-based control framework for position, torque and impedance
  control of flexible joint robots", *IJRR* 26(1), for the torque feedback that scales the
  motor inertia :math:`J` down to :math:`B_\theta` and damps the spring through
  :math:`\dot\tau`):

  .. math::

      u = J B_\theta^{-1} u_\theta + (I - J B_\theta^{-1})
          \big(\tau + D_\tau K^{-1} (\dot\tau - \dot\tau_d)\big) + f\dot\phi, \quad
      u_\theta = \tau_d + B_\theta \ddot\phi_d + K_p(\phi_d - \phi)
          + K_v(\dot\phi_d - \dot\phi)

  with :math:`\phi_d = q_d + K^{-1}\tau_d`. For tracking, OURS: the references regulate to a
  set point with :math:`g(q)` in place of :math:`\tau_d` and no :math:`\ddot\phi_d`,
  :math:`\dot\tau_d`; here :math:`\tau_d` (gravity included) and :math:`B_\theta
  \ddot\phi_d` feed the reference forward, so that on the reference the law gives exactly the
  torque the reference needs, :math:`J\ddot\phi_d + f\dot\phi_d + \tau_d`; at a set point it
  is Albu-Schäffer's with gravity compensated at the set point (Tomei's).

None of them integrates, so none needs anti-windup.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..bandwidth import bandwidth, matched_pole
from ..dynamics_rates import RneaRates, flow_rates
from ..exceptions import ConfigError
from ..robot import Robot, effective_inertia
from ..state import JointState
from ..trajectories import Reference
from .base import Baseline, desired_torque, motor_reference
from .rigid import rigid_gains

#: Damping ratio the default fast gains give the spring modes.
DEFAULT_DAMPING_RATIO = 0.7


@dataclass(frozen=True)
class FLGains:
    """Gains of ``fl``, arrays of length ``nv``.

    Attributes:
        poles: :math:`p`, the four-fold pole of each joint's error dynamics, rad/s.
    """

    poles: np.ndarray


@dataclass(frozen=True)
class SPGains:
    """Gains of ``sp``, arrays of length ``nv``.

    Attributes:
        K_p: Position gain of the slow control, N·m/rad.
        K_v: Velocity gain of the slow control, N·m·s/rad.
        K_f: Fast damping of the spring torque rate, s (N·m per N·m/s).
    """

    K_p: np.ndarray
    K_v: np.ndarray
    K_f: np.ndarray


@dataclass(frozen=True)
class TorquePDGains:
    """Gains of ``torque-pd``, arrays of length ``nv``.

    Attributes:
        K_p: Motor position gain, N·m/rad.
        K_v: Motor velocity gain, N·m·s/rad.
        B_ratio: :math:`B_\\theta / J`, the apparent motor inertia the torque feedback leaves,
            a fraction (0 < B_ratio; below 1 scales the motor down).
        D_tau: :math:`D_\\tau`, damping of the spring through the torque rate, N·m·s/rad.
    """

    K_p: np.ndarray
    K_v: np.ndarray
    B_ratio: np.ndarray
    D_tau: np.ndarray


def _fast_mode(robot: Robot, motor: np.ndarray) -> np.ndarray:
    """Each joint's spring mode against its effective link inertia :math:`I` and a motor
    inertia, :math:`\\sqrt{K (1/J + 1/I)}`, rad/s."""
    return np.sqrt(robot.stiffness * (1.0 / motor + 1.0 / effective_inertia(robot.model)))


def _require_positive(baseline: Baseline, key: str) -> None:
    """A ConfigError naming the joint and the gain where a gain the law divides by (or needs
    to be stable) is not positive."""
    values = getattr(baseline.gains, key)
    for name, value in zip(baseline.robot.joint_names, values, strict=True):
        if not value > 0.0:
            raise ConfigError(
                f"{baseline.name}: must be positive, got {value}", joint=name, key=key
            )


class FeedbackLinearisation(Baseline):
    """Exact feedback linearisation, ``fl`` (see the module docstring).

    Args:
        robot: The robot (the model the law cancels).
        gains: :class:`FLGains`; by default the baselines file's ``fl`` block, else
            :meth:`default_gains`.
        dt: Control period, s.
    """

    name = "fl"
    Gains = FLGains

    def __init__(self, robot: Robot, gains: FLGains | None = None, *, dt: float) -> None:
        super().__init__(robot, gains, dt=dt)
        _require_positive(self, "poles")
        self.D = robot.link_damping
        self._rates = RneaRates(robot.model, self.D)
        p = self.gains.poles
        self._k = (p**4, 4 * p**3, 6 * p**2, 4 * p)  # k_0 .. k_3: (s + p)^4

    @classmethod
    def default_gains(cls, robot: Robot) -> FLGains:
        """The four-fold pole at the matched pole of order 4 (:func:`~vdcpin.bandwidth.
        matched_pole`, 2.90 :math:`\\omega_b`): scale-free, as the law normalises by :math:`M`
        and :math:`K`."""
        return FLGains(np.full(robot.nv, matched_pole(bandwidth(robot), 4)))

    def _torques(self, t: float, reference: Reference, state: JointState) -> np.ndarray:
        """Motor torques, N·m."""
        q, v, tau = state.q, state.v, state.tau
        ddq, dddq, _ = flow_rates(self.model, self.data, q, v, tau, state.dtau, self.D)
        _, _, h = self._rates(q, (v, ddq, dddq, np.zeros_like(v)))
        mass = pin.crba(self.model, self.data, q)
        mass = np.triu(mass) + np.triu(mass, 1).T
        k0, k1, k2, k3 = self._k
        r = reference
        w = (
            r.ddddq
            + k3 * (r.dddq - dddq)
            + k2 * (r.ddq - ddq)
            + k1 * (r.dq - v)
            + k0 * self._error(q, r.q)
        )
        return self.J * (ddq + (mass @ w + h) / self.K) + self.f * state.dphi + tau


class SingularPerturbation(Baseline):
    """Composite control of order :math:`\\varepsilon^0`, ``sp``, without the integral-manifold
    correction (see the module docstring).

    Args:
        robot: The robot.
        gains: :class:`SPGains`; by default the baselines file's ``sp`` block, else
            :meth:`default_gains`.
        dt: Control period, s.
    """

    name = "sp"
    Gains = SPGains

    def __init__(self, robot: Robot, gains: SPGains | None = None, *, dt: float) -> None:
        super().__init__(robot, gains, dt=dt)
        self.slow = robot.model.copy()
        self.slow.armature = robot.motor_inertia.copy()
        self.slow_data = self.slow.createData()

    @classmethod
    def default_gains(cls, robot: Robot) -> SPGains:
        """:math:`K_p`, :math:`K_v` as the rigid baselines' (:func:`~vdcpin.baselines.rigid.
        rigid_gains` on the slow model's inertia :math:`I + J`), and :math:`K_f = 2\\zeta
        \\omega_f J / K` with :math:`\\zeta` = 0.7 and :math:`\\omega_f = \\sqrt{K(1/J + 1/I)}`,
        which damps the fast spring mode
        :math:`\\ddot\\tau + (K K_f / J)\\dot\\tau + \\omega_f^2 \\tau = K u_s / J` at
        :math:`\\zeta`."""
        total = effective_inertia(robot.model) + robot.motor_inertia
        fast = _fast_mode(robot, robot.motor_inertia)
        K_f = 2.0 * DEFAULT_DAMPING_RATIO * fast * robot.motor_inertia / robot.stiffness
        slow = rigid_gains(robot, total)
        return SPGains(slow.K_p, slow.K_v, K_f)

    def _torques(self, t: float, reference: Reference, state: JointState) -> np.ndarray:
        """Motor torques, N·m."""
        g = self.gains
        q, v = state.q, state.v
        _, dtau_d, _ = desired_torque(self, reference)
        slow = pin.rnea(self.slow, self.slow_data, q, v, reference.ddq) + self.f * v
        slow += g.K_p * self._error(q, reference.q) + g.K_v * (reference.dq - v)
        return slow + g.K_f * (dtau_d - state.dtau)


class TorqueFeedbackPD(Baseline):
    """Motor PD with joint-torque feedback, ``torque-pd`` (see the module docstring).

    Args:
        robot: The robot.
        gains: :class:`TorquePDGains`; by default the baselines file's ``torque-pd`` block,
            else :meth:`default_gains`.
        dt: Control period, s.
    """

    name = "torque-pd"
    Gains = TorquePDGains

    def __init__(self, robot: Robot, gains: TorquePDGains | None = None, *, dt: float) -> None:
        super().__init__(robot, gains, dt=dt)
        _require_positive(self, "B_ratio")

    @classmethod
    def default_gains(cls, robot: Robot) -> TorquePDGains:
        """:math:`B_\\theta = J / 2`; :math:`K_p`, :math:`K_v` as the rigid baselines'
        (:func:`~vdcpin.baselines.rigid.rigid_gains` on :math:`I + B_\\theta`, the scaled
        motor); :math:`D_\\tau = 2\\zeta
        \\omega_f B_\\theta` with :math:`\\zeta` = 0.7 and :math:`\\omega_f = \\sqrt{K(1/B_\\theta
        + 1/I)}`, the spring mode against the scaled motor."""
        ratio = np.full(robot.nv, 0.5)
        motor = ratio * robot.motor_inertia
        total = effective_inertia(robot.model) + motor
        D_tau = 2.0 * DEFAULT_DAMPING_RATIO * _fast_mode(robot, motor) * motor
        outer = rigid_gains(robot, total)
        return TorquePDGains(outer.K_p, outer.K_v, ratio, D_tau)

    def _torques(self, t: float, reference: Reference, state: JointState) -> np.ndarray:
        """Motor torques, N·m."""
        g = self.gains
        tau_d, dtau_d, phi_d, dphi_d, ddphi_d = motor_reference(self, reference)
        B = g.B_ratio * self.J
        u_theta = tau_d + B * ddphi_d + g.K_p * (phi_d - state.phi) + g.K_v * (dphi_d - state.dphi)
        feedback = state.tau + g.D_tau * (state.dtau - dtau_d) / self.K
        scale = self.J / B
        return scale * u_theta + (1.0 - scale) * feedback + self.f * state.dphi
