r"""Discrete-time extended Kalman filters on the flexible-joint models (paper section 4).

The paper writes its observers as continuous-time (Kalman-Bucy) filters, eq. (31)-(33), with
spectral densities :math:`Q` and :math:`R`. vdcpin runs them at the control rate
:math:`\Delta t` as discrete filters on the Nyström map of
:mod:`vdcpin.observers.discretization`, with the consistent discretisation

.. math::

    Q_d = Q\,\Delta t, \qquad R_d = R / \Delta t

(the covariances of the process noise integrated over a period and of the average of the
measurement noise over a period), so that the discrete filter tends to the paper's as
:math:`\Delta t \to 0`. ``noise="discrete"`` takes :math:`Q` and :math:`R` as the discrete
covariances instead. ``torque_noise_std`` adds the process noise of a random motor torque held
over each period, :math:`G \Sigma_u G^T` with the exact input Jacobian :math:`G`.

Each :meth:`update` predicts over the last period with the torque applied during it, then
corrects with the motor-side measurement :math:`y = [\phi; \dot\phi]` (eq. 29-30). With the
Cholesky factor :math:`S = C C^T`:

.. math::

    P^- &= F P F^T + Q_d, \quad S = H P^- H^T + R_d, \quad Z = P^- H^T C^{-T} \\
    \hat x &= x^- + Z C^{-1} (y - H x^-), \quad P = P^- - Z Z^T

(:math:`L = Z C^{-1}` is the gain and :math:`Z Z^T = L S L^T`). :math:`P` is symmetric by
construction. This is not the Joseph form :math:`(I - LH) P^- (I - LH)^T + L R_d L^T`: with
the optimal gain the two differ by rounding only, which matters when a block of :math:`P` falls
below :math:`\epsilon |P^-|`, and Joseph's would cost as much again as the whole correction.

One update costs two ``computeABADerivatives`` (the stage point of the prediction, and the
corrected estimate, whose ABA is also the estimate's acceleration and the next prediction's
first stage) and two compiled calls (:mod:`vdcpin.observers.kernels`) for the rest: the stage
point, then the covariance propagation in the Jacobian's factored form (:math:`O(n_v^3)` instead
of a dense :math:`(4 n_v)^3`) and the correction, which exploits that :math:`H` selects the last
:math:`2 n_v` states. The calls take few arguments (Pinocchio's outputs by address, see
:func:`~vdcpin.observers.kernels.fast_update`): numba checks the type of each. Nothing is
allocated: :meth:`FlexibleJointEKF.update` returns the same :class:`Estimate` every time, its
arrays views of the work arrays, overwritten by the next update (as
:meth:`vdcpin.vdc.controller.VDCController.update` returns its torques); copy what you keep.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..config_file import positive_time
from ..exceptions import ConfigError
from ..robot import Robot, fastest_spring_mode
from ..state import JointState, joint_of_entry, joint_vector
from . import kernels
from .discretization import NystromModel
from .models import DirectModel, FlexibleJointModel, IndirectModel

#: The largest :math:`\\omega h` (fastest spring mode times the prediction step) that
#: :func:`default_substeps` allows: the two-stage Nyström step of the model stays stable and
#: accurate there (measured on so101 with 8000 N·m/rad springs, a 3.9 kHz mode at 1 kHz:
#: 16 steps, 1.5, track; 4 steps, 6.1, diverge).
MAX_PHASE_PER_SUBSTEP = 1.0


def default_substeps(robot: Robot, dt: float) -> int:
    """Prediction substeps per period ``dt`` (s) for ``robot``:
    :math:`\\lceil \\omega_{max} \\Delta t / \\phi_{max} \\rceil` (at least 1), with
    :math:`\\omega_{max}` its fastest spring mode (:func:`vdcpin.robot.fastest_spring_mode`)
    and :math:`\\phi_{max}` = :data:`MAX_PHASE_PER_SUBSTEP`."""
    return max(1, math.ceil(fastest_spring_mode(robot) * dt / MAX_PHASE_PER_SUBSTEP))


@dataclass(frozen=True)
class Estimate(JointState):
    """An observer's estimate: the state the controller needs, plus what the filter knows.

    The one :meth:`FlexibleJointEKF.update` returns holds views of the filter's work arrays,
    overwritten by its next update; :meth:`FlexibleJointEKF.estimate` gives a copy.

    Attributes:
        a: Link acceleration :math:`\\ddot q` from the model at the estimate, rad/s².
        x: The filter's state vector (its own coordinates).
        P: Covariance of the error of ``x``.
    """

    a: np.ndarray
    x: np.ndarray
    P: np.ndarray

    @classmethod
    def of(cls, **fields: np.ndarray) -> Estimate:
        """An estimate from its fields without the frozen dataclass's per-field
        ``object.__setattr__`` (a microsecond, a twentieth of a filter update)."""
        estimate = object.__new__(cls)
        estimate.__dict__.update(fields)
        return estimate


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

    Its initial estimate is an input: :meth:`reset` with a state starts the filter there (as
    :func:`vdcpin.simulation.simulate` does with its start's, :mod:`vdcpin.starts`); without
    one, or before any reset, the first measurement gives it.

    Args:
        model: The continuous-time model.
        dt: Control period, s.
        Q: Process noise (paper: 4 I), scalar, per-state variances or matrix.
        R: Measurement noise of :math:`[\\phi; \\dot\\phi]` (paper: 0.1 I).
        P0: Initial covariance (paper: I).
        noise: ``"continuous"`` (Q, R are the paper's spectral densities) or ``"discrete"``.
        torque_noise_std: Standard deviation of a random motor torque held over each period,
            N·m, added to the process noise; none by default.
        substeps: Nyström steps per control period in the prediction; by default
            :func:`default_substeps`, from the robot's fastest spring mode.
        motor_side: What the estimate gives as :math:`\\phi, \\dot\\phi`: ``"filtered"`` (the
            filter's own, default) or ``"measured"`` (the encoder readings ``y`` as they
            came); the link side is the filter's either way.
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
        substeps: int | None = None,
        motor_side: str = "filtered",
    ) -> None:
        dt = positive_time(dt, "dt")
        if motor_side not in ("filtered", "measured"):
            raise ConfigError(
                f"must be 'filtered' or 'measured', got {motor_side!r}", key="motor_side"
            )
        if noise not in ("continuous", "discrete"):
            raise ConfigError(f"must be 'continuous' or 'discrete', got {noise!r}", key="noise")
        if substeps is None:
            substeps = default_substeps(model.robot, dt)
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
        self._discrete = NystromModel(model, self.dt, self.substeps)
        vec, mat = self._discrete.vec, self._discrete.mat
        mat[kernels.QD * nv : (kernels.QD + 4) * nv, :n] = self.Q_d
        mat[kernels.RD * nv : (kernels.RD + 2) * nv, : 2 * nv] = self.R_d
        if self.torque_covariance is not None:
            vec[kernels.SIGMA2] = np.diag(self.torque_covariance)
        self.P = self._discrete.P  # a view: the filter updates it in place
        self.P[:] = self.P0
        self._initialised = False
        # the arguments of the compiled calls, fixed once (the arrays are updated in place)
        d = self._discrete
        self._arrays = (d.vec, d.mat, d.qs, model.layout)
        self._stage_arrays = (d.vec, d.qs, model.layout)
        self._derivatives = pin.computeABADerivatives
        self._state_inputs = (model.model, d.data[0], *d.inputs[0])
        self._stage_inputs = (model.model, d.data[1], *d.inputs[1])
        self._torque_noise = self.torque_covariance is not None
        self._refs = d.refs
        if d.refs is not None:
            d.refs[kernels.TORQUE_NOISE] = self._torque_noise
        self._measurement_shape = (2 * nv,)
        self._torque_shape = (nv,)
        self.motor_side = motor_side
        self._measured = np.zeros(2 * nv) if motor_side == "measured" else None
        motor = d.x[2 * nv :] if self._measured is None else self._measured
        # what update() returns: views of the work arrays, built once
        self._estimate = Estimate(
            q=d.qs[0],
            v=d.link[1],
            phi=motor[:nv],
            dphi=motor[nv:],
            tau=d.link[2],
            dtau=d.link[3],
            a=d.acceleration,
            x=d.x,
            P=self.P,
        )

    @property
    def x(self) -> np.ndarray | None:
        """The filter's state vector (a view of its work array), ``None`` before the first
        measurement."""
        return self._discrete.x if self._initialised else None

    def reset(self, initial: JointState | None = None) -> None:
        """Start afresh from the initial estimate ``initial``, or (``None``) from the first
        measurement; the covariance back at ``P0``.

        From the first measurement the links are taken at rest on the springs: :math:`q` with
        :math:`q + K^{-1} g(q) = \\phi` (the springs relaxed when no gravity acts on the
        joints), :math:`\\dot q = \\dot\\phi`. From ``initial`` the filter takes its ``q``
        (size ``nq``), ``v``, ``phi`` and ``dphi`` (rad, rad/s); its spring torque and rate
        follow from them by the filter's own springs, eq. (17) (``initial.tau`` and
        ``initial.dtau`` are not read).

        Raises:
            ConfigError: A field of ``initial`` is misshapen or not finite (``key`` names it,
                ``joint`` the joint); the filter is left as it was.
        """
        if initial is None:
            self.P[:] = self.P0
            self._initialised = False
            return
        model = self.model.model
        q = joint_vector("q", initial.q, model, configuration=True)
        v, phi, dphi = (
            joint_vector(name, getattr(initial, name), model) for name in ("v", "phi", "dphi")
        )
        theta = self.model.joint_coordinates(q, near=phi)
        self.P[:] = self.P0
        self._start(self.model.state(theta, v, phi, dphi))

    def _start(self, x: np.ndarray) -> None:
        self._discrete.set_state(x)
        self._initialised = True

    def update(self, u: np.ndarray | None, y: np.ndarray) -> Estimate:
        """One filter cycle: predict over the last period, correct with ``y``.

        Args:
            u: Motor torque applied over the last period, N·m; ``None`` at the first tick
                (correction only).
            y: Measurement :math:`[\\phi; \\dot\\phi]`, size ``2 nv``.

        Returns:
            The estimate after the correction: always the same :class:`Estimate`, whose arrays
            are views of the filter's work arrays, overwritten by the next call (copy what you
            keep; :meth:`estimate` gives a copy).
        """
        y = np.asarray(y, dtype=float)
        if y.shape != self._measurement_shape:
            raise ConfigError(
                f"y must be {self._measurement_shape[0]} finite numbers [phi; dphi], got {y}",
                key="y",
            )
        if u is not None:
            u = np.asarray(u, dtype=float)
            if u.shape != self._torque_shape:
                raise ConfigError(
                    f"u must be {self.model.nv} finite motor torques, got shape {u.shape}",
                    key="u",
                )
        if u is None or not self._initialised or self.substeps > 1:
            status = self._update_slowly(u, y)
        elif self._refs is not None:  # the common case: two ABA derivatives, two short calls
            kernels.fast_stage(u, self._refs)
            self._derivatives(*self._stage_inputs)
            status = kernels.fast_update(u, y, self._refs)
        else:
            d = self._discrete
            kernels.stage(self.model.kind, d.h, u, d.acceleration, *self._stage_arrays)
            self._derivatives(*self._stage_inputs)
            status = kernels.update(
                self.model.kind, d.h, True, self._torque_noise, u, y, *self._arrays, *d.outputs
            )
        # ABA derivatives at the state, the estimate: its acceleration and the next
        # prediction's first stage (also after a failed correction, which leaves the prediction)
        self._derivatives(*self._state_inputs)
        if status:
            self._fail(status, u, y)
        if self._measured is not None:
            self._measured[:] = y
        return self._estimate

    def _fail(self, status: int, u: np.ndarray | None, y: np.ndarray) -> None:
        if status == kernels.NOT_FINITE:
            raise ConfigError(
                f"y must be {self._measurement_shape[0]} finite numbers [phi; dphi], got {y}",
                key="y",
            )
        if status == kernels.TORQUE_NOT_FINITE:
            index = int(np.flatnonzero(~np.isfinite(u))[0])
            raise ConfigError(
                f"u must be finite motor torques, got {u}",
                joint=joint_of_entry(self.model.model, index),
                key="u",
            )
        mode = fastest_spring_mode(self.model.robot)
        raise ConfigError(
            "the filter diverged: its innovation covariance is no longer positive definite. "
            f"The robot's fastest spring mode ({mode / (2 * np.pi):.4g} Hz) makes "
            f"omega h = {mode * self.dt / self.substeps:.3g} per prediction step of "
            f"{self.dt / self.substeps:.3g} s; raise substeps (stable up to about "
            f"{MAX_PHASE_PER_SUBSTEP:g}), or check the sidecar's stiffness and motor inertia",
            key="substeps",
        )

    def _update_slowly(self, u: np.ndarray | None, y: np.ndarray) -> int:
        """:meth:`update` at the first measurement, without a torque, or with substeps."""
        if not kernels.finite(y):  # before the state changes
            return kernels.NOT_FINITE
        if u is not None and not kernels.finite(u):
            return kernels.TORQUE_NOT_FINITE
        nv, d = self.model.nv, self._discrete
        if not self._initialised:
            theta = self.model.resting_coordinates(y[:nv])
            self._start(self.model.state(theta, y[nv:], y[:nv], y[nv:]))
        elif u is not None:
            for substep in range(self.substeps):
                d.stage(u, substep)
                if substep < self.substeps - 1:
                    d.advance(u, substep)
            return kernels.update(
                self.model.kind, d.h, self.substeps == 1, self._torque_noise, u, y,
                *self._arrays, *d.outputs,
            )  # fmt: skip
        return kernels.correct(self.model.kind, y, *self._arrays)

    def estimate(self) -> Estimate:
        """The current estimate, a copy (unlike the one :meth:`update` returns)."""
        if not self._initialised:
            raise ConfigError("no estimate yet: call update() with a first measurement")
        live = self._estimate
        x, link = live.x.copy(), self._discrete.link.copy()
        return Estimate.of(
            q=live.q.copy(),
            v=link[1],
            phi=live.phi.copy(),
            dphi=live.dphi.copy(),
            tau=link[2],
            dtau=link[3],
            a=live.a.copy(),
            x=x,
            P=live.P.copy(),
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
