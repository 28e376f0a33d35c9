r"""Continuous-time models of the flexible-joint robot for the EKF observers (paper section 4).

Both models keep every state in joint coordinates (the angle of a continuous joint is a real
number, like the motor angle), so the filter works in a vector space; Pinocchio gets the
configuration :math:`q = \mathrm{integrate}(q_0, \theta)`.

Direct model (paper eq. 26-28), :math:`x = [\theta; \dot q; \phi; \dot\phi]`:

.. math::

    \dot x = \begin{bmatrix} \dot q \\ \mathrm{ABA}(q, \dot q, \tau - D\dot q) \\ \dot\phi \\
        J^{-1}(u - f\dot\phi - \tau) \end{bmatrix}, \qquad \tau = K(\phi - \theta)

Indirect model (eq. 34-35), :math:`x = [\tau; \dot\tau; \phi; \dot\phi]`, with
:math:`\theta = \phi - \tau/K`, :math:`\dot q = \dot\phi - \dot\tau/K` (17):

.. math::

    \dot x = \begin{bmatrix} \dot\tau \\ K(\ddot\phi - \ddot q) \\ \dot\phi \\ \ddot\phi
        \end{bmatrix}, \quad \ddot\phi = J^{-1}(u - f\dot\phi - \tau), \quad
        \ddot q = \mathrm{ABA}(q, \dot q, \tau - D\dot q)

Jacobians come from Pinocchio's analytical ABA derivatives and the chain rule, never from the
print; the tests check them against finite differences. The printed ones differ:

- (28): :math:`F_6 = \partial\ddot\phi/\partial\dot\phi` is :math:`-J^{-1}f`, not
  :math:`J^{-1}k`; :math:`F_1` is :math:`\partial\mathrm{ABA}/\partial q - M^{-1}K`, not an
  inverse of a derivative of the mass matrix.
- (36): :math:`\partial\ddot\phi/\partial\tau` is :math:`-J^{-1}`, not :math:`+J^{-1}`. Because
  :math:`q = \phi - \tau/K` and :math:`\dot q = \dot\phi - \dot\tau/K`, the row of
  :math:`\ddot\tau = K(\ddot\phi - \ddot q)` also holds
  :math:`\partial\ddot\tau/\partial\tau =
  -K(J^{-1} + M^{-1}) + K\,\partial\ddot q/\partial q\,K^{-1}`,
  :math:`\partial\ddot\tau/\partial\dot\tau = K\,\partial\ddot q/\partial\dot q\,K^{-1}`,
  :math:`\partial\ddot\tau/\partial\phi = -K\,\partial\ddot q/\partial q` and
  :math:`\partial\ddot\tau/\partial\dot\phi = -K(J^{-1}f + \partial\ddot q/\partial\dot q)`,
  where the print has :math:`-K(M^{-1} + J^{-1})`, 0, 0 and :math:`-KJ^{-1}f`.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..robot import Robot


class FlexibleJointModel:
    """What both observer models share: the robot's parameters and Pinocchio's ABA.

    Args:
        robot: The robot as the observer knows it.
    """

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.nv = robot.nv
        self.K = robot.stiffness.copy()
        self.J_inv = 1.0 / robot.motor_inertia
        self.f = robot.motor_friction.copy()
        self.D = robot.link_damping.copy()
        self._neutral = pin.neutral(self.model)
        self._wraps = self.model.nq != self.model.nv

    @property
    def size(self) -> int:
        """Size of the state, ``4 nv``."""
        return 4 * self.nv

    def configuration(self, theta: np.ndarray) -> np.ndarray:
        """Pinocchio configuration of joint coordinates :math:`\\theta`, size ``nq``."""
        return pin.integrate(self.model, self._neutral, theta) if self._wraps else theta

    def joint_coordinates(self, q: np.ndarray, near: np.ndarray) -> np.ndarray:
        """Joint coordinates of configuration ``q`` on the branch closest to ``near`` (rad)."""
        if not self._wraps:
            return np.asarray(q, dtype=float).copy()
        return near + pin.difference(self.model, self.configuration(near), q)

    def _aba(self, theta, v, tau):
        """ABA and its derivatives at the joint torque ``tau - D v``."""
        q = self.configuration(theta)
        ddq_dq, ddq_dv, minv = pin.computeABADerivatives(
            self.model, self.data, q, v, tau - self.D * v
        )
        return self.data.ddq.copy(), ddq_dq, ddq_dv - minv * self.D, minv

    def acceleration(self, theta: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Link acceleration :math:`\\mathrm{ABA}(q, \\dot q, \\tau - D\\dot q)`, rad/s²."""
        return pin.aba(self.model, self.data, self.configuration(theta), v, tau - self.D * v)

    def input_matrix(self) -> np.ndarray:
        """:math:`\\partial \\dot x / \\partial u`, constant for both models."""
        raise NotImplementedError


