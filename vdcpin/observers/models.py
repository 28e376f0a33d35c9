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
from . import kernels


class FlexibleJointModel:
    """What both observer models share: the robot's parameters and Pinocchio's ABA.

    The arithmetic is in :mod:`vdcpin.observers.kernels`, shared with the filter.

    Args:
        robot: The robot as the observer knows it.
    """

    kind = -1  # kernels.DIRECT or kernels.INDIRECT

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
        joints = [self.model.joints[j] for j in range(1, self.model.njoints)]
        self.layout = np.array([[j.idx_q for j in joints], [j.nq == 2 for j in joints]])
        # the kernels' parameter and constant rows, copied into every set of work arrays
        self._vec = np.zeros((kernels.VEC_ROWS, self.nv))
        self._vec[kernels.K_ : kernels.DAMPING + 1] = [self.K, self.J_inv, self.f, self.D]
        kernels.coefficients(self.kind, self._vec)

    @property
    def size(self) -> int:
        """Size of the state, ``4 nv``."""
        return 4 * self.nv

    def work_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The kernels' ``vec``, ``mat``, ``qs``, with the parameters and constant rows set."""
        vec, mat, qs = kernels.work_arrays(self.nv, self.model.nq)
        vec[:] = self._vec
        return vec, mat, qs

    def configuration(self, theta: np.ndarray) -> np.ndarray:
        """Pinocchio configuration of joint coordinates :math:`\\theta`, size ``nq``."""
        return pin.integrate(self.model, self._neutral, theta) if self._wraps else theta

    def resting_coordinates(self, phi: np.ndarray) -> np.ndarray:
        """Joint coordinates :math:`\\theta` (rad) of the links at rest with the motors at
        ``phi``: the springs hold gravity, :math:`\\theta + K^{-1} g(\\theta) = \\phi`.

        Newton's method on that equation with Pinocchio's gravity and its derivative; where it
        does not converge (springs too weak to hold the arm there) the springs relaxed,
        :math:`\\theta = \\phi`.
        """
        phi = np.asarray(phi, dtype=float)
        theta = phi.copy()
        for _ in range(20):
            q = self.configuration(theta)
            residual = theta + pin.computeGeneralizedGravity(self.model, self.data, q) / self.K
            residual -= phi
            if np.max(np.abs(residual)) <= 1e-12 * (1.0 + np.max(np.abs(phi))):
                return theta
            slope = pin.computeGeneralizedGravityDerivatives(self.model, self.data, q)
            jacobian = np.eye(self.nv) + slope / self.K[:, None]
            theta = theta - np.linalg.solve(jacobian, residual)
            if not np.all(np.isfinite(theta)):
                break
        return phi.copy()

    def joint_coordinates(self, q: np.ndarray, near: np.ndarray) -> np.ndarray:
        """Joint coordinates of configuration ``q`` on the branch closest to ``near`` (rad)."""
        if not self._wraps:
            return np.asarray(q, dtype=float).copy()
        return near + pin.difference(self.model, self.configuration(near), q)

    def link_state(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(theta, v, tau, dtau)`` of a state, by eq. (17)."""
        out = np.empty((4, self.nv))
        kernels.link_state(self.kind, np.asarray(x, float).reshape(4, self.nv), self._vec, out)
        return out[0], out[1], out[2], out[3]

    def derivative(self, x: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:math:`\\dot x = f(x, u)` and :math:`A = \\partial f/\\partial x` (eq. 27-28, 35-36).

        :math:`A` has identity blocks in the position rows, the dense link row
        :math:`W = \\partial g_l/\\partial x` and the diagonal motor row (see
        :mod:`vdcpin.observers.kernels`).
        """
        n = self.nv
        vec, _, qs = self.work_arrays()
        xs, link = vec[kernels.X : kernels.X + 4], vec[kernels.LINK : kernels.LINK + 4]
        g = vec[kernels.G1 : kernels.G1 + 2]
        xs[:] = np.asarray(x, float).reshape(4, n)
        kernels.aba_inputs(self.kind, xs, vec, self.layout, link, qs[0], vec[kernels.TJ])
        dq, dv, minv = pin.computeABADerivatives(
            self.model, self.data, qs[0], link[1], vec[kernels.TJ]
        )
        kernels.rates(self.kind, xs, np.asarray(u, float), self.data.ddq, vec, link, g)
        A = np.zeros((4 * n, 4 * n))
        kernels.link_jacobian(self.kind, dq, dv, minv, vec, A[n : 2 * n])
        A[:n, n : 2 * n] = A[2 * n : 3 * n, 3 * n :] = np.eye(n)
        for j in range(4):
            A[3 * n :, j * n : (j + 1) * n] = np.diag(vec[kernels.CM + j])
        return np.concatenate([xs[1], g[0], xs[3], g[1]]), A


class DirectModel(FlexibleJointModel):
    """The direct model, :math:`x = [\\theta; \\dot q; \\phi; \\dot\\phi]` (paper eq. 26-28)."""

    kind = kernels.DIRECT

    def state(self, theta, v, phi, dphi) -> np.ndarray:
        """The state vector from joint coordinates."""
        return np.concatenate([theta, v, phi, dphi])


class IndirectModel(FlexibleJointModel):
    """The indirect model, :math:`x = [\\tau; \\dot\\tau; \\phi; \\dot\\phi]` (paper eq. 34-36)."""

    kind = kernels.INDIRECT

    def state(self, theta, v, phi, dphi) -> np.ndarray:
        """The state vector from joint coordinates."""
        return np.concatenate([self.K * (phi - theta), self.K * (dphi - v), phi, dphi])
