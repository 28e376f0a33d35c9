r"""Discrete-time extended Kalman filters on the flexible-joint models (paper section 4).

The paper writes its observers as continuous-time (Kalman-Bucy) filters, eq. (31)-(33), with
spectral densities :math:`Q` and :math:`R`. vdcpin runs them at the control rate
:math:`\Delta t` as discrete filters on the RK4 map of :mod:`vdcpin.observers.discretization`,
with the consistent discretisation

.. math::

    Q_d = Q\,\Delta t, \qquad R_d = R / \Delta t

(the covariances of the process noise integrated over a period and of the average of the
measurement noise over a period), so that the discrete filter tends to the paper's as
:math:`\Delta t \to 0`. ``noise="discrete"`` takes :math:`Q` and :math:`R` as the discrete
covariances instead. ``torque_noise_std`` adds the process noise of a random motor torque held
over each period, :math:`G \Sigma_u G^T` with the exact input Jacobian :math:`G`.

Each :meth:`update` predicts over the last period with the torque applied during it, then
corrects with the motor-side measurement :math:`y = [\phi; \dot\phi]` (eq. 29-30) in Joseph form,
which keeps :math:`P` symmetric positive definite:

.. math::

    P^- &= F P F^T + Q_d, \quad S = H P^- H^T + R_d, \quad L = P^- H^T S^{-1} \\
    \hat x &= x^- + L (y - H x^-), \quad P = (I - LH) P^- (I - LH)^T + L R_d L^T
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..exceptions import ConfigError
from ..robot import Robot
from ..state import JointState
from .discretization import rk4_map
from .models import DirectModel, FlexibleJointModel, IndirectModel


@dataclass(frozen=True)
class Estimate(JointState):
    """An observer's estimate: the state the controller needs, plus what the filter knows.

    Attributes:
        a: Link acceleration :math:`\\ddot q` from the model at the estimate, rad/s².
        x: The filter's state vector (its own coordinates).
        P: Covariance of the error of ``x``.
    """

    a: np.ndarray
    x: np.ndarray
    P: np.ndarray


def _covariance(value: float | np.ndarray, size: int, name: str) -> np.ndarray:
    matrix = np.asarray(value, dtype=float)
    if matrix.ndim == 0:
        matrix = matrix * np.eye(size)
    elif matrix.ndim == 1:
        matrix = np.diag(matrix)
    if matrix.shape != (size, size) or not np.all(np.isfinite(matrix)):
        raise ConfigError(
            f"must be a scalar, {size} variances or a {size}x{size} matrix", key=name
        )
    if not np.allclose(matrix, matrix.T) or np.linalg.eigvalsh(matrix).min() < 0.0:
        raise ConfigError("must be symmetric positive semi-definite", key=name)
    return matrix


class FlexibleJointEKF:
    """Discrete EKF on a flexible-joint model, measuring :math:`\\phi` and :math:`\\dot\\phi`.

    Args:
        model: The continuous-time model.
        dt: Control period, s.
        Q: Process noise (paper: 4 I), scalar, per-state variances or matrix.
        R: Measurement noise of :math:`[\\phi; \\dot\\phi]` (paper: 0.1 I).
        P0: Initial covariance (paper: I).
        noise: ``"continuous"`` (Q, R are the paper's spectral densities) or ``"discrete"``.
        torque_noise_std: Standard deviation of a random motor torque held over each period,
            N·m, added to the process noise; none by default.
        substeps: RK4 steps per control period in the prediction.
    """

    def __init__(
        self,
        model: FlexibleJointModel,
        *,
        dt: float,
        Q: float | np.ndarray = 4.0,
        R: float | np.ndarray = 0.1,
        P0: float | np.ndarray = 1.0,
        noise: str = "continuous",
        torque_noise_std: float | np.ndarray | None = None,
        substeps: int = 1,
    ) -> None:
        if not dt > 0.0:
            raise ConfigError(f"must be > 0 s, got {dt}", key="dt")
        if noise not in ("continuous", "discrete"):
            raise ConfigError(f"must be 'continuous' or 'discrete', got {noise!r}", key="noise")
        if int(substeps) < 1:
            raise ConfigError(f"must be >= 1, got {substeps}", key="substeps")
        self.model = model
        self.dt = float(dt)
        self.substeps = int(substeps)
        n, nv = model.size, model.nv
        Q = _covariance(Q, n, "Q")
        R = _covariance(R, 2 * nv, "R")
        self.Q_d, self.R_d = (Q, R) if noise == "discrete" else (Q * self.dt, R / self.dt)
        self.torque_covariance = (
            None
            if torque_noise_std is None
            else np.diag(np.broadcast_to(np.asarray(torque_noise_std, float) ** 2, (nv,)))
        )
        self.P0 = _covariance(P0, n, "P0")
        self.H = np.zeros((2 * nv, n))
        self.H[:, 2 * nv :] = np.eye(2 * nv)
        self.x: np.ndarray | None = None
        self.P = self.P0.copy()

    def reset(
        self,
        q: np.ndarray | None = None,
        v: np.ndarray | None = None,
        phi: np.ndarray | None = None,
        dphi: np.ndarray | None = None,
    ) -> None:
        """Set the initial estimate, or (all ``None``) take it from the first measurement.

        From the first measurement the springs are taken relaxed: :math:`q = \\phi`,
        :math:`\\dot q = \\dot\\phi`.

        Args:
            q: Link configuration, size ``nq``.
            v: Link velocity, rad/s.
            phi: Motor position, rad.
            dphi: Motor velocity, rad/s.
        """
        self.P = self.P0.copy()
        if q is None and v is None and phi is None and dphi is None:
            self.x = None
            return
        if q is None or v is None or phi is None or dphi is None:
            raise ConfigError("give all of q, v, phi, dphi, or none of them")
        phi = np.asarray(phi, dtype=float)
        theta = self.model.joint_coordinates(q, near=phi)
        self.x = self.model.state(theta, np.asarray(v, float), phi, np.asarray(dphi, float))

    def update(self, u: np.ndarray | None, y: np.ndarray) -> Estimate:
        """One filter cycle: predict over the last period, correct with ``y``.

        Args:
            u: Motor torque applied over the last period, N·m; ``None`` at the first tick
                (correction only).
            y: Measurement :math:`[\\phi; \\dot\\phi]`, size ``2 nv``.

        Returns:
            The estimate after the correction.
        """
        nv = self.model.nv
        y = np.asarray(y, dtype=float)
        if y.shape != (2 * nv,) or not np.all(np.isfinite(y)):
            raise ConfigError(f"y must be {2 * nv} finite numbers [phi; dphi], got {y}", key="y")
        if self.x is None:
            self.x = self.model.state(y[:nv], y[nv:], y[:nv], y[nv:])
        elif u is not None:
            self._predict(np.asarray(u, dtype=float))
        self._correct(y)
        return self.estimate()

    def _predict(self, u: np.ndarray) -> None:
        self.x, F, G = rk4_map(self.model, self.x, u, self.dt, self.substeps)
        P = F @ self.P @ F.T + self.Q_d
        if self.torque_covariance is not None:
            P += G @ self.torque_covariance @ G.T
        self.P = 0.5 * (P + P.T)

    def _correct(self, y: np.ndarray) -> None:
        H, P, R = self.H, self.P, self.R_d
        S = H @ P @ H.T + R
        L = np.linalg.solve(S, H @ P).T  # P H^T S^-1, with S and P symmetric
        self.x = self.x + L @ (y - H @ self.x)
        I_LH = np.eye(P.shape[0]) - L @ H
        P = I_LH @ P @ I_LH.T + L @ R @ L.T  # Joseph form
        self.P = 0.5 * (P + P.T)

    def estimate(self) -> Estimate:
        """The current estimate."""
        if self.x is None:
            raise ConfigError("no estimate yet: call update() with a first measurement")
        theta, v, tau, dtau = self.model.link_state(self.x)
        nv = self.model.nv
        phi, dphi = self.x[2 * nv : 3 * nv], self.x[3 * nv :]
        a = self.model.acceleration(theta, v, tau)
        return Estimate(
            q=self.model.configuration(theta).copy(),
            v=v.copy(),
            phi=phi.copy(),
            dphi=dphi.copy(),
            tau=tau.copy(),
            dtau=dtau.copy(),
            a=a,
            x=self.x.copy(),
            P=self.P.copy(),
        )


class IndirectEKF(FlexibleJointEKF):
    """The paper's indirect observer (4.2): state :math:`[\\tau; \\dot\\tau; \\phi; \\dot\\phi]`.

    Args:
        robot: The robot as the observer knows it.
        dt: Control period, s.
        **options: See :class:`FlexibleJointEKF` (``Q``, ``R``, ``P0``, ``noise``, ...).
    """

    def __init__(self, robot: Robot, *, dt: float, **options) -> None:
        super().__init__(IndirectModel(robot), dt=dt, **options)


class DirectEKF(FlexibleJointEKF):
    """The paper's direct observer (4.1): state :math:`[q; \\dot q; \\phi; \\dot\\phi]`.

    Its Jacobian, which the paper found too complex, comes from Pinocchio's analytical ABA
    derivatives.

    Args:
        robot: The robot as the observer knows it.
        dt: Control period, s.
        **options: See :class:`FlexibleJointEKF`.
    """

    def __init__(self, robot: Robot, *, dt: float, **options) -> None:
        super().__init__(DirectModel(robot), dt=dt, **options)