class DirectModel(FlexibleJointModel):
    """The direct model, :math:`x = [\\theta; \\dot q; \\phi; \\dot\\phi]` (paper eq. 26-28)."""

    def link_state(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(theta, v, tau, dtau)`` of a state."""
        n = self.nv
        theta, v, phi, dphi = x[:n], x[n : 2 * n], x[2 * n : 3 * n], x[3 * n :]
        return theta, v, self.K * (phi - theta), self.K * (dphi - v)

    def state(self, theta, v, phi, dphi) -> np.ndarray:
        """The state vector from joint coordinates."""
        return np.concatenate([theta, v, phi, dphi])

    def derivative(self, x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:math:`\\dot x = f(x, u)` and :math:`A = \\partial f/\\partial x` (eq. 27-28)."""
        n = self.nv
        theta, v, tau, _ = self.link_state(x)
        dphi = x[3 * n :]
        a, da_dq, da_dv, minv = self._aba(theta, v, tau)
        ddphi = self.J_inv * (u - self.f * dphi - tau)
        A = np.zeros((4 * n, 4 * n))
        eye = np.eye(n)
        A[:n, n : 2 * n] = eye
        A[n : 2 * n, :n] = da_dq - minv * self.K  # F_1
        A[n : 2 * n, n : 2 * n] = da_dv  # F_2
        A[n : 2 * n, 2 * n : 3 * n] = minv * self.K  # F_3
        A[2 * n : 3 * n, 3 * n :] = eye
        A[3 * n :, :n] = np.diag(self.J_inv * self.K)  # F_4
        A[3 * n :, 2 * n : 3 * n] = -np.diag(self.J_inv * self.K)  # F_5
        A[3 * n :, 3 * n :] = -np.diag(self.J_inv * self.f)  # F_6 (the print has J^-1 k)
        return np.concatenate([v, a, dphi, ddphi]), A

    def input_matrix(self) -> np.ndarray:
        """:math:`\\partial f/\\partial u = [0; 0; 0; J^{-1}]`."""
        n = self.nv
        B = np.zeros((4 * n, n))
        B[3 * n :] = np.diag(self.J_inv)
        return B


class IndirectModel(FlexibleJointModel):
    """The indirect model, :math:`x = [\\tau; \\dot\\tau; \\phi; \\dot\\phi]` (paper eq. 34-36)."""

    def link_state(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(theta, v, tau, dtau)`` of a state, by eq. (17)."""
        n = self.nv
        tau, dtau, phi, dphi = x[:n], x[n : 2 * n], x[2 * n : 3 * n], x[3 * n :]
        return phi - tau / self.K, dphi - dtau / self.K, tau, dtau

    def state(self, theta, v, phi, dphi) -> np.ndarray:
        """The state vector from joint coordinates."""
        return np.concatenate([self.K * (phi - theta), self.K * (dphi - v), phi, dphi])

    def derivative(self, x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:math:`\\dot x = f(x, u)` (eq. 35) and :math:`A = \\partial f/\\partial x`."""
        n = self.nv
        theta, v, tau, dtau = self.link_state(x)
        dphi = x[3 * n :]
        a, da_dq, da_dv, minv = self._aba(theta, v, tau)
        ddphi = self.J_inv * (u - self.f * dphi - tau)
        inv_K = 1.0 / self.K
        # d(ddq)/d(tau, dtau, phi, dphi) through q = phi - tau/K, v = dphi - dtau/K
        da = np.hstack([-da_dq * inv_K + minv, -da_dv * inv_K, da_dq, da_dv])
        dddphi = np.zeros((n, 4 * n))
        dddphi[:, :n] = -np.diag(self.J_inv)
        dddphi[:, 3 * n :] = -np.diag(self.J_inv * self.f)
        A = np.zeros((4 * n, 4 * n))
        A[:n, n : 2 * n] = np.eye(n)
        A[n : 2 * n] = self.K[:, None] * (dddphi - da)
        A[2 * n : 3 * n, 3 * n :] = np.eye(n)
        A[3 * n :] = dddphi
        return np.concatenate([dtau, self.K * (ddphi - a), dphi, ddphi]), A

    def input_matrix(self) -> np.ndarray:
        """:math:`\\partial f/\\partial u = [0; K J^{-1}; 0; J^{-1}]`."""
        n = self.nv
        B = np.zeros((4 * n, n))
        B[n : 2 * n] = np.diag(self.K * self.J_inv)
        B[3 * n :] = np.diag(self.J_inv)
        return B
