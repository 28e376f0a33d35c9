r"""The time derivatives the flexible-joint law needs and the sensors do not give.

Law (18) uses :math:`\ddot\phi_r`, hence :math:`\dot\tau_r` and :math:`\ddot\tau_r` (eq. 20,
23), hence the link acceleration :math:`\ddot q`, jerk :math:`q^{(3)}` and the first two time
derivatives of the torque the links demand, :math:`\tau_{od}`. Two ways to get them:

- :class:`ModelDerivatives` (the default): along the model's own flow. The link acceleration
  and jerk come from the dynamics :math:`M(q)\ddot q + h(q, \dot q) = \tau - D\dot q` driven by
  the measured or estimated spring torque and its rate,

  .. math::

      \ddot q = \mathrm{ABA}(q, \dot q, \tau - D\dot q), \qquad
      M(q)\, q^{(3)} = \dot\tau - D\ddot q
          - \frac{d}{dt}\Big[M(q)\ddot q + h(q, \dot q)\Big]_{\ddot q\ \mathrm{held}},

  the time derivative of the dynamics, both by vdcpin's compiled articulated-body algorithm
  (:func:`vdcpin.vdc.kernels.link_motion`: five O(n) passes, exact; ``pinocchio.aba`` gives the
  same :math:`\ddot q`). The bracket is the first rate of the recursive Newton-Euler algorithm
  along :math:`\dot q \to \ddot q`, formed from the accelerations the ABA's last pass gives;
  :math:`M^{-1}` is applied with the articulated inertias the ABA already formed (they do not
  depend on the velocity), against ``computeABADerivatives`` (O(n²), its three n×n matrices)
  and three matrix products. (A constant armature adds to :math:`M` but not to the bracket.)
  The controller then gets :math:`\dot\tau_{od}` and :math:`\ddot\tau_{od}` exactly from the
  link recursion (:meth:`vdcpin.vdc.RigidLinkChain.update` with the rates): forward-mode
  derivatives along the same flow, the estimates moving at their current rate; its tick runs
  the passes and the recursion in one compiled call (:func:`vdcpin.vdc.kernels.tick`).
- :class:`PaperDerivatives` (``derivatives="paper"``, the paper's "filtered differentiation"
  as it describes it): :math:`\ddot q`, :math:`\dot\tau_{od}` and :math:`\ddot\tau_{od}`
  from the filtered differences below, the jerk :math:`q^{(3)}` from the model, as
  :class:`ModelDerivatives` gives it at the same state.
- :class:`FilteredDerivatives` (``derivatives="filtered"``, kept for the record): every
  derivative a filtered difference. Backward differences of :math:`\dot q` and
  :math:`\tau_{od}` at the control rate, each through a first-order low-pass filter of
  cut-off ``cutoff_hz``; second derivatives by differentiating the filtered first derivatives
  again, the jerk included.

On the paper's case at Table 3's gains (docs/vdc.md), "filtered" diverges within a quarter of a
second at cut-offs of 10-200 Hz; "paper", which differs from it only by its jerk, tracks at
10-1000 Hz, its RMS error within 3 % of the model's: the second filtered difference, the
jerk's, is what destabilises the loop, not the filtering.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..exceptions import ConfigError
from . import kernels
from .kinematics import ChainKinematics
from .parameters import nominal_parameters


class ModelDerivatives:
    """Derivatives along the model's flow (the default).

    Args:
        model: The controller's model of the links (its inertias, armature and gravity).
        link_damping: Viscous link-side friction :math:`D`, N·m·s/rad, size ``nv``.

    Attributes:
        kinematics: The joint kinematics the passes use.
        buffer: The per-link data of :func:`vdcpin.vdc.kernels.link_motion`, shape
            ``(n + 1, DYN_WIDTH)`` (columns ``DYN_*``; row ``n`` is the fixed base).
    """

    def __init__(self, model: pin.Model, link_damping: np.ndarray) -> None:
        self.model = model
        self.damping = np.asarray(link_damping, dtype=float)
        self.kinematics = ChainKinematics(model)
        n = self.kinematics.n
        self._buffer = np.zeros((n + 1, kernels.DYN_WIDTH))
        self.buffer[:n, kernels.DYN_THETA : kernels.DYN_THETA + 10] = nominal_parameters(model)
        self.buffer[:n, kernels.DYN_ARMATURE] = model.armature
        self.buffer[:n, kernels.DYN_DAMPING] = self.damping
        self.buffer[n, kernels.DYN_ACC : kernels.DYN_ACC + 6] = -model.gravity.vector

    @property
    def buffer(self) -> np.ndarray:
        """The per-link data of :func:`vdcpin.vdc.kernels.link_motion` (read-only attribute: the
        controller's tick holds its address; write into it)."""
        return self._buffer

    def reset(self) -> None:
        """Nothing to forget: the derivatives depend on the current state only."""

    def link_motion(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, dtau: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Link acceleration and jerk from the dynamics, rad/s² and rad/s³ (see module doc).

        Returns new arrays; the cost is one compiled call of five O(n) passes.
        """
        ddq, dddq = np.empty(self.model.nv), np.empty(self.model.nv)
        arrays = (np.asarray(x, dtype=float) for x in (q, v, tau, dtau))
        kernels.link_motion(
            self.kinematics.table, self.kinematics.buffer, self.buffer, *arrays, ddq, dddq
        )
        return ddq, dddq


class _FilteredDifference:
    """Backward difference through a first-order low-pass filter (bilinear-free, exact pole)."""

    def __init__(self, alpha: float, dt: float) -> None:
        self.alpha, self.dt = alpha, dt
        self.last: np.ndarray | None = None
        self.rate: np.ndarray | None = None

    def __call__(self, x: np.ndarray) -> np.ndarray:
        if self.last is None:
            self.last, self.rate = x.copy(), np.zeros_like(x)
            return self.rate.copy()
        raw = (x - self.last) / self.dt
        self.rate += self.alpha * (raw - self.rate)
        self.last = x.copy()
        return self.rate.copy()


class FilteredDerivatives:
    """The paper's filtered numerical differentiation (an option).

    Each derivative is :math:`y_k = y_{k-1} + \\alpha(\\Delta x_k / \\Delta t - y_{k-1})` with
    :math:`\\alpha = 1 - e^{-2\\pi f_c \\Delta t}`: a backward difference through a first-order
    low-pass filter of cut-off :math:`f_c`. At the first tick every derivative is zero.

    Args:
        cutoff_hz: Cut-off frequency :math:`f_c` of the filters, Hz.
        dt: Control period :math:`\\Delta t`, s.
    """

    def __init__(self, cutoff_hz: float, dt: float) -> None:
        if not (cutoff_hz > 0.0 and dt > 0.0):
            raise ConfigError(f"need cutoff_hz > 0 and dt > 0, got {cutoff_hz}, {dt}")
        self.cutoff_hz, self.dt = float(cutoff_hz), float(dt)
        self.alpha = 1.0 - math.exp(-2.0 * math.pi * self.cutoff_hz * self.dt)
        self.reset()

    def reset(self) -> None:
        """Forget the history."""
        self._filters = [_FilteredDifference(self.alpha, self.dt) for _ in range(4)]

    def link_motion(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, dtau: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Filtered :math:`\\ddot q` from :math:`\\dot q`, and :math:`q^{(3)}` from it."""
        ddq = self.acceleration(v)
        return ddq, self._filters[1](ddq)

    def acceleration(self, v: np.ndarray) -> np.ndarray:
        """Filtered :math:`\\ddot q` from :math:`\\dot q` (rad/s in, rad/s² out)."""
        return self._filters[0](np.asarray(v, dtype=float))

    def torque_rates(self, tau_od: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Filtered :math:`\\dot\\tau_{od}`, and :math:`\\ddot\\tau_{od}` from it."""
        dtau = self._filters[2](np.asarray(tau_od, dtype=float))
        return dtau, self._filters[3](dtau)


class PaperDerivatives(FilteredDerivatives):
    """The paper's derivatives: filtered differences, the jerk from the model.

    :math:`\\ddot q`, :math:`\\dot\\tau_{od}` and :math:`\\ddot\\tau_{od}` as
    :class:`FilteredDerivatives` makes them; :math:`q^{(3)}` as :class:`ModelDerivatives`
    makes it from the state's :math:`q, \\dot q, \\tau, \\dot\\tau` (its own model
    acceleration inside, not the filtered one).

    Args:
        model: The controller's model of the links, for the jerk.
        link_damping: Viscous link-side friction :math:`D`, N·m·s/rad, size ``nv``.
        cutoff_hz: Cut-off frequency :math:`f_c` of the filters, Hz.
        dt: Control period :math:`\\Delta t`, s.

    Attributes:
        model_derivatives: The :class:`ModelDerivatives` the jerk comes from (its ``buffer``
            holds the link parameters it uses).
    """

    def __init__(
        self, model: pin.Model, link_damping: np.ndarray, cutoff_hz: float, dt: float
    ) -> None:
        super().__init__(cutoff_hz, dt)
        self.model_derivatives = ModelDerivatives(model, link_damping)

    def link_motion(
        self, q: np.ndarray, v: np.ndarray, tau: np.ndarray, dtau: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Filtered :math:`\\ddot q` from :math:`\\dot q`; :math:`q^{(3)}` from the model."""
        _, dddq = self.model_derivatives.link_motion(q, v, tau, dtau)
        return self.acceleration(v), dddq
